"""The explorer's vibration line (:func:`stiffkit.viz.readout.register_readout`).

:func:`frequency_readout` gives, at the explorer's pose, frame and method (``joints``, ``vjm``
or ``msa``; URDF inertias, the spec's reflected armature, no gravity stiffness), the first
natural frequency [Hz] and the lowest natural frequency whose mode moves the tool along the
``k_min`` direction (:meth:`ModalResult.lowest_along`, the result's reference axes): the
direction that is softest statically is often not the one that rings first.
"""

from __future__ import annotations

import numpy as np

from ..indices import principal_compliance
from .api import MODAL_METHODS

__all__ = ["frequency_readout"]


def frequency_readout(robot, result, deflection=None) -> list[str]:
    """Readout lines for ``result`` (a :class:`~stiffkit.results.CartesianStiffness`): the
    first natural frequency [Hz] of :func:`stiffkit.modal` at ``result.q`` with the same
    method, frame and reference frame, and the lowest along the ``k_min`` direction."""
    from .api import modal

    if result.method not in MODAL_METHODS:
        return [f"first frequency: computed for methods {', '.join(MODAL_METHODS)}"]
    r = modal(robot, result.q, method=result.method, frame=result.frame,
              reference_frame=result.reference_frame)
    _, vecs = principal_compliance(result.compliance, "translation")
    along = r.lowest_along(np.array(vecs[:, -1]))
    return [f"first natural frequency f1 = {r.first_frequency:.4g} Hz ({result.method}, URDF "
            f"inertias, no gravity stiffness); lowest along the k_min direction "
            f"{along:.4g} Hz"]
