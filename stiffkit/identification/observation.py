r"""The observation matrix: measured deflections are linear in the unknown compliances.

With joint springs only (method ``joints``) the deflection of sample ``s`` is

.. math:: \delta x_s = J_s\,\mathrm{diag}(c)\,J_s^T w_s = \sum_i c_i\, J_{s,i}\,(J_{s,i}^T w_s),

so the sample's block of the observation matrix has columns
:math:`A_s[:, i] = J_{s,i}\,(J_{s,i}^T w_s)` and :math:`\delta x_s = A_s c`. ``J_s`` is
Pinocchio's frame Jacobian in ``LOCAL_WORLD_ALIGNED`` (origin at the frame, world axes), ``w_s``
the wrench at the frame in world axes, ``c_i = 1/k_i`` the joint compliances [rad/(N·m) or m/N].

With link compliance (method ``vjm``, :mod:`stiffkit.links`) each compliant element ``e`` of the
spec adds :math:`X_e C_e X_e^T w_s`. stiffkit identifies **one multiplier per link** (and one per
joint bearing): :math:`\delta x_s = A_s c + \sum_l \mu_l \sum_{e \in l} X_e C_e X_e^T w_s`, where
``μ_l = 1`` is the spec's link and ``μ_l = 2`` a link twice as compliant. All segments of a link
share its material and section, so they share one multiplier; it is equivalent to dividing the
link's E and G by ``μ_l``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..frames import LOCAL_WORLD_ALIGNED
from ..links import compliant_elements, element_transform
from ..robot import Robot
from ..state import KinematicState
from .measurements import Measurements

__all__ = ["Observation", "observation_matrix", "COMPONENTS"]

COMPONENTS = {"translation": 3, "full": 6}


@dataclass(frozen=True)
class Observation:
    """Observation matrix and measured vector of a set of samples.

    Attributes
    ----------
    matrix : ndarray (S, m, P)
        ``A_s`` per sample: ``m`` = 3 (translation [m]) or 6 (full [m, rad]) rows, one column
        per unknown.
    observed : ndarray (S, m)
        Measured components [m] or [m, rad].
    parameter_names : tuple of str
        Joint names, then ``"link <name>"`` / ``"bearing <joint>"`` multipliers.
    n_joints : int
        The first ``n_joints`` parameters are joint compliances.
    """

    matrix: np.ndarray
    observed: np.ndarray
    parameter_names: tuple[str, ...]
    n_joints: int

    def __post_init__(self) -> None:
        for key in ("matrix", "observed"):
            arr = np.array(getattr(self, key), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)


def _check_components(components: str) -> int:
    if components not in COMPONENTS:
        raise InputError(
            f"components must be one of {', '.join(map(repr, COMPONENTS))}, got {components!r}"
        )
    return COMPONENTS[components]


def element_groups(robot: Robot, frame: str) -> dict[str, list]:
    """The compliant elements on the path to ``frame`` grouped by multiplier parameter
    (``"link X"``, ``"matrix X"``, ``"bearing J"``), base first."""
    groups: dict[str, list] = {}
    for e in compliant_elements(robot, frame):
        groups.setdefault(f"{e.kind} {e.owner}", []).append(e)
    return groups


def sample_blocks(robot: Robot, q, wrench, *, frame: str, rows: int,
                  groups: dict[str, list] | None = None, warn_limits: bool = True) -> np.ndarray:
    """Observation blocks ``A_s`` (S, rows, P) for configurations ``q`` (S, nv or nq) and
    wrenches (S, 6) [N, N·m] at ``frame`` in world axes (see the module docstring)."""
    groups = groups or {}
    q = np.asarray(q, dtype=float)
    wrench = np.asarray(wrench, dtype=float)
    out = np.zeros((len(q), rows, robot.nv + len(groups)))
    for s, (qs, ws) in enumerate(zip(q, wrench, strict=True)):
        state = KinematicState(robot, qs, warn_limits=warn_limits)
        J = state.frame_jacobian(frame, LOCAL_WORLD_ALIGNED)
        out[s, :, : robot.nv] = J[:rows] * (J.T @ ws)
        if groups:
            oMf = state.frame_placement(frame)
            for g, elements in enumerate(groups.values()):
                d = np.zeros(6)
                for e in elements:
                    X = element_transform(state.joint_placement(e.joint_id), e, oMf, False)
                    d += X @ (e.compliance @ (X.T @ ws))
                out[s, :, robot.nv + g] = d[:rows]
    return out


def observation_matrix(robot: Robot, measurements: Measurements, *, frame: str | None = None,
                       components: str = "translation", links: bool = False) -> Observation:
    r"""Build the observation matrix of ``measurements`` (see the module docstring).

    Parameters
    ----------
    robot : Robot
    measurements : Measurements
        Samples measured at ``frame`` (wrench and displacement in world axes).
    frame : str, optional
        The measured frame; defaults to the robot's tip frame.
    components : {"translation", "full"}
        Fit ``[dx, dy, dz]`` only, or also the rotations ``[rx, ry, rz]``.
    links : bool
        Add one multiplier per compliant link (and joint bearing) of the robot's spec.

    Returns
    -------
    Observation
    """
    rows = _check_components(components)
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    if tuple(measurements.joint_names) != robot.joint_names:
        raise InputError(
            f"the measurements are for joints {', '.join(measurements.joint_names)} but robot "
            f"{robot.name!r} has {', '.join(robot.joint_names)}"
        )
    frame = robot.result_frame(frame, method="vjm" if links else "joints")
    groups: dict[str, list] = {}
    if links:
        groups = element_groups(robot, frame)
        if not groups:
            raise InputError(
                f"links=True but the spec of {robot.name!r} gives no compliant link (a "
                "[links.<name>] table with a section) or bearing between the base and "
                f"{frame!r}; add them, or identify joints only (links=False)"
            )
    observed = measurements.observed(components)
    A = sample_blocks(robot, measurements.q, measurements.wrench, frame=frame, rows=rows,
                      groups=groups)
    return Observation(A, observed, robot.joint_names + tuple(groups), robot.nv)
