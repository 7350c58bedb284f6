"""A robot: Pinocchio's kinematic model, its URDF (or MJCF), and its stiffness spec resolved to
indices.

:func:`load_robot` is the entry point. Pinocchio builds the kinematic model from the URDF or
MJCF text (meshes are not needed for numbers; :mod:`stiffkit.model_builder`); yourdfpy parses
the same URDF for link geometry and mesh paths used in drawing. Fixed joints become frames;
floating, planar and ball joints are locked at their neutral configuration; continuous joints
have ``nq = 2``, ``nv = 1``; mimic joints follow their leader and take no coordinate of their
own; an MJCF body with several joints becomes a chain of 1-DoF joints.

The default result frame (:attr:`Robot.tip_frame`) is the spec's ``[tip] frame``; without one,
the model's last frame when a joint moves it (for an arm, its tool), else the end of the longest
movable chain (most joints between it and the base). A result frame that no joint moves is
refused (:class:`~stiffkit.errors.FrameNotMoved`), never answered with an all-zero compliance.
"""

from __future__ import annotations

import dataclasses
import io
import math
import os
import warnings
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import (
    FrameNotFound,
    FrameNotMoved,
    JointNotFound,
    LinkNotFound,
    ModelWarning,
    NoMovableJoints,
    SpecError,
    UrdfError,
)
from .model_builder import build_model
from .model_checks import check_mjcf_semantics, check_urdf_semantics
from .sources import UrdfSource, bundled_dir, resolve_source
from .spec import StiffnessSpec, load_spec

__all__ = ["Robot", "Joint", "load_robot"]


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


def _joint_kind_and_axis(jmodel, name: str) -> tuple[str, np.ndarray]:
    """Kind and axis of a 1-DoF joint, the axis read from its motion subspace ``S`` (the same
    for aligned, unaligned, bounded and unbounded joints)."""
    short = jmodel.shortname()
    if short.startswith(("JointModelRUB", "JointModelRevoluteUnbounded")):
        kind = "continuous"
    elif short.startswith(("JointModelR", "JointModelRevolute")):
        kind = "revolute"
    elif short.startswith(("JointModelP", "JointModelPrismatic")):
        kind = "prismatic"
    else:
        raise UrdfError(
            f"joint {name!r} is a {short.removeprefix('JointModel')} joint; stiffkit models "
            "revolute, continuous and prismatic joints (and locks floating, planar and ball ones)"
        )
    data = jmodel.createData()
    q0 = np.zeros(jmodel.nq)
    if kind == "continuous":
        q0[0] = 1.0
    jmodel.calc(data, q0)
    S = np.array(data.S, dtype=float).reshape(6)
    axis = S[3:] if kind != "prismatic" else S[:3]
    n = float(np.linalg.norm(axis))
    if n < 1e-12:
        raise UrdfError(f"joint {name!r} has a zero axis: a joint axis needs a direction")
    axis = axis / n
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
        Where the URDF (or MJCF) came from.
    spec : StiffnessSpec or None
        The stiffness spec, or None when the robot has none yet (``stiffkit spec ROBOT`` writes
        a template).
    joints : tuple of Joint
        The movable joints in joint-space order (``joints[i].idx_v == i``).
    tip_frame : str
        Default result frame (module docstring; ``tip_reason`` says which rule chose it).
    locked_joints : tuple of str
        Floating, planar and ball joints locked at their neutral configuration.
    mimic_joints : dict of str to str
        Mimic joint name → the joint it follows.
    missing_meshes : tuple of str
        Mesh files the URDF names that could not be found (drawing falls back to simple shapes).
    length_scale : float
        A characteristic length [m] (sum of joint offsets), for rank tolerances.
    plain_model : pinocchio.Model
        ``model`` with its mimic joints left independent (same joints, names and order).
    tip_reason : str
        Why ``tip_frame`` is the default (shown by ``stiffkit info``).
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
    plain_model: Any = field(default=None, repr=False)
    tip_reason: str = ""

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

    @cached_property
    def frame_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames)

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames if f.type == pin.FrameType.BODY)

    @cached_property
    def _frame_ids(self) -> dict[str, int]:
        """Name → the first frame of that name (``model.getFrameId``'s answer), in O(1)."""
        out: dict[str, int] = {}
        for i, name in enumerate(self.frame_names):
            out.setdefault(name, i)
        return out

    @cached_property
    def _link_ids(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for i, f in enumerate(self.model.frames):
            if f.type == pin.FrameType.BODY:
                out.setdefault(f.name, i)
        return out

    @cached_property
    def child_joints(self) -> tuple[tuple[int, ...], ...]:
        """``child_joints[j]``: the joints whose parent is joint ``j``."""
        kids: list[list[int]] = [[] for _ in range(self.model.njoints)]
        for i in range(1, self.model.njoints):
            kids[self.model.parents[i]].append(i)
        return tuple(tuple(k) for k in kids)

    @cached_property
    def primary_link_frames(self) -> tuple[int, ...]:
        """``primary_link_frames[j]``: frame index of the link joint ``j`` moves (its first
        BODY frame), -1 where there is none."""
        out = [-1] * self.model.njoints
        for fid, f in enumerate(self.model.frames):
            if f.type == pin.FrameType.BODY and out[f.parentJoint] < 0:
                out[f.parentJoint] = fid
        return tuple(out)

    def frame_id(self, frame: str) -> int:
        """Pinocchio index of ``frame``; :class:`FrameNotFound` lists the valid names."""
        fid = self._frame_ids.get(frame) if isinstance(frame, str) else None
        if fid is None:
            raise FrameNotFound(
                f"frame {frame!r} does not exist in robot {self.name!r}. Available frames: "
                + _listing(self.frame_names[1:])
            )
        return fid

    def joint(self, name: str) -> Joint:
        """The movable joint ``name``; :class:`JointNotFound` lists the valid names."""
        for j in self.joints:
            if j.name == name:
                return j
        raise JointNotFound(
            f"joint {name!r} is not a movable joint of robot {self.name!r}. Movable joints: "
            + _listing(self.joint_names)
        )

    def has_link(self, link: str) -> bool:
        """Whether ``link`` is a link (BODY frame) of the model."""
        return link in self._link_ids

    def link_frame_id(self, link: str) -> int:
        """Frame index of ``link``; :class:`LinkNotFound` lists the valid link names."""
        fid = self._link_ids.get(link) if isinstance(link, str) else None
        if fid is None:
            raise LinkNotFound(
                f"link {link!r} does not exist in robot {self.name!r}. Links: "
                + _listing(self.link_names)
            )
        return fid

    # ----------------------------------------------------------------- result frames
    def chain_length(self, frame: str) -> int:
        """Number of joints between the base and ``frame`` (mimic joints included)."""
        jid = int(self.model.frames[self.frame_id(frame)].parentJoint)
        return len(self.model.supports[jid]) - 1 if jid else 0

    @cached_property
    def end_frames(self) -> tuple[str, ...]:
        """Frames at the ends of the movable chains (no other frame hangs on them), longest
        chain first: the candidates for a result frame."""
        model = self.model
        parents = {f.parentFrame for f in model.frames[1:]}
        ends = [k for k in range(1, model.nframes)
                if k not in parents and model.frames[k].parentJoint != 0]
        depth = [len(model.supports[model.frames[k].parentJoint]) - 1 for k in ends]
        order = sorted(range(len(ends)), key=lambda i: (-depth[i], ends[i]))
        return tuple(dict.fromkeys(model.frames[ends[i]].name for i in order))

    def result_frame(self, frame: str | None = None, *, method: str | None = None) -> str:
        """The result frame: ``frame``, or :attr:`tip_frame` when None, checked.

        Raises :class:`FrameNotFound` for an unknown name, :class:`NoMovableJoints` when the
        robot has no movable joint, and :class:`FrameNotMoved` when no joint moves the frame
        (its compliance would be all zero) unless method ``vjm``/``msa`` can still bend it
        through a beam of the spec on the base.
        """
        name = self.tip_frame if frame is None else frame
        fid = self.frame_id(name)
        if self.nv == 0:
            raise NoMovableJoints(
                f"robot {self.name!r} has no movable joints (every joint is fixed"
                + (f", and {', '.join(self.locked_joints)} locked" if self.locked_joints else "")
                + "): nothing deflects at a joint, so there is no compliance to compute"
            )
        if self.model.frames[fid].parentJoint == 0 and not self._base_beam(method):
            raise FrameNotMoved(
                f"frame {name!r} of robot {self.name!r} is fixed to the base: no joint moves it, "
                "so its compliance is zero. Frames joints move (longest chains first): "
                + _listing(self.end_frames, 12)
            )
        return name

    def _base_beam(self, method: str | None) -> bool:
        if method in (None, "joints") or self.spec is None:
            return False
        return any(ls.section is not None and self.model.frames[self.link_frame_id(n)].parentJoint
                   == 0 for n, ls in self.spec.links.items())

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
        tip, reason = _default_tip(self.model)
        robot = dataclasses.replace(self, spec=None, tip_frame=tip, tip_reason=reason)
        return _attach_spec(robot, _as_spec(spec))

    @property
    def spec_hint(self) -> str:
        """How to write a spec that :func:`load_robot` finds: the command and file name."""
        src = self.source
        target = src.lookup_name or (str(src.path) if src.path else None)
        side = src.sidecar
        if side is not None and src.kind == "file":
            out, how = str(side), "it is then found next to the model (or pass it with --spec)"
        else:
            out, how = f"{src.lookup_name or self.name}.stiffness.toml", "pass it with --spec"
        cmd = f"stiffkit spec {target} -o {out}" if target else f"stiffkit spec ROBOT -o {out}"
        return f"`{cmd}`, fill in the values; {how} (spec= in Python)"

    @property
    def urdf(self):
        """The URDF parsed by yourdfpy (link geometry, mesh paths), parsed on first use."""
        if self.source.format != "urdf":
            raise UrdfError(f"robot {self.name!r} is an MJCF model: yourdfpy reads URDF only "
                            "(drawing shows simple shapes for MJCF models)")
        return _parse_yourdfpy(self.source)

    def __repr__(self) -> str:
        spec = self.spec.source if self.spec and self.spec.source else (
            "in memory" if self.spec else "none")
        return (
            f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, tip={self.tip_frame!r}, "
            f"spec={spec})"
        )


def _listing(names, limit: int = 40) -> str:
    names = list(names)
    shown = ", ".join(names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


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


def _mesh_uris(root) -> list[str]:
    return sorted({m.get("filename", "") for m in root.iter("mesh") if m.get("filename")})


def _sidecar(source: UrdfSource) -> Path | None:
    side = source.sidecar
    if side is not None and side.is_file():
        return side
    if source.lookup_name is not None:
        bundled = bundled_dir() / f"{source.lookup_name}.stiffness.toml"
        if bundled.is_file():
            return bundled
    return None


def _as_spec(spec) -> StiffnessSpec | None:
    if spec is None or isinstance(spec, StiffnessSpec):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load_spec(spec)
    raise SpecError(
        f"spec must be a StiffnessSpec, a TOML path or None, got {type(spec).__name__}"
    )


def load_robot(source, spec=None, *, package_dirs=None) -> Robot:
    """Load a robot from a URDF (or MJCF) and attach its stiffness spec.

    Parameters
    ----------
    source : str or path-like
        A path to a ``.urdf`` file or a MuJoCo ``.xml`` (MJCF) file, URDF or MJCF text, a
        bundled model name (see :func:`stiffkit.bundled_models`, e.g. ``"planar_2r"``) or an
        example-robot-data name (``"ur5"``, ``"ur10"``, ``"panda"``, ``"kinova"``, ...).
    spec : StiffnessSpec, str, path-like or None
        The stiffness spec (an object or a TOML path). When None, a sidecar
        ``<file stem>.stiffness.toml`` next to the URDF/MJCF file is used if present (and, for
        bundled and example-robot-data names, the spec bundled with stiffkit); otherwise the
        robot has no spec and stiffness computations say how to write one.
    package_dirs : list of path-like, optional
        Extra directories searched for ``package://`` mesh URIs (only drawing needs meshes).

    Returns
    -------
    Robot

    Raises
    ------
    RobotSourceError, UrdfError, SpecError, NameNotFound
        With a one-line message naming what is wrong and what would be valid
        (:class:`~stiffkit.errors.ModelTooLarge` beyond :data:`stiffkit.sources.MAX_LINKS`
        links or :data:`stiffkit.sources.MAX_MOVABLE_JOINTS` movable joints).

    Warns
    -----
    ModelWarning
        When the model loads with a caveat (a parser message, a mimic joint loaded as an
        independent joint, a ball joint locked).

    Examples
    --------
    >>> robot = load_robot("planar_2r")
    >>> robot.joint_names
    ('joint1', 'joint2')
    """
    src = resolve_source(source, package_dirs)
    where = str(src.path) if src.path is not None else f"robot {src.name!r}"
    inverted: tuple[str, ...] = ()
    if src.format == "mjcf":
        check_mjcf_semantics(src.root, where)
    else:
        inverted = check_urdf_semantics(src.root, where)
    built = build_model(src)
    notes = list(built.notes)
    if inverted:
        notes.append(f"joint(s) {', '.join(inverted)} have a lower limit above the upper one; "
                     "read as no limits (Bullet's convention)")
    for note in notes:
        warnings.warn(f"{where}: {note}", ModelWarning, stacklevel=2)
    missing = ()
    if src.format == "urdf":
        missing = tuple(u for u in _mesh_uris(src.root) if resolve_mesh(u, src) is None)
    spec = _as_spec(spec)
    if spec is None:
        side = _sidecar(src)
        spec = load_spec(side) if side is not None else None
    return _assemble(src, built.model, spec, built.locked, built.mimic, missing,
                     built.plain_model, set(inverted))


def _length_scale(model) -> float:
    """A characteristic length of the robot [m]: the sum of joint and frame offsets."""
    total = sum(float(np.linalg.norm(p.translation)) for p in model.jointPlacements)
    total += max((float(np.linalg.norm(f.placement.translation)) for f in model.frames),
                 default=0.0)
    return max(total, 1e-3)


def _default_tip(model) -> tuple[str, str]:
    """The default result frame and why (module docstring)."""
    frames = model.frames
    last = frames[len(frames) - 1]
    if last.parentJoint != 0:
        n = len(model.supports[last.parentJoint]) - 1
        return last.name, f"the model's last frame, moved by {n} joint(s)"
    if model.nv == 0:
        return last.name, "the model's last frame; no joint moves any frame"
    best, depth = 0, 0
    for k in range(1, len(frames)):
        d = len(model.supports[frames[k].parentJoint]) - 1 if frames[k].parentJoint else 0
        if d >= depth:
            best, depth = k, d
    return frames[best].name, (
        f"the end of the longest movable chain ({depth} joint(s)); the model's last frame, "
        f"{last.name!r}, is fixed to the base")


def _assemble(src, model, spec, locked, mimic, missing, plain=None, unlimited=()) -> Robot:
    joints = []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        if jm.nv == 0:  # mimic joints have no coordinate of their own
            continue
        kind, axis = _joint_kind_and_axis(jm, model.names[i])
        lower = float(model.lowerPositionLimit[jm.idx_q])
        upper = float(model.upperPositionLimit[jm.idx_q])
        if (kind == "continuous" or not (math.isfinite(lower) and math.isfinite(upper))
                or model.names[i] in unlimited):
            lower, upper = -math.inf, math.inf  # MJCF: an unlimited hinge or slide
        joints.append(Joint(model.names[i], i, jm.idx_q, jm.idx_v, kind, axis, lower, upper))
    joints.sort(key=lambda j: j.idx_v)
    tip, reason = _default_tip(model)
    robot = Robot(src.name, model, src, None, tuple(joints), tip, tuple(locked), dict(mimic),
                  tuple(missing), _length_scale(model), model if plain is None else plain,
                  reason)
    return _attach_spec(robot, spec)


def _attach_spec(robot: Robot, spec: StiffnessSpec | None) -> Robot:
    if spec is None:
        return robot
    object.__setattr__(robot, "spec", spec)  # the checks below read robot.spec
    _check_spec_names(robot, spec)
    if spec.tip is not None:
        robot.frame_id(spec.tip)
        object.__setattr__(robot, "tip_frame", spec.tip)
        object.__setattr__(robot, "tip_reason", "the spec's [tip] frame")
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
