"""Throughput of stiffness maps (not a test): run ``python benchmarks/map_throughput.py``.

Measures, on example-robot-data's UR5 with its bundled spec:

1. ``joints`` and ``vjm`` map throughput in one process against a bare loop that only calls
   ``pin.computeFrameJacobian`` on the same configurations (targets: >= 0.5x and >= 0.25x),
   with a breakdown of where the time goes;
2. 1,000,000 ``joints`` samples on one core streamed to disk (target: < 10 s), and the peak
   resident memory of streamed runs of 1e5 and 1e6 samples (each in a fresh process: memory
   flat in N);
3. two Dask workers against one on 1,000,000 samples streamed to disk, default chunking
   (target: >= 1.7x).

Every measurement is the best of ``--repeat`` runs; the whole set runs ``--rounds`` times and
every figure is printed as the range over the rounds (min–max; each ratio taken within one
round), since the machine may be shared. ``--quick`` divides the sizes by 10 and stores
nothing; a full run writes its report to ``benchmarks/results/map_throughput.txt`` (``--out``),
which the README quotes (``tests/test_benchmarks.py`` checks every README figure is in it).
``--json`` prints the numbers of every round as JSON instead.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import stiffkit
from stiffkit.indices import scalar_indices
from stiffkit.maps import SobolSampler, stiffness_map
from stiffkit.maps.compute import _SUB_BLOCK, _gather, _Gathered, _plan, bare_jacobian_loop
from stiffkit.maps.parallel import local_cluster
from stiffkit.methods.joints import joint_compliances

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import RESULTS, Report, rss_mib, span  # noqa: E402


def _best(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def _joint_jacobians_loop(robot, q) -> None:
    """Only ``computeJointJacobians`` (the map's per-sample call) over ``q``."""
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    for i in range(len(q)):
        pin.computeJointJacobians(model, data, q[i])


def throughput(n: int, repeat: int) -> dict:
    """Samples per second of the map and of the bare Jacobian loop (same configurations)."""
    robot = stiffkit.load_robot("ur5")
    sampler = SobolSampler(n, seed=1)
    q = sampler.block(robot, 0, n)
    out: dict = {"n": n}
    t_bare = _best(lambda: bare_jacobian_loop(robot, q), repeat)
    out["bare_us"] = 1e6 * t_bare / n
    # the Pinocchio call the map makes per sample, alone in the same kind of loop
    t_jj = _best(lambda: _joint_jacobians_loop(robot, q), repeat)
    out["bare_joint_jacobians_us"] = 1e6 * t_jj / n
    for method in ("joints", "vjm"):
        t = _best(lambda m=method: stiffness_map(robot, q, method=m, progress=False,
                                                 chunk_size=10_000), repeat)
        out[f"{method}_us"] = 1e6 * t / n
        out[f"{method}_ratio"] = t_bare / t
    # where the time goes (joints): the Jacobian loop + stacking, C, the indices
    model = robot.model
    fid = robot.frame_id(robot.tip_frame)
    c = joint_compliances(robot)
    m = min(n, 10_000)
    qs = q[:m]
    plan = _plan(robot, fid, ())

    def gather():  # in the kernel's sub-blocks, as compute_block runs it
        g = _Gathered.empty(m, model.nv, 0)
        for a in range(0, m, _SUB_BLOCK):
            _gather(plan, qs[a:a + _SUB_BLOCK], g.rows(a, a + _SUB_BLOCK))
        return g

    out["gather_us"] = 1e6 * _best(gather, repeat) / m
    J = gather().J
    from stiffkit.core.compliance import joint_cartesian_compliance

    out["compliance_us"] = 1e6 * _best(lambda: joint_cartesian_compliance(J, c), repeat) / m
    C = joint_cartesian_compliance(J, c)
    out["indices_us"] = 1e6 * _best(lambda: scalar_indices(C), repeat) / m
    out["joints_no_indices_ratio"] = out["bare_us"] / (out["gather_us"] + out["compliance_us"])
    return out


def _child(n: int, path: str, workers: int) -> None:
    """One streamed map in this (fresh) process; prints seconds and peak RSS as JSON."""
    robot = stiffkit.load_robot("ur5")
    t = time.perf_counter()
    ds = stiffness_map(robot, SobolSampler(n, seed=2), method="joints", progress=False,
                       out=path, resume=False, workers=workers)
    seconds = time.perf_counter() - t
    ds.close()
    print(json.dumps({"n": n, "seconds": seconds, "peak_rss_mib": rss_mib()}))


def streamed(n_small: int, n_large: int, suffix: str) -> dict:
    """Streamed runs of two sizes, each in a fresh process (peak RSS is per process)."""
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (n_small, n_large):
            path = str(Path(tmp) / f"map{n}{suffix}")
            run = subprocess.run([sys.executable, __file__, "--child", str(n), path], check=True,
                                 capture_output=True, text=True)
            out[n] = json.loads(run.stdout.strip().splitlines()[-1])
            out[n]["file_mib"] = _size(Path(path)) / 2**20
            _remove(Path(path))
    return out


def _remove(p: Path) -> None:
    if p.is_dir():
        shutil.rmtree(p)
    elif p.exists():
        p.unlink()


def _size(p: Path) -> int:
    if p.is_file():
        return p.stat().st_size
    return sum(f.stat().st_size for f in p.rglob("*") if f.is_file())


def dask_speedup(n: int, suffix: str, repeat: int) -> dict:
    """The same streamed map on a LocalCluster of one and of two single-threaded workers,
    with the default chunking; the best of ``repeat`` runs each, after a streamed warm-up
    (imports, robot rebuild, the first chunk's memory) outside the timing."""
    import distributed

    robot = stiffkit.load_robot("ur5")
    out = {"n": n}
    with tempfile.TemporaryDirectory() as tmp:
        for k in (1, 2):
            with local_cluster(k) as cluster:
                with distributed.Client(cluster) as client:
                    stiffness_map(robot, SobolSampler(50_000, seed=9), scheduler=client,
                                  progress=False, out=Path(tmp) / f"warm{k}{suffix}",
                                  resume=False).close()
                    best = np.inf
                    for r in range(repeat):
                        path = Path(tmp) / f"dask{k}-{r}{suffix}"
                        t = time.perf_counter()
                        stiffness_map(robot, SobolSampler(n, seed=3), scheduler=client,
                                      progress=False, out=path, resume=False).close()
                        best = min(best, time.perf_counter() - t)
                        _remove(path)  # before the kernel writes it back (its flush is CPU)
                    out[f"workers{k}_s"] = best
    out["speedup"] = out["workers1_s"] / out["workers2_s"]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="sizes / 10, report not stored")
    p.add_argument("--repeat", type=int, default=2, help="runs per measurement (best counts)")
    p.add_argument("--rounds", type=int, default=3, help="repetitions of the whole set")
    p.add_argument("--suffix", default=".zarr", choices=(".nc", ".zarr"))
    p.add_argument("--out", type=Path, help="report file (default for a full run: "
                   "benchmarks/results/map_throughput.txt)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--child", nargs=2, metavar=("N", "PATH"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        _child(int(args.child[0]), args.child[1], 1)
        return 0
    scale = 10 if args.quick else 1
    report = None
    if not args.json:
        out = args.out or (None if args.quick else RESULTS / "map_throughput.txt")
        report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), out,
                        packages=("numpy", "pin", "xarray", "zarr", "dask", "distributed"))
    rounds = []
    for _ in range(args.rounds):
        rounds.append({
            "throughput": throughput(100_000 // scale, args.repeat),
            "streamed": streamed(100_000 // scale, 1_000_000 // scale, args.suffix),
            "dask": dask_speedup(1_000_000 // scale, args.suffix, args.repeat),
        })
    if report is None:
        print(json.dumps({"cpu_count": os.cpu_count(), "rounds": rounds}, indent=1))
        return 0
    _print_report(report, rounds, args)
    report.save()
    return 0


def _print_report(report, rounds, args) -> None:
    def over(section, key, fmt="{:.2f}", unit=""):
        return span([r[section][key] for r in rounds], fmt, unit)

    t = rounds[0]["throughput"]
    report(f"UR5, {t['n']} samples, one process; ranges over {len(rounds)} rounds, each the "
           f"best of {args.repeat} runs:")
    report(f"  bare computeFrameJacobian loop  {over('throughput', 'bare_us', unit='us'):>16}"
           "/sample  (the reference)")
    report(f"  bare computeJointJacobians loop "
           f"{over('throughput', 'bare_joint_jacobians_us', unit='us'):>16}/sample  "
           "(the map's per-sample call)")
    report(f"  joints map                      {over('throughput', 'joints_us', unit='us'):>16}"
           f"/sample  ratio {over('throughput', 'joints_ratio', unit='x')} (target 0.5x)")
    report(f"  vjm map                         {over('throughput', 'vjm_us', unit='us'):>16}"
           f"/sample  ratio {over('throughput', 'vjm_ratio', unit='x')} (target 0.25x)")
    report(f"  joints breakdown: Jacobian loop + frame Jacobians "
           f"{over('throughput', 'gather_us', unit='us')}, C "
           f"{over('throughput', 'compliance_us', unit='us')}, scalar_indices "
           f"{over('throughput', 'indices_us', unit='us')} per sample; ratio without the "
           f"indices {over('throughput', 'joints_no_indices_ratio', unit='x')}")
    sizes = sorted(rounds[0]["streamed"])
    report(f"streamed joints maps to {args.suffix}, one core, each in a fresh process "
           "(target for the larger: under 10 s):")
    for n in sizes:
        runs = [r["streamed"][n] for r in rounds]
        report(f"  {n:>9} samples  {span([x['seconds'] for x in runs], '{:.2f}', 's'):>13}  "
               f"peak RSS {span([x['peak_rss_mib'] for x in runs], '{:.0f}', 'MiB'):>11}  "
               f"file {span([x['file_mib'] for x in runs], '{:.0f}', 'MiB'):>9}")
    report(f"Dask LocalCluster, {rounds[0]['dask']['n']} samples streamed: 1 worker "
           f"{over('dask', 'workers1_s', unit='s')}, 2 workers "
           f"{over('dask', 'workers2_s', unit='s')}, speedup {over('dask', 'speedup', unit='x')}"
           " (target 1.7x)")


if __name__ == "__main__":
    sys.exit(main())
