"""Checks of scalar arguments shared by the Python API (one wording for one kind of error).

Spec files have their own checks in :mod:`stiffkit.spec` and :mod:`stiffkit.core`, which raise
:class:`~stiffkit.errors.SpecError` with the path of the bad entry.
"""

from __future__ import annotations

import math
import numbers

from .errors import InputError

__all__ = ["positive_number", "payload_mass"]


def positive_number(name: str, value, unit: str = "", *, allow_zero: bool = False) -> float:
    """``value`` as a float, checked real, finite and positive (or non-negative).

    Parameters
    ----------
    name : str
        How the error names the argument, e.g. ``"RaoArm.a"``.
    value
        The argument: a Python or NumPy real number (not a bool).
    unit : str
        Its unit, shown in the error (``"m"``, ``"Pa"``, ...; empty for none).
    allow_zero : bool
        Accept 0 (a non-negative number).

    Returns
    -------
    float

    Raises
    ------
    InputError
        ``"<name> must be a finite positive number [<unit>], got <value>"`` (or
        ``non-negative``) for anything else, NaN and infinities included.
    """
    kind = "non-negative" if allow_zero else "positive"
    unit_text = f" [{unit}]" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a finite {kind} number{unit_text}, got {value!r}")
    out = float(value)
    if not math.isfinite(out) or not (out >= 0.0 if allow_zero else out > 0.0):
        raise InputError(f"{name} must be a finite {kind} number{unit_text}, got {value!r}")
    return out


def payload_mass(value) -> float:
    """A payload [kg] as a float: a number (not a bool), finite and ``>= 0``.

    Raises :class:`InputError` ``"payload must be a mass in kg, got ..."`` for what is not a
    number, ``"payload must be a non-negative mass in kg, got ..."`` for a negative, NaN or
    infinite one (the wording of every API that takes a payload).
    """
    if isinstance(value, bool):
        raise InputError(f"payload must be a mass in kg, got {value!r}")
    try:
        m = float(value)
    except (TypeError, ValueError):
        raise InputError(f"payload must be a mass in kg, got {value!r}") from None
    if not (math.isfinite(m) and m >= 0.0):
        raise InputError(f"payload must be a non-negative mass in kg, got {value!r}")
    return m
