"""``stiffkit explore``: the live stiffness explorer in the browser (viser, 127.0.0.1 only).

Hooked into :mod:`stiffkit.cli` by :func:`add_explore_parser`; the page is described in
:mod:`stiffkit.viz.explorer`. Bad input (an unknown method or frame, a port in use) is one
``stiffkit: error:`` line before anything starts.
"""

from __future__ import annotations

import sys
import time

from .._cli_args import number_list
from .._cli_joints import read_configuration
from ..errors import InputError

__all__ = ["add_explore_parser", "run_explore"]


def add_explore_parser(subparsers) -> None:
    """Add the ``explore`` subcommand to ``stiffkit``'s subparsers."""
    from ..stiffness import METHOD_NAMES

    s = subparsers.add_parser(
        "explore", help="interactive stiffness explorer in the browser (viser): joint sliders, "
        "live ellipsoid, deflected ghost and numbers",
        description="Open a local page (127.0.0.1 only) with one slider per joint (degrees, "
        "or millimetres for prismatic joints, URDF limits), the method, result frame, load "
        "and exaggeration; the robot, its compliance ellipsoid, deflected ghost and load "
        "arrows (the overlays of stiffkit view) and the readout (k_min, deflection, rank, the "
        "joint nearest its limit, the compliance budget) follow live. Ctrl-C stops it. Needs "
        "stiffkit[explore].")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML); 'reload spec' "
                   "reads it again")
    s.add_argument("--method", default=None, metavar="METHOD",
                   help=f"start method: {', '.join(METHOD_NAMES)} (default: joints, or msa "
                   "for a spec with closures)")
    s.add_argument("--frame", metavar="NAME", help="result frame (default: the spec's tip)")
    s.add_argument("--q", metavar="V,V,...", help="start configuration [rad or m]")
    s.add_argument("--q-deg", metavar="V,V,...", help="start configuration [deg]")
    s.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="start load [N, N·m] at the frame, world axes")
    s.add_argument("--payload", type=float, default=0.0, metavar="KG",
                   help="start payload mass [kg] at the frame")
    s.add_argument("--gravity", choices=("lumped", "distributed"), help="start with self-weight")
    s.add_argument("--port", type=int, default=8080,
                   help="port on 127.0.0.1 (default 8080; 0: any free port)")
    s.add_argument("--open", action="store_true", help="open the page in the web browser")
    s.set_defaults(func=run_explore)


def run_explore(args) -> int:
    """The ``stiffkit explore`` handler."""
    from ..robot import load_robot
    from .explorer import Explorer, available_methods
    from .viser_backend import require_viser

    require_viser()
    if args.q is not None and args.q_deg is not None:
        raise InputError("give the start configuration with at most one of --q (rad) or "
                         "--q-deg (deg)")
    robot = load_robot(args.robot, spec=args.spec)
    q = None
    if args.q is not None or args.q_deg is not None:
        q, _ = read_configuration(robot, q=args.q, q_deg=args.q_deg)  # prismatic stays in m
    method = args.method or available_methods(robot)[0]
    wrench = number_list(args.wrench, "--wrench") if args.wrench else None
    ex = Explorer(robot, q=q, method=method, frame=args.frame, wrench=wrench,
                  payload=args.payload, gravity=args.gravity, port=args.port, spec=args.spec)
    try:
        print(f"stiffkit explorer: {ex.url}  (Ctrl-C to stop)", file=sys.stderr, flush=True)
        if args.open:
            import webbrowser

            webbrowser.open(ex.url, new=2)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
    finally:
        ex.close()
    return 0
