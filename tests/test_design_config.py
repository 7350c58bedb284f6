"""Design problems from TOML (stiffkit.design.config, .quantities, .cli): parsing and errors,
targets that really change the model, the quantities against hand calculations, and the
optimisers against a gradient method, a brute-force grid and each other."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import stiffkit
from stiffkit.design import config as dc
from stiffkit.design import study
from stiffkit.design.cli import add_optimize_parser
from stiffkit.design.quantities import (
    SliderCrankSystem,
    WorkspaceSample,
    apply_targets,
    link_masses,
    workspace_configurations,
)
from stiffkit.errors import StiffkitError

pytest.importorskip("pymoo", reason="install stiffkit[design]")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

PLANAR = """
[robot]
urdf = "planar_2r"
[robot.set]
"joints.joint1.stiffness" = 2.0e4
[load]
payload = 2.0
gravity = [0.0, -9.81, 0.0]
[workspace]
samples = 4
[[variables]]
name = "d"
target = ["links.link1.section.diameter", "links.link2.section.diameter"]
low = 0.004
high = 0.03
[[objectives]]
quantity = "mass"
[[constraints]]
quantity = "deflection_max"
max = 1.0e-3
"""


def parse(text: str) -> dc.DesignConfig:
    return dc.DesignConfig.from_toml(text)


def replace_optimizer(cfg: dc.DesignConfig, **kw) -> dc.DesignConfig:
    return dataclasses.replace(cfg, optimizer=dataclasses.replace(cfg.optimizer, **kw))


# ------------------------------------------------------------------------------ parsing
def test_example_configs_parse():
    arm = dc.load_design(EXAMPLES / "arm_sizing.toml")
    assert [v.name for v in arm.variables] == ["D1", "t1", "D2", "t2"]
    assert arm.variables[0].targets == ("links.link1.section.outer_diameter",)
    assert {v.unit for v in arm.variables} == {"m"}
    assert arm.quantities == ("mass", "deflection_max")
    assert arm.constraints[0].kind == "max" and arm.constraints[0].limit == 1.0e-3
    assert arm.optimizer.algorithm == "ga" and arm.surface is None
    # payload 2 kg along the stated gravity: w = m g [N]
    np.testing.assert_allclose(arm.system.workspace.wrench, [0, -19.62, 0, 0, 0, 0], atol=1e-12)
    # the two explicit outstretched poses first, then 16 seeded uniform draws
    assert len(arm.system.workspace) == 18
    np.testing.assert_array_equal(arm.system.workspace.configurations[:2],
                                  [[0.0, 0.0], [3.14159, 0.0]])
    crank = dc.load_design(EXAMPLES / "slider_crank.toml")
    assert crank.system.kind == "mechanism"
    assert [(c.quantity, c.kind) for c in crank.constraints] == [("stroke", "min"),
                                                                   ("rod_ratio", "min")]


def test_workspace_sample_is_seeded_and_within_limits(planar):
    a = workspace_configurations(planar, 50, seed=3)
    b = workspace_configurations(planar, 50, seed=3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (50, 2) and np.all(np.abs(a) <= math.pi)
    narrow = workspace_configurations(planar, 50, seed=3, ranges={"joint1": [0.0, 0.5]})
    assert np.all((narrow[:, 0] >= 0.0) & (narrow[:, 0] <= 0.5))


@pytest.mark.parametrize(
    "edit, error",
    [
        (("links.link1.section.diameter", "links.link1.section.outer_diameter"),
         r"unknown target 'links.link1.section.outer_diameter'; valid targets: .*"
         r"links\.link1\.section\.diameter"),
        (("joints.joint1.stiffness\" = 2.0e4", "joints.elbow.stiffness\" = 2.0e4"),
         r"unknown target 'joints.elbow.stiffness'; valid targets: joints\.joint1\.stiffness"),
        (('quantity = "mass"', 'quantity = "weight"'),
         r"unknown quantity 'weight' for a \[robot\]; valid quantities: mass, deflection_max"),
        (("low = 0.004", "low = 0.05"), r"need low < high, got low=0.05, high=0.03"),
        (("high = 0.03", "high = 'big'"), r"variables\[0\]\.high: expected a finite number"),
        (("max = 1.0e-3", "limit = 1.0e-3"), r"unknown key\(s\) \['limit'\]"),
        (('quantity = "deflection_max"\n', 'quantity = "deflection_max"\nsense = "max"\n'),
         r"constraints\[0\]: unknown key\(s\) \['sense'\]"),
        (("[[objectives]]\nquantity = \"mass\"\n", ""), r"missing \[\[objectives\]\]"),
        (("name = \"d\"\n", ""), r"variables\[0\]: missing key\(s\) \['name'\]"),
        (("[load]\npayload = 2.0\ngravity = [0.0, -9.81, 0.0]\n", ""),
         r"\['deflection_max'\] need a \[load\]"),
        (("[workspace]", "[optimizer]\nalgorithm = \"sa\"\n[workspace]"),
         r"optimizer.algorithm: expected one of \('ga', 'nsga2'\)"),
    ],
)
def test_config_errors_name_the_entry(edit, error):
    text = PLANAR.replace(*edit)
    assert text != PLANAR
    with pytest.raises(dc.DesignConfigError, match=error):
        parse(text)


def test_config_errors_more():
    with pytest.raises(dc.DesignConfigError, match=r"exactly one of \[robot\]"):
        parse(PLANAR + '[mechanism]\ntype = "slider_crank"\n')
    with pytest.raises(dc.DesignConfigError, match="not valid TOML"):
        parse("[robot\n")
    with pytest.raises(dc.DesignConfigError, match="design config not found"):
        dc.load_design("no_such_design.toml")
    with pytest.raises(dc.DesignConfigError, match="'ga' is single-objective"):
        parse(PLANAR + '[[objectives]]\nquantity = "deflection_mean"\n[optimizer]\n'
                       'algorithm = "ga"\n')
    # a tube whose wall is thicker than half its diameter at a corner of the bounds
    tube = PLANAR.replace('"joints.joint1.stiffness" = 2.0e4', '"links.link1.section" = '
                          '{ shape = "tube", outer_diameter = 0.02, wall = 0.002 }').replace(
        'target = ["links.link1.section.diameter", "links.link2.section.diameter"]',
        'target = "links.link1.section.wall"')
    with pytest.raises(dc.DesignConfigError, match=r"corner of the variable bounds .* narrow"):
        parse(tube.replace("low = 0.004", "low = 0.001").replace("high = 0.03", "high = 0.012"))
    # a catalogue of material names cannot be a response-surface factor
    catalogue = PLANAR.replace('low = 0.004\nhigh = 0.03',
                               'values = ["steel", "aluminium"]').replace(
        'target = ["links.link1.section.diameter", "links.link2.section.diameter"]',
        'target = "links.link1.material"')
    assert parse(catalogue).variables[0].values == ("steel", "aluminium")
    with pytest.raises(dc.DesignConfigError, match="non-numeric catalogue"):
        parse(catalogue + "[surface]\n")
    crank = (EXAMPLES / "slider_crank.toml").read_text()
    with pytest.raises(dc.DesignConfigError, match=r"unknown target 'mechanism.rod_mass'.*"
                                                   r"mechanism\.rod_mass_per_length"):
        parse(crank.replace('target = "mechanism.rod_length"', 'target = "mechanism.rod_mass"'))
    with pytest.raises(dc.DesignConfigError, match=r"\[load\] belongs to a \[robot\]"):
        parse(crank + "[load]\npayload = 1.0\n")


# ------------------------------------------------------------------------------ quantities
def test_diameter_target_bends_as_euler_bernoulli(planar):
    """Links only (joints rigid), arm straight along x (q = 0), tip force F along -y: the two
    links of equal solid section are one cantilever of length 2L, so by Euler–Bernoulli beam
    theory (Gere & Timoshenko, *Mechanics of Materials*, cantilever with an end load)
    δ = F (2L)³ / (3 E I) with I = π d⁴ / 64: the deflection scales as 1/d⁴."""
    F, L, E = 10.0, 0.3, 2.0e11
    rigid = apply_targets(planar, {"joints.joint1.stiffness": math.inf,
                                   "joints.joint2.stiffness": math.inf})
    sample = WorkspaceSample(rigid, [[0.0, 0.0]], [0.0, -F, 0.0, 0.0, 0.0, 0.0])
    system = dc.RobotSystem(sample)
    targets = ["links.link1.section.diameter", "links.link2.section.diameter"]
    for d in (0.005, 0.008, 0.012):
        got = system.evaluate({t: d for t in targets}, ["deflection_max"])["deflection_max"]
        exact = F * (2 * L) ** 3 / (3 * E * math.pi * d**4 / 64)
        np.testing.assert_allclose(got, exact, rtol=1e-12)
    d1 = system.evaluate({t: 0.005 for t in targets}, ["deflection_max"])["deflection_max"]
    d2 = system.evaluate({t: 0.010 for t in targets}, ["deflection_max"])["deflection_max"]
    np.testing.assert_allclose(d1 / d2, 2.0**4, rtol=1e-12)


def test_workspace_sample_matches_stiffkit_deflection(ur5, rng):
    """The cached-kinematics evaluation against stiffkit.deflection (method vjm) per
    configuration, for a design whose spec differs from the sample's base spec."""
    Q = workspace_configurations(ur5, 5, seed=11)
    w = rng.normal(size=6) * [20, 20, 20, 2, 2, 2]
    sample = WorkspaceSample(ur5, Q, w)
    design = apply_targets(ur5, {"links.forearm_link.section.wall": 0.002,
                                 "joints.elbow_joint.stiffness": 3.0e4,
                                 "materials.aluminium.E": 7.0e10})
    got = sample.deflections(design)
    ref = [stiffkit.deflection(design, q, w, method="vjm").displacement for q in Q]
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-16)


def test_k_min_is_the_sample_minimum_of_scalar_indices(ur5):
    """k_min over the sample against stiffkit.indices.scalar_indices of each configuration's
    compliance from stiffkit.cartesian_stiffness."""
    from stiffkit.indices import scalar_indices

    Q = workspace_configurations(ur5, 4, seed=2)
    system = dc.RobotSystem(WorkspaceSample(ur5, Q, np.zeros(6)))
    ref = min(float(scalar_indices(stiffkit.cartesian_stiffness(ur5, q, method="vjm")
                                   .compliance)["k_min"]) for q in Q)
    np.testing.assert_allclose(system.evaluate({}, ["k_min"])["k_min"], ref, rtol=1e-10)


def test_total_mass_is_rho_a_l_by_hand(planar, ur5):
    """Bundled planar 2R: the URDF's own inertial mass is ρ π (2.5 mm)² 0.3 m = 0.046243 kg
    per link (planar_2r.urdf). A tube D = 30 mm, t = 2 mm: ρ π (D² − (D − 2t)²)/4 · L. UR5
    (ur5.stiffness.toml): aluminium 2700 kg/m³, upper arm polyline 0.425 + 0.1197 m, forearm
    0.39225 m."""
    np.testing.assert_allclose(list(link_masses(planar).values()), [0.046243] * 2, rtol=1e-4)
    tube = apply_targets(planar, {"links.link1.section": {"shape": "tube",
                                                          "outer_diameter": 0.03,
                                                          "wall": 0.002}})
    by_hand = 7850.0 * math.pi * (0.03**2 - 0.026**2) / 4 * 0.3
    np.testing.assert_allclose(link_masses(tube)["link1"], by_hand, rtol=1e-12)
    sample = WorkspaceSample(planar, [[0.0, 0.0]], np.zeros(6))
    np.testing.assert_allclose(sample.quantities(tube, ["mass"])["mass"],
                               by_hand + 7850.0 * math.pi * 0.005**2 / 4 * 0.3, rtol=1e-12)
    aluminium = apply_targets(planar, {"links.link2.material": "aluminium"})
    np.testing.assert_allclose(link_masses(aluminium)["link2"], 0.046243 * 2700 / 7850,
                               rtol=1e-4)

    def tube_area(D, t):
        return math.pi * (D**2 - (D - 2 * t) ** 2) / 4

    ur5_hand = 2700.0 * (tube_area(0.09, 0.004) * (0.425 + 0.1197)
                         + tube_area(0.075, 0.0035) * 0.39225)
    np.testing.assert_allclose(sum(link_masses(ur5).values()), ur5_hand, rtol=1e-12)


def test_slider_crank_quantities():
    """Stroke 2r and l/r by definition; with rod_mass_per_length the rod's mass is μ l, so the
    system equals slider_crank_reactions called with that mass (a second route)."""
    from stiffkit.mechanisms import slider_crank_reactions

    system = SliderCrankSystem({"rod_mass_per_length": 9.823})
    got = system.evaluate({"mechanism.rod_length": 0.3, "mechanism.crank_radius": 0.1},
                          ["stroke", "rod_ratio", "B_max", "D_max"])
    theta = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    res = slider_crank_reactions(theta, crank_radius=0.1, rod_length=0.3, rod_mass=9.823 * 0.3)
    np.testing.assert_allclose([got["stroke"], got["rod_ratio"]], [0.2, 3.0], rtol=1e-12)
    np.testing.assert_allclose(got["B_max"], np.hypot(res.Bx, res.By).max(), rtol=1e-12)
    np.testing.assert_allclose(got["D_max"], np.hypot(res.Dx, res.Dy).max(), rtol=1e-12)


# ------------------------------------------------------------------------------ optimisers
def slsqp_arm(cfg: dc.DesignConfig):
    """SLSQP on the same problem written smoothly: one constraint δ_i <= limit per
    configuration instead of their maximum; variables in mm."""
    from scipy.optimize import minimize

    names = [v.name for v in cfg.variables]
    lo = np.array([v.low for v in cfg.variables]) * 1e3
    hi = np.array([v.high for v in cfg.variables]) * 1e3
    limit = cfg.constraints[0].limit

    def x_of(z):
        return dict(zip(names, z * 1e-3, strict=True))

    def margins(z):
        robot = cfg.system.with_values(cfg.assignments(x_of(z)))
        d = np.linalg.norm(cfg.system.workspace.deflections(robot)[:, :3], axis=1)
        return (limit - d) / limit

    res = minimize(lambda z: cfg.evaluate(x_of(z), ["mass"])["mass"], (lo + hi) / 2,
                   method="SLSQP", bounds=list(zip(lo, hi, strict=True)),
                   constraints=[{"type": "ineq", "fun": margins}],
                   options={"ftol": 1e-12, "maxiter": 200})
    assert res.success, res.message
    return res.fun, x_of(res.x), margins(res.x)


def test_arm_sizing_ga_within_one_percent_of_slsqp():
    """examples/arm_sizing.toml: the GA's lightest feasible design against SLSQP's (a
    gradient method on the smooth form of the same problem). With population 100 × 50
    generations, seeds 0–9 gave masses 0.008–0.65 % above SLSQP's; seed 0 is tested."""
    cfg = replace_optimizer(dc.load_design(EXAMPLES / "arm_sizing.toml"),
                            pop_size=100, generations=50)
    m_slsqp, x_slsqp, margins = slsqp_arm(cfg)
    assert margins.min() > -1e-8
    outcome = study.optimize_design(cfg, seed=0)
    m_ga = outcome.values[0]["mass"]
    np.testing.assert_allclose(m_ga, m_slsqp, rtol=0.01)
    assert outcome.feasible(0)
    assert outcome.values[0]["deflection_max"] <= 1.0e-3
    # both put link 1 at the largest diameter allowed and link 2 at the thinnest wall
    np.testing.assert_allclose([x_slsqp["D1"], x_slsqp["t2"]], [0.03, 0.001], rtol=1e-6)
    np.testing.assert_allclose([outcome.designs[0]["D1"], outcome.designs[0]["t2"]],
                               [0.03, 0.001], rtol=0.01)


def test_ga_runs_are_reproducible_with_a_seed():
    cfg = dc.load_design(EXAMPLES / "slider_crank.toml")
    a, b = study.optimize_design(cfg, seed=5), study.optimize_design(cfg, seed=5)
    assert dict(a.designs[0]) == dict(b.designs[0])
    np.testing.assert_array_equal(a.result.history_best, b.result.history_best)
    c = study.optimize_design(cfg, seed=6)
    assert dict(c.designs[0]) != dict(a.designs[0])


TORQUE = """
[mechanism]
type = "slider_crank"
rod_mass_per_length = 9.823
[[variables]]
name = "l"
target = "mechanism.rod_length"
low = 0.20
high = 0.40
[[objectives]]
quantity = "torque_max"
[optimizer]
pop_size = 16
generations = 20
"""


def test_surface_route_finds_the_direct_optimum():
    """Peak drive torque against rod length (seed mechanism, rod mass ∝ length): a smooth
    problem with an interior minimum. Reference: a brute-force 0.5 mm grid on the model.
    The GA on the model and the GA on a quartic surface fitted to a 9-level factorial must both
    land within 3 mm of the grid's rod length and 0.1 % of its torque."""
    direct = parse(TORQUE)
    grid = np.arange(0.20, 0.40 + 1e-9, 0.0005)
    torque = [direct.evaluate({"l": l})["torque_max"] for l in grid]
    l_grid, t_grid = grid[int(np.argmin(torque))], min(torque)
    assert 0.22 < l_grid < 0.30  # interior
    surf = parse(TORQUE + '[surface]\ndesign = "factorial"\nlevels = 9\ndegree = 4\n')
    on_model = study.optimize_design(direct, seed=0)
    on_surface = study.optimize_design(surf, seed=0)
    assert on_surface.surfaces["torque_max"].fit.pred_r2 > 0.99
    for outcome in (on_model, on_surface):
        np.testing.assert_allclose(outcome.designs[0]["l"], l_grid, atol=0.003)
        np.testing.assert_allclose(outcome.values[0]["torque_max"], t_grid, rtol=1e-3)
    # the surface's own prediction at its optimum agrees with the model there
    np.testing.assert_allclose(on_surface.predicted[0]["torque_max"],
                               on_surface.values[0]["torque_max"], rtol=1e-3)


def test_lhs_surface_and_nsga2_pareto():
    """NSGA-II on two conflicting peaks (rod length: crank pin wants it short, piston pin
    long), crank-pin load through an LHS quadratic surface: the front is monotone."""
    text = (EXAMPLES / "slider_crank.toml").read_text().replace(
        "[optimizer]", '[[objectives]]\nquantity = "D_max"\n[optimizer]').replace(
        'algorithm = "ga"', 'algorithm = "nsga2"')
    cfg = parse(text + "[surface]\nsamples = 20\nquantities = [\"B_max\"]\n")
    assert cfg.surface.design == "lhs" and len(study.design_samples(cfg)) == 20
    outcome = study.optimize_design(cfg, seed=0)
    front = np.array([[v["B_max"], v["D_max"]] for v in outcome.values])
    assert len(front) >= 5
    order = np.argsort(front[:, 0])
    assert np.all(np.diff(front[order, 1]) <= 1e-6 * front[:, 1].max())
    assert "Pareto set" in outcome.table()


def test_catalogues_of_sections_and_materials():
    """A catalogue of whole sections and one of material names, optimised by the GA: with
    every design feasible (no constraint) the lightest is the smallest tube in aluminium, whose
    mass is ρ A L by hand (ρ = 2700 kg/m³, L = 0.3 m, plus the untouched 5 mm steel link 2)."""
    tubes = [{"shape": "tube", "outer_diameter": D, "wall": t}
             for D, t in ((0.02, 0.002), (0.016, 0.0015), (0.025, 0.002))]
    catalogue = ", ".join(
        f'{{ shape = "tube", outer_diameter = {t["outer_diameter"]}, wall = {t["wall"]} }}'
        for t in tubes)
    text = PLANAR.replace(
        'target = ["links.link1.section.diameter", "links.link2.section.diameter"]\n'
        'low = 0.004\nhigh = 0.03',
        f'target = "links.link1.section"\nvalues = [{catalogue}]\n'
        '[[variables]]\nname = "material"\ntarget = "links.link1.material"\n'
        'values = ["steel_goncalves", "aluminium"]',
    ).replace('[[constraints]]\nquantity = "deflection_max"\nmax = 1.0e-3\n', "")
    cfg = replace_optimizer(parse(text), pop_size=8, generations=4)
    assert cfg.variables[0].values[1] == tubes[1]
    outcome = study.optimize_design(cfg, seed=0)
    assert outcome.designs[0]["d"] == tubes[1] and outcome.designs[0]["material"] == "aluminium"
    by_hand = (2700.0 * math.pi * (0.016**2 - 0.013**2) / 4 * 0.3
               + 7850.0 * math.pi * 0.005**2 / 4 * 0.3)
    np.testing.assert_allclose(outcome.values[0]["mass"], by_hand, rtol=1e-12)
    assert "shape=tube,outer_diameter=0.016,wall=0.0015" in outcome.table()


def test_maximised_objective_is_negated_for_the_ga_and_reported_as_is():
    """Maximise the worst-case force stiffness k_min of the solid-rod links subject to a mass
    limit: the stiffest rod is the heaviest allowed, ρ π d² / 4 · 2L = m_max by hand."""
    text = PLANAR.replace('quantity = "mass"', 'quantity = "k_min"\nsense = "max"').replace(
        'quantity = "deflection_max"\nmax = 1.0e-3', 'quantity = "mass"\nmax = 0.5')
    cfg = replace_optimizer(parse(text), pop_size=16, generations=15)
    assert cfg.objectives[0].label == "-k_min [N/m]"
    outcome = study.optimize_design(cfg, seed=0)
    assert outcome.result.f < 0 < outcome.values[0]["k_min"]
    np.testing.assert_allclose(-outcome.result.f, outcome.values[0]["k_min"], rtol=1e-12)
    d_max = math.sqrt(0.5 / (7850.0 * math.pi / 4 * 0.6))
    np.testing.assert_allclose(outcome.designs[0]["d"], d_max, rtol=0.01)
    assert "maximise" in outcome.table()


def test_unknown_top_level_key():
    with pytest.raises(dc.DesignConfigError, match=r"unknown key\(s\) \['solver'\]"):
        parse(PLANAR + "[solver]\nname = 'x'\n")


# ------------------------------------------------------------------------------ command line
def run_cli(capsys, *argv):
    parser = argparse.ArgumentParser(prog="stiffkit")
    add_optimize_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["optimize", *argv])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_optimize_examples(capsys, tmp_path):
    code, out, _ = run_cli(capsys, str(EXAMPLES / "arm_sizing.toml"))
    assert code == 0
    assert "best design" in out and "links.link1.section.outer_diameter" in out
    assert "mass" in out and " kg " in out and "<= 0.001" in out
    png = tmp_path / "crank.png"
    code, out, err = run_cli(capsys, str(EXAMPLES / "slider_crank.toml"), "--json", "--seed",
                             "2", "--plot", str(png))
    assert code == 0 and png.stat().st_size > 1000 and "wrote" in err
    data = json.loads(out)
    assert data["seed"] == 2 and data["route"] == "direct" and data["system"] == "mechanism"
    best = data["designs"][0]
    assert best["feasible"] and best["values"]["stroke"] >= 0.1778
    assert set(best["x"]) == {"r", "l"}


def test_cli_hooked_into_stiffkit_main(capsys):
    """`stiffkit optimize` through the main command line (stiffkit/cli.py hooks it in); a
    config error is one line and exit code 2."""
    from stiffkit.cli import _parser, main

    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert "optimize" in sub.choices, "stiffkit/cli.py must register `stiffkit optimize`"
    assert main(["optimize", "no_such_design.toml"]) == 2
    assert "stiffkit: error: design config not found" in capsys.readouterr().err


@pytest.mark.parametrize("notebook, example", [("arm_sizing", "arm_sizing.toml"),
                                               ("slider_crank_ga", "slider_crank.toml")])
def test_notebooks_embed_the_current_example(notebook, example):
    """The notebooks carry a copy of their example config (so they run from an installed
    stiffkit); the copy must be the file's current text."""
    nb = json.loads((EXAMPLES.parent / "notebooks" / f"{notebook}.ipynb").read_text("utf-8"))
    sources = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    text = (EXAMPLES / example).read_text("utf-8").strip()
    assert any(text in src for src in sources), (
        f"examples/{example} changed: regenerate with cd tools && python make_notebooks.py "
        f"{notebook}")


def test_errors_are_stiffkit_errors():
    assert issubclass(dc.DesignConfigError, StiffkitError)
