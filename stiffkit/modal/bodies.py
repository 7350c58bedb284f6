r"""What carries inertia in a modal model of a robot, and where it enters.

``mass="urdf"``
    every URDF link's inertia (mass, centre of mass, rotational inertia; :func:`~stiffkit.
    virtual_model.joint_body_inertias`) rides rigidly where the URDF puts it; beams are massless
    springs.
``mass="beams"``
    a link that has a beam in the spec loses its URDF inertia (which already contains its
    structure: never both) and carries the beam's own mass instead, ``ρ A`` per length of its
    whole centre line (the material's density); other links keep their URDF inertia.
payload
    a point mass [kg] at the result frame's origin.
reflected armature
    a joint's ``gear_ratio² · rotor_inertia`` (spec) adds to the mass matrix on that joint's own
    coordinate, as Pinocchio's ``armature``: the rotor turns with the joint's elastic
    deflection (the joint spring lies between the rotor and whatever holds it, e.g. the
    position loop). It enters nowhere else: not the static stiffness, not gravity, not the
    rotor's gyroscopic coupling with the link that carries it (the rotor's own mass belongs in
    that link's URDF inertia). ``armature=False`` leaves it out: a rotor held fixed by its
    brake, the compliance after it (gearbox, belts).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..core.beams import beam_frame_rotation
from ..errors import MissingInertia
from ..links import centre_line, section_y_axis, shear_areas
from ..loads import _beam_links
from ..robot import Robot
from ..virtual_model import joint_body_inertias
from .beam_mass import beam_mass_matrix, segment_inertia

__all__ = ["MASS_MODELS", "rigid_bodies", "beam_links", "line_inertia", "piece_mass",
           "armature", "check_moving_inertia"]

MASS_MODELS = ("urdf", "beams")


def beam_links(robot: Robot, mass: str) -> dict[int, str]:
    """Joint id → the link on it whose beam carries mass (``mass="beams"``; else empty)."""
    return _beam_links(robot) if mass == "beams" else {}


def rigid_bodies(robot: Robot, joint_id: int, mass: str) -> list[tuple[str, pin.Inertia]]:
    """The URDF inertias riding on joint ``joint_id`` under mass model ``mass`` (joint frame)."""
    skip = set(beam_links(robot, mass).values())
    return [(n, Y) for n, Y in joint_body_inertias(robot, joint_id) if n not in skip]


def line_inertia(robot: Robot, link: str, points: np.ndarray) -> pin.Inertia:
    """Inertia (joint frame) of a link's beam along the polyline ``points`` [m, joint frame],
    as a rigid body: ``ρ A`` per length, each straight piece with its section's rotary
    inertia (:func:`~stiffkit.modal.beam_mass.segment_inertia`), its axes by the link's section
    rule (:func:`~stiffkit.links.section_y_axis`)."""
    ls = robot.spec.links[link]
    sec, rho = ls.section, ls.material.density
    total = pin.Inertia.Zero()
    for a, b in zip(points[:-1], points[1:], strict=True):
        L = float(np.linalg.norm(b - a))
        if L < 1e-9:
            continue
        m, I_local = segment_inertia(L, rho, sec.area, sec.Iy, sec.Iz)
        R = beam_frame_rotation(b - a, section_y_axis(robot, link, b - a))
        total = total + pin.Inertia(m, 0.5 * (a + b), R @ I_local @ R.T)
    return total


def piece_mass(robot: Robot, link: str, length: float, kind: str) -> np.ndarray:
    """12x12 local mass matrix [kg, kg·m, kg·m²] of a piece ``length`` [m] of ``link``'s beam
    (:func:`~stiffkit.modal.beam_mass.beam_mass_matrix`): with the section's rotary inertia and
    the shear-deformable shape functions when the link is a Timoshenko beam (``shear = true``,
    shear parameters ``Φ = 12 E I / (G A_s L²)`` from :func:`~stiffkit.links.shear_areas`)."""
    ls = robot.spec.links[link]
    sec, mat = ls.section, ls.material
    areas = shear_areas(robot, link)
    phi = (0.0, 0.0)
    if areas is not None and kind == "consistent":
        L2 = length * length
        phi = (12 * mat.E * sec.Iz / (mat.G * areas[0] * L2),
               12 * mat.E * sec.Iy / (mat.G * areas[1] * L2))
    return beam_mass_matrix(length, mat.density, sec.area, sec.Iy, sec.Iz, kind=kind,
                            rotary=areas is not None, shear=phi)


def beam_inertia(robot: Robot, link: str) -> pin.Inertia:
    """The whole beam of ``link`` as a rigid body (joint frame): what ``mass="beams"`` puts on
    a link whose beam is not elastic in the method (method ``joints``)."""
    return line_inertia(robot, link, centre_line(robot, link))


def armature(robot: Robot, enabled: bool = True) -> np.ndarray:
    """Reflected armature ``n² I_rotor`` of every joint (nv,) [kg·m² or kg] (module docstring)."""
    out = np.zeros(robot.nv)
    if enabled and robot.spec is not None:
        for name, js in robot.spec.joints.items():
            out[robot.joint(name).idx_v] = js.armature
    return out


def _has_inertia(Y: pin.Inertia) -> bool:
    return Y.mass > 0.0 or bool(np.any(np.asarray(Y.inertia) != 0.0))


def check_moving_inertia(robot: Robot, frame: str, mass: str, payload: float,
                         arm: np.ndarray, coordinates: np.ndarray) -> None:
    """Raise :class:`MissingInertia` for a joint coordinate that moves no inertia at all.

    ``coordinates`` are the ``idx_v`` of the joints that are modal coordinates (a finite
    spring). A joint moves inertia when a body on it or beyond it has mass or rotational
    inertia, when it carries the payload, or when it has a reflected armature.
    """
    bad = _inert_joints(robot, frame, mass, payload > 0.0, tuple(np.flatnonzero(arm > 0.0)),
                        tuple(int(v) for v in coordinates))
    if bad:
        name, links = bad
        raise MissingInertia(
            f"joint {name!r} moves no inertia: the links beyond it ({', '.join(links)}) have "
            "no mass in the URDF (<inertial>)" + (" and no beam in the spec" if mass == "beams"
                                                   else "")
            + "; give them their mass and inertia, add a payload [kg], or make the joint rigid "
            "(stiffness = inf)"
        )


@lru_cache(maxsize=256)
def _inert_joints(robot: Robot, frame: str, mass: str, payload: bool, with_armature: tuple,
                  coordinates: tuple) -> tuple | None:
    """(joint name, links beyond it) of the first coordinate that moves no inertia, or None."""
    model = robot.model
    beams = beam_links(robot, mass)
    fr_joint = int(model.frames[robot.frame_id(frame)].parentJoint)
    for v in coordinates:
        j = robot.joints[v]
        sub = list(model.subtrees[j.id])
        if v in with_armature or (payload and fr_joint in sub) or any(i in beams for i in sub):
            continue
        if any(_has_inertia(Y) for i in sub for _, Y in rigid_bodies(robot, i, mass)):
            continue
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY
                 and int(f.parentJoint) in sub]
        return j.name, tuple(links)
    return None
