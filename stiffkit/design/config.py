"""Design problems stated in a TOML file (``stiffkit optimize CONFIG.toml``).

A file names the system (``[robot]`` or ``[mechanism]``), the design variables bound to
*targets* in it (:mod:`stiffkit.design.quantities`), the objectives and constraints as
stiffkit quantities, and the optimiser; ``[surface]`` makes the optimiser work on response
surfaces fitted to a designed set of samples instead of on the model itself::

    [robot]
    urdf = "planar_2r"                       # bundled/example-robot-data name or a path
    # spec = "arm.stiffness.toml"            # default: the robot's own spec
    [robot.set]                              # fixed changes to the spec before optimising
    "links.link1.section" = { shape = "tube", outer_diameter = 0.03, wall = 0.002 }

    [load]
    payload = 2.0                            # kg at the tip frame ...
    gravity = [0.0, -9.81, 0.0]              # ... weighing along this [m/s², world axes]
    # wrench = [0, -19.6, 0, 0, 0, 0]        # or a wrench [N, N·m], world-aligned

    [workspace]
    samples = 24                             # uniform configurations within the joint limits
    seed = 0
    method = "vjm"                           # or "joints"

    [[variables]]
    name = "D1"
    target = "links.link1.section.outer_diameter"    # or a list of targets sharing the value
    low = 0.010                                      # m
    high = 0.030
    [[variables]]
    name = "t1"
    target = "links.link1.section.wall"
    values = [0.001, 0.0015, 0.002, 0.003]           # a catalogue

    [[objectives]]
    quantity = "mass"                        # sense = "min" (default) or "max"
    [[constraints]]
    quantity = "deflection_max"
    max = 1.0e-3                             # quantity <= max (or min = ...: quantity >= min)

    [optimizer]
    algorithm = "ga"                         # or "nsga2" (several objectives)
    pop_size = 40
    generations = 60
    seed = 1

    # [surface]                              # optimise on fitted response surfaces
    # design = "lhs"                         # Latin hypercube, or "factorial"
    # samples = 40                           # lhs runs (factorial: levels per variable)
    # degree = 2
    # log = true                             # fit log(quantity) (positive quantities)

Relative paths are read from the config file's folder. Every mistake raises
:class:`DesignConfigError` naming the entry and the valid choices.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .config_parse import parse_config
from .config_records import (
    ConstraintConfig,
    DesignConfigError,
    ObjectiveConfig,
    OptimizerConfig,
    SurfaceConfig,
    VariableConfig,
)
from .problem import DesignProblem
from .quantities import RobotSystem, SliderCrankSystem

__all__ = [
    "DesignConfigError",
    "DesignConfig",
    "VariableConfig",
    "ObjectiveConfig",
    "ConstraintConfig",
    "OptimizerConfig",
    "SurfaceConfig",
    "load_design",
]


@dataclass(frozen=True, eq=False)
class DesignConfig:
    """A parsed design config (see the module docstring for the format).

    Attributes
    ----------
    system : RobotSystem or SliderCrankSystem
        What the variables change and what computes the quantities.
    variables, objectives, constraints : tuples of the records above
    optimizer : OptimizerConfig
    surface : SurfaceConfig or None
        ``None``: every quantity is evaluated directly.
    title, source : str or None
        The file's ``title`` and path.
    """

    system: RobotSystem | SliderCrankSystem
    variables: tuple[VariableConfig, ...]
    objectives: tuple[ObjectiveConfig, ...]
    constraints: tuple[ConstraintConfig, ...]
    optimizer: OptimizerConfig
    surface: SurfaceConfig | None = None
    title: str | None = None
    source: str | None = None

    @classmethod
    def from_toml(cls, text: str, *, base_dir: str | Path = ".", source: str | None = None):
        """Parse TOML text; relative paths are taken from ``base_dir``."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise DesignConfigError(f"{source or 'config'}: not valid TOML ({exc})") from None
        return cls.from_dict(data, base_dir=base_dir, source=source)

    @classmethod
    def from_dict(cls, data: Mapping, *, base_dir: str | Path = ".", source: str | None = None):
        """Build from a parsed TOML document."""
        return parse_config(cls, data, Path(base_dir), source)

    # ---------------------------------------------------------------- designs
    @property
    def quantities(self) -> tuple[str, ...]:
        """The quantities the objectives and constraints use, in order, without repeats."""
        names = [o.quantity for o in self.objectives] + [c.quantity for c in self.constraints]
        return tuple(dict.fromkeys(names))

    def assignments(self, x: Mapping[str, Any]) -> dict[str, Any]:
        """``{target path: value}`` of the design ``x = {variable name: value}``."""
        missing = [v.name for v in self.variables if v.name not in x]
        if missing:
            raise DesignConfigError(f"design misses variable(s) {missing}")
        return {t: _plain(x[v.name]) for v in self.variables for t in v.targets}

    def evaluate(self, x: Mapping[str, Any], quantities=None) -> dict[str, float]:
        """Quantities (default: those of the objectives and constraints) of design ``x``,
        evaluated directly on the model."""
        names = self.quantities if quantities is None else tuple(quantities)
        return self.system.evaluate(self.assignments(x), names)

    def problem(self, surfaces: Mapping[str, Any] | None = None) -> DesignProblem:
        """The :class:`DesignProblem` (vectorized), on ``surfaces`` ``{quantity: fit}`` for the
        quantities they cover (see :func:`stiffkit.design.fit_surfaces`)."""
        ev = _Population(self, dict(surfaces or {}))
        objectives = [_objective(ev, o) for o in self.objectives]
        constraints = [_constraint(ev, c) for c in self.constraints]
        return DesignProblem(
            variables=tuple(v.variable() for v in self.variables),
            objectives=tuple(objectives),
            constraints=tuple(constraints),
            vectorized=True,
            objective_names=tuple(o.label for o in self.objectives),
        )


def load_design(path: str | Path) -> DesignConfig:
    """Read a design config from a TOML file (see the module docstring)."""
    p = Path(path)
    if not p.is_file():
        raise DesignConfigError(f"design config not found: {str(p)!r}")
    return DesignConfig.from_toml(p.read_text(encoding="utf-8"), base_dir=p.parent,
                                  source=str(p))


# ------------------------------------------------------------------------------ evaluation
def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


class _Population:
    """All quantities of a population, computed once per population (the problem's callables
    receive the same column dict in turn)."""

    def __init__(self, config: DesignConfig, surfaces: Mapping[str, Any]):
        self.config = config
        self.surfaces = surfaces
        self.direct = tuple(q for q in config.quantities if q not in surfaces)
        self._last: tuple[Any, dict[str, np.ndarray]] | None = None

    def __call__(self, cols: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self._last is not None and self._last[0] is cols:
            return self._last[1]
        names = [v.name for v in self.config.variables]
        pop = len(cols[names[0]])
        out = {q: np.empty(pop) for q in self.config.quantities}
        if self.surfaces:
            X = np.column_stack([np.asarray(cols[n], dtype=float) for n in names])
            for q, fit in self.surfaces.items():
                out[q] = fit(X)
        if self.direct:
            for i in range(pop):
                vals = self.config.evaluate({n: cols[n][i] for n in names}, self.direct)
                for q, v in vals.items():
                    out[q][i] = v
        self._last = (cols, out)
        return out


def _objective(ev: _Population, o: ObjectiveConfig):
    sign = -1.0 if o.sense == "max" else 1.0
    return lambda cols: sign * ev(cols)[o.quantity]


def _constraint(ev: _Population, c: ConstraintConfig):
    return lambda cols: c.g(ev(cols)[c.quantity])
