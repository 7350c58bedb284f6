r"""Uncertainty in a stiffness spec: the ``[uncertainty]`` section and per-value std keys.

The uncertain quantities are the *compliance parameters* the identification fits
(:mod:`stiffkit.identification.observation`), in which every linear output is linear:

``<joint>`` (e.g. ``"J2"``)
    The joint's axis compliance ``c = 1/k`` [rad/(N·m) or m/N].
``"link <link>"``, ``"matrix <link>"``, ``"bearing <joint>"``
    A dimensionless multiplier ``μ`` of that link's beam compliance (E and G divided by μ), of
    its 6x6 matrix, or of the joint's bearing compliances (tilt, radial, axial); ``μ = 1`` is the
    spec's value.

The identification writes (``stiffkit identify ... -o SPEC.toml``)::

    [uncertainty]
    parameters = ["J1", "J2", "J3"]      # order of the covariance rows
    covariance = [[...], [...], [...]]   # [rad²/(N·m)²] between compliances, [-] multipliers
    noise_std = 2.2e-4                   # m: std of one measured displacement component
    noise_relative = 0.0                 # optional [-]: noise std grows as noise_relative·|δp|
    noise_std_rotation = 1e-5            # optional rad: the same for measured rotations
    dof = 123                            # residual degrees of freedom (Student-t intervals)
    source = "identified from 43 samples (fanuc.csv)"

``std = [...]`` (one standard deviation per parameter) may replace ``covariance`` (independent
parameters). A hand-written spec can instead give a standard deviation next to a value::

    [joints.J1]
    stiffness = 1.0e6
    stiffness_std = 1.0e5     # N·m/rad: converted to σ_c = σ_k / k² (first order)
    bearing_std = 0.2         # [-]: relative std of the bearing compliances

    [links.upper_arm]
    compliance_std = 0.1      # [-]: relative std of the link's compliance (beam or matrix)

Both forms may be combined when they name different parameters. Without ``dof``, intervals use
the normal quantile; without ``noise_std``, prediction intervals are not available.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import SpecError

__all__ = ["SpecUncertainty", "SECTION_KEYS", "JOINT_STD_KEYS", "LINK_STD_KEYS",
           "split_value_std", "parameter_kind", "MULTIPLIER_KINDS"]

SECTION_KEYS = ("parameters", "covariance", "std", "noise_std", "noise_relative",
                "noise_std_rotation", "dof", "source")
JOINT_STD_KEYS = ("stiffness_std", "bearing_std")
LINK_STD_KEYS = ("compliance_std",)
#: Prefixes of the multiplier parameters (the rest name joints).
MULTIPLIER_KINDS = ("link", "matrix", "bearing")
#: Symmetry and PSD tolerance of the covariance after scaling it to a correlation matrix.
_RTOL = 1e-8


def parameter_kind(name: str) -> tuple[str, str]:
    """``("joint", name)`` or ``(kind, owner)`` for ``"link X"``, ``"matrix X"``,
    ``"bearing J"``."""
    head, _, rest = name.partition(" ")
    if head in MULTIPLIER_KINDS and rest:
        return head, rest
    return "joint", name


def _number(value: Any, where: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SpecError(f"{where}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise SpecError(f"{where}: expected a finite {'positive' if positive else 'non-negative'}"
                        f" number, got {value!r}")
    return v


def _matrix(value: Any, n: int, where: str) -> np.ndarray:
    try:
        M = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SpecError(f"{where}: expected {n} rows of {n} numbers") from None
    if M.shape != (n, n):
        raise SpecError(f"{where}: expected a {n}x{n} matrix (one row and column per "
                        f"parameter), got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise SpecError(f"{where}: all entries must be finite numbers")
    return M


def check_covariance(M: np.ndarray, names, where: str) -> np.ndarray:
    """``M`` symmetric positive semi-definite (scale-invariantly); returns it symmetrised."""
    d = np.diag(M)
    if np.any(d < 0):
        i = int(np.argmax(d < 0))
        raise SpecError(f"{where}: not positive semi-definite: the variance of {names[i]!r} is "
                        f"{d[i]:.6g} (it must be >= 0)")
    s = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    R = s[:, None] * M * s[None, :]
    dead = (d == 0)[:, None] | (d == 0)[None, :]
    if np.any(dead & (M != 0)):
        i, j = np.argwhere(dead & (M != 0))[0]
        raise SpecError(f"{where}: not positive semi-definite: {names[i]!r} has zero variance "
                        f"but covariance {M[i, j]:.6g} with {names[j]!r}")
    asym = np.abs(R - R.T)
    if asym.size and asym.max() > _RTOL:
        i, j = np.unravel_index(int(np.argmax(asym)), asym.shape)
        raise SpecError(f"{where}: not symmetric: entry [{names[i]}, {names[j]}] is "
                        f"{M[i, j]:.6g} but [{names[j]}, {names[i]}] is {M[j, i]:.6g}")
    if R.size:
        lam = float(np.linalg.eigvalsh(0.5 * (R + R.T)).min())
        if lam < -_RTOL:
            raise SpecError(f"{where}: not positive semi-definite: smallest eigenvalue of the "
                            f"correlation matrix is {lam:.3g} (it must be >= 0)")
    return 0.5 * (M + M.T)


@dataclass(frozen=True)
class SpecUncertainty:
    """The covariance of a spec's compliance parameters (module docstring).

    Attributes
    ----------
    parameters : tuple of str
        Joint names (compliance ``c`` [rad/(N·m) or m/N]) and ``"link X"``, ``"matrix X"``,
        ``"bearing J"`` (multipliers [-], nominal 1).
    covariance : ndarray (P, P)
        Their covariance (products of the parameters' units).
    noise_std : float or None
        Standard deviation of one measured displacement component [m] (for prediction
        intervals); with ``noise_relative`` ρ the variance is ``noise_std² + (ρ |δp|)²``.
    noise_relative : float
        ρ [-] (0: noise independent of the deflection).
    noise_std_rotation : float or None
        The same for one measured rotation component [rad].
    dof : int or None
        Residual degrees of freedom of the fit (Student-t quantiles); None: normal quantiles.
    source : str or None
        Where the numbers come from.
    """

    parameters: tuple[str, ...]
    covariance: np.ndarray
    noise_std: float | None = None
    noise_relative: float = 0.0
    noise_std_rotation: float | None = None
    dof: int | None = None
    source: str | None = None

    def __post_init__(self) -> None:
        names = tuple(self.parameters)
        where = "uncertainty"
        if any(not isinstance(n, str) or not n for n in names):
            raise SpecError(f"{where}.parameters: expected parameter names, got {names!r}")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise SpecError(f"{where}.parameters: {', '.join(dup)} named more than once")
        object.__setattr__(self, "parameters", names)
        M = check_covariance(_matrix(self.covariance, len(names), f"{where}.covariance"), names,
                             f"{where}.covariance")
        M.setflags(write=False)
        object.__setattr__(self, "covariance", M)
        for key in ("noise_std", "noise_std_rotation"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, _number(getattr(self, key), f"{where}.{key}",
                                                      positive=True))
        object.__setattr__(self, "noise_relative",
                           _number(self.noise_relative, f"{where}.noise_relative"))
        if self.dof is not None and (isinstance(self.dof, bool) or not isinstance(self.dof, int)
                                     or self.dof < 1):
            raise SpecError(f"{where}.dof: expected a positive integer (residual degrees of "
                            f"freedom), got {self.dof!r}")
        if self.source is not None and not isinstance(self.source, str):
            raise SpecError(f"{where}.source: expected text, got {self.source!r}")

    @property
    def std(self) -> np.ndarray:
        """Standard deviation of each parameter (P,)."""
        return np.sqrt(np.diag(self.covariance))

    def check_against(self, joints: dict, links: dict) -> None:
        """Every parameter names something of the spec that has that compliance."""
        valid = []
        for name in self.parameters:
            kind, owner = parameter_kind(name)
            if kind == "joint":
                js = joints.get(owner)
                ok = js is not None and 0.0 < js.stiffness < math.inf
                why = ("the spec has no [joints.{0}]" if js is None else
                       "its stiffness is rigid (inf) or free: no compliance to be uncertain")
            elif kind == "bearing":
                js = joints.get(owner)
                ok = js is not None and any(getattr(js, k) is not None
                                            for k in ("tilt", "radial", "axial"))
                why = "the spec gives no bearing (tilt, radial, axial) for joint {0}"
            else:
                ls = links.get(owner)
                ok = ls is not None and (ls.section is not None if kind == "link"
                                         else ls.matrix is not None)
                why = ("the spec has no [links.{0}] with a "
                       + ("section" if kind == "link" else "matrix"))
            if not ok:
                valid = (list(joints) + [f"link {n}" for n, v in links.items() if v.section]
                         + [f"matrix {n}" for n, v in links.items() if v.matrix is not None]
                         + [f"bearing {n}" for n, v in joints.items()
                            if any(getattr(v, k) is not None for k in ("tilt", "radial", "axial"))])
                raise SpecError(f"uncertainty.parameters: {name!r}: {why.format(owner)}; valid "
                                f"parameters: {', '.join(valid) or 'none'}")

    def merged(self, other: SpecUncertainty | None) -> SpecUncertainty:
        """This covariance and ``other``'s (independent of each other) in one."""
        if other is None or not other.parameters:
            return self
        both = sorted(set(self.parameters) & set(other.parameters))
        if both:
            raise SpecError(f"uncertainty: {', '.join(both)} given both in [uncertainty] and "
                            "as a per-value std; give each parameter once")
        n, m = len(self.parameters), len(other.parameters)
        M = np.zeros((n + m, n + m))
        M[:n, :n], M[n:, n:] = self.covariance, other.covariance
        return SpecUncertainty(self.parameters + other.parameters, M, self.noise_std,
                               self.noise_relative, self.noise_std_rotation, self.dof,
                               self.source)

    @classmethod
    def from_section(cls, table: Any) -> SpecUncertainty:
        """From the parsed ``[uncertainty]`` table."""
        if not isinstance(table, dict):
            raise SpecError(f"uncertainty: expected a table [uncertainty], got {table!r}")
        unknown = sorted(set(table) - set(SECTION_KEYS))
        if unknown:
            raise SpecError(f"uncertainty: unknown key(s) {unknown}; valid keys are "
                            f"{list(SECTION_KEYS)}")
        names = table.get("parameters")
        if not isinstance(names, list) or not names:
            raise SpecError("uncertainty.parameters: expected a list of parameter names (joint "
                            "names, \"link <name>\", \"matrix <name>\", \"bearing <joint>\")")
        given = [k for k in ("covariance", "std") if k in table]
        if len(given) != 1:
            raise SpecError("uncertainty: give exactly one of 'covariance' (a PxP matrix) or "
                            "'std' (one standard deviation per parameter)")
        if given[0] == "std":
            std = table["std"]
            if not isinstance(std, list) or len(std) != len(names):
                raise SpecError(f"uncertainty.std: expected {len(names)} numbers (one per "
                                f"parameter), got {std!r}")
            cov = np.diag([_number(s, f"uncertainty.std[{i}]") ** 2 for i, s in enumerate(std)])
        else:
            cov = table["covariance"]
        return cls(tuple(names), cov, table.get("noise_std"), table.get("noise_relative", 0.0),
                   table.get("noise_std_rotation"), table.get("dof"), table.get("source"))

    def to_dict(self) -> dict[str, Any]:
        """The ``[uncertainty]`` table (what :meth:`from_section` reads)."""
        out: dict[str, Any] = {"parameters": list(self.parameters),
                               "covariance": self.covariance.tolist()}
        for key in ("noise_std", "noise_std_rotation", "dof", "source"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.noise_relative:
            out["noise_relative"] = self.noise_relative
        return out


def split_value_std(joints_t: dict, links_t: dict) -> tuple[dict, dict, dict[str, float]]:
    """Joint and link tables without their ``*_std`` keys, and those values by parameter:
    ``stiffness_std`` [N·m/rad or N/m] under the joint name, ``bearing_std`` [-] under
    ``"bearing J"``, ``compliance_std`` [-] under ``"link X"`` (``"matrix X"`` for a matrix
    link). Non-table entries pass through for the spec's own error."""
    per_value: dict[str, float] = {}
    joints, links = {}, {}
    for name, t in joints_t.items():
        if isinstance(t, dict):
            t = dict(t)
            if "stiffness_std" in t:
                per_value[name] = _number(t.pop("stiffness_std"), f"joints.{name}.stiffness_std")
            if "bearing_std" in t:
                per_value[f"bearing {name}"] = _number(t.pop("bearing_std"),
                                                       f"joints.{name}.bearing_std")
        joints[name] = t
    for name, t in links_t.items():
        if isinstance(t, dict):
            t = dict(t)
            if "compliance_std" in t:
                kind = "matrix" if "matrix" in t else "link"
                per_value[f"{kind} {name}"] = _number(t.pop("compliance_std"),
                                                      f"links.{name}.compliance_std")
        links[name] = t
    return joints, links, per_value


def value_std_uncertainty(per_value: dict[str, float], joints: dict) -> SpecUncertainty | None:
    """Independent parameters from per-value stds; a stiffness std becomes a compliance std
    ``σ_c = σ_k / k²`` (first order in σ_k / k)."""
    if not per_value:
        return None
    names, var = [], []
    for name, s in per_value.items():
        kind, owner = parameter_kind(name)
        if kind == "joint":
            k = joints[owner].stiffness if owner in joints else math.nan
            if not (0.0 < k < math.inf):
                raise SpecError(f"joints.{owner}.stiffness_std: the joint's stiffness must be a "
                                f"finite positive number to carry a std, got {k!r}")
            s = s / k**2
        names.append(name)
        var.append(s**2)
    return SpecUncertainty(tuple(names), np.diag(var), source="per-value std in the spec")
