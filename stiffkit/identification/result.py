"""The frozen result of a joint stiffness identification, its table and its JSON form."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .._arrays import readonly as _readonly

__all__ = ["IdentificationResult"]




def _json_num(x: float):
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


@dataclass(frozen=True)
class IdentificationResult:
    r"""Joint stiffness (and link multipliers) identified from measured deflections.

    The unknowns are the joint compliances ``c_i = 1/k_i`` [rad/(N·m) or m/N] and, with
    ``links=True``, one dimensionless multiplier ``μ_l`` per compliant link or bearing of the spec
    (``μ = 1``: the spec's compliance). See :func:`stiffkit.identify_joint_stiffness`.

    Attributes
    ----------
    robot : str
    frame : str
        The measured frame; wrenches and displacements in world axes (``LOCAL_WORLD_ALIGNED``).
    components : str
        ``"translation"`` or ``"full"``.
    joint_names : tuple of str
    parameter_names : tuple of str
        Joint names, then ``"link <name>"`` / ``"bearing <joint>"``.
    estimate : ndarray (P,)
        Compliances [rad/(N·m) or m/N] then multipliers [-]; NaN where not identifiable.
    covariance : ndarray (P, P)
        Their covariance; NaN rows/columns where not identifiable.
    std_error : ndarray (P,)
        ``sqrt(diag(covariance))``.
    interval : ndarray (P, 2)
        Two-sided ``confidence`` intervals ``estimate ± t σ`` (Student t with ``dof`` degrees).
    stiffness : ndarray (nv,)
        ``k = 1/c`` [N·m/rad or N/m]; NaN where ``c ≤ 0`` (see ``nonpositive``) or not
        identifiable.
    stiffness_std_error : ndarray (nv,)
        Delta method: ``σ_k = σ_c / c²``.
    stiffness_interval : ndarray (nv, 2)
        The compliance interval inverted, ``[1/(c + tσ), 1/(c − tσ)]`` (exact coverage, unlike
        ``k ± t σ_k``); the upper end is ``inf`` when ``c − tσ ≤ 0`` (the data cannot rule out a
        rigid joint), both ends NaN when ``c + tσ ≤ 0``.
    nonpositive : tuple of str
        Parameters estimated ``≤ 0`` (unphysical; never turned into a negative stiffness).
    unidentifiable : mapping of str to str
        Parameter name → why it was not fitted (read-only).
    rank, n_parameters : int
        Rank of the observation matrix and number of unknowns.
    condition : float
        ``σ_max/σ_min`` of the weighted observation matrix with columns scaled to unit norm
        (inf when rank-deficient).
    dof : int
        Degrees of freedom of the residual (used rows − rank).
    sigma : float
        Estimated standard deviation of one weighted residual component [m for unit weights].
    residuals : ndarray (S, m)
        Measured minus predicted components per sample [m] (and [rad] for ``"full"``), all
        samples (dropped ones included).
    residual_norm : ndarray (S,)
        Euclidean norm of each sample's translational residual [m].
    residual_rms : float
        ``sqrt(mean_s ‖r_s‖²)`` of the translational residuals over the used samples [m].
    mean_error : float
        ``mean_s ‖r_s‖`` over the used samples [m].
    used : ndarray (S,) of bool
        Samples used by the final fit.
    dropped : tuple of int
        Indices of samples dropped by robust mode.
    dropped_labels : tuple of str
        Their labels (the CSV ``sample`` column or indices).
    dropped_rows : tuple of int
        Their CSV lines (0 for arrays).
    rounds : int
        Robust-mode refits (0 without ``robust``).
    confidence : float
    noise_std : float
        Standard deviation of one measured translation component [m] that the fit estimated
        (``sigma`` for unit weights); with ``noise_relative`` ρ the variance at a predicted
        translation ``δp̂`` is ``noise_std² + (ρ ‖δp̂‖)²`` (``weights="deflection"``). NaN for
        weights given by hand (their noise at a new sample is not known).
    noise_relative : float
        ρ [-].
    noise_std_rotation : float
        The same for a measured rotation component [rad] (``components="full"``, unit weights);
        else NaN.
    weighting : str
        ``"none"`` (unit weights), ``"given"`` or ``"deflection"``.
    """

    robot: str
    frame: str
    components: str
    joint_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    estimate: np.ndarray
    covariance: np.ndarray
    interval: np.ndarray
    stiffness: np.ndarray
    stiffness_std_error: np.ndarray
    stiffness_interval: np.ndarray
    nonpositive: tuple[str, ...]
    unidentifiable: Mapping[str, str]
    rank: int
    condition: float
    dof: int
    sigma: float
    residuals: np.ndarray
    residual_norm: np.ndarray
    residual_rms: float
    mean_error: float
    used: np.ndarray
    dropped: tuple[int, ...] = ()
    dropped_labels: tuple[str, ...] = ()
    dropped_rows: tuple[int, ...] = ()
    rounds: int = 0
    confidence: float = 0.95
    stiffness_units: tuple[str, ...] = field(default=(), repr=False)
    noise_std: float = math.nan
    noise_relative: float = 0.0
    noise_std_rotation: float = math.nan
    weighting: str = "none"

    def __post_init__(self) -> None:
        for key in ("estimate", "covariance", "interval", "stiffness", "stiffness_std_error",
                    "stiffness_interval", "residuals", "residual_norm"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))
        used = np.array(self.used, dtype=bool, copy=True)
        used.setflags(write=False)
        object.__setattr__(self, "used", used)
        object.__setattr__(self, "unidentifiable", MappingProxyType(dict(self.unidentifiable)))

    # ------------------------------------------------------------------ views
    @property
    def n_parameters(self) -> int:
        return len(self.parameter_names)

    @property
    def std_error(self) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            out = np.sqrt(np.diag(self.covariance))
        out.setflags(write=False)
        return out

    @property
    def compliance(self) -> np.ndarray:
        """Joint compliances ``c`` (nv,) [rad/(N·m) or m/N]; NaN where not identifiable."""
        return self.estimate[: len(self.joint_names)]

    @property
    def compliance_std_error(self) -> np.ndarray:
        return self.std_error[: len(self.joint_names)]

    @property
    def compliance_covariance(self) -> np.ndarray:
        n = len(self.joint_names)
        return self.covariance[:n, :n]

    @property
    def link_names(self) -> tuple[str, ...]:
        return self.parameter_names[len(self.joint_names):]

    @property
    def link_scale(self) -> np.ndarray:
        """Link/bearing compliance multipliers ``μ`` [-] (empty without ``links=True``)."""
        return self.estimate[len(self.joint_names):]

    @property
    def link_scale_std_error(self) -> np.ndarray:
        return self.std_error[len(self.joint_names):]

    @property
    def joint_stiffness(self) -> dict[str, float]:
        """Joint name → identified stiffness [N·m/rad or N/m] (NaN where not determined)."""
        return {n: float(k) for n, k in zip(self.joint_names, self.stiffness, strict=True)}

    @property
    def identified_joints(self) -> tuple[str, ...]:
        """Joints with an identifiable, positive compliance (a usable stiffness)."""
        return tuple(n for n, k in zip(self.joint_names, self.stiffness, strict=True)
                     if np.isfinite(k))

    # ------------------------------------------------------------------ output
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (NaN → null, inf → "inf")."""
        n = len(self.joint_names)
        return {
            "robot": self.robot,
            "frame": self.frame,
            "reference_frame": "LOCAL_WORLD_ALIGNED",
            "components": self.components,
            "joint_stiffness": {j: _json_num(v) for j, v in zip(self.joint_names,
                                                                self.stiffness, strict=True)},
            "std_error": {j: _json_num(v) for j, v in zip(self.joint_names,
                                                          self.stiffness_std_error, strict=True)},
            "interval": {j: [_json_num(a), _json_num(b)]
                         for j, (a, b) in zip(self.joint_names, self.stiffness_interval,
                                              strict=True)},
            "compliance": {p: _json_num(v) for p, v in zip(self.parameter_names[:n],
                                                           self.estimate[:n], strict=True)},
            "link_scale": {p: _json_num(v) for p, v in zip(self.link_names, self.link_scale,
                                                           strict=True)},
            "confidence": self.confidence,
            "rank": self.rank,
            "n_parameters": self.n_parameters,
            "condition": _json_num(self.condition),
            "dof": self.dof,
            "residual_rms": _json_num(self.residual_rms),
            "mean_error": _json_num(self.mean_error),
            "samples": int(self.used.size),
            "used": int(self.used.sum()),
            "dropped": list(self.dropped),
            "dropped_labels": list(self.dropped_labels),
            "dropped_rows": list(self.dropped_rows),
            "nonpositive": list(self.nonpositive),
            "unidentifiable": dict(self.unidentifiable),
            "weighting": self.weighting,
            "noise_std": _json_num(self.noise_std),
            "noise_relative": _json_num(self.noise_relative),
            "noise_std_rotation": _json_num(self.noise_std_rotation),
            "units": {"joint_stiffness": "N·m/rad (revolute) or N/m (prismatic)",
                      "compliance": "rad/(N·m) or m/N", "residual_rms": "m",
                      "link_scale": "-", "noise_std": "m", "noise_relative": "-",
                      "noise_std_rotation": "rad"},
        }

    def table(self) -> str:
        """A readable table with units."""
        pct = f"{100 * self.confidence:g} %"
        lines = [
            f"joint stiffness of {self.robot} identified at frame {self.frame!r} "
            f"({self.components}; {int(self.used.sum())} of {self.used.size} samples)",
            f"  {'joint':<12}{'stiffness':>13}{'std error':>13}   {pct + ' interval':<27}unit",
        ]
        units = self.stiffness_units or ("N·m/rad",) * len(self.joint_names)
        for j, name in enumerate(self.joint_names):
            k, se = self.stiffness[j], self.stiffness_std_error[j]
            lo, hi = self.stiffness_interval[j]
            if name in self.unidentifiable:
                lines.append(f"  {name:<12}{'—':>13}{'—':>13}   {'not identifiable':<27}"
                             f"{units[j]}")
                continue
            if name in self.nonpositive:
                lines.append(f"  {name:<12}{'c ≤ 0':>13}{'—':>13}   "
                             f"{f'[{lo:.4g}, {hi:.4g}]':<27}{units[j]}")
                continue
            lines.append(f"  {name:<12}{k:>13.4g}{se:>13.3g}   {f'[{lo:.4g}, {hi:.4g}]':<27}"
                         f"{units[j]}")
        for name, mu, se in zip(self.link_names, self.link_scale, self.link_scale_std_error,
                                strict=True):
            val = "not identifiable" if name in self.unidentifiable else f"{mu:.4g} ± {se:.2g}"
            lines.append(f"  {name:<24} compliance multiplier {val} [-]")
        cond = "inf" if math.isinf(self.condition) else f"{self.condition:.4g}"
        lines.append(f"rank {self.rank} of {self.n_parameters}, condition number {cond} "
                     "(columns scaled to unit norm), "
                     f"residual RMS {self.residual_rms * 1e3:.4g} mm, "
                     f"mean error {self.mean_error * 1e3:.4g} mm")
        if self.dropped:
            lines.append("dropped as outliers: samples " + ", ".join(self.dropped_labels)
                         + (f" (CSV rows {', '.join(map(str, self.dropped_rows))})"
                            if any(self.dropped_rows) else ""))
        for name, why in self.unidentifiable.items():
            lines.append(f"not identifiable: {name}: {why}")
        for name in self.nonpositive:
            lines.append(f"compliance of {name} estimated ≤ 0 (unphysical): no stiffness given")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()
