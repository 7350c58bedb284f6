r"""Vectorised assembly of the structure stiffness matrix (no Python loop over elements).

All element matrices are built as one ``(n, 12, 12)`` array, rotated with batched matmul and
scattered with one ``coo_matrix(...).tocsc()`` (duplicates summed). The exact constraints
:math:`u = T q` are applied to the COO triplets before the sparse matrix exists: entries of
unconstrained DOFs are renumbered, entries of fixed DOFs dropped, and only the few entries that
touch joint clusters are expanded through the rows of ``T`` — so :math:`K_r = T^T K T` costs one
pass over the triplets.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .beam import coefficient_table, global_from_table
from .constraints import DofMap
from .joints import joint_spring_matrices

__all__ = ["element_dofs", "element_matrices", "assemble_full", "assemble_reduced"]


def element_dofs(pairs: np.ndarray) -> np.ndarray:
    """Global DOF indices ``(n, 12)`` of two-node elements given as ``(n, 2)`` node pairs."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return (6 * pairs[:, :, None] + np.arange(6)).reshape(-1, 12)


def coefficients(structure) -> np.ndarray:
    """The :func:`.beam.coefficient_table` of all frame elements, ``(n_elements, 21)``."""
    el = structure.elements
    return coefficient_table(structure.lengths, el.E, el.G, el.A, el.Iy, el.Iz, el.J,
                             Ay=el.Ay, Az=el.Az)


def element_matrices(structure, subset=slice(None), entries=None, table=None) -> np.ndarray:
    """Global 12×12 stiffness of the frame elements ``subset`` (all by default)
    [N/m, N/rad, N·m/rad], ``(n, 12, 12)``; with ``entries`` (flat indices ``12 i + j``)
    only those, ``(n, m)``. ``table``: :func:`coefficients` of all elements, if at hand."""
    table = coefficients(structure) if table is None else table
    k = global_from_table(table[subset], structure.rotations[subset], entries)
    return k if entries is not None else k.reshape(-1, 12, 12)


#: Elements per pass of :func:`assemble_reduced` (bounds its temporaries: about 25 MB).
ASSEMBLY_CHUNK = 16_384


def _triplets(structure, k_elements: np.ndarray | None = None):
    """COO rows, columns and values of all element and joint-spring matrices."""
    if k_elements is None:
        k_elements = element_matrices(structure)
    itype = np.int32 if 6 * structure.n_nodes < 2**31 - 1 else np.int64
    everything = np.ones(structure.n_elements, dtype=bool)
    return _triplets_subset(structure, k_elements, everything, itype)


def assemble_full(structure, k_elements: np.ndarray | None = None) -> sp.csc_matrix:
    """Unconstrained stiffness ``K`` of the beams and joint springs, ``(6 n, 6 n)`` CSC.

    Rigid joint directions and supports are not in it (see :func:`assemble_reduced`).
    """
    rows, cols, vals = _triplets(structure, k_elements)
    n = 6 * structure.n_nodes
    return sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsc()


def _expand(rows, cols, vals, T: sp.csr_matrix):
    """Triplets of ``Tᵀ K T`` for the triplets ``(rows, cols, vals)`` of ``K``."""
    ptr, ind, dat = T.indptr, T.indices, T.data
    cr = ptr[rows + 1] - ptr[rows]
    cc = ptr[cols + 1] - ptr[cols]
    n_out = cr * cc
    total = int(n_out.sum())
    if total == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    e = np.repeat(np.arange(rows.size), n_out)
    start = np.cumsum(n_out) - n_out
    k = np.arange(total) - start[e]
    a, b = np.divmod(k, cc[e])
    pi = ptr[rows[e]] + a
    pj = ptr[cols[e]] + b
    return ind[pi], ind[pj], vals[e] * dat[pi] * dat[pj]


_IU, _JU = np.triu_indices(12)
_FLAT_UPPER = 12 * _IU + _JU


class _Coo:
    """Collects the lower-triangle triplets of :func:`assemble_reduced` for one COO → CSC."""

    chunk = ASSEMBLY_CHUNK

    def __init__(self, n: int, itype):
        self.n, self.itype = n, itype
        self.rows, self.cols, self.vals = [], [], []

    def add(self, lo, hi, vals) -> None:
        """Entries ``K[hi, lo] += vals`` (``hi >= lo``)."""
        self.rows.append(hi.reshape(-1))
        self.cols.append(lo.reshape(-1))
        self.vals.append(vals.reshape(-1))

    def lower(self) -> sp.csc_matrix:
        parts = (self.rows, self.cols, self.vals)
        if not self.rows:
            parts = ([np.zeros(0, self.itype)], [np.zeros(0, self.itype)], [np.zeros(0)])
        rr, cc, vv = (np.concatenate(x) if len(x) > 1 else x[0] for x in parts)
        self.rows, self.cols, self.vals = [], [], []
        low = sp.coo_matrix((vv, (rr, cc)), shape=(self.n, self.n))
        del rr, cc, vv
        return low.tocsc()


class _BandSum:
    """Sums the lower-triangle entries of :func:`assemble_reduced` straight into LAPACK lower
    band storage, ``ab[i - j, j] = K[i, j]`` (Fortran order, the layout ``dpbtrf`` factorises
    in place); ``fits`` turns false if an entry lies outside the band allocated.

    ``chunk`` elements at a time keep the temporaries of a chunk (about 2.4 kB per element)
    under a quarter of the band: glibc's heap trim threshold is twice its largest freed
    mmap (typically the band itself), and with the band and all the temporaries above it
    the heap grew past that threshold, so glibc returned the pages after each solve and
    faulted them in again on the next (1,600 faults, +3 ms on a 1,000-element frame;
    measured with ``mallinfo2`` and ``getrusage``).
    """

    BYTES_PER_ELEMENT = 2_400

    def __init__(self, n: int, half_bandwidth: int):
        self.width = half_bandwidth + 1
        band_bytes = 8 * self.width * n
        self.chunk = max(128, min(ASSEMBLY_CHUNK, band_bytes // (4 * self.BYTES_PER_ELEMENT)))
        self.ab = np.zeros((self.width, n), order="F")
        self.flat = self.ab.reshape(-1, order="F")  # a view: ab[i - j, j] is flat[w j + i - j]
        self.fits = True

    def add(self, lo, hi, vals) -> None:
        """Entries ``K[hi, lo] += vals`` (``hi >= lo``)."""
        if not self.fits or lo.size == 0:
            return
        position = hi.astype(np.intp).reshape(-1)
        position -= lo.reshape(-1)
        if position.max() >= self.width:  # a coupling the node graph did not show
            self.fits = False
            return
        position += self.width * lo.astype(np.intp).reshape(-1)
        np.add.at(self.flat, position, vals.reshape(-1))  # numpy >= 1.25: faster than bincount

    def lower(self) -> sp.csc_matrix:
        """The lower triangle read off the band: column by column, rows ascending (a sorted
        CSC, no COO → CSC conversion)."""
        width, n = self.ab.shape
        nz = np.flatnonzero(self.flat != 0)  # (a bool array: 5x faster than on the floats)
        col = nz // width
        itype = np.int32 if n < 2**31 - 1 else np.int64
        indices = (nz - col * (width - 1)).astype(itype)  # i = j + (k - w j)
        indptr = np.zeros(n + 1, dtype=itype)
        np.cumsum(np.bincount(col, minlength=n), out=indptr[1:])
        low = sp.csc_matrix((self.flat[nz], indices, indptr), shape=(n, n))
        low.has_sorted_indices = True
        return low


def assemble_reduced(
    structure,
    dofmap: DofMap,
    k_elements: np.ndarray | None = None,
    *,
    lower: bool = False,
    band: int | None = None,
):
    r"""Reduced stiffness :math:`K_r = T^T K T` on the master DOFs, CSC, symmetric.

    Elements whose twelve DOFs are all unconstrained are renumbered in one broadcast (their
    78 entries on and above the diagonal only, by symmetry); the others (at supports or joint
    clusters) go through the masks and the rows of ``T``.

    Parameters
    ----------
    structure : Structure
    dofmap : DofMap
        Exact elimination of supports and rigid joint directions.
    k_elements : (n, 12, 12) array, optional
        Global element matrices, if already computed.
    lower : bool
        Return only the lower triangle (with the diagonal), as the factorisations read it;
        otherwise the full symmetric matrix.
    band : int, optional
        Sum the lower triangle straight into LAPACK band storage for this half-bandwidth
        [unknowns] (see :func:`.ordering.band_order`) and return it too (implies ``lower``);
        the CSC matrix is then read off the band, and no triplet array outlives its chunk.
        If the matrix turns out wider, the band returned is ``None`` (the CSC is right).

    Returns
    -------
    scipy.sparse.csc_matrix
        ``(n_reduced, n_reduced)`` [N/m, N/rad, N·m/rad].
    (band + 1, n_reduced) array, Fortran order, or None
        With ``band``: ``ab[i - j, j] = K_r[i, j]`` for ``0 <= i - j <= band``.
    """
    n = dofmap.n_reduced
    itype = np.int32 if 6 * structure.n_nodes < 2**31 - 1 else np.int64
    out = _BandSum(n, band) if band is not None else _Coo(n, itype)
    plain = dofmap.plain.astype(itype)
    red = plain[element_dofs(structure.elements.connectivity)]
    clean = (red >= 0).all(axis=1)
    # the elements off supports and joint clusters, a chunk at a time (the 78 entries on and
    # above the diagonal of a chunk's element matrices, then only the triplets are kept)
    index = np.flatnonzero(clean)
    chunk = out.chunk
    table = coefficients(structure) if k_elements is None else None
    for a in range(0, index.size, chunk):
        part = index[a:a + chunk]
        if k_elements is None:
            upper = element_matrices(structure, part, _FLAT_UPPER, table)
        else:
            upper = np.take(k_elements[part].reshape(-1, 144), _FLAT_UPPER, axis=1)
        rc = red[part]
        ri, rj = np.take(rc, _IU, axis=1), np.take(rc, _JU, axis=1)
        out.add(np.minimum(ri, rj), np.maximum(ri, rj), upper)
        del upper, rc, ri, rj
    rest = np.flatnonzero(~clean)
    if k_elements is None:
        k_rest = element_matrices(structure, rest, None, table)
    else:
        k_rest = k_elements[rest]
    joints = structure.joints
    on_cluster = np.array([plain[6 * j.node_a] == -2 or plain[6 * j.node_b] == -2
                           for j in joints], dtype=bool)
    rows, cols, vals = _triplets_subset(structure, k_rest, rest, itype, ~on_cluster)
    if on_cluster.any():  # springs of joints on clusters: Dᵀ K D, D = Fᵀ (T_b − T_a)
        lo, hi, v = _cluster_springs(structure, dofmap, np.flatnonzero(on_cluster))
        out.add(lo.astype(itype), hi.astype(itype), v)
    if rows.size:
        pr, pc = plain[rows], plain[cols]
        fast = (pr >= pc) & (pc >= 0)
        out.add(pc[fast], pr[fast], vals[fast])
        slow = (pr == -2) | (pc == -2)
        if slow.any():
            er, ec, ev = _expand(rows[slow], cols[slow], vals[slow], dofmap.T)
            keep = er >= ec
            out.add(ec[keep].astype(itype), er[keep].astype(itype), ev[keep])
    if band is None:
        low = out.lower()
        return low if lower else symmetric_from_lower(low)
    if out.fits:
        return out.lower(), out.ab
    del out  # too narrow: assemble again through COO (rare: rigid links far apart)
    return assemble_reduced(structure, dofmap, k_elements, lower=True), None


def symmetric_from_lower(low: sp.csc_matrix) -> sp.csc_matrix:
    """Full symmetric matrix :math:`L + L^T - \\mathrm{diag}(L)` from its lower triangle."""
    return (low + low.T - sp.diags(low.diagonal())).tocsc()


def _triplets_subset(structure, k_elements, subset, itype, joints=None):
    """COO triplets (full DOF numbering) of the elements in ``subset`` (``k_elements``: their
    matrices) and of joint springs (those where the mask ``joints`` is true, all by default)."""
    pairs = [structure.elements.connectivity[subset]]
    mats = [k_elements]
    if structure.joints:
        kj = joint_spring_matrices(structure.joints)
        keep = np.abs(kj).reshape(len(kj), -1).max(axis=1) > 0
        if joints is not None:
            keep &= joints
        if keep.any():
            pairs.append(np.array([(j.node_a, j.node_b) for j in structure.joints])[keep])
            mats.append(kj[keep])
    dofs = element_dofs(np.concatenate(pairs)).astype(itype)
    vals = np.concatenate(mats)
    rows = np.broadcast_to(dofs[:, :, None], vals.shape).reshape(-1)
    cols = np.broadcast_to(dofs[:, None, :], vals.shape).reshape(-1)
    return rows, cols, vals.reshape(-1)


def _cluster_springs(structure, dofmap: DofMap, which: np.ndarray):
    r"""Lower-triangle triplets ``(lo, hi, value)`` of the reduced stiffness of the springs of
    joints ``which`` (indices into ``structure.joints``) [N/m, N·m/rad].

    A joint's elastic directions stretch by :math:`\delta = F_6^T (u_b - u_a) = D q` with
    :math:`D = F_6^T (T_b - T_a)`, so its part of :math:`K_r` is :math:`D^T K_{loc} D`: the
    rank of its elastic directions (one row for a joint spring), not the 144 entries of its
    12×12 matrix, is multiplied out through the rows of ``T`` (which, in a long chain of rigid
    offsets and joints, hold every joint upstream)."""
    m_r, m_c, m_v, k_r, k_c, k_v = [], [], [], [], [], []
    n_el = 0
    for j in which:
        joint = structure.joints[j]
        k = joint.elastic_matrix
        el = np.flatnonzero((k != 0).any(axis=0) | (k != 0).any(axis=1))
        if not el.size:
            continue
        t = joint.transform[:, el]  # (6, e): global DOF → each elastic local direction
        rows = n_el + np.repeat(np.arange(el.size), 6)
        for node, sign in ((joint.node_b, 1.0), (joint.node_a, -1.0)):
            m_r.append(rows)
            m_c.append(np.tile(6 * node + np.arange(6), el.size))
            m_v.append(sign * t.T.reshape(-1))
        kr, kc = np.meshgrid(n_el + np.arange(el.size), n_el + np.arange(el.size), indexing="ij")
        k_r.append(kr.reshape(-1))
        k_c.append(kc.reshape(-1))
        k_v.append(k[np.ix_(el, el)].reshape(-1))
        n_el += el.size
    n = dofmap.T.shape[0]
    if not n_el:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    M = sp.csr_matrix((np.concatenate(m_v), (np.concatenate(m_r), np.concatenate(m_c))),
                      shape=(n_el, n))
    D = (M @ dofmap.T).tocsr()
    K = sp.csr_matrix((np.concatenate(k_v), (np.concatenate(k_r), np.concatenate(k_c))),
                      shape=(n_el, n_el))
    low = sp.tril(D.T @ (K @ D), format="coo")
    return low.col, low.row, low.data
