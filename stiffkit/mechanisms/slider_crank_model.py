"""Parameters of a slider crank and the checks of every numeric input (SI units).

:class:`SliderCrank` holds geometry and masses; the helpers turn user input (crank angles
[rad], speed [rev/min], gravity [m/s²]) into validated arrays or raise
:class:`~stiffkit.errors.InputError` with the parameter's name, unit and value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._checks import positive_number
from ..errors import InputError

__all__ = ["SliderCrank", "one_revolution"]


def one_revolution(step_deg: float = 1.0) -> np.ndarray:
    """Crank angles over one revolution, 0° to 360° inclusive.

    Parameters
    ----------
    step_deg : float
        Angle step [deg]; 360 must be a whole multiple of it.

    Returns
    -------
    ndarray
        Crank angles [rad], from 0 to 2π.
    """
    step = positive_number("step_deg", step_deg, "deg")
    n = 360.0 / step
    if abs(n - round(n)) > 1e-9 * n:
        raise InputError(f"step_deg must divide 360 evenly, got {step_deg!r}")
    return np.deg2rad(np.linspace(0.0, 360.0, int(round(n)) + 1))


def _theta_array(theta: Any) -> np.ndarray:
    """Crank angles as a finite 1-D float array [rad]."""
    if theta is None:
        return one_revolution()
    try:
        arr = np.asarray(theta)
    except (TypeError, ValueError):
        raise InputError(f"theta must be real numbers [rad], got {theta!r}") from None
    if arr.dtype == bool or not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        raise InputError(f"theta must be real numbers [rad], got dtype {arr.dtype}")
    if arr.ndim > 1:
        raise InputError(f"theta must be a scalar or a 1-D array [rad], got shape {arr.shape}")
    arr = np.atleast_1d(arr.astype(float))
    if arr.size == 0:
        raise InputError("theta is empty; give at least one crank angle [rad]")
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)]
        raise InputError(f"theta must be finite [rad]; got {bad.tolist()}")
    return arr


def _gravity_vector(gravity: Any) -> np.ndarray:
    """Gravity as a 2-vector (g_x, g_y) [m/s²]; a scalar g means (0, -g)."""
    if isinstance(gravity, bool):
        raise InputError(f"gravity must be a number or a pair (gx, gy) [m/s²], got {gravity!r}")
    try:
        g = np.asarray(gravity, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"gravity must be a number or a pair (gx, gy) [m/s²], got {gravity!r}"
        ) from None
    if g.shape == ():
        g = np.array([0.0, -float(g)])
    if g.shape != (2,) or not np.all(np.isfinite(g)):
        raise InputError(
            f"gravity must be a finite number or a pair (gx, gy) [m/s²], got {gravity!r}"
        )
    g.setflags(write=False)
    return g


@dataclass(frozen=True)
class SliderCrank:
    """Geometry and masses of a slider-crank mechanism (crank massless).

    Parameters
    ----------
    crank_radius : float
        Crank length r, from the crank axis A to the crank pin B [m].
    rod_length : float
        Connecting-rod length l, from the crank pin B to the piston pin D [m]; must exceed
        ``crank_radius`` so the crank can turn fully.
    rod_mass : float
        Connecting-rod mass m [kg].
    piston_mass : float
        Piston mass m_p, lumped at the piston pin D [kg].
    rod_inertia : float or None
        Rod moment of inertia about its centre of mass, about z [kg·m²]; None gives the slender
        uniform rod ``m l² / 12``.
    rod_com_distance : float or None
        Distance d from B to the rod's centre of mass along BD [m], ``0 <= d <= l``; None gives
        the midpoint ``l / 2``.

    Defaults are the Venu & Sastry mechanism: r = 3.5 in, l = 10 in, rod 5.5 lb, piston 6.3 lb.
    """

    crank_radius: float = 0.0889
    rod_length: float = 0.254
    rod_mass: float = 2.495
    piston_mass: float = 2.858
    rod_inertia: float | None = None
    rod_com_distance: float | None = None

    def __post_init__(self) -> None:
        r = positive_number("crank_radius", self.crank_radius, "m")
        l_ = positive_number("rod_length", self.rod_length, "m")
        m = positive_number("rod_mass", self.rod_mass, "kg")
        mp = positive_number("piston_mass", self.piston_mass, "kg")
        if not l_ > r:
            raise InputError(
                f"rod_length ({l_!r} m) must be longer than crank_radius ({r!r} m) for the "
                "crank to turn a full revolution"
            )
        inertia = (
            m * l_**2 / 12.0
            if self.rod_inertia is None
            else positive_number("rod_inertia", self.rod_inertia, "kg·m²", allow_zero=True)
        )
        d = (
            l_ / 2.0
            if self.rod_com_distance is None
            else positive_number("rod_com_distance", self.rod_com_distance, "m", allow_zero=True)
        )
        if d > l_:
            raise InputError(
                f"rod_com_distance ({d!r} m) must lie between 0 and rod_length ({l_!r} m)"
            )
        for name, value in (
            ("crank_radius", r),
            ("rod_length", l_),
            ("rod_mass", m),
            ("piston_mass", mp),
            ("rod_inertia", inertia),
            ("rod_com_distance", d),
        ):
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict[str, float]:
        """The parameters as a plain dict (SI units: m, kg, kg·m²)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _crank_speed(rpm: Any) -> float:
    """``rpm`` as a finite float [rev/min] (any sign; zero is the static case)."""
    if isinstance(rpm, bool) or not isinstance(rpm, (int, float, np.integer, np.floating)):
        raise InputError(f"rpm must be a real number [rev/min], got {rpm!r}")
    if not math.isfinite(float(rpm)):
        raise InputError(f"rpm must be finite [rev/min], got {rpm!r}")
    return float(rpm)
