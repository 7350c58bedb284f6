r"""The deflected shape of a robot under a wrench, exaggerated for drawing (no viewer).

Joints
    The ghost configuration is :math:`q_g = q \oplus X\,\delta q` (Pinocchio's ``integrate``),
    with :math:`\delta q = K_\theta^{-1} J^T w` the joint deflections [rad or m] and ``X`` the
    exaggeration factor; joint placements follow from forward kinematics at :math:`q_g`.
Beam links and bearings (method ``vjm``)
    Each compliant element ``e`` (:mod:`stiffkit.links`) deforms by
    :math:`u_e = C_e X_e^T w` — in its frame ``E`` at the segment end (x along the segment), the
    displacement and rotation of the segment end relative to its clamped start [m, rad].
    Everything downstream of the element moves rigidly by
    :math:`T_e = E\,M(X u_e)\,E^{-1}` with :math:`M(u) = (\exp(\theta), \delta)`, so the
    ghost's joint ``j`` frame is

    .. math:: G_j = G_{p(j)}\;T_{links,p(j)}\;{}^{p}M_j(q_g)\;T_{bearing,j},

    and to first order in ``X`` the ghost's result frame moves by ``X δx`` with
    :math:`\delta x = C w` (the stiffness result).
Bent centre lines
    Along a segment of length ``L`` (``ξ = s/L``), the centre line is the cubic Hermite
    interpolation of the end displacement ``δ`` and rotation ``θ`` with a clamped start:

    .. math:: v_y = \delta_y N_3 + \theta_z N_4, \quad v_z = \delta_z N_3 - \theta_y N_4, \quad
              v_x = \delta_x \xi, \qquad N_3 = 3\xi^2 - 2\xi^3,\ N_4 = L(\xi^3 - \xi^2),

    exact for a cantilever under a tip load (Euler–Bernoulli deflection curves are cubics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._arrays import readonly as _readonly
from .._checks import positive_number
from ..frames import LOCAL
from ..links import compliant_elements, element_transform
from .overlays import COLORS, RGBA, Primitive, format_number, nice_scale

__all__ = ["CentreLine", "GhostOverlay", "hermite_centre_line", "element_deformations",
           "deflected_kinematics", "ghost_overlay", "ghost_from_deformations",
           "auto_exaggeration"]




@dataclass(frozen=True)
class CentreLine:
    """A bent beam segment of the ghost: ``points`` (n, 3) [m, world], drawn ``radius`` [m]."""

    name: str
    link: str
    points: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _readonly(self.points))

    def pieces(self) -> tuple:
        """The line as cylinders (:class:`~stiffkit.viz.overlays.Primitive`) between
        consecutive points, ``radius`` [m]: what every backend draws."""
        pts = self.points
        return tuple(Primitive("piece", "cylinder", pts[k], pts[k + 1], self.radius)
                     for k in range(len(pts) - 1))


@dataclass(frozen=True)
class GhostOverlay:
    """The exaggerated deflected robot.

    Attributes
    ----------
    exaggeration : float
        Factor ``X`` applied to joint deflections and element deformations.
    q : ndarray (nq,)
        Ghost configuration ``q ⊕ X δq``.
    joint_placements : ndarray (njoints, 4, 4)
        Ghost joint frames in the world (index 0: the base).
    frame : str
    frame_placement : ndarray (4, 4)
        Ghost placement of the result frame.
    centre_lines : tuple of CentreLine
        Bent centre lines of loaded beam segments (method ``vjm``).
    bent_links : tuple of str
        Links with a bent centre line.
    color : RGBA
    """

    exaggeration: float
    q: np.ndarray
    joint_placements: np.ndarray
    frame: str
    frame_placement: np.ndarray
    centre_lines: tuple
    bent_links: tuple
    color: RGBA = COLORS["ghost"]

    def __post_init__(self) -> None:
        for k in ("q", "joint_placements", "frame_placement"):
            object.__setattr__(self, k, _readonly(getattr(self, k)))

    @property
    def label(self) -> str:
        return (f"deflected shape (ghost), displacements exaggerated x"
                f"{format_number(self.exaggeration)}")


def hermite_centre_line(start, end_rotation, end, u, xi) -> np.ndarray:
    """Points of a bent segment at ``xi`` ∈ [0, 1] (n, 3), in the frame ``start``/``end`` are in.

    Parameters
    ----------
    start, end : array (3,)
        Undeformed segment ends [m].
    end_rotation : array (3, 3)
        Rotation of the element frame E at ``end`` (columns: beam x along the segment, y, z).
    u : array (6,)
        End displacement and rotation ``[δ; θ]`` relative to the clamped start, in E [m, rad].
    xi : array (n,)
        Positions along the segment as fractions of its length.
    """
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    R = np.asarray(end_rotation, dtype=float)
    u = np.asarray(u, dtype=float)
    xi = np.asarray(xi, dtype=float).reshape(-1)
    L = float(np.linalg.norm(b - a))
    n3 = 3 * xi**2 - 2 * xi**3
    n4 = L * (xi**3 - xi**2)
    local = np.column_stack([u[0] * xi, u[1] * n3 + u[5] * n4, u[2] * n3 - u[4] * n4])
    return a + np.outer(xi, b - a) + local @ R.T


def element_deformations(robot, deflection) -> list:
    """``[(element, u_e)]`` with ``u_e = C_e X_eᵀ w`` [m, rad] in each element frame E
    (under self-weight, each element's own deformation from all the loads it carries:
    :attr:`stiffkit.loads.LoadResponse.deformations`; loaded mode: the frame's wrench only).

    Methods ``vjm`` and ``components`` (the same elements, ``C = D B A`` equals vjm) have
    elements; other methods give an empty list.
    """
    if deflection.method not in ("vjm", "components"):
        return []
    details = deflection.result.details
    if deflection.gravity and "equilibrium" not in details and "joint_compliance" in details:
        # self-weight loads every element, not only through the frame's wrench
        from ..stiffness import _load_response

        deformations = _load_response(deflection)[0].deformations
        return [(e, deformations.get(e.name, np.zeros(6)))
                for e in compliant_elements(robot, deflection.frame)]
    from ..state import KinematicState

    state = KinematicState(robot, deflection.q, warn_limits=False)
    oMf = state.frame_placement(deflection.frame)
    local = deflection.reference_frame == LOCAL
    out = []
    for e in compliant_elements(robot, deflection.frame):
        X = element_transform(state.joint_placement(e.joint_id), e, oMf, local)
        out.append((e, e.compliance @ X.T @ deflection.wrench))
    return out


def _small_motion(u) -> pin.SE3:
    return pin.SE3(pin.exp3(np.asarray(u[3:], dtype=float)), np.asarray(u[:3], dtype=float))


def deflected_kinematics(robot, q, joint_deflection, deformations=(), exaggeration=1.0):
    """Ghost configuration and joint placements (see the module docstring).

    Returns
    -------
    q_ghost : ndarray (nq,)
    placements : list of pinocchio.SE3
        Ghost joint frames ``G_j`` in the world, index 0 the base.
    link_motion : dict of int to pinocchio.SE3
        ``T_links,j``: motion of link ``j``'s downstream end from its own beam bending.
    """
    model = robot.model
    X = float(exaggeration)
    qg = pin.integrate(model, np.asarray(q, dtype=float),
                       X * np.asarray(joint_deflection, dtype=float))
    data = model.createData()
    pin.forwardKinematics(model, data, qg)
    bearing = {j: pin.SE3.Identity() for j in range(model.njoints)}
    links = {j: pin.SE3.Identity() for j in range(model.njoints)}
    for e, u in deformations:
        T = e.placement * _small_motion(X * np.asarray(u)) * e.placement.inverse()
        target = bearing if e.kind == "bearing" else links
        target[e.joint_id] = target[e.joint_id] * T
    G = [pin.SE3.Identity() for _ in range(model.njoints)]
    for j in range(1, model.njoints):
        p = model.parents[j]
        G[j] = G[p] * links[p] * data.liMi[j] * bearing[j]
    return qg, G, links


def _beam_radius(robot, link: str) -> float:
    sec = robot.spec.links[link].section
    d = sec.dimensions
    if sec.shape == "circle":
        r = 0.5 * d["diameter"]
    elif sec.shape == "tube":
        r = 0.5 * d["outer_diameter"]
    else:
        r = 0.5 * max(d["width"], d["height"])
    return max(float(r), 0.004 * float(robot.length_scale))


def ghost_overlay(robot, deflection, *, exaggeration: float, samples: int = 9,
                  color: RGBA | None = None) -> GhostOverlay:
    """The exaggerated deflected shape of ``robot`` under ``deflection.wrench``.

    Parameters
    ----------
    deflection : Deflection
        From :func:`stiffkit.deflection` (method ``joints`` or ``vjm``).
    exaggeration : float
        Factor ``X`` > 0 on every displacement (stated in the legend).
    samples : int
        Points per beam segment of the bent centre lines (≥ 2).
    """
    exaggeration = positive_number("exaggeration", exaggeration)
    defs = element_deformations(robot, deflection)
    return ghost_from_deformations(robot, deflection.q, deflection.frame,
                                   deflection.joint_deflection, defs, exaggeration=exaggeration,
                                   samples=samples, color=color)


def ghost_from_deformations(robot, q, frame: str, joint_deflection, deformations, *,
                            exaggeration: float, samples: int = 9,
                            color: RGBA | None = None) -> GhostOverlay:
    """The ghost of ``robot`` at ``q`` moved by ``exaggeration`` times the joint deflections
    (nv,) [rad or m] and the element deformations ``[(element, u_e)]`` (in each element's
    frame E [m, rad], :func:`element_deformations`); :func:`ghost_overlay` for a load, the
    mode shapes of :mod:`stiffkit.modal.viz` for a vibration mode."""
    defs = list(deformations)
    qg, G, links = deflected_kinematics(robot, q, joint_deflection, defs, exaggeration)
    xi = np.linspace(0.0, 1.0, max(int(samples), 2))
    lines, bent = [], []
    before = {}  # joint id -> motion of the link's earlier segments
    for e, u in defs:
        if e.kind != "link":
            continue
        prev = before.get(e.joint_id, pin.SE3.Identity())
        pts = hermite_centre_line(e.start, e.placement.rotation, e.placement.translation,
                                  exaggeration * np.asarray(u), xi)
        M = G[e.joint_id] * prev
        world = pts @ np.array(M.rotation).T + np.array(M.translation)
        lines.append(CentreLine(e.name, e.owner, world, _beam_radius(robot, e.owner)))
        if e.owner not in bent:
            bent.append(e.owner)
        T = e.placement * _small_motion(exaggeration * np.asarray(u)) * e.placement.inverse()
        before[e.joint_id] = prev * T
    f = robot.model.frames[robot.frame_id(frame)]
    oMf = G[f.parentJoint] * links[f.parentJoint] * f.placement
    return GhostOverlay(float(exaggeration), qg, np.array([g.homogeneous for g in G]),
                        frame, np.array(oMf.homogeneous), tuple(lines), tuple(bent),
                        color or COLORS["ghost"])


def auto_exaggeration(deflection, reach: float) -> float:
    """A nice factor making the result frame's ghost displacement about 8 % of ``reach`` [m]
    (at least 1)."""
    dp = float(np.linalg.norm(deflection.displacement[:3]))
    if dp <= 0:
        return 1.0
    return max(1.0, nice_scale(0.08 * reach / dp))
