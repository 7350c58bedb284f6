"""Results with their uncertainty: a compliance and a deflection with covariances and intervals."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._arrays import readonly as _readonly
from ..errors import InputError
from ..results import CartesianStiffness, Deflection
from .intervals import check_level, interval
from .propagation import Propagation

__all__ = ["UncertaintyOptions", "UncertainStiffness", "UncertainDeflection", "as_options",
           "PROPAGATION_CHOICES"]

PROPAGATION_CHOICES = ("auto", "delta", "monte carlo")


@dataclass(frozen=True)
class UncertaintyOptions:
    """How ``uncertainty=`` of :func:`stiffkit.deflection` and
    :func:`stiffkit.cartesian_stiffness` propagates (``uncertainty=True`` takes the defaults).

    Attributes
    ----------
    confidence : float
        Level of the two-sided intervals, in (0, 1).
    method : {"auto", "delta", "monte carlo"}
        ``auto``: the delta method where the output is linear in the compliances (methods
        ``joints``, ``vjm``, ``components``; exact there), Monte Carlo otherwise (method ``msa``,
        loaded mode) with the delta method as its check.
    samples : int
        Monte Carlo draws.
    seed : int or None
        Seed of the draws (``numpy.random.default_rng``).
    """

    confidence: float = 0.95
    method: str = "auto"
    samples: int = 1000
    seed: int | None = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "confidence", check_level(self.confidence))
        if self.method not in PROPAGATION_CHOICES:
            raise InputError(f"uncertainty method must be one of "
                             f"{', '.join(map(repr, PROPAGATION_CHOICES))}, got {self.method!r}")
        s = self.samples
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 2:
            raise InputError(f"samples must be an integer >= 2 (Monte Carlo draws), got {s!r}")


def as_options(value) -> UncertaintyOptions:
    """``True``, a dict of :class:`UncertaintyOptions` fields, or the options themselves."""
    if value is True:
        return UncertaintyOptions()
    if isinstance(value, UncertaintyOptions):
        return value
    if isinstance(value, dict):
        try:
            return UncertaintyOptions(**value)
        except TypeError:
            raise InputError(f"uncertainty options are confidence, method, samples, seed; got "
                             f"{sorted(value)}") from None
    raise InputError(f"uncertainty must be True, False, a dict or UncertaintyOptions, got "
                     f"{value!r}")


def _with_fields(base, cls, **extra):
    """An instance of ``cls`` (a subclass of ``type(base)``) with ``base``'s fields."""
    names = [f for f in base.__dataclass_fields__ if base.__dataclass_fields__[f].init]
    return cls(**{n: getattr(base, n) for n in names}, **extra)


@dataclass(frozen=True)
class UncertainStiffness(CartesianStiffness):
    """A :class:`~stiffkit.CartesianStiffness` with the covariance of its compliance entries.

    Attributes (beyond the compliance's)
    ------------------------------------
    compliance_covariance : ndarray (6, 6, 6, 6)
        ``Cov(C_ij, C_kl)`` [products of the entries' units, e.g. (m/N)²].
    confidence : float
        Level of :attr:`compliance_interval`.
    dof : int or None
        Degrees of freedom of the t quantile (None: normal).
    propagation : Propagation
        How (delta method or Monte Carlo, draws, seed; the delta check of a Monte Carlo run).
    parameters : tuple of str
        The uncertain compliance parameters.
    """

    compliance_covariance: np.ndarray = field(default=None, repr=False)
    confidence: float = 0.95
    dof: int | None = None
    propagation: Propagation | None = field(default=None, repr=False)
    parameters: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        cov = _readonly(self.compliance_covariance)
        if cov.shape != (6, 6, 6, 6):
            raise ValueError(f"compliance_covariance must be (6, 6, 6, 6), got {cov.shape}")
        object.__setattr__(self, "compliance_covariance", cov)

    @property
    def compliance_std(self) -> np.ndarray:
        """Standard deviation of every compliance entry (6, 6)."""
        d = np.einsum("ijij->ij", self.compliance_covariance)
        return np.sqrt(np.clip(d, 0.0, None))

    @property
    def compliance_interval(self) -> np.ndarray:
        """``confidence`` interval of every entry (6, 6, 2) [entry units]."""
        return interval(self.compliance, self.compliance_std, self.confidence, self.dof)

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        out["uncertainty"] = {
            "compliance_std": self.compliance_std.tolist(),
            "confidence": self.confidence,
            "compliance_interval": self.compliance_interval.tolist(),
            "propagation": self.propagation.describe() if self.propagation else None,
            "parameters": list(self.parameters),
        }
        return out


@dataclass(frozen=True)
class UncertainDeflection(Deflection):
    r"""A :class:`~stiffkit.Deflection` with the covariance of the displacement and intervals.

    Attributes (beyond the deflection's)
    ------------------------------------
    displacement_covariance : ndarray (6, 6)
        ``Cov(δx)`` [m², m·rad; rad²] in ``reference_frame``.
    noise_variance : ndarray (6,)
        Variance of one measured component [m², rad²] that the identification estimated
        (``noise_std² + (noise_relative |δp|)²``); NaN where the spec gives none (then
        :attr:`prediction_interval` is NaN there).
    confidence : float
        Level of the intervals, in (0, 1).
    dof : int or None
        Degrees of freedom of the t quantile (None: normal).
    propagation : Propagation
        How the covariance was obtained (delta method, exact where linear, or Monte Carlo with
        its draws, seed and the delta-method check).
    parameters : tuple of str
        The uncertain compliance parameters.
    """

    displacement_covariance: np.ndarray = field(default=None, repr=False)
    noise_variance: np.ndarray = field(default=None, repr=False)
    confidence: float = 0.95
    dof: int | None = None
    propagation: Propagation | None = field(default=None, repr=False)
    parameters: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        cov = _readonly(self.displacement_covariance)
        if cov.shape != (6, 6):
            raise ValueError(f"displacement_covariance must be 6x6, got {cov.shape}")
        object.__setattr__(self, "displacement_covariance", cov)
        object.__setattr__(self, "noise_variance", _readonly(self.noise_variance))

    @property
    def displacement_std(self) -> np.ndarray:
        """Standard deviation of each component (6,) [m, rad]."""
        return np.sqrt(np.clip(np.diag(self.displacement_covariance), 0.0, None))

    @property
    def compliance_covariance(self) -> np.ndarray | None:
        """``Cov(C_ij, C_kl)`` (6, 6, 6, 6) of the compliance used (None if not computed)."""
        return getattr(self.result, "compliance_covariance", None)

    @property
    def confidence_interval(self) -> np.ndarray:
        """Interval (6, 2) [m, rad] that holds the true displacement with probability
        ``confidence`` (the compliances' uncertainty)."""
        return interval(self.displacement, self.displacement_std, self.confidence, self.dof)

    @property
    def prediction_std(self) -> np.ndarray:
        """Standard deviation of a new *measurement* of each component (6,) [m, rad]: the
        model's variance plus the measurement noise."""
        return np.sqrt(np.diag(self.displacement_covariance) + self.noise_variance)

    @property
    def prediction_interval(self) -> np.ndarray:
        """Interval (6, 2) [m, rad] that holds a new measurement with probability
        ``confidence`` (NaN for components whose noise the spec does not give)."""
        return interval(self.displacement, self.prediction_std, self.confidence, self.dof)

    def summary(self) -> str:
        """The translation with its intervals, in mm, and how they were obtained."""
        ci, pi = self.confidence_interval * 1e3, self.prediction_interval * 1e3
        pct = f"{100 * self.confidence:g} %"
        lines = [f"deflection of {self.frame!r} ({self.reference_frame}) with its {pct} "
                 f"intervals [mm] ({self.propagation.describe()}):"]
        for k, lab in enumerate("xyz"):
            v = self.displacement[k] * 1e3
            lines.append(f"  {lab}: {v:.4g} ± {(ci[k, 1] - ci[k, 0]) / 2:.2g} (confidence)"
                         + ("" if np.isnan(pi[k, 0]) else
                            f", ± {(pi[k, 1] - pi[k, 0]) / 2:.2g} (prediction)"))
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        nan = np.isnan(self.prediction_interval)
        out["uncertainty"] = {
            "displacement_covariance": self.displacement_covariance.tolist(),
            "displacement_std": self.displacement_std.tolist(),
            "confidence": self.confidence,
            "confidence_interval": self.confidence_interval.tolist(),
            "prediction_interval": np.where(nan, None, self.prediction_interval).tolist(),
            "propagation": self.propagation.describe() if self.propagation else None,
            "samples": self.propagation.samples if self.propagation else None,
            "seed": self.propagation.seed if self.propagation else None,
            "parameters": list(self.parameters),
            "units": {"displacement_covariance": "m², m·rad, rad²",
                      "intervals": "m (x, y, z), rad (rx, ry, rz)"},
        }
        return out
