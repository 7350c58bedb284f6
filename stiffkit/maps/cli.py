"""``stiffkit map`` and ``stiffkit map-plot``: the command-line side of workspace maps.

:func:`add_map_parsers` adds both subcommands to the ``stiffkit`` parser; their handlers return
an exit code and raise :class:`~stiffkit.errors.StiffkitError` subclasses for the main loop to
print. An interrupted ``stiffkit map`` (Ctrl-C, or SIGTERM from a job scheduler or ``kill``)
keeps its finished chunks, says so and exits with 130 (Ctrl-C) or 143 (SIGTERM); the same
command resumes it.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from .._cli_args import check_output, integer_list, number_list
from ..errors import InputError

__all__ = ["add_map_parsers", "map_command", "map_plot_command", "Terminated"]

_EPILOG = ("An interrupted map (Ctrl-C or SIGTERM) keeps its finished chunks in FILE.parts and "
           "exits with code 130 (Ctrl-C) or 143 (SIGTERM); the same command resumes it. A full "
           "disk stops it with exit code 2, finished chunks kept. FILE.lock marks a running "
           "map: a second map on the same FILE is refused.")


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C raises KeyboardInterrupt (so a map stops the same way)."""


@contextmanager
def _signals_like_ctrl_c():
    """Inside the block SIGTERM raises :class:`Terminated` (a second one ends the process at
    once) and a file-size limit is an error, not a kill (SIGXFSZ ignored)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminated(signum, frame):
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        raise Terminated

    old = signal.signal(signal.SIGTERM, terminated)
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _ints(text: str, what: str) -> list[int]:
    values = integer_list(text, what)
    if not values or any(v <= 0 for v in values):
        raise InputError(f"{what}: counts must be positive integers, got {text!r}")
    return values


def add_map_parsers(subparsers) -> None:
    """Add ``map`` and ``map-plot`` to the ``stiffkit`` subcommands."""
    s = subparsers.add_parser(
        "map", help="stiffness map over the workspace (NetCDF .nc or Zarr .zarr)",
        description="Compliance, stiffness indices and deflection at many configurations, "
        "saved chunk by chunk (an interrupted map resumes with the same command).",
        epilog=_EPILOG)
    s.add_argument("robot", metavar="ROBOT",
                   help="URDF file, bundled model name or example-robot-data name")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    how = s.add_mutually_exclusive_group(required=True)
    how.add_argument("--samples", metavar="N", type=int, help="number of sampled configurations")
    how.add_argument("--grid", metavar="N1,N2,...",
                     help="grid counts per joint (one number: the same for every joint)")
    s.add_argument("--sampler", choices=("sobol", "uniform"), default="sobol",
                   help="with --samples: scrambled Sobol' (default) or uniform random")
    s.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    s.add_argument("--method", choices=("joints", "vjm"), default="joints")
    s.add_argument("--frame", metavar="NAME", help="result frame (default: the spec's tip)")
    s.add_argument("--payload", metavar="KG", type=float,
                   help="payload mass [kg] at the frame (weight along -z of the world)")
    s.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="external wrench [N, N·m] at the frame, world axes")
    s.add_argument("--workers", type=int, default=1, metavar="K",
                   help="local worker processes (or Dask workers with --scheduler local)")
    s.add_argument("--scheduler", metavar="ADDRESS|local",
                   help="run on a Dask cluster: a scheduler address, or 'local'")
    s.add_argument("--chunk-size", type=int, metavar="N", help="samples per chunk")
    s.add_argument("--out", required=True, metavar="FILE", help="output map (.nc or .zarr)")
    s.add_argument("--no-resume", action="store_true",
                   help="start over instead of resuming an interrupted map (overwrites FILE)")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.add_argument("--uncertainty", action="store_true",
                   help="add k_min_std and deflection_std from the spec's [uncertainty]")
    s.add_argument("--frequencies", action="store_true",
                   help="add the first natural frequency [Hz] and the lowest along x, y, z")
    s.set_defaults(func=map_command)

    p = subparsers.add_parser("map-plot", help="figures of a stiffness map (PNG)")
    p.add_argument("file", metavar="FILE", help="a map written by `stiffkit map` (.nc, .zarr)")
    p.add_argument("--index", default="k_min", metavar="NAME",
                   help="index to colour by (default k_min)")
    p.add_argument("--out", metavar="PNG", help="output image (default: FILE with .png)")
    p.add_argument("--linear", action="store_true", help="linear instead of log colour scale")
    p.set_defaults(func=map_plot_command)


def map_command(args) -> int:
    """Handler of ``stiffkit map``."""
    from ..robot import load_robot
    from .driver import stiffness_map
    from .samplers import GridSampler, Sampler, SobolSampler, UniformSampler

    if args.samples is not None and args.samples <= 0:
        raise InputError(f"--samples must be a positive integer, got {args.samples}")
    robot = load_robot(args.robot, spec=args.spec)
    sampler: Sampler
    if args.grid is not None:
        sampler = GridSampler(_ints(args.grid, "--grid"))
    elif args.sampler == "uniform":
        sampler = UniformSampler(args.samples, seed=args.seed)
    else:
        sampler = SobolSampler(args.samples, seed=args.seed)
    wrench = None if args.wrench is None else number_list(args.wrench, "--wrench")
    try:
        with _signals_like_ctrl_c():
            ds = stiffness_map(
                robot, sampler, frame=args.frame, method=args.method, wrench=wrench,
                payload=args.payload, workers=args.workers, scheduler=args.scheduler,
                chunk_size=args.chunk_size, progress=not args.no_progress, out=args.out,
                resume=not args.no_resume, uncertainty=args.uncertainty,
                frequencies=args.frequencies,
            )
    except KeyboardInterrupt as exc:
        return _interrupted(args.out, exc)
    n = ds.sizes["sample"]
    ds.close()
    print(f"wrote {args.out}: {n} samples of {robot.name} ({args.method}), frame "
          f"{ds.attrs['frame']}", file=sys.stderr)
    return 0


def _interrupted(out: str, exc: KeyboardInterrupt) -> int:
    """The one line of an interrupted map; returns its exit code (130 Ctrl-C, 143 SIGTERM)."""
    from .files import map_path
    from .parts import PartStore

    how, code = ("SIGTERM", 143) if isinstance(exc, Terminated) else ("Ctrl-C", 130)
    done, total = PartStore(map_path(out)).progress()
    kept = (f"{done} of {total} chunks are finished and kept in {out}.parts" if total
            else "no chunk was finished")
    print(f"stiffkit: interrupted ({how}); {kept} — run the same command again to resume "
          f"(exit code {code})", file=sys.stderr)
    return code


def map_plot_command(args) -> int:
    """Handler of ``stiffkit map-plot``."""
    from .._optional import require
    from .files import load_map
    from .summary import check_index

    mpl = require("matplotlib", needed_for="stiffkit map-plot")
    mpl.use("Agg")
    from .plots import plot_map

    out = Path(args.out) if args.out else Path(args.file).with_suffix(".png")
    check_output(out, overwrite=True)  # a picture: replaced, but checked before the work
    ds = load_map(args.file)
    try:
        check_index(ds, args.index)
        fig = plot_map(ds, args.index, log=not args.linear)
        fig.savefig(out, dpi=120)
        require("matplotlib.pyplot", needed_for="stiffkit map-plot").close(fig)
    finally:
        ds.close()
    print(f"wrote {out}", file=sys.stderr)
    return 0
