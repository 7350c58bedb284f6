"""Uncertainty options of ``stiffkit identify`` (``--cv``, ``--weighted``, ``--diagnostics``) and
``stiffkit plan-experiment`` (``--criterion I --region``): arguments and report parts.

Kept apart from :mod:`.cli` so the two grow independently; :mod:`.cli` calls
:func:`add_identify_arguments`, :func:`add_plan_arguments`, :func:`identify_extras` and
:func:`plan_extras`.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["add_identify_arguments", "add_plan_arguments", "identify_extras", "plan_extras",
           "fit_weights", "read_region"]


def _folds(text: str):
    if text.strip().lower() == "loo":
        return "loo"
    try:
        return int(text)
    except ValueError:
        raise InputError(f"--cv: expected 'loo' or a number of folds, got {text!r}") from None


def add_identify_arguments(s) -> None:
    """``--cv``, ``--cv-seed``, ``--weighted``, ``--diagnostics``, ``--plot-residuals``."""
    s.add_argument("--cv", metavar="loo|K", type=_folds,
                   help="cross-validate: leave-one-out or K folds (out-of-sample errors [m], "
                        "coverage of the 95 %% prediction intervals)")
    s.add_argument("--cv-seed", type=int, default=0, metavar="S",
                   help="seed of the K-fold split (0)")
    s.add_argument("--weighted", action="store_true",
                   help="weighted fit for noise that grows with the deflection "
                        "(variance a + b·|δp|², fitted to the residuals)")
    s.add_argument("--diagnostics", action="store_true",
                   help="leverage, Cook's distance (influential samples named) and a test for "
                        "noise growing with the deflection")
    s.add_argument("--plot-residuals", metavar="PNG",
                   help="residuals against the predicted deflection and each joint's load")


def fit_weights(args):
    """The ``weights`` argument of the fit."""
    return "deflection" if getattr(args, "weighted", False) else None


def identify_extras(args, robot) -> tuple[dict, list[str]]:
    """The ``cv`` / ``diagnostics`` JSON parts and text lines of ``stiffkit identify``."""
    out: dict = {}
    lines: list[str] = []
    if args.cv is not None and args.robust:
        raise InputError("--cv does not combine with --robust (each fold would drop other "
                         "samples); cross-validate the plain or --weighted fit")
    common = dict(frame=args.frame, components=args.components, links=args.links,
                  weights=fit_weights(args))
    if args.cv is not None:
        from .crossval import cross_validate

        cv = cross_validate(robot, args.measurements, folds=args.cv, seed=args.cv_seed,
                            **common)
        out["cv"] = cv.to_dict()
        lines.append(cv.table())
    if args.diagnostics or args.plot_residuals:
        from .diagnostics import residual_diagnostics

        diag = residual_diagnostics(robot, args.measurements, confidence=args.confidence,
                                    **common)
        out["diagnostics"] = diag.to_dict()
        lines.append(diag.table())
        if args.plot_residuals:
            from .._optional import require

            require("matplotlib", needed_for="--plot-residuals").use("Agg")
            fig = diag.plot(args.plot_residuals)
            require("matplotlib.pyplot", needed_for="--plot-residuals").close(fig)
            lines.append(f"wrote {args.plot_residuals}")
    return out, lines


def add_plan_arguments(s) -> None:
    """``--region``, ``--prior``, ``--noise-std`` (for ``--criterion I``)."""
    s.add_argument("--region", metavar="FILE.csv",
                   help="--criterion I: configurations of the region of interest (CSV with "
                        "q_<joint> columns [rad or m]; other columns ignored)")
    s.add_argument("--prior", metavar="FILE.csv",
                   help="--criterion I: measurements already made (their fit is the prior)")
    s.add_argument("--noise-std", type=float, metavar="M",
                   help="noise of one measured component [m] (default: the prior's)")


def read_region(path: str, robot) -> np.ndarray:
    """Configurations (N, nv) from the ``q_<joint>`` columns of a CSV file."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"region file not found: {path!r}")
    rows = [r for r in csv.reader(p.read_text(encoding="utf-8-sig").splitlines())
            if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise InputError(f"{path}: expected a header row and at least one configuration")
    header = [h.strip() for h in rows[0]]
    cols = [f"q_{n}" for n in robot.joint_names]
    missing = [c for c in cols if c not in header]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)} (one q_<joint> per "
                         f"joint of {robot.name!r})")
    idx = [header.index(c) for c in cols]
    try:
        return np.array([[float(r[i]) for i in idx] for r in rows[1:]])
    except (ValueError, IndexError):
        raise InputError(f"{path}: every row needs a number in each q_<joint> column") from None


def plan_extras(args, robot, loads) -> tuple[dict, dict, list[str]]:
    """Keyword arguments for ``plan_experiment`` and, for ``--criterion I``, the comparison of
    the D- and I-optimal plans with the candidate ``loads`` (L, 6) (JSON part and text
    lines)."""
    if args.criterion != "I":
        if args.region or args.prior or args.noise_std is not None:
            raise InputError("--region, --prior and --noise-std go with --criterion I")
        return {}, {}, []
    if args.region is None:
        raise InputError("--criterion I needs --region FILE.csv (configurations of the region "
                         "of interest)")
    from .fit import identify_joint_stiffness
    from .ioptimal import compare_plans

    region = read_region(args.region, robot)
    prior = (None if args.prior is None else
             identify_joint_stiffness(robot, args.prior, frame=args.frame))
    kwargs = dict(region=region, prior=prior, noise_std=args.noise_std)
    comparison = compare_plans(robot, candidates=args.candidates, choose=args.choose,
                               loads=loads, seed=args.seed, frame=args.frame,
                               components=args.components, **kwargs)
    rms = {k: comparison.rms(k) for k in comparison.band}
    out = {"comparison": {"band_rms": rms, "level": comparison.level,
                          "shrink": {k: comparison.shrink(k) for k in ("D", "I")},
                          "noise_std": comparison.noise_std, "units": {"band_rms": "m"}}}
    return kwargs, out, [comparison.table()]
