"""Checks of a robot model's meaning, before and after Pinocchio reads it.

urdfdom (under Pinocchio) refuses some malformed URDFs with C++ log lines and no cause in the
exception, and accepts others that are physically invalid. These checks name the joint or link
and the entry:

- at load (:func:`check_urdf_semantics`, :func:`check_mjcf_semantics`): joint types, axes
  (3 finite numbers, not zero), limits (present; lower > upper is Bullet's "no limits", which
  stiffkit follows with a warning), origins (finite, within :data:`MAX_OFFSET`), mimic
  attributes;
- where inertia is used (gravity, loaded mode, motion): :func:`urdf_inertial` parses one link's
  ``<inertial>`` (mass a finite number ≥ 0, centre of mass and rotation 3 finite numbers each,
  inertia entries finite with a non-negative diagonal); :func:`check_rotational_inertia` warns
  when a rotational inertia is not positive semi-definite (gravity does not use it; dynamics
  does).
"""

from __future__ import annotations

import difflib
import math
import warnings
import xml.etree.ElementTree as ET

import numpy as np

from .errors import ModelWarning, UrdfError

__all__ = ["check_urdf_semantics", "check_mjcf_semantics", "urdf_inertial",
           "check_rotational_inertia", "MAX_OFFSET", "URDF_JOINT_TYPES", "EXTENSION_JOINT_TYPES"]

URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: Joint types outside the URDF specification that stiffkit reads: Bullet's ``spherical``
#: (locked at its neutral pose, like a ball joint of MJCF).
EXTENSION_JOINT_TYPES = ("spherical",)
#: Largest offset accepted in an origin [m] (1,000 km): beyond it a "robot" is a unit mistake,
#: and products of offsets and compliances could overflow.
MAX_OFFSET = 1.0e6


def numbers(text: str | None, n: int, where: str, *, default: str | None = None) -> np.ndarray:
    """``n`` finite numbers from an XML attribute (space-separated); :class:`UrdfError` naming
    ``where`` otherwise."""
    raw = default if text is None else text
    if raw is None:
        raise UrdfError(f"{where}: missing (expected {n} numbers)")
    parts = raw.split()
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        hint = " (a xacro expression: expand the file with xacro first)" if "$(" in raw else ""
        what = "a number" if n == 1 else f"{n} numbers"
        raise UrdfError(f"{where}: {raw!r} is not {what}{hint}") from None
    if len(vals) != n:
        raise UrdfError(f"{where}: {raw!r} has {len(vals)} number(s), expected {n}")
    if not all(math.isfinite(v) for v in vals):
        raise UrdfError(f"{where}: {raw!r} is not finite")
    return np.array(vals)


def _origin(el: ET.Element | None, where: str) -> None:
    if el is None:
        return
    xyz = numbers(el.get("xyz"), 3, f"{where} origin xyz", default="0 0 0")
    numbers(el.get("rpy"), 3, f"{where} origin rpy", default="0 0 0")
    if np.max(np.abs(xyz)) > MAX_OFFSET:
        raise UrdfError(f"{where} origin xyz {el.get('xyz')!r} is more than {MAX_OFFSET:g} m "
                        "from its parent (a unit mistake?)")


def check_urdf_semantics(root: ET.Element, where: str) -> tuple[str, ...]:
    """Refuse joints that urdfdom would reject with log lines only, or accept although they are
    invalid: unknown type, malformed or zero axis, missing limits, origins that are not finite
    or beyond :data:`MAX_OFFSET`, mimic without a leader.

    Returns the joints whose lower limit lies above the upper one: Bullet reads that as "no
    limits" (pybullet_data's models use it), so the caller warns and treats them as unlimited.
    """
    inverted = []
    for joint in root.findall("joint"):
        name = joint.get("name")
        at = f"{where}: joint {name!r}"
        jtype = joint.get("type")
        if jtype not in URDF_JOINT_TYPES + EXTENSION_JOINT_TYPES:
            close = difflib.get_close_matches(str(jtype), URDF_JOINT_TYPES, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise UrdfError(f"{at} has type {jtype!r}{hint}; valid types are "
                            + ", ".join(URDF_JOINT_TYPES))
        _origin(joint.find("origin"), at)
        if jtype in ("revolute", "continuous", "prismatic", "planar"):
            axis_el = joint.find("axis")
            axis = numbers(None if axis_el is None else axis_el.get("xyz"), 3, f"{at} axis xyz",
                           default="1 0 0")
            if np.linalg.norm(axis) < 1e-12:
                raise UrdfError(f"{at} axis xyz {axis_el.get('xyz')!r} is zero: a joint axis "
                                "needs a direction")
        if jtype in ("revolute", "prismatic"):
            limit = joint.find("limit")
            if limit is None:
                raise UrdfError(f"{at} is {jtype} without <limit lower=... upper=... effort=... "
                                "velocity=...> (a joint without limits is 'continuous')")
            lo = numbers(limit.get("lower"), 1, f"{at} limit lower", default="0")[0]
            hi = numbers(limit.get("upper"), 1, f"{at} limit upper", default="0")[0]
            if lo > hi:
                inverted.append(name)
        mimic = joint.find("mimic")
        if mimic is not None:
            if not mimic.get("joint"):
                raise UrdfError(f"{at} <mimic> needs joint=... (the joint it follows)")
            for key, default in (("multiplier", "1"), ("offset", "0")):
                numbers(mimic.get(key), 1, f"{at} mimic {key}", default=default)
    return tuple(inverted)


def check_mjcf_semantics(root: ET.Element, where: str) -> None:
    """The MJCF counterparts of :func:`check_urdf_semantics`: joint axes not zero, ranges with
    lower ≤ upper, body positions finite and within :data:`MAX_OFFSET`, masses ≥ 0."""
    for body in root.iter("body"):
        at = f"{where}: body {body.get('name')!r}"
        if body.get("pos") is not None:
            pos = numbers(body.get("pos"), 3, f"{at} pos")
            if np.max(np.abs(pos)) > MAX_OFFSET:
                raise UrdfError(f"{at} pos {body.get('pos')!r} is more than {MAX_OFFSET:g} m "
                                "from its parent")
        inertial = body.find("inertial")
        if inertial is not None and inertial.get("mass") is not None:
            mass = numbers(inertial.get("mass"), 1, f"{at} inertial mass")[0]
            if mass < 0:
                raise UrdfError(f"{at} inertial mass {mass:g} kg is negative")
    for joint in root.iter("joint"):
        at = f"{where}: joint {joint.get('name')!r}"
        if joint.get("axis") is not None:
            axis = numbers(joint.get("axis"), 3, f"{at} axis")
            if np.linalg.norm(axis) < 1e-12:
                raise UrdfError(f"{at} axis {joint.get('axis')!r} is zero: a joint axis needs a "
                                "direction")
        if joint.get("range") is not None:
            lo, hi = numbers(joint.get("range"), 2, f"{at} range")
            if lo > hi:
                raise UrdfError(f"{at} range {joint.get('range')!r}: lower above upper")


def urdf_inertial(link: ET.Element, where: str):
    """``(mass [kg], com [m], rpy [rad], I [kg·m²])`` of a URDF link's ``<inertial>``, checked;
    None when the link has none. Raises :class:`UrdfError` naming the link and entry."""
    inertial = link.find("inertial")
    if inertial is None:
        return None
    at = f"{where}: link {link.get('name')!r} <inertial>"
    mass_el = inertial.find("mass")
    mass = 0.0
    if mass_el is not None:
        mass = float(numbers(mass_el.get("value"), 1, f"{at} mass value")[0])
        if mass < 0.0:
            raise UrdfError(f"{at} mass {mass:g} kg is negative")
    origin = inertial.find("origin")
    com = numbers(None if origin is None else origin.get("xyz"), 3, f"{at} origin xyz",
                  default="0 0 0")
    rpy = numbers(None if origin is None else origin.get("rpy"), 3, f"{at} origin rpy",
                  default="0 0 0")
    if np.max(np.abs(com)) > MAX_OFFSET:
        raise UrdfError(f"{at} origin xyz is more than {MAX_OFFSET:g} m from the link frame")
    el = inertial.find("inertia")
    v = {}
    for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        raw = None if el is None else el.get(key)
        v[key] = float(numbers(raw, 1, f"{at} inertia {key}", default="0")[0])
    for key in ("ixx", "iyy", "izz"):
        if v[key] < 0.0:
            raise UrdfError(f"{at} inertia {key} = {v[key]:g} kg·m² is negative (a rotational "
                            "inertia has a non-negative diagonal)")
    inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]],
                        [v["ixy"], v["iyy"], v["iyz"]],
                        [v["ixz"], v["iyz"], v["izz"]]])
    return mass, com, rpy, inertia


def check_rotational_inertia(inertia: np.ndarray, where: str) -> None:
    """Warn (:class:`ModelWarning`) when a rotational inertia is not positive semi-definite
    beyond rounding: gravity does not use it, dynamics (motion) would be off."""
    ev = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    scale = float(np.max(np.abs(ev))) if ev.size else 0.0
    if scale > 0.0 and ev[0] < -1e-9 * scale and math.isfinite(scale):
        warnings.warn(
            f"{where}: rotational inertia is not positive semi-definite (eigenvalues "
            f"{np.array2string(ev, precision=3)} kg·m²); gravity does not use it, dynamics "
            "(stiffkit.motion) will be off by it",
            ModelWarning, stacklevel=3,
        )
