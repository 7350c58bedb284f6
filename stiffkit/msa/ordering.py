"""Fill-reducing orderings computed on the graph of nodes (six times smaller than the DOFs).

Measured on a 100,000-element frame (218,160 unknowns): SuperLU with ``MMD_AT_PLUS_A`` on the
DOFs 2.3 s, with ``COLAMD`` 2.4 s (18 % more fill; 2.6× slower on a 21,660-unknown frame),
with this node-graph order 1.4–2.0 s; PARDISO with its own METIS order 1.5 s, with this
node-graph order 0.33 s.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .backends import pardiso_solver

__all__ = ["fill_reducing_order", "band_order"]

#: Node graphs up to this size keep their natural order.
ORDER_MIN_NODES = 30
#: Node graphs from this size on are ordered by PARDISO's minimum degree (if PARDISO factorises);
#: smaller ones by SuperLU's, which is as good there and has less set-up.
PARDISO_ORDER_SIZE = 5_000


def fill_reducing_order(n_nodes: int, edges: np.ndarray, node_of: np.ndarray, backend: str):
    """Fill-reducing permutation of the DOFs, computed on the graph of nodes (6× smaller).

    The DOFs of a node stay together. Minimum degree of the node graph by PARDISO for large
    graphs factorised by PARDISO (``iparm(2) = 0``, analysis phase only, permutation returned
    with ``iparm(5) = 2``), else SuperLU's ``MMD_AT_PLUS_A`` (measured faster than ``COLAMD``
    here, see the module docstring).

    Parameters
    ----------
    n_nodes : int
        Number of nodes.
    edges : (m, 2) int array
        Node pairs coupled by an element or a joint.
    node_of : (n,) int array
        Node of each DOF (unknown) of the matrix to factorise.
    backend : str
        Back-end that will factorise (``"pardiso"`` orders with PARDISO).

    Returns
    -------
    (n,) int array
        ``perm`` with ``K[perm][:, perm]`` the matrix to factorise.
    """
    n = node_of.size
    if backend == "dense":
        return np.arange(n)
    if backend == "band":
        return band_order(n_nodes, edges, node_of)[0]
    g, index, _, _ = _node_graph(n_nodes, edges, node_of)
    m = g.shape[0]
    if m <= ORDER_MIN_NODES:  # nothing to gain
        return np.arange(n)
    g.data[:] = -1.0
    degree = -np.asarray(g.sum(axis=1)).ravel()
    g = (g + sp.diags(degree + 1.0)).tocsc()  # SPD (diagonally dominant) with g's pattern
    if backend == "pardiso" and m >= PARDISO_ORDER_SIZE:
        solver = pardiso_solver(mtype=2)
        solver.set_iparm(1, 1)
        solver.set_iparm(2, 0)  # minimum degree
        solver.set_iparm(5, 2)  # return the permutation
        solver.perm = np.zeros(m, dtype=np.int32)
        upper = sp.triu(g, format="csr")
        try:  # analysis phase only (11): the ordering without a numeric factorisation
            solver._check_A(upper)
            solver.set_phase(11)
            solver._call_pardiso(upper, np.zeros((m, 1)))
        except AttributeError:  # a pypardiso without these internals: analyse + factorise
            solver.factorize(upper)
        rank = np.argsort(solver.perm - 1)
        solver.free_memory(everything=True)
    else:
        lu = spla.splu(
            g, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )
        rank = lu.perm_c
    return np.lexsort((np.arange(n), rank[index[node_of]]))


def _node_graph(n_nodes: int, edges: np.ndarray, node_of: np.ndarray):
    """The graph of the nodes that carry unknowns, as a symmetric CSR adjacency (``m × m``).

    Returns ``(g, index, a, b)``: ``index`` maps a node to its row of ``g`` (valid for the
    nodes in ``node_of``), ``a, b`` are the edge ends between such nodes, in rows of ``g``.
    """
    used = np.zeros(n_nodes, dtype=bool)
    used[node_of] = True
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    edges = edges[used[edges].all(axis=1)]
    index = np.cumsum(used) - 1
    m = int(used.sum())
    a, b = index[edges[:, 0]], index[edges[:, 1]]
    g = sp.coo_matrix((np.ones(2 * a.size), (np.r_[a, b], np.r_[b, a])), shape=(m, m)).tocsr()
    return g, index, a, b


def band_order(n_nodes: int, edges: np.ndarray, node_of: np.ndarray) -> tuple[np.ndarray, int]:
    """Reverse Cuthill–McKee permutation of the DOFs (on the node graph) and its bandwidth.

    The DOFs of a node stay together, nodes in the order of
    ``scipy.sparse.csgraph.reverse_cuthill_mckee`` of the node graph.

    Parameters
    ----------
    n_nodes, edges, node_of
        As :func:`fill_reducing_order`.

    Returns
    -------
    perm : (n,) int array
        ``K[perm][:, perm]`` is the banded matrix.
    half_bandwidth : int
        Largest ``i - j`` [unknowns] over the couplings of the permuted matrix (a bound from
        the node graph: whole nodes apart, plus the DOFs within a node).
    """
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    n = node_of.size
    g, index, a, b = _node_graph(n_nodes, edges, node_of)
    m = g.shape[0]
    rank = np.empty(m, dtype=np.int64)
    rank[reverse_cuthill_mckee(g, symmetric_mode=True)] = np.arange(m)
    perm = np.lexsort((np.arange(n), rank[index[node_of]]))
    # unknowns per node after the reduction, and where each node's block starts in perm
    counts = np.bincount(rank[index[node_of]], minlength=m)
    start = np.concatenate([[0], np.cumsum(counts)])
    if a.size:
        lo, hi = np.minimum(rank[a], rank[b]), np.maximum(rank[a], rank[b])
        couple = int((start[hi + 1] - 1 - start[lo]).max())
    else:
        couple = 0
    within = int(counts.max(initial=1)) - 1
    return perm, max(couple, within)
