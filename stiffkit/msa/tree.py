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


def eliminate(rows: np.ndarray, col_blocks: list[np.ndarray]) -> tuple[list[int], np.ndarray]:
    """Gauss–Jordan elimination with complete pivoting inside each block of columns.

    Blocks are visited in order (preferred slaves first). Returns the slave columns and the
    reduced rows ``R`` (one per slave, ``R[i, slave_i] = 1`` and 0 at the other slaves).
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
    return slaves, a[:r]


def _pivot_child(rows: np.ndarray) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Gauss–Jordan step on the rows of one tree node, complete pivoting on its own DOFs.

    ``rows`` is ``(q, 12)``: the node's six DOFs, then its parent's. Returns the pivot columns
    (the node's slaves, in row order), the transformed rows ``G @ rows`` (pivot rows first,
    each 1 at its pivot and 0 at the other pivots; then the rows left with no pivot) and ``G``.
    The same pivots as :func:`eliminate` would choose on this node's columns.
    """
    q = rows.shape[0]
    a = rows.copy()
    g = np.eye(q)
    free = list(range(6))
    piv: list[int] = []
    while len(piv) < q and free:
        r = len(piv)
        sub = np.abs(a[r:, free])
        i, j = np.unravel_index(int(np.argmax(sub)), sub.shape)
        if sub[i, j] <= PIVOT_TOL:
            break
        c = free.pop(j)
        a[[r, r + i]] = a[[r + i, r]]
        g[[r, r + i]] = g[[r + i, r]]
        s = a[r, c]
        a[r] /= s
        g[r] /= s
        others = np.arange(q) != r
        f = a[others, c]
        a[others] -= np.outer(f, a[r])
        g[others] -= np.outer(f, g[r])
        a[np.abs(a) < 1e-15] = 0.0
        piv.append(c)
    return piv, a, g


def _block_triplets(nodes: np.ndarray, blocks: np.ndarray, cols: np.ndarray) -> tuple:
    """Triplets (local DOF, master, value) of rows of ``T``: ``blocks[i]`` (6 × k) of node
    ``nodes[i]`` over masters ``cols`` (k)."""
    i, r, c = np.nonzero(blocks)
    return 6 * nodes[i] + r, cols[c], blocks[i, r, c]


def _concat(parts: list[tuple]) -> tuple:
    if not parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))


class _Tree:
    """The state of one cluster's elimination (see the module docstring)."""

    def __init__(self, nodes: np.ndarray, ends: np.ndarray, rows: np.ndarray, m: np.ndarray,
                 supports: dict):
        self.nodes, self.ends, self.rows, self.supports = nodes, ends, rows, supports
        nc = nodes.size
        self.start = np.concatenate([[0], np.cumsum(m)])[:-1]
        self.m = m
        # a rigid offset seen from its master: B = I, no pivoting
        self.plain = (m == 6) & np.all(rows[:, :, 6:] == _I6, axis=(1, 2))
        self.cols: list = [None] * nc
        self.blk: list = [None] * nc
        self.m_full: list[int] = []
        self.m_node: list[int] = []
        self.s_tree: list[int] = []
        self.t_parts: list[tuple] = []  # rows of T: (nodes, blocks, cols)
        self.ct_tree: list[tuple] = []  # transformed rows of pivoted nodes
        self.ct_left: list[tuple] = []
        self.g_parts: list[tuple] = []  # G of pivoted nodes (position code, original row, value)
        self.left: list[tuple] = []  # leftover rows: (node, other node or -1, (q, 12))
        self.n_left = 0
        n_rows = int(m.sum()) + sum(ids.size for ids, _ in supports.values())
        self.same = np.full(n_rows, -1)  # original row → tree position (rows kept as they are)
        self.same_left = np.full(n_rows, -1)  # original row → leftover position

    def node(self, v: int, e: int, p: int) -> None:
        """Eliminate node ``v`` reached through edge ``e`` from ``p`` (``-1``, ``-1``: the
        first node)."""
        blocks, ids = [], []
        if e >= 0:
            x = self.ends[e, 0]
            rows = self.rows[e, : self.m[e]]
            blocks.append(rows if x == v else np.hstack([rows[:, 6:], rows[:, :6]]))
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
        cols = np.concatenate([cp, len(self.m_full) + np.arange(len(new))])
        self.cols[v], self.blk[v] = cols, b
        self.t_parts.append(_block_triplets(np.array([v]), b[None], cols))
        self.m_full += [6 * int(self.nodes[v]) + k for k in new]
        self.m_node += [v] * len(new)
        if not q:
            return
        ids = np.concatenate(ids)
        c12 = np.concatenate([6 * v + _AR6, 6 * max(p, 0) + _AR6])
        n_t = len(self.s_tree)
        i, j = np.nonzero(red[:nr])
        self.ct_tree.append((n_t + i, c12[j], red[i, j]))
        pos = np.concatenate([n_t + np.arange(nr), -1 - (self.n_left + np.arange(q - nr))])
        i, j = np.nonzero(g)
        self.g_parts.append((pos[i], ids[j], g[i, j]))
        if q > nr:
            i, j = np.nonzero(red[nr:])
            self.ct_left.append((self.n_left + i, c12[j], red[nr:][i, j]))
            self.left.append((v, p, red[nr:]))
            self.n_left += q - nr
        self.s_tree += [6 * v + k for k in piv]

    def offsets(self, p: int, vs: list[int], es: list[int]) -> None:
        """Rigid offsets ``es`` from ``p`` to their slaves ``vs`` (``B = I``): ``T_v = −P T_p``."""
        vs_a, es_a = np.asarray(vs), np.asarray(es)
        cp = self.cols[p]
        blocks = -np.matmul(self.rows[es_a, :, :6], self.blk[p])
        for v, b in zip(vs, blocks, strict=True):
            self.cols[v], self.blk[v] = cp, b
        self.t_parts.append(_block_triplets(vs_a, blocks, cp))
        ids = (self.start[es_a][:, None] + _AR6).reshape(-1)
        self.same[ids] = len(self.s_tree) + np.arange(ids.size)
        self.s_tree += (6 * vs_a[:, None] + _AR6).reshape(-1).tolist()

    def loose(self, e: int) -> None:
        """An edge the tree does not use: its rows are left over as they are."""
        m = int(self.m[e])
        ids = self.start[e] + np.arange(m)
        self.left.append((int(self.ends[e, 0]), int(self.ends[e, 1]), self.rows[e, :m]))
        self.same_left[ids] = self.n_left + np.arange(m)
        self.n_left += m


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
    t = _Tree(nodes, ends, rows, m, supports)
    adj: list[list[int]] = [[] for _ in range(nc)]
    for e, (x, y) in enumerate(ends.tolist()):
        adj[x].append(e)
        adj[y].append(e)
    depth = np.full(nc, -1)
    tree = np.zeros(len(ends), dtype=bool)
    depth[0] = 0
    t.node(0, -1, -1)
    order = [0]
    for p in order:  # breadth first; grows while it is read
        fast_v, fast_e = [], []
        for e in adj[p]:
            x, y = int(ends[e, 0]), int(ends[e, 1])
            w = y if x == p else x
            if depth[w] >= 0:
                continue
            depth[w] = depth[p] + 1
            tree[e] = True
            order.append(w)
            if x == p and t.plain[e] and w not in supports:
                fast_v.append(w)
                fast_e.append(e)
            else:
                t.node(w, e, p)
        if fast_v:
            t.offsets(p, fast_v, fast_e)
    for e in np.flatnonzero(~tree):
        t.loose(int(e))
    # the rows left over, on the masters, eliminated together
    n_m = len(t.m_full)
    L = np.zeros((t.n_left, n_m))
    i0 = 0
    for x, y, r in t.left:
        q = r.shape[0]
        L[i0 : i0 + q, t.cols[x]] += r[:, :6] @ t.blk[x]
        if y >= 0:
            L[i0 : i0 + q, t.cols[y]] += r[:, 6:] @ t.blk[y]
        i0 += q
    m_node = np.asarray(t.m_node, dtype=np.int64)
    m_full = np.asarray(t.m_full, dtype=np.int64)
    slaves: list[int] = []
    if t.n_left:
        prefer = sorted(set(t.m_node), key=lambda v: (-depth[v], -int(nodes[v])))
        slaves, R = eliminate(L, [np.flatnonzero(m_node == v) for v in prefer])
    tr, tc, tv = _concat(t.t_parts)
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
    orig_r, orig_c, orig_v = t.start[e] + i, cols12[e, j], rows[e, i, j]
    if t.supports:
        sr = np.concatenate([ids for ids, _ in t.supports.values()])
        sc = np.concatenate([6 * v + ks for v, (_, ks) in t.supports.items()])
        orig_r = np.concatenate([orig_r, sr])
        orig_c = np.concatenate([orig_c, sc])
        orig_v = np.concatenate([orig_v, np.ones(sr.size)])
    n_tree = len(t.s_tree)
    pos = np.where(t.same >= 0, t.same, np.where(t.same_left >= 0, n_tree + t.same_left, -1))
    kept = pos[orig_r] >= 0  # rows that are their own transformed rows
    ct = _concat(t.ct_tree + [(n_tree + r, c, v) for r, c, v in t.ct_left]
                 + [(pos[orig_r[kept]], orig_c[kept], orig_v[kept])])
    same = np.flatnonzero(pos >= 0)
    g = _concat(t.g_parts + [(pos[same], same, np.ones(same.size))])
    g = (np.where(g[0] < 0, n_tree - 1 - g[0], g[0]), g[1], g[2])
    s_left = 6 * m_node[slaves] + m_full[slaves] % 6
    solve = _TreeSolve(n_rows=len(labels), n_dofs=6 * nodes.size, n_tree=n_tree, ct=ct, g=g,
                       s_tree=np.asarray(t.s_tree, dtype=np.int64),
                       s_left=np.asarray(s_left, dtype=np.int64), l_left=L[:, slaves])
    dofs = (6 * nodes[:, None] + _AR6).reshape(-1)
    return Cluster(nodes, dofs, tuple(labels), (orig_r, orig_c, orig_v), solve)
