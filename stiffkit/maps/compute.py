r"""Batched kernels: the compliance of many configurations from stacked Jacobians.

For a block of ``n`` configurations the only per-sample work is Pinocchio's
``computeJointJacobians(model, data, q)`` (forward kinematics and the world-frame Jacobian
``data.J``), called from a C-level loop that copies ``data.J`` and the joint placements
``data.oMi`` into one buffer (:func:`_gather`). Everything else is numpy on the stack: the
frame's placement and its ``LOCAL_WORLD_ALIGNED`` Jacobian ``J`` (n, 6, nv), then

.. math:: C_s = J_s\,K_\theta^{-1} J_s^T \ (\text{joints}), \qquad
          C_s = J_s\,K_\theta^{-1} J_s^T + \sum_e X_{e,s}\,C_e\,X_{e,s}^T \ (\text{vjm}),

where, for the element ``e`` (:mod:`stiffkit.links`) fixed to joint ``i`` at placement
:math:`(R_e, p_e)` in the joint frame and the result frame F at :math:`p_F` in the world,

.. math:: R = R_i R_e,\quad p = R_i p_e + p_i - p_F,\qquad
          X = \begin{bmatrix} R & [p]_\times R \\ 0 & R \end{bmatrix}

(the twist transform from the element frame to F's origin with world axes,
``LOCAL_WORLD_ALIGNED``). The indices come from :func:`stiffkit.indices.scalar_indices` on the
stack.

Agreement with single calls: bit for bit. Every batched step repeats the floating-point
operations of the single call, in the same order: Pinocchio's ``updateFramePlacements``
(``oMf = oMi · placement``) and ``getFrameJacobian`` (``v_lin -= p × ω`` on the supporting
columns), the SE3 products and action matrices of :func:`stiffkit.links.element_transform`,
and the same NumPy products as :mod:`stiffkit.methods` (tests/test_maps.py compares with
``np.array_equal``). Models with mimic joints take a per-sample loop over those very
Pinocchio calls (:func:`_gather_loop`), equal by construction.
"""

from __future__ import annotations

import io
from collections import deque
from dataclasses import dataclass
from itertools import repeat
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..core.compliance import joint_cartesian_compliance
from ..indices import scalar_indices
from ..links import compliant_elements
from ..methods.joints import joint_compliances
from ..robot import Robot

__all__ = ["MapKernel", "compute_block", "bare_jacobian_loop", "FrameKinematics", "FrameBatch",
           "METHODS"]

#: Methods a map can use.
METHODS = ("joints", "vjm")


@dataclass(frozen=True, eq=False)
class MapKernel:
    """What to compute at every sample.

    Attributes
    ----------
    method : str
        ``joints`` or ``vjm``.
    frame : str
        Result frame (its origin is the tool point).
    wrench : ndarray (6,) or None
        Total external wrench ``[f; m]`` [N, N·m] at ``frame``'s origin with world axes
        (``LOCAL_WORLD_ALIGNED``), payload weight included; None gives no deflection.
    uncertainty : bool
        Also the standard deviations of the deflection and of ``k_min`` from the spec's
        ``[uncertainty]`` (:mod:`stiffkit.uncertainty.maps`).
    frequencies : bool
        Add the first natural frequency indices [Hz] (:mod:`stiffkit.modal.batch`), with
        ``payload`` [kg] at the frame's origin and the spec's reflected armature (``armature``);
        ``directions``: also the lowest along each world axis.
    stiffness : bool
        Compute the compliance and its indices (False: the frequencies only).
    """

    method: str
    frame: str
    wrench: np.ndarray | None = None
    uncertainty: bool = False
    frequencies: bool = False
    payload: float = 0.0
    armature: bool = True
    directions: bool = True
    stiffness: bool = True

    def __post_init__(self) -> None:
        if self.wrench is not None:
            w = np.array(self.wrench, dtype=float).reshape(6)
            w.setflags(write=False)
            object.__setattr__(self, "wrench", w)


def _is_view(getter) -> bool:
    """True when Pinocchio hands out a live view of its data (two calls share memory)."""
    a, b = getter(), getter()
    return a.ctypes.data == b.ctypes.data


_SE3_DOUBLES = 12  # an SE3 in data.oMi: rotation (3x3, column-major) then translation (3,)


def _placement_window(data, joint_ids: tuple[int, ...]) -> np.ndarray | None:
    """One read-only view over ``data.oMi[j0 .. j1]`` (doubles), or None if the layout differs.

    ``data.oMi`` is a contiguous ``std::vector`` of SE3 (12 doubles each, rotation stored
    column-major). When every checked address agrees with that layout, copying this single
    view per sample replaces two copies per joint; otherwise the caller copies joint by joint.
    """
    j0, j1 = joint_ids[0], joint_ids[-1]
    views = [data.oMi[j] for j in range(j0, j1 + 1)]
    if not all(_is_view(lambda v=v: v.rotation) and _is_view(lambda v=v: v.translation)
               for v in views):
        return None  # pragma: no cover - another eigenpy
    base = views[0].rotation
    start = base.ctypes.data
    for k, v in enumerate(views):
        r, t = v.rotation, v.translation
        if (r.ctypes.data != start + 8 * _SE3_DOUBLES * k or t.ctypes.data != r.ctypes.data + 72
                or r.strides != (8, 24) or t.strides != (8,)):
            return None  # pragma: no cover - another memory layout
    window = np.lib.stride_tricks.as_strided(base, shape=(len(views) * _SE3_DOUBLES,),
                                             strides=(8,), writeable=False)
    return window


def _world_jacobian_view(data, nv: int) -> memoryview | None:
    """A live, flat view of ``data.J`` (6, nv; column-major), or None if eigenpy copies it."""
    J = data.J
    if not _is_view(lambda: data.J) or J.shape != (6, nv) or J.strides != (8, 48):
        return None  # pragma: no cover - another eigenpy or memory layout
    return memoryview(np.lib.stride_tricks.as_strided(J, shape=(6 * nv,), strides=(8,),
                                                      writeable=False))


def _supporting_columns(model, joint_id: int) -> np.ndarray:
    """Velocity columns of the joints that move joint ``joint_id`` (its support, base excluded)."""
    cols = [model.joints[j].idx_v + k for j in model.supports[joint_id][1:]
            for k in range(model.joints[j].nv)]
    return np.array(sorted(cols), dtype=int)


class _Gathered(NamedTuple):
    """One sub-block of samples out of :func:`_gather`."""

    J: np.ndarray  # (m, 6, nv) at the frame origin, world axes
    pos: np.ndarray  # (m, 3) frame origin in the world [m]
    rot: np.ndarray  # (k, 3, 3, m) rotations of the requested joints (component-major)
    tra: np.ndarray  # (k, 3, m) origins of the requested joints [m] (component-major)

    @classmethod
    def empty(cls, m: int, nv: int, k: int) -> _Gathered:
        """Arrays for ``m`` samples, ``nv`` velocities and ``k`` requested joints."""
        return cls(np.empty((m, 6, nv)), np.empty((m, 3)), np.empty((k, 3, 3, m)),
                   np.empty((k, 3, m)))

    def rows(self, a: int, b: int) -> _Gathered:
        """Views of samples ``a .. b-1``."""
        return _Gathered(self.J[a:b], self.pos[a:b], self.rot[..., a:b], self.tra[..., a:b])


@dataclass(frozen=True, eq=False)
class _Plan:
    """What :func:`_gather` needs, prepared once per block of samples."""

    model: object
    data: object
    fid: int
    joint_ids: tuple[int, ...]
    views: tuple | None  # memoryviews of data.J and of data.oMi[ids[0] .. ids[-1]], or None
    cols: object  # supporting columns (an index array, or slice(None) for all)
    parent_slot: int  # the frame's joint in the placement window
    slots: list  # the requested joints in the placement window
    tf: np.ndarray  # the frame's translation in its joint's frame [m]


def _plan(robot: Robot, fid: int, joint_ids: tuple[int, ...]) -> _Plan:
    model = robot.model
    data = model.createData()
    parent = model.frames[fid].parentJoint
    ids = tuple(sorted(set(joint_ids) | {parent}))
    jview = _world_jacobian_view(data, model.nv)
    window = _placement_window(data, ids)
    views = None
    if not (parent == 0 or robot.mimic_joints or jview is None or window is None):
        views = (jview, memoryview(window))
    cols = _supporting_columns(model, parent)
    cols = slice(None) if len(cols) == model.nv else cols  # a serial chain: all columns
    return _Plan(model, data, fid, joint_ids, views, cols, parent - ids[0],
                 [j - ids[0] for j in joint_ids], np.array(model.frames[fid].placement.translation))


def _gather(plan: _Plan, q: np.ndarray, out: _Gathered) -> None:
    """Frame Jacobians, frame positions and joint placements of the samples ``q`` (m, nq).

    Writes into ``out`` (a :class:`_Gathered` of arrays for these samples): ``J`` (m, 6, nv)
    at the frame's origin with world axes (``LOCAL_WORLD_ALIGNED``), the frame position
    (m, 3) [m] and, for the plan's joints, their rotations and origins [m] in the world frame,
    component-major (samples last).

    Per sample, Pinocchio's ``computeJointJacobians`` (forward kinematics and the world-frame
    Jacobian ``data.J``, faster than ``computeFrameJacobian``) runs in a C-level ``map``, and
    ``zip`` appends, after each call, the bytes of ``data.J`` and of the placements
    ``data.oMi[j0..j1]`` to one buffer: no Python bytecode runs per sample. The frame's
    placement and its Jacobian then follow on the whole stack with the arithmetic of
    Pinocchio's ``updateFramePlacements`` and ``getFrameJacobian`` (``oMf = oMi · placement``,
    ``v_lin -= p × ω`` on the supporting columns), in the same order, so the result equals a
    single :class:`~stiffkit.state.KinematicState` bit for bit (tests/test_maps.py).
    Models with mimic joints, or another eigenpy memory layout, take :func:`_gather_loop`.
    """
    model, data = plan.model, plan.data
    m, nv = len(q), model.nv
    if m == 0 or plan.views is None:
        return _gather_loop(model, data, q, plan.fid, plan.joint_ids, out)
    jview, wview = plan.views
    cols = plan.cols
    buffer = io.BytesIO()
    write = buffer.write
    calls = map(pin.computeJointJacobians, repeat(model, m), repeat(data, m), q)
    deque(zip(calls, map(write, repeat(jview, m)), map(write, repeat(wview, m)), strict=True),
          maxlen=0)
    record = np.frombuffer(buffer.getbuffer(), dtype=float).reshape(m, -1)
    # component-major copy: every step below is a contiguous vector operation
    rows = np.ascontiguousarray(record.T)
    JW = rows[:6 * nv].reshape(nv, 6, m)[cols]  # (column, [linear, angular], sample)
    se3 = rows[6 * nv:].reshape(-1, _SE3_DOUBLES, m)  # rotation column-major, translation
    # oMf = oMi[parent] * placement: R t_f + t, summed in Eigen's order
    tf = plan.tf
    Rp, tp = se3[plan.parent_slot, :9], se3[plan.parent_slot, 9:]
    px, py, pz = (((Rp[i] * tf[0] + Rp[3 + i] * tf[1]) + Rp[6 + i] * tf[2]) + tp[i]
                  for i in range(3))
    # getFrameJacobian(LOCAL_WORLD_ALIGNED): linear -= p x angular, supporting columns
    a0, a1, a2 = JW[:, 3], JW[:, 4], JW[:, 5]
    Jt = np.empty((nv, 6, m)) if isinstance(cols, slice) else np.zeros((nv, 6, m))
    Jt[cols, 0] = JW[:, 0] - (py * a2 - pz * a1)
    Jt[cols, 1] = JW[:, 1] - (pz * a0 - px * a2)
    Jt[cols, 2] = JW[:, 2] - (px * a1 - py * a0)
    Jt[cols, 3:] = JW[:, 3:]
    out.J[...] = Jt.transpose(2, 1, 0)
    out.pos[:, 0], out.pos[:, 1], out.pos[:, 2] = px, py, pz
    if plan.joint_ids:
        sel = plan.slots
        out.rot[...] = se3[sel, :9].reshape(-1, 3, 3, m).transpose(0, 2, 1, 3)  # column-major
        out.tra[...] = se3[sel, 9:]


#: Samples per pass of the kernel (its buffers stay in the CPU cache).
_SUB_BLOCK = 2048


def _gather_loop(model, data, q: np.ndarray, fid: int, joint_ids: tuple[int, ...],
                 out: _Gathered) -> None:
    """:func:`_gather` with a Python loop: ``computeJointJacobians``,
    ``updateFramePlacements`` and ``getFrameJacobian`` per sample, as
    :class:`~stiffkit.state.KinematicState` does (any model, any eigenpy)."""
    nv = model.nv
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J, pos, rot, tra = out
    for i in range(len(q)):
        pin.computeJointJacobians(model, data, q[i])
        pin.updateFramePlacements(model, data)
        J[i] = np.reshape(pin.getFrameJacobian(model, data, fid, lwa), (6, nv))
        pos[i] = data.oMf[fid].translation
        for k, j in enumerate(joint_ids):
            rot[k, :, :, i] = data.oMi[j].rotation
            tra[k, :, i] = data.oMi[j].translation


def _add_elements(C, elements, joint_ids, g: _Gathered) -> np.ndarray:
    r"""``C + Σ_e X_e C_e X_eᵀ`` (m, 6, 6) at the frame origin, world axes.

    Element by element, in the order of :func:`stiffkit.links.compliant_elements`, with the
    arithmetic of :func:`stiffkit.links.element_transform` (Pinocchio's SE3 product
    ``oMe = oMi · placement`` and action matrix ``[[R, [p]× R], [0, R]]``, ``p`` the element
    origin relative to the frame origin, built component-major) followed by the same NumPy
    products as :func:`stiffkit.methods.vjm.vjm_compliance`, so that each sample equals the
    single call bit for bit.
    """
    m = len(C)
    slot = {j: k for k, j in enumerate(joint_ids)}
    pos = np.ascontiguousarray(g.pos.T)  # (3, m)
    Xc = np.zeros((6, 6, m))
    X = np.empty((m, 6, 6))
    Ce = np.empty((m, 6, 6))
    half = np.empty((m, 6, 6))
    for e in elements:
        Ri, ti = g.rot[slot[e.joint_id]], g.tra[slot[e.joint_id]]  # (3, 3, m), (3, m)
        Re = np.array(e.placement.rotation)
        te = np.array(e.placement.translation)
        # oMe = oMi * placement (Eigen: rotation product, then R t + t), entry by entry
        R = ((Ri[:, 0, None] * Re[0, :, None] + Ri[:, 1, None] * Re[1, :, None])
             + Ri[:, 2, None] * Re[2, :, None])
        p = (((Ri[:, 0] * te[0] + Ri[:, 1] * te[1]) + Ri[:, 2] * te[2]) + ti) - pos
        Xc[:3, :3] = R
        Xc[3:, 3:] = R
        # the action matrix's upper-right block, column by column: p x R[:, b]
        Xc[0, 3:] = p[1, None] * R[2] - p[2, None] * R[1]
        Xc[1, 3:] = p[2, None] * R[0] - p[0, None] * R[2]
        Xc[2, 3:] = p[0, None] * R[1] - p[1, None] * R[0]
        X[...] = Xc.transpose(2, 0, 1)
        np.matmul(X @ e.compliance, np.swapaxes(X, -1, -2), out=Ce)
        np.add(Ce, np.swapaxes(Ce, -1, -2), out=half)
        half *= 0.5
        C = C + half
    return C


def compute_block(robot: Robot, q: np.ndarray, kernel: MapKernel) -> dict[str, np.ndarray]:
    """The map's arrays for configurations ``q`` (n, nq).

    Returns
    -------
    dict of str to ndarray
        ``q`` (n, nq); ``compliance`` (n, 6, 6) [m/N, m/(N·m); rad/N, rad/(N·m)] at the frame
        origin, world axes; ``position`` (n, 3) [m] of the frame origin in the world (base)
        frame; every :func:`~stiffkit.indices.scalar_indices` entry (n,); and ``deflection``
        (n, 6) [m, rad] ``= C w`` when the kernel has a wrench.
    """
    fid = robot.frame_id(kernel.frame)
    q = np.ascontiguousarray(q, dtype=float)
    missing = ~np.all(np.isfinite(q), axis=1) if q.size else np.zeros(len(q), dtype=bool)
    if np.any(missing):
        return _with_missing(robot, q, missing, kernel)
    n = len(q)
    c = joint_compliances(robot)
    elements = compliant_elements(robot, kernel.frame) if kernel.method == "vjm" else ()
    joint_ids = tuple(sorted({e.joint_id for e in elements}))
    plan = _plan(robot, fid, joint_ids)
    # the Pinocchio loop and C in sub-blocks (their buffers stay in the CPU cache), the rest
    # on the whole block (fewer NumPy calls)
    g = _Gathered.empty(n, robot.nv, len(joint_ids))
    C = np.empty((n, 6, 6)) if kernel.stiffness else None
    for a in range(0, n, _SUB_BLOCK):
        b = min(a + _SUB_BLOCK, n)
        _gather(plan, q[a:b], g.rows(a, b))
        if C is not None:
            C[a:b] = joint_cartesian_compliance(g.J[a:b], c)
    out = {"q": q, "position": g.pos}
    if C is not None:
        if elements:
            C = _add_elements(C, elements, joint_ids, g)
        out["compliance"] = C
        out.update(scalar_indices(C))
        if kernel.wrench is not None:
            out["deflection"] = C @ kernel.wrench
        if kernel.uncertainty:
            from ..uncertainty.maps import sample_uncertainty

            def group_sum(els):
                return _add_elements(np.zeros((n, 6, 6)), els, joint_ids, g)

            out.update(sample_uncertainty(robot, kernel.method, kernel.frame, g.J, C,
                                          kernel.wrench, group_sum))
    if kernel.frequencies:
        from ..modal.batch import frequency_indices

        out.update(frequency_indices(robot, q, method=kernel.method, frame=kernel.frame,
                                     jacobians=g.J, payload=kernel.payload,
                                     armature=kernel.armature, directions=kernel.directions))
    return out


class FrameBatch(NamedTuple):
    """Kinematics of one frame at ``n`` configurations (:class:`FrameKinematics`).

    ``jacobian`` (n, 6, nv) at the frame origin with world axes (``LOCAL_WORLD_ALIGNED``),
    ``position`` (n, 3) [m] and ``rotation`` (n, 3, 3) of the frame in the world (base) frame,
    and the world rotations (k, 3, 3, n) and origins (k, 3, n) [m] of the requested joints,
    component-major (samples last).
    """

    jacobian: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    joint_rotations: np.ndarray
    joint_origins: np.ndarray


class FrameKinematics:
    """Batched forward kinematics of one frame: the map kernel's Pinocchio loop as a function.

    ``FrameKinematics(robot, frame, joint_ids)(q)`` runs :func:`_gather` (Pinocchio's
    ``computeJointJacobians`` per sample, the frame placement and Jacobian on the stack, equal
    to a single :class:`~stiffkit.state.KinematicState` bit for bit) on the configurations
    ``q`` (n, nq) and returns a :class:`FrameBatch`; the frame's rotation is
    ``R_joint · R_placement`` on the stack. Used by :mod:`stiffkit.task` (inverse kinematics,
    free-angle scans).
    """

    def __init__(self, robot: Robot, frame: str, joint_ids=()):
        self.robot = robot
        self.fid = robot.frame_id(frame)
        fr = robot.model.frames[self.fid]
        self.joint_ids = tuple(int(j) for j in joint_ids)
        self._parent = int(fr.parentJoint)
        ids = tuple(sorted(set(self.joint_ids) | {self._parent}))
        self._slots = [ids.index(j) for j in self.joint_ids]
        self._parent_slot = ids.index(self._parent)
        self._plan = _plan(robot, self.fid, ids)
        self._R_placement = np.array(fr.placement.rotation)

    def __call__(self, q) -> FrameBatch:
        q = np.ascontiguousarray(q, dtype=float).reshape(-1, self.robot.nq)
        n = len(q)
        k = len(self._plan.joint_ids)
        g = _Gathered.empty(n, self.robot.nv, k)
        for a in range(0, n, _SUB_BLOCK):
            b = min(a + _SUB_BLOCK, n)
            _gather(self._plan, q[a:b], g.rows(a, b))
        Rp = g.rot[self._parent_slot].transpose(2, 0, 1)  # (n, 3, 3)
        return FrameBatch(g.J, g.pos, Rp @ self._R_placement, g.rot[self._slots],
                          g.tra[self._slots])


def _with_missing(robot: Robot, q: np.ndarray, missing: np.ndarray, kernel: MapKernel) -> dict:
    """:func:`compute_block` where rows of ``q`` that are not finite (samples with no
    configuration, e.g. unreachable cells of a task-space map) give NaN in every array."""
    import pinocchio as pin

    keep = ~missing
    rows = q[keep] if np.any(keep) else np.array(pin.neutral(robot.model))[None]
    part = compute_block(robot, rows, kernel)
    out = {}
    for name, v in part.items():
        full = np.full((len(q),) + v.shape[1:], np.nan)
        if np.any(keep):
            full[keep] = v
        out[name] = full
    out["q"] = q
    return out


def bare_jacobian_loop(robot: Robot, q: np.ndarray, frame: str | None = None) -> None:
    """Only ``computeFrameJacobian`` over ``q`` (the benchmark's reference loop)."""
    model = robot.model
    data = model.createData()
    fid = robot.frame_id(frame or robot.tip_frame)
    jac = pin.computeFrameJacobian
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    q = np.ascontiguousarray(q, dtype=float)
    for i in range(len(q)):
        jac(model, data, q[i], fid, lwa)
