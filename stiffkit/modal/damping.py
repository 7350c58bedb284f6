r"""Damping of the modes: modal ratios or Rayleigh damping.

``damping=`` in :func:`stiffkit.modal.modal` (else the spec's ``[damping]`` table):

- a number ζ in (0, 1): the same ratio for every mode;
- a list ``[ζ1, ζ2, ...]``: the ratios of the lowest modes, in order; modes past the end of
  the list take its last value;
- ``{"alpha": α, "beta": β}`` or :class:`~stiffkit.spec.DampingSpec` (Rayleigh,
  ``C = α M + β K``, α [1/s], β [s]): ``ζ_r = α / (2 ω_r) + β ω_r / 2`` — exact for
  proportional damping, which keeps the undamped mode shapes.

The damped receptance of a mode is then that of a single-DoF oscillator,
``1 / (ω_r² − ω² + 2 i ζ_r ω_r ω)`` (:mod:`.frf`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import InputError, SpecError
from ..spec import DampingSpec

__all__ = ["as_damping", "damping_ratios"]


def as_damping(damping, spec_damping: DampingSpec | None) -> DampingSpec | None:
    """The damping to use: ``damping`` as given (checked), else the spec's, else None."""
    if damping is None:
        return spec_damping
    try:
        if isinstance(damping, DampingSpec):
            return damping
        if isinstance(damping, Mapping):
            return DampingSpec.from_dict(dict(damping), where="damping")
        return DampingSpec(ratio=tuple(damping) if isinstance(damping, (list, tuple, np.ndarray))
                           else damping, where="damping")
    except SpecError as exc:
        raise InputError(str(exc)) from None


def damping_ratios(d: DampingSpec | None, omega: np.ndarray) -> np.ndarray | None:
    """Ratio ζ_r [-] of every mode (None without damping)."""
    if d is None:
        return None
    omega = np.asarray(omega, dtype=float)
    if d.ratio is None:
        return (d.alpha or 0.0) / (2.0 * omega) + (d.beta or 0.0) * omega / 2.0
    r = np.atleast_1d(np.asarray(d.ratio, dtype=float))
    out = np.full(omega.shape, r[-1])
    n = min(r.size, omega.size)
    out[:n] = r[:n]
    return out
