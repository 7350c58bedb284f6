"""stiffkit: how much a robot bends under load, anywhere in its workspace.

Load any URDF into Pinocchio, add joint springs and link compliance from a TOML stiffness spec,
and get Cartesian stiffness matrices and compliant displacements::

    import numpy as np, stiffkit
    robot = stiffkit.load_robot("planar_2r")            # bundled, with its spec
    r = stiffkit.cartesian_stiffness(robot, np.radians([90, -90]))
    d = stiffkit.deflection(robot, np.radians([90, -90]), [1, 0, 0, 0, 0, 0])
    d.displacement                                       # [m, rad] at "tip", world axes
    ds = stiffkit.stiffness_map(robot, np.radians([[90, -90], [45, 30]]))  # needs [maps]

Units are SI; 6-vectors are [linear; angular]; results say their frame and reference frame.
"""

from . import task  # task space: IK, postures, paths, task maps (on the modules below)
from .errors import (
    FrameNotFound,
    FrameNotMoved,
    InputError,
    JointLimitWarning,
    JointNotFound,
    LinkNotFound,
    LoadedInstability,
    LoadedNotConverged,
    ModelTooLarge,
    ModelWarning,
    NoMovableJoints,
    NotImplementedMethod,
    RobotSourceError,
    SingularStiffness,
    SpecError,
    SpecMissing,
    StiffkitError,
    StiffnessAccuracyWarning,
    UrdfError,
)
from .frames import LOCAL, LOCAL_WORLD_ALIGNED
from .identification import (
    ExperimentPlan,
    IdentificationResult,
    MeasurementError,
    Measurements,
    identify_joint_stiffness,
    plan_experiment,
    read_measurements,
)
from .results import CartesianStiffness, Deflection
from .robot import Joint, Robot, load_robot
from .sources import bundled_models, example_robot_names
from .spec import Closure, JointSpec, LinkMatrix, LinkSpec, StiffnessSpec, load_spec
from .state import KinematicState
from .stiffness import cartesian_compliance, cartesian_stiffness, deflection

__version__ = "0.1.0"

#: Imported on first use so that ``import stiffkit`` stays light: ``stiffkit.stiffness_map``
#: (:func:`stiffkit.maps.stiffness_map`) and ``stiffkit.modal``, the vibration subpackage,
#: callable as ``stiffkit.modal(robot, q, ...)`` (see :mod:`stiffkit.modal`).
_LAZY = {"stiffness_map": ("maps", "stiffness_map"), "modal": ("modal", None),
         "ModalResult": ("modal", "ModalResult"),
         "first_frequency": ("modal", "first_frequency")}


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'stiffkit' has no attribute {name!r}")
    import importlib

    module, attr = _LAZY[name]
    mod = importlib.import_module(f".{module}", __name__)
    return mod if attr is None else getattr(mod, attr)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "load_robot",
    "Robot",
    "Joint",
    "KinematicState",
    "cartesian_stiffness",
    "cartesian_compliance",
    "deflection",
    "CartesianStiffness",
    "Deflection",
    "StiffnessSpec",
    "JointSpec",
    "LinkSpec",
    "LinkMatrix",
    "Closure",
    "load_spec",
    "bundled_models",
    "example_robot_names",
    "LOCAL",
    "LOCAL_WORLD_ALIGNED",
    "StiffkitError",
    "RobotSourceError",
    "UrdfError",
    "SpecError",
    "SpecMissing",
    "FrameNotFound",
    "JointNotFound",
    "LinkNotFound",
    "FrameNotMoved",
    "NoMovableJoints",
    "ModelTooLarge",
    "ModelWarning",
    "InputError",
    "SingularStiffness",
    "NotImplementedMethod",
    "JointLimitWarning",
    "StiffnessAccuracyWarning",
    "LoadedInstability",
    "LoadedNotConverged",
    "identify_joint_stiffness",
    "IdentificationResult",
    "Measurements",
    "MeasurementError",
    "read_measurements",
    "plan_experiment",
    "ExperimentPlan",
    "task",
    "stiffness_map",
    "modal",
    "ModalResult",
    "first_frequency",
]

