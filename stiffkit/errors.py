"""Exceptions raised by stiffkit.

Every error stiffkit raises on purpose derives from :class:`StiffkitError`, so a caller can
catch them all at once; the command line turns them into a one-line message and exit code 2.
Messages name what is wrong and list what would be valid.
"""

from __future__ import annotations

__all__ = [
    "StiffkitError",
    "RobotSourceError",
    "UrdfError",
    "SpecError",
    "SpecMissing",
    "NameNotFound",
    "FrameNotFound",
    "JointNotFound",
    "LinkNotFound",
    "FrameNotMoved",
    "NoMovableJoints",
    "ModelTooLarge",
    "InputError",
    "SingularStiffness",
    "SingularStructure",
    "LoadedInstability",
    "LoadedNotConverged",
    "NotImplementedMethod",
    "MissingInertia",
    "MissingExtra",
    "JointLimitWarning",
    "ClosureIgnoredWarning",
    "StiffnessAccuracyWarning",
    "ModelWarning",
]


class StiffkitError(Exception):
    """Base class of every error stiffkit raises on purpose."""


class RobotSourceError(StiffkitError):
    """The robot source is neither an existing file, URDF text, a bundled name nor an
    example-robot-data name."""


class UrdfError(StiffkitError):
    """The file is not XML, not URDF, or describes something that is not a kinematic tree."""


class SpecError(StiffkitError):
    """A stiffness spec (TOML) is malformed or holds an invalid value."""


class SpecMissing(StiffkitError):
    """A computation needs stiffness values that the robot's spec does not give."""


class NameNotFound(StiffkitError, KeyError):
    """A joint, link or frame name does not exist in the model."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class FrameNotFound(NameNotFound):
    """A frame name does not exist in the model."""


class JointNotFound(NameNotFound):
    """A joint name does not exist in the model."""


class LinkNotFound(NameNotFound):
    """A link name does not exist in the model."""


class InputError(StiffkitError, ValueError):
    """A numeric input (configuration, wrench, option) has the wrong shape or value."""


class FrameNotMoved(InputError):
    """The result frame is fixed to the base: no joint moves it, so its compliance would be an
    all-zero matrix. The message lists the end frames that joints do move."""


class NoMovableJoints(StiffkitError):
    """The model has no movable joint (every joint is fixed, or a floating root that stiffkit
    locks): nothing can deflect at a joint."""


class ModelTooLarge(UrdfError):
    """The model is beyond what stiffkit (and Pinocchio under it) can load safely: too many
    links for Pinocchio's recursive builder, or too many movable joints for the memory of
    Pinocchio's ``Data`` (about 64·nv³ bytes)."""


class SingularStiffness(StiffkitError):
    """The Cartesian stiffness does not exist because the compliance is rank-deficient."""

    def __init__(self, message: str, *, rank: int | None = None, compliance=None):
        super().__init__(message)
        self.rank = rank
        self.compliance = compliance


class SingularStructure(StiffkitError):
    """A structure (MSA model) is a mechanism: its stiffness matrix is singular."""

    def __init__(self, message: str, *, free_dofs=None):
        super().__init__(message)
        self.free_dofs = free_dofs


class LoadedInstability(StiffkitError):
    """The loaded equilibrium is unstable: ``K_t`` stops being positive definite (buckling,
    snap-through). Attributes: ``load_factor`` (first unstable or limit ``λ``),
    ``last_stable`` (``λ`` of the last stable equilibrium), ``min_eigenvalue`` (spring-normalised).
    """

    def __init__(self, message: str, *, load_factor: float, last_stable: float,
                 min_eigenvalue: float):
        super().__init__(message)
        self.load_factor = load_factor
        self.last_stable = last_stable
        self.min_eigenvalue = min_eigenvalue


class LoadedNotConverged(StiffkitError):
    """Newton's method found no equilibrium. Attributes: ``residual_norm``, ``load_factor``."""

    def __init__(self, message: str, *, residual_norm: float, load_factor: float):
        super().__init__(message)
        self.residual_norm = residual_norm
        self.load_factor = load_factor


class NotImplementedMethod(StiffkitError):
    """A method or option that is specified but not implemented yet."""


class MissingInertia(StiffkitError):
    """A modal computation needs inertia that the model does not have (a joint that moves no
    mass: its mass matrix is singular)."""


class MissingExtra(StiffkitError, ImportError):
    """An optional dependency is missing; the message names the extra to install."""


class ClosureIgnoredWarning(UserWarning):
    """A method that sees only the URDF tree (``joints``, ``vjm``) ignores the spec's loop
    closures; use method ``msa`` for closed loops."""


class ModelWarning(UserWarning):
    """The model loaded, with a caveat worth knowing: a message of the URDF parser, a mimic joint
    loaded as an independent joint, a joint locked by stiffkit, an inertia that is not
    physical."""


class JointLimitWarning(UserWarning):
    """A configuration lies outside the joint limits of the URDF (a warning, not an error)."""


class StiffnessAccuracyWarning(UserWarning):
    """``K = C⁻¹`` loses digits: the compliance is so ill-conditioned (and the method knows no
    factor of it to invert instead) that the estimated relative error of ``K`` exceeds 1e-8.
    The message gives the estimate; ``CartesianStiffness.stiffness_error`` holds it."""
