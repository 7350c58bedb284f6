r"""Stiffness indices of a Cartesian compliance, on plain arrays (batched over leading axes).

Translational and rotational quantities are kept apart: eigenvalues of the mixed-unit 6x6
matrix depend on the choice of length unit and are never reported as physical values.

Translational stiffness under a pure force
    A force ``f`` with no moment moves the frame's origin by :math:`\delta p = C_{tt} f`, so
    the translational stiffness a designer feels is :math:`K_f = C_{tt}^{-1}` [N/m] — *not* the
    :math:`K_{tt}` block of :math:`K = C^{-1}`, which assumes the rotations are blocked.
    Likewise the rotational stiffness under a pure moment is :math:`C_{rr}^{-1}` [N·m/rad].
Compliance ellipsoid
    :math:`\{C_{tt} f : \|f\| = 1\}`: principal axes along the eigenvectors of :math:`C_{tt}`
    with semi-axes equal to its eigenvalues [m/N] — the displacement under a unit force in each
    principal direction. The stiffness ellipsoid :math:`\{K_f \delta p : \|\delta p\| = 1\}` has
    semi-axes :math:`1/\lambda_i` [N/m].
Directional stiffness
    :math:`k(u) = 1 / (u^T C_{tt} u)` [N/m]: the force along unit ``u`` per unit displacement
    along ``u`` when the force acts along ``u``.

Rigid directions (rank deficiency)
    A direction that no compliance reaches (a planar arm normal to its plane, a rigid joint,
    the stretched arm along itself) is *infinitely stiff*, not zero: its eigenvalue of
    :math:`C_{tt}` (or :math:`C_{rr}`) is 0. An eigenvalue at or below :data:`RIGID_RTOL`
    times the block's largest counts as exactly 0 — rounding of the compliance is of order
    :math:`10^{-16}\lambda_{max}`, so what lies below that cut is noise or cannot be told
    from it (it would read as ~1e28 N/m) — and every index follows from it:

    ===================  ============================================================
    ``k_min``            :math:`1/\lambda_{max}`: the softest direction, finite as long
                         as any direction is compliant (``inf`` only if all are rigid)
    ``k_max``            :math:`1/\lambda_{min}`; ``inf`` when a direction is rigid
    ``k_mean``           :math:`3/\mathrm{tr}\,C_{tt}`, the harmonic mean of the three
                         principal stiffnesses (a rigid one adds :math:`1/k = 0`)
    ``condition``        ``k_max / k_min``; ``inf`` when a direction is rigid (the ratio
                         over the whole space; the compliant directions alone are read
                         from :func:`principal_compliance`)
    ``compliance_max``   :math:`\lambda_{max}` [m/N] (0 when all are rigid)
    ``kr_*``             the same for :math:`C_{rr}` [N·m/rad]
    directional          ``inf`` where :math:`u^T C_{tt} u \le` ``RIGID_RTOL``
                         :math:`\lambda_{max}`
    ellipsoids           compliance: semi-axis 0 along a rigid direction (a flat
                         ellipsoid); stiffness: unbounded, so it raises
                         :class:`~stiffkit.errors.SingularStiffness`, as do
                         :func:`force_stiffness` and :func:`moment_stiffness`
    ===================  ============================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import payload_mass
from .errors import InputError, SingularStiffness

__all__ = [
    "translational_compliance",
    "rotational_compliance",
    "force_stiffness",
    "moment_stiffness",
    "directional_stiffness",
    "principal_compliance",
    "Ellipsoid",
    "compliance_ellipsoid",
    "scalar_indices",
    "payload_deflection",
    "INDEX_UNITS",
    "RIGID_RTOL",
]

#: An eigenvalue of a 3x3 compliance block at or below this fraction of the block's largest is a
#: rigid direction (compliance 0, stiffness inf); see the module docstring.
RIGID_RTOL = 1e-12

#: Units of the scalar indices of :func:`scalar_indices`.
INDEX_UNITS = {
    "k_min": "N/m", "k_max": "N/m", "k_mean": "N/m", "condition": "1",
    "kr_min": "N·m/rad", "kr_max": "N·m/rad", "kr_mean": "N·m/rad", "condition_rot": "1",
    "compliance_max": "m/N", "compliance_rot_max": "rad/(N·m)",
}


def _as_compliance(C) -> np.ndarray:
    C = np.asarray(C, dtype=float)
    if C.shape[-2:] != (6, 6):
        raise InputError(f"a compliance must be (..., 6, 6), got shape {C.shape}")
    return C


def translational_compliance(C) -> np.ndarray:
    """``C_tt`` (..., 3, 3) [m/N]."""
    return _as_compliance(C)[..., :3, :3]


def rotational_compliance(C) -> np.ndarray:
    """``C_rr`` (..., 3, 3) [rad/(N·m)]."""
    return _as_compliance(C)[..., 3:, 3:]


def _inverse_spd(M: np.ndarray, what: str, unit: str) -> np.ndarray:
    eig = np.linalg.eigvalsh(M)
    top = eig[..., -1:]
    bad = ~(eig[..., 0] > RIGID_RTOL * np.maximum(top[..., 0], np.finfo(float).tiny))
    if np.any(bad):
        raise SingularStiffness(
            f"{what} does not exist: the {unit} compliance block is singular at "
            f"{int(np.sum(bad))} sample(s) (a rigid direction, infinitely stiff); use the "
            "compliance block or the scalar indices (k_max = inf there) instead"
        )
    K = np.linalg.inv(M)
    return 0.5 * (K + np.swapaxes(K, -1, -2))


def force_stiffness(C) -> np.ndarray:
    """Translational stiffness under a pure force, ``C_tt⁻¹`` (..., 3, 3) [N/m]."""
    return _inverse_spd(translational_compliance(C), "the force stiffness C_tt⁻¹",
                        "translational")


def moment_stiffness(C) -> np.ndarray:
    """Rotational stiffness under a pure moment, ``C_rr⁻¹`` (..., 3, 3) [N·m/rad]."""
    return _inverse_spd(rotational_compliance(C), "the moment stiffness C_rr⁻¹", "rotational")


def directional_stiffness(C, direction) -> np.ndarray:
    """``1 / (uᵀ C_tt u)`` [N/m] along ``direction`` (normalised), shape (...); ``inf`` along a
    rigid direction, where ``uᵀ C_tt u <= RIGID_RTOL · λ_max(C_tt)`` (module docstring)."""
    u = np.asarray(direction, dtype=float)
    n = np.linalg.norm(u)
    if u.shape != (3,) or not np.isfinite(n) or n == 0:
        raise InputError(f"direction must be 3 finite numbers, not all zero; got {direction!r}")
    u = u / n
    M = translational_compliance(C)
    c = np.einsum("i,...ij,j->...", u, M, u)
    top = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, -1, -2)))[..., -1]
    ok = c > RIGID_RTOL * np.maximum(top, 0.0)
    with np.errstate(divide="ignore"):
        return np.where(ok, 1.0 / np.where(ok, c, 1.0), np.inf)


def principal_compliance(C, block: str = "translation") -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) [m/N or rad/(N·m)] and unit eigenvectors (columns) of a block.

    ``block`` is ``"translation"`` (C_tt) or ``"rotation"`` (C_rr). Eigenvalues at or below
    :data:`RIGID_RTOL` times the largest are returned as exactly 0 (rigid directions).
    """
    if block not in ("translation", "rotation"):
        raise InputError(f"block must be 'translation' or 'rotation', got {block!r}")
    M = translational_compliance(C) if block == "translation" else rotational_compliance(C)
    vals, vecs = np.linalg.eigh(0.5 * (M + np.swapaxes(M, -1, -2)))
    return _rigid_to_zero(vals), vecs


def _rigid_to_zero(vals: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues (..., 3) with the rigid ones (<= RIGID_RTOL · largest) set to 0."""
    vals = np.clip(vals, 0.0, None)
    return np.where(vals > RIGID_RTOL * vals[..., -1:], vals, 0.0)


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid ``{center + R diag(radii) s : |s| = 1}``.

    Attributes
    ----------
    center : ndarray (3,)
        [m], in the frame the compliance is expressed in.
    radii : ndarray (3,)
        Semi-axes in the units of ``unit`` (ascending).
    rotation : ndarray (3, 3)
        Columns: the principal directions (right-handed).
    unit : str
        ``m/N``, ``N/m``, ``rad/(N·m)`` or ``N·m/rad``.
    kind : str
        ``compliance`` or ``stiffness``, ``translation`` or ``rotation``.
    """

    center: np.ndarray
    radii: np.ndarray
    rotation: np.ndarray
    unit: str
    kind: str

    def scaled(self, scale: float) -> np.ndarray:
        """Semi-axes [m] drawn at ``scale`` metres per unit of ``unit``."""
        return self.radii * float(scale)


def compliance_ellipsoid(C, *, block: str = "translation", stiffness: bool = False,
                         center=(0.0, 0.0, 0.0)) -> Ellipsoid:
    """The compliance (or stiffness) ellipsoid of one 6x6 compliance (see module docstring)."""
    C = _as_compliance(C)
    if C.ndim != 2:
        raise InputError("compliance_ellipsoid takes one 6x6 compliance")
    vals, vecs = principal_compliance(C, block)
    if stiffness:
        if not vals[0] > 0:
            raise SingularStiffness(f"the {block} stiffness ellipsoid is unbounded: the "
                                    f"{block} compliance block is singular (a rigid, "
                                    "infinitely stiff direction); draw the compliance ellipsoid")
        radii = (1.0 / vals)[::-1]
        vecs = vecs[:, ::-1]
        unit = "N/m" if block == "translation" else "N·m/rad"
    else:
        radii = vals
        unit = "m/N" if block == "translation" else "rad/(N·m)"
    vecs = np.array(vecs)
    if np.linalg.det(vecs) < 0:  # keep a proper rotation
        vecs[:, 0] *= -1
    arrays = [np.array(center, dtype=float), np.array(radii), np.array(vecs)]
    for a in arrays:
        a.setflags(write=False)
    return Ellipsoid(arrays[0], arrays[1], arrays[2], unit,
                     f"{'stiffness' if stiffness else 'compliance'} {block}")


def _sym3_eigvals(M: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues of symmetric 3x3 matrices (..., 3, 3), batched.

    Closed form (Smith 1961, trigonometric solution of the characteristic cubic), exact to
    about ``eps · λ_max`` in absolute terms; samples whose smallest eigenvalue is below
    ``1e-4 · λ_max``, and samples with nearly repeated eigenvalues (where the closed form loses
    digits), are recomputed with LAPACK's ``eigvalsh``: every eigenvalue within 1e-9 relative
    (tests/test_indices.py).
    """
    M = np.asarray(M, dtype=float)
    lead = M.shape[:-2]
    flat = M.reshape(-1, 9)
    vals = _sym3_eigvals_rows(np.ascontiguousarray(flat[:, _SYM3_ENTRIES].T), flat)
    return vals.reshape(lead + (3,))


#: Entries (row-major index into a 3x3) of a00, a11, a22, a01, a10, a02, a20, a12, a21.
_SYM3_ENTRIES = np.array([0, 4, 8, 1, 3, 2, 6, 5, 7])


def _sym3_eigvals_rows(E: np.ndarray, flat: np.ndarray) -> np.ndarray:
    """Eigenvalues (m, 3) from the entries ``E`` (9, m) in :data:`_SYM3_ENTRIES` order.

    ``flat`` (m, 9) is the same matrices, row-major, for the LAPACK fallback. Working on
    contiguous rows keeps every step a plain vector operation.
    """
    a00, a11, a22 = E[0], E[1], E[2]
    a01 = 0.5 * (E[3] + E[4])
    a02 = 0.5 * (E[5] + E[6])
    a12 = 0.5 * (E[7] + E[8])
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0
    p = np.sqrt(p2)
    safe = np.where(p > 0, p, 1.0)
    det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)
           + a02 * (a01 * a12 - b11 * a02))
    r = np.clip(0.5 * det / safe**3, -1.0, 1.0)
    phi = np.arccos(r) / 3.0
    hi = q + 2.0 * p * np.cos(phi)
    lo = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    mid = 3.0 * q - hi - lo
    vals = np.stack([lo, mid, hi], axis=-1)
    scale = np.maximum(np.maximum(np.abs(lo), np.abs(mid)), np.abs(hi))
    # the cubic's closed form loses digits for a small eigenvalue (absolute error ~eps·λ_max)
    # and for nearly repeated ones (arccos near ±1): those samples go to LAPACK
    redo = ~((np.abs(lo) > 1e-4 * scale) & (np.abs(r) < 1.0 - 1e-6))
    if np.any(redo):
        m = flat[redo].reshape(-1, 3, 3)
        vals[redo] = np.linalg.eigvalsh(0.5 * (m + np.swapaxes(m, -1, -2)))
    return vals


#: Row-major indices into a 6x6 of the translational (top-left) and rotational (bottom-right)
#: 3x3 blocks.
_BLOCKS = np.array([[6 * i + j for i in range(3) for j in range(3)],
                    [6 * (i + 3) + (j + 3) for i in range(3) for j in range(3)]])


def scalar_indices(C) -> dict[str, np.ndarray]:
    """Scalar indices (batched) from the blocks' eigenvalues; units in :data:`INDEX_UNITS`.

    ``k_min``/``k_max``/``k_mean``: extreme and mean translational stiffness under a pure force
    (``1/λ`` of C_tt; ``k_mean`` is 3 / tr(C_tt), the harmonic mean); ``condition``:
    ``k_max / k_min``; ``kr_*``: the same for rotations under a pure moment;
    ``compliance_max``: the largest displacement per unit force [m/N].
    A rigid direction (an eigenvalue at or below :data:`RIGID_RTOL` times the block's largest)
    is infinitely stiff: ``k_max = inf`` and ``condition = inf``, while ``k_min`` stays the
    finite softest stiffness (module docstring; no error, so maps keep going).
    """
    C = _as_compliance(C)
    lead = C.shape[:-2]
    flat = C.reshape(-1, 36)
    m = len(flat)
    # both 3x3 blocks of every sample side by side: one pass of the closed form over 2m
    blocks = flat[:, _BLOCKS.ravel()].reshape(m, 2, 9)  # (m, block, entry)
    E = np.ascontiguousarray(blocks[:, :, _SYM3_ENTRIES].transpose(2, 1, 0)).reshape(9, 2 * m)
    vals = _sym3_eigvals_rows(E, blocks.transpose(1, 0, 2).reshape(2 * m, 9))
    vals = _rigid_to_zero(vals).reshape(2, m, 3)
    out = {}
    for b, (prefix, cname) in enumerate((("k", "compliance_max"), ("kr", "compliance_rot_max"))):
        v = vals[b]
        top = v[:, 2]
        low = v[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            kmin = np.where(top > 0, 1.0 / np.where(top > 0, top, 1.0), np.inf)
            ok = low > 0  # no rigid direction
            kmax = np.where(ok, 1.0 / np.where(ok, low, 1.0), np.inf)
            tr = (v[:, 0] + v[:, 1]) + v[:, 2]
            kmean = np.where(tr > 0, 3.0 / np.where(tr > 0, tr, 1.0), np.inf)
        out[f"{prefix}_min"] = kmin.reshape(lead)
        out[f"{prefix}_max"] = kmax.reshape(lead)
        out[f"{prefix}_mean"] = kmean.reshape(lead)
        out["condition" if prefix == "k" else "condition_rot"] = np.where(
            ok, kmax / np.where(ok, kmin, 1.0), np.inf).reshape(lead)
        out[cname] = np.ascontiguousarray(top).reshape(lead)
    return out


def payload_deflection(C, payload, *, gravity=(0.0, 0.0, -9.81)) -> np.ndarray:
    """Deflection [m, rad] (..., 6) under a rated payload ``payload`` [kg] at the frame origin,
    its weight ``m g`` along ``gravity`` [m/s²] (world-aligned compliances)."""
    m = payload_mass(payload)
    w = np.zeros(6)
    w[:3] = m * np.asarray(gravity, dtype=float)
    return _as_compliance(C) @ w
