r"""Compliance algebra on plain arrays (no Pinocchio).

The Cartesian compliance of joint springs (Salisbury 1980; Tsai 1999, the "lumped Jacobian"
model of Gonçalves et al. 2016, eq. 8):

.. math:: C = J\,K_\theta^{-1} J^T, \qquad \delta x = C\,w, \qquad w = K\,\delta x,\ K = C^{-1}.

``J`` is (6, n) with rows ``[linear; angular]``; ``K_θ = diag(k)`` with ``k`` in N·m/rad or N/m
and ``inf`` for a rigid joint (compliance 0).

Rank and accuracy of :math:`K = C^{-1}`
    The rank counts the eigenvalues of the length-scaled :math:`C` above :data:`RANK_RTOL`
    times the largest, and :math:`K = C^{-1}` loses about :math:`\varepsilon\,\kappa(C)`
    (relative). Where that condition number exceeds :data:`FACTOR_ABOVE` and the method knows
    a factor :math:`C = A A^T` (``joints``: :math:`A = J K_\theta^{-1/2}`; ``vjm``: its
    columns plus :math:`X_e L_e` with :math:`C_e = L_e L_e^T`), the rank and :math:`K` come
    from the factor instead (:func:`factor_rank`, :func:`stiffness_from_factor`): the
    rank is that of :math:`A` with its angular rows scaled by a length and every column scaled
    to unit length, so it follows the geometry (the conditioning of the Jacobian and of the
    element axes) and not the spread of the stiffnesses — six finite joint springs on a
    well-conditioned Jacobian give rank 6 whether they span a factor 10 or 10¹⁵ — and
    :math:`K` comes from a Householder QR of :math:`A^T` (rows sorted by decreasing norm,
    column pivoting; row-wise backward stable, Cox & Higham 1998, *IMA J. Numer. Anal.*
    18:217), so :math:`K = P R^{-1} R^{-T} P^T` keeps its digits however the stiffnesses
    spread. Without a factor (``msa``, the loaded tangent) :func:`rank_and_error` returns the
    estimate :math:`6\varepsilon\kappa`, and :class:`~stiffkit.errors.StiffnessAccuracyWarning`
    says so when reading :math:`K` if it exceeds :data:`ERROR_WARN`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

__all__ = [
    "inverse_stiffness",
    "joint_cartesian_compliance",
    "compliance_rank",
    "stiffness_from_compliance",
    "joint_factor",
    "psd_factor",
    "factor_rank",
    "rank_and_error",
    "stiffness_from_factor",
    "RANK_RTOL",
    "FACTOR_RANK_RTOL",
    "ERROR_WARN",
    "FACTOR_ABOVE",
]

#: Relative tolerance on the eigenvalues of the length-scaled compliance below which a direction
#: counts as rigid (rank-deficient), where no factor of C is known.
RANK_RTOL = 1e-12
#: Relative tolerance on the singular values of the length-scaled, column-equilibrated factor
#: ``A`` of ``C = A Aᵀ`` below which a direction counts as rigid (the square root of
#: :data:`RANK_RTOL`: the same cut when all stiffnesses are alike).
FACTOR_RANK_RTOL = 1e-6
#: Estimated relative error of ``K`` above which :class:`~stiffkit.errors.StiffnessAccuracyWarning`
#: is issued (fewer than about eight correct digits).
ERROR_WARN = 1e-8
#: Condition number of the length-scaled compliance above which ``K`` is computed from a
#: factor of ``C`` where the method has one (below it ``C⁻¹`` keeps at least nine digits).
FACTOR_ABOVE = 1e6
_EPS = float(np.finfo(float).eps)


def inverse_stiffness(k: np.ndarray) -> np.ndarray:
    """Compliances ``1/k`` [rad/(N·m) or m/N] with ``inf`` → 0 (rigid)."""
    k = np.asarray(k, dtype=float)
    with np.errstate(divide="ignore"):
        c = np.where(np.isinf(k), 0.0, 1.0 / k)
    return c


def joint_cartesian_compliance(J: np.ndarray, c: np.ndarray) -> np.ndarray:
    r"""``C = J diag(c) Jᵀ`` (symmetric by construction).

    Parameters
    ----------
    J : ndarray (6, n) or (..., 6, n)
        Jacobian(s), rows ``[linear; angular]``.
    c : ndarray (n,)
        Joint compliances [rad/(N·m) or m/N].
    """
    Jc = J * c  # scales columns
    C = Jc @ np.swapaxes(J, -1, -2)
    return 0.5 * (C + np.swapaxes(C, -1, -2))


def _scale(length_scale: float) -> np.ndarray:
    return np.array([1.0, 1.0, 1.0, length_scale, length_scale, length_scale])


def compliance_rank(C: np.ndarray, length_scale: float, rtol: float = RANK_RTOL) -> int:
    """Numerical rank of a 6x6 compliance that mixes units.

    The angular rows and columns are multiplied by a characteristic length ``L`` [m] so that
    every entry is in m/N before the eigenvalues are compared: a direction counts when its
    eigenvalue exceeds ``rtol`` times the largest.
    """
    s = _scale(length_scale)
    Cs = C * s[:, None] * s[None, :]
    eig = np.linalg.eigvalsh(0.5 * (Cs + Cs.T))
    top = float(eig[-1])
    if top <= 0.0:
        return 0
    return int(np.sum(eig > rtol * top))


def stiffness_from_compliance(C: np.ndarray) -> np.ndarray:
    """``K = C⁻¹`` for a full-rank compliance (symmetrised); the caller checks the rank."""
    K = np.linalg.solve(C, np.eye(C.shape[-1]))
    return 0.5 * (K + K.T)


def joint_factor(J: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``A = J diag(√c)`` (6, n'), so that ``J diag(c) Jᵀ = A Aᵀ``; rigid joints (``c = 0``)
    are left out [m/√N, rad/√(N·m), ...]."""
    c = np.asarray(c, dtype=float)
    keep = c > 0
    return np.asarray(J, dtype=float)[:, keep] * np.sqrt(c[keep])


def psd_factor(C: np.ndarray) -> np.ndarray:
    """A factor ``L`` (6, r) of a symmetric positive semidefinite element compliance,
    ``C = L Lᵀ``: Cholesky on the rows and columns with a positive diagonal (accurate for
    graded matrices such as a beam's, whose axial and bending terms differ by decades), an
    eigen-decomposition where that is only semidefinite."""
    C = np.asarray(C, dtype=float)
    idx = np.flatnonzero(np.diag(C) > 0)
    L = np.zeros((C.shape[0], idx.size))
    try:
        L[idx] = np.linalg.cholesky(C[np.ix_(idx, idx)])
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh(0.5 * (C + C.T))
        keep = w > RANK_RTOL * max(float(w[-1]), 0.0)
        return V[:, keep] * np.sqrt(w[keep])
    return L


def _equilibrated(A: np.ndarray, length_scale: float) -> np.ndarray:
    """``S A`` with its nonzero columns scaled to unit length (S: angular rows × L)."""
    B = A * _scale(length_scale)[:, None]
    norms = np.linalg.norm(B, axis=0)
    keep = norms > 0
    return B[:, keep] / norms[keep]


def factor_rank(A: np.ndarray, length_scale: float, rtol: float = FACTOR_RANK_RTOL
                ) -> tuple[int, float]:
    """Numerical rank of ``C = A Aᵀ`` from its factor, and the condition number of the
    equilibrated factor (module docstring).

    Parameters
    ----------
    A : ndarray (6, m)
        Factor of the compliance [m/√N, rad/√(N·m)].
    length_scale : float
        Characteristic length [m] multiplying the angular rows.

    Returns
    -------
    rank : int
        Singular values above ``rtol`` times the largest.
    condition : float
        ``σ_max / σ_6`` of the equilibrated factor [-] (``inf`` below rank 6).
    """
    B = _equilibrated(np.asarray(A, dtype=float), length_scale)
    if B.shape[1] == 0:
        return 0, np.inf
    sv = np.linalg.svd(B, compute_uv=False)
    rank = int(np.sum(sv > rtol * sv[0]))
    return rank, float(sv[0] / sv[5]) if rank == 6 else np.inf


def rank_and_error(C: np.ndarray, length_scale: float, factor: np.ndarray | None = None
                   ) -> tuple[int, float, bool]:
    """Rank of ``C``, the estimated relative error of ``K = C⁻¹`` [-] (normwise, angular rows
    and columns scaled by ``length_scale``; ``inf`` below rank 6), and whether ``K`` is to be
    computed from the factor.

    The eigenvalues of the scaled ``C`` decide first (:func:`compliance_rank`, error
    ``6 ε κ(C_s)``). Where ``κ(C_s)`` exceeds :data:`FACTOR_ABOVE` (digits at risk) and a
    ``factor`` (``C = A Aᵀ``) is given, the factor decides instead (:func:`factor_rank`,
    error ``6 ε κ(B)`` of :func:`stiffness_from_factor`). Below that the rank is 6 and
    ``C⁻¹`` keeps at least nine digits.
    """
    s = _scale(length_scale)
    eig = np.linalg.eigvalsh(0.5 * (C + C.T) * s[:, None] * s[None, :])
    top = float(eig[-1])
    rank = int(np.sum(eig > RANK_RTOL * top)) if top > 0 else 0
    condition = top / float(eig[0]) if rank == 6 else np.inf
    if factor is None or condition <= FACTOR_ABOVE:
        return rank, 6.0 * _EPS * condition, False
    rank, condition = factor_rank(factor, length_scale)
    return rank, 6.0 * _EPS * condition, True


def stiffness_from_factor(A: np.ndarray) -> np.ndarray:
    r"""``K = (A Aᵀ)⁻¹`` for a full-rank factor, without forming ``C`` (module docstring).

    Householder QR with column pivoting of ``Aᵀ`` with its rows sorted by decreasing norm,
    ``Aᵀ Π = Q R``, so ``C = Π Rᵀ R Πᵀ`` and ``K = Π R⁻¹ R⁻ᵀ Πᵀ`` (symmetrised).
    """
    At = np.asarray(A, dtype=float).T
    order = np.argsort(-np.linalg.norm(At, axis=1), kind="stable")
    n = At.shape[1]
    # LAPACK directly (dgeqp3, dtrtri): scipy's wrappers cost milliseconds on a 6x6 here
    qr, jpvt, _, _, info = lapack.dgeqp3(np.asfortranarray(At[order]))
    inv, info_inv = lapack.dtrtri(np.triu(qr[:n]))
    if info or info_inv:  # pragma: no cover - the caller checked the rank
        raise np.linalg.LinAlgError("the compliance factor is rank-deficient")
    perm = jpvt - 1
    K = np.empty((n, n))
    K[np.ix_(perm, perm)] = inv @ inv.T
    return 0.5 * (K + K.T)
