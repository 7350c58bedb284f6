r"""Carry the covariance of the compliance parameters to any output: delta method or Monte Carlo.

For an output :math:`y = f(\theta)` of the parameters :math:`\theta` (joint compliances and
link multipliers, :mod:`.parameters`) with covariance :math:`\Sigma_\theta`:

delta method
    :math:`\Sigma_y = S\,\Sigma_\theta\,S^T` with the sensitivity :math:`S = \partial f /
    \partial\theta`. Exact when ``f`` is linear in θ (a compliance, or a deflection under a
    given load, with methods ``joints``, ``vjm``, ``components``); first order otherwise.
Monte Carlo
    ``samples`` draws :math:`\theta_i \sim N(\hat\theta, \Sigma_\theta)` from
    ``numpy.random.default_rng(seed)`` (draws with a non-positive compliance, which no spring
    has, are redrawn and counted), :math:`y_i = f(\theta_i)`, and their sample mean and
    covariance, with the Monte Carlo standard error of every covariance entry.

:func:`propagate` does either for any function of a robot (``output(robot) -> array``): the
generic entry point for results built on top of stiffkit (a posture objective, a path, a
frequency) — e.g. an upper confidence bound ``mean + z·std`` of any scalar.
:func:`propagate_function` is the same on a plain function of θ (vectorised or not).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from .parameters import ComplianceParameters

__all__ = ["Propagation", "delta_covariance", "draw_parameters", "propagate",
           "propagate_function", "METHODS", "DEFAULT_SAMPLES"]

METHODS = ("delta", "monte carlo")
#: Monte Carlo draws when none are given.
DEFAULT_SAMPLES = 1000
#: Central-difference step of the delta method, in standard deviations of each parameter.
STEP = 1e-2
#: Monte Carlo gives up when more than this fraction of draws has a non-positive compliance.
_MAX_REJECTED = 0.5


@dataclass(frozen=True)
class Propagation:
    """An output's covariance from the parameters' covariance.

    Attributes
    ----------
    value : ndarray (n,)
        The output at the nominal parameters.
    covariance : ndarray (n, n)
        Its covariance (delta method or Monte Carlo), in the output's units squared.
    method : str
        ``"delta"`` or ``"monte carlo"``.
    linear : bool
        The output was declared linear in the parameters (the delta method is then exact).
    sensitivity : ndarray (n, P) or None
        ``∂y/∂θ`` (delta method, and the Monte Carlo run's check).
    delta_covariance : ndarray (n, n) or None
        For Monte Carlo: the delta-method covariance, its check.
    mean : ndarray (n,) or None
        For Monte Carlo: the sample mean.
    covariance_error : ndarray (n, n) or None
        For Monte Carlo: the standard error of each entry of ``covariance`` (the sample std of
        ``(y_i − ȳ)(y_j − ȳ)`` over ``√samples``).
    samples, seed : int or None
        Monte Carlo draws and seed.
    rejected : int
        Draws redrawn because a compliance came out non-positive.
    parameters : tuple of str
    """

    value: np.ndarray
    covariance: np.ndarray
    method: str
    linear: bool = False
    sensitivity: np.ndarray | None = None
    delta_covariance: np.ndarray | None = None
    mean: np.ndarray | None = None
    covariance_error: np.ndarray | None = None
    samples: int | None = None
    seed: int | None = None
    rejected: int = 0
    parameters: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for key in ("value", "covariance", "sensitivity", "delta_covariance", "mean",
                    "covariance_error"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, _readonly(getattr(self, key)))

    @property
    def std(self) -> np.ndarray:
        """Standard deviation of each output (n,)."""
        return np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))

    def upper_bound(self, z: float) -> np.ndarray:
        """``value + z·std`` (n,): e.g. an upper confidence bound to minimise instead of the
        mean (``z`` from :func:`stiffkit.uncertainty.intervals.quantile`)."""
        return self.value + float(z) * self.std

    def describe(self) -> str:
        """One line: how the covariance was obtained."""
        if self.method == "delta":
            return ("delta method, exact (linear in the compliances)" if self.linear
                    else "delta method (first order)")
        return (f"Monte Carlo, {self.samples} draws, seed {self.seed}"
                + (f", {self.rejected} non-positive draws redrawn" if self.rejected else ""))


def delta_covariance(sensitivity, covariance) -> np.ndarray:
    """``S Σ Sᵀ`` for sensitivities ``S`` (..., n, P) and a covariance ``Σ`` (P, P)."""
    S = np.asarray(sensitivity, dtype=float)
    out = S @ np.asarray(covariance, dtype=float) @ np.swapaxes(S, -1, -2)
    return 0.5 * (out + np.swapaxes(out, -1, -2))


def _check_samples(samples) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise InputError(f"samples must be an integer >= 2 (Monte Carlo draws), got {samples!r}")
    return int(samples)


def draw_parameters(nominal, covariance, samples: int, seed, *, positive=None
                    ) -> tuple[np.ndarray, int]:
    """``samples`` draws (samples, P) from ``N(nominal, covariance)`` and how many were redrawn.

    The square root of the covariance is taken from its eigen-decomposition (a singular
    covariance is fine). Draws with a non-positive entry where ``positive`` (P,) is True are
    redrawn; more than half rejected raises :class:`InputError`.
    """
    samples = _check_samples(samples)
    nominal = np.asarray(nominal, dtype=float)
    lam, Q = np.linalg.eigh(np.asarray(covariance, dtype=float))
    L = Q * np.sqrt(np.clip(lam, 0.0, None))
    rng = np.random.default_rng(seed)
    positive = np.ones(len(nominal), bool) if positive is None else np.asarray(positive, bool)
    out = np.empty((0, len(nominal)))
    rejected = 0
    while len(out) < samples:
        need = samples - len(out)
        z = nominal + rng.standard_normal((need, len(nominal))) @ L.T
        ok = np.all(z[:, positive] > 0, axis=1)
        rejected += int(np.count_nonzero(~ok))
        if rejected > _MAX_REJECTED * samples:
            raise InputError(
                "more than half of the Monte Carlo draws give a non-positive compliance (the "
                "standard deviations are of the order of the values): a Gaussian is no model "
                "for these parameters; use the delta method")
        out = np.vstack([out, z[ok]])
    return out, rejected


def _sample_moments(Y: np.ndarray):
    n = len(Y)
    mean = Y.mean(axis=0)
    D = Y - mean
    cov = D.T @ D / (n - 1)
    prod = D[:, :, None] * D[:, None, :]
    err = prod.std(axis=0, ddof=1) / math.sqrt(n)
    return mean, 0.5 * (cov + cov.T), err


def _sensitivity(f, nominal, std, linear: bool, vectorised: bool) -> tuple[np.ndarray, np.ndarray]:
    """``f(nominal)`` and ``∂f/∂θ``: forward steps of one std when linear (exact), central
    steps of :data:`STEP` std otherwise (one-sided where a step would reach θ ≤ 0)."""
    P = len(nominal)
    live = np.flatnonzero(std > 0)
    h = std * (1.0 if linear else STEP)
    points = [nominal]
    for p in live:
        up = nominal.copy()
        up[p] += h[p]
        points.append(up)
        if not linear:
            down = nominal.copy()
            down[p] -= h[p]
            points.append(down if down[p] > 0 else nominal.copy())
    X = np.array(points)
    Y = f(X) if vectorised else np.array([np.asarray(f(x), dtype=float).reshape(-1) for x in X])
    Y = np.asarray(Y, dtype=float).reshape(len(X), -1)
    y0 = Y[0]
    S = np.zeros((Y.shape[1], P))
    for k, p in enumerate(live):
        if linear:
            S[:, p] = (Y[1 + k] - y0) / h[p]
        else:
            up, down = Y[1 + 2 * k], Y[2 + 2 * k]
            two_sided = nominal[p] - h[p] > 0
            S[:, p] = (up - down) / (2 * h[p]) if two_sided else (up - y0) / h[p]
    return y0, S


def propagate_function(f: Callable, nominal, covariance, *, method: str = "delta",
                       linear: bool = False, samples: int = DEFAULT_SAMPLES, seed=0,
                       vectorised: bool = False, positive=None,
                       names: tuple[str, ...] = ()) -> Propagation:
    """Propagate ``covariance`` (P, P) of the parameters through ``f``.

    Parameters
    ----------
    f : callable
        ``f(theta)`` for one parameter vector (P,) returns the output (n,) (or a scalar);
        with ``vectorised=True`` it takes (N, P) and returns (N, n).
    nominal : array-like (P,)
    covariance : array-like (P, P)
    method : {"delta", "monte carlo"}
    linear : bool
        ``f`` is linear in θ: the delta method is exact (one forward step per parameter).
    samples, seed
        Monte Carlo draws and seed of ``numpy.random.default_rng``.
    positive : array-like (P,) of bool, optional
        Parameters that must stay positive in the draws (default: all).
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(map(repr, METHODS))}, got "
                         f"{method!r}")
    nominal = np.asarray(nominal, dtype=float).reshape(-1)
    covariance = np.asarray(covariance, dtype=float)
    std = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    y0, S = _sensitivity(f, nominal, std, linear, vectorised)
    delta = delta_covariance(S, covariance)
    if method == "delta":
        return Propagation(y0, delta, "delta", linear, S, parameters=tuple(names))
    samples = _check_samples(samples)
    draws, rejected = draw_parameters(nominal, covariance, samples, seed, positive=positive)
    if vectorised:
        Y = np.asarray(f(draws), dtype=float).reshape(samples, -1)
    else:
        Y = np.array([np.asarray(f(x), dtype=float).reshape(-1) for x in draws])
    mean, cov, err = _sample_moments(Y)
    return Propagation(y0, cov, "monte carlo", linear, S, delta, mean, err, samples, seed,
                       rejected, tuple(names))


def propagate(robot, output: Callable, *, method: str = "delta", linear: bool = False,
              samples: int = DEFAULT_SAMPLES, seed=0, uncertainty=None) -> Propagation:
    """Propagate the spec's parameter covariance through ``output(robot) -> array``.

    ``output`` is called with the robot itself (the nominal value), with robots whose
    parameters are stepped (the sensitivity) and, for Monte Carlo, with one robot per draw
    (:meth:`ComplianceParameters.robot_with`): any stiffkit result works, e.g. ::

        propagate(robot, lambda r: stiffkit.deflection(r, q, w, method="vjm",
                                                       loaded=True).translation,
                  method="monte carlo", samples=500, seed=1)

    Parameters
    ----------
    robot : Robot
        Its spec carries the uncertainty (or pass ``uncertainty``, a
        :class:`~stiffkit.uncertainty.spec_section.SpecUncertainty`).
    output : callable
        ``output(robot)`` returns an array (any shape; flattened) or a scalar.
    method, linear, samples, seed
        As :func:`propagate_function`.
    """
    params = ComplianceParameters.of(robot, uncertainty)

    def f(theta):
        same = np.array_equal(theta, params.nominal)
        return np.asarray(output(robot if same else params.robot_with(theta)),
                          dtype=float).reshape(-1)

    return propagate_function(f, params.nominal, params.covariance, method=method,
                              linear=linear, samples=samples, seed=seed, names=params.names)
