"""Joint coordinates on the command line: ``--q`` / ``--q-deg`` in, one unit per joint out.

``--q`` takes Pinocchio's units (rad for revolute and continuous joints, m for prismatic
ones): ``nv`` coordinates, or the ``nq`` configuration with ``(cos θ, sin θ)`` for continuous
joints. ``--q-deg`` takes one value per joint (``nv``): degrees for revolute and continuous
joints, metres for prismatic ones. When ``--q`` values break the joint limits as radians but
fit them as degrees, one warning asks whether ``--q-deg`` was meant (and the per-joint limit
warnings of that computation are left out).
"""

from __future__ import annotations

import contextlib
import math
import warnings

import numpy as np

from ._cli_args import number_list
from .errors import InputError, JointLimitWarning

__all__ = ["add_configuration_options", "read_configuration", "limit_warnings_hidden",
           "format_configuration", "joint_coordinates"]

_TOL = 1e-9


def _coordinates_per_joint(robot, values: np.ndarray) -> list | None:
    """``[(joint, coordinate)]`` of revolute and prismatic joints from nv or nq values."""
    if values.size not in (robot.nq, robot.nv):
        return None
    by_q = values.size == robot.nq
    return [(j, float(values[j.idx_q if by_q else j.idx_v])) for j in robot.joints
            if j.kind != "continuous"]


def degrees_hint(robot, values) -> str | None:
    """The "did you mean --q-deg?" message for ``--q`` ``values``, or None.

    Given when some revolute joint is outside its limits as radians while every revolute
    joint with finite limits is inside them when the values are read as degrees.
    """
    coords = _coordinates_per_joint(robot, np.asarray(values, dtype=float))
    if coords is None:
        return None
    limited = [(j, x) for j, x in coords if j.kind == "revolute"
               and math.isfinite(j.lower) and math.isfinite(j.upper)]
    outside = [(j, x) for j, x in limited if not j.lower - _TOL <= x <= j.upper + _TOL]
    if not outside:
        return None
    if not all(j.lower - _TOL <= math.radians(x) <= j.upper + _TOL for j, x in limited):
        return None
    names = ", ".join(f"{j.name} = {x:g} rad (limits [{j.lower:.4g}, {j.upper:.4g}])"
                      for j, x in outside)
    verb = "is" if len(outside) == 1 else "are"
    return (f"--q is in radians: {names} {verb} outside the joint limits, while read as degrees "
            "every angle is within them — did you mean --q-deg?")


def add_configuration_options(parser) -> None:
    """Add ``--q`` and ``--q-deg`` (read them with :func:`read_configuration`)."""
    parser.add_argument("--q", metavar="V,V,...",
                        help="configuration: one value per joint [rad; m for prismatic joints]")
    parser.add_argument("--q-deg", metavar="V,V,...",
                        help="configuration: one value per joint [deg; m for prismatic joints]")


def read_configuration(robot, *, q: str | None, q_deg: str | None) -> tuple[np.ndarray, bool]:
    """The configuration given by ``--q`` or ``--q-deg`` (exactly one), and whether the
    "did you mean --q-deg?" warning was issued (then hide the per-joint limit warnings with
    :func:`limit_warnings_hidden`).

    Returns nv joint coordinates [rad or m] (``--q-deg``) or the values of ``--q`` as given
    (nv or nq); :func:`stiffkit.state.as_configuration` checks their number.
    """
    if (q is None) == (q_deg is None):
        raise InputError("give the configuration with exactly one of --q (rad; m for prismatic "
                         "joints) or --q-deg (deg; m for prismatic joints)")
    if q_deg is not None:
        return degree_coordinates(robot, q_deg), False
    values = np.array(number_list(q, "--q"))
    hint = degrees_hint(robot, values)
    if hint is not None:
        warnings.warn(hint, JointLimitWarning, stacklevel=2)
    return values, hint is not None


def degree_coordinates(robot, text: str, what: str = "--q-deg") -> np.ndarray:
    """Joint coordinates (nv) [rad or m] from ``text`` in degrees for revolute and continuous
    joints and metres for prismatic joints (how every ``*-q-deg`` option reads)."""
    values = np.array(number_list(text, what))
    if values.size != robot.nv:
        pairs = (" (not cos/sin pairs)" if robot.nq != robot.nv and values.size == robot.nq
                 else "")
        raise InputError(
            f"{what} takes one value per joint{pairs}: {robot.nv} for "
            f"{', '.join(robot.joint_names)} (deg; m for prismatic joints), got {values.size}")
    out = values.copy()
    for j in robot.joints:
        if j.kind != "prismatic":
            out[j.idx_v] = math.radians(values[j.idx_v])
    return out


@contextlib.contextmanager
def limit_warnings_hidden(hidden: bool):
    """Leave out :class:`JointLimitWarning` inside the block when ``hidden``."""
    with warnings.catch_warnings():
        if hidden:
            warnings.simplefilter("ignore", JointLimitWarning)
        yield


def joint_coordinates(robot, q) -> np.ndarray:
    """nv joint coordinates [rad or m] of an nq configuration (continuous joints: the angle
    ``atan2(sin θ, cos θ)``)."""
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.size != robot.nq:
        raise InputError(f"expected a configuration of {robot.nq} values, got {q.size}")
    out = np.empty(robot.nv)
    for j in robot.joints:
        if j.kind == "continuous":
            out[j.idx_v] = math.atan2(q[j.idx_q + 1], q[j.idx_q])
        else:
            out[j.idx_v] = q[j.idx_q]
    return out


def format_configuration(robot, q, *, degrees_only: bool = False) -> str:
    """``"[0.1745 rad (10°), 0.1 m, ...]"``: each joint in its own unit (nq configuration in).

    ``degrees_only`` prints angles in degrees alone (``"[10°, 0.1 m]"``), for titles.
    """
    x = joint_coordinates(robot, q)
    parts = []
    for j in robot.joints:
        v = x[j.idx_v]
        if j.kind == "prismatic":
            parts.append(f"{v:.6g} m" if not degrees_only else f"{v:.4g} m")
        elif degrees_only:
            parts.append(f"{math.degrees(v):.4g}°")
        else:
            parts.append(f"{v:.6g} rad ({math.degrees(v):.4g}°)")
    return "[" + ", ".join(parts) + "]"
