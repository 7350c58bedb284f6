"""A kinematic state: a checked configuration with fresh Pinocchio kinematics.

Users never call Pinocchio in a given order: :class:`KinematicState` copies the model's data,
runs forward kinematics, joint Jacobians and frame placements once, and answers queries.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pinocchio as pin

from .errors import InputError, JointLimitWarning
from .frames import as_reference_frame, to_pinocchio
from .robot import Robot

__all__ = ["KinematicState", "as_configuration", "as_wrench"]


def as_configuration(robot: Robot, q, *, warn_limits: bool = True) -> np.ndarray:
    """Check a configuration and return it as a read-only ``(nq,)`` array.

    Parameters
    ----------
    q : array-like
        Either ``nq`` values (Pinocchio's configuration: a continuous joint takes
        ``(cos θ, sin θ)``), or, when the robot has continuous joints (``nq != nv``), ``nv`` joint
        coordinates [rad or m] that are mapped to a configuration.

    Raises :class:`InputError` for a wrong length or values that are not finite numbers
    (NaN, inf, or beyond the float range such as ``10**400``), :class:`NoMovableJoints` for a
    robot without movable joints; warns (:class:`JointLimitWarning`) when a joint is outside
    its URDF limits.
    """
    try:
        arr = np.array(q, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"q must be a list of numbers, got {_short(q)}") from None
    except OverflowError:
        raise InputError(f"q holds a number beyond the float range (about 1.8e308): "
                         f"{_short(q)}") from None
    model = robot.model
    if model.nv == 0:
        robot.result_frame()  # raises NoMovableJoints: Pinocchio has nothing to compute
    if arr.size == model.nq:
        cfg = arr.copy()
    elif arr.size == model.nv and model.nq != model.nv:
        if not np.all(np.isfinite(arr)):
            raise InputError(f"q holds non-finite values (NaN or inf): {arr.tolist()}")
        cfg = pin.integrate(model, pin.neutral(model), arr)
    else:
        accepted = f"{model.nq}" if model.nq == model.nv else f"{model.nq} (or {model.nv} angles)"
        raise InputError(
            f"q has {arr.size} values but robot {robot.name!r} needs {accepted}, one per joint "
            f"({', '.join(robot.joint_names)})"
        )
    if not np.all(np.isfinite(cfg)):
        raise InputError(f"q holds non-finite values (NaN or inf): {arr.tolist()}")
    for j in robot.joints:
        if j.kind == "continuous":
            c, s = cfg[j.idx_q], cfg[j.idx_q + 1]
            n = math.hypot(c, s)
            if abs(n - 1.0) > 1e-6:
                raise InputError(
                    f"continuous joint {j.name!r} takes (cos θ, sin θ) with unit norm; got "
                    f"({c}, {s}). Pass {model.nv} angles instead to avoid this."
                )
        elif warn_limits and not (j.lower - 1e-9 <= cfg[j.idx_q] <= j.upper + 1e-9):
            warnings.warn(
                f"joint {j.name!r} at {cfg[j.idx_q]:.6g} {j.position_unit} is outside its limits "
                f"[{j.lower:.6g}, {j.upper:.6g}]",
                JointLimitWarning,
                stacklevel=3,
            )
    cfg.setflags(write=False)
    return cfg


def _short(value, n: int = 120) -> str:
    text = repr(value)
    return text if len(text) <= n else text[:n] + "…"


def as_wrench(wrench) -> np.ndarray:
    """Check a wrench ``[fx, fy, fz, mx, my, mz]`` [N, N·m]; read-only ``(6,)`` array."""
    try:
        arr = np.array(wrench, dtype=float).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise InputError(
            "wrench must be 6 finite numbers [fx, fy, fz, mx, my, mz] in N and N·m, got "
            f"{_short(wrench)}"
        ) from None
    if arr.size != 6:
        raise InputError(
            f"wrench has {arr.size} values; give 6 [fx, fy, fz, mx, my, mz] in N and N·m"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(f"wrench holds non-finite values (NaN or inf): {arr.tolist()}")
    arr.setflags(write=False)
    return arr


class KinematicState:
    """Placements and Jacobians of a robot at one configuration.

    Parameters
    ----------
    robot : Robot
    q : array-like
        Configuration (see :func:`as_configuration`).

    Attributes
    ----------
    q : ndarray
        The configuration (read-only).
    """

    def __init__(self, robot: Robot, q, *, warn_limits: bool = True):
        self.robot = robot
        self.q = as_configuration(robot, q, warn_limits=warn_limits)
        model = robot.model
        self._data = model.createData()
        pin.computeJointJacobians(model, self._data, self.q)  # includes forward kinematics
        pin.updateFramePlacements(model, self._data)

    def frame_jacobian(self, frame: str, reference_frame="LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """Frame Jacobian ``J`` (6, nv) with ``δx = J δq`` [m, rad per rad or m].

        ``δx`` is ``[linear; angular]`` at ``frame``'s origin, in ``reference_frame``.
        """
        fid = self.robot.frame_id(frame)
        rf = to_pinocchio(as_reference_frame(reference_frame))
        J = pin.getFrameJacobian(self.robot.model, self._data, fid, rf)
        # eigenpy returns a 6x1 matrix as a 1-D array: keep (6, nv) always
        return np.array(J, copy=True).reshape(6, self.robot.nv)

    def joint_jacobian(self, joint_id: int) -> np.ndarray:
        """Jacobian (6, nv) of joint ``joint_id``'s frame origin, world axes
        (LOCAL_WORLD_ALIGNED)."""
        J = pin.getJointJacobian(self.robot.model, self._data, joint_id,
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return np.array(J, copy=True).reshape(6, self.robot.nv)

    def frame_placement(self, frame: str) -> pin.SE3:
        """Placement of ``frame`` in the world (base) frame (a copy)."""
        return pin.SE3(self._data.oMf[self.robot.frame_id(frame)])

    def joint_placement(self, joint_id: int) -> pin.SE3:
        """Placement of joint ``joint_id``'s frame in the world (a copy)."""
        return pin.SE3(self._data.oMi[joint_id])
