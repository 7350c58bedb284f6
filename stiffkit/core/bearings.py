r"""Bearing compliance of a joint: Rao's two-bearing model, derived exactly.

Two radial rolling bearings of stiffness :math:`k_1`, :math:`k_2` [N/m] a distance :math:`d`
[m] apart along the joint axis carry a bending moment :math:`M` [N·m] normal to the axis as a
couple: equal and opposite radial forces :math:`F = M/d` on the two bearing planes (force
balance makes them equal; moment balance gives :math:`F d = M`). The bearings deflect by
:math:`\delta_1 = F/k_1` and :math:`\delta_2 = F/k_2` in opposite directions, so the shaft tilts
by

.. math:: \phi_B = \frac{\delta_1 + \delta_2}{d}
          = \frac{M}{d^2}\left(\frac{1}{k_1} + \frac{1}{k_2}\right),
          \qquad k_{tilt} = \frac{M}{\phi_B} = \frac{d^2\,k_1 k_2}{k_1 + k_2}
          \ \text{[N·m/rad]}.

Rao (2014, eq. for :math:`\phi_{12B}`) prints :math:`\phi_{12B} = \frac{16 M_{12}}{d^2}
\left(\frac{1}{k_1} + \frac{1}{k_2}\right)`: the same dependence on :math:`M/d^2` and on the
bearings in series, with a factor 16 that the couple argument does not produce (the transcript
is garbled there; no placement of the bearings in the figure gives 16). stiffkit uses the exact
expression; :func:`rao_printed_tilt_compliance` returns the printed one for comparison — it is
16 times softer.
"""

from __future__ import annotations

from .._checks import positive_number

__all__ = ["two_bearing_tilt_stiffness", "rao_printed_tilt_compliance"]


def _bearings(k1, k2, d) -> tuple[float, float, float]:
    """Checked radial stiffnesses [N/m] and spacing [m] of two bearings."""
    return positive_number("k1", k1, "N/m"), positive_number("k2", k2, "N/m"), positive_number(
        "d", d, "m")


def two_bearing_tilt_stiffness(k1: float, k2: float, d: float) -> float:
    """Tilt stiffness [N·m/rad] of a shaft in two radial bearings ``k1``, ``k2`` [N/m] a
    distance ``d`` [m] apart: ``d² k1 k2 / (k1 + k2)`` (derivation in the module docstring).

    Use it as a joint's ``tilt`` in the stiffness spec.
    """
    k1, k2, d = _bearings(k1, k2, d)
    return d * d * k1 * k2 / (k1 + k2)


def rao_printed_tilt_compliance(k1: float, k2: float, d: float) -> float:
    """The tilt compliance [rad/(N·m)] as printed by Rao (2014): ``16/d² (1/k1 + 1/k2)``.

    For comparison only; the exact value is ``1 / two_bearing_tilt_stiffness(k1, k2, d)``.
    """
    k1, k2, d = _bearings(k1, k2, d)
    return 16.0 / d**2 * (1.0 / k1 + 1.0 / k2)
