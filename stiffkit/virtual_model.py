r"""The extended (virtual-joint) model of a robot, for large deflections (loaded mode).

The linear virtual joint method (:mod:`stiffkit.methods.vjm`) adds each compliant element's
compliance at the result frame, ``C = J K_θ⁻¹ Jᵀ + Σ_e X_e C_e X_eᵀ``. Large loads change the
geometry, so loaded mode needs the elements as *coordinates* of a kinematic model: this module
rebuilds the robot's Pinocchio model with, at every element frame ``E`` (a link beam segment's
end or a joint bearing, :mod:`stiffkit.links`), a chain of virtual joints along E's axes,

.. math:: P_X\,P_Y\,P_Z\,R_X\,R_Y\,R_Z \qquad (u_e = [u_x, u_y, u_z, φ_x, φ_y, φ_z]
          \ \text{[m, rad]}),

keeping only the directions with nonzero compliance (a bearing's zero entries are rigid). At
``u = 0`` the chain's Jacobian at E is the identity in E's axes, so the extended model's
Jacobian ``J_z`` and the block-diagonal stiffness ``K_z = diag(k_θ, K_e)`` with
``K_e = (C_e)_{kept}^{-1}`` reproduce the linear method exactly:
``J_z K_z⁻¹ J_zᵀ = J K_θ⁻¹ Jᵀ + Σ_e X_e C_e X_eᵀ``.

Unknowns ``y``
    The generalized coordinates a load can move: the robot joints with a finite spring (in the
    robot's joint order; rigid joints are held at their value) followed by the virtual
    coordinates of every element, base first. The extended configuration is
    ``z(y) = integrate(z0, A y)`` with ``z0 = [q, u = 0]`` (:meth:`VirtualModel.configuration`)
    and the selection ``A`` (nv_ext, n) (:attr:`VirtualModel.selection`).
Attachment
    Element chains of a joint follow the order of :func:`~stiffkit.links.compliant_elements`
    (bearing, then the link's beam segments from its root). A child joint attaches after the
    last virtual joint of its parent joint's chain; a frame (and the joint's body inertia, by
    its centre of mass) rides after the bearing and after the segments whose end precedes the
    point of the centre line nearest to it; the result frame rides after all of them.
Mimic joints
    Pinocchio's kinematic Hessians do not support ``JointModelMimic``, so in the extended model a
    mimic joint is an ordinary joint whose coordinate is slaved to its leader by the map
    (``z_m = s z_p + o``, a row ``s`` in ``A``). Mimic joints on continuous joints raise
    :class:`~stiffkit.errors.NotImplementedMethod`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ._arrays import readonly as _readonly
from .errors import InputError, NotImplementedMethod, SpecError
from .frames import as_reference_frame, to_pinocchio
from .link_matrix import rides_on_loaded_end
from .links import Element, compliant_elements, link_inertias
from .methods.joints import joint_compliances
from .model_builder import add_joint_like
from .robot import Robot

__all__ = ["VirtualModel", "VirtualElement", "build_virtual_model", "VIRTUAL_DOFS",
           "joint_body_inertias"]

#: Names and Pinocchio joint models of the six virtual directions, in E's axes.
VIRTUAL_DOFS = (("tx", pin.JointModelPX), ("ty", pin.JointModelPY), ("tz", pin.JointModelPZ),
                ("rx", pin.JointModelRX), ("ry", pin.JointModelRY), ("rz", pin.JointModelRZ))




@dataclass(frozen=True, eq=False)
class VirtualElement:
    """The virtual joints of one compliant element.

    Attributes
    ----------
    element : Element
        The element (its frame E and compliance ``C_e`` in E).
    directions : tuple of int
        Kept directions of ``[u_x, u_y, u_z, φ_x, φ_y, φ_z]`` (0..5, in E's axes).
    joint_ids : tuple of int
        Extended-model joint ids of the virtual joints, one per kept direction.
    stiffness : ndarray (k, k)
        ``K_e = (C_e)_{kept}^{-1}`` [N/m, N/rad; N·m/m, N·m/rad] in E's axes.
    """

    element: Element
    directions: tuple[int, ...]
    joint_ids: tuple[int, ...]
    stiffness: np.ndarray


@dataclass(frozen=True, eq=False)
class VirtualModel:
    r"""A robot's extended model: robot joints plus virtual joints at its compliant elements.

    Build it with :func:`build_virtual_model`. ``z`` is the extended model's configuration
    (``model.nq``), ``y`` the vector of unknowns (``n``), ``z(y) = integrate(z0, A y)``.

    Attributes
    ----------
    robot : Robot
    frame : str
        Result frame the elements were chosen for (they lie on the path to it).
    model : pinocchio.Model
        The extended model (same frame names and ids as the robot's model). Do not mutate it.
    frame_id : int
        Index of ``frame`` in ``model``.
    elements : tuple of VirtualElement
        Base first.
    unknown_names : tuple of str
        One name per unknown: robot joint names, then ``"<element name>::tx"`` etc.
    stiffness : ndarray (n, n)
        ``K_z = diag(k_θ, K_e, ...)`` [N·m/rad, N/m, ...] of the unknowns.
    selection : ndarray (nv_ext, n)
        ``A``: a change ``δy`` of the unknowns moves the extended model by ``A δy`` (tangent).
    robot_tangent : ndarray (nv_ext, nv)
        The map from robot joint motions (rigid joints included) to extended motions.
    joint_unknowns : ndarray of int
        Robot ``idx_v`` of the joint unknowns (joints with a finite spring), in order.
    robot_q_index : ndarray of int (nq,)
        Extended ``idx_q`` of each robot configuration entry.
    mimic : tuple of (int, int, float, float)
        ``(idx_q mimic, idx_q leader, scaling, offset)`` in ``z``: ``z_m = s z_p + o``.
    stations : dict of int to tuple of (int, pinocchio.SE3)
        Per robot joint id (0: the base), the places a body can ride on: the joint itself, then
        the frame ``E`` of each of its elements, as (extended joint id, placement in the robot
        joint's frame); see :meth:`station`.
    """

    robot: Robot
    frame: str
    model: object
    frame_id: int
    elements: tuple[VirtualElement, ...]
    unknown_names: tuple[str, ...]
    stiffness: np.ndarray
    selection: np.ndarray
    robot_tangent: np.ndarray
    joint_unknowns: np.ndarray
    robot_q_index: np.ndarray
    mimic: tuple[tuple[int, int, float, float], ...] = ()
    stations: dict = field(default_factory=dict, repr=False)

    @property
    def n_unknowns(self) -> int:
        """Number of unknowns ``n`` (joint unknowns plus virtual coordinates)."""
        return len(self.unknown_names)

    @property
    def n_joint_unknowns(self) -> int:
        """Number of robot joints with a finite spring (the first unknowns)."""
        return int(self.joint_unknowns.size)

    def __repr__(self) -> str:
        return (f"VirtualModel({self.robot.name!r}, frame={self.frame!r}, "
                f"elements={len(self.elements)}, unknowns={self.n_unknowns}, "
                f"nq_ext={self.model.nq})")

    def configuration(self, q) -> np.ndarray:
        """``z0 = [q, u = 0]``: the extended configuration of a robot configuration ``q`` (nq,).

        Mimic coordinates are set from their leaders.
        """
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.size != self.robot.nq:
            raise InputError(f"q has {q.size} values; the robot has nq = {self.robot.nq}")
        z = np.array(pin.neutral(self.model), dtype=float)
        z[self.robot_q_index] = q
        return self._slave_mimic(z)

    def robot_configuration(self, z) -> np.ndarray:
        """The robot configuration (nq,) [rad or m] inside an extended configuration ``z``."""
        return np.asarray(z, dtype=float)[self.robot_q_index].copy()

    def integrate(self, z0, y) -> np.ndarray:
        """``z = integrate(z0, A y)``: move ``z0`` by the unknowns ``y`` [rad, m] (n,)."""
        y = np.asarray(y, dtype=float).reshape(-1)
        z = np.array(pin.integrate(self.model, np.asarray(z0, dtype=float), self.selection @ y))
        return self._slave_mimic(z)

    def split(self, y) -> tuple[np.ndarray, np.ndarray]:
        """Split unknowns into robot joint deflections (nv,) (0 for rigid joints) and virtual
        coordinates (n - n_joint_unknowns,) [m, rad]."""
        y = np.asarray(y, dtype=float).reshape(-1)
        dq = np.zeros(self.robot.nv)
        dq[self.joint_unknowns] = y[: self.n_joint_unknowns]
        return dq, y[self.n_joint_unknowns:].copy()

    def frame_jacobian(self, z, reference_frame="LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """``J_z = J_ext(z) A`` (6, n): motion of ``frame`` per unknown, in ``reference_frame``.

        ``[linear; angular]`` at the frame's origin, world axes for ``LOCAL_WORLD_ALIGNED``,
        the (current) frame's axes for ``LOCAL``.
        """
        rf = to_pinocchio(as_reference_frame(reference_frame))
        data = self.model.createData()
        J = pin.computeFrameJacobian(self.model, data, np.asarray(z, dtype=float),
                                     self.frame_id, rf)
        return np.asarray(J).reshape(6, self.model.nv) @ self.selection

    def station(self, joint_id: int, point, *, last: bool = False) -> tuple[int, pin.SE3]:
        """Where a body at ``point`` [m] (in robot joint ``joint_id``'s frame) rides: after the
        bearing and after the beam segments whose end precedes the point of the centre line
        nearest to it (``last``: after all of them). Returns (extended joint id, placement of
        that station in the robot joint's frame)."""
        elems = [ve.element for ve in self.elements if ve.element.joint_id == joint_id]
        return _pick_station(self.stations[joint_id], elems, np.asarray(point, dtype=float),
                             last)

    def _slave_mimic(self, z: np.ndarray) -> np.ndarray:
        for qm, qp, s, o in self.mimic:
            z[qm] = s * z[qp] + o
        return z


# ------------------------------------------------------------------------------ construction
def _kept(element: Element) -> tuple[tuple[int, ...], np.ndarray]:
    """Kept directions and ``K_e`` of an element; raises for a non-separable null space."""
    C = 0.5 * (element.compliance + element.compliance.T)
    keep = tuple(int(i) for i in np.flatnonzero(np.diag(C) > 0.0))
    drop = [i for i in range(6) if i not in keep]
    if drop and np.any(C[np.ix_(drop, range(6))] != 0.0):
        raise NotImplementedMethod(
            f"{element.name}: its compliance has rigid directions that are not along its frame "
            "axes; loaded mode needs a compliance that is zero on whole rows/columns"
        )
    Ck = C[np.ix_(keep, keep)]
    try:
        L = np.linalg.cholesky(Ck)
    except np.linalg.LinAlgError:
        raise SpecError(
            f"{element.name}: its compliance on the directions {keep} is not positive definite"
        ) from None
    Linv = np.linalg.solve(L, np.eye(len(keep)))
    K = Linv.T @ Linv
    return keep, 0.5 * (K + K.T)


def _segments_before(segments: list[Element], point: np.ndarray) -> int:
    """How many of a joint's beam segments (in order) end before ``point``'s nearest point on
    the centre line (the rule of :mod:`stiffkit.links`; a matrix link's rule of
    :mod:`stiffkit.link_matrix`)."""
    if segments and segments[0].kind == "matrix":
        e = segments[0]
        return int(rides_on_loaded_end(e.start, np.asarray(e.placement.translation), point))
    best, s_best, t_best = np.inf, 0, 0.0
    for s, e in enumerate(segments):
        a, b = e.start, np.asarray(e.placement.translation)
        d = b - a
        t = float(np.clip(np.dot(point - a, d) / np.dot(d, d), 0.0, 1.0))
        dist = float(np.linalg.norm(a + t * d - point))
        if dist < best - 1e-12:
            best, s_best, t_best = dist, s, t
    if not segments:
        return 0
    return s_best + 1 if t_best >= 1.0 - 1e-9 else s_best


def _pick_station(st: list, elems: list[Element], point: np.ndarray, last: bool):
    """The station of a joint's chain ``st`` that a body at ``point`` rides on."""
    if last:
        return st[-1]
    n_bearing = sum(e.kind == "bearing" for e in elems)
    segs = [e for e in elems if e.kind != "bearing"]
    return st[n_bearing + _segments_before(segs, point)]


def _joint_models(robot: Robot) -> list:
    """Joint models to copy; a mimic joint's underlying joint comes from ``robot.plain_model``."""
    model = robot.model
    shorts = [model.joints[i].shortname() for i in range(model.njoints)]
    if not any(s == "JointModelMimic" for s in shorts):
        return [model.joints[i] for i in range(model.njoints)]
    plain = robot.plain_model  # the same tree, mimic joints independent
    if list(plain.names) != list(model.names):  # pragma: no cover - built so by load_robot
        raise NotImplementedMethod(
            f"robot {robot.name!r}: cannot rebuild its mimic joints for loaded mode (the model "
            "without mimic joints has other joints)"
        )
    return [plain.joints[i] if shorts[i] == "JointModelMimic" else model.joints[i]
            for i in range(model.njoints)]


def _add_robot_joint(new, parent: int, jm, placement, name: str, src, i: int) -> int:
    """Add joint ``i`` of ``src`` (limits, friction, damping carried over)."""
    if src.joints[i].nv == 0:  # a mimic joint: no limits of its own in the source model
        return new.addJoint(parent, jm, placement, name)
    return add_joint_like(new, parent, jm, placement, name, src, jm.idx_q, jm.idx_v)


@lru_cache(maxsize=64)
def build_virtual_model(robot: Robot, frame: str | None = None,
                        split_at_masses: bool = False, subdivisions: int = 1,
                        without_inertia: tuple[str, ...] = ()) -> VirtualModel:
    """Build the extended model of ``robot`` for loads at ``frame`` (default: the tip frame).

    Parameters
    ----------
    robot : Robot
        With a stiffness spec giving every joint's stiffness (``inf`` for rigid).
    frame : str, optional
        Result frame; only the elements on the path from the base to it get virtual joints.
    split_at_masses, subdivisions
        How beam segments are cut (see :func:`~stiffkit.links.compliant_elements`).
    without_inertia : tuple of str
        Links whose URDF inertia is left out of the model (a beam that carries its own mass
        instead, :mod:`stiffkit.modal`).

    Returns
    -------
    VirtualModel
        Cached per robot and frame.

    Raises
    ------
    SpecMissing, FrameNotFound, NotImplementedMethod
    """
    frame = robot.tip_frame if frame is None else frame
    fid = robot.frame_id(frame)
    src = robot.model
    c = joint_compliances(robot)
    elements = compliant_elements(robot, frame, split_at_masses, subdivisions)
    by_joint: dict[int, list[Element]] = {}
    for e in elements:
        by_joint.setdefault(e.joint_id, []).append(e)
    jmodels = _joint_models(robot)

    new = pin.Model()
    new.name = src.name
    new.gravity = src.gravity
    new.inertias[0] = src.inertias[0]
    new_id = {0: 0}
    # stations[i]: (extended joint id, placement of the station frame in joint i's frame)
    stations: dict[int, list[tuple[int, pin.SE3]]] = {}
    velements: list[VirtualElement] = []

    def add_elements(i: int, st: list) -> list:
        """Virtual-joint chains of joint i's elements (joint 0: a beam on the base link)."""
        for e in by_joint.get(i, []):
            keep, K = _kept(e)
            parent, rel = st[-1][0], st[-1][1].actInv(e.placement)
            ids = []
            for d in keep:
                dof, jtype = VIRTUAL_DOFS[d]
                parent = new.addJoint(parent, jtype(), rel, f"{e.name}::{dof}")
                rel = pin.SE3.Identity()
                ids.append(parent)
            st.append((parent, e.placement) if keep else st[-1])
            velements.append(VirtualElement(e, keep, tuple(ids), _readonly(K)))
        return st

    stations[0] = add_elements(0, [(0, pin.SE3.Identity())])
    for i in range(1, src.njoints):
        pj, pM = stations[src.parents[i]][-1]
        placement = pM.actInv(src.jointPlacements[i])
        new_id[i] = _add_robot_joint(new, pj, jmodels[i], placement, src.names[i], src, i)
        stations[i] = add_elements(i, [(new_id[i], pin.SE3.Identity())])

    def station(i: int, point: np.ndarray, last: bool) -> tuple[int, pin.SE3]:
        return _pick_station(stations[i], by_joint.get(i, []), point, last)

    # each URDF link's own inertia rides at its own centre of mass (Pinocchio merges the links
    # welded to a joint); what the URDF parse does not cover keeps the merged remainder
    for i in range(1, src.njoints):
        for name, Y in joint_body_inertias(robot, i):
            if name not in without_inertia:
                j, M = station(i, np.asarray(Y.lever), last=False)
                new.appendBodyToJoint(j, Y, M.inverse())
    for k in range(1, len(src.frames)):
        f = src.frames[k]
        j, M = station(f.parentJoint, np.asarray(f.placement.translation), last=(k == fid))
        new.addFrame(pin.Frame(f.name, j, f.parentFrame, M.actInv(f.placement), f.type,
                               f.inertia), False)
    _carry_rotor_terms(new, src, new_id)
    vm = _assemble(robot, frame, fid, new, new_id, velements, c)
    object.__setattr__(vm, "stations", {i: tuple(st) for i, st in stations.items()})
    return vm


def joint_body_inertias(robot: Robot, joint_id: int) -> list[tuple[str, pin.Inertia]]:
    """The bodies moving with robot joint ``joint_id``: each URDF link's own inertia (mass
    [kg], centre of mass and rotational inertia [kg·m²] in the joint's frame), plus what of
    Pinocchio's merged ``model.inertias[joint_id]`` the URDF parse does not cover, named
    ``"<joint> (remainder)"`` (normally nothing). Massless links are left out."""
    rest = pin.Inertia(robot.model.inertias[joint_id])
    out = []
    for name, (Y, jid) in link_inertias(robot).items():
        if jid == joint_id and Y.mass > 0.0:
            out.append((name, Y))
            left = rest.mass - Y.mass > 1e-12 * max(Y.mass, 1.0)
            rest = rest - Y if left else pin.Inertia.Zero()
    if rest.mass > 1e-12:
        out.append((f"{robot.model.names[joint_id]} (remainder)", rest))
    return out


def _carry_rotor_terms(new, src, new_id: dict[int, int]) -> None:
    for attr in ("armature", "rotorInertia", "rotorGearRatio"):
        vec = np.array(getattr(new, attr), dtype=float)
        old = np.asarray(getattr(src, attr), dtype=float)
        for i in range(1, src.njoints):
            jo, jn = src.joints[i], new.joints[new_id[i]]
            if jo.nv:
                vec[jn.idx_v:jn.idx_v + jn.nv] = old[jo.idx_v:jo.idx_v + jo.nv]
        setattr(new, attr, vec)


def _assemble(robot, frame, fid, new, new_id, velements, c) -> VirtualModel:
    src = robot.model
    nv_ext = new.nv
    T = np.zeros((nv_ext, robot.nv))
    q_index = np.zeros(robot.nq, dtype=int)
    for j in robot.joints:
        jn = new.joints[new_id[j.id]]
        T[jn.idx_v, j.idx_v] = 1.0
        q_index[j.idx_q:j.idx_q + src.joints[j.id].nq] = range(jn.idx_q, jn.idx_q + jn.nq)
    mimic = []
    for name, leader in robot.mimic_joints.items():
        if not src.existJointName(name):
            continue
        i = src.getJointId(name)
        if src.joints[i].shortname() != "JointModelMimic":
            continue
        m = src.joints[i].extract()
        lead = robot.joint(leader)
        jm, jp = new.joints[new_id[i]], new.joints[new_id[lead.id]]
        if jm.nq != 1 or jp.nq != 1 or jm.nv != 1:
            raise NotImplementedMethod(
                f"loaded mode: mimic joint {name!r} (or its leader {leader!r}) is a continuous "
                "joint; only revolute and prismatic mimic joints are supported"
            )
        T[jm.idx_v, lead.idx_v] = float(m.scaling)
        mimic.append((jm.idx_q, jp.idx_q, float(m.scaling), float(m.offset)))
    free = np.flatnonzero(c > 0.0)
    names = [robot.joints[v].name for v in free]
    blocks = [np.diag(1.0 / c[free])] if free.size else []
    cols = [T[:, free]]
    for ve in velements:
        names += [f"{ve.element.name}::{VIRTUAL_DOFS[d][0]}" for d in ve.directions]
        sel = np.zeros((nv_ext, len(ve.joint_ids)))
        for k, jid in enumerate(ve.joint_ids):
            sel[new.joints[jid].idx_v, k] = 1.0
        cols.append(sel)
        if ve.directions:
            blocks.append(ve.stiffness)
    n = len(names)
    K = np.zeros((n, n))
    at = 0
    for b in blocks:
        K[at:at + len(b), at:at + len(b)] = b
        at += len(b)
    A = np.hstack(cols) if cols else np.zeros((nv_ext, 0))
    return VirtualModel(
        robot=robot, frame=frame, model=new, frame_id=fid,
        elements=tuple(velements), unknown_names=tuple(names), stiffness=_readonly(K),
        selection=_readonly(A), robot_tangent=_readonly(T),
        joint_unknowns=_readonly(free, dtype=int), robot_q_index=_readonly(q_index, dtype=int),
        mimic=tuple(mimic),
    )

