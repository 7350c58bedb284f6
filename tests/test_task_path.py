"""Paths (stiffkit.task.path, csvfiles) and offline compensation (stiffkit.task.compensation).

Independent references: Pinocchio forward kinematics (every chosen posture reaches its
waypoint), exhaustive enumeration of all state sequences (the dynamic programme's optimum),
single ``stiffkit.cartesian_stiffness`` / ``stiffkit.deflection`` calls (the deflections along
the path, and the deflected tool at the commanded joints lying on the nominal path, linear and
loaded), the same path written in metres and in millimetres.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import stiffkit
from stiffkit.task import (
    PathData,
    PathFileError,
    PathNotFollowable,
    compensate,
    plan_path,
    pose_of,
    read_joints,
    read_path,
)
from stiffkit.task.dp import dynamic_programme
from stiffkit.task.kinematics import Chain

Q0 = np.radians([10, 20, -10, 30, -40, 20])
W = np.array([200.0, 100.0, -400.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def fanuc():
    return stiffkit.load_robot("fanuc_r2000ic")


def _line(robot, n=25, length=0.3):
    T0 = pose_of(robot, Q0)
    pos = T0[:3, 3] + np.linspace(0, 1, n)[:, None] * np.array([0.0, length, 0.0])
    return PathData(pos, np.tile(T0[:3, 2], (n, 1)), None, np.tile(W, (n, 1)))


def _write(path, header, rows):
    path.write_text(header + "\n" + "\n".join(", ".join(f"{v:.9g}" for v in r) for r in rows)
                    + "\n", encoding="utf-8")
    return path


def test_path_reaches_waypoints_within_step_bound(fanuc):
    """Every chosen posture reaches its waypoint (position and tool axis, 1e-9) and no joint
    moves more than the bound between waypoints."""
    data = _line(fanuc)
    bound = math.radians(3.0)
    res = plan_path(fanuc, data, max_joint_step=bound, objective="deflection")
    assert np.all(res.joint_step <= bound + 1e-12)
    assert np.max(np.abs(np.diff(res.theta, axis=0))) <= bound + 1e-12
    for k in range(len(data)):
        M = stiffkit.KinematicState(fanuc, res.q[k]).frame_placement("tool")
        assert np.linalg.norm(M.translation - data.position[k]) < 1e-9
        a = M.rotation[:, 2]
        assert np.arctan2(np.linalg.norm(np.cross(a, data.axis[k])), a @ data.axis[k]) <= 1e-9
    assert [s[0] for s in res.switches] == [k for k in range(1, len(res))
                                             if res.branch[k] != res.branch[k - 1]]
    # deflections against single calls at the chosen and reference postures
    for k in (0, 12, 24):
        d = stiffkit.deflection(fanuc, res.q[k], W).displacement
        np.testing.assert_allclose(res.deflection[k], d, rtol=1e-12, atol=1e-18)
        dr = stiffkit.deflection(fanuc, res.reference_q[k], W).displacement
        np.testing.assert_allclose(res.reference_deflection[k], dr, rtol=1e-12, atol=1e-18)
    # the objective is the deflection norm, so the chosen sequence bends less in total
    ref = np.linalg.norm(res.reference_deflection[:, :3], axis=1)
    assert res.total <= np.sum(ref) * (1 + 1e-12)


def test_dynamic_programme_is_optimal():
    """Random costs and states on 4 waypoints: the DP's sequence costs the minimum over all
    sequences that keep every joint step within the bound (exhaustive enumeration)."""
    robot = stiffkit.load_robot("planar_2r")
    chain = Chain(robot)
    rng = np.random.default_rng(5)
    n, S = 4, 7
    rep = rng.uniform(-0.5, 0.5, (n, S, 2))
    feas = rng.random((n, S)) > 0.2
    cost = rng.uniform(0, 1, (n, S))
    step = np.array([0.6, 0.6])
    picks = dynamic_programme(chain, rep, feas, cost, step, n)
    best = math.inf
    for seq in itertools.product(range(S), repeat=n):
        if not all(feas[k, s] for k, s in enumerate(seq)):
            continue
        if any(np.any(np.abs(rep[k, seq[k]] - rep[k - 1, seq[k - 1]]) > step)
               for k in range(1, n)):
            continue
        best = min(best, sum(cost[k, s] for k, s in enumerate(seq)))
    assert sum(cost[k, s] for k, s in enumerate(picks)) == pytest.approx(best, rel=1e-12)


def test_step_bound_that_cannot_be_met(fanuc):
    data = _line(fanuc, n=6, length=0.3)
    with pytest.raises(PathNotFollowable, match="raise max_joint_step to at least") as exc:
        plan_path(fanuc, data, max_joint_step=math.radians(0.01))
    assert exc.value.waypoint == 1 and exc.value.needed > math.radians(0.01)


def test_compensation_linear_and_loaded(fanuc):
    """Commanded joints put the deflected tool on the nominal pose: checked with single
    deflection calls (linear: FK + C w; loaded: the equilibrium's deflected placement)."""
    data = _line(fanuc, n=8)
    res = plan_path(fanuc, data, max_joint_step=math.radians(5))
    comp = compensate(fanuc, res.q, W)
    assert comp.ratio < 1e-6
    for k in range(len(data)):
        d = stiffkit.deflection(fanuc, comp.q_commanded[k], W)
        M = stiffkit.KinematicState(fanuc, comp.q_commanded[k]).frame_placement("tool")
        nominal = pose_of(fanuc, res.q[k])
        np.testing.assert_allclose(M.translation + d.translation, nominal[:3, 3], atol=1e-12)
    loaded = compensate(fanuc, res.q[:3], W, method="vjm", loaded=True)
    assert loaded.ratio < 1e-6
    for k in range(3):
        eq = stiffkit.deflection(fanuc, loaded.q_commanded[k], W, method="vjm",
                                 loaded=True).result.details["equilibrium"]
        np.testing.assert_allclose(eq.placement[:3, 3], pose_of(fanuc, res.q[k])[:3, 3],
                                   atol=1e-12)
    uncompensated = np.linalg.norm(comp.deflection[:, :3], axis=1)
    np.testing.assert_allclose(uncompensated, np.linalg.norm(res.deflection[:, :3], axis=1),
                               rtol=1e-12)
    with pytest.raises(stiffkit.InputError, match="loaded"):
        compensate(fanuc, res.q, W, loaded=True)


def test_csv_units_and_roundtrip(fanuc, tmp_path):
    """The same path in m/N and in mm/kN gives the same postures; joints round-trip."""
    data = _line(fanuc, n=10)
    rows_m = np.column_stack([data.position, data.axis, data.wrench[:, :3]])
    a = _write(tmp_path / "m.csv", "x [m], y [m], z [m], ax [1], ay [1], az [1], fx [N], "
               "fy [N], fz [N]", rows_m)
    rows_mm = rows_m.copy()
    rows_mm[:, :3] *= 1e3
    rows_mm[:, 6:] *= 1e-3
    b = _write(tmp_path / "mm.csv", "# the same path\nx [mm], y [mm], z [mm], ax [1], ay [1], "
               "az [1], fx [kN], fy [kN], fz [kN]", rows_mm)
    pa, pb = read_path(a), read_path(b)
    np.testing.assert_allclose(pa.position, pb.position, rtol=1e-12)
    np.testing.assert_allclose(pa.wrench, pb.wrench, rtol=1e-12)
    ra = plan_path(fanuc, a, max_joint_step=math.radians(5))
    rb = plan_path(fanuc, b, max_joint_step=math.radians(5))
    # the same objective along the path (a spherical wrist's flipped twin has the very same
    # compliance, so the postures may differ by the flip) and the same tool poses
    np.testing.assert_allclose(ra.value, rb.value, rtol=1e-9)
    for qa, qb in zip(ra.q, rb.q, strict=True):
        np.testing.assert_allclose(pose_of(fanuc, qa), pose_of(fanuc, qb), atol=1e-9)
    out = ra.write_joints(tmp_path / "joints.csv", fanuc)
    np.testing.assert_allclose(read_joints(out, fanuc), ra.theta, rtol=0, atol=0)
    deg = ra.write_joints(tmp_path / "deg.csv", fanuc, degrees=True)
    np.testing.assert_allclose(read_joints(deg, fanuc), ra.theta, rtol=1e-14)
    assert "J1 [deg]" in deg.read_text().splitlines()[0]


@pytest.mark.parametrize("header, rows, match", [
    ("x [m], y [m], ax [1], ay [1], az [1]", [[1, 2, 0, 0, 1]], r"missing column\(s\) z"),
    ("x [m], y [m], z [m]", [[1, 2, 3]], "ax, ay, az"),
    ("x, y [m], z [m], ax [1], ay [1], az [1]", [[1, 2, 3, 0, 0, 1]], "'x' has no unit"),
    ("x [in], y [m], z [m], ax [1], ay [1], az [1]", [[1, 2, 3, 0, 0, 1]],
     "unit 'in'; valid units for a length are m, mm, cm"),
    ("x [m], y [m], z [m], ax [1], ay [1], az [1]", [[1, 2, 3, 0, 0, 1], [1, 2, 3, 0, 0.5, 1]],
     "row 2: the tool axis"),
    ("x [m], y [m], z [m], ax [1], ay [1], az [1], fx [N], fy [N]", [[1, 2, 3, 0, 0, 1, 1, 2]],
     "missing fz"),
])
def test_csv_errors_name_the_problem(tmp_path, header, rows, match):
    p = _write(tmp_path / "bad.csv", header, rows)
    with pytest.raises(PathFileError, match=match):
        read_path(p)


def test_csv_value_error_names_row(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("x [m], y [m], z [m], ax [1], ay [1], az [1]\n1, 2, 3, 0, 0, 1\n1, two, 3, 0, "
                 "0, 1\n", encoding="utf-8")
    with pytest.raises(PathFileError, match=r"row 2 \(line 3\): 'two' in column 'y'"):
        read_path(p)
