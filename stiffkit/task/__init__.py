"""Task space: inverse kinematics with every branch, stiffness-optimal postures over the free
tool rotation, paths, offline compensation and task-space maps.

::

    import numpy as np, stiffkit
    from stiffkit.task import optimize_posture, pose_of, solve_ik

    robot = stiffkit.load_robot("fanuc_r2000ic")
    taught = np.radians([10, 20, -10, 30, -40, 20])
    target = pose_of(robot, taught)                     # 4x4: the drilling pose [m]
    solve_ik(robot, target).table()                     # every branch within the limits
    best = optimize_posture(robot, target, free_axis="z", objective="compliance",
                            reference=taught)           # compliance along the drill axis
    best.q, best.value, best.branch, best.improvement   # m/N; vs the taught posture

Everything sits on :func:`stiffkit.cartesian_stiffness` / :func:`stiffkit.deflection` and the
batched map kernel (:mod:`stiffkit.maps.compute`): no second copy of the stiffness arithmetic.
"""

from .compensation import Compensation, compensate
from .csvfiles import PathData, read_joints, read_path, write_joints
from .errors import NoSolutionInLimits, PathFileError, PathNotFollowable, UnreachableTarget
from .ik import IKResult, IKSolution, solve_ik
from .maps import TaskGrid, TaskSampler, task_map
from .objectives import (
    OBJECTIVES,
    CallableObjective,
    Compliance,
    Deflection,
    EffectiveMass,
    FirstFrequency,
    MinStiffness,
    Objective,
    Ratio,
    WeightedSum,
    make_objective,
    register_objective,
)
from .path import PathResult, plan_path
from .posture import BranchCurve, PostureResult, optimize_posture
from .targets import TaskTarget, as_target, pose_of

__all__ = [
    "solve_ik", "IKResult", "IKSolution",
    "optimize_posture", "PostureResult", "BranchCurve",
    "plan_path", "PathResult", "read_path", "PathData", "read_joints", "write_joints",
    "compensate", "Compensation",
    "task_map", "TaskGrid", "TaskSampler",
    "Objective", "Compliance", "Deflection", "MinStiffness", "EffectiveMass", "FirstFrequency",
    "Ratio",
    "WeightedSum", "CallableObjective", "make_objective", "register_objective", "OBJECTIVES",
    "TaskTarget", "as_target", "pose_of",
    "UnreachableTarget", "NoSolutionInLimits", "PathNotFollowable", "PathFileError",
]
