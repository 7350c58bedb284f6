r"""A modal system at one configuration: flexibility, mass, and how to read a mode.

Every method (:mod:`.joints_model`, :mod:`.vjm_model`, :mod:`.msa_model`) reduces the robot
at ``q`` to the same few arrays over its *modal coordinates* (the coordinates that carry mass):
the flexibility ``F = K⁻¹`` and mass ``M`` on them, the rows ``G`` of the flexibility that give
the tool frame's twist and ``Q`` those that give the robot joints' deflections, and the static
compliance ``C`` at the tool. A mode ``φ`` (``K φ = ω² M φ``) then moves the tool by
``ω² G M φ`` and the joints by ``ω² Q M φ`` (the static response to its own inertia forces).

Gravity (``gravity=True``): the stiffness is the tangent ``K_t = K + ∂g/∂q`` at ``q`` — ``g``
the generalised gravity (``τ = M q̈ + g``), so ``−∂g/∂q = ∂τ_g/∂q`` is the geometric stiffness
of self-weight and of the payload — linearised about the given, undeflected configuration
(first order in the deflection, like the linear ``deflection``). Where ``K_t`` is not positive
definite the pose is unstable under its own weight: :class:`~stiffkit.errors.LoadedInstability`
says at which multiple ``λ_cr`` of the weight ``K + λ ∂g/∂q`` turns singular, as loaded mode
does; no imaginary frequency is returned.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import LoadedInstability

__all__ = ["System", "tangent_flexibility", "EIG_TOL"]

#: Spring-normalised eigenvalue of ``K_t`` at or below which the pose counts as unstable
#: (as :mod:`stiffkit.methods.loaded`).
EIG_TOL = 1e-10


@dataclass(frozen=True, eq=False)
class System:
    """The arrays of one modal problem (module docstring).

    Attributes
    ----------
    coordinates, units : tuple of str
        Name and unit of each modal coordinate (n).
    F, M : ndarray (n, n)
        Flexibility ``K⁻¹`` [rad/(N·m), m/N, ...] and mass [kg, kg·m, kg·m²].
    G : ndarray (6, n)
        Tool rows of the flexibility, in the result's reference frame.
    Q : ndarray (nv, n)
        Robot joint rows of the flexibility (0 for rigid joints).
    static : ndarray (6, 6)
        Static compliance at the tool (tangent with gravity), ``G Fᵀ``-consistent.
    massless_is_error : bool
        A massless direction is an error (method ``joints``: ``M(q)`` must be regular).
    extra : dict
        What drawing needs (element lists, node maps).
    F_diagonal : ndarray (n,) or None
        ``diag(F)`` when ``F`` is diagonal (joint springs without gravity: a faster solve).
    """

    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    F: np.ndarray
    M: np.ndarray
    G: np.ndarray
    Q: np.ndarray
    static: np.ndarray
    massless_is_error: bool = False
    extra: dict = field(default_factory=dict)
    F_diagonal: np.ndarray | None = None


def tangent_flexibility(K: np.ndarray, dg: np.ndarray | None, what: str) -> np.ndarray:
    """``(K + ∂g/∂q)⁻¹``, or ``K⁻¹`` without gravity; raises :class:`LoadedInstability` when
    the tangent stiffness is not positive definite (module docstring)."""
    K = 0.5 * (K + K.T)
    if dg is None:
        return _inverse(K)
    dg = 0.5 * (dg + dg.T)
    Kt = K + dg
    s = 1.0 / np.sqrt(np.diag(K))
    S = Kt * s[:, None] * s[None, :]
    low = float(np.linalg.eigvalsh(S)[0])
    if low > EIG_TOL:
        return _inverse(Kt)
    L = np.linalg.cholesky(K)
    B = np.linalg.solve(L, np.linalg.solve(L, -dg).T)
    nu = float(np.linalg.eigvalsh(0.5 * (B + B.T))[-1])
    lam = 1.0 / nu if nu > 0 else float("inf")
    raise LoadedInstability(
        f"{what} is unstable under its own weight at this pose: the tangent stiffness "
        f"K_t = K_θ − ∂τ_g/∂q is not positive definite (smallest spring-normalised eigenvalue "
        f"{low:.3g}; about 1 without gravity, <= 0 unstable); K_θ + λ ∂g/∂q turns singular at "
        f"λ = {lam:.4g} times the weight. Stiffen the joints, lighten the arm, or use "
        "gravity=False",
        load_factor=lam, last_stable=lam, min_eigenvalue=low,
    )


def _inverse(K: np.ndarray) -> np.ndarray:
    F = np.linalg.inv(K)
    return 0.5 * (F + F.T)
