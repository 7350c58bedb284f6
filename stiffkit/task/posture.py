r"""The stiffest (or lightest, or least deflected) posture for a task: global over the free
rotation about the tool axis and over every IK branch.

``optimize_posture(robot, target, free_axis="z", objective=...)``:

1. finds every IK branch over a grid of the free angle (:func:`stiffkit.task.scan.
   find_sheets`: multi-start seeds, continuation);
2. evaluates the objective at every grid point of every branch in one batch (the compliance
   from the batched map kernel, equal to ``stiffkit.cartesian_stiffness``) and marks the
   points that meet the constraints: joint limits with ``margin``, ``σ_min >= min_sigma``,
   the free-angle range;
3. refines every local minimum of the scan along its branch (:mod:`stiffkit.task.refine`),
   the points where a branch leaves the feasible set (bisection), and the ends of branches at
   folds, and returns the best.

The result knows how it got there (``how``), the objective over the free angle for every
branch (``curves``; ``plot()``), and the improvement against a reference posture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .errors import NoSolutionInLimits
from .ik import _unreachable, free_angle_of, labels
from .kinematics import Chain
from .objectives import Objective, make_objective
from .refine import Problem, refine_boundaries, refine_minima
from .scan import find_sheets
from .targets import as_target

__all__ = ["optimize_posture", "PostureResult", "BranchCurve"]


@dataclass(frozen=True)
class BranchCurve:
    """The objective over the free angle on one branch.

    ``phi`` (N,) [rad]; ``value`` (N,) in the objective's unit, NaN where the branch does not
    exist or is infeasible; ``q`` (N, nq) (NaN where it does not exist); ``feasible`` (N,);
    ``sigma_min`` (N,).
    """

    branch: str
    phi: np.ndarray
    value: np.ndarray
    q: np.ndarray
    feasible: np.ndarray
    sigma_min: np.ndarray

    def best(self) -> tuple[float, float]:
        """``(φ, value)`` of the best feasible grid point (NaN if none)."""
        v = self.value
        if not np.any(np.isfinite(v)):
            return math.nan, math.nan
        i = int(np.nanargmin(v)) if self._sign > 0 else int(np.nanargmax(v))
        return float(self.phi[i]), float(v[i])

    _sign: float = field(default=1.0, repr=False)


@dataclass(frozen=True)
class PostureResult:
    """The best posture for a task.

    Attributes
    ----------
    q : ndarray (nq,)
        The optimum [rad or m], within the joint limits (with the margin).
    value : float
        The objective there, in ``unit``.
    objective, unit, sense : str
        Name, unit and ``"min"``/``"max"``.
    branch : str
        Branch label of the optimum (:mod:`stiffkit.task.branches`).
    free_angle : float
        Free angle of the optimum [rad] (0 is the target's own orientation).
    sigma_min : float
        Smallest singular value of the frame Jacobian at the optimum.
    position_error, rotation_error : float
        IK residual at the optimum [m, rad].
    reference_q, reference_value, reference_free_angle : ndarray or None, float, float
        The reference posture, its objective value and free angle [rad].
    improvement : float
        Relative gain over the reference: ``(ref - value)/|ref|`` when minimising,
        ``(value - ref)/|ref|`` when maximising (NaN without a reference).
    curves : tuple of BranchCurve
        The scan, per branch.
    how : str
        How the optimum was found (grid, branches, candidates refined).
    frame, method, robot : str
    target : ndarray (4, 4)
    free_axis : ndarray (3,) or None
    evaluations : int
        Objective evaluations (configurations).
    """

    q: np.ndarray
    value: float
    objective: str
    unit: str
    sense: str
    branch: str
    free_angle: float
    sigma_min: float
    position_error: float
    rotation_error: float
    reference_q: np.ndarray | None
    reference_value: float
    reference_free_angle: float
    improvement: float
    curves: tuple
    how: str
    frame: str
    method: str
    robot: str
    target: np.ndarray
    free_axis: np.ndarray | None
    evaluations: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "q", readonly(self.q))
        object.__setattr__(self, "target", readonly(self.target))

    def summary(self) -> str:
        ref = ""
        if self.reference_q is not None:
            ref = (f"; reference {self.reference_value:.6g} {self.unit}, improvement "
                   f"{100 * self.improvement:.2f} %")
        qd = ", ".join(f"{v:.3f}" for v in np.degrees(self.q))
        return (f"{self.objective} = {self.value:.6g} {self.unit} ({self.sense}) at branch "
                f"{self.branch!r}, free angle {math.degrees(self.free_angle):.3f}°, "
                f"q = [{qd}] deg{ref}\n{self.how}")

    def to_dict(self) -> dict:
        return {
            "robot": self.robot, "frame": self.frame, "method": self.method,
            "objective": self.objective, "unit": self.unit, "sense": self.sense,
            "q": self.q.tolist(), "value": self.value, "branch": self.branch,
            "free_angle": self.free_angle, "sigma_min": self.sigma_min,
            "position_error": self.position_error, "rotation_error": self.rotation_error,
            "reference_q": None if self.reference_q is None else self.reference_q.tolist(),
            "reference_value": None if math.isnan(self.reference_value) else
            self.reference_value,
            "reference_free_angle": None if math.isnan(self.reference_free_angle) else
            self.reference_free_angle,
            "improvement": None if math.isnan(self.improvement) else self.improvement,
            "target": self.target.tolist(),
            "free_axis": None if self.free_axis is None else self.free_axis.tolist(),
            "how": self.how, "evaluations": self.evaluations,
            "curves": [{"branch": c.branch, "phi": c.phi.tolist(),
                        "value": [None if not np.isfinite(v) else float(v) for v in c.value]}
                       for c in self.curves],
            "units": {"q": "rad or m", "value": self.unit, "free_angle": "rad",
                      "phi": "rad", "position_error": "m", "rotation_error": "rad"},
        }

    def plot(self, ax=None):
        """The objective over the free angle for every branch, the optimum and the reference
        marked. Returns the Axes (matplotlib, ``pip install "stiffkit[plot]"``)."""
        from .plots import plot_posture

        return plot_posture(self, ax=ax)


def _check_method(method: str) -> str:
    if method not in ("joints", "vjm"):
        raise InputError(f"method must be 'joints' or 'vjm' for posture optimisation, got "
                         f"{method!r}")
    return method


def _reference(chain, tgt, reference, pb) -> tuple[np.ndarray | None, float, float]:
    if reference is None:
        return None, math.nan, math.nan
    th = chain.coordinates(np.asarray(reference, dtype=float)[None])
    b = chain.kinematics(th, joints=False)
    dp = float(np.linalg.norm(b.position[0] - tgt.position))
    if tgt.free_axis is None:
        from .rotations import rotation_angle

        dr = float(rotation_angle(b.rotation[0] @ tgt.rotation.T))
    else:
        dr = float(np.arccos(np.clip((b.rotation[0] @ tgt.free_axis) @ tgt.axis_world, -1, 1)))
    if dp > 1e-6 or dr > 1e-6:
        raise InputError(f"the reference posture does not reach the target: its frame is "
                         f"{dp:.4g} m and {dr:.4g} rad off; give a configuration on the target")
    phi = float(free_angle_of(tgt, b.rotation[0])) if tgt.free_axis is not None else 0.0
    return chain.configurations(th)[0], float(pb.values(th)[0]), phi


def optimize_posture(robot, target, *, frame: str | None = None, free_axis="z",
                     objective="compliance", method: str = "joints", reference=None,
                     free_range=None, margin: float = 0.0, min_sigma: float = 0.0,
                     free_step: float = math.radians(2.0), starts: int = 16, seed: int = 0,
                     near=None, refine: bool = True, gradient: str = "directional",
                     wrench=None) -> PostureResult:
    r"""The posture of ``robot`` that reaches ``target`` best by ``objective``.

    Parameters
    ----------
    target : (4, 4) array or pinocchio.SE3
        Desired world pose of ``frame`` [m].
    frame : str, optional
        Task frame (default: the spec's tip frame).
    free_axis : "x", "y", "z", a unit 3-vector (frame coordinates) or None
        The rotation about this axis of ``frame`` is free (drilling, milling); None: a full
        6-DoF target (only the branches are chosen).
    objective : Objective, str or callable
        See :mod:`stiffkit.task.objectives`: ``"compliance"`` (along the free axis, the
        default), ``"k_min"``, ``"effective_mass"``, ``"surge"``, an Objective, or any
        ``fn(robot, q) -> float`` (minimised).
    method : {"joints", "vjm"}
        Compliance model of the objective.
    reference : array-like (nq,), optional
        A posture on the target (e.g. the taught one) to compare against.
    free_range : (float, float), optional
        Allowed free angles [rad] (cables, hoses); default the whole circle.
    margin : float
        Keep joints this far inside their limits [rad or m].
    min_sigma : float
        Smallest allowed singular value of the frame Jacobian (SI).
    free_step : float
        Scan step of the free angle [rad] (default 2°); minima are refined below it.
    starts : int
        Random IK starts at each of the four seed angles.
    near : array-like (nq,), optional
        Angles are reported as the 2π-equivalent within the limits nearest this (default 0).
    refine : bool
        Refine the scan's minima (False: best grid point).
    gradient : {"directional", "analytic"}
        Derivative along the branch used by the refinement (:mod:`stiffkit.task.refine`).
    wrench : array-like (6,), optional
        The process wrench [N, N·m] at the frame origin, world axes, for objectives that take
        the task's wrench (``"deflection"``).

    Returns
    -------
    PostureResult

    Raises
    ------
    UnreachableTarget, NoSolutionInLimits, InputError, SpecMissing, FrameNotFound
    """
    method = _check_method(method)
    chain = Chain(robot, frame, margin=margin)
    tgt = as_target(target, free_axis, free_range)
    obj = make_objective(objective)
    if not (isinstance(min_sigma, (int, float)) and min_sigma >= 0 and math.isfinite(min_sigma)):
        raise InputError(f"min_sigma must be a non-negative number, got {min_sigma!r}")
    if gradient not in ("directional", "analytic"):
        raise InputError(f"gradient must be 'directional' or 'analytic', got {gradient!r}")
    if not (isinstance(free_step, (int, float)) and 0 < free_step <= math.pi / 4):
        raise InputError(f"free_step must be an angle in (0, π/4] rad, got {free_step!r}")
    ref_theta = None if near is None else chain.coordinates(np.asarray(near, float)[None])[0]
    if wrench is not None:
        from ..state import as_wrench

        wrench = as_wrench(wrench)
    pb = Problem(chain, tgt, obj, method, min_sigma=min_sigma, near=ref_theta,
                 gradient=gradient, wrench=wrench)
    rng = np.random.default_rng(seed)
    sheets, best = find_sheets(chain, tgt, step=free_step, starts=starts, rng=rng)
    if sheets.count == 0:
        raise _unreachable(chain, tgt, sheets.starts, best)
    scan = _scan(chain, tgt, sheets, pb)
    if not np.any(scan["feasible"]):
        raise _infeasible(chain, scan, margin, min_sigma)
    cands = _candidates(pb, sheets, scan, refine)
    i = int(np.argmin(obj.sign * cands["value"]))
    phi_best, th_best = float(cands["phi"][i]), cands["theta"][i]
    res = pb.solve(th_best[None], np.array([phi_best]))
    th = res.theta if res.converged[0] else th_best[None]
    rep, _ = chain.representative(th, ref_theta)
    batch = chain.kinematics(rep)
    value = float(pb.values(rep)[0])
    ref_q, ref_value, ref_phi = _reference(chain, tgt, reference, pb)
    improvement = math.nan
    if ref_q is not None and ref_value != 0:
        improvement = obj.sign * (ref_value - value) / abs(ref_value)
    curves = _curves(chain, sheets, scan, obj)
    how = (f"scan of the free angle in steps of {math.degrees(sheets.step):.3g}° over "
           f"{len(sheets.phi)} angles on {len(curves)} branch(es) ({sheets.starts} IK starts), "
           f"{cands['refined']} minima refined along their branch ({pb.gradient} derivative), "
           f"{cands['boundaries']} feasibility boundaries bisected, {cands['edges']} branch "
           "ends checked" if tgt.free_axis is not None else
           f"all {len(curves)} IK branch(es) of the full pose ({sheets.starts} IK starts) "
           "compared")
    return PostureResult(
        q=chain.configurations(rep)[0], value=value, objective=obj.name, unit=obj.unit,
        sense=obj.sense, branch=labels(chain, batch, [0])[0],
        free_angle=float(free_angle_of(tgt, batch.rotation[0])) if tgt.free_axis is not None
        else 0.0,
        sigma_min=float(chain.sigma_min(batch.jacobian)[0]),
        position_error=float(res.position_error[0]), rotation_error=float(res.rotation_error[0]),
        reference_q=ref_q, reference_value=ref_value, reference_free_angle=ref_phi,
        improvement=improvement, curves=curves,
        how=how, frame=chain.frame, method=method, robot=robot.name, target=tgt.placement,
        free_axis=tgt.free_axis, evaluations=pb.evaluations)


def _scan(chain, tgt, sheets, pb) -> dict:
    """Every grid point of every branch: representative, feasibility, value, label."""
    b, k = np.nonzero(sheets.found)
    theta = sheets.theta[b, k]
    rep, within = chain.representative(theta, pb.near)
    batch = chain.kinematics(rep)
    sigma = chain.sigma_min(batch.jacobian)
    feasible = within & (sigma >= pb.min_sigma)
    value = np.full(len(b), np.nan)
    if np.any(feasible):
        value[feasible] = pb.values(rep[feasible])
    return {"b": b, "k": k, "theta": theta, "rep": rep, "within": within, "sigma": sigma,
            "feasible": feasible, "value": value, "label": labels(chain, batch, b)}


def _infeasible(chain, scan, margin, min_sigma) -> NoSolutionInLimits:
    n = len(scan["b"])
    if not np.any(scan["within"]):
        i = 0
        return NoSolutionInLimits(
            f"no posture reaches the target within the joint limits"
            f"{f' (margin {margin:g})' if margin else ''}: all {n} branch point(s) leave them, "
            f"e.g. {', '.join(chain.limit_violation(scan['theta'][i]))}")
    best = float(np.max(scan["sigma"][scan["within"]]))
    return NoSolutionInLimits(
        f"no posture within the joint limits has σ_min >= {min_sigma:g}: the largest is "
        f"{best:.4g}; lower min_sigma")


def _candidates(pb, sheets, scan, refine: bool) -> dict:
    """Grid points, refined minima, feasibility boundaries and branch ends (with values)."""
    s = pb.objective.sign
    N = len(sheets.phi)
    grid = np.full((sheets.count, N), np.nan)
    feas = np.zeros((sheets.count, N), dtype=bool)
    found = sheets.found
    grid[scan["b"], scan["k"]] = scan["value"]
    feas[scan["b"], scan["k"]] = scan["feasible"]
    ok = scan["feasible"]
    phis = [sheets.phi[scan["k"][ok]]]
    thetas = [scan["theta"][ok]]
    values = [scan["value"][ok]]
    n_ref = n_bnd = 0
    if refine and N > 1:
        h = sheets.step
        inner, bound = [], []
        for b, k in zip(scan["b"][ok], scan["k"][ok], strict=True):
            left, right = k - 1, k + 1
            if sheets.periodic:
                left, right = left % N, right % N
            f = s * grid[b, k]
            nb = []
            for j in (left, right):
                inside = 0 <= j < N
                nb.append((j, inside and found[b, j], inside and feas[b, j]))
            vals = [s * grid[b, j] if fe else math.inf for j, _, fe in nb]
            if all(fe for _, _, fe in nb) and f <= vals[0] and f <= vals[1]:
                inner.append((b, k))
            for (_, fo, fe), sgn in zip(nb, (-1, 1), strict=True):
                if fo and not fe and f <= vals[1 if sgn < 0 else 0]:
                    bound.append((b, k, sgn))
        if inner:
            bi = np.array(inner)
            phi0 = sheets.phi[bi[:, 1]]
            x, th, fx, good = refine_minima(pb, sheets.theta[bi[:, 0], bi[:, 1]], phi0 - h,
                                            phi0 + h)
            phis.append(x[good])
            thetas.append(th[good])
            values.append(fx[good])
            n_ref = int(np.sum(good))
        if bound:
            bb = np.array(bound)
            phi0 = sheets.phi[bb[:, 1]]
            x, th, fx = refine_boundaries(pb, sheets.theta[bb[:, 0], bb[:, 1]], phi0,
                                          phi0 + bb[:, 2] * h)
            phis.append(x)
            thetas.append(th)
            values.append(fx)
            n_bnd = len(bb)
    n_edges = 0
    if len(sheets.edge_phi):
        res = pb.solve(sheets.edge_theta, sheets.edge_phi)
        good = res.converged & pb.feasible(res.theta, res.jacobian)
        if np.any(good):
            inside = _in_range(pb.target, sheets.edge_phi[good])
            th = res.theta[good][inside]
            phis.append(sheets.edge_phi[good][inside])
            thetas.append(th)
            values.append(pb.values(th) if len(th) else np.zeros(0))
            n_edges = len(th)
    return {"phi": np.concatenate(phis), "theta": np.concatenate(thetas),
            "value": np.concatenate(values), "refined": n_ref, "boundaries": n_bnd,
            "edges": n_edges}


def _in_range(target, phi) -> np.ndarray:
    if target.free_range is None:
        return np.ones(len(phi), dtype=bool)
    lo, hi = target.free_range
    return (phi >= lo - 1e-12) & (phi <= hi + 1e-12)


def _curves(chain, sheets, scan, obj: Objective) -> tuple:
    """The scan grouped by branch label (one curve per label)."""
    N = len(sheets.phi)
    names = scan["label"]
    out = []
    for name in sorted(set(names)):
        sel = np.array([n == name for n in names])
        value = np.full(N, np.nan)
        q = np.full((N, chain.robot.nq), np.nan)
        feasible = np.zeros(N, dtype=bool)
        sigma = np.full(N, np.nan)
        for j in np.flatnonzero(sel):
            k = scan["k"][j]
            v = scan["value"][j]
            if np.isfinite(value[k]) and not (np.isfinite(v) and obj.sign * v < obj.sign
                                              * value[k]):
                continue
            value[k], feasible[k], sigma[k] = v, scan["feasible"][j], scan["sigma"][j]
            q[k] = chain.configurations(scan["rep"][j][None])[0]
        out.append(BranchCurve(name, sheets.phi.copy(), value, q, feasible, sigma,
                               _sign=obj.sign))
    return tuple(out)
