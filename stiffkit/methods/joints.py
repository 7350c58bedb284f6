r"""Method ``joints``: joint springs only, rigid links (Salisbury; Tsai; Gonçalves eq. 8).

.. math:: C = J\,K_\theta^{-1} J^T

with ``J`` Pinocchio's frame Jacobian (6, nv) in the requested reference frame.
"""

from __future__ import annotations

import numpy as np

from ..core.compliance import inverse_stiffness, joint_cartesian_compliance, joint_factor
from ..errors import NotImplementedMethod, SpecMissing
from ..robot import Robot
from ..state import KinematicState

__all__ = ["joints_compliance", "joint_compliances"]


def joint_compliances(robot: Robot, *, allow_free: bool = False) -> np.ndarray:
    """Joint compliances ``1/k`` (nv,) [rad/(N·m) or m/N]; rigid joints give 0.

    Free (passive) joints give ``inf`` when ``allow_free`` (method ``msa``); otherwise they
    raise :class:`NotImplementedMethod`, since a tree method cannot hold them. Raises
    :class:`SpecMissing` when the robot has no spec or the spec misses joints.
    """
    if robot.spec is None:
        raise SpecMissing(
            f"robot {robot.name!r} has no stiffness spec; write one with {robot.spec_hint}"
        )
    k = robot.joint_stiffness
    missing = [j.name for j in robot.joints if np.isnan(k[j.idx_v])]
    if missing:
        raise SpecMissing(
            f"the stiffness spec of {robot.name!r} gives no stiffness for joint(s) "
            f"{', '.join(missing)}; add [joints.<name>] stiffness = <N·m/rad or N/m> (or inf "
            "for rigid)"
        )
    free = [j.name for j in robot.joints if k[j.idx_v] == 0.0]
    if free and not allow_free:
        raise NotImplementedMethod(
            f"joint(s) {', '.join(free)} of {robot.name!r} are free (passive): only method "
            "'msa', where the spec's closures hold them, models free joints"
        )
    with np.errstate(divide="ignore"):
        return np.where(k == 0.0, np.inf, inverse_stiffness(k))


def joints_compliance(robot: Robot, state: KinematicState, frame: str, reference_frame: str):
    """``C = J K_θ⁻¹ Jᵀ`` at ``frame`` in ``reference_frame``; returns (C, c, J, details),
    ``details["factor"]`` the factor ``J K_θ^{-1/2}`` of C (rank and K are computed from it)."""
    c = joint_compliances(robot)
    J = state.frame_jacobian(frame, reference_frame)
    return joint_cartesian_compliance(J, c), c, J, {"factor": joint_factor(J, c)}
