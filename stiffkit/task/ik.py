r"""Inverse kinematics for any URDF: every branch, numerically, on Pinocchio.

``solve_ik(robot, target)`` returns all the solutions a user would consider distinct:

- a full pose (4x4 or ``pinocchio.SE3``): damped-Newton IK (:mod:`stiffkit.task.kinematics`)
  from ``starts`` random configurations within the joint limits, each solution reproducing the
  target to ``tol`` (1e-11 m and rad by default), deduplicated modulo 2π for revolute and
  continuous joints, each angle taken as the 2π-equivalent within the limits nearest ``near``
  (default: the zero configuration);
- a tool point and axis (``free_axis``; the rotation about the axis is free): the branches over
  the free angle (:mod:`stiffkit.task.scan`); each branch is reported once, at the free angle
  nearest 0 (the orientation of ``target``) where it meets the limits;
- a redundant arm (Panda): the same calls; the solutions are distinct points of its self-motion
  found from the starts (a continuum has no finite list of branches).

Each solution carries its position and rotation error, the smallest singular value of the frame
Jacobian (distance to a singularity) and a branch label (:mod:`stiffkit.task.branches`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .branches import branch_label, branch_signs
from .errors import NoSolutionInLimits, UnreachableTarget
from .kinematics import Chain, newton
from .scan import _distinct, find_sheets, seed_solutions
from .targets import TaskTarget, as_target

__all__ = ["IKSolution", "IKResult", "solve_ik", "free_angle_of"]


@dataclass(frozen=True)
class IKSolution:
    """One IK solution.

    Attributes
    ----------
    q : ndarray (nq,)
        Configuration [rad or m], every joint within its limits (with the margin).
    theta : ndarray (nv,)
        The same as joint coordinates (one angle per joint).
    branch : str
        ``"front, elbow up, wrist +"`` for 6R arms (:mod:`stiffkit.task.branches`), else
        ``"branch <k>"``.
    position_error : float
        ``|p(q) - p_d|`` [m].
    rotation_error : float
        Rotation angle of ``R(q) R_d(φ)ᵀ`` [rad] (the angle between the tool axes for a 5-DoF
        target).
    sigma_min : float
        Smallest singular value of the frame Jacobian (``LOCAL_WORLD_ALIGNED``, SI: m/rad and
        rad/rad rows) over the joints that move the frame; 0 at a singularity.
    free_angle : float
        Free angle φ [rad] of the solution (0 for a full-pose target).
    """

    q: np.ndarray
    theta: np.ndarray
    branch: str
    position_error: float
    rotation_error: float
    sigma_min: float
    free_angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q", readonly(self.q))
        object.__setattr__(self, "theta", readonly(self.theta))

    def to_dict(self) -> dict:
        return {"q": self.q.tolist(), "branch": self.branch,
                "position_error": self.position_error, "rotation_error": self.rotation_error,
                "sigma_min": self.sigma_min, "free_angle": self.free_angle}


@dataclass(frozen=True)
class IKResult:
    """All IK solutions of a target, nearest ``near`` first.

    Attributes
    ----------
    solutions : tuple of IKSolution
    robot, frame : str
    target : ndarray (4, 4)
        Frame → world [m].
    free_axis : ndarray (3,) or None
        In the frame's coordinates.
    margin : float
        Joint-limit margin used [rad or m].
    starts : int
        Random starts tried.
    outside_limits : int
        Distinct solutions found that leave the limits (not listed).
    """

    solutions: tuple
    robot: str
    frame: str
    target: np.ndarray
    free_axis: np.ndarray | None
    margin: float
    starts: int
    outside_limits: int

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self):
        return iter(self.solutions)

    def __getitem__(self, i) -> IKSolution:
        return self.solutions[i]

    @property
    def q(self) -> np.ndarray:
        """All solutions (n, nq)."""
        return np.array([s.q for s in self.solutions])

    def to_dict(self) -> dict:
        return {"robot": self.robot, "frame": self.frame, "target": self.target.tolist(),
                "free_axis": None if self.free_axis is None else self.free_axis.tolist(),
                "margin": self.margin, "starts": self.starts,
                "outside_limits": self.outside_limits,
                "solutions": [s.to_dict() for s in self.solutions],
                "units": {"q": "rad or m", "position_error": "m", "rotation_error": "rad",
                          "sigma_min": "m/rad (linear rows), 1 (angular rows)",
                          "free_angle": "rad"}}

    def table(self) -> str:
        kind = ("full pose" if self.free_axis is None else
                f"5-DoF, free axis {self.free_axis.tolist()}")
        lines = [f"{len(self)} IK solution(s) of {self.robot} at frame {self.frame!r} "
                 f"({kind}; {self.outside_limits} more outside the joint limits)",
                 f"  {'branch':<28}{'free angle':>11}{'σ_min':>9}{'|Δp| [m]':>11}"
                 f"{'|Δφ| [rad]':>12}  q [deg]"]
        for s in self.solutions:
            qd = ", ".join(f"{v:.2f}" for v in np.degrees(s.theta))
            lines.append(f"  {s.branch:<28}{math.degrees(s.free_angle):>10.2f}°"
                         f"{s.sigma_min:>9.3g}{s.position_error:>11.2e}{s.rotation_error:>12.2e}"
                         f"  [{qd}]")
        return "\n".join(lines)


def free_angle_of(target: TaskTarget, R) -> np.ndarray:
    """Free angles φ [rad] with ``R ≈ R_d Rot(a, φ)`` for rotations R (..., 3, 3)."""
    a = target.free_axis
    if a is None:
        return np.zeros(np.shape(R)[:-2])
    b1 = np.cross(a, [1.0, 0.0, 0.0])
    if np.linalg.norm(b1) < 1e-6:
        b1 = np.cross(a, [0.0, 1.0, 0.0])
    b1 /= np.linalg.norm(b1)
    b2 = np.cross(a, b1)
    rel = np.swapaxes(target.rotation, -1, -2) @ np.asarray(R)
    v = rel @ b1
    return np.arctan2(v @ b2, v @ b1)


def labels(chain: Chain, batch, fallback) -> list[str]:
    """Branch labels of a batch (:func:`branch_signs`), else ``branch <fallback[i]>``."""
    signs = branch_signs(chain, batch)
    if signs is None:
        return [f"branch {int(k)}" for k in fallback]
    return [branch_label(s) for s in signs]


def _unreachable(chain, target, starts, best) -> UnreachableTarget:
    dist, ang = best
    what = "its tool axis" if target.free_axis is not None else "its orientation"
    return UnreachableTarget(
        f"target out of reach of frame {chain.frame!r} of {chain.robot.name!r}: the best of "
        f"{starts} IK starts ends {dist:.4g} m from the target position and {ang:.4g} rad "
        f"from {what}; move the target closer to the robot",
        distance=dist, angle=ang)


def _outside(chain, theta, margin) -> NoSolutionInLimits:
    where = "; ".join(", ".join(chain.limit_violation(t)) for t in theta[:3])
    with_margin = f" with a margin of {margin:g} rad or m" if margin else ""
    return NoSolutionInLimits(
        f"the target is reachable but none of its {len(theta)} IK solution(s) lies within the "
        f"joint limits{with_margin}: {where}")


def solve_ik(robot, target, *, frame: str | None = None, free_axis=None, free_range=None,
             margin: float = 0.0, starts: int = 64, seed: int = 0, near=None,
             tol: float = 1e-11, free_step: float = math.radians(5.0)) -> IKResult:
    """All IK solutions of ``target`` for ``frame`` (module docstring).

    Parameters
    ----------
    target : (4, 4) array or pinocchio.SE3
        Desired pose of ``frame`` in the world (base) frame [m].
    free_axis : None, "x", "y", "z" or a unit 3-vector
        Axis of ``frame`` (its own coordinates) about which the rotation is free.
    free_range : (float, float), optional
        Allowed free angles [rad] (default: the whole circle).
    margin : float
        Keep joints this far inside their limits [rad or m].
    starts : int
        Random starts (a full pose) or starts per seed angle (a free axis: 4 seed angles).
    seed : int
        Seed of the random starts.
    near : array-like (nq,), optional
        Reference configuration: angles are taken as the 2π-equivalent nearest it, and the
        solutions are sorted by distance to it (default: the zero configuration).
    tol : float
        Position [m] and rotation [rad] tolerance.
    free_step : float
        Free-angle grid step for a 5-DoF target [rad].

    Raises
    ------
    UnreachableTarget, NoSolutionInLimits, FrameNotFound, InputError
    """
    chain = Chain(robot, frame, margin=margin)
    tgt = as_target(target, free_axis, free_range)
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise InputError(f"starts must be a positive integer, got {starts!r}")
    rng = np.random.default_rng(seed)
    ref = None if near is None else chain.coordinates(np.asarray(near, dtype=float)[None])[0]
    if tgt.free_axis is None:
        theta, _, best = seed_solutions(chain, tgt, np.zeros(1), [0], int(starts), rng, tol=tol,
                                        max_iter=40)
        phis = np.zeros(len(theta))
        total = int(starts)
    elif len(chain.active) > 6:  # redundant: distinct points of the 2-D solution set
        res = newton(chain, chain.random(int(starts), rng), tgt.position, tgt.rotation,
                     axis=tgt.free_axis, tol=tol, max_iter=40, max_step=1.0, damping=0.1)
        theta = _distinct(chain, res.theta[res.converged])
        phis = free_angle_of(tgt, chain.kinematics(theta, joints=False).rotation) if len(
            theta) else np.zeros(0)
        k = int(np.argmin(res.position_error / chain.length + res.rotation_error))
        best, total = (float(res.position_error[k]), float(res.rotation_error[k])), int(starts)
    else:
        sheets, best = find_sheets(chain, tgt, step=free_step, starts=max(8, int(starts) // 4),
                                   rng=rng)
        theta, phis = _per_branch(chain, tgt, sheets, ref)
        total = sheets.starts
    if len(theta) == 0:
        raise _unreachable(chain, tgt, total, best)
    rep, within = chain.representative(theta, ref)
    if not np.any(within):
        raise _outside(chain, theta, margin)
    rep, phis = rep[within], phis[within]
    R = tgt.rotation_at(phis)
    res = newton(chain, rep, tgt.position, R, tol=tol, max_iter=10)
    batch = chain.kinematics(res.theta)
    names = labels(chain, batch, np.arange(len(rep)))
    sig = chain.sigma_min(batch.jacobian)
    order = np.argsort(np.max(np.abs(chain.wrapped_difference(
        res.theta, np.zeros(robot.nv) if ref is None else ref)), axis=1), kind="stable")
    sols = []
    for i in order:
        if not res.converged[i]:
            continue
        sols.append(IKSolution(chain.configurations(res.theta[i:i + 1])[0], res.theta[i],
                               names[i], float(res.position_error[i]),
                               float(res.rotation_error[i]), float(sig[i]), float(phis[i])))
    return IKResult(tuple(sols), robot.name, chain.frame, tgt.placement, tgt.free_axis,
                    chain.margin, total, int(np.sum(~within)))


def _per_branch(chain, tgt, sheets, ref):
    """One solution per branch label: the grid point nearest φ = 0 within the limits."""
    if sheets.count == 0:
        return np.zeros((0, chain.robot.nv)), np.zeros(0)
    b, k = np.nonzero(sheets.found)
    theta = sheets.theta[b, k]
    phi = sheets.phi[k]
    _, within = chain.representative(theta, ref)
    batch = chain.kinematics(theta)
    names = labels(chain, batch, b)
    out_t, out_p = [], []
    for name in dict.fromkeys(names):
        sel = np.array([n == name for n in names])
        pool = sel & within if np.any(sel & within) else sel
        i = np.flatnonzero(pool)[np.argmin(np.abs(phi[pool]))]
        out_t.append(theta[i])
        out_p.append(phi[i])
    return np.array(out_t), np.array(out_p)
