"""FEA-style meshing in msa (stiffkit.msa.subdivide, ``mesh=``): prismatic Euler–Bernoulli beams
are exact at the nodes at every mesh for end loads and, with consistent nodal loads, for a
uniform load (closed forms wL⁴/8EI, wL³/6EI); the field between nodes converges as the
Hermite interpolation error of the quartic deflection, w h⁴ ξ²(1−ξ)²/24EI (closed form)."""

from __future__ import annotations

import numpy as np
import pytest

import stiffkit
from stiffkit.msa import (
    Analysis,
    FrameElements,
    LoadCase,
    NodalLoad,
    Structure,
    Support,
    UniformLoad,
    element_shape,
    subdivide,
)

L, E, G = 0.8, 2.0e11, 7.7e10  # [m, Pa, Pa]
B, H = 0.02, 0.05  # rectangle [m]
A, IZ, IY = B * H, B * H**3 / 12, H * B**3 / 12
JT = 0.229 * H * B**3  # torsion constant of a 5:2 rectangle (any positive value serves)
W = -300.0  # N/m along global y


def _cantilever(reference=(0.0, 1.0, 0.0)):
    """Along global x, local y = global y (bending under a y load uses Iz)."""
    el = FrameElements([[0, 1]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=JT, reference=reference)
    return Structure([[0, 0, 0], [L, 0, 0]], el, supports=[Support(0)])


@pytest.mark.parametrize("n", [1, 2, 3, 5, 10])
def test_end_loads_exact_at_every_mesh_and_between_nodes(n):
    """A tip force P along y: δ = PL³/3EI, θ = PL²/2EI at every mesh (1e-12), and the
    interpolated field between nodes is the exact cubic v(x) = P x²(3L − x)/6EI."""
    st, emap = subdivide(_cantilever(), n)
    assert st.n_elements == n and st.n_nodes == n + 1 and len(emap) == 1
    P = 120.0
    u = Analysis(st).solve(LoadCase.at_node(1, [0, P, 0, 0, 0, 0])).displacements
    np.testing.assert_allclose(u[1, [1, 5]], [P * L**3 / (3 * E * IZ), P * L**2 / (2 * E * IZ)],
                               rtol=1e-12)
    xi = np.linspace(0, 1, 11)
    h = L / n
    for k, e in enumerate(emap[0]):
        x = (k + xi) * h
        field = element_shape(st, u, int(e), xi)
        np.testing.assert_allclose(field[:, 1], P * x**2 * (3 * L - x) / (6 * E * IZ),
                                   rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose(field[:, 5], P * x * (2 * L - x) / (2 * E * IZ),
                                   rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("n", [1, 2, 4, 8, 16])
def test_uniform_load_exact_at_nodes_and_converges_between_them(n):
    """Uniform w along y with consistent nodal loads: the tip is wL⁴/8EI, wL³/6EI at every mesh
    (1e-10, the solver's round-off); between nodes the cubic interpolation misses the exact quartic
    v(x) = w x²(6L² − 4Lx + x²)/24EI by exactly w (x − x_a)²(x − x_b)²/24EI (the Hermite
    remainder with v'''' = w/EI), so the largest miss is w h⁴/384EI with h = L/n."""
    st, emap = subdivide(_cantilever(), n)
    u = Analysis(st).solve(LoadCase(uniform=(UniformLoad(emap[0], [0, W, 0]),))).displacements
    np.testing.assert_allclose(u[1, [1, 5]], [W * L**4 / (8 * E * IZ), W * L**3 / (6 * E * IZ)],
                               rtol=1e-10)
    h = L / n
    xi = np.linspace(0, 1, 21)
    worst = 0.0
    for k, e in enumerate(emap[0]):
        x = (k + xi) * h
        exact = W * x**2 * (6 * L**2 - 4 * L * x + x**2) / (24 * E * IZ)
        miss = exact - element_shape(st, u, int(e), xi)[:, 1]
        np.testing.assert_allclose(miss, W * (xi * h) ** 2 * ((1 - xi) * h) ** 2 / (24 * E * IZ),
                                   rtol=1e-9, atol=1e-12 * abs(W) * L**4 / (E * IZ))
        worst = max(worst, np.abs(miss).max())
    np.testing.assert_allclose(worst, abs(W) * h**4 / (384 * E * IZ), rtol=1e-9,
                               atol=1e-12 * abs(W) * L**4 / (E * IZ))


def test_lumped_nodal_loads_converge_as_one_over_n_squared():
    """Contrast: an FEA that lumps the line load to nodal forces (wh at inner nodes, wh/2 at
    the ends, no moments) is not exact at the tip; its error falls as 1/n²: summing the exact
    tip response P a²(3L − a)/6EI of each nodal force gives wL⁴(3n² + 1)/(24EI n²), i.e. an
    error of wL⁴/(24 EI n²)."""
    for n in (2, 4, 8):
        st, _ = subdivide(_cantilever(), n)
        h = L / n
        x = st.nodes[:, 0]
        tip = int(np.argmax(x))  # node 1
        loads = [NodalLoad(int(i), [0, W * h * (0.5 if np.isclose(x[i], L) else 1.0), 0, 0, 0, 0])
                 for i in range(st.n_nodes) if x[i] > 0]
        u = Analysis(st).solve(LoadCase(tuple(loads))).displacements
        exact = W * L**4 / (8 * E * IZ)
        np.testing.assert_allclose(u[tip, 1] - exact, W * L**4 / (24 * E * IZ * n**2),
                                   rtol=1e-9)


def test_subdivide_keeps_properties_and_references():
    """A rectangle oriented by a reference vector, meshed in 4: the tip compliance is
    unchanged (1e-10), every piece keeps E, G, A, I, J and the reference."""
    st = _cantilever(reference=[0, 0.6, 0.8])
    meshed, emap = subdivide(st, 4)
    el = meshed.elements
    for name in ("E", "G", "A", "Iy", "Iz", "J"):
        np.testing.assert_array_equal(getattr(el, name), np.repeat(getattr(st.elements, name), 4))
    np.testing.assert_array_equal(el.reference, np.repeat(st.elements.reference, 4, axis=0))
    a = Analysis(st).node_compliance(1)
    b = Analysis(meshed).node_compliance(1)
    np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-10 * np.abs(a).max())
    with pytest.raises(stiffkit.InputError, match="positive integer"):
        subdivide(st, 0)
    with pytest.raises(stiffkit.InputError, match="positive integer"):
        subdivide(st, [2, 3])
    with pytest.raises(stiffkit.InputError, match="element 5 does not exist"):
        element_shape(st, np.zeros((2, 6)), 5, [0.5])


def test_robot_mesh_changes_nothing_at_the_nodes(planar, ur5, rng):
    """The 2R and the UR5 (polyline upper arm) by msa with mesh = 1, 3, 10: the tip compliance
    and the self-weight deflection (ρAg along every beam, consistent loads) are unchanged
    (1e-9) and equal vjm's exact superposition (wL⁴/8EI-type terms per piece); the result says
    the mesh used."""
    for robot in (planar, ur5):
        q = rng.uniform(-2, 2, robot.nq)
        ref_c = stiffkit.cartesian_stiffness(robot, q, method="vjm").compliance
        ref_g = stiffkit.deflection(robot, q, method="vjm", gravity="distributed").displacement
        for n in (1, 3, 10):
            r = stiffkit.cartesian_stiffness(robot, q, method="msa", mesh=n)
            assert r.details["mesh"] == {link: n for link in robot.spec.links}
            np.testing.assert_allclose(r.compliance, ref_c, rtol=1e-9,
                                       atol=1e-9 * np.abs(ref_c).max())
            g = stiffkit.deflection(robot, q, method="msa", gravity="distributed", mesh=n)
            np.testing.assert_allclose(g.displacement, ref_g, rtol=1e-9,
                                       atol=1e-9 * np.abs(ref_g).max())
    rs = r.details["structure"]
    assert len(rs.line_elements["upper_arm_link"]) == 10 * 2  # its polyline's two segments


def test_spec_mesh_and_bad_values(planar, capsys):
    """The spec's per-link mesh is used unless mesh= overrides it; mesh must be a positive
    integer and applies to msa only; the command line takes --mesh and prints it."""
    spec = planar.spec
    links = {n: stiffkit.LinkSpec(n, ls.material, section=ls.section, mesh=4)
             for n, ls in spec.links.items()}
    robot = planar.with_spec(stiffkit.StiffnessSpec(spec.joints, links, spec.materials, spec.tip))
    q = np.radians([90.0, -90.0])
    assert stiffkit.cartesian_stiffness(robot, q, method="msa").details["mesh"] == {
        "link1": 4, "link2": 4}
    assert stiffkit.cartesian_stiffness(robot, q, method="msa", mesh=2).details["mesh"] == {
        "link1": 2, "link2": 2}
    for bad in (0, -1, 2.5, True):
        with pytest.raises(stiffkit.InputError, match="positive integer"):
            stiffkit.cartesian_stiffness(planar, q, method="msa", mesh=bad)
    with pytest.raises(stiffkit.InputError, match="applies to method 'msa'"):
        stiffkit.deflection(planar, q, [1, 0, 0, 0, 0, 0], method="vjm", mesh=3)
    with pytest.raises(stiffkit.SpecError, match="links.link1.mesh"):
        stiffkit.StiffnessSpec.from_toml("[links.link1]\nmesh = 0\n")
    from stiffkit.cli import main

    assert main(["stiffness", "planar_2r", "--q-deg", "90,-90", "--method", "msa", "--mesh",
                 "10"]) == 0
    assert "msa mesh: link1 10, link2 10" in capsys.readouterr().out


def test_meshed_frame_with_joint_clusters_keeps_a_narrow_band():
    """The 6-RSS welded frame (weld joints: clusters of coincident nodes) meshed in 10: the band
    order sees what is attached to a cluster's slave nodes as coupled to its masters, so the
    band back-end's half-bandwidth stays at a few nodes (it was the whole matrix, 845 of 1,050
    unknowns, when slaves' couplings were dropped), and the compliance equals SuperLU's."""
    from stiffkit.examples import rss6

    frame, centre = rss6.structure(s_joints="weld", platform="rods")
    meshed, _ = subdivide(frame, 10)
    a = Analysis(meshed, backend="auto")
    assert a.backend == "band"
    assert a._factor._impl.bandwidth <= 60
    b = Analysis(meshed, backend="splu")
    np.testing.assert_allclose(a.node_compliance(centre), b.node_compliance(centre), rtol=1e-9,
                               atol=1e-9 * np.abs(b.node_compliance(centre)).max())
