"""The numbers a designer reads beside the explorer's scene (no viewer, no GUI here).

:func:`readout` collects, from one stiffness result (and its deflection, if loaded):

- ``k_min`` [N/m], the smallest translational stiffness ``1/λ_max(C_tt)``, and its direction
  (the eigenvector of ``C_tt``'s largest eigenvalue, in the result's reference axes);
- the deflection under the load, ``δp`` [mm] and ``δφ`` [mrad], at the result frame;
- the rank of ``C``;
- the joint nearest one of its URDF limits (smallest margin as a fraction of its range);
- the compliance budget's top contributors (:mod:`stiffkit.budget`; methods joints and vjm);
- the first natural frequency [Hz] and the lowest along the k_min direction
  (:mod:`stiffkit.modal.readout`);
- one line per registered extra (:func:`register_readout`).

:meth:`Readout.markdown` prints them; every number is printed with :data:`DIGITS`
significant digits, so a test can compare the page with a direct call to that precision.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import StiffkitError
from ..indices import principal_compliance, scalar_indices

__all__ = ["Readout", "readout", "register_readout", "READOUT_HOOKS", "DIGITS", "joint_value",
           "joint_unit", "q_text"]

#: Significant digits of every printed number.
DIGITS = 4

#: Extra readout lines: functions ``(robot, result, deflection) -> list[str]`` (deflection
#: None without a load); an exception in one is shown as its line, never raised.
READOUT_HOOKS: list[Callable] = []


def register_readout(fn: Callable) -> Callable:
    """Add ``fn(robot, result, deflection) -> list[str]`` to the explorer's readout (usable as
    a decorator). The task-space and modal families hook in here."""
    READOUT_HOOKS.append(fn)
    return fn


def _g(x: float) -> str:
    return f"{x:.{DIGITS}g}"


def _vec(v, digits: int = DIGITS) -> str:
    return "[" + ", ".join(f"{float(x):.{digits}g}" for x in v) + "]"


def joint_unit(joint) -> str:
    """Display unit of a joint coordinate: ``deg`` (revolute, continuous) or ``mm``."""
    return "mm" if joint.kind == "prismatic" else "deg"


def joint_value(joint, value_si: float) -> float:
    """A joint coordinate [rad or m] in its display unit (deg or mm)."""
    return float(value_si) * (1e3 if joint.kind == "prismatic" else 180.0 / math.pi)


def q_text(robot, coords) -> str:
    """Command-line text of joint coordinates ``coords`` (nv) [rad or m]: ``--q-deg=...`` with
    revolute and continuous joints in degrees and prismatic joints in metres (as ``--q-deg``
    reads them)."""
    c = np.asarray(coords, dtype=float).reshape(-1)
    values = [f"{v:.9g}" if j.kind == "prismatic" else f"{math.degrees(v):.9g}"
              for j, v in zip(robot.joints, c, strict=True)]
    return "--q-deg=" + ",".join(values)


@dataclass(frozen=True)
class Readout:
    """The explorer's numbers at one configuration (module docstring); SI inside, printed in
    N/m, mm, mrad, deg."""

    robot: str
    method: str
    frame: str
    reference_frame: str
    rank: int
    k_min: float
    k_min_direction: np.ndarray
    translation: np.ndarray | None
    rotation: np.ndarray | None
    nearest_limit: tuple | None
    budget: tuple
    budget_note: str
    extras: tuple

    @property
    def axes(self) -> str:
        return "world axes" if self.reference_frame == "LOCAL_WORLD_ALIGNED" else \
            f"{self.frame} axes"

    def lines(self) -> list[str]:
        """The readout as plain text lines (units stated)."""
        out = [f"method {self.method}, frame {self.frame} ({self.axes})",
               f"k_min = {_g(self.k_min)} N/m along {_vec(self.k_min_direction, 3)}",
               f"rank = {self.rank}"]
        if self.translation is None:
            out.append("deflection: no load (set a force, moment, payload or self-weight)")
        else:
            dp, dphi = 1e3 * self.translation, 1e3 * self.rotation
            out.append(f"δp = {_vec(dp)} mm, |δp| = {_g(np.linalg.norm(dp))} mm")
            out.append(f"δφ = {_vec(dphi)} mrad, |δφ| = {_g(np.linalg.norm(dphi))} mrad")
        if self.nearest_limit is None:
            out.append("nearest limit: no joint has finite limits")
        else:
            name, margin, unit, side, fraction = self.nearest_limit
            out.append(f"nearest limit: {name}, {_g(margin)} {unit} from its {side} limit "
                       f"({100 * fraction:.3g} % of its range)")
        if self.budget:
            out.append(f"budget ({self.budget_note}): " + ", ".join(
                f"{n} {100 * s:.3g} %" for n, s in self.budget))
        else:
            out.append(f"budget: {self.budget_note}")
        out.extend(self.extras)
        return out

    def markdown(self) -> str:
        """The lines as markdown (one paragraph line each)."""
        return "  \n".join(self.lines())


def _nearest_limit(robot, q) -> tuple | None:
    best = None
    for j in robot.joints:
        if j.kind == "continuous" or not (math.isfinite(j.lower) and math.isfinite(j.upper)):
            continue
        v = float(q[j.idx_q])
        span = j.upper - j.lower
        if span <= 0:
            continue
        low, high = v - j.lower, j.upper - v
        margin, side = (low, "lower") if low <= high else (high, "upper")
        frac = margin / span
        if best is None or frac < best[-1]:
            best = (j.name, joint_value(j, margin), joint_unit(j), side, frac)
    return best


def _budget(result, deflection, top: int) -> tuple[tuple, str]:
    from ..budget import compliance_budget

    if result.method not in ("joints", "vjm"):
        return (), "computed for methods joints and vjm"
    b = compliance_budget(deflection if deflection is not None else result)
    if deflection is not None and float(deflection.wrench @ result.compliance
                                        @ deflection.wrench) > 0:
        ranked = sorted(b.entries, key=lambda e: -(e.energy_share or 0.0))
        return tuple((e.name, e.energy_share) for e in ranked[:top]), "share of wᵀCw"
    return tuple((e.name, e.translation_share) for e in b.entries[:top]), "share of tr C_tt"


def readout(robot, result, deflection=None, *, top: int = 3) -> Readout:
    """The :class:`Readout` of ``result`` (a :class:`CartesianStiffness`) and its
    ``deflection`` (a :class:`Deflection`, or None without a load)."""
    C = result.compliance
    k_min = float(scalar_indices(C)["k_min"])
    _, vecs = principal_compliance(C, "translation")
    direction = np.array(vecs[:, -1])
    i = int(np.argmax(np.abs(direction)))
    direction *= np.sign(direction[i]) or 1.0  # sign fixed: largest component positive
    budget, note = _budget(result, deflection, top)
    extras = []
    for fn in READOUT_HOOKS:
        try:
            extras.extend(fn(robot, result, deflection))
        except StiffkitError as exc:
            extras.append(f"{getattr(fn, '__name__', 'extra')}: {exc}")
    tr = None if deflection is None else np.array(deflection.translation)
    rot = None if deflection is None else np.array(deflection.rotation)
    return Readout(robot.name, result.method, result.frame, result.reference_frame,
                   int(result.rank), k_min, direction, tr, rot, _nearest_limit(robot, result.q),
                   budget, note, tuple(extras))


@register_readout
def natural_frequencies(robot, result, deflection) -> list[str]:
    """The first natural frequency [Hz] (:func:`stiffkit.modal.readout.frequency_readout`)."""
    from ..modal.readout import frequency_readout

    return frequency_readout(robot, result, deflection)
