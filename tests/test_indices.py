"""Stiffness indices against hand-computed ellipsoids for diagonal and rotated compliances."""

from __future__ import annotations

import numpy as np
import pytest

import stiffkit
from stiffkit import indices


def rotation(axis, angle):
    """Rodrigues' formula (independent of the code under test)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def compliance(ct, cr, R=None):
    R = np.eye(3) if R is None else R
    C = np.zeros((6, 6))
    C[:3, :3] = R @ np.diag(ct) @ R.T
    C[3:, 3:] = R @ np.diag(cr) @ R.T
    return C


def test_diagonal_ellipsoid_and_indices():
    C = compliance([1e-6, 4e-6, 2e-6], [1e-4, 3e-4, 2e-4])
    e = indices.compliance_ellipsoid(C)
    np.testing.assert_allclose(e.radii, [1e-6, 2e-6, 4e-6], rtol=1e-14)
    np.testing.assert_allclose(np.abs(e.rotation), np.eye(3)[:, [0, 2, 1]], atol=1e-14)
    assert e.unit == "m/N" and np.linalg.det(e.rotation) > 0
    s = indices.scalar_indices(C)
    np.testing.assert_allclose([s["k_min"], s["k_max"], s["condition"]], [2.5e5, 1e6, 4.0])
    np.testing.assert_allclose(s["k_mean"], 3 / 7e-6)
    np.testing.assert_allclose([s["kr_min"], s["kr_max"]], [1 / 3e-4, 1e4])
    np.testing.assert_allclose(indices.directional_stiffness(C, [0, 1, 0]), 2.5e5)
    st = indices.compliance_ellipsoid(C, stiffness=True)
    np.testing.assert_allclose(st.radii, [2.5e5, 5e5, 1e6])  # ascending
    assert st.unit == "N/m" and np.linalg.det(st.rotation) > 0


def test_rotated_ellipsoid():
    """Axes of a rotated compliance are the rotated coordinate axes; lengths unchanged."""
    R = rotation([1, 2, 3], 0.7)
    C = compliance([1e-6, 4e-6, 2e-6], [1, 1, 1], R)
    e = indices.compliance_ellipsoid(C, center=[0.1, 0.2, 0.3])
    np.testing.assert_allclose(e.radii, [1e-6, 2e-6, 4e-6], rtol=1e-12)
    for k, col in enumerate([0, 2, 1]):
        np.testing.assert_allclose(abs(e.rotation[:, k] @ R[:, col]), 1.0, rtol=1e-12)
    np.testing.assert_allclose(e.scaled(1e5), [0.1, 0.2, 0.4], rtol=1e-12)
    # ellipsoid points C f for unit f lie on it: |diag(1/r) Rᵀ (C f)| = 1
    f = np.array([0.3, -0.4, 0.5])
    f /= np.linalg.norm(f)
    x = e.rotation.T @ (C[:3, :3] @ f) / e.radii
    assert np.linalg.norm(x) <= 1 + 1e-12


def test_force_stiffness_is_not_the_ktt_block(ur5):
    """Under a pure force the tip's translational stiffness is C_tt⁻¹, softer than K_tt."""
    r = stiffkit.cartesian_stiffness(ur5, [0.2, -1.1, 1.4, -1.7, -1.4, 0.3], method="vjm")
    Kf = indices.force_stiffness(r.compliance)
    np.testing.assert_allclose(Kf @ r.compliance[:3, :3], np.eye(3), atol=1e-10)
    # K_tt - K_f is positive semidefinite (Schur complement) and here clearly nonzero
    gap = np.linalg.eigvalsh(r.stiffness[:3, :3] - Kf)
    assert gap.min() > -1e-6 * gap.max() and gap.max() > 1e-3 * np.abs(Kf).max()


def _planar_2r_eigenvalues(q1, q2, L=0.3, k=1000.0):
    """Closed form of the planar 2R arm's in-plane C_tt (joints only, equal springs k [N·m/rad],
    links L [m]): C = (1/k)(j1 j1ᵀ + j2 j2ᵀ) with j_i = ẑ × (tip − joint_i), so
    tr C = (|p|² + L²)/k with |p|² = 2L²(1 + cos q2), det C = (L² sin q2)²/k² (the 2D cross
    product j1 × j2 = L² sin q2); λ± = (tr ± √(tr² − 4 det))/2 [m/N]. The third, along z, is 0
    (the joints hold the arm rigidly out of its plane)."""
    tr = (2 * L**2 * (1 + np.cos(q2)) + L**2) / k
    det = (L**2 * np.sin(q2)) ** 2 / k**2
    root = np.sqrt(tr**2 - 4 * det)
    return (tr - root) / 2, (tr + root) / 2


def test_planar_2r_rank_deficient_indices_closed_form(planar):
    """Issue 14, item 3: at rank deficiency a rigid direction is infinitely stiff, not zero.
    Planar 2R (joints only) at q = (0.3, 1.2): eig(C_tt) = (0, 2.25e-5, 3.13e-4) m/N from the
    closed form, so k_min = 1/λ+ ≈ 3.2e3 N/m (it was 0), k_max = inf, condition = inf,
    k_mean = 3 / tr; about the joint axes the rotational block is (0, 0, 2/k): kr_min =
    k/2 = 500 N·m/rad, kr_max = inf; stiffness along z is inf, along the in-plane principal
    directions 1/λ±; the compliance ellipsoid is flat (radius 0 along z). Also batched over
    a grid of poses."""
    q = np.array([0.3, 1.2])
    C = stiffkit.cartesian_stiffness(planar, q).compliance
    lo, hi = _planar_2r_eigenvalues(*q)
    np.testing.assert_allclose([lo, hi], [2.25e-5, 3.13e-4], rtol=2e-3)  # the numbers
    vals, vecs = indices.principal_compliance(C)
    assert vals[0] == 0.0
    np.testing.assert_allclose(vals[1:], [lo, hi], rtol=1e-12)
    s = indices.scalar_indices(C)
    np.testing.assert_allclose(s["k_min"], 1 / hi, rtol=1e-12)
    np.testing.assert_allclose(s["k_min"], 3197.7, rtol=1e-4)
    np.testing.assert_allclose(s["k_mean"], 3 / (lo + hi), rtol=1e-12)
    np.testing.assert_allclose(s["compliance_max"], hi, rtol=1e-12)
    assert np.isinf(s["k_max"]) and np.isinf(s["condition"])
    np.testing.assert_allclose([s["kr_min"], s["kr_mean"]], [500.0, 1500.0], rtol=1e-12)
    assert np.isinf(s["kr_max"]) and np.isinf(s["condition_rot"])
    assert np.isinf(indices.directional_stiffness(C, [0, 0, 1]))
    for v, u in zip(vals[1:], vecs[:, 1:].T, strict=True):
        np.testing.assert_allclose(indices.directional_stiffness(C, u), 1 / v, rtol=1e-12)
    e = indices.compliance_ellipsoid(C)
    assert e.radii[0] == 0.0 and abs(e.rotation[2, 0]) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(stiffkit.SingularStiffness, match="rigid"):
        indices.compliance_ellipsoid(C, stiffness=True)
    # batched over a grid of poses (away from the stretched q2 = 0, where λ- = 0 too)
    q1, q2 = np.meshgrid(np.linspace(-3, 3, 7), np.linspace(0.2, 2.9, 6))
    Cs = np.stack([stiffkit.cartesian_stiffness(planar, [a, b]).compliance
                   for a, b in zip(q1.ravel(), q2.ravel(), strict=True)])
    s = indices.scalar_indices(Cs)
    lo, hi = _planar_2r_eigenvalues(q1.ravel(), q2.ravel())
    np.testing.assert_allclose(s["k_min"], 1 / hi, rtol=1e-11)
    np.testing.assert_allclose(s["k_mean"], 3 / (lo + hi), rtol=1e-11)
    assert np.isinf(s["k_max"]).all() and np.isinf(s["condition"]).all()


def test_rounding_along_a_singular_direction_is_rigid(ur5):
    """Issue 14, item 3: the stretched-up UR5 (joints only) has two translational directions
    no joint reaches; C_tt carries 1e-29..1e-28 m/N of rounding there, which read as 6e28 N/m
    of directional stiffness. Now: inf (rigid) along them, and along z (the arm itself), and
    the finite 1/λ_max along the one compliant direction (λ_max from LAPACK's eigh)."""
    C = stiffkit.cartesian_stiffness(ur5, [0, -np.pi / 2, 0, -np.pi / 2, 0, 0]).compliance
    w, V = np.linalg.eigh(C[:3, :3])
    assert 0 < w[0] < 1e-27 and w[2] > 1e-6  # the noise this test is about
    for u in (V[:, 0], V[:, 1], [0, 0, 1]):
        assert np.isinf(indices.directional_stiffness(C, u))
    np.testing.assert_allclose(indices.directional_stiffness(C, V[:, 2]), 1 / w[2], rtol=1e-12)
    vals, _ = indices.principal_compliance(C)
    np.testing.assert_array_equal(vals[:2], 0.0)
    s = indices.scalar_indices(C)
    np.testing.assert_allclose(s["k_min"], 1 / w[2], rtol=1e-9)
    np.testing.assert_allclose(s["k_mean"], 3 / w[2], rtol=1e-9)
    assert np.isinf(s["k_max"])


def test_batched_and_singular(planar):
    """Batched over samples; a singular block gives finite k_min and k_max = inf, not an
    error, in the indices, while asking for its inverse raises SingularStiffness."""
    C = np.stack([stiffkit.cartesian_stiffness(planar, [t, 0.5]).compliance
                  for t in (0.1, 0.2, 0.3)])
    s = indices.scalar_indices(C)
    lo, hi = _planar_2r_eigenvalues(0.0, 0.5)  # q1 turns the arm only
    assert s["k_min"].shape == (3,)
    np.testing.assert_allclose(s["k_min"], 1 / hi, rtol=1e-12)
    assert np.isinf(s["k_max"]).all()
    with pytest.raises(stiffkit.SingularStiffness, match="singular at 3 sample"):
        indices.force_stiffness(C)
    np.testing.assert_allclose(indices.payload_deflection(C[0], 2.0),
                               C[0] @ [0, 0, -19.62, 0, 0, 0])


def test_closed_form_eigenvalues_against_lapack(rng):
    """The batched closed-form 3x3 eigenvalues used by scalar_indices against LAPACK's eigvalsh
    (numpy.linalg) on random, repeated, near-repeated and ill-conditioned spectra: relative
    error below 1e-9 on every eigenvalue (the documented bound)."""
    from stiffkit.indices import _sym3_eigvals

    A = rng.normal(size=(2000, 3, 3))
    M = A @ np.swapaxes(A, -1, -2)
    R = np.stack([rotation(rng.normal(size=3), rng.uniform(0, 3)) for _ in range(400)])
    spectra = [[1.0, 1.0, 1.0], [1.0, 1.0 + 1e-9, 2.0], [1.0, 1.0 + 1e-4, 2.0],
               [1.0, 1.0 + 3e-3, 3.0], [1e-3, 1.0, 1.0], [1e-9, 1.0, 5.0], [0.0, 0.0, 1.0]]
    special = np.concatenate([R @ np.diag(s) @ np.swapaxes(R, -1, -2) for s in spectra])
    M = np.concatenate([M, special])
    got, ref = _sym3_eigvals(M), np.linalg.eigvalsh(M)
    scale = np.abs(ref).max(axis=-1, keepdims=True)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * scale.max())
    ok = np.abs(ref) > 1e-6 * scale
    assert np.all(np.abs(got - ref)[ok] <= 1e-9 * np.abs(ref)[ok])
