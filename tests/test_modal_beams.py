"""Modal analysis with link beams: cantilever closed forms, Timoshenko, convergence, vjm ≡ msa.

Independent sources: Euler–Bernoulli cantilever ω_n = (β_n L)² √(EI/ρAL⁴) with β_n L the roots
of cos βL cosh βL = −1 (1.8751, 4.6941, 7.8548); clamped-free bars and shafts
ω_n = (2n − 1) π / (2L) √(E/ρ) and √(G J / (ρ I_p)); the Timoshenko cantilever's frequency
equation (shear and rotary inertia; Huang 1961, *J. Appl. Mech.* 28:579) solved here from the
general solution of Timoshenko's equations; the element mass matrices against numerical
integration of their shape functions; and ``vjm`` against ``msa`` (the same model, two codes).
"""

import numpy as np
import pytest
from modal_robots import bending_groups, cantilever, euler_bernoulli_cantilever
from scipy.optimize import brentq

import stiffkit
from stiffkit.modal import modal
from stiffkit.modal.beam_mass import beam_mass_matrix

L = 0.5


def _bending(robot, method, n, beam_mass, plane):
    r = modal(robot, [0.3], method=method, mass="beams", beam_mass=beam_mass,
              beam_elements=n, reference_frame="LOCAL")
    return r.frequencies[np.flatnonzero(bending_groups(r, L) == plane)[:3]]


@pytest.mark.parametrize("method", ["vjm", "msa"])
def test_cantilever_euler_bernoulli_converges(method):
    """The first three bending frequencies in both planes converge to the closed form as beam
    elements are added: consistent mass from above (error down ~16x per halving), lumped from
    below (~4x); 16 consistent elements are within 1e-6, 6e-6 and 5e-5."""
    robot = cantilever(L, section="rectangle", rpy="0.4 -0.7 1.1")
    s, m = robot.spec.links["arm"].section, robot.spec.links["arm"].material
    for plane, I in ((1, s.Iz), (2, s.Iy)):
        exact = euler_bernoulli_cantilever(m.E, I, m.density, s.area, L)
        errors = []
        for n in (2, 4, 8, 16):
            f = _bending(robot, method, n, "consistent", plane)
            errors.append(f / exact - 1)
        errors = np.array(errors)
        assert np.all(errors > 0)  # consistent mass: an upper bound (Rayleigh–Ritz)
        assert np.all(errors[1:] < errors[:-1] / 6)  # O(h⁴): 16x asymptotically
        np.testing.assert_array_less(np.abs(errors[-1]), [1e-6, 6e-6, 5e-5])
        lumped = [_bending(robot, method, n, "lumped", plane) / exact - 1 for n in (8, 16, 32)]
        lumped = np.array(lumped)
        assert np.all(lumped < 0) and np.all(np.abs(lumped[1:]) < np.abs(lumped[:-1]) / 3)
        np.testing.assert_array_less(np.abs(lumped[-1]), [1e-3, 2e-3, 3e-3])


def test_cantilever_axial_and_torsion():
    """Clamped-free bar and shaft: ω_n = (2n−1)π/(2L) √(E/ρ) and √(G J/(ρ I_p)) (a circle:
    J = I_p). Linear elements converge as h² (4x per halving); 64 consistent elements are
    within 1e-3 for the first three (msa here; vjm equals it, test_vjm_equals_msa...)."""
    robot = cantilever(L, section="circle")
    ls = robot.spec.links["arm"]
    s, m = ls.section, ls.material
    n = np.array([1, 2, 3])
    axial = (2 * n - 1) * np.pi / (2 * L) * np.sqrt(m.E / m.density) / (2 * np.pi)
    torsion = (2 * n - 1) * np.pi / (2 * L) * np.sqrt(m.G * s.J / (m.density * (s.Iy + s.Iz)))
    err = []
    for ne in (32, 64):
        r = modal(robot, [0.0], method="msa", mass="beams", beam_elements=ne,
                  reference_frame="LOCAL")
        g = bending_groups(r, L)
        err.append([r.frequencies[g == 0][:3] / axial - 1,
                    r.frequencies[g == 3][:3] / (torsion / (2 * np.pi)) - 1])
    err = np.array(err)
    assert np.all(err > 0) and np.all(err[1] < err[0] / 3.9)
    np.testing.assert_array_less(err[1], 1e-3)


def timoshenko_cantilever(E, G, rho, A, I, kappa, length, n_roots=3):
    """Natural angular frequencies [rad/s] of a clamped-free Timoshenko beam (shear and rotary
    inertia), from the general solution of EI ψ'' + κGA (w' − ψ) + ρI ω² ψ = 0,
    κGA (w'' − ψ') + ρA ω² w = 0: below the cut-off frequency s² has one positive root α² and
    one negative −β², w ∈ {cosh αx, sinh αx, cos βx, sin βx} with ψ' = w'' + (ρAω²/κGA) w;
    w(0) = ψ(0) = 0, ψ'(L) = 0 (no moment), w'(L) = ψ(L) (no shear force)."""
    kGA, EI = kappa * G * A, E * I

    def det(w):
        a2, a1 = EI * kGA, (kGA * rho * I + rho * A * EI) * w**2
        a0 = rho * A * w**2 * (rho * I * w**2 - kGA)
        disc = np.sqrt(a1 * a1 - 4 * a2 * a0)
        al, be = np.sqrt((-a1 + disc) / (2 * a2)), np.sqrt((a1 + disc) / (2 * a2))
        c = rho * A * w**2 / kGA
        p, r = al + c / al, (c - be**2) / be
        x = length
        ch, sh, co, si = np.cosh(al * x), np.sinh(al * x), np.cos(be * x), np.sin(be * x)
        M = np.array([[1, 0, 1, 0], [0, p, 0, -r],
                      [p * al * ch, p * al * sh, r * be * co, r * be * si],
                      [(al - p) * sh, (al - p) * ch, -(be + r) * si, (be + r) * co]])
        return np.linalg.det(M / np.abs(M).max(axis=1, keepdims=True))

    w_eb = 1.8751 ** 2 * np.sqrt(EI / (rho * A * length**4))
    grid = np.linspace(0.05 * w_eb, 40 * w_eb, 8000)
    vals = np.array([det(w) for w in grid])
    roots = [brentq(det, a, b, xtol=1e-13) for a, b, fa, fb in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True)
             if np.sign(fa) != np.sign(fb)]
    return np.array(roots[:n_roots])


def test_timoshenko_frequency_equation_reduces_to_euler_bernoulli():
    """The Timoshenko solver above tends to (β_n L)² √(EI/ρAL⁴) for a slender beam."""
    E, G, rho, b = 2.0e11, 7.7e10, 7850.0, 0.01
    A, I = b * b, b**4 / 12
    w = timoshenko_cantilever(E, G, rho, A, I, 0.85, 20.0)
    np.testing.assert_allclose(w / (2 * np.pi), euler_bernoulli_cantilever(E, I, rho, A, 20.0),
                               rtol=1e-5)


@pytest.mark.parametrize("beam_mass", ["consistent", "lumped"])
def test_timoshenko_cantilever_converges(beam_mass):
    """A stubby beam (L/h = 12.5 in the plane) with shear = true: vjm's frequencies converge
    to the Timoshenko frequency equation (0.5, 3 and 7 % below Euler–Bernoulli here), both
    mass models."""
    length = 0.25
    robot = cantilever(length, section="rectangle", shear=True)
    ls = robot.spec.links["arm"]
    s, m = ls.section, ls.material
    ky, _ = s.shear_coefficients(m.poisson_ratio)
    exact = timoshenko_cantilever(m.E, m.G, m.density, s.area, s.Iz, ky, length) / (2 * np.pi)
    eb = euler_bernoulli_cantilever(m.E, s.Iz, m.density, s.area, length)
    assert exact[0] < 0.996 * eb[0] and exact[1] < 0.97 * eb[1] and exact[2] < 0.93 * eb[2]
    errs = []
    for n in (8, 16, 32):
        r = modal(robot, [0.3], method="vjm", mass="beams", beam_mass=beam_mass,
                  beam_elements=n, reference_frame="LOCAL")
        errs.append(np.abs(r.frequencies[np.flatnonzero(bending_groups(r, length) == 1)[:3]]
                           / exact - 1))
    errs = np.array(errs)
    assert np.all(errs[1:] < errs[:-1] / 3)  # O(h²)
    np.testing.assert_array_less(errs[-1], [5e-6, 2e-4, 3e-3] if beam_mass == "consistent"
                                 else [5e-4, 2e-3, 3e-3])


@pytest.mark.parametrize("beam_mass", ["consistent", "lumped"])
def test_timoshenko_vjm_equals_msa(beam_mass):
    """A Timoshenko cantilever: vjm's exact shear cantilevers and msa's Timoshenko frame
    elements, with the same shear-deformable masses, give the same frequencies."""
    robot = cantilever(0.25, section="rectangle", shear=True, rpy="0.4 -0.7 1.1")
    a = modal(robot, [0.3], method="vjm", mass="beams", beam_mass=beam_mass, beam_elements=6)
    b = modal(robot, [0.3], method="msa", mass="beams", beam_mass=beam_mass, beam_elements=6)
    np.testing.assert_allclose(a.frequencies, b.frequencies, rtol=1e-9)


def _hermite(L, xi):
    """Shape functions of (v1, θ1, v2, θ2) and their x-derivatives at ξ = x/L."""
    N = np.array([1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                  L * (xi**3 - xi**2)])
    dN = np.array([-6 * xi + 6 * xi**2, L * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2,
                   L * (3 * xi**2 - 2 * xi)]) / L
    return N, dN


def test_consistent_mass_matrix_integrates_its_shape_functions():
    """Euler–Bernoulli consistent mass = ∫ ρ(A NᵀN + I N'ᵀN') dx with Hermite cubics (bending),
    linear fields (axial ρA, torsion ρ I_p), by Gauss quadrature here; the x–z plane with
    θy = −w'; the lumped matrix has the element's mass and rotary inertia."""
    Lk, rho, A, Iy, Iz = 0.3, 2700.0, 4e-4, 3e-8, 5e-8
    M = beam_mass_matrix(Lk, rho, A, Iy, Iz, kind="consistent", rotary=True)
    xg, wg = np.polynomial.legendre.leggauss(8)
    xi, w = 0.5 * (xg + 1), 0.5 * wg * Lk
    ref = np.zeros((12, 12))
    for x, wt in zip(xi, w, strict=True):
        N, dN = _hermite(Lk, x)
        lin = np.array([1 - x, x])
        for dofs, In, sign in (([1, 5, 7, 11], Iz, 1.0), ([2, 4, 8, 10], Iy, -1.0)):
            s = np.array([1, sign, 1, sign])
            ref[np.ix_(dofs, dofs)] += wt * rho * (A * np.outer(s * N, s * N)
                                                   + In * np.outer(s * dN, s * dN))
        ref[np.ix_([0, 6], [0, 6])] += wt * rho * A * np.outer(lin, lin)
        ref[np.ix_([3, 9], [3, 9])] += wt * rho * (Iy + Iz) * np.outer(lin, lin)
    np.testing.assert_allclose(M, ref, atol=1e-14 * np.abs(ref).max())
    lumped = beam_mass_matrix(Lk, rho, A, Iy, Iz, kind="lumped", rotary=True)
    np.testing.assert_allclose(np.trace(lumped[:3, :3]) + np.trace(lumped[6:9, 6:9]),
                               3 * rho * A * Lk)
    # a rigid translation carries the element's mass, in both matrices
    u = np.tile([1.0, 0, 0, 0, 0, 0], 2)
    v = np.tile([0, 1.0, 0, 0, 0, 0], 2)
    for mm in (M, lumped):
        assert u @ mm @ u == pytest.approx(rho * A * Lk)
        assert v @ mm @ v == pytest.approx(rho * A * Lk)


def test_timoshenko_consistent_mass_reduces_to_hermite():
    """With shear parameter Φ = 0 the shear-deformable element's matrix is Hermite's."""
    a = beam_mass_matrix(0.3, 7850.0, 4e-4, 3e-8, 5e-8, rotary=True)
    b = beam_mass_matrix(0.3, 7850.0, 4e-4, 3e-8, 5e-8, rotary=True, shear=(0.0, 0.0))
    c = beam_mass_matrix(0.3, 7850.0, 4e-4, 3e-8, 5e-8, rotary=True, shear=(1e-14, 1e-14))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(c, a, rtol=1e-12, atol=1e-20)
    s = beam_mass_matrix(0.3, 7850.0, 4e-4, 3e-8, 5e-8, rotary=True, shear=(0.7, 0.2))
    np.testing.assert_allclose(s, s.T)
    assert np.all(np.linalg.eigvalsh(s) > 0)


UR5_Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def _ur5_with_bearings(ur5):
    spec = ur5.spec
    joints = dict(spec.joints)
    joints["elbow_joint"] = stiffkit.JointSpec("elbow_joint", 6.0e4, tilt=2.0e6, radial=4.0e8,
                                               axial=6.0e8)
    joints["shoulder_pan_joint"] = stiffkit.JointSpec("shoulder_pan_joint", np.inf)
    return ur5.with_spec(stiffkit.StiffnessSpec(joints=joints, links=dict(spec.links),
                                                materials=spec.materials, tip=spec.tip))


@pytest.mark.parametrize("kw", [{}, {"payload": 4.0},
                                {"mass": "beams", "beam_mass": "lumped"},
                                {"mass": "beams", "beam_mass": "consistent"},
                                {"mass": "beams", "beam_elements": 7}])
def test_vjm_equals_msa_on_a_serial_arm(ur5, kw):
    """vjm (virtual joints, Pinocchio's crba) and msa (a frame structure, nodal and element
    masses, constraints eliminated) are the same model: the UR5 with its beams, a bearing,
    a rigid joint, every mass model, give equal frequencies to round-off and the same
    static compliance; well-separated modes have the same tool twists (up to sign)."""
    robot = _ur5_with_bearings(ur5)
    a = modal(robot, UR5_Q, method="vjm", **kw)
    b = modal(robot, UR5_Q, method="msa", **kw)
    assert a.n_modes == b.n_modes
    np.testing.assert_allclose(a.frequencies, b.frequencies, rtol=1e-8)
    np.testing.assert_allclose(a.frequencies[:12], b.frequencies[:12], rtol=1e-10)
    C = stiffkit.cartesian_stiffness(robot, UR5_Q, method="vjm").compliance
    np.testing.assert_allclose(a.static_compliance, C, atol=1e-12 * np.abs(C).max())
    np.testing.assert_allclose(b.static_compliance, C, atol=1e-9 * np.abs(C).max())
    f = a.frequencies
    gap = np.minimum(np.diff(f, prepend=0)[:8], np.diff(f)[:8]) / f[:8]
    sep = np.flatnonzero(gap > 0.02)
    scale = np.abs(a.tool_shapes[:, sep]).max()
    np.testing.assert_allclose(np.abs(a.tool_shapes[:, sep]), np.abs(b.tool_shapes[:, sep]),
                               atol=1e-7 * scale)
    np.testing.assert_allclose(np.abs(a.joint_shapes[:, sep]), np.abs(b.joint_shapes[:, sep]),
                               atol=1e-7 * np.abs(a.joint_shapes[:, sep]).max())


@pytest.mark.parametrize("kw", [{}, {"mass": "beams", "beam_elements": 3},
                                {"mass": "beams", "beam_mass": "lumped", "payload": 1.5}])
def test_vjm_equals_msa_on_the_spatial_arm(kw):
    """tests/spatial_arm.py: tilted axes, a prismatic joint (both signs of its coordinate),
    bearings, a polyline link, rectangle, box (Timoshenko) and tube sections: vjm and msa give
    the same frequencies."""
    from spatial_arm import spatial_arm

    robot = spatial_arm()
    for q3 in (0.1, -0.15):
        q = np.array([0.2, -0.3, q3, 0.5])
        a = modal(robot, q, method="vjm", **kw)
        b = modal(robot, q, method="msa", **kw)
        np.testing.assert_allclose(a.frequencies, b.frequencies, rtol=1e-8)


def test_massless_beams_are_exact_with_one_element(ur5):
    """With mass='urdf' the beams carry no mass: cutting them into more elements adds only
    massless directions (condensed exactly), the frequencies do not change."""
    a = modal(ur5, UR5_Q, method="vjm")
    b = modal(ur5, UR5_Q, method="vjm", beam_elements=5)
    np.testing.assert_allclose(b.frequencies, a.frequencies, rtol=1e-10)
    assert b.n_massless > a.n_massless
    assert a.beam_elements == 1 and b.beam_elements == 5


def test_beam_mass_replaces_the_urdf_inertia(ur5):
    """mass='beams' drops the URDF inertia of the links with a beam (never both): method
    joints' model carries the other links' URDF mass plus ρ A L of the beams (their rigid
    mass), and its first moment ρ A ∫ x ds along the centre lines."""
    from stiffkit.links import centre_line, link_inertias
    from stiffkit.modal.joints_model import modal_model

    model = modal_model(ur5, "tool0", "beams", 0.0)
    beams = {"upper_arm_link", "forearm_link"}
    for j in range(1, model.njoints):
        links = [n for n, (Y, jj) in link_inertias(ur5).items() if jj == j]
        urdf = [link_inertias(ur5)[n][0] for n in links if n not in beams]
        mass = sum(Y.mass for Y in urdf)
        first = sum((Y.mass * np.asarray(Y.lever) for Y in urdf), np.zeros(3))
        for link in set(links) & beams:
            ls = ur5.spec.links[link]
            pts = centre_line(ur5, link)
            seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            rho_a = ls.material.density * ls.section.area
            mass += rho_a * seg.sum()
            first += rho_a * np.sum(seg[:, None] * 0.5 * (pts[1:] + pts[:-1]), axis=0)
        Y = model.inertias[j]
        assert Y.mass == pytest.approx(mass, rel=1e-12)
        np.testing.assert_allclose(Y.mass * np.asarray(Y.lever), first, atol=1e-12)
    assert model is not ur5.model and modal_model(ur5, "tool0", "urdf", 0.0) is ur5.model
