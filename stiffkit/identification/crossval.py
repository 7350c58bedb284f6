r"""Cross-validation of a stiffness identification: how well does it predict samples it never saw?

The samples are split into folds (``"loo"``: one sample per fold; ``k``: ``k`` folds of a seeded
random permutation). For each fold the compliances are fitted to the other samples exactly as
:func:`~stiffkit.identification.identify_joint_stiffness` does (same weights, same
least-squares solver) and the left-out samples are predicted:

- the **out-of-sample error** of a sample is the Euclidean norm of its measured minus predicted
  translation [m];
- its **prediction interval** per component is ``ŷ ± t_{dof}(1/2 + level/2) σ̂ √(aᵀ G a + 1/w)``
  (``a`` the component's row of the observation matrix, ``G = (A_wᵀ A_w)⁺`` and ``σ̂²`` of the
  training fit, ``w`` the sample's weight), which holds a new measurement with probability
  ``level`` when the noise is Gaussian and the model right; the **coverage** is the fraction of
  held-out components inside theirs. A coverage well below ``level`` says the model errors are
  larger than the noise the fit sees, or not independent.

A fold whose training samples leave a parameter unidentifiable that the full data identify is an
error naming the parameters and the fold's samples (the held-out prediction would not be
determined). :func:`cross_validate_arrays` is the numeric core on plain arrays, vectorised over
any leading replication dimension of ``Y`` (one decomposition per fold serves all of them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from ..robot import Robot
from .measurements import as_measurements
from .noise import predicted_norm, variance_model
from .observation import observation_matrix
from .solve import decompose

__all__ = ["CrossValidation", "cross_validate", "cross_validate_arrays", "fold_assignment"]


def fold_assignment(n: int, folds, seed=0) -> np.ndarray:
    """Fold index (n,) of every sample: ``"loo"`` → ``arange(n)``; ``k`` → ``k`` near-equal
    folds of ``numpy.random.default_rng(seed).permutation(n)``."""
    if isinstance(folds, str):
        if folds.lower() != "loo":
            raise InputError(f"folds must be 'loo' or a number of folds, got {folds!r}")
        return np.arange(n)
    if isinstance(folds, bool) or not isinstance(folds, (int, np.integer)) or folds < 2:
        raise InputError(f"folds must be 'loo' or an integer >= 2, got {folds!r}")
    if folds > n:
        raise InputError(f"{folds} folds for {n} samples: a fold count cannot exceed the number "
                         f"of samples (use at most {n}, or 'loo')")
    perm = np.random.default_rng(seed).permutation(n)
    out = np.empty(n, dtype=int)
    for k, part in enumerate(np.array_split(perm, int(folds))):
        out[part] = k
    return out


def _lost(full, fold, names) -> list[str]:
    lost = [names[i] for i in np.flatnonzero(full.identifiable & ~fold.identifiable)]
    if not lost and fold.rank < full.rank:
        lost = [names[i] for i in np.flatnonzero(~fold.identifiable)]
    return lost


def cross_validate_arrays(A: np.ndarray, Y: np.ndarray, sqrt_w, fold: np.ndarray, *,
                          level: float = 0.95, names=None, labels=None) -> dict[str, np.ndarray]:
    """Cross-validate the weighted least-squares fit of ``Y ≈ A θ`` (module docstring).

    Parameters
    ----------
    A : ndarray (S, m, P)
        Observation blocks.
    Y : ndarray (..., S, m)
        Observations; leading dimensions are independent replications.
    sqrt_w : ndarray (S, m) or callable
        Square-root weights, or ``sqrt_w(train)`` returning them for a boolean training mask
        (weights estimated per fold).
    fold : ndarray (S,) of int
        Fold of every sample (:func:`fold_assignment`).
    level : float
        Level of the prediction intervals.
    names, labels : sequence of str, optional
        Parameter names and sample labels, for the rank-deficiency error.

    Returns
    -------
    dict
        ``predicted`` (..., S, m), ``prediction_std`` (..., S, m) (NaN for rows of zero weight),
        ``covered`` (..., S, m) bool, ``used`` (S, m) bool (rows of positive weight),
        ``dof`` (K,) per fold, ``quantile`` (K,).
    """
    from ..uncertainty.intervals import quantile

    S, m, P = A.shape
    Y = np.asarray(Y, dtype=float)
    names = tuple(names) if names is not None else tuple(f"θ{i}" for i in range(P))
    labels = tuple(labels) if labels is not None else tuple(str(i) for i in range(S))
    if callable(sqrt_w):
        weights: Callable = sqrt_w
    else:
        fixed = np.asarray(sqrt_w, dtype=float)

        def weights(train):
            return fixed
    full = decompose(A, weights(np.ones(S, bool)))
    lead = Y.shape[:-2]
    predicted = np.full(lead + (S, m), np.nan)
    pstd = np.full(lead + (S, m), np.nan)
    used = np.zeros((S, m), dtype=bool)
    ks = np.unique(fold)
    dofs, qs = np.zeros(len(ks), int), np.zeros(len(ks))
    for n, k in enumerate(ks):
        held, train = fold == k, fold != k
        sw = np.asarray(weights(train), dtype=float)
        d = decompose(A[train], sw[train])
        lost = _lost(full, d, names)
        if lost or d.rank < full.rank:
            left = ", ".join(labels[i] for i in np.flatnonzero(held))
            raise InputError(
                f"cross-validation fold {n + 1} of {len(ks)} (samples {left} left out) leaves "
                f"{', '.join(lost)} unidentifiable from the other samples; use fewer folds "
                "(or 'loo'), or measure more varied poses and loads")
        if d.dof < 1:
            raise InputError(f"cross-validation fold {n + 1}: the other samples leave no "
                             "residual degrees of freedom for the noise; use fewer folds")
        coef, rss = d.solve(Y[..., train, :])
        sigma2 = rss / d.dof
        Ah = A[held]
        predicted[..., held, :] = np.einsum("hmp,...p->...hm", Ah, coef)
        conf = np.einsum("hmp,pq,hmq->hm", Ah, d.cov_factor, Ah)  # per unit σ²
        wh = sw[held] ** 2
        with np.errstate(divide="ignore"):
            inv_w = np.where(wh > 0, 1.0 / np.where(wh > 0, wh, 1.0), np.nan)
        pstd[..., held, :] = np.sqrt(sigma2[..., None, None] * (conf + inv_w))
        used[held] = wh > 0
        dofs[n], qs[n] = d.dof, quantile(level, d.dof)
    q_sample = qs[np.searchsorted(ks, fold)]  # (S,)
    with np.errstate(invalid="ignore"):
        covered = np.abs(Y - predicted) <= q_sample[:, None] * pstd
    return {"predicted": predicted, "prediction_std": pstd, "covered": covered & used,
            "used": used, "dof": dofs, "quantile": qs}


@dataclass(frozen=True)
class CrossValidation:
    """Out-of-sample errors and prediction-interval coverage of an identification.

    Attributes
    ----------
    robot, frame, components : str
    folds : str
        ``"loo"`` or ``"<k>-fold"``.
    fold : ndarray (S,) of int
        Fold of each sample (CSV row order).
    labels : tuple of str
    rows : tuple of int
        CSV lines of the samples.
    measured, predicted : ndarray (S, m)
        Measured components and their out-of-sample prediction [m] (and [rad]).
    prediction_std : ndarray (S, m)
        Standard deviation of a new measurement of each component [m, rad] (model + noise).
    errors : ndarray (S,)
        Euclidean translational error of each held-out sample [m].
    covered : ndarray (S, m) of bool
        Component inside its ``level`` prediction interval.
    coverage : float
        Fraction of held-out components (of positive weight) inside their intervals.
    level : float
        Nominal level of the prediction intervals.
    seed : int or None
        Seed of the fold split (k-fold).
    """

    robot: str
    frame: str
    components: str
    folds: str
    fold: np.ndarray
    labels: tuple[str, ...]
    rows: tuple[int, ...]
    measured: np.ndarray
    predicted: np.ndarray
    prediction_std: np.ndarray
    errors: np.ndarray
    covered: np.ndarray
    coverage: float
    level: float = 0.95
    seed: int | None = None

    def __post_init__(self) -> None:
        for key in ("measured", "predicted", "prediction_std", "errors"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))
        object.__setattr__(self, "fold", _readonly(self.fold, int))
        object.__setattr__(self, "covered", _readonly(self.covered, bool))

    @property
    def mean_error(self) -> float:
        """Mean out-of-sample translational error [m]."""
        return float(np.mean(self.errors))

    @property
    def median_error(self) -> float:
        """Median out-of-sample translational error [m]."""
        return float(np.median(self.errors))

    @property
    def max_error(self) -> float:
        """Largest out-of-sample translational error [m]."""
        return float(np.max(self.errors))

    def to_dict(self) -> dict:
        """JSON-ready: ``errors`` [m] in CSV row order, ``coverage`` (a fraction), summaries."""
        return {
            "folds": self.folds, "seed": self.seed, "level": self.level,
            "errors": self.errors.tolist(), "coverage": self.coverage,
            "mean_error": self.mean_error, "median_error": self.median_error,
            "max_error": self.max_error, "labels": list(self.labels),
            "rows": list(self.rows), "fold": self.fold.tolist(),
            "predicted": self.predicted.tolist(),
            "prediction_std": np.where(np.isnan(self.prediction_std), None,
                                       self.prediction_std).tolist(),
            "units": {"errors": "m", "predicted": "m (rad for rotations)", "coverage": "-"},
        }

    def table(self) -> str:
        """Summary and the worst samples, in mm."""
        order = np.argsort(self.errors)[::-1][:5]
        pct = f"{100 * self.level:g} %"
        return "\n".join([
            f"cross-validation ({self.folds}) of {self.robot} at {self.frame!r}: out-of-sample "
            f"translational error mean {self.mean_error * 1e3:.4g} mm, median "
            f"{self.median_error * 1e3:.4g} mm, max {self.max_error * 1e3:.4g} mm "
            f"({len(self.errors)} samples)",
            f"coverage of the nominal {pct} prediction intervals: "
            f"{100 * self.coverage:.1f} % of held-out components",
            "largest errors: " + ", ".join(
                f"sample {self.labels[i]} {self.errors[i] * 1e3:.3g} mm" for i in order),
        ])

    def __str__(self) -> str:
        return self.table()


def cross_validate(
    robot: Robot, measurements, *, folds="loo", seed: int | None = 0, frame: str | None = None,
    components: str = "translation", weights=None, links: bool = False, level: float = 0.95,
) -> CrossValidation:
    """Cross-validate :func:`identify_joint_stiffness` on the user's measurements.

    Parameters
    ----------
    robot, measurements, frame, components, links
        As :func:`~stiffkit.identification.identify_joint_stiffness`.
    folds : "loo" or int
        Leave-one-out, or the number of folds (2 ≤ k ≤ samples) of a permutation drawn with
        ``numpy.random.default_rng(seed)``.
    weights : None, array-like or "deflection"
        As the fit's; ``"deflection"`` estimates the noise model on each fold's training samples.
    level : float
        Nominal level of the prediction intervals, in (0, 1).

    Returns
    -------
    CrossValidation
        Errors per sample [m] in the order of the measurements (CSV rows), their mean, median
        and max, and the coverage of the prediction intervals on the held-out samples.

    Raises
    ------
    InputError
        Fold count out of range, a level outside (0, 1), or a fold leaving parameters
        unidentifiable (named).
    """
    from ..uncertainty.intervals import check_level
    from .fit import _sqrt_weights

    level = check_level(level)
    measurements = as_measurements(measurements, robot)
    frame = robot.tip_frame if frame is None else frame
    obs = observation_matrix(robot, measurements, frame=frame, components=components,
                             links=links)
    A, y = obs.matrix, obs.observed
    S, m, _ = A.shape
    fold = fold_assignment(S, folds, seed)
    if isinstance(weights, str) and weights == "deflection":
        if components != "translation":
            raise InputError("weights='deflection' models measured translations: use "
                             "components='translation'")

        def sqrt_w(train):
            d = decompose(A[train], np.ones((int(train.sum()), m)))
            coef, _ = d.solve(y[train])
            res = y - np.einsum("smp,p->sm", A, coef)
            norm = predicted_norm(res, y)
            a, b = variance_model(res[train], norm[train], d.hat_diagonal.reshape(-1, m))
            return np.repeat(np.sqrt(1.0 / (a + b * norm**2))[:, None], m, axis=1)
    else:
        sqrt_w = _sqrt_weights(weights, S, m)
    out = cross_validate_arrays(A, y, sqrt_w, fold, level=level, names=obs.parameter_names,
                                labels=measurements.labels)
    pred = out["predicted"]
    errors = np.linalg.norm((y - pred)[:, :3], axis=1)
    used = out["used"]
    coverage = float(out["covered"][used].mean()) if used.any() else float("nan")
    return CrossValidation(
        robot.name, frame, components, "loo" if isinstance(folds, str) else f"{int(folds)}-fold",
        fold, measurements.labels, measurements.rows, y, pred, out["prediction_std"], errors,
        out["covered"], coverage, level, None if isinstance(folds, str) else seed)
