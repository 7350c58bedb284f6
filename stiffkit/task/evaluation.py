r"""What objectives are computed from: batched quantities at many configurations, and their
analytic derivatives at one.

:class:`Evaluation` (many configurations) takes the Cartesian compliance from the batched map
kernel (:func:`stiffkit.maps.compute.compute_block`, equal to ``stiffkit.cartesian_stiffness``
bit for bit), the frame Jacobian and placement from :class:`~stiffkit.maps.compute.
FrameKinematics`, and the joint-space mass matrix ``M`` from Pinocchio's ``crba``. Everything
is at the frame's origin with world axes (``LOCAL_WORLD_ALIGNED``).

:class:`Derivatives` (one configuration) gives the derivatives of those quantities with
respect to the joint coordinates ``θ`` (``nv``), analytically:

- ``∂J/∂θ_k`` from Pinocchio's kinematic Hessian (for models with mimic joints, which it
  does not cover, by central differences of the frame Jacobian);
- ``∂C/∂θ_k = ∂J_k c Jᵀ + J c ∂J_kᵀ + Σ_e (∂X_e C_e X_eᵀ + X_e C_e ∂X_eᵀ)`` with, for an element
  on joint ``i`` at ``(R, p_e)`` and the frame at ``p_F``, ``X = [[R, [p]× R], [0, R]]``,
  ``p = p_e - p_F``, ``∂R = s_ik [ω_k]× R``, ``∂p_e = s_ik (v_k + ω_k × p_e)``,
  ``∂p_F = J_v[:, k]`` (``(v_k, ω_k)`` the world-frame Jacobian column of joint ``k``,
  ``s_ik`` = 1 where joint ``k`` moves joint ``i``; for models with mimic joints, central
  differences of the batched compliance);
- ``∂M/∂θ_k`` from Pinocchio's RNEA derivatives: ``∂τ/∂q`` at ``(q, v = 0, a = e_j)`` minus
  the same at ``a = 0`` is ``∂(M e_j)/∂q``.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..links import compliant_elements
from ..maps.compute import MapKernel, compute_block
from ..methods.joints import joint_compliances
from ..methods.loaded import frame_hessian
from ..state import as_configuration
from .rotations import skew

__all__ = ["Evaluation", "Derivatives", "TOOL_DIRECTIONS"]

#: Direction names resolved per configuration: the frame's own axes (world components).
TOOL_DIRECTIONS = {"tool_x": 0, "tool_y": 1, "tool_z": 2}


def unit_direction(direction) -> np.ndarray | str:
    """A world direction as a unit 3-vector, or a name (``tool_x``/``_y``/``_z``, ``axis``)."""
    if isinstance(direction, str):
        if direction in TOOL_DIRECTIONS or direction == "axis":
            return direction
        raise InputError(f"direction {direction!r} is not valid; give 3 numbers (world axes), "
                         "'tool_x', 'tool_y', 'tool_z' (the frame's axes) or 'axis' (the free "
                         "axis of the task)")
    try:
        n = np.array(direction, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"direction must be 3 numbers, got {direction!r}") from None
    norm = float(np.linalg.norm(n)) if n.size == 3 and np.all(np.isfinite(n)) else 0.0
    if norm == 0.0:
        raise InputError(f"direction must be 3 finite numbers, not all zero; got {direction!r}")
    n = n / norm
    n.setflags(write=False)
    return n


class Evaluation:
    """Quantities at configurations ``q`` (n, nq), computed on first use and kept.

    Parameters
    ----------
    robot, frame, method : the robot, the task frame and the compliance method (``joints`` or
        ``vjm``).
    q : (n, nq) configurations.
    axis : (3,) or (n, 3) the task's free axis in world axes (for direction ``"axis"``), or
        None.
    wrench : (6,) or (n, 6) the process wrench [N, N·m] at the frame origin, world axes (for
        objectives that take the task's wrench), or None.
    """

    def __init__(self, robot, frame: str, method: str, q, *, axis=None, wrench=None,
                 kinematics=None):
        self.robot, self.frame, self.method = robot, frame, method
        self.q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
        self.axis = None if axis is None else np.asarray(axis, dtype=float)
        self.wrench = None if wrench is None else np.broadcast_to(
            np.asarray(wrench, dtype=float), (len(self.q), 6))
        self._kin = kinematics
        self._maps: dict[str, dict] = {}

    def __len__(self) -> int:
        return len(self.q)

    def block(self, method: str | None = None) -> dict:
        """The map kernel's arrays (compliance, position, scalar indices) for ``method``."""
        m = self.method if method is None else method
        if m not in self._maps:
            self._maps[m] = compute_block(self.robot, self.q, MapKernel(m, self.frame))
        return self._maps[m]

    def compliance(self, method: str | None = None) -> np.ndarray:
        """``C`` (n, 6, 6) [m/N, m/(N·m); rad/N, rad/(N·m)], frame origin, world axes."""
        return self.block(method)["compliance"]

    @cached_property
    def kinematics(self):
        if self._kin is None:
            from ..maps.compute import FrameKinematics

            self._kin = FrameKinematics(self.robot, self.frame)(self.q)
        return self._kin

    @property
    def jacobian(self) -> np.ndarray:
        """Frame Jacobian (n, 6, nv), ``LOCAL_WORLD_ALIGNED``."""
        return self.kinematics.jacobian

    @property
    def rotation(self) -> np.ndarray:
        """Frame rotation (n, 3, 3) in the world."""
        return self.kinematics.rotation

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """Joint-space mass matrix ``M`` (n, nv, nv) [kg, kg·m, kg·m²] (Pinocchio's crba)."""
        model = self.robot.model
        data = model.createData()
        out = np.empty((len(self.q), model.nv, model.nv))
        for i, qi in enumerate(self.q):
            M = pin.crba(model, data, qi)
            out[i] = np.triu(M) + np.triu(M, 1).T
        return out

    @cached_property
    def inverse_inertia(self) -> np.ndarray:
        """``J M⁻¹ Jᵀ`` (n, 6, 6) at the frame origin, world axes [1/kg, ...]."""
        J = self.jacobian
        X = np.linalg.solve(self.mass_matrix, np.swapaxes(J, 1, 2))
        A = J @ X
        return 0.5 * (A + np.swapaxes(A, 1, 2))

    def direction(self, spec) -> np.ndarray:
        """Unit directions (n, 3) in world axes for a direction spec."""
        if isinstance(spec, str):
            if spec == "axis":
                if self.axis is None:
                    raise InputError("direction 'axis' needs a task with a free axis; give a "
                                     "vector or 'tool_x'/'tool_y'/'tool_z'")
                return np.broadcast_to(self.axis, (len(self), 3))
            return self.rotation[:, :, TOOL_DIRECTIONS[spec]]
        return np.broadcast_to(spec, (len(self), 3))


class Derivatives:
    """Values and analytic derivatives at one configuration ``q`` (module docstring).

    Attributes ``J`` (6, nv), ``dJ`` (nv, 6, nv) with ``dJ[k] = ∂J/∂θ_k``, ``R`` (3, 3) and
    ``omega`` (nv, 3) (``∂R/∂θ_k = [ω_k]× R``); :meth:`compliance` and :meth:`d_compliance`,
    :attr:`mass_matrix` and :attr:`d_mass_matrix`.
    """

    def __init__(self, robot, frame: str, method: str, q, *, axis=None, wrench=None):
        self.robot, self.frame, self.method = robot, frame, method
        self.axis = None if axis is None else np.asarray(axis, dtype=float).reshape(3)
        self.wrench = None if wrench is None else np.asarray(wrench, dtype=float).reshape(6)
        model = robot.model
        self.q = np.array(as_configuration(robot, q, warn_limits=False))
        self.data = data = model.createData()
        pin.computeJointJacobians(model, data, self.q)
        pin.updateFramePlacements(model, data)
        self.fid = robot.frame_id(frame)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.J = np.array(pin.getFrameJacobian(model, data, self.fid, lwa)).reshape(6, model.nv)
        try:
            pin.computeJointKinematicHessians(model, data)
            self.dJ = np.transpose(frame_hessian(model, data, self.fid), (2, 0, 1))
        except RuntimeError:  # Pinocchio 4.1 has no kinematic Hessian for mimic joints
            self.dJ = self._jacobian_differences()
        M = data.oMf[self.fid]
        self.R, self.p = np.array(M.rotation), np.array(M.translation)
        self.omega = self.J[3:].T.copy()  # world angular velocity per joint (0 if not moving)
        self._C: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def _jacobian_differences(self, h: float = 1e-7) -> np.ndarray:
        """``∂J/∂θ_k`` by central differences of Pinocchio's frame Jacobian (models whose
        kinematic Hessian Pinocchio does not compute), error ``O(h²)``."""
        model = self.robot.model
        data = model.createData()
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        out = np.empty((model.nv, 6, model.nv))
        for k in range(model.nv):
            e = np.zeros(model.nv)
            e[k] = h
            Jp = pin.computeFrameJacobian(model, data, pin.integrate(model, self.q, e), self.fid,
                                          lwa)
            Jm = pin.computeFrameJacobian(model, data, pin.integrate(model, self.q, -e),
                                          self.fid, lwa)
            out[k] = (np.reshape(Jp, (6, -1)) - np.reshape(Jm, (6, -1))) / (2 * h)
        pin.computeJointJacobians(model, self.data, self.q)  # data as before
        pin.updateFramePlacements(model, self.data)
        return out

    def direction(self, spec) -> tuple[np.ndarray, np.ndarray]:
        """A unit direction (3,) in world axes and its derivative (nv, 3)."""
        nv = self.robot.nv
        if isinstance(spec, str):
            if spec == "axis":
                if self.axis is None:
                    raise InputError("direction 'axis' needs a task with a free axis")
                return self.axis, np.zeros((nv, 3))
            n = self.R[:, TOOL_DIRECTIONS[spec]]
            return n, np.cross(self.omega, n)
        return np.asarray(spec, dtype=float), np.zeros((nv, 3))

    def compliance(self, method: str | None = None) -> np.ndarray:
        return self._compliance(method)[0]

    def d_compliance(self, method: str | None = None) -> np.ndarray:
        """``∂C/∂θ_k`` (nv, 6, 6)."""
        return self._compliance(method)[1]

    def _compliance(self, method):
        m = self.method if method is None else method
        if m not in self._C:
            self._C[m] = self._compute_compliance(m)
        return self._C[m]

    def _compute_compliance(self, method: str):
        from ..stiffness import cartesian_stiffness

        robot = self.robot
        C = cartesian_stiffness(robot, self.q, frame=self.frame, method=method).compliance
        c = joint_compliances(robot)
        J, dJ = self.J, self.dJ
        JcT = (J * c).T
        half = dJ @ JcT  # (nv, 6, 6): ∂J_k c Jᵀ
        dC = half + np.swapaxes(half, 1, 2)
        if method == "vjm" and robot.mimic_joints:
            dC = self._compliance_differences(method)
        elif method == "vjm":
            dC = dC + self._d_elements()
        elif method != "joints":
            raise InputError(f"analytic derivatives cover methods joints and vjm, not {method!r}")
        return C, dC

    def _compliance_differences(self, method: str, h: float = 1e-6) -> np.ndarray:
        """``∂C/∂θ_k`` by central differences of the batched compliance (models with mimic
        joints, whose world Jacobian has extra columns), error ``O(h²)``."""
        model = self.robot.model
        Q = []
        for k in range(model.nv):
            e = np.zeros(model.nv)
            e[k] = h
            Q += [pin.integrate(model, self.q, e), pin.integrate(model, self.q, -e)]
        C = Evaluation(self.robot, self.frame, method, np.array(Q)).compliance()
        return (C[0::2] - C[1::2]) / (2 * h)

    def _d_elements(self) -> np.ndarray:
        robot, model, data = self.robot, self.robot.model, self.data
        nv = model.nv
        JW = np.array(data.J).reshape(6, nv)  # world-frame Jacobian: (v_k, ω_k) at the origin
        v0, w0 = JW[:3].T, JW[3:].T  # (nv, 3)
        dpF = self.J[:3].T  # (nv, 3)
        out = np.zeros((nv, 6, 6))
        for e in compliant_elements(robot, self.frame):
            oMe = data.oMi[e.joint_id] * e.placement
            R, pe = np.array(oMe.rotation), np.array(oMe.translation)
            p = pe - self.p
            X = np.zeros((6, 6))
            X[:3, :3] = X[3:, 3:] = R
            X[:3, 3:] = skew(p) @ R
            s = np.zeros(nv)
            for j in model.supports[e.joint_id][1:]:
                jm = model.joints[j]
                s[jm.idx_v:jm.idx_v + jm.nv] = 1.0
            dR = s[:, None, None] * (skew(w0) @ R)  # (nv, 3, 3)
            dpe = s[:, None] * (v0 + np.cross(w0, pe))
            dp = dpe - dpF
            dX = np.zeros((nv, 6, 6))
            dX[:, :3, :3] = dX[:, 3:, 3:] = dR
            dX[:, :3, 3:] = skew(dp) @ R + skew(p) @ dR
            half = dX @ (e.compliance @ X.T)
            out += half + np.swapaxes(half, 1, 2)
        return out

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        M = pin.crba(self.robot.model, self.robot.model.createData(), self.q)
        return np.triu(M) + np.triu(M, 1).T

    @cached_property
    def d_mass_matrix(self) -> np.ndarray:
        """``∂M/∂θ_k`` (nv, nv, nv), ``[k, i, j]``."""
        model = self.robot.model
        data = model.createData()
        nv = model.nv
        zero = np.zeros(nv)
        D0 = np.array(pin.computeRNEADerivatives(model, data, self.q, zero, zero)[0])
        out = np.empty((nv, nv, nv))
        for j in range(nv):
            a = np.zeros(nv)
            a[j] = 1.0
            Dj = np.array(pin.computeRNEADerivatives(model, data, self.q, zero, a)[0])
            out[:, :, j] = (Dj - D0).T  # out[k, i, j] = ∂M[i, j]/∂θ_k
        return 0.5 * (out + np.swapaxes(out, 1, 2))

    def inverse_inertia(self) -> tuple[np.ndarray, np.ndarray]:
        """``A = J M⁻¹ Jᵀ`` (6, 6) and ``∂A/∂θ_k`` (nv, 6, 6)."""
        M, dM, J, dJ = self.mass_matrix, self.d_mass_matrix, self.J, self.dJ
        MiJT = np.linalg.solve(M, J.T)  # (nv, 6)
        A = J @ MiJT
        half = dJ @ MiJT  # ∂J_k M⁻¹ Jᵀ
        dA = half + np.swapaxes(half, 1, 2) - np.swapaxes(MiJT, 0, 1)[None] @ dM @ MiJT[None]
        return 0.5 * (A + A.T), dA
