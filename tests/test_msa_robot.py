"""Method ``msa`` on robots: against ``vjm`` on serial chains, the Gonçalves table, and closed
loops against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import stiffkit
from stiffkit.core.beams import cantilever_compliance

CASES = [("planar_2r", np.radians([90.0, -90.0])), ("planar_2r", np.radians([10.0, -50.0])),
         ("ur5", [0.3, -1.2, 1.5, -1.9, -1.57, 0.2]), ("rao_arm", [0.3, 0.5])]


@pytest.mark.parametrize("name, q", CASES)
@pytest.mark.parametrize("rf", ["LOCAL_WORLD_ALIGNED", "LOCAL"])
def test_serial_msa_equals_vjm(name, q, rf):
    """DESIGN.md: for a serial chain under the same assumptions msa and vjm agree to round-off
    (two different constructions: adjoint-carried cantilever compliances vs a sparse frame
    structure with exact joint and rigid-offset constraints). rao_arm adds a base pylon and
    shoulder bearings; ur5 offset polyline links."""
    robot = stiffkit.load_robot(name)
    a = stiffkit.cartesian_stiffness(robot, q, method="vjm", reference_frame=rf).compliance
    b = stiffkit.cartesian_stiffness(robot, q, method="msa", reference_frame=rf).compliance
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())


@pytest.mark.parametrize("q", [0.0, 0.3, -2.0])
def test_rectangle_section_axes_turn_with_the_link(q):
    """A rectangular section's default axes are fixed in its link (stiffkit.links picks them in
    the link's joint frame): msa equals vjm at every joint angle, not only where the link's
    frame happens to align with the world (msa used to pick them in world axes at q)."""
    from test_vjm import one_link_arm

    robot = one_link_arm(section="rectangle", k=2.0e4)
    a = stiffkit.cartesian_stiffness(robot, [q], method="vjm").compliance
    b = stiffkit.cartesian_stiffness(robot, [q], method="msa").compliance
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())


@pytest.mark.parametrize("name, q", CASES)
@pytest.mark.parametrize("gravity", [None, "lumped", "distributed"])
def test_serial_msa_equals_vjm_under_loads(name, q, gravity):
    """Self-weight in both modes (and a wrench): msa with consistent nodal loads on the beams
    and loads at their own nodes against vjm's exact piecewise cantilevers; joint torques and
    deflections from the joint elements against the load path's Jacobian forces."""
    robot = stiffkit.load_robot(name)
    w = [3.0, -2.0, -10.0, 0.1, 0.2, 0.3]
    a = stiffkit.deflection(robot, q, w, method="vjm", gravity=gravity)
    b = stiffkit.deflection(robot, q, w, method="msa", gravity=gravity)
    scale = np.abs(a.displacement).max()
    np.testing.assert_allclose(b.displacement, a.displacement, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(b.joint_torque, a.joint_torque, rtol=1e-9,
                               atol=1e-9 * np.abs(a.joint_torque).max())
    np.testing.assert_allclose(b.joint_deflection, a.joint_deflection, rtol=1e-9,
                               atol=1e-9 * np.abs(a.joint_deflection).max())


def test_goncalves_table_iii_msa(planar):
    """Gonçalves et al. (2016) Table III with msa (links only): δx = FL³/3EI + FL/EA,
    φz = −FL²/2EI, δy = φz L (see tests/test_vjm.py for the printed values)."""
    spec = planar.spec
    robot = planar.with_spec(stiffkit.StiffnessSpec(
        {n: stiffkit.JointSpec(n, "inf") for n in spec.joints}, spec.links, spec.materials,
        spec.tip))
    d = stiffkit.deflection(robot, np.radians([90.0, -90.0]), [1.0, 0, 0, 0, 0, 0],
                            method="msa")
    L, E, D = 0.3, 2.0e11, 0.005
    I, A = math.pi * D**4 / 64, math.pi * D**2 / 4
    phi = -(L**2) / (2 * E * I)
    np.testing.assert_allclose(d.displacement, [L**3 / (3 * E * I) + L / (E * A), phi * L, 0, 0,
                                                0, phi], rtol=1e-10, atol=1e-16)


def test_msa_timoshenko_shear_closed_form():
    """msa honours ``shear = true`` (issue 14, item 1; before, it silently returned the
    Euler–Bernoulli result): a stubby rectangular steel link (20 x 50 mm, 60 mm long) on a
    rigid, tilted joint, tool compliance in its LOCAL axes against the Timoshenko cantilever
    (Gere & Timoshenko, §9.11; Cowper 1966: κ = 10(1+ν)/(12+11ν) for a solid rectangle):
    δ_y = FL³/3EI_z + FL/κGA, δ_z = FL³/3EI_y + FL/κGA; the shear term is 12-18 % here."""
    from test_vjm import one_link_arm

    L, E, G = 0.06, 2.0e11, 7.7e10
    robot = one_link_arm(length=L, rpy="0.3 -0.7 1.1", shear=True, section="rectangle")
    r = stiffkit.cartesian_stiffness(robot, [0.4], method="msa", reference_frame="LOCAL")
    w, h = 0.02, 0.05
    A, Iy, Iz = w * h, w * h**3 / 12, h * w**3 / 12
    nu = E / (2 * G) - 1
    kappa = 10 * (1 + nu) / (12 + 11 * nu)
    shear = L / (kappa * G * A)
    expected = [L**3 / (3 * E * Iz) + shear, L**3 / (3 * E * Iy) + shear]
    np.testing.assert_allclose(np.diag(r.compliance)[1:3], expected, rtol=1e-10)
    np.testing.assert_allclose(r.compliance[1, 5], L**2 / (2 * E * Iz), rtol=1e-10)
    np.testing.assert_allclose(r.compliance[2, 4], -(L**2) / (2 * E * Iy), rtol=1e-10)


TWIN = """<robot name="twin">
  <link name="base"/>
  <joint name="ja" type="revolute"><parent link="base"/><child link="arm_a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="arm_a"/>
  <joint name="ta" type="fixed"><parent link="arm_a"/><child link="tip_a"/>
    <origin xyz="0.4 0 0"/></joint>
  <link name="tip_a"/>
  <joint name="jb" type="revolute"><parent link="base"/><child link="arm_b"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="arm_b"/>
  <joint name="tb" type="fixed"><parent link="arm_b"/><child link="tip_b"/>
    <origin xyz="0.4 0 0"/></joint>
  <link name="tip_b"/>
</robot>"""


def twin(closure):
    """Two identical cantilevers (rigid joints, steel rods 12 mm, L = 0.4 m along x) from the
    same base point, their tips joined by a closure."""
    spec = stiffkit.StiffnessSpec.from_toml(f"""
[joints.ja]
stiffness = "inf"
[joints.jb]
stiffness = "inf"
[links.arm_a]
section = {{ shape = "circle", diameter = 0.012 }}
points = [[0, 0, 0], [0.4, 0, 0]]
[links.arm_b]
section = {{ shape = "circle", diameter = 0.012 }}
points = [[0, 0, 0], [0.4, 0, 0]]
[tip]
frame = "tip_a"
[[closures]]
frame_a = "tip_a"
frame_b = "tip_b"
type = "{closure}"
""")
    return stiffkit.load_robot(TWIN, spec)


def _single():
    s = stiffkit.core.sections.Section("circle", {"diameter": 0.012})
    return cantilever_compliance(0.4, 2.0e11, 7.7e10, s.area, s.Iy, s.Iz, s.J)


def test_closed_loop_weld_halves_the_compliance():
    """Two identical cantilevers welded at their tips share every load equally: C = C₁/2."""
    r = stiffkit.cartesian_stiffness(twin("weld"), [0.0, 0.0], method="msa",
                                     reference_frame="LOCAL")
    np.testing.assert_allclose(r.compliance, _single() / 2, rtol=1e-9, atol=1e-18)


def test_closed_loop_spherical_carries_forces_only():
    """A spherical closure passes forces, not moments. Compatibility of the tip translations
    (δ_a = δ_b) gives, for a force, half the single compliance; for a moment M on arm a the
    link force F = −C_ff⁻¹ C_fm M / 2 and the rotation (C_mm − C_mf C_ff⁻¹ C_fm / 2) M."""
    r = stiffkit.cartesian_stiffness(twin("spherical"), [0.0, 0.0], method="msa",
                                     reference_frame="LOCAL")
    C = _single()
    Cff, Cfm, Cmf, Cmm = C[:3, :3], C[:3, 3:], C[3:, :3], C[3:, 3:]
    np.testing.assert_allclose(r.compliance[:3, :3], Cff / 2, rtol=1e-9, atol=1e-18)
    Crr = Cmm - Cmf @ np.linalg.solve(Cff, Cfm) / 2
    np.testing.assert_allclose(r.compliance[3:, 3:], Crr, rtol=1e-9, atol=1e-15)
    # the loop is invisible to the Jacobian methods, and they say so
    with pytest.warns(stiffkit.errors.ClosureIgnoredWarning, match="Use method='msa'"):
        v = stiffkit.cartesian_stiffness(twin("spherical"), [0.0, 0.0], method="vjm",
                                         reference_frame="LOCAL")
    np.testing.assert_allclose(v.compliance, C, rtol=1e-12, atol=1e-18)


def test_closure_errors():
    robot = twin("weld")
    with pytest.raises(stiffkit.SpecError, match="frames are 0.6732 m apart"):  # 0.8 sin(1)
        stiffkit.cartesian_stiffness(robot, [0.0, 2.0], method="msa")
    with pytest.raises(stiffkit.NotImplementedMethod, match="mimic"):
        panda = stiffkit.load_robot("panda")
        stiffkit.cartesian_stiffness(
            panda.with_spec(stiffkit.StiffnessSpec.from_toml(
                "\n".join(f"[joints.{j}]\nstiffness = 1e4" for j in panda.joint_names))),
            0.5 * (panda.model.lowerPositionLimit + panda.model.upperPositionLimit),
            method="msa")


def test_rigid_link_transports_the_load():
    """A rigid offset r from a cantilever's tip to a load point: the tip sees the transported
    wrench [F; M + r × F] and the load point moves rigidly, u_p = u_tip + θ_tip × r (statics
    and kinematics of a rigid body; cantilever closed form from stiffkit.core.beams)."""
    from stiffkit import msa

    s = stiffkit.core.sections.Section("circle", {"diameter": 0.02})
    rod = msa.FrameElements([[0, 1]], E=2.0e11, G=7.7e10, A=s.area, Iy=s.Iy, Iz=s.Iz, J=s.J)
    r = np.array([0.05, -0.1, 0.2])
    nodes = [[0, 0, 0], [0.5, 0, 0], [0.5 + r[0], r[1], r[2]]]
    st = msa.Structure(nodes, rod, supports=[msa.Support(0)], rigid_links=[(1, 2)])
    w = np.array([10.0, -20.0, 30.0, 1.0, 2.0, -3.0])
    res = msa.Analysis(st).solve(msa.LoadCase.at_node(2, w))
    C = cantilever_compliance(0.5, 2.0e11, 7.7e10, s.area, s.Iy, s.Iz, s.J)  # local = global
    tip = C @ np.concatenate([w[:3], w[3:] + np.cross(r, w[:3])])
    np.testing.assert_allclose(res.displacements[1], tip, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(res.displacements[2][:3], tip[:3] + np.cross(tip[3:], r),
                               rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(res.displacements[2][3:], tip[3:], rtol=1e-10, atol=1e-16)
    with pytest.raises(stiffkit.InputError, match="rigid link 0 ties node 1 to itself"):
        msa.Structure(nodes, rod, supports=[msa.Support(0)], rigid_links=[(1, 1)])


def test_free_joints_only_in_msa():
    """A passive joint is `stiffness = "free"`: the tree methods refuse it; in msa the loop
    holds it. The twin with arm a's root joint free (about z) and the tips welded, against the
    same structure written by hand with stiffkit.msa (a free revolute between two coincident
    base nodes, arm b clamped): a second construction of the same mechanics."""
    spec_text = twin("weld").spec
    joints = dict(spec_text.joints)
    joints["ja"] = stiffkit.JointSpec("ja", "free")
    robot = twin("weld").with_spec(stiffkit.StiffnessSpec(
        joints, spec_text.links, spec_text.materials, spec_text.tip, spec_text.closures))
    assert robot.joint_stiffness[0] == 0.0
    with pytest.raises(stiffkit.NotImplementedMethod, match="ja .* free"):
        with pytest.warns(stiffkit.errors.ClosureIgnoredWarning):
            stiffkit.cartesian_stiffness(robot, [0.0, 0.0], method="vjm")
    # msa: arm a is pinned about z at the base, arm b clamped, tips welded. Hand-built
    # structure with stiffkit.msa (nodes: base a, base b, tips; a free revolute at a's root)
    from stiffkit import msa

    s = stiffkit.core.sections.Section("circle", {"diameter": 0.012})
    rods = msa.FrameElements([[1, 2], [3, 4]], E=2.0e11, G=7.7e10, A=s.area, Iy=s.Iy, Iz=s.Iz,
                             J=s.J)
    nodes = [[0, 0, 0], [0, 0, 0], [0.4, 0, 0], [0, 0, 0], [0.4, 0, 0]]
    st = msa.Structure(nodes, rods, joints=[msa.Joint(0, 1, "revolute", axis=[0, 0, 1]),
                                            msa.Joint(2, 4, "weld")],
                       supports=[msa.Support(0), msa.Support(3)])
    expected = np.array(msa.Analysis(st).node_compliance(2))
    got = stiffkit.cartesian_stiffness(robot, [0.0, 0.0], method="msa").compliance
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-18)
    with pytest.raises(stiffkit.SpecError, match="0.0 is not a positive number or inf"):
        stiffkit.JointSpec("ja", 0.0)
