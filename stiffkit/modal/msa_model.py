r"""Method ``msa``: the robot at ``q`` as a frame structure with masses (any structure).

The structure is :func:`stiffkit.methods.msa.build_structure`'s — beams along the centre lines,
joint elements between coincident nodes (the rigid directions of joints, supports and rigid
offsets are eliminated exactly, ``u = T u_r``; nothing is a penalty spring), spec closures for
closed loops — with a node at every URDF centre of mass (tied rigidly to the nearest point of
its link's centre line, as ``vjm`` splits its segments there). Masses, global DOFs
``[ux, uy, uz, rx, ry, rz]`` per node:

- each URDF link inertia as a 6x6 nodal mass at its centre of mass (``diag(m I, R I_c Rᵀ)``),
  the payload as a point mass at the result frame's node;
- under ``mass="beams"`` every beam element cut into ``beam_elements`` pieces
  (:func:`stiffkit.msa.subdivide`, build_structure's ``mesh``) with its lumped or consistent
  element mass (:mod:`.beam_mass`) rotated to global axes (``Tᵀ M_e T``), in
  place of the URDF inertia of the links with a beam;
- a joint's reflected armature on the relative rotation (translation) of its two nodes along
  its axis, ``n² I_m (θ_b − θ_a)·a``.

The reduced mass ``M_r = Tᵀ M T`` is non-zero on few unknowns (the *mass DOFs*); the massless
rest is condensed exactly with the factorised ``K_r``: the modal problem is solved on the mass
DOFs with the flexibility ``F_mm = (K_r⁻¹)_mm``. Timoshenko links (``shear = true``) get
msa's Timoshenko elements and the shear-deformable mass matrix with rotary inertia, as in
``vjm``; the geometric stiffness of gravity is ``vjm`` and ``joints`` only.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import NotImplementedMethod
from ..frames import LOCAL
from ..links import link_inertias
from ..loads import PointLoad
from ..methods.msa import build_structure
from ..msa import Analysis
from ..msa.dofs import DOF_NAMES
from ..robot import Robot
from ..state import KinematicState
from .bodies import armature, beam_links, piece_mass, rigid_bodies
from .system import System

__all__ = ["msa_system"]


def _mass_points(robot: Robot) -> list[PointLoad]:
    """A massless rider at every URDF centre of mass (the ``split_at_masses`` cut points)."""
    out = []
    for name, (Y, jid) in link_inertias(robot).items():
        if Y.mass > 0.0:
            out.append(PointLoad(jid, np.array(Y.lever), np.zeros(6), name))
    for j in range(1, robot.model.njoints):
        for name, Y in rigid_bodies(robot, j, "urdf"):
            if name.endswith("(remainder)"):
                out.append(PointLoad(j, np.array(Y.lever), np.zeros(6), name))
    return out


class _Masses:
    """A COO collector of the full mass matrix (6 DOFs per node)."""

    def __init__(self, n_nodes: int):
        self.n = 6 * n_nodes
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []

    def add(self, dofs: np.ndarray, block: np.ndarray) -> None:
        r, c = np.meshgrid(dofs, dofs, indexing="ij")
        self.rows.append(r.ravel())
        self.cols.append(c.ravel())
        self.vals.append(np.asarray(block, dtype=float).ravel())

    def matrix(self) -> sp.csr_matrix:
        if not self.vals:
            return sp.csr_matrix((self.n, self.n))
        return sp.coo_matrix((np.concatenate(self.vals), (np.concatenate(self.rows),
                                                          np.concatenate(self.cols))),
                             shape=(self.n, self.n)).tocsr()


def _node_dofs(node: int) -> np.ndarray:
    return 6 * int(node) + np.arange(6)


def _assemble_masses(robot, state, rs, structure, lines, loads, *, mass, payload, beam_mass,
                     use_armature) -> sp.csr_matrix:
    sink = _Masses(structure.n_nodes)
    node_of = {pl.name: n for pl, n in zip(loads, rs.load_nodes, strict=True)}
    for j in range(1, robot.model.njoints):
        R = np.asarray(state.joint_placement(j).rotation)
        for name, Y in rigid_bodies(robot, j, mass):
            block = np.zeros((6, 6))
            block[:3, :3] = Y.mass * np.eye(3)
            block[3:, 3:] = R @ np.asarray(Y.inertia) @ R.T
            sink.add(_node_dofs(node_of[name]), block)
    if payload > 0.0:
        sink.add(_node_dofs(rs.tip)[:3], payload * np.eye(3))
    for link in beam_links(robot, mass).values():
        for e in lines.get(link, ()):
            Ml = piece_mass(robot, link, float(structure.lengths[e]), beam_mass)
            T = np.kron(np.eye(4), structure.rotations[e])
            a, b = structure.elements.connectivity[e]
            sink.add(np.concatenate([_node_dofs(a), _node_dofs(b)]), T.T @ Ml @ T)
    arm = armature(robot, use_armature)
    for jt in robot.joints:
        if arm[jt.idx_v] == 0.0:
            continue
        el = structure.joints[rs.joint_elements[jt.name]]
        axis = el.frame[:, 2]
        part = slice(0, 3) if jt.kind == "prismatic" else slice(3, 6)
        dofs = np.concatenate([_node_dofs(el.node_a)[part], _node_dofs(el.node_b)[part]])
        aa = arm[jt.idx_v] * np.outer(axis, axis)
        sink.add(dofs, np.block([[aa, -aa], [-aa, aa]]))
    return sink.matrix()


def msa_system(robot: Robot, state: KinematicState, frame: str, reference_frame: str, *,
               mass: str, payload: float, gravity: bool, use_armature: bool, beam_mass: str,
               beam_elements: int) -> System:
    """The ``msa`` modal system at ``state.q`` (module docstring)."""
    if gravity:
        raise NotImplementedMethod(
            "the geometric stiffness of self-weight (gravity=True) is modelled by methods "
            "'joints' and 'vjm'; method 'msa' takes gravity=False")
    loads = _mass_points(robot)
    rs = build_structure(robot, state, frame, loads, mesh=int(beam_elements))
    structure, lines = rs.structure, rs.line_elements
    analysis = Analysis(structure)
    Mf = _assemble_masses(robot, state, rs, structure, lines, loads, mass=mass,
                          payload=payload, beam_mass=beam_mass, use_armature=use_armature)
    T = analysis.dofmap.T
    Mr = (T.T @ Mf @ T).tocsr()
    weight = np.asarray(abs(Mr).sum(axis=1)).ravel()
    mdofs = np.flatnonzero(weight > 0.0)
    n_red = analysis.n_unknowns
    if n_red == 0 or mdofs.size == 0:
        return _empty(robot)
    E = np.zeros((n_red, mdofs.size))
    E[mdofs, np.arange(mdofs.size)] = 1.0
    X, _ = analysis._factor.solve(E)  # K_r⁻¹ at the mass DOFs, on the factorisation of K_r
    U = np.asarray(T @ X)  # full displacements per unit force on each mass DOF
    tip = slice(6 * rs.tip, 6 * rs.tip + 6)
    G = U[tip]
    C = np.array(analysis.node_compliance(rs.tip))
    if reference_frame == LOCAL:
        R = np.asarray(state.frame_placement(frame).rotation)
        X6 = np.kron(np.eye(2), R.T)
        G, C = X6 @ G, X6 @ C @ X6.T
    Q = np.zeros((robot.nv, mdofs.size))
    for jt in robot.joints:
        el = structure.joints[rs.joint_elements[jt.name]]
        d = 2 if jt.kind == "prismatic" else 5
        rel = U[_node_dofs(el.node_b)] - U[_node_dofs(el.node_a)]
        Q[jt.idx_v] = (el.transform.T @ rel)[d]
    master = analysis.dofmap.master[mdofs]
    names = tuple(f"node {m // 6} {DOF_NAMES[m % 6]}" for m in master)
    units = tuple("m" if m % 6 < 3 else "rad" for m in master)
    F = X[mdofs]
    Mm = Mr[mdofs][:, mdofs].toarray()
    extra = {"structure": structure, "robot_structure": rs, "displacements": U,
             "line_elements": lines}
    return System(names, units, 0.5 * (F + F.T), 0.5 * (Mm + Mm.T), G, Q, 0.5 * (C + C.T),
                  extra=extra)


def _empty(robot: Robot) -> System:
    z = np.zeros((0, 0))
    return System((), (), z, z, np.zeros((6, 0)), np.zeros((robot.nv, 0)), np.zeros((6, 6)))
