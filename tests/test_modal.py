"""Modal analysis, method ``joints`` and the properties every method shares.

Independent sources: closed forms (a pendulum on a torsion spring, ω² = k / I_pivot, with
gravity ω² = (k + m g l sin q) / I_pivot; a two-DoF chain's characteristic polynomial derived
by hand), ``scipy.linalg.eigh`` on ``K_θ`` and ``pin.crba`` written here, and the static
compliances of :func:`stiffkit.cartesian_stiffness` (the modal sum plus the residual).
"""

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg as sl
from modal_robots import G0, pendulum, planar_2r

import stiffkit
from stiffkit.errors import LoadedInstability
from stiffkit.modal import modal

FANUC_Q = np.radians([10.0, -20.0, 15.0, 30.0, -40.0, 25.0])
UR5_Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def test_pendulum_on_a_torsion_spring():
    """ω² = k / I_pivot with I_pivot = I_c + m l² (parallel axes); the tool twist of the unit
    modal mass mode is (2l, rotation 1) / √I_pivot; the effective mass at the tool along the
    motion is I_pivot / (2l)²."""
    k, m, l, Ic = 2.0e4, 3.0, 0.4, 0.05
    robot = pendulum(k, m, l, Ic)
    r = modal(robot, [0.3])
    I_pivot = Ic + m * l**2
    np.testing.assert_allclose(r.angular_frequencies, [np.sqrt(k / I_pivot)], rtol=1e-13)
    np.testing.assert_allclose(r.frequencies, r.angular_frequencies / (2 * np.pi), rtol=1e-15)
    np.testing.assert_allclose(np.abs(r.tool_shapes[4, 0]), 1 / np.sqrt(I_pivot), rtol=1e-12)
    speed = np.linalg.norm(r.tool_shapes[:3, 0])
    np.testing.assert_allclose(speed, 2 * l / np.sqrt(I_pivot), rtol=1e-12)
    moving = np.argmax(np.abs(r.tool_shapes[:3, 0]))
    np.testing.assert_allclose(r.effective_masses[0, 4], I_pivot, rtol=1e-12)  # kg·m² about y
    np.testing.assert_allclose(1 / np.sqrt(r.effective_masses[0, moving]),
                               np.abs(r.tool_shapes[moving, 0]), rtol=1e-12)
    assert r.method == "joints" and r.frame == "tool" and r.reference_frame == "LOCAL_WORLD_ALIGNED"


def test_pendulum_mass_on_a_welded_link_and_payload():
    """The mass of a separate link welded at the tool, and a payload there, count with their
    own lever arm: ω² = k / (I_c + (m + m_p) l²)."""
    k, m, l, Ic, mp = 5.0e3, 2.0, 0.7, 0.03, 1.5
    robot = pendulum(k, m, l, Ic, mass_at_tip=True)
    r = modal(robot, [0.0], payload=mp)
    np.testing.assert_allclose(r.angular_frequencies**2, [k / (Ic + (m + mp) * l**2)],
                               rtol=1e-13)
    for method in ("vjm", "msa"):
        np.testing.assert_allclose(modal(robot, [0.0], payload=mp, method=method).frequencies,
                                   r.frequencies, rtol=1e-12)


@pytest.mark.parametrize("q", [np.pi / 2, 0.4, -0.3])
def test_pendulum_with_gravity(q):
    """Self-weight: V = −m g l sin q about y (z up, the link along x), so the tangent stiffness
    is k + m g l sin q and ω² = (k + m g l sin q) / I_pivot (hanging down at q = π/2: stiffer),
    in methods joints and vjm."""
    k, m, l, Ic = 400.0, 5.0, 0.5, 0.02
    robot = pendulum(k, m, l, Ic)
    expected = (k + m * G0 * l * np.sin(q)) / (Ic + m * l**2)
    for method in ("joints", "vjm"):
        r = modal(robot, [q], gravity=True, method=method)
        np.testing.assert_allclose(r.angular_frequencies**2, [expected], rtol=1e-12)
        assert r.gravity
    assert modal(robot, [q]).angular_frequencies[0] ** 2 == pytest.approx(k / (Ic + m * l**2))


def test_pendulum_upright_buckles_under_its_weight():
    """Upright (q = −π/2) the tangent stiffness is k − m g l: with k < m g l the pose is
    unstable; the error gives the critical weight factor λ = k / (m g l), never an imaginary
    frequency."""
    m, l, Ic = 5.0, 0.5, 0.02
    k = 0.6 * m * G0 * l
    robot = pendulum(k, m, l, Ic)
    with pytest.raises(LoadedInstability, match="unstable under its own weight") as info:
        modal(robot, [-np.pi / 2], gravity=True)
    assert info.value.load_factor == pytest.approx(0.6, rel=1e-10)
    assert info.value.min_eigenvalue < 0
    ok = modal(pendulum(1.5 * m * G0 * l, m, l, Ic), [-np.pi / 2], gravity=True)
    np.testing.assert_allclose(ok.angular_frequencies**2, [0.5 * m * G0 * l / (Ic + m * l**2)],
                               rtol=1e-12)


def test_reflected_armature_enters_the_joint_coordinate():
    """A rotor I_m behind a gear n adds n² I_m on its joint's coordinate:
    ω² = k / (I_pivot + n² I_m); armature=False leaves it out; its static compliance is not
    touched."""
    k, m, l, Ic, Im, n = 2.0e4, 3.0, 0.4, 0.05, 2.0e-4, 50.0
    robot = pendulum(k, m, l, Ic, rotor=Im, gear=n)
    r = modal(robot, [0.3])
    I_pivot = Ic + m * l**2
    np.testing.assert_allclose(r.angular_frequencies**2, [k / (I_pivot + n * n * Im)],
                               rtol=1e-13)
    off = modal(robot, [0.3], armature=False)
    np.testing.assert_allclose(off.angular_frequencies**2, [k / I_pivot], rtol=1e-13)
    np.testing.assert_array_equal(r.static_compliance, off.static_compliance)
    for method in ("vjm", "msa"):
        np.testing.assert_allclose(modal(robot, [0.3], method=method).frequencies,
                                   r.frequencies, rtol=1e-12)


def _two_dof_roots(k1, k2, q2, *, L1=0.6, a1=0.25, a2=0.3, m1=8.0, m2=5.0, I1=0.2, I2=0.1):
    """Hand-derived: M11 = I1 + m1 a1² + I2 + m2 (L1² + a2² + 2 L1 a2 cos q2),
    M12 = I2 + m2 (a2² + L1 a2 cos q2), M22 = I2 + m2 a2²; det(K − λ M) = 0 is
    (M11 M22 − M12²) λ² − (k1 M22 + k2 M11) λ + k1 k2 = 0."""
    c = np.cos(q2)
    M11 = I1 + m1 * a1**2 + I2 + m2 * (L1**2 + a2**2 + 2 * L1 * a2 * c)
    M12 = I2 + m2 * (a2**2 + L1 * a2 * c)
    M22 = I2 + m2 * a2**2
    return np.sort(np.roots([M11 * M22 - M12**2, -(k1 * M22 + k2 * M11), k1 * k2]).real)


@pytest.mark.parametrize("q2", [0.0, 0.7, -2.1])
def test_two_dof_chain_characteristic_polynomial(q2):
    """Both natural frequencies of a planar 2R chain are the roots of its characteristic
    polynomial (derived by hand, :func:`_two_dof_roots`), for every method."""
    k1, k2 = 3.0e4, 1.2e4
    robot = planar_2r(k1, k2)
    lam = _two_dof_roots(k1, k2, q2)
    for method in ("joints", "vjm", "msa"):
        r = modal(robot, [0.9, q2], method=method)
        np.testing.assert_allclose(r.angular_frequencies**2, lam, rtol=1e-12)


def test_rigid_joint_is_a_constraint():
    """A rigid joint (stiffness = inf) removes its coordinate: the 2R chain with joint 1
    rigid has the single frequency ω² = k2 / M22, not a spurious high mode."""
    robot = planar_2r(np.inf, 1.2e4)
    r = modal(robot, [0.2, 0.5])
    assert r.n_modes == 1 and r.coordinates == ("j2",)
    np.testing.assert_allclose(r.angular_frequencies**2, [1.2e4 / (0.1 + 5.0 * 0.3**2)],
                               rtol=1e-13)
    np.testing.assert_array_equal(r.joint_shapes[0], 0.0)


@pytest.mark.parametrize("name,q", [("ur5", UR5_Q), ("fanuc_r2000ic", FANUC_Q)])
def test_joints_equal_scipy_generalized_eigh(name, q):
    """``joints`` frequencies equal scipy.linalg.eigh(K_θ, M(q)) with M(q) from pin.crba
    (upper triangle mirrored) written here; the shapes are M-orthonormal and K-orthogonal."""
    robot = stiffkit.load_robot(name)
    model = robot.model
    M = pin.crba(model, model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    K = np.diag(robot.joint_stiffness)
    w2, V = sl.eigh(K, M)
    r = modal(robot, q)
    np.testing.assert_allclose(r.angular_frequencies, np.sqrt(w2), rtol=1e-11)
    phi = r.shapes
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(6), atol=1e-10)
    np.testing.assert_allclose(phi.T @ K @ phi, np.diag(w2), rtol=1e-10,
                               atol=1e-10 * w2.max())
    # the same shapes as scipy's, up to sign
    np.testing.assert_allclose(np.abs(phi), np.abs(V), rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("name,q", [("ur5", UR5_Q), ("fanuc_r2000ic", FANUC_Q)])
@pytest.mark.parametrize("rf", ["LOCAL_WORLD_ALIGNED", "LOCAL"])
def test_modal_sum_is_the_static_compliance(name, q, rf):
    """Σ_r t_r t_rᵀ / ω_r² (+ the residual of the massless directions) equals the static
    compliance J K⁻¹ Jᵀ of the same method (cartesian_stiffness), in either reference frame;
    ``joints`` has no residual."""
    robot = stiffkit.load_robot(name)
    methods = ("joints", "vjm", "msa")
    for method in methods:
        r = modal(robot, q, method=method, reference_frame=rf)
        C = stiffkit.cartesian_stiffness(robot, q, method=method, reference_frame=rf).compliance
        t = r.tool_shapes / r.angular_frequencies
        scale = np.abs(C).max()
        np.testing.assert_allclose(t @ t.T + r.residual_compliance, C, atol=1e-10 * scale)
        np.testing.assert_allclose(r.static_compliance, C, atol=1e-10 * scale)
        if method == "joints":
            np.testing.assert_allclose(t @ t.T, C, atol=1e-12 * scale)
            assert np.all(r.residual_compliance == 0.0)


def test_effective_masses_add_up_to_the_compliance(ur5):
    """Σ_r 1 / (ω_r² m_eff[r, d]) = C_dd: each mode is a one-DoF oscillator at the tool."""
    r = modal(ur5, UR5_Q)
    with np.errstate(divide="ignore"):
        s = np.sum(1.0 / (r.angular_frequencies[:, None] ** 2 * r.effective_masses), axis=0)
    np.testing.assert_allclose(s, np.diag(r.static_compliance), rtol=1e-10)
    assert r.effective_masses.shape == (6, 6)


def test_frames_rotate_tool_shapes_only(ur5):
    """LOCAL twists are diag(Rᵀ, Rᵀ) of the world-aligned ones; frequencies do not change."""
    a = modal(ur5, UR5_Q, method="vjm")
    b = modal(ur5, UR5_Q, method="vjm", reference_frame="LOCAL")
    R = stiffkit.KinematicState(ur5, UR5_Q).frame_placement("tool0").rotation
    X = np.kron(np.eye(2), R.T)
    np.testing.assert_array_equal(a.frequencies, b.frequencies)
    np.testing.assert_allclose(b.tool_shapes, X @ a.tool_shapes, atol=1e-12 * np.abs(
        a.tool_shapes).max())


def test_vjm_without_beams_is_joints():
    """The FANUC spec has joint springs only: vjm and msa reduce to joints."""
    robot = stiffkit.load_robot("fanuc_r2000ic")
    a = modal(robot, FANUC_Q)
    for method in ("vjm", "msa"):
        b = modal(robot, FANUC_Q, method=method)
        np.testing.assert_allclose(b.frequencies, a.frequencies, rtol=1e-11)
        np.testing.assert_allclose(np.abs(b.tool_shapes), np.abs(a.tool_shapes), rtol=1e-7,
                                   atol=1e-10 * np.abs(a.tool_shapes).max())


def test_scaling_springs_and_masses(ur5):
    """K → α K scales every ω by √α; a payload lowers the first frequency."""
    spec = ur5.spec
    joints = {n: stiffkit.JointSpec(n, 4.0 * j.stiffness) for n, j in spec.joints.items()}
    stiff = ur5.with_spec(stiffkit.StiffnessSpec(joints=joints, links={}, tip=spec.tip))
    base = ur5.with_spec(stiffkit.StiffnessSpec(joints=dict(spec.joints), links={},
                                                tip=spec.tip))
    np.testing.assert_allclose(modal(stiff, UR5_Q).frequencies,
                               2.0 * modal(base, UR5_Q).frequencies, rtol=1e-12)
    assert modal(ur5, UR5_Q, payload=5.0).first_frequency < modal(ur5, UR5_Q).first_frequency


def test_first_frequency_and_lowest_along(ur5):
    """first_frequency is the lowest frequency; along a direction it is the lowest mode that
    carries at least `share` of the tool's modal compliance along it (checked by hand)."""
    r = modal(ur5, UR5_Q)
    assert stiffkit.modal.first_frequency(ur5, UR5_Q) == r.frequencies[0]
    d = np.array([0.0, 0.0, 1.0])
    c = (d @ r.tool_shapes[:3]) ** 2 / r.angular_frequencies**2
    expected = r.frequencies[np.flatnonzero(c >= 0.2 * c.sum())[0]]
    assert stiffkit.modal.first_frequency(ur5, UR5_Q, direction="z", share=0.2) == expected
    assert r.lowest_along(d, share=0.2) == expected
    assert r.lowest_along("z", share=1e-300) == r.frequencies[np.flatnonzero(c > 0)[0]]
    assert r.lowest_along([0, 0, 0, 0, 0, 1.0]) == r.lowest_along("rz")
