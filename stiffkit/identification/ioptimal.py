r"""Experiment design for prediction: I-optimal poses, and how much a plan shrinks the band.

The deflection predicted at a pose ``r`` of the *region of interest* under a working load
``w_r`` is ``a_r θ`` (rows of the observation block, :mod:`.observation`), with variance
``σ² a_r M⁻¹ a_rᵀ`` for information ``M = Σ_i A_iᵀ A_i`` (+ the information the existing
measurements already hold, ``σ² Σ_prior⁻¹``). ``criterion="I"`` of
:func:`~stiffkit.identification.plan_experiment` minimises the average of that variance over the
region's poses, loads and translation components,

.. math:: \operatorname{tr}\big((M + M_0)^{-1} W\big), \qquad W = \sum_r a_r^T a_r ,

by Fedorov-type exchange from the D-optimal plan (:mod:`.design`). D-optimality shrinks the
volume of the compliances' confidence ellipsoid; I-optimality shrinks the band where the robot
will work. :func:`compare_plans` makes both and says, at each region pose, how wide the band of
the predicted deflection is with each (the ``level`` confidence half-width
``t σ √(a M⁻¹ aᵀ)`` [m], RMS over the loads and components) and by how much each shrinks the
band of the prior measurements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from ..robot import Robot

__all__ = ["PlanComparison", "compare_plans", "i_optimal_exchange", "prediction_band",
           "region_configurations"]


def region_configurations(robot: Robot, region) -> np.ndarray:
    """The region's configurations (N, nv) [rad or m], checked finite."""
    if region is None:
        raise InputError("criterion 'I' needs region= (configurations of the region of "
                         f"interest, shape (N, {robot.nv}) [rad or m])")
    q = np.array(region, dtype=float)
    if q.ndim == 1:
        q = q[None, :]
    if q.ndim != 2 or q.shape[1] != robot.nv or len(q) == 0 or not np.all(np.isfinite(q)):
        raise InputError(f"region must be finite configurations of shape (N, {robot.nv}) [rad "
                         f"or m], got shape {q.shape}")
    return q


def _region_wrench(region_wrench, loads: np.ndarray) -> np.ndarray:
    if region_wrench is None:  # the plan's loads, one per direction (±F carry the same)
        w = np.unique(np.abs(loads), axis=0)
        return w[np.any(w != 0, axis=1)]
    w = np.array(region_wrench, dtype=float)
    w = w[None, :] if w.ndim == 1 else w
    if w.ndim != 2 or w.shape[1] != 6 or len(w) == 0 or not np.all(np.isfinite(w)):
        raise InputError(f"region_wrench must be wrenches of shape (L, 6) [N, N·m], got shape "
                         f"{w.shape}")
    return w


def _blocks(robot, q, wrench, frame, rows) -> np.ndarray:
    """Observation rows (K, L, rows, nv) of configurations ``q`` under ``wrench`` (L, 6)."""
    from .design import _blocks as blocks
    from .design import _jacobians

    return blocks(_jacobians(robot, q, frame), wrench, rows)


def _region_rows(robot, region, region_wrench, loads, frame, rows) -> np.ndarray:
    q = region_configurations(robot, region)
    w = _region_wrench(region_wrench, loads)
    return _blocks(robot, q, w, frame, rows)  # (N, L, rows, nv)


def _prior_information(prior, sigma: float, nv: int) -> np.ndarray:
    """``σ² Σ_prior⁻¹`` (nv, nv) of the identified joint compliances (0 where not identified)."""
    if prior is None:
        return np.zeros((nv, nv))
    cov = np.asarray(prior.compliance_covariance, dtype=float)
    ok = np.all(np.isfinite(cov), axis=1)
    out = np.zeros((nv, nv))
    if ok.any():
        out[np.ix_(ok, ok)] = sigma**2 * np.linalg.pinv(cov[np.ix_(ok, ok)])
    return out


def _noise(prior, noise_std) -> float:
    if noise_std is not None:
        from .._checks import positive_number

        return positive_number("noise_std", noise_std, "m")
    if prior is not None and np.isfinite(prior.noise_std):
        return float(prior.noise_std)
    return 1.0


def _check_prior(prior, robot: Robot):
    from .result import IdentificationResult

    if prior is None:
        return None
    if not isinstance(prior, IdentificationResult) or prior.joint_names != robot.joint_names:
        raise InputError("prior must be the IdentificationResult of this robot's existing "
                         "measurements (stiffkit.identify_joint_stiffness)")
    return prior


def i_optimal_exchange(robot: Robot, info: np.ndarray, chosen: list[int], scale: np.ndarray,
                       delta: float, *, region, region_wrench, loads: np.ndarray, frame: str,
                       rows: int, prior=None, noise_std=None) -> list[int]:
    """Exchange passes on the I-criterion from ``chosen`` (the D-optimal plan), in the
    column-scaled coordinates of :func:`~stiffkit.identification.plan_experiment`."""
    from .design import _exchange

    prior = _check_prior(prior, robot)
    Ar = _region_rows(robot, region, region_wrench, loads, frame, rows).reshape(-1, robot.nv)
    As = Ar / scale
    W = As.T @ As
    sigma = _noise(prior, noise_std)
    M0 = _prior_information(prior, sigma, robot.nv) / np.outer(scale, scale)
    reg = M0 + delta * np.eye(robot.nv)

    def score(M):
        X = np.linalg.solve(M + reg, np.broadcast_to(W, M.shape))
        return np.trace(X, axis1=-2, axis2=-1)

    return _exchange(info, chosen, score)


def prediction_band(robot: Robot, q, wrench, *, region, region_wrench=None, prior=None,
                    noise_std=None, level: float = 0.95, frame: str | None = None,
                    components: str = "translation") -> np.ndarray:
    """The band (N,) [m] at the region's poses after measuring ``q``, ``wrench`` (M experiments;
    none: the prior alone): the ``level`` confidence half-width of the predicted deflection
    under ``region_wrench``, RMS over the loads and components (module docstring)."""
    from ..uncertainty.intervals import quantile
    from .observation import _check_components

    rows = _check_components(components)
    frame = robot.tip_frame if frame is None else frame
    prior = _check_prior(prior, robot)
    sigma = _noise(prior, noise_std)
    q = np.zeros((0, robot.nv)) if q is None else np.asarray(q, dtype=float)
    w = np.zeros((0, 6)) if wrench is None else np.asarray(wrench, dtype=float)
    M = _prior_information(prior, sigma, robot.nv) / sigma**2
    loads = w
    for qi, wi in zip(q, w, strict=True):
        A = _blocks(robot, qi[None], wi[None], frame, rows)[0, 0]
        M = M + A.T @ A / sigma**2
    if region_wrench is None and len(loads) == 0:
        raise InputError("give region_wrench (the working load at the region's poses)")
    Ar = _region_rows(robot, region, region_wrench, loads, frame, rows)  # (N, L, rows, nv)
    N = Ar.shape[0]
    a = Ar.reshape(N, -1, robot.nv)
    if np.linalg.matrix_rank(M) < robot.nv:
        raise InputError("the measurements (and prior) do not identify every joint: the band "
                         "is unbounded; add experiments")
    G = np.linalg.inv(M)
    var = np.einsum("nkp,pq,nkq->nk", a, G, a)
    dof = None if prior is None or prior.dof < 1 else int(prior.dof)
    return quantile(level, dof) * np.sqrt(var.mean(axis=1))


@dataclass(frozen=True)
class PlanComparison:
    """D- and I-optimal plans and the band each leaves at the region's poses.

    Attributes
    ----------
    region : ndarray (N, nv)
    plans : dict of str to ExperimentPlan
        ``"D"`` and ``"I"``.
    band : dict of str to ndarray (N,)
        Band [m] per region pose after each plan (with the prior), and ``"prior"`` (the prior
        measurements alone) when a prior is given.
    level : float
    noise_std : float
        The noise assumed [m] (the prior's, or as given; 1 when neither: the band is then per
        unit noise, ``noise_known`` False).
    noise_known : bool
    """

    region: np.ndarray
    plans: dict
    band: dict
    level: float
    noise_std: float
    noise_known: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "region", _readonly(self.region))
        object.__setattr__(self, "band", {k: _readonly(v) for k, v in self.band.items()})

    def rms(self, key: str) -> float:
        """RMS band over the region's poses [m]."""
        return float(np.sqrt(np.mean(self.band[key] ** 2)))

    def shrink(self, key: str) -> float | None:
        """Fraction by which plan ``key`` shrinks the prior's RMS band (None without prior)."""
        return None if "prior" not in self.band else 1.0 - self.rms(key) / self.rms("prior")

    def table(self) -> str:
        pct = f"{100 * self.level:g} %"
        noise = (f"noise {self.noise_std:.3g} m per component" if self.noise_known else
                 "per unit noise: mm per mm of noise std, no noise_std or prior given")
        lines = [f"band of the predicted deflection at the {len(self.region)} region poses "
                 f"({pct} confidence half-width, RMS over poses, loads and components; "
                 f"{noise}):"]
        if "prior" in self.band:
            lines.append(f"  prior measurements alone: {self.rms('prior') * 1e3:.4g} mm")
        for key in ("D", "I"):
            n = len(self.plans[key])
            s = self.shrink(key)
            lines.append(f"  + {key}-optimal plan ({n} measurements): {self.rms(key) * 1e3:.4g} "
                         "mm" + ("" if s is None else f" ({100 * s:.1f} % narrower)"))
        lines.append(f"  I-optimal vs D-optimal: {100 * (1 - self.rms('I') / self.rms('D')):.1f} "
                     "% narrower at the region")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def compare_plans(robot: Robot, *, region, region_wrench=None, prior=None, noise_std=None,
                  level: float = 0.95, **plan_kwargs) -> PlanComparison:
    """The D- and I-optimal plans (:func:`~stiffkit.identification.plan_experiment` with the
    same ``candidates``, ``choose``, ``loads``, ``seed``, ``frame``) and their bands."""
    from .design import plan_experiment

    plans = {c: plan_experiment(robot, criterion=c, **plan_kwargs,
                                **({} if c == "D" else dict(region=region,
                                                            region_wrench=region_wrench,
                                                            prior=prior, noise_std=noise_std)))
             for c in ("D", "I")}
    from .design import _loads

    rw = region_wrench if region_wrench is not None else _region_wrench(
        None, _loads(robot, plan_kwargs.get("loads")))
    kw = dict(region=region, region_wrench=rw, prior=prior, noise_std=noise_std, level=level,
              frame=plans["D"].frame, components=plans["D"].components)
    band = {c: prediction_band(robot, p.q, p.wrench, **kw) for c, p in plans.items()}
    if prior is not None:
        band["prior"] = prediction_band(robot, None, None, **kw)
    prior = _check_prior(prior, robot)
    known = noise_std is not None or (prior is not None and np.isfinite(prior.noise_std))
    return PlanComparison(region_configurations(robot, region), plans, band, level,
                          _noise(prior, noise_std), known)
