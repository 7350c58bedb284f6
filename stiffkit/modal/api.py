r"""``modal``: natural frequencies, mode shapes and the tool-point response of a robot at ``q``.

.. math:: K\,\varphi_r = \omega_r^2\,M\,\varphi_r, \qquad f_r = \omega_r / 2\pi

with ``K`` the same stiffness as :func:`stiffkit.cartesian_stiffness` of the method (``joints``,
``vjm`` or ``msa``; rigid joints and rigid links are constraints, not huge springs) and ``M``
Pinocchio's mass matrix of the URDF inertias, or of the beams' own mass (:mod:`.bodies`).
"""

from __future__ import annotations

import contextlib
import warnings
from functools import lru_cache

import numpy as np

from .._checks import payload_mass
from ..errors import ClosureIgnoredWarning, InputError, MissingInertia, SpecMissing
from ..frames import LOCAL_WORLD_ALIGNED, as_reference_frame
from ..methods.joints import joint_compliances
from ..robot import Robot
from ..state import KinematicState
from .beam_mass import BEAM_MASS_KINDS
from .bodies import MASS_MODELS, beam_links, check_moving_inertia
from .bodies import armature as reflected_armature
from .damping import as_damping, damping_ratios
from .eigen import solve_modes
from .result import ModalResult

__all__ = ["modal", "first_frequency", "MODAL_METHODS", "DEFAULT_BEAM_ELEMENTS"]

MODAL_METHODS = ("joints", "vjm", "msa")
#: Size of the joint space from which method ``joints`` also runs on one BLAS thread.
_THREADS_FROM = 12
#: Elements per straight beam piece under ``mass="beams"`` (massless beams need one).
DEFAULT_BEAM_ELEMENTS = 4


def _check_options(robot, method, mass, gravity, beam_mass, beam_elements, payload,
                   use_armature) -> tuple[int, float]:
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    if method not in MODAL_METHODS:
        raise InputError(f"unknown method {method!r}; modal analysis supports "
                         f"{', '.join(MODAL_METHODS)}")
    if mass not in MASS_MODELS:
        raise InputError(f"mass must be one of {', '.join(MASS_MODELS)}, got {mass!r}")
    if not isinstance(gravity, bool):
        raise InputError(f"gravity must be True or False, got {gravity!r}")
    if not isinstance(use_armature, bool):
        raise InputError(f"armature must be True or False, got {use_armature!r}")
    if beam_mass not in BEAM_MASS_KINDS:
        raise InputError(f"beam_mass must be one of {', '.join(BEAM_MASS_KINDS)}, got "
                         f"{beam_mass!r}")
    if beam_elements is None:
        beam_elements = DEFAULT_BEAM_ELEMENTS if mass == "beams" else 1
    if isinstance(beam_elements, bool) or not isinstance(beam_elements, (int, np.integer)) \
            or beam_elements < 1:
        raise InputError(f"beam_elements must be a positive integer, got {beam_elements!r}")
    payload = 0.0 if payload is None else payload_mass(payload)
    if robot.spec is None:
        joint_compliances(robot)  # raises SpecMissing with the how-to
    if mass == "beams" and not beam_links(robot, "beams"):
        raise SpecMissing(
            f"mass='beams' gives each link with a beam its own mass, but the spec of "
            f"{robot.name!r} has no link with a section; add [links.<name>] section = ... or "
            "use mass='urdf'")
    return int(beam_elements), payload


def _system(robot, state, frame, rf, method, mass, payload, gravity, use_armature, beam_mass,
            beam_elements, c):
    common = dict(mass=mass, payload=payload, gravity=gravity, use_armature=use_armature)
    if method == "joints":
        from .joints_model import joints_system

        return joints_system(robot, state, frame, rf, compliances=c, **common)
    if method == "vjm":
        from .vjm_model import vjm_system

        return vjm_system(robot, state.q, frame, rf, beam_mass=beam_mass,
                          beam_elements=beam_elements, **common)
    from .msa_model import msa_system

    return msa_system(robot, state, frame, rf, beam_mass=beam_mass, beam_elements=beam_elements,
                      **common)


def _sign(shapes: np.ndarray) -> np.ndarray:
    """Each column with its largest-magnitude entry positive (a reproducible sign)."""
    if shapes.size == 0:
        return shapes
    cols = np.arange(shapes.shape[1])
    return shapes * np.copysign(1.0, shapes[np.argmax(np.abs(shapes), axis=0), cols])


def _effective_masses(tool: np.ndarray) -> np.ndarray:
    """``1 / t²`` per mode and direction; ``inf`` where a mode moves the tool by less than
    1e-12 of the largest motion of its kind (translation or rotation)."""
    if tool.size == 0:
        return np.zeros((0, 6))
    t2 = tool.T ** 2
    top = np.repeat([t2[:, :3].max(), t2[:, 3:].max()], 3)
    with np.errstate(divide="ignore"):
        return np.where(t2 > 1e-24 * top, 1.0 / t2, np.inf)


def _one_blas_thread(enabled: bool):
    """One OpenBLAS thread for the block (:mod:`stiffkit.msa.backends`), imported only then."""
    if not enabled:
        return contextlib.nullcontext()
    from ..msa.backends import _one_blas_thread as one

    return one()


def modal(
    robot: Robot, q, *, method: str = "joints", mass: str = "urdf", gravity: bool = False,
    frame: str | None = None, reference_frame=LOCAL_WORLD_ALIGNED, payload: float | None = None,
    damping=None, beam_mass: str = "consistent", beam_elements: int | None = None,
    armature: bool = True,
) -> ModalResult:
    r"""Natural frequencies and mode shapes of ``robot`` at ``q``; the tool frame's response.

    Parameters
    ----------
    robot : Robot
        From :func:`stiffkit.load_robot`, with a stiffness spec and URDF inertias.
    q : array-like (nq,)
        Configuration [rad or m].
    method : {"joints", "vjm", "msa"}
        ``joints``: rigid links on the joint springs, ``M(q) δq̈ + K_θ δq = 0``
        (:mod:`.joints_model`); ``vjm``: plus link beams and bearings as virtual joints
        (:mod:`.vjm_model`); ``msa``: the frame structure with nodal and beam masses, any
        structure including closed loops (:mod:`.msa_model`).
    mass : {"urdf", "beams"}
        ``urdf``: every link's URDF inertia, rigidly where the URDF puts it, beams massless;
        ``beams``: a link with a beam carries the beam's distributed mass (``ρ A`` per length)
        instead of its URDF inertia, never both (:mod:`.bodies`).
    gravity : bool
        Add the geometric stiffness of self-weight and of the payload's weight,
        ``K_t = K_θ − ∂τ_g/∂q`` at ``q`` (``joints``, ``vjm``); an unstable pose raises
        :class:`~stiffkit.errors.LoadedInstability`.
    frame : str, optional
        Tool frame for the mode twists, effective masses and the FRF (default: the spec's tip).
    reference_frame : "LOCAL_WORLD_ALIGNED" or "LOCAL"
        Axes of the tool twists (origin at ``frame``).
    payload : float, optional
        A point mass [kg] at ``frame``'s origin (its weight enters with ``gravity=True``).
    damping : float, list, dict or DampingSpec, optional
        Modal damping ratio(s) or Rayleigh ``{"alpha": α [1/s], "beta": β [s]}``
        (:mod:`.damping`); default: the spec's ``[damping]``, else none (no FRF).
    beam_mass : {"consistent", "lumped"}
        Element mass matrices of beams that carry mass (:mod:`.beam_mass`).
    beam_elements : int, optional
        Elements per straight beam piece (the discretisation; the result says it). Default
        4 with ``mass="beams"``, 1 otherwise (massless beams are exact with one).
    armature : bool
        Add each joint's reflected rotor inertia ``gear_ratio² · rotor_inertia`` from the spec
        on its own coordinate (where it enters and where not: :mod:`.bodies`).

    Returns
    -------
    ModalResult
        Frequencies [Hz] ascending, unit-modal-mass shapes, tool twists, effective masses,
        :meth:`~ModalResult.frequency_response`.

    Raises
    ------
    MissingInertia
        A joint moves no mass (massless chain end) or ``M(q)`` is singular at ``q``.
    LoadedInstability
        ``gravity=True`` and the tangent stiffness is not positive definite.
    InputError, SpecMissing, SpecError, NotImplementedMethod, FrameNotFound

    Examples
    --------
    >>> import stiffkit
    >>> r = stiffkit.modal(stiffkit.load_robot("ur5"), [0, -1.2, 1.5, -1.9, -1.57, 0])
    >>> r.frequencies.round(1)[:2]                        # doctest: +SKIP
    """
    n_el, payload = _check_options(robot, method, mass, gravity, beam_mass, beam_elements,
                                   payload, armature)
    rf = as_reference_frame(reference_frame)
    frame = robot.tip_frame if frame is None else frame
    robot.frame_id(frame)
    if method != "msa" and robot.spec.closures:
        warnings.warn(
            f"robot {robot.name!r} has {len(robot.spec.closures)} loop closure(s) in its spec; "
            f"method {method!r} sees only the URDF tree and ignores them. Use method='msa'",
            ClosureIgnoredWarning, stacklevel=2)
    state = KinematicState(robot, q)
    c = _checked_compliances(robot, frame, method, mass, payload, armature)
    dmp = as_damping(damping, robot.spec.damping)
    # small dense problems: OpenBLAS threads only add synchronisation (tens of ms on a busy
    # machine for a 36x36 eigh); one thread for the vjm and msa problems
    with _one_blas_thread(method != "joints" or robot.nv > _THREADS_FROM):
        system = _system(robot, state, frame, rf, method, mass, payload, gravity, armature,
                         beam_mass, n_el, c)
        return _result(robot, state, system, frame, rf, method, mass, payload, gravity,
                       beam_mass, n_el, dmp)


@lru_cache(maxsize=256)
def _checked_compliances(robot, frame, method, mass, payload, use_armature) -> np.ndarray:
    """Joint compliances (read-only), once the joints that are modal coordinates are known to
    move inertia (cached per robot and options: the checks depend on no configuration)."""
    c = joint_compliances(robot, allow_free=method == "msa")
    coords = np.flatnonzero((c > 0.0) & np.isfinite(c))
    if coords.size == 0 and method == "joints":
        raise InputError(f"every joint of {robot.name!r} is rigid (stiffness = inf): method "
                         "'joints' has no elastic coordinate, so no modes")
    check_moving_inertia(robot, frame, mass, payload, reflected_armature(robot, use_armature),
                         coords)
    c.setflags(write=False)
    return c


def _result(robot, state, system, frame, rf, method, mass, payload, gravity, beam_mass, n_el,
            dmp) -> ModalResult:
    modes = solve_modes(system.F, system.M, diagonal=system.F_diagonal) if system.F.size \
        else None
    if modes is None:
        omega, phi, n_massless = np.zeros(0), np.zeros((0, 0)), 0
    else:
        omega, phi, n_massless = modes.omega, _sign(modes.shapes), modes.massless.shape[1]
    if system.massless_is_error and n_massless:
        psi = modes.massless
        weight = np.abs(psi) / np.max(np.abs(psi), axis=0)
        names = sorted({system.coordinates[i] for i in np.flatnonzero(weight.max(axis=1) > 0.1)})
        raise MissingInertia(
            f"the mass matrix M(q) of {robot.name!r} is singular at this configuration: "
            f"motion of joint(s) {', '.join(names)} carries no inertia here; give the links "
            "beyond them their mass and inertia in the URDF, or make those joints rigid "
            "(stiffness = inf)")
    MP = system.M @ phi
    tool = (system.G @ MP) * omega**2
    joints = (system.Q @ MP) * omega**2
    modal_sum = (tool / omega) @ (tool / omega).T if omega.size else np.zeros((6, 6))
    residual = system.static - modal_sum
    residual = 0.5 * (residual + residual.T)
    if system.massless_is_error:
        residual = np.zeros((6, 6))
    details = dict(system.extra, system=system, state=state)
    return ModalResult(
        frequencies=omega / (2.0 * np.pi), angular_frequencies=omega, shapes=phi,
        coordinates=system.coordinates, coordinate_units=system.units, joint_shapes=joints,
        tool_shapes=tool, effective_masses=_effective_masses(tool),
        damping_ratios=damping_ratios(dmp, omega), static_compliance=system.static,
        residual_compliance=residual, n_massless=int(n_massless), q=state.q, frame=frame,
        reference_frame=rf, method=method, robot=robot.name, mass=mass,
        beam_mass=beam_mass if mass == "beams" else None, beam_elements=n_el, gravity=gravity,
        payload=payload, length_scale=float(robot.length_scale), damping=dmp, details=details,
    )


def first_frequency(robot: Robot, q, *, direction=None, share: float = 0.05,
                    **kwargs) -> float:
    """The first natural frequency [Hz] at ``q`` — a scalar objective for postures and maps.

    ``direction`` (a component name ``"x"`` ... ``"rz"``, a 3-vector or a 6-vector in the
    reference frame's axes) gives instead the lowest frequency whose mode carries at least
    ``share`` of the tool's modal compliance along it (:meth:`ModalResult.lowest_along`).
    Other keywords as :func:`modal` (``method``, ``mass``, ``payload``, ``gravity``, ``frame``,
    ...). ``inf`` when there is no mode (everything rigid beyond the tool's reach).
    """
    r = modal(robot, q, **kwargs)
    if direction is None:
        return r.first_frequency
    return r.lowest_along(direction, share=share)
