"""Scaling of stiffkit.msa (build + solve) against OpenSeesPy and PyNite.

The structure is a long multi-bay, multi-storey 3D frame — 3 bays deep, 5 storeys, ``nx`` bays
long (4 m bays, 3 m storeys), every ground node clamped, so it stays well conditioned at any
size: columns, beams in x and in y, steel square tubes (E = 210 GPa, A = 40 cm², I = 3e-5 m⁴).
Loads: 1 kN along x, 0.5 kN along y and −10 kN along z at every roof node. Small sizes use
fewer bays deep and storeys. Every measurement runs in a fresh worker process: it first solves
a tiny model (imports, shared-library loading; the resident set size after it is the
"start" memory) and then times, for one size, building the model from coordinate/connectivity
arrays plus one linear static solve, reading back all nodal displacements; the fastest of 5, 3
or 2 repetitions counts (one above 50,000 elements). Peak memory is the worker's peak resident
set size (``VmHWM``).

The whole sweep runs ``--rounds`` times, the codes interleaved within each size and round, so
every figure is printed as the range over the rounds (min–max) and every ratio is taken within
one round (the machine may be shared: ratios against a slower peer move with the load).

Codes: stiffkit's ``auto`` (the band solver on these frames), ``band``, ``splu`` (SciPy's
SuperLU) and ``pardiso`` (with ``pypardiso``); every OpenSees linear system that solves these
frames (``OPENSEES_SYSTEMS``; ``FullGeneral`` is dense, so only up to 1,100 elements); PyNite up
to 3,100 elements. OpenSees' ``SProfileSPD`` and ``Diagonal`` are left out: they do not give
these frames' displacements (``Diagonal`` lumps the matrix, for explicit dynamics; ``SProfileSPD``
is off by about 3e-4 in max |u|). "fastest OpenSees" is, per round, the fastest of the systems
whose max |u| agrees with stiffkit's to 1e-6. A worker killed by a signal is printed as
"crashed (signal N)".

Usage::

    python benchmarks/msa_scaling.py --peers-100k   # 10 ... 100,000 elements, all codes
    python benchmarks/msa_scaling.py                # OpenSees only up to 30,010 elements
    python benchmarks/msa_scaling.py --quick        # 10 ... 1,000 elements, prints only

A full run writes its report to ``benchmarks/results/msa_scaling.txt`` (``--out``), which the
README quotes (``tests/test_benchmarks.py`` checks that every README figure is in it). Needs
numpy and scipy; compares with ``openseespy``, ``PyNiteFEA`` and ``pypardiso`` where installed
(``pip install ".[benchmarks]"``).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import RESULTS, Report, rss_mib, seconds_span, span  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
E, G = 2.1e11, 8.1e10  # [Pa]
AREA, INERTIA, TORSION = 4.0e-3, 3.0e-5, 5.0e-5  # [m², m⁴, m⁴]
BAY, STOREY = 4.0, 3.0  # [m]
ROOF_LOAD = (1.0e3, 0.5e3, -1.0e4)  # [N]

#: (nx, ny, nz): bays long, bays deep, storeys
SIZES = [(1, 1, 1), (9, 1, 2), (18, 3, 5), (54, 3, 5), (181, 3, 5), (545, 3, 5), (1817, 3, 5)]
#: OpenSees linear systems that solve these frames (checked by max |u| in every run)
OPENSEES_SYSTEMS = ("BandGeneral", "BandSPD", "ProfileSPD", "SuperLU", "UmfPack", "SparseSYM",
                    "SparseSPD", "Mumps", "PFEM", "FullGeneral")
#: the largest size [elements] a code runs at (the others run at every size)
LIMITS = {"pynite": 3_100, "opensees_FullGeneral": 1_100}
#: OpenSees runs up to this size unless --peers-100k (then at every size)
OPENSEES_DEFAULT_MAX = 31_000
#: the README's targets: (elements, what, factor) — stiffkit at least ``factor`` times faster
TARGETS = [(1_025, "pynite", 50.0), (9_990, "fastest OpenSees", 1.0)]
TARGET_100K_SECONDS = 2.0
AGREE = 1e-6  # relative difference of max |u| below which two codes solved the same frame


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
    """Warm up on a tiny model, then a few timed build + solve runs: (times [s], displacements,
    resident set size after the warm-up [MiB])."""
    build_and_solve(1, 1, 1)
    start = rss_mib("VmRSS")
    n = n_elements(size)
    repeats = 5 if n <= 2_000 else 3 if n <= 20_000 else 2 if n <= 50_000 else 1
    times, u = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        u = build_and_solve(*size)
        times.append(time.perf_counter() - t0)
    return times, u, start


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
        times, u, start = run_stiffkit(size, code.split("_", 1)[1])
    elif code.startswith("opensees_"):
        times, u, start = run_opensees(size, code.split("_", 1)[1])
    else:
        times, u, start = run_pynite(size)
    result = {"seconds": min(times), "times": times, "peak_mib": rss_mib(), "start_mib": start,
              "umax": float(np.abs(u[:, :3]).max())}
    print("RESULT" + json.dumps(result))


# --------------------------------------------------------------------------- driver
def available_codes() -> list[str]:
    have = importlib.util.find_spec  # (no stiffkit import here: the workers are forked)
    codes = ["stiffkit_auto", "stiffkit_band", "stiffkit_splu"]
    if have("pypardiso") is not None:
        codes.append("stiffkit_pardiso")
    if have("openseespy") is not None:
        codes += [f"opensees_{system}" for system in OPENSEES_SYSTEMS]
    if have("Pynite") is not None:
        codes.append("pynite")
    return codes


def measure(code: str, size, timeout: float) -> dict:
    """One fresh worker: its result, or {"failed": why} (a signal, an error, a timeout)."""
    env = dict(os.environ)
    spec = importlib.util.find_spec("openseespylinux")
    if code.startswith("opensees_") and spec is not None:
        lib = Path(spec.submodule_search_locations[0]) / "lib"
        env["LD_LIBRARY_PATH"] = f"{lib}{os.pathsep}{env.get('LD_LIBRARY_PATH', '')}"
    cmd = [sys.executable, __file__, "--worker", code, "--size", ",".join(map(str, size))]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"failed": f"timed out ({timeout:.0f} s)"}
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")]
    if proc.returncode < 0:
        return {"failed": f"crashed (signal {-proc.returncode})"}
    if proc.returncode != 0 or not lines:
        last = (proc.stderr.strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
        return {"failed": f"failed: {last[:120]}"}
    return json.loads(lines[-1][len("RESULT") :])


def runs_at(code: str, n_el: int, peers_100k: bool) -> bool:
    if n_el > LIMITS.get(code, np.inf):
        return False
    return not (code.startswith("opensees_") and not peers_100k and n_el > OPENSEES_DEFAULT_MAX)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="sizes up to 1,025 elements, report not stored (unless --out)")
    parser.add_argument("--peers-100k", action="store_true",
                        help="run every OpenSees system at 99,970 elements too (long)")
    parser.add_argument("--rounds", type=int, default=3, help="sweeps of all sizes and codes")
    parser.add_argument("--timeout", type=float, default=600.0, help="per worker [s]")
    parser.add_argument("--out", type=Path, help="report file (default for a full run: "
                        "benchmarks/results/msa_scaling.txt)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--size", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker(args.worker, tuple(int(v) for v in args.size.split(",")))
        return
    out = args.out or (None if args.quick else RESULTS / "msa_scaling.txt")
    report = Report(Path(__file__), sys.argv[1:] if argv is None else list(argv), out,
                    packages=("numpy", "scipy", "openseespy", "PyNiteFEA", "pypardiso"))
    sizes = [s for s in SIZES if not args.quick or n_elements(s) <= 1_100]
    codes = available_codes()
    report(f"frames: {sizes[-1][1]} bays deep, {sizes[-1][2]} storeys, "
           f"{sizes[0][0]} to {sizes[-1][0]} bays long; {args.rounds} rounds; times: build + "
           f"solve; ratio: the code's time / stiffkit_auto's in the same round")
    report(f"codes: {', '.join(codes)}")
    summary = []
    for size in sizes:
        n_el = n_elements(size)
        todo = [c for c in codes if runs_at(c, n_el, args.peers_100k)]
        rounds = [{c: measure(c, size, args.timeout) for c in todo} for _ in range(args.rounds)]
        summary.append(_print_size(report, size, todo, rounds))
    _print_summary(report, summary)
    report.save()


def _ok(r) -> bool:
    return r is not None and "failed" not in r


def _print_size(report, size, codes, rounds) -> dict:
    """The block of one size; returns what the summary needs."""
    n_el, ours = n_elements(size), "stiffkit_auto"
    report(f"\n{n_el:,} elements ({size[0]} x {size[1]} x {size[2]}: bays long, bays deep, "
           f"storeys)")
    report(f"  {'code':<22} {'time':>17} {'ratio':>13} {'peak RSS':>13} {'start RSS':>10}"
           f" {'rel. diff. max|u|':>18}")
    row = {"elements": n_el, "ours": [r[ours]["seconds"] for r in rounds if _ok(r[ours])],
           "peak_ours": [r[ours]["peak_mib"] for r in rounds if _ok(r[ours])], "codes": {}}
    for c in codes:
        runs = [r[c] for r in rounds]
        good = [x for x in runs if _ok(x)]
        if not good:
            report(f"  {c:<22} {runs[0]['failed']}")
            continue
        ratios = [r[c]["seconds"] / r[ours]["seconds"] for r in rounds
                  if _ok(r[c]) and _ok(r[ours])]
        diffs = [abs(x["umax"] - r[ours]["umax"]) / r[ours]["umax"] for x, r in zip(runs, rounds,
                 strict=True) if _ok(x) and _ok(r[ours])]  # fmt: skip
        note = "" if len(good) == len(runs) else f"  ({len(runs) - len(good)} runs failed)"
        report(f"  {c:<22} {seconds_span([x['seconds'] for x in good]):>17} "
               f"{span(ratios, unit='x') if c != ours else '1':>13} "
               f"{span([x['peak_mib'] for x in good], '{:.0f}', 'MiB'):>13} "
               f"{span([x['start_mib'] for x in good], '{:.0f}', 'MiB'):>10} "
               f"{span(diffs, '{:.1e}') if diffs and c != ours else '-':>18}{note}")
        row["codes"][c] = {"seconds": [x["seconds"] for x in good], "ratios": ratios,
                           "peak": [x["peak_mib"] for x in good]}
    fastest = []  # per round: (ratio, system) of the fastest OpenSees system that agrees
    for r in rounds:
        cands = [(r[c]["seconds"] / r[ours]["seconds"], c.split("_", 1)[1]) for c in codes
                 if c.startswith("opensees_") and _ok(r[c]) and _ok(r[ours])
                 and abs(r[c]["umax"] - r[ours]["umax"]) <= AGREE * r[ours]["umax"]]
        if cands:
            fastest.append(min(cands))
    if fastest:
        names = sorted({name for _, name in fastest})
        report(f"  fastest OpenSees system: {' / '.join(names)}, "
               f"{span([x for x, _ in fastest], unit='x')} stiffkit_auto's time")
        row["fastest"] = ([x for x, _ in fastest], names)
    return row


def _print_summary(report, rows) -> None:
    report("\nsummary (ranges over the rounds; x: the other code's time / stiffkit_auto's)")
    for row in rows:
        if not row["ours"]:
            continue
        parts = [f"stiffkit {seconds_span(row['ours'])}, "
                 f"{span(row['peak_ours'], '{:.0f}', 'MiB')}"]
        for label, code in (("PyNite", "pynite"), ("OpenSees BandGeneral", "opensees_BandGeneral"),
                            ("PARDISO", "stiffkit_pardiso"), ("SuperLU", "stiffkit_splu")):
            r = row["codes"].get(code)
            if r and r["ratios"]:
                parts.append(f"{label} {seconds_span(r['seconds'])}, "
                             f"{span(r['peak'], '{:.0f}', 'MiB')}, {span(r['ratios'], unit='x')}")
        if "fastest" in row:
            ratios, names = row["fastest"]
            parts.append(f"fastest OpenSees ({' / '.join(names)}) {span(ratios, unit='x')}")
        for n_el, what, factor in TARGETS:
            if n_el == row["elements"]:
                parts.append(f"target: {what} at least {factor:g}x")
        if row["elements"] > 90_000:
            parts.append(f"target: stiffkit under {TARGET_100K_SECONDS:g} s")
        report(f"  {row['elements']:,} elements: " + "; ".join(parts))


if __name__ == "__main__":
    main()
