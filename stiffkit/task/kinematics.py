r"""Batched kinematics of one frame in joint coordinates, and a batched Newton IK solver.

Joint coordinates ``θ`` (one per velocity coordinate, ``nv``) [rad or m] are what the solver
moves; :meth:`Chain.configurations` maps them to Pinocchio configurations (a continuous joint's
angle becomes ``(cos θ, sin θ)``). Joints that do not move the frame stay where they start.

The Newton step (damped least squares, Levenberg–Marquardt with the damping of Sugihara 2011,
``λ² = ‖e‖²``) solves, per sample,

.. math:: \delta\theta = -J_e^T (J_e J_e^T + \lambda^2 I)^{-1} e

for the task error ``e`` with the position rows divided by the robot's length scale:

- a full pose: ``e = [p - p_d;\ \log(R R_d^T)]`` (world axes), ``J_e = J`` (the frame Jacobian,
  ``LOCAL_WORLD_ALIGNED``);
- a tool axis (5-DoF; rotation about the axis free): ``e = [p - p_d;\ R a - a_d]``,
  ``J_e = [J_v;\ -[R a]_\times J_\omega]`` (rank 5: ``[0; R a]`` is a left null vector, so the
  step never moves about the axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..maps.compute import FrameBatch, FrameKinematics
from ..maps.samplers import to_configurations
from ..robot import Robot
from .rotations import log3, skew

__all__ = ["Chain", "NewtonResult", "newton", "task_error"]

#: Batches smaller than this take a plain Pinocchio loop in :meth:`Chain.kinematics`.
_LOOP_BELOW = 48


class Chain:
    """One frame of a robot: batched kinematics, limits and joint-coordinate helpers.

    Parameters
    ----------
    robot : Robot
    frame : str, optional
        The task frame (default: the robot's tip frame).
    margin : float
        Keep every limited joint this far inside its limits [rad or m] (>= 0).

    Attributes
    ----------
    active : ndarray of int
        Joint-space indices of the joints that move the frame.
    lower, upper : ndarray (nv,)
        Limits shrunk by ``margin`` [rad or m]; ``±inf`` for continuous joints.
    angular : ndarray (nv,) of bool
        Revolute or continuous joints (angles are equivalent modulo 2π).
    length : float
        The robot's length scale [m] (position errors are divided by it).
    """

    def __init__(self, robot: Robot, frame: str | None = None, *, margin: float = 0.0):
        if not isinstance(robot, Robot):
            raise InputError(f"expected a Robot from stiffkit.load_robot, got "
                             f"{type(robot).__name__}")
        frame = robot.tip_frame if frame is None else frame
        fid = robot.frame_id(frame)
        margin = float(margin)
        if not (np.isfinite(margin) and margin >= 0.0):
            raise InputError(f"margin must be a non-negative number [rad or m], got {margin!r}")
        self.robot, self.frame, self.fid, self.margin = robot, frame, fid, margin
        model = robot.model
        support = set(model.supports[model.frames[fid].parentJoint])
        self.joints = tuple(j for j in robot.joints if j.id in support)
        if not self.joints:
            raise InputError(f"frame {frame!r} of {robot.name!r} is not moved by any joint")
        self.active = np.array([j.idx_v for j in self.joints], dtype=int)
        nv = robot.nv
        self.lower = np.full(nv, -np.inf)
        self.upper = np.full(nv, np.inf)
        self.angular = np.zeros(nv, dtype=bool)
        for j in robot.joints:
            self.angular[j.idx_v] = j.kind != "prismatic"
            if j.kind != "continuous":
                self.lower[j.idx_v], self.upper[j.idx_v] = j.lower + margin, j.upper - margin
                if self.lower[j.idx_v] > self.upper[j.idx_v]:
                    raise InputError(
                        f"margin {margin:g} {j.position_unit} leaves no range for joint "
                        f"{j.name!r} (limits [{j.lower:.6g}, {j.upper:.6g}])")
        self.length = float(robot.length_scale)
        self._scale = np.array([1.0 / self.length] * 3 + [1.0] * 3)
        self._fk = FrameKinematics(robot, frame, [j.id for j in self.joints])
        self._data = robot.model.createData()
        self._plain = robot.nq == robot.nv and all(
            j.kind != "continuous" and j.idx_q == j.idx_v for j in robot.joints) and len(
            robot.joints) == robot.nq

    # ----------------------------------------------------------------- coordinates
    def configurations(self, theta) -> np.ndarray:
        """Configurations (n, nq) from joint coordinates (n, nv) [rad or m]."""
        if self._plain:  # q and θ coincide (no continuous joints, every coordinate a joint's)
            return np.ascontiguousarray(np.atleast_2d(theta), dtype=float)
        return to_configurations(self.robot, np.asarray(theta, dtype=float))

    def coordinates(self, q) -> np.ndarray:
        """Joint coordinates (n, nv) [rad or m] of configurations (n, nq) (or nv angles)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        robot = self.robot
        if q.shape[1] == robot.nv and robot.nq != robot.nv:
            return q.copy()
        if q.shape[1] != robot.nq:
            raise InputError(f"q has {q.shape[1]} values but robot {robot.name!r} needs "
                             f"{robot.nq} ({', '.join(robot.joint_names)})")
        theta = np.empty((len(q), robot.nv))
        for j in robot.joints:
            if j.kind == "continuous":
                theta[:, j.idx_v] = np.arctan2(q[:, j.idx_q + 1], q[:, j.idx_q])
            else:
                theta[:, j.idx_v] = q[:, j.idx_q]
        return theta

    def kinematics(self, theta, *, joints: bool = True) -> FrameBatch:
        """Frame Jacobians (LOCAL_WORLD_ALIGNED), positions [m], rotations and (with
        ``joints``) the active joints' placements at joint coordinates ``theta`` (n, nv).

        Small batches without joint placements take a plain loop over Pinocchio's
        ``computeJointJacobians``, ``updateFramePlacement`` and ``getFrameJacobian`` (the
        batched kernel's set-up costs more than the loop below about 48 samples).
        """
        q = self.configurations(theta)
        if joints or len(q) >= _LOOP_BELOW:
            return self._fk(q)
        model, data, fid = self.robot.model, self._data, self.fid
        n, nv = len(q), model.nv
        J, R, p = np.empty((n, 6, nv)), np.empty((n, 3, 3)), np.empty((n, 3))
        cjj, ufp, gfj = pin.computeJointJacobians, pin.updateFramePlacement, pin.getFrameJacobian
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for i in range(n):
            cjj(model, data, q[i])
            M = ufp(model, data, fid)
            J[i] = gfj(model, data, fid, lwa)
            R[i] = M.rotation
            p[i] = M.translation
        return FrameBatch(J, p, R, None, None)

    def random(self, n: int, rng) -> np.ndarray:
        """``n`` joint coordinates drawn uniformly within the limits (angles without finite
        limits in ``[-π, π)``; inactive joints at 0 or the middle of their range)."""
        lo = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, np.pi)
        theta = np.tile(np.clip(0.0, lo, hi), (n, 1))
        u = rng.random((n, len(self.active)))
        theta[:, self.active] = lo[self.active] + (hi - lo)[self.active] * u
        return theta

    # ----------------------------------------------------------------- limits
    def representative(self, theta, near=None) -> tuple[np.ndarray, np.ndarray]:
        """The 2π-equivalent of every angle that lies within the limits, nearest ``near``.

        Returns ``(theta', within)``: ``theta'`` (n, nv) and ``within`` (n,) True where every
        joint has an equivalent within its (margin-shrunk) limits. Prismatic joints are only
        checked. ``near`` (nv,) defaults to 0.
        """
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        ref = np.zeros(theta.shape[1]) if near is None else np.asarray(near, dtype=float)
        two_pi = 2.0 * np.pi
        k0 = np.round((ref - theta) / two_pi)
        best = np.where(self.angular, theta + two_pi * k0, theta)
        ok = (best >= self.lower - 1e-12) & (best <= self.upper + 1e-12)
        for dk in (-1.0, 1.0, -2.0, 2.0):
            cand = theta + two_pi * (k0 + dk)
            inside = self.angular & ~ok & (cand >= self.lower - 1e-12) & (cand <= self.upper
                                                                          + 1e-12)
            best = np.where(inside, cand, best)
            ok = ok | inside
        within = np.all(ok | ~np.isfinite(theta), axis=1) & np.all(np.isfinite(theta), axis=1)
        return best, within

    def wrapped_difference(self, a, b) -> np.ndarray:
        """``a - b`` with angles wrapped to ``(-π, π]`` (broadcasting)."""
        d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
        return np.where(self.angular, (d + np.pi) % (2 * np.pi) - np.pi, d)

    def limit_violation(self, theta) -> list[str]:
        """Human-readable ``joint (value vs limit)`` for every joint of ``theta`` (nv,) that has
        no 2π-equivalent within its limits."""
        rep, _ = self.representative(theta[None, :])
        out = []
        for j in self.joints:
            v = rep[0, j.idx_v]
            lo, hi = self.lower[j.idx_v], self.upper[j.idx_v]
            if v < lo - 1e-12:
                out.append(f"{j.name} ({v:.4g} < {lo:.4g} {j.position_unit})")
            elif v > hi + 1e-12:
                out.append(f"{j.name} ({v:.4g} > {hi:.4g} {j.position_unit})")
        return out

    def sigma_min(self, jacobian) -> np.ndarray:
        """Smallest singular value (n,) of the frame Jacobians (n, 6, nv) over the active
        joints [m/rad rows and rad/rad rows, SI]."""
        J = np.asarray(jacobian)[..., self.active]
        return np.linalg.svd(J, compute_uv=False)[..., -1]


def task_error(batch: FrameBatch, p_d, R_d, axis=None) -> tuple[np.ndarray, np.ndarray]:
    """Task error ``e`` (n, 6) [m, rad or 1] and its Jacobian ``J_e`` (n, 6, nv) (module
    docstring); ``axis`` (3,) is the free axis in the frame's coordinates, or None."""
    p, R, J = batch.position, batch.rotation, batch.jacobian
    e = np.empty((len(p), 6))
    e[:, :3] = p - p_d
    if axis is None:
        e[:, 3:] = log3(R @ np.swapaxes(R_d, -1, -2))
        return e, J
    a = R @ axis
    a_d = R_d @ axis
    e[:, 3:] = a - a_d
    Je = np.empty_like(J)
    Je[:, :3] = J[:, :3]
    Je[:, 3:] = -skew(a) @ J[:, 3:]
    return e, Je


@dataclass
class NewtonResult:
    """Outcome of :func:`newton` per sample.

    ``theta`` (n, nv); ``converged`` (n,); ``position_error`` [m] and ``rotation_error`` [rad]
    (n,) at the last iterate (the angle between the axes for a 5-DoF task); ``batch``: the frame
    kinematics at the last iterate; ``iterations`` (n,).
    """

    theta: np.ndarray
    converged: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    jacobian: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    iterations: np.ndarray


def _errors(e: np.ndarray, axis) -> tuple[np.ndarray, np.ndarray]:
    sq = e * e
    ep = np.sqrt(sq[:, 0] + sq[:, 1] + sq[:, 2])
    n = np.sqrt(sq[:, 3] + sq[:, 4] + sq[:, 5])
    er = n if axis is None else 2.0 * np.arcsin(np.clip(0.5 * n, 0.0, 1.0))
    return ep, er


def newton(chain: Chain, theta0, p_d, R_d, *, axis=None, tol: float = 1e-11,
           max_iter: int = 60, max_step: float = 0.5, damping: float = 1.0) -> NewtonResult:
    """Damped Newton (Levenberg–Marquardt) IK for many samples at once (module docstring).

    Parameters
    ----------
    theta0 : (n, nv) starts [rad or m]
    p_d : (n, 3) or (3,) target positions [m]; R_d : (n, 3, 3) or (3, 3) target rotations.
    axis : (3,) free axis in the frame's coordinates (5-DoF task) or None (full pose).
    tol : position [m] and rotation [rad] tolerance of convergence.
    max_step : largest joint step per iteration [rad or m].
    damping : factor on the Levenberg–Marquardt damping ``λ² = ‖e‖²`` (scaled error).
    """
    theta = np.array(theta0, dtype=float, copy=True)
    n, nv = theta.shape
    p_d = np.broadcast_to(np.asarray(p_d, dtype=float), (n, 3))
    R_d = np.broadcast_to(np.asarray(R_d, dtype=float), (n, 3, 3))
    out = NewtonResult(theta, np.zeros(n, bool), np.full(n, np.inf), np.full(n, np.inf),
                       np.full((n, 6, nv), np.nan), np.full((n, 3), np.nan),
                       np.full((n, 3, 3), np.nan), np.zeros(n, int))
    rows = np.arange(n)
    s = chain._scale
    eye = np.eye(6)
    for it in range(max_iter + 1):
        b = chain.kinematics(theta[rows], joints=False)
        e, Je = task_error(b, p_d[rows], R_d[rows], axis)
        ep, er = _errors(e, axis)
        done = (ep <= tol) & (er <= tol)
        fin = done | ~(np.isfinite(ep) & np.isfinite(er)) if it < max_iter else np.ones_like(done)
        if np.any(fin):
            r = rows[fin]
            out.converged[r] = done[fin]
            out.position_error[r], out.rotation_error[r] = ep[fin], er[fin]
            out.jacobian[r], out.position[r] = b.jacobian[fin], b.position[fin]
            out.rotation[r], out.iterations[r] = b.rotation[fin], it
            keep = ~fin
            rows, e, Je = rows[keep], e[keep], Je[keep]
        if rows.size == 0:
            break
        es = e * s
        Js = Je * s[:, None]
        JsT = np.swapaxes(Js, 1, 2)
        lam2 = damping * np.minimum(np.einsum("ij,ij->i", es, es), 1.0) + 1e-14
        A = Js @ JsT
        A += lam2[:, None, None] * eye
        try:
            x = np.linalg.solve(A, es[:, :, None])
        except np.linalg.LinAlgError:  # pragma: no cover - lam2 > 0 keeps A regular
            x = np.linalg.pinv(A) @ es[:, :, None]
        step = (JsT @ x)[:, :, 0]
        big = np.max(np.abs(step), axis=1)
        if np.any(big > max_step):
            step *= np.minimum(1.0, max_step / big)[:, None]
        theta[rows] -= step
    out.theta = theta
    return out
