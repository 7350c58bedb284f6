"""Parsing of a design config's TOML tables into the records of
:mod:`stiffkit.design.config_records` (format: :mod:`stiffkit.design.config`). Every mistake
raises :class:`DesignConfigError` naming the entry and the valid choices; the corners of the
variable box are built before the optimiser starts, so that bad bounds fail early."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import StiffkitError
from .config_records import (
    ConstraintConfig,
    DesignConfigError,
    ObjectiveConfig,
    OptimizerConfig,
    SurfaceConfig,
    VariableConfig,
)
from .problem import Discrete
from .quantities import (
    QUANTITIES,
    RobotSystem,
    SliderCrankSystem,
    WorkspaceSample,
    apply_targets,
    workspace_configurations,
)

__all__ = ["parse_config"]

_TOP = ("title", "robot", "mechanism", "load", "workspace", "variables", "objectives",
        "constraints", "optimizer", "surface")


# ------------------------------------------------------------------------------ corners
def _check_corners(config_vars, system, where: str) -> None:
    """Build the design at every corner of the variable box (continuous bounds × catalogue
    values, at most 256 designs) and raise :class:`DesignConfigError` at the first one the
    model rejects, so that bad bounds fail before the optimiser starts."""
    levels = []
    for v in config_vars:
        levels.append((v.low, v.high) if v.values is None else v.values)
    if math.prod(len(lv) for lv in levels) > 256:
        levels = [lv if len(lv) == 2 else (lv[0], lv[-1]) for lv in levels]
    for combo in itertools.islice(itertools.product(*levels), 256):
        values = {t: c for v, c in zip(config_vars, combo, strict=True) for t in v.targets}
        try:
            if isinstance(system, RobotSystem):
                system.with_values(values)
            else:
                system.evaluate(values, ["B_max"])
        except StiffkitError as exc:
            corner = {v.name: c for v, c in zip(config_vars, combo, strict=True)}
            raise DesignConfigError(
                f"{where}: the design {corner} at a corner of the variable bounds is not a "
                f"valid model ({exc}); narrow the bounds"
            ) from None


def _build_robot_system(robot, *, set_values, configurations, wrench, frame, method):
    """The :class:`RobotSystem` of a robot with ``set_values`` applied to its spec."""
    if set_values:
        robot = apply_targets(robot, set_values)
    return RobotSystem(WorkspaceSample(robot, configurations, wrench, frame=frame, method=method))


def _sample_configurations(robot, *, n: int, seed: int, ranges=None, explicit=None
                           ) -> np.ndarray:
    """Explicit configurations followed by ``n`` seeded uniform ones."""
    parts = []
    if explicit is not None:
        parts.append(np.atleast_2d(np.asarray(explicit, dtype=float)))
    if n:
        parts.append(workspace_configurations(robot, n, seed=seed, ranges=ranges))
    return np.vstack(parts)


# ------------------------------------------------------------------------------ parsing
def _keys(table: Any, valid, where: str, required=()) -> Mapping:
    if not isinstance(table, Mapping):
        raise DesignConfigError(f"{where}: expected a table, got {table!r}")
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise DesignConfigError(f"{where}: unknown key(s) {unknown}; valid keys are {list(valid)}")
    missing = [k for k in required if k not in table]
    if missing:
        raise DesignConfigError(f"{where}: missing key(s) {missing}")
    return table


def _int(value: Any, where: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise DesignConfigError(f"{where}: expected an integer >= {low}, got {value!r}")
    return value


def _float(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DesignConfigError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _tables(data: Mapping, key: str, required: bool) -> list:
    items = data.get(key, [])
    if not isinstance(items, list) or not all(isinstance(t, Mapping) for t in items):
        raise DesignConfigError(f"{key}: expected an array of tables [[{key}]]")
    if required and not items:
        raise DesignConfigError(f"missing [[{key}]]: give at least one table [[{key}]]")
    return items


def parse_config(cls, data: Any, base: Path, source: str | None):
    """``cls(...)`` (a :class:`~stiffkit.design.config.DesignConfig`) from a parsed TOML
    document; relative paths are taken from ``base``."""
    _keys(data, _TOP, source or "config")
    if ("robot" in data) == ("mechanism" in data):
        raise DesignConfigError("give exactly one of [robot] (a URDF and its stiffness spec) or "
                                "[mechanism] (type = \"slider_crank\")")
    kind = "robot" if "robot" in data else "mechanism"
    objectives = tuple(_objective_config(t, i, kind)
                       for i, t in enumerate(_tables(data, "objectives", True)))
    constraints = tuple(c for i, t in enumerate(_tables(data, "constraints", False))
                        for c in _constraint_configs(t, i, kind))
    used = {o.quantity for o in objectives} | {c.quantity for c in constraints}
    system = _robot_system(data, base, used) if kind == "robot" else _mechanism_system(data)
    variables = _variable_configs(_tables(data, "variables", True), system)
    _check_corners(variables, system, "variables")
    optimizer = _optimizer_config(data.get("optimizer", {}), len(objectives))
    surface = None
    if "surface" in data:
        quantities = tuple(dict.fromkeys([o.quantity for o in objectives]
                                         + [c.quantity for c in constraints]))
        surface = _surface_config(data["surface"], quantities, variables)
    title = data.get("title")
    if title is not None and not isinstance(title, str):
        raise DesignConfigError(f"title: expected a string, got {title!r}")
    return cls(system, variables, objectives, constraints, optimizer, surface, title, source)


def _local(value: Any, base: Path, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise DesignConfigError(f"{where}: expected a name or a path, got {value!r}")
    p = base / value
    return str(p) if p.is_file() else value


def _robot_system(data: Mapping, base: Path, used: set[str]) -> RobotSystem:
    from ..robot import load_robot

    t = _keys(data["robot"], ("urdf", "spec", "frame", "set"), "robot", required=("urdf",))
    ws = _keys(data.get("workspace", {}), ("samples", "seed", "method", "ranges",
                                           "configurations"), "workspace")
    needs_load = used & {"deflection_max", "deflection_mean"}
    if needs_load and "load" not in data:
        raise DesignConfigError(f"{sorted(needs_load)} need a [load]: payload = <kg> (with "
                                "gravity = [gx, gy, gz] m/s²) or wrench = [fx, fy, fz, mx, my, mz]")
    wrench = _wrench(data.get("load", {"wrench": [0.0] * 6}))
    set_values = t.get("set", {})
    if not isinstance(set_values, Mapping):
        raise DesignConfigError("robot.set: expected a table of \"target\" = value")
    method = ws.get("method", "vjm")
    if method not in ("vjm", "joints"):
        raise DesignConfigError(f"workspace.method: expected 'vjm' or 'joints', got {method!r}")
    n = _int(ws.get("samples", 0 if "configurations" in ws else 20), "workspace.samples", 0)
    seed = _int(ws.get("seed", 0), "workspace.seed", 0)
    try:
        spec = _local(t["spec"], base, "robot.spec") if "spec" in t else None
        robot = load_robot(_local(t["urdf"], base, "robot.urdf"), spec=spec)
        Q = _sample_configurations(robot, n=n, seed=seed, ranges=ws.get("ranges"),
                                   explicit=ws.get("configurations"))
        return _build_robot_system(robot, set_values=dict(set_values), configurations=Q,
                                  wrench=wrench, frame=t.get("frame"), method=method)
    except DesignConfigError:
        raise
    except StiffkitError as exc:
        raise DesignConfigError(f"[robot]/[workspace]: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise DesignConfigError(f"[robot]/[workspace]: {exc}") from None


def _wrench(load: Any) -> np.ndarray:
    t = _keys(load, ("payload", "gravity", "wrench"), "load")
    if ("wrench" in t) == ("payload" in t):
        raise DesignConfigError("load: give payload = <kg> (optionally gravity = [gx, gy, gz] "
                                "m/s²) or wrench = [fx, fy, fz, mx, my, mz] [N, N·m], not both")
    if "wrench" in t:
        w = t["wrench"]
        if not isinstance(w, list) or len(w) != 6:
            raise DesignConfigError(f"load.wrench: expected 6 numbers [N, N·m], got {w!r}")
        return np.array([_float(v, "load.wrench") for v in w])
    m = _float(t["payload"], "load.payload")
    if m < 0:
        raise DesignConfigError(f"load.payload: expected a mass >= 0 kg, got {m!r}")
    g = t.get("gravity", [0.0, 0.0, -9.81])
    if not isinstance(g, list) or len(g) != 3:
        raise DesignConfigError(f"load.gravity: expected [gx, gy, gz] in m/s², got {g!r}")
    return np.concatenate([m * np.array([_float(v, "load.gravity") for v in g]), np.zeros(3)])


def _mechanism_system(data: Mapping) -> SliderCrankSystem:
    from .quantities import SLIDER_CRANK_PARAMETERS

    for key in ("load", "workspace"):
        if key in data:
            raise DesignConfigError(f"[{key}] belongs to a [robot] design, not a [mechanism]")
    t = dict(_keys(data["mechanism"], ("type", "steps", *SLIDER_CRANK_PARAMETERS), "mechanism",
                   required=("type",)))
    if t.pop("type") != "slider_crank":
        raise DesignConfigError("mechanism.type: unknown type; valid types: slider_crank")
    steps = t.pop("steps", 360)
    try:
        system = SliderCrankSystem(t, steps=steps)
        system.evaluate({}, ["B_max"])
    except StiffkitError as exc:
        raise DesignConfigError(f"[mechanism]: {exc}") from None
    return system


_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


def _variable_configs(items: list, system) -> tuple[VariableConfig, ...]:
    out: list[VariableConfig] = []
    units = system.targets()
    for i, t in enumerate(items):
        w = f"variables[{i}]"
        _keys(t, ("name", "target", "low", "high", "values"), w, required=("name", "target"))
        name = t["name"]
        if not (isinstance(name, str) and name and set(name) <= _NAME_CHARS
                and not name[0].isdigit()):
            raise DesignConfigError(f"{w}.name: {name!r} is not an identifier (letters, digits, _)")
        if any(v.name == name for v in out):
            raise DesignConfigError(f"{w}.name: variable {name!r} is defined twice")
        targets = [t["target"]] if isinstance(t["target"], str) else t["target"]
        if not isinstance(targets, list) or not targets or not all(
                isinstance(p, str) for p in targets):
            raise DesignConfigError(f"{w}.target: expected a target path or a list of them")
        try:
            system.check_targets(targets)
        except StiffkitError as exc:
            raise DesignConfigError(f"{w}.target: {exc}") from None
        unit = {units[p] for p in targets}
        if len(unit) > 1:
            raise DesignConfigError(f"{w}.target: the targets have different units {sorted(unit)}")
        has_bounds = "low" in t or "high" in t
        if has_bounds == ("values" in t):
            raise DesignConfigError(f"{w} ({name}): give low and high (continuous) or values "
                                    "(a catalogue), not both")
        cfg = VariableConfig(name, tuple(targets), unit.pop(), values=None)
        if has_bounds:
            if "low" not in t or "high" not in t:
                raise DesignConfigError(f"{w} ({name}): give both low and high")
            low, high = _float(t["low"], f"{w}.low"), _float(t["high"], f"{w}.high")
            if not low < high:
                raise DesignConfigError(f"{w} ({name}): need low < high, got low={low}, "
                                        f"high={high}")
            cfg = VariableConfig(name, tuple(targets), cfg.unit, low, high)
        else:
            values = t["values"]
            if not isinstance(values, list) or not values:
                raise DesignConfigError(f"{w}.values: expected a non-empty list of allowed values")
            try:
                Discrete(name, tuple(values))
            except StiffkitError as exc:
                raise DesignConfigError(f"{w}.values: {exc}") from None
            cfg = VariableConfig(name, tuple(targets), cfg.unit, values=tuple(values))
        out.append(cfg)
    return tuple(out)


def _quantity(value: Any, where: str, kind: str) -> str:
    valid = [q for q, info in QUANTITIES.items() if info.system == kind]
    if value not in valid:
        raise DesignConfigError(f"{where}: unknown quantity {value!r} for a [{kind}]; valid "
                                f"quantities: {', '.join(valid)}")
    return value


def _objective_config(t: Mapping, i: int, kind: str) -> ObjectiveConfig:
    w = f"objectives[{i}]"
    _keys(t, ("quantity", "sense"), w, required=("quantity",))
    sense = t.get("sense", "min")
    if sense not in ("min", "max"):
        raise DesignConfigError(f"{w}.sense: expected 'min' or 'max', got {sense!r}")
    return ObjectiveConfig(_quantity(t["quantity"], f"{w}.quantity", kind), sense)


def _constraint_configs(t: Mapping, i: int, kind: str) -> list[ConstraintConfig]:
    w = f"constraints[{i}]"
    _keys(t, ("quantity", "max", "min"), w, required=("quantity",))
    q = _quantity(t["quantity"], f"{w}.quantity", kind)
    out = [ConstraintConfig(q, k, _float(t[k], f"{w}.{k}")) for k in ("max", "min") if k in t]
    if not out:
        raise DesignConfigError(f"{w} ({q}): give max = <limit> (quantity <= limit) or "
                                "min = <limit> (quantity >= limit)")
    return out


def _optimizer_config(t: Any, n_obj: int) -> OptimizerConfig:
    from .ga import ALGORITHMS

    _keys(t, ("algorithm", "pop_size", "generations", "seed"), "optimizer")
    algorithm = t.get("algorithm", "ga" if n_obj == 1 else "nsga2")
    if algorithm not in ALGORITHMS:
        raise DesignConfigError(f"optimizer.algorithm: expected one of {ALGORITHMS}, got "
                                f"{algorithm!r}")
    if algorithm == "ga" and n_obj > 1:
        raise DesignConfigError(f"optimizer.algorithm: 'ga' is single-objective but there are "
                                f"{n_obj} objectives; use 'nsga2'")
    return OptimizerConfig(algorithm, _int(t.get("pop_size", 40), "optimizer.pop_size", 2),
                           _int(t.get("generations", 50), "optimizer.generations", 1),
                           _int(t.get("seed", 0), "optimizer.seed", 0))


def _surface_config(t: Any, used: tuple[str, ...], variables) -> SurfaceConfig:
    w = "surface"
    _keys(t, ("design", "samples", "levels", "degree", "log", "seed", "quantities"), w)
    default = [q for q in used if not QUANTITIES[q].cheap] or list(used)
    quantities = t.get("quantities", default)
    if not isinstance(quantities, list) or not quantities:
        raise DesignConfigError(f"{w}.quantities: expected a non-empty list of quantities")
    for q in quantities:
        if q not in used:
            raise DesignConfigError(f"{w}.quantities: {q!r} is not an objective or constraint "
                                    f"quantity; those are {', '.join(used)}")
    design = t.get("design", "lhs")
    if design not in ("lhs", "factorial"):
        raise DesignConfigError(f"{w}.design: expected 'lhs' or 'factorial', got {design!r}")
    for v in variables:
        if v.values is not None and not Discrete(v.name, v.values).numeric:
            raise DesignConfigError(f"{w}: variable {v.name!r} has non-numeric catalogue values; "
                                    "a response surface needs numeric factors")
    degree = _int(t.get("degree", 2), f"{w}.degree", 1)
    n_coef = math.comb(len(variables) + degree, degree)
    samples = _int(t.get("samples", 3 * n_coef), f"{w}.samples", n_coef + 1)
    log = t.get("log", False)
    if not isinstance(log, bool):
        raise DesignConfigError(f"{w}.log: expected true or false, got {log!r}")
    return SurfaceConfig(tuple(quantities), design, samples,
                         _int(t.get("levels", 3), f"{w}.levels", 2), degree, log,
                         _int(t.get("seed", 0), f"{w}.seed", 0))
