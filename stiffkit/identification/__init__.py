"""Joint stiffness identification from measured deflections, and the experiments to measure.

- :func:`read_measurements` reads a CSV of configurations, wrenches and measured displacements
  (:mod:`.measurements` describes the format);
- :func:`identify_joint_stiffness` fits the joint compliances (and optionally link compliance
  multipliers) by linear least squares, with standard errors, confidence intervals, rank,
  condition number and the parameters the data cannot identify (:mod:`.fit`);
- :func:`plan_experiment` chooses configurations and loads that make that fit well conditioned
  (:mod:`.design`) and writes the CSV template to fill in;
- :func:`identified_spec_toml` writes the robot's spec with the identified values and their
  covariance (``[uncertainty]``, :mod:`stiffkit.uncertainty`);
- :func:`cross_validate` (:mod:`.crossval`): out-of-sample errors and prediction-interval
  coverage; :func:`residual_diagnostics` (:mod:`.diagnostics`): leverage, Cook's distance, a
  test for noise growing with the deflection; :func:`compare_plans` (:mod:`.ioptimal`): D- and
  I-optimal plans and the band each leaves where the robot will work.

Wrenches and displacements are at the measured frame's origin in world axes
(``LOCAL_WORLD_ALIGNED``); SI units throughout.
"""

from .crossval import CrossValidation, cross_validate
from .design import ExperimentPlan, axis_loads, plan_experiment
from .diagnostics import Diagnostics, residual_diagnostics
from .fit import identify_joint_stiffness
from .ioptimal import PlanComparison, compare_plans
from .measurements import MeasurementError, Measurements, measurements_template, read_measurements
from .observation import Observation, observation_matrix
from .result import IdentificationResult
from .spec_writer import identified_spec_toml

__all__ = [
    "identify_joint_stiffness",
    "IdentificationResult",
    "read_measurements",
    "Measurements",
    "MeasurementError",
    "measurements_template",
    "observation_matrix",
    "Observation",
    "plan_experiment",
    "ExperimentPlan",
    "axis_loads",
    "identified_spec_toml",
    "cross_validate",
    "CrossValidation",
    "residual_diagnostics",
    "Diagnostics",
    "compare_plans",
    "PlanComparison",
]
