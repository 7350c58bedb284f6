"""The band back-end of stiffkit.msa (LAPACK banded Cholesky in a reverse Cuthill-McKee order)
and how ``"auto"`` chooses it.

References: a dense LAPACK Cholesky solve (``numpy.linalg.solve``) of the same reduced
stiffness, SciPy's SuperLU back-end, and the half-bandwidth measured on the assembled matrix.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from stiffkit.errors import SingularStructure
from stiffkit.msa import Analysis, FrameElements, LoadCase, NodalLoad, Structure, Support, backends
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
