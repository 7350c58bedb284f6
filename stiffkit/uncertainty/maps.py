r"""Standard deviations per map sample: of the deflection (exact) and of ``k_min`` (first order).

At every sample the compliance is :math:`C = C_0 + \sum_p \theta_p B_p` (:mod:`.cartesian`):
``B_p = J_i J_iᵀ`` for a joint, the sum of a link's or bearing's ``X_e C_e X_eᵀ`` for a
multiplier, at the frame's origin with world axes. Then

- ``deflection_std`` (sample, component) [m, rad]: the square roots of the diagonal of
  :math:`S \Sigma_\theta S^T`, :math:`S_{:,p} = B_p w` — the delta method, exact (the deflection
  is linear in θ);
- ``k_min_std`` (sample,) [N/m]: :math:`k_{min} = 1/\lambda_{max}(C_{tt})` with unit
  eigenvector ``v``, so :math:`\partial k_{min}/\partial\theta_p = -v^T B_{p,tt} v /
  \lambda_{max}^2` and the variance is :math:`g^T \Sigma_\theta g` — the delta method, first
  order (``k_min`` is not linear in θ; tests/test_uncertainty.py checks it against Monte
  Carlo). NaN where the translational block is rigid (``k_min = inf``) or its largest
  eigenvalue is repeated (no derivative).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..robot import Robot
from .parameters import ComplianceParameters

__all__ = ["sample_uncertainty", "basis_stack", "k_min_sensitivity", "VARIABLES"]

#: Map variables added by ``uncertainty=True``: name → (units, meaning).
VARIABLES = {
    "deflection_std": ("m, m, m, rad, rad, rad",
                       "standard deviation of the deflection C w (delta method, exact)"),
    "k_min_std": ("N/m", "standard deviation of k_min (delta method, first order)"),
}
_REPEATED = 1e-9  # relative gap below which the largest eigenvalue counts as repeated


def basis_stack(params: ComplianceParameters, J: np.ndarray, method: str, frame: str,
                group_sum: Callable) -> np.ndarray:
    """``B`` (n, P, 6, 6) per sample from Jacobians ``J`` (n, 6, nv) at the frame, world axes;
    ``group_sum(elements)`` returns the summed ``X_e C_e X_eᵀ`` (n, 6, 6) of some elements."""
    from ..identification.observation import element_groups

    n = len(J)
    B = np.zeros((n, len(params), 6, 6))
    for p, iv in params.joint_columns():
        col = J[:, :, iv]
        B[:, p] = col[:, :, None] * col[:, None, :]
    if method != "joints":
        groups = element_groups(params.robot, frame)
        for p, name in enumerate(params.names):
            if name in groups:
                B[:, p] = group_sum(groups[name])
    return B


def k_min_sensitivity(C: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``∂k_min/∂θ`` (n, P) [N/m per parameter unit] and a mask (n,) of samples where it exists
    (see the module docstring)."""
    Ctt = C[:, :3, :3]
    lam, V = np.linalg.eigh(0.5 * (Ctt + np.swapaxes(Ctt, -1, -2)))
    top, v = lam[:, 2], V[:, :, 2]
    ok = (top > 0) & (lam[:, 2] - lam[:, 1] > _REPEATED * top)
    quad = np.einsum("ni,npij,nj->np", v, B[:, :, :3, :3], v)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = -quad / np.where(ok, top, 1.0)[:, None] ** 2
    return np.where(ok[:, None], g, np.nan), ok


def sample_uncertainty(robot: Robot, method: str, frame: str, J: np.ndarray, C: np.ndarray,
                       wrench, group_sum: Callable) -> dict[str, np.ndarray]:
    """``k_min_std`` (n,) and, with a wrench, ``deflection_std`` (n, 6) (module docstring)."""
    params = ComplianceParameters.of(robot)
    B = basis_stack(params, J, method, frame, group_sum)
    Sigma = params.covariance
    g, _ = k_min_sensitivity(C, B)
    out = {"k_min_std": np.sqrt(np.clip(np.einsum("np,pq,nq->n", g, Sigma, g), 0.0, None))}
    if wrench is not None:
        S = np.einsum("npij,j->nip", B, np.asarray(wrench, dtype=float))  # (n, 6, P)
        var = np.einsum("nip,pq,niq->ni", S, Sigma, S)
        out["deflection_std"] = np.sqrt(np.clip(var, 0.0, None))
    return out
