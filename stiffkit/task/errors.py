"""Errors of the task-space tools (all :class:`~stiffkit.errors.InputError`, one line each)."""

from __future__ import annotations

from ..errors import InputError

__all__ = ["UnreachableTarget", "NoSolutionInLimits", "PathNotFollowable", "PathFileError"]


class UnreachableTarget(InputError):
    """No IK start reached the target; ``distance`` [m] and ``angle`` [rad] say how close the
    best one came."""

    def __init__(self, message: str, *, distance: float = float("nan"),
                 angle: float = float("nan")):
        super().__init__(message)
        self.distance = distance
        self.angle = angle


class NoSolutionInLimits(InputError):
    """The target is reachable, but no solution meets the joint limits (with their margin),
    the smallest singular value or the free-angle range asked for."""


class PathNotFollowable(InputError):
    """No posture sequence reaches every waypoint within the joint-step bound; ``waypoint`` is
    the first one that cannot be reached and ``needed`` the smallest step [rad or m] that
    would do (None when the waypoint itself has no feasible posture)."""

    def __init__(self, message: str, *, waypoint: int, needed: float | None = None):
        super().__init__(message)
        self.waypoint = waypoint
        self.needed = needed


class PathFileError(InputError):
    """A path CSV is malformed: a missing column or unit, a value that is not a number."""
