r"""Experiment design: which poses and loads make the joint stiffness best determined.

A candidate experiment is one configuration ``q`` and one wrench ``w`` at the measured frame
(world axes); it contributes the block ``A(q, w)`` (:mod:`.observation`) and the information
``A^T A`` to the least-squares fit. From all pairs of candidate configurations and loads,
:func:`plan_experiment` picks ``choose`` distinct pairs:

``criterion="D"`` (D-optimal)
    maximise :math:`\log\det \sum_i A_i^T A_i`, which minimises the volume of the confidence
    ellipsoid of the compliances. Greedy forward selection (each step adds the candidate with
    the largest :math:`\log\det(I + A_c M^{-1} A_c^T)`, from :math:`M = \delta I`), then
    Fedorov-type exchange passes (swap a chosen pair for the candidate that improves the
    criterion most) until no swap improves it.
``criterion="condition"``
    minimise the condition number of the stacked observation matrix with columns scaled to unit
    norm (the number :func:`stiffkit.identify_joint_stiffness` reports): the D-optimal start,
    then exchange passes on the condition number.
``criterion="I"`` (I-optimal)
    minimise the predicted deflection variance averaged over a region of interest
    (``region=``; :mod:`.ioptimal`): the D-optimal start, then exchange passes on it.

Both use the information matrix with columns scaled once by the RMS column norms over all
candidates, so the regularisation ``δ`` treats every unknown alike.

The default candidate loads (:func:`probe_loads`) suit the robot: forces ``±F`` along the world
axes with ``F`` a fifth of the robot's weight (about its payload: UR5 5 kg of 18 kg, FANUC
R-2000iC/165F 165 kg of 1090 kg), and moments ``±F ℓ`` about them with a lever ``ℓ`` of a
tenth of the robot's size. A force at the measured point cannot load a joint whose axis passes
through that point (the last wrist joint of most arms), and that joint's rotation does not move
the point: only moments and measured rotations (``components="full"``) identify it. A plan that
cannot identify every joint warns (:class:`PlanWarning`), naming the joints and why.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .._arrays import readonly as _readonly
from .._checks import positive_number
from ..errors import InputError
from ..frames import LOCAL_WORLD_ALIGNED
from ..robot import Robot
from ..state import KinematicState
from .measurements import measurements_template
from .observation import _check_components
from .solve import RANK_RTOL, scaled_singular_values

__all__ = ["ExperimentPlan", "plan_experiment", "axis_loads", "probe_loads",
           "default_probe_force", "PlanWarning", "CRITERIA"]

CRITERIA = ("D", "condition", "I")
_MAX_PASSES = 20
#: Default probe force: this fraction of the robot's weight (about a serial arm's payload).
PROBE_WEIGHT_FRACTION = 0.2
#: Default moment lever: this fraction of the robot's size (``Robot.length_scale``).
PROBE_LEVER_FRACTION = 0.1
#: A joint column (torque or motion) below this fraction of ``|J_i| |w|`` counts as zero.
_ZERO = 1e-9


class PlanWarning(UserWarning):
    """An experiment plan cannot identify every joint compliance (the message says which and
    why)."""



@dataclass(frozen=True)
class ExperimentPlan:
    """Chosen configurations and loads for a stiffness identification experiment.

    Attributes
    ----------
    robot, frame : str
        Robot name and measured frame (wrenches in world axes at its origin).
    joint_names : tuple of str
    q : ndarray (M, nv)
        Joint coordinates per experiment [rad or m].
    wrench : ndarray (M, 6)
        Wrench to apply [N, N·m] at ``frame``, world axes.
    criterion : str
        ``"D"`` or ``"condition"``.
    log_det : float
        ``log det(Σ A_iᵀ A_i)`` with columns scaled by the candidates' RMS column norms [-].
    condition : float
        Condition number of the stacked, column-scaled observation matrix (inf if singular).
    rank : int
        Its rank (``nv`` when every joint is identifiable).
    candidate_index, load_index : ndarray (M,) of int
        Which candidate configuration and which load each experiment uses.
    components : str
    seed : int or None
    unidentifiable : mapping of str to str
        Joints the plan cannot identify, each with the reason (empty when ``rank == nv``).
    """

    robot: str
    frame: str
    joint_names: tuple[str, ...]
    q: np.ndarray
    wrench: np.ndarray
    criterion: str
    log_det: float
    condition: float
    rank: int
    candidate_index: np.ndarray
    load_index: np.ndarray
    components: str = "translation"
    seed: int | None = None
    unidentifiable: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("q", "wrench"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))
        for key in ("candidate_index", "load_index"):
            object.__setattr__(self, key, _readonly(getattr(self, key), int))
        object.__setattr__(self, "unidentifiable", MappingProxyType(dict(self.unidentifiable)))

    def __len__(self) -> int:
        return int(self.q.shape[0])

    def csv_template(self) -> str:
        """CSV text to fill in: ``sample, q_*, fx..mz`` given, ``dx, dy, dz`` (and ``rx, ry, rz``
        for ``components="full"``) empty (format: :mod:`.measurements`)."""
        return measurements_template(self.joint_names, self.q, self.wrench,
                                     rotation=self.components == "full")

    def write_csv(self, path: str | Path) -> Path:
        """Write :meth:`csv_template` to ``path``."""
        p = Path(path)
        p.write_text(self.csv_template(), encoding="utf-8")
        return p

    def to_dict(self) -> dict:
        """JSON-ready dict (inf condition → "inf")."""
        return {
            "robot": self.robot, "frame": self.frame, "reference_frame": "LOCAL_WORLD_ALIGNED",
            "joint_names": list(self.joint_names), "q": self.q.tolist(),
            "wrench": self.wrench.tolist(), "criterion": self.criterion,
            "log_det": self.log_det, "rank": self.rank,
            "condition": "inf" if math.isinf(self.condition) else self.condition,
            "components": self.components, "seed": self.seed,
            "unidentifiable": dict(self.unidentifiable),
            "units": {"q": "rad (revolute) or m (prismatic)", "wrench": "N, N·m"},
        }

    def table(self) -> str:
        """A readable table with units."""
        head = "  ".join(f"{'q_' + n:>9}" for n in self.joint_names)
        lines = [
            f"experiment plan for {self.robot} at frame {self.frame!r}: {len(self)} "
            f"measurements, criterion {self.criterion}",
            f"  {'#':>3}  {head}   wrench [N, N·m] (world axes)",
        ]
        for i, (q, w) in enumerate(zip(self.q, self.wrench, strict=True)):
            qs = "  ".join(f"{v:>9.4f}" for v in q)
            lines.append(f"  {i + 1:>3}  {qs}   [" + ", ".join(f"{v:g}" for v in w) + "]")
        cond = "inf" if math.isinf(self.condition) else f"{self.condition:.4g}"
        lines.append(f"q in rad (m for prismatic joints); rank {self.rank} of "
                     f"{len(self.joint_names)}, condition number {cond} (columns scaled to unit "
                     f"norm), log det {self.log_det:.4g}")
        for name, why in self.unidentifiable.items():
            lines.append(f"NOT IDENTIFIABLE: {name}: {why}")
        return "\n".join(lines)


def axis_loads(force: float) -> np.ndarray:
    """Six wrenches: ``±force`` [N] along the world x, y and z axes, no moment; shape (6, 6)."""
    force = positive_number("force", force, "N")
    w = np.zeros((6, 6))
    for a in range(3):
        w[2 * a, a], w[2 * a + 1, a] = force, -force
    return w


def _round_down(x: float) -> float:
    """``x`` rounded down to two significant digits."""
    e = math.floor(math.log10(x)) - 1
    return math.floor(x / 10.0**e * (1 + 1e-12)) * 10.0**e


def default_probe_force(robot: Robot) -> float:
    """A probe force [N] that suits ``robot``: :data:`PROBE_WEIGHT_FRACTION` of its weight
    (URDF masses × |g|), rounded down to two significant digits (UR5: 41 N)."""
    mass = float(sum(Y.mass for Y in robot.model.inertias))
    g = float(np.linalg.norm(robot.model.gravity.linear))
    if not (mass > 0.0 and g > 0.0):
        raise InputError(f"robot {robot.name!r} has no masses in its URDF to scale the probe "
                         "load to; give the load magnitude (loads=F [N], --force N)")
    return _round_down(PROBE_WEIGHT_FRACTION * mass * g)


def probe_loads(robot: Robot, *, force: float | None = None,
                moment: float | None = None) -> np.ndarray:
    """Candidate wrenches (12, 6) [N, N·m]: ``±force`` along world x, y, z, then ``±moment``
    about them.

    ``force`` defaults to :func:`default_probe_force`; ``moment`` to ``force`` times a lever of
    :data:`PROBE_LEVER_FRACTION` of the robot's size, rounded down to two significant digits
    (UR5: 41 N and 5.4 N·m). ``moment=0`` gives the six forces only.
    """
    force = default_probe_force(robot) if force is None else positive_number("force", force, "N")
    if moment is None:
        moment = _round_down(force * PROBE_LEVER_FRACTION * float(robot.length_scale))
    moment = positive_number("moment", moment, "N·m", allow_zero=True)
    w = axis_loads(force)
    if moment > 0.0:
        w = np.vstack([w, np.roll(axis_loads(moment), 3, axis=1)])
    return w


def _candidates(robot: Robot, candidates, rng) -> np.ndarray:
    if isinstance(candidates, (int, np.integer)) and not isinstance(candidates, bool):
        if candidates < 1:
            raise InputError(f"candidates must be a positive count, got {candidates}")
        lo = np.array([j.lower if math.isfinite(j.lower) else -math.pi for j in robot.joints])
        hi = np.array([j.upper if math.isfinite(j.upper) else math.pi for j in robot.joints])
        return rng.uniform(lo, hi, size=(int(candidates), robot.nv))
    q = np.array(candidates, dtype=float)
    if q.ndim != 2 or q.shape[1] != robot.nv or not np.all(np.isfinite(q)):
        raise InputError(
            f"candidates must be a count or finite joint coordinates of shape (N, {robot.nv}), "
            f"got shape {q.shape}"
        )
    return q


def _loads(robot, loads) -> np.ndarray:
    if loads is None:
        return probe_loads(robot)
    if isinstance(loads, (int, float)) and not isinstance(loads, bool):
        return axis_loads(float(loads))
    w = np.array(loads, dtype=float)
    if w.ndim == 1:
        w = w[None, :]
    if w.ndim != 2 or w.shape[1] != 6 or not np.all(np.isfinite(w)) or len(w) == 0:
        raise InputError(
            f"loads must be a force magnitude [N] or wrenches of shape (L, 6) [N, N·m], got "
            f"shape {w.shape}"
        )
    return w


def _jacobians(robot, q, frame) -> np.ndarray:
    """(K, 6, nv) world-aligned frame Jacobians, one per configuration."""
    return np.array([KinematicState(robot, qk).frame_jacobian(frame, LOCAL_WORLD_ALIGNED)
                     for qk in q]).reshape(len(q), 6, robot.nv)


def _blocks(J: np.ndarray, wrench: np.ndarray, rows: int) -> np.ndarray:
    """A (K, L, rows, nv) from the Jacobians (K, 6, nv) and the loads (L, 6)."""
    tau = np.einsum("lr,krn->kln", wrench, J)  # τ_l = Jᵀ w_l
    return J[:, None, :rows, :] * tau[:, :, None, :]


def _why_not(robot, J, wrench, rows, frame, stacked) -> dict[str, str]:
    """Joints the stacked plan matrix cannot identify, with the reason (from all candidates:
    no load acts on the joint, its motion does not reach the measured components, or only a
    combination with other joints is determined)."""
    from .solve import solve_weighted

    fit = solve_weighted(stacked[None], np.zeros((1, stacked.shape[0])),
                         np.ones((1, stacked.shape[0])))
    size = np.linalg.norm(J, axis=1) * np.linalg.norm(wrench, axis=1).max()  # (K, nv)
    loaded = np.any(np.abs(np.einsum("lr,krn->kln", wrench, J)).max(axis=1) > _ZERO * size,
                    axis=0)
    moved = np.any(np.linalg.norm(J[:, :rows], axis=1) > _ZERO * np.linalg.norm(J, axis=1),
                   axis=0)
    measured = "translation" if rows == 3 else "translation and rotation"
    has_moments = bool(np.any(wrench[:, 3:]))
    names = robot.joint_names
    out: dict[str, str] = {}
    for i in fit.zero_columns:
        parts = []
        if not loaded[i]:
            parts.append("no candidate load acts on it (Jᵢᵀw = 0: "
                         + ("every load passes through its axis" if has_moments else
                            "the forces pass through its axis; apply moments too") + ")")
        if not moved[i]:
            hint = ("; measure rotations too: components='full', --components full"
                    if rows == 3 else "")
            parts.append(f"its motion does not move the measured {measured} of {frame!r} (its "
                         f"axis passes through that point{hint})")
        out[names[i]] = "; ".join(parts) or "the chosen experiments do not excite it"
    for group in fit.dependent_groups:
        for i in group:
            others = ", ".join(names[j] for j in group if j != i) or "the others"
            out[names[i]] = (f"only a combination with {others} is determined by these "
                             "candidates (try more candidates or other loads)")
    return {n: out[n] for n in names if n in out}


def _logdet(M: np.ndarray) -> np.ndarray:
    sign, val = np.linalg.slogdet(M)
    return np.where(sign > 0, val, -np.inf)


def _cond(M: np.ndarray) -> np.ndarray:
    d = np.sqrt(np.clip(np.diagonal(M, axis1=-2, axis2=-1), 1e-300, None))
    Ms = M / (d[..., :, None] * d[..., None, :])
    ev = np.linalg.eigvalsh(Ms)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.sqrt(ev[..., -1] / ev[..., 0])
    return np.where(ev[..., 0] > RANK_RTOL**2 * ev[..., -1], c, np.inf)


def _greedy(info: np.ndarray, blocks: np.ndarray, choose: int, delta: float) -> list[int]:
    P = info.shape[-1]
    M = delta * np.eye(P)
    chosen: list[int] = []
    free = np.ones(len(blocks), dtype=bool)
    for _ in range(choose):
        G = np.einsum("cmp,pq,cnq->cmn", blocks, np.linalg.inv(M), blocks)
        gain = _logdet(np.eye(blocks.shape[1]) + G)
        gain[~free] = -np.inf
        best = int(np.argmax(gain))
        chosen.append(best)
        free[best] = False
        M = M + info[best]
    return chosen


def _exchange(info, chosen: list[int], score) -> list[int]:
    """Swap chosen candidates for better ones while the score (to minimise) improves."""
    chosen = list(chosen)
    total = info[chosen].sum(axis=0)
    current = float(score(total[None])[0])
    free = np.ones(len(info), dtype=bool)
    free[chosen] = False
    for _ in range(_MAX_PASSES):
        improved = False
        for pos in range(len(chosen)):
            trial = total - info[chosen[pos]] + info
            s = score(trial)
            s[~free] = np.inf
            best = int(np.argmin(s))
            if s[best] < current * (1 - 1e-12) - 1e-12:
                free[chosen[pos]], free[best] = True, False
                total = trial[best]
                chosen[pos], current, improved = best, float(s[best]), True
        if not improved:
            break
    return chosen


def plan_experiment(
    robot: Robot, *, candidates=200, choose: int = 12, loads=None, criterion: str = "D",
    seed: int | None = 0, frame: str | None = None, components: str = "translation",
    region=None, region_wrench=None, prior=None, noise_std=None,
) -> ExperimentPlan:
    r"""Choose configurations and loads that make the joint stiffness identification well posed.

    Parameters
    ----------
    robot : Robot
    candidates : int or array-like (N, nv)
        A count of configurations drawn uniformly within the joint limits (continuous or
        unlimited joints: [−π, π]) with ``numpy.random.default_rng(seed)``, or the
        configurations themselves [rad or m].
    choose : int
        Number of measurements ``M`` (distinct configuration–load pairs) to choose.
    loads : None, float or array-like (L, 6)
        None (default): :func:`probe_loads` — forces along and moments about world x, y, z,
        scaled to the robot's mass and size; a force magnitude [N] (the six loads ``±F`` along
        world x, y, z, :func:`axis_loads`); or the candidate wrenches [N, N·m] at ``frame`` in
        world axes.
    criterion : {"D", "condition"}
        See :mod:`.design`.
    seed : int or None
        Seed of the candidate draw.
    frame : str, optional
        The frame whose displacement will be measured (default: the tip frame).
    components : {"translation", "full"}
        What will be measured.
    region, region_wrench, prior, noise_std
        ``criterion="I"`` only (:mod:`.ioptimal`): configurations (N, nv) of the region of
        interest, the working wrenches there (default: the loads, one per direction), the
        :class:`IdentificationResult` of measurements already made, and the noise per component
        [m] (default: the prior's).

    Notes
    -----
    Candidates respect the joint limits only: check reachability and collisions (floor, cell,
    load rig) before measuring, or pass checked configurations as ``candidates``. A pose with
    the loads ``+F`` and ``−F`` carries the same information twice (a push and a pull); the
    plan may choose both.

    Returns
    -------
    ExperimentPlan
        The chosen experiments (grouped by configuration), the achieved criterion, the joints
        it cannot identify (with a :class:`PlanWarning`), and
        :meth:`ExperimentPlan.csv_template` to fill in.
    """
    if criterion not in CRITERIA:
        raise InputError(f"criterion must be one of {', '.join(map(repr, CRITERIA))}, got "
                         f"{criterion!r}")
    rows = _check_components(components)
    frame = robot.result_frame(frame)
    rng = np.random.default_rng(seed)
    q = _candidates(robot, candidates, rng)
    w = _loads(robot, loads)
    if isinstance(choose, bool) or not isinstance(choose, (int, np.integer)) or choose < 1:
        raise InputError(f"choose must be a positive count, got {choose!r}")
    n_cand = len(q) * len(w)
    if choose > n_cand:
        raise InputError(f"choose = {choose} exceeds the {len(q)} × {len(w)} = {n_cand} "
                         "candidate experiments; give more candidates or loads")
    if choose * rows < robot.nv:
        raise InputError(f"choose = {choose} measurements × {rows} components cannot determine "
                         f"{robot.nv} joint compliances; choose at least {-(-robot.nv // rows)}")
    J = _jacobians(robot, q, frame)
    A = _blocks(J, w, rows).reshape(n_cand, rows, robot.nv)
    scale = np.sqrt(np.mean(np.sum(A**2, axis=1), axis=0))
    scale = np.where(scale > 0, scale, 1.0)
    As = A / scale
    info = np.einsum("cmp,cmq->cpq", As, As)
    delta = 1e-8 * float(np.mean(np.trace(info, axis1=1, axis2=2))) / robot.nv
    chosen = _greedy(info, As, int(choose), delta)
    chosen = _exchange(info, chosen, lambda M: -_logdet(M + delta * np.eye(robot.nv)))
    if criterion == "condition":
        chosen = _exchange(info, chosen, _cond)
    if criterion == "I":
        from .ioptimal import i_optimal_exchange

        chosen = i_optimal_exchange(robot, info, chosen, scale, delta, region=region,
                                    region_wrench=region_wrench, loads=w, frame=frame,
                                    rows=rows, prior=prior, noise_std=noise_std)
    chosen = sorted(chosen)
    k_idx, l_idx = np.divmod(np.array(chosen), len(w))
    stacked = A[chosen].reshape(-1, robot.nv)
    sv = scaled_singular_values(stacked)
    rank = int(np.sum(sv > RANK_RTOL * sv[0])) if sv.size else 0
    cond = float(sv[0] / sv[-1]) if rank == robot.nv else math.inf
    why = _why_not(robot, J, w, rows, frame, stacked) if rank < robot.nv else {}
    if why:
        warnings.warn(
            f"the plan determines only {rank} of {robot.nv} joint compliances of {robot.name!r}: "
            + "; ".join(f"{n}: {r}" for n, r in why.items()), PlanWarning, stacklevel=2)
    return ExperimentPlan(
        robot.name, frame, robot.joint_names, q[k_idx], w[l_idx], criterion,
        float(_logdet(info[chosen].sum(axis=0))), cond, rank, k_idx, l_idx, components, seed,
        why,
    )
