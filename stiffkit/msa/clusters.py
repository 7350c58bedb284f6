r"""A cluster of exact constraints and its Lagrange multipliers (constraint forces).

A *cluster* is a set of nodes coupled by rigid joint directions and rigid offsets, with the
supports on those nodes: constraint rows :math:`C u_c = 0` on the cluster's DOFs ``u_c``.
:mod:`.constraints` eliminates them edge by edge along a spanning tree of the cluster (each
tree edge's rows, transformed by a small Gauss–Jordan step :math:`G_e`, are solved for DOFs of
the child node, the *tree slaves*); the rows left over (closures, redundant constraints,
supports away from the root) are eliminated together on the masters (the *leftover slaves*).

The multipliers ``λ`` of the rows — joint wrenches in rigid directions, support reactions —
solve :math:`C^T \lambda = r` with ``r = K u − f`` on the cluster's DOFs. With the transformed
rows :math:`\tilde C = G C` ordered tree rows first, :math:`\tilde C` restricted to the slave
columns is

.. math:: \begin{bmatrix} A_{11} & A_{12} \\ B & A_{22} \end{bmatrix}

with :math:`A_{11}` unit lower triangular (tree order), so the tree part is one sparse
triangular solve, :math:`O(n)`, and only the leftover rows need a small dense solve (their
Schur complement, which is the leftover rows on the masters, ``L``, restricted to the leftover
slaves). Redundant rows make ``λ`` non-unique: the minimum-norm ``λ`` is returned, as a
least-squares solve of the whole system would give. Small clusters take that dense
least-squares solve directly (:data:`DENSE_DOFS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = ["Cluster", "DENSE_DOFS"]

#: Clusters with at most this many DOFs get their multipliers from a dense least-squares solve.
DENSE_DOFS = 120


@dataclass(frozen=True, eq=False)
class Cluster:
    """Nodes coupled by rigid joint directions and rigid offsets, with their constraint rows.

    ``rows @ u[dofs] = 0``; ``labels[i]`` is ``("support", node, dof)``,
    ``("joint", joint_index, local_direction)`` or ``("rigid", link_index, direction)``.

    Attributes
    ----------
    nodes : (n,) int array
        The cluster's nodes, ascending.
    dofs : (6 n,) int array
        Their full DOF indices.
    labels : tuple
        What each constraint row is.
    rows : scipy.sparse.csr_matrix, shape (len(labels), 6 n)
        The constraint rows on ``u[dofs]`` (built on first use).
    """

    nodes: np.ndarray
    dofs: np.ndarray
    labels: tuple
    _rows: tuple = field(repr=False)  # (row, col, value) triplets of ``rows``
    _solve: _TreeSolve = field(repr=False)

    @cached_property
    def rows(self) -> sp.csr_matrix:
        r, c, v = self._rows
        return sp.csr_matrix((v, (r, c)), shape=(len(self.labels), self.dofs.size))

    def multipliers(self, r: np.ndarray) -> np.ndarray:
        r"""Multipliers ``λ`` of the rows, :math:`\mathrm{rows}^T \lambda = r` [N, N·m].

        Parameters
        ----------
        r : (6 n,) array
            ``K u − f`` on ``dofs``: what the constraints must carry [N, N·m].

        Returns
        -------
        (len(labels),) array
            Minimum-norm solution (unique unless rows are redundant), in the order of
            ``labels``.
        """
        if self.dofs.size <= DENSE_DOFS:
            lam, *_ = np.linalg.lstsq(self.rows.T.toarray(), r, rcond=None)
            return lam
        return self._solve.solve(r)


@dataclass(frozen=True, eq=False)
class _TreeSolve:
    """What the multiplier solve needs from the elimination (see the module docstring).

    ``ct``: transformed rows (triplets on the cluster's local DOFs), the ``n_tree`` tree rows
    first, then the leftover rows; ``g``: triplets of ``G`` (transformed row, original row);
    ``s_tree``: the tree slave of each tree row (local DOF); ``s_left``: leftover slaves (local
    DOFs); ``l_left``: the leftover rows on the leftover slaves' masters, ``(k, len(s_left))``.
    """

    n_rows: int
    n_dofs: int
    n_tree: int
    ct: tuple
    g: tuple
    s_tree: np.ndarray
    s_left: np.ndarray
    l_left: np.ndarray

    @cached_property
    def _parts(self):
        r, c, v = self.ct
        ct = sp.csr_matrix((v, (r, c)), shape=(self.n_rows, self.n_dofs))
        gr, gc, gv = self.g
        g = sp.csr_matrix((gv, (gr, gc)), shape=(self.n_rows, self.n_rows))
        tree, left = ct[: self.n_tree], ct[self.n_tree :]
        a11t = sp.csr_matrix(tree[:, self.s_tree].T)  # unit upper triangular
        a11t.sort_indices()
        return a11t, tree[:, self.s_left].tocsc(), left[:, self.s_tree].tocsc(), g.T.tocsr()

    def _tree_solve(self, a11t, y: np.ndarray) -> np.ndarray:
        if a11t.shape[0] == 0:
            return np.zeros_like(y)
        return spla.spsolve_triangular(a11t, y, lower=False, unit_diagonal=True)

    def solve(self, r: np.ndarray) -> np.ndarray:
        a11t, a12, b, gt = self._parts
        r_tree = r[self.s_tree]
        k = self.n_rows - self.n_tree
        lam_left = np.zeros(k)
        if k:
            x0 = self._tree_solve(a11t, r_tree)
            rhs = r[self.s_left] - a12.T @ x0
            lam_left, *_ = np.linalg.lstsq(self.l_left.T, rhs, rcond=None)
            r_tree = r_tree - b.T @ lam_left
        lam = gt @ np.concatenate([self._tree_solve(a11t, r_tree), lam_left])
        n_dep = k - self.s_left.size
        if n_dep > 0:  # redundant rows: remove the part of λ along the null space of Cᵀ
            _, _, vt = np.linalg.svd(self.l_left.T)
            z = vt[self.s_left.size :].T  # (k, n_dep): Lᵀ z = 0
            null = gt @ np.vstack([-self._tree_solve(a11t, b.T @ z).reshape(-1, n_dep), z])
            lam = lam - null @ np.linalg.lstsq(null, lam, rcond=None)[0]
        return lam
