r"""Configuration samplers for workspace maps: uniform, Sobol, grid, or given configurations.

A sampler draws joint coordinates ``θ`` (one per velocity coordinate, ``nv``) [rad or m] inside
the joint limits of the URDF (or limits you give) and maps them to Pinocchio configurations
``q`` (``nq``): a continuous joint's angle is drawn in :math:`[-\pi, \pi)` and stored as
:math:`(\cos\theta, \sin\theta)`.

Every sampler is deterministic and *blockwise*: ``sampler.block(robot, start, stop)`` returns the
samples ``start .. stop-1`` of the whole sequence without drawing the ones before them, so a map
computed in chunks, on several processes, or resumed after an interruption, sees exactly the same
configurations as one computed in one go::

    s = SobolSampler(1024, seed=7)
    q = s.block(robot, 0, 1024)
    np.array_equal(q[100:200], s.block(robot, 100, 200))   # True
"""

from __future__ import annotations

import hashlib
import math
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, JointLimitWarning
from ..robot import Robot

__all__ = [
    "Sampler",
    "UniformSampler",
    "SobolSampler",
    "GridSampler",
    "ArraySampler",
    "as_sampler",
    "joint_box",
    "to_configurations",
]


def _check_n(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or int(n) <= 0:
        raise InputError(f"the number of samples must be a positive integer, got {n!r}")
    return int(n)


#: Largest seed: a map records its seed as a 64-bit integer attribute (NetCDF, Zarr).
MAX_SEED = 2**63 - 1


def _resolve_seed(seed: Any) -> int:
    if seed is None:  # draw one, and record it so the map can be reproduced
        return int(np.random.SeedSequence().generate_state(1)[0])
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= int(seed) <= MAX_SEED:
        raise InputError(f"seed must be an integer from 0 to 2**63 - 1 = {MAX_SEED} (the map "
                         f"file records it as a 64-bit integer) or None, got {seed!r}")
    return int(seed)


def _limits_dict(limits: Any) -> dict[str, tuple[float, float]]:
    if limits is None:
        return {}
    if not isinstance(limits, dict):
        raise InputError("limits must be a dict {joint name: (lower, upper)} in rad or m")
    out = {}
    for name, pair in limits.items():
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise InputError(f"limits[{name!r}] must be (lower, upper), got {pair!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise InputError(f"limits[{name!r}] must be finite with lower <= upper, got {pair!r}")
        out[str(name)] = (lo, hi)
    return out


def joint_box(robot: Robot, limits: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Sampling bounds ``(lower, upper)`` of every movable joint, shape (nv,) [rad or m].

    URDF limits by default, ``limits[joint]`` where given; continuous joints default to
    :math:`[-\\pi, \\pi]`. Raises :class:`InputError` for an unknown joint name or a joint with
    no finite limits.
    """
    over = _limits_dict(limits)
    for name in over:
        robot.joint(name)  # JointNotFound lists the valid names
    lower = np.empty(robot.nv)
    upper = np.empty(robot.nv)
    for j in robot.joints:
        if j.name in over:
            lo, hi = over[j.name]
        elif j.kind == "continuous":
            lo, hi = -math.pi, math.pi
        else:
            lo, hi = j.lower, j.upper
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError(
                f"joint {j.name!r} has no finite limits to sample within; pass "
                f"limits={{{j.name!r}: (lower, upper)}} in {j.position_unit}"
            )
        lower[j.idx_v], upper[j.idx_v] = lo, hi
    return lower, upper


def to_configurations(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """Configurations ``q`` (n, nq) from joint coordinates ``θ`` (n, nv) [rad or m].

    A continuous joint's angle becomes :math:`(\\cos\\theta, \\sin\\theta)`; coordinates that no
    movable joint owns keep their neutral value.
    """
    import pinocchio as pin

    theta = np.asarray(theta, dtype=float).reshape(-1, robot.nv)
    q = np.tile(np.asarray(pin.neutral(robot.model), dtype=float), (len(theta), 1))
    for j in robot.joints:
        t = theta[:, j.idx_v]
        if j.kind == "continuous":
            q[:, j.idx_q] = np.cos(t)
            q[:, j.idx_q + 1] = np.sin(t)
        else:
            q[:, j.idx_q] = t
    return np.ascontiguousarray(q)


class Sampler(ABC):
    """A deterministic sequence of ``n`` configurations (see the module docstring)."""

    n: int

    @abstractmethod
    def block(self, robot: Robot, start: int, stop: int) -> np.ndarray:
        """Configurations ``start .. stop-1`` of the sequence, shape (stop - start, nq)."""

    @abstractmethod
    def describe(self) -> str:
        """One line that reproduces the sampler, e.g. ``SobolSampler(n=1024, seed=7)``."""

    @property
    def kind(self) -> str:
        """``uniform``, ``sobol``, ``grid`` or ``array``."""
        return type(self).__name__.removesuffix("Sampler").lower()

    def attrs(self, robot: Robot) -> dict[str, Any]:
        """Dataset attributes that describe the sampling (NetCDF-safe types)."""
        return {"sampler": self.kind, "sampler_description": self.describe()}

    def fingerprint(self, robot: Robot) -> str:
        """A string that differs whenever the configurations differ (for resuming)."""
        return self.describe()

    def count(self, robot: Robot) -> int:
        """Number of configurations drawn for ``robot`` (``n``; a one-count grid depends on
        the robot's joint count)."""
        return self.n

    def check(self, robot: Robot) -> None:  # noqa: B027 - optional hook, nothing by default
        """Raise :class:`InputError` if the sampler cannot sample this robot."""

    def extra_variables(self, robot: Robot) -> dict[str, tuple[tuple[str, ...], dict]]:
        """Variables the sampler adds to the map, name → (dims, attributes) (none here).

        A sampler with extras (e.g. :class:`stiffkit.task.maps.TaskSampler`: the target cell,
        the free angle, whether a cell is reachable) returns their per-sample values from
        :meth:`extra_block`; the map stores them beside the kernel's arrays.
        """
        return {}

    def extra_block(self, robot: Robot, start: int, stop: int) -> dict[str, np.ndarray]:
        """Values of :meth:`extra_variables` for samples ``start .. stop-1``."""
        return {}


@dataclass(frozen=True)
class _BoxSampler(Sampler):
    n: int
    seed: int = None  # type: ignore[assignment]  # None draws one in __post_init__
    limits: dict | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "n", _check_n(self.n))
        object.__setattr__(self, "seed", _resolve_seed(self.seed))
        object.__setattr__(self, "limits", _limits_dict(self.limits) or None)

    @abstractmethod
    def _unit(self, d: int, start: int, stop: int) -> np.ndarray:
        """Points in the unit cube [0, 1)^d, rows start .. stop-1."""

    def check(self, robot: Robot) -> None:
        joint_box(robot, self.limits)

    def block(self, robot: Robot, start: int, stop: int) -> np.ndarray:
        lower, upper = joint_box(robot, self.limits)
        u = self._unit(robot.nv, start, stop)
        return to_configurations(robot, lower + (upper - lower) * u)

    def describe(self) -> str:
        lim = "" if not self.limits else f", limits={self.limits}"
        return f"{type(self).__name__}(n={self.n}, seed={self.seed}{lim})"

    def attrs(self, robot: Robot) -> dict[str, Any]:
        lower, upper = joint_box(robot, self.limits)
        return dict(super().attrs(robot), seed=self.seed, sampling_lower=lower,
                    sampling_upper=upper)


@dataclass(frozen=True)
class UniformSampler(_BoxSampler):
    """``n`` configurations drawn uniformly within the joint limits, seeded.

    Parameters
    ----------
    n : int
        Number of samples (> 0).
    seed : int or None
        Seed of NumPy's PCG64 generator; None draws one (recorded in the map's attributes).
    limits : dict of str to (float, float), optional
        Bounds [rad or m] that replace the URDF limits of the named joints.

    Sample ``i`` uses the PCG64 draws ``i·nv .. (i+1)·nv - 1``, so any block is computed
    directly (``PCG64.advance``) and equals the same rows of
    ``np.random.default_rng(seed).random((n, nv))`` scaled to the limits.
    """

    def _unit(self, d: int, start: int, stop: int) -> np.ndarray:
        bits = np.random.PCG64(self.seed)
        bits.advance(start * d)
        return np.random.Generator(bits).random((stop - start, d))


def _sobol(d: int, seed: int):
    from scipy.stats import qmc

    try:
        return qmc.Sobol(d, scramble=True, rng=seed)
    except TypeError:  # scipy < 1.15 names the argument seed
        return qmc.Sobol(d, scramble=True, seed=seed)


@dataclass(frozen=True)
class SobolSampler(_BoxSampler):
    """``n`` points of a scrambled Sobol' sequence (scipy.stats.qmc) scaled to the joint limits.

    Parameters
    ----------
    n : int
        Number of samples (> 0); powers of two keep the sequence's balance properties.
    seed : int or None
        Scrambling seed; None draws one (recorded in the map's attributes).
    limits : dict of str to (float, float), optional
        Bounds [rad or m] that replace the URDF limits of the named joints.

    Blocks use ``Sobol.fast_forward``, so they equal the same rows of one
    ``Sobol(nv, scramble=True, rng=seed).random(n)`` call.
    """

    def _unit(self, d: int, start: int, stop: int) -> np.ndarray:
        # scipy's fast_forward walks the sequence point by point (6 ms to reach 10^6), so the
        # engine of this process is kept where the last block left it: blocks taken in order
        # (as a serial map, or a worker of a parallel one, takes them) cost O(N) in all
        key = (d, self.seed)
        engine, position = _SOBOL_ENGINES.pop(key, (None, 0))
        if engine is None or position > start:
            engine, position = _sobol(d, self.seed), 0
        if start > position:
            engine.fast_forward(start - position)
        with warnings.catch_warnings():  # the power-of-two advice applies to n, not to a block
            warnings.filterwarnings("ignore", message=".*balance properties.*")
            out = engine.random(stop - start)
        if len(_SOBOL_ENGINES) >= 4:
            _SOBOL_ENGINES.clear()
        _SOBOL_ENGINES[key] = (engine, stop)
        return out


#: Per process: the Sobol' engine of each (dimension, seed) and its position (next index).
_SOBOL_ENGINES: dict[tuple[int, int], tuple[object, int]] = {}


@dataclass(frozen=True, eq=False)
class GridSampler(Sampler):
    """A full grid over the joints (C order: the last joint varies fastest).

    Parameters
    ----------
    points : int or sequence
        One entry per movable joint (joint-space order), each either a count ``k`` (``k >= 2``:
        ``k`` evenly spaced values from the lower to the upper limit; ``k = 1``: the middle of
        the range; continuous joints: ``k`` angles over :math:`[-\\pi, \\pi)`) or the values
        themselves [rad or m]. A single int is used for every joint.
    limits : dict of str to (float, float), optional
        Bounds [rad or m] that replace the URDF limits of the named joints.

    Attributes
    ----------
    n : int
        Number of grid points (the product of the counts given; a single count is expanded
        to every joint by :meth:`count`, which is what a map draws).
    """

    points: Any
    limits: dict | None = field(default=None, compare=False)
    n: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        pts = self.points
        if isinstance(pts, (int, np.integer)) and not isinstance(pts, bool):
            pts = (int(pts),)
        try:
            entries = list(pts)
        except TypeError:
            raise InputError(
                f"grid points must be an int or one count/array per joint, got {pts!r}"
            ) from None
        clean: list[Any] = []
        for e in entries:
            if isinstance(e, (int, np.integer)) and not isinstance(e, bool):
                if int(e) <= 0:
                    raise InputError(f"grid counts must be positive integers, got {e!r}")
                clean.append(int(e))
            else:
                arr = np.array(e, dtype=float).reshape(-1)
                if arr.size == 0 or not np.all(np.isfinite(arr)):
                    raise InputError(f"grid values must be finite numbers, got {e!r}")
                arr.setflags(write=False)
                clean.append(arr)
        if not clean:
            raise InputError("grid points must name at least one count")
        object.__setattr__(self, "points", tuple(clean))
        object.__setattr__(self, "limits", _limits_dict(self.limits) or None)
        shape = [e if isinstance(e, int) else e.size for e in clean]
        object.__setattr__(self, "n", int(np.prod(shape)))

    def _expanded(self, robot: Robot) -> tuple:
        pts = self.points
        if len(pts) == 1 and robot.nv > 1:
            pts = pts * robot.nv
        if len(pts) != robot.nv:
            raise InputError(
                f"the grid has {len(pts)} entries but robot {robot.name!r} has {robot.nv} "
                f"joints ({', '.join(robot.joint_names)}); give one count per joint"
            )
        return pts

    def values(self, robot: Robot) -> list[np.ndarray]:
        """The grid values of each joint [rad or m], joint-space order."""
        lower, upper = joint_box(robot, self.limits)
        out = []
        for j, e in zip(robot.joints, self._expanded(robot), strict=True):
            lo, hi = lower[j.idx_v], upper[j.idx_v]
            if isinstance(e, int):
                if e == 1:
                    v = np.array([0.0 if j.kind == "continuous" else 0.5 * (lo + hi)])
                else:
                    v = np.linspace(lo, hi, e, endpoint=j.kind != "continuous")
            else:
                v = np.array(e)
                if j.kind != "continuous" and (np.any(v < lo - 1e-9) or np.any(v > hi + 1e-9)):
                    warnings.warn(
                        f"grid values of joint {j.name!r} leave its limits [{lo:.6g}, {hi:.6g}] "
                        f"{j.position_unit}",
                        JointLimitWarning,
                        stacklevel=3,
                    )
            v.setflags(write=False)
            out.append(v)
        return out

    def shape(self, robot: Robot) -> tuple[int, ...]:
        """Grid shape, one count per joint."""
        return tuple(len(v) for v in self.values(robot))

    def count(self, robot: Robot) -> int:
        """Number of grid points for ``robot``: a single count ``k`` is ``k**nv`` points."""
        return int(np.prod([e if isinstance(e, int) else e.size
                            for e in self._expanded(robot)]))

    def check(self, robot: Robot) -> None:
        self.values(robot)

    def block(self, robot: Robot, start: int, stop: int) -> np.ndarray:
        vals = self.values(robot)
        idx = np.unravel_index(np.arange(start, stop), tuple(len(v) for v in vals))
        theta = np.column_stack([v[i] for v, i in zip(vals, idx, strict=True)])
        return to_configurations(robot, theta)

    def describe(self) -> str:
        pts = [e if isinstance(e, int) else e.tolist() for e in self.points]
        lim = "" if not self.limits else f", limits={self.limits}"
        return f"GridSampler(points={pts}{lim})"

    def attrs(self, robot: Robot) -> dict[str, Any]:
        with warnings.catch_warnings():  # check() has warned about the limits already
            warnings.simplefilter("ignore", JointLimitWarning)
            values = self.values(robot)
        out = dict(super().attrs(robot), grid_shape=np.array([len(v) for v in values]))
        for j, v in zip(robot.joints, values, strict=True):
            out[f"grid_{j.name}"] = np.array(v)
        return out


class ArraySampler(Sampler):
    """Given configurations, checked once: (n, nq), or (n, nv) angles when ``nq != nv``.

    Raises :class:`InputError` for a wrong shape, non-finite values or a continuous joint whose
    ``(cos θ, sin θ)`` is not of unit norm; warns once (:class:`JointLimitWarning`) when samples
    leave the joint limits.
    """

    def __init__(self, robot: Robot, configurations):
        try:
            arr = np.array(configurations, dtype=float)
        except (TypeError, ValueError):
            raise InputError("configurations must be an (n, nq) array of numbers") from None
        if arr.ndim == 1:
            arr = arr[None, :]
        nq, nv = robot.nq, robot.nv
        if arr.ndim != 2 or arr.shape[0] == 0:
            raise InputError(
                f"configurations must be an (n, {nq}) array with n > 0, got shape {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise InputError("configurations hold non-finite values (NaN or inf)")
        if arr.shape[1] == nv and nq != nv:
            arr = to_configurations(robot, arr)
        elif arr.shape[1] != nq:
            accepted = f"{nq}" if nq == nv else f"{nq} (or {nv} angles)"
            raise InputError(
                f"configurations have {arr.shape[1]} columns but robot {robot.name!r} needs "
                f"{accepted}, one per joint ({', '.join(robot.joint_names)})"
            )
        _check_configurations(robot, arr)
        arr = np.ascontiguousarray(arr)
        arr.setflags(write=False)
        self.q = arr
        self.n = int(arr.shape[0])
        self._sha = hashlib.sha256(arr.tobytes()).hexdigest()

    def block(self, robot: Robot, start: int, stop: int) -> np.ndarray:
        return self.q[start:stop]

    def describe(self) -> str:
        return f"ArraySampler(n={self.n}, sha256={self._sha[:16]})"

    def fingerprint(self, robot: Robot) -> str:
        return f"ArraySampler(n={self.n}, sha256={self._sha})"


def _check_configurations(robot: Robot, q: np.ndarray) -> None:
    outside = []
    for j in robot.joints:
        if j.kind == "continuous":
            norm = np.hypot(q[:, j.idx_q], q[:, j.idx_q + 1])
            bad = np.abs(norm - 1.0) > 1e-6
            if np.any(bad):
                raise InputError(
                    f"continuous joint {j.name!r} takes (cos θ, sin θ) with unit norm; "
                    f"{int(bad.sum())} sample(s) are not (first: row {int(np.argmax(bad))})"
                )
        else:
            v = q[:, j.idx_q]
            n_out = int(np.sum((v < j.lower - 1e-9) | (v > j.upper + 1e-9)))
            if n_out:
                outside.append(f"{j.name} ({n_out})")
    if outside:
        warnings.warn(
            "configurations leave the joint limits: " + ", ".join(outside),
            JointLimitWarning,
            stacklevel=4,
        )


def as_sampler(configurations, robot: Robot) -> Sampler:
    """A :class:`Sampler` from a sampler object or an (n, nq) array, checked against ``robot``."""
    if isinstance(configurations, Sampler):
        configurations.check(robot)
        return configurations
    return ArraySampler(robot, configurations)
