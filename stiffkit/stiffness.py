r"""Cartesian stiffness, compliance and deflection of a robot at a configuration.

.. math:: \delta x = C\,w, \qquad C = J\,K_\theta^{-1} J^T \ (\text{method } joints), \qquad
          K = C^{-1}

``δx = [δp; δφ]`` [m, rad] and ``w = [f; m]`` [N, N·m] are at ``frame``'s origin, expressed in
``reference_frame`` (``LOCAL_WORLD_ALIGNED`` by default, see :mod:`stiffkit.frames`).
"""

from __future__ import annotations

import warnings

import numpy as np

from .core.compliance import rank_and_error
from .errors import ClosureIgnoredWarning, InputError, NotImplementedMethod
from .frames import LOCAL_WORLD_ALIGNED, as_reference_frame
from .methods import METHODS, PLANNED
from .results import CartesianStiffness, Deflection
from .robot import Robot
from .state import KinematicState, as_wrench

__all__ = ["cartesian_stiffness", "cartesian_compliance", "deflection", "METHOD_NAMES"]

METHOD_NAMES = tuple(METHODS) + tuple(m for m in PLANNED if m not in METHODS)


def _method(method: str):
    if method in METHODS:
        return METHODS[method]
    if method in PLANNED:
        raise NotImplementedMethod(
            f"method {method!r} is not implemented yet; use one of {', '.join(METHODS)}"
        )
    raise InputError(f"unknown method {method!r}; valid methods are {', '.join(METHOD_NAMES)}")


def _mesh_option(method: str, mesh) -> dict:
    """``{"mesh": n}`` for method ``msa`` (checked a positive integer), ``{}`` when not given."""
    if mesh is None:
        return {}
    if method != "msa":
        raise InputError(f"mesh (frame elements per beam span) applies to method 'msa', not "
                         f"{method!r}")
    if isinstance(mesh, bool) or not isinstance(mesh, (int, np.integer)) or mesh < 1:
        raise InputError(f"mesh must be a positive integer (msa elements per beam span), got "
                         f"{mesh!r}")
    return {"mesh": int(mesh)}


def _compute(robot: Robot, q, frame, method, reference_frame, mesh=None):
    if not isinstance(robot, Robot):
        raise InputError(
            f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}"
        )
    fn = _method(method)
    options = _mesh_option(method, mesh)
    if method != "msa" and robot.spec is not None and robot.spec.closures:
        warnings.warn(
            f"robot {robot.name!r} has {len(robot.spec.closures)} loop closure(s) in its spec; "
            f"method {method!r} sees only the URDF tree and ignores them. Use method='msa'",
            ClosureIgnoredWarning, stacklevel=3)
    rf = as_reference_frame(reference_frame)
    frame = robot.result_frame(frame, method=method)
    state = KinematicState(robot, q)
    C, c, J, details = fn(robot, state, frame, rf, **options)
    if not np.all(np.isfinite(C)):
        raise InputError(
            f"the compliance of {robot.name!r} at {frame!r} is not finite (overflow): check "
            "extreme values in the spec (joint stiffness, bearings, sections) and the URDF"
        )
    details["_state"] = state
    factor = details.pop("factor", None)
    rank, error, from_factor = rank_and_error(C, robot.length_scale, factor)
    details = dict(details, joint_compliance=c, jacobian=J, joint_names=robot.joint_names)
    result = CartesianStiffness(
        compliance=C,
        rank=rank,
        factor=factor if from_factor else None,
        stiffness_error=error if rank == 6 else None,
        frame=frame,
        reference_frame=rf,
        q=state.q,
        method=method,
        robot=robot.name,
        details=details,
    )
    return result, c, J


def cartesian_stiffness(
    robot: Robot, q, *, frame: str | None = None, method: str = "joints",
    reference_frame=LOCAL_WORLD_ALIGNED, mesh: int | None = None, uncertainty=False,
) -> CartesianStiffness:
    r"""Cartesian compliance ``C`` and stiffness ``K = C⁻¹`` of ``frame`` at ``q``.

    Parameters
    ----------
    robot : Robot
        From :func:`stiffkit.load_robot`, with a stiffness spec.
    q : array-like (nq,)
        Configuration [rad or m] (``nv`` angles are accepted when ``nq != nv``).
    frame : str, optional
        Result frame; defaults to the spec's tip frame.
    method : {"joints", "vjm", "msa", "components"}
        ``joints``: :math:`C = J K_\theta^{-1} J^T` (joint springs, rigid links);
        ``vjm``: plus link beams and joint bearings,
        :math:`C = J K_\theta^{-1} J^T + \sum_e X_e C_e X_e^T` (:mod:`stiffkit.links`);
        ``msa``: the robot as a frame structure (:mod:`stiffkit.methods.msa`);
        ``components``: :math:`C = D B A` (:mod:`stiffkit.methods.components`).
    reference_frame : "LOCAL_WORLD_ALIGNED" or "LOCAL"
        Axes of the result (origin at ``frame`` in both cases).
    mesh : int, optional
        Method ``msa``: frame elements per beam span for every link (FEA-style meshing;
        default: each link's spec ``mesh``, 1 if not given); ``details["mesh"]`` says what was
        used.
    uncertainty : bool, dict or UncertaintyOptions
        Carry the spec's ``[uncertainty]`` (the identified covariance, :mod:`stiffkit.uncertainty`)
        to the compliance: returns an :class:`~stiffkit.uncertainty.UncertainStiffness` with
        ``compliance_covariance`` (6, 6, 6, 6), ``compliance_std`` and intervals at the stated
        ``confidence`` (delta method, exact for ``joints``, ``vjm``, ``components``; Monte Carlo
        for ``msa``).

    Returns
    -------
    CartesianStiffness
        ``.compliance`` always; ``.stiffness`` where the rank is 6 (else reading it raises
        :class:`SingularStiffness`).

    Examples
    --------
    >>> import numpy as np, stiffkit
    >>> robot = stiffkit.load_robot("planar_2r")
    >>> r = stiffkit.cartesian_stiffness(robot, np.radians([90, -90]))
    >>> r.rank, round(r.compliance[0, 0] * 1e3, 6)   # δx per N [mm/N]
    (2, 0.09)
    """
    result = _compute(robot, q, frame, method, reference_frame, mesh)[0]
    if uncertainty is False or uncertainty is None:
        return result
    from .uncertainty.cartesian import stiffness_with_uncertainty
    from .uncertainty.results import as_options

    def recompute(r):
        return _compute(r, q, frame, method, reference_frame, mesh)[0]

    return stiffness_with_uncertainty(robot, result, as_options(uncertainty), recompute)


def cartesian_compliance(robot: Robot, q, **kwargs) -> CartesianStiffness:
    """Same as :func:`cartesian_stiffness` (the result carries both C and K)."""
    return cartesian_stiffness(robot, q, **kwargs)


def deflection(
    robot: Robot, q, wrench=None, *, frame: str | None = None, method: str = "joints",
    reference_frame=LOCAL_WORLD_ALIGNED, gravity: str | None = None, loaded: bool = False,
    mesh: int | None = None, uncertainty=False,
) -> Deflection:
    r"""Small compliant displacement of ``frame`` under a wrench and/or self-weight.

    Parameters
    ----------
    wrench : array-like (6,), optional
        External wrench ``[fx, fy, fz, mx, my, mz]`` [N, N·m] at ``frame``'s origin, expressed
        in ``reference_frame``.
    gravity : {None, "lumped", "distributed"}
        Add self-weight (the model's gravity, −9.81 m/s² along the base z by default):
        ``lumped`` puts every link's URDF mass at its centre of mass; ``distributed`` spreads
        ``ρ A g`` along the links that have a beam instead (:mod:`stiffkit.loads`).
    loaded : bool
        Loaded mode (method ``vjm``): the wrench is a dead load fixed in the world; the static
        equilibrium of the virtual-joint model is solved by Newton's method and
        ``.displacement`` is the nonlinear equilibrium displacement, ``.result`` the tangent
        compliance ``J K_t⁻¹ Jᵀ`` with ``K_t = K_θ − K_F`` at the deflected pose
        (:mod:`stiffkit.methods.loaded`). Raises :class:`LoadedInstability` when ``K_t`` stops
        being positive definite (buckling, snap-through).
    uncertainty : bool, dict or UncertaintyOptions
        Carry the spec's ``[uncertainty]`` to the displacement: returns an
        :class:`~stiffkit.uncertainty.UncertainDeflection` with ``displacement_covariance``
        (6x6 [m², m·rad, rad²]), ``confidence_interval`` and ``prediction_interval`` (adding the
        measurement noise the identification estimated) at the stated ``confidence``, and the
        compliance's ``compliance_covariance``. The delta method where the deflection is linear
        in the compliances (``joints``, ``vjm``, ``components``; exact), Monte Carlo with a seed
        and the draws stated for loaded mode and ``msa`` (``.propagation`` says which, with the
        delta-method check).
    Other parameters as :func:`cartesian_stiffness`.

    Returns
    -------
    Deflection
        ``.displacement`` [m, rad] in ``reference_frame``, plus the generalised forces on the
        joint springs ``τ`` [N·m or N] (``Jᵀ w`` for a wrench alone) and the joint deflections
        ``δq = K_θ⁻¹ τ``. For a wrench alone, energy balance holds: ``δxᵀ w = δqᵀ τ``.
    """
    if uncertainty is not False and uncertainty is not None:
        from .uncertainty.cartesian import deflection_with_uncertainty
        from .uncertainty.results import as_options

        options = as_options(uncertainty)

        def recompute(r):
            return deflection(r, q, wrench, frame=frame, method=method,
                              reference_frame=reference_frame, gravity=gravity, loaded=loaded,
                              mesh=mesh)

        return deflection_with_uncertainty(robot, recompute(robot), options, recompute,
                                           loaded=loaded)
    if loaded:
        _mesh_option(method, mesh)
        return _loaded(robot, q, wrench, frame, method, reference_frame, gravity)
    if wrench is None and gravity is None:
        raise InputError("give a wrench, gravity='lumped' or 'distributed', or both")
    w = np.zeros(6) if wrench is None else as_wrench(wrench)
    result, c, J = _compute(robot, q, frame, method, reference_frame, mesh)
    if gravity is None and method != "msa":
        tau = J.T @ w
        dq = c * tau
        dx = result.compliance @ w
    else:
        dx, tau, dq = _with_gravity(robot, result, c, w, gravity, mesh)
    if not np.all(np.isfinite(dx)):  # pragma: no cover - inputs are checked finite
        raise InputError("the deflection is not finite; check the spec values")
    return Deflection(dx, w, result, tau, dq, gravity)


def _loaded(robot, q, wrench, frame, method, reference_frame, gravity) -> Deflection:
    from .methods.loaded import loaded_equilibrium

    if method != "vjm":
        raise InputError(f"loaded mode solves the virtual-joint model: use method='vjm', not "
                         f"{method!r}")
    if wrench is None and gravity is None:
        raise InputError("loaded mode needs a wrench (the dead load [N, N·m]) or gravity")
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    eq = loaded_equilibrium(robot, q, np.zeros(6) if wrench is None else wrench, frame=frame,
                            reference_frame=as_reference_frame(reference_frame), gravity=gravity)
    return eq.to_deflection()


def _load_setup(robot: Robot, result: CartesianStiffness, w, gravity: str | None):
    """Self-weight and the frame's wrench as point and line loads, and the block-diagonal
    rotation from the result's reference-frame axes to world axes."""
    from .loads import PointLoad, gravity_loads

    state = result.details["_state"]
    g = np.array(robot.model.gravity.linear)
    points, lines = gravity_loads(robot, gravity, g) if gravity else ([], [])
    M = state.frame_placement(result.frame)
    R = M.rotation if result.reference_frame == "LOCAL" else np.eye(3)
    T = np.kron(np.eye(2), R)  # reference-frame axes → world axes
    fr = robot.model.frames[robot.frame_id(result.frame)]
    if np.any(w):
        points = [*points, PointLoad(int(fr.parentJoint), np.array(fr.placement.translation),
                                     T @ w, "wrench")]
    return state, points, lines, T


def _with_gravity(robot: Robot, result: CartesianStiffness, c, w, gravity: str, mesh=None):
    from .loads import load_response

    state, points, lines, T = _load_setup(robot, result, w, gravity)
    if result.method == "msa":
        from .methods.msa import msa_load_response

        dx, tau, dq = msa_load_response(robot, state, result.frame, points, lines,
                                        mesh=mesh)
        return T.T @ dx, tau, dq
    resp = load_response(robot, state, result.frame, points, lines, c,
                         links=result.method != "joints")
    return T.T @ resp.displacement, resp.joint_torque, resp.joint_deflection


def deflection_parts(d: Deflection) -> dict[str, np.ndarray]:
    """Each compliant element's part [m, rad] of ``d.displacement`` (reference-frame axes):
    ``joint <name>``, ``bearing <joint>``, ``link <name>[<segment>]`` (methods joints, vjm;
    linear, not loaded mode). The parts add up to the displacement."""
    result = d.result
    if result.method not in ("joints", "vjm") or "equilibrium" in result.details:
        raise InputError("deflection parts are a linear breakdown of methods 'joints' and "
                         f"'vjm' (not loaded mode); got method {result.method!r}")
    resp, T = _load_response(d)
    return {name: T.T @ v for name, v in resp.elements.items()}


def _load_response(d: Deflection):
    """The :class:`stiffkit.loads.LoadResponse` of a linear ``joints``/``vjm``/``components``
    deflection (its wrench and self-weight), and the reference-frame → world rotation."""
    from .loads import load_response

    result = d.result
    robot = result.details["_state"].robot
    state, points, lines, T = _load_setup(robot, result, d.wrench, d.gravity)
    resp = load_response(robot, state, result.frame, points, lines,
                         result.details["joint_compliance"], links=result.method != "joints")
    return resp, T
