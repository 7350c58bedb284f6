"""The README's snippets run and print what their comments promise, its command lines run, its
list of bundled models is the real one, and its two set-up commands are the ones CI uses."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np
import pytest

import stiffkit

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _readme() -> str:
    return README.read_text(encoding="utf-8")


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", _readme(), re.S)


def _section(title: str) -> str:
    text = _readme()
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def _run_recording_prints(code: str) -> tuple[dict[int, list[str]], dict]:
    """Execute ``code``; return what each source line's ``print`` printed, and the namespace."""
    import sys

    printed: dict[int, list[str]] = {}

    def record(*args, sep=" ", end="\n", **_):
        line = sys._getframe(1).f_lineno
        printed.setdefault(line, []).append(sep.join(str(a) for a in args))

    namespace = {"print": record}
    exec(compile(code, "README.md", "exec"), namespace)
    return printed, namespace


# What each commented print of the README's Python snippets must print: the comment's text, and
# a check of the printed text (and of the snippet's objects) that the comment promises.
def _lwa(out, ns):
    assert out == "tip LOCAL_WORLD_ALIGNED"


def _tip_mm(out, ns):
    assert out == "[ 0.09 -0.09  0.  ]"  # numpy's repr, as the comment shows it (then "mm")
    # and the value behind it: Gonçalves et al. (2016) Table II, 0.09 / -0.09 mm; the closed form
    # δx = F y_B² / k1 = 0.3² / 1000 m, δy = -F x_B y_B / k1 (k = 1000 N·m/rad, L = 0.3 m)
    np.testing.assert_allclose(ns["d"].translation, [0.09e-3, -0.09e-3, 0.0], rtol=0, atol=1e-12)


def _rank_and_ktt(out, ns):
    r = ns["r"]
    assert out.split()[0] == "6" and r.rank == 6
    K = np.linalg.inv(r.compliance)  # the block printed is that of the full-rank K = C⁻¹
    np.testing.assert_allclose(r.stiffness[:3, :3], K[:3, :3], rtol=1e-9)
    assert np.array_equal(np.asarray(r.stiffness).shape, (6, 6))


def _eig_ctt(ns):
    """eig(C_tt) of planar_2r at q = (0.3, 1.2) rad in closed form: both joints k = 1000
    N·m/rad, links L = 0.3 m (urdf/planar_2r.*), C_tt = J Jᵀ / k with the 2R Jacobian written
    out; z is rigid (0)."""
    q1, q12, L, k = 0.3, 1.5, 0.3, 1000.0
    J = np.array([[-L * np.sin(q1) - L * np.sin(q12), -L * np.sin(q12)],
                  [L * np.cos(q1) + L * np.cos(q12), L * np.cos(q12)]])
    closed = np.r_[0.0, np.linalg.eigvalsh(J @ J.T / k)]
    C_tt = np.asarray(ns["C"])[:3, :3]
    np.testing.assert_allclose(np.linalg.eigvalsh(C_tt), closed, rtol=1e-9, atol=1e-15)
    assert [f"{v:.3g}" for v in closed[1:]] == ["2.25e-05", "0.000313"]
    return closed


def _k_min(out, ns):
    closed = _eig_ctt(ns)
    assert out == "3198 inf" and round(1 / closed[-1]) == 3198


def _surge_objective(robot, q, axis):
    """Compliance over effective mass along ``axis`` written out (aᵀC_tt a over
    1/(aᵀ(J M⁻¹ Jᵀ)_tt a), Pinocchio's crba and frame Jacobian), as benchmarks/posture.py's
    SLSQP baseline does."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    C = stiffkit.cartesian_stiffness(robot, q).compliance
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    J = pin.computeFrameJacobian(model, data, q, model.getFrameId("tool"),
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    mass = 1.0 / (axis @ (J @ np.linalg.solve(M, J.T))[:3, :3] @ axis)
    return float(axis @ C[:3, :3] @ axis / mass)


def _ik_table(out, ns):
    ik = ns["solve_ik"](ns["robot"], ns["target"])
    robot = ns["robot"]
    lo, hi = (np.array([getattr(j, a) for j in robot.joints]) for a in ("lower", "upper"))
    assert out.startswith(f"{len(ik.solutions)} IK solution(s)") and len(ik.solutions) >= 2
    for s in ik.solutions:  # every branch listed is within the limits and on the target
        q = np.asarray(s.q)
        assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
        np.testing.assert_allclose(ns["pose_of"](robot, q), ns["target"], atol=1e-9)
    assert any(np.allclose(s.q, ns["taught"], atol=1e-9) for s in ik.solutions)


def _posture(out, ns):
    best, robot, taught = ns["best"], ns["robot"], ns["taught"]
    assert out.startswith("compliance/effective_mass = ")
    axis = ns["target"][:3, 2]  # the drill axis: the target's z
    ours, reference = (_surge_objective(robot, q, axis) for q in (best.q, taught))
    np.testing.assert_allclose([best.value, best.reference_value], [ours, reference], rtol=1e-9)
    assert f"{100 * (1 - ours / reference):.1f}" == "7.5"  # the snippet's assert, recomputed
    assert f"improvement {100 * (1 - ours / reference):.2f} %" in out
    np.testing.assert_allclose(ns["pose_of"](robot, best.q)[:3, 3], ns["target"][:3, 3],
                               atol=1e-9)


def _interval_line(out, ns):
    """The z line of the summary, and the numbers behind it by a delta method written here:
    δz = Σ c_i g_i with g_i = J_zi (J_iᵀ w) (joints method, Pinocchio's frame Jacobian), its
    variance gᵀ Σ_c g with the identification's covariance of the compliances, half-widths
    t(0.975, dof) √var and t √(var + σ²) (σ: the fitted noise), scipy's t quantile."""
    import pinocchio as pin
    from scipy import stats

    (line,) = [ln.strip() for ln in out.splitlines() if ln.strip().startswith("z:")]
    assert line == "z: -3.836 ± 0.31 (confidence), ± 0.54 (prediction)"
    assert out.splitlines()[0].endswith("[mm] (delta method, exact (linear in the compliances)):")
    d, fanuc = ns["d"], ns["fanuc"]
    fit = ns["identify_joint_stiffness"](fanuc, ns["csv"])
    q, w = np.asarray(d.q), np.asarray(d.wrench)
    model = fanuc.model
    J = pin.computeFrameJacobian(model, model.createData(), q, model.getFrameId("tool"),
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    g = J[2] * (J.T @ w)
    var = g @ np.asarray(fit.compliance_covariance) @ g
    t = stats.t.ppf(0.975, fit.dof)
    z, half, half_pred = (1e3 * g @ np.asarray(fit.compliance), 1e3 * t * np.sqrt(var),
                          1e3 * t * np.sqrt(var + fit.noise_std**2))
    assert (f"{z:.4g}", f"{half:.2g}", f"{half_pred:.2g}") == ("-3.836", "0.31", "0.54")
    ci, pi = 1e3 * np.asarray(d.confidence_interval[2]), 1e3 * np.asarray(d.prediction_interval[2])
    np.testing.assert_allclose([ci.mean(), np.ptp(ci) / 2, np.ptp(pi) / 2], [z, half, half_pred],
                               rtol=1e-9)


PROMISES = {
    "tip LOCAL_WORLD_ALIGNED": _lwa,
    "[ 0.09 -0.09  0.  ] mm": _tip_mm,
    "6, K_tt block [N/m]": _rank_and_ktt,
    "3198 N/m in the plane, inf along z": _k_min,
    "z: -3.836 ± 0.31 (confidence), ± 0.54 (prediction) [mm]": _interval_line,
    "every branch within the joint limits": _ik_table,
    "compliance/effective mass along the drill": _posture,
}


def _shapes(ns):
    d = ns["d"]
    assert np.shape(d.displacement_covariance) == (6, 6)
    assert np.shape(d.compliance_covariance) == (6, 6, 6, 6)
    assert np.shape(d.confidence_interval) == (6, 2) and d.confidence == 0.95
    assert np.shape(d.prediction_interval) == (6, 2)
    lo, hi = np.asarray(d.confidence_interval)[:3].T
    plo, phi = np.asarray(d.prediction_interval)[:3].T
    assert np.all(plo < lo) and np.all(phi > hi)  # the fitted noise widens it
    robot = ns["robot"]
    d90 = stiffkit.deflection(robot, d.q, d.wrench, uncertainty=dict(confidence=0.9))
    assert np.all(np.ptp(d90.confidence_interval[:3], axis=1)
                  < np.ptp(d.confidence_interval[:3], axis=1))


def _pose_4x4(ns):
    import pinocchio as pin

    robot, q = ns["robot"], ns["taught"]
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    np.testing.assert_allclose(ns["target"], data.oMf[robot.model.getFrameId("tool")]
                               .homogeneous, atol=1e-12)


def _one_newton_x(ns):
    d = ns["d"]
    assert np.array_equal(np.asarray(d.wrench), [1.0, 0, 0, 0, 0, 0])
    assert d.frame == "tip" and d.reference_frame == "LOCAL_WORLD_ALIGNED"  # world axes


def _unit_modal_mass(ns):
    """Tool twists of unit-modal-mass modes: their modal sum Σ ψ ψᵀ / ω² is the static
    compliance, here against ``cartesian_stiffness`` of the same method (which knows no mass;
    modes scaled by a would sum to a² C)."""
    r = ns["r"]
    psi, w = np.asarray(r.tool_shapes), np.asarray(r.angular_frequencies)
    assert psi.shape == (6, r.n_modes) and np.all(np.diff(r.frequencies) >= 0)
    C = stiffkit.cartesian_stiffness(ns["robot"], ns["q"], method="vjm").compliance
    np.testing.assert_allclose((psi / w**2) @ psi.T + np.asarray(r.residual_compliance), C,
                               rtol=0, atol=1e-12 * np.abs(C).max())


def _mode_1_effective_masses(ns):
    """Mode 1's effective masses at the tool: 1/ψ_d² of its unit-modal-mass tool twist [kg along
    x, y, z; kg·m² about them]."""
    r = ns["r"]
    psi = np.asarray(r.tool_shapes)[:, 0]
    np.testing.assert_allclose(np.asarray(r.effective_masses[0]), 1.0 / psi**2, rtol=1e-9)


def _receptance_6x6(ns):
    """H is 6x6 per frequency and tends to the static compliance at low frequency (1 Hz is far
    below the first mode here)."""
    H, r = ns["H"], ns["r"]
    assert np.shape(H.receptance) == (len(H.frequencies), 6, 6)
    assert H.frequencies[0] == 1 and H.frequencies[-1] == 1000 and r.frequencies[0] > 10
    C = stiffkit.cartesian_stiffness(ns["robot"], ns["q"], method="vjm").compliance
    np.testing.assert_allclose(np.abs(H.receptance[0]), np.abs(C), rtol=0,
                               atol=1e-2 * np.abs(C).max())


def _min_dynamic_stiffness(ns):
    """The smallest 1/|H_zz| over the sweep and its frequency, read off the receptance."""
    H = ns["H"]
    kz = 1.0 / np.abs(np.asarray(H.receptance)[:, 2, 2])
    i = int(np.argmin(kz))
    np.testing.assert_allclose([ns["k"], ns["f"]], [kz[i], H.frequencies[i]], rtol=1e-12)


#: the snippets' comments with a number on lines that print nothing: what checks each
NOTES = {
    "smallest 1/|H_zz| [N/m] and where [Hz]": _min_dynamic_stiffness,
    "mode 1's tool twist [m, rad], unit modal mass": _unit_modal_mass,
    "mode 1's effective masses at the tool [kg, kg·m²]": _mode_1_effective_masses,
    "receptance H(ω), 6x6 [m/N, ...]": _receptance_6x6,
    "1 N along world x at the tip": _one_newton_x,
    "eig(C_tt) = (0, 2.25e-5, 3.13e-4) m/N": _eig_ctt,
    "or dict(confidence=0.9, samples=..., seed=...)": _shapes,
    "6x6 [m², m·rad, rad²]; d.compliance_covariance (6, 6, 6, 6)": _shapes,
    "(6, 2) [m, rad]: where the true deflection is, 95 %": _shapes,
    "(6, 2): where a new measurement falls (adds the fitted noise)": _shapes,
    '4x4 pose of frame "tool" [m]': _pose_4x4,
}


@pytest.mark.parametrize("code", _blocks("python"))
def test_readme_python_snippets_print_what_they_promise(code):
    """Every ``print(...)  # comment`` line of a README snippet has its promise checked, and
    so has every other comment that states a number."""
    printed, ns = _run_recording_prints(code)
    for lineno, line in enumerate(code.splitlines(), start=1):
        if "#" not in line:
            continue
        comment = line.split("#", 1)[1].strip()
        if line.lstrip().startswith("print("):
            assert comment in PROMISES, f"README promise {comment!r} has no check in test_docs.py"
            (out,) = printed[lineno]
            PROMISES[comment](out, ns)
        elif any(ch.isdigit() for ch in comment):
            assert comment in NOTES, f"README comment {comment!r} has no check in test_docs.py"
            NOTES[comment](ns)


def test_readme_cross_validation_figures_are_printed(capsys):
    """The Uncertainty section's FANUC leave-one-out figures (mean, median, max, in-sample mean,
    coverage) are what ``stiffkit identify fanuc_r2000ic ... --cv loo`` prints, at the README's
    rounding (tests/prose_numbers.py). The CV itself is checked against a plain numpy
    leave-one-out refit in tests/test_identification.py."""
    import prose_numbers

    from stiffkit.cli import main

    text = " ".join(_section("Uncertainty").split())
    sentence = text[text.index("On the bundled FANUC R-2000iC data") :]
    command = re.search(r"`(stiffkit identify fanuc_r2000ic [^`]*--cv loo)`", sentence).group(1)
    argv = [str(ROOT / a) if a.startswith("urdf/") else a for a in shlex.split(command)[1:]]
    assert main(argv) in (0, None)
    out = capsys.readouterr().out
    quoted = prose_numbers.numbers(sentence.split(":", 1)[1])
    assert len(quoted) >= 5, quoted
    assert not prose_numbers.missing(sentence.split(":", 1)[1], out), (
        f"README Uncertainty figures not printed by `{command}`: "
        f"{prose_numbers.missing(sentence.split(':', 1)[1], out)}")


def test_readme_command_lines_run(tmp_path, monkeypatch, capsys):
    """Every command of the README's "Command line" block runs and exits 0 (files it writes go
    to a temporary folder)."""
    from stiffkit.cli import main

    (block,) = [b for b in _blocks("bash") if "stiffkit info" in b]
    monkeypatch.chdir(tmp_path)
    commands = [line.split("#", 1)[0].strip() for line in block.splitlines()]
    commands = [c for c in commands if c]
    assert len(commands) >= 8
    for command in commands:
        argv = shlex.split(command)
        assert argv[0] == "stiffkit"
        argv = [str(ROOT / a) if a.startswith("urdf/") else a for a in argv[1:]]
        assert main(argv) in (0, None), command
        capsys.readouterr()
    assert (tmp_path / "panda.stiffness.toml").is_file() and (tmp_path / "reactions.png").is_file()


def test_readme_lists_the_bundled_models():
    """The README's "Bundled models" sentence names exactly stiffkit.bundled_models(), and the
    FANUC's "43 measured deflections" are the bundled CSV's rows."""
    text = _section("Quick start")
    sentence = text[text.index("Bundled models") :].split("example-robot-data's")[0]
    sentence = " ".join(sentence.split())
    named = set(re.findall(r"`(\w+)`", sentence))
    assert named == set(stiffkit.bundled_models())
    rows = (ROOT / "urdf" / "fanuc_r2000ic.measurements.csv").read_text().strip().splitlines()
    assert "43 measured deflections" in sentence and len(rows) - 1 == 43


def test_ci_runs_the_readme_test_command():
    commands = [line for block in _blocks("bash") for line in block.splitlines()
                if line.startswith("python3 -m venv")]
    assert len(commands) == 2, "README keeps exactly two set-up commands"
    demo, tests = commands
    assert demo.endswith("stiffkit demo")
    assert tests in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_ci_fails_when_the_browser_tests_cannot_run():
    """.ci/run stops when setup-browser.sh fails (set -e, nothing swallowing its status) and
    exports STIFFKIT_REQUIRE_BROWSER=1 before the tests, under which tests/test_viz_browser.py
    fails instead of skipping."""
    run = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    lines = [ln.strip() for ln in run.splitlines() if ln.strip() and not ln.startswith("#")]
    assert "set -euo pipefail" in lines
    assert ".ci/setup-browser.sh" in lines  # alone on its line: no "|| ..." after it
    assert lines.index("export STIFFKIT_REQUIRE_BROWSER=1") < next(
        i for i, ln in enumerate(lines) if "pytest" in ln)
    helper = (ROOT / "tests" / "browser_required.py").read_text(encoding="utf-8")
    assert 'os.environ.get("STIFFKIT_REQUIRE_BROWSER") == "1"' in helper
    # every test that drives Chromium goes through the helper, and skips only through it
    drivers = [p for p in sorted((ROOT / "tests").glob("test_*.py")) if p.name != "test_docs.py"
               and "from stiffkit.viz.browser import" in p.read_text(encoding="utf-8")]
    assert {p.name for p in drivers} >= {"test_viz_browser.py", "test_explorer_browser.py"}
    for path in drivers:
        text = path.read_text(encoding="utf-8")
        assert "import browser_required" in text, path.name
        assert "pytest.skip(" not in text and "importorskip(" not in text, (
            f"{path.name} skips around tests/browser_required.py")
