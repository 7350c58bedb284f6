r"""Method ``joints``: rigid links on elastic joints, the actuators held.

.. math:: M(q)\,\delta\ddot q + K_\theta\,\delta q = 0

over the joints with a finite spring (a rigid joint, ``stiffness = inf``, is a constraint: its
coordinate is removed, not given a huge spring). ``M(q)`` is Pinocchio's ``crba`` on the
robot's model (URDF inertias), with the links that have a beam carrying the beam's rigid mass
instead under ``mass="beams"``, the payload at the result frame's origin, and the reflected
armature on the diagonal (:mod:`.bodies`). ``M(q)`` must be regular on these coordinates: a
joint that moves no inertia raises :class:`~stiffkit.errors.MissingInertia`.
"""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..methods.joints import joint_compliances
from ..robot import Robot
from ..state import KinematicState
from .bodies import armature, beam_inertia, beam_links, rigid_bodies
from .system import System, tangent_flexibility

__all__ = ["joints_system", "modal_model"]


def modal_model(robot: Robot, frame: str, mass: str, payload: float):
    """The robot's Pinocchio model with the mass model's inertias (a copy when they differ)."""
    return _modal_model(robot, frame, mass, payload).model


@lru_cache(maxsize=32)
def _modal_model(robot: Robot, frame: str, mass: str, payload: float) -> ThreadData:
    return ThreadData(_build_model(robot, frame, mass, payload))


def _build_model(robot: Robot, frame: str, mass: str, payload: float):
    beams = beam_links(robot, mass)
    if not beams and payload == 0.0:
        return robot.model
    model = pin.Model(robot.model)
    for j, link in beams.items():
        if j == 0:
            continue
        Y = beam_inertia(robot, link)
        for _, Yb in rigid_bodies(robot, j, mass):
            Y = Y + Yb
        model.inertias[j] = Y
    if payload > 0.0:
        fr = model.frames[robot.frame_id(frame)]
        model.appendBodyToJoint(fr.parentJoint, pin.Inertia(payload, np.array(
            fr.placement.translation), np.zeros((3, 3))), pin.SE3.Identity())
    return model


class ThreadData:
    """Pinocchio data of one model, made once per thread (``createData`` of an extended model
    costs milliseconds); every algorithm used here overwrites what it reads."""

    def __init__(self, model):
        self.model = model
        self._local = threading.local()

    def get(self):
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data


def symmetric(M_upper: np.ndarray) -> np.ndarray:
    """Pinocchio's ``crba`` fills the upper triangle: the full symmetric matrix."""
    U = np.triu(M_upper)
    return U + np.triu(U, 1).T


def joints_system(robot: Robot, state: KinematicState, frame: str, reference_frame: str, *,
                  mass: str, payload: float, gravity: bool, use_armature: bool,
                  compliances: np.ndarray | None = None) -> System:
    """The ``joints`` modal system at ``state.q`` (module docstring); ``compliances`` are the
    joint compliances when the caller has them (:func:`~stiffkit.methods.joints.
    joint_compliances`)."""
    c = joint_compliances(robot) if compliances is None else compliances
    free = np.flatnonzero(c > 0.0)
    holder = _modal_model(robot, frame, mass, payload)
    model, data = holder.model, holder.get()
    M = symmetric(pin.crba(model, data, state.q)) + np.diag(armature(robot, use_armature))
    dg = None
    if gravity:
        dg = np.asarray(pin.computeGeneralizedGravityDerivatives(model, data, state.q))
        dg = dg[np.ix_(free, free)]
    if dg is None:  # a diagonal flexibility: the joint compliances
        cf = c[free]
        F, diagonal = np.diag(cf), cf
    else:
        F, diagonal = tangent_flexibility(np.diag(1.0 / c[free]), dg, f"robot {robot.name!r}"), \
            None
    J = state.frame_jacobian(frame, reference_frame)
    if free.size < robot.nv:
        J, M = J[:, free], M[np.ix_(free, free)]
    G = J @ F
    Q = np.zeros((robot.nv, free.size))
    Q[free] = F
    names, units = _names(robot, tuple(free))
    return System(names, units, F, M, G, Q, G @ J.T, massless_is_error=True,
                  extra={"free": free}, F_diagonal=diagonal)


@lru_cache(maxsize=64)
def _names(robot: Robot, free: tuple) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return (tuple(robot.joints[v].name for v in free),
            tuple(robot.joints[v].position_unit for v in free))
