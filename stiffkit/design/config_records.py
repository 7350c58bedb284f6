"""Records of a parsed design config (:mod:`stiffkit.design.config`): variables,
objectives, constraints, optimiser and response-surface settings, and the config error."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import StiffkitError
from .problem import Continuous, Discrete
from .quantities import QUANTITIES

__all__ = [
    "DesignConfigError",
    "VariableConfig",
    "ObjectiveConfig",
    "ConstraintConfig",
    "OptimizerConfig",
    "SurfaceConfig",
]


class DesignConfigError(StiffkitError, ValueError):
    """A design config is malformed: a missing or unknown key, a bad value or bound, an
    unknown target or quantity. The message names the entry and lists the valid choices."""


@dataclass(frozen=True)
class VariableConfig:
    """A design variable: ``name``, the ``targets`` its value is written to, ``unit``, and
    either bounds ``low``/``high`` (continuous) or a catalogue ``values``."""

    name: str
    targets: tuple[str, ...]
    unit: str
    low: float | None = None
    high: float | None = None
    values: tuple | None = None

    def variable(self) -> Continuous | Discrete:
        """The :class:`Continuous` or :class:`Discrete` variable of the GA."""
        if self.values is not None:
            return Discrete(self.name, self.values)
        return Continuous(self.name, *self.bounds)

    @property
    def bounds(self) -> tuple[float, float]:
        """``(low, high)`` of a continuous variable."""
        if self.low is None or self.high is None:
            raise DesignConfigError(f"variable {self.name!r} is a catalogue, it has no bounds")
        return self.low, self.high


@dataclass(frozen=True)
class ObjectiveConfig:
    """Minimise (``sense="min"``) or maximise (``"max"``) a quantity."""

    quantity: str
    sense: str = "min"

    @property
    def label(self) -> str:
        """``"mass [kg]"``; a maximised quantity is negated for the GA: ``"-k_min [N/m]"``."""
        unit = QUANTITIES[self.quantity].unit
        return f"{'-' if self.sense == 'max' else ''}{self.quantity} [{unit}]"


@dataclass(frozen=True)
class ConstraintConfig:
    """``quantity <= limit`` (``kind="max"``) or ``quantity >= limit`` (``kind="min"``)."""

    quantity: str
    kind: str
    limit: float

    def g(self, value):
        """Normalised constraint value, ``<= 0`` when met: ``(q - limit) / |limit|``."""
        scale = abs(self.limit) if self.limit != 0 else 1.0
        return (value - self.limit) / scale if self.kind == "max" else (self.limit - value) / scale

    @property
    def text(self) -> str:
        return f"{'<=' if self.kind == 'max' else '>='} {self.limit:.6g}"


@dataclass(frozen=True)
class OptimizerConfig:
    """``algorithm`` (``ga``/``nsga2``), ``pop_size``, ``generations`` and ``seed``."""

    algorithm: str
    pop_size: int = 40
    generations: int = 50
    seed: int = 0


@dataclass(frozen=True)
class SurfaceConfig:
    """Response surfaces: a ``design`` of samples (``lhs`` with ``samples`` runs, or a full
    ``factorial`` with ``levels`` per continuous variable and every catalogue value), fitted
    with a polynomial of ``degree``, in ``log`` of the quantity if asked; ``quantities`` are
    those fitted (the others are evaluated directly)."""

    quantities: tuple[str, ...]
    design: str = "lhs"
    samples: int = 0
    levels: int = 3
    degree: int = 2
    log: bool = False
    seed: int = 0
