"""The dense constraint elimination that stiffkit used before the tree elimination (imported by
tests/test_msa_constraints.py as an independent reference).

One Gauss–Jordan elimination with complete pivoting on each cluster's whole constraint matrix
(all rows of all its rigid joint directions, rigid offsets and supports), columns visited node by
node from the node farthest from the cluster's first node: O(n³) in the cluster's nodes, so only
for small models. Returns ``T`` (dense), the master DOFs and, per cluster, its DOFs, dense rows
and labels (multipliers by dense least squares).
"""

from __future__ import annotations

import numpy as np

from stiffkit.msa.constraints import _components, _rigid_link_rows
from stiffkit.msa.joints import rigid_rows
from stiffkit.msa.tree import eliminate as _eliminate


def _depths(nodes, edges):
    adj = {v: [] for v in nodes}
    for a, b in edges:
        if a in adj:
            adj[a].append(b)
            adj[b].append(a)
    depth = {nodes[0]: 0}
    frontier = [nodes[0]]
    while frontier:
        nxt = []
        for v in frontier:
            for w in adj[v]:
                if w not in depth:
                    depth[w] = depth[v] + 1
                    nxt.append(w)
        frontier = nxt
    return depth


def dense_dof_map(structure):
    """``(T, master, clusters)`` with ``clusters`` a list of ``(dofs, rows, labels)``."""
    n_nodes, joints = structure.n_nodes, structure.joints
    support_mask, nodes = structure.support_mask, structure.nodes
    n_full = 6 * n_nodes
    rigid = [(j, *rigid_rows(joint)) for j, joint in enumerate(joints)]
    rigid = [(j, r, d) for j, r, d in rigid if len(d)]
    edges = [(joints[j].node_a, joints[j].node_b) for j, _, _ in rigid]
    link_rows = [(m, s, _rigid_link_rows(nodes[s] - nodes[m])) for m, s in structure.rigid_links]
    edges += [(m, s) for m, s, _ in link_rows]
    groups = _components(n_nodes, edges)
    node_group = np.full(n_nodes, -1)
    for g, members in enumerate(groups):
        node_group[members] = g
    is_master = ~support_mask.reshape(-1).copy()
    in_cluster = np.repeat(node_group >= 0, 6)
    is_master[in_cluster] = False
    slave_rows, clusters = [], []
    for g, members in enumerate(groups):
        local = {v: i for i, v in enumerate(members)}
        dofs = (6 * np.asarray(members)[:, None] + np.arange(6)).reshape(-1)
        rows, labels = [], []
        for j, r, d in rigid:
            ja, jb = joints[j].node_a, joints[j].node_b
            if node_group[ja] != g:
                continue
            full = np.zeros((len(d), 6 * len(members)))
            full[:, 6 * local[ja] : 6 * local[ja] + 6] += r[:, :6]
            full[:, 6 * local[jb] : 6 * local[jb] + 6] += r[:, 6:]
            rows.append(full)
            labels += [("joint", j, int(k)) for k in d]
        for i, (m, s, r) in enumerate(link_rows):
            if node_group[m] != g:
                continue
            full = np.zeros((6, 6 * len(members)))
            full[:, 6 * local[m] : 6 * local[m] + 6] += r[:, :6]
            full[:, 6 * local[s] : 6 * local[s] + 6] += r[:, 6:]
            rows.append(full)
            labels += [("rigid", i, k) for k in range(6)]
        for v in members:
            for k in np.flatnonzero(support_mask[v]):
                row = np.zeros((1, 6 * len(members)))
                row[0, 6 * local[v] + k] = 1.0
                rows.append(row)
                labels.append(("support", v, int(k)))
        c = np.vstack(rows)
        depth = _depths(members, [e for e in edges if node_group[e[0]] == g])
        order = sorted(members, key=lambda v: (-depth.get(v, 0), -v))
        blocks = [np.arange(6 * local[v], 6 * local[v] + 6) for v in order]
        slaves, reduced = _eliminate(c, blocks)
        masters = np.setdiff1d(np.arange(6 * len(members)), slaves)
        is_master[dofs[masters]] = True
        slave_rows.append((dofs[slaves], dofs[masters], -reduced[:, masters]))
        clusters.append((dofs, c, tuple(labels)))
    master = np.flatnonzero(is_master)
    red = np.full(n_full, -1)
    red[master] = np.arange(master.size)
    T = np.zeros((n_full, master.size))
    T[master, np.arange(master.size)] = 1.0
    for s_dofs, m_dofs, coef in slave_rows:
        T[np.ix_(s_dofs, red[m_dofs])] = coef
    return T, master, clusters
