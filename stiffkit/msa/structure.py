"""The structure model: nodes, frame elements, joints and supports (no robot, no Pinocchio)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .beam import element_axes
from .dofs import DOF_NAMES, dof_mask
from .elements import FrameElements, default_references
from .joints import Joint

__all__ = ["Support", "Structure"]

#: Coincidence tolerance of joint nodes, relative to the size of the structure [-].
COINCIDENT_RTOL = 1e-9
#: Smallest sine between an element axis and its reference vector [-].
MIN_REFERENCE_SINE = 1e-6


@dataclass(frozen=True, eq=False)
class Support:
    """Fix some DOFs of a node (displacement 0 [m], rotation 0 [rad], global axes).

    Parameters
    ----------
    node : int
        Node index.
    dofs : str or iterable
        Fixed DOFs: ``"all"`` (default, a clamp), ``"translations"`` (a pin), ``"rotations"``,
        names such as ``("ux", "rz")``, indices 0..5 or six booleans.
    """

    node: int
    dofs: tuple[bool, ...] | str | Iterable = "all"

    def __post_init__(self) -> None:
        if (
            not isinstance(self.node, (int, np.integer))
            or isinstance(self.node, bool)
            or (self.node < 0)
        ):
            raise InputError(f"Support.node must be a node index >= 0, got {self.node!r}")
        object.__setattr__(self, "node", int(self.node))
        object.__setattr__(self, "dofs", dof_mask(self.dofs, what="Support.dofs"))

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the fixed DOFs, e.g. ``("ux", "uy", "uz")``."""
        return tuple(n for n, m in zip(DOF_NAMES, self.dofs, strict=True) if m)




@dataclass(frozen=True, eq=False)
class Structure:
    """A frame structure: nodes with 6 DOFs, beams, joints between coincident nodes, supports.

    Parameters
    ----------
    nodes : (n_nodes, 3) array
        Node coordinates [m] in the global frame.
    elements : FrameElements, optional
        Beam elements; ``None`` for a structure of joints only.
    joints : sequence of Joint
        Joints between coincident nodes (rigid directions become exact constraints).
    supports : sequence of Support
        Fixed DOFs. A structure without supports is a mechanism (rigid-body motion).
    rigid_links : sequence of (master, slave) node pairs
        Rigid offsets between distinct nodes (exact constraints, no penalty): the slave moves
        with the master as a rigid body, ``u_s = u_m + θ_m × (x_s − x_m)``, ``θ_s = θ_m``.

    Attributes
    ----------
    lengths : (n_elements,) array
        Element lengths [m].
    rotations : (n_elements, 3, 3) array
        Element rotations, rows = local axes in global coordinates.
    support_mask : (n_nodes, 6) bool array
        True where a DOF is fixed.

    Raises
    ------
    InputError
        Unknown node indices, zero-length elements, a reference vector parallel to its
        element, joint nodes that do not coincide, non-finite coordinates.
    """

    nodes: np.ndarray
    elements: FrameElements | None = None
    joints: tuple[Joint, ...] = field(default=(), kw_only=True)
    supports: tuple[Support, ...] = field(default=(), kw_only=True)
    rigid_links: tuple[tuple[int, int], ...] = field(default=(), kw_only=True)
    lengths: np.ndarray = field(init=False, repr=False, compare=False)
    rotations: np.ndarray = field(init=False, repr=False, compare=False)
    support_mask: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.shape[0] == 0:
            raise InputError(f"Structure.nodes has shape {nodes.shape}; expected (n_nodes, 3) [m]")
        if not np.all(np.isfinite(nodes)):
            raise InputError("Structure.nodes holds non-finite coordinates")
        object.__setattr__(self, "nodes", readonly(nodes))
        elements = FrameElements.empty() if self.elements is None else self.elements
        if not isinstance(elements, FrameElements):
            raise InputError("Structure.elements must be a FrameElements (or None)")
        object.__setattr__(self, "elements", elements)
        joints = tuple(self.joints)
        supports = tuple(self.supports)
        for j in joints:
            if not isinstance(j, Joint):
                raise InputError(f"Structure.joints holds {type(j).__name__}; expected Joint")
        for s in supports:
            if not isinstance(s, Support):
                raise InputError(f"Structure.supports holds {type(s).__name__}; expected Support")
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "supports", supports)
        links = []
        for i, pair in enumerate(self.rigid_links):
            try:
                m, s = (int(v) for v in pair)
            except (TypeError, ValueError):
                raise InputError(
                    f"rigid link {i}: expected (master, slave) node indices, got {pair!r}"
                ) from None
            self._check_node(m, f"rigid link {i}: master")
            self._check_node(s, f"rigid link {i}: slave")
            if m == s:
                raise InputError(f"rigid link {i} ties node {m} to itself; give two nodes")
            links.append((m, s))
        object.__setattr__(self, "rigid_links", tuple(links))
        self._check_elements()
        self._check_joints()
        mask = np.zeros((self.n_nodes, 6), dtype=bool)
        if supports:
            fixed = np.fromiter((s.node for s in supports), dtype=np.int64, count=len(supports))
            bad = np.flatnonzero(fixed >= self.n_nodes)
            if bad.size:
                self._check_node(int(fixed[bad[0]]), "Support.node")
            np.logical_or.at(mask, fixed, np.array([s.dofs for s in supports], dtype=bool))
        mask.setflags(write=False)
        object.__setattr__(self, "support_mask", mask)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of frame elements."""
        return len(self.elements)

    @property
    def size(self) -> float:
        """Largest extent of the structure along a global axis [m] (1 for a single point)."""
        extent = float(np.max(np.ptp(self.nodes, axis=0)))
        return extent if extent > 0 else 1.0

    def _check_node(self, node: int, what: str) -> None:
        if not 0 <= node < self.n_nodes:
            raise InputError(
                f"{what} {node} does not exist; valid node indices are 0..{self.n_nodes - 1}"
            )

    def _check_elements(self) -> None:
        el = self.elements
        conn = el.connectivity
        bad = np.flatnonzero((conn < 0).any(axis=1) | (conn >= self.n_nodes).any(axis=1))
        if bad.size:
            e = int(bad[0])
            raise InputError(
                f"element {e} refers to node(s) {conn[e].tolist()}; valid node indices are"
                f" 0..{self.n_nodes - 1}"
            )
        xa, xb = self.nodes[conn[:, 0]], self.nodes[conn[:, 1]]
        d = xb - xa
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        short = np.flatnonzero(length <= COINCIDENT_RTOL * self.size)
        if short.size:
            e = int(short[0])
            raise InputError(
                f"element {e} (nodes {conn[e, 0]}-{conn[e, 1]}) has zero length; coincident"
                " nodes are joined by a Joint, not a beam"
            )
        ref = el.reference
        defaults = default_references(d / length[:, None])
        if ref is None:
            ref = defaults
        else:
            ref = np.where(np.isnan(ref), defaults, ref)
        length, rotation, sin_ref = element_axes(xa, xb, ref)
        parallel = np.flatnonzero(~(sin_ref > MIN_REFERENCE_SINE))
        if parallel.size:
            e = int(parallel[0])
            raise InputError(
                f"the reference vector {ref[e].tolist()} of element {e} is parallel to its axis"
                f" {(d[e] / length[e]).round(6).tolist()}; give a reference vector that points"
                " to the local +y side, not along the element"
            )
        length.setflags(write=False)
        rotation.setflags(write=False)
        object.__setattr__(self, "lengths", length)
        object.__setattr__(self, "rotations", rotation)

    def _check_joints(self) -> None:
        tol = COINCIDENT_RTOL * self.size
        for i, j in enumerate(self.joints):
            self._check_node(j.node_a, f"joint {i}: node_a")
            self._check_node(j.node_b, f"joint {i}: node_b")
            gap = float(np.linalg.norm(self.nodes[j.node_b] - self.nodes[j.node_a]))
            if gap > tol:
                raise InputError(
                    f"{j.describe(i)}: the nodes are {gap:.3g} m apart; a joint couples two"
                    " nodes at the same position (join distant nodes with a beam)"
                )
