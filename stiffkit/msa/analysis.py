r"""Linear static analysis: assemble once, factorise once, solve many load cases.

.. math:: K_r\,q = T^T f, \qquad u = T q

with :math:`K_r = T^T K T` the stiffness reduced by the exact constraints (supports, rigid
joint directions) — Gonçalves et al. 2016, eq. 33, :math:`\Delta x = K^{-1} F`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from .assembly import assemble_reduced, element_dofs, symmetric_from_lower
from .backends import BAND_MAX, prefer_band
from .beam import local_end_forces, to_global, to_local
from .constraints import build_dof_map
from .loads import LoadCase, load_vector
from .ordering import band_order, fill_reducing_order
from .results import StaticResult
from .singular import diagnose
from .solver import Factorization, NumericallySingular, choose_backend
from .structure import Structure

__all__ = ["Analysis", "solve"]


class Analysis:
    """A structure assembled, reduced by its exact constraints and factorised (once).

    Parameters
    ----------
    structure : Structure
    backend : {"auto", "cholmod", "pardiso", "band", "splu", "dense"}
        Sparse factorisation (see :mod:`stiffkit.msa.solver`).

    Attributes
    ----------
    backend : str
        The back-end actually used.

    Raises
    ------
    SingularStructure
        If the structure is a mechanism (or has no supports); the error names the free DOFs.

    Examples
    --------
    >>> analysis = Analysis(structure)
    >>> result = analysis.solve(LoadCase.at_node(2, [1.0, 0, 0, 0, 0, 0]))
    >>> result.displacements[2]          # [m, rad]
    >>> analysis.node_compliance(2)       # 6x6 [m/N, m/(N·m); rad/N, rad/(N·m)]
    """

    def __init__(self, structure: Structure, *, backend: str = "auto"):
        if not isinstance(structure, Structure):
            raise InputError(f"Analysis needs a Structure, got {type(structure).__name__}")
        self.structure = structure
        dofmap = build_dof_map(
            structure.n_nodes,
            structure.joints,
            structure.support_mask,
            structure.rigid_links,
            structure.nodes,
        )
        self._factor = None
        self.backend = "none"
        if dofmap.n_reduced:
            self.backend = choose_backend(backend, dofmap.n_reduced)
            perm = None
            node_of = dofmap.master // 6
            edges = self._node_edges(dofmap)
            half_bandwidth = None
            if self.backend == "band" or (
                backend == "auto" and prefer_band(self.backend, dofmap.n_reduced)
            ):  # a slender structure goes to the band solver when its band is narrow
                band_perm, half_bandwidth = band_order(structure.n_nodes, edges, node_of)
                if self.backend == "band" or half_bandwidth <= BAND_MAX:
                    self.backend, perm = "band", band_perm
            if perm is None:
                perm = fill_reducing_order(structure.n_nodes, edges, node_of, self.backend)
            if np.any(perm != np.arange(perm.size)):
                dofmap = dofmap.permuted(perm)  # assemble directly in the factorisation order
        self.dofmap = dofmap
        band = None
        if self.backend == "band":  # summed straight into band storage
            self._lower, band = assemble_reduced(structure, dofmap, band=half_bandwidth)
        else:
            self._lower = assemble_reduced(structure, dofmap, lower=True)  # chunk by chunk
        self._stiffness = None
        if dofmap.n_reduced == 0:
            return
        try:
            self._factor = Factorization(
                self._lower, backend=self.backend, ordered=True, lower=True, band=band
            )
        except NumericallySingular as exc:
            raise diagnose(self.stiffness, self.dofmap, structure, str(exc)) from None

    @property
    def stiffness(self) -> sp.csc_matrix:
        """Reduced stiffness :math:`K_r = T^T K T` [N/m, N/rad, N·m/rad], full symmetric CSC,
        unknowns in the order of ``dofmap.master`` (a fill-reducing order)."""
        if self._stiffness is None:
            self._stiffness = symmetric_from_lower(self._lower)
        return self._stiffness

    def _node_edges(self, dofmap=None) -> np.ndarray:
        """Node pairs coupled by elements or joints (for the fill-reducing ordering).

        With ``dofmap``, a node of a cluster (rigid joint directions, rigid offsets) stands for
        the nodes of its cluster that carry its unknowns, so that what is attached to a slave
        node counts as coupled to them (else the order misses those couplings and the band
        comes out as wide as the matrix). The pairs an edge between two clusters stands for
        are formed once per pair of clusters (a sparse product), not once per edge."""
        st = self.structure
        joints = np.array([(j.node_a, j.node_b) for j in st.joints], dtype=np.int64)
        edges = np.concatenate([st.elements.connectivity, joints.reshape(-1, 2)])
        if dofmap is None or not dofmap.clusters:
            return edges
        n = st.n_nodes
        carries = np.zeros(n, dtype=bool)
        carries[dofmap.master // 6] = True
        group = np.arange(n) + len(dofmap.clusters)  # a node alone, or its cluster
        own_r, own_c, extra = [np.arange(n) + len(dofmap.clusters)], [np.arange(n)], []
        for g, cl in enumerate(dofmap.clusters):
            own = cl.nodes[carries[cl.nodes]]
            group[cl.nodes] = g
            own_r.append(np.full(own.size, g))
            own_c.append(own)
            if own.size > 1:
                extra.append(np.column_stack([np.full(own.size - 1, own[0]), own[1:]]))
        n_g = n + len(dofmap.clusters)
        owners = sp.csr_matrix((np.ones(sum(o.size for o in own_c)),
                                (np.concatenate(own_r), np.concatenate(own_c))), shape=(n_g, n))
        touched = (group[edges] < len(dofmap.clusters)).any(axis=1)
        ga, gb = group[edges[touched, 0]], group[edges[touched, 1]]
        pairs = sp.csr_matrix((np.ones(ga.size), (ga, gb)), shape=(n_g, n_g))
        cross = (owners.T @ pairs @ owners).tocoo()
        out = [edges[~touched], *extra, np.column_stack([cross.row, cross.col])]
        edges = np.concatenate(out).astype(np.int64)
        return edges[edges[:, 0] != edges[:, 1]]

    @property
    def n_unknowns(self) -> int:
        """Number of reduced unknowns (DOFs left after supports and rigid joints)."""
        return self.dofmap.n_reduced

    def _solve_full(self, f_full: np.ndarray) -> tuple[np.ndarray, float]:
        """Full displacements ``u = T K_r⁻¹ Tᵀ f`` for (N,) or (N, k) loads."""
        if self._factor is None:
            return np.zeros_like(f_full), 0.0
        fr = self.dofmap.T.T @ f_full
        try:
            q, res = self._factor.solve(fr)
        except NumericallySingular as exc:
            raise diagnose(self.stiffness, self.dofmap, self.structure, str(exc)) from None
        return self.dofmap.T @ q, res

    def solve(self, load_case: LoadCase) -> StaticResult:
        """Displacements, reactions and element forces of one load case.

        Parameters
        ----------
        load_case : LoadCase
            Nodal wrenches [N, N·m] and uniform line loads [N/m].

        Returns
        -------
        StaticResult
        """
        return self.solve_many([load_case])[0]

    def solve_many(self, load_cases: Sequence[LoadCase]) -> list[StaticResult]:
        """Solve several load cases with one factorisation (one multi-column solve).

        Parameters
        ----------
        load_cases : sequence of LoadCase

        Returns
        -------
        list of StaticResult
            In the order of ``load_cases``.
        """
        cases = list(load_cases)
        for c in cases:
            if not isinstance(c, LoadCase):
                raise InputError(f"expected LoadCase objects, got {type(c).__name__}")
        if not cases:
            return []
        vectors = [load_vector(self.structure, c) for c in cases]
        f = np.column_stack([v[0] for v in vectors])
        u, res = self._solve_full(f)
        out = []
        for k, case in enumerate(cases):
            _, f_nodal, p_local = vectors[k]
            out.append(self._result(case, u[:, k], f_nodal, p_local, res))
        return out

    def node_compliance(self, node: int) -> np.ndarray:
        r"""6×6 compliance at ``node`` from six unit load cases on one factorisation.

        :math:`C_{ij}` is DOF ``i`` of ``node`` under a unit load in DOF ``j`` (global axes),
        so :math:`\delta x = C w` for a wrench ``w`` at the node; symmetrised,
        :math:`C = (C + C^T)/2`.

        Parameters
        ----------
        node : int
            Node index.

        Returns
        -------
        (6, 6) array, read-only
            [m/N, m/(N·m); rad/N, rad/(N·m)], rows/columns ``ux, uy, uz, rx, ry, rz``.
        """
        n = self.structure.n_nodes
        if not isinstance(node, (int, np.integer)) or isinstance(node, bool) or not 0 <= node < n:
            raise InputError(f"node {node!r} does not exist; valid node indices are 0..{n - 1}")
        f = np.zeros((6 * n, 6))
        f[6 * int(node) + np.arange(6), np.arange(6)] = 1.0
        u, _ = self._solve_full(f)
        c = u[6 * int(node) : 6 * int(node) + 6]
        c = 0.5 * (c + c.T)
        c.setflags(write=False)
        return c

    def _element_forces(self, u: np.ndarray, p_local: np.ndarray) -> np.ndarray:
        st = self.structure
        el = st.elements
        u_local = to_local(st.rotations, u[element_dofs(el.connectivity)])
        q = local_end_forces(u_local, st.lengths, el.E, el.G, el.A, el.Iy, el.Iz, el.J,
                             Ay=el.Ay, Az=el.Az)
        return q - p_local

    def _result(self, case, u, f_nodal, p_local, res) -> StaticResult:
        st = self.structure
        n = st.n_nodes
        q = self._element_forces(u, p_local)
        # r = K u - f on every DOF = forces of the constraints (supports, rigid joints)
        dofs = element_dofs(st.elements.connectivity)
        weights = to_global(st.rotations, q).ravel()
        r = np.bincount(dofs.ravel(), weights=weights, minlength=6 * n).astype(float) - f_nodal
        wrenches = np.zeros((len(st.joints), 6))
        for j, joint in enumerate(st.joints):
            t = joint.transform
            k = joint.elastic_matrix
            if k.any():
                a, b = 6 * joint.node_a, 6 * joint.node_b
                delta = t.T @ (u[b : b + 6] - u[a : a + 6])
                force_b = -k @ delta
                wrenches[j] = force_b
                r[b : b + 6] -= t @ force_b
                r[a : a + 6] += t @ force_b
        reactions = np.where(st.support_mask.reshape(-1), r, 0.0)
        for cl in self.dofmap.clusters:
            lam = cl.multipliers(r[cl.dofs])
            reactions[cl.dofs] = 0.0
            for value, label in zip(lam, cl.labels, strict=True):
                kind, idx, d = label
                if kind == "support":
                    reactions[6 * idx + d] = value
                elif kind == "joint":
                    wrenches[idx, d] = value
        return StaticResult(
            displacements=u.reshape(n, 6),
            reactions=reactions.reshape(n, 6),
            supported=st.support_mask,
            element_forces=q,
            joint_wrenches=wrenches,
            residual=res,
            load_case=case,
        )


def solve(structure: Structure, load_case: LoadCase, *, backend: str = "auto") -> StaticResult:
    """Assemble, factorise and solve one load case: ``Analysis(structure).solve(load_case)``.

    Parameters
    ----------
    structure : Structure
    load_case : LoadCase
        Nodal wrenches [N, N·m] and line loads [N/m].
    backend : {"auto", "cholmod", "pardiso", "band", "splu", "dense"}

    Returns
    -------
    StaticResult
    """
    return Analysis(structure, backend=backend).solve(load_case)
