"""Frozen result objects: every result carries its matrix, frame, reference frame and inputs."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._arrays import readonly as _readonly
from .core.compliance import ERROR_WARN, stiffness_from_compliance, stiffness_from_factor
from .errors import SingularStiffness, StiffnessAccuracyWarning

__all__ = ["CartesianStiffness", "Deflection", "UNITS"]

#: Units of the 6x6 blocks and 6-vectors of results ([linear; angular]).
UNITS = {
    "stiffness": [["N/m", "N/rad"], ["N·m/m", "N·m/rad"]],
    "compliance": [["m/N", "m/(N·m)"], ["rad/N", "rad/(N·m)"]],
    "deflection": ["m", "m", "m", "rad", "rad", "rad"],
    "wrench": ["N", "N", "N", "N·m", "N·m", "N·m"],
    "q": "rad (revolute) or m (prismatic)",
}




def _digits(error: float) -> int:
    """Correct significant digits for a relative error."""
    return max(0, int(np.floor(-np.log10(error))))


@dataclass(frozen=True)
class CartesianStiffness:
    r"""Cartesian compliance (and stiffness, where it exists) at one frame and configuration.

    ``δx = C w`` and ``w = K δx`` with ``δx = [δp; δφ]`` [m, rad] and ``w = [f; m]`` [N, N·m]
    at ``frame``'s origin, expressed in ``reference_frame`` (see :mod:`stiffkit.frames`).

    Attributes
    ----------
    compliance : ndarray (6, 6)
        ``C`` [m/N, m/(N·m); rad/N, rad/(N·m)].
    rank : int
        Numerical rank of ``C`` (6 where ``K`` exists).
    frame : str
    reference_frame : str
        ``"LOCAL_WORLD_ALIGNED"`` or ``"LOCAL"``.
    q : ndarray (nq,)
        Configuration [rad or m].
    method : str
        ``joints``, ``vjm``, ``msa`` or ``components``.
    robot : str
        Robot name.
    details : dict
        Method-specific extras (e.g. the joint compliances used).
    factor : ndarray (6, m) or None
        A factor ``A`` of the compliance, ``C = A Aᵀ``, from which ``K`` is computed
        (:func:`stiffkit.core.compliance.stiffness_from_factor`: it keeps its digits however
        widely the stiffnesses spread); set by ``joints`` and ``vjm`` where ``C`` is
        ill-conditioned (:func:`stiffkit.core.compliance.rank_and_error`), else None.
    stiffness_error : float or None
        Estimated relative error of ``K`` [-] (normwise, angular rows scaled by the robot's
        length; :func:`stiffkit.core.compliance.rank_and_error`); None when not estimated.
        Reading ``stiffness`` issues a :class:`StiffnessAccuracyWarning` above 1e-8.
    """

    compliance: np.ndarray
    rank: int
    frame: str
    reference_frame: str
    q: np.ndarray
    method: str
    robot: str = ""
    details: dict = field(default_factory=dict, compare=False, repr=False)
    factor: np.ndarray | None = field(default=None, kw_only=True, compare=False, repr=False)
    stiffness_error: float | None = field(default=None, kw_only=True, compare=False)
    _K: np.ndarray | None = field(init=False, default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        C = _readonly(self.compliance)
        if C.shape != (6, 6):
            raise ValueError(f"compliance must be 6x6, got {C.shape}")
        object.__setattr__(self, "compliance", C)
        object.__setattr__(self, "q", _readonly(self.q))
        if self.factor is not None:
            object.__setattr__(self, "factor", _readonly(self.factor))
        if self.rank == 6:
            # a loaded tangent compliance is non-symmetric under a world-fixed moment: keep it
            if self.details.get("loaded"):
                K = np.linalg.inv(C)
            elif self.factor is not None:
                K = stiffness_from_factor(self.factor)
            else:
                K = stiffness_from_compliance(C)
            object.__setattr__(self, "_K", _readonly(K))

    @property
    def has_stiffness(self) -> bool:
        """True when the compliance has full rank, so ``stiffness`` exists."""
        return self.rank == 6

    @property
    def stiffness(self) -> np.ndarray:
        """``K = C⁻¹`` [N/m, N/rad; N·m/m, N·m/rad].

        Raises :class:`SingularStiffness` when ``C`` is rank-deficient (fewer than six compliant
        directions, or a singular pose): read ``compliance`` instead.
        """
        if not self.has_stiffness:
            raise SingularStiffness(
                f"the Cartesian stiffness at {self.frame!r} does not exist: the compliance has "
                f"rank {self.rank} < 6 (only {self.rank} compliant directions with method "
                f"{self.method!r}). Use .compliance, or model more compliances (links, bearings)",
                rank=self.rank,
                compliance=self.compliance,
            )
        if self.stiffness_error is not None and self.stiffness_error > ERROR_WARN:
            warnings.warn(
                f"the Cartesian stiffness at {self.frame!r} (method {self.method!r}) is "
                f"inverted from an ill-conditioned compliance: estimated relative error "
                f"{self.stiffness_error:.1e} (about {_digits(self.stiffness_error)} correct "
                "digits); method 'joints' or 'vjm' invert a factor of C and keep them",
                StiffnessAccuracyWarning, stacklevel=2)
        return self._K

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (``stiffness`` is None where it does not exist)."""
        return {
            "robot": self.robot,
            "method": self.method,
            "frame": self.frame,
            "reference_frame": self.reference_frame,
            "q": self.q.tolist(),
            "rank": self.rank,
            "stiffness": self.stiffness.tolist() if self.has_stiffness else None,
            "compliance": self.compliance.tolist(),
            "units": {k: UNITS[k] for k in ("stiffness", "compliance", "q")},
        }


@dataclass(frozen=True)
class Deflection:
    r"""Small compliant displacement of a frame under a wrench: ``δx = C w``.

    Attributes
    ----------
    displacement : ndarray (6,)
        ``δx = [δp; δφ]`` [m, rad] at ``frame``'s origin in ``reference_frame``.
    wrench : ndarray (6,)
        Applied wrench ``[f; m]`` [N, N·m] at ``frame``'s origin in ``reference_frame``.
    result : CartesianStiffness
        The compliance used.
    joint_torque : ndarray (nv,)
        ``τ = Jᵀ w`` [N·m or N] carried by each joint spring.
    joint_deflection : ndarray (nv,)
        ``δq = K_θ⁻¹ τ`` [rad or m].
    gravity : str or None
        Self-weight mode included (``lumped`` or ``distributed``), or None.
    """

    displacement: np.ndarray
    wrench: np.ndarray
    result: CartesianStiffness
    joint_torque: np.ndarray
    joint_deflection: np.ndarray
    gravity: str | None = None

    def __post_init__(self) -> None:
        for name in ("displacement", "wrench", "joint_torque", "joint_deflection"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    frame = property(lambda self: self.result.frame, doc="Frame of the displacement.")
    reference_frame = property(lambda self: self.result.reference_frame,
                               doc="Reference frame of displacement and wrench.")
    q = property(lambda self: self.result.q, doc="Configuration [rad or m].")
    method = property(lambda self: self.result.method, doc="Method used.")
    compliance = property(lambda self: self.result.compliance, doc="C (6x6).")
    stiffness = property(lambda self: self.result.stiffness, doc="K (6x6), where it exists.")
    rank = property(lambda self: self.result.rank, doc="Rank of C.")

    @property
    def translation(self) -> np.ndarray:
        """Translational part δp [m]."""
        return self.displacement[:3]

    @property
    def rotation(self) -> np.ndarray:
        """Rotational part δφ [rad]."""
        return self.displacement[3:]

    def to_dict(self) -> dict[str, Any]:
        out = self.result.to_dict()
        out.update(
            deflection=self.displacement.tolist(),
            wrench=self.wrench.tolist(),
            joint_torque=self.joint_torque.tolist(),
            joint_deflection=self.joint_deflection.tolist(),
            gravity=self.gravity,
        )
        out["units"] = dict(out["units"], deflection=UNITS["deflection"], wrench=UNITS["wrench"])
        return out
