r"""A measurement-noise model whose variance grows with the deflection, for weighted fits.

The residual components of a fit are modelled as independent with variance

.. math:: \operatorname{Var} r_{sk} = a + b\,d_s^2, \qquad d_s = \|\widehat{\delta p}_s\|

(``d_s`` the predicted translation of sample ``s`` [m]): ``a`` [m²] a noise floor (the
instrument), ``b`` [-] a part proportional to the deflection (a relative error of the load or of
the measured displacement). The squared residuals, divided by ``1 − h`` (their leverage: a
least-squares residual has variance ``σ²(1 − h)``), are regressed on ``[1, d²]`` (the
regression the Breusch–Pagan test uses, :mod:`.diagnostics`) by iteratively reweighted least
squares with weights ``1 / (a + b d²)²`` (a squared Gaussian residual has variance ``2 v²``),
``a`` kept at least 1e-6 of the mean squared residual and ``b ≥ 0``. The weights of the weighted
fit are ``1 / (a + b d_s²)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["variance_model", "predicted_norm"]


def predicted_norm(residuals: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """``‖δp̂_s‖`` (S,) [m]: the predicted translations are ``observed − residuals``."""
    return np.linalg.norm((observed - residuals)[:, :3], axis=1)


def _constrained(X: np.ndarray, t: np.ndarray, wt: np.ndarray, floor: float):
    (a, b), *_ = np.linalg.lstsq(X * wt[:, None], t * wt, rcond=None)
    if b < 0:
        return max(float(np.sum(wt**2 * t) / np.sum(wt**2)), floor), 0.0
    if a < floor:
        d2, w2 = X[:, 1], wt**2
        b = max(float(np.sum(w2 * d2 * (t - floor)) / np.sum(w2 * d2**2)), 0.0)
        return floor, b
    return float(a), float(b)


#: Reweighting passes of :func:`variance_model`.
PASSES = 8


def variance_model(residuals: np.ndarray, norm: np.ndarray, leverage=None
                   ) -> tuple[float, float]:
    """``(a, b)`` [m², -] of the module docstring from residuals (S, m) [m], predicted norms
    (S,) [m] and the rows' leverages (S, m) (default 0)."""
    h = np.zeros_like(residuals) if leverage is None else np.asarray(leverage, dtype=float)
    t = (residuals**2 / np.clip(1.0 - h, 1e-12, None)).reshape(-1)
    d2 = np.repeat(norm**2, residuals.shape[1])
    X = np.column_stack([np.ones_like(d2), d2])
    floor = 1e-6 * float(np.mean(t)) + 1e-300
    a, b = _constrained(X, t, np.ones_like(t), floor)
    for _ in range(PASSES):
        a, b = _constrained(X, t, 1.0 / (a + b * d2), floor)
    return a, b
