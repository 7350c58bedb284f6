r"""Exact constraints by elimination: supports, rigid joint directions, rigid offsets, ``u = T q``.

All constraints are homogeneous, :math:`C u = 0`: a support fixes a DOF, a rigid joint
direction equates a relative motion to zero, a rigid offset moves a node with another as a
rigid body. Instead of penalty springs they are eliminated: the DOFs are split into *masters*
(kept, the reduced unknowns ``q``) and *slaves*, which are exact linear combinations of
masters. Then :math:`K_r = T^T K T`, :math:`f_r = T^T f`.

Nodes that no rigid joint direction or rigid offset touches keep their DOFs (a support just
removes them). The others form *clusters* (:class:`~.clusters.Cluster`: nodes coupled by
those constraints, with the supports on them). Each cluster is eliminated along a spanning
tree, breadth first from its first node, in linear time: the rows of a tree edge (and the
supports of its child node) are solved for DOFs of the child node by a Gauss–Jordan step with
complete pivoting on the child's six columns, so the child's row of ``T`` is its parent's
row times a 6×6 matrix plus the child's own new masters, and ``node_b`` of a joint is the slave
while its released DOFs remain masters with their own names. Rows the tree leaves over —
closures of loops, redundant constraints, supports of a second node — are expressed on the
masters and eliminated together (a small dense elimination, which prefers slaves at the nodes
farthest from the first node); rows that are then zero are redundant.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .clusters import Cluster
from .joints import rigid_rows
from .tree import PIVOT_TOL, eliminate_cluster

__all__ = ["Cluster", "DofMap", "PIVOT_TOL", "build_dof_map"]


@dataclass(frozen=True, eq=False)
class DofMap:
    """Map between full DOFs (``6 * n_nodes``) and reduced unknowns ``q``: ``u = T q``.

    Attributes
    ----------
    T : scipy.sparse.csr_matrix, shape (n_full, n_reduced)
    plain : (n_full,) int array
        Reduced index of an unconstrained DOF, -1 for a fixed DOF outside clusters, -2 for a
        DOF in a cluster (use ``T``).
    master : (n_reduced,) int array
        Full DOF index that each reduced unknown is (masters are original DOFs).
    clusters : tuple of Cluster
    """

    T: sp.csr_matrix
    plain: np.ndarray
    master: np.ndarray
    clusters: tuple

    @property
    def n_reduced(self) -> int:
        return int(self.master.shape[0])

    def permuted(self, perm: np.ndarray) -> DofMap:
        """The same map with the reduced unknowns reordered: new unknown ``i`` is old
        ``perm[i]`` (used to assemble directly in a fill-reducing order)."""
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.size)
        T = sp.csr_matrix((self.T.data, inv[self.T.indices], self.T.indptr), shape=self.T.shape)
        plain = np.where(self.plain >= 0, inv[np.maximum(self.plain, 0)], self.plain)
        return DofMap(T=T, plain=plain, master=self.master[perm], clusters=self.clusters)


def _components(n_nodes: int, edges: list[tuple[int, int]]) -> list[list[int]]:
    parent = list(range(n_nodes))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in edges:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for a, b in edges:
        for v in (a, b):
            groups.setdefault(find(v), [])
    for v in {v for e in edges for v in e}:
        groups[find(v)].append(v)
    return [sorted(g) for g in groups.values()]


def _rigid_link_rows(r: np.ndarray) -> np.ndarray:
    """Rows on ``[u_m; u_s]`` of rigid offsets ``r = x_s − x_m`` (``(3,)`` or ``(n, 3)`` [m]):
    ``u_s − u_m + [r]× θ_m = 0`` (i.e. ``u_s = u_m + θ_m × r``) and ``θ_s − θ_m = 0``;
    ``(6, 12)`` or ``(n, 6, 12)``."""
    r = np.asarray(r, dtype=float)
    rows = np.zeros((*r.shape[:-1], 6, 12))
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rows[..., 0, 4], rows[..., 0, 5] = -z, y  # [r]×
    rows[..., 1, 3], rows[..., 1, 5] = z, -x
    rows[..., 2, 3], rows[..., 2, 4] = -y, x
    i = np.arange(3)
    rows[..., i, i] = -1.0
    rows[..., i, 6 + i] = 1.0
    rows[..., 3 + i, 3 + i] = -1.0
    rows[..., 3 + i, 9 + i] = 1.0
    return rows


def build_dof_map(
    n_nodes: int, joints, support_mask: np.ndarray, rigid_links=(), nodes=None
) -> DofMap:
    """Eliminate supports, rigid joint directions and rigid offsets exactly.

    Parameters
    ----------
    n_nodes : int
    joints : sequence of Joint
    support_mask : (n_nodes, 6) bool array
    rigid_links : sequence of (master, slave)
        Rigid offsets between distinct nodes (needs ``nodes``).
    nodes : (n_nodes, 3) array, optional
        Node coordinates [m], for the offsets of ``rigid_links``.

    Returns
    -------
    DofMap
        Time and memory linear in the constrained nodes where the constraints form a tree
        (plus a dense elimination of the rows loops and redundant constraints leave over).
    """
    n_full = 6 * n_nodes
    support_mask = np.asarray(support_mask, dtype=bool)
    pairs, rows, counts, labels = [], [], [], []
    for j, joint in enumerate(joints):
        r, d = rigid_rows(joint)
        if len(d):
            pairs.append((joint.node_a, joint.node_b))
            rows.append(np.vstack([r, np.zeros((6 - len(d), 12))]))
            counts.append(len(d))
            labels.append([("joint", j, int(k)) for k in d])
    links = np.asarray(rigid_links, dtype=np.int64).reshape(-1, 2)
    if links.size:
        xyz = np.asarray(nodes, dtype=float)
        rows += list(_rigid_link_rows(xyz[links[:, 1]] - xyz[links[:, 0]]))
        pairs += [tuple(p) for p in links.tolist()]
        counts += [6] * len(links)
        labels += [[("rigid", i, k) for k in range(6)] for i in range(len(links))]
    groups = _components(n_nodes, pairs)
    node_group = np.full(n_nodes, -1)
    local = np.full(n_nodes, -1)
    for g, members in enumerate(groups):
        node_group[members] = g
        local[members] = np.arange(len(members))
    pairs_a = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    rows_a = np.asarray(rows).reshape(-1, 6, 12)
    counts_a = np.asarray(counts, dtype=np.int64)
    edge_group = node_group[pairs_a[:, 0]]
    by_group = np.argsort(edge_group, kind="stable")
    bounds = np.searchsorted(edge_group[by_group], np.arange(len(groups) + 1))

    is_master = ~support_mask.reshape(-1).copy()
    in_cluster = np.repeat(node_group >= 0, 6)
    is_master[in_cluster] = False
    clusters, parts = [], []
    for g, members in enumerate(groups):
        es = by_group[bounds[g] : bounds[g + 1]]
        cluster, T_c, masters = eliminate_cluster(
            np.asarray(members), local[pairs_a[es]], rows_a[es], counts_a[es],
            [lab for e in es for lab in labels[e]], support_mask,
        )
        is_master[masters] = True
        clusters.append(cluster)
        parts.append((cluster.dofs, T_c.tocoo(), masters))

    master = np.flatnonzero(is_master)
    red = np.full(n_full, -1)
    red[master] = np.arange(master.size)
    plain = red.copy()
    plain[in_cluster] = -2
    outside = master[~in_cluster[master]]
    ri, ci, vi = [outside], [red[outside]], [np.ones(outside.size)]
    for dofs, t, masters in parts:
        ri.append(dofs[t.row])
        ci.append(red[masters[t.col]])
        vi.append(t.data)
    T = sp.csr_matrix(
        (np.concatenate(vi), (np.concatenate(ri), np.concatenate(ci))),
        shape=(n_full, master.size),
    )
    return DofMap(T=T, plain=plain, master=master, clusters=tuple(clusters))
