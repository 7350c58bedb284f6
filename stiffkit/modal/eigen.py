r"""The undamped modal problem on plain arrays (no Pinocchio, no robot).

The eigenproblem :math:`K \varphi = \omega^2 M \varphi` is solved in its flexibility form

.. math:: F M \varphi = \mu\,\varphi, \qquad F = K^{-1} = L L^T, \qquad
          (L^T M L)\,y = \mu\,y, \qquad \varphi = L y / \sqrt{\mu}, \qquad \omega = \mu^{-1/2},

which needs ``K`` positive definite (a structure, not a mechanism) but only ``M`` positive
*semi*-definite. A direction that carries no inertia (a massless beam piece, a joint spring
whose far side weighs nothing along it) has ``μ = 0``: an infinite natural frequency. Those
directions are not modes; they are condensed exactly (static condensation, Guyan's reduction
without approximation since they carry no mass), and their static flexibility stays in the
*residual* compliance, so that at every point

.. math:: \sum_r \frac{(G\varphi_r)(G\varphi_r)^T}{\omega_r^2} + R = G_{static}
          \qquad\text{(at ω = 0: the static compliance).}

Modes are normalised to unit modal mass, :math:`\varphi_r^T M \varphi_r = 1`, so
:math:`\varphi_r^T K \varphi_r = \omega_r^2`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Modes", "solve_modes", "MASSLESS_RTOL"]

#: ``μ = 1/ω²`` below this fraction of the largest counts as massless (ω above ~3e4 times the
#: first natural frequency; round-off in ``μ`` is ~1e-16 of the largest).
MASSLESS_RTOL = 1e-9


@dataclass(frozen=True, eq=False)
class Modes:
    """Solution of ``K φ = ω² M φ`` (see the module docstring).

    Attributes
    ----------
    omega : ndarray (m,)
        Natural angular frequencies [rad/s], ascending.
    shapes : ndarray (n, m)
        Mode shapes, unit modal mass (``φᵀ M φ = 1``).
    massless : ndarray (n, k)
        ``K``-normalised basis of the massless directions (``ψᵀ K ψ = I``, ``M ψ ≈ 0``).
    """

    omega: np.ndarray
    shapes: np.ndarray
    massless: np.ndarray


def solve_modes(F: np.ndarray, M: np.ndarray, *, rtol: float = MASSLESS_RTOL,
                diagonal: np.ndarray | None = None) -> Modes:
    """Modes of a system given by its flexibility ``F = K⁻¹`` (n, n) and mass ``M`` (n, n).

    ``F`` must be symmetric positive definite (the caller checks ``K`` first and says why not);
    ``M`` symmetric positive semi-definite. ``diagonal``: ``diag(F)`` when ``F`` is diagonal
    (then ``L = diag(√F)``, no factorisation). Raises ``numpy.linalg.LinAlgError`` when ``F``
    is not positive definite.
    """
    if diagonal is not None:
        s = np.sqrt(diagonal)
        A = M * s[:, None] * s[None, :]
        mu, Y = np.linalg.eigh(A)  # M symmetric: the lower triangle is read
        LY = s[:, None] * Y
    else:
        L = np.linalg.cholesky(0.5 * (F + F.T))
        A = L.T @ M @ L
        mu, Y = np.linalg.eigh(0.5 * (A + A.T))
        LY = L @ Y
    top = float(mu[-1]) if mu.size else 0.0
    keep = mu > rtol * top if top > 0.0 else np.zeros(mu.shape, dtype=bool)
    omega = 1.0 / np.sqrt(mu[keep][::-1])
    return Modes(omega, LY[:, keep][:, ::-1] * omega, LY[:, ~keep])
