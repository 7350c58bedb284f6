"""Timing of modal analysis (not a test): run ``python benchmarks/modal_timing.py``.

Measures, on example-robot-data's UR5 with its bundled spec, in one process:

1. the modal solution at one pose, ``stiffkit.modal`` with methods ``joints`` and ``vjm``
   (targets: under 100 µs and under 2 ms) and ``msa``, side by side with
   ``stiffkit.cartesian_stiffness`` of the same method (the ratio is what to read on a shared
   machine);
2. a map of the first natural frequency over 1e5 samples (``first_frequency_map``, with the
   directional indices and without) against the ``joints`` stiffness map on the same samples
   (target: at least 0.3x its throughput).

Runs alternate and the best of ``--repeat`` is kept (the machine may be shared); the whole set
runs ``--rounds`` times and every figure is printed as the range over the rounds (each ratio
taken within one round). A full run writes its report to ``benchmarks/results/modal_timing.txt``
(``--out``), headed by the command, the machine and its load, which the README quotes
(``tests/test_benchmarks.py`` checks every README figure is in it). ``--quick`` divides the map
size by 10 and stores nothing; ``--json`` prints the numbers of every round as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import stiffkit
from stiffkit.maps import SobolSampler, stiffness_map
from stiffkit.modal import first_frequency_map

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import RESULTS, Report, span  # noqa: E402

Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def _best_interleaved(fns: dict, repeat: int, inner: int = 1) -> dict:
    """Best time per call [s] of each function, runs alternating between them."""
    best = {k: np.inf for k in fns}
    for f in fns.values():  # warm-up (caches, imports)
        f()
    for _ in range(repeat):
        for k, f in fns.items():
            t = time.perf_counter()
            for _ in range(inner):
                f()
            best[k] = min(best[k], (time.perf_counter() - t) / inner)
    return best


def single_pose(repeat: int) -> dict:
    robot = stiffkit.load_robot("ur5")
    fns = {
        "modal_joints": lambda: stiffkit.modal(robot, Q),
        "cartesian_joints": lambda: stiffkit.cartesian_stiffness(robot, Q),
        "modal_vjm": lambda: stiffkit.modal(robot, Q, method="vjm"),
        "cartesian_vjm": lambda: stiffkit.cartesian_stiffness(robot, Q, method="vjm"),
        "modal_msa": lambda: stiffkit.modal(robot, Q, method="msa"),
        "cartesian_msa": lambda: stiffkit.cartesian_stiffness(robot, Q, method="msa"),
        "modal_vjm_beams": lambda: stiffkit.modal(robot, Q, method="vjm", mass="beams"),
    }
    inner = {"modal_msa": 5, "cartesian_msa": 5, "modal_vjm_beams": 10}
    out = {}
    for k, f in fns.items():
        out[k] = _best_interleaved({k: f}, repeat, inner.get(k, 200))[k]
    return {k: 1e6 * v for k, v in out.items()}


def maps(n: int, repeat: int) -> dict:
    robot = stiffkit.load_robot("ur5")
    q = SobolSampler(n, seed=1).block(robot, 0, n)
    fns = {
        "stiffness_joints": lambda: stiffness_map(robot, q, progress=False, chunk_size=10_000),
        "frequency": lambda: first_frequency_map(robot, q, chunk=10_000),
        "frequency_first_only": lambda: first_frequency_map(robot, q, directions=False,
                                                            chunk=10_000),
    }
    t = _best_interleaved(fns, repeat)
    return {"n": n, **{f"{k}_s": v for k, v in t.items()},
            "ratio": t["stiffness_joints"] / t["frequency"],
            "ratio_first_only": t["stiffness_joints"] / t["frequency_first_only"]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="map size / 10, nothing stored")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--rounds", type=int, default=2, help="runs of the whole set")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", type=Path, help="report file (default for a full run: "
                   "benchmarks/results/modal_timing.txt)")
    args = p.parse_args(argv)
    if not args.json:  # the header (machine, load at the start) before the runs
        out = args.out or (None if args.quick else RESULTS / "modal_timing.txt")
        report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), out,
                        packages=("numpy", "scipy", "pin"))
    rounds = [{"single": single_pose(args.repeat),
               "maps": maps(100_000 // (10 if args.quick else 1), args.repeat)}
              for _ in range(args.rounds)]
    if args.json:
        print(json.dumps(rounds, indent=1))
        return 0

    def over(part, key, fmt="{:.3g}", unit=""):
        return span([r[part][key] for r in rounds], fmt, unit)

    def ratio(a, b):
        return span([r["single"][a] / r["single"][b] for r in rounds], "{:.2g}")

    report(f"UR5, one process, best of {args.repeat}, {args.rounds} rounds (ranges over them):")
    for method, target in (("joints", "under 100 us"), ("vjm", "under 2 ms"), ("msa", "")):
        report(f"  modal {method:<6} {over('single', 'modal_' + method, '{:.0f}', 'us'):>12}   "
               f"cartesian_stiffness {over('single', 'cartesian_' + method, '{:.0f}', 'us'):>12}"
               f"   ratio {ratio('modal_' + method, 'cartesian_' + method)}x"
               + (f"   (target {target})" if target else ""))
    report(f"  modal vjm, mass='beams' (4 elements per beam piece) "
           f"{over('single', 'modal_vjm_beams', '{:.0f}', 'us')}")
    report(f"first-frequency map, {rounds[0]['maps']['n']} samples: "
           f"{over('maps', 'frequency_s', unit='s')} (with x/y/z), "
           f"{over('maps', 'frequency_first_only_s', unit='s')} (first only); joints stiffness "
           f"map {over('maps', 'stiffness_joints_s', unit='s')}")
    report(f"  throughput ratio {over('maps', 'ratio', '{:.2f}')}x with the directional indices, "
           f"{over('maps', 'ratio_first_only', '{:.2f}')}x first only (target 0.3x)")
    report.save()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
