"""How sure is a prediction: the identified compliances' covariance carried to every output.

- :mod:`.spec_section`: the ``[uncertainty]`` section of a stiffness spec (and per-value
  ``*_std`` keys), which ``stiffkit identify -o`` writes and :func:`stiffkit.load_robot` reads;
- :mod:`.parameters`: the uncertain parameters of a robot (joint compliances, link and bearing
  multipliers) and the robot with other values;
- :mod:`.propagation`: the delta method and Monte Carlo for any output (:func:`propagate`);
- :mod:`.cartesian`: ``uncertainty=`` of :func:`stiffkit.deflection` and
  :func:`stiffkit.cartesian_stiffness` (:class:`UncertainDeflection`, :class:`UncertainStiffness`);
- :mod:`.intervals`: confidence and prediction intervals with the level stated;
- :mod:`.maps`: the standard deviation of the deflection and of ``k_min`` per map sample;
- :mod:`.task`: a confidence-bound posture objective (``ConfidenceBound``; the names
  ``compliance_ucb``, ``deflection_ucb``, ``k_min_lcb``) and the band along a path
  (``path_band``);
- :mod:`.modal`: the natural frequencies' standard deviation (``frequency_uncertainty``).
"""

from .intervals import check_level, interval, quantile
from .modal import frequency_uncertainty
from .parameters import ComplianceParameters, identified_robot
from .propagation import Propagation, delta_covariance, propagate, propagate_function
from .results import UncertainDeflection, UncertainStiffness, UncertaintyOptions
from .spec_section import SpecUncertainty

__all__ = [
    "SpecUncertainty",
    "ComplianceParameters",
    "identified_robot",
    "Propagation",
    "propagate",
    "propagate_function",
    "delta_covariance",
    "UncertaintyOptions",
    "UncertainDeflection",
    "UncertainStiffness",
    "check_level",
    "quantile",
    "interval",
    "frequency_uncertainty",
]
