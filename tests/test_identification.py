"""Joint stiffness identification, experiment design and the bundled FANUC R-2000iC.

Independent references used below:

- the modified-DH (Craig) forward kinematics and geometric Jacobian, written out here in numpy
  from the DH table of ``urdf/fanuc_r2000ic.README.md`` (not Pinocchio);
- synthetic deflections from stiffkit's forward model ``stiffkit.deflection`` (``C w`` with
  ``C = J K⁻¹ Jᵀ``, or the vjm sum), a code path that the fit does not use;
- the published joint stiffness and the 43 published measurements (the source repository
  publishes no prediction error: the 0.371 mm mean error and 1.587 mm mean measured deflection
  of ``urdf/fanuc_r2000ic.README.md`` are this project's own reproduction with the published
  stiffness, re-derived here through the DH Jacobian; "joint 2 and joint 6 differ most" is
  likewise this project's reading of its own fit);
- ``numpy.linalg.lstsq`` / ``numpy.linalg.cond`` on observation matrices built here from the
  DH Jacobian;
- the binomial distribution for the coverage of 95 % intervals.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

import stiffkit
from stiffkit.identification import (
    MeasurementError,
    Measurements,
    identified_spec_toml,
    identify_joint_stiffness,
    observation_matrix,
    plan_experiment,
    read_measurements,
)
from stiffkit.identification.cli import add_identify_parsers

ROOT = Path(__file__).resolve().parents[1]
FANUC_URDF = ROOT / "urdf" / "fanuc_r2000ic.urdf"
FANUC_CSV = ROOT / "urdf" / "fanuc_r2000ic.measurements.csv"
PUBLISHED = np.array([9.339417645122126e5, 4.129256136278848e6, 1.907534091464657e6,
                      2.332046026475338e5, 4.043588275329604e5, 7.961815940385307e4])
MDH = np.array([  # [alpha(i-1), a(i-1), theta_offset(i), d(i)], README of the data
    [0.0, 0.0, 0.0, 0.670],
    [-np.pi / 2, 0.312, -np.pi / 2, 0.0],
    [0.0, 1.075, 0.0, 0.0],
    [-np.pi / 2, 0.225, 0.0, 1.280],
    [np.pi / 2, 0.0, 0.0, 0.0],
    [-np.pi / 2, 0.0, 0.0, 0.215],
])
TOOL_R = np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])
TOOL_P = np.array([0.0069, 0.2453, 0.3193])


# ----------------------------------------------------------------------------- helpers
def mdh_frames(q):
    """Craig's T(i-1, i) = Rx(α) Tx(a) Rz(θ + q) Tz(d), chained; returns the six 4x4 frames."""
    out, T = [], np.eye(4)
    for (alpha, a, off, d), qi in zip(MDH, q, strict=True):
        ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(qi + off), math.sin(qi + off)
        T = T @ np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d],
                          [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])
        out.append(T)
    return out


def mdh_tool(q):
    T6 = mdh_frames(q)[-1]
    T = np.eye(4)
    T[:3, :3] = T6[:3, :3] @ TOOL_R
    T[:3, 3] = T6[:3, 3] + T6[:3, :3] @ TOOL_P
    return T


def mdh_jacobian(q):
    """Geometric Jacobian at the tool point, world axes: [z_i × (p − o_i); z_i]."""
    frames = mdh_frames(q)
    p = mdh_tool(q)[:3, 3]
    return np.array([np.r_[np.cross(T[:3, 2], p - T[:3, 3]), T[:3, 2]] for T in frames]).T


def dh_fit(Q, F, D):
    """Plain least squares of the joint compliances with the DH Jacobian (numpy only)."""
    A = np.vstack([(lambda J: J[:3] * (J.T @ np.r_[f, 0, 0, 0]))(mdh_jacobian(q))
                   for q, f in zip(Q, F, strict=True)])
    return A, np.linalg.lstsq(A, D.reshape(-1), rcond=None)[0]


@pytest.fixture(scope="module")
def fanuc():
    return stiffkit.load_robot("fanuc_r2000ic")


@pytest.fixture(scope="module")
def fanuc_data():
    d = np.loadtxt(FANUC_CSV, delimiter=",", skiprows=1)
    return d[:, :6], d[:, 6:9], d[:, 12:15]


def random_q(robot, n, rng, margin=0.05):
    lo = np.array([j.lower for j in robot.joints]) + margin
    hi = np.array([j.upper for j in robot.joints]) - margin
    return rng.uniform(lo, hi, size=(n, robot.nv))


def synthetic(robot, q, wrench, *, method="joints", full=False):
    """Measurements whose displacements are stiffkit's forward deflections ``C w``."""
    d = np.array([stiffkit.deflection(robot, qs, ws, method=method).displacement
                  for qs, ws in zip(q, wrench, strict=True)])
    return Measurements(robot.joint_names, q, wrench, d[:, :3], d[:, 3:] if full else None)


def random_wrench(rng, n, force=1000.0, moment=100.0):
    return np.hstack([rng.normal(0, force, (n, 3)), rng.normal(0, moment, (n, 3))])


def cli(*argv):
    parser = argparse.ArgumentParser(prog="stiffkit")
    add_identify_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args([str(a) for a in argv])
    return args.func(args)


# ----------------------------------------------------------------------------- FANUC model
def test_fanuc_kinematics_match_modified_dh(fanuc, rng):
    """Pinocchio's tool placement and Jacobian equal the modified-DH product (README table)."""
    for q in random_q(fanuc, 6, rng, margin=0.0):
        state = stiffkit.KinematicState(fanuc, q)
        M = state.frame_placement("tool")
        T = mdh_tool(q)
        np.testing.assert_allclose(M.rotation, T[:3, :3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(M.translation, T[:3, 3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(state.frame_jacobian("tool"), mdh_jacobian(q), atol=1e-12)
    assert fanuc.joint_names == ("J1", "J2", "J3", "J4", "J5", "J6")
    assert fanuc.tip_frame == "tool"
    np.testing.assert_allclose(fanuc.joint_stiffness, PUBLISHED, rtol=1e-15)


def test_fanuc_data_within_limits(fanuc, fanuc_data):
    """The bundled limits cover every measured configuration (no JointLimitWarning)."""
    Q = fanuc_data[0]
    lo = np.array([j.lower for j in fanuc.joints])
    hi = np.array([j.upper for j in fanuc.joints])
    assert np.all(Q >= lo) and np.all(Q <= hi)


def test_fanuc_published_prediction_error(fanuc, fanuc_data):
    """This project's own reproduction (urdf/fanuc_r2000ic.README.md), not a published figure:
    with the published stiffness, joints only and rigid links, the predicted translational
    deflections miss the measured ones by 0.371 mm on average; mean measured deflection 1.587 mm.
    What makes it independent is the second path below: the same prediction from the
    modified-DH Jacobian written out in numpy, which does not use Pinocchio.

    The definition that reproduces 0.371 mm is the mean over the 43 samples of the Euclidean
    norm of (predicted − measured) translation: 0.37134 mm (the RMS of that norm is 0.4229 mm,
    the mean absolute component error 0.187 mm, the mean error of the norms 0.227 mm).
    """
    Q, F, D = fanuc_data
    pred = np.array([stiffkit.deflection(fanuc, q, np.r_[f, 0, 0, 0]).translation
                     for q, f in zip(Q, F, strict=True)])
    err = np.linalg.norm(pred - D, axis=1)
    np.testing.assert_allclose(err.mean() * 1e3, 0.371, rtol=0, atol=5e-4)
    np.testing.assert_allclose(np.linalg.norm(D, axis=1).mean() * 1e3, 1.587, rtol=0, atol=5e-4)
    # the same prediction from the DH Jacobian (independent of Pinocchio)
    pred_dh = np.array([(mdh_jacobian(q) @ np.diag(1 / PUBLISHED) @ mdh_jacobian(q).T
                         @ np.r_[f, 0, 0, 0])[:3] for q, f in zip(Q, F, strict=True)])
    np.testing.assert_allclose(pred, pred_dh, rtol=1e-10, atol=1e-15)


def test_fanuc_fit_of_real_data(fanuc, fanuc_data):
    """A plain fit of the 43 real samples: rank 6, condition 3.49, residual RMS 0.372 mm.

    The values equal numpy's lstsq on the DH observation matrix. Against the published values
    (the data README's reading: "joint 2 and joint 6 differ most"): J2 comes out 2.72e6
    (published 4.13e6, −34 %) and J6 2.06e5 (published 7.96e4, +159 %); both published values
    lie outside (J2 just) the 95 % intervals of this fit. Plausible: J6 is the least excited
    joint (the loads are pure forces through a 0.4 m tool offset, relative standard error 48 %),
    and J2 and J3 are parallel horizontal axes whose estimates correlate at −0.78; moreover the
    R-2000iC drives J3 through a parallelogram (model q3 = −(θ2 + θ3)), so a diagonal compliance
    of the motors is not diagonal in the model coordinates, and link bending, absent from this
    model, loads the long-lever joints J2 and J3 most. The fit also predicts the data better
    than the published values (mean error 0.309 mm vs the 0.371 mm of this project's
    reproduction), as least squares must.
    """
    Q, F, D = fanuc_data
    res = identify_joint_stiffness(fanuc, FANUC_CSV)
    A, c = dh_fit(Q, F, D)
    np.testing.assert_allclose(res.compliance, c, rtol=1e-9)
    assert res.rank == 6 and not res.unidentifiable and not res.nonpositive
    Ascaled = A / np.linalg.norm(A, axis=0)
    np.testing.assert_allclose(res.condition, np.linalg.cond(Ascaled), rtol=1e-9)
    r = (D.reshape(-1) - A @ c).reshape(-1, 3)
    np.testing.assert_allclose(res.residual_rms, np.sqrt(np.mean(np.sum(r**2, axis=1))),
                               rtol=1e-9)
    np.testing.assert_allclose(res.mean_error, np.linalg.norm(r, axis=1).mean(), rtol=1e-9)
    rel = np.abs(res.stiffness / PUBLISHED - 1)
    assert set(np.argsort(rel)[-2:]) == {1, 5}  # J2 and J6 differ most (data README)
    assert res.mean_error < 0.371e-3


# ----------------------------------------------------------------------------- synthetic fits
def test_noise_free_recovers_spec(fanuc, rng):
    """Deflections from stiffkit.deflection give back the spec's stiffness to 1e-9."""
    q = random_q(fanuc, 20, rng)
    meas = synthetic(fanuc, q, random_wrench(rng, 20), full=True)
    for components in ("translation", "full"):
        res = identify_joint_stiffness(fanuc, meas, components=components)
        np.testing.assert_allclose(res.stiffness, PUBLISHED, rtol=1e-9)
        assert res.rank == 6 and res.residual_rms < 1e-15
    w = np.c_[np.ones((20, 3)), np.full((20, 3), 0.25)]  # per-component weights
    res = identify_joint_stiffness(fanuc, meas, components="full", weights=w)
    np.testing.assert_allclose(res.stiffness, PUBLISHED, rtol=1e-9)


def test_links_multipliers_recovered(planar):
    """vjm deflections of the Gonçalves 2R arm: joint springs 1000 N·m/rad, link multipliers 1."""
    rng = np.random.default_rng(7)
    q = rng.uniform(-2.5, 2.5, size=(12, 2))
    w = np.c_[rng.normal(0, 1, (12, 2)), np.zeros((12, 3)), rng.normal(0, 0.2, 12)]
    meas = synthetic(planar, q, w, method="vjm")
    res = identify_joint_stiffness(planar, meas, links=True)
    assert res.parameter_names == ("joint1", "joint2", "link link1", "link link2")
    np.testing.assert_allclose(res.stiffness, [1000.0, 1000.0], rtol=1e-9)
    np.testing.assert_allclose(res.link_scale, [1.0, 1.0], rtol=1e-9)
    with pytest.raises(stiffkit.InputError, match="links=True"):
        identify_joint_stiffness(stiffkit.load_robot("fanuc_r2000ic"),
                                 FANUC_CSV, links=True)


def test_identified_spec_with_links_round_trip(planar, tmp_path):
    """Truth: the 2R arm with joint springs 1500 and 700 N·m/rad and links of E/2, G/2 (twice as
    compliant). Fitting with the original spec gives multipliers 2; the written spec loads and
    reproduces the truth's vjm deflections (stiffkit's forward model)."""
    spec = planar.spec
    soft = stiffkit.core.materials.Material("soft", spec.links["link1"].material.E / 2,
                                            spec.links["link1"].material.G / 2, 7850.0)
    links = {n: stiffkit.LinkSpec(n, soft, section=ls.section) for n, ls in spec.links.items()}
    joints = {"joint1": stiffkit.JointSpec("joint1", 1500.0),
              "joint2": stiffkit.JointSpec("joint2", 700.0)}
    truth = planar.with_spec(stiffkit.StiffnessSpec(joints, links, tip=spec.tip))
    rng = np.random.default_rng(8)
    q = rng.uniform(-2.5, 2.5, size=(10, 2))
    w = np.c_[rng.normal(0, 1, (10, 2)), np.zeros((10, 3)), rng.normal(0, 0.2, 10)]
    res = identify_joint_stiffness(planar, synthetic(truth, q, w, method="vjm"), links=True)
    np.testing.assert_allclose(res.stiffness, [1500.0, 700.0], rtol=1e-9)
    np.testing.assert_allclose(res.link_scale, [2.0, 2.0], rtol=1e-9)
    out = tmp_path / "planar_identified.stiffness.toml"
    out.write_text(identified_spec_toml(planar, res))
    written = planar.with_spec(out)
    for qs, ws in zip(q, w, strict=True):
        np.testing.assert_allclose(
            stiffkit.deflection(written, qs, ws, method="vjm").displacement,
            stiffkit.deflection(truth, qs, ws, method="vjm").displacement, rtol=1e-9, atol=1e-18)


def test_confidence_interval_coverage(fanuc):
    """200 seeded trials × 6 joints with Gaussian noise: the 95 % intervals hold the true
    stiffness at a rate within 4 binomial standard deviations of 0.95 (overall and per joint).
    """
    rng = np.random.default_rng(11)
    q = random_q(fanuc, 30, rng)
    clean = synthetic(fanuc, q, random_wrench(rng, 30))
    sigma = 0.02 * float(np.abs(clean.displacement).mean())
    hits = np.zeros((200, 6), dtype=bool)
    for t in range(200):
        noisy = clean.with_displacement(clean.displacement + rng.normal(0, sigma, (30, 3)))
        res = identify_joint_stiffness(fanuc, noisy)
        lo, hi = res.stiffness_interval.T
        hits[t] = (lo <= PUBLISHED) & (PUBLISHED <= hi)
    n = hits.size
    assert abs(hits.mean() - 0.95) <= 4 * math.sqrt(0.95 * 0.05 / n)
    assert np.all(np.abs(hits.mean(axis=0) - 0.95) <= 4 * math.sqrt(0.95 * 0.05 / 200))


def test_never_loaded_joint_is_named_not_fitted(fanuc, rng):
    """Vertical forces only: no torque about J1 (a vertical axis), so J1 is unidentifiable;
    the other joints are still recovered exactly from noise-free data."""
    q = random_q(fanuc, 15, rng)
    w = np.zeros((15, 6))
    w[:, 2] = rng.choice([-1000.0, 1000.0], 15)
    res = identify_joint_stiffness(fanuc, synthetic(fanuc, q, w))
    assert set(res.unidentifiable) == {"J1"} and "never loaded" in res.unidentifiable["J1"]
    assert np.isnan(res.stiffness[0]) and np.isnan(res.stiffness_interval[0]).all()
    assert res.rank == 5 and math.isinf(res.condition)
    np.testing.assert_allclose(res.stiffness[1:], PUBLISHED[1:], rtol=1e-9)
    assert "not identifiable" in res.table() and "J1" in res.table()


def test_dependent_joints_are_named(fanuc, rng):
    """With q5 = 0 in every sample the J4 and J6 axes coincide (README DH table): their columns
    are equal, so only c4 + c6 is determined; J1, J2, J3, J5 are recovered exactly."""
    q = random_q(fanuc, 15, rng)
    q[:, 4] = 0.0
    res = identify_joint_stiffness(fanuc, synthetic(fanuc, q, random_wrench(rng, 15)))
    assert set(res.unidentifiable) == {"J4", "J6"}
    assert "J6" in res.unidentifiable["J4"] and "J4" in res.unidentifiable["J6"]
    np.testing.assert_allclose(res.stiffness[[0, 1, 2, 4]], PUBLISHED[[0, 1, 2, 4]], rtol=1e-9)
    assert res.rank == 5 and np.isnan(res.stiffness[[3, 5]]).all()


def test_robust_drops_injected_outlier(fanuc):
    """One sample with a 3 mm measurement blunder (noise 10 µm) is dropped and reported."""
    rng = np.random.default_rng(5)
    q = random_q(fanuc, 25, rng)
    clean = synthetic(fanuc, q, random_wrench(rng, 25))
    d = clean.displacement + rng.normal(0, 1e-5, (25, 3))
    d[7] += [3e-3, -1e-3, 2e-3]
    meas = clean.with_displacement(d)
    plain = identify_joint_stiffness(fanuc, meas)
    robust = identify_joint_stiffness(fanuc, meas, robust=True)
    assert robust.dropped == (7,) and robust.dropped_labels == ("7",)
    assert not robust.used[7] and robust.used.sum() == 24 and robust.rounds >= 1
    assert plain.dropped == ()
    assert np.max(np.abs(robust.stiffness / PUBLISHED - 1)) < np.max(
        np.abs(plain.stiffness / PUBLISHED - 1))
    assert "dropped as outliers: samples 7" in robust.table()


def test_weights_properties(fanuc, rng):
    """Scaling all weights leaves estimates and errors unchanged; zero weight = sample removed."""
    q = random_q(fanuc, 20, rng)
    clean = synthetic(fanuc, q, random_wrench(rng, 20))
    meas = clean.with_displacement(clean.displacement + rng.normal(0, 1e-5, (20, 3)))
    base = identify_joint_stiffness(fanuc, meas)
    scaled = identify_joint_stiffness(fanuc, meas, weights=np.full(20, 7.0))
    np.testing.assert_allclose(scaled.estimate, base.estimate, rtol=1e-10)
    np.testing.assert_allclose(scaled.stiffness_std_error, base.stiffness_std_error, rtol=1e-8)
    w = np.ones(20)
    w[3] = 0.0
    dropped = identify_joint_stiffness(fanuc, meas, weights=w)
    subset = identify_joint_stiffness(fanuc, meas.subset(np.arange(20) != 3))
    np.testing.assert_allclose(dropped.estimate, subset.estimate, rtol=1e-10)
    np.testing.assert_allclose(dropped.covariance, subset.covariance, rtol=1e-8)
    with pytest.raises(stiffkit.InputError, match="weights"):
        identify_joint_stiffness(fanuc, meas, weights=np.ones(5))


def test_nonpositive_compliance_is_flagged(fanuc, rng):
    """Data generated with c6 < 0 (unphysical): J6 is flagged, never given a negative stiffness."""
    q = random_q(fanuc, 12, rng)
    meas0 = synthetic(fanuc, q, random_wrench(rng, 12))
    A = observation_matrix(fanuc, meas0).matrix
    c = 1 / PUBLISHED
    c[5] = -2e-6
    meas = meas0.with_displacement(A @ c + rng.normal(0, 1e-7, (12, 3)))
    res = identify_joint_stiffness(fanuc, meas)
    assert res.nonpositive == ("J6",) and np.isnan(res.stiffness[5])
    assert np.all(np.isfinite(res.stiffness[:5])) and np.all(res.stiffness[:5] > 0)
    assert "c ≤ 0" in res.table()


# ----------------------------------------------------------------------------- design
def _scaled_cond(robot, q, w):
    """Condition of the column-normalised observation matrix, from the DH Jacobian (numpy)."""
    A = np.vstack([(lambda J: J[:3] * (J.T @ ws))(mdh_jacobian(qs))
                   for qs, ws in zip(q, w, strict=True)])
    return np.linalg.cond(A / np.linalg.norm(A, axis=0))


def test_designed_experiment_beats_random(fanuc):
    """The designed experiment is better conditioned than the median of 15 random choices of
    the same size from the same candidates; its reported condition is numpy's."""
    plan = plan_experiment(fanuc, candidates=150, choose=10, loads=1000.0,
                           criterion="condition", seed=3)
    assert len(plan) == 10 and plan.rank == 6
    np.testing.assert_allclose(plan.condition, _scaled_cond(fanuc, plan.q, plan.wrench),
                               rtol=1e-9)
    rng = np.random.default_rng(3)
    cand = rng.uniform([j.lower for j in fanuc.joints], [j.upper for j in fanuc.joints],
                       size=(150, 6))
    np.testing.assert_allclose(cand[plan.candidate_index], plan.q, rtol=0, atol=0)
    loads = np.kron(np.eye(3), [[1000.0], [-1000.0]])
    loads = np.c_[loads, np.zeros((6, 3))]
    random_conds = []
    for _ in range(15):
        pick = rng.choice(150 * 6, size=10, replace=False)
        k, l_ = np.divmod(pick, 6)
        random_conds.append(_scaled_cond(fanuc, cand[k], loads[l_]))
    assert plan.condition < np.median(random_conds)
    d_plan = plan_experiment(fanuc, candidates=150, choose=10, loads=1000.0, seed=3)
    assert d_plan.log_det >= plan.log_det - 1e-9 and d_plan.condition < np.median(random_conds)


def test_plan_template_round_trip(fanuc, tmp_path):
    """The CSV template reads back once filled in; unfilled, it names the empty column."""
    plan = plan_experiment(fanuc, candidates=60, choose=8, seed=1)
    path = plan.write_csv(tmp_path / "plan.csv")
    with pytest.raises(MeasurementError, match=r"row 2, column 'dx': empty cell"):
        read_measurements(path, fanuc)
    d = np.array([stiffkit.deflection(fanuc, q, w).translation
                  for q, w in zip(plan.q, plan.wrench, strict=True)])
    lines = path.read_text().splitlines()
    filled = [lines[0]] + [line.rstrip(",") + "," + ",".join(repr(float(v)) for v in di)
                           for line, di in zip(lines[1:], d, strict=True)]
    path.write_text("\n".join(filled) + "\n")
    res = identify_joint_stiffness(fanuc, path)
    np.testing.assert_allclose(res.stiffness, PUBLISHED, rtol=1e-9)


# ----------------------------------------------------------------------------- CSV errors
HEADER = "q_J1,q_J2,q_J3,q_J4,q_J5,q_J6,fx,fy,fz,mx,my,mz,dx,dy,dz"
ROW = "0.1,0.2,0.3,0.4,0.5,0.6,100,0,0,0,0,0,1e-4,0,0"


@pytest.mark.parametrize("text, message", [
    ("", "empty"),
    (HEADER + "\n", "no samples"),
    (HEADER.replace(",fz", "").replace(",dy", "") + "\n" + ROW, r"missing column\(s\) fz, dy"),
    (HEADER.replace("q_J6", "q_J7") + "\n" + ROW,
     r"q_J7.*valid joint names: J1, J2, J3, J4, J5, J6"),
    (HEADER + "\n" + ROW.replace("100", "abc"), r"row 2, column 'fx': 'abc' is not a number"),
    (HEADER + "\n" + ROW + "\n" + ROW.replace("1e-4", "nan"), r"row 3, column 'dx': NaN"),
    (HEADER + "\n" + ROW.replace(",0.6,", ",,"), r"row 2, column 'q_J6': empty cell"),
    (HEADER + "\n" + ROW + ",7", r"row 2: 16 cells but the header has 15"),
    (HEADER + ",rx,ry\n" + ROW + ",0,0", r"missing rz"),
    (HEADER + ",temperature\n" + ROW + ",20", r"unknown column\(s\) 'temperature'"),
])
def test_csv_errors(fanuc, tmp_path, text, message):
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(MeasurementError, match=message) as info:
        read_measurements(path, fanuc)
    assert "m.csv" in str(info.value)
    assert isinstance(info.value, stiffkit.StiffkitError)


def test_too_few_samples_and_missing_file(fanuc, tmp_path):
    path = tmp_path / "few.csv"
    path.write_text(HEADER + "\n" + ROW + "\n")
    with pytest.raises(MeasurementError, match=r"3 equations for 6 unknowns.*at least 2"):
        identify_joint_stiffness(fanuc, path)
    with pytest.raises(MeasurementError, match="not found"):
        read_measurements(tmp_path / "absent.csv", fanuc)
    with pytest.raises(MeasurementError, match="rx, ry, rz"):
        identify_joint_stiffness(fanuc, FANUC_CSV, components="full")


# ----------------------------------------------------------------------------- CLI
def test_cli_identify_round_trip(tmp_path, capsys):
    """`identify -o` writes a spec that loads with the URDF and carries the fitted values."""
    out = tmp_path / "identified.stiffness.toml"
    assert cli("identify", FANUC_URDF, "--measurements", FANUC_CSV, "--json", "-o", out) == 0
    printed, err = capsys.readouterr()
    d = json.loads(printed)
    assert {"joint_stiffness", "std_error", "rank", "condition", "residual_rms",
            "dropped"} <= set(d)
    assert d["rank"] == 6 and d["dropped"] == [] and "wrote" in err
    robot = stiffkit.load_robot(str(FANUC_URDF), spec=str(out))
    np.testing.assert_allclose(robot.joint_stiffness, [d["joint_stiffness"][f"J{i}"]
                                                       for i in range(1, 7)], rtol=1e-15)
    assert robot.tip_frame == "tool"
    with pytest.raises(stiffkit.InputError, match="--overwrite"):
        cli("identify", FANUC_URDF, "--measurements", FANUC_CSV, "-o", out)
    assert cli("identify", "fanuc_r2000ic", "--measurements", FANUC_CSV, "--robust") == 0
    text = capsys.readouterr()[0]
    assert "N·m/rad" in text and "dropped as outliers" in text and "condition number" in text


def test_cli_plan_experiment(tmp_path, capsys):
    out = tmp_path / "plan.csv"
    assert cli("plan-experiment", "fanuc_r2000ic", "--candidates", 40, "--choose", 8,
               "--seed", 2, "--force", 500, "--moment", 0, "-o", out) == 0
    text = capsys.readouterr()[0]
    assert "condition number" in text and "rad" in text
    assert "candidate loads: ±500 N along world x, y, z\n" in text
    header = out.read_text().splitlines()[0].split(",")
    assert header[:2] == ["sample", "q_J1"] and header[-3:] == ["dx", "dy", "dz"]
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    forces = np.array([[float(v) for v in r[7:10]] for r in rows])
    np.testing.assert_allclose(np.abs(forces).sum(axis=1), 500.0)
    # with moments: every row is one force of 500 N or one moment of 80 N·m along an axis
    assert cli("plan-experiment", "fanuc_r2000ic", "--candidates", 40, "--choose", 8,
               "--seed", 2, "--force", 500, "--moment", 80, "-o", out, "--overwrite") == 0
    assert "±500 N along world x, y, z and ±80 N·m about them" in capsys.readouterr()[0]
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    w = np.abs(np.array([[float(v) for v in r[7:13]] for r in rows]))
    assert np.all(np.count_nonzero(w, axis=1) == 1)
    assert set(w.sum(axis=1)) <= {500.0, 80.0}


# ----------------------------------------------------------------------------- plan checks
def test_plan_names_the_joint_it_cannot_identify(ur5):
    """UR5 measured by translation at tool0: tool0 lies on wrist_3's axis (distance from the
    axis computed here from Pinocchio's placements), so a force there does not load wrist_3 and
    its rotation does not move the point. The plan warns and names it; measuring rotations too,
    with the default loads (moments included), identifies all six joints."""
    import warnings

    import pinocchio as pin

    from stiffkit.identification.design import PlanWarning

    model, data = ur5.model, ur5.model.createData()
    q = np.array([0.3, -1.0, 1.2, -0.8, 0.5, 0.2])
    pin.framesForwardKinematics(model, data, q)
    oMj = data.oMi[model.getJointId("wrist_3_joint")]
    axis = oMj.rotation @ ur5.joint("wrist_3_joint").axis
    p = data.oMf[model.getFrameId("tool0")].translation
    assert np.linalg.norm(np.cross(p - oMj.translation, axis)) < 1e-12
    with pytest.warns(PlanWarning, match=r"only 5 of 6 .*wrist_3_joint: its motion does not "
                      r"move the measured translation of 'tool0'.*components='full'"):
        plan = plan_experiment(ur5, candidates=60, choose=12)
    assert plan.rank == 5 and list(plan.unidentifiable) == ["wrist_3_joint"]
    assert "NOT IDENTIFIABLE: wrist_3_joint" in plan.table()
    assert plan.to_dict()["unidentifiable"] == dict(plan.unidentifiable)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlanWarning)
        full = plan_experiment(ur5, candidates=60, choose=12, components="full")
    assert full.rank == 6 and not full.unidentifiable and np.isfinite(full.condition)
    with pytest.warns(PlanWarning, match=r"no candidate load acts on it .*apply moments too"):
        plan_experiment(ur5, candidates=60, choose=12, components="full", loads=50.0)


def test_default_probe_load_suits_the_robot(ur5, tmp_path):
    """The default force is a fifth of the robot's weight (masses summed here from the URDF
    text, g = 9.81 m/s²) rounded down to two digits: 41 N for the UR5, below its rated
    payload of 5 kg (49 N, Universal Robots' UR5 data sheet) where 1000 N was 20 times over.
    Moments: that force at a tenth of the robot's size. A URDF without masses asks for one."""
    import xml.etree.ElementTree as ET

    from stiffkit.identification.design import default_probe_force, probe_loads

    mass = sum(float(m.get("value")) for m in ET.fromstring(ur5.source.xml).iter("mass"))
    weight = mass * 9.81
    force = default_probe_force(ur5)
    assert force == 41.0 and force <= 0.2 * weight < force + 1.0 and force < 5 * 9.81
    w = probe_loads(ur5)
    np.testing.assert_array_equal(np.abs(w[:6, :3]).sum(axis=1), force)
    lever = 0.1 * ur5.length_scale
    assert np.all(w[:6, 3:] == 0) and np.all(w[6:, :3] == 0)
    assert 0.99 * force * lever <= np.abs(w[6:, 3:]).sum(axis=1).min() <= force * lever
    assert probe_loads(ur5, moment=0).shape == (6, 6)
    bare = stiffkit.load_robot('<robot name="bare"><link name="a"/><link name="b"/>'
                               '<joint name="j" type="continuous"><parent link="a"/>'
                               '<child link="b"/><axis xyz="0 0 1"/></joint></robot>')
    with pytest.raises(stiffkit.InputError, match=r"no masses .*--force N"):
        default_probe_force(bare)


def test_readme_plan_experiment_example_is_full_rank(capsys):
    """The README's plan-experiment command identifies every joint, and says so."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    line = next(s for s in readme.splitlines() if s.startswith("stiffkit plan-experiment"))
    argv = line.split("#")[0].split()[2:]
    assert argv[:1] == ["ur5"]
    assert cli("plan-experiment", *argv) == 0
    out = capsys.readouterr()[0]
    assert "rank 6 of 6" in out and "NOT IDENTIFIABLE" not in out
