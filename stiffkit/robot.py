"""A robot: Pinocchio's kinematic model, its URDF, and its stiffness spec resolved to indices.

:func:`load_robot` is the entry point. Pinocchio builds the kinematic model from the URDF text
(meshes are not needed for numbers); yourdfpy parses the same text for link geometry and mesh
paths used in drawing. Fixed joints become frames; floating and planar joints (a floating root)
are locked at their neutral configuration; continuous joints have ``nq = 2``, ``nv = 1``;
mimic joints follow their leader and take no coordinate of their own.
"""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import FrameNotFound, JointNotFound, LinkNotFound, SpecError, UrdfError
from .sources import UrdfSource, bundled_dir, resolve_source
from .spec import StiffnessSpec, load_spec

__all__ = ["Robot", "Joint", "load_robot"]

_LOCKED_TYPES = ("FreeFlyer", "Planar", "Spherical")


@dataclass(frozen=True)
class Joint:
    """A movable joint of the model (one velocity coordinate).

    Attributes
    ----------
    name : str
    id : int
        Pinocchio joint index.
    idx_q, idx_v : int
        Index of its coordinate in ``q`` and in joint-space (``nv``) vectors.
    kind : str
        ``revolute``, ``continuous`` or ``prismatic``.
    axis : ndarray of shape (3,)
        Joint axis in the joint frame [-].
    lower, upper : float
        Position limits [rad or m] (±inf for continuous joints).
    stiffness_unit : str
        ``N·m/rad`` or ``N/m``.
    """

    name: str
    id: int
    idx_q: int
    idx_v: int
    kind: str
    axis: np.ndarray
    lower: float
    upper: float

    @property
    def stiffness_unit(self) -> str:
        return "N/m" if self.kind == "prismatic" else "N·m/rad"

    @property
    def position_unit(self) -> str:
        return "m" if self.kind == "prismatic" else "rad"


def _joint_kind_and_axis(jmodel) -> tuple[str, np.ndarray]:
    short = jmodel.shortname()
    axes = {"X": [1.0, 0, 0], "Y": [0, 1.0, 0], "Z": [0, 0, 1.0]}
    if short.startswith("JointModelRUB"):
        kind, tail = "continuous", short[len("JointModelRUB"):]
    elif short.startswith("JointModelR"):
        kind, tail = "revolute", short[len("JointModelR"):]
    elif short.startswith("JointModelP"):
        kind, tail = "prismatic", short[len("JointModelP"):]
    else:  # pragma: no cover - URDF yields only these
        raise UrdfError(f"unsupported joint model {short}")
    if tail in axes:
        axis = np.array(axes[tail])
    else:  # unaligned: JointModelRevoluteUnaligned etc.
        axis = np.array(jmodel.extract().axis, dtype=float).reshape(3)
    axis.setflags(write=False)
    return kind, axis


@dataclass(frozen=True, eq=False)
class Robot:
    """A loaded robot. Build it with :func:`load_robot`; do not mutate ``model``.

    Attributes
    ----------
    name : str
        Robot name.
    model : pinocchio.Model
        The kinematic model (fixed base).
    source : UrdfSource
        Where the URDF came from.
    spec : StiffnessSpec or None
        The stiffness spec, or None when the robot has none yet (``stiffkit spec ROBOT`` writes
        a template).
    joints : tuple of Joint
        The movable joints in joint-space order (``joints[i].idx_v == i``).
    tip_frame : str
        Default result frame: the spec's ``[tip] frame``, else the model's last frame.
    locked_joints : tuple of str
        Floating/planar joints of the URDF locked at their neutral configuration.
    mimic_joints : dict of str to str
        Mimic joint name → the joint it follows.
    missing_meshes : tuple of str
        Mesh files the URDF names that could not be found (drawing falls back to simple shapes).
    """

    name: str
    model: Any
    source: UrdfSource
    spec: StiffnessSpec | None
    joints: tuple[Joint, ...]
    tip_frame: str
    locked_joints: tuple[str, ...] = ()
    mimic_joints: dict = field(default_factory=dict)
    missing_meshes: tuple[str, ...] = ()
    length_scale: float = 1.0

    # ----------------------------------------------------------------- names
    @property
    def nq(self) -> int:
        """Size of a configuration vector."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Size of joint-space vectors (velocities, torques, joint deflections)."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Movable joint names in joint-space order."""
        return tuple(j.name for j in self.joints)

    @property
    def frame_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames)

    @property
    def link_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames if f.type == pin.FrameType.BODY)

    def frame_id(self, frame: str) -> int:
        """Pinocchio index of ``frame``; :class:`FrameNotFound` lists the valid names."""
        if not isinstance(frame, str) or not self.model.existFrame(frame):
            raise FrameNotFound(
                f"frame {frame!r} does not exist in robot {self.name!r}. Available frames: "
                + ", ".join(self.frame_names[1:])
            )
        return int(self.model.getFrameId(frame))

    def joint(self, name: str) -> Joint:
        """The movable joint ``name``; :class:`JointNotFound` lists the valid names."""
        for j in self.joints:
            if j.name == name:
                return j
        raise JointNotFound(
            f"joint {name!r} is not a movable joint of robot {self.name!r}. Movable joints: "
            + ", ".join(self.joint_names)
        )

    def link_frame_id(self, link: str) -> int:
        """Frame index of ``link``; :class:`LinkNotFound` lists the valid link names."""
        if link not in self.link_names:
            raise LinkNotFound(
                f"link {link!r} does not exist in robot {self.name!r}. Links: "
                + ", ".join(self.link_names)
            )
        return int(self.model.getFrameId(link, pin.FrameType.BODY))

    # ----------------------------------------------------------------- spec
    @property
    def joint_stiffness(self) -> np.ndarray:
        """Axis stiffness of every movable joint [N·m/rad or N/m], shape (nv,).

        ``inf`` is rigid; ``nan`` marks a joint the spec does not give.
        """
        k = np.full(self.nv, np.nan)
        if self.spec is not None:
            for name, js in self.spec.joints.items():
                k[self.joint(name).idx_v] = js.stiffness
        k.setflags(write=False)
        return k

    def with_spec(self, spec: StiffnessSpec | str | Path | None) -> Robot:
        """A copy of this robot with another spec (checked against the model)."""
        if isinstance(spec, (str, Path)):
            spec = load_spec(spec)
        return _assemble(self.source, self.model, spec, self.locked_joints, self.mimic_joints,
                         self.missing_meshes)

    @property
    def urdf(self):
        """The URDF parsed by yourdfpy (link geometry, mesh paths), parsed on first use."""
        return _parse_yourdfpy(self.source)

    def __repr__(self) -> str:
        spec = self.spec.source if self.spec and self.spec.source else (
            "in memory" if self.spec else "none")
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, tip={self.tip_frame!r}, "
            f"spec={spec})"
        )


def _parse_yourdfpy(source: UrdfSource):
    import yourdfpy

    handler = _mesh_handler(source)
    try:
        return yourdfpy.URDF.load(
            io.StringIO(source.xml) if source.path is None else str(source.path),
            load_meshes=False,
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            filename_handler=handler,
        )
    except Exception as exc:  # yourdfpy raises many types on bad input
        raise UrdfError(f"yourdfpy could not parse the URDF of {source.name!r}: {exc}") from None


def _mesh_handler(source: UrdfSource):
    def handler(fname: str) -> str:
        return str(resolve_mesh(fname, source) or fname)

    return handler


def resolve_mesh(uri: str, source: UrdfSource) -> Path | None:
    """The file a URDF mesh URI points to, or None when it cannot be found."""
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        for d in source.package_dirs:
            for cand in (d / rest, d / rest.split("/", 1)[-1]):
                if cand.is_file():
                    return cand
        return None
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(uri)
    if not p.is_absolute() and source.path is not None:
        p = source.path.parent / p
    return p if p.is_file() else None


def _mesh_uris(xml: str) -> list[str]:
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    return sorted({m.get("filename", "") for m in root.iter("mesh") if m.get("filename")})


def _sidecar(source: UrdfSource) -> Path | None:
    if source.path is not None:
        side = source.path.with_name(source.path.stem + ".stiffness.toml")
        if side.is_file():
            return side
    if source.lookup_name is not None:
        bundled = bundled_dir() / f"{source.lookup_name}.stiffness.toml"
        if bundled.is_file():
            return bundled
    return None


def load_robot(source, spec=None, *, package_dirs=None) -> Robot:
    """Load a robot from a URDF and attach its stiffness spec.

    Parameters
    ----------
    source : str or path-like
        A path to a ``.urdf`` file, URDF XML text, a bundled model name (see
        :func:`stiffkit.bundled_models`, e.g. ``"planar_2r"``) or an example-robot-data name
        (``"ur5"``, ``"ur10"``, ``"panda"``, ``"kinova"``, ...).
    spec : StiffnessSpec, str, path-like or None
        The stiffness spec (an object or a TOML path). When None, a sidecar
        ``<urdf stem>.stiffness.toml`` next to the URDF is used if present (and, for bundled and
        example-robot-data names, the spec bundled with stiffkit); otherwise the robot has no
        spec and stiffness computations say how to write one.
    package_dirs : list of path-like, optional
        Extra directories searched for ``package://`` mesh URIs (only drawing needs meshes).

    Returns
    -------
    Robot

    Raises
    ------
    RobotSourceError, UrdfError, SpecError, NameNotFound
        With a one-line message naming what is wrong and what would be valid.

    Examples
    --------
    >>> robot = load_robot("planar_2r")
    >>> robot.joint_names
    ('joint1', 'joint2')
    """
    src = resolve_source(source, package_dirs)
    try:
        model = pin.buildModelFromXML(src.xml, mimic=True)
    except (RuntimeError, ValueError) as exc:
        raise UrdfError(f"Pinocchio could not build a model from {src.name!r}: {exc}") from None
    model, locked = _lock_floating(model)
    mimic = _mimic_map(src.xml)
    missing = tuple(u for u in _mesh_uris(src.xml) if resolve_mesh(u, src) is None)
    if spec is None:
        side = _sidecar(src)
        spec = load_spec(side) if side is not None else None
    elif isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    elif not isinstance(spec, StiffnessSpec):
        raise SpecError(
            f"spec must be a StiffnessSpec, a TOML path or None, got {type(spec).__name__}"
        )
    return _assemble(src, model, spec, locked, mimic, missing)


def _lock_floating(model):
    locked_ids = [
        i for i in range(1, model.njoints)
        if any(t in model.joints[i].shortname() for t in _LOCKED_TYPES)
    ]
    if not locked_ids:
        return model, ()
    names = tuple(model.names[i] for i in locked_ids)
    reduced = pin.buildReducedModel(model, locked_ids, pin.neutral(model))
    return reduced, names


def _mimic_map(xml: str) -> dict:
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    out = {}
    for joint in root.findall("joint"):
        m = joint.find("mimic")
        if m is not None and m.get("joint"):
            out[joint.get("name")] = m.get("joint")
    return out


def _length_scale(model) -> float:
    """A characteristic length of the robot [m]: the sum of joint and frame offsets."""
    total = sum(float(np.linalg.norm(p.translation)) for p in model.jointPlacements)
    total += max((float(np.linalg.norm(f.placement.translation)) for f in model.frames),
                 default=0.0)
    return max(total, 1e-3)


def _assemble(src, model, spec, locked, mimic, missing) -> Robot:
    joints = []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        if jm.nv == 0:  # mimic joints have no coordinate of their own
            continue
        kind, axis = _joint_kind_and_axis(jm)
        if kind == "continuous":
            lower, upper = -math.inf, math.inf
        else:
            lower = float(model.lowerPositionLimit[jm.idx_q])
            upper = float(model.upperPositionLimit[jm.idx_q])
        joints.append(Joint(model.names[i], i, jm.idx_q, jm.idx_v, kind, axis, lower, upper))
    joints.sort(key=lambda j: j.idx_v)
    name = src.name
    frames = [f.name for f in model.frames]
    tip = frames[-1]
    robot = Robot(name, model, src, spec, tuple(joints), tip, tuple(locked), dict(mimic),
                  tuple(missing), _length_scale(model))
    if spec is not None:
        _check_spec_names(robot, spec)
        if spec.tip is not None:
            robot.frame_id(spec.tip)
            object.__setattr__(robot, "tip_frame", spec.tip)
    return robot


def _check_spec_names(robot: Robot, spec: StiffnessSpec) -> None:
    where = f" (spec {spec.source})" if spec.source else ""
    movable = set(robot.joint_names)
    all_joints = set(robot.model.names[1:]) | set(robot.mimic_joints)
    for name in spec.joints:
        if name in movable:
            continue
        if name in robot.mimic_joints:
            raise SpecError(
                f"joints.{name}{where}: {name!r} mimics {robot.mimic_joints[name]!r} and has no "
                "coordinate of its own; give the stiffness on the joint it follows"
            )
        if name in robot.locked_joints:
            raise SpecError(
                f"joints.{name}{where}: {name!r} is a floating root, locked by stiffkit"
            )
        if name in all_joints or robot.model.existFrame(name, pin.FrameType.FIXED_JOINT):
            raise SpecError(f"joints.{name}{where}: {name!r} is a fixed joint; it has no spring")
        raise JointNotFound(
            f"joints.{name}{where}: joint {name!r} does not exist in robot {robot.name!r}. "
            "Movable joints: " + ", ".join(robot.joint_names)
        )
    for name in spec.links:
        robot.link_frame_id(name)
    from .link_matrix import check as check_link_matrices

    check_link_matrices(robot)
    for closure in spec.closures:
        robot.frame_id(closure.frame_a)
        robot.frame_id(closure.frame_b)


def warn_missing_meshes(robot: Robot) -> None:
    """Warn (drawing only) about mesh files that could not be found."""
    if robot.missing_meshes:
        warnings.warn(
            f"{len(robot.missing_meshes)} mesh file(s) of {robot.name!r} not found (e.g. "
            f"{robot.missing_meshes[0]!r}); drawing simple shapes instead. Pass package_dirs= "
            "to load_robot to point package:// URIs at their packages.",
            stacklevel=2,
        )
