"""The ``stiffkit`` command line.

Every error stiffkit raises on purpose is printed as one line ``stiffkit: error: ...`` with exit
code 2; warnings go to standard error as ``stiffkit: warning: ...``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings

import numpy as np

from ._cli_args import ArgumentParser, add_overwrite_flag, check_output, number_list
from ._cli_joints import (
    add_configuration_options,
    format_configuration,
    limit_warnings_hidden,
    read_configuration,
)
from .errors import ClosureIgnoredWarning, InputError, JointLimitWarning, StiffkitError
from .frames import LOCAL, LOCAL_WORLD_ALIGNED

__all__ = ["main"]

_REFERENCE = {"world-aligned": LOCAL_WORLD_ALIGNED, "local": LOCAL}
_LABELS = ["x", "y", "z", "rx", "ry", "rz"]


def _load(args):
    from .robot import load_robot

    return load_robot(args.robot, spec=getattr(args, "spec", None))


# ---------------------------------------------------------------------------------- info
def _info(args) -> int:
    robot = _load(args)
    spec = robot.spec
    k = robot.joint_stiffness
    joints = [
        {
            "name": j.name,
            "type": j.kind,
            "axis": j.axis.tolist(),
            "lower": j.lower if math.isfinite(j.lower) else None,
            "upper": j.upper if math.isfinite(j.upper) else None,
            "position_unit": j.position_unit,
            "nv_index": j.idx_v,
            "nq_index": j.idx_q,
            "stiffness": None if np.isnan(k[j.idx_v]) else float(k[j.idx_v]),
            "stiffness_unit": j.stiffness_unit,
        }
        for j in robot.joints
    ]
    info = {
        "name": robot.name,
        "source": str(robot.source.path) if robot.source.path else robot.source.kind,
        "nq": robot.nq,
        "nv": robot.nv,
        "joints": joints,
        "mimic_joints": robot.mimic_joints,
        "locked_joints": list(robot.locked_joints),
        "links": list(robot.link_names),
        "frames": list(robot.frame_names[1:]),
        "format": robot.source.format,
        "tip_frame": robot.tip_frame,
        "tip_reason": robot.tip_reason,
        "end_frames": list(robot.end_frames),
        "missing_meshes": list(robot.missing_meshes),
        "spec": None if spec is None else {
            "source": spec.source,
            "joints": sorted(spec.joints),
            "links": sorted(spec.links),
            "closures": len(spec.closures),
            "missing_joints": [j.name for j in robot.joints if np.isnan(k[j.idx_v])],
            "uncertainty": _uncertainty_info(robot),
        },
    }
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"robot {robot.name}  ({info['source']}, {robot.source.format.upper()})")
    print(f"  nq = {robot.nq}, nv = {robot.nv}, tip frame: {robot.tip_frame} "
          f"({robot.tip_reason})")
    print(f"  {'joint':<24}{'type':<12}{'nv':>3}  {'limits':<26}{'stiffness':>14}")
    for j in joints:
        lim = ("unbounded" if j["lower"] is None
               else f"[{j['lower']:.4g}, {j['upper']:.4g}] {j['position_unit']}")
        stiff = "—" if j["stiffness"] is None else f"{j['stiffness']:.4g} {j['stiffness_unit']}"
        print(f"  {j['name']:<24}{j['type']:<12}{j['nv_index']:>3}  {lim:<26}{stiff:>14}")
    for m, leader in robot.mimic_joints.items():
        print(f"  mimic: {m} follows {leader}")
    if robot.locked_joints:
        print(f"  locked floating joints: {', '.join(robot.locked_joints)}")
    print(f"  links ({len(robot.link_names)}): {', '.join(robot.link_names)}")
    print(f"  frames ({len(info['frames'])}): {', '.join(info['frames'])}")
    if robot.missing_meshes:
        print(f"  meshes not found: {len(robot.missing_meshes)} (drawing uses simple shapes)")
    ends = robot.end_frames
    if ends:
        print(f"  end frames (longest chain first, any can be --frame): "
              f"{', '.join(ends[:12])}" + (f", ... ({len(ends)} in all)" if len(ends) > 12 else ""))
    if spec is None:
        print(f"  spec: none — write one with {robot.spec_hint}")
    else:
        missing = info["spec"]["missing_joints"]
        print(f"  spec: {spec.source or 'in memory'}; {len(spec.joints)} joints, "
              f"{len(spec.links)} links, {len(spec.closures)} closures"
              + (f"; no stiffness for {', '.join(missing)}" if missing else ""))
        from .uncertainty.report import uncertainty_lines

        for line in uncertainty_lines(robot):
            print("  " + line)
    return 0


def _uncertainty_info(robot):
    from .uncertainty.report import uncertainty_info

    return uncertainty_info(robot)


# ---------------------------------------------------------------------------------- spec
def _spec(args) -> int:
    from .template import spec_template

    out = check_output(args.output, overwrite=args.overwrite)
    robot = _load(args)
    text = spec_template(robot)
    if out is not None:
        out.write_text(text, encoding="utf-8")
        print(f"wrote {out} (every value is an ESTIMATE to replace)", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


# ---------------------------------------------------------------------------------- stiffness
def _matrix_table(M: np.ndarray, unit_rows: list[str]) -> list[str]:
    head = "          " + "".join(f"{c:>13}" for c in _LABELS)
    rows = [head]
    for i, lab in enumerate(_LABELS):
        rows.append(f"  {lab:<3}{unit_rows[i]:>5}" + "".join(f"{v:>13.5g}" for v in M[i]))
    return rows


def _stiffness(args) -> int:
    from . import stiffness as api

    if args.loaded:
        if args.wrench is None and not args.gravity:
            raise InputError("--loaded needs --wrench FX,FY,FZ,MX,MY,MZ (the dead load, N and "
                             "N·m) or --gravity lumped")
        if args.method != "vjm":
            raise InputError("--loaded solves the virtual-joint model: use --method vjm")
        if args.budget:
            raise InputError("--budget is a linear breakdown; drop --loaded")
    robot = _load(args)
    q, hinted = read_configuration(robot, q=args.q, q_deg=args.q_deg)
    wrench = None if args.wrench is None else number_list(args.wrench, "--wrench")
    rf = _REFERENCE[args.reference_frame]
    kwargs = dict(frame=args.frame, method=args.method, reference_frame=rf, mesh=args.mesh)
    with limit_warnings_hidden(hinted):
        if args.wrench is not None or args.gravity:
            d = api.deflection(robot, q, wrench, gravity=args.gravity, loaded=args.loaded,
                               uncertainty=args.uncertainty, **kwargs)
            result, out = d.result, d.to_dict()
            if args.loaded:
                out["loaded"] = result.details["equilibrium"].to_dict()
        else:
            d = None
            result = api.cartesian_stiffness(robot, q, uncertainty=args.uncertainty,
                                             **kwargs)
            out = result.to_dict()
        if "mesh" in result.details:
            out["mesh"] = result.details["mesh"]
        loads = None
        if result.method == "components" and d is not None and not d.gravity:
            from .methods.components import component_loads

            loads = component_loads(d)
            out["components"] = {n: {"wrench": w.tolist(), "displacement": x.tolist()}
                                 for n, w, x in zip(loads.names, loads.wrenches,
                                                    loads.displacements, strict=True)}
        budget = None
        if args.budget:
            from .budget import compliance_budget

            budget = compliance_budget(d if d is not None else result)
            out["budget"] = budget.to_dict()
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"robot {robot.name}, method {result.method}, frame {result.frame!r}, "
          f"reference frame {result.reference_frame}")
    print(f"q = {format_configuration(robot, result.q)}")
    print(f"rank of C: {result.rank}")
    if "mesh" in result.details:
        print("msa mesh: " + (", ".join(f"{k} {v}" for k, v in result.details["mesh"].items())
                              or "no beams") + " frame element(s) per beam span")
    if args.loaded:
        eq = result.details["equilibrium"]
        print(f"loaded mode (dead load): {eq.iterations} Newton iterations, {eq.load_steps} load "
              f"step(s), smallest normalised eigenvalue of K_t {eq.min_eigenvalue:.4g}; C is the "
              "tangent compliance at the deflected frame")
        print(f"deflected q = {format_configuration(robot, eq.q_deflected)}")
    if result.has_stiffness:
        print("stiffness K  [rows: force N (x, y, z) / moment N·m (rx, ry, rz); "
              "cols: displacement m / rotation rad]")
        print("\n".join(_matrix_table(result.stiffness, ["N", "N", "N", "N·m", "N·m", "N·m"])))
    else:
        print("stiffness K: does not exist (rank-deficient compliance); see C below")
    print("compliance C  [rows: displacement m / rotation rad; cols: force N / moment N·m]")
    print("\n".join(_matrix_table(result.compliance, ["m", "m", "m", "rad", "rad", "rad"])))
    if d is not None:
        what = "wrench [" + ", ".join(f"{v:g}" for v in d.wrench) + "] N, N·m"
        if d.gravity:
            what = f"self-weight ({d.gravity})" + (f" and {what}" if np.any(d.wrench) else "")
        print(f"deflection under {what}:")
        units = ["m", "m", "m", "rad", "rad", "rad"]
        print("  " + "  ".join(f"{lab} = {v:.6g} {u}"
                               for lab, v, u in zip(_LABELS, d.displacement, units, strict=True)))
    if d is not None and hasattr(d, "displacement_covariance"):
        print(d.summary())
    elif hasattr(result, "compliance_std"):
        print(f"std of C ({result.propagation.describe()})")
        print("\n".join(_matrix_table(result.compliance_std, ["m", "m", "m", "rad", "rad",
                                                               "rad"])))
    if loads is not None:
        print("wrench each component carries (its frame) and its part of the deflection:")
        print(loads.table())
    if budget is not None:
        print(budget.table())
    return 0


# ---------------------------------------------------------------------------------- mechanisms
def _slider_crank(args) -> int:
    from .mechanisms import plot_slider_crank, slider_crank_reactions

    if not (args.step > 0 and math.isfinite(args.step)):
        raise InputError(f"--step must be a positive angle in degrees, got {args.step}")
    if args.plot:  # before the table is computed and printed
        from ._optional import require

        require("matplotlib", needed_for="slider-crank --plot")
        check_output(args.plot, overwrite=True)
    theta = np.radians(np.arange(0.0, 360.0 + 1e-9, args.step))
    res = slider_crank_reactions(theta, rpm=args.rpm)
    if args.json:
        print(json.dumps({k: (v.tolist() if hasattr(v, "tolist") else v)
                          for k, v in res.to_dict().items()}, indent=2, default=str))
    else:
        print(f"slider crank (Venu & Sastry 2013) at {args.rpm:g} rpm; forces on the rod [N], "
              "crank torque [N·m], θ from head-end dead centre")
        print(res.to_table())
    if args.plot:
        fig = plot_slider_crank(res)
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------------- demo
def _demo(args) -> int:
    from .demo import run_demo

    run_demo()
    return 0


def _parser() -> argparse.ArgumentParser:
    from . import __version__
    from .stiffness import METHOD_NAMES

    p = ArgumentParser(
        prog="stiffkit",
        description="How much a robot bends under load: Cartesian stiffness from a URDF and a "
        "stiffness spec. ROBOT is a URDF file, a bundled model name or an example-robot-data "
        "name. Units are SI.",
    )
    p.add_argument("--version", action="version", version=f"stiffkit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("info", help="joints, frames, links and spec status of a robot")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_info)

    s = sub.add_parser("spec", help="write a stiffness-spec template (values are estimates)")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    add_overwrite_flag(s, force_alias=True)
    s.set_defaults(func=_spec)

    s = sub.add_parser("stiffness", help="Cartesian stiffness/compliance (and deflection)")
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    s.add_argument("--frame", metavar="NAME", help="result frame (default: the spec's tip)")
    add_configuration_options(s)
    s.add_argument("--method", default="joints", metavar="METHOD",
                   help=f"compliance method: {', '.join(METHOD_NAMES)} (default joints)")
    s.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="external wrench [N, N·m] at the frame, in the reference frame's axes")
    s.add_argument("--gravity", choices=("lumped", "distributed"), help="add self-weight")
    s.add_argument("--loaded", action="store_true", help="loaded mode (nonlinear equilibrium)")
    s.add_argument("--reference-frame", choices=tuple(_REFERENCE), default="world-aligned")
    s.add_argument("--mesh", type=int, metavar="N",
                   help="method msa: frame elements per beam span (FEA-style meshing)")
    s.add_argument("--budget", action="store_true",
                   help="share of each joint, bearing and link in the compliance (and deflection)")
    s.add_argument("--uncertainty", action="store_true",
                   help="carry the spec's [uncertainty] to C and the deflection (std, 95 %% "
                        "confidence and prediction intervals)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_stiffness)

    s = sub.add_parser("slider-crank",
                       help="pin reactions of the Venu & Sastry slider crank over a revolution")
    s.add_argument("--rpm", type=float, default=1000.0, help="crank speed [rpm]")
    s.add_argument("--step", type=float, default=10.0, help="crank angle step [deg]")
    s.add_argument("--plot", metavar="PNG", help="draw the reactions against θ")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_slider_crank)

    s = sub.add_parser("demo", help="the main job on bundled robots (planar_2r and ur5)")
    s.set_defaults(func=_demo)

    from .design.cli import add_optimize_parser
    from .identification.cli import add_identify_parsers
    from .maps.cli import add_map_parsers  # light: imports no xarray/dask/matplotlib
    from .modal.cli import add_modal_parsers
    from .task.cli import add_task_parsers
    from .viz.cli import add_view_parser
    from .viz.explore_cli import add_explore_parser

    add_identify_parsers(sub)
    add_view_parser(sub)
    add_explore_parser(sub)
    add_optimize_parser(sub)
    add_map_parsers(sub)
    add_task_parsers(sub)
    add_modal_parsers(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 error)."""
    parser = _parser()
    args = parser.parse_args(argv)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"stiffkit: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always", JointLimitWarning)
        warnings.simplefilter("always", ClosureIgnoredWarning)
        warnings.showwarning = show_warning
        try:
            return int(args.func(args) or 0)
        except StiffkitError as exc:
            print(f"stiffkit: error: {exc}", file=sys.stderr)
            return 2
        except BrokenPipeError:  # pragma: no cover - e.g. `stiffkit spec ur5 | head`
            return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
