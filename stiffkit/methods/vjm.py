r"""Method ``vjm``: joint springs plus link beams and joint bearings (virtual joint method).

.. math:: C = J K_\theta^{-1} J^T + \sum_e X_e C_e X_e^T

``J`` is Pinocchio's frame Jacobian in the result's reference frame; each element ``e`` (a beam
segment or a bearing, :mod:`stiffkit.links`) has a 6x6 compliance ``C_e`` in its own frame,
carried to the result frame by its twist transform ``X_e``. Rigid links (no section in the spec)
add nothing, so with no beams and no bearings ``vjm`` equals ``joints`` exactly.
"""

from __future__ import annotations

import numpy as np

from ..core.compliance import joint_cartesian_compliance, joint_factor
from ..frames import LOCAL
from ..links import compliant_elements, element_transform
from ..robot import Robot
from ..state import KinematicState
from .joints import joint_compliances

__all__ = ["vjm_compliance"]


def vjm_compliance(robot: Robot, state: KinematicState, frame: str, reference_frame: str):
    """``C`` at ``frame``; ``details["elements"]`` holds each element's ``X_e C_e X_eᵀ``,
    ``details["factor"]`` a factor ``[J K_θ^{-1/2}, X_e L_e, ...]`` of C (``C_e = L_e L_eᵀ``:
    rank and K are computed from it)."""
    c = joint_compliances(robot)
    J = state.frame_jacobian(frame, reference_frame)
    contributions: dict[str, np.ndarray] = {}
    C = joint_cartesian_compliance(J, c)
    factor = [joint_factor(J, c)]
    oMf = state.frame_placement(frame)
    local = reference_frame == LOCAL
    for e in compliant_elements(robot, frame):
        X = element_transform(state.joint_placement(e.joint_id), e, oMf, local)
        Ce = X @ e.compliance @ X.T
        Ce = 0.5 * (Ce + Ce.T)
        contributions[e.name] = Ce
        C = C + Ce
        factor.append(X @ e.factor)
    return C, c, J, {"elements": contributions, "factor": np.hstack(factor)}
