r"""The natural frequencies' standard deviation from the identified compliances' covariance.

For method ``joints`` (rigid links on elastic joints, ``K = diag(1/c)``) the sensitivity is
analytic: with mode ``r`` normalised to unit modal mass (``φ_rᵀ M φ_r = 1``) the derivative of
a simple eigenvalue is ``∂ω_r²/∂k_i = φ_{ir}²`` (Fox & Kapoor 1968, AIAA J. 6(12):2426; ``M``
does not depend on the springs), so for the joint compliance ``c_i = 1/k_i``

.. math:: \frac{\partial f_r}{\partial c_i} = -\frac{\varphi_{ir}^2}{4\pi\,\omega_r\,c_i^2}
          \qquad [\mathrm{Hz}\,/\,(\mathrm{rad/(N\cdot m)})],

and the delta method gives ``Σ_f = S Σ_θ Sᵀ`` (first order: ``f`` is not linear in ``c``).
Link, matrix and bearing multipliers do not enter ``joints`` (zero sensitivity). Other methods
(``vjm``, ``msa``, or ``gravity=True``) take central differences of :func:`stiffkit.modal` on
robots whose parameters are stepped (:func:`stiffkit.uncertainty.propagate`). A repeated
frequency has no derivative, and for two close frequencies (a few % apart, whose modes veer
as the springs change) the first-order std can be off by tens of %: use
``propagation="monte carlo"`` there.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .parameters import ComplianceParameters
from .propagation import DEFAULT_SAMPLES, Propagation, delta_covariance, propagate

__all__ = ["frequency_uncertainty"]


def frequency_uncertainty(robot, q, *, modes: int = 1, method: str = "joints",
                          uncertainty=None, propagation: str = "delta",
                          samples: int = DEFAULT_SAMPLES, seed=0, **modal_options) -> Propagation:
    """Mean and covariance of the lowest ``modes`` natural frequencies [Hz] at ``q``.

    Parameters
    ----------
    robot : Robot
        Its spec carries ``[uncertainty]`` (or pass ``uncertainty``, a
        :class:`~stiffkit.uncertainty.spec_section.SpecUncertainty`).
    q : array-like (nq,)
        Configuration [rad or m].
    modes : int
        How many of the lowest frequencies (ascending).
    method : {"joints", "vjm", "msa"}
        As :func:`stiffkit.modal` (the module docstring says how each is differentiated).
    propagation : {"delta", "monte carlo"}
        ``"monte carlo"``: ``samples`` draws (seed ``seed``) through :func:`stiffkit.modal` on
        robots with the drawn parameters, with the delta method as its check.
    modal_options
        Passed to :func:`stiffkit.modal` (``frame``, ``payload``, ``mass``, ``gravity``, ...).

    Returns
    -------
    Propagation
        ``value`` (modes,) [Hz], ``covariance`` [Hz²], ``std`` [Hz], ``sensitivity``
        (modes, P) [Hz per parameter unit], ``parameters`` (the spec's names).
    """
    from ..modal.api import modal

    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 1:
        raise InputError(f"modes must be a positive integer, got {modes!r}")
    params = ComplianceParameters.of(robot, uncertainty)
    nominal = modal(robot, q, method=method, **modal_options)
    if modes > len(nominal.frequencies):
        raise InputError(f"the robot has {len(nominal.frequencies)} natural frequencies at this "
                         f"pose; modes must be at most that, got {modes}")

    def output(r):
        return modal(r, q, method=method, **modal_options).frequencies[:modes]

    if method != "joints" or modal_options.get("gravity") or propagation != "delta":
        return propagate(robot, output, method=propagation, samples=samples, seed=seed,
                         uncertainty=uncertainty)
    f = np.asarray(nominal.frequencies[:modes])
    omega = 2.0 * np.pi * f
    phi = np.asarray(nominal.joint_shapes)[:, :modes]  # (nv, modes), unit modal mass
    S = np.zeros((modes, len(params)))
    for p, v in params.joint_columns():
        c = params.nominal[p]
        S[:, p] = -phi[v] ** 2 / (4.0 * np.pi * omega * c * c)
    return Propagation(f, delta_covariance(S, params.covariance), "delta", False, S,
                       parameters=params.names)
