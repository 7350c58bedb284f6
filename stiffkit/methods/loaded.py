r"""Loaded mode: the nonlinear static equilibrium of a robot under a large dead load.

The robot with its compliant elements is the extended model of :mod:`stiffkit.virtual_model`:
unknowns ``y`` (robot joints with a spring, then the virtual coordinates of beams and bearings),
stiffness ``K_z``, configuration ``z(y) = integrate(z0, A y)``. A wrench ``w = [f; m]``
[N, N·m] *fixed in the world* (a dead load: its direction does not turn with the tool) acts at
the material point at ``frame``'s origin, which moves with the structure. Equilibrium:

.. math:: r(y) = K_z\,y - J_z(y)^T w = 0, \qquad J_z = J_{ext}(z)\,A,

with ``J_ext`` Pinocchio's frame Jacobian in ``LOCAL_WORLD_ALIGNED`` (origin at the deflected
frame, world axes) and ``w`` in world axes. Newton's method uses the equilibrium's own tangent

.. math:: K_t = K_z - K_F, \qquad K_F[i, k] = \sum_r w_r\,\frac{\partial J_z[r, i]}{\partial y_k}
          = A^T \Big(\sum_r w_r H_r\Big) A,

where ``H[r, a, b] = ∂J_ext[r, a]/∂z_b`` is Pinocchio's kinematic Hessian of the frame in
``LOCAL_WORLD_ALIGNED`` (:func:`frame_hessian`). ``K_F`` is symmetric for a pure force (it is
the Hessian of ``f·p(y)``); a world-fixed moment is not conservative in 3D and makes it
non-symmetric. ``computeStaticTorqueDerivatives`` would treat the load as a follower load, which
is why the Hessian is used here.

The tangent Cartesian compliance ``C_t = J_z K_t⁻¹ J_zᵀ`` at the equilibrium maps a small change
of the wrench to the small twist of the *deflected* frame: ``δx = C_t δw``.

Reference frames (:mod:`stiffkit.frames`), with ``(R0, p0)`` the frame's unloaded placement and
``(R*, p*)`` the deflected one: for ``LOCAL_WORLD_ALIGNED`` the wrench, the displacement
``[p* - p0; log3(R* R0ᵀ)]`` and ``C_t`` are in world axes; for ``LOCAL`` the wrench is given in
the *initial* frame axes (``w_world = diag(R0, R0) w``, then held fixed in the world), the
displacement is rotated into them (``diag(R0ᵀ, R0ᵀ)``) and ``C_t`` is expressed in the
*deflected* frame's axes, ``diag(R*ᵀ, R*ᵀ) C_t diag(R*, R*)``. Example: a 2R arm in the xy plane
under ``f = (0, -100, 0)`` N world-aligned keeps that force along world -y however far it bends.

Stability: the equilibrium is kept only where ``K_t`` is positive definite (checked on the
spring-normalised ``D^{-1/2} K_t D^{-1/2}``, ``D = diag(K_z)``). Where Newton fails at full load,
or the full-load equilibrium is unstable, the load is applied in steps ``λ w`` from ``λ = 0``,
a step being kept only where Newton reaches a stable equilibrium (else it is halved); losing
positive definiteness on that path raises :class:`LoadedInstability`. Load control does not
follow a path past a limit point, and next to an almost perfect bifurcation the post-buckling
branch it lands on is the one round-off picks: read ``min_eigenvalue``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from .._arrays import readonly as _readonly
from ..core.compliance import compliance_rank
from ..errors import InputError, LoadedInstability, LoadedNotConverged, NotImplementedMethod
from ..frames import LOCAL, LOCAL_WORLD_ALIGNED, as_reference_frame
from ..results import CartesianStiffness, Deflection
from ..robot import Robot
from ..state import as_configuration, as_wrench
from ..virtual_model import VirtualModel, build_virtual_model

__all__ = ["LoadedEquilibrium", "LoadedInstability", "LoadedNotConverged",
           "loaded_equilibrium", "geometric_stiffness", "frame_hessian"]

_EIG_TOL = 1e-10      # spring-normalised eigenvalue at or below which K_t is not PD
_SNAP_EIG = 1e-3      # ... below which a Newton failure at a tiny load step is a limit point
_MIN_STEP = 1e-4      # smallest load-factor step of the continuation
_MAX_STEPS = 2000     # most accepted load steps




def _rotate(R: np.ndarray) -> np.ndarray:
    """``diag(R, R)`` for 6-vectors ``[linear; angular]``."""
    X = np.zeros((6, 6))
    X[:3, :3] = X[3:, 3:] = R
    return X


@dataclass(frozen=True)
class LoadedEquilibrium:
    r"""The equilibrium of a robot under a dead wrench, with its tangent stiffness.

    Attributes
    ----------
    displacement : ndarray (6,)
        Nonlinear displacement of ``frame`` [m, rad]: ``[p* - p0; log3(R* R0ᵀ)]`` in world axes
        for ``LOCAL_WORLD_ALIGNED``; rotated into the *initial* frame axes (``R0ᵀ`` applied to
        both parts, the rotation is then ``log3(R0ᵀ R*)``) for ``LOCAL``.
    wrench : ndarray (6,)
        The wrench as given [N, N·m]: world axes (``LOCAL_WORLD_ALIGNED``) or the frame's
        initial axes (``LOCAL``); held fixed in the world while the frame moves.
    wrench_world : ndarray (6,)
        The same wrench in world axes.
    compliance : ndarray (6, 6)
        Tangent compliance ``C_t = J_z K_t⁻¹ J_zᵀ`` [m/N, ...] of the deflected frame: origin at
        the deflected frame, axes of the world (``LOCAL_WORLD_ALIGNED``) or of the deflected
        frame (``LOCAL``); ``δx = C_t δw`` in those axes.
    tangent_stiffness : ndarray (n, n)
        ``K_t = K_z - K_F`` over the unknowns (``unknown_names``) [N·m/rad, N/m, ...].
    joint_deflection : ndarray (nv,)
        Robot-joint part of ``z* - z0`` [rad or m] (0 for rigid joints).
    virtual_deflection : ndarray (n - joints,)
        Virtual coordinates ``u*`` of the elements [m, rad], in their element frames.
    joint_torque : ndarray (nv,)
        ``J(z*)ᵀ w`` [N·m or N] carried by each robot joint (the spring torque where it has one).
    z, z0 : ndarray (nq_ext,)
        Extended configuration at equilibrium and unloaded.
    q, q_deflected : ndarray (nq,)
        Robot configuration unloaded and at equilibrium [rad or m].
    placement0, placement : ndarray (4, 4)
        Homogeneous transform frame → world, unloaded and deflected [m].
    iterations : int
        Newton iterations, all load steps (and rejected attempts) together.
    load_steps : int
        Load steps (1 when Newton converged at full load).
    residual_norm : float
        ``‖D^{-1/2} r‖ / ‖D^{-1/2} f_max‖`` at the solution (``f_max`` bounds the generalized
        force the wrench can exert per unknown), dimensionless.
    min_eigenvalue : float
        Smallest eigenvalue (real part) of ``D^{-1/2} K_t D^{-1/2}``, ``D = diag(K_z)`` (> 0).
    frame, reference_frame, robot : str
    unknown_names : tuple of str
    """

    displacement: np.ndarray
    wrench: np.ndarray
    wrench_world: np.ndarray
    compliance: np.ndarray
    tangent_stiffness: np.ndarray
    joint_deflection: np.ndarray
    virtual_deflection: np.ndarray
    joint_torque: np.ndarray
    z: np.ndarray
    z0: np.ndarray
    q: np.ndarray
    q_deflected: np.ndarray
    placement0: np.ndarray
    placement: np.ndarray
    iterations: int
    load_steps: int
    residual_norm: float
    min_eigenvalue: float
    frame: str
    reference_frame: str
    robot: str
    unknown_names: tuple[str, ...]
    virtual_model: VirtualModel = field(compare=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("displacement", "wrench", "wrench_world", "compliance", "tangent_stiffness",
                     "joint_deflection", "virtual_deflection", "joint_torque", "z", "z0", "q",
                     "q_deflected", "placement0", "placement"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    def __repr__(self) -> str:
        return (f"LoadedEquilibrium({self.robot!r}, frame={self.frame!r}, "
                f"reference_frame={self.reference_frame!r}, displacement="
                f"{np.array2string(self.displacement, precision=4)}, "
                f"iterations={self.iterations}, load_steps={self.load_steps})")

    @property
    def translation(self) -> np.ndarray:
        """Translational part of the displacement [m]."""
        return self.displacement[:3]

    @property
    def rotation(self) -> np.ndarray:
        """Rotational part of the displacement [rad]."""
        return self.displacement[3:]

    def cartesian(self) -> CartesianStiffness:
        """The tangent compliance as a :class:`CartesianStiffness` (method ``vjm``, loaded)."""
        C = self.compliance
        return CartesianStiffness(
            compliance=C, rank=compliance_rank(C, self.virtual_model.robot.length_scale),
            frame=self.frame, reference_frame=self.reference_frame, q=self.q, method="vjm",
            robot=self.robot,
            details={"loaded": True, "q_deflected": self.q_deflected, "equilibrium": self},
        )

    def to_deflection(self) -> Deflection:
        """A :class:`Deflection` holding the nonlinear displacement and the tangent compliance."""
        return Deflection(self.displacement, self.wrench, self.cartesian(), self.joint_torque,
                          self.joint_deflection)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "robot": self.robot, "frame": self.frame, "reference_frame": self.reference_frame,
            "loaded": True, "q": self.q.tolist(), "q_deflected": self.q_deflected.tolist(),
            "wrench": self.wrench.tolist(), "deflection": self.displacement.tolist(),
            "compliance": self.compliance.tolist(),
            "joint_deflection": self.joint_deflection.tolist(),
            "joint_torque": self.joint_torque.tolist(), "iterations": self.iterations,
            "load_steps": self.load_steps, "residual_norm": self.residual_norm,
            "min_eigenvalue": self.min_eigenvalue,
        }


# ------------------------------------------------------------------------------ Hessian terms
def frame_hessian(model, data, frame_id: int) -> np.ndarray:
    """Kinematic Hessian of a frame in ``LOCAL_WORLD_ALIGNED``, ``H[r, i, k] = ∂J[r, i]/∂q_k``.

    Requires ``computeJointJacobians``, ``computeJointKinematicHessians`` and
    ``updateFramePlacements`` on ``data`` first. Pinocchio 4.1 returns a (6, nv, nv) array whose
    memory is column-major although it reports C order; this undoes it.
    """
    H = pin.getFrameKinematicHessian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
    nv = model.nv
    return np.asarray(H).reshape(-1).reshape((6, nv, nv), order="F")


def _frame_terms(vm: VirtualModel, data, z: np.ndarray):
    """Frame placement, ``J_ext`` (6, nv_ext) and ``H`` (6, nv_ext, nv_ext) in LWA at ``z``."""
    model = vm.model
    pin.computeJointJacobians(model, data, z)
    pin.computeJointKinematicHessians(model, data)
    pin.updateFramePlacements(model, data)
    J = np.asarray(pin.getFrameJacobian(model, data, vm.frame_id, pin.LOCAL_WORLD_ALIGNED))
    return pin.SE3(data.oMf[vm.frame_id]), J.reshape(6, model.nv), frame_hessian(
        model, data, vm.frame_id)


def geometric_stiffness(vm: VirtualModel, z, wrench_world) -> np.ndarray:
    r"""``K_F[i, k] = Σ_r w_r ∂J_z[r, i]/∂y_k`` (n, n) for a dead wrench at ``vm.frame``.

    Parameters
    ----------
    vm : VirtualModel
    z : array-like (nq_ext,)
        Extended configuration.
    wrench_world : array-like (6,)
        ``[f; m]`` [N, N·m] at the frame's origin in world axes.

    Returns
    -------
    ndarray (n, n)
        [N·m/rad, N/m, N, N·m] — the load's share of the tangent, ``K_t = K_z - K_F``.
    """
    _, _, H = _frame_terms(vm, vm.model.createData(), np.asarray(z, dtype=float))
    A = vm.selection
    return A.T @ np.tensordot(np.asarray(wrench_world, dtype=float), H, axes=1) @ A


# ------------------------------------------------------------------------------ solver
@dataclass
class _Point:
    y: np.ndarray
    lam: float
    z: np.ndarray
    placement: pin.SE3
    J_ext: np.ndarray
    J: np.ndarray
    r: np.ndarray
    Kt: np.ndarray
    res: float


def _is_symmetric(M: np.ndarray) -> bool:
    return bool(np.linalg.norm(M - M.T) <= 1e-10 * max(np.linalg.norm(M), 1e-300))


class _Solver:
    def __init__(self, vm: VirtualModel, z0: np.ndarray, w: np.ndarray, tol: float,
                 max_iter: int, gravity: bool = False):
        self.vm, self.z0, self.w, self.tol, self.max_iter = vm, z0, w, tol, max_iter
        self.gravity = gravity
        self.data = vm.model.createData()
        self.K = np.asarray(vm.stiffness)
        self.s = 1.0 / np.sqrt(np.diag(self.K))
        n, nj = vm.n_unknowns, vm.n_joint_unknowns
        self.base = np.zeros(n)  # coordinate values at z0, for the round-off (stagnation) test
        for k, v in enumerate(vm.joint_unknowns[:nj]):
            j = vm.robot.joints[int(v)]
            self.base[k] = np.pi if j.kind == "continuous" else abs(z0[vm.robot_q_index[j.idx_q]])
        self.iterations = 0
        self.steps = 1

    def evaluate(self, y: np.ndarray, lam: float) -> _Point:
        z = self.vm.integrate(self.z0, y)
        M, J_ext, H = _frame_terms(self.vm, self.data, z)
        A, wl = self.vm.selection, lam * self.w
        J = J_ext @ A
        f = J.T @ wl
        Kt = self.K - A.T @ np.tensordot(wl, H, axes=1) @ A
        g_force = np.zeros_like(f)
        if self.gravity and lam != 0.0:
            # self-weight of the extended model's bodies (lumped at their centres of mass):
            # generalised force −g(z), its tangent ∂g/∂z (Pinocchio's analytical derivatives)
            model = self.vm.model
            g = pin.computeGeneralizedGravity(model, self.data, z)
            dg = pin.computeGeneralizedGravityDerivatives(model, self.data, z)
            g_force = -lam * (A.T @ g)
            f = f + g_force
            Kt = Kt + lam * (A.T @ np.asarray(dg) @ A)
        r = self.K @ y - f
        lin, ang = np.linalg.norm(J[:3], axis=0), np.linalg.norm(J[3:], axis=0)
        f_max = self.s * (lin * np.linalg.norm(wl[:3]) + ang * np.linalg.norm(wl[3:]))
        scale = max(float(np.linalg.norm(f_max)), float(np.linalg.norm(self.s * g_force)))
        res = float(np.linalg.norm(self.s * r)) / (scale if scale > 0.0 else 1.0)
        if _is_symmetric(Kt * self.s[:, None] * self.s[None, :]):
            Kt = 0.5 * (Kt + Kt.T)
        return _Point(y, lam, z, M, J_ext, J, r, Kt, res)

    def min_eigenvalue(self, Kt: np.ndarray) -> float:
        if Kt.size == 0:
            return float("inf")
        S = Kt * self.s[:, None] * self.s[None, :]
        if _is_symmetric(S):
            return float(np.linalg.eigvalsh(0.5 * (S + S.T))[0])
        return float(np.min(np.linalg.eigvals(S).real))

    def newton(self, y: np.ndarray, lam: float) -> tuple[_Point, bool]:
        """Newton from ``y`` at load factor ``lam``; returns (last point, converged)."""
        p = self.evaluate(y, lam)
        first = max(p.res, self.tol)
        for _ in range(self.max_iter):
            if p.res <= self.tol:
                return p, True
            try:
                dy = np.linalg.solve(p.Kt, -p.r)
            except np.linalg.LinAlgError:
                return p, False
            if not np.all(np.isfinite(dy)):
                return p, False
            stagnated = bool(np.all(np.abs(dy) <= 4 * np.finfo(float).eps
                                    * np.abs(self.base + p.y)))
            p = self.evaluate(p.y + dy, lam)
            self.iterations += 1
            if not (np.isfinite(p.res) and np.all(np.isfinite(p.Kt))):
                return p, False
            if stagnated:  # the next update would not change z: converged to round-off
                return p, True
            if p.res > 1e8 * first:
                return p, False
        return p, p.res <= self.tol

    def predictor(self, p: _Point, lam: float) -> np.ndarray:
        try:
            rate = np.linalg.solve(p.Kt, p.J.T @ self.w)
        except np.linalg.LinAlgError:
            return p.y
        return p.y + (lam - p.lam) * rate if np.all(np.isfinite(rate)) else p.y

    def follow_path(self) -> _Point:
        """Load stepping ``λ: 0 → 1``; a step is kept only where Newton converges to a stable
        equilibrium, else it is halved. Raises on instability or failure at a tiny step."""
        p = self.evaluate(np.zeros(self.vm.n_unknowns), 0.0)
        step, self.steps = 0.25, 0
        while p.lam < 1.0:
            if self.steps >= _MAX_STEPS:
                raise LoadedNotConverged(
                    f"loaded equilibrium: {_MAX_STEPS} load steps reached load factor "
                    f"{p.lam:.6g} only (relative residual {p.res:.3g}); the load path is too "
                    "steep for load stepping. Reduce the load.",
                    residual_norm=p.res, load_factor=p.lam,
                )
            lam = min(1.0, p.lam + step)
            out, ok = self.newton(self.predictor(p, lam), lam)
            if ok and self.min_eigenvalue(out.Kt) > _EIG_TOL:
                self.steps += 1
                p, step = out, min(2 * step, 0.5)
                continue
            step /= 2
            if step < _MIN_STEP:
                if ok:  # a converged, unstable equilibrium right next to a stable one
                    self._unstable(p, out)
                self._fail(p, out)
        return p

    def _unstable(self, a: _Point, b: _Point) -> None:
        eig = self.min_eigenvalue(b.Kt)
        raise LoadedInstability(
            "loaded equilibrium is unstable (buckling / snap-through): the tangent stiffness "
            f"K_t = K_z - K_F stops being positive definite between load factor {a.lam:.6g} "
            f"(last stable) and {b.lam:.6g} of the given wrench; smallest eigenvalue of the "
            f"spring-normalised tangent diag(K_z)^-1/2 K_t diag(K_z)^-1/2 there: {eig:.3g} "
            "(about 1 unloaded, <= 0 unstable). Reduce the load or stiffen the structure.",
            load_factor=b.lam, last_stable=a.lam, min_eigenvalue=eig,
        )

    def _fail(self, p: _Point, out: _Point) -> None:
        eig = self.min_eigenvalue(p.Kt)
        if eig < _SNAP_EIG:
            raise LoadedInstability(
                "loaded equilibrium is unstable (snap-through at a limit point): no equilibrium "
                f"beyond load factor {p.lam:.6g} of the given wrench, where the smallest "
                f"eigenvalue of the spring-normalised tangent stiffness is {eig:.3g} "
                "(about 1 unloaded, <= 0 unstable). Reduce the load or stiffen the structure.",
                load_factor=out.lam, last_stable=p.lam, min_eigenvalue=eig,
            )
        raise LoadedNotConverged(
            f"loaded equilibrium: Newton's method did not converge beyond load factor "
            f"{p.lam:.6g} (relative residual reached {out.res:.3g} at load factor {out.lam:.6g}, "
            f"tolerance {self.tol:g}, max_iter {self.max_iter}); the tangent stays positive "
            f"definite (smallest normalised eigenvalue {eig:.3g}). Raise max_iter or tol.",
            residual_norm=out.res, load_factor=out.lam,
        )


# ------------------------------------------------------------------------------ entry point
def loaded_equilibrium(
    robot: Robot, q, wrench, *, frame: str | None = None,
    reference_frame=LOCAL_WORLD_ALIGNED, tol: float = 1e-12, max_iter: int = 50, gravity=None,
) -> LoadedEquilibrium:
    r"""Static equilibrium under a large dead wrench: ``K_z (z - z0) = J(z)ᵀ w``.

    Parameters
    ----------
    robot : Robot
        With a stiffness spec (joint springs; link beams and bearings become virtual joints).
    q : array-like (nq,)
        Unloaded configuration [rad or m].
    wrench : array-like (6,)
        ``[fx, fy, fz, mx, my, mz]`` [N, N·m] at ``frame``'s origin, fixed in the world (dead
        load), expressed in ``reference_frame``: world axes (``LOCAL_WORLD_ALIGNED``) or the
        frame's axes at ``q`` (``LOCAL``).
    frame : str, optional
        Loaded frame and result frame; defaults to the spec's tip frame.
    reference_frame : "LOCAL_WORLD_ALIGNED" or "LOCAL"
        Axes of ``wrench``, of the displacement and of the tangent compliance (see
        :class:`LoadedEquilibrium`).
    tol : float
        Relative residual ``‖D^{-1/2} r‖ / ‖D^{-1/2} f_max‖`` to reach, ``D = diag(K_z)``.
    max_iter : int
        Newton iterations per load step.
    gravity : None or "lumped"
        Add self-weight to the equilibrium: every body's URDF mass at its centre of mass
        (the model's gravity), stepped together with the wrench. ``"distributed"`` beam weight
        is linear-mode only (:mod:`stiffkit.loads`).

    Returns
    -------
    LoadedEquilibrium

    Raises
    ------
    LoadedInstability
        ``K_t`` is not positive definite on the load path (buckling, snap-through).
    LoadedNotConverged
        No equilibrium found (the residual reached is in the message).
    NotImplementedMethod, SpecMissing, FrameNotFound, InputError
    """
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    if gravity == "distributed":
        raise NotImplementedMethod(
            "distributed self-weight is linear-mode only: in loaded mode use gravity='lumped' "
            "(URDF masses at their centres of mass) or loaded=False"
        )
    if gravity not in (None, "lumped"):
        raise InputError(f"gravity must be None or 'lumped' in loaded mode, got {gravity!r}")
    if not (isinstance(tol, (int, float)) and 0.0 < tol < 1.0):
        raise InputError(f"tol must be a number in (0, 1), got {tol!r}")
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise InputError(f"max_iter must be a positive integer, got {max_iter!r}")
    rf = as_reference_frame(reference_frame)
    frame = robot.result_frame(frame, method="vjm")
    q = as_configuration(robot, q)
    w = as_wrench(wrench)
    vm = build_virtual_model(robot, frame, gravity == "lumped")
    z0 = vm.configuration(q)
    solver = _Solver(vm, z0, np.zeros(6), float(tol), max_iter, gravity == "lumped")
    p0 = solver.evaluate(np.zeros(vm.n_unknowns), 0.0)
    R0 = p0.placement.rotation
    w_world = w if rf == LOCAL_WORLD_ALIGNED else _rotate(R0) @ w
    solver.w = w_world
    p, ok = solver.newton(np.zeros(vm.n_unknowns), 1.0)
    if not (ok and solver.min_eigenvalue(p.Kt) > _EIG_TOL):
        p = solver.follow_path()
    return _result(robot, vm, solver, p, p0, w, w_world, rf)


def _result(robot, vm, solver, p: _Point, p0: _Point, w, w_world, rf) -> LoadedEquilibrium:
    R0, R = p0.placement.rotation, p.placement.rotation
    disp = np.concatenate([p.placement.translation - p0.placement.translation,
                           pin.log3(R @ R0.T)])
    if vm.n_unknowns:
        C = p.J @ np.linalg.solve(p.Kt, p.J.T)
        if _is_symmetric(p.Kt * solver.s[:, None] * solver.s[None, :]):
            C = 0.5 * (C + C.T)
    else:
        C = np.zeros((6, 6))
    if rf == LOCAL:
        disp = _rotate(R0).T @ disp
        X = _rotate(R).T
        C = X @ C @ X.T
    dq, du = vm.split(p.y)
    tau = (p.J_ext @ vm.robot_tangent).T @ w_world
    return LoadedEquilibrium(
        displacement=disp, wrench=w, wrench_world=w_world, compliance=C,
        tangent_stiffness=p.Kt, joint_deflection=dq, virtual_deflection=du, joint_torque=tau,
        z=p.z, z0=p0.z, q=vm.robot_configuration(p0.z), q_deflected=vm.robot_configuration(p.z),
        placement0=p0.placement.homogeneous, placement=p.placement.homogeneous,
        iterations=solver.iterations, load_steps=solver.steps, residual_norm=p.res,
        min_eigenvalue=solver.min_eigenvalue(p.Kt), frame=vm.frame, reference_frame=rf,
        robot=robot.name, unknown_names=vm.unknown_names, virtual_model=vm,
    )
