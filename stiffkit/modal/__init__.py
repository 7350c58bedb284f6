"""Vibration: natural frequencies, mode shapes and the tool-point frequency response.

``stiffkit.modal`` is this subpackage and, called, the function :func:`modal`:
``stiffkit.modal(robot, q, ...)`` is ``stiffkit.modal.modal(robot, q, ...)``.

The same stiffness as :func:`stiffkit.cartesian_stiffness` (methods ``joints``, ``vjm``,
``msa``) with the robot's inertia gives its natural frequencies at any configuration::

    import stiffkit
    robot = stiffkit.load_robot("ur5")
    r = stiffkit.modal(robot, [0, -1.2, 1.5, -1.9, -1.57, 0], method="vjm", damping=0.03)
    r.frequencies                       # [Hz], ascending
    r.tool_shapes[:, 0]                 # first mode's tool twist [m, rad], unit modal mass
    r.effective_masses[0]               # [kg, kg·m²] at the tool, per direction
    H = r.frequency_response(fmin=1, fmax=500)   # 6x6 receptance [m/N, ...]
    H.plot(); H.dynamic_stiffness("z")            # Bode plot; 1/|H_zz| [N/m]

- :func:`modal` / :class:`ModalResult` (:mod:`.api`, :mod:`.result`): the undamped modes
  (:mod:`.eigen`), mass models (:mod:`.bodies`, :mod:`.beam_mass`), damping (:mod:`.damping`);
- :class:`FrequencyResponse` (:mod:`.frf`): receptance, dynamic stiffness, Bode plots;
- :func:`first_frequency`: a scalar for posture objectives; :func:`first_frequency_map` and
  the ``first_frequency`` indices of workspace maps (:mod:`.batch`);
- :func:`mode_overlay` / :func:`show_mode` (:mod:`.viz`): mode shapes in meshcat.
"""

import sys
import types

from .api import DEFAULT_BEAM_ELEMENTS, MODAL_METHODS, first_frequency, modal
from .frf import FrequencyResponse, frequency_grid
from .result import ModalResult

__all__ = [
    "modal",
    "first_frequency",
    "ModalResult",
    "FrequencyResponse",
    "frequency_grid",
    "MODAL_METHODS",
    "DEFAULT_BEAM_ELEMENTS",
    "first_frequency_map",
    "mode_overlay",
    "show_mode",
]


def __getattr__(name: str):
    if name == "first_frequency_map":
        from .batch import first_frequency_map

        return first_frequency_map
    if name in ("mode_overlay", "show_mode"):
        from . import viz

        return getattr(viz, name)
    raise AttributeError(f"module 'stiffkit.modal' has no attribute {name!r}")


class _CallableModule(types.ModuleType):
    """The subpackage, callable as :func:`modal` (``stiffkit.modal(robot, q, ...)``)."""

    def __call__(self, robot, q, **kwargs) -> ModalResult:
        return modal(robot, q, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
