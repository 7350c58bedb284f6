"""Uncertainty in the spec and its propagation to compliances, deflections and maps.

Independent references used below:

- the planar 2R arm's Jacobian written out by hand (``J_1 = (−y, x)``, ``J_2 = (−(y − y_1),
  x − x_1)``, rotations about z) and the covariance of ``δx = Σ c_i τ_i J_i`` and of
  ``C_xx = Σ c_i J_ix²`` expanded term by term (no matrix products);
- Monte Carlo with ≥ 1e5 seeded draws through a second route: ``C(θ) = J diag(θ) Jᵀ`` from
  Pinocchio's frame Jacobian in the test, or the robot rebuilt with every draw's values
  (``stiffkit.deflection`` on it), compared within 4 Monte Carlo standard errors;
- the delta method by finite differences through the rebuilt robot (``propagate`` with
  ``linear=True``) against the closed-form basis ``B_p``;
- Student's t quantile from scipy.stats for the intervals.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

import stiffkit
from stiffkit.errors import InputError, SpecError, SpecMissing
from stiffkit.identification import identify_joint_stiffness, read_measurements
from stiffkit.identification.spec_writer import identified_spec_toml
from stiffkit.uncertainty import (
    ComplianceParameters,
    SpecUncertainty,
    UncertainDeflection,
    UncertaintyOptions,
    identified_robot,
    propagate,
    propagate_function,
)

L = 0.3  # m, the planar 2R links (urdf/planar_2r.urdf)
SIGMA_C = np.array([[1.0e-8, 3.0e-9], [3.0e-9, 4.0e-8]])  # rad²/(N·m)², c = 1e-3 rad/(N·m)


def planar_with(planar, extra: str):
    """The 2R arm with a spec whose text ends with ``extra``."""
    text = (
        "[joints.joint1]\nstiffness = 1000.0\n[joints.joint2]\nstiffness = 1000.0\n"
        "[materials.steel_goncalves]\nE = 2.0e11\nG = 7.7e10\ndensity = 7850.0\n"
        "[links.link1]\nmaterial = \"steel_goncalves\"\n"
        "section = { shape = \"circle\", diameter = 0.005 }\n"
        "[links.link2]\nmaterial = \"steel_goncalves\"\n"
        "section = { shape = \"circle\", diameter = 0.005 }\n"
        "[tip]\nframe = \"tip\"\n" + extra)
    return planar.with_spec(stiffkit.StiffnessSpec.from_toml(text))


def covariance_toml(names, cov, **extra) -> str:
    rows = ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in cov)
    out = f"[uncertainty]\nparameters = {list(names)!r}\ncovariance = [{rows}]\n".replace("'", '"')
    return out + "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in extra.items())


@pytest.fixture(scope="module")
def planar_unc():
    robot = stiffkit.load_robot("planar_2r")
    return planar_with(robot, covariance_toml(["joint1", "joint2"], SIGMA_C, noise_std=2e-5,
                                              dof=40))


@pytest.fixture(scope="module")
def fanuc_identified():
    robot = stiffkit.load_robot("fanuc_r2000ic")
    meas = read_measurements(stiffkit.sources.bundled_dir() / "fanuc_r2000ic.measurements.csv",
                             robot)
    res = identify_joint_stiffness(robot, meas)
    return robot, meas, res, identified_robot(robot, res)


# ----------------------------------------------------------------------------- 2-joint formula
def hand_jacobian(q):
    x1, y1 = L * math.cos(q[0]), L * math.sin(q[0])
    x, y = x1 + L * math.cos(q[0] + q[1]), y1 + L * math.sin(q[0] + q[1])
    return (-y, x), (-(y - y1), x - x1)


@pytest.mark.parametrize("q", [(0.7, -1.1), (math.pi / 2, -math.pi / 2), (-0.3, 2.0)])
def test_two_joint_arm_explicit_formula(planar_unc, q):
    """δx = c1 τ1 J1 + c2 τ2 J2 (τ_i = J_i·f): variances and covariances written out, the
    rotation δφz = c1 τ1 + c2 τ2, and Var C_xx = J1x⁴ Σ11 + 2 J1x² J2x² Σ12 + J2x⁴ Σ22."""
    f = np.array([3.0, -2.0])
    (j1x, j1y), (j2x, j2y) = hand_jacobian(q)
    t1, t2 = j1x * f[0] + j1y * f[1], j2x * f[0] + j2y * f[1]
    s11, s12, s22 = SIGMA_C[0, 0], SIGMA_C[0, 1], SIGMA_C[1, 1]
    var_x = t1**2 * j1x**2 * s11 + 2 * t1 * t2 * j1x * j2x * s12 + t2**2 * j2x**2 * s22
    var_y = t1**2 * j1y**2 * s11 + 2 * t1 * t2 * j1y * j2y * s12 + t2**2 * j2y**2 * s22
    cov_xy = (t1**2 * j1x * j1y * s11 + t1 * t2 * (j1x * j2y + j2x * j1y) * s12
              + t2**2 * j2x * j2y * s22)
    var_rz = t1**2 * s11 + 2 * t1 * t2 * s12 + t2**2 * s22
    var_cxx = j1x**4 * s11 + 2 * j1x**2 * j2x**2 * s12 + j2x**4 * s22
    for method in ("joints", "vjm", "components"):  # the covariance names joints only
        d = stiffkit.deflection(planar_unc, q, [f[0], f[1], 0, 0, 0, 0], method=method,
                                uncertainty=True)
        P = d.displacement_covariance
        scale = max(var_x, var_y)
        np.testing.assert_allclose([P[0, 0], P[1, 1], P[0, 1], P[1, 0]],
                                   [var_x, var_y, cov_xy, cov_xy], rtol=1e-10, atol=1e-12 * scale)
        np.testing.assert_allclose(P[5, 5], var_rz, rtol=1e-10)
        assert np.all(P[2] == 0) and np.all(P[:, 3:5] == 0)  # z, rx, ry do not move
        np.testing.assert_allclose(d.compliance_covariance[0, 0, 0, 0], var_cxx, rtol=1e-10)
        assert d.propagation.method == "delta" and d.propagation.linear
    k = stiffkit.cartesian_stiffness(planar_unc, q, uncertainty=True)
    np.testing.assert_allclose(k.compliance_std[0, 0], math.sqrt(var_cxx), rtol=1e-10)
    cov4 = k.compliance_covariance
    np.testing.assert_allclose(cov4, cov4.transpose(2, 3, 0, 1), atol=0)
    np.testing.assert_allclose(cov4, cov4.transpose(1, 0, 2, 3), rtol=1e-12, atol=1e-30)


def test_intervals_t_quantile_and_noise(planar_unc):
    """Confidence: δx ± t_40(0.975) σ; prediction adds noise_std² [m²] (translations only:
    the spec gives no rotation noise, so those rows are NaN)."""
    q, w = (0.7, -1.1), [3.0, -2.0, 0, 0, 0, 0]
    d = stiffkit.deflection(planar_unc, q, w, uncertainty=UncertaintyOptions(confidence=0.9))
    t = stats.t.ppf(0.95, 40)
    sd = np.sqrt(np.diag(d.displacement_covariance))
    np.testing.assert_allclose(d.confidence_interval[:, 0], d.displacement - t * sd)
    np.testing.assert_allclose(d.confidence_interval[:, 1], d.displacement + t * sd)
    pred = np.sqrt(sd[:3] ** 2 + 2e-5**2)
    np.testing.assert_allclose(d.prediction_interval[:3, 1], d.displacement[:3] + t * pred)
    assert np.isnan(d.prediction_interval[3:]).all()
    assert d.confidence == 0.9 and "90 %" in d.summary()
    out = d.to_dict()["uncertainty"]
    assert out["confidence"] == 0.9 and out["prediction_interval"][3] == [None, None]


# ----------------------------------------------------------------------------- delta vs MC
def test_delta_equals_monte_carlo_1e5_fanuc(fanuc_identified):
    """FANUC, identified covariance: the exact delta-method Cov(δx) equals Monte Carlo with
    100,000 seeded draws of c through C(θ) = J diag(θ) Jᵀ built here from Pinocchio's
    Jacobian (no positivity rejection: the output is linear), within 4 standard errors."""
    robot, meas, res, ident = fanuc_identified
    q, w = meas.q[5], meas.wrench[5]
    d = stiffkit.deflection(ident, q, w, uncertainty=True)
    J = stiffkit.KinematicState(ident, q).frame_jacobian("tool", "LOCAL_WORLD_ALIGNED")
    tau = J.T @ w
    params = ComplianceParameters.of(ident)
    mc = propagate_function(lambda th: (th * tau) @ J.T, params.nominal, params.covariance,
                            method="monte carlo", samples=100_000, seed=7, vectorised=True,
                            positive=np.zeros(6, bool))
    assert mc.samples == 100_000 and mc.seed == 7 and mc.rejected == 0
    np.testing.assert_allclose(mc.value, d.displacement, rtol=1e-12, atol=1e-18)
    assert np.all(np.abs(mc.covariance - d.displacement_covariance)
                  <= 4 * mc.covariance_error + 1e-30)
    np.testing.assert_allclose(mc.delta_covariance, d.displacement_covariance, rtol=1e-9,
                               atol=1e-25)


def test_basis_equals_rebuilt_robot_differences_vjm_links(planar):
    """vjm with link multipliers and joint compliances correlated: the basis B_p (closed form)
    gives the same Cov(δx) as finite differences of stiffkit.deflection on robots rebuilt with
    stepped values (propagate, linear=True), and the same Cov(C)."""
    cov = np.array([[1e-8, 2e-9, 0, 0], [2e-9, 4e-8, 0, 1e-5], [0, 0, 0.01, 0.002],
                    [0, 1e-5, 0.002, 0.04]])
    robot = planar_with(planar, covariance_toml(["joint1", "joint2", "link link1",
                                                 "link link2"], cov))
    q, w = (0.4, 1.2), [1.0, -2.0, 0, 0, 0, 0.3]
    d = stiffkit.deflection(robot, q, w, method="vjm", uncertainty=True)
    p = propagate(robot, lambda r: stiffkit.deflection(r, q, w, method="vjm").displacement,
                  linear=True)
    np.testing.assert_allclose(d.displacement_covariance, p.covariance, rtol=1e-7,
                               atol=1e-9 * np.abs(p.covariance).max())
    pc = propagate(robot, lambda r: stiffkit.cartesian_stiffness(r, q, method="vjm")
                   .compliance, linear=True)
    np.testing.assert_allclose(d.compliance_covariance.reshape(36, 36), pc.covariance,
                               rtol=1e-7, atol=1e-9 * np.abs(pc.covariance).max())
    # method joints ignores the links: their multipliers do not enter
    dj = stiffkit.deflection(robot, q, w, method="joints", uncertainty=True)
    S = dj.propagation.sensitivity
    assert np.all(S[:, 2:] == 0) and np.any(S[:, :2] != 0)


def test_monte_carlo_rebuilt_robots_gravity_and_loaded(planar):
    """Self-weight (linear: delta by steps, exact) against Monte Carlo through rebuilt robots,
    and loaded mode (Monte Carlo, draws and seed stated) against its delta-method check, both
    within 4 Monte Carlo standard errors (120 and 100 draws: every draw rebuilds the robot and
    solves again; relative stds ≤ 20 %)."""
    cov = np.diag([1e-8, 1e-8, 0.01, 0.04])
    robot = planar_with(planar, covariance_toml(["joint1", "joint2", "link link1",
                                                 "link link2"], cov))
    q = (0.3, 0.9)
    dg = stiffkit.deflection(robot, q, gravity="lumped", method="vjm", uncertainty=True)
    mc = stiffkit.deflection(robot, q, gravity="lumped", method="vjm",
                             uncertainty=dict(method="monte carlo", samples=100, seed=3))
    err = mc.propagation.covariance_error
    assert np.all(np.abs(mc.displacement_covariance - dg.displacement_covariance)
                  <= 4 * err + 1e-30)
    w = [0.0, -20.0, 0, 0, 0, 0]  # 20 N: ~10 % deflection, visibly nonlinear
    dl = stiffkit.deflection(robot, q, w, method="vjm", loaded=True,
                             uncertainty=dict(samples=120, seed=4))
    prop = dl.propagation
    assert prop.method == "monte carlo" and prop.samples == 120 and prop.seed == 4
    assert "Monte Carlo, 120 draws, seed 4" in dl.summary()
    ok = np.abs(np.diag(dl.displacement_covariance) - np.diag(prop.delta_covariance))
    assert np.all(ok[[0, 1, 5]] <= 4 * np.diag(prop.covariance_error)[[0, 1, 5]])
    again = stiffkit.deflection(robot, q, w, method="vjm", loaded=True,
                                uncertainty=dict(samples=120, seed=4))
    np.testing.assert_array_equal(again.displacement_covariance, dl.displacement_covariance)


def test_generic_propagate_nonlinear_output(planar_unc):
    """A nonlinear output (k_min = 1/λ_max(C_tt)): Monte Carlo (40,000 draws) agrees with the
    first-order delta method to within 4 standard errors when the stds are small, and the upper
    bound is value + z·std."""
    q = (0.7, -1.1)

    def kmin(r):
        C = stiffkit.cartesian_stiffness(r, q).compliance
        return 1.0 / np.linalg.eigvalsh(C[:2, :2]).max()

    small = SpecUncertainty(("joint1", "joint2"), SIGMA_C * 1e-2)  # 1-2 % stds
    d = propagate(planar_unc, kmin, uncertainty=small)
    params = ComplianceParameters.of(planar_unc, small)
    J = stiffkit.KinematicState(planar_unc, q).frame_jacobian("tip", "LOCAL_WORLD_ALIGNED")[:2]

    def kmin_batch(th):
        C = np.einsum("ip,np,jp->nij", J, th, J)
        return 1.0 / np.linalg.eigvalsh(C)[:, -1:]

    mc = propagate_function(kmin_batch, params.nominal, params.covariance, method="monte carlo",
                            samples=40_000, seed=2, vectorised=True)
    np.testing.assert_allclose(mc.value, d.value, rtol=1e-12)
    assert abs(mc.covariance[0, 0] - d.covariance[0, 0]) <= 4 * mc.covariance_error[0, 0]
    np.testing.assert_allclose(d.upper_bound(2.0), d.value + 2 * d.std)


# ----------------------------------------------------------------------------- the spec
def test_identified_spec_round_trip(fanuc_identified, tmp_path):
    """The written [uncertainty] equals the fit's covariance, dof and σ̂; load_robot reads it."""
    robot, meas, res, ident = fanuc_identified
    path = tmp_path / "fanuc.stiffness.toml"
    path.write_text(identified_spec_toml(robot, res, source="data.csv"))
    loaded = stiffkit.load_robot("fanuc_r2000ic", spec=path)
    u = loaded.spec.uncertainty
    assert u.parameters == robot.joint_names and u.dof == res.dof
    np.testing.assert_allclose(u.covariance, res.covariance, rtol=1e-15)
    assert u.noise_std == pytest.approx(res.sigma, rel=1e-15)
    np.testing.assert_allclose(ComplianceParameters.of(loaded).nominal, res.compliance,
                               rtol=1e-15)
    again = SpecUncertainty.from_section(u.to_dict())
    assert again.parameters == u.parameters and again.dof == u.dof
    np.testing.assert_array_equal(again.covariance, u.covariance)


def test_link_multiplier_covariance_relative_to_written_spec(planar):
    """Truth: links twice as compliant. The fit finds μ = 2 ± σ; the written spec bakes μ into
    E/μ, so its [uncertainty] multiplier is relative (nominal 1, std σ/μ̂), and the deflection's
    covariance from the written spec equals the one from the fit's own parameterisation."""
    rng = np.random.default_rng(3)
    spec = planar.spec
    soft = stiffkit.core.materials.Material("soft", 1e11, 3.85e10, 7850.0)
    links = {n: stiffkit.LinkSpec(n, soft, section=s.section) for n, s in spec.links.items()}
    truth = planar.with_spec(stiffkit.StiffnessSpec(spec.joints, links, tip="tip"))
    q = rng.uniform(-2.5, 2.5, (14, 2))
    w = np.c_[rng.normal(0, 1, (14, 2)), np.zeros((14, 3)), rng.normal(0, 0.2, 14)]
    d = np.array([stiffkit.deflection(truth, a, b, method="vjm").displacement[:3]
                  for a, b in zip(q, w, strict=True)])
    meas = stiffkit.Measurements(planar.joint_names, q, w, d + rng.normal(0, 1e-6, d.shape))
    res = identify_joint_stiffness(planar, meas, links=True)
    ident = identified_robot(planar, res)
    u = ident.spec.uncertainty
    mu = res.link_scale
    np.testing.assert_allclose(u.std[2:], res.link_scale_std_error / mu, rtol=1e-12)
    qq, ww = (0.5, 0.8), [1.0, 1.0, 0, 0, 0, 0.1]
    got = stiffkit.deflection(ident, qq, ww, method="vjm", uncertainty=True)
    # the fit's own parameterisation: δx = A(q, w) θ with θ = [c; μ] and Cov = res.covariance
    from stiffkit.identification.observation import element_groups, sample_blocks
    A = sample_blocks(planar, np.array([qq]), np.array([ww]), frame="tip", rows=6,
                      groups=element_groups(planar, "tip"))[0]
    np.testing.assert_allclose(got.displacement, A @ res.estimate, rtol=1e-9)
    np.testing.assert_allclose(got.displacement_covariance, A @ res.covariance @ A.T,
                               rtol=1e-8, atol=1e-12 * np.abs(A @ res.covariance @ A.T).max())


def test_hand_written_std_per_value(planar):
    """stiffness_std σ_k → σ_c = σ_k/k²; compliance_std is the multiplier's std; they are
    independent; info shows them."""
    text = ("[joints.joint1]\nstiffness = 1000.0\nstiffness_std = 100.0\n"
            "[joints.joint2]\nstiffness = 2000.0\n"
            "[links.link1]\nsection = { shape = \"circle\", diameter = 0.005 }\n"
            "compliance_std = 0.2\n[tip]\nframe = \"tip\"\n")
    robot = planar.with_spec(stiffkit.StiffnessSpec.from_toml(text))
    u = robot.spec.uncertainty
    assert u.parameters == ("joint1", "link link1") and u.dof is None and u.noise_std is None
    np.testing.assert_allclose(u.covariance, np.diag([(100.0 / 1000.0**2) ** 2, 0.04]))
    d = stiffkit.deflection(robot, (0.3, 0.4), [1, 0, 0, 0, 0, 0], method="vjm",
                            uncertainty=True)
    z = stats.norm.ppf(0.975)  # no dof: normal quantile
    np.testing.assert_allclose(d.confidence_interval[0, 1] - d.displacement[0],
                               z * d.displacement_std[0])
    assert np.isnan(d.prediction_interval).all()  # no noise given
    from stiffkit.uncertainty.report import uncertainty_lines
    assert "joint1 ±100 N·m/rad (10 %)" in uncertainty_lines(robot)[0]


@pytest.mark.parametrize("extra, match", [
    (covariance_toml(["joint1", "joint2"], [[1e-8, 2e-8], [0.0, 1e-8]]), "not symmetric"),
    (covariance_toml(["joint1", "joint2"], [[1e-8, 2e-8], [2e-8, 1e-8]]),
     "not positive semi-definite"),
    (covariance_toml(["joint1", "joint2"], [[1e-8]]), "2x2 matrix"),
    (covariance_toml(["joint1", "J9"], np.eye(2) * 1e-8), "'J9': the spec has no"),
    (covariance_toml(["joint1", "link link9"], np.eye(2) * 1e-8), "link link9"),
    (covariance_toml(["joint1", "joint1"], np.eye(2) * 1e-8), "more than once"),
    (covariance_toml(["joint1"], [[-1e-8]]), "variance of 'joint1'"),
    (covariance_toml(["joint1"], [[1e-8]], dof=0), "dof"),
    ("[uncertainty]\nparameters = [\"joint1\"]\n", "exactly one of"),
    ("[uncertainty]\nparameters = [\"joint1\"]\nstd = [1e-4, 2e-4]\n", "expected 1 numbers"),
    ("[uncertainty]\nparameters = [\"joint1\"]\nstd = [1e-4]\nwhat = 1\n", "unknown key"),
])
def test_bad_uncertainty_sections(planar, extra, match):
    with pytest.raises(SpecError, match=match) as info:
        planar_with(planar, extra)
    assert "\n" not in str(info.value)


def test_bad_per_value_and_options(planar, planar_unc):
    rigid = "[joints.joint1]\nstiffness = inf\nstiffness_std = 1.0\n[tip]\nframe = \"tip\"\n"
    with pytest.raises(SpecError, match="finite positive"):
        stiffkit.StiffnessSpec.from_toml(rigid)
    both = "[joints.joint1]\nstiffness = 1e3\nstiffness_std = 10.0\n" + covariance_toml(
        ["joint1"], [[1e-10]])
    with pytest.raises(SpecError, match="given both"):
        stiffkit.StiffnessSpec.from_toml(both)
    for level in (0.0, 1.0, 1.5, -0.1, True):
        with pytest.raises(InputError, match=r"in \(0, 1\)"):
            stiffkit.deflection(planar_unc, (0.1, 0.2), [1, 0, 0, 0, 0, 0],
                                uncertainty=dict(confidence=level))
    with pytest.raises(InputError, match="samples"):
        UncertaintyOptions(samples=1)
    with pytest.raises(InputError, match="method"):
        UncertaintyOptions(method="bootstrap")
    with pytest.raises(SpecMissing, match="no uncertainty"):
        stiffkit.deflection(planar, (0.1, 0.2), [1, 0, 0, 0, 0, 0], uncertainty=True)


def test_cli_info_and_stiffness(tmp_path, capsys, fanuc_identified):
    robot, meas, res, ident = fanuc_identified
    path = tmp_path / "f.toml"
    path.write_text(identified_spec_toml(robot, res))
    from stiffkit.cli import main
    assert main(["info", "fanuc_r2000ic", "--spec", str(path)]) == 0
    out = capsys.readouterr().out
    assert "uncertainty (1 std, correlated): J1 ±3.05e+04 N·m/rad" in out
    assert main(["info", "fanuc_r2000ic", "--spec", str(path), "--json"]) == 0
    import json
    info = json.loads(capsys.readouterr().out)["spec"]["uncertainty"]
    np.testing.assert_allclose([p["stiffness_std"] for p in info["parameters"]],
                               res.stiffness_std_error, rtol=1e-12)
    assert main(["stiffness", "fanuc_r2000ic", "--spec", str(path), "--q-deg",
                 "0,10,-10,0,30,0", "--wrench", "0,0,-1000,0,0,0", "--uncertainty"]) == 0
    assert "± " in capsys.readouterr().out
    assert main(["info", "planar_2r"]) == 0
    assert "uncertainty: none" in capsys.readouterr().out


# ----------------------------------------------------------------------------- maps
def test_map_std_equals_single_calls_and_k_min_monte_carlo(planar):
    """Map deflection_std equals deflection(uncertainty=True) per sample (vjm, links and joints
    correlated); k_min_std (first-order) agrees with 40,000-draw Monte Carlo of k_min to 4
    standard errors."""
    pytest.importorskip("xarray")
    from stiffkit.maps import stiffness_map
    cov = 1e-2 * np.array([[1e-8, 2e-9, 0, 0], [2e-9, 4e-8, 0, 0], [0, 0, 0.01, 0.0],
                           [0, 0, 0.0, 0.02]])  # 1-2 % stds: first order is accurate
    robot = planar_with(planar, covariance_toml(["joint1", "joint2", "link link1",
                                                 "link link2"], cov))
    rng = np.random.default_rng(5)
    q = rng.uniform(-2.5, 2.5, (6, 2))
    w = np.array([2.0, -1.0, 0, 0, 0, 0.1])
    ds = stiffness_map(robot, q, method="vjm", wrench=w, uncertainty=True, progress=False)
    assert ds.k_min_std.attrs["units"] == "N/m"
    for s in range(len(q)):
        d = stiffkit.deflection(robot, q[s], w, method="vjm", uncertainty=True)
        np.testing.assert_allclose(ds.deflection_std.values[s], d.displacement_std,
                                   rtol=1e-9, atol=1e-18)
    # k_min_std against Monte Carlo: C(θ) = C(θ̂) + Σ (θ_p − θ̂_p) B_p with B_p from
    # cartesian_stiffness on robots rebuilt with one parameter stepped by one std (linear)
    params = ComplianceParameters.of(robot)
    for s in (0, 3):
        C0 = stiffkit.cartesian_stiffness(robot, q[s], method="vjm").compliance
        B = np.array([(stiffkit.cartesian_stiffness(params.robot_with(
            params.nominal + np.eye(4)[p] * params.std[p]), q[s], method="vjm").compliance
            - C0) / params.std[p] for p in range(4)])

        def kmin(th, C0=C0, B=B):
            C = C0 + np.einsum("np,pij->nij", th - params.nominal, B)
            return 1.0 / np.linalg.eigvalsh(C[:, :3, :3])[:, -1:]

        mc = propagate_function(kmin, params.nominal, params.covariance, method="monte carlo",
                                samples=40_000, seed=s, vectorised=True,
                                positive=np.zeros(4, bool))
        np.testing.assert_allclose(ds.k_min.values[s], mc.value[0], rtol=1e-9)
        assert abs(mc.covariance[0, 0] - ds.k_min_std.values[s] ** 2) \
            <= 4 * mc.covariance_error[0, 0]
        np.testing.assert_allclose(ds.k_min_std.values[s] ** 2, mc.delta_covariance[0, 0],
                                   rtol=1e-4)  # the derivative against central differences
    # joints only: C_tt of the planar arm is singular (z rigid), k_min = 1/λ_max stays finite
    # and so does its std: the first-order formula against central differences of k_min
    dj = stiffness_map(robot, q, method="joints", uncertainty=True, progress=False)
    fd = propagate(robot, lambda r: 1.0 / np.linalg.eigvalsh(
        stiffkit.cartesian_stiffness(r, q[1]).compliance[:3, :3]).max())
    np.testing.assert_allclose(dj.k_min.values[1], fd.value[0], rtol=1e-12)
    np.testing.assert_allclose(dj.k_min_std.values[1], fd.std[0], rtol=1e-4)


def test_map_k_min_std_against_monte_carlo():
    """UR5 (full-rank C_tt): k_min_std of the map against Monte Carlo of 1/λ_max(C_tt) with
    40,000 draws of the joint compliances, C(θ) = J diag(θ) Jᵀ from Pinocchio's Jacobian
    (``stiffness_std`` σ_k of 2 %: σ_c = σ_k/k² is then 2 % of c as well)."""
    pytest.importorskip("xarray")
    from stiffkit.maps import stiffness_map
    ur5 = stiffkit.load_robot("ur5")
    k = ur5.joint_stiffness
    stds = 0.02 / k  # 2 % of each compliance, independent (first order is accurate)
    extra = "".join(f"[joints.{j}]\nstiffness = {float(kk)!r}\n"
                    f"stiffness_std = {0.02 * float(kk)!r}\n"
                    for j, kk in zip(ur5.joint_names, k, strict=True))
    spec = stiffkit.StiffnessSpec.from_toml(extra + "[tip]\nframe = \"tool0\"\n")
    robot = ur5.with_spec(spec)
    q = np.array([[0.0, -1.2, 1.5, -1.9, -1.57, 0.0], [0.5, -0.7, 1.0, -1.0, 1.0, 0.3]])
    ds = stiffness_map(robot, q, uncertainty=True, progress=False)
    for s in range(len(q)):
        J = stiffkit.KinematicState(robot, q[s]).frame_jacobian("tool0", "LOCAL_WORLD_ALIGNED")

        def kmin(th, J=J):
            C = np.einsum("ip,np,jp->nij", J[:3], th, J[:3])
            return 1.0 / np.linalg.eigvalsh(C)[:, -1:]

        mc = propagate_function(kmin, 1.0 / k, np.diag(stds**2), method="monte carlo",
                                samples=40_000, seed=s, vectorised=True)
        np.testing.assert_allclose(ds.k_min.values[s], mc.value[0], rtol=1e-10)
        assert abs(mc.covariance[0, 0] - ds.k_min_std.values[s] ** 2) \
            <= 4 * mc.covariance_error[0, 0]
        np.testing.assert_allclose(ds.k_min_std.values[s] ** 2, mc.delta_covariance[0, 0],
                                   rtol=1e-4)


def test_uncertain_results_are_results(planar_unc):
    d = stiffkit.deflection(planar_unc, (0.7, -1.1), [1, 0, 0, 0, 0, 0], uncertainty=True)
    assert isinstance(d, stiffkit.Deflection) and isinstance(d, UncertainDeflection)
    assert isinstance(d.result, stiffkit.CartesianStiffness)
    assert not d.displacement_covariance.flags.writeable
    plain = stiffkit.deflection(planar_unc, (0.7, -1.1), [1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(d.displacement, plain.displacement)


def test_msa_is_sampled_and_its_delta_check_equals_vjm(planar):
    """Method msa goes by Monte Carlo (draws and seed stated); on a serial chain msa equals vjm,
    so its delta-method check (central differences through rebuilt robots) equals vjm's exact
    basis covariance of the compliance entries."""
    cov = np.diag([1e-8, 4e-8, 0.01, 0.04])
    robot = planar_with(planar, covariance_toml(["joint1", "joint2", "link link1",
                                                 "link link2"], cov))
    q = (0.4, 1.1)
    msa = stiffkit.cartesian_stiffness(robot, q, method="msa", uncertainty=dict(samples=30))
    vjm = stiffkit.cartesian_stiffness(robot, q, method="vjm", uncertainty=True)
    assert msa.propagation.method == "monte carlo" and msa.propagation.samples == 30
    exact = vjm.compliance_covariance.reshape(36, 36)
    np.testing.assert_allclose(msa.propagation.delta_covariance, exact, rtol=1e-6,
                               atol=1e-8 * np.abs(exact).max())


def test_cli_map_uncertainty(tmp_path, planar_unc):
    """stiffkit map --uncertainty writes k_min_std (and deflection_std with a wrench)."""
    pytest.importorskip("xarray")
    from stiffkit.cli import main
    from stiffkit.maps import load_map
    spec = tmp_path / "p.toml"
    spec.write_text("[joints.joint1]\nstiffness = 1000.0\nstiffness_std = 50.0\n"
                    "[joints.joint2]\nstiffness = 1000.0\n[tip]\nframe = \"tip\"\n")
    out = tmp_path / "m.nc"
    assert main(["map", "planar_2r", "--spec", str(spec), "--samples", "16", "--wrench",
                 "1,1,0,0,0,0", "--out", str(out), "--no-progress", "--uncertainty"]) == 0
    ds = load_map(out)
    try:
        assert ds.deflection_std.shape == (16, 6) and ds.deflection_std.attrs["units"]
        assert np.all(ds.deflection_std.values[:, :2] > 0)
    finally:
        ds.close()


def test_local_reference_frame_rotates_the_covariance(fanuc_identified):
    """Cov in LOCAL = T Cov_world Tᵀ with T = diag(Rᵀ, Rᵀ), R the tool frame's rotation
    (stiffkit.frames); the wrench is rotated the same way (w_local = T w_world)."""
    robot, meas, res, ident = fanuc_identified
    q, w = meas.q[3], meas.wrench[3]
    R = stiffkit.KinematicState(ident, q).frame_placement("tool").rotation
    T = np.kron(np.eye(2), R.T)
    world = stiffkit.deflection(ident, q, w, uncertainty=True)
    local = stiffkit.deflection(ident, q, T @ w, reference_frame="LOCAL", uncertainty=True)
    expect = T @ world.displacement_covariance @ T.T
    np.testing.assert_allclose(local.displacement_covariance, expect, rtol=1e-9,
                               atol=1e-12 * np.abs(expect).max())
    T36 = np.kron(T, T)
    expect_c = T36 @ world.compliance_covariance.reshape(36, 36) @ T36.T
    np.testing.assert_allclose(local.compliance_covariance.reshape(36, 36), expect_c,
                               rtol=1e-9, atol=1e-12 * np.abs(expect_c).max())
