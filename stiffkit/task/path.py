r"""Postures along a path: the free angle and branch per waypoint that minimise the summed
objective with a bounded joint step, by dynamic programming.

``plan_path(robot, "path.csv", free_axis="z", max_joint_step=...)``:

1. every IK branch over the free-angle grid at the first waypoint
   (:func:`~stiffkit.task.scan.find_sheets`), then each (branch, free angle) state carried to
   the next waypoint by Newton's method (predictor: linear extrapolation of the last two),
   all states at once; every ``reseed_every`` waypoints new branches are looked for;
2. the objective at every feasible state (joint limits with margin, ``σ_min``), batched;
3. dynamic programming: the cost of a state is its objective (``sign·f``) plus the cheapest
   predecessor from which every joint moves at most ``max_joint_step``
   (:math:`V_k(s) = f_k(s) + \min_{s': |θ_k(s) - θ_{k-1}(s')|_\infty \le δ} V_{k-1}(s')`);
   angles of joints whose range spans a full turn are compared modulo 2π and unwound
   afterwards, waypoint by waypoint, to the 2π-equivalent nearest the previous one;
4. the branch label per waypoint (switches reported), and the deflection under the process
   wrench for the chosen postures and a reference sequence, side by side.

With full-pose waypoints (quaternions) and ``free_axis=None`` only the branch is chosen.
Tool axes (``ax, ay, az``) fix the frame up to the rotation about ``free_axis``; the free angle
0 is carried along the path by the smallest rotation from one tool axis to the next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from ..state import as_wrench
from .csvfiles import PathData, read_path, write_joints
from .dp import dynamic_programme, unwind
from .evaluation import Evaluation
from .ik import _unreachable, free_angle_of, labels
from .kinematics import Chain, newton
from .objectives import Deflection, make_objective
from .rotations import minimal_rotation, quat_to_rotation
from .scan import SAME, find_sheets, seed_solutions, trace
from .targets import TaskTarget, as_free_axis

__all__ = ["plan_path", "PathResult", "path_targets"]


#: Default joint-step bound between waypoints [rad].
_TEN_DEGREES = math.radians(10.0)


def path_targets(data: PathData, free_axis) -> np.ndarray:
    """Frame → world placements (n, 4, 4) of a path's waypoints (module docstring)."""
    n = len(data)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, 3] = data.position
    if data.quaternion is not None:
        T[:, :3, :3] = quat_to_rotation(data.quaternion)
        return T
    e = as_free_axis(free_axis)
    if e is None:
        raise InputError("a path of tool axes (ax, ay, az) needs a free axis (the frame axis "
                         "that points along the tool): free_axis='x', 'y' or 'z'")
    R = minimal_rotation(e, data.axis[0])
    T[0, :3, :3] = R
    for k in range(1, n):
        R = minimal_rotation(data.axis[k - 1], data.axis[k]) @ R
        T[k, :3, :3] = R
    return T


@dataclass(frozen=True)
class PathResult:
    """Postures chosen along a path.

    Attributes
    ----------
    q : ndarray (n, nq)
        Configurations [rad or m], continuous from waypoint to waypoint.
    theta : ndarray (n, nv)
        The same as joint coordinates.
    free_angle : ndarray (n,)
        Free angle per waypoint [rad].
    branch : tuple of str
        Branch label per waypoint.
    value : ndarray (n,)
        Objective per waypoint, in ``unit``; ``total`` its sum.
    joint_step : ndarray (n - 1,)
        Largest joint move between consecutive waypoints [rad or m]; ``max_joint_step`` the
        bound.
    switches : tuple of (int, str, str)
        ``(waypoint, from, to)`` where the branch label changes.
    wrench : ndarray (n, 6) or None
        Process wrench [N, N·m] at the tool point, world axes.
    deflection, reference_deflection : ndarray (n, 6) or None
        ``C w`` [m, rad] at the chosen and at the reference postures (NaN where the reference
        does not reach).
    reference_q : ndarray (n, nq) or None
        The reference (taught) postures: given, or the free angle 0 followed from the first
        waypoint on the branch chosen there (or, where that branch does not reach φ = 0 within
        the limits, the nearest branch that does); NaN rows where it is lost.
    reference_value : ndarray (n,)
    targets : ndarray (n, 4, 4)
    objective, unit, sense, frame, method, robot : str
    """

    q: np.ndarray
    theta: np.ndarray
    free_angle: np.ndarray
    branch: tuple
    value: np.ndarray
    total: float
    joint_step: np.ndarray
    max_joint_step: np.ndarray
    switches: tuple
    wrench: np.ndarray | None
    deflection: np.ndarray | None
    reference_q: np.ndarray | None
    reference_value: np.ndarray
    reference_deflection: np.ndarray | None
    targets: np.ndarray
    objective: str
    unit: str
    sense: str
    frame: str
    method: str
    robot: str

    def __post_init__(self) -> None:
        for name in ("q", "theta", "free_angle", "value", "joint_step", "targets"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    def __len__(self) -> int:
        return len(self.q)

    def table(self, every: int = 1) -> str:
        """Waypoint, branch, free angle, objective and the tool deflection [mm] (chosen vs
        reference) as text."""
        name = f"{self.objective} [{self.unit}]"
        head = (f"{'wp':>5} {'branch':<27}{'φ [deg]':>9}{name:>24}"
                f"{'|δp| [mm]':>11}{'ref |δp| [mm]':>15}")
        lines = [head]
        for k in range(0, len(self), max(1, int(every))):
            d = r = math.nan
            if self.deflection is not None:
                d = 1e3 * float(np.linalg.norm(self.deflection[k, :3]))
                r = 1e3 * float(np.linalg.norm(self.reference_deflection[k, :3]))
            lines.append(f"{k:>5} {self.branch[k]:<27}{math.degrees(self.free_angle[k]):>9.2f}"
                         f"{self.value[k]:>24.6g}{d:>11.4f}{r:>15.4f}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        def arr(a):
            return None if a is None else np.where(np.isfinite(a), a, np.nan).tolist()

        return {"robot": self.robot, "frame": self.frame, "method": self.method,
                "objective": self.objective, "unit": self.unit, "sense": self.sense,
                "q": self.q.tolist(), "free_angle": self.free_angle.tolist(),
                "branch": list(self.branch), "value": self.value.tolist(), "total": self.total,
                "joint_step": self.joint_step.tolist(),
                "max_joint_step": self.max_joint_step.tolist(),
                "switches": [list(s) for s in self.switches], "wrench": arr(self.wrench),
                "deflection": arr(self.deflection),
                "reference_q": arr(self.reference_q),
                "reference_deflection": arr(self.reference_deflection),
                "units": {"q": "rad or m", "free_angle": "rad", "value": self.unit,
                          "joint_step": "rad or m", "wrench": "N, N·m",
                          "deflection": "m, m, m, rad, rad, rad"}}

    def write_joints(self, path, robot, *, degrees: bool = False):
        """Write the chosen joints of ``robot`` to CSV (``<joint> [rad]`` columns)."""
        return write_joints(path, robot, self.theta, degrees=degrees)

    def plot(self, axes=None):
        """Tool deflection along the path, chosen vs reference, and the free angle; returns
        the Axes (matplotlib)."""
        from .plots import plot_path

        return plot_path(self, axes=axes)


def _as_data(path) -> PathData:
    if isinstance(path, PathData):
        return path
    if isinstance(path, (str, bytes)) or hasattr(path, "__fspath__"):
        return read_path(path)
    T = np.asarray(path, dtype=float)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise InputError("path must be a CSV file, PathData or an (n, 4, 4) array of poses [m]")
    from .rotations import rotation_to_quat

    return PathData(T[:, :3, 3].copy(), None, rotation_to_quat(T[:, :3, :3]), None, "array")


def _wrenches(data: PathData, wrench, n: int) -> np.ndarray | None:
    if data.wrench is not None:
        if wrench is not None:
            raise InputError("the path file has a wrench per waypoint; do not give wrench= too")
        return data.wrench
    if wrench is None:
        return None
    return np.tile(np.array(as_wrench(wrench)), (n, 1))


def _steps(chain, max_joint_step) -> np.ndarray:
    d = np.array(max_joint_step, dtype=float).reshape(-1)
    if d.size == 1:
        d = np.full(chain.robot.nv, d[0])
    if d.size != chain.robot.nv or not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise InputError(f"max_joint_step must be a positive number or one per joint "
                         f"({chain.robot.nv}) [rad or m], got {max_joint_step!r}")
    return d


def plan_path(robot, path, *, frame: str | None = None, free_axis="z", objective="compliance",
              method: str = "joints", max_joint_step=_TEN_DEGREES, wrench=None,
              free_step: float = math.radians(5.0), margin: float = 0.0,
              min_sigma: float = 0.0, reference=None, starts: int = 16, seed: int = 0,
              reseed_every: int = 50) -> PathResult:
    """Choose the postures along ``path`` (module docstring).

    Parameters
    ----------
    path : str or path-like (CSV, :mod:`stiffkit.task.csvfiles`), PathData, or (n, 4, 4)
        The waypoints.
    free_axis : "x", "y", "z", a unit vector or None
        Frame axis about which the rotation is free (along the tool axis for ``ax, ay, az``
        rows).
    objective : Objective, str or callable
        Summed along the path (:mod:`stiffkit.task.objectives`); ``"deflection"`` takes each
        waypoint's wrench.
    max_joint_step : float or array (nv,)
        Largest move of any joint between consecutive waypoints [rad or m].
    wrench : array-like (6,), optional
        Process wrench for every waypoint [N, N·m], world axes (when the file has none).
    free_step : float
        Free-angle grid [rad]; should be below the joint step a free-angle change causes, or
        the free angle can only change in grid steps.
    reference : array-like (n, nq) or (n, nv), optional
        Reference (taught) joints; default: the free angle 0 on the first chosen branch.
    reseed_every : int
        Look for branches that were not there at the start every this many waypoints.

    Raises
    ------
    PathNotFollowable, PathFileError, UnreachableTarget, InputError
    """
    data = _as_data(path)
    n = len(data)
    chain = Chain(robot, frame, margin=margin)
    step = _steps(chain, max_joint_step)
    if method not in ("joints", "vjm"):
        raise InputError(f"method must be 'joints' or 'vjm', got {method!r}")
    T = path_targets(data, free_axis)
    e = as_free_axis(free_axis)
    W = _wrenches(data, wrench, n)
    obj = Deflection(None) if objective == "deflection" else make_objective(objective)
    first = TaskTarget(T[0], e)
    sheets, best = find_sheets(chain, first, step=free_step, starts=starts,
                               rng=np.random.default_rng(seed))
    if sheets.count == 0:
        raise _unreachable(chain, first, sheets.starts, best)
    phi = sheets.phi
    TH, FOUND = _carry(chain, T, e, sheets, reseed_every, starts, seed)
    value, feas, rep = _evaluate(chain, T, e, phi, TH, FOUND, obj, method, W, min_sigma)
    picks = dynamic_programme(chain, rep, feas, obj.sign * value, step, n)
    sel_b = picks // len(phi)
    theta = unwind(chain, rep[np.arange(n), picks], step)
    batch = chain.kinematics(theta)
    names = labels(chain, batch, sel_b)
    switches = tuple((k, names[k - 1], names[k]) for k in range(1, n) if names[k] != names[k - 1])
    fa = np.zeros(n) if e is None else np.array(
        [float(free_angle_of(TaskTarget(T[k], e), batch.rotation[k])) for k in range(n)])
    ref_theta = _reference(chain, T, e, reference, TH, FOUND, sel_b[0], phi)
    ev = Evaluation(robot, chain.frame, method, chain.configurations(theta),
                    axis=_axes(T, e), wrench=W)
    chosen_value = obj.values(ev)
    ok_ref = np.all(np.isfinite(ref_theta), axis=1)
    ref_value = np.full(n, np.nan)
    defl = ref_defl = None
    if np.any(ok_ref):
        ev_ref = Evaluation(robot, chain.frame, method, chain.configurations(ref_theta[ok_ref]),
                            axis=_axes(T, e)[ok_ref] if e is not None else None,
                            wrench=None if W is None else W[ok_ref])
        ref_value[ok_ref] = obj.values(ev_ref)
    if W is not None:
        defl = np.einsum("nij,nj->ni", ev.compliance(), W)
        ref_defl = np.full((n, 6), np.nan)
        if np.any(ok_ref):
            ref_defl[ok_ref] = np.einsum("nij,nj->ni", ev_ref.compliance(), W[ok_ref])
    dq = np.abs(np.diff(theta, axis=0))
    return PathResult(
        q=chain.configurations(theta), theta=theta, free_angle=fa, branch=tuple(names),
        value=chosen_value, total=float(np.sum(chosen_value)),
        joint_step=np.max(dq, axis=1) if n > 1 else np.zeros(0), max_joint_step=step,
        switches=switches, wrench=W, deflection=defl,
        reference_q=_nan_rows(chain.configurations(np.where(np.isfinite(ref_theta), ref_theta,
                                                             0.0)), ~ok_ref),
        reference_value=ref_value, reference_deflection=ref_defl, targets=T,
        objective=obj.name, unit=obj.unit, sense=obj.sense, frame=chain.frame, method=method,
        robot=robot.name)


def _nan_rows(a: np.ndarray, rows: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a[rows] = np.nan
    return a


def _axes(T, e) -> np.ndarray | None:
    return None if e is None else T[:, :3, :3] @ e


def _carry(chain, T, e, sheets, reseed_every, starts, seed):
    """States (n, B, N, nv) carried from waypoint to waypoint (NaN where lost)."""
    n = len(T)
    phi = sheets.phi
    N = len(phi)
    nv = chain.robot.nv
    TH = np.full((n, sheets.count, N, nv), np.nan)
    FOUND = np.zeros((n, sheets.count, N), dtype=bool)
    TH[0], FOUND[0] = sheets.theta, sheets.found
    rot_e = TaskTarget(np.eye(4), e).rotation_at(phi) if e is not None else np.eye(3)[None]
    rng = np.random.default_rng(seed + 1)
    for k in range(1, n):
        f = FOUND[k - 1]
        b, j = np.nonzero(f)
        pred = TH[k - 1, b, j]
        if k >= 2:
            both = FOUND[k - 2, b, j]
            pred[both] += TH[k - 1, b[both], j[both]] - TH[k - 2, b[both], j[both]]
        R = T[k, :3, :3] @ rot_e[j]
        res = newton(chain, pred, T[k, :3, 3], R, tol=1e-9, max_iter=6, max_step=0.2)
        ok = res.converged & (np.max(np.abs(res.theta - TH[k - 1, b, j]), axis=1) <= 0.5)
        TH[k, b[ok], j[ok]] = res.theta[ok]
        FOUND[k, b[ok], j[ok]] = True
        if reseed_every and (k % reseed_every == 0 or not np.any(FOUND[k])):
            TH, FOUND = _reseed(chain, T[k], e, phi, sheets.periodic, TH, FOUND, k, starts, rng)
    return TH, FOUND


def _reseed(chain, Tk, e, phi, periodic, TH, FOUND, k, starts, rng):
    """Branches at waypoint ``k`` that no carried state follows become new rows."""
    target = TaskTarget(Tk, e)
    N = len(phi)
    idx = np.unique(np.round(np.linspace(0, N, min(4, N), endpoint=False)).astype(int))
    seeds, where, _ = seed_solutions(chain, target, phi, idx, starts, rng)
    new = []
    for x, i in zip(seeds, where, strict=True):
        known = TH[k, FOUND[k, :, i], i]
        if known.size and np.min(np.max(np.abs(chain.wrapped_difference(known, x)), axis=1)) \
                < SAME:
            continue
        if any(i == i2 and np.max(np.abs(chain.wrapped_difference(x, x2))) < SAME
               for x2, i2 in new):
            continue
        new.append((x, i))
    if not new:
        return TH, FOUND
    xs = np.array([x for x, _ in new])
    ii = np.array([i for _, i in new])
    steps = np.full(len(ii), N - 1) if periodic else None
    sgn = np.concatenate([np.ones(len(ii)), -np.ones(len(ii))])
    src = np.concatenate([np.arange(len(ii))] * 2)
    start = ii[src]
    if steps is None:
        steps = np.where(sgn > 0, N - 1 - start, start)
    else:
        steps = np.full(len(src), N - 1)
    th, fo, _ = trace(chain, target, phi, periodic, xs[src], start, sgn, steps)
    rows_t = np.full((len(ii), N, chain.robot.nv), np.nan)
    rows_f = np.zeros((len(ii), N), dtype=bool)
    for r, s in enumerate(src):
        add = fo[r] & ~rows_f[s]
        rows_t[s, add] = th[r, add]
        rows_f[s] |= fo[r]
    pad_t = np.full((TH.shape[0], len(ii)) + TH.shape[2:], np.nan)
    pad_f = np.zeros((FOUND.shape[0], len(ii), N), dtype=bool)
    pad_t[k], pad_f[k] = rows_t, rows_f
    return np.concatenate([TH, pad_t], axis=1), np.concatenate([FOUND, pad_f], axis=1)


def _evaluate(chain, T, e, phi, TH, FOUND, obj, method, W, min_sigma):
    """Objective (n, S), feasibility (n, S) and representatives (n, S, nv)."""
    n, B, N, nv = TH.shape
    flat = TH.reshape(n, B * N, nv)
    found = FOUND.reshape(n, B * N)
    k, s = np.nonzero(found)
    rep = np.full((n, B * N, nv), np.nan)
    value = np.full((n, B * N), np.nan)
    feas = np.zeros((n, B * N), dtype=bool)
    if k.size == 0:
        return value, feas, rep
    r, within = chain.representative(flat[k, s])
    rep[k, s] = r
    chunk = 20000
    axes = _axes(T, e)
    for a in range(0, len(k), chunk):
        kk, ss = k[a:a + chunk], s[a:a + chunk]
        q = chain.configurations(rep[kk, ss])
        ev = Evaluation(chain.robot, chain.frame, method, q,
                        axis=None if axes is None else axes[kk],
                        wrench=None if W is None else W[kk])
        sig = chain.sigma_min(ev.jacobian)
        ok = within[a:a + chunk] & (sig >= min_sigma)
        feas[kk, ss] = ok
        v = obj.values(ev)
        value[kk[ok], ss[ok]] = v[ok]
    return value, feas, rep


def _reference(chain, T, e, reference, TH, FOUND, b0, phi) -> np.ndarray:
    """Reference joints (n, nv): given, or the free angle 0 on branch ``b0``."""
    n = len(T)
    if reference is not None:
        th = chain.coordinates(np.asarray(reference, dtype=float))
        if len(th) != n:
            raise InputError(f"reference has {len(th)} rows; the path has {n} waypoints")
        b = chain.kinematics(th, joints=False)
        dp = np.linalg.norm(b.position - T[:, :3, 3], axis=1)
        bad = np.flatnonzero(dp > 1e-6)
        if bad.size:
            raise InputError(f"reference row {int(bad[0]) + 1} does not reach its waypoint: "
                             f"the tool is {dp[bad[0]]:.4g} m away")
        return th
    j0 = int(np.argmin(np.abs((phi + np.pi) % (2 * np.pi) - np.pi)))
    # the branch chosen at the first waypoint if it reaches φ = 0 there within the limits,
    # else the one (reaching it) whose joints are nearest
    cand = np.flatnonzero(FOUND[0, :, j0])
    if cand.size:
        _, within = chain.representative(TH[0, cand, j0])
        if np.any(within):
            cand = cand[within]
        if b0 not in cand:
            d = np.max(np.abs(chain.wrapped_difference(TH[0, cand, j0], TH[0, b0][
                np.argmax(FOUND[0, b0])])), axis=1)
            b0 = int(cand[np.argmin(d)])
    out = np.where(FOUND[:, b0, j0][:, None], TH[:, b0, j0], np.nan)
    rep, within = chain.representative(np.where(np.isfinite(out), out, 0.0))
    rep[~within | ~np.all(np.isfinite(out), axis=1)] = np.nan
    return rep
