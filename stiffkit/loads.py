r"""Loads on the robot's structure: point wrenches, self-weight and line loads on beams.

Small-deflection superposition over the compliant elements of :mod:`stiffkit.links`:

.. math:: \delta x = J\,K_\theta^{-1}\tau + \sum_b X_b C_b w_b
          + \sum_s X_s \left(C_s w_s + D_s q_s\right)

- ``τ`` are the generalised forces of all loads on the joint springs (a load counts for every
  joint it lies beyond);
- ``w_b`` the wrench a bearing carries (all loads beyond its joint), about its origin;
- link centre lines are split at every point where something is attached (a load's nearest
  point on the centre line, a child joint, the result frame); each piece ``s`` is a cantilever
  clamped at its start carrying the wrench ``w_s`` of everything beyond its end, and, for a
  distributed load ``q_s`` [N/m] on the piece itself, its exact tip response ``D_s q_s``
  (:math:`wL^4/8EI`, :math:`wL^3/6EI`, :math:`wL^2/2EA`);
- ``X`` carries each piece's end (or bearing) displacement rigidly to the result frame; pieces
  beyond the result frame's attachment point do not move it.

Self-weight (``gravity=``):

``lumped``
    every link's URDF mass at its centre of mass (what Pinocchio's gravity uses);
``distributed``
    links with a beam in the spec carry ``ρ A g`` spread along the beam instead of their URDF
    mass; links without a beam keep their URDF mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .core.beams import beam_frame_rotation, cantilever_compliance
from .errors import InputError, SpecError
from .links import centre_line, compliant_elements, link_inertias, path_joints, section_y_axis
from .robot import Robot
from .state import KinematicState

__all__ = ["PointLoad", "LineLoad", "gravity_loads", "load_response", "LoadResponse",
           "GRAVITY", "GRAVITY_MODES"]

#: Gravity in the base frame [m/s²] (z up), Pinocchio's default.
GRAVITY = (0.0, 0.0, -9.81)
GRAVITY_MODES = ("lumped", "distributed")


@dataclass(frozen=True)
class PointLoad:
    """A wrench ``[f; m]`` [N, N·m] (world axes) applied at ``point`` of joint ``joint_id``'s
    body (``point`` in that joint's frame [m])."""

    joint_id: int
    point: np.ndarray
    wrench: np.ndarray
    name: str = ""


@dataclass(frozen=True)
class LineLoad:
    """A uniform force per length ``force`` [N/m] (world axes) along the whole beam of ``link``."""

    link: str
    force: np.ndarray


def _beam_links(robot: Robot) -> dict[int, str]:
    """Joint id → the link on it that has a beam (at most one per moving body)."""
    out: dict[int, str] = {}
    if robot.spec is None:
        return out
    for name, ls in robot.spec.links.items():
        if ls.section is None:
            continue
        jid = int(robot.model.frames[robot.link_frame_id(name)].parentJoint)
        if jid in out:
            raise SpecError(
                f"links {out[jid]!r} and {name!r} are welded together (one moving body); give one "
                "of them a beam (points) that covers both"
            )
        out[jid] = name
    return out


def gravity_loads(robot: Robot, mode: str, gravity=GRAVITY):
    """Self-weight as point and line loads (see the module docstring for the modes)."""
    if mode not in GRAVITY_MODES:
        raise InputError(f"gravity must be one of {', '.join(GRAVITY_MODES)}, got {mode!r}")
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError(f"gravity vector must be 3 finite numbers [m/s²], got {gravity!r}")
    beams = set(_beam_links(robot).values()) if mode == "distributed" else set()
    points, lines = [], []
    for link, (Y, jid) in link_inertias(robot).items():
        if link in beams or Y.mass <= 0.0 or jid == 0:
            continue
        points.append(PointLoad(jid, np.array(Y.lever), np.concatenate([Y.mass * g, np.zeros(3)]),
                                link))
    for link in sorted(beams):
        ls = robot.spec.links[link]
        lines.append(LineLoad(link, ls.material.density * ls.section.area * g))
    return points, lines


@dataclass(frozen=True)
class LoadResponse:
    """Response to loads: world-aligned tip displacement, joint forces and deflections.

    Attributes
    ----------
    displacement : ndarray (6,)
        [m, rad] at the result frame, world axes.
    joint_torque : ndarray (nv,)
        Generalised force of the loads on each joint spring [N·m or N].
    joint_deflection : ndarray (nv,)
        [rad or m].
    contributions : dict of str to ndarray (6,)
        Each joint's, bearing's and link piece's part of ``displacement``.
    elements : dict of str to ndarray (6,)
        The same parts summed per compliant element as :func:`stiffkit.links.compliant_elements`
        names them (``joint <name>``, ``bearing <joint>``, ``link <name>[<segment>]``), the
        elements of :mod:`stiffkit.budget`.
    deformations : dict of str to ndarray (6,)
        Each bearing's, matrix link's and beam segment's own small displacement [m, rad] of
        its end frame E relative to its start, in E's axes (the ``u_e`` that the ghost
        picture bends by; for a tip wrench alone it equals ``C_e X_eᵀ w``). Empty for
        ``links=False``.
    """

    displacement: np.ndarray
    joint_torque: np.ndarray
    joint_deflection: np.ndarray
    contributions: dict
    elements: dict = field(default_factory=dict)
    deformations: dict = field(default_factory=dict)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for 3-vectors (numpy.cross costs ~10x more per call on this size)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _wrench_about(F: np.ndarray, M: np.ndarray, p: np.ndarray, o: np.ndarray) -> np.ndarray:
    """Wrench [F; M + (p − o) × F] about point ``o`` of a force F at p with moment M."""
    return np.concatenate([F, M + _cross(p - o, F)])


def _polyline_arcs(points: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def _arc(points: np.ndarray, target: np.ndarray, arcs: np.ndarray | None = None) -> float:
    """Arc length [m] of the point of a polyline nearest ``target`` (``arcs``: the polyline's
    vertex arcs, when known)."""
    arcs = _polyline_arcs(points) if arcs is None else arcs
    best, arc_best = np.inf, 0.0
    for k in range(len(points) - 1):
        a, d = points[k], points[k + 1] - points[k]
        t = float(np.clip(np.dot(target - a, d) / np.dot(d, d), 0.0, 1.0))
        dist = float(np.linalg.norm(a + t * d - target))
        if dist < best - 1e-12:
            best, arc_best = dist, arcs[k] + t * (arcs[k + 1] - arcs[k])
    return arc_best


def _point_at(points: np.ndarray, s: float, arcs: np.ndarray | None = None
              ) -> tuple[np.ndarray, int]:
    """Point at arc ``s`` and the index of the segment holding it (the earlier one at a
    vertex); ``arcs``: the polyline's vertex arcs, when known."""
    arcs = _polyline_arcs(points) if arcs is None else arcs
    k = int(np.clip(np.searchsorted(arcs, s - 1e-15) - 1, 0, len(points) - 2))
    t = (s - arcs[k]) / (arcs[k + 1] - arcs[k])
    return points[k] + min(max(t, 0.0), 1.0) * (points[k + 1] - points[k]), k


class _World:
    """Loads resolved to world points at one configuration."""

    def __init__(self, robot: Robot, state: KinematicState, point_loads, line_loads):
        model = robot.model
        self.oMi = [state.joint_placement(i) for i in range(model.njoints)]
        self.points = []  # (joint id, p, F, M)
        for pl in point_loads:
            w = np.asarray(pl.wrench, dtype=float)
            p = self.oMi[pl.joint_id].act(np.asarray(pl.point, dtype=float))
            self.points.append((pl.joint_id, p, w[:3], w[3:]))
        self.lines: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # joint id → (pts, q)
        for ll in line_loads:
            jid = int(model.frames[robot.link_frame_id(ll.link)].parentJoint)
            pts = np.array([self.oMi[jid].act(p) for p in centre_line(robot, ll.link)])
            self.lines[jid] = (pts, np.asarray(ll.force, dtype=float))
        # each subtree's loads as one wrench [F; M0] about the world origin (M0 = M + p × F),
        # summed leaves first: wrench_beyond_joint is then O(1), whatever the number of loads
        self.own = np.zeros((model.njoints, 6))  # the loads on each joint's own body
        for jid, p, F, M in self.resultants():
            self.own[jid] += _about_origin(F, M, p)
        self._subtree = self.own.copy()
        for j in range(model.njoints - 1, 0, -1):
            self._subtree[model.parents[j]] += self._subtree[j]

    def resultants(self):
        """Every load as (joint id, point, F, M); a line load as one force per segment at its
        midpoint (exact for every point upstream of the segment)."""
        out = list(self.points)
        for jid, (pts, q) in self.lines.items():
            for a, b in zip(pts[:-1], pts[1:], strict=True):
                out.append((jid, 0.5 * (a + b), q * np.linalg.norm(b - a), np.zeros(3)))
        return out

    def wrench_beyond_joint(self, joint_id: int, o: np.ndarray) -> np.ndarray:
        """Wrench about ``o`` of all loads on the subtree of ``joint_id``."""
        return _shift(self._subtree[joint_id], o)


def _about_origin(F: np.ndarray, M: np.ndarray, p: np.ndarray) -> np.ndarray:
    """[F; M + p × F]: a force F at p with moment M, about the world origin."""
    return np.concatenate([F, M + _cross(p, F)])


def _shift(w0: np.ndarray, o: np.ndarray) -> np.ndarray:
    """A wrench about the world origin, taken about point ``o``: [F; M0 − o × F]."""
    return np.concatenate([w0[:3], w0[3:] - _cross(o, w0[:3])])


class _Beyond:
    """Loads at arc positions along a centre line; the sum of those at or beyond an arc, about
    the world origin, in O(log n) (suffix sums)."""

    def __init__(self, arcs, wrenches):
        order = np.argsort(np.asarray(arcs, dtype=float), kind="stable")
        self.arcs = np.asarray(arcs, dtype=float)[order]
        w = np.asarray(wrenches, dtype=float).reshape(-1, 6)[order]
        self.suffix = np.vstack([np.cumsum(w[::-1], axis=0)[::-1], np.zeros((1, 6))])

    def at_or_beyond(self, s: float) -> np.ndarray:
        return self.suffix[int(np.searchsorted(self.arcs, s - 1e-12, side="left"))]


def load_response(robot: Robot, state: KinematicState, frame: str, point_loads, line_loads,
                  joint_compliance: np.ndarray, *, links: bool = True) -> LoadResponse:
    """Small deflection of ``frame`` under loads (module docstring), world axes.

    ``links=False`` ignores bearings and beams (method ``joints``); line loads then still load
    the joint springs through their resultants.
    """
    model = robot.model
    world = _World(robot, state, point_loads, line_loads)
    fr = model.frames[robot.frame_id(frame)]
    p_tip = state.frame_placement(frame).translation
    contributions: dict[str, np.ndarray] = {}
    # joint springs: τ = Σ J_pᵀ [F; M], J_p the world-aligned Jacobian of the load point
    tau = np.zeros(robot.nv)
    for jid in np.flatnonzero(np.any(world.own != 0.0, axis=1)):
        Jo = state.joint_jacobian(int(jid))
        w = _shift(world.own[jid], world.oMi[jid].translation)  # about the joint origin
        tau += Jo[:3].T @ w[:3] + Jo[3:].T @ w[3:]
    dq = joint_compliance * tau
    J = state.frame_jacobian(frame, "LOCAL_WORLD_ALIGNED")
    dx = J @ dq
    for j in robot.joints:
        if dq[j.idx_v] != 0.0:
            contributions[f"joint {j.name}"] = J[:, j.idx_v] * dq[j.idx_v]
    elements = dict(contributions)
    deformations: dict[str, np.ndarray] = {}
    if not links:
        return LoadResponse(dx, tau, dq, contributions, elements)
    for e in compliant_elements(robot, frame):
        if e.kind not in ("bearing", "matrix"):
            continue
        oMe = world.oMi[e.joint_id] * e.placement
        if e.kind == "matrix":
            w = _matrix_wrench(robot, world, e, oMe.translation)
        else:
            w = world.wrench_beyond_joint(e.joint_id, oMe.translation)
        R = oMe.rotation
        u = e.compliance @ np.concatenate([R.T @ w[:3], R.T @ w[3:]])
        contributions[e.name] = elements[e.name] = _carry(R, oMe.translation, p_tip, u)
        deformations[e.name] = u
        dx = dx + contributions[e.name]
    beams = _beam_links(robot)
    path = path_joints(robot, fr.parentJoint)
    for k, jid in enumerate(path):
        if jid in beams:
            target = _joint_anchor(model, world, path[k + 1]) if k + 1 < len(path) else p_tip
            dx = dx + _link_pieces(robot, beams[jid], jid, world, target, p_tip, contributions,
                                   elements, deformations)
    return LoadResponse(dx, tau, dq, contributions, elements, deformations)


def _matrix_wrench(robot: Robot, world: _World, e, o: np.ndarray) -> np.ndarray:
    """Wrench about ``o`` of the loads that a matrix link's loaded end carries: those on its
    body and beyond its child joints that move with that end (:mod:`stiffkit.link_matrix`)."""
    from .link_matrix import rides_on_loaded_end

    jid, oMi = e.joint_id, world.oMi[e.joint_id]
    end = np.asarray(e.placement.translation)
    w = np.zeros(6)
    for j, p, F, M in world.resultants():
        if j == jid and rides_on_loaded_end(e.start, end, oMi.actInv(p)):
            w += _wrench_about(F, M, p, o)
    for c in range(1, robot.model.njoints):
        if robot.model.parents[c] == jid and rides_on_loaded_end(
                e.start, end, np.asarray(robot.model.jointPlacements[c].translation)):
            w += world.wrench_beyond_joint(c, o)
    return w


def _joint_anchor(model, world, c: int) -> np.ndarray:
    """Where joint ``c`` rides on its parent body [m, world]: its origin fixed in the parent
    (``jointPlacements``, as :func:`stiffkit.links.compliant_elements` truncates the parent's
    beam), which a prismatic joint's slide does not move."""
    return world.oMi[model.parents[c]].act(np.asarray(model.jointPlacements[c].translation))


def _carry(R: np.ndarray, origin: np.ndarray, p_tip: np.ndarray, u: np.ndarray) -> np.ndarray:
    """World-aligned tip displacement from a small displacement ``u`` (E axes) of frame E."""
    du, dphi = R @ u[:3], R @ u[3:]
    return np.concatenate([du + _cross(dphi, p_tip - origin), dphi])


def _link_pieces(robot, link, jid, world, target, p_tip, contributions, elements,
                 deformations=None) -> np.ndarray:
    """Tip displacement from the pieces of ``link``'s centre line up to ``target`` (each
    piece in ``contributions``, summed per centre-line segment in ``elements``; each
    segment's own end displacement, its pieces carried to the segment's end, in
    ``deformations``)."""
    model = robot.model
    ls = robot.spec.links[link]
    mat, sec = ls.material, ls.section
    shear = sec.shear_coefficients(mat.poisson_ratio) if ls.shear else None
    local = centre_line(robot, link)  # in the joint frame
    pts = np.array([world.oMi[jid].act(p) for p in local])
    Ri = world.oMi[jid].rotation
    y_axes = [Ri @ section_y_axis(robot, link, b - a)
              for a, b in zip(local[:-1], local[1:], strict=True)]
    arcs = _polyline_arcs(pts)
    s_tip = _arc(pts, target, arcs)
    own = [(_arc(pts, p, arcs), _about_origin(F, M, p)) for j, p, F, M in world.points
           if j == jid]
    children = robot.child_joints[jid]
    child_arc = {c: _arc(pts, _joint_anchor(model, world, c), arcs) for c in children}
    beyond = _Beyond([a for a, _ in own] + list(child_arc.values()),
                     [w for _, w in own] + [world._subtree[c] for c in children])
    line = world.lines.get(jid)
    breaks = {0.0, s_tip} | {a for a, _ in own} | set(child_arc.values()) | set(arcs.tolist())
    cuts = sorted(b for b in breaks if b <= s_tip + 1e-12)
    dx = np.zeros(6)
    for s0, s1 in zip(cuts[:-1], cuts[1:], strict=True):
        L = s1 - s0
        if L < 1e-12:
            continue
        _, k = _point_at(pts, s0 + 0.5 * L, arcs)
        b, _ = _point_at(pts, s1, arcs)
        R = beam_frame_rotation(pts[k + 1] - pts[k], y_axes[k])
        w = _shift(beyond.at_or_beyond(s1), b)
        u = np.zeros(6)
        if line is not None:
            q = line[1]
            w += _line_beyond(pts, arcs, q, s1, b)
            u += _uniform_tip(R.T @ q, L, mat, sec, shear)
        C = cantilever_compliance(L, mat.E, mat.G, sec.area, sec.Iy, sec.Iz, sec.J, shear=shear)
        u += C @ np.concatenate([R.T @ w[:3], R.T @ w[3:]])
        d = _carry(R, b, p_tip, u)
        contributions[f"link {link}[{s0:.4g}-{s1:.4g} m]"] = d
        segment = f"link {link}[{k}]"
        elements[segment] = elements.get(segment, 0.0) + d
        if deformations is not None:  # carried along the straight segment to its end
            end, _ = _point_at(pts, min(arcs[k + 1], s_tip), arcs)
            lever = R.T @ (end - b)
            deformations[segment] = deformations.get(segment, 0.0) + np.concatenate(
                [u[:3] + _cross(u[3:], lever), u[3:]])
        dx += d
    return dx


def _uniform_tip(ql: np.ndarray, L: float, mat, sec, shear) -> np.ndarray:
    """Exact tip displacement of a clamped piece under its own uniform load ``ql`` [N/m] in
    local axes: wL²/2EA axially, wL⁴/8EI and wL³/6EI in bending (+ wL²/2κGA shear)."""
    u = np.zeros(6)
    u[0] = ql[0] * L**2 / (2 * mat.E * sec.area)
    u[1] = ql[1] * L**4 / (8 * mat.E * sec.Iz)
    u[5] = ql[1] * L**3 / (6 * mat.E * sec.Iz)
    u[2] = ql[2] * L**4 / (8 * mat.E * sec.Iy)
    u[4] = -ql[2] * L**3 / (6 * mat.E * sec.Iy)
    if shear is not None:
        u[1] += ql[1] * L**2 / (2 * shear[0] * mat.G * sec.area)
        u[2] += ql[2] * L**2 / (2 * shear[1] * mat.G * sec.area)
    return u


def _line_beyond(pts, arcs, q, s1, o) -> np.ndarray:
    """Wrench about ``o`` of the line load ``q`` [N/m] on the polyline beyond arc ``s1``."""
    w = np.zeros(6)
    for k in range(len(pts) - 1):
        lo, hi = max(arcs[k], s1), arcs[k + 1]
        if hi > lo + 1e-15:
            a, d = pts[k], (pts[k + 1] - pts[k]) / (arcs[k + 1] - arcs[k])
            mid = a + d * (0.5 * (lo + hi) - arcs[k])
            w += _wrench_about(q * (hi - lo), np.zeros(3), mid, o)
    return w
