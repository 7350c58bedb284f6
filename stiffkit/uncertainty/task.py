r"""Uncertainty in task space: a confidence-bound posture objective and the band along a path.

:class:`ConfidenceBound` wraps any posture objective (:mod:`stiffkit.task.objectives`) ``f``:

.. math:: f_{bound} = f(\hat\theta) + s\,z\,\sigma_f, \qquad
          \sigma_f^2 = g^T \Sigma_\theta\, g, \quad g = \partial f / \partial\theta

(``s`` = +1 for a minimised objective — an upper confidence bound — and −1 for a maximised
one such as ``k_min`` — a lower bound; ``z`` the one-sided Student-t quantile at ``level`` with
the spec's degrees of freedom, normal without). ``g`` is taken by central differences of the
objective on robots whose parameters are stepped by 1 % of their standard deviation
(:mod:`.propagation`; exact for objectives linear in the compliances — compliance, deflection —
first order otherwise), every configuration of a batch at once. Minimising the bound prefers
postures whose prediction is good *and* sure.

:func:`path_band` gives, along a :class:`~stiffkit.task.PathResult`, the deflection under the
process wrench with its standard deviation per component (delta method, exact) and the band of
``|δp|`` (Monte Carlo through the exact linear map, seeded, with the delta method as its check);
:meth:`PathBand.plot` shades it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from ..task.evaluation import Evaluation
from ..task.objectives import Objective, make_objective
from .intervals import check_level, quantile
from .parameters import ComplianceParameters
from .propagation import STEP, draw_parameters

__all__ = ["ConfidenceBound", "PathBand", "path_band"]


@lru_cache(maxsize=16)
def _stepped(robot) -> tuple[ComplianceParameters, tuple, np.ndarray]:
    """The robot's parameters, ``(p, robot stepped +h_p, robot stepped −h_p or None)`` for
    each uncertain parameter (None where −h_p would reach θ ≤ 0), and the steps ``h``."""
    params = ComplianceParameters.of(robot)
    h = STEP * params.std
    steps = []
    for p in np.flatnonzero(h > 0):
        up, down = params.nominal.copy(), params.nominal.copy()
        up[p] += h[p]
        down[p] -= h[p]
        steps.append((int(p), params.robot_with(up),
                      params.robot_with(down) if down[p] > 0 else None))
    return params, tuple(steps), h


def objective_std(objective: Objective, ev: Evaluation) -> np.ndarray:
    """Standard deviation (n,) of ``objective`` at the configurations of ``ev`` (module
    docstring), in the objective's unit."""
    params, steps, h = _stepped(ev.robot)

    def at(r):
        return np.asarray(objective.values(Evaluation(
            r, ev.frame, ev.method, ev.q, axis=ev.axis, wrench=ev.wrench, kinematics=ev._kin)),
            dtype=float)

    g = np.zeros((len(ev), len(params)))
    f0 = None
    for p, up, down in steps:
        if down is not None:
            g[:, p] = (at(up) - at(down)) / (2.0 * h[p])
        else:
            f0 = np.asarray(objective.values(ev), dtype=float) if f0 is None else f0
            g[:, p] = (at(up) - f0) / h[p]
    return np.sqrt(np.clip(np.einsum("np,pq,nq->n", g, params.covariance, g), 0.0, None))


@dataclass(frozen=True, eq=False)
class ConfidenceBound(Objective):
    """``f ± z σ_f`` of ``objective`` at one-sided ``level`` (module docstring): an upper
    confidence bound of a minimised objective, a lower one of a maximised objective."""

    objective: object = "deflection"
    level: float = 0.95
    name: str = field(default="", init=False)
    unit: str = field(default="", init=False)
    sense: str = field(default="min", init=False)

    def __post_init__(self) -> None:
        inner = make_objective(self.objective)
        if isinstance(inner, ConfidenceBound):
            raise InputError("a confidence bound of a confidence bound is not meaningful")
        object.__setattr__(self, "objective", inner)
        object.__setattr__(self, "level", check_level(self.level))
        object.__setattr__(self, "sense", inner.sense)
        object.__setattr__(self, "unit", inner.unit)
        kind = "ucb" if inner.sense == "min" else "lcb"
        object.__setattr__(self, "name", f"{inner.name}_{kind}{100 * self.level:g}")

    def z(self, robot) -> float:
        """The one-sided quantile at ``level`` (t with the spec's dof, else normal)."""
        dof = ComplianceParameters.of(robot).uncertainty.dof
        return quantile(2.0 * self.level - 1.0, dof)

    def values(self, ev):
        f = np.asarray(self.objective.values(ev), dtype=float)
        return f + self.sign * self.z(ev.robot) * objective_std(self.objective, ev)


@dataclass(frozen=True)
class PathBand:
    """The deflection band along a path.

    Attributes
    ----------
    deflection : ndarray (n, 6)
        ``C w`` [m, rad] at each waypoint's chosen posture under its process wrench, world axes.
    std : ndarray (n, 6)
        Its standard deviation per component [m, rad] (delta method, exact).
    interval : ndarray (n, 6, 2)
        ``level`` confidence interval per component.
    magnitude : ndarray (n,)
        ``|δp|`` [m].
    magnitude_interval : ndarray (n, 2)
        Its ``level`` band [m]: percentiles of the Monte Carlo draws.
    magnitude_std, magnitude_delta_std : ndarray (n,)
        Standard deviation of ``|δp|`` by Monte Carlo and by the delta method (its check).
    level : float
    samples, seed : int
        Monte Carlo draws (the same draws at every waypoint) and seed.
    """

    deflection: np.ndarray
    std: np.ndarray
    interval: np.ndarray
    magnitude: np.ndarray
    magnitude_interval: np.ndarray
    magnitude_std: np.ndarray
    magnitude_delta_std: np.ndarray
    level: float
    samples: int
    seed: int | None

    def __post_init__(self) -> None:
        for key in ("deflection", "std", "interval", "magnitude", "magnitude_interval",
                    "magnitude_std", "magnitude_delta_std"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))

    def plot(self, ax=None):
        """``|δp|`` [mm] along the path with the band shaded; returns the Axes."""
        from .._optional import require

        plt = require("matplotlib.pyplot", needed_for="PathBand.plot (pip install "
                      "stiffkit[plot])")
        if ax is None:
            _, ax = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
        k = np.arange(len(self.magnitude))
        ax.fill_between(k, 1e3 * self.magnitude_interval[:, 0], 1e3 * self.magnitude_interval[:, 1],
                        alpha=0.3, label=f"{100 * self.level:g} % band")
        ax.plot(k, 1e3 * self.magnitude, label="predicted |δp|")
        ax.set_xlabel("waypoint")
        ax.set_ylabel("tool deflection |δp| [mm]")
        ax.set_title(f"deflection along the path with its band (Monte Carlo, {self.samples} "
                     f"draws, seed {self.seed})", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        return ax


def path_band(robot, result, *, level: float = 0.95, samples: int = 4000, seed=0,
              reference: bool = False) -> PathBand:
    """The band of the deflection along ``result`` (a :class:`~stiffkit.task.PathResult`), from
    the spec's ``[uncertainty]`` (module docstring); ``reference=True`` for the reference
    postures instead."""
    from ..stiffness import deflection

    level = check_level(level)
    if result.wrench is None:
        raise InputError("the path has no process wrench: plan it with wrench= (or a wrench "
                         "per waypoint in the path file) to get a deflection band")
    params = ComplianceParameters.of(robot)
    Q = result.reference_q if reference else result.q
    if Q is None:
        raise InputError("the path has no reference postures")
    n = len(Q)
    dx, S = np.full((n, 6), np.nan), np.full((n, 6, len(params)), np.nan)
    for k in range(n):
        if not np.all(np.isfinite(Q[k])):
            continue
        d = deflection(robot, Q[k], result.wrench[k], frame=result.frame, method=result.method,
                       uncertainty=True)
        dx[k], S[k] = d.displacement, d.propagation.sensitivity
    var = np.einsum("nip,pq,niq->ni", S, params.covariance, S)
    std = np.sqrt(np.clip(var, 0.0, None))
    dof = params.uncertainty.dof
    z = quantile(level, dof)
    interval = np.stack([dx - z * std, dx + z * std], axis=-1)
    draws, _ = draw_parameters(params.nominal, params.covariance, samples, seed,
                               positive=np.zeros(len(params), bool))
    dev = draws - params.nominal  # (N, P)
    mags = np.linalg.norm(dx[None, :, :3] + np.einsum("nip,sp->sni", S[:, :3], dev), axis=2)
    tail = 50.0 * (1.0 - level)
    band = np.percentile(mags, [tail, 100.0 - tail], axis=0).T
    mag = np.linalg.norm(dx[:, :3], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = dx[:, :3] / mag[:, None]
    gvec = np.einsum("ni,nip->np", u, S[:, :3])
    delta = np.sqrt(np.clip(np.einsum("np,pq,nq->n", gvec, params.covariance, gvec), 0, None))
    return PathBand(dx, std, interval, mag, band, mags.std(axis=0, ddof=1), delta, level,
                    int(samples), seed)
