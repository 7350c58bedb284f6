"""Exact-constraint elimination of stiffkit.msa on long welded chains: the spanning-tree
elimination (:mod:`stiffkit.msa.tree`) against the dense Gauss–Jordan elimination it replaced
(kept as ``tests/msa_dense_reference.py``), side by side in one process.

The model is the test suite's welded chain (``tests/test_msa_constraints.py``): ``n`` massive
links welded by fixed joints, 6 sprung revolute joints, under lumped self-weight — one cluster
of rigid offsets and rigid joint directions through the whole robot. Each row times
``build_dof_map`` (fastest of 3) on the structure ``deflection(..., method="msa")`` solves,
the dense reference up to ``--dense-max`` links (it is cubic in the cluster's nodes), and one
whole ``deflection(..., gravity="lumped", method="msa")`` call.

Usage::

    python benchmarks/msa_constraints.py            # 25 ... 8,000 links
    python benchmarks/msa_constraints.py --quick    # 25 ... 500 links
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="chains up to 500 links only")
    parser.add_argument("--dense-max", type=int, default=100,
                        help="longest chain the dense reference is timed on [links]")
    args = parser.parse_args()
    sizes = [25, 50, 100, 200, 500] + ([] if args.quick else [1000, 2000, 4000, 8000])
    print(f"{'links':>6} {'nodes':>6} {'tree [s]':>9} {'dense [s]':>10} {'dense/tree':>11} "
          f"{'deflection msa [s]':>19}")
    warm, q0, f0 = _chain_robot(10)  # imports, first calls
    stiffkit.deflection(warm, q0, frame=f0, gravity="lumped", method="msa")
    for n in sizes:
        robot, q, frame = _chain_robot(n)
        rs, _ = _loaded_structure(robot, q, frame)
        s = rs.structure
        args_ = (s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
        t_tree, dm = _best(lambda: build_dof_map(*args_))  # noqa: B023
        dense = ratio = ""
        if n <= args.dense_max:
            t_dense, (T_ref, _, _) = _best(lambda: dense_dof_map(s), 1)  # noqa: B023
            assert np.abs(dm.T.toarray() - T_ref).max() <= 1e-13 * np.abs(T_ref).max()
            dense, ratio = f"{t_dense:10.3f}", f"{t_dense / t_tree:10.0f}x"
        t_defl, _ = _best(lambda: stiffkit.deflection(  # noqa: B023
            robot, q, frame=frame, gravity="lumped", method="msa"), 1)  # noqa: B023
        print(f"{n:6d} {s.n_nodes:6d} {t_tree:9.3f} {dense:>10} {ratio:>11} {t_defl:19.2f}",
              flush=True)


if __name__ == "__main__":
    main()
