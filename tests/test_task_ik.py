"""Inverse kinematics (stiffkit.task.ik): every branch, residuals, limits, labels, errors.

Independent references: Pinocchio's forward kinematics through ``stiffkit.KinematicState``
(every solution must reproduce its target), and the closed-form inverse kinematics of the UR5
of Hawkins (2013), "Analytic inverse kinematics for the Universal Robots UR-5/UR-10 arms"
(Georgia Tech), written out below: at a pose where its eight solutions are real, exactly eight
solutions modulo 2π exist.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _ur5_ik import ur5_analytic_ik  # tests/_ur5_ik.py

import stiffkit
from stiffkit.errors import FrameNotFound, InputError
from stiffkit.task import NoSolutionInLimits, UnreachableTarget, pose_of, solve_ik


def _wrap(d):
    return (np.asarray(d) + np.pi) % (2 * np.pi) - np.pi


def _check_reproduces(robot, result, target, free_axis=None):
    """Forward kinematics of every solution against the target (1e-9 m, 1e-9 rad)."""
    assert len(result) > 0
    for s in result:
        M = stiffkit.KinematicState(robot, s.q).frame_placement(result.frame)
        assert np.linalg.norm(M.translation - target[:3, 3]) <= 1e-9
        if free_axis is None:  # the angle of R Rdᵀ (Pinocchio's log3)
            angle = np.linalg.norm(pin.log3(M.rotation @ target[:3, :3].T))
        else:  # the angle between the tool axes, atan2(|a × b|, a · b)
            e = np.array({"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1.0]}[free_axis])
            a, b = M.rotation @ e, target[:3, :3] @ e
            angle = np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)
        assert angle <= 1e-9
        for j in robot.joints:
            assert j.lower - 1e-12 <= s.q[j.idx_q] <= j.upper + 1e-12


def test_ur5_analytic_forward_relation(ur5, rng):
    """The analytic IK above belongs to this URDF: each analytic solution's Pinocchio pose
    equals the target (so the count below compares like with like)."""
    q = rng.uniform(-np.pi, np.pi, 6)
    T = pose_of(ur5, q)
    sols = ur5_analytic_ik(T)
    assert len(sols) >= 1
    for s in sols:
        np.testing.assert_allclose(pose_of(ur5, s), T, atol=1e-10)
    assert np.min([np.max(np.abs(_wrap(s - q))) for s in sols]) < 1e-9


def test_ur5_eight_branches_as_analytic(ur5):
    """8 solutions modulo 2π at a generic pose (all of Hawkins' eight real, limits ±2π and ±π
    for the elbow), each one of the analytic ones, with eight distinct labels."""
    q = np.array([0.4, -0.7, -1.4, -1.5, 0.9, 1.2])
    T = pose_of(ur5, q)
    analytic = ur5_analytic_ik(T)
    assert len(analytic) == 8
    res = solve_ik(ur5, T)
    assert len(res) == 8
    for s in res:
        assert np.min([np.max(np.abs(_wrap(s.theta - a))) for a in analytic]) < 1e-8
    for a in analytic:
        assert np.min([np.max(np.abs(_wrap(s.theta - a))) for s in res]) < 1e-8
    assert len({s.branch for s in res}) == 8
    _check_reproduces(ur5, res, T)
    # 2π-equivalents counted once: no two solutions are equal modulo 2π
    th = res.q
    for i in range(8):
        for k in range(i + 1, 8):
            assert np.max(np.abs(_wrap(th[i] - th[k]))) > 1e-3


@pytest.mark.parametrize("name", ["fanuc_r2000ic", "ur5"])
def test_solutions_reproduce_target(name):
    """Full pose and tool axis (5-DoF): FK of every solution within 1e-9 m / 1e-9 rad."""
    robot = stiffkit.load_robot(name)
    q = np.radians([20, 30, -20, 40, -50, 30]) if name == "fanuc_r2000ic" else \
        np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4])
    T = pose_of(robot, q)
    res = solve_ik(robot, T)
    _check_reproduces(robot, res, T)
    assert np.min([np.max(np.abs(_wrap(s.theta - q))) for s in res]) < 1e-8
    res5 = solve_ik(robot, T, free_axis="z")
    _check_reproduces(robot, res5, T, "z")
    assert all(s.sigma_min > 0 for s in res5)


def test_redundant_panda(panda):
    """A 7-DoF arm: distinct points of the self-motion, each reproducing the pose."""
    q = np.array([0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6, 0.02])
    T = pose_of(panda, q)
    res = solve_ik(panda, T, starts=24)
    _check_reproduces(panda, res, T)
    assert len(res) >= 2
    assert all(s.branch.startswith("branch ") for s in res)


def test_labels_at_fanuc_zero_pose():
    """Zero pose of the FANUC (URDF drawing): wrist point in front of J1, elbow above the line
    from J2 to J4, J5 = 0 (axes 4 and 6 aligned: singular, sign 0); J5 = ±0.5 give the two
    wrists and leave shoulder and elbow alone."""
    from stiffkit.task.ik import labels
    from stiffkit.task.kinematics import Chain

    robot = stiffkit.load_robot("fanuc_r2000ic")
    chain = Chain(robot)
    th = np.array([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, -0.5, 0], [0, 0, 0, 0, 0.5, 0]])
    names = labels(chain, chain.kinematics(th), range(3))
    assert names[0] == "front, elbow up, wrist 0"
    assert names[1].startswith("front, elbow up, wrist")
    assert names[2].startswith("front, elbow up, wrist")
    assert {names[1][-1], names[2][-1]} == {"+", "-"}


def test_labels_follow_the_analytic_branches(ur5):
    """Hawkins' eight UR5 solutions come from two shoulder angles θ1, two wrist angles ±θ5
    per θ1 and two elbow angles ±θ3 per (θ1, θ5): the shoulder label must split the solutions
    by θ1, the wrist label by the sign of θ5 within a θ1, the elbow label by the sign of θ3
    within a (θ1, θ5)."""
    from stiffkit.task.ik import labels
    from stiffkit.task.kinematics import Chain

    chain = Chain(ur5)
    sols = ur5_analytic_ik(pose_of(ur5, np.array([0.4, -0.7, -1.4, -1.5, 0.9, 1.2])))
    names = [n.split(", ") for n in labels(chain, chain.kinematics(sols), range(8))]
    for i in range(8):
        for k in range(8):
            same_t1 = abs(_wrap(sols[i, 0] - sols[k, 0])) < 1e-9
            assert (names[i][0] == names[k][0]) == same_t1
            if same_t1:
                same_t5 = np.sign(sols[i, 4]) == np.sign(sols[k, 4])
                assert (names[i][2] == names[k][2]) == same_t5
                if same_t5:
                    assert (names[i][1] == names[k][1]) == (np.sign(sols[i, 2])
                                                            == np.sign(sols[k, 2]))


def test_margin_keeps_solutions_inside():
    robot = stiffkit.load_robot("fanuc_r2000ic")
    q = np.radians([20, 30, -20, 40, -50, 30])
    T = pose_of(robot, q)
    margin = np.radians(5)
    res = solve_ik(robot, T, margin=margin)
    for s in res:
        for j in robot.joints:
            assert j.lower + margin - 1e-12 <= s.q[j.idx_q] <= j.upper - margin + 1e-12
    # J2 at 1.25 rad is within its limit 1.3 but not within a 0.1 rad margin, and so are the
    # other solutions of that pose: the error names J2 and its bound
    q2 = np.array([0.2, 1.25, -0.5, 0.3, -0.6, 0.2])
    full = solve_ik(robot, pose_of(robot, q2))
    assert any(np.max(np.abs(_wrap(s.theta - q2))) < 1e-8 for s in full)
    with pytest.raises(NoSolutionInLimits, match=r"J2 \(1.25 > 1.2 rad\)"):
        solve_ik(robot, pose_of(robot, q2), margin=0.1)


def test_errors_name_what_is_wrong(ur5):
    T = pose_of(ur5, np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4]))
    far = T.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    with pytest.raises(UnreachableTarget, match="out of reach") as exc:
        solve_ik(ur5, far)
    assert exc.value.distance > 1.5  # the UR5 reaches about 0.95 m
    with pytest.raises(InputError, match="not a unit vector"):
        solve_ik(ur5, T, free_axis=[1.0, 1.0, 0.0])
    with pytest.raises(InputError, match="not one of x, y, z"):
        solve_ik(ur5, T, free_axis="w")
    with pytest.raises(FrameNotFound, match="nope"):
        solve_ik(ur5, T, frame="nope")
    bad = T.copy()
    bad[:3, :3] *= 2
    with pytest.raises(InputError, match="not a rotation"):
        solve_ik(ur5, bad)
