r"""Two-sided intervals from a value and a standard deviation, with the level stated.

For a least-squares fit with ``dof`` residual degrees of freedom and Gaussian noise, a linear
prediction :math:`a^T\hat\theta` satisfies
:math:`(a^T\hat\theta - a^T\theta)/\sqrt{a^T\hat\Sigma a} \sim t_{dof}` (confidence interval
for the true value) and, for a new measurement :math:`y = a^T\theta + \varepsilon`,
:math:`(y - a^T\hat\theta)/\sqrt{a^T\hat\Sigma a + \hat\sigma^2} \sim t_{dof}` (prediction
interval), so ``value ± t_{dof}(1/2 + level/2) · std`` covers with probability ``level``
exactly. Without ``dof`` (a hand-written standard deviation) the normal quantile is used.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["check_level", "quantile", "interval"]


def check_level(level) -> float:
    """``level`` as a float in (0, 1); :class:`InputError` otherwise."""
    if isinstance(level, bool) or not isinstance(level, (int, float, np.floating)) or not (
            0.0 < float(level) < 1.0):
        raise InputError(f"confidence level must be a number in (0, 1) (e.g. 0.95), got "
                         f"{level!r}")
    return float(level)


def quantile(level: float, dof: int | None = None) -> float:
    """The two-sided factor: Student t with ``dof`` degrees of freedom, or normal (None)."""
    from scipy import stats  # lazy: scipy.stats takes half a second to import

    level = check_level(level)
    p = 0.5 + level / 2.0
    if dof is None:
        return float(stats.norm.ppf(p))
    if dof < 1:
        raise InputError(f"degrees of freedom must be >= 1 for a t interval, got {dof}")
    return float(stats.t.ppf(p, dof))


def interval(value, std, level: float, dof: int | None = None) -> np.ndarray:
    """``[value − q·std, value + q·std]`` (..., 2) with ``q`` = :func:`quantile`."""
    q = quantile(level, dof)
    value = np.asarray(value, dtype=float)
    half = q * np.asarray(std, dtype=float)
    return np.stack([value - half, value + half], axis=-1)
