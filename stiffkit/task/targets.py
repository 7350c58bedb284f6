r"""Task targets: the desired world pose of a frame, with an optional free rotation axis.

A target ``T = (R_d, p_d)`` is the placement of the frame in the world (base) frame: a 4x4
homogeneous matrix or a ``pinocchio.SE3``. With a free axis ``a`` (a unit vector in the frame's
own coordinates, or ``"x"``, ``"y"``, ``"z"``) the rotation about that axis is free (a 5-DoF
task, e.g. drilling or milling with a spindle); the frame's orientation at free angle ``φ`` is

.. math:: R(\varphi) = R_d\, \mathrm{Rot}(a, \varphi),

so ``φ = 0`` is the orientation given and the tool axis ``R_d a`` (world) is the same for every
``φ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .rotations import check_rotation, rotation_about

__all__ = ["TaskTarget", "as_target", "as_free_axis", "as_free_range", "pose_of", "AXES"]

#: Names accepted for a free axis: the frame's own x, y and z axes.
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def as_free_axis(free_axis) -> np.ndarray | None:
    """``None``, or the free axis as a unit 3-vector in the frame's coordinates.

    Accepts ``"x"``, ``"y"``, ``"z"`` or 3 numbers of unit norm (to 1e-6); anything else is an
    :class:`InputError` that says what is valid.
    """
    if free_axis is None:
        return None
    if isinstance(free_axis, str):
        key = free_axis.strip().lower()
        if key not in AXES:
            raise InputError(f"free axis {free_axis!r} is not one of x, y, z (the frame's own "
                             "axes) nor a unit vector")
        return readonly(np.array(AXES[key]))
    try:
        a = np.array(free_axis, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"free axis must be 'x', 'y', 'z' or a unit 3-vector, got "
                         f"{free_axis!r}") from None
    if a.size != 3 or not np.all(np.isfinite(a)):
        raise InputError(f"free axis must be 'x', 'y', 'z' or a unit 3-vector, got {free_axis!r}")
    n = float(np.linalg.norm(a))
    if abs(n - 1.0) > 1e-6:
        raise InputError(f"free axis {a.tolist()} is not a unit vector (norm {n:.9g}); give "
                         "'x', 'y', 'z' or a vector of norm 1 in the frame's coordinates")
    return readonly(a / n)


def as_free_range(free_range) -> tuple[float, float] | None:
    """``None`` (the whole circle) or ``(lower, upper)`` [rad] with ``upper - lower`` in
    ``(0, 2π]``."""
    if free_range is None:
        return None
    try:
        lo, hi = (float(v) for v in free_range)
    except (TypeError, ValueError):
        raise InputError(f"free_range must be (lower, upper) in rad, got {free_range!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"free_range must be finite with lower < upper [rad], got {free_range!r}")
    if hi - lo > 2 * math.pi + 1e-12:
        raise InputError(f"free_range spans {hi - lo:.6g} rad, more than a full turn (2π); give "
                         "at most 2π or None for the whole circle")
    return lo, hi


def _placement(target) -> np.ndarray:
    if hasattr(target, "homogeneous"):  # pinocchio.SE3
        M = np.array(target.homogeneous, dtype=float)
    else:
        try:
            M = np.array(target, dtype=float)
        except (TypeError, ValueError):
            raise InputError("target must be a 4x4 homogeneous matrix or a pinocchio.SE3, got "
                             f"{type(target).__name__}") from None
    if M.shape != (4, 4) or not np.all(np.isfinite(M)):
        raise InputError(f"target must be a finite 4x4 homogeneous matrix [m], got shape "
                         f"{M.shape}")
    if np.max(np.abs(M[3] - [0.0, 0.0, 0.0, 1.0])) > 1e-12:
        raise InputError(f"target's last row must be [0, 0, 0, 1], got {M[3].tolist()}")
    check_rotation(M[:3, :3], "target rotation")
    return M


@dataclass(frozen=True)
class TaskTarget:
    """A desired world pose of a frame, with an optional free rotation axis.

    Attributes
    ----------
    placement : ndarray (4, 4)
        Frame → world [m]; ``φ = 0`` of the free rotation.
    free_axis : ndarray (3,) or None
        Unit axis in the frame's coordinates about which the rotation is free.
    free_range : (float, float) or None
        Allowed free angles [rad] (None: the whole circle).
    """

    placement: np.ndarray
    free_axis: np.ndarray | None = None
    free_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "placement", readonly(_placement(self.placement)))
        object.__setattr__(self, "free_axis", as_free_axis(self.free_axis))
        object.__setattr__(self, "free_range", as_free_range(self.free_range))
        if self.free_range is not None and self.free_axis is None:
            raise InputError("free_range needs a free axis (free_axis='x', 'y', 'z' or a vector)")

    @property
    def position(self) -> np.ndarray:
        """Target position of the frame origin in the world [m]."""
        return self.placement[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        """Target orientation (frame → world) at ``φ = 0``."""
        return self.placement[:3, :3]

    @property
    def axis_world(self) -> np.ndarray | None:
        """The free axis in world coordinates (the tool axis), or None."""
        return None if self.free_axis is None else self.rotation @ self.free_axis

    @property
    def dof(self) -> int:
        """Constrained degrees of freedom: 6, or 5 with a free axis."""
        return 6 if self.free_axis is None else 5

    def rotation_at(self, phi) -> np.ndarray:
        """Orientations (..., 3, 3) at free angles ``phi`` (...) [rad] (the target's own at 0)."""
        phi = np.asarray(phi, dtype=float)
        if self.free_axis is None:
            return np.broadcast_to(self.rotation, phi.shape + (3, 3)).copy()
        return self.rotation @ rotation_about(self.free_axis, phi)

    def placement_at(self, phi: float) -> np.ndarray:
        """The 4x4 target at free angle ``phi`` [rad]."""
        M = np.array(self.placement)
        M[:3, :3] = self.rotation_at(phi)
        return M


def as_target(target, free_axis=None, free_range=None) -> TaskTarget:
    """A :class:`TaskTarget` from a 4x4 matrix, a ``pinocchio.SE3`` or a TaskTarget."""
    if isinstance(target, TaskTarget):
        if free_axis is None and free_range is None:
            return target
        return TaskTarget(target.placement, free_axis, free_range)
    return TaskTarget(target, free_axis, free_range)


def pose_of(robot, q, frame: str | None = None) -> np.ndarray:
    """The 4x4 world pose of ``frame`` (default: the tip) at configuration ``q`` [m]."""
    from ..state import KinematicState

    frame = robot.tip_frame if frame is None else frame
    return np.array(KinematicState(robot, q, warn_limits=False).frame_placement(frame).homogeneous)
