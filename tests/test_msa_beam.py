"""Closed-form checks of the 3D frame element, Euler–Bernoulli and Timoshenko (stiffkit.msa)."""

import numpy as np
import pytest

from stiffkit.msa import (
    Analysis,
    FrameElements,
    LoadCase,
    NodalLoad,
    Structure,
    Support,
    UniformLoad,
)
from stiffkit.msa.beam import (
    consistent_uniform_loads,
    element_axes,
    global_stiffness,
    local_end_forces,
    local_stiffness,
    rotate_to_global,
)

E, G = 2.0e11, 7.7e10  # steel [Pa]
A, IY, IZ, J = 3.0e-4, 2.0e-8, 5.0e-8, 4.0e-8  # deliberately unequal [m², m⁴]
L = 0.8  # [m]


def _local_axes(direction, reference):
    ex = np.asarray(direction, float) / np.linalg.norm(direction)
    ez = np.cross(ex, reference)
    ez /= np.linalg.norm(ez)
    return np.vstack([ex, np.cross(ez, ex), ez])


def _cantilever(direction, reference, n_elements=1):
    """A clamped cantilever from the origin along ``direction``, split in ``n_elements``."""
    ex = np.asarray(direction, float) / np.linalg.norm(direction)
    nodes = np.outer(np.linspace(0.0, L, n_elements + 1), ex)
    conn = np.column_stack([np.arange(n_elements), np.arange(1, n_elements + 1)])
    el = FrameElements(conn, E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, reference=reference)
    return Structure(nodes, el, supports=[Support(0)])


def _closed_form_compliance():
    """Tip compliance of a cantilever in its local axes (Gere & Timoshenko, Mechanics of
    Materials, cantilever tables): PL/EA, PL³/3EI, PL²/2EI, ML/EI, TL/GJ."""
    c = np.zeros((6, 6))
    c[0, 0] = L / (E * A)
    c[1, 1] = L**3 / (3 * E * IZ)  # force along local y bends about local z
    c[1, 5] = c[5, 1] = L**2 / (2 * E * IZ)
    c[5, 5] = L / (E * IZ)
    c[2, 2] = L**3 / (3 * E * IY)  # force along local z bends about local y
    c[2, 4] = c[4, 2] = -(L**2) / (2 * E * IY)  # +Fz turns the tip about -y
    c[4, 4] = L / (E * IY)
    c[3, 3] = L / (G * J)
    return c


@pytest.mark.parametrize(
    ("direction", "reference", "n_elements"),
    [
        ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1),
        ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 1),
        ((1.0, 2.0, -0.5), (0.3, -0.2, 0.9), 1),
        ((1.0, 2.0, -0.5), (-0.7, 0.1, 0.4), 3),
    ],
)
def test_cantilever_tip_compliance_all_six_directions(direction, reference, n_elements):
    """Tip compliance in all six directions, both bending planes (Iy != Iz), beam along an
    arbitrary 3D direction with a rotated reference vector. Reference: closed-form cantilever
    PL/EA, PL³/3EI, PL²/2EI, ML/EI, TL/GJ (exact for cubic elements, any element count)."""
    s = _cantilever(direction, reference, n_elements)
    c_global = Analysis(s).node_compliance(n_elements)
    r = _local_axes(direction, reference)
    r6 = np.kron(np.eye(2), r)
    c_local = r6 @ c_global @ r6.T
    np.testing.assert_allclose(c_local, _closed_form_compliance(), rtol=1e-10, atol=1e-16)


def test_cantilever_tip_load_displacements():
    """A tip force along local y and a tip moment about local z, solved as load cases.
    Reference: δ = PL³/3EIz + ML²/2EIz, θ = PL²/2EIz + ML/EIz (superposition of closed forms)."""
    direction, reference = (0.3, -1.0, 0.4), (0.0, 0.0, 1.0)
    s = _cantilever(direction, reference, 2)
    r = _local_axes(direction, reference)
    P, M = 25.0, -4.0  # [N], [N·m]
    wrench = np.concatenate([P * r[1], M * r[2]])
    res = Analysis(s).solve(LoadCase.at_node(2, wrench))
    u = res.displacements[2]
    delta = P * L**3 / (3 * E * IZ) + M * L**2 / (2 * E * IZ)
    theta = P * L**2 / (2 * E * IZ) + M * L / (E * IZ)
    np.testing.assert_allclose(u[:3], delta * r[1], rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(u[3:], theta * r[2], rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize("axes", ["global", "local"])
def test_uniform_load_cantilever_one_element(axes):
    """Uniform load w on a one-element cantilever (along x, local y = global y, local z =
    global z). Reference: tip deflection wL⁴/8EI, tip rotation wL³/6EI (Gere & Timoshenko);
    consistent nodal loads make both exact for a single cubic element."""
    w = -1500.0  # [N/m] along global (= local) z
    s = _cantilever((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1)
    res = Analysis(s).solve(LoadCase(uniform=[UniformLoad(0, [0.0, 0.0, w], axes=axes)]))
    u = res.displacements[1]
    np.testing.assert_allclose(u[2], w * L**4 / (8 * E * IY), rtol=1e-12)
    np.testing.assert_allclose(u[4], -w * L**3 / (6 * E * IY), rtol=1e-12)
    np.testing.assert_allclose(u[[0, 1, 3, 5]], 0.0, atol=1e-18)


def test_uniform_load_fixed_fixed_midspan():
    """Clamped-clamped beam of two elements under uniform w in local y. Reference: midspan
    deflection wL⁴/384EI, midspan rotation 0, end moments wL²/12 (Roark, Table 8.1 case 2e);
    nodal values are exact with consistent loads."""
    w, span = 800.0, 2.0  # [N/m], [m]
    nodes = [[0, 0, 0], [span / 2, 0, 0], [span, 0, 0]]
    el = FrameElements([[0, 1], [1, 2]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, reference=[0, 1, 0])
    s = Structure(nodes, el, supports=[Support(0), Support(2)])
    res = Analysis(s).solve(LoadCase(uniform=[UniformLoad([0, 1], [0.0, w, 0.0], axes="local")]))
    np.testing.assert_allclose(res.displacements[1, 1], w * span**4 / (384 * E * IZ), rtol=1e-12)
    np.testing.assert_allclose(res.displacements[1, 5], 0.0, atol=1e-18)
    np.testing.assert_allclose(res.reactions[0, 1], -w * span / 2, rtol=1e-12)
    np.testing.assert_allclose(res.reactions[0, 5], -w * span**2 / 12, rtol=1e-12)
    np.testing.assert_allclose(res.reactions[2, 5], w * span**2 / 12, rtol=1e-12)


def test_local_stiffness_symmetric_and_rigid_body_free():
    """The 12×12 local matrix is symmetric and gives zero force for the six rigid-body
    motions of the element (a property of any correct frame element)."""
    rng = np.random.default_rng(3)
    n = 5
    length = rng.uniform(0.1, 2.0, n)
    k = local_stiffness(length, E, G, A, IY, IZ, J)
    np.testing.assert_allclose(k, np.swapaxes(k, 1, 2), rtol=0, atol=0)
    for e in range(n):
        x_b = np.array([length[e], 0.0, 0.0])
        modes = []
        for i in range(3):  # translations
            t = np.zeros(12)
            t[i] = t[6 + i] = 1.0
            modes.append(t)
        for i in range(3):  # rotations about node a: u_b = θ × x_b
            theta = np.eye(3)[i]
            t = np.zeros(12)
            t[3 + i] = t[9 + i] = 1.0
            t[6:9] = np.cross(theta, x_b)
            modes.append(t)
        f = k[e] @ np.array(modes).T
        np.testing.assert_allclose(f, 0.0, atol=1e-9 * np.abs(k[e]).max())


def test_element_axes_against_cross_products():
    """Local axes: e_x along the element, e_z = e_x × r / |e_x × r|, e_y = e_z × e_x (numpy's
    cross products, the definition in the module docstring), an orthonormal right-handed
    frame with the reference on the +y side; lengths against numpy.linalg.norm."""
    rng = np.random.default_rng(13)
    x_a, x_b, ref = rng.standard_normal((3, 25, 3))
    length, rotation, sin_ref = element_axes(x_a, x_b, ref)
    d = x_b - x_a
    ex = d / np.linalg.norm(d, axis=1)[:, None]
    ez = np.cross(ex, ref / np.linalg.norm(ref, axis=1)[:, None])
    np.testing.assert_allclose(sin_ref, np.linalg.norm(ez, axis=1), rtol=1e-14)
    ez /= np.linalg.norm(ez, axis=1)[:, None]
    expected = np.stack([ex, np.cross(ez, ex), ez], axis=1)
    np.testing.assert_allclose(rotation, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(length, np.linalg.norm(d, axis=1), rtol=1e-15)
    np.testing.assert_allclose(rotation @ np.swapaxes(rotation, 1, 2), np.broadcast_to(
        np.eye(3), (25, 3, 3)), atol=1e-15)  # fmt: skip
    np.testing.assert_allclose(np.linalg.det(rotation), 1.0, rtol=1e-14)
    assert np.all(np.einsum("nj,nj->n", rotation[:, 1], ref) > 0)


def test_closed_form_global_stiffness_equals_rotated_local_matrix():
    """The closed-form global matrices (outer products of the local axes) equal the explicit
    12×12 congruence TᵀK_lT of the local matrix (a second method, built independently: batched
    matmuls of the block-diagonal T), for random orientations, sections and lengths; a subset
    of entries is that subset of the full matrices."""
    rng = np.random.default_rng(11)
    n = 40
    x_a, x_b = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    length, rotation, _ = element_axes(x_a, x_b, rng.standard_normal((n, 3)))
    props = [rng.uniform(1e10, 2e11, n), rng.uniform(1e10, 8e10, n), rng.uniform(1e-5, 1e-3, n),
             rng.uniform(1e-9, 1e-7, n), rng.uniform(1e-9, 1e-7, n), rng.uniform(1e-9, 1e-7, n)]
    expected = rotate_to_global(local_stiffness(length, *props), rotation).reshape(n, 144)
    got = global_stiffness(length, *props, rotation)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
    entries = np.array([0, 5, 17, 77, 143, 66])
    np.testing.assert_array_equal(global_stiffness(length, *props, rotation, entries),
                                  got[:, entries])  # fmt: skip


def test_consistent_loads_total_the_line_load():
    """Consistent loads add up to wL (forces) and to the moment of the line load about end a
    (statics of a uniform load, resultant wL at L/2)."""
    length = np.array([1.5])
    w = np.array([[2.0, -3.0, 5.0]])
    p = consistent_uniform_loads(length, w)[0]
    np.testing.assert_allclose(p[0:3] + p[6:9], w[0] * 1.5, rtol=1e-14)
    x_b = np.array([1.5, 0.0, 0.0])
    moment_a = p[3:6] + p[9:12] + np.cross(x_b, p[6:9])
    np.testing.assert_allclose(moment_a, np.cross(x_b / 2, w[0] * 1.5), rtol=1e-14, atol=1e-15)


def test_nodal_load_and_line_load_superpose():
    """Linear superposition: two cases solved together equal their sum solved alone."""
    s = _cantilever((0.2, 0.9, 0.1), (0.0, 0.0, 1.0), 4)
    a = Analysis(s)
    c1 = LoadCase(nodal=[NodalLoad(4, [1.0, -2.0, 3.0, 0.1, 0.0, -0.2])])
    c2 = LoadCase(uniform=[UniformLoad([1, 2], [0.0, 0.0, -40.0])])
    both = LoadCase(nodal=c1.nodal, uniform=c2.uniform)
    r1, r2, r12 = a.solve_many([c1, c2, both])
    np.testing.assert_allclose(
        r12.displacements, r1.displacements + r2.displacements, rtol=1e-12, atol=1e-18
    )


def test_end_forces_without_matrix_equal_matrix_product():
    """The matrix-free end forces equal K_l u_l with the 12×12 matrix, for random elements
    and end displacements (two implementations of the same element)."""
    rng = np.random.default_rng(5)
    n = 7
    props = [rng.uniform(0.2, 2.0, n), rng.uniform(1e10, 2e11, n), rng.uniform(1e10, 8e10, n),
             rng.uniform(1e-5, 1e-3, n), rng.uniform(1e-9, 1e-7, n), rng.uniform(1e-9, 1e-7, n),
             rng.uniform(1e-9, 1e-7, n)]  # fmt: skip
    u = rng.standard_normal((n, 12)) * 1e-3
    expected = np.einsum("nij,nj->ni", local_stiffness(*props), u)
    np.testing.assert_allclose(local_end_forces(u, *props), expected, rtol=1e-12,
                               atol=1e-12 * np.abs(expected).max())  # fmt: skip


def test_finely_meshed_cantilever_is_not_a_mechanism():
    """A cantilever meshed in 1,000 elements is soft in the scaled sense (smallest scaled
    eigenvalue ~5e-13) but no mechanism: the singularity test must accept it, and the tip
    deflection is still PL³/3EI (closed form) to the accuracy its conditioning allows in
    double precision (scaled condition number ~1e13, λ_min ≈ 5e-13: the forward-error bound
    κε is ~1e-3, observed 4e-6)."""
    n_el = 1000
    s = _cantilever((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), n_el)
    u = Analysis(s).solve(LoadCase.at_node(n_el, [0, 0, 10.0, 0, 0, 0])).displacements[n_el]
    np.testing.assert_allclose(u[2], 10.0 * L**3 / (3 * E * IY), rtol=2e-5)


# ------------------------------------------------------------------------------- Timoshenko
AY, AZ = 2.5e-4, 1.6e-4  # shear areas κ_y A, κ_z A [m²] (unequal, as for a rectangle)


def test_timoshenko_cantilever_closed_form():
    """A Timoshenko cantilever (issue 14, item 1) in an arbitrary orientation, meshed in one
    and in five elements: tip compliance in local axes is the closed form of Timoshenko beam
    theory (Gere & Timoshenko, *Mechanics of Materials*, §9.11: shear adds FL/κGA to the
    deflection and nothing to the rotations), δ_y = FL³/3EI_z + FL/(G A_y),
    δ_z = FL³/3EI_y + FL/(G A_z). Under a uniform load w along local z the tip deflects
    wL⁴/8EI_y + wL²/(2 G A_z) (same source): the consistent loads stay exact with shear."""
    direction, reference = (0.3, -0.5, 0.8), (1.0, 0.4, 0.2)
    R = _local_axes(direction, reference)
    expected = _closed_form_compliance()
    expected[1, 1] += L / (G * AY)
    expected[2, 2] += L / (G * AZ)
    ex = R[0]
    for n in (1, 5):
        nodes = np.outer(np.linspace(0.0, L, n + 1), ex)
        conn = np.column_stack([np.arange(n), np.arange(1, n + 1)])
        el = FrameElements(conn, E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, reference=reference,
                           Ay=AY, Az=AZ)
        a = Analysis(Structure(nodes, el, supports=[Support(0)]))
        T = np.kron(np.eye(2), R)
        np.testing.assert_allclose(T @ a.node_compliance(n) @ T.T, expected, rtol=1e-10,
                                   atol=1e-10 * np.abs(expected).max())
        w = 40.0  # [N/m] along local z
        u = a.solve(LoadCase(uniform=[UniformLoad(np.arange(n), [0, 0, w], axes="local")]))
        tip = R @ u.displacements[n, :3]
        np.testing.assert_allclose(tip[2], w * L**4 / (8 * E * IY) + w * L**2 / (2 * G * AZ),
                                   rtol=1e-10)


def test_timoshenko_matrices_agree_with_each_other_and_euler_bernoulli():
    """With shear areas, the three element routes agree (matrix-free end forces = K_l u,
    closed-form global matrix = TᵀK_lT), the matrix is symmetric with no force for the six
    rigid-body motions, and infinite shear areas give the Euler–Bernoulli matrix (to
    round-off: the coefficients are formed in another order)."""
    rng = np.random.default_rng(17)
    n = 9
    length = rng.uniform(0.05, 2.0, n)
    props = [rng.uniform(1e10, 2e11, n), rng.uniform(1e10, 8e10, n), rng.uniform(1e-5, 1e-3, n),
             rng.uniform(1e-9, 1e-7, n), rng.uniform(1e-9, 1e-7, n), rng.uniform(1e-9, 1e-7, n)]
    shear = {"Ay": rng.uniform(1e-6, 1e-3, n), "Az": rng.uniform(1e-6, 1e-3, n)}
    k = local_stiffness(length, *props, **shear)
    np.testing.assert_array_equal(k, np.swapaxes(k, 1, 2))
    u = rng.standard_normal((n, 12)) * 1e-3
    expected = np.einsum("nij,nj->ni", k, u)
    np.testing.assert_allclose(local_end_forces(u, length, *props, **shear), expected,
                               rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    _, rotation, _ = element_axes(rng.standard_normal((n, 3)), rng.standard_normal((n, 3)),
                                  rng.standard_normal((n, 3)))
    full = rotate_to_global(k, rotation).reshape(n, 144)
    got = global_stiffness(length, *props, rotation, Ay=shear["Ay"], Az=shear["Az"])
    np.testing.assert_allclose(got, full, rtol=0, atol=1e-13 * np.abs(full).max())
    for e in range(n):  # rigid-body modes: translations, rotations about node a
        x_b = np.array([length[e], 0.0, 0.0])
        for i in range(6):
            t = np.zeros(12)
            if i < 3:
                t[i] = t[6 + i] = 1.0
            else:
                t[i] = t[6 + i] = 1.0
                t[6:9] = np.cross(np.eye(3)[i - 3], x_b)
            np.testing.assert_allclose(k[e] @ t, 0.0, atol=1e-9 * np.abs(k[e]).max())
    inf = {"Ay": np.full(n, np.inf), "Az": np.full(n, np.inf)}
    np.testing.assert_allclose(local_stiffness(length, *props, **inf),
                               local_stiffness(length, *props), rtol=1e-14, atol=0)


def test_shear_area_checks():
    """Shear areas come in pairs and must be > 0 (inf allowed: no shear deformation)."""
    from stiffkit.errors import InputError

    with pytest.raises(InputError, match="both shear areas"):
        FrameElements([[0, 1]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, Ay=AY)
    with pytest.raises(InputError, match=r"Az \[m²\] of element 0 is -1.0"):
        FrameElements([[0, 1]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, Ay=AY, Az=-1.0)
    with pytest.raises(InputError, match="Ay .* is nan"):
        FrameElements([[0, 1]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, Ay=np.nan, Az=AZ)
    a = FrameElements([[0, 1]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J, Ay=AY, Az=np.inf)
    b = FrameElements([[1, 2]], E=E, G=G, A=A, Iy=IY, Iz=IZ, J=J)
    both = FrameElements.concatenate([a, b])
    np.testing.assert_array_equal(both.Ay, [AY, np.inf])
    np.testing.assert_array_equal(both.Az, [np.inf, np.inf])
    assert FrameElements.concatenate([b, b]).Ay is None
