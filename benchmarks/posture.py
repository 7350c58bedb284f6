"""Task-space speed (not a test): run ``python benchmarks/posture.py [--quick] [--json]``.

Measures, on the bundled FANUC R-2000iC with its published joint stiffness, on one core (BLAS
held to one thread):

1. **one drilling pose**: a 5-DoF target (tool point and drill axis; the rotation about the
   axis free), objective compliance over effective mass along the drill axis (the
   breakthrough surge speed is ``F·sqrt(c/m)``). stiffkit's ``optimize_posture`` (every branch,
   free-angle scan, refinement) against the baseline published code typically runs: 100 starts
   (uniform within the joint limits) of ``scipy.optimize.minimize(method="SLSQP")`` with
   numerical (2-point) gradients over the six joints, joint limits as bounds, the tool point
   and axis as equality constraints, the objective divided by its value at the taught posture
   (so that SLSQP sees numbers of order 1), on the same model and objective
   (``stiffkit.cartesian_stiffness`` for the compliance, ``pin.crba`` and the frame Jacobian
   for the effective mass); a start counts when it ends on the target (1e-6 m and rad).
   Targets: the same or a lower objective value, at least 100x faster, under 1 s;
2. **a 1,000-waypoint milling path** (``plan_path``, dynamic programming over the free angle
   with a 2° joint-step bound, deflection objective): target under 30 s;
3. **a 100 x 100 task-space plane map** (``task_map``, fixed tool orientation): target under
   10 s.

Both sides of 1. run in the same process, one after the other; the machine may be shared, so
the ratio is the number to quote. The whole set runs ``--rounds`` times (default 2) and every
figure is printed as the range over the rounds (each ratio taken within one round). A full run
writes its report to ``benchmarks/results/posture.txt`` (``--out``), headed by the command, the
machine and its load, which the README quotes (``tests/test_benchmarks.py`` checks every README
figure is in it). ``--quick`` runs 10 SLSQP starts and small paths and maps (a smoke test, not
the benchmark; nothing stored).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

import stiffkit
from stiffkit.task import (
    Compliance,
    EffectiveMass,
    PathData,
    TaskGrid,
    optimize_posture,
    plan_path,
    pose_of,
    task_map,
)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import RESULTS, Report, span  # noqa: E402

TAUGHT = np.radians([10.0, 20.0, -10.0, 30.0, -40.0, 20.0])


def _best(fn, repeat: int):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


class SurgeBaseline:
    """The baseline's objective and constraints, one configuration at a time."""

    def __init__(self, robot, T):
        self.robot, self.model = robot, robot.model
        self.data = robot.model.createData()
        self.fid = robot.frame_id("tool")
        self.p, self.a = T[:3, 3], T[:3, 2]
        u = np.cross(self.a, [1.0, 0, 0])
        u = u / np.linalg.norm(u) if np.linalg.norm(u) > 1e-6 else np.cross(self.a, [0, 1.0, 0])
        self.u, self.v = u / np.linalg.norm(u), np.cross(self.a, u / np.linalg.norm(u))
        self.evaluations = 0
        self.scale = 1.0
        self.scale = self.value(TAUGHT)

    def objective(self, q) -> float:
        return self.value(q) / self.scale

    def value(self, q) -> float:
        self.evaluations += 1
        C = stiffkit.cartesian_stiffness(self.robot, q).compliance
        M = pin.crba(self.model, self.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        Ainv = J @ np.linalg.solve(M, J.T)
        mass = 1.0 / (self.a @ Ainv[:3, :3] @ self.a)
        return float(self.a @ C[:3, :3] @ self.a / mass)

    def pose(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        M = self.data.oMf[self.fid]
        return np.array(M.translation), np.array(M.rotation[:, 2])

    def equality(self, q) -> np.ndarray:
        p, z = self.pose(q)
        return np.concatenate([p - self.p, [z @ self.u, z @ self.v]])

    def axis_side(self, q) -> float:
        return float(self.pose(q)[1] @ self.a)


def baseline(robot, T, starts: int, seed: int = 0) -> dict:
    pb = SurgeBaseline(robot, T)
    lo = np.array([j.lower for j in robot.joints])
    hi = np.array([j.upper for j in robot.joints])
    rng = np.random.default_rng(seed)
    best, best_q, feasible = math.inf, None, 0
    cons = [{"type": "eq", "fun": pb.equality}, {"type": "ineq", "fun": pb.axis_side}]
    for q0 in lo + (hi - lo) * rng.random((starts, robot.nv)):
        r = minimize(pb.objective, q0, method="SLSQP", bounds=list(zip(lo, hi, strict=True)),
                     constraints=cons, options={"maxiter": 200, "ftol": 1e-12})
        viol = float(np.max(np.abs(pb.equality(r.x))))
        if viol < 1e-6 and pb.axis_side(r.x) > 0:
            feasible += 1
            if r.fun * pb.scale < best:
                best, best_q = float(r.fun) * pb.scale, r.x
    return {"value": best, "q": None if best_q is None else best_q.tolist(),
            "feasible_starts": feasible, "starts": starts, "evaluations": pb.evaluations}


def posture_benchmark(starts: int, repeat: int) -> dict:
    robot = stiffkit.load_robot("fanuc_r2000ic")
    T = pose_of(robot, TAUGHT)
    obj = Compliance("axis") / EffectiveMass("axis")
    t_ours, ours = _best(lambda: optimize_posture(robot, T, free_axis="z", objective=obj,
                                                  reference=TAUGHT), repeat)
    t0 = time.perf_counter()
    base = baseline(robot, T, starts)
    t_base = time.perf_counter() - t0
    return {"stiffkit_s": t_ours, "stiffkit_value": ours.value, "stiffkit_branch": ours.branch,
            "stiffkit_evaluations": ours.evaluations, "taught_value": ours.reference_value,
            "baseline_s": t_base, "baseline_value": base["value"],
            "baseline_feasible_starts": base["feasible_starts"], "baseline_starts": starts,
            "baseline_evaluations": base["evaluations"], "speedup": t_base / t_ours,
            "value_ratio": ours.value / base["value"], "unit": ours.unit}


def path_benchmark(n: int) -> dict:
    robot = stiffkit.load_robot("fanuc_r2000ic")
    T0 = pose_of(robot, TAUGHT)
    s = np.linspace(0.0, 1.0, n)[:, None]
    pos = T0[:3, 3] + s * np.array([0.0, 0.4, 0.0]) + 0.05 * np.sin(6 * np.pi * s) * \
        np.array([1.0, 0.0, 0.0])
    data = PathData(pos, np.tile(T0[:3, 2], (n, 1)), None,
                    np.tile([150.0, 80.0, -300.0, 0, 0, 0], (n, 1)))
    t0 = time.perf_counter()
    res = plan_path(robot, data, objective="deflection", max_joint_step=math.radians(2.0))
    return {"waypoints": n, "seconds": time.perf_counter() - t0,
            "largest_step_deg": math.degrees(float(res.joint_step.max())),
            "switches": len(res.switches)}


def map_benchmark(n: int) -> dict:
    robot = stiffkit.load_robot("fanuc_r2000ic")
    q = np.radians([0.0, 20.0, -10.0, 0.0, -60.0, 0.0])
    T0 = pose_of(robot, q)
    grid = TaskGrid.plane(T0[:3, 3], [1, 0, 0], [0, 1, 0], (-0.8, 0.8, n), (-1.5, 1.5, n))
    t0 = time.perf_counter()
    ds = task_map(robot, grid, reference=q)
    return {"cells": n * n, "seconds": time.perf_counter() - t0,
            "reachable": int(ds.attrs["reachable_cells"])}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--rounds", type=int, default=2, help="runs of the whole set")
    ap.add_argument("--json", action="store_true", help="print every round as JSON instead")
    ap.add_argument("--out", type=Path, help="report file (default for a full run: "
                    "benchmarks/results/posture.txt)")
    args = ap.parse_args(argv)
    if not args.json:  # the header (machine, load at the start) before the runs
        out = args.out or (None if args.quick else RESULTS / "posture.txt")
        report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), out,
                        packages=("numpy", "scipy", "pin"))
    rounds = []
    with threadpool_limits(1):
        for _ in range(args.rounds):
            rounds.append({"posture": posture_benchmark(10 if args.quick else 100,
                                                        1 if args.quick else 3),
                           "path": path_benchmark(100 if args.quick else 1000),
                           "map": map_benchmark(30 if args.quick else 100)})
    if args.json:
        print(json.dumps(rounds, indent=2))
        return
    _print_report(report, rounds)
    report.save()


def _print_report(report, rounds) -> None:
    post = [r["posture"] for r in rounds]
    first = post[0]

    def over(part, key, fmt="{:.3g}", unit=""):
        return span([r[part][key] for r in rounds], fmt, unit)

    report(f"{len(rounds)} rounds (ranges over them; BLAS on one thread)")
    report(f"drilling pose, FANUC R-2000iC, objective compliance/effective mass along the drill "
           f"axis [{first['unit']}]")
    report(f"  stiffkit optimize_posture : {over('posture', 'stiffkit_value', '{:.6g}')} "
           f"({' / '.join(sorted({p['stiffkit_branch'] for p in post}))}), "
           f"{over('posture', 'stiffkit_s', '{:.2f}', 's')}, "
           f"{over('posture', 'stiffkit_evaluations', '{:d}')} objective evaluations")
    report(f"  SLSQP x {first['baseline_starts']} starts     : "
           f"{over('posture', 'baseline_value', '{:.6g}')} "
           f"({over('posture', 'baseline_feasible_starts', '{:d}')} of {first['baseline_starts']}"
           f" starts end on the target), {over('posture', 'baseline_s', '{:.0f}', 's')}, "
           f"{over('posture', 'baseline_evaluations', '{:d}')} objective evaluations")
    report(f"  taught posture            : {over('posture', 'taught_value', '{:.6g}')}")
    rel = [abs(p["value_ratio"] - 1) for p in post]
    report(f"  |stiffkit - best SLSQP| / SLSQP: {span(rel, '{:.0e}')} (target: the same or "
           f"lower); stiffkit {over('posture', 'speedup', '{:.0f}')}x faster (target 100x); "
           f"stiffkit {over('posture', 'stiffkit_s', '{:.2f}', 's')} (target under 1 s)")
    report(f"path: {rounds[0]['path']['waypoints']} waypoints in "
           f"{over('path', 'seconds', '{:.1f}', 's')} (target under 30 s), largest joint step "
           f"{over('path', 'largest_step_deg')}° (bound 2°), "
           f"{over('path', 'switches', '{:d}')} branch switch(es)")
    report(f"plane map: {rounds[0]['map']['cells']} cells in "
           f"{over('map', 'seconds', '{:.1f}', 's')} (target under 10 s), "
           f"{over('map', 'reachable', '{:d}')} reachable")


if __name__ == "__main__":
    main()
