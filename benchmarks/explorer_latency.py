"""Explorer latency: slider move -> updated scene, UR5, method vjm, 100 N at the tool.

A move is a joint slider's value set on the server (what viser does when the page reports a
drag: the slider's callback runs synchronously), timed until the overlays are recomputed, the
readout is written and every scene node is moved (messages queued for the page). The baseline
in the same process is the bare ``stiffkit.deflection`` call the update cannot avoid, so the
ratio says what drawing costs on top. With ``--browser`` a headless Chromium page is connected
while timing (the messages then really go out), and the round trip from a CDP key press on the
page's slider to the page showing the new numbers is timed as well.

    python benchmarks/explorer_latency.py [--moves 60] [--browser]

Target: under 50 ms per update. Timings on a shared machine are noisy: compare the ratios.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import stiffkit
from stiffkit.viz.explorer import Explorer

Q = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
WRENCH = [0.0, 0.0, -100.0, 0.0, 0.0, 0.0]


def _ms(xs) -> str:
    return f"median {1e3 * statistics.median(xs):6.1f} ms, p90 {1e3 * np.quantile(xs, 0.9):6.1f} ms"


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


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--moves", type=int, default=60)
    p.add_argument("--browser", action="store_true", help="connect headless Chromium too")
    args = p.parse_args()
    robot = stiffkit.load_robot("ur5")
    ex = Explorer(robot, q=Q, method="vjm", wrench=WRENCH, port=0)
    try:
        rng = np.random.default_rng(0)
        moves = [(int(rng.integers(6)), float(rng.uniform(-5, 5))) for _ in range(args.moves)]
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
        print(f"explorer latency, ur5, vjm, {args.moves} slider moves (in-process, no page)")
        print(f"  baseline deflection() call   {_ms(base)}")
        print(f"  slider move -> scene updated {_ms(wall)}   "
              f"ratio {statistics.median(wall) / statistics.median(base):.1f}x baseline")
        for k, v in parts.items():
            print(f"    {k:<8} {_ms(v)}")
        ok = statistics.median(wall) < 0.050
        print(f"  target < 50 ms per update: {'met' if ok else 'NOT met'} (median)")
        if args.browser:
            rt = _browser_round_trip(ex, min(args.moves, 20))
            print(f"  with a headless Chromium page: key press -> new numbers on the page "
                  f"{_ms(rt)} (software WebGL)")
    finally:
        ex.close()


if __name__ == "__main__":
    main()
