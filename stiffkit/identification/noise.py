r"""A measurement-noise model whose variance grows with the deflection, for weighted fits.

The residual components of a fit are modelled as independent with variance

.. math:: \operatorname{Var} r_{sk} = a + b\,d_s^2, \qquad d_s = \|\widehat{\delta p}_s\|

(``d_s`` the predicted translation of sample ``s`` [m]): ``a`` [m²] a noise floor (the
instrument), ``b`` [-] a part proportional to the deflection (a relative error of the load or of
the measured displacement). ``a`` and ``b`` are the least-squares fit of the squared residuals on
``[1, d²]`` (the regression the Breusch–Pagan test uses, :mod:`.diagnostics`), kept
non-negative; the weights of the weighted fit are ``1 / (a + b d_s²)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["variance_model", "predicted_norm"]


def predicted_norm(residuals: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """``‖δp̂_s‖`` (S,) [m]: the predicted translations are ``observed − residuals``."""
    return np.linalg.norm((observed - residuals)[:, :3], axis=1)


def variance_model(residuals: np.ndarray, norm: np.ndarray) -> tuple[float, float]:
    """``(a, b)`` [m², -] of the module docstring from residuals (S, m) [m] and predicted
    norms (S,) [m]; ``a`` is floored at 1e-6 of the mean squared residual (a positive weight)."""
    r2 = (residuals**2).reshape(-1)
    d2 = np.repeat(norm**2, residuals.shape[1])
    X = np.column_stack([np.ones_like(d2), d2])
    (a, b), *_ = np.linalg.lstsq(X, r2, rcond=None)
    floor = 1e-6 * float(np.mean(r2))
    if b < 0:  # no growth: a constant variance
        a, b = float(np.mean(r2)), 0.0
    return max(float(a), floor), max(float(b), 0.0)
