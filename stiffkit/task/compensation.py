r"""Offline compensation: the commanded poses that put the *deflected* tool on the nominal path.

Under a process wrench ``w`` the tool at the commanded configuration ``q_c`` deflects by
``δx(q_c) = [δp; δφ]`` (world axes at the tool point): the deflected tool is at
``p(q_c) + δp`` with orientation ``exp([δφ]×) R(q_c)``. Compensation looks for ``q_c`` such that
this deflected pose equals the nominal one ``(p_n, R_n)``, by the fixed-point iteration

.. math:: T_c^{(i+1)} = T_c^{(i)} \ominus e^{(i)}, \qquad
          e^{(i)} = [p(q_c) + δp - p_n;\ \log(\exp([δφ]_\times) R(q_c) R_n^T)],

with ``q_c`` from Newton IK of ``T_c`` (warm-started, same branch). The deflection is the
linear ``C(q_c) w`` (``joints`` or ``vjm``) or, with ``loaded=True``, the nonlinear equilibrium
of :func:`stiffkit.deflection` (method ``vjm``). The iteration converges at the rate
``‖∂δx/∂x‖`` (small for a stiff robot); the residual ``e`` after the last step is reported
per waypoint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .csvfiles import write_joints
from .evaluation import Evaluation
from .kinematics import Chain, newton
from .rotations import exp3, log3

__all__ = ["Compensation", "compensate"]


@dataclass(frozen=True)
class Compensation:
    """Commanded joints that cancel the predicted deflection.

    Attributes
    ----------
    q_commanded : ndarray (n, nq)
        Configurations to command [rad or m].
    theta_commanded : ndarray (n, nv)
    q_nominal : ndarray (n, nq)
    deflection : ndarray (n, 6)
        Uncompensated deflection at the nominal postures [m, rad], world axes.
    residual : ndarray (n, 6)
        Pose error of the deflected tool after compensation [m, rad], world axes.
    iterations : int
    loaded : bool
    method, frame, robot : str
    """

    q_commanded: np.ndarray
    theta_commanded: np.ndarray
    q_nominal: np.ndarray
    deflection: np.ndarray
    residual: np.ndarray
    iterations: int
    loaded: bool
    method: str
    frame: str
    robot: str

    def __post_init__(self) -> None:
        for name in ("q_commanded", "theta_commanded", "q_nominal", "deflection", "residual"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    @property
    def residual_position(self) -> np.ndarray:
        """``|residual_p|`` per waypoint [m]."""
        return np.linalg.norm(self.residual[:, :3], axis=1)

    @property
    def deflection_position(self) -> np.ndarray:
        """``|δp|`` per waypoint before compensation [m]."""
        return np.linalg.norm(self.deflection[:, :3], axis=1)

    @property
    def ratio(self) -> float:
        """Largest residual over the largest uncompensated deflection (positions)."""
        top = float(np.max(self.deflection_position))
        return float(np.max(self.residual_position)) / top if top > 0 else 0.0

    def write_joints(self, path, robot, *, degrees: bool = False):
        """Write the commanded joints of ``robot`` to CSV."""
        return write_joints(path, robot, self.theta_commanded, degrees=degrees)

    def to_dict(self) -> dict:
        return {"robot": self.robot, "frame": self.frame, "method": self.method,
                "loaded": self.loaded, "iterations": self.iterations,
                "q_commanded": self.q_commanded.tolist(),
                "deflection": self.deflection.tolist(), "residual": self.residual.tolist(),
                "ratio": self.ratio,
                "units": {"q_commanded": "rad or m", "deflection": "m, m, m, rad, rad, rad",
                          "residual": "m, m, m, rad, rad, rad"}}


def _deflect(chain, theta, W, method, loaded) -> np.ndarray:
    """δx (n, 6) [m, rad] at joint coordinates ``theta`` (n, nv) under wrenches W (n, 6)."""
    q = chain.configurations(theta)
    if not loaded:
        C = Evaluation(chain.robot, chain.frame, method, q).compliance()
        return np.einsum("nij,nj->ni", C, W)
    from ..stiffness import deflection

    return np.array([deflection(chain.robot, qi, wi, frame=chain.frame, method="vjm",
                                loaded=True).displacement for qi, wi in zip(q, W, strict=True)])


def _error(b, dx, p_n, R_n) -> np.ndarray:
    e = np.empty((len(dx), 6))
    e[:, :3] = b.position + dx[:, :3] - p_n
    e[:, 3:] = log3(exp3(dx[:, 3:]) @ b.rotation @ np.swapaxes(R_n, 1, 2))
    return e


def compensate(robot, q, wrench, *, frame: str | None = None, method: str = "joints",
               loaded: bool = False, tol: float = 1e-10, max_iter: int = 30) -> Compensation:
    """Commanded configurations that put the deflected tool on the nominal poses of ``q``.

    Parameters
    ----------
    q : array-like (n, nq) or (n, nv)
        Nominal configurations (e.g. :attr:`PathResult.q`): their tool poses are the targets.
    wrench : array-like (6,) or (n, 6)
        Process wrench [N, N·m] at the tool point, world axes.
    method : {"joints", "vjm"}
        Compliance model (``loaded=True`` needs ``vjm``).
    loaded : bool
        Nonlinear equilibrium (:func:`stiffkit.deflection` with ``loaded=True``).
    tol : float
        Stop when the residual is below ``tol`` times the largest deflection (positions and
        rotations apart).

    Returns
    -------
    Compensation
    """
    chain = Chain(robot, frame)
    if method not in ("joints", "vjm"):
        raise InputError(f"method must be 'joints' or 'vjm', got {method!r}")
    if loaded and method != "vjm":
        raise InputError("loaded compensation solves the virtual-joint model: use method='vjm'")
    theta0 = chain.coordinates(np.atleast_2d(np.asarray(q, dtype=float)))
    n = len(theta0)
    W = np.array(wrench, dtype=float)
    if W.ndim == 1:
        W = np.tile(W, (n, 1))
    if W.shape != (n, 6) or not np.all(np.isfinite(W)):
        raise InputError(f"wrench must be 6 numbers [N, N·m] or one row of 6 per waypoint "
                         f"({n}), got shape {W.shape}")
    nominal = chain.kinematics(theta0, joints=False)
    p_n, R_n = nominal.position, nominal.rotation
    dx0 = _deflect(chain, theta0, W, method, loaded)
    scale_p = max(float(np.max(np.linalg.norm(dx0[:, :3], axis=1))), 1e-300)
    scale_r = max(float(np.max(np.linalg.norm(dx0[:, 3:], axis=1))), 1e-300)
    theta = theta0.copy()
    p_c, R_c = p_n.copy(), R_n.copy()
    dx = dx0
    it = 0
    while it < max_iter:
        it += 1
        b = chain.kinematics(theta, joints=False)
        e = _error(b, dx, p_n, R_n)
        if (np.max(np.linalg.norm(e[:, :3], axis=1)) <= tol * scale_p
                and np.max(np.linalg.norm(e[:, 3:], axis=1)) <= tol * scale_r):
            break
        p_c = p_c - e[:, :3]
        R_c = exp3(-e[:, 3:]) @ R_c
        res = newton(chain, theta, p_c, R_c, tol=1e-13, max_iter=10, max_step=0.2)
        if not np.all(res.converged):
            k = int(np.flatnonzero(~res.converged)[0])
            raise InputError(f"compensation: the commanded pose of waypoint {k} cannot be "
                             "reached (IK did not converge); the deflection is too large")
        theta = res.theta
        dx = _deflect(chain, theta, W, method, loaded)
    b = chain.kinematics(theta, joints=False)
    residual = _error(b, dx, p_n, R_n)
    return Compensation(chain.configurations(theta), theta, chain.configurations(theta0), dx0,
                        residual, it, bool(loaded), method, chain.frame, robot.name)
