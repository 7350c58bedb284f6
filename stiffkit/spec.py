"""The stiffness spec: joint springs, link beams, materials, tip frame and loop closures.

A spec is a TOML file, by default ``<robot>.stiffness.toml`` next to the URDF::

    [materials.steel]               # built-ins: steel, aluminium (see stiffkit.core.materials)
    E = 2.0e11                      # Pa
    G = 7.7e10                      # Pa
    density = 7850.0                # kg/m³

    [joints.shoulder_pan_joint]
    stiffness = 1.0e5               # about/along the joint axis [N·m/rad or N/m]; inf = rigid
    tilt = 5.0e6                    # N·m/rad about the two axes normal to the joint axis
    radial = 1.0e8                  # N/m normal to the axis
    axial = 1.0e8                   # N/m along the axis
    rotor_inertia = 1.2e-4          # optional (modal): motor rotor inertia [kg·m²]
    gear_ratio = 100.0              # optional (modal): motor turns per joint turn [-]

    [links.upper_arm_link]
    material = "aluminium"
    section = { shape = "tube", outer_diameter = 0.09, wall = 0.004 }
    points = [[0, 0, 0], [0, 0.14, 0], [0, 0.14, 0.425]]   # beam polyline in the link frame [m]
    y_axis = [1, 0, 0]              # optional: where the section's local y axis points
    shear = false                   # optional: add the Timoshenko shear term
    mesh = 1                        # optional: msa elements per beam span (FEA-style meshing)

    [links.forearm.matrix]          # instead of a section: a 6x6 from CAD/FEA
    compliance = [[...], ...]       # or stiffness = [[...], ...]; see stiffkit.link_matrix
    clamped = "forearm"             # where the link was held (default: the link frame)
    loaded = "wrist_flange"         # where the loads were applied
    expressed_in = "wrist_flange"   # origin and axes of the matrix (default: loaded)
    units = "mm-N"                  # m-N (default), mm-N, m-kN, mm-kN; angles rad

    [tip]
    frame = "tool0"                 # default frame for results

    [[closures]]
    frame_a = "leg1_end"
    frame_b = "platform_s1"
    type = "spherical"              # weld | revolute | spherical
    axis = [0, 0, 1]                # revolute only: the axis in frame_a [-]

    [damping]                       # optional (modal): one of
    ratio = 0.03                    # modal damping ratio(s) [-]: one for all, or [z1, z2, ...]
    # alpha = 2.0                   # or Rayleigh C = alpha M + beta K: alpha [1/s] ...
    # beta = 1.0e-5                 # ... and beta [s]

Rigid is TOML's ``inf`` (the string ``"inf"`` is accepted too). The file parses into frozen
dataclasses that validate themselves, so a spec built in Python goes through the same checks.
Names are checked against a robot when it is loaded (:func:`stiffkit.load_robot`).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .core.materials import BUILTIN_MATERIALS, Material
from .core.sections import Section
from .errors import SpecError
from .link_matrix import LinkMatrix

if TYPE_CHECKING:  # pragma: no cover
    from .uncertainty.spec_section import SpecUncertainty

__all__ = [
    "JointSpec",
    "LinkSpec",
    "LinkMatrix",
    "Closure",
    "DampingSpec",
    "StiffnessSpec",
    "load_spec",
    "parse_stiffness",
    "CLOSURE_TYPES",
    "STIFFNESS_RANGE",
]

CLOSURE_TYPES = ("weld", "revolute", "spherical")
#: Finite stiffness values accepted [N·m/rad, N/m]: far beyond any physical spring, and narrow
#: enough that compliances 1/k, their sums and products with lever arms stay finite.
STIFFNESS_RANGE = (1.0e-30, 1.0e30)
_JOINT_KEYS = ("stiffness", "tilt", "radial", "axial", "rotor_inertia", "gear_ratio")
_LINK_KEYS = ("material", "section", "points", "y_axis", "shear", "matrix", "mesh")
_TOP_KEYS = ("materials", "joints", "links", "tip", "closures", "uncertainty", "damping")
_DAMPING_KEYS = ("ratio", "alpha", "beta")


def parse_stiffness(value: Any, where: str, *, allow_free: bool = False) -> float:
    """A stiffness value: a positive number or ``inf`` (TOML ``inf`` or the string ``"inf"``).

    With ``allow_free`` (a joint's axis spring), the string ``"free"`` marks a passive joint
    and gives 0.0; only method ``msa`` models free joints (the loops of a parallel robot must
    hold them). Returns the value as a float (``math.inf`` for rigid). Raises
    :class:`SpecError` naming ``where`` otherwise.
    """
    if isinstance(value, str) and value.strip().lower() in ("inf", "+inf", "infinity"):
        return math.inf
    if allow_free and isinstance(value, str) and value.strip().lower() == "free":
        return 0.0
    valid = "a positive number, inf" + (" or \"free\"" if allow_free else "")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SpecError(f"{where}: {value!r} is not {valid}")
    try:
        value = float(value)
    except OverflowError:  # an integer beyond the float range
        raise SpecError(f"{where}: {value!r} is beyond the float range; use inf for "
                        "rigid") from None
    if math.isnan(value) or value <= 0:
        raise SpecError(f"{where}: {value!r} is not a positive number or inf"
                        + (" (a passive joint is \"free\")" if allow_free else ""))
    if math.isfinite(value) and not (STIFFNESS_RANGE[0] <= value <= STIFFNESS_RANGE[1]):
        raise SpecError(
            f"{where}: {value:g} is outside the range stiffkit computes with "
            f"[{STIFFNESS_RANGE[0]:g}, {STIFFNESS_RANGE[1]:g}] (compliances 1/k and their products "
            "must stay finite): use inf for a rigid joint"
            + (" and \"free\" for a passive one" if allow_free else "")
        )
    return value


def _positive_finite(value: Any, where: str, unit: str) -> float:
    """A positive finite number (a ``SpecError`` naming ``where`` and the unit otherwise)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not (math.isfinite(value) and value > 0):
        raise SpecError(f"{where}: {value!r} is not a positive finite number [{unit}]")
    return float(value)


def _vector3(value: Any, where: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SpecError(f"{where}: expected 3 numbers [x, y, z], got {value!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise SpecError(f"{where}: expected 3 finite numbers [x, y, z], got {value!r}")
    arr.setflags(write=False)
    return arr


def _check_keys(table: Any, valid: tuple[str, ...], where: str) -> dict:
    if not isinstance(table, dict):
        raise SpecError(f"{where}: expected a table, got {table!r}")
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise SpecError(f"{where}: unknown key(s) {unknown}; valid keys are {list(valid)}")
    return table


@dataclass(frozen=True)
class JointSpec:
    """Compliance of one joint.

    Attributes
    ----------
    name : str
        Joint name in the URDF.
    stiffness : float
        Spring about (revolute) or along (prismatic) the joint axis [N·m/rad or N/m];
        ``inf`` is rigid, 0 (``"free"`` in TOML) a passive joint (method ``msa`` only).
    tilt : float or None
        Bearing stiffness about the two axes normal to the joint axis [N·m/rad].
    radial : float or None
        Bearing stiffness normal to the axis [N/m].
    axial : float or None
        Bearing stiffness along the axis [N/m] (for a revolute joint).
    None means rigid in that direction.
    rotor_inertia : float or None
        Inertia of the motor's rotor about its own axis [kg·m²] (modal analysis only).
    gear_ratio : float or None
        Motor turns per joint turn (revolute) or motor radians per metre (prismatic) [-, rad/m];
        with ``rotor_inertia`` the reflected armature ``gear_ratio² · rotor_inertia`` [kg·m²
        or kg] (:mod:`stiffkit.modal` says where it enters). None means 1.
    """

    name: str
    stiffness: float
    tilt: float | None = None
    radial: float | None = None
    axial: float | None = None
    rotor_inertia: float | None = None
    gear_ratio: float | None = None

    def __post_init__(self) -> None:
        where = f"joints.{self.name}"
        object.__setattr__(self, "stiffness", parse_stiffness(self.stiffness, f"{where}.stiffness",
                                                              allow_free=True))
        for key in ("tilt", "radial", "axial"):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, parse_stiffness(value, f"{where}.{key}"))
        for key, unit in (("rotor_inertia", "kg·m²"), ("gear_ratio", "-")):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, _positive_finite(value, f"{where}.{key}", unit))
        if self.gear_ratio is not None and self.rotor_inertia is None:
            raise SpecError(f"{where}.gear_ratio: a gear ratio reflects a rotor inertia; give "
                            "rotor_inertia [kg·m²] too")

    @property
    def armature(self) -> float:
        """Reflected rotor inertia ``gear_ratio² · rotor_inertia`` [kg·m² or kg] (0 if none)."""
        if self.rotor_inertia is None:
            return 0.0
        n = 1.0 if self.gear_ratio is None else self.gear_ratio
        return n * n * self.rotor_inertia

    @classmethod
    def from_dict(cls, name: str, table: Any) -> JointSpec:
        table = _check_keys(table, _JOINT_KEYS, f"joints.{name}")
        if "stiffness" not in table:
            raise SpecError(
                f"joints.{name}: missing 'stiffness' (a positive number in N·m/rad or N/m, or inf)"
            )
        return cls(name, **table)

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in _JOINT_KEYS if getattr(self, k) is not None}
        if out["stiffness"] == 0.0:
            out["stiffness"] = "free"
        return out


@dataclass(frozen=True)
class LinkSpec:
    """Elastic beam model of one link.

    Attributes
    ----------
    name : str
        Link name in the URDF.
    material : Material
        Resolved material.
    section : Section or None
        Cross-section; None means the link is rigid.
    points : ndarray of shape (n, 3) or None
        Beam centre line as a polyline in the link frame [m]; None means the default axis (from
        the link's joint origin to its child joint origin, or to the tip frame).
    y_axis : ndarray of shape (3,) or None
        Direction of the section's local y axis in the link frame; None picks the link-frame
        axis most normal to the beam.
    shear : bool
        Add the Timoshenko shear term (for stubby links).
    matrix : LinkMatrix or None
        The link's 6x6 compliance from CAD/FEA instead of a section
        (:mod:`stiffkit.link_matrix`); excludes ``section``, ``points``, ``y_axis``, ``shear``.
    mesh : int
        Method ``msa``: frame elements per straight span of the beam (FEA-style meshing;
        ``mesh=`` of :func:`stiffkit.cartesian_stiffness` overrides it for every link).
    """

    name: str
    material: Material
    section: Section | None = None
    points: np.ndarray | None = None
    y_axis: np.ndarray | None = None
    shear: bool = False
    matrix: LinkMatrix | None = None
    mesh: int = 1

    def __post_init__(self) -> None:
        where = f"links.{self.name}"
        if not isinstance(self.material, Material):
            raise SpecError(f"{where}.material: expected a Material, got {self.material!r}")
        if self.section is not None and not isinstance(self.section, Section):
            raise SpecError(f"{where}.section: expected a Section, got {self.section!r}")
        if self.points is not None:
            try:
                pts = np.array(self.points, dtype=float)
            except (TypeError, ValueError):
                raise SpecError(f"{where}.points: expected a list of [x, y, z] in m") from None
            if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
                raise SpecError(
                    f"{where}.points: expected at least two points [[x, y, z], ...] in m, "
                    f"got shape {pts.shape}"
                )
            if not np.all(np.isfinite(pts)):
                raise SpecError(f"{where}.points: all coordinates must be finite")
            seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            if np.any(seg <= 1e-12):
                bad = int(np.argmax(seg <= 1e-12))
                raise SpecError(
                    f"{where}.points: points {bad} and {bad + 1} coincide; each beam segment "
                    "needs a positive length"
                )
            pts.setflags(write=False)
            object.__setattr__(self, "points", pts)
        if self.y_axis is not None:
            y = _vector3(self.y_axis, f"{where}.y_axis")
            if np.linalg.norm(y) < 1e-12:
                raise SpecError(f"{where}.y_axis: must not be the zero vector")
            object.__setattr__(self, "y_axis", y)
        if not isinstance(self.shear, bool):
            raise SpecError(f"{where}.shear: expected true or false, got {self.shear!r}")
        if self.matrix is not None:
            if not isinstance(self.matrix, LinkMatrix):
                raise SpecError(f"{where}.matrix: expected a LinkMatrix, got {self.matrix!r}")
            beam = [k for k in ("section", "points", "y_axis") if getattr(self, k) is not None]
            beam += ["shear"] if self.shear else []
            if beam:
                raise SpecError(f"{where}: give either a matrix (a 6x6 from CAD/FEA) or a beam "
                                f"({', '.join(beam)}), not both")
        if isinstance(self.mesh, bool) or not isinstance(self.mesh, int) or self.mesh < 1:
            raise SpecError(f"{where}.mesh: expected a positive integer (msa elements per beam "
                            f"span), got {self.mesh!r}")

    @property
    def rigid(self) -> bool:
        """True when the link has neither a section nor a matrix (no compliance)."""
        return self.section is None and self.matrix is None

    @classmethod
    def from_dict(cls, name: str, table: Any, materials: dict[str, Material]) -> LinkSpec:
        where = f"links.{name}"
        table = dict(_check_keys(table, _LINK_KEYS, where))
        mat_name = table.pop("material", "steel")
        if not isinstance(mat_name, str):
            raise SpecError(
                f"{where}.material: expected a material name (a string), got {mat_name!r}; "
                "defined materials are " + ", ".join(sorted(materials))
            )
        if mat_name not in materials:
            raise SpecError(
                f"{where}.material: unknown material {mat_name!r}; defined materials are "
                + ", ".join(sorted(materials))
            )
        if "matrix" in table:
            table["matrix"] = LinkMatrix.from_dict(name, table["matrix"])
        section = table.pop("section", None)
        if section is not None and not (isinstance(section, str) and section.lower() == "inf"):
            section = Section.from_dict(section, where=f"{where}.section")
        else:
            section = None
        return cls(name, materials[mat_name], section=section, **table)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"material": self.material.name}
        if self.section is not None:
            out["section"] = self.section.to_dict()
        if self.points is not None:
            out["points"] = self.points.tolist()
        if self.y_axis is not None:
            out["y_axis"] = self.y_axis.tolist()
        if self.shear:
            out["shear"] = True
        if self.matrix is not None:
            out["matrix"] = self.matrix.to_dict()
        if self.mesh != 1:
            out["mesh"] = self.mesh
        return out


@dataclass(frozen=True)
class Closure:
    """A loop closure between two frames that a URDF tree cannot express.

    Attributes
    ----------
    frame_a, frame_b : str
        Frame names; at the configuration used, their origins should coincide.
    type : str
        ``weld`` (all six DOFs coupled), ``revolute`` (free about ``axis``) or ``spherical``
        (free in rotation).
    axis : ndarray of shape (3,) or None
        Revolute axis expressed in ``frame_a`` [-], normalised; required for ``revolute``.
    """

    frame_a: str
    frame_b: str
    type: str
    axis: np.ndarray | None = None

    def __post_init__(self) -> None:
        where = f"closures[{self.frame_a}-{self.frame_b}]"
        for key in ("frame_a", "frame_b"):
            if not isinstance(getattr(self, key), str) or not getattr(self, key):
                raise SpecError(f"{where}.{key}: expected a frame name")
        if self.frame_a == self.frame_b:
            raise SpecError(f"{where}: frame_a and frame_b are the same frame; a closure joins "
                            "two different frames")
        if self.type not in CLOSURE_TYPES:
            raise SpecError(
                f"{where}.type: unknown closure type {self.type!r}; valid types are "
                + ", ".join(CLOSURE_TYPES)
            )
        if self.type == "revolute":
            if self.axis is None:
                raise SpecError(f"{where}: a revolute closure needs 'axis' = [x, y, z] in frame_a")
            axis = _vector3(self.axis, f"{where}.axis")
            n = float(np.linalg.norm(axis))
            if n < 1e-12:
                raise SpecError(f"{where}.axis: must not be the zero vector")
            axis = axis / n
            axis.setflags(write=False)
            object.__setattr__(self, "axis", axis)
        elif self.axis is not None:
            raise SpecError(f"{where}.axis: only a revolute closure takes an axis")

    @classmethod
    def from_dict(cls, table: Any, index: int) -> Closure:
        table = _check_keys(table, ("frame_a", "frame_b", "type", "axis"), f"closures[{index}]")
        missing = [k for k in ("frame_a", "frame_b", "type") if k not in table]
        if missing:
            raise SpecError(f"closures[{index}]: missing {missing}")
        return cls(**table)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"frame_a": self.frame_a, "frame_b": self.frame_b, "type": self.type}
        if self.axis is not None:
            out["axis"] = self.axis.tolist()
        return out


@dataclass(frozen=True)
class DampingSpec:
    """Damping for modal analysis: modal ratios, or Rayleigh ``C = α M + β K``.

    Attributes
    ----------
    ratio : float, tuple of float or None
        Modal damping ratio(s) ζ in (0, 1) [-]: one for every mode, or one per mode from the
        lowest (modes past the end of the list take its last value).
    alpha : float or None
        Rayleigh mass coefficient α ≥ 0 [1/s].
    beta : float or None
        Rayleigh stiffness coefficient β ≥ 0 [s]; with Rayleigh damping
        ``ζ_r = α / (2 ω_r) + β ω_r / 2``.
    Give ``ratio`` or ``alpha``/``beta``, not both.
    """

    ratio: float | tuple[float, ...] | None = None
    alpha: float | None = None
    beta: float | None = None
    where: str = field(default="damping", compare=False, repr=False)

    def __post_init__(self) -> None:
        w = self.where
        rayleigh = self.alpha is not None or self.beta is not None
        if (self.ratio is None) == (not rayleigh):
            raise SpecError(f"{w}: give either ratio = ζ (or [ζ1, ζ2, ...]) or Rayleigh "
                            "alpha [1/s] and/or beta [s], not both and not neither")
        if self.ratio is not None:
            values = self.ratio if isinstance(self.ratio, (list, tuple, np.ndarray)) \
                else [self.ratio]
            out = []
            for k, z in enumerate(values):
                name = f"{w}.ratio" + (f"[{k}]" if len(values) > 1 else "")
                if isinstance(z, bool) or not isinstance(z, (int, float, np.floating)) \
                        or not (math.isfinite(z) and 0.0 < z < 1.0):
                    raise SpecError(f"{name}: {z!r} is not a damping ratio in (0, 1); give a "
                                    "fraction of critical damping (0.05 for 5 %)")
                out.append(float(z))
            if not out:
                raise SpecError(f"{w}.ratio: the list of damping ratios is empty")
            object.__setattr__(self, "ratio", out[0] if len(out) == 1 and not isinstance(
                self.ratio, (list, tuple, np.ndarray)) else tuple(out))
        for key, unit in (("alpha", "1/s"), ("beta", "s")):
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
                    or not (math.isfinite(value) and value >= 0.0):
                raise SpecError(f"{w}.{key}: {value!r} is not a non-negative finite number "
                                f"[{unit}]")
            object.__setattr__(self, key, float(value))
        if rayleigh and not ((self.alpha or 0.0) > 0.0 or (self.beta or 0.0) > 0.0):
            raise SpecError(f"{w}: Rayleigh damping with alpha = beta = 0 is no damping; give "
                            "a positive alpha [1/s] or beta [s]")

    @classmethod
    def from_dict(cls, table: Any, where: str = "damping") -> DampingSpec:
        table = _check_keys(table, _DAMPING_KEYS, where)
        return cls(**table, where=where)

    def to_dict(self) -> dict:
        if self.ratio is not None:
            return {"ratio": list(self.ratio) if isinstance(self.ratio, tuple) else self.ratio}
        return {k: getattr(self, k) for k in ("alpha", "beta") if getattr(self, k) is not None}


@dataclass(frozen=True)
class StiffnessSpec:
    """A whole stiffness spec.

    Attributes
    ----------
    joints : dict of str to JointSpec
    links : dict of str to LinkSpec
    materials : dict of str to Material
        The built-ins plus the spec's own.
    tip : str or None
        Default result frame.
    closures : tuple of Closure
    source : str or None
        Where the spec was read from (a path), for messages and result attributes.
    uncertainty : SpecUncertainty or None
        Covariance of the compliance parameters (``[uncertainty]`` and per-value ``*_std``
        keys, :mod:`stiffkit.uncertainty.spec_section`); None when the spec gives none.
    damping : DampingSpec or None
        Damping for modal analysis (``[damping]``).
    """

    joints: dict[str, JointSpec] = field(default_factory=dict)
    links: dict[str, LinkSpec] = field(default_factory=dict)
    materials: dict[str, Material] = field(default_factory=lambda: dict(BUILTIN_MATERIALS))
    tip: str | None = None
    closures: tuple[Closure, ...] = ()
    source: str | None = None
    uncertainty: SpecUncertainty | None = None
    damping: DampingSpec | None = None

    def __post_init__(self) -> None:
        for name, j in self.joints.items():
            if not isinstance(j, JointSpec) or j.name != name:
                raise SpecError(f"joints.{name}: expected a JointSpec named {name!r}")
        for name, link in self.links.items():
            if not isinstance(link, LinkSpec) or link.name != name:
                raise SpecError(f"links.{name}: expected a LinkSpec named {name!r}")
        if self.tip is not None and not isinstance(self.tip, str):
            raise SpecError(f"tip.frame: expected a frame name, got {self.tip!r}")
        object.__setattr__(self, "closures", tuple(self.closures))
        if self.uncertainty is not None:
            from .uncertainty.spec_section import SpecUncertainty

            if not isinstance(self.uncertainty, SpecUncertainty):
                raise SpecError(f"uncertainty: expected a SpecUncertainty, got "
                                f"{self.uncertainty!r}")
            self.uncertainty.check_against(self.joints, self.links)
        if self.damping is not None and not isinstance(self.damping, DampingSpec):
            raise SpecError(f"damping: expected a DampingSpec, got {self.damping!r}")

    @classmethod
    def from_dict(cls, data: dict, source: str | None = None) -> StiffnessSpec:
        """Build from a parsed TOML document."""
        from .uncertainty.spec_section import (
            SpecUncertainty,
            split_value_std,
            value_std_uncertainty,
        )

        data = _check_keys(data, _TOP_KEYS, "spec")
        materials = dict(BUILTIN_MATERIALS)
        materials_t = data.get("materials", {})
        if not isinstance(materials_t, dict):
            raise SpecError("materials: expected tables [materials.<name>]")
        for name, table in materials_t.items():
            table = _check_keys(table, ("E", "G", "density"), f"materials.{name}")
            missing = [k for k in ("E", "G", "density") if k not in table]
            if missing:
                raise SpecError(f"materials.{name}: missing {missing} (SI: Pa, Pa, kg/m³)")
            materials[name] = Material(name, **table)
        joints_t = data.get("joints", {})
        if not isinstance(joints_t, dict):
            raise SpecError("joints: expected tables [joints.<joint name>]")
        links_t = data.get("links", {})
        if not isinstance(links_t, dict):
            raise SpecError("links: expected tables [links.<link name>]")
        joints_t, links_t, per_value = split_value_std(joints_t, links_t)
        joints = {name: JointSpec.from_dict(name, t) for name, t in joints_t.items()}
        links = {name: LinkSpec.from_dict(name, t, materials) for name, t in links_t.items()}
        tip = None
        if "tip" in data:
            tip_t = _check_keys(data["tip"], ("frame",), "tip")
            if "frame" not in tip_t:
                raise SpecError("tip: missing 'frame' (a frame name)")
            tip = tip_t["frame"]
        closures_t = data.get("closures", [])
        if not isinstance(closures_t, list):
            raise SpecError("closures: expected an array of tables [[closures]]")
        closures = tuple(Closure.from_dict(t, i) for i, t in enumerate(closures_t))
        uncertainty = value_std_uncertainty(per_value, joints)
        if "uncertainty" in data:
            uncertainty = SpecUncertainty.from_section(data["uncertainty"]).merged(uncertainty)
        damping = DampingSpec.from_dict(data["damping"]) if "damping" in data else None
        return cls(joints, links, materials, tip, closures, source, uncertainty, damping)

    @classmethod
    def from_toml(cls, text: str, source: str | None = None) -> StiffnessSpec:
        """Parse TOML text."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            where = source or "spec"
            raise SpecError(f"{where}: not valid TOML ({exc})") from None
        return cls.from_dict(data, source)


def load_spec(path: str | Path) -> StiffnessSpec:
    """Read a stiffness spec from a TOML file.

    Raises :class:`SpecError` when the file does not exist, is not TOML or holds an invalid value.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise SpecError(f"a stiffness spec path must be a str or path-like, got "
                        f"{type(path).__name__}")
    p = Path(path)
    try:
        found = p.is_file()
    except (OSError, ValueError):  # a name the OS cannot take (too long, NUL byte)
        found = False
    if not found:
        shown = str(p) if len(str(p)) < 200 else str(p)[:200] + "…"
        raise SpecError(f"stiffness spec not found: {shown!r}")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read stiffness spec {str(p)!r}: {exc}") from None
    return StiffnessSpec.from_toml(text, source=str(p))
