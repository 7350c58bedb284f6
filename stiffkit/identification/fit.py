r"""Identify joint stiffness (and link compliance multipliers) from measured deflections.

.. math:: \delta x_s = J_s\,\mathrm{diag}(c)\,J_s^T w_s\ \Big[ + \sum_l \mu_l\,
          \textstyle\sum_{e\in l} X_e C_e X_e^T w_s \Big] = A_s\,[c;\ \mu]

is linear in the joint compliances ``c = 1/k`` (and the link multipliers ``μ``), so the fit is a
weighted linear least-squares problem (:mod:`.solve`) over the samples' blocks ``A_s``
(:mod:`.observation`). Uncertainty is the classical one: residual variance from the data,
Student-t intervals on ``c``, inverted for ``k``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..robot import Robot
from .measurements import MeasurementError, as_measurements
from .noise import predicted_norm, variance_model
from .observation import observation_matrix
from .result import IdentificationResult
from .solve import LinearFit, decompose, solve_weighted

__all__ = ["identify_joint_stiffness", "deflection_weights", "ROBUST_QUANTILE",
           "ROBUST_MAX_ROUNDS"]

#: Robust mode drops a sample when ``‖r_s‖² / σ̂²`` exceeds this quantile of χ²(m).
ROBUST_QUANTILE = 0.999
#: Robust mode refits at most this many times.
ROBUST_MAX_ROUNDS = 5
_MAD_TO_SIGMA = 1.4826


def _sqrt_weights(weights, n: int, m: int) -> np.ndarray:
    if isinstance(weights, str):
        raise InputError(f"weights must be None, 'deflection' or numbers, got {weights!r}")
    if weights is None:
        return np.ones((n, m))
    try:
        w = np.array(weights, dtype=float)
    except (TypeError, ValueError):
        raise InputError("weights must be numbers: shape (samples,) or (samples, "
                         f"{m})") from None
    if w.shape == (n,):
        w = np.repeat(w[:, None], m, axis=1)
    if w.shape != (n, m):
        raise InputError(
            f"weights must have shape ({n},) (per sample) or ({n}, {m}) (per component), got "
            f"{w.shape}"
        )
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError("weights must be finite and non-negative (inverse noise variances)")
    if not np.any(w > 0):
        raise InputError("all weights are zero: nothing to fit")
    return np.sqrt(w)


def _robust_keep(r: np.ndarray, weighted: np.ndarray, floor: float) -> np.ndarray:
    """Samples kept by the rule of :func:`identify_joint_stiffness`.

    ``r`` (S, m): weighted residuals; ``weighted`` (S, m): components of positive weight.
    """
    from scipy import stats  # lazy: scipy.stats takes half a second to import

    sigma = max(_MAD_TO_SIGMA * float(np.median(np.abs(r[weighted]))), floor)
    limit = float(stats.chi2.ppf(ROBUST_QUANTILE, r.shape[1]))
    return np.sum(r**2, axis=1) <= limit * sigma**2


def _why(fit: LinearFit, names: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for i in fit.zero_columns:
        out[names[i]] = ("never loaded: its column of the observation matrix is zero (no load "
                         "about/along it, or its motion moves none of the measured components)")
    for group in fit.dependent_groups:
        for i in group:
            others = [names[j] for j in group if j != i]
            out[names[i]] = ("its column is linearly dependent on "
                             + (", ".join(others) if others else "the others")
                             + ": only a combination is determined by these data")
    return out


def _interval_inverse(c: float, half: float) -> tuple[float, float]:
    lo_c, hi_c = c - half, c + half
    if not np.isfinite(half) or hi_c <= 0:
        return (np.nan, np.nan)
    return (1.0 / hi_c, np.inf if lo_c <= 0 else 1.0 / lo_c)


def identify_joint_stiffness(
    robot: Robot, measurements, *, frame: str | None = None, components: str = "translation",
    weights=None, robust: bool = False, links: bool = False, confidence: float = 0.95,
) -> IdentificationResult:
    r"""Fit the joint compliances ``c = 1/k`` to measured deflections by linear least squares.

    Parameters
    ----------
    robot : Robot
        The robot measured (its spec is needed only with ``links=True``).
    measurements : Measurements or path-like
        Samples (configuration, wrench ``[f; m]`` [N, N·m] at ``frame``, displacement [m] and
        optional rotation [rad]), all in world axes; a path is read with
        :func:`read_measurements`.
    frame : str, optional
        The measured frame (default: the robot's tip frame).
    components : {"translation", "full"}
        Fit ``[dx, dy, dz]``, or also ``[rx, ry, rz]`` (needs measured rotations; mixing m and
        rad, so give ``weights``).
    weights : array-like (S,) or (S, m), "deflection" or None
        Per-sample or per-component weights, proportional to inverse noise variances
        [1/m², 1/rad²]; zero drops a component. Default: all ones. ``"deflection"``: a
        weighted fit for noise that grows with the deflection — an unweighted fit first, then
        the variance model ``a + b ‖δp̂‖²`` fitted to its squared residuals (:mod:`.noise`) and
        the fit repeated with weights ``1 / (a + b ‖δp̂_s‖²)`` (translations only).
    robust : bool
        Iterative outlier rejection. The noise scale is estimated robustly from the weighted
        residual components of all samples, ``σ̂ = 1.4826 · median |r_sk|`` (the MAD about
        zero, which equals σ for Gaussian noise); a sample is dropped when
        ``‖r_s‖² > χ²_m(0.999) σ̂²`` (``m`` = 3 or 6 components: 4.03 σ̂ for translations, so
        a clean sample is dropped with a nominal probability of 0.1 %). The fit is repeated on
        the kept samples and the rule re-applied to all samples with the new fit until the
        kept set stops changing (at most 5 refits).
    links : bool
        Also fit one compliance multiplier per compliant link and joint bearing of the spec
        (``μ = 1``: the spec's values; :mod:`.observation`).
    confidence : float
        Level of the two-sided intervals, in (0, 1).

    Returns
    -------
    IdentificationResult
        Stiffness per joint with delta-method standard errors and intervals from the inverted
        compliance interval, the compliances and their covariance, rank and condition number
        of the column-scaled observation matrix, residuals, dropped samples, the parameters
        that the data cannot identify (named, not fitted), and the measurement noise the fit
        estimated (``noise_std``, ``noise_relative``; unknown for weights given by hand).

    Raises
    ------
    MeasurementError
        Fewer observed components than unknowns, or malformed measurements.
    InputError
        Invalid options.
    """
    measurements = as_measurements(measurements, robot)
    if isinstance(confidence, bool) or not (0.0 < float(confidence) < 1.0):
        raise InputError(f"confidence must be in (0, 1), got {confidence!r}")
    if isinstance(weights, str) and weights == "deflection":
        return _deflection_weighted(robot, measurements, frame=frame, components=components,
                                    robust=robust, links=links, confidence=confidence)
    frame = robot.tip_frame if frame is None else frame
    obs = observation_matrix(robot, measurements, frame=frame, components=components,
                             links=links)
    A, y = obs.matrix, obs.observed
    S, m, P = A.shape
    if S * m < P:
        raise MeasurementError(
            f"{measurements.source or 'measurements'}: {S} sample(s) × {m} components = "
            f"{S * m} equations for {P} unknowns ({', '.join(obs.parameter_names)}); measure "
            f"at least {-(-P // m)} samples (more, with varied poses and loads)"
        )
    sw = _sqrt_weights(weights, S, m)
    used = np.ones(S, dtype=bool)
    fit = solve_weighted(A, y, sw)
    rounds = 0
    if robust:
        floor = 1e-9 * float(np.median(np.linalg.norm(y * sw, axis=1))) + 1e-300
        while rounds < ROBUST_MAX_ROUNDS:
            r_all = (y - np.einsum("smp,p->sm", A, fit.coefficients)) * sw
            new = _robust_keep(r_all, sw > 0, floor)
            if np.array_equal(new, used) or new.sum() * m < P:
                break
            used = new
            rounds += 1
            fit = solve_weighted(A[used], y[used], sw[used])
    result = _result(robot, frame, components, obs.parameter_names, measurements, A, y, fit,
                     used, rounds, float(confidence))
    if weights is None:  # unit weights: σ̂ is the noise of one component [m] (and [rad])
        full = components == "full"
        result = replace(result, noise_std=result.sigma,
                         noise_std_rotation=result.sigma if full else np.nan)
    else:
        result = replace(result, weighting="given")
    return result


def deflection_weights(robot, measurements, *, frame=None, components="translation",
                       robust=False, links=False, confidence=0.95):
    """The weights (S,) of ``weights="deflection"``, the variance model ``(a, b)`` and the
    unweighted fit they come from (:mod:`.noise`); dropped samples get weight 0."""
    if components != "translation":
        raise InputError("weights='deflection' models the noise of measured translations: use "
                         "components='translation'")
    first = identify_joint_stiffness(robot, measurements, frame=frame, components=components,
                                     robust=robust, links=links, confidence=confidence)
    norm = predicted_norm(np.asarray(first.residuals), measurements.observed(components))
    used = np.asarray(first.used)
    obs = observation_matrix(robot, measurements.subset(used), frame=first.frame,
                             components=components, links=links)
    lev = decompose(obs.matrix, np.ones(obs.observed.shape)).hat_diagonal.reshape(
        obs.observed.shape)
    a, b = variance_model(np.asarray(first.residuals)[used], norm[used], lev)
    return np.where(used, 1.0 / (a + b * norm**2), 0.0), (a, b), first


def _deflection_weighted(robot, measurements, *, frame, components, robust, links, confidence):
    """The ``weights="deflection"`` fit (see :func:`identify_joint_stiffness`)."""
    w, (a, b), first = deflection_weights(robot, measurements, frame=frame,
                                          components=components, robust=robust, links=links,
                                          confidence=confidence)
    res = identify_joint_stiffness(robot, measurements, frame=frame, components=components,
                                   weights=w, links=links, confidence=confidence)
    s = res.sigma
    norms = np.asarray(res.residual_norm)
    used = np.asarray(first.used)
    return replace(res, used=used, dropped=first.dropped, dropped_labels=first.dropped_labels,
                   dropped_rows=first.dropped_rows, rounds=first.rounds,
                   residual_rms=float(np.sqrt(np.mean(norms[used] ** 2))),
                   mean_error=float(np.mean(norms[used])),
                   noise_std=s * np.sqrt(a), noise_relative=s * np.sqrt(b),
                   weighting="deflection")


def _result(robot, frame, components, names, meas, A, y, fit, used, rounds, confidence):
    from scipy import stats  # lazy: scipy.stats takes half a second to import

    nv = robot.nv
    est, cov = fit.estimate, fit.covariance
    with np.errstate(invalid="ignore"):
        se = np.sqrt(np.diag(cov))
    t = float(stats.t.ppf(0.5 + confidence / 2.0, fit.dof)) if fit.dof > 0 else np.nan
    half = t * se
    interval = np.column_stack([est - half, est + half])
    c = est[:nv]
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(c > 0, 1.0 / c, np.nan)
        k_se = np.where(c > 0, se[:nv] / c**2, np.nan)
    k_int = np.array([_interval_inverse(ci, hi) if np.isfinite(ci) else (np.nan, np.nan)
                      for ci, hi in zip(c, half[:nv], strict=True)]).reshape(nv, 2)
    nonpositive = tuple(n for n, v in zip(names, est, strict=True) if np.isfinite(v) and v <= 0)
    residuals = y - np.einsum("smp,p->sm", A, fit.coefficients)
    norms = np.linalg.norm(residuals[:, :3], axis=1)
    dropped = tuple(int(i) for i in np.flatnonzero(~used))
    return IdentificationResult(
        robot=robot.name, frame=frame, components=components,
        joint_names=robot.joint_names, parameter_names=names,
        estimate=est, covariance=cov, interval=interval,
        stiffness=k, stiffness_std_error=k_se, stiffness_interval=k_int,
        nonpositive=nonpositive, unidentifiable=_why(fit, names),
        rank=fit.rank, condition=fit.condition, dof=fit.dof,
        sigma=float(np.sqrt(fit.sigma2)) if np.isfinite(fit.sigma2) else np.nan,
        residuals=residuals, residual_norm=norms,
        residual_rms=float(np.sqrt(np.mean(norms[used] ** 2))),
        mean_error=float(np.mean(norms[used])), used=used, dropped=dropped,
        dropped_labels=tuple(meas.labels[i] for i in dropped),
        dropped_rows=tuple(meas.rows[i] for i in dropped), rounds=rounds,
        confidence=confidence,
        stiffness_units=tuple(j.stiffness_unit for j in robot.joints),
    )

