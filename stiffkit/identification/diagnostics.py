r"""Residual diagnostics of a stiffness identification: what a reviewer asks before trusting it.

On the weighted, stacked least-squares problem of the fit (``n = S·m`` rows, rank ``p``,
:mod:`.solve`) with weighted residuals ``e`` and ``σ̂² = eᵀe / (n − p)``:

leverage
    ``h_i``, the diagonal of the hat matrix ``H = U_r U_rᵀ``; per sample, the trace of its
    ``m × m`` block ``H_ss``.
Cook's distance
    per row ``D_i = e_i² h_i / (p σ̂² (1 − h_i)²)`` (as statsmodels' ``OLSInfluence``); per sample
    (the whole block deleted) ``D_s = e_sᵀ (I − H_ss)⁻¹ H_ss (I − H_ss)⁻¹ e_s / (p σ̂²)``, which
    equals ``(θ̂ − θ̂_{(s)})ᵀ A_wᵀA_w (θ̂ − θ̂_{(s)}) / (p σ̂²)`` with ``θ̂_{(s)}`` the fit without
    sample ``s``. Samples with ``D_s`` above the median of ``F(p, n − p)`` (Cook's rule: deleting
    them moves the estimate to the edge of its 50 % confidence region) are influential; the
    largest are named in any case.
noise that grows with the deflection
    the Breusch–Pagan test in Koenker's studentised form: regress the squared residual
    components on ``[1, ‖δp̂_s‖²]``, ``LM = n R²`` is χ²(1) when the noise is constant. With
    ``p < 0.05`` and a positive slope the weighted fit ``weights="deflection"`` (:mod:`.noise`)
    is offered (``weighted``).

Plots (:meth:`Diagnostics.plot`): residual components against the predicted deflection and
against each joint's load ``τ_i = J_iᵀ w`` (the torque its spring carries).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from ..frames import LOCAL_WORLD_ALIGNED
from ..robot import Robot
from ..state import KinematicState
from .measurements import as_measurements
from .noise import predicted_norm, variance_model
from .observation import observation_matrix
from .result import IdentificationResult
from .solve import decompose

__all__ = ["Diagnostics", "residual_diagnostics", "breusch_pagan", "block_influence",
           "SIGNIFICANCE"]

#: Level of the Breusch–Pagan test below which the weighted fit is offered.
SIGNIFICANCE = 0.05


def breusch_pagan(residuals: np.ndarray, regressor: np.ndarray) -> tuple[float, float, float]:
    """Koenker's studentised Breusch–Pagan test of ``residuals`` (n,) against one regressor
    (n,): ``(LM, p-value, slope)`` of the regression of ``e²`` on ``[1, x]``."""
    from scipy import stats

    e2 = np.asarray(residuals, dtype=float) ** 2
    X = np.column_stack([np.ones_like(e2), np.asarray(regressor, dtype=float)])
    coef, *_ = np.linalg.lstsq(X, e2, rcond=None)
    fitted = X @ coef
    tss = float(np.sum((e2 - e2.mean()) ** 2))
    r2 = 1.0 - float(np.sum((e2 - fitted) ** 2)) / tss if tss > 0 else 0.0
    lm = len(e2) * r2
    return lm, float(stats.chi2.sf(lm, 1)), float(coef[1])


def block_influence(U_r: np.ndarray, e: np.ndarray, m: int, p: int, sigma2: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample leverage ``tr H_ss`` and Cook's distance ``D_s`` (module docstring) from the
    orthonormal basis ``U_r`` (n, r) of the weighted design and weighted residuals ``e`` (n,)."""
    n = len(e)
    S = n // m
    Ub = U_r.reshape(S, m, -1)
    H = np.einsum("smr,snr->smn", Ub, Ub)  # (S, m, m) diagonal blocks of the hat matrix
    eb = e.reshape(S, m)
    lev = np.trace(H, axis1=1, axis2=2)
    cooks = np.full(S, np.inf)
    I = np.eye(m)
    for s in range(S):
        M = I - H[s]
        if np.linalg.cond(M) > 1e12:  # deleting it changes the rank
            continue
        u = np.linalg.solve(M, eb[s])
        cooks[s] = float(u @ H[s] @ u) / (p * sigma2)
    return lev, cooks


@dataclass(frozen=True)
class Diagnostics:
    """Residuals, influence and a noise test of one identification (module docstring).

    Attributes
    ----------
    result : IdentificationResult
        The fit diagnosed.
    labels : tuple of str
    predicted : ndarray (S, m)
        Predicted components [m] (and [rad]).
    residuals : ndarray (S, m)
        Measured minus predicted [m, rad].
    predicted_norm : ndarray (S,)
        ``‖δp̂_s‖`` [m].
    joint_load : ndarray (S, nv)
        ``τ = Jᵀ w`` per joint [N·m or N].
    leverage, cooks_distance : ndarray (S·m,)
        Per row of the stacked weighted design (sample-major, components inner).
    sample_leverage, sample_cooks_distance : ndarray (S,)
        Per sample (its block deleted); ``inf`` where deleting it changes the rank.
    cooks_threshold : float
        Median of ``F(p, n − p)``.
    influential : tuple of str
        Labels of the samples above the threshold, largest first.
    most_influential : tuple of str
        The three largest, whatever their size.
    bp_statistic, bp_pvalue, bp_slope : float
        Breusch–Pagan LM, its p-value, and the slope of ``e²`` on ``‖δp̂‖²``.
    noise_grows : bool
        ``bp_pvalue < 0.05`` and a positive slope.
    noise_model : tuple of float
        ``(a [m²], b [-])`` of :mod:`.noise` fitted to these residuals.
    weighted : IdentificationResult or None
        The ``weights="deflection"`` refit, when the noise grows.
    """

    result: IdentificationResult
    labels: tuple[str, ...]
    predicted: np.ndarray
    residuals: np.ndarray
    predicted_norm: np.ndarray
    joint_load: np.ndarray
    leverage: np.ndarray
    cooks_distance: np.ndarray
    sample_leverage: np.ndarray
    sample_cooks_distance: np.ndarray
    cooks_threshold: float
    influential: tuple[str, ...]
    most_influential: tuple[str, ...]
    bp_statistic: float
    bp_pvalue: float
    bp_slope: float
    noise_grows: bool
    noise_model: tuple[float, float]
    weighted: IdentificationResult | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for key in ("predicted", "residuals", "predicted_norm", "joint_load", "leverage",
                    "cooks_distance", "sample_leverage", "sample_cooks_distance"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))

    def table(self) -> str:
        """A readable report with units."""
        order = np.argsort(-self.sample_cooks_distance)[:3]
        lines = [
            f"residual diagnostics of {self.result.robot} ({len(self.labels)} samples)",
            "most influential samples (Cook's distance of the whole sample, leverage): "
            + ", ".join(f"{self.labels[i]} (D = {self.sample_cooks_distance[i]:.3g}, "
                        f"h = {self.sample_leverage[i]:.3g})" for i in order),
            (f"influential (D > {self.cooks_threshold:.3g}, the median of F): "
             + ", ".join(self.influential)) if self.influential else
            f"no sample has D > {self.cooks_threshold:.3g} (the median of F)",
            f"noise against the deflection (Breusch–Pagan, Koenker): LM = "
            f"{self.bp_statistic:.3g}, p = {self.bp_pvalue:.3g}: "
            + ("the noise grows with the deflection" if self.noise_grows else
               "no evidence that the noise grows with the deflection"),
        ]
        if self.weighted is not None:
            a, b = self.noise_model
            lines.append(
                f"offered: the weighted fit weights='deflection' (stiffkit identify --weighted), "
                f"noise variance {a:.3g} m² + {b:.3g}·|δp|²; its stiffness: "
                + ", ".join(f"{n} {k:.4g}" for n, k in zip(self.weighted.joint_names,
                                                          self.weighted.stiffness, strict=True)))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (per-sample arrays in CSV row order)."""
        inf = np.isinf(self.sample_cooks_distance)
        return {
            "sample_leverage": self.sample_leverage.tolist(),
            "sample_cooks_distance": np.where(inf, None, self.sample_cooks_distance).tolist(),
            "cooks_threshold": self.cooks_threshold,
            "influential": list(self.influential),
            "most_influential": list(self.most_influential),
            "breusch_pagan": {"statistic": self.bp_statistic, "pvalue": self.bp_pvalue,
                              "slope": self.bp_slope},
            "noise_grows": self.noise_grows,
            "noise_model": {"a": self.noise_model[0], "b": self.noise_model[1],
                            "units": {"a": "m²", "b": "-"}},
            "weighted_stiffness": None if self.weighted is None else dict(
                self.weighted.joint_stiffness),
        }

    def plot(self, path: str | Path | None = None, *, joint_units: tuple[str, ...] = ()):
        """Residual components [mm] against the predicted deflection [mm] and against each
        joint's load ``τ_i`` [kN·m or kN]; returns the figure (saved to ``path`` if given)."""
        from .._optional import require

        plt = require("matplotlib.pyplot", needed_for="residual plots (pip install stiffkit[plot])")
        nv = self.joint_load.shape[1]
        cols = min(4, nv + 1)
        rows = -(-(nv + 1) // cols)
        fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.8 * rows), squeeze=False)
        r = self.residuals[:, :3] * 1e3
        comp = ("dx", "dy", "dz")
        xs = [(self.predicted_norm * 1e3, "predicted |δp| [mm]")]
        units = joint_units or self.result.stiffness_units or ("N·m/rad",) * nv
        for i, name in enumerate(self.result.joint_names):
            unit = "kN" if units[i] == "N/m" else "kN·m"
            xs.append((self.joint_load[:, i] / 1e3, f"load τ of {name} [{unit}]"))
        for k, ax in enumerate(axes.flat):
            if k >= len(xs):
                ax.axis("off")
                continue
            x, label = xs[k]
            for c in range(3):
                ax.plot(x, r[:, c], "o", ms=3, label=comp[c])
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.set_xlabel(label)
            ax.set_ylabel("residual [mm]")
        axes.flat[0].legend(fontsize=7)
        axes.flat[0].set_title(f"BP p = {self.bp_pvalue:.2g}", fontsize=9)
        fig.suptitle(f"residuals of the {self.result.robot} identification (world axes)")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def residual_diagnostics(
    robot: Robot, measurements, *, frame: str | None = None, components: str = "translation",
    weights=None, links: bool = False, confidence: float = 0.95,
) -> Diagnostics:
    """Fit as :func:`~stiffkit.identification.identify_joint_stiffness` (same arguments, no
    robust mode) and diagnose the residuals (module docstring)."""
    from scipy import stats

    from .fit import _sqrt_weights, deflection_weights, identify_joint_stiffness

    measurements = as_measurements(measurements, robot)
    frame = robot.tip_frame if frame is None else frame
    result = identify_joint_stiffness(robot, measurements, frame=frame, components=components,
                                      weights=weights, links=links, confidence=confidence)
    obs = observation_matrix(robot, measurements, frame=frame, components=components,
                             links=links)
    A, y = obs.matrix, obs.observed
    S, m, _ = A.shape
    if isinstance(weights, str) and weights == "deflection":
        w = deflection_weights(robot, measurements, frame=frame, components=components,
                               links=links, confidence=confidence)[0]
        sw = np.repeat(np.sqrt(w)[:, None], m, axis=1)
    else:
        sw = _sqrt_weights(weights, S, m)
    d = decompose(A, sw)
    coef, rss = d.solve(y)
    p, n = d.rank, d.n_rows
    if n - p < 1:
        raise InputError("no residual degrees of freedom: diagnostics need more samples")
    sigma2 = float(rss) / (n - p)
    e = ((y - np.einsum("smp,p->sm", A, coef)) * sw).reshape(-1)
    h = d.hat_diagonal
    with np.errstate(divide="ignore", invalid="ignore"):
        cooks = e**2 * h / (p * sigma2 * (1.0 - h) ** 2)
    lev_s, cooks_s = block_influence(d.U[:, :p], e, m, p, sigma2)
    threshold = float(stats.f.ppf(0.5, p, n - p))
    order = np.argsort(-cooks_s)
    labels = measurements.labels
    residuals = y - np.einsum("smp,p->sm", A, coef)
    norm = predicted_norm(residuals, y)
    live = (sw > 0).reshape(-1)
    bp = breusch_pagan(e[live], np.repeat(norm**2, m)[live])
    grows = bp[1] < SIGNIFICANCE and bp[2] > 0
    model = variance_model(residuals, norm, h.reshape(S, m))
    weighted = None
    if grows and components == "translation" and weights is None:
        weighted = identify_joint_stiffness(robot, measurements, frame=frame,
                                            components=components, weights="deflection",
                                            links=links, confidence=confidence)
    tau = np.array([KinematicState(robot, q).frame_jacobian(frame, LOCAL_WORLD_ALIGNED).T @ w
                    for q, w in zip(measurements.q, measurements.wrench, strict=True)])
    return Diagnostics(
        result, labels, y - residuals, residuals, norm, tau, h, cooks, lev_s, cooks_s,
        threshold, tuple(labels[i] for i in order if cooks_s[i] > threshold),
        tuple(labels[i] for i in order[:3]), bp[0], bp[1], bp[2], bool(grows), model,
        weighted)
