"""The band back-end of stiffkit.msa (LAPACK banded Cholesky in a reverse Cuthill-McKee order)
and how ``"auto"`` chooses it.

References: a dense LAPACK Cholesky solve (``numpy.linalg.solve``) of the same reduced
stiffness, SciPy's SuperLU back-end, and the half-bandwidth measured on the assembled matrix.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from stiffkit.errors import SingularStructure
from stiffkit.msa import (
    Analysis,
    FrameElements,
    Joint,
    LoadCase,
    NodalLoad,
    Structure,
    Support,
    backends,
)
from stiffkit.msa.assembly import assemble_reduced
from stiffkit.msa.constraints import build_dof_map
from stiffkit.msa.ordering import band_order

E, G, A, I, J = 2.1e11, 8.1e10, 4.0e-3, 3.0e-5, 5.0e-5  # [Pa, Pa, m², m⁴, m⁴]


def _frame(nx, ny, nz, bay=4.0, storey=3.0):
    """A multi-bay, multi-storey 3D frame clamped at the ground (benchmarks/msa_scaling.py)."""
    ix, iy, iz = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1),
                             indexing="ij")
    nodes = np.column_stack([ix.ravel() * bay, iy.ravel() * bay, iz.ravel() * storey])
    idx = np.arange(len(nodes)).reshape(nx + 1, ny + 1, nz + 1)
    conn = np.vstack([
        np.column_stack([idx[:, :, :-1].ravel(), idx[:, :, 1:].ravel()]),
        np.column_stack([idx[:-1, :, 1:].ravel(), idx[1:, :, 1:].ravel()]),
        np.column_stack([idx[:, :-1, 1:].ravel(), idx[:, 1:, 1:].ravel()]),
    ])
    el = FrameElements(conn, E=E, G=G, A=A, Iy=I, Iz=I, J=J)
    s = Structure(nodes, el, supports=[Support(int(n)) for n in idx[:, :, 0].ravel()])
    roof = idx[:, :, -1].ravel()
    return s, LoadCase(nodal=[NodalLoad(roof, [1.0e3, 0.5e3, -1.0e4, 0.0, 0.0, 0.0])])


@pytest.fixture
def without_sparse_extras(monkeypatch):
    """This machine as CI sees it: neither PARDISO nor CHOLMOD importable."""
    monkeypatch.setattr(backends, "available_backends", lambda: ("band", "splu", "dense"))


def test_band_equals_dense_solve():
    """Band displacements against numpy.linalg.solve of the dense reduced stiffness."""
    s, case = _frame(6, 2, 3)
    analysis = Analysis(s, backend="band")
    assert analysis.backend == "band"
    u = analysis.solve(case).displacements.reshape(-1)
    K = analysis.stiffness.toarray()
    dm = analysis.dofmap
    f_full = np.zeros(6 * s.n_nodes)
    roof = case.nodal[0]
    for node in np.atleast_1d(roof.node):
        f_full[6 * node: 6 * node + 6] += roof.wrench
    q = np.linalg.solve(K, dm.T.T @ f_full)
    np.testing.assert_allclose(u, dm.T @ q, rtol=1e-10, atol=1e-12 * np.abs(q).max())


def test_node_graph_bandwidth_bounds_the_matrix():
    """The half-bandwidth band_order reports (from the node graph) is at least the one of the
    assembled matrix in that order, and close to it (whole nodes)."""
    s, _ = _frame(8, 3, 2)
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    perm, b = band_order(s.n_nodes, s.elements.connectivity, dm.master // 6)
    low = sp.tril(assemble_reduced(s, dm.permuted(perm)), format="coo")
    actual = int((low.row - low.col).max())
    assert actual <= b <= actual + 6


def test_auto_takes_band_for_a_slender_frame(without_sparse_extras):
    """Without the sparse extras, a long frame (narrow band) goes to band, with SuperLU's
    displacements; a compact block of frames (wide band) stays with SuperLU."""
    s, case = _frame(20, 2, 3)
    auto = Analysis(s)
    assert auto.backend == "band" and auto.n_unknowns >= backends.DENSE_SIZE
    ref = Analysis(s, backend="splu").solve(case).displacements
    np.testing.assert_allclose(auto.solve(case).displacements, ref, rtol=1e-9,
                               atol=1e-9 * np.abs(ref).max())
    block, _ = _frame(9, 9, 9)
    _, b = band_order(block.n_nodes, block.elements.connectivity,
                      Analysis(block, backend="splu").dofmap.master // 6)
    assert b > backends.BAND_MAX
    assert Analysis(block).backend == "splu"


def test_auto_prefers_a_narrow_band_to_pardiso(monkeypatch):
    """With PARDISO importable, auto still takes band for a narrow band (faster and smaller
    there, see prefer_band); tiny systems stay dense."""
    monkeypatch.setattr(backends, "available_backends",
                        lambda: ("pardiso", "band", "splu", "dense"))
    assert backends.prefer_band("pardiso", backends.SMALL_SIZE)
    assert backends.prefer_band("splu", backends.DENSE_SIZE)
    assert not backends.prefer_band("splu", backends.DENSE_SIZE - 1)
    assert not backends.prefer_band("dense", 10)
    s, _ = _frame(20, 2, 3)
    assert Analysis(s).backend == "band"


def test_band_refuses_a_mechanism():
    """A frame with a storey of columns removed above the ground is a mechanism for band too:
    SingularStructure, never a number (LAPACK dpbtrf stops at the non-positive pivot)."""
    s, _ = _frame(6, 1, 2)
    conn = s.elements.connectivity
    z = s.nodes[:, 2]
    keep = ~((z[conn[:, 0]] == 0) | (z[conn[:, 1]] == 0))  # nothing reaches the supports
    el = FrameElements(conn[keep], E=E, G=G, A=A, Iy=I, Iz=I, J=J)
    floating = Structure(s.nodes, el, supports=[Support(0)])
    with pytest.raises(SingularStructure):
        Analysis(floating, backend="band")


def _band_to_dense_lower(ab: np.ndarray) -> np.ndarray:
    """Dense lower triangle of LAPACK lower band storage, ``K[i, j] = ab[i - j, j]``."""
    width, n = ab.shape
    out = np.zeros((n, n))
    for d in range(width):
        out[np.arange(d, n), np.arange(n - d)] = ab[d, : n - d]
    return out


def test_band_sum_equals_coo_assembly():
    """Summing the element entries straight into band storage (several chunks of elements)
    gives the matrix of the COO → CSC assembly, both as the band and as the CSC read off it
    (two summations of the same triplets)."""
    s, _ = _frame(8, 3, 2)  # 190 elements: more than one band chunk
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    perm, b = band_order(s.n_nodes, s.elements.connectivity, dm.master // 6)
    dm = dm.permuted(perm)
    ref = assemble_reduced(s, dm, lower=True).toarray()
    low, ab = assemble_reduced(s, dm, band=b)
    assert ab is not None and ab.shape == (b + 1, dm.n_reduced) and ab.flags.f_contiguous
    scale = np.abs(ref).max()
    np.testing.assert_allclose(low.toarray(), ref, rtol=0, atol=1e-15 * scale)
    np.testing.assert_allclose(_band_to_dense_lower(ab), ref, rtol=0, atol=1e-15 * scale)
    assert low.has_sorted_indices and np.all(np.diff(low.indptr) > 0)


def test_band_sum_too_narrow_returns_no_band():
    """A band narrower than the matrix is detected: no band, and the CSC is still right."""
    s, _ = _frame(5, 1, 2)
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    ref = assemble_reduced(s, dm, lower=True).toarray()
    low, ab = assemble_reduced(s, dm, band=3)
    assert ab is None
    np.testing.assert_allclose(low.toarray(), ref, rtol=0, atol=1e-15 * np.abs(ref).max())


def test_band_with_a_rigid_link_the_node_graph_does_not_show():
    """A rigid link between the two ends of a long frame couples nodes the element graph
    keeps far apart: the band sum finds the matrix wider than band_order said and the band
    back-end still solves it exactly (SuperLU's displacements)."""
    s, case = _frame(12, 1, 1)
    roof = np.flatnonzero(s.nodes[:, 2] > 0)
    first = roof[np.argmin(s.nodes[roof, 0])]
    last = roof[np.argmax(s.nodes[roof, 0])]
    linked = Structure(s.nodes, s.elements, supports=s.supports, rigid_links=[(first, last)])
    dm = build_dof_map(linked.n_nodes, linked.joints, linked.support_mask,
                       linked.rigid_links, linked.nodes)
    perm, b = band_order(linked.n_nodes, linked.elements.connectivity, dm.master // 6)
    assert assemble_reduced(linked, dm.permuted(perm), band=b)[1] is None
    band = Analysis(linked, backend="band")
    assert band.backend == "band"
    ref = Analysis(linked, backend="splu").solve(case).displacements
    np.testing.assert_allclose(band.solve(case).displacements, ref, rtol=1e-9,
                               atol=1e-9 * np.abs(ref).max())


def test_band_runs_on_one_blas_thread_and_restores_the_count(monkeypatch):
    """The band factorisation runs with one OpenBLAS thread (faster there, measured in
    backends.BAND_ONE_THREAD_MAX) and leaves the process's thread counts as they were."""
    from threadpoolctl import threadpool_info

    before = [(lib["filepath"], lib["num_threads"]) for lib in threadpool_info()]
    seen = []
    factorise = backends.scipy.linalg.cholesky_banded

    def spy(*args, **kwargs):
        seen.extend(lib["num_threads"] for lib in threadpool_info()
                    if lib["internal_api"] == "openblas")  # fmt: skip
        return factorise(*args, **kwargs)

    monkeypatch.setattr(backends.scipy.linalg, "cholesky_banded", spy)
    s, case = _frame(6, 2, 3)
    Analysis(s, backend="band").solve(case)
    assert seen and set(seen) == {1}
    assert [(lib["filepath"], lib["num_threads"]) for lib in threadpool_info()] == before


def test_band_sum_with_hinges_equals_superlu():
    """Beams ending in hinges (revolute joints between coincident nodes, one with a spring)
    put entries of joint clusters into the band through the rows of T: the band solve equals
    SuperLU's on the same structure, and the band was used as allocated."""
    s, case = _frame(10, 1, 2)
    conn = s.elements.connectivity.copy()
    nodes = s.nodes
    beams_x = np.flatnonzero((nodes[conn[:, 1], 0] - nodes[conn[:, 0], 0]) > 0)[:4]
    extra, joints = [], []
    for k, e in enumerate(beams_x):  # each of four x beams ends in its own hinge node
        new = len(nodes) + k
        extra.append(nodes[conn[e, 1]])
        joints.append(Joint(int(conn[e, 1]), new, "revolute", axis=[0, 1, 0],
                            spring=0.0 if k % 2 else 3.0e5))  # fmt: skip
        conn[e, 1] = new
    el = FrameElements(conn, E=E, G=G, A=A, Iy=I, Iz=I, J=J)
    hinged = Structure(np.vstack([nodes, extra]), el, joints=joints, supports=s.supports)
    band = Analysis(hinged, backend="band")
    assert band.backend == "band" and band.dofmap.clusters
    dm = band.dofmap
    _, b = band_order(hinged.n_nodes, band._node_edges(), dm.master // 6)
    low, ab = assemble_reduced(hinged, dm, band=b)
    assert ab is not None
    np.testing.assert_allclose(_band_to_dense_lower(ab), low.toarray(), rtol=0, atol=0)
    ref = Analysis(hinged, backend="splu").solve(case)
    got = band.solve(case)
    scale = np.abs(ref.displacements).max()
    np.testing.assert_allclose(got.displacements, ref.displacements, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(got.joint_wrenches, ref.joint_wrenches, rtol=1e-7,
                               atol=1e-7 * np.abs(ref.joint_wrenches).max())  # fmt: skip
