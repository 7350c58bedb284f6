r"""A checked factorisation of the reduced stiffness, reused across load cases.

The singularity test works on the matrix scaled symmetrically to a unit diagonal,
:math:`\tilde K = D K D` with :math:`D = \mathrm{diag}(K)^{-1/2}`, which makes it independent of
units (N/m beside N·m/rad); the factorisations themselves need no scaling (no pivoting).
Back-ends are in :mod:`.backends`, orderings in :mod:`.ordering`.

Every factorisation is checked for a mechanism at once (see :func:`check_regular`), and every
solve for finiteness, its relative residual :math:`\|Kx - f\| / \|f\|` (reported) and its
backward error :math:`\|Kx - f\| / (\|K\|\|x\| + \|f\|)` (tested).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .backends import BACKENDS, NumericallySingular, available_backends, choose_backend, make_factor
from .ordering import fill_reducing_order

__all__ = ["Factorization", "available_backends", "BACKENDS", "NumericallySingular"]

#: A solution of the scaled system larger than this times its right-hand side triggers the
#: Rayleigh-quotient test of :func:`check_regular`.
SUSPECT_GROWTH = 1e8
#: Softest scaled stiffness (Rayleigh quotient, unit diagonal) below which a structure counts as
#: a mechanism: round-off level is ~1e-16; 1e-14 still accepts a cantilever of 2,000 elements.
RAYLEIGH_LIMIT = 1e-14
#: Largest normwise backward error ‖Kx − f‖∞ / (‖K‖∞‖x‖∞ + ‖f‖∞) accepted after one step of
#: iterative refinement (a backward-stable solve gives ~1e-16). The relative residual
#: ‖Kx − f‖/‖f‖ is reported, but it is no test: for a finely meshed beam its round-off floor
#: is ε‖K‖‖x‖/‖f‖, 1e-5 for a cantilever of 1,000 elements.
BACKWARD_ERROR_LIMIT = 1e-10
#: Backward error above which one step of iterative refinement is made.
REFINE_ABOVE = 1e-15


def check_regular(solve, apply, n: int, rng_seed: int = 20160101) -> None:
    r"""Raise :class:`NumericallySingular` if the unit-diagonal matrix behind ``solve`` is
    singular to working precision.

    One solve for a fixed pseudo-random ``b``: a regular matrix keeps ``‖x‖/‖b‖`` moderate. If
    it exceeds :data:`SUSPECT_GROWTH`, two steps of inverse iteration give the softest mode
    ``z`` and its Rayleigh quotient :math:`\rho = z^T \tilde K z` is computed with a direct
    product (not with the factors, whose round-off hides a mechanism). A mechanism has
    :math:`\rho` at round-off level (~1e-16); a legitimately soft structure (a cantilever
    meshed in 1,000 elements: 5e-13) stays above :data:`RAYLEIGH_LIMIT`.

    Parameters
    ----------
    solve : callable
        ``b -> K̃⁻¹ b`` with the factors, for the scaled stiffness ``K̃ = D K D``.
    apply : callable
        ``z -> K̃ z`` by a direct sparse product.
    n : int
        Number of unknowns.
    rng_seed : int
        Seed of the right-hand side (deterministic).
    """
    b = np.random.default_rng(rng_seed).standard_normal(n)
    x = solve(b)
    if not np.all(np.isfinite(x)):
        raise NumericallySingular("non-finite solution")
    growth = np.linalg.norm(x) / np.linalg.norm(b)
    if growth <= SUSPECT_GROWTH:
        return
    z = x / np.linalg.norm(x)
    for _ in range(2):
        z = solve(z)
        if not np.all(np.isfinite(z)):
            raise NumericallySingular("non-finite solution")
        z /= np.linalg.norm(z)
    rho = float(z @ apply(z))
    if rho < RAYLEIGH_LIMIT:
        raise NumericallySingular(
            f"softest scaled stiffness {rho:.2g} below {RAYLEIGH_LIMIT:g}, solution growth"
            f" {growth:.3g}"
        )


def _inf_norm_from_lower(low: sp.csc_matrix) -> float:
    """``‖K‖∞`` (largest absolute row sum) of ``K = L + Lᵀ − diag`` from its lower triangle
    ``L`` (CSC): row sums of ``|L|`` plus its column sums, the diagonal counted once."""
    n = low.shape[0]
    a = np.abs(low.data)
    cols = np.repeat(np.arange(n), np.diff(low.indptr))
    rows = np.bincount(low.indices, weights=a, minlength=n)
    colsum = np.bincount(cols, weights=a, minlength=n)
    diag = np.bincount(cols, weights=np.where(low.indices == cols, a, 0.0), minlength=n)
    return float(np.max(rows + colsum - diag, initial=0.0))


class Factorization:
    r"""A checked factorisation of a symmetric positive definite stiffness matrix.

    Parameters
    ----------
    K : scipy.sparse matrix, (n, n)
        Reduced stiffness [N/m, N/rad, N·m/rad], symmetric.
    backend : {"auto", "cholmod", "pardiso", "band", "splu", "dense"}
    ordered : bool
        True when ``K`` is already in a fill-reducing order (see :func:`fill_reducing_order`);
        otherwise it is ordered here on the graph of its unknowns.
    lower : bool
        True when ``K`` holds only its lower triangle (with the diagonal).
    band : (n_bands, n) array, optional
        For the band back-end: the lower triangle of ``K`` (ordered, ``lower``) already in
        LAPACK band storage, Fortran order; it is factorised in place.

    Raises
    ------
    NumericallySingular
        (internal) when ``K`` has a zero diagonal entry, the factorisation fails or the
        singularity check trips; the caller turns it into :class:`SingularStructure`.
    """

    def __init__(
        self,
        K: sp.spmatrix,
        *,
        backend: str = "auto",
        ordered: bool = False,
        lower: bool = False,
        band: np.ndarray | None = None,
    ):
        K = K if isinstance(K, sp.csc_matrix) else sp.csc_matrix(K)
        n = K.shape[0]
        self.n = n
        self.backend = choose_backend(backend, n)
        diag = K.diagonal()
        if np.flatnonzero(~(diag > 0)).size:
            raise NumericallySingular("zero diagonal")
        self.root_diag = np.sqrt(diag)
        self.perm = None
        if not ordered:  # order on the graph of the matrix itself (one "node" per unknown)
            full = (K + K.T - sp.diags(diag)) if lower else K
            coo = sp.triu(full, k=1).tocoo()
            edges = np.column_stack([coo.row, coo.col])
            self.perm = fill_reducing_order(n, edges, np.arange(n), self.backend)
            K = full[self.perm][:, self.perm]
            lower = False
        self.lower = sp.tril(K, format="csc") if not lower else K
        self.norm = _inf_norm_from_lower(self.lower)  # ‖K‖∞
        self._diag = self.lower.diagonal()
        self._impl = make_factor(self.backend, self.lower, band if self.perm is None else None)
        check_regular(self._solve_unit_diagonal, self._apply_unit_diagonal, n)

    def matvec(self, x: np.ndarray) -> np.ndarray:
        """``K x`` (in the factorisation order) from the stored lower triangle."""
        d = self._diag
        dx = d * x if x.ndim == 1 else d[:, None] * x
        return self.lower @ x + self.lower.T @ x - dx

    def _solve(self, b: np.ndarray) -> np.ndarray:
        if self.perm is None:
            return self._impl.solve(b)
        y = np.empty_like(b)
        y[self.perm] = self._impl.solve(np.ascontiguousarray(b[self.perm]))
        return y

    def _apply(self, x: np.ndarray) -> np.ndarray:
        if self.perm is None:
            return self.matvec(x)
        y = np.empty_like(x)
        y[self.perm] = self.matvec(np.ascontiguousarray(x[self.perm]))
        return y

    def _solve_unit_diagonal(self, b: np.ndarray) -> np.ndarray:
        """Solve with the symmetrically scaled matrix ``D K D``, ``D = diag(K)^{-1/2}``."""
        s = self.root_diag if b.ndim == 1 else self.root_diag[:, None]
        return s * self._solve(s * b)

    def _apply_unit_diagonal(self, z: np.ndarray) -> np.ndarray:
        """Direct product with the scaled matrix, ``D K D z``."""
        return self._apply(z / self.root_diag) / self.root_diag

    def solve(self, f: np.ndarray) -> tuple[np.ndarray, float]:
        r"""Solve :math:`K x = f` for one or several right-hand sides.

        Parameters
        ----------
        f : (n,) or (n, k) array
            Loads [N, N·m] on the reduced DOFs.

        Returns
        -------
        x : array like ``f``
            Displacements [m, rad].
        residual : float
            Largest relative residual :math:`\|Kx - f\|/\|f\|` over the columns (0 for f = 0).

        Raises
        ------
        NumericallySingular
            Non-finite result or a backward error above :data:`BACKWARD_ERROR_LIMIT`.
        """
        f = np.asarray(f, dtype=float)
        x = self._solve(f)
        res, eta = self._residuals(x, f)
        if eta > REFINE_ABOVE:  # one step of iterative refinement
            x = x + self._solve(f - self._apply(x))
            res, eta = self._residuals(x, f)
        if not np.all(np.isfinite(x)):
            raise NumericallySingular("non-finite solution")
        if eta > BACKWARD_ERROR_LIMIT:
            raise NumericallySingular(
                f"relative residual {res:.3g} (backward error {eta:.3g}) after refinement"
            )
        return x, res

    def _residuals(self, x: np.ndarray, f: np.ndarray) -> tuple[float, float]:
        """Relative residual ``‖r‖/‖f‖`` and backward error ``‖r‖/(‖K‖‖x‖ + ‖f‖)`` (∞-norms
        per column, the largest over columns)."""
        r = self._apply(x) - f
        rn = np.abs(r).max(axis=0) if r.size else np.zeros(r.shape[1:])
        if not np.all(np.isfinite(rn)) or not np.all(np.isfinite(x)):
            return np.inf, np.inf
        fn = np.abs(f).max(axis=0) if f.size else np.zeros(f.shape[1:])
        xn = np.abs(x).max(axis=0) if x.size else np.zeros(x.shape[1:])
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = np.where(fn > 0, rn / np.where(fn > 0, fn, 1.0), 0.0)
            scale = self.norm * xn + fn
            eta = np.where(scale > 0, rn / np.where(scale > 0, scale, 1.0), 0.0)
        return float(np.max(rel, initial=0.0)), float(np.max(eta, initial=0.0))
