"""Timing of modal analysis (not a test): run ``python benchmarks/modal_timing.py``.

Measures, on example-robot-data's UR5 with its bundled spec, in one process:

1. the modal solution at one pose, ``stiffkit.modal`` with methods ``joints`` and ``vjm``
   (targets: under 100 µs and under 2 ms) and ``msa``, side by side with
   ``stiffkit.cartesian_stiffness`` of the same method (the ratio is what to read on a shared
   machine);
2. a map of the first natural frequency over 1e5 samples (``first_frequency_map``, with the
   directional indices and without) against the ``joints`` stiffness map on the same samples
   (target: at least 0.3x its throughput).

Runs alternate and the best of ``--repeat`` is kept (the machine may be shared). ``--quick``
divides the map size by 10; ``--json`` prints the numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import stiffkit
from stiffkit.maps import SobolSampler, stiffness_map
from stiffkit.modal import first_frequency_map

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
    p.add_argument("--quick", action="store_true", help="map size / 10")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    res = {"cpu_count": os.cpu_count(), "load_average": os.getloadavg(),
           "single": single_pose(args.repeat),
           "maps": maps(100_000 // (10 if args.quick else 1), args.repeat)}
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    s, m = res["single"], res["maps"]
    print(f"UR5, one process, best of {args.repeat} (load average "
          f"{res['load_average'][0]:.1f} on {res['cpu_count']} cores):")
    for method, target in (("joints", "under 100 us"), ("vjm", "under 2 ms"), ("msa", "")):
        print(f"  modal {method:<6} {s['modal_' + method]:9.1f} us   cartesian_stiffness "
              f"{s['cartesian_' + method]:9.1f} us   ratio "
              f"{s['modal_' + method] / s['cartesian_' + method]:5.2f}x"
              + (f"   (target {target})" if target else ""))
    print(f"  modal vjm, mass='beams' (4 elements per beam piece) {s['modal_vjm_beams']:9.1f} us")
    print(f"first-frequency map, {m['n']} samples: {m['frequency_s']:.3f} s (with x/y/z), "
          f"{m['frequency_first_only_s']:.3f} s (first only); joints stiffness map "
          f"{m['stiffness_joints_s']:.3f} s")
    print(f"  throughput ratio {m['ratio']:.2f}x with the directional indices, "
          f"{m['ratio_first_only']:.2f}x first only (target >= 0.3x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
