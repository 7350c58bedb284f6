r"""One cluster of exact constraints eliminated along a spanning tree, in linear time.

The cluster's constraint *edges* (rigid joint directions ``node_a → node_b``, rigid offsets
``master → slave``) and the supports on its nodes are eliminated breadth first from its first
node (see :mod:`.constraints`). Each node ``v`` reached through tree edge ``e`` from parent
``p`` takes the rows of ``e`` and its own supports, ``[B | P]`` on ``[u_v; u_p]``, and a
Gauss–Jordan step with complete pivoting on ``B`` (:func:`_pivot_child`) gives its slaves
``s`` and new masters ``m``:

.. math:: u_v[s] = -\tilde P\, u_p - \tilde B_m\, u_v[m], \qquad
          T_v = \begin{bmatrix} -\tilde P\, T_p & -\tilde B_m \\ 0 & I \end{bmatrix}

(rows of ``T_v`` over the parent's masters, then the node's own). A rigid offset seen from its
master needs no pivoting (``B = I``): its slave's rows are ``−P T_p``, done for all such
children of a node in one product. Rows with no pivot among the node's DOFs, and the edges the
tree does not use, are *left over*: they are written on the masters (``L = Σ rows · T``) and
eliminated together by :func:`eliminate`, slaves preferred at the nodes farthest from the first
node; rows that are then zero are redundant.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .clusters import Cluster, _TreeSolve

__all__ = ["PIVOT_TOL", "eliminate", "eliminate_cluster"]

#: Entries below this (in unit-norm constraint rows) count as zero during elimination [-].
PIVOT_TOL = 1e-10
_AR6 = np.arange(6)
_I6 = np.eye(6)
_NONE = np.zeros(0, dtype=np.int64)


def eliminate(rows: np.ndarray, col_blocks: list[np.ndarray], *,
              all_rows: bool = False) -> tuple[list[int], np.ndarray]:
    """Gauss–Jordan elimination with complete pivoting inside each block of columns.

    Blocks are visited in order (preferred slaves first). Returns the slave columns and the
    reduced rows ``R`` (one per slave, ``R[i, slave_i] = 1`` and 0 at the other slaves);
    ``all_rows``: then the rows left with no pivot too (all of ``rows``, transformed).
    """
    a = rows.copy()
    m = a.shape[0]
    slaves: list[int] = []
    r = 0
    for block in col_blocks:
        free = list(block)
        while r < m and free:
            sub = np.abs(a[r:, free])
            i, j = np.unravel_index(int(np.argmax(sub)), sub.shape)
            if sub[i, j] <= PIVOT_TOL:
                break
            c = free.pop(j)
            a[[r, r + i]] = a[[r + i, r]]
            a[r] /= a[r, c]
            others = np.arange(m) != r
            a[others] -= np.outer(a[others, c], a[r])
            a[np.abs(a) < 1e-15] = 0.0
            slaves.append(c)
            r += 1
    return slaves, a if all_rows else a[:r]


def _pivot_child(rows: np.ndarray) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Gauss–Jordan step on the rows of one tree node, complete pivoting on its own DOFs.

    ``rows`` is ``(q, 12)``: the node's six DOFs, then its parent's. Returns the pivot columns
    (the node's slaves, in row order), the transformed rows ``G @ rows`` (pivot rows first,
    each 1 at its pivot and 0 at the other pivots; then the rows left with no pivot) and ``G``
    (the same steps on ``[rows | I]``). The same pivots as :func:`eliminate` would choose on
    this node's columns.
    """
    q = rows.shape[0]
    piv, a = eliminate(np.hstack([rows, np.eye(q)]), [_AR6], all_rows=True)
    return piv, a[:, :12], a[:, 12:]


def _concat(parts: list[tuple]) -> tuple:
    if not parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))


class _Tree:
    """The state of one cluster's elimination (see the module docstring)."""

    def __init__(self, nodes, ends, rows, m, supports):
        self.nodes, self.ends, self.rows, self.m, self.supports = nodes, ends, rows, m, supports
        nc = nodes.size
        self.start = np.concatenate([[0], np.cumsum(m)])[:-1]
        self.cols: list = [None] * nc
        self.blk: list = [None] * nc
        self.m_full: list[int] = []
        self.m_node: list[int] = []
        self.n_tree = 0  # tree rows so far
        self.s_tree: list[np.ndarray] = []  # the tree slave of each tree row (local DOF)
        self.ct: list[tuple] = []  # transformed rows: (position code, local DOF, value)
        self.g: list[tuple] = []  # G: (position code, original row, value)
        self.left: list[tuple] = []  # leftover rows: (node, other node or -1, (q, 12))
        self.n_left = 0

    def node(self, v: int, e: int, p: int) -> None:
        """Eliminate node ``v`` reached through edge ``e`` from ``p`` by a Gauss–Jordan step
        (``-1``, ``-1``: the first node)."""
        blocks, ids = [], []
        if e >= 0:
            rows = self.rows[e, : self.m[e]]
            blocks.append(rows if self.ends[e, 0] == v else np.hstack([rows[:, 6:], rows[:, :6]]))
            ids.append(self.start[e] + np.arange(self.m[e]))
        if v in self.supports:
            sid, ks = self.supports[v]
            unit = np.zeros((ks.size, 12))
            unit[np.arange(ks.size), ks] = 1.0
            blocks.append(unit)
            ids.append(sid)
        q = sum(i.size for i in ids)
        piv, red, g = _pivot_child(np.vstack(blocks)) if q else ([], np.zeros((0, 12)), None)
        nr = len(piv)
        new = [k for k in range(6) if k not in piv]
        cp, bp = (self.cols[p], self.blk[p]) if p >= 0 else (_NONE, np.zeros((6, 0)))
        b = np.zeros((6, cp.size + len(new)))
        if nr:
            b[piv, : cp.size] = -red[:nr, 6:] @ bp
            b[piv, cp.size :] = -red[:nr, new]
        b[new, cp.size + np.arange(len(new))] = 1.0
        self.cols[v] = np.concatenate([cp, len(self.m_full) + np.arange(len(new))])
        self.blk[v] = b
        self.m_full += [6 * int(self.nodes[v]) + k for k in new]
        self.m_node += [v] * len(new)
        if not q:
            return
        ids = np.concatenate(ids)
        c12 = np.concatenate([6 * v + _AR6, 6 * max(p, 0) + _AR6])
        pos = np.concatenate([self.n_tree + np.arange(nr),
                              -1 - (self.n_left + np.arange(q - nr))])
        i, j = np.nonzero(red)
        self.ct.append((pos[i], c12[j], red[i, j]))
        i, j = np.nonzero(g)
        self.g.append((pos[i], ids[j], g[i, j]))
        if q > nr:
            self.left.append((v, p, red[nr:]))
            self.n_left += q - nr
        self.s_tree.append(6 * v + np.asarray(piv, dtype=np.int64))
        self.n_tree += nr

    def six(self, vs: np.ndarray, es: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nodes ``vs`` reached through edges ``es`` of six rows (a rigid offset, a weld):
        ``B`` (the child's columns) is invertible (unit triangular or orthonormal), all six
        DOFs of the child are slaves, ``u_v = −B⁻¹ P u_p``. Returns ``X = B⁻¹ P`` (the
        transformed rows are ``[I | X]``) and ``G = B⁻¹``, ``(n, 6, 6)`` each."""
        rows = self.rows[es]
        child_first = (self.ends[es, 0] == vs)[:, None, None]
        B = np.where(child_first, rows[:, :, :6], rows[:, :, 6:])
        P = np.where(child_first, rows[:, :, 6:], rows[:, :, :6])
        plain = np.all(B == _I6, axis=(1, 2))  # a rigid offset seen from its master
        G = np.broadcast_to(_I6, B.shape).copy()
        X = P.copy()
        if not plain.all():
            G[~plain] = np.linalg.inv(B[~plain])
            X[~plain] = np.matmul(G[~plain], P[~plain])
            X[np.abs(X) < 1e-15] = 0.0
        return X, G

    def six_rows(self, vs, es, ps, pos, X, G) -> None:
        """The transformed rows ``[I | X]`` and ``G`` of :meth:`six`, tree rows from ``pos``."""
        r = (pos[:, None] + _AR6).reshape(-1)
        own = (6 * vs[:, None] + _AR6).reshape(-1)
        k, i, j = np.nonzero(X)
        self.ct.append((np.concatenate([r, pos[k] + i]), np.concatenate([own, 6 * ps[k] + j]),
                        np.concatenate([np.ones(r.size), X[k, i, j]])))
        k, i, j = np.nonzero(G)
        self.g.append((pos[k] + i, self.start[es][k] + j, G[k, i, j]))

    def loose(self, e: int) -> None:
        """An edge the tree does not use: its rows are left over as they are."""
        m = int(self.m[e])
        rows = self.rows[e, :m]
        pos = -1 - (self.n_left + np.arange(m))
        i, j = np.nonzero(rows)
        x, y = int(self.ends[e, 0]), int(self.ends[e, 1])
        c12 = np.concatenate([6 * x + _AR6, 6 * y + _AR6])
        self.ct.append((pos[i], c12[j], rows[i, j]))
        self.g.append((pos, self.start[e] + np.arange(m), np.ones(m)))
        self.left.append((x, y, rows))
        self.n_left += m

    def t_triplets(self) -> tuple:
        """Triplets (local DOF, master, value) of ``T``, nodes that share their masters
        (``cols``) stacked."""
        groups: dict[int, list[int]] = {}
        for v, c in enumerate(self.cols):
            groups.setdefault(id(c), []).append(v)
        parts = []
        for vs in groups.values():
            blocks = np.stack([self.blk[v] for v in vs])
            n, r, c = np.nonzero(blocks)
            parts.append((6 * np.asarray(vs)[n] + r, self.cols[vs[0]][c], blocks[n, r, c]))
        return _concat(parts)


def _bfs(ends: np.ndarray, nc: int):
    """Breadth-first spanning tree from node 0: the order, each node's edge to its parent and
    parent (``-1`` at node 0), its depth, and which edges the tree uses."""
    adj: list[list[int]] = [[] for _ in range(nc)]
    pairs = ends.tolist()
    for e, (x, y) in enumerate(pairs):
        adj[x].append(e)
        adj[y].append(e)
    depth = [-1] * nc
    via = [-1] * nc
    parent = [-1] * nc
    depth[0] = 0
    order = [0]
    for p in order:  # grows while it is read
        for e in adj[p]:
            x, y = pairs[e]
            w = y if x == p else x
            if depth[w] < 0:
                depth[w], via[w], parent[w] = depth[p] + 1, e, p
                order.append(w)
    tree = np.zeros(len(pairs), dtype=bool)
    tree[[e for e in via if e >= 0]] = True
    return order, np.asarray(via), np.asarray(parent), np.asarray(depth), tree


def eliminate_cluster(nodes: np.ndarray, ends: np.ndarray, rows: np.ndarray, m: np.ndarray,
                      labels: list, support_mask: np.ndarray):
    """Eliminate one cluster (module docstring).

    Parameters
    ----------
    nodes : (n,) int array
        The cluster's nodes, ascending.
    ends : (n_edges, 2) int array
        Each edge's two nodes as indices into ``nodes`` (``node_a``/master first).
    rows : (n_edges, 6, 12) array
        Each edge's constraint rows on ``[u_a; u_b]`` (the first ``m[e]`` rows are used).
    m : (n_edges,) int array
    labels : list
        Labels of the edges' rows, edge after edge (the supports' are added).
    support_mask : (n_nodes, 6) bool array

    Returns
    -------
    Cluster, T on the cluster's DOFs (CSR, ``(6 n, n_masters)``), each master's full DOF index.
    """
    nc = nodes.size
    labels = list(labels)
    supports: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for i in np.flatnonzero(support_mask[nodes].any(axis=1)):
        ks = np.flatnonzero(support_mask[nodes[i]])
        supports[int(i)] = (len(labels) + np.arange(ks.size), ks)
        labels += [("support", int(nodes[i]), int(k)) for k in ks]
    order, via, parent, depth, tree = _bfs(ends, nc)
    t = _Tree(nodes, ends, rows, m, supports)
    # nodes reached through six rows (rigid offsets, welds) without supports: T_v = −X_v T_p
    six = np.zeros(nc, dtype=bool)
    six[1:] = m[via[1:]] == 6
    six[list(supports)] = False
    fast = np.flatnonzero(six)
    X, G = t.six(fast, via[fast])
    which = np.full(nc, -1)
    which[fast] = np.arange(fast.size)
    pos = np.full(nc, -1)
    cols, blk = t.cols, t.blk
    for v in order:
        k = which[v]
        if k >= 0:
            p = parent[v]
            pos[v] = t.n_tree
            t.n_tree += 6
            t.s_tree.append(6 * v + _AR6)
            cols[v] = cols[p]
            blk[v] = -X[k] @ blk[p]
        else:
            t.node(v, int(via[v]), int(parent[v]))
    if fast.size:
        t.six_rows(fast, via[fast], parent[fast], pos[fast], X, G)
    for e in np.flatnonzero(~tree):
        t.loose(int(e))
    # the rows left over, on the masters, eliminated together
    n_m = len(t.m_full)
    L = np.zeros((t.n_left, n_m))
    i0 = 0
    for x, y, r in t.left:
        q = r.shape[0]
        L[i0 : i0 + q, cols[x]] += r[:, :6] @ blk[x]
        if y >= 0:
            L[i0 : i0 + q, cols[y]] += r[:, 6:] @ blk[y]
        i0 += q
    m_node = np.asarray(t.m_node, dtype=np.int64)
    m_full = np.asarray(t.m_full, dtype=np.int64)
    slaves: list[int] = []
    if t.n_left:
        prefer = sorted(set(t.m_node), key=lambda v: (-depth[v], -int(nodes[v])))
        slaves, R = eliminate(L, [np.flatnonzero(m_node == v) for v in prefer])
    tr, tc, tv = t.t_triplets()
    T = sp.csr_matrix((tv, (tr, tc)), shape=(6 * nc, n_m))
    keep = np.setdiff1d(np.arange(n_m), slaves)
    if slaves:
        e_rows = np.concatenate([keep, np.repeat(slaves, keep.size)])
        e_cols = np.concatenate([np.arange(keep.size), np.tile(np.arange(keep.size), len(slaves))])
        e_vals = np.concatenate([np.ones(keep.size), -R[:, keep].reshape(-1)])
        T = T @ sp.csr_matrix((e_vals, (e_rows, e_cols)), shape=(n_m, keep.size))
        T.eliminate_zeros()
    return _cluster(t, nodes, labels, L, slaves, m_node, m_full), T, m_full[keep]


def _cluster(t: _Tree, nodes, labels, L, slaves, m_node, m_full) -> Cluster:
    """The :class:`Cluster` with the transformed rows its multipliers need."""
    ends, rows = t.ends, t.rows
    cols12 = np.concatenate([6 * ends[:, :1] + _AR6, 6 * ends[:, 1:] + _AR6], axis=1)
    e, i, j = np.nonzero(rows)  # (rows past m[e] are zero)
    orig = [(t.start[e] + i, cols12[e, j], rows[e, i, j])]
    for v, (ids, ks) in t.supports.items():
        orig.append((ids, 6 * v + ks, np.ones(ks.size)))
    n_tree = t.n_tree
    ct, g = _concat(t.ct), _concat(t.g)
    ct = (np.where(ct[0] < 0, n_tree - 1 - ct[0], ct[0]), ct[1], ct[2])  # leftover after tree
    g = (np.where(g[0] < 0, n_tree - 1 - g[0], g[0]), g[1], g[2])
    s_tree = np.concatenate(t.s_tree) if t.s_tree else _NONE
    s_left = 6 * m_node[slaves] + m_full[slaves] % 6
    solve = _TreeSolve(n_rows=len(labels), n_dofs=6 * nodes.size, n_tree=n_tree, ct=ct, g=g,
                       s_tree=s_tree, s_left=np.asarray(s_left, dtype=np.int64),
                       l_left=L[:, slaves])
    dofs = (6 * nodes[:, None] + _AR6).reshape(-1)
    return Cluster(nodes, dofs, tuple(labels), _concat(orig), solve)
