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
from dataclasses import dataclass
from collections import deque
from itertools import repeat

import numpy as np
import pinocchio as pin

from ..core.compliance import joint_cartesian_compliance
from ..indices import scalar_indices
from ..links import compliant_elements
from ..methods.joints import joint_compliances
from ..robot import Robot

__all__ = ["MapKernel", "compute_block", "bare_jacobian_loop", "METHODS"]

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
    """

    method: str
    frame: str
    wrench: np.ndarray | None = None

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


def _gather(robot: Robot, data, q: np.ndarray, fid: int, joint_ids: tuple[int, ...]):
    """Loop over the samples: stacked Jacobians, frame positions, joint placements.

    Returns ``J`` (n, 6, nv) at the frame's origin with world axes (``LOCAL_WORLD_ALIGNED``),
    the frame position (n, 3) [m] and, for ``joint_ids``, the joint rotations (n, k, 3, 3) and
    origins (n, k, 3) [m] in the world frame.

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
    model = robot.model
    n, nv = len(q), model.nv
    parent = model.frames[fid].parentJoint
    ids = tuple(sorted(set(joint_ids) | {parent}))
    jview = _world_jacobian_view(data, nv)
    window = _placement_window(data, ids)
    if n == 0 or parent == 0 or robot.mimic_joints or jview is None or window is None:
        return _gather_loop(model, data, q, fid, joint_ids)
    wview = memoryview(window)
    cols = _supporting_columns(model, parent)
    cols = slice(None) if len(cols) == nv else cols  # a serial chain: every column supports it
    k = parent - ids[0]
    sel = [j - ids[0] for j in joint_ids]
    tf = np.array(model.frames[fid].placement.translation)
    J = np.empty((n, 6, nv))
    pos = np.empty((n, 3))
    rot = np.empty((n, len(sel), 3, 3))
    tra = np.empty((n, len(sel), 3))
    for a in range(0, n, _SUB_BLOCK):  # sub-blocks keep the transposes in cache
        b = min(a + _SUB_BLOCK, n)
        m = b - a
        buffer = io.BytesIO()
        write = buffer.write
        calls = map(pin.computeJointJacobians, repeat(model, m), repeat(data, m), q[a:b])
        deque(zip(calls, map(write, repeat(jview, m)), map(write, repeat(wview, m))), maxlen=0)
        record = np.frombuffer(buffer.getbuffer(), dtype=float).reshape(m, -1)
        # component-major copy: every step below is a contiguous vector operation
        rows = np.ascontiguousarray(record.T)
        JW = rows[:6 * nv].reshape(nv, 6, m)[cols]  # (column, [linear, angular], sample)
        se3 = rows[6 * nv:].reshape(-1, _SE3_DOUBLES, m)  # rotation column-major, translation
        # oMf = oMi[parent] * placement: R t_f + t, summed in Eigen's order
        Rp, tp = se3[k, :9], se3[k, 9:]
        px, py, pz = (((Rp[i] * tf[0] + Rp[3 + i] * tf[1]) + Rp[6 + i] * tf[2]) + tp[i]
                      for i in range(3))
        # getFrameJacobian(LOCAL_WORLD_ALIGNED): linear -= p x angular, supporting columns
        a0, a1, a2 = JW[:, 3], JW[:, 4], JW[:, 5]
        Jt = np.empty((nv, 6, m)) if isinstance(cols, slice) else np.zeros((nv, 6, m))
        Jt[cols, 0] = JW[:, 0] - (py * a2 - pz * a1)
        Jt[cols, 1] = JW[:, 1] - (pz * a0 - px * a2)
        Jt[cols, 2] = JW[:, 2] - (px * a1 - py * a0)
        Jt[cols, 3:] = JW[:, 3:]
        J[a:b] = Jt.transpose(2, 1, 0)
        pos[a:b, 0], pos[a:b, 1], pos[a:b, 2] = px, py, pz
        if sel:
            rot[a:b] = se3[sel, :9].reshape(-1, 3, 3, m).transpose(3, 0, 2, 1)
            tra[a:b] = se3[sel, 9:].transpose(2, 0, 1)
    return J, pos, rot, tra


#: Samples per pass of :func:`_gather`'s loop (its buffers stay in the CPU cache).
_SUB_BLOCK = 2048


def _gather_loop(model, data, q: np.ndarray, fid: int, joint_ids: tuple[int, ...]):
    """:func:`_gather` with a Python loop: ``computeJointJacobians``,
    ``updateFramePlacements`` and ``getFrameJacobian`` per sample, as
    :class:`~stiffkit.state.KinematicState` does (any model, any eigenpy)."""
    n, nv = len(q), model.nv
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = np.empty((n, 6, nv))
    pos = np.empty((n, 3))
    rot = np.empty((n, len(joint_ids), 3, 3))
    tra = np.empty((n, len(joint_ids), 3))
    for i in range(n):
        pin.computeJointJacobians(model, data, q[i])
        pin.updateFramePlacements(model, data)
        J[i] = np.reshape(pin.getFrameJacobian(model, data, fid, lwa), (6, nv))
        pos[i] = data.oMf[fid].translation
        for k, j in enumerate(joint_ids):
            rot[i, k] = data.oMi[j].rotation
            tra[i, k] = data.oMi[j].translation
    return J, pos, rot, tra


def _cross(p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``p × v`` over leading axes (..., 3), in Eigen's ``cross`` order of operations."""
    return np.stack([p[..., 1] * v[..., 2] - p[..., 2] * v[..., 1],
                     p[..., 2] * v[..., 0] - p[..., 0] * v[..., 2],
                     p[..., 0] * v[..., 1] - p[..., 1] * v[..., 0]], axis=-1)


def _add_elements(C, elements, joint_ids, rot, tra, pos) -> np.ndarray:
    r"""``C + Σ_e X_e C_e X_eᵀ`` (n, 6, 6) at the frame origin, world axes.

    Element by element, in the order of :func:`stiffkit.links.compliant_elements`, with the
    arithmetic of :func:`stiffkit.links.element_transform` (Pinocchio's SE3 product
    ``oMe = oMi · placement`` and action matrix ``[[R, [p]× R], [0, R]]``, ``p`` the element
    origin relative to the frame origin) followed by the same NumPy products as
    :func:`stiffkit.methods.vjm.vjm_compliance`, so that each sample equals the single call
    bit for bit.
    """
    n = len(C)
    slot = {j: k for k, j in enumerate(joint_ids)}
    X = np.zeros((n, 6, 6))
    for e in elements:
        Ri, ti = rot[:, slot[e.joint_id]], tra[:, slot[e.joint_id]]
        Re = np.array(e.placement.rotation)
        te = np.array(e.placement.translation)
        # oMe = oMi * placement (Eigen: rotation product, then R t + t)
        R = (Ri[:, :, 0, None] * Re[0] + Ri[:, :, 1, None] * Re[1]) + Ri[:, :, 2, None] * Re[2]
        t = ((Ri[:, :, 0] * te[0] + Ri[:, :, 1] * te[1]) + Ri[:, :, 2] * te[2]) + ti
        p = t - pos
        X[:, :3, :3] = R
        X[:, 3:, 3:] = R
        X[:, :3, 3:] = _cross(p[:, None, :], np.swapaxes(R, -1, -2)).swapaxes(-1, -2)
        Ce = X @ e.compliance @ np.swapaxes(X, -1, -2)
        Ce = 0.5 * (Ce + np.swapaxes(Ce, -1, -2))
        C = C + Ce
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
    model = robot.model
    data = model.createData()
    fid = robot.frame_id(kernel.frame)
    q = np.ascontiguousarray(q, dtype=float)
    c = joint_compliances(robot)
    elements = compliant_elements(robot, kernel.frame) if kernel.method == "vjm" else ()
    joint_ids = tuple(sorted({e.joint_id for e in elements}))
    J, pos, rot, tra = _gather(robot, data, q, fid, joint_ids)
    C = joint_cartesian_compliance(J, c)
    if elements:
        C = _add_elements(C, elements, joint_ids, rot, tra, pos)
    out = {"q": q, "compliance": C, "position": pos}
    out.update(scalar_indices(C))
    if kernel.wrench is not None:
        out["deflection"] = C @ kernel.wrench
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
