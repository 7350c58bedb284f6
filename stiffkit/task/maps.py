r"""Task-space maps: stiffness indices over a plane or box of tool positions.

``task_map(robot, TaskGrid.plane(...), rotation=R)`` solves the IK of every cell (the tool at
the cell's position with orientation ``R``), then computes the map with
:func:`stiffkit.maps.stiffness_map` on those configurations: the same dataset, NetCDF/Zarr
files, chunks, resume and parallel back-ends as joint-space maps, each cell's compliance equal
to a single ``stiffkit.cartesian_stiffness`` call at its IK solution. Cells the branch cannot
reach within the limits have NaN in every variable and ``reachable = 0``.

Branch rule (stated in the map's ``branch_rule`` attribute): the seed cell (the cell nearest
the reference posture's tool position, else nearest the grid's centre, that has a solution)
takes the IK solution nearest the ``reference`` configuration (default: the zero
configuration), or the one whose label is ``branch``; every other cell takes the solution
continued from a solved neighbour (Newton from the neighbour's joints, breadth first, a joint
jump above 0.5 rad refused), so the whole map lies on one branch. Cells this continuation does
not reach within the joint limits (and ``σ_min``) are masked.

With ``free_axis`` and ``objective`` the free angle is optimised per cell: every angle of a
grid is continued from cell to cell and the best feasible one kept (``free_angle``,
``objective`` variables).

Extra variables (beside those of :mod:`stiffkit.maps.dataset`): ``cell_position``
(sample, axis) [m], the target of each cell (defined for every cell); ``reachable`` (sample,)
[1]; ``free_angle`` (sample,) [rad]; ``sigma_min`` (sample,); ``objective`` (sample,) with a
free angle. Grid attributes: ``grid_origin``, ``grid_axes``, ``grid_lower``, ``grid_upper``,
``grid_shape``, ``tool_rotation``, ``cell_size``.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from ..maps.samplers import ArraySampler
from .errors import UnreachableTarget
from .evaluation import Evaluation
from .ik import labels
from .kinematics import Chain, newton
from .objectives import make_objective
from .rotations import check_rotation, rotation_about
from .scan import seed_solutions
from .targets import TaskTarget, as_free_axis, pose_of

__all__ = ["TaskGrid", "TaskSampler", "task_map", "solve_grid"]

#: Largest joint jump from a neighbour's solution [rad or m].
MAX_JUMP = 0.5


@dataclass(frozen=True)
class TaskGrid:
    """A grid of tool positions: ``origin + Σ_i u_i axes[i]`` with ``u_i`` on ``ranges[i]``.

    Attributes
    ----------
    origin : ndarray (3,)
        [m], world (base) frame.
    axes : ndarray (k, 3)
        Orthonormal directions (k = 1, 2 or 3).
    ranges : tuple of (lower, upper, count)
        Offsets along each axis [m] and the number of cells (C order: the last axis varies
        fastest).
    """

    origin: np.ndarray
    axes: np.ndarray
    ranges: tuple

    def __post_init__(self) -> None:
        o = np.array(self.origin, dtype=float).reshape(-1)
        if o.size != 3 or not np.all(np.isfinite(o)):
            raise InputError(f"grid origin must be 3 finite numbers [m], got {self.origin!r}")
        A = np.atleast_2d(np.array(self.axes, dtype=float))
        if A.shape[1] != 3 or not 1 <= len(A) <= 3 or not np.all(np.isfinite(A)):
            raise InputError("grid axes must be 1 to 3 directions of 3 numbers each")
        A = A / np.linalg.norm(A, axis=1)[:, None]
        if np.max(np.abs(A @ A.T - np.eye(len(A)))) > 1e-9:
            raise InputError("grid axes must be orthogonal")
        rs = []
        for r in self.ranges:
            try:
                lo, hi, cnt = float(r[0]), float(r[1]), r[2]
            except (TypeError, IndexError, ValueError):
                raise InputError(f"a grid range is (lower, upper, count), got {r!r}") from None
            if isinstance(cnt, bool) or not isinstance(cnt, (int, np.integer)) or cnt < 1:
                raise InputError(f"grid counts must be positive integers, got {cnt!r}")
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise InputError(f"grid range must be finite with lower <= upper, got {r!r}")
            rs.append((lo, hi, int(cnt)))
        if len(rs) != len(A):
            raise InputError(f"the grid has {len(A)} axes but {len(rs)} ranges")
        object.__setattr__(self, "origin", readonly(o))
        object.__setattr__(self, "axes", readonly(A))
        object.__setattr__(self, "ranges", tuple(rs))

    @classmethod
    def plane(cls, origin, u_axis, v_axis, u_range, v_range) -> TaskGrid:
        """A plane through ``origin`` spanned by ``u_axis`` and ``v_axis``; ranges
        ``(lower, upper, count)`` [m]."""
        return cls(origin, [u_axis, v_axis], (tuple(u_range), tuple(v_range)))

    @classmethod
    def box(cls, lower, upper, counts) -> TaskGrid:
        """An axis-aligned box of world positions from ``lower`` to ``upper`` [m]."""
        lo, hi = np.asarray(lower, float), np.asarray(upper, float)
        return cls(np.zeros(3), np.eye(3), tuple((lo[i], hi[i], counts[i]) for i in range(3)))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(r[2] for r in self.ranges)

    @property
    def n(self) -> int:
        return int(np.prod(self.shape))

    def offsets(self) -> list[np.ndarray]:
        """The offsets [m] along each axis."""
        return [np.linspace(lo, hi, c) if c > 1 else np.array([0.5 * (lo + hi)])
                for lo, hi, c in self.ranges]

    def positions(self) -> np.ndarray:
        """Cell positions (n, 3) [m], C order."""
        mesh = np.meshgrid(*self.offsets(), indexing="ij")
        U = np.stack([m.reshape(-1) for m in mesh], axis=1)
        return self.origin + U @ self.axes

    def cell_size(self) -> float:
        """The smallest cell spacing [m] (for drawing)."""
        steps = [(hi - lo) / (c - 1) for lo, hi, c in self.ranges if c > 1]
        return float(min(steps)) if steps else 0.01

    def describe(self) -> str:
        return (f"TaskGrid(origin={self.origin.tolist()}, axes={self.axes.tolist()}, "
                f"ranges={list(self.ranges)})")


class TaskSampler(ArraySampler):
    """The IK solutions of a task grid as map samples (NaN rows for masked cells), with the
    task's extra variables (module docstring)."""

    def __init__(self, robot, q, extra: dict, schema: dict, attrs: dict, description: str):
        q = np.ascontiguousarray(q, dtype=float)
        q.setflags(write=False)
        self.q = q
        self.n = len(q)
        self.extra = {k: np.ascontiguousarray(v, dtype=float) for k, v in extra.items()}
        self._schema = schema
        self._attrs = attrs
        self._description = description
        h = hashlib.sha256(q.tobytes())
        for k in sorted(self.extra):
            h.update(k.encode())
            h.update(self.extra[k].tobytes())
        h.update(description.encode())
        self._sha = h.hexdigest()

    def check(self, robot) -> None:
        if self.q.shape[1] != robot.nq:
            raise InputError("the task sampler belongs to another robot")

    @property
    def kind(self) -> str:
        return "task"

    def describe(self) -> str:
        return self._description

    def fingerprint(self, robot) -> str:
        return f"TaskSampler(n={self.n}, sha256={self._sha})"

    def attrs(self, robot) -> dict:
        return dict(super().attrs(robot), **self._attrs)

    def extra_variables(self, robot) -> dict:
        return dict(self._schema)

    def extra_block(self, robot, start: int, stop: int) -> dict:
        return {k: v[start:stop] for k, v in self.extra.items()}


def _neighbours(shape) -> np.ndarray:
    """Flat indices (n, 2k) of the face neighbours of every cell (-1 where outside)."""
    n = int(np.prod(shape))
    idx = np.array(np.unravel_index(np.arange(n), shape)).T
    out = []
    for d in range(len(shape)):
        for s in (-1, 1):
            j = idx.copy()
            j[:, d] += s
            inside = (j[:, d] >= 0) & (j[:, d] < shape[d])
            flat = np.ravel_multi_index(tuple(np.clip(j, 0, np.array(shape) - 1).T), shape)
            out.append(np.where(inside, flat, -1))
    return np.stack(out, axis=1)


def solve_grid(chain: Chain, positions, rotations, seed_cell: int, seed_theta, shape,
               *, tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Continue IK solutions over a grid, breadth first from ``seed_cell``.

    ``rotations`` (m, 3, 3): the tool orientations per state (m = 1 for a fixed orientation,
    else one per free angle); ``seed_theta`` (m, nv) NaN for states absent at the seed.
    Returns ``theta (n, m, nv)`` (NaN where not reached) and ``found (n, m)``.
    """
    n = len(positions)
    m = len(rotations)
    nv = chain.robot.nv
    theta = np.full((n, m, nv), np.nan)
    found = np.zeros((n, m), dtype=bool)
    theta[seed_cell] = seed_theta
    found[seed_cell] = np.all(np.isfinite(seed_theta), axis=1)
    nb = _neighbours(shape)
    tries = np.zeros(n, dtype=int)
    frontier = np.array([seed_cell])
    while frontier.size:
        cand = np.unique(nb[frontier].reshape(-1))
        cand = cand[(cand >= 0)]
        cand = cand[~np.any(found[cand], axis=1) & (tries[cand] < 4)]
        if cand.size == 0:
            break
        tries[cand] += 1
        # parent: a solved neighbour (the first in the neighbour list)
        cn = nb[cand]
        solved = (cn >= 0) & np.any(found[np.where(cn >= 0, cn, 0)], axis=2)
        parent = cn[np.arange(len(cand)), np.argmax(solved, axis=1)]
        c_rep = np.repeat(cand, m)
        s_rep = np.tile(np.arange(m), len(cand))
        p_rep = np.repeat(parent, m)
        have = found[p_rep, s_rep]
        c_rep, s_rep, p_rep = c_rep[have], s_rep[have], p_rep[have]
        start = theta[p_rep, s_rep]
        res = newton(chain, start, positions[c_rep], rotations[s_rep], tol=tol, max_iter=8,
                     max_step=0.2)
        ok = res.converged & (np.max(np.abs(res.theta - start), axis=1) <= MAX_JUMP)
        theta[c_rep[ok], s_rep[ok]] = res.theta[ok]
        found[c_rep[ok], s_rep[ok]] = True
        frontier = np.unique(c_rep[ok])
    return theta, found


def _seed(chain, positions, R, order, reference, branch, starts, rng):
    """The first cell (in ``order``) with a solution on the branch rule, and that solution."""
    for tries, cell in enumerate(order):
        if tries >= 64:
            break
        target = TaskTarget(np.block([[R, positions[cell][:, None]], [np.zeros((1, 3)), 1]]))
        th, _, _ = seed_solutions(chain, target, np.zeros(1), [0], starts, rng, tol=1e-10)
        if len(th) == 0:
            continue
        rep, within = chain.representative(th, reference)
        if not np.any(within):
            continue
        rep = rep[within]
        if branch is not None:
            names = labels(chain, chain.kinematics(rep), np.arange(len(rep)))
            keep = [i for i, nm in enumerate(names) if nm == branch]
            if not keep:
                continue
            rep = rep[keep]
        ref = np.zeros(chain.robot.nv) if reference is None else reference
        i = int(np.argmin(np.max(np.abs(chain.wrapped_difference(rep, ref)), axis=1)))
        return int(cell), rep[i]
    raise UnreachableTarget(
        "no cell of the task grid near its seed has an IK solution within the joint limits"
        + (f" on branch {branch!r}" if branch else "") + "; move the grid closer to the robot")


def _ik_over_grid(chain, grid, R, e, phis, obj, method, reference, branch, min_sigma,
                  starts, seed, wrench):
    P = grid.positions()
    n = len(P)
    centre = grid.origin + np.array([0.5 * (lo + hi) for lo, hi, _ in grid.ranges]) @ grid.axes
    if reference is not None:
        centre = chain.kinematics(reference[None], joints=False).position[0]
    order = np.argsort(np.linalg.norm(P - centre, axis=1), kind="stable")
    rng = np.random.default_rng(seed)
    cell, th0 = _seed(chain, P, R, order, reference, branch, starts, rng)
    if e is None:
        rots = R[None]
        seed_states = th0[None]
    else:
        rots = R @ rotation_about(e, phis)
        seed_states = _states_at_cell(chain, P[cell], rots, th0)
    theta, found = solve_grid(chain, P, rots, cell, seed_states, grid.shape)
    flat_t = theta.reshape(-1, chain.robot.nv)
    flat_f = found.reshape(-1)
    rep = np.full_like(flat_t, np.nan)
    feas = np.zeros(len(flat_t), dtype=bool)
    sig = np.full(len(flat_t), np.nan)
    if np.any(flat_f):
        r, within = chain.representative(flat_t[flat_f], reference)
        rep[flat_f] = r
        s = chain.sigma_min(chain.kinematics(r, joints=False).jacobian)
        sig[flat_f] = s
        feas[np.flatnonzero(flat_f)] = within & (s >= min_sigma)
    m = len(rots)
    feas = feas.reshape(n, m)
    rep = rep.reshape(n, m, -1)
    sig = sig.reshape(n, m)
    pick = np.zeros(n, dtype=int)
    value = np.full(n, np.nan)
    if e is not None:
        vals = np.full((n, m), np.nan)
        c, s_ = np.nonzero(feas)
        if c.size:
            ev = Evaluation(chain.robot, chain.frame, method, chain.configurations(rep[c, s_]),
                            axis=(rots[s_] @ e), wrench=wrench)
            vals[c, s_] = obj.values(ev)
        score = np.where(feas, obj.sign * vals, np.inf)
        pick = np.argmin(score, axis=1)
        value = vals[np.arange(n), pick]
    ok = feas[np.arange(n), pick]
    th = rep[np.arange(n), pick]
    th[~ok] = np.nan
    phi = np.where(ok, phis[pick] if e is not None else 0.0, np.nan)
    return P, th, ok, phi, np.where(ok, sig[np.arange(n), pick], np.nan), value, int(cell)


def _states_at_cell(chain, p, rots, th0) -> np.ndarray:
    """The seed branch at every free angle of the seed cell: continued from state 0 (φ = 0)
    one grid angle at a time, both ways round, until the branch ends."""
    m = len(rots)
    out = np.full((m, chain.robot.nv), np.nan)
    out[0] = th0
    for order in (range(1, m), range(m - 1, 0, -1)):
        cur = th0
        for j in order:
            if np.all(np.isfinite(out[j])):
                break
            res = newton(chain, cur[None], p, rots[j][None], tol=1e-10, max_iter=10,
                         max_step=0.2)
            if not res.converged[0] or np.max(np.abs(res.theta[0] - cur)) > MAX_JUMP:
                break
            cur = res.theta[0]
            out[j] = cur
    return out


def task_map(robot, grid: TaskGrid, *, rotation=None, reference=None, frame: str | None = None,
             free_axis=None, objective=None, free_step: float = math.radians(10.0),
             method: str = "joints", wrench=None, payload: float | None = None,
             branch: str | None = None, margin: float = 0.0, min_sigma: float = 0.0,
             starts: int = 32, seed: int = 0, out=None, resume: bool = True,
             workers: int = 1, chunk_size: int | None = None, progress: bool = False,
             frequencies: bool = False):
    """Stiffness indices over a grid of tool positions (module docstring).

    Parameters
    ----------
    grid : TaskGrid
        Tool positions (a plane or box) [m], world frame.
    rotation : (3, 3) array, optional
        Tool orientation (frame → world) in every cell; default: the orientation of ``frame``
        at ``reference``.
    reference : array-like (nq,), optional
        The branch's reference posture (module docstring).
    free_axis, objective : optional
        Optimise the free angle about this frame axis per cell by this objective
        (:mod:`stiffkit.task.objectives`), on a grid of ``free_step`` [rad].
    method, wrench, payload, workers, chunk_size, progress, out, resume, frequencies
        As :func:`stiffkit.maps.stiffness_map` (``wrench`` also feeds a deflection objective;
        ``frequencies``: the first natural frequency indices [Hz] per cell).
    branch : str, optional
        Label of the branch to map (e.g. ``"front, elbow up, wrist +"``), instead of the one
        nearest ``reference``.
    margin, min_sigma : float
        Cells are masked unless every joint is this far inside its limits [rad or m] and the
        Jacobian's smallest singular value is at least ``min_sigma``.

    Returns
    -------
    xarray.Dataset
        As :func:`stiffkit.maps.stiffness_map`, with the task variables and attributes.
    """
    from ..maps.driver import stiffness_map

    if not isinstance(grid, TaskGrid):
        raise InputError("grid must be a TaskGrid (TaskGrid.plane(...) or TaskGrid.box(...))")
    chain = Chain(robot, frame, margin=margin)
    ref = None if reference is None else chain.coordinates(
        np.asarray(reference, dtype=float)[None])[0]
    if rotation is None:
        if ref is None:
            raise InputError("give the tool orientation (rotation=, 3x3) or a reference "
                             "posture whose tool orientation is used")
        R = pose_of(robot, chain.configurations(ref[None])[0], chain.frame)[:3, :3]
    else:
        R = check_rotation(rotation, "rotation")
    e = as_free_axis(free_axis)
    obj = None
    phis = np.zeros(1)
    if e is None and objective is not None:
        raise InputError("an objective chooses the free angle per cell: give free_axis "
                         "('x', 'y', 'z' or a unit vector) too")
    if e is not None:
        if objective is None:
            raise InputError("a free axis needs an objective to choose the free angle by")
        obj = make_objective(objective)
        k = max(4, int(math.ceil(2 * math.pi / free_step)))
        phis = np.arange(k) * (2 * math.pi / k)
        phis = (phis + math.pi) % (2 * math.pi) - math.pi
        phis = np.sort(phis)
        phis = np.roll(phis, -int(np.argmin(np.abs(phis))))  # φ = 0 first (the seed state)
    P, th, ok, phi, sig, value, cell = _ik_over_grid(
        chain, grid, R, e, phis, obj, method, ref, branch, min_sigma, starts, seed, wrench)
    q = np.full((len(P), robot.nq), np.nan)
    if np.any(ok):
        q[ok] = chain.configurations(th[ok])
    extra = {"cell_position": P, "reachable": ok.astype(float), "free_angle": phi,
             "sigma_min": sig}
    schema = {
        "cell_position": (("sample", "axis"), {"units": "m", "long_name": "target tool "
                                               "position of the cell, world frame",
                                               "axis_names": "x, y, z"}),
        "reachable": (("sample",), {"units": "1", "long_name": "1 where the branch reaches "
                                    "the cell within the limits, else 0 (masked)"}),
        "free_angle": (("sample",), {"units": "rad", "long_name": "free angle about the tool "
                                     "axis (0: the given orientation)"}),
        "sigma_min": (("sample",), {"units": "m/rad, 1", "long_name": "smallest singular "
                                    "value of the frame Jacobian"}),
    }
    if obj is not None:
        extra["objective"] = value
        schema["objective"] = (("sample",), {"units": obj.unit, "long_name": obj.describe()})
    rule = (f"branch {branch!r}" if branch else "the IK solution nearest the reference "
            "posture" if ref is not None else "the IK solution nearest the zero configuration")
    attrs = {
        "map_kind": "task", "grid_origin": grid.origin, "grid_axes": grid.axes.reshape(-1),
        "grid_lower": np.array([r[0] for r in grid.ranges]),
        "grid_upper": np.array([r[1] for r in grid.ranges]),
        "grid_shape": np.array(grid.shape), "tool_rotation": R.reshape(-1),
        "cell_size": grid.cell_size(), "free_axis": "none" if e is None else str(e.tolist()),
        "branch_rule": f"{rule} at the seed cell {cell}, continued from cell to cell "
                       f"(breadth first, joint jumps above {MAX_JUMP} rad refused); cells not "
                       "reached within the limits are masked",
        "reachable_cells": int(np.sum(ok)),
    }
    description = (f"TaskSampler({grid.describe()}, rotation={np.round(R, 12).tolist()}, "
                   f"free_axis={None if e is None else e.tolist()}, rule={rule!r})")
    sampler = TaskSampler(robot, q, extra, schema, attrs, description)
    return stiffness_map(robot, sampler, frame=chain.frame, method=method, wrench=wrench,
                         payload=payload, workers=workers, chunk_size=chunk_size,
                         progress=progress, out=out, resume=resume, frequencies=frequencies)
