"""What the two benchmarks share: a printed report that is also stored, with a header that
says what ran, where and under what load (``tests/test_benchmarks.py`` checks the README's
Benchmarks section against the stored reports in ``benchmarks/results/``)."""

from __future__ import annotations

import datetime
import hashlib
import importlib.metadata
import os
import platform
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


def rss_mib(field: str = "VmHWM") -> float:
    """This process's peak (``VmHWM``) or current (``VmRSS``) resident set size [MiB], read from
    /proc where there is one: ``ru_maxrss`` would also count the parent's memory that a worker
    started with ``subprocess`` inherits from before its ``exec``."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # [MiB] on Linux


def script_digest(script: Path) -> str:
    """sha256 of the benchmark script and of this module: the stored report names the code that
    wrote it, so a test can tell a report from an older version of the benchmark."""
    h = hashlib.sha256()
    for path in (Path(script), Path(__file__)):
        h.update(path.read_bytes())
    return h.hexdigest()


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _memory_gib() -> str:
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
        return f"{pages * size / 2**30:.0f} GiB"
    except (ValueError, OSError, AttributeError):
        return "? GiB"


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "?"


def _versions(packages) -> str:
    out = [f"python {platform.python_version()}"]
    for name in packages:
        try:
            out.append(f"{name} {importlib.metadata.version(name)}")
        except importlib.metadata.PackageNotFoundError:
            out.append(f"{name} (not installed)")
    return ", ".join(out)


class Report:
    """Lines printed as they come and kept, then written (with the header) to ``path``."""

    def __init__(self, script: Path, argv: list[str], path: Path | None, packages=()):
        self.script, self.path = Path(script), path
        command = " ".join(["python", f"benchmarks/{self.script.name}", *argv])
        self.header = [
            f"# command: {command}",
            f"# script sha256: {script_digest(self.script)}",
            f"# started: {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC",
            f"# machine: {_cpu_model()}, {os.cpu_count()} CPUs, {_memory_gib()}, "
            f"{platform.system()} {platform.release()}",
            f"# software: {_versions(packages)}",
            f"# load average (1 min) at the start: {_load()}",
        ]
        self.lines: list[str] = []
        for line in self.header:
            print(line, flush=True)

    def __call__(self, text: str = "") -> None:
        print(text, flush=True)
        self.lines.extend(str(text).splitlines() or [""])

    def save(self) -> None:
        footer = f"# load average (1 min) at the end: {_load()}"
        print(footer)
        if self.path is None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text("\n".join([*self.header, *self.lines, footer]) + "\n",
                             encoding="utf-8")
        print(f"# written to {self.path}", file=sys.stderr)


def span(values, fmt: str = "{:.3g}", unit: str = "") -> str:
    """``lo–hi unit`` over ``values`` (one number when they print the same; "-" for none)."""
    if not len(values):
        return "-"
    lo, hi = fmt.format(min(values)), fmt.format(max(values))
    text = lo if lo == hi else f"{lo}–{hi}"
    return f"{text} {unit}".rstrip()


def seconds_span(values) -> str:
    """A time range in ms below 0.1 s, else in s, three significant digits."""
    if len(values) and max(values) < 0.1:
        return span([1e3 * v for v in values], unit="ms")
    return span(values, unit="s")
