r"""Uncertainty of a compliance and of a deflection: ``uncertainty=`` of the stiffness functions.

For methods ``joints``, ``vjm`` and ``components`` the compliance is linear in the parameters
(:mod:`.parameters`),

.. math:: C(\theta) = C_0 + \sum_p \theta_p B_p, \qquad
          B_{joint\,i} = J_i J_i^T, \qquad B_{group\,l} = \sum_{e \in l} X_e C_e X_e^T

(``J_i`` the Jacobian column of joint ``i``, ``X_e C_e X_eᵀ`` a link's or bearing's elements at
the frame, :mod:`stiffkit.links`; ``C_0`` the parameters that carry no uncertainty), so the
delta method is exact: ``Cov(vec C) = B Σ_θ Bᵀ`` and, under a wrench, ``Cov(δx) = S Σ_θ Sᵀ``
with ``S[:, p] = B_p w``. With self-weight the deflection is still linear in θ and its
sensitivity is taken by forward steps of one standard deviation (exact for a linear output, to
rounding). Method ``msa`` (closed loops make it nonlinear in the element compliances) and
loaded mode are sampled by Monte Carlo, one robot per draw, with the delta method (central
differences) as the check.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..frames import LOCAL
from ..links import element_transform
from ..results import CartesianStiffness, Deflection
from .parameters import ComplianceParameters
from .propagation import Propagation, delta_covariance, propagate_function
from .results import UncertainDeflection, UncertainStiffness, UncertaintyOptions, _with_fields

__all__ = ["compliance_basis", "stiffness_with_uncertainty", "deflection_with_uncertainty",
           "LINEAR_METHODS", "noise_variance"]

#: Methods whose compliance is linear in the parameters.
LINEAR_METHODS = ("joints", "vjm", "components")


def compliance_basis(params: ComplianceParameters, state, frame: str, reference_frame: str,
                     method: str) -> np.ndarray:
    """``B`` (P, 6, 6): the compliance per unit of each parameter (module docstring), at
    ``frame``'s origin in ``reference_frame``. Method ``joints`` sees no link or bearing."""
    from ..identification.observation import element_groups

    robot = params.robot
    J = state.frame_jacobian(frame, reference_frame)
    B = np.zeros((len(params), 6, 6))
    for p, iv in params.joint_columns():
        B[p] = np.outer(J[:, iv], J[:, iv])
    if method == "joints":
        return B
    groups = element_groups(robot, frame)
    oMf = state.frame_placement(frame)
    local = reference_frame == LOCAL
    for p, name in enumerate(params.names):
        for e in groups.get(name, ()):
            X = element_transform(state.joint_placement(e.joint_id), e, oMf, local)
            Ce = X @ e.compliance @ X.T
            B[p] += 0.5 * (Ce + Ce.T)
    return B


def noise_variance(params: ComplianceParameters, displacement) -> np.ndarray:
    """Variance of one measured component (6,) [m², rad²]; NaN where the spec gives none."""
    u = params.uncertainty
    out = np.full(6, np.nan)
    if u.noise_std is not None:
        d = float(np.linalg.norm(np.asarray(displacement)[:3]))
        out[:3] = u.noise_std**2 + (u.noise_relative * d) ** 2
    if u.noise_std_rotation is not None:
        out[3:] = u.noise_std_rotation**2
    return out


def _linear(method: str, loaded: bool = False) -> bool:
    return method in LINEAR_METHODS and not loaded


def _monte_carlo(params: ComplianceParameters, recompute: Callable, options, linear: bool
                 ) -> Propagation:
    """Propagation of ``recompute(robot) -> vector``: Monte Carlo (``auto``, ``monte carlo``;
    the delta method as its check) or the delta method alone (``delta``)."""
    robot = params.robot

    def f(theta):
        same = np.array_equal(theta, params.nominal)
        return recompute(robot if same else params.robot_with(theta))

    method = "monte carlo" if options.method in ("auto", "monte carlo") else "delta"
    return propagate_function(f, params.nominal, params.covariance, method=method,
                              linear=linear, samples=options.samples, seed=options.seed,
                              names=params.names)


def _stiffness_result(result: CartesianStiffness, cov4: np.ndarray, params, options,
                      prop: Propagation) -> UncertainStiffness:
    return _with_fields(result, UncertainStiffness, compliance_covariance=cov4,
                        confidence=options.confidence, dof=params.uncertainty.dof,
                        propagation=prop, parameters=params.names)


def stiffness_with_uncertainty(robot, result: CartesianStiffness, options: UncertaintyOptions,
                               recompute: Callable) -> UncertainStiffness:
    """``result`` with the covariance of its compliance entries.

    ``recompute(robot)`` gives the :class:`CartesianStiffness` of another robot (Monte Carlo).
    """
    params = ComplianceParameters.of(robot)
    linear = _linear(result.method)
    if linear and options.method in ("auto", "delta"):
        state = result.details["_state"]
        B = compliance_basis(params, state, result.frame, result.reference_frame,
                             result.method).reshape(len(params), 36)
        cov = delta_covariance(B.T, params.covariance)
        prop = Propagation(result.compliance.reshape(36), cov, "delta", True, B.T,
                           parameters=params.names)
    else:
        prop = _monte_carlo(params, lambda r: recompute(r).compliance.reshape(36), options,
                            linear)
    return _stiffness_result(result, prop.covariance.reshape(6, 6, 6, 6), params, options, prop)


def deflection_with_uncertainty(robot, d: Deflection, options: UncertaintyOptions,
                                recompute: Callable, *, loaded: bool = False
                                ) -> UncertainDeflection:
    """``d`` with the covariance of its displacement (and of the compliance used).

    ``recompute(robot)`` gives the :class:`Deflection` of another robot (same arguments).
    """
    params = ComplianceParameters.of(robot)
    result = d.result
    linear = _linear(result.method, loaded)
    P = len(params)
    if linear and options.method in ("auto", "delta"):
        state = result.details["_state"]
        B = compliance_basis(params, state, result.frame, result.reference_frame,
                             result.method)
        covC = delta_covariance(B.reshape(P, 36).T, params.covariance)
        if d.gravity is None:
            S = (B @ d.wrench).T  # (6, P)
            prop = Propagation(d.displacement, delta_covariance(S, params.covariance), "delta",
                               True, S, parameters=params.names)
        else:  # self-weight: linear in θ, sensitivity by forward steps (exact)
            prop = _monte_carlo(params, lambda r: recompute(r).displacement,
                                UncertaintyOptions(options.confidence, "delta"), True)
        propC = Propagation(result.compliance.reshape(36), covC, "delta", True,
                            B.reshape(P, 36).T, parameters=params.names)
        res = _stiffness_result(result, covC.reshape(6, 6, 6, 6), params, options, propC)
        cov = prop.covariance
    else:
        joint = _monte_carlo(params, lambda r: _stack(recompute(r)), options, linear)
        cov = joint.covariance[:6, :6]
        prop = Propagation(
            joint.value[:6], cov, joint.method, linear,
            None if joint.sensitivity is None else joint.sensitivity[:6],
            None if joint.delta_covariance is None else joint.delta_covariance[:6, :6],
            None if joint.mean is None else joint.mean[:6],
            None if joint.covariance_error is None else joint.covariance_error[:6, :6],
            joint.samples, joint.seed, joint.rejected, joint.parameters)
        propC = Propagation(
            joint.value[6:], joint.covariance[6:, 6:], joint.method, linear,
            parameters=joint.parameters, samples=joint.samples, seed=joint.seed,
            rejected=joint.rejected,
            delta_covariance=(None if joint.delta_covariance is None
                              else joint.delta_covariance[6:, 6:]))
        res = _stiffness_result(result, propC.covariance.reshape(6, 6, 6, 6), params, options,
                                propC)
    return _deflection_result(d, res, cov, params, options, prop)


def _stack(d: Deflection) -> np.ndarray:
    return np.concatenate([d.displacement, d.result.compliance.reshape(36)])


def _deflection_result(d, res, cov, params, options, prop) -> UncertainDeflection:
    fields = {n: getattr(d, n) for n in ("displacement", "wrench", "joint_torque",
                                         "joint_deflection", "gravity")}
    return UncertainDeflection(result=res, **fields, displacement_covariance=cov,
                               noise_variance=noise_variance(params, d.displacement),
                               confidence=options.confidence, dof=params.uncertainty.dof,
                               propagation=prop, parameters=params.names)
