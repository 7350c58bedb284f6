"""Uncertainty in task space: confidence-bound posture objectives and the band along a path.

Independent references: the displacement covariance of ``stiffkit.deflection(...,
uncertainty=True)`` (the closed-form basis ``B_p``) against the bound's central differences
through rebuilt robots; the map's ``k_min_std`` (eigenvector formula,
:mod:`stiffkit.uncertainty.maps`); the one-sided Student t quantile from scipy.stats; the
Monte Carlo band of ``|δp|`` against the delta method within its sampling error.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

import stiffkit
from stiffkit.errors import InputError
from stiffkit.identification import identify_joint_stiffness
from stiffkit.task import (
    Deflection,
    MinStiffness,
    PathData,
    make_objective,
    optimize_posture,
    plan_path,
    pose_of,
)
from stiffkit.task.evaluation import Evaluation
from stiffkit.uncertainty import identified_robot
from stiffkit.uncertainty.task import ConfidenceBound, path_band

Q0 = np.radians([10, 20, -10, 30, -40, 20])
W = np.array([200.0, 100.0, -400.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def robot():
    fanuc = stiffkit.load_robot("fanuc_r2000ic")
    csv = stiffkit.sources.bundled_dir() / "fanuc_r2000ic.measurements.csv"
    return identified_robot(fanuc, identify_joint_stiffness(fanuc, csv))


def test_deflection_bound_equals_delta_method(robot):
    """``|nᵀ δp| + t_dof(0.95) √(nᵀ Σ_δp n)`` at five configurations at once, Σ_δp from
    deflection(uncertainty=True); the bound of a maximised k_min is k_min − t σ with σ the
    map's k_min_std."""
    pytest.importorskip("xarray")
    from stiffkit.maps import stiffness_map
    rng = np.random.default_rng(2)
    q = Q0 + rng.normal(0, 0.2, (5, 6))
    n = np.array([0.3, -0.2, 0.9]) / np.linalg.norm([0.3, -0.2, 0.9])
    bound = ConfidenceBound(Deflection(W, direction=n))
    assert bound.name == "deflection_ucb95" and bound.sense == "min" and bound.unit == "m"
    got = bound.values(Evaluation(robot, "tool", "joints", q))
    t = stats.t.ppf(0.95, robot.spec.uncertainty.dof)
    for k in range(5):
        d = stiffkit.deflection(robot, q[k], W, uncertainty=True)
        sd = math.sqrt(n @ d.displacement_covariance[:3, :3] @ n)
        assert got[k] == pytest.approx(abs(n @ d.translation) + t * sd, rel=1e-7)
    lcb = ConfidenceBound(MinStiffness(), level=0.9)
    assert lcb.name == "k_min_lcb90" and lcb.sense == "max"
    got = lcb.values(Evaluation(robot, "tool", "joints", q))
    ds = stiffness_map(robot, q, uncertainty=True, progress=False)
    t90 = stats.t.ppf(0.9, robot.spec.uncertainty.dof)
    np.testing.assert_allclose(got, ds.k_min.values - t90 * ds.k_min_std.values, rtol=1e-6)


def test_posture_minimises_the_bound(robot):
    """optimize_posture with the bound: its optimum's bound is no worse than the bound at the
    posture that minimises the mean (and the registered name gives the same objective)."""
    target = pose_of(robot, Q0)
    mean = optimize_posture(robot, target, free_axis="z", objective=Deflection(W),
                            reference=Q0)
    ucb = optimize_posture(robot, target, free_axis="z", objective=ConfidenceBound(Deflection(W)),
                           reference=Q0)
    bound = ConfidenceBound(Deflection(W))
    at = bound.values(Evaluation(robot, "tool", "joints", np.array([ucb.q, mean.q])))
    assert ucb.value == pytest.approx(at[0], rel=1e-9)
    assert at[0] <= at[1] * (1 + 1e-9)
    assert ucb.value > mean.value  # the bound lies above the mean
    named = make_objective("deflection_ucb")
    assert isinstance(named, ConfidenceBound) and named.objective.name == "deflection"
    with pytest.raises(InputError, match=r"in \(0, 1\)"):
        ConfidenceBound(Deflection(W), level=1.2)


def test_path_band(robot):
    """Along a 12-waypoint line: the per-component std equals deflection(uncertainty=True) at
    each chosen posture; the Monte Carlo std of |δp| agrees with the delta method within 4
    standard errors of a variance (√(2/(N−1)) relative); the plot shades the band."""
    T0 = pose_of(robot, Q0)
    n = 12
    pos = T0[:3, 3] + np.linspace(0, 1, n)[:, None] * np.array([0.0, 0.3, 0.0])
    data = PathData(pos, np.tile(T0[:3, 2], (n, 1)), None, np.tile(W, (n, 1)))
    res = plan_path(robot, data, objective="deflection_ucb")
    band = path_band(robot, res, samples=4000, seed=5)
    for k in (0, n - 1):
        d = stiffkit.deflection(robot, res.q[k], W, uncertainty=True)
        np.testing.assert_allclose(band.std[k], d.displacement_std, rtol=1e-9, atol=1e-18)
        np.testing.assert_allclose(band.interval[k], d.confidence_interval, rtol=1e-9,
                                   atol=1e-15)
    tol = 4 * math.sqrt(2 / (band.samples - 1))
    assert np.all(np.abs(band.magnitude_std**2 / band.magnitude_delta_std**2 - 1) <= tol)
    assert np.all(band.magnitude_interval[:, 0] < band.magnitude)
    assert np.all(band.magnitude < band.magnitude_interval[:, 1])
    pytest.importorskip("matplotlib")
    import matplotlib
    matplotlib.use("Agg")
    ax = band.plot()
    assert ax.collections and "band" in ax.get_legend_handles_labels()[1][0]
    no_wrench = plan_path(robot, PathData(pos, np.tile(T0[:3, 2], (n, 1)), None, None))
    with pytest.raises(InputError, match="no process wrench"):
        path_band(robot, no_wrench)
