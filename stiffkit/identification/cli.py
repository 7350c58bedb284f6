"""Command-line subcommands ``stiffkit identify`` and ``stiffkit plan-experiment``.

:func:`add_identify_parsers` adds both to the ``stiffkit`` sub-parsers; their handlers raise
stiffkit errors, which ``stiffkit.cli.main`` prints as one line with exit code 2.
"""

from __future__ import annotations

import json
import sys

from .._cli_args import add_overwrite_flag, check_output

__all__ = ["add_identify_parsers", "identify_command", "plan_experiment_command"]


def _load(args):
    from ..robot import load_robot

    return load_robot(args.robot, spec=getattr(args, "spec", None))


def identify_command(args) -> int:
    """``stiffkit identify ROBOT --measurements FILE.csv [...]``."""
    from .cli_uncertainty import fit_weights, identify_extras
    from .fit import identify_joint_stiffness
    from .spec_writer import identified_spec_toml

    out = check_output(args.output, overwrite=args.overwrite)
    check_output(getattr(args, "plot_residuals", None), overwrite=True)  # before the fit
    robot = _load(args)
    result = identify_joint_stiffness(
        robot, args.measurements, frame=args.frame, components=args.components,
        robust=args.robust, links=args.links, confidence=args.confidence,
        weights=fit_weights(args),
    )
    extras, extra_lines = identify_extras(args, robot)
    if out is not None:
        out.write_text(identified_spec_toml(robot, result, source=str(args.measurements)),
                       encoding="utf-8")
        print(f"wrote {out} (identified joint stiffness; load it with --spec {out})",
              file=sys.stderr)
    if args.json:
        print(json.dumps(dict(result.to_dict(), **extras), indent=2))
        return 0
    print(result.table())
    if robot.spec is not None:
        k = robot.joint_stiffness
        print("spec values for comparison: " + ", ".join(
            f"{j.name} {k[j.idx_v]:.4g}" for j in robot.joints) + " [N·m/rad or N/m]")
    for line in extra_lines:
        print(line)
    return 0


def plan_experiment_command(args) -> int:
    """``stiffkit plan-experiment ROBOT --candidates N --choose M [...]``."""
    from .cli_uncertainty import plan_extras
    from .design import plan_experiment, probe_loads

    out = check_output(args.output, overwrite=args.overwrite)
    robot = _load(args)
    loads = probe_loads(robot, force=args.force, moment=args.moment)
    i_kwargs, extras, extra_lines = plan_extras(args, robot, loads)
    plan = plan_experiment(robot, candidates=args.candidates, choose=args.choose,
                           loads=loads, criterion=args.criterion, seed=args.seed,
                           frame=args.frame, components=args.components, **i_kwargs)
    if out is not None:
        plan.write_csv(out)
        print(f"wrote {out}: fill in the measured dx, dy, dz [m] (world axes), then run "
              f"`stiffkit identify {args.robot} --measurements {out}`", file=sys.stderr)
    if args.json:
        print(json.dumps(dict(plan.to_dict(), **extras), indent=2))
        return 0
    moments = f" and ±{loads[6, 3]:g} N·m about them" if len(loads) > 6 else ""
    print(f"candidate loads: ±{loads[0, 0]:g} N along world x, y, z{moments}"
          + ("" if args.force is not None else " (scaled to the robot's mass; --force, --moment "
             "to change)"))
    print(plan.table())
    for line in extra_lines:
        print(line)
    if out is None:
        print("(pass -o PLAN.csv to write the CSV template to fill in)")
    return 0


def add_identify_parsers(subparsers) -> None:
    """Add ``identify`` and ``plan-experiment`` to ``subparsers`` (from ``add_subparsers``)."""
    from .cli_uncertainty import add_identify_arguments, add_plan_arguments

    s = subparsers.add_parser(
        "identify", help="identify joint stiffness from measured deflections (CSV)",
        description="Least-squares fit of the joint compliances to measured deflections. The "
        "CSV has columns q_<joint> [rad or m], fx, fy, fz, mx, my, mz [N, N·m] and dx, dy, dz "
        "[m] (optional rx, ry, rz [rad]), wrench and displacement at the frame in world axes.",
    )
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--measurements", required=True, metavar="FILE.csv",
                   help="measured deflections (CSV)")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML) to start from")
    s.add_argument("--frame", metavar="NAME", help="measured frame (default: the spec's tip)")
    s.add_argument("--components", choices=("translation", "full"), default="translation",
                   help="fit displacements only, or rotations too (needs rx, ry, rz)")
    s.add_argument("--robust", action="store_true",
                   help="drop outliers (residual norm > median + 3·1.4826·MAD), refit")
    s.add_argument("--links", action="store_true",
                   help="also fit one compliance multiplier per link of the spec")
    s.add_argument("--confidence", type=float, default=0.95, help="interval level (0.95)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("-o", "--output", metavar="SPEC.toml",
                   help="write the spec with the identified joint stiffness")
    add_overwrite_flag(s)
    add_identify_arguments(s)
    s.set_defaults(func=identify_command)

    s = subparsers.add_parser(
        "plan-experiment", help="choose poses and loads for a stiffness identification",
        description="Pick --choose configuration/load pairs from --candidates random "
        "configurations (within the joint limits) × loads ±F along and ±M about world x, y, z "
        "so that the identification is best conditioned; writes the CSV template to fill in. "
        "A joint whose axis passes through the measured point (a last wrist joint) needs the "
        "moments and --components full; a plan that cannot identify every joint says which "
        "and why.",
    )
    s.add_argument("robot", metavar="ROBOT")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML; for the tip frame)")
    s.add_argument("--candidates", type=int, default=200, metavar="N",
                   help="random candidate configurations (200)")
    s.add_argument("--choose", type=int, default=12, metavar="M",
                   help="measurements to choose (12)")
    s.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the draw (0)")
    s.add_argument("--force", type=float, metavar="N",
                   help="force magnitude [N] along ±x, ±y, ±z (default: a fifth of the robot's "
                   "weight, about its payload)")
    s.add_argument("--moment", type=float, metavar="N·m",
                   help="moment magnitude [N·m] about ±x, ±y, ±z (default: the force at a lever "
                   "of a tenth of the robot's size; 0: forces only)")
    s.add_argument("--criterion", choices=("D", "condition", "I"), default="D",
                   help="D-optimal, best condition number, or I-optimal (--region)")
    s.add_argument("--frame", metavar="NAME", help="measured frame (default: the spec's tip)")
    s.add_argument("--components", choices=("translation", "full"), default="translation")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("-o", "--output", metavar="PLAN.csv", help="write the CSV template")
    add_overwrite_flag(s)
    add_plan_arguments(s)
    s.set_defaults(func=plan_experiment_command)
