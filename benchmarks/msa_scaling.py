"""Scaling of stiffkit.msa (build + solve) against OpenSeesPy and PyNite.

The structure is a long multi-bay, multi-storey 3D frame — 3 bays deep, 5 storeys, ``nx`` bays
long (4 m bays, 3 m storeys), every ground node clamped, so it stays well conditioned at any
size: columns, beams in x and in y, steel square tubes (E = 210 GPa, A = 40 cm², I = 3e-5 m⁴).
Loads: 1 kN along x, 0.5 kN along y and −10 kN along z at every roof node. Small sizes use
fewer bays deep and storeys. Every measurement runs in a fresh worker process: it first solves
a tiny model (imports, shared-library loading) and then times, for one size, building the
model from coordinate/connectivity arrays plus one linear static solve, reading back all
nodal displacements; the fastest of 2–5 runs is reported (the machine may be shared). Peak
memory is the worker's maximum resident set size.

Usage::

    python benchmarks/msa_scaling.py            # 10 ... 100,000 elements
    python benchmarks/msa_scaling.py --quick    # 10 ... 1,000 elements

Needs numpy and scipy; compares with ``openseespy`` and ``PyNiteFEA`` where installed, and
times stiffkit's ``band`` and ``splu`` back-ends beside ``auto`` (which takes PARDISO with
``pypardiso`` installed, for large models). Every code solves the same frames, so the memory
and time ratios are side by side (OpenSees runs up to 100,000 elements: about 20 s there).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
E, G = 2.1e11, 8.1e10  # [Pa]
AREA, INERTIA, TORSION = 4.0e-3, 3.0e-5, 5.0e-5  # [m², m⁴, m⁴]
BAY, STOREY = 4.0, 3.0  # [m]
ROOF_LOAD = (1.0e3, 0.5e3, -1.0e4)  # [N]

#: (nx, ny, nz) bays long, bays deep, storeys, and the largest size each peer is run at
SIZES = [(1, 1, 1), (9, 1, 2), (18, 3, 5), (54, 3, 5), (181, 3, 5), (545, 3, 5), (1817, 3, 5)]
PEER_LIMITS = {"pynite": 3_100, "opensees_SparseSYM": 31_000}  # SparseSYM crashes at 100k


def frame(nx: int, ny: int, nz: int):
    """Nodes [m], element connectivity, clamped nodes and roof nodes of the frame."""
    ix, iy, iz = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1), indexing="ij")
    nodes = np.column_stack([ix.ravel() * BAY, iy.ravel() * BAY, iz.ravel() * STOREY])
    idx = np.arange(nodes.shape[0]).reshape(nx + 1, ny + 1, nz + 1)
    columns = np.column_stack([idx[:, :, :-1].ravel(), idx[:, :, 1:].ravel()])
    beams_x = np.column_stack([idx[:-1, :, 1:].ravel(), idx[1:, :, 1:].ravel()])
    beams_y = np.column_stack([idx[:, :-1, 1:].ravel(), idx[:, 1:, 1:].ravel()])
    conn = np.vstack([columns, beams_x, beams_y])
    return nodes, conn, idx[:, :, 0].ravel(), idx[:, :, -1].ravel()


def n_elements(size) -> int:
    nx, ny, nz = size
    return (nx + 1) * (ny + 1) * nz + nx * (ny + 1) * nz + (nx + 1) * ny * nz


# --------------------------------------------------------------------------- workers
def _timed(build_and_solve, size):
    """Warm up on a tiny model, then the fastest of a few timed build + solve runs [s]."""
    build_and_solve(1, 1, 1)
    repeats = 5 if n_elements(size) <= 2_000 else 3 if n_elements(size) <= 20_000 else 2
    best, u = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        u = build_and_solve(*size)
        best = min(best, time.perf_counter() - t0)
    return best, u


def run_stiffkit(size, backend: str):
    sys.path.insert(0, str(ROOT))
    from stiffkit.msa import Analysis, FrameElements, LoadCase, NodalLoad, Structure, Support

    def build_and_solve(nx, ny, nz):
        nodes, conn, base, roof = frame(nx, ny, nz)
        el = FrameElements(conn, E=E, G=G, A=AREA, Iy=INERTIA, Iz=INERTIA, J=TORSION)
        s = Structure(nodes, el, supports=[Support(int(n)) for n in base])
        loads = LoadCase(nodal=[NodalLoad(roof, [*ROOF_LOAD, 0, 0, 0])])
        return Analysis(s, backend=backend).solve(loads).displacements

    return _timed(build_and_solve, size)


def run_opensees(size, system: str):
    import openseespy.opensees as ops

    def build_and_solve(nx, ny, nz):
        nodes, conn, base, roof = frame(nx, ny, nz)
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        for i, (x, y, z) in enumerate(nodes):
            ops.node(i, float(x), float(y), float(z))
        for n in base:
            ops.fix(int(n), 1, 1, 1, 1, 1, 1)
        ops.geomTransf("Linear", 1, 0.0, 1.0, 0.0)  # columns (vertical)
        ops.geomTransf("Linear", 2, 0.0, 0.0, 1.0)  # beams
        vertical = np.abs(nodes[conn[:, 1], 2] - nodes[conn[:, 0], 2]) > 0
        for e, (a, b) in enumerate(conn):
            ops.element("elasticBeamColumn", e, int(a), int(b), AREA, E, G, TORSION, INERTIA,
                        INERTIA, 1 if vertical[e] else 2)  # fmt: skip
        ops.timeSeries("Linear", 1)
        ops.pattern("Plain", 1, 1)
        for n in roof:
            ops.load(int(n), *ROOF_LOAD, 0.0, 0.0, 0.0)
        ops.constraints("Plain")
        ops.numberer("RCM")
        ops.system(system)
        ops.algorithm("Linear")
        ops.integrator("LoadControl", 1.0)
        ops.analysis("Static")
        if ops.analyze(1) != 0:
            raise RuntimeError(f"OpenSees analysis with system {system} failed")
        return np.array([ops.nodeDisp(i) for i in range(len(nodes))])

    return _timed(build_and_solve, size)


def run_pynite(size):
    from Pynite import FEModel3D

    def build_and_solve(nx, ny, nz):
        nodes, conn, base, roof = frame(nx, ny, nz)
        m = FEModel3D()
        for i, (x, y, z) in enumerate(nodes):
            m.add_node(f"N{i}", float(x), float(y), float(z))
        m.add_material("steel", E, G, 0.3, 7850.0)
        m.add_section("tube", AREA, INERTIA, INERTIA, TORSION)
        for e, (a, b) in enumerate(conn):
            m.add_member(f"M{e}", f"N{a}", f"N{b}", "steel", "tube")
        for n in base:
            m.def_support(f"N{n}", True, True, True, True, True, True)
        for n in roof:
            for direction, p in zip(("FX", "FY", "FZ"), ROOF_LOAD, strict=True):
                m.add_node_load(f"N{n}", direction, p)
        m.analyze_linear(check_stability=False, check_statics=False, sparse=True)
        keys = ("DX", "DY", "DZ", "RX", "RY", "RZ")
        return np.array([[getattr(m.nodes[f"N{i}"], k)["Combo 1"] for k in keys]
                         for i in range(len(nodes))])  # fmt: skip

    return _timed(build_and_solve, size)


def worker(code: str, size) -> None:
    if code.startswith("stiffkit_"):
        seconds, u = run_stiffkit(size, code.split("_", 1)[1])
    elif code.startswith("opensees_"):
        seconds, u = run_opensees(size, code.split("_", 1)[1])
    else:
        seconds, u = run_pynite(size)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # [MiB] on Linux
    roof_top = float(np.abs(u[:, :3]).max())
    print("RESULT" + json.dumps({"seconds": seconds, "peak_mib": peak, "umax": roof_top}))


# --------------------------------------------------------------------------- driver
def available_codes() -> list[str]:
    codes = ["stiffkit_auto", "stiffkit_band", "stiffkit_splu"]
    have = importlib.util.find_spec
    if have("openseespy") is not None:
        codes += ["opensees_BandGeneral", "opensees_UmfPack", "opensees_SparseSYM"]
    if have("Pynite") is not None:
        codes.append("pynite")
    return codes


def measure(code: str, size, timeout: float):
    env = dict(os.environ)
    spec = importlib.util.find_spec("openseespylinux")
    if code.startswith("opensees_") and spec is not None:
        lib = Path(spec.submodule_search_locations[0]) / "lib"
        env["LD_LIBRARY_PATH"] = f"{lib}{os.pathsep}{env.get('LD_LIBRARY_PATH', '')}"
    cmd = [sys.executable, __file__, "--worker", code, "--size", ",".join(map(str, size))]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")]
    if proc.returncode != 0 or not lines:
        why = proc.stderr.strip()[-300:] or f"exit status {proc.returncode}"
        print(f"  {code} at {n_elements(size)} elements failed: {why}")
        return None
    return json.loads(lines[-1][len("RESULT") :])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="sizes up to 1,000 elements only")
    parser.add_argument("--timeout", type=float, default=300.0, help="per measurement [s]")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--size", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker, tuple(int(v) for v in args.size.split(",")))
        return
    sizes = [s for s in SIZES if not args.quick or n_elements(s) <= 1_100]
    codes = available_codes()
    print(f"codes: {', '.join(codes)}; {os.cpu_count()} CPUs; times in s (build + solve)")
    rows = []
    for size in sizes:
        n_el = n_elements(size)
        row = {"elements": n_el}
        for code in codes:
            limit = PEER_LIMITS.get(code, np.inf)
            row[code] = measure(code, size, args.timeout) if n_el <= limit else None
        rows.append(row)
        _print_row(row, codes, header=len(rows) == 1)
    _print_ratios(rows, codes)


def _print_row(row, codes, header: bool) -> None:
    if header:
        print(f"{'elements':>9} " + " ".join(f"{c:>21}" for c in codes))
    cells = []
    for c in codes:
        r = row[c]
        cells.append(f"{r['seconds']:9.4f} ({r['peak_mib']:6.0f} MiB)" if r else f"{'-':>21}")
    print(f"{row['elements']:>9} " + " ".join(cells), flush=True)


def _print_ratios(rows, codes) -> None:
    ours = "stiffkit_auto"
    others = [c for c in codes if c != ours]
    print(f"\nratio = time of the other code / time of {ours} (> 1: stiffkit is faster)")
    print(f"{'elements':>9} " + " ".join(f"{c:>21}" for c in others) + f" {'rel. Δ max|u|':>14}")
    for row in rows:
        base = row[ours]
        cells, diffs = [], []
        for c in others:
            r = row[c]
            cells.append(f"{r['seconds'] / base['seconds']:21.2f}" if r and base else f"{'-':>21}")
            if r and base:
                diffs.append(abs(r["umax"] - base["umax"]) / base["umax"])
        diff = f"{max(diffs):14.1e}" if diffs else f"{'-':>14}"
        print(f"{row['elements']:>9} " + " ".join(cells) + " " + diff)


if __name__ == "__main__":
    main()
