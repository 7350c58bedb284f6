"""``stiffkit view``: draw a robot's stiffness, deflection and maps in a browser (meshcat).

Hooked into :mod:`stiffkit.cli` by :func:`add_view_parser`. With ``--html`` (or
``--screenshot``) the scene is written without starting any server; otherwise a meshcat server
on 127.0.0.1 serves the live scene until Ctrl-C (and never outlives the command).
"""

from __future__ import annotations

import sys
import time
import zipfile
from pathlib import Path

import numpy as np

from .._cli_args import check_output, number_list
from .._cli_joints import add_configuration_options, limit_warnings_hidden, read_configuration
from ..errors import InputError

__all__ = ["add_view_parser", "run_view", "load_map"]


def add_view_parser(subparsers) -> None:
    """Add the ``view`` subcommand to ``stiffkit``'s subparsers."""
    s = subparsers.add_parser(
        "view", help="draw stiffness, deflection and maps over the robot in a browser (meshcat)",
        description="Draw the robot at a configuration with its translational compliance "
        "ellipsoid at the frame, and under --wrench its exaggerated deflected ghost and the "
        "wrench arrows; --map adds a workspace map coloured by an index. Scales are stated "
        "in the legend. Needs stiffkit[viz].")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    s.add_argument("--frame", metavar="NAME",
                   help="result frame (default: the map's with --map, else the spec's tip)")
    add_configuration_options(s)
    s.add_argument("--method", choices=("joints", "vjm"),
                   help="stiffness method (default: the map's with --map, else joints)")
    s.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="external wrench [N, N·m] at the frame, world axes: draws the ghost "
                   "and the arrows")
    s.add_argument("--exaggerate", type=float, metavar="X",
                   help="ghost exaggeration factor (default: automatic, stated)")
    s.add_argument("--scale", type=float, metavar="S",
                   help="ellipsoid scale [m drawn per m/N] (default: automatic, stated)")
    s.add_argument("--ellipsoid", choices=("compliance", "stiffness", "none"),
                   default="compliance", help="translational ellipsoid to draw")
    s.add_argument("--rotational", action="store_true", help="also the rotational ellipsoid")
    s.add_argument("--map", metavar="FILE",
                   help="workspace map: netCDF/zarr from stiffkit maps (needs stiffkit[maps]) "
                   "or .npz with 'position' (n, 3) and index arrays")
    s.add_argument("--index", metavar="NAME", help="map variable to colour by")
    s.add_argument("--html", metavar="OUT.html", help="write the scene as one static HTML file")
    s.add_argument("--screenshot", metavar="OUT.png",
                   help="write a PNG of the scene (headless Chromium)")
    s.add_argument("--open", action="store_true",
                   help="open the HTML file (or the live viewer) in the web browser")
    s.add_argument("--backend", choices=("meshcat", "viser"), default="meshcat",
                   help="live viewer: meshcat (default) or viser (stiffkit[explore]); "
                   "--html and --screenshot always write the meshcat page")
    s.add_argument("--port", type=int, default=8080,
                   help="--backend viser: port on 127.0.0.1 (default 8080; 0: any free port)")
    s.add_argument("--package-dir", action="append", metavar="DIR", dest="package_dirs",
                   help="a folder searched for package:// meshes, whose files may be drawn "
                   "(repeatable)")
    s.add_argument("--allow-outside-meshes", action="store_true",
                   help="also draw mesh files outside the URDF's folder and package folders "
                   "(skipped by default: a shared page must not carry other local files)")
    s.set_defaults(func=run_view)


def load_map(path: str):
    """A map from ``path``: a ``.nc``/``.zarr`` file from ``stiffkit map``
    (:func:`stiffkit.maps.load_map`) or an ``.npz`` (arrays; units in ``<name>__units``)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"map file {str(p)!r} does not exist")
    suffix = p.suffix.lower()
    if suffix == ".npz":
        try:
            with np.load(p, allow_pickle=False) as z:
                data = {k: np.asarray(z[k]) for k in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise InputError(f"--map {str(p)!r} is not a readable .npz archive ({exc})") \
                from None
        return _NpzMap(data)
    if suffix in (".nc", ".zarr"):
        from ..maps.files import load_map as load_stiffness_map

        return load_stiffness_map(p)  # NotAMap / IncompleteMap / MissingExtra: one line each
    raise InputError(f"--map {str(p)!r} is not a map: give a .nc or .zarr file written by "
                     "`stiffkit map`, or an .npz with 'position' (n, 3) and index arrays")


class _Var:
    def __init__(self, values, units):
        self.values, self.attrs = values, ({"units": units} if units is not None else {})
        self.ndim = values.ndim

    def __array__(self, dtype=None, copy=None):
        return self.values if dtype is None else self.values.astype(dtype)


class _NpzMap(dict):
    """An .npz map: ``position`` plus index arrays, ``<name>__units`` holding their units."""

    def __init__(self, data: dict):
        units = {k[:-7]: str(v) for k, v in data.items() if k.endswith("__units")}
        super().__init__({k: (v if k == "position" else _Var(v, units.get(k)))
                          for k, v in data.items() if not k.endswith("__units")})


def _method_and_frame(args, robot, data) -> tuple[str, str | None]:
    """The method and frame to draw: those given, else the map's (when it names ones this
    robot has), else ``joints`` and the spec's tip."""
    attrs = dict(getattr(data, "attrs", None) or {})
    method = args.method or (attrs.get("method") if attrs.get("method") in ("joints", "vjm")
                             else "joints")
    frame = args.frame
    if frame is None and attrs.get("frame") in robot.frame_names:
        frame = str(attrs["frame"])
    return str(method), frame


def run_view(args) -> int:
    """The ``stiffkit view`` handler."""
    from ..robot import load_robot
    from . import _require_meshcat
    from .meshcat_backend import Viewer

    for out in (args.html, args.screenshot):
        check_output(out, overwrite=True)
    if args.screenshot:  # before the scene is built
        from .browser import check_screenshot_support

        check_screenshot_support()
    offline = bool(args.html or args.screenshot)
    live_viser = getattr(args, "backend", "meshcat") == "viser" and not offline
    if live_viser:
        from .viser_backend import ViserViewer, require_viser

        require_viser()
    else:
        _require_meshcat()
    robot = load_robot(args.robot, spec=args.spec, package_dirs=args.package_dirs)
    q, hinted = read_configuration(robot, q=args.q, q_deg=args.q_deg)
    wrench = number_list(args.wrench, "--wrench") if args.wrench else None
    data = load_map(args.map) if args.map else None
    method, frame = _method_and_frame(args, robot, data)
    if live_viser:
        viewer = ViserViewer(robot, port=args.port,
                             allow_outside_meshes=args.allow_outside_meshes)
    else:
        viewer = Viewer(robot, server=not offline,
                        allow_outside_meshes=args.allow_outside_meshes)
    with viewer, limit_warnings_hidden(hinted):
        ov = viewer.show(q, wrench=wrench, method=method, frame=frame,
                         ellipsoid=None if args.ellipsoid == "none" else args.ellipsoid,
                         rotational=args.rotational, scale=args.scale,
                         exaggerate=args.exaggerate)
        if data is not None:
            viewer.show_map(data, args.index)
            viewer.set_camera()
        for _, line in viewer.legend_items():
            print(line)
        if ov.deflection is not None:
            dp = ov.deflection.translation
            print(f"tool deflection at {ov.frame}: [{', '.join(f'{v * 1e3:.4g}' for v in dp)}] "
                  "mm (world axes)")
        if offline:
            if args.html:
                out = viewer.save_html(args.html)
                print(f"wrote {out} (opens without a server)", file=sys.stderr)
                if args.open:
                    import webbrowser

                    webbrowser.open(out.resolve().as_uri(), new=2)
            if args.screenshot:
                from .browser import screenshot

                screenshot(viewer.static_html(), args.screenshot)
                print(f"wrote {args.screenshot}", file=sys.stderr)
            return 0
        print(f"{'viser' if live_viser else 'meshcat'} viewer: {viewer.url}  (Ctrl-C to stop)",
              file=sys.stderr)
        if args.open:
            viewer.open()
        try:
            while live_viser or (viewer.window.server is not None
                                 and viewer.window.server.alive):
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
    return 0
