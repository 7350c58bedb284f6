r"""Method ``vjm``: the virtual-joint model (:mod:`stiffkit.virtual_model`) as a modal model.

The extended Pinocchio model has, besides the robot joints, a chain of virtual joints at every
compliant element (a beam segment's end, a bearing) whose springs are the element's stiffness:
``K_z = diag(k_θ, K_e, ...)`` over the unknowns ``y`` (robot joints with a finite spring, then
the elements' kept directions; rigid joints and rigid directions are not coordinates at all).
Its mass matrix ``M_z = Aᵀ M_ext(z0) A`` is Pinocchio's ``crba`` with the bodies riding on the
right stations:

``mass="urdf"``
    each URDF link's inertia at its own centre of mass, the beam segments split at the point
    of the centre line nearest to it (``split_at_masses``); the beams are massless springs.
``mass="beams"``
    links with a beam carry ``ρ A`` per length instead: every beam segment is cut into
    ``beam_elements`` pieces, each piece's lumped mass (half at each end, a rigid body at the
    node) rides on its end stations; ``beam_mass="consistent"`` adds the difference between the
    consistent and the lumped element matrix, ``J_eᵀ (M_e − M_e^{lumped}) J_e`` with ``J_e`` the
    Jacobians of the piece's end nodes in its local axes (:mod:`.beam_mass`). The part of a
    centre line that carries nothing beyond it (an overhang past the last joint or tool point)
    is not elastic in ``vjm`` and rides rigidly on its root. The geometric stiffness of the
    beams' weight (``gravity=True``) uses the lumped node masses.

The reflected armature adds to ``M_z`` on the robot joint coordinates (:mod:`.bodies`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..robot import Robot
from ..virtual_model import VirtualModel, build_virtual_model
from .bodies import armature, beam_links, line_inertia, piece_mass
from .joints_model import ThreadData, symmetric
from .system import System, tangent_flexibility

__all__ = ["vjm_system", "vjm_modal_model", "VjmModalModel"]


@dataclass(frozen=True, eq=False)
class VjmModalModel:
    """The extended model with the mass model's bodies (cached per robot and options).

    ``consistent``: per beam piece ``(joint at a, a-node placement in it, joint at b, ΔM)``
    with ``ΔM`` the 12x12 consistent-minus-lumped local mass matrix.
    """

    vm: VirtualModel
    model: object
    consistent: tuple
    flexibility: np.ndarray
    datas: ThreadData

    def data(self):
        """Pinocchio data of :attr:`model` for this thread (made once: ``createData`` of an
        extended model costs milliseconds)."""
        return self.datas.get()


def _beam_piece_matrices(robot: Robot, e, beam_mass: str):
    """The lumped matrix of a beam piece and, for consistent mass, consistent minus lumped."""
    lumped = piece_mass(robot, e.owner, e.length, "lumped")
    if beam_mass != "consistent":
        return lumped, None
    return lumped, piece_mass(robot, e.owner, e.length, "consistent") - lumped


def _covered_tail(points: np.ndarray, covered: float) -> np.ndarray | None:
    """The polyline ``points`` past arc length ``covered`` [m] (None if nothing is left)."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arcs = np.concatenate([[0.0], np.cumsum(seg)])
    if arcs[-1] - covered <= 1e-9:
        return None
    k = int(np.searchsorted(arcs, covered, side="right") - 1)
    k = min(max(k, 0), len(points) - 2)
    t = (covered - arcs[k]) / seg[k] if seg[k] > 0 else 0.0
    start = points[k] + t * (points[k + 1] - points[k])
    return np.vstack([start, points[k + 1:]])


@lru_cache(maxsize=32)
def vjm_modal_model(robot: Robot, frame: str, mass: str, beam_mass: str, beam_elements: int,
                    payload: float) -> VjmModalModel:
    """The modal extended model (module docstring), cached."""
    from ..links import centre_line

    beams = beam_links(robot, mass)
    vm = build_virtual_model(robot, frame, True, int(beam_elements), tuple(sorted(
        beams.values())))
    model = pin.Model(vm.model)
    consistent = []
    by_joint: dict[int, list] = {}
    for ve in vm.elements:
        by_joint.setdefault(ve.element.joint_id, []).append(ve)
    for jid, link in beams.items():
        st = vm.stations[jid]
        covered = 0.0
        for k, ve in enumerate(by_joint.get(jid, [])):
            e = ve.element
            if e.kind != "link" or e.owner != link:
                continue
            covered += e.length
            lumped, delta = _beam_piece_matrices(robot, e, beam_mass)
            (ja, Pa), (jb, _) = st[k], st[k + 1]
            a_node = Pa.actInv(pin.SE3(e.placement.rotation, e.start))
            for joint, node, block in ((ja, a_node, lumped[:6, :6]),
                                       (jb, pin.SE3.Identity(), lumped[6:, 6:])):
                model.appendBodyToJoint(joint, pin.Inertia(
                    block[0, 0], np.zeros(3), block[3:, 3:]), node)
            if delta is not None:
                consistent.append((ja, a_node, jb, delta))
        tail = _covered_tail(centre_line(robot, link), covered)
        if tail is not None and jid > 0:
            Y = line_inertia(robot, link, tail)
            j, P = vm.station(jid, Y.lever)
            model.appendBodyToJoint(j, P.actInv(Y), pin.SE3.Identity())
    if payload > 0.0:
        fr = model.frames[vm.frame_id]
        model.appendBodyToJoint(fr.parentJoint, pin.Inertia(payload, np.array(
            fr.placement.translation), np.zeros((3, 3))), pin.SE3.Identity())
    return VjmModalModel(vm, model, tuple(consistent),
                         tangent_flexibility(np.asarray(vm.stiffness), None, robot.name),
                         ThreadData(model))


def _node_jacobian(model, data, joint: int, node: pin.SE3) -> np.ndarray:
    """Twist of a node rigidly on ``joint`` (placement ``node`` in its frame), node axes."""
    J = np.asarray(pin.getJointJacobian(model, data, joint, pin.LOCAL)).reshape(6, model.nv)
    return np.asarray(node.actionInverse) @ J


def _units(vm: VirtualModel) -> tuple[str, ...]:
    robot = vm.robot
    units = [robot.joints[int(v)].position_unit for v in vm.joint_unknowns]
    for ve in vm.elements:
        units += ["m" if d < 3 else "rad" for d in ve.directions]
    return tuple(units)


def vjm_system(robot: Robot, q: np.ndarray, frame: str, reference_frame: str, *, mass: str,
               payload: float, gravity: bool, use_armature: bool, beam_mass: str,
               beam_elements: int) -> System:
    """The ``vjm`` modal system at configuration ``q`` (module docstring)."""
    mm = vjm_modal_model(robot, frame, mass, beam_mass, beam_elements, payload)
    vm, model = mm.vm, mm.model
    A = np.asarray(vm.selection)
    z0 = vm.configuration(q)
    data = mm.data()
    M = A.T @ symmetric(pin.crba(model, data, z0)) @ A
    rf = pin.LOCAL if reference_frame == "LOCAL" else pin.LOCAL_WORLD_ALIGNED
    J = np.asarray(pin.computeFrameJacobian(model, data, z0, vm.frame_id, rf)).reshape(
        6, model.nv) @ A
    if mm.consistent:
        pin.computeJointJacobians(model, data, z0)
        for ja, a_node, jb, delta in mm.consistent:
            Je = np.vstack([_node_jacobian(model, data, ja, a_node),
                            _node_jacobian(model, data, jb, pin.SE3.Identity())]) @ A
            M += Je.T @ delta @ Je
    nj = vm.n_joint_unknowns
    M[np.arange(nj), np.arange(nj)] += armature(robot, use_armature)[vm.joint_unknowns]
    dg = None
    if gravity:
        dg = A.T @ np.asarray(pin.computeGeneralizedGravityDerivatives(model, data, z0)) @ A
    F = mm.flexibility if dg is None else tangent_flexibility(np.asarray(vm.stiffness), dg,
                                                               f"robot {robot.name!r}")
    G = J @ F
    Q = np.zeros((robot.nv, vm.n_unknowns))
    Q[vm.joint_unknowns] = F[:nj]
    extra = {"virtual_model": vm, "elements": [(ve.element, ve.directions, nj + k)
                                               for k, ve in _offsets(vm)]}
    return System(vm.unknown_names, _units(vm), F, 0.5 * (M + M.T), G, Q, G @ J.T,
                  extra=extra)


def _offsets(vm: VirtualModel):
    """``(offset of the element's first coordinate among the virtual ones, element)``."""
    at = 0
    for ve in vm.elements:
        yield at, ve
        at += len(ve.directions)

