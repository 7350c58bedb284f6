r"""Weighted linear least squares with an honest account of what the data determine.

Plain numpy on arrays (no Pinocchio). For blocks ``A_s`` (S, m, P), observations ``y_s`` (S, m)
and square-root weights ``√w`` (S, m) the problem is

.. math:: \min_c \sum_s \| \sqrt{w_s} \odot (y_s - A_s c) \|^2 .

Columns are scaled to unit 2-norm, :math:`B = A_w D` with :math:`D = \mathrm{diag}(1/\|A_{w,j}\|)`,
so that rank and condition number do not depend on the units of the unknowns. Then

- a column whose norm is at most :data:`ZERO_RTOL` times the largest is **never excited** (a
  joint never loaded, or whose motion moves none of the measured components);
- the numerical rank ``r`` of ``B`` counts singular values above :data:`RANK_RTOL` times the
  largest; the right singular vectors of the others span the null space, and every unknown with a
  component in it (row norm of the null-space basis above :data:`NULL_TOL`) is **not
  identifiable**: only combinations of it with the others of its group are;
- the estimate of each identifiable unknown is the (unique) truncated-SVD least-squares value,
  with covariance :math:`\hat\sigma^2 D V_r \Sigma_r^{-2} V_r^T D` and
  :math:`\hat\sigma^2 = \mathrm{RSS}_w / (n_{rows} - r)` (rows of zero weight do not count).
  This is exact for weights proportional to the inverse noise variances, up to a common factor
  that :math:`\hat\sigma^2` estimates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly as _readonly

__all__ = ["LinearFit", "WeightedDesign", "decompose", "solve_weighted", "RANK_RTOL",
           "ZERO_RTOL", "NULL_TOL"]

#: Relative singular-value threshold of the column-scaled matrix for the numerical rank.
RANK_RTOL = 1e-9
#: Columns with a norm at most this times the largest column norm count as never excited.
ZERO_RTOL = 1e-12
#: An unknown whose row of the (orthonormal) null-space basis exceeds this norm is not identifiable.
NULL_TOL = 1e-6




@dataclass(frozen=True)
class LinearFit:
    """Result of :func:`solve_weighted`.

    Attributes
    ----------
    estimate : ndarray (P,)
        Estimates; NaN for unknowns that are not identifiable.
    covariance : ndarray (P, P)
        Covariance of the estimates; NaN rows/columns for unknowns that are not identifiable
        (and everywhere when there are no degrees of freedom left).
    coefficients : ndarray (P,)
        A least-squares solution for prediction (minimum norm within dependent groups, 0 for
        columns never excited); predictions ``A c`` are unique even where ``c`` is not.
    rank : int
    condition : float
        ``σ_max / σ_min`` of the column-scaled matrix (inf when rank-deficient).
    dof : int
        Rows of positive weight minus the rank.
    sigma2 : float
        Residual variance of the weighted residuals (NaN when ``dof == 0``).
    zero_columns : tuple of int
        Unknowns never excited.
    dependent_groups : tuple of tuple of int
        Groups of unknowns whose columns are linearly dependent.
    residuals : ndarray (S, m)
        Unweighted residuals ``y − A c``.
    """

    estimate: np.ndarray
    covariance: np.ndarray
    coefficients: np.ndarray
    rank: int
    condition: float
    dof: int
    sigma2: float
    zero_columns: tuple[int, ...]
    dependent_groups: tuple[tuple[int, ...], ...]
    residuals: np.ndarray

    def __post_init__(self) -> None:
        for key in ("estimate", "covariance", "coefficients", "residuals"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))

    @property
    def identifiable(self) -> np.ndarray:
        """Boolean mask (P,) of the identifiable unknowns."""
        return np.isfinite(self.estimate)


def _groups(null: np.ndarray, involved: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """Connected groups of unknowns coupled through the null space basis ``null`` (n, k)."""
    idx = [int(i) for i in np.flatnonzero(involved)]
    coupling = np.abs(null @ null.T) > NULL_TOL**2
    groups, seen = [], set()
    for i in idx:
        if i in seen:
            continue
        stack, group = [i], set()
        while stack:
            j = stack.pop()
            if j in group:
                continue
            group.add(j)
            stack.extend(k for k in idx if coupling[j, k] and k not in group)
        seen |= group
        groups.append(tuple(sorted(group)))
    return tuple(groups)


def scaled_singular_values(A: np.ndarray) -> np.ndarray:
    """Singular values of ``A`` (rows, P) after scaling its non-zero columns to unit norm."""
    norms = np.linalg.norm(A, axis=0)
    live = norms > ZERO_RTOL * max(float(norms.max(initial=0.0)), np.finfo(float).tiny)
    if not np.any(live):
        return np.zeros(0)
    return np.linalg.svd(A[:, live] / norms[live], compute_uv=False)


@dataclass(frozen=True, eq=False)
class WeightedDesign:
    """The column-scaled SVD of a weighted design, reusable for many observation vectors.

    Built by :func:`decompose`; :meth:`solve` fits one or many ``y`` (cross-validation folds
    and Monte Carlo replications share one decomposition).

    Attributes
    ----------
    sqrt_w : ndarray (S, m)
        Square roots of the weights.
    columns : ndarray of int
        Unknowns whose columns are excited (the others are never excited).
    norms : ndarray (P,)
        Weighted column norms (the scaling ``D⁻¹``).
    U, sv, Vt : ndarray
        SVD of the scaled matrix ``B = A_w D`` restricted to ``columns`` (rank ``rank``).
    rank : int
    condition : float
    n_rows : int
        Rows of positive weight.
    zero_columns : tuple of int
    dependent_groups : tuple of tuple of int
    identifiable : ndarray (P,) of bool
        Unknowns that are excited and have no component in the null space.
    cov_factor : ndarray (P, P)
        ``D V_r Σ_r⁻² V_rᵀ D`` (zero rows/columns for columns never excited): the covariance
        of the estimates per unit residual variance, the pseudo-inverse of ``A_wᵀ A_w``.
    """

    sqrt_w: np.ndarray
    columns: np.ndarray
    norms: np.ndarray
    U: np.ndarray
    sv: np.ndarray
    Vt: np.ndarray
    rank: int
    condition: float
    n_rows: int
    zero_columns: tuple[int, ...]
    dependent_groups: tuple[tuple[int, ...], ...]
    identifiable: np.ndarray
    cov_factor: np.ndarray

    @property
    def dof(self) -> int:
        """Rows of positive weight minus the rank."""
        return self.n_rows - self.rank

    @property
    def hat_diagonal(self) -> np.ndarray:
        """Leverages (S·m,): the diagonal of the hat matrix ``U_r U_rᵀ`` of the weighted rows."""
        return np.sum(self.U[:, : self.rank] ** 2, axis=1)

    def solve(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Least-squares coefficients (..., P) and weighted residual sums of squares (...) for
        observations ``y`` of shape (..., S, m) (any leading batch dimensions)."""
        y = np.asarray(y, dtype=float)
        lead = y.shape[:-2]
        yw = (y * self.sqrt_w).reshape(lead + (-1,))
        r = self.rank
        coef = np.zeros(lead + (len(self.norms),))
        if r == 0:
            return coef, np.sum(yw**2, axis=-1)
        proj = yw @ self.U[:, :r]  # (..., r)
        x = (proj / self.sv[:r]) @ self.Vt[:r]  # scaled coefficients of the live columns
        coef[..., self.columns] = x / self.norms[self.columns]
        rss = np.sum((yw - proj @ self.U[:, :r].T) ** 2, axis=-1)
        return coef, rss


def decompose(A: np.ndarray, sqrt_w: np.ndarray) -> WeightedDesign:
    """The :class:`WeightedDesign` of blocks ``A`` (S, m, P) with square-root weights
    ``sqrt_w`` (S, m) (see the module docstring)."""
    S, m, P = A.shape
    sqrt_w = np.asarray(sqrt_w, dtype=float)
    Aw = (A * sqrt_w[:, :, None]).reshape(S * m, P)
    n_rows = int(np.count_nonzero(sqrt_w))
    norms = np.linalg.norm(Aw, axis=0)
    top = float(norms.max(initial=0.0))
    live = norms > ZERO_RTOL * top if top > 0 else np.zeros(P, dtype=bool)
    zero = tuple(int(i) for i in np.flatnonzero(~live))
    cols = np.flatnonzero(live)
    cov = np.zeros((P, P))
    if not np.any(live):
        return WeightedDesign(sqrt_w, cols, norms, np.zeros((S * m, 0)), np.zeros(0),
                              np.zeros((0, 0)), 0, np.inf, n_rows, zero, (),
                              np.zeros(P, dtype=bool), cov)
    B = Aw[:, cols] / norms[cols]
    U, sv, Vt = np.linalg.svd(B, full_matrices=False)
    r = int(np.sum(sv > RANK_RTOL * sv[0]))
    condition = float(sv[0] / sv[-1]) if r == len(cols) and not zero else np.inf
    null = Vt[r:].T
    involved = np.linalg.norm(null, axis=1) > NULL_TOL if null.size else np.zeros(len(cols), bool)
    groups = tuple(tuple(int(cols[i]) for i in g) for g in _groups(null, involved))
    live_cov = (Vt[:r].T / sv[:r] ** 2) @ Vt[:r] / np.outer(norms[cols], norms[cols])
    cov[np.ix_(cols, cols)] = 0.5 * (live_cov + live_cov.T)
    identifiable = np.zeros(P, dtype=bool)
    identifiable[cols[~involved]] = True
    return WeightedDesign(sqrt_w, cols, norms, U, sv, Vt, r, condition, n_rows, zero, groups,
                          identifiable, cov)


def solve_weighted(A: np.ndarray, y: np.ndarray, sqrt_w: np.ndarray) -> LinearFit:
    """Solve the weighted least-squares problem of the module docstring.

    Parameters
    ----------
    A : ndarray (S, m, P)
    y : ndarray (S, m)
    sqrt_w : ndarray (S, m)
        Square roots of the weights (non-negative).
    """
    P = A.shape[2]
    d = decompose(A, sqrt_w)
    estimate = np.full(P, np.nan)
    cov = np.full((P, P), np.nan)
    coef, rss = d.solve(y)
    dof = d.dof
    sigma2 = float(rss) / dof if dof > 0 and d.rank > 0 else np.nan
    ok = np.flatnonzero(d.identifiable)
    estimate[ok] = coef[ok]
    cov[np.ix_(ok, ok)] = sigma2 * d.cov_factor[np.ix_(ok, ok)]
    residuals = y - np.einsum("smp,p->sm", A, coef)
    return LinearFit(estimate, cov, coef, d.rank, d.condition, dof, sigma2, d.zero_columns,
                     d.dependent_groups, residuals)
