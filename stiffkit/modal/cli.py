"""``stiffkit modal``: natural frequencies, modes and the tool-point FRF from the command line.

:func:`add_modal_parsers` adds the subcommand to the ``stiffkit`` parser; the handler returns an
exit code and raises :class:`~stiffkit.errors.StiffkitError` subclasses for the main loop to
print as one line.
"""

from __future__ import annotations

import json
import sys

from .._cli_args import check_output, finite_float, number_list, plain_int
from .._cli_joints import add_configuration_options, limit_warnings_hidden, read_configuration
from ..errors import InputError

__all__ = ["add_modal_parsers", "modal_command"]

_REFERENCE = {"world-aligned": "LOCAL_WORLD_ALIGNED", "local": "LOCAL"}


def add_modal_parsers(subparsers) -> None:
    """Add ``modal`` to the ``stiffkit`` subcommands."""
    s = subparsers.add_parser(
        "modal", help="natural frequencies, mode shapes and the tool-point FRF at a pose",
        description="Natural frequencies [Hz] of the robot at q (the stiffness of --method "
        "with the URDF inertias or the beams' own mass), each mode's tool motion and "
        "effective masses; with --frf the tool-point receptance and its dynamic stiffness.")
    s.add_argument("robot", metavar="ROBOT",
                   help="URDF file, bundled model name or example-robot-data name")
    s.add_argument("--spec", metavar="FILE", help="stiffness spec (TOML)")
    add_configuration_options(s)
    s.add_argument("--method", choices=("joints", "vjm", "msa"), default="joints")
    s.add_argument("--mass", choices=("urdf", "beams"), default="urdf",
                   help="URDF inertias (beams massless) or the beams' own mass")
    s.add_argument("--beam-mass", choices=("consistent", "lumped"), default="consistent")
    s.add_argument("--beam-elements", type=plain_int, metavar="N",
                   help="elements per straight beam piece (default 4 with --mass beams)")
    s.add_argument("--gravity", action="store_true",
                   help="add the geometric stiffness of self-weight (and payload)")
    s.add_argument("--payload", type=finite_float, metavar="KG",
                   help="point mass at the frame [kg]")
    s.add_argument("--damping", metavar="ZETA[,ZETA...]",
                   help="modal damping ratio(s) (default: the spec's [damping])")
    s.add_argument("--frame", metavar="NAME", help="tool frame (default: the spec's tip)")
    s.add_argument("--reference-frame", choices=tuple(_REFERENCE), default="world-aligned")
    s.add_argument("--modes", type=plain_int, metavar="N", help="show the lowest N modes")
    s.add_argument("--frf", metavar="FMIN:FMAX",
                   help="tool-point receptance over FMIN..FMAX [Hz] (log grid)")
    s.add_argument("--plot", metavar="PNG", help="with --frf: write its Bode plot")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=modal_command)


def _frf_range(text: str) -> tuple[float, float]:
    parts = text.split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"--frf: expected FMIN:FMAX in Hz, e.g. 1:500, got {text!r}") from None
    return lo, hi


def modal_command(args) -> int:
    """Handler of ``stiffkit modal``."""
    from ..cli import _load
    from .api import modal

    if args.plot and not args.frf:
        raise InputError("--plot draws the frequency response: give --frf FMIN:FMAX [Hz]")
    if args.modes is not None and args.modes < 1:
        raise InputError(f"--modes must be a positive number of modes, got {args.modes}")
    check_output(args.plot, overwrite=True)
    robot = _load(args)
    q, hinted = read_configuration(robot, q=args.q, q_deg=args.q_deg)
    damping = None
    if args.damping is not None:
        values = number_list(args.damping, "--damping")
        damping = values[0] if len(values) == 1 else values
    with limit_warnings_hidden(hinted):
        r = modal(robot, q, method=args.method, mass=args.mass, gravity=args.gravity,
                  frame=args.frame, reference_frame=_REFERENCE[args.reference_frame],
                  payload=args.payload, damping=damping, beam_mass=args.beam_mass,
                  beam_elements=args.beam_elements)
    frf = None
    if args.frf:
        lo, hi = _frf_range(args.frf)
        frf = r.frequency_response(fmin=lo, fmax=hi, n=400)
    if args.plot:
        from .._optional import require

        require("matplotlib", needed_for="Bode plots").use("Agg")
        frf.plot(("x", "y", "z")).savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.json:
        out = r.to_dict(args.modes)
        if frf is not None:
            out["frf"] = _frf_summary(frf)
            out["frf"]["magnitude_diagonal"] = {c: frf.magnitude(c).tolist() for c in "xyz"}
            out["frf"]["frequencies_hz"] = frf.frequencies.tolist()
        print(json.dumps(out, indent=2))
        return 0
    _print(r, args.modes, frf)
    return 0


def _frf_summary(frf) -> dict:
    out = {}
    for c in ("x", "y", "z"):
        k, f = frf.min_dynamic_stiffness(c)
        out[c] = {"min_dynamic_stiffness_n_per_m": k, "at_hz": f}
    return {"min_dynamic_stiffness": out}


def _print(r, modes, frf) -> None:
    mass = r.mass + (f" ({r.beam_mass}, {r.beam_elements} elements per beam piece)"
                     if r.mass == "beams" else "")
    print(f"robot {r.robot}, method {r.method}, mass {mass}, frame {r.frame!r}, reference "
          f"frame {r.reference_frame}" + (", with gravity stiffness" if r.gravity else "")
          + (f", payload {r.payload:g} kg" if r.payload else ""))
    print("q = [" + ", ".join(f"{v:.6g}" for v in r.q) + "] rad/m")
    shown = r.n_modes if modes is None else min(modes, r.n_modes)
    print(f"{r.n_modes} modes ({shown} shown; {r.n_massless} massless directions condensed); "
          "shapes have unit modal mass; m_d = effective mass at the tool along d")
    print(r.table(shown))
    if frf is not None:
        print(f"tool-point FRF {frf.frequencies[0]:g}..{frf.frequencies[-1]:g} Hz: smallest "
              "dynamic stiffness 1/|H_dd|")
        for c, v in _frf_summary(frf)["min_dynamic_stiffness"].items():
            print(f"  {c}: {v['min_dynamic_stiffness_n_per_m']:.4g} N/m at {v['at_hz']:.4g} Hz")
