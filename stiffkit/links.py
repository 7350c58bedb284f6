r"""Compliant elements of a robot: link beams and joint bearings, placed on the kinematic tree.

Every element is a 6x6 compliance ``C_e`` in its own frame ``E``, rigidly attached to one
Pinocchio joint. Carried to a result frame by the twist transform ``X_e`` (E's placement
relative to the result frame), it adds ``X_e C_e X_eᵀ`` to the Cartesian compliance — the
virtual joint method (Salisbury; Pashkevich et al.; Gonçalves et al. 2016 §2.1.2):

.. math:: C = J K_\theta^{-1} J^T + \sum_e X_e C_e X_e^T .

Link beams
    A link's centre line is a polyline in the link frame (the spec's ``points``, or by default
    from the link origin to its child joint origin, or to the tip frame for the last link).
    Each straight segment is a beam clamped at its start; its compliance (Euler–Bernoulli,
    optionally Timoshenko, :func:`stiffkit.core.beams.cantilever_compliance`) is expressed in a
    frame at the segment's end with x along the segment. Whatever is carried by the link
    downstream — the next joint, or the result frame when it lies on the link — rides on the
    centre line at the point nearest to it, so only the part of the polyline up to that point
    contributes (a frame at the link's origin sees none of its beam, the tip sees all of it).
Joint bearings
    ``tilt`` (about both axes normal to the joint axis), ``radial`` (along both normals) and
    ``axial`` (along the axis, revolute joints only) at the joint origin, in a frame whose z is
    the joint axis. The spring about/along the axis itself is the joint stiffness and enters
    through the Jacobian term.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import pinocchio as pin

from .core.beams import beam_frame_rotation, cantilever_compliance, default_y_axis
from .core.compliance import psd_factor
from .errors import InputError, SpecError, UrdfError
from .link_matrix import matrix_element, matrix_links
from .model_checks import check_rotational_inertia, urdf_inertial
from .robot import Robot

__all__ = ["Element", "compliant_elements", "centre_line", "primary_link_frame",
           "default_beam_end", "path_joints", "section_y_axis", "shear_areas"]

_MIN_LENGTH = 1e-9  # m: shorter partial segments are dropped


@dataclass(frozen=True, eq=False)
class Element:
    """One compliant element.

    Attributes
    ----------
    name : str
        ``"link <link>[<segment>]"`` or ``"bearing <joint>"``.
    kind : str
        ``"link"`` (a beam segment), ``"bearing"`` or ``"matrix"`` (a link's 6x6 from CAD/FEA,
        :mod:`stiffkit.link_matrix`; ``start`` is its clamp, E its loaded frame).
    owner : str
        The link or joint it belongs to.
    joint_id : int
        Pinocchio joint the element frame is fixed to.
    placement : pinocchio.SE3
        Element frame E in that joint's frame.
    compliance : ndarray (6, 6)
        Compliance in E [m/N, m/(N·m); rad/N, rad/(N·m)], ``[linear; angular]``.
    length : float
        Segment length [m] (0 for bearings).
    start : ndarray (3,)
        Segment start in the joint frame [m] (the bearing's origin for bearings).
    """

    name: str
    kind: str
    owner: str
    joint_id: int
    placement: pin.SE3
    compliance: np.ndarray
    length: float = 0.0
    start: np.ndarray | None = None

    @cached_property
    def factor(self) -> np.ndarray:
        """``L`` with ``compliance = L Lᵀ`` (6, r) (:func:`stiffkit.core.compliance.psd_factor`)."""
        L = psd_factor(self.compliance)
        L.setflags(write=False)
        return L


def primary_link_frame(robot: Robot, joint_id: int) -> int:
    """Frame index of the link a joint moves (its first BODY frame); others are welded to it."""
    return robot.primary_link_frames[joint_id]


@lru_cache(maxsize=64)
def _links_by_joint(robot: Robot) -> tuple[tuple[str, ...], ...]:
    """The BODY frames (links) riding on each joint, in frame order."""
    out: list[list[str]] = [[] for _ in range(robot.model.njoints)]
    for f in robot.model.frames:
        if f.type == pin.FrameType.BODY:
            out[f.parentJoint].append(f.name)
    return tuple(tuple(names) for names in out)


def default_beam_end(robot: Robot, link: str) -> np.ndarray | None:
    """End of a link's default beam axis in the link frame [m], or None if it has no length.

    The beam runs from the link frame's origin (its joint) to the farthest child joint origin,
    or, for a link without child joints, to the tip frame when that frame is attached to the
    link. Only the link a joint moves gets a default beam: the base and links welded to another
    link by fixed joints are rigid unless the spec gives them ``points``.
    """
    model = robot.model
    fid = robot.link_frame_id(link)
    frame = model.frames[fid]
    jid = frame.parentJoint
    if jid == 0 or fid != primary_link_frame(robot, jid):
        return None
    ends = [model.jointPlacements[c] for c in robot.child_joints[jid]]
    if not ends and robot.tip_frame in robot.frame_names:
        tip = model.frames[robot.frame_id(robot.tip_frame)]
        if tip.parentJoint == jid:
            ends = [tip.placement]
    if not ends:
        return None
    pts = [frame.placement.actInv(pin.SE3(e)).translation for e in ends]
    far = max(pts, key=lambda p: float(np.linalg.norm(p)))
    return None if np.linalg.norm(far) < 1e-2 else np.array(far)


def centre_line(robot: Robot, link: str) -> np.ndarray:
    """A link's beam centre line in its *joint* frame, shape (n, 3) [m].

    Raises :class:`SpecError` when the link has neither ``points`` nor a default beam axis.
    """
    spec = robot.spec.links[link]
    frame = robot.model.frames[robot.link_frame_id(link)]
    if spec.points is not None:
        pts = spec.points
    else:
        end = default_beam_end(robot, link)
        if end is None:
            raise SpecError(
                f"links.{link}: no default beam axis (the link has no child joint or tip frame "
                "at least 1 cm from its origin, or it is welded to another link); give "
                "points = [[x, y, z], ...] in the link frame"
            )
        pts = np.array([np.zeros(3), end])
    return np.array([frame.placement.act(np.asarray(p, dtype=float)) for p in pts])


def section_y_axis(robot: Robot, link: str, direction: np.ndarray) -> np.ndarray:
    """Where the section's local y axis points for a segment of ``link``'s centre line along
    ``direction``, both in the link's *joint* frame [-] (a hint for
    :func:`~stiffkit.core.beams.beam_frame_rotation`).

    The link-frame rule of the spec: its ``y_axis`` (given in the link frame), or by default
    the link-frame coordinate axis most normal to the segment
    (:func:`~stiffkit.core.beams.default_y_axis` of the direction in link coordinates), each
    rotated into the joint frame. The rule is fixed to the link, so a section turns with its
    link, whatever the pose; every method (``vjm``, ``msa``, loads, drawing) uses it.
    """
    spec = robot.spec.links[link]
    R = np.asarray(robot.model.frames[robot.link_frame_id(link)].placement.rotation)
    y = spec.y_axis if spec.y_axis is not None else default_y_axis(R.T @ direction)
    return R @ y


def shear_areas(robot: Robot, link: str) -> tuple[float, float] | None:
    """Shear areas ``(κ_y A, κ_z A)`` [m²] of a link's section when its spec asks for
    Timoshenko shear (``shear = true``), else None."""
    spec = robot.spec.links[link]
    if not spec.shear:
        return None
    ky, kz = spec.section.shear_coefficients(spec.material.poisson_ratio)
    return ky * spec.section.area, kz * spec.section.area


def path_joints(robot: Robot, joint_id: int) -> list[int]:
    """Joint ids from the base (0: the fixed base body, which may carry a beam such as a
    pedestal or pylon, given by ``points``) to ``joint_id`` (inclusive)."""
    out = []
    j = joint_id
    while j > 0:
        out.append(j)
        j = robot.model.parents[j]
    return [0, *out[::-1]]


@lru_cache(maxsize=64)
def link_inertias(robot: Robot) -> dict[str, tuple[pin.Inertia, int]]:
    """Each link's own inertia (mass [kg], centre of mass and rotational inertia [kg·m²])
    expressed in the frame of the joint it moves with, and that joint's id.

    Pinocchio merges the links welded to one joint into ``model.inertias[j]``; loads and the
    loaded-mode model need them apart (a mass at its own point of a beam), so a URDF's
    ``<inertial>`` elements are read here, each checked (:func:`stiffkit.model_checks.
    urdf_inertial`: a mass that is not a finite number ≥ 0, a malformed centre of mass, a
    negative diagonal inertia raise :class:`~stiffkit.errors.UrdfError` naming the link). An MJCF
    model gives each joint's merged inertia to the body the joint moves. Called wherever inertia
    is used (gravity, loaded mode, motion), never at load.
    """
    if robot.source.format == "mjcf":
        return _merged_inertias(robot)
    where = str(robot.source.path) if robot.source.path else f"robot {robot.name!r}"
    out = {}
    for link in robot.source.root.findall("link"):
        name = link.get("name")
        parsed = urdf_inertial(link, where)
        if parsed is None or not robot.has_link(name):
            continue
        mass, xyz, rpy, inertia = parsed
        R = pin.rpy.rpyToMatrix(*rpy)
        I_link = R @ inertia @ R.T
        check_rotational_inertia(I_link, f"{where}: link {name!r}")
        Y = pin.Inertia(mass, xyz, I_link)
        frame = robot.model.frames[robot.link_frame_id(name)]
        out[name] = (frame.placement.act(Y), int(frame.parentJoint))
    return out


def _merged_inertias(robot: Robot) -> dict[str, tuple[pin.Inertia, int]]:
    out = {}
    for jid in range(1, robot.model.njoints):
        fid = robot.primary_link_frames[jid]
        Y = robot.model.inertias[jid]
        if fid < 0 or Y.mass == 0.0:
            continue
        name = robot.model.frames[fid].name
        if not (np.isfinite(Y.mass) and Y.mass > 0.0):
            raise UrdfError(f"body {name!r} of {robot.name!r} has mass {Y.mass:g} kg: a mass "
                            "must be a finite number ≥ 0")
        check_rotational_inertia(np.array(Y.inertia), f"body {name!r} of {robot.name!r}")
        out[name] = (pin.Inertia(Y), jid)
    return out


def _insert_cuts(points: np.ndarray, cuts) -> np.ndarray:
    """The polyline with extra vertices at the points nearest to each of ``cuts``."""
    pts = [np.asarray(p, dtype=float) for p in points]
    for c in cuts:
        best, k_best, t_best = np.inf, 0, 0.0
        for k in range(len(pts) - 1):
            a, d = pts[k], pts[k + 1] - pts[k]
            t = float(np.clip(np.dot(c - a, d) / np.dot(d, d), 0.0, 1.0))
            dist = float(np.linalg.norm(a + t * d - c))
            if dist < best - 1e-12:
                best, k_best, t_best = dist, k, t
        a, b = pts[k_best], pts[k_best + 1]
        if 1e-9 < t_best < 1 - 1e-9:
            pts.insert(k_best + 1, a + t_best * (b - a))
    return np.array(pts)


def _truncate(points: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The polyline up to its point nearest ``target``."""
    best = (np.inf, 0, 0.0)
    for s in range(len(points) - 1):
        a, b = points[s], points[s + 1]
        d = b - a
        t = float(np.clip(np.dot(target - a, d) / np.dot(d, d), 0.0, 1.0))
        dist = float(np.linalg.norm(a + t * d - target))
        if dist < best[0] - 1e-12:
            best = (dist, s, t)
    _, s, t = best
    a, b = points[s], points[s + 1]
    return np.vstack([points[: s + 1], a + t * (b - a)])


def _subdivide(points: np.ndarray, pieces: int) -> np.ndarray:
    """The polyline with every segment cut into ``pieces`` equal parts."""
    if pieces == 1:
        return points
    t = np.arange(pieces)[:, None] / pieces
    inner = [a + t * (b - a) for a, b in zip(points[:-1], points[1:], strict=True)]
    return np.vstack([*inner, points[-1:]])


def _segments(robot: Robot, link: str, joint_id: int, target: np.ndarray,
              cuts=(), subdivisions: int = 1) -> list[Element]:
    spec = robot.spec.links[link]
    mat, sec = spec.material, spec.section
    shear = sec.shear_coefficients(mat.poisson_ratio) if spec.shear else None
    pts = _truncate(_insert_cuts(centre_line(robot, link), cuts), target)
    if subdivisions > 1:
        keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) >= _MIN_LENGTH]
        pts = _subdivide(pts[keep], subdivisions)
    out = []
    for s in range(len(pts) - 1):
        a, b = pts[s], pts[s + 1]
        length = float(np.linalg.norm(b - a))
        if length < _MIN_LENGTH:
            continue
        R = beam_frame_rotation(b - a, section_y_axis(robot, link, b - a))
        C = cantilever_compliance(length, mat.E, mat.G, sec.area, sec.Iy, sec.Iz, sec.J,
                                  shear=shear)
        C.setflags(write=False)
        out.append(Element(f"link {link}[{s}]", "link", link, joint_id, pin.SE3(R, b), C,
                           length, a.copy()))
    return out


def _bearing(robot: Robot, joint_id: int) -> Element | None:
    name = robot.model.names[joint_id]
    js = robot.spec.joints.get(name)
    if js is None or (js.tilt is None and js.radial is None and js.axial is None):
        return None
    joint = robot.joint(name)
    if joint.kind == "prismatic" and js.axial is not None:
        raise SpecError(
            f"joints.{name}: a prismatic joint's axial direction is its own spring; give "
            "'stiffness', not 'axial'"
        )

    def comp(k):
        return 0.0 if k is None or np.isinf(k) else 1.0 / k

    R = beam_frame_rotation(joint.axis)[:, [1, 2, 0]]  # columns n1, n2, axis → z = axis
    C = np.diag([comp(js.radial), comp(js.radial), comp(js.axial),
                 comp(js.tilt), comp(js.tilt), 0.0])
    C.setflags(write=False)
    return Element(f"bearing {name}", "bearing", name, joint_id, pin.SE3(R, np.zeros(3)), C,
                   0.0, np.zeros(3))


@lru_cache(maxsize=256)
def compliant_elements(robot: Robot, frame: str, split_at_masses: bool = False,
                       subdivisions: int = 1) -> tuple[Element, ...]:
    """The bearing and link elements that carry load to ``frame``, base first.

    Geometry only (joint frames), so the result is cached per robot and frame.
    ``split_at_masses`` also splits beam segments at the points nearest to the centres of mass
    of the links on the same joint (pieces in series: the compliance at ``frame`` is unchanged),
    so that a lumped mass can ride on the right piece (loaded mode with gravity).
    ``subdivisions`` cuts every segment (after those splits) into that many equal pieces, again
    in series with the compliance at ``frame`` unchanged: the nodes of a beam that carries its
    own mass (:mod:`stiffkit.modal`).
    """
    if isinstance(subdivisions, bool) or not isinstance(subdivisions, (int, np.integer)) \
            or subdivisions < 1:
        raise InputError(f"subdivisions must be a positive integer, got {subdivisions!r}")
    if robot.spec is None:
        return ()
    model = robot.model
    f = model.frames[robot.frame_id(frame)]
    chain = path_joints(robot, f.parentJoint)
    out: list[Element] = []
    for k, jid in enumerate(chain):
        bearing = _bearing(robot, jid)
        if bearing is not None:
            out.append(bearing)
        fid = primary_link_frame(robot, jid)
        if fid < 0:
            continue
        links_here = [name for name in _links_by_joint(robot)[jid]
                      if name in robot.spec.links and robot.spec.links[name].section]
        if k + 1 < len(chain):
            target = np.array(model.jointPlacements[chain[k + 1]].translation)
        else:
            target = np.array(f.placement.translation)
        cuts = ()
        if split_at_masses:
            cuts = tuple(np.array(Y.lever) for Y, j in link_inertias(robot).values()
                         if j == jid and Y.mass > 0.0)
        for link in links_here:
            out.extend(_segments(robot, link, jid, target, cuts, int(subdivisions)))
        if jid in matrix_links(robot):  # a 6x6 from CAD/FEA (stiffkit.link_matrix)
            e = matrix_element(robot, matrix_links(robot)[jid], target)
            out.extend(() if e is None else (e,))
    return tuple(out)


def element_transform(oMi: pin.SE3, element: Element, oMf: pin.SE3, local: bool) -> np.ndarray:
    """Twist transform from element frame E to the result frame (LOCAL or world-aligned)."""
    oMe = oMi * element.placement
    if local:
        return np.array(oMf.actInv(oMe).action)
    rel = pin.SE3(oMe.rotation, oMe.translation - oMf.translation)
    return np.array(rel.action)
