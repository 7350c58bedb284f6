"""Reading command-line values: numbers, number lists, output paths (shared by every command).

- :class:`ArgumentParser` is the parser of ``stiffkit`` and, through ``add_subparsers``, of
  every subcommand (those that other modules register too): a value that starts with a minus
  and a digit (``-10,-70,90``, ``-1e3``, ``-inf``) is a value, not an unknown option, and
  ``type=float`` / ``type=int`` options read numbers strictly (:func:`finite_float`,
  :func:`plain_int`).
- :func:`number_list` reads ``"0,-1.2,1.5"``: decimal numbers only — no ``1_0`` (Python's
  ``float`` reads it as 10), no hexadecimal, no NaN or infinity, no empty entries.
- :func:`add_overwrite_flag` gives every command that writes a file the same ``--overwrite``
  (checked with :func:`stiffkit._paths.check_output`).
"""

from __future__ import annotations

import argparse
import math
import re
import sys

from ._paths import check_output
from .errors import InputError

__all__ = ["ArgumentParser", "number_list", "integer_list", "finite_float", "plain_int",
           "check_output", "add_overwrite_flag"]

_DECIMAL = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
_INTEGER = re.compile(r"[+-]?\d+")
_NON_FINITE = re.compile(r"[+-]?(nan|inf|infinity)", re.IGNORECASE)
#: A command-line word that is a (list of) negative number(s), not an option.
_NEGATIVE_VALUE = re.compile(r"-(\.?\d|inf|nan)", re.IGNORECASE)


def _token_problem(token: str) -> str | None:
    """Why ``token`` is not a finite decimal number (None when it is one)."""
    if _NON_FINITE.fullmatch(token):
        return f"{token!r} is non-finite (NaN or inf); give finite numbers"
    if not _DECIMAL.fullmatch(token):
        hint = "; '_' digit separators are not accepted" if "_" in token else ""
        return f"{token!r} is not a decimal number{hint}"
    if not math.isfinite(float(token)):
        return f"{token!r} is out of range (beyond ±1.8e308)"
    return None


def number_list(text: str, what: str) -> list[float]:
    """``"0,-1.2,1.5e-3"`` as floats; :class:`InputError` naming ``what`` for anything else.

    Spaces around the entries are ignored; every entry must be a finite decimal number
    (digits, one ``.``, an optional exponent). An empty text is an empty list (a robot
    without movable joints).
    """
    if not str(text).strip():
        return []
    tokens = [t.strip() for t in str(text).split(",")]
    for i, token in enumerate(tokens):
        if token == "":
            raise InputError(f"{what}: expected comma-separated numbers, got {text!r} (entry "
                             f"{i + 1} is empty)")
        problem = _token_problem(token)
        if problem is not None:
            raise InputError(f"{what}: expected comma-separated numbers, got {text!r} "
                             f"({problem})")
    return [float(t) for t in tokens]


def integer_list(text: str, what: str) -> list[int]:
    """``"10,5,3"`` as ints (digits with an optional sign, as :func:`plain_int`; spaces and
    empty entries ignored); :class:`InputError` naming ``what`` for anything else."""
    tokens = [t for t in str(text).replace(" ", "").split(",") if t != ""]
    bad = [t for t in tokens if not (t.isascii() and _INTEGER.fullmatch(t))]
    if bad:
        raise InputError(f"{what}: expected comma-separated integers, got {text!r} "
                         f"({bad[0]!r} is not a plain integer such as 10)")
    return [int(t) for t in tokens]


def finite_float(text: str) -> float:
    """argparse type of ``type=float`` options: a finite decimal number."""
    problem = _token_problem(text.strip())
    if problem is not None:
        raise argparse.ArgumentTypeError(f"expected a finite number: {problem}")
    return float(text)


def plain_int(text: str) -> int:
    """argparse type of ``type=int`` options: digits with an optional sign (no ``1_000``)."""
    if not _INTEGER.fullmatch(text.strip()):
        hint = " ('_' digit separators are not accepted)" if "_" in text else ""
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}{hint}")
    return int(text)


class ArgumentParser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` reading negative numbers and number lists as values.

    Subparsers made by ``add_subparsers().add_parser`` are of this class too, so every
    subcommand gets the same reading whichever module registers it.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse takes "-10,-70" for an option unless it looks like *one* negative number
        self._negative_number_matcher = _NEGATIVE_VALUE
        self.register("type", float, finite_float)
        self.register("type", int, plain_int)


class _DeprecatedOverwrite(argparse.Action):
    """``--force``: the old name of ``--overwrite`` (works, with a warning)."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"stiffkit: warning: {option_string} is deprecated; use --overwrite",
              file=sys.stderr)
        setattr(namespace, self.dest, True)


def add_overwrite_flag(parser, *, force_alias: bool = False) -> None:
    """Add ``--overwrite`` (replace an existing output file) to a subcommand's parser.

    ``force_alias`` also accepts the deprecated ``--force`` (hidden from the help; it warns).
    """
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing output file")
    if force_alias:
        parser.add_argument("--force", dest="overwrite", action=_DeprecatedOverwrite,
                            default=False, help=argparse.SUPPRESS)
