r"""Posture objectives, each with its unit and sense (minimise or maximise), batched.

Built in (directions are unit 3-vectors in world axes, ``"tool_x"``/``"tool_y"``/``"tool_z"``
for the frame's own axes, or ``"axis"`` for the task's free axis, e.g. the drill axis):

============================  ====================================================  =======  ====
objective                     value                                                 unit     sense
============================  ====================================================  =======  ====
``Compliance(n)``             :math:`n^T C_{tt} n`, the displacement along n per     m/N      min
                              unit force along n (moments free)
``Deflection(w)``             :math:`\|(C w)_t\|` (or :math:`|n^T (C w)_t|` with     m        min
                              ``direction``; ``loaded=True``: the nonlinear
                              equilibrium of :func:`stiffkit.deflection`)
``MinStiffness()``            ``k_min`` = :math:`1/\lambda_{max}(C_{tt})`            N/m      max
``EffectiveMass(n)``          ``kind="point_force"`` (default):                      kg       max
                              :math:`1 / (n^T (J M^{-1} J^T)_{tt} n)`, the mass a
                              point force along n at the tool meets (the tool free to
                              rotate; Khatib 1995); ``kind="operational"``:
                              :math:`n^T \Lambda_{tt} n` with
                              :math:`\Lambda = (J M^{-1} J^T)^{-1}` (rotation held)
``FirstFrequency(n)``          the lowest natural frequency (rigid links on the       Hz       max
                              joint springs, URDF inertias, :mod:`stiffkit.modal`);
                              with ``direction``: the lowest whose mode carries
                              >= 5 % of the tool's modal compliance along n
``Ratio(a, b)``, ``a / b``    a / b                                                 a/b      min
``WeightedSum``, ``w*a + b``  Σ w_i f_i                                             (a)      min
``CallableObjective(f)``      ``f(robot, q) -> float``, one call per configuration  given    min
============================  ====================================================  =======  ====

``C`` is the Cartesian compliance at the frame's origin with world axes from
:func:`stiffkit.cartesian_stiffness` (``joints`` or ``vjm``; the batched map kernel gives the
same numbers), ``J`` the frame Jacobian and ``M`` Pinocchio's joint-space mass matrix (crba).

Adding an objective: subclass :class:`Objective` and implement ``values(evaluation)`` (n,) from
an :class:`~stiffkit.task.evaluation.Evaluation` (which offers the compliance, Jacobian,
rotation, mass matrix and ``J M⁻¹ Jᵀ`` of many configurations); ``gradient(derivatives)``
(nv,) is optional (without it, central finite differences are used). ``register_objective``
makes it available by name to :func:`make_objective` and the command line (``first_frequency``
is registered that way).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..state import as_wrench
from .evaluation import Derivatives, Evaluation, unit_direction

__all__ = ["Objective", "Compliance", "Deflection", "MinStiffness", "EffectiveMass",
           "FirstFrequency", "Ratio",
           "WeightedSum", "CallableObjective", "register_objective", "make_objective",
           "OBJECTIVES", "finite_difference_gradient"]


class Objective:
    """Base class: ``values(evaluation) -> (n,)`` in ``unit``; ``sense`` ``"min"``/``"max"``."""

    name: str = "objective"
    unit: str = ""
    sense: str = "min"

    def values(self, ev: Evaluation) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def gradient(self, d: Derivatives) -> np.ndarray | None:
        """``∂f/∂θ`` (nv,) analytically, or None (finite differences are used)."""
        return None

    @property
    def sign(self) -> float:
        """+1 to minimise, -1 to maximise: ``sign * value`` is minimised."""
        return 1.0 if self.sense == "min" else -1.0

    def describe(self) -> str:
        return f"{self.name} [{self.unit}] ({'minimised' if self.sense == 'min' else 'maximised'})"

    def __truediv__(self, other: Objective) -> Ratio:
        return Ratio(self, other)

    def __mul__(self, w: float) -> WeightedSum:
        return WeightedSum(((float(w), self),))

    __rmul__ = __mul__

    def __add__(self, other: Objective) -> WeightedSum:
        a = self.terms if isinstance(self, WeightedSum) else ((1.0, self),)
        b = other.terms if isinstance(other, WeightedSum) else ((1.0, other),)
        return WeightedSum(a + b)


def _check_sense(sense: str) -> str:
    if sense not in ("min", "max"):
        raise InputError(f"sense must be 'min' or 'max', got {sense!r}")
    return sense


def _quadratic(M: np.ndarray, n: np.ndarray) -> np.ndarray:
    return np.einsum("ni,nij,nj->n", n, M, n)


@dataclass(frozen=True, eq=False)
class Compliance(Objective):
    """``nᵀ C_tt n`` [m/N] along ``direction`` (module table)."""

    direction: object = "axis"
    method: str | None = None
    sense: str = "min"
    name: str = field(default="compliance", init=False)
    unit: str = field(default="m/N", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", unit_direction(self.direction))
        _check_sense(self.sense)

    def values(self, ev):
        return _quadratic(ev.compliance(self.method)[:, :3, :3], ev.direction(self.direction))

    def gradient(self, d):
        n, dn = d.direction(self.direction)
        C, dC = d.compliance(self.method)[:3, :3], d.d_compliance(self.method)[:, :3, :3]
        return np.einsum("i,kij,j->k", n, dC, n) + 2.0 * dn @ (C @ n)


@dataclass(frozen=True, eq=False)
class Deflection(Objective):
    """``‖(C w)_t‖`` [m], or ``|nᵀ (C w)_t|`` with ``direction``; ``wrench`` [N, N·m] at the
    frame origin, world axes (None: the task's process wrench, e.g. a path's per-waypoint
    wrench). ``loaded=True`` (method ``vjm``) takes the nonlinear equilibrium of
    :func:`stiffkit.deflection` (one solve per configuration: slower)."""

    wrench: object = None
    direction: object = None
    loaded: bool = False
    method: str | None = None
    sense: str = "min"
    name: str = field(default="deflection", init=False)
    unit: str = field(default="m", init=False)

    def __post_init__(self) -> None:
        if self.wrench is not None:
            object.__setattr__(self, "wrench", as_wrench(self.wrench))
        if self.direction is not None:
            object.__setattr__(self, "direction", unit_direction(self.direction))
        _check_sense(self.sense)

    def _wrench(self, ctx) -> np.ndarray:
        if self.wrench is not None:
            return np.broadcast_to(self.wrench, (len(ctx.q) if ctx.q.ndim == 2 else 1, 6))
        if ctx.wrench is None:
            raise InputError("the deflection objective needs a wrench [fx, fy, fz, mx, my, mz] "
                             "in N and N·m (give it to the objective or as the task's wrench)")
        return np.atleast_2d(ctx.wrench)

    def _dp(self, ev) -> np.ndarray:
        w = self._wrench(ev)
        if not self.loaded:
            return np.einsum("nij,nj->ni", ev.compliance(self.method)[:, :3, :], w)
        from ..stiffness import deflection

        method = self.method or ev.method
        return np.array([deflection(ev.robot, q, wi, frame=ev.frame, method=method,
                                    loaded=True).translation for q, wi in zip(ev.q, w,
                                                                               strict=True)])

    def values(self, ev):
        dp = self._dp(ev)
        if self.direction is None:
            return np.linalg.norm(dp, axis=1)
        return np.abs(np.einsum("ni,ni->n", dp, ev.direction(self.direction)))

    def gradient(self, d):
        if self.loaded:
            return None
        C, dC = d.compliance(self.method), d.d_compliance(self.method)
        w = self._wrench(d)[0]
        dp = C[:3] @ w
        ddp = dC[:, :3, :] @ w  # (nv, 3)
        if self.direction is None:
            norm = float(np.linalg.norm(dp))
            return ddp @ dp / norm if norm > 0 else np.zeros(len(ddp))
        n, dn = d.direction(self.direction)
        return np.sign(n @ dp) * (dn @ dp + ddp @ n)


@dataclass(frozen=True, eq=False)
class MinStiffness(Objective):
    """``k_min = 1/λ_max(C_tt)`` [N/m], the smallest translational stiffness under a pure
    force (:func:`stiffkit.indices.scalar_indices`); maximised by default."""

    method: str | None = None
    sense: str = "max"
    name: str = field(default="k_min", init=False)
    unit: str = field(default="N/m", init=False)

    def __post_init__(self) -> None:
        _check_sense(self.sense)

    def values(self, ev):
        return np.asarray(ev.block(self.method)["k_min"])

    def gradient(self, d):
        C, dC = d.compliance(self.method)[:3, :3], d.d_compliance(self.method)[:, :3, :3]
        lam, vec = np.linalg.eigh(C)
        v = vec[:, -1]
        return -np.einsum("i,kij,j->k", v, dC, v) / lam[-1] ** 2


@dataclass(frozen=True, eq=False)
class EffectiveMass(Objective):
    """Effective mass [kg] along ``direction`` at the frame (module table for ``kind``)."""

    direction: object = "axis"
    kind: str = "point_force"
    sense: str = "max"
    name: str = field(default="effective_mass", init=False)
    unit: str = field(default="kg", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", unit_direction(self.direction))
        if self.kind not in ("point_force", "operational"):
            raise InputError(f"effective mass kind must be 'point_force' or 'operational', got "
                             f"{self.kind!r}")
        _check_sense(self.sense)

    def values(self, ev):
        A = ev.inverse_inertia
        n = ev.direction(self.direction)
        if self.kind == "point_force":
            return 1.0 / _quadratic(A[:, :3, :3], n)
        return _quadratic(np.linalg.inv(A)[:, :3, :3], n)

    def gradient(self, d):
        A, dA = d.inverse_inertia()
        n, dn = d.direction(self.direction)
        if self.kind == "point_force":
            m = 1.0 / (n @ A[:3, :3] @ n)
            return -m * m * (np.einsum("i,kij,j->k", n, dA[:, :3, :3], n)
                             + 2.0 * dn @ (A[:3, :3] @ n))
        L = np.linalg.inv(A)
        dL = -L[None] @ dA @ L[None]
        return np.einsum("i,kij,j->k", n, dL[:, :3, :3], n) + 2.0 * dn @ (L[:3, :3] @ n)


@dataclass(frozen=True, eq=False)
class FirstFrequency(Objective):
    """The first natural frequency [Hz] (module table), maximised by default: method
    ``joints`` (batched, :func:`stiffkit.modal.batch.frequency_indices`) or ``vjm`` (one
    :func:`stiffkit.modal` per configuration); ``payload`` [kg] a point mass at the frame's
    origin. With ``direction`` the lowest frequency along it
    (:func:`stiffkit.modal.batch.lowest_frequency_along`; ``inf`` where no mode moves the
    tool that way). No analytic gradient (central differences)."""

    direction: object = None
    method: str | None = None
    payload: float = 0.0
    sense: str = "max"
    name: str = field(default="first_frequency", init=False)
    unit: str = field(default="Hz", init=False)

    def __post_init__(self) -> None:
        if self.direction is not None:
            object.__setattr__(self, "direction", unit_direction(self.direction))
        p = self.payload
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not p >= 0.0 \
                or not np.isfinite(p):
            raise InputError(f"payload must be a mass >= 0 [kg], got {p!r}")
        _check_sense(self.sense)

    def values(self, ev):
        from ..modal.batch import frequency_indices, lowest_frequency_along

        method = self.method or ev.method
        jac = ev.jacobian if method == "joints" else None
        if self.direction is None:
            return frequency_indices(ev.robot, ev.q, method=method, frame=ev.frame,
                                     payload=self.payload, directions=False)["first_frequency"]
        return lowest_frequency_along(ev.robot, ev.q, ev.direction(self.direction),
                                      method=method, frame=ev.frame, jacobians=jac,
                                      payload=self.payload)


@dataclass(frozen=True, eq=False)
class Ratio(Objective):
    """``a / b`` [unit a / unit b]; e.g. compliance over effective mass along the drill axis:
    the breakthrough surge speed of a drill under thrust ``F`` is ``F·sqrt(c/m)`` (the spring
    energy ``F² c / 2`` turned into ``m v² / 2``)."""

    a: Objective = None  # type: ignore[assignment]
    b: Objective = None  # type: ignore[assignment]
    sense: str = "min"

    def __post_init__(self) -> None:
        if not (isinstance(self.a, Objective) and isinstance(self.b, Objective)):
            raise InputError("Ratio needs two objectives, a / b")
        _check_sense(self.sense)

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"{self.a.name}/{self.b.name}"

    @property
    def unit(self) -> str:  # type: ignore[override]
        return f"({self.a.unit})/({self.b.unit})"

    def values(self, ev):
        return self.a.values(ev) / self.b.values(ev)

    def gradient(self, d):
        ga, gb = self.a.gradient(d), self.b.gradient(d)
        if ga is None or gb is None:
            return None
        ev = Evaluation(d.robot, d.frame, d.method, d.q[None], axis=d.axis, wrench=d.wrench)
        a, b = float(self.a.values(ev)[0]), float(self.b.values(ev)[0])
        return (ga * b - a * gb) / b**2


@dataclass(frozen=True, eq=False)
class WeightedSum(Objective):
    """``Σ w_i f_i`` of ``terms = ((w_i, objective_i), ...)``; the weights carry the units."""

    terms: tuple = ()
    sense: str = "min"

    def __post_init__(self) -> None:
        terms = tuple((float(w), o) for w, o in self.terms)
        if not terms or not all(isinstance(o, Objective) for _, o in terms):
            raise InputError("WeightedSum needs ((weight, objective), ...)")
        object.__setattr__(self, "terms", terms)
        _check_sense(self.sense)

    @property
    def name(self) -> str:  # type: ignore[override]
        return " + ".join(f"{w:g}*{o.name}" for w, o in self.terms)

    @property
    def unit(self) -> str:  # type: ignore[override]
        units = {o.unit for _, o in self.terms}
        return units.pop() if len(units) == 1 else "weighted"

    def values(self, ev):
        return sum(w * o.values(ev) for w, o in self.terms)

    def gradient(self, d):
        gs = [o.gradient(d) for _, o in self.terms]
        if any(g is None for g in gs):
            return None
        return sum(w * g for (w, _), g in zip(self.terms, gs, strict=True))


@dataclass(frozen=True, eq=False)
class CallableObjective(Objective):
    """Any ``fn(robot, q) -> float`` (one call per configuration ``q`` (nq,))."""

    fn: Callable = None  # type: ignore[assignment]
    name: str = "callable"
    unit: str = ""
    sense: str = "min"

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise InputError(f"objective must be callable as fn(robot, q), got {self.fn!r}")
        _check_sense(self.sense)

    def values(self, ev):
        out = np.empty(len(ev))
        for i, q in enumerate(ev.q):
            try:
                out[i] = float(self.fn(ev.robot, q))
            except (TypeError, ValueError) as exc:
                raise InputError(f"objective {self.name!r} must return a number, got: "
                                 f"{exc}") from None
        return out


def finite_difference_gradient(objective: Objective, robot, frame, method, q, *, axis=None,
                               step: float = 1e-6) -> np.ndarray:
    """Central differences of ``objective`` in the joint coordinates (nv,), step ``step``."""
    from .kinematics import Chain

    chain = Chain(robot, frame)
    theta = chain.coordinates(np.asarray(q, dtype=float)[None])[0]
    nv = robot.nv
    T = np.repeat(theta[None], 2 * nv, axis=0)
    for k in range(nv):
        T[2 * k, k] += step
        T[2 * k + 1, k] -= step
    f = objective.values(Evaluation(robot, frame, method, chain.configurations(T), axis=axis))
    return (f[0::2] - f[1::2]) / (2.0 * step)


#: Objectives by name (the command line's ``--objective``): factories taking keyword options.
OBJECTIVES: dict[str, Callable[..., Objective]] = {}


def register_objective(name: str, factory: Callable[..., Objective]) -> None:
    """Make ``factory(**options) -> Objective`` available as ``name``."""
    if not isinstance(name, str) or not name:
        raise InputError("an objective name must be a non-empty string")
    OBJECTIVES[name] = factory


register_objective("compliance", lambda direction="axis", **_: Compliance(direction))
register_objective("deflection", lambda direction=None, loaded=False, **_:
                   Deflection(None, direction, loaded))
register_objective("k_min", lambda **_: MinStiffness())
register_objective("effective_mass", lambda direction="axis", **_: EffectiveMass(direction))
register_objective("first_frequency", lambda direction=None, **_: FirstFrequency(direction))
register_objective("surge", lambda direction="axis", **_: Ratio(Compliance(direction),
                                                                EffectiveMass(direction)))


def _bound(base: str):
    """``<base>_ucb`` / ``k_min_lcb``: the 95 % confidence bound of ``base`` from the spec's
    ``[uncertainty]`` (:class:`stiffkit.uncertainty.task.ConfidenceBound`)."""
    def factory(**options):
        from ..uncertainty.task import ConfidenceBound

        return ConfidenceBound(OBJECTIVES[base](**options))
    return factory


for _base, _kind in (("compliance", "ucb"), ("deflection", "ucb"), ("k_min", "lcb")):
    register_objective(f"{_base}_{_kind}", _bound(_base))


def make_objective(objective, **options) -> Objective:
    """An :class:`Objective` from an objective, a registered name or a callable."""
    if isinstance(objective, Objective):
        return objective
    if isinstance(objective, str):
        if objective not in OBJECTIVES:
            raise InputError(f"unknown objective {objective!r}; valid: {', '.join(OBJECTIVES)}")
        return OBJECTIVES[objective](**options)
    if callable(objective):
        return CallableObjective(objective, getattr(objective, "__name__", "callable"))
    raise InputError(f"objective must be an Objective, one of {', '.join(OBJECTIVES)}, or a "
                     f"callable fn(robot, q), got {objective!r}")
