r"""All IK branches of a target over a grid of the free angle: multi-start seeds, continuation.

For a 5-DoF target the solutions of a non-redundant arm form curves ``θ(φ)`` over the free
angle. :func:`find_sheets` finds them on a grid ``φ_0 .. φ_{N-1}`` (step ``h``):

1. **seeds**: damped-Newton IK of the full pose at a few grid angles from random starts within
   the joint limits (:func:`~stiffkit.task.kinematics.newton`), deduplicated modulo 2π;
2. **continuation**: every distinct seed is followed in both directions at once, in steps of
   up to five grid steps: predictor ``θ + Δφ dθ/dφ + Δφ²/2 d²θ/dφ²`` with
   ``J dθ/dφ = [0; a]`` (``a`` the free axis in world axes: turning the target about its own
   axis), corrector Newton; a step is kept only when the corrector converges close to the
   predictor (no jump to another branch), else it is halved, down to 1/16 of a grid step
   (near a fold, where the free angle turns back and two branches meet, or a singularity);
   the grid points between the steps are then filled at once (Hermite predictor, Newton);
3. rows that meet another row on the same branch stop there; rows that coincide anywhere are
   merged into sheets.

For a redundant arm (more than six joints move the frame) the solutions at one free angle form
a continuum: the sheets are those followed from up to 8 seeds, a sample of it.

Joint limits are ignored while following (a sheet may leave its limits and come back):
feasibility is decided per grid point afterwards. A full-pose target (no free axis) is the
one-point grid ``φ = 0``: the sheets are the distinct IK solutions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kinematics import Chain, newton
from .targets import TaskTarget

__all__ = ["Sheets", "free_angle_grid", "find_sheets", "seed_solutions", "trace"]

#: Joint-space distance below which two solutions are the same [rad or m].
SAME = 1e-5
#: Largest predictor step [rad]: longer steps are halved (the curve turns fast there).
MAX_PREDICTOR = 0.6
#: Largest corrector move [rad]: more is a jump to another branch.
MAX_CORRECTION = 0.1
#: Two rows meet where their joints agree to this [rad or m] (traced to 1e-6).
MEET = 1e-4
#: Seeds followed for a redundant arm (more than six joints move the frame).
MAX_REDUNDANT_SEEDS = 8


@dataclass
class Sheets:
    """IK branches over the free-angle grid.

    Attributes
    ----------
    phi : ndarray (N,)
        Free angles [rad] (relative to the target's orientation).
    periodic : bool
        True when the grid covers the whole circle (``φ_{N-1} + h ≡ φ_0``).
    theta : ndarray (B, N, nv)
        Joint coordinates of branch ``b`` at ``φ_k`` [rad or m], continuous along each branch
        (not wrapped into the limits); NaN where not found.
    found : ndarray (B, N) of bool
    starts : int
        IK starts used for the seeds.
    edge_phi, edge_theta : ndarray (E,), (E, nv)
        Where a branch stops between grid points (a fold of the free angle, where two
        branches meet, or a singularity): the last point reached, within 1/512 of a grid step
        of it.
    """

    phi: np.ndarray
    periodic: bool
    theta: np.ndarray
    found: np.ndarray
    starts: int
    edge_phi: np.ndarray
    edge_theta: np.ndarray

    @property
    def count(self) -> int:
        return len(self.theta)

    @property
    def step(self) -> float:
        return float(self.phi[1] - self.phi[0]) if len(self.phi) > 1 else 0.0


def free_angle_grid(target: TaskTarget, step: float) -> tuple[np.ndarray, bool]:
    """The free-angle grid [rad] and whether it is periodic (the whole circle)."""
    if target.free_axis is None:
        return np.zeros(1), False
    if target.free_range is None:
        n = max(4, int(math.ceil(2 * math.pi / step - 1e-9)))
        return np.arange(n) * (2 * math.pi / n) - math.pi, True
    lo, hi = target.free_range
    if hi - lo > 2 * math.pi - 1e-9:
        n = max(4, int(math.ceil((hi - lo) / step - 1e-9)))
        return lo + np.arange(n) * ((hi - lo) / n), True
    n = max(2, int(math.ceil((hi - lo) / step - 1e-9)) + 1)
    return np.linspace(lo, hi, n), False


def _distinct(chain: Chain, theta: np.ndarray) -> np.ndarray:
    """Rows of ``theta`` that differ (modulo 2π for angles) by more than :data:`SAME`."""
    keep: list[np.ndarray] = []
    for x in theta:
        if not any(np.max(np.abs(chain.wrapped_difference(x, u))) < SAME for u in keep):
            keep.append(x)
    return np.array(keep).reshape(-1, theta.shape[1])


def seed_solutions(chain: Chain, target: TaskTarget, phi: np.ndarray, indices, starts: int,
                   rng, *, tol: float = 1e-10, max_iter: int = 30):
    """Distinct full-pose IK solutions at ``phi[indices]`` from ``starts`` random starts each.

    Returns ``(theta (m, nv), index (m,), best)``: the solutions, their grid index, and the
    smallest (position [m], rotation [rad]) error reached by any start (the distance to the
    target when nothing converges).
    """
    indices = np.asarray(indices, dtype=int)
    th0 = chain.random(starts * len(indices), rng)
    idx = np.repeat(indices, starts)
    R = target.rotation_at(phi[idx])
    res = newton(chain, th0, target.position, R, tol=tol, max_iter=max_iter, max_step=1.0,
                 damping=0.1)
    thetas, where = [], []
    for i in indices:
        sel = res.converged & (idx == i)
        d = _distinct(chain, res.theta[sel])
        thetas.append(d)
        where.append(np.full(len(d), i))
    score = res.position_error / chain.length + res.rotation_error
    k = int(np.argmin(score))
    best = (float(res.position_error[k]), float(res.rotation_error[k]))
    return np.concatenate(thetas), np.concatenate(where), best


def _tangent(J: np.ndarray, a: np.ndarray, active: np.ndarray) -> np.ndarray:
    """Minimal-norm ``dθ/dφ`` (n, nv) with ``J dθ/dφ = [0; a]``."""
    n = len(J)
    Ja = J[:, :, active]
    xi = np.zeros((n, 6, 1))
    xi[:, 3:, 0] = a
    A = Ja @ np.swapaxes(Ja, 1, 2) + 1e-14 * np.eye(6)
    t = np.zeros((n, J.shape[2]))
    t[:, active] = (np.swapaxes(Ja, 1, 2) @ np.linalg.solve(A, xi))[:, :, 0]
    return t


def trace(chain: Chain, target: TaskTarget, phi: np.ndarray, periodic: bool, seeds: np.ndarray,
          index: np.ndarray, sign: np.ndarray, steps: np.ndarray, *, tol: float = 1e-9,
          coarse: int = 5, coarse_tol: float = 1e-6, min_fraction: float = 1 / 16):
    """Follow each seed (m, nv) from grid index ``index`` in direction ``sign`` (±1) for
    ``steps`` grid steps (all rows at once).

    Steps of up to ``coarse`` grid steps; a failed step is retried with half the step (down to
    ``min_fraction`` of a grid step), so a row stops close to a fold (where the free angle
    turns back and two branches meet) or a singularity. The grid points skipped by long steps
    are then filled at once: cubic Hermite interpolation between the points reached (values
    and tangents), corrected by Newton to ``tol``.

    A row also stops where it reaches a grid point another row has reached with the same
    joints (the two followed the same branch towards each other).

    Returns ``theta (m, N, nv)`` (NaN where not reached), ``found (m, N)`` and the rows that
    stopped early at a fold or singularity: ``(row, last grid index, φ, θ)`` of the furthest
    point reached.
    """
    m, nv = seeds.shape
    N = len(phi)
    theta = np.full((m, N, nv), np.nan)
    found = np.zeros((m, N), dtype=bool)
    rows_all = np.arange(m)
    theta[rows_all, index] = seeds
    found[rows_all, index] = True
    if N == 1 or m == 0:
        return theta, found, []
    h = float(phi[1] - phi[0])
    H = coarse * h
    a = target.axis_world
    sign = np.asarray(sign, dtype=float)
    steps = np.array(steps, dtype=int)
    start = np.asarray(index, dtype=int)
    cur = np.array(seeds, dtype=float)
    t_cur = _tangent(chain.kinematics(cur, joints=False).jacobian, a, chain.active)
    t_prev = np.full_like(t_cur, np.nan)
    dprev = np.zeros(m)
    nodes = [[(0, cur[r].copy(), t_cur[r].copy())] for r in range(m)]
    seen = found.copy()  # grid points reached by each row (coarse accuracy)
    seen_theta = theta.copy()
    at = np.zeros(m)  # distance travelled along the row's direction [rad]
    done = np.zeros(m, dtype=int)  # grid steps completed
    step = np.full(m, H)
    alive = steps > 0
    while np.any(alive):
        rows = np.flatnonzero(alive)
        k = np.maximum(1, np.floor(step[rows] / h + 1e-9)).astype(int)
        k = np.minimum(k, steps[rows] - done[rows])
        goal = (done[rows] + k) * h
        ds = np.minimum(step[rows], goal - at[rows])  # > 0
        curv = np.where(np.isfinite(t_prev[rows]), (t_cur[rows] - t_prev[rows])
                        / np.maximum(dprev[rows], 1e-300)[:, None], 0.0)
        pred = cur[rows] + (sign[rows] * ds)[:, None] * t_cur[rows] + (
            0.5 * ds * ds * sign[rows])[:, None] * curv
        rot = target.rotation_at(phi[start[rows]] + sign[rows] * (at[rows] + ds))
        res = newton(chain, pred, target.position, rot, tol=coarse_tol, max_iter=3,
                     max_step=0.2)
        move = np.max(np.abs(res.theta - pred), axis=1)
        ok = res.converged & (move <= MAX_CORRECTION) & (
            np.max(np.abs(pred - cur[rows]), axis=1) <= MAX_PREDICTOR)
        good = rows[ok]
        cur[good] = res.theta[ok]
        at[good] += ds[ok]
        t_prev[good] = t_cur[good]
        dprev[good] = ds[ok]
        t_cur[good] = _tangent(res.jacobian[ok], a, chain.active)
        reached = ok & (np.abs(goal - at[rows]) <= 1e-9 * h)
        met = []
        for r in rows[reached]:
            done[r] = int(round(at[r] / h))
            at[r] = done[r] * h
            nodes[r].append((done[r], cur[r].copy(), t_cur[r].copy()))
            i = int((start[r] + sign[r] * done[r]) % N)
            others = np.flatnonzero(seen[:, i])
            if others.size and np.min(np.max(np.abs(chain.wrapped_difference(
                    seen_theta[others, i], cur[r])), axis=1)) < MEET:
                met.append(r)  # another row already followed this branch from here on
            seen[r, i] = True
            seen_theta[r, i] = cur[r]
        step[good] = np.minimum(2.0 * step[good], H)
        bad = rows[~ok]
        step[bad] *= 0.5
        alive[bad] = step[bad] >= min_fraction * h - 1e-15
        hit = rows[reached]
        alive[hit] = done[hit] < steps[hit]
        alive[met] = False
        steps[met] = done[met]
    _fill(chain, target, phi, theta, found, sign, start, nodes, tol)
    stopped = np.flatnonzero(done < steps)
    edges = [(int(r), int((start[r] + sign[r] * done[r]) % N),
              float(phi[start[r]] + sign[r] * at[r]), cur[r].copy()) for r in stopped]
    return theta, found, edges


def _fill(chain, target, phi, theta, found, sign, start, nodes, tol) -> None:
    """Grid points between the points a row reached: Hermite predictor, Newton corrector."""
    N = len(phi)
    h = float(phi[1] - phi[0])
    ivs = [(r, d0, d1, x0, x1, t0, t1) for r, row in enumerate(nodes)
           for (d0, x0, t0), (d1, x1, t1) in zip(row[:-1], row[1:], strict=True)]
    if not ivs:
        return
    r = np.array([v[0] for v in ivs])
    d0 = np.array([v[1] for v in ivs])
    cnt = np.array([v[2] for v in ivs]) - d0  # points d0+1 .. d1 of each interval
    X0, X1 = np.array([v[3] for v in ivs]), np.array([v[4] for v in ivs])
    T0, T1 = np.array([v[5] for v in ivs]), np.array([v[6] for v in ivs])
    k = np.repeat(np.arange(len(ivs)), cnt)
    off = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt) + 1
    u = (off / cnt[k])[:, None]
    L = (cnt[k] * h * sign[r[k]])[:, None]  # signed free-angle span
    P = ((2 * u**3 - 3 * u**2 + 1) * X0[k] + (u**3 - 2 * u**2 + u) * L * T0[k]
         + (-2 * u**3 + 3 * u**2) * X1[k] + (u**3 - u**2) * L * T1[k])
    rows = r[k]
    i = ((start[rows] + sign[rows] * (d0[k] + off)) % N).astype(int)
    res = newton(chain, P, target.position, target.rotation_at(phi[i]), tol=tol, max_iter=5,
                 max_step=0.2)
    ok = res.converged & (np.max(np.abs(res.theta - P), axis=1) <= MAX_CORRECTION)
    theta[rows[ok], i[ok]] = res.theta[ok]
    found[rows[ok], i[ok]] = True


def _on_sheets(chain, theta, found, x, i) -> bool:
    for b in range(len(theta)):
        if found[b, i] and np.max(np.abs(chain.wrapped_difference(x, theta[b, i]))) < SAME:
            return True
    return False


def _merge(chain: Chain, theta: np.ndarray, found: np.ndarray):
    """Merge rows that coincide (modulo 2π) at a common grid point; returns the sheets and the
    sheet each row went to."""
    keep_t, keep_f = [], []
    owner = np.empty(len(theta), dtype=int)
    for b in range(len(theta)):
        for s, (t, f) in enumerate(zip(keep_t, keep_f, strict=True)):
            common = np.flatnonzero(f & found[b])
            if common.size == 0:
                continue
            d = chain.wrapped_difference(theta[b, common], t[common])
            same = np.max(np.abs(d), axis=1) < SAME
            if not np.any(same):
                continue
            c = common[np.argmax(same)]
            shift = t[c] - theta[b, c]  # a multiple of 2π per angle
            add = found[b] & ~f
            t[add] = theta[b, add] + shift
            f |= found[b]
            owner[b] = s
            break
        else:
            owner[b] = len(keep_t)
            keep_t.append(theta[b].copy())
            keep_f.append(found[b].copy())
    if not keep_t:
        return theta[:0], found[:0], owner
    return np.array(keep_t), np.array(keep_f), owner


def find_sheets(chain: Chain, target: TaskTarget, *, step: float, starts: int = 16,
                seed_angles: int = 4, rng=None, tol: float = 1e-9, coarse: int = 5):
    """The IK branches of ``target`` over the free-angle grid (module docstring).

    Every distinct seed is followed both ways until it meets another row on the same branch,
    a fold or singularity, or the end of the grid; rows that coincide are merged into sheets.

    Returns ``(sheets, best)`` with ``best`` the smallest (position [m], rotation [rad]) error
    any seed reached.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    phi, periodic = free_angle_grid(target, step)
    N = len(phi)
    nv = chain.robot.nv
    K = min(seed_angles, N)
    idx = np.unique(np.round(np.linspace(0, N, K, endpoint=False)).astype(int))
    seeds, where, best = seed_solutions(chain, target, phi, idx, starts, rng)
    total = starts * len(idx)
    if len(chain.active) > 6 and len(seeds) > MAX_REDUNDANT_SEEDS:
        # a redundant arm: every start lands on its own point of the self-motion; follow a
        # spread of them (the optimum is then the best found, not provably global)
        keep = np.linspace(0, len(seeds) - 1, MAX_REDUNDANT_SEEDS).round().astype(int)
        seeds, where = seeds[keep], where[keep]
    if len(seeds) == 0:
        return Sheets(phi, periodic, np.zeros((0, N, nv)), np.zeros((0, N), bool), total,
                      np.zeros(0), np.zeros((0, nv))), best
    sgn = np.tile([1, -1], len(seeds))
    src = np.repeat(np.arange(len(seeds)), 2)
    start = where[src]
    steps = np.full(len(src), N - 1) if periodic else np.where(sgn > 0, N - 1 - start, start)
    theta, found, stops = trace(chain, target, phi, periodic, seeds[src], start, sgn, steps,
                                tol=tol, coarse=coarse)
    sheets_t, sheets_f, _ = _merge(chain, theta, found)
    while True:  # merging is greedy: merged sheets may now overlap sheets kept before them
        again_t, again_f, _ = _merge(chain, sheets_t, sheets_f)
        if len(again_t) == len(sheets_t):
            break
        sheets_t, sheets_f = again_t, again_f
    edge_phi = np.array([p for _, _, p, _ in stops])
    edge_theta = np.array([x for _, _, _, x in stops]).reshape(-1, nv)
    return Sheets(phi, periodic, sheets_t, sheets_f, total, edge_phi, edge_theta), best
