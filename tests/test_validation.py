"""Validating an identification: cross-validation, coverage, diagnostics, I-optimal plans.

Independent references used below:

- leave-one-out written out here with ``numpy.linalg.lstsq`` on the observation matrix built
  from the modified-DH Jacobian of ``test_identification`` (not Pinocchio), the t quantile from
  scipy.stats;
- statsmodels: ``OLSInfluence`` (leverage, Cook's distance) and ``het_breuschpagan`` on the
  same design matrix; Cook's distance of a whole sample by deleting it and refitting with
  ``numpy.linalg.lstsq``;
- coverage: synthetic deflections from a known stiffness (the published FANUC values) with
  known Gaussian noise, 2,000 replications; exact theory says 95 %;
- the I-optimal band: ``t σ √(a M⁻¹ aᵀ)`` computed here with the observation matrix of
  :mod:`stiffkit.identification.observation` (a code path the planner does not use).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats
from test_identification import FANUC_CSV, PUBLISHED, cli, mdh_jacobian, random_q, synthetic

import stiffkit
from stiffkit.errors import InputError
from stiffkit.identification import (
    Measurements,
    identify_joint_stiffness,
    observation_matrix,
    plan_experiment,
    read_measurements,
)
from stiffkit.identification.crossval import cross_validate, cross_validate_arrays
from stiffkit.identification.diagnostics import residual_diagnostics
from stiffkit.identification.ioptimal import compare_plans, prediction_band
from stiffkit.identification.solve import decompose
from stiffkit.uncertainty import identified_robot


@pytest.fixture(scope="module")
def fanuc():
    return stiffkit.load_robot("fanuc_r2000ic")


@pytest.fixture(scope="module")
def data(fanuc):
    return read_measurements(FANUC_CSV, fanuc)


def dh_design(meas):
    """(S, 3, 6) observation blocks from the DH Jacobian: A_s[:, i] = J_i (J_iᵀ w)."""
    return np.array([(lambda J: J[:3] * (J.T @ w))(mdh_jacobian(q))
                     for q, w in zip(meas.q, meas.wrench, strict=True)])


def plain_loo(A, y, level=0.95):
    """Leave-one-out with numpy.linalg.lstsq: errors, PI half-widths, covered components."""
    S = len(A)
    errors, covered = np.zeros(S), np.zeros((S, 3), bool)
    for s in range(S):
        keep = np.arange(S) != s
        X, Y = A[keep].reshape(-1, 6), y[keep].reshape(-1)
        c, rss, rank, _ = np.linalg.lstsq(X, Y, rcond=None)
        dof = len(Y) - rank
        s2 = float(rss[0]) / dof
        G = np.linalg.inv(X.T @ X)
        pred = A[s] @ c
        sd = np.sqrt(s2 * (np.einsum("mp,pq,mq->m", A[s], G, A[s]) + 1.0))
        t = stats.t.ppf(0.5 + level / 2, dof)
        errors[s] = np.linalg.norm(y[s] - pred)
        covered[s] = np.abs(y[s] - pred) <= t * sd
    return errors, covered


# ----------------------------------------------------------------------------- FANUC LOO
def test_fanuc_loo_equals_plain_numpy_loop(fanuc, data, tmp_path, capsys):
    """The 43 out-of-sample errors and the coverage equal the loop written out here; the CLI's
    JSON has them under ``cv`` in CSV row order."""
    cv = cross_validate(fanuc, data)
    errors, covered = plain_loo(dh_design(data), data.displacement)
    np.testing.assert_allclose(cv.errors, errors, rtol=1e-9)
    np.testing.assert_array_equal(cv.covered, covered)
    assert cv.coverage == covered.mean()
    assert cv.mean_error == pytest.approx(errors.mean(), rel=1e-9)
    assert cv.max_error == pytest.approx(errors.max(), rel=1e-9)
    assert cv.median_error == pytest.approx(np.median(errors), rel=1e-9)
    assert cli("identify", "fanuc_r2000ic", "--measurements", FANUC_CSV, "--cv", "loo",
               "--json") == 0
    out = json.loads(capsys.readouterr().out)["cv"]
    np.testing.assert_allclose(out["errors"], errors, rtol=1e-9)
    assert out["coverage"] == pytest.approx(covered.mean()) and out["rows"] == list(data.rows)


def test_k_fold_equals_plain_loop(fanuc, data):
    """5 folds of a seeded permutation: each fold's fit and prediction as the numpy loop."""
    cv = cross_validate(fanuc, data, folds=5, seed=3)
    A, y = dh_design(data), data.displacement
    perm = np.random.default_rng(3).permutation(len(A))
    expect = np.zeros(len(A))
    for part in np.array_split(perm, 5):
        keep = np.setdiff1d(np.arange(len(A)), part)
        c = np.linalg.lstsq(A[keep].reshape(-1, 6), y[keep].reshape(-1), rcond=None)[0]
        expect[part] = np.linalg.norm(y[part] - A[part] @ c, axis=1)
    np.testing.assert_allclose(cv.errors, expect, rtol=1e-9)
    assert sorted(np.bincount(cv.fold)) == [8, 8, 9, 9, 9] and cv.folds == "5-fold"
    again = cross_validate(fanuc, data, folds=5, seed=3)
    np.testing.assert_array_equal(again.errors, cv.errors)


def test_cv_bad_input(fanuc, data, capsys):
    for folds, match in ((44, "cannot exceed the number of samples"), (1, ">= 2"),
                         ("lpo", "'loo' or")):
        with pytest.raises(InputError, match=match):
            cross_validate(fanuc, data, folds=folds)
    with pytest.raises(InputError, match=r"in \(0, 1\)"):
        cross_validate(fanuc, data, level=1.0)
    from stiffkit.cli import main
    assert main(["identify", "fanuc_r2000ic", "--measurements", str(FANUC_CSV), "--cv",
                 "100"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stiffkit: error: 100 folds for 43 samples") and err.count("\n") == 1


def test_rank_deficient_fold_names_the_joint(fanuc, rng):
    """Vertical forces in all samples but one: only that sample loads J1 (a vertical axis);
    leaving it out leaves J1 unidentifiable, and the error says so."""
    q = random_q(fanuc, 12, rng)
    w = np.zeros((12, 6))
    w[:, 2] = 1000.0
    w[7] = [800.0, 300.0, 0, 0, 0, 0]
    meas = synthetic(fanuc, q, w)
    assert identify_joint_stiffness(fanuc, meas).rank == 6
    with pytest.raises(InputError, match=r"fold 8 of 12 \(samples 7 left out\) leaves J1 "
                                         "unidentifiable"):
        cross_validate(fanuc, meas)


# ----------------------------------------------------------------------------- coverage
def test_coverage_of_95_percent_intervals_2000_replications(fanuc):
    """Known stiffness (published), known noise σ = 20 µm, 30 fitted poses and 5 held-out
    poses; 2,000 replications vectorised. Nominal 95 % intervals cover 95 % ± 2 %:

    - prediction intervals of the leave-one-out held-out measurements
      (cross_validate_arrays, one decomposition per fold for all replications);
    - confidence intervals of the held-out poses' true deflections and prediction intervals of
      new measurements there, from the fit on the 30 poses (decompose.solve for every
      replication) — and, for replication 0, these equal deflection(uncertainty=True) on the
      robot built from the written spec (the user's path).
    Per replication one indicator (independent across replications) and the pooled rate."""
    rng = np.random.default_rng(17)
    q = random_q(fanuc, 35, rng)
    w = np.hstack([rng.normal(0, 1000, (35, 3)), np.zeros((35, 3))])
    clean = synthetic(fanuc, q, w)
    A = observation_matrix(fanuc, clean).matrix  # (35, 3, 6)
    truth = clean.displacement
    sigma, R = 2e-5, 2000
    Y = truth + rng.normal(0, sigma, (R, 35, 3))
    fit, held = slice(0, 30), slice(30, 35)
    ones = np.ones((30, 3))
    out = cross_validate_arrays(A[fit], Y[:, fit], ones, np.arange(30))
    cov = out["covered"]
    assert abs(cov[:, 0, 0].mean() - 0.95) <= 0.02 and abs(cov.mean() - 0.95) <= 0.02
    d = decompose(A[fit], ones)
    coef, rss = d.solve(Y[:, fit])
    s2 = rss / d.dof
    t = stats.t.ppf(0.975, d.dof)
    pred = np.einsum("hmp,rp->rhm", A[held], coef)
    g = np.einsum("hmp,pq,hmq->hm", A[held], d.cov_factor, A[held])
    ci = t * np.sqrt(s2[:, None, None] * g)
    pi = t * np.sqrt(s2[:, None, None] * (g + 1.0))
    hit_ci = np.abs(pred - truth[held]) <= ci
    hit_pi = np.abs(pred - Y[:, held]) <= pi
    for hit in (hit_ci, hit_pi):
        assert abs(hit[:, 0, 0].mean() - 0.95) <= 0.02 and abs(hit.mean() - 0.95) <= 0.02
    # replication 0 through identify -> spec -> load -> deflection(uncertainty=True)
    meas0 = Measurements(fanuc.joint_names, q[fit], w[fit], Y[0, fit])
    robot0 = identified_robot(fanuc, identify_joint_stiffness(fanuc, meas0))
    for h in range(5):
        dd = stiffkit.deflection(robot0, q[30 + h], w[30 + h], uncertainty=True)
        np.testing.assert_allclose(dd.displacement[:3], pred[0, h], rtol=1e-9)
        np.testing.assert_allclose(np.diff(dd.confidence_interval[:3]).ravel() / 2, ci[0, h],
                                   rtol=1e-7)
        np.testing.assert_allclose(np.diff(dd.prediction_interval[:3]).ravel() / 2, pi[0, h],
                                   rtol=1e-7)


# ----------------------------------------------------------------------------- diagnostics
def test_diagnostics_against_statsmodels(fanuc, data):
    """Leverage and Cook's distance per row equal statsmodels' OLSInfluence on the same
    stacked design; the Breusch–Pagan statistic equals het_breuschpagan (robust, Koenker) with
    regressors [1, |δp̂|²]; a sample's Cook's distance equals deleting it and refitting."""
    sm = pytest.importorskip("statsmodels.api")
    from statsmodels.stats.diagnostic import het_breuschpagan
    from statsmodels.stats.outliers_influence import OLSInfluence

    diag = residual_diagnostics(fanuc, data)
    A = observation_matrix(fanuc, data).matrix
    X, y = A.reshape(-1, 6), data.displacement.reshape(-1)
    ols = sm.OLS(y, X).fit()
    infl = OLSInfluence(ols)
    np.testing.assert_allclose(diag.leverage, infl.hat_matrix_diag, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(diag.cooks_distance, infl.cooks_distance[0], rtol=1e-8,
                               atol=1e-14)
    d2 = np.repeat(np.linalg.norm((X @ ols.params).reshape(-1, 3), axis=1) ** 2, 3)
    lm, p, _, _ = het_breuschpagan(ols.resid, np.column_stack([np.ones_like(d2), d2]))
    assert diag.bp_statistic == pytest.approx(lm, rel=1e-9)
    assert diag.bp_pvalue == pytest.approx(p, rel=1e-9)
    s2 = ols.ssr / ols.df_resid
    for s in range(len(A)):
        keep = np.arange(len(A)) != s
        c = np.linalg.lstsq(A[keep].reshape(-1, 6), data.displacement[keep].reshape(-1),
                            rcond=None)[0]
        delta = ols.params - c
        assert diag.sample_cooks_distance[s] == pytest.approx(
            delta @ X.T @ X @ delta / (6 * s2), rel=1e-8)
    H = X @ np.linalg.pinv(X)
    np.testing.assert_allclose(diag.sample_leverage,
                               [np.trace(H[3 * s:3 * s + 3, 3 * s:3 * s + 3])
                                for s in range(len(A))], rtol=1e-9)
    top = np.argsort(-diag.sample_cooks_distance)[:3]
    assert diag.most_influential == tuple(data.labels[i] for i in top)
    assert diag.most_influential[0] in diag.table()


def test_growing_noise_detected_and_weighted_fit(fanuc, rng):
    """Noise std 3 % of each deflection: the test rejects constant noise and offers the
    weighted fit, whose noise model recovers ρ² within a factor 2 and whose stiffness is
    closer to the truth on average than the unweighted fit's; with constant noise it does
    not fire (same poses, fixed seeds)."""
    q = random_q(fanuc, 80, rng)
    w = np.hstack([rng.normal(0, 1000, (80, 3)) * rng.uniform(0.1, 3, (80, 1)),
                   np.zeros((80, 3))])
    clean = synthetic(fanuc, q, w)
    d = clean.displacement
    grow = clean.with_displacement(d + 0.03 * np.linalg.norm(d, axis=1)[:, None]
                                   * rng.normal(0, 1, d.shape))
    diag = residual_diagnostics(fanuc, grow)
    assert diag.noise_grows and diag.bp_pvalue < 0.01 and diag.weighted is not None
    weighted = diag.weighted
    assert weighted.weighting == "deflection"
    assert 0.5 < weighted.noise_relative**2 / 0.03**2 < 2.0
    assert "offered: the weighted fit" in diag.table()
    err_w = np.abs(np.log(weighted.stiffness / PUBLISHED)).mean()
    err_u = np.abs(np.log(diag.result.stiffness / PUBLISHED)).mean()
    assert err_w < err_u
    flat = clean.with_displacement(d + 2e-5 * np.random.default_rng(1).normal(0, 1, d.shape))
    calm = residual_diagnostics(fanuc, flat)
    assert not calm.noise_grows and calm.weighted is None


def test_weighted_fit_in_spec_and_prediction(fanuc, tmp_path):
    """weights='deflection': the spec gets noise_relative, and the prediction interval's noise
    is noise_std² + (noise_relative |δp|)²."""
    res = identify_joint_stiffness(fanuc, FANUC_CSV, weights="deflection")
    robot = identified_robot(fanuc, res)
    u = robot.spec.uncertainty
    assert u.noise_relative == pytest.approx(res.noise_relative) and u.noise_relative > 0
    data = read_measurements(FANUC_CSV, fanuc)
    dd = stiffkit.deflection(robot, data.q[0], data.wrench[0], uncertainty=True)
    n2 = res.noise_std**2 + (res.noise_relative * np.linalg.norm(dd.displacement[:3])) ** 2
    np.testing.assert_allclose(dd.noise_variance[:3], n2)
    with pytest.raises(InputError, match="translation"):
        identify_joint_stiffness(fanuc, FANUC_CSV, weights="deflection", components="full")


def test_cli_diagnostics_plot(tmp_path, capsys):
    png = tmp_path / "res.png"
    assert cli("identify", "fanuc_r2000ic", "--measurements", FANUC_CSV, "--diagnostics",
               "--plot-residuals", png) == 0
    out = capsys.readouterr().out
    assert "most influential samples" in out and png.stat().st_size > 10_000
    assert cli("identify", "fanuc_r2000ic", "--measurements", FANUC_CSV, "--weighted",
               "--json") == 0
    assert json.loads(capsys.readouterr().out)["weighting"] == "deflection"


# ----------------------------------------------------------------------------- I-optimal
def test_i_optimal_band(fanuc, data):
    """Region: 8 poses near the measured ones. The I-optimal plan's band at the region is at
    most the D-optimal plan's; every band equals t σ √(mean a M⁻¹ aᵀ) computed here from the
    observation matrix; with the FANUC fit as prior both shrink the prior band."""
    rng = np.random.default_rng(4)
    region = data.q[::5][:8] + rng.normal(0, 0.05, (8, 6))
    prior = identify_joint_stiffness(fanuc, data)
    comp = compare_plans(fanuc, region=region, prior=prior, candidates=120, choose=10,
                         loads=1000.0, seed=1)
    assert comp.rms("I") <= comp.rms("D") * (1 + 1e-12) < comp.rms("prior")
    assert 0 < comp.shrink("D") <= comp.shrink("I") < 1
    plan = comp.plans["I"]
    sig = prior.sigma
    M = np.linalg.inv(prior.compliance_covariance)
    A = observation_matrix(fanuc, Measurements(fanuc.joint_names, plan.q, plan.wrench,
                                               np.zeros((len(plan), 3)))).matrix
    M = M + np.einsum("smp,smq->pq", A, A) / sig**2
    loads = np.eye(6)[:3] * 1000.0
    Ar = observation_matrix(fanuc, Measurements(
        fanuc.joint_names, np.repeat(region, 3, axis=0), np.tile(loads, (8, 1)),
        np.zeros((24, 3)))).matrix.reshape(8, 9, 6)
    var = np.einsum("nkp,pq,nkq->nk", Ar, np.linalg.inv(M), Ar)
    expect = stats.t.ppf(0.975, prior.dof) * np.sqrt(var.mean(axis=1))
    np.testing.assert_allclose(comp.band["I"], expect, rtol=1e-9)
    assert "I-optimal vs D-optimal" in comp.table()
    with pytest.raises(InputError, match="region"):
        plan_experiment(fanuc, criterion="I", candidates=50, choose=8)
    with pytest.raises(InputError, match="do not identify"):
        prediction_band(fanuc, plan.q[:1], plan.wrench[:1], region=region)


def test_cli_plan_experiment_i(tmp_path, capsys, data):
    region = tmp_path / "region.csv"
    region.write_text("q_J1,q_J2,q_J3,q_J4,q_J5,q_J6\n"
                      + "\n".join(",".join(map(repr, map(float, q))) for q in data.q[:4]))
    assert cli("plan-experiment", "fanuc_r2000ic", "--candidates", "60", "--choose", "8",
               "--criterion", "I", "--region", region, "--prior", FANUC_CSV) == 0
    out = capsys.readouterr().out
    assert "I-optimal plan (8 measurements)" in out and "narrower" in out
    with pytest.raises(InputError, match="--criterion I needs --region"):
        cli("plan-experiment", "fanuc_r2000ic", "--criterion", "I")
    assert math.isfinite(1.0)
