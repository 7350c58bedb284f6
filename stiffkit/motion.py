r"""Motion: joint reaction wrenches along a trajectory, and the path error compliance causes.

For samples ``(q, v, a)``, Pinocchio's recursive Newton–Euler algorithm gives ``data.f[i]``, the
wrench that joint ``i`` transmits from its parent to its subtree, in joint ``i``'s frame
(``[f; m]`` about the joint origin). Its projection on the joint's motion subspace is the joint
torque ``τ_i``.

Quasi-static deflection: at each sample every body's D'Alembert wrench
``−(I_i (a_i − g) + v_i ×* I_i v_i)`` (gravity plus inertia) is applied at its centre of mass and
carried through the compliant elements (:mod:`stiffkit.loads`); this is the tool's path error
due to compliance, ignoring the structure's own vibration (quasi-static).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import InputError, MissingExtra
from .links import link_inertias
from .loads import PointLoad, load_response
from .methods.joints import joint_compliances
from .robot import Robot
from .state import KinematicState, as_configuration

__all__ = ["TrajectoryResult", "trajectory_deflection", "plot_trajectory"]


@dataclass(frozen=True)
class TrajectoryResult:
    """Reactions and deflections along a trajectory (N samples).

    Attributes
    ----------
    q, v, a : ndarray (N, nq), (N, nv), (N, nv)
        Samples [rad, rad/s, rad/s²] (m for prismatic joints).
    time : ndarray (N,) or None
        Sample times [s].
    joints : tuple of str
        Names of the joints whose reactions are reported (all model joints but the universe).
    reaction_local : ndarray (N, n_joints, 6)
        ``data.f[i]``: wrench ``[f; m]`` [N, N·m] transmitted through joint i, in its own frame.
    reaction_world : ndarray (N, n_joints, 6)
        The same wrench about the joint origin, in world axes.
    joint_torque : ndarray (N, nv)
        Inverse-dynamics torques ``τ = rnea(q, v, a)`` [N·m or N].
    deflection : ndarray (N, 6)
        Quasi-static tool deflection [m, rad] at ``frame``, world axes.
    joint_deflection : ndarray (N, nv)
        Spring deflections [rad or m].
    frame, method : str
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    time: np.ndarray | None
    joints: tuple[str, ...]
    reaction_local: np.ndarray
    reaction_world: np.ndarray
    joint_torque: np.ndarray
    deflection: np.ndarray
    joint_deflection: np.ndarray
    frame: str
    method: str

    def __post_init__(self) -> None:
        for name in ("q", "v", "a", "reaction_local", "reaction_world", "joint_torque",
                     "deflection", "joint_deflection"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def _samples(robot: Robot, q, v, a):
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = len(q)
    v = np.zeros((n, robot.nv)) if v is None else np.atleast_2d(np.asarray(v, dtype=float))
    a = np.zeros((n, robot.nv)) if a is None else np.atleast_2d(np.asarray(a, dtype=float))
    for name, arr in (("v", v), ("a", a)):
        if arr.shape != (n, robot.nv):
            raise InputError(f"{name} must have shape ({n}, {robot.nv}) to match q, got "
                             f"{arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name} holds non-finite values")
    qs = np.array([as_configuration(robot, qi) for qi in q])
    return qs, v, a


def trajectory_deflection(robot: Robot, q, v=None, a=None, *, time=None, frame=None,
                          method: str = "vjm", gravity: bool = True) -> TrajectoryResult:
    """Joint reactions and the quasi-static tool deflection along a trajectory.

    Parameters
    ----------
    q : array-like (N, nq)
        Configurations [rad or m].
    v, a : array-like (N, nv), optional
        Joint velocities [rad/s] and accelerations [rad/s²] (zero when omitted: static poses).
    time : array-like (N,), optional
        Sample times [s] (for plots).
    frame : str, optional
        Tool frame (default: the spec's tip).
    method : {"joints", "vjm"}
        Which compliances deflect (``vjm`` adds links and bearings).
    gravity : bool
        Include the model's gravity (−9.81 m/s² along base z by default).
    """
    if method not in ("joints", "vjm"):
        raise InputError(f"method must be 'joints' or 'vjm' for trajectories, got {method!r}")
    qs, vs, As = _samples(robot, q, v, a)
    frame = robot.result_frame(frame, method=method)
    link_inertias(robot)  # refuses invalid <inertial> entries (RNEA uses the same masses)
    model = robot.model
    data = model.createData()
    if not gravity:
        model = model.copy()
        model.gravity = pin.Motion.Zero()
    c = joint_compliances(robot)
    n, nj = len(qs), model.njoints
    loc = np.zeros((n, nj - 1, 6))
    wor = np.zeros((n, nj - 1, 6))
    tau = np.zeros((n, robot.nv))
    dx = np.zeros((n, 6))
    dq = np.zeros((n, robot.nv))
    for s in range(n):
        tau[s] = pin.rnea(model, data, qs[s], vs[s], As[s])
        f = [pin.Force(data.f[i]) for i in range(nj)]
        state = KinematicState(robot, qs[s], warn_limits=False)  # rnea leaves data.oMi stale
        loads = []
        for i in range(1, nj):
            R = state.joint_placement(i).rotation
            loc[s, i - 1] = f[i].vector
            wor[s, i - 1] = np.concatenate([R @ f[i].linear, R @ f[i].angular])
            own = pin.Force(f[i])
            for ch in range(i + 1, nj):
                if model.parents[ch] == i:
                    own -= data.liMi[ch].act(f[ch])
            inertia = model.inertias[i]
            if inertia.mass <= 0.0:
                continue
            com = np.array(inertia.lever)
            m_com = own.angular - np.cross(com, own.linear)  # moment about the CoM, local
            load = -np.concatenate([R @ own.linear, R @ m_com])
            loads.append(PointLoad(i, com, load, model.names[i]))
        resp = load_response(robot, state, frame, loads, [], c, links=method == "vjm")
        dx[s], dq[s] = resp.displacement, resp.joint_deflection
    t = None if time is None else np.asarray(time, dtype=float)
    if t is not None and t.shape != (n,):
        raise InputError(f"time must have {n} values, got shape {t.shape}")
    return TrajectoryResult(qs, vs, As, t, tuple(model.names[1:]), loc, wor, tau, dx, dq, frame,
                            method)


def plot_trajectory(result: TrajectoryResult, *, joints=None):
    """Reaction force magnitudes per joint and the tool's deflection along the trajectory.

    Returns a matplotlib Figure (``pip install stiffkit[plot]``).
    """
    try:
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - depends on the environment
        raise MissingExtra("plotting needs matplotlib: pip install stiffkit[plot]") from None
    x = result.time if result.time is not None else np.arange(len(result.q))
    xlabel = "time [s]" if result.time is not None else "sample"
    names = result.joints if joints is None else tuple(joints)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for name in names:
        k = result.joints.index(name)
        ax1.plot(x, np.linalg.norm(result.reaction_world[:, k, :3], axis=1), label=name)
    ax1.set_ylabel("|reaction force| [N]")
    ax1.legend(fontsize=7, ncol=2)
    ax1.set_title("joint reaction forces (RNEA)")
    for k, lab in enumerate("xyz"):
        ax2.plot(x, 1e3 * result.deflection[:, k], label=f"δ{lab}")
    ax2.plot(x, 1e3 * np.linalg.norm(result.deflection[:, :3], axis=1), "k--", label="|δp|")
    ax2.set_ylabel(f"tool deflection at {result.frame} [mm] (world axes)")
    ax2.set_xlabel(xlabel)
    ax2.legend(fontsize=8)
    ax2.set_title(f"quasi-static path error (method {result.method})")
    fig.tight_layout()
    return fig
