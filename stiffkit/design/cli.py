"""``stiffkit optimize CONFIG.toml``: solve a design problem stated in a TOML file.

Hooked into the ``stiffkit`` command line by :func:`add_optimize_parser`; the config format is
described in :mod:`stiffkit.design.config`. Errors are :class:`~stiffkit.errors.StiffkitError`
and are printed by the main command line as ``stiffkit: error: ...`` (exit code 2).
"""

from __future__ import annotations

import json
import math
import sys

__all__ = ["add_optimize_parser", "optimize_command"]


def add_optimize_parser(subparsers) -> None:
    """Add the ``optimize`` subcommand to ``subparsers`` (from ``add_subparsers``)."""
    s = subparsers.add_parser(
        "optimize", help="optimise design variables (sections, springs, mechanism sizes) "
        "stated in a TOML file",
        description="Minimise or maximise stiffkit quantities (link mass, tip deflection over a "
        "workspace sample, stiffness, slider-crank pin loads) over design variables bound to "
        "spec entries, subject to quantity <= / >= limits, with a genetic algorithm (ga) or "
        "NSGA-II, directly or on fitted response surfaces. See stiffkit.design.config for the "
        "format and examples/arm_sizing.toml, examples/slider_crank.toml.",
    )
    s.add_argument("config", metavar="CONFIG.toml", help="the design problem (TOML)")
    s.add_argument("--seed", type=int, metavar="S", help="GA seed (overrides optimizer.seed)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--plot", metavar="PNG",
                   help="write the convergence (one objective) or Pareto front (several) plot")
    s.add_argument("--progress", action="store_true",
                   help="print the GA's per-generation table to standard error")
    s.set_defaults(func=optimize_command)


def optimize_command(args) -> int:
    """Run ``stiffkit optimize`` with parsed ``args``; returns the exit code."""
    import contextlib

    from .._cli_args import check_output
    from .study import optimize_design

    check_output(args.plot, overwrite=True)  # a picture: replaced, but checked before the GA
    with contextlib.redirect_stdout(sys.stderr) if args.progress else contextlib.nullcontext():
        outcome = optimize_design(args.config, seed=args.seed, progress=args.progress)
    if args.json:
        print(json.dumps(_finite(outcome.to_dict()), indent=2, default=str))
    else:
        print(outcome.table())
    if args.plot:
        _plot(outcome, args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _finite(obj):
    """JSON has no inf/NaN: write them as the strings "inf", "-inf", "nan"."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def _plot(outcome, path: str) -> None:
    from .._optional import require
    from .ga import plot_convergence, plot_pareto

    figure = require("matplotlib.figure", needed_for="stiffkit optimize --plot")
    fig = figure.Figure(figsize=(6.4, 4.4))
    ax = fig.subplots()
    if outcome.result.problem.n_obj == 1:
        plot_convergence(outcome.result, ax=ax)
    else:
        plot_pareto(outcome.result, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
