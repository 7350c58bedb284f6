"""Exact-constraint elimination of stiffkit.msa on long welded chains: the spanning-tree
elimination (:mod:`stiffkit.msa.tree`) against the dense Gauss–Jordan elimination it replaced
(kept as ``tests/msa_dense_reference.py``), side by side in one process.

The model is the test suite's welded chain (``tests/test_msa_constraints.py``): ``n`` massive
links welded by fixed joints, 6 sprung revolute joints, under lumped self-weight — one cluster
of rigid offsets and rigid joint directions through the whole robot. Each row times
``build_dof_map`` (fastest of 3) on the structure ``deflection(..., method="msa")`` solves,
the dense reference up to ``--dense-max`` links (it is cubic in the cluster's nodes), and one
whole ``deflection(..., gravity="lumped", method="msa")`` call.

The sizes run ``--rounds`` times and every figure is printed as the range over the rounds
(each ratio taken within one round). A full run writes its report to
``benchmarks/results/msa_constraints.txt`` (``--out``), headed by the command, the machine and
its load, which the README quotes (``tests/test_benchmarks.py`` checks every README figure is in
it).

Usage::

    python benchmarks/msa_constraints.py            # 25 ... 8,000 links
    python benchmarks/msa_constraints.py --quick    # 25 ... 500 links, nothing stored
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

sys.path.insert(0, str(ROOT / "benchmarks"))
from _report import RESULTS, Report, span  # noqa: E402
from msa_dense_reference import dense_dof_map  # noqa: E402
from test_msa_constraints import _chain_robot, _loaded_structure  # noqa: E402

import stiffkit  # noqa: E402
from stiffkit.msa.constraints import build_dof_map  # noqa: E402


def _best(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _row(n: int, dense_max: int) -> dict:
    robot, q, frame = _chain_robot(n)
    rs, _ = _loaded_structure(robot, q, frame)
    s = rs.structure
    args_ = (s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    t_tree, dm = _best(lambda: build_dof_map(*args_))
    row = {"nodes": s.n_nodes, "tree": t_tree}
    if n <= dense_max:
        t_dense, (T_ref, _, _) = _best(lambda: dense_dof_map(s), 1)
        assert np.abs(dm.T.toarray() - T_ref).max() <= 1e-13 * np.abs(T_ref).max()
        row.update(dense=t_dense, ratio=t_dense / t_tree)
    row["deflection"], _ = _best(lambda: stiffkit.deflection(
        robot, q, frame=frame, gravity="lumped", method="msa"), 1)
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="chains up to 500 links only, nothing stored")
    parser.add_argument("--dense-max", type=int, default=100,
                        help="longest chain the dense reference is timed on [links]")
    parser.add_argument("--rounds", type=int, default=2, help="sweeps of all sizes")
    parser.add_argument("--out", type=Path, help="report file (default for a full run: "
                        "benchmarks/results/msa_constraints.txt)")
    args = parser.parse_args(argv)
    out = args.out or (None if args.quick else RESULTS / "msa_constraints.txt")
    report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), out,
                    packages=("numpy", "scipy"))
    sizes = [25, 50, 100, 200, 500] + ([] if args.quick else [1000, 2000, 4000, 8000])
    warm, q0, f0 = _chain_robot(10)  # imports, first calls
    stiffkit.deflection(warm, q0, frame=f0, gravity="lumped", method="msa")
    rows = {n: [] for n in sizes}
    for _ in range(args.rounds):
        for n in sizes:
            rows[n].append(_row(n, args.dense_max))
    report(f"welded chains, {args.rounds} rounds (ranges over them); tree and dense: "
           f"build_dof_map, fastest of 3 / one run; deflection: one whole msa call [s]")
    report(f"{'links':>6} {'nodes':>6} {'tree':>13} {'dense':>13} {'dense/tree':>13} "
           f"{'deflection msa':>15}")
    for n, rs in rows.items():
        def col(key, fmt="{:.3g}", unit="s", rs=rs):
            return span([r[key] for r in rs], fmt, unit) if key in rs[0] else ""

        report(f"{n:6d} {rs[0]['nodes']:6d} {col('tree'):>13} {col('dense'):>13} "
               f"{col('ratio', '{:.0f}', 'x'):>13} {col('deflection'):>15}")
    report.save()


if __name__ == "__main__":
    main()
