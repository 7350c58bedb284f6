"""``stiffkit ik``, ``posture``, ``path`` and ``task-map``: the command-line side of
:mod:`stiffkit.task`.

:func:`add_task_parsers` adds the four subcommands; the handlers return an exit code and raise
:class:`~stiffkit.errors.StiffkitError` subclasses for the main loop to print as one line.
Targets are given by ``--xyz`` [m] with ``--rpy`` [deg], ``--quat`` or ``--axis``, or by
``--at-q-deg`` (the pose of the frame at a configuration, e.g. a taught one).
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .._cli_args import add_overwrite_flag, check_output, number_list
from .._cli_joints import degree_coordinates
from ..errors import InputError

__all__ = ["add_task_parsers"]


def _floats(text: str, what: str, n: int | None = None) -> list[float]:
    v = number_list(text, what)
    if n is not None and len(v) != n:
        raise InputError(f"{what}: expected {n} numbers, got {len(v)} ({text!r})")
    return v


def _target_options(s, *, free_default) -> None:
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    s.add_argument("--frame", metavar="NAME", help="task frame (default: the spec's tip)")
    s.add_argument("--xyz", metavar="X,Y,Z", help="target position of the frame [m], world")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--rpy", metavar="R,P,Y", help="target orientation, roll-pitch-yaw [deg]")
    g.add_argument("--quat", metavar="W,X,Y,Z", help="target orientation, unit quaternion")
    g.add_argument("--axis", metavar="AX,AY,AZ",
                   help="tool axis in world axes (the free axis of the frame points along it)")
    s.add_argument("--at-q-deg", metavar="V,...",
                   help="target = the frame's pose at this configuration [deg]")
    s.add_argument("--free-axis", default=free_default, metavar="x|y|z|none",
                   help=f"frame axis about which the rotation is free (default {free_default})")
    s.add_argument("--free-range-deg", metavar="LO,HI", help="allowed free angles [deg]")
    s.add_argument("--margin-deg", type=float, default=0.0,
                   help="keep joints this far inside their limits [deg] (default 0)")
    s.add_argument("--json", action="store_true", help="print one JSON object")


def _free_axis(args):
    return None if str(args.free_axis).lower() == "none" else args.free_axis


def _target(args, robot):
    from .rotations import minimal_rotation, quat_to_rotation, rpy_to_rotation
    from .targets import as_free_axis, pose_of

    if args.at_q_deg is not None:
        if args.xyz is not None:
            raise InputError("give the target by --at-q-deg or by --xyz, not both")
        q = degree_coordinates(robot, args.at_q_deg, "--at-q-deg")
        return pose_of(robot, q, args.frame), q
    if args.xyz is None:
        raise InputError("give the target: --xyz X,Y,Z [m] with --rpy, --quat or --axis, or "
                         "--at-q-deg")
    T = np.eye(4)
    T[:3, 3] = _floats(args.xyz, "--xyz", 3)
    if args.rpy is not None:
        T[:3, :3] = rpy_to_rotation(np.radians(_floats(args.rpy, "--rpy", 3)))
    elif args.quat is not None:
        qv = np.array(_floats(args.quat, "--quat", 4))
        if abs(np.linalg.norm(qv) - 1.0) > 1e-6:
            raise InputError(f"--quat must be a unit quaternion, norm {np.linalg.norm(qv):.6g}")
        T[:3, :3] = quat_to_rotation(qv)
    elif args.axis is not None:
        a = np.array(_floats(args.axis, "--axis", 3))
        if abs(np.linalg.norm(a) - 1.0) > 1e-6:
            raise InputError(f"--axis must be a unit vector, norm {np.linalg.norm(a):.6g}")
        e = as_free_axis(_free_axis(args))
        if e is None:
            raise InputError("--axis needs --free-axis x, y or z (the frame axis along it)")
        T[:3, :3] = minimal_rotation(e, a)
    else:
        raise InputError("give the target orientation: --rpy, --quat or --axis")
    return T, None


def _free_range(args):
    if args.free_range_deg is None:
        return None
    return tuple(np.radians(_floats(args.free_range_deg, "--free-range-deg", 2)))


def _robot(args):
    from ..robot import load_robot

    return load_robot(args.robot, spec=getattr(args, "spec", None))


def _objective(args):
    from .objectives import make_objective

    opts = {}
    if args.direction is not None:
        d = args.direction
        opts["direction"] = d if d in ("axis", "tool_x", "tool_y", "tool_z") else \
            _floats(d, "--direction", 3)
    return make_objective(args.objective, **opts)


def _objective_options(s) -> None:
    from .objectives import OBJECTIVES

    s.add_argument("--objective", default="compliance", metavar="NAME",
                   help=f"one of {', '.join(OBJECTIVES)} (default compliance)")
    s.add_argument("--direction", metavar="axis|tool_z|X,Y,Z",
                   help="direction of compliance / effective mass (default: the free axis)")
    s.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="process wrench [N, N·m] at the frame, world axes (write "
                   "--wrench=-10,0,0,0,0,0 when it starts with a minus)")
    s.add_argument("--method", choices=("joints", "vjm"), default="joints")
    s.add_argument("--min-sigma", type=float, default=0.0,
                   help="smallest allowed singular value of the frame Jacobian")
    s.add_argument("--free-step-deg", type=float, help="free-angle grid [deg]")


def _save(fig, path) -> None:
    """Write a figure (PNG) and close it."""
    from .._optional import pyplot

    fig.savefig(path, dpi=120)
    pyplot(needed_for="--plot").close(fig)
    print(f"wrote {path}", file=sys.stderr)


def _emit(args, data: dict, text: str) -> None:
    """One JSON object with ``--json``, else the text."""
    print(json.dumps(data, indent=2) if args.json else text)


def add_task_parsers(sub) -> None:
    """Add ``ik``, ``posture``, ``path`` and ``task-map`` to the ``stiffkit`` subcommands."""
    s = sub.add_parser("ik", help="all inverse-kinematics solutions of a target pose",
                       description="Every IK branch of a pose (or of a tool point and axis "
                       "with --free-axis), within the joint limits, with residual, σ_min "
                       "and branch label.")
    _target_options(s, free_default="none")
    s.add_argument("--starts", type=int, default=64, help="random IK starts (default 64)")
    s.add_argument("--seed", type=int, default=0)
    s.set_defaults(func=_ik)

    s = sub.add_parser("posture", help="the best posture for a task (free tool rotation)",
                       description="Scan the free angle about the tool axis on every IK "
                       "branch, refine the minima, and report the best posture against the "
                       "reference (--at-q-deg or --reference-q-deg).")
    _target_options(s, free_default="z")
    _objective_options(s)
    s.add_argument("--reference-q-deg", metavar="V,...",
                   help="reference posture [deg; m for prismatic joints]")
    s.add_argument("--plot", metavar="PNG", help="objective over the free angle per branch")
    s.set_defaults(func=_posture)

    s = sub.add_parser("path", help="postures along a path (CSV), deflection, compensation",
                       description="Choose the free angle and branch per waypoint (dynamic "
                       "programming with a joint-step bound), predict the tool deflection "
                       "against a reference sequence, and optionally compensate it.")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    s.add_argument("--frame", metavar="NAME", help="task frame (default: the spec's tip)")
    s.add_argument("--csv", required=True, metavar="FILE",
                   help="waypoints: x,y,z [m|mm] and ax,ay,az [1] or qw,qx,qy,qz [1], "
                   "optionally fx,fy,fz [N] and mx,my,mz [N·m]")
    s.add_argument("--free-axis", default="z", metavar="x|y|z|none")
    s.add_argument("--max-step-deg", type=float, default=10.0,
                   help="largest joint move between waypoints [deg] (default 10)")
    s.add_argument("--margin-deg", type=float, default=0.0)
    _objective_options(s)
    s.add_argument("--reference", metavar="CSV", help="reference joints (one row per waypoint)")
    s.add_argument("--compensate", action="store_true",
                   help="commanded joints that put the deflected tool on the path")
    s.add_argument("--loaded", action="store_true", help="compensate with the loaded mode (vjm)")
    s.add_argument("--out-joints", metavar="CSV",
                   help="write the commanded (with --compensate) or chosen joints")
    s.add_argument("--plot", metavar="PNG", help="deflection and free angle along the path")
    add_overwrite_flag(s)
    s.add_argument("--every", type=int, default=1, help="print every N-th waypoint")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_path)

    s = sub.add_parser("task-map", help="stiffness map over a plane or box of tool positions",
                       description="IK per cell (one branch, continued from cell to cell), "
                       "the map's indices per cell, unreachable cells masked; NetCDF or Zarr, "
                       "resumable, like `stiffkit map`.")
    _target_options(s, free_default="none")
    s.add_argument("--origin", metavar="X,Y,Z", help="grid origin [m] (default: --xyz)")
    s.add_argument("--u-axis", default="1,0,0", metavar="X,Y,Z")
    s.add_argument("--v-axis", default="0,1,0", metavar="X,Y,Z")
    s.add_argument("--w-axis", metavar="X,Y,Z", help="third axis (a box)")
    s.add_argument("--u-range", required=True, metavar="LO,HI,N", help="offsets [m] and count")
    s.add_argument("--v-range", required=True, metavar="LO,HI,N")
    s.add_argument("--w-range", metavar="LO,HI,N")
    s.add_argument("--branch", metavar="LABEL", help="branch label to map")
    s.add_argument("--reference-q-deg", metavar="V,...",
                   help="reference posture [deg; m for prismatic joints]")
    _objective_options(s)
    s.add_argument("--payload", type=float, metavar="KG")
    s.add_argument("--workers", type=int, default=1)
    s.add_argument("--out", required=True, metavar="FILE", help="output map (.nc or .zarr)")
    s.add_argument("--no-resume", action="store_true")
    s.add_argument("--frequencies", action="store_true",
                   help="add the first natural frequency [Hz] and the lowest along x, y, z")
    s.set_defaults(func=_task_map, objective=None)


def _ik(args) -> int:
    from .ik import solve_ik

    robot = _robot(args)
    T, _ = _target(args, robot)
    res = solve_ik(robot, T, frame=args.frame, free_axis=_free_axis(args),
                   free_range=_free_range(args), margin=math.radians(args.margin_deg),
                   starts=args.starts, seed=args.seed)
    _emit(args, res.to_dict(), res.table())
    return 0


def _posture(args) -> int:
    from .posture import optimize_posture

    check_output(args.plot, overwrite=True)  # a picture: replaced, but checked before the work
    robot = _robot(args)
    T, q_at = _target(args, robot)
    ref = q_at if args.reference_q_deg is None else degree_coordinates(
        robot, args.reference_q_deg, "--reference-q-deg")
    kw = {} if args.free_step_deg is None else {"free_step": math.radians(args.free_step_deg)}
    res = optimize_posture(
        robot, T, frame=args.frame, free_axis=_free_axis(args), objective=_objective(args),
        method=args.method, reference=ref, free_range=_free_range(args),
        margin=math.radians(args.margin_deg), min_sigma=args.min_sigma,
        wrench=None if args.wrench is None else _floats(args.wrench, "--wrench"), **kw)
    if args.plot:
        _save(res.plot().figure, args.plot)
    _emit(args, res.to_dict(), res.summary())
    return 0


def _path(args) -> int:
    from .compensation import compensate
    from .csvfiles import read_joints, write_joints
    from .path import plan_path

    check_output(args.out_joints, overwrite=args.overwrite)  # before the work
    check_output(args.plot, overwrite=True)
    robot = _robot(args)
    if args.loaded and not args.compensate:
        raise InputError("--loaded applies to --compensate")
    ref = None if args.reference is None else read_joints(args.reference, robot)
    kw = {} if args.free_step_deg is None else {"free_step": math.radians(args.free_step_deg)}
    res = plan_path(robot, args.csv, frame=args.frame, free_axis=_free_axis(args),
                    objective=_objective(args) if args.objective != "deflection" else
                    "deflection", method=args.method,
                    max_joint_step=math.radians(args.max_step_deg),
                    wrench=None if args.wrench is None else _floats(args.wrench, "--wrench"),
                    margin=math.radians(args.margin_deg), min_sigma=args.min_sigma,
                    reference=ref, **kw)
    comp = None
    if args.compensate:
        if res.wrench is None:
            raise InputError("--compensate needs a wrench: fx, fy, fz columns or --wrench")
        comp = compensate(robot, res.q, res.wrench, frame=args.frame,
                          method="vjm" if args.loaded else args.method, loaded=args.loaded)
    if args.out_joints:
        theta = comp.theta_commanded if comp is not None else res.theta
        write_joints(args.out_joints, robot, theta)
        print(f"wrote {args.out_joints}", file=sys.stderr)
    if args.plot:
        _save(res.plot()[0].figure, args.plot)
    if args.json:
        out = res.to_dict()
        if comp is not None:
            out["compensation"] = comp.to_dict()
        print(json.dumps(out, indent=2))
        return 0
    print(res.table(every=args.every))
    print(f"{len(res)} waypoints, total {res.objective} {res.total:.6g} {res.unit}, largest "
          f"joint step {math.degrees(float(np.max(res.joint_step, initial=0.0))):.3g}° "
          f"(bound {math.degrees(float(np.min(res.max_joint_step))):.3g}°), "
          f"{len(res.switches)} branch switch(es)")
    for w, a, b in res.switches:
        print(f"  branch switch at waypoint {w}: {a} -> {b}")
    if comp is not None:
        print(f"compensation ({'loaded' if comp.loaded else 'linear'}, {comp.iterations} "
              f"iterations): largest deflection {1e3 * comp.deflection_position.max():.4g} mm, "
              f"largest residual {1e3 * comp.residual_position.max():.3g} mm "
              f"({100 * comp.ratio:.3g} % of it)")
    return 0


def _task_map(args) -> int:
    from .maps import TaskGrid, task_map

    robot = _robot(args)
    T = q_at = None
    if args.at_q_deg is not None or args.xyz is not None:
        T, q_at = _target(args, robot)
    ref = q_at if args.reference_q_deg is None else degree_coordinates(
        robot, args.reference_q_deg, "--reference-q-deg")
    origin = _floats(args.origin, "--origin", 3) if args.origin else (
        None if T is None else T[:3, 3])
    if origin is None:
        raise InputError("give the grid origin: --origin X,Y,Z [m] (or --xyz / --at-q-deg)")
    axes = [_floats(args.u_axis, "--u-axis", 3), _floats(args.v_axis, "--v-axis", 3)]
    ranges = [args.u_range, args.v_range]
    if (args.w_axis is None) != (args.w_range is None):
        raise InputError("a box needs both --w-axis and --w-range")
    if args.w_axis:
        axes.append(_floats(args.w_axis, "--w-axis", 3))
        ranges.append(args.w_range)
    rs = []
    for text, name in zip(ranges, ("--u-range", "--v-range", "--w-range"), strict=False):
        lo, hi, cnt = _floats(text, name, 3)
        if cnt != int(cnt):
            raise InputError(f"{name}: the count must be an integer, got {cnt}")
        rs.append((lo, hi, int(cnt)))
    grid = TaskGrid(origin, axes, tuple(rs))
    kw = {} if args.free_step_deg is None else {"free_step": math.radians(args.free_step_deg)}
    obj = None if args.objective is None else _objective(args)
    ds = task_map(robot, grid, rotation=None if T is None else T[:3, :3], reference=ref,
                  frame=args.frame, free_axis=_free_axis(args), objective=obj,
                  method=args.method,
                  wrench=None if args.wrench is None else _floats(args.wrench, "--wrench"),
                  payload=args.payload, branch=args.branch,
                  margin=math.radians(args.margin_deg), min_sigma=args.min_sigma,
                  out=args.out, resume=not args.no_resume, workers=args.workers,
                  frequencies=args.frequencies, **kw)
    info = {"out": args.out, "cells": int(ds.sizes["sample"]),
            "reachable": int(ds.attrs["reachable_cells"]), "branch_rule": ds.attrs["branch_rule"],
            "method": ds.attrs["method"], "frame": ds.attrs["frame"]}
    ds.close()
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        print(f"wrote {args.out}: {info['reachable']} of {info['cells']} cells reachable "
              f"({info['method']}, frame {info['frame']}); branch rule: {info['branch_rule']}")
    return 0
