"""The README's benchmark figures are the benchmarks' own printed output.

Each benchmark (every ``benchmarks/<name>.py`` but the shared ``_report.py``) stores the
report it prints in ``benchmarks/results/<name>.txt``, headed by the command, the machine, the
load and the sha256 of the code that wrote it. Here: every number in the README's Benchmarks
section is in the stored report of the bullet that quotes it (``tests/prose_numbers.py``:
same value at the README's rounding), each report is a full run written by the current
version of its benchmark, and the section names the command and the machine. Rerunning a
benchmark rewrites its report; the README is then refreshed from it.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import prose_numbers
import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"


def _section() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("## Benchmarks\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def _bullets() -> dict[str, str]:
    """{benchmark name: README bullet text}; the section's lead paragraph under ''."""
    parts = re.split(r"\n- (?=`python benchmarks/)", _section())
    out = {"": parts[0]}
    for part in parts[1:]:
        name = re.match(r"`python benchmarks/(\w+)\.py", part).group(1)
        out[name] = part
    return out


def _report(name: str) -> str:
    path = BENCHMARKS / "results" / f"{name}.txt"
    assert path.is_file(), f"no stored report {path.relative_to(ROOT)}: run the benchmark"
    return path.read_text(encoding="utf-8")


def _digest(name: str) -> str:
    spec = importlib.util.spec_from_file_location("_report", BENCHMARKS / "_report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.script_digest(BENCHMARKS / f"{name}.py")


NAMES = [n for n in _bullets() if n]
SCRIPTS = sorted(p.stem for p in BENCHMARKS.glob("*.py") if not p.stem.startswith("_"))

#: benchmarks whose README figures are not yet backed by a stored report of the current script,
#: with why: strict xfail, so an entry must go as soon as its report is stored and matches (the
#: tests then XPASS and fail). Refresh: run the command of the README bullet, then quote it.
PENDING: dict[str, str] = {}


def _marks(name):
    why = PENDING.get(name)
    return [pytest.mark.xfail(strict=True, reason=why)] if why else []


PARAMS = [pytest.param(n, marks=_marks(n), id=n) for n in NAMES]


def test_readme_quotes_every_benchmark():
    """One README bullet per benchmark script, none for a script that is not there."""
    assert sorted(NAMES) == SCRIPTS
    assert set(PENDING) <= set(NAMES)


@pytest.mark.parametrize("name", PARAMS)
def test_stored_report_is_a_full_run_of_the_current_benchmark(name):
    """The report was written by this version of the benchmark (sha256 of the script and
    benchmarks/_report.py), by a full run (not --quick), and says where it ran."""
    report = _report(name)
    header = dict(re.findall(r"^# ([\w ()1-]+): (.*)$", report, re.M))
    stated = re.match(r"`([^`]*)`", _bullets()[name]).group(1)  # the bullet's command
    assert header["script sha256"] == _digest(name), (
        f"benchmarks/results/{name}.txt was written by another version of benchmarks/{name}.py"
        f" or benchmarks/_report.py: rerun `{stated}` and refresh the README from its report")
    assert header["command"].startswith(f"python benchmarks/{name}.py")
    assert "--quick" not in header["command"]
    assert "CPUs" in header["machine"] and "load average (1 min) at the end" in header


@pytest.mark.parametrize("name", PARAMS)
def test_readme_figures_are_in_the_stored_report(name):
    """Every number of the README's bullet on ``name`` (times, ratios, memory, sizes, targets)
    is printed in its stored report, at the README's rounding."""
    missing = prose_numbers.missing(_bullets()[name], _report(name))
    assert not missing, (f"README figures not in benchmarks/results/{name}.txt: {missing} "
                         "(quote the report, or rerun the benchmark)")


@pytest.mark.parametrize("name", PARAMS)
def test_readme_bullet_names_command_machine_and_load(name):
    """The bullet quotes the stored report's command; a report written under load (1-min load
    average above half the CPUs) is said to be in the bullet, with the load it printed."""
    report, bullet = _report(name), _bullets()[name]
    header = dict(re.findall(r"^# ([\w ()1-]+): (.*)$", report, re.M))
    command = header["command"]
    assert f"`{command}`" in bullet, f"the README bullet must quote `{command}`"
    cpus = int(re.search(r"(\d+) CPUs", header["machine"]).group(1))
    loads = [float(header[k]) for k in ("load average (1 min) at the start",
                                        "load average (1 min) at the end")]
    if max(loads) > cpus / 2:
        said = [f"{v:.2f}" for v in loads]
        assert "load average" in bullet and all(v in bullet for v in said), (
            f"benchmarks/results/{name}.txt ran at a load average of {said[0]} to {said[1]} on "
            f"{cpus} CPUs: the README bullet must say so, quoting both")


def test_readme_section_lead_names_the_machine():
    """The lead paragraph's numbers (the machine) come from the reports, and it says that the
    figures are ranges over runs."""
    lead = _bullets()[""]
    stored = [n for n in NAMES if (BENCHMARKS / "results" / f"{n}.txt").is_file()]
    reports = "\n".join(_report(n) for n in stored)
    assert not prose_numbers.missing(lead, reports)
    assert "range" in lead
