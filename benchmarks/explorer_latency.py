"""Explorer latency: slider move -> updated scene, UR5, method vjm, 100 N at the tool.

A move is a joint slider's value set on the server (what viser does when the page reports a
drag: the slider's callback runs synchronously), timed until the overlays are recomputed, the
readout is written and every scene node is moved (messages queued for the page). The baseline
in the same process is the bare ``stiffkit.deflection`` call the update cannot avoid, so the
ratio says what drawing costs on top. With ``--browser`` a headless Chromium page is connected
while timing (the messages then really go out), and the round trip from a CDP key press on the
page's slider to the page showing the new numbers is timed as well.

    python benchmarks/explorer_latency.py [--moves 60] [--rounds 3] [--browser]

Target: under 50 ms per update. Timings on a shared machine are noisy: compare the ratios. The
moves run ``--rounds`` times (a fresh explorer each round) and every figure is printed as the
range over the rounds (each ratio taken within one round). A run writes its report to
``benchmarks/results/explorer_latency.txt`` (``--out``), headed by the command, the machine and
its load, which the README quotes (``tests/test_benchmarks.py`` checks every README figure is in
it).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import stiffkit
from stiffkit.viz.explorer import Explorer

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import RESULTS, Report, span  # noqa: E402

Q = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
WRENCH = [0.0, 0.0, -100.0, 0.0, 0.0, 0.0]


def _browser_round_trip(ex, n: int) -> list[float]:
    from stiffkit.viz.browser import Browser

    find = ("(() => { const s = document.querySelectorAll('[role=slider]'); "
            "if (s.length < 3) return false; s[2].focus(); return true; })()")
    out = []
    with Browser(width=1000, height=700, timeout=120) as b:
        b.navigate(ex.url)
        b.wait_for(find, timeout=120)
        b.wait_for("/δp = \\[/.test(document.body.innerText)", timeout=120)
        for _ in range(n):
            before = b.evaluate("document.body.innerText.match(/δp = \\[[^\\]]+\\]/)[0]")
            t0 = time.perf_counter()
            for kind in ("keyDown", "keyUp"):
                b.call("Input.dispatchKeyEvent", type=kind, key="ArrowRight",
                       code="ArrowRight", windowsVirtualKeyCode=39)
            b.wait_for(f"document.body.innerText.match(/δp = \\[[^\\]]+\\]/)[0] !== "
                       f"{before!r}", timeout=60)
            out.append(time.perf_counter() - t0)
    return out


def _round(robot, moves_n: int, browser: bool) -> dict:
    """One explorer, ``moves_n`` slider moves: medians and p90s [s] of the update, its parts
    and the bare deflection() call (and the page round trip with ``browser``)."""
    ex = Explorer(robot, q=Q, method="vjm", wrench=WRENCH, port=0)
    try:
        rng = np.random.default_rng(0)
        moves = [(int(rng.integers(6)), float(rng.uniform(-5, 5))) for _ in range(moves_n)]
        for j, dv in moves[:5]:  # warm up
            ex._sliders[j].value = ex._sliders[j].value + dv
        wall, parts = [], {"compute": [], "readout": [], "draw": []}
        for j, dv in moves:
            s = ex._sliders[j]
            t0 = time.perf_counter()
            s.value = s.value + dv
            wall.append(time.perf_counter() - t0)
            for k in parts:
                parts[k].append(ex.timings[k])
            assert ex.error is None, ex.error
        base = []
        for j, dv in moves:
            q = ex.q.copy()
            q[j] += np.radians(dv)
            t0 = time.perf_counter()
            stiffkit.deflection(robot, q, WRENCH, method="vjm")
            base.append(time.perf_counter() - t0)
        out = {"base": base, "wall": wall, **parts,
               "ratio": statistics.median(wall) / statistics.median(base)}
        if browser:
            out["page"] = _browser_round_trip(ex, min(moves_n, 20))
        return out
    finally:
        ex.close()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--moves", type=int, default=60)
    p.add_argument("--rounds", type=int, default=3, help="explorers, one after the other")
    p.add_argument("--browser", action="store_true", help="connect headless Chromium too")
    p.add_argument("--out", type=Path, default=RESULTS / "explorer_latency.txt",
                   help="report file")
    args = p.parse_args(argv)
    report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), args.out,
                    packages=("numpy", "pin", "viser"))
    robot = stiffkit.load_robot("ur5")
    rounds = [_round(robot, args.moves, args.browser) for _ in range(args.rounds)]

    def ms(key, stat) -> str:
        f = statistics.median if stat == "median" else (lambda xs: np.quantile(xs, 0.9))
        return span([1e3 * f(r[key]) for r in rounds], "{:.1f}", "ms")

    def both(key) -> str:
        return f"median {ms(key, 'median')}, p90 {ms(key, 'p90')}"

    report(f"explorer latency, ur5, vjm, 100 N, {args.moves} slider moves per round, "
           f"{args.rounds} rounds (in-process, no page); ranges over the rounds")
    report(f"  baseline deflection() call   {both('base')}")
    report(f"  slider move -> scene updated {both('wall')}   ratio "
           f"{span([r['ratio'] for r in rounds], '{:.0f}')}x baseline")
    for k, label in (("compute", "overlays"), ("readout", "readout"),
                     ("draw", "viser nodes moved")):
        report(f"    {label:<18} {both(k)}")
    worst = max(statistics.median(r["wall"]) for r in rounds)
    best = min(statistics.median(r["wall"]) for r in rounds)
    verdict = "met" if worst < 0.050 else "NOT met" if best >= 0.050 else "met in some rounds"
    report(f"  target under 50 ms per update (median): {verdict}")
    if args.browser:
        report(f"  with a headless Chromium page: key press -> new numbers on the page "
               f"{both('page')} (software WebGL)")
    report.save()


if __name__ == "__main__":
    main()
