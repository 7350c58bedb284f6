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


PROMISES = {
    "tip LOCAL_WORLD_ALIGNED": _lwa,
    "[ 0.09 -0.09  0.  ] mm": _tip_mm,
    "6, K_tt block [N/m]": _rank_and_ktt,
}


@pytest.mark.parametrize("code", _blocks("python"))
def test_readme_python_snippets_print_what_they_promise(code):
    """Every ``print(...)  # comment`` line of a README snippet has its promise checked."""
    printed, ns = _run_recording_prints(code)
    for lineno, line in enumerate(code.splitlines(), start=1):
        if not line.lstrip().startswith("print(") or "#" not in line:
            continue
        comment = line.split("#", 1)[1].strip()
        assert comment in PROMISES, f"README promise {comment!r} has no check in test_docs.py"
        (out,) = printed[lineno]
        PROMISES[comment](out, ns)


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
    browser = (ROOT / "tests" / "test_viz_browser.py").read_text(encoding="utf-8")
    assert 'os.environ.get("STIFFKIT_REQUIRE_BROWSER") == "1"' in browser
