"""Rank and accuracy of K = C⁻¹ when the stiffnesses spread over many decades (issue 14,
item 6), against exact rational arithmetic.

Reference: the compliance assembled from the very floats stiffkit uses (Pinocchio's Jacobian,
the joint stiffnesses, the element transforms and compliances), each read as an exact
``fractions.Fraction``, and inverted by Gauss–Jordan elimination in exact arithmetic; the
only rounding left is the final conversion of K to floats.
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest

import stiffkit
from stiffkit.errors import StiffnessAccuracyWarning
from stiffkit.links import compliant_elements, element_transform

Q_UR5 = [0.3, -1.2, 1.5, -1.9, -1.57, 0.2]


def _exact(M) -> list[list[Fraction]]:
    return [[Fraction(float(v)) for v in row] for row in np.atleast_2d(M)]


def _product(A, B):
    return [[sum((a * b for a, b in zip(row, col, strict=True)), Fraction(0))
             for col in zip(*B, strict=True)] for row in A]


def _exact_inverse(C) -> np.ndarray:
    """Gauss–Jordan on exact rationals; K rounded to floats once at the end."""
    n = len(C)
    M = [list(row) + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(C)]
    for col in range(n):
        p = next(i for i in range(col, n) if M[i][col] != 0)
        M[col], M[p] = M[p], M[col]
        pivot = M[col][col]
        M[col] = [v / pivot for v in M[col]]
        for i in range(n):
            if i != col and M[i][col] != 0:
                f = M[i][col]
                M[i] = [a - f * b for a, b in zip(M[i], M[col], strict=True)]
    return np.array([[float(v) for v in row[n:]] for row in M])


def _exact_compliance(result, robot=None) -> list[list[Fraction]]:
    """C = J diag(1/k) Jᵀ (+ Σ X_e C_e X_eᵀ for vjm) in exact arithmetic from the floats."""
    J = _exact(result.details["jacobian"])
    k = np.asarray(robot.joint_stiffness, dtype=float)
    c = [Fraction(0) if np.isinf(v) else 1 / Fraction(float(v)) for v in k]
    Jc = [[v * c[j] for j, v in enumerate(row)] for row in J]
    C = _product(Jc, [list(r) for r in zip(*J, strict=True)])
    if result.method == "vjm":
        state = result.details["_state"]
        oMf = state.frame_placement(result.frame)
        for e in compliant_elements(robot, result.frame):
            X = element_transform(state.joint_placement(e.joint_id), e, oMf, False)
            Xe, Ce = _exact(X), _exact(e.compliance)
            XC = _product(_product(Xe, Ce), [list(r) for r in zip(*Xe, strict=True)])
            C = [[a + b for a, b in zip(r1, r2, strict=True)] for r1, r2 in zip(C, XC,
                                                                                strict=True)]
    return C


def _spread(robot, spread, seed=0, links=None, bearings=None):
    """``robot`` with joint stiffnesses 1e3 ... 1e3·spread [N·m/rad] in a shuffled order
    (and optionally other links, and bearing stiffnesses for every joint)."""
    k = np.random.default_rng(seed).permutation(1e3 * spread ** (np.arange(robot.nv) / 5))
    joints = {n: stiffkit.JointSpec(n, float(v), **(bearings or {}))
              for n, v in zip(robot.joint_names, k, strict=True)}
    spec = robot.spec
    return robot.with_spec(stiffkit.StiffnessSpec(
        joints=joints, links=spec.links if links is None else links, materials=spec.materials,
        tip=spec.tip))


@pytest.mark.parametrize("spread", [1e3, 1e11, 1e13, 1e15])
def test_joints_stiffness_exact_when_springs_spread(ur5, spread):
    """Six finite joint springs spanning up to 15 decades on a Jacobian with cond(J) = 8.6:
    rank 6 (it was 5 from 1e11-1e13 on, "refused although all six joints are finite"), and K
    equal to the exact rational inverse to 1e-13 in every entry relative to its diagonal scale
    ``√(K_ii K_jj)`` (so the soft directions keep their digits too; the inverse of C lost 2e-7
    at 1e11 and 1e-4 at 1e13). No accuracy warning is due."""
    robot = _spread(ur5, spread)
    r = stiffkit.cartesian_stiffness(robot, Q_UR5)
    np.testing.assert_allclose(np.linalg.cond(r.details["jacobian"]), 8.58, rtol=1e-3)
    assert r.rank == 6
    reference = _exact_inverse(_exact_compliance(r, robot))
    with warnings.catch_warnings():
        warnings.simplefilter("error", StiffnessAccuracyWarning)
        K = r.stiffness
    scale = np.sqrt(np.outer(np.diag(reference), np.diag(reference)))
    assert np.max(np.abs(K - reference) / scale) < 1e-13
    assert r.stiffness_error < 1e-8 and (r.factor is not None) == (spread > 1e3)


@pytest.mark.parametrize("rf", ["LOCAL_WORLD_ALIGNED", "LOCAL"])
def test_vjm_stiffness_exact_when_springs_spread(ur5, rf):
    """vjm with joint springs spanning 1e13, stiff bearings on every joint and one very stiff
    beam (so C is ill-conditioned, κ > 1e6, and K comes from the factor
    [J K_θ^{-1/2}, X_e L_e]): against the exact inverse of J K_θ⁻¹ Jᵀ + Σ X_e C_e X_eᵀ,
    normwise to 1e-13 (relative, angular rows scaled by the robot's length)."""
    from stiffkit.core.sections import Section

    forearm = ur5.spec.links["forearm_link"]
    stiff = {"forearm_link": stiffkit.LinkSpec("forearm_link", forearm.material,
                                               Section("circle", {"diameter": 0.4}))}
    robot = _spread(ur5, 1e13, seed=1, links=stiff,
                    bearings={"tilt": 1e14, "radial": 1e15, "axial": 1e12})
    r = stiffkit.cartesian_stiffness(robot, Q_UR5, method="vjm", reference_frame=rf)
    assert r.rank == 6
    if rf == "LOCAL":  # the reference is assembled in world axes: rotate it
        R = r.details["_state"].frame_placement(r.frame).rotation
        T = np.kron(np.eye(2), R)
        reference = T.T @ _exact_inverse(_exact_compliance(
            stiffkit.cartesian_stiffness(robot, Q_UR5, method="vjm"), robot)) @ T
    else:
        reference = _exact_inverse(_exact_compliance(r, robot))
    assert r.factor is not None and r.factor.shape[1] > 6  # joints, bearings and beam
    s = np.r_[np.ones(3), np.full(3, 1.0 / robot.length_scale)]
    err = np.linalg.norm((r.stiffness - reference) * s[:, None] * s[None, :], 2)
    assert err < 1e-13 * np.linalg.norm(reference * s[:, None] * s[None, :], 2)


def test_msa_warns_when_digits_are_lost(ur5):
    """msa knows no factor of C, so with joint springs spanning 1e9 its K = C⁻¹ loses
    digits: reading ``stiffness`` warns (StiffnessAccuracyWarning) with the estimate
    ``stiffness_error``, and the actual error against the exact rational inverse (rigid links,
    so msa's structure is J K_θ⁻¹ Jᵀ) is within that estimate. With alike springs: no
    warning."""
    rigid = stiffkit.StiffnessSpec(joints=ur5.spec.joints, tip=ur5.spec.tip)
    robot = _spread(ur5.with_spec(rigid), 1e9)
    r = stiffkit.cartesian_stiffness(robot, Q_UR5, method="msa")
    assert r.rank == 6 and r.stiffness_error > 1e-8
    with pytest.warns(StiffnessAccuracyWarning, match=r"estimated relative error \d"):
        K = r.stiffness
    reference = _exact_inverse(_exact_compliance(stiffkit.cartesian_stiffness(robot, Q_UR5),
                                                 robot))
    s = np.r_[np.ones(3), np.full(3, 1.0 / robot.length_scale)]
    scaled = np.linalg.norm(reference * s[:, None] * s[None, :], 2)
    err = np.linalg.norm((K - reference) * s[:, None] * s[None, :], 2) / scaled
    assert 1e-12 < err < r.stiffness_error
    with warnings.catch_warnings():
        warnings.simplefilter("error", StiffnessAccuracyWarning)
        alike = stiffkit.cartesian_stiffness(ur5.with_spec(rigid), Q_UR5, method="msa")
        assert alike.stiffness.shape == (6, 6) and alike.stiffness_error < 1e-8


def test_singular_pose_still_rank_deficient(ur5):
    """The rank rule follows the geometry: with the UR5's elbow straight (q3 = 0, J loses a
    direction exactly) the rank is 5 however alike or spread the springs (the
    column-equilibrated factor has a singular value at rounding level)."""
    q = [0.3, -1.2, 0.0, -1.9, -1.57, 0.2]
    for spread in (1.0, 1e12):
        r = stiffkit.cartesian_stiffness(_spread(ur5, spread), q)
        assert r.rank == 5 and not r.has_stiffness
