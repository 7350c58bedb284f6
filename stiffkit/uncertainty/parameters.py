r"""The uncertain compliance parameters of a robot: names, nominal values, covariance.

A robot's spec carries :class:`~stiffkit.uncertainty.spec_section.SpecUncertainty`;
:class:`ComplianceParameters` resolves it against the robot: the nominal value of a joint
parameter is the spec's compliance ``c = 1/k`` [rad/(N·m) or m/N], of a multiplier ``μ = 1``.
:meth:`ComplianceParameters.robot_with` gives the robot with other parameter values — every
output stiffkit computes from a robot can then be sampled (Monte Carlo) or differentiated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .._arrays import readonly as _readonly
from ..core.materials import Material
from ..errors import InputError, SpecMissing
from ..robot import Robot
from .spec_section import SpecUncertainty, parameter_kind

__all__ = ["ComplianceParameters", "identified_robot"]


@dataclass(frozen=True, eq=False)
class ComplianceParameters:
    """The uncertain compliance parameters of ``robot`` (module docstring).

    Attributes
    ----------
    robot : Robot
    names : tuple of str
        Joint names (compliance [rad/(N·m) or m/N]), ``"link X"``, ``"matrix X"``,
        ``"bearing J"`` (multipliers [-]).
    nominal : ndarray (P,)
        Their values in the spec (``1/k``; 1 for multipliers).
    covariance : ndarray (P, P)
    uncertainty : SpecUncertainty
        What the spec gives (noise, degrees of freedom, source).
    """

    robot: Robot
    names: tuple[str, ...]
    nominal: np.ndarray
    covariance: np.ndarray
    uncertainty: SpecUncertainty

    def __post_init__(self) -> None:
        for key in ("nominal", "covariance"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))

    @classmethod
    def of(cls, robot: Robot, uncertainty: SpecUncertainty | None = None
           ) -> ComplianceParameters:
        """The parameters of ``robot``'s spec (or of ``uncertainty``, checked against it).

        Raises :class:`SpecMissing` when neither gives an uncertainty.
        """
        if not isinstance(robot, Robot):
            raise InputError(f"expected a Robot from stiffkit.load_robot, got "
                             f"{type(robot).__name__}")
        spec = robot.spec
        if uncertainty is None:
            uncertainty = None if spec is None else spec.uncertainty
        if uncertainty is None:
            raise SpecMissing(
                f"the stiffness spec of {robot.name!r} gives no uncertainty: identify it "
                "(`stiffkit identify ROBOT --measurements FILE.csv -o SPEC.toml` writes the "
                "covariance) or give stiffness_std = <N·m/rad> per joint (see "
                "stiffkit.uncertainty.spec_section)"
            )
        if not isinstance(uncertainty, SpecUncertainty):
            raise InputError(f"uncertainty must be a SpecUncertainty, got "
                             f"{type(uncertainty).__name__}")
        if spec is None:
            raise SpecMissing(f"robot {robot.name!r} has no stiffness spec")
        uncertainty.check_against(spec.joints, spec.links)
        nominal = np.array([1.0 / spec.joints[o].stiffness if k == "joint" else 1.0
                            for k, o in map(parameter_kind, uncertainty.parameters)])
        return cls(robot, uncertainty.parameters, nominal, uncertainty.covariance, uncertainty)

    # ------------------------------------------------------------------ views
    def __len__(self) -> int:
        return len(self.names)

    @property
    def std(self) -> np.ndarray:
        """Standard deviation of each parameter (P,)."""
        return np.sqrt(np.diag(self.covariance))

    @property
    def units(self) -> tuple[str, ...]:
        """Unit of each parameter."""
        out = []
        for kind, owner in map(parameter_kind, self.names):
            if kind == "joint":
                j = self.robot.joint(owner)
                out.append("m/N" if j.kind == "prismatic" else "rad/(N·m)")
            else:
                out.append("-")
        return tuple(out)

    def joint_columns(self) -> list[tuple[int, int]]:
        """``(parameter index, nv index)`` of the joint parameters."""
        return [(p, self.robot.joint(o).idx_v) for p, (k, o)
                in enumerate(map(parameter_kind, self.names)) if k == "joint"]

    # ------------------------------------------------------------------ other values
    def robot_with(self, theta) -> Robot:
        """The robot with parameter values ``theta`` (P,): joint stiffness ``1/θ``, link E and
        G divided by ``θ``, a link matrix's compliance times ``θ``, bearing stiffness ``/θ``.

        Raises :class:`InputError` for a value that is not positive (no physical spring).
        """
        theta = np.asarray(theta, dtype=float).reshape(-1)
        if theta.shape != (len(self.names),):
            raise InputError(f"expected {len(self.names)} parameter values "
                             f"({', '.join(self.names)}), got {theta.size}")
        bad = [n for n, v in zip(self.names, theta, strict=True)
               if not (v > 0 and math.isfinite(v))]
        if bad:
            raise InputError(f"parameter value(s) of {', '.join(bad)} are not finite and "
                             "positive: no physical compliance")
        spec = self.robot.spec
        joints, links = dict(spec.joints), dict(spec.links)
        for name, v in zip(self.names, theta, strict=True):
            kind, owner = parameter_kind(name)
            if kind == "joint":
                joints[owner] = replace(joints[owner], stiffness=1.0 / v)
            elif kind == "bearing":
                js = joints[owner]
                joints[owner] = replace(js, **{k: getattr(js, k) / v for k in
                                               ("tilt", "radial", "axial")
                                               if getattr(js, k) is not None})
            elif kind == "link":
                ls = links[owner]
                m = ls.material
                links[owner] = replace(ls, material=Material(f"{m.name}/{v:.6g}", m.E / v,
                                                             m.G / v, m.density))
            else:
                ls = links[owner]
                lm = ls.matrix
                scaled = lm.matrix * v if lm.kind == "compliance" else lm.matrix / v
                links[owner] = replace(ls, matrix=replace(lm, matrix=scaled))
        return self.robot.with_spec(replace(spec, joints=joints, links=links, uncertainty=None))


def identified_robot(robot: Robot, result) -> Robot:
    """``robot`` with the identified spec of ``result`` (an
    :class:`~stiffkit.identification.IdentificationResult`), its covariance included: the spec
    ``stiffkit identify -o`` writes, parsed back."""
    from ..identification.spec_writer import identified_spec_toml
    from ..spec import StiffnessSpec

    text = identified_spec_toml(robot, result)
    return robot.with_spec(StiffnessSpec.from_toml(text, source=None))
