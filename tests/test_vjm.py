"""Method ``vjm``: link beams and bearings, against the Gonçalves tables, closed forms, and an
independent Pinocchio model in which every compliance is a chain of virtual joints."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.budget import compliance_budget

L, D, E, G, K = 0.3, 0.005, 2.0e11, 7.7e10, 1000.0  # Gonçalves et al. (2016) §3.1
I = math.pi * D**4 / 64
A = math.pi * D**2 / 4
Q90 = np.radians([90.0, -90.0])


def only_links(robot):
    spec = robot.spec
    joints = {n: stiffkit.JointSpec(n, "inf") for n in spec.joints}
    return robot.with_spec(stiffkit.StiffnessSpec(joints, spec.links, spec.materials, spec.tip))


def test_goncalves_table_iii_links_only(planar):
    """Gonçalves et al. (2016) Table III (links only, θ = (90°, −90°), Fx = 1 N): MSA column
    δx = 1.4668 mm, δy = −2.2001 mm, φz = −0.0073 rad.

    Exact theory: link 1 (vertical) is a cantilever under a transverse 1 N with no moment at its
    end (the load passes through it): δx = FL³/3EI, φz = −FL²/2EI; link 2 carries Fx axially,
    δx += FL/EA; link 2 swings with φz: δy = φz·L. This gives δx = 1.46685 mm,
    δy = −2.20016 mm, φz = −7.3339e-3 rad. The paper's δy digit is truncated, not rounded
    (−2.20016 prints as −2.2002 when rounded): test the exact theory to round-off, and the
    printed values to one unit of their last digit.
    """
    d = stiffkit.deflection(only_links(planar), Q90, [1.0, 0, 0, 0, 0, 0], method="vjm")
    phi = -(L**2) / (2 * E * I)
    exact = [L**3 / (3 * E * I) + L / (E * A), phi * L, 0, 0, 0, phi]
    np.testing.assert_allclose(d.displacement, exact, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(d.translation[:2] * 1e3, [1.4668, -2.2001], atol=1e-4)
    np.testing.assert_allclose(d.rotation[2], -0.0073, atol=1e-4)


def test_goncalves_table_iv_joints_and_links(planar):
    """Table IV (joints and links). The paper prints MSA δx = 1.5720 mm, δy = −2.3050 mm,
    φz = −0.0076 rad and Komatsu/Yoon 1.5234, −2.2567, −0.0073. Joint springs and link beams
    are in series, so the exact compliance is the sum of Tables II and III: δx = 0.09 + 1.46685
    = 1.55685 mm, δy = −0.09 − 2.20016 = −2.29016 mm, φz = −0.0003 − 0.0073339 = −0.0076339 rad.
    The MSA column is 0.98 % and 0.65 % larger than Table II's Komatsu/Tsai column plus Table
    III's MSA column (1.5568, −2.2901 mm), and 8.5 % and 8.7 % smaller than its own MSA columns
    of Tables II + III (1.7186, −2.5250 mm): its Table II MSA column (0.2518, −0.3249 mm against
    0.09, −0.09 for the stated springs) shows its MSA joints carried extra compliances the paper
    does not give, so neither difference can be reproduced. stiffkit computes the exact series
    sum (notebooks/validation_goncalves computes and asserts these percentages).
    """
    q, w = Q90, [1.0, 0, 0, 0, 0, 0]
    both = stiffkit.deflection(planar, q, w, method="vjm").displacement
    joints = stiffkit.deflection(planar, q, w, method="joints").displacement
    links = stiffkit.deflection(only_links(planar), q, w, method="vjm").displacement
    np.testing.assert_allclose(both, joints + links, rtol=1e-13, atol=1e-18)
    phi = -(L**2) / (2 * E * I) - 0.3 / K
    exact = [0.09e-3 + L**3 / (3 * E * I) + L / (E * A), -0.09e-3 - L**3 / (2 * E * I), 0, 0, 0,
             phi]
    np.testing.assert_allclose(both, exact, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(both[:2] * 1e3, [1.5720, -2.3050], rtol=0.011)  # paper's MSA
    tsai_plus_msa = np.array([0.09 + 1.4668, -0.09 - 2.2001])  # Table II Tsai + III MSA [mm]
    msa_plus_msa = np.array([0.2518 + 1.4668, -0.3249 - 2.2001])  # Table II MSA + III MSA
    np.testing.assert_allclose(np.array([1.5720, -2.3050]) / tsai_plus_msa - 1, [0.0098, 0.0065],
                               atol=5e-5)
    np.testing.assert_allclose(1 - np.array([1.5720, -2.3050]) / msa_plus_msa, [0.085, 0.087],
                               atol=5e-4)


def test_rigid_links_reproduce_joints(ur5, rng):
    bare = ur5.with_spec(stiffkit.StiffnessSpec(ur5.spec.joints, tip="tool0"))
    q = rng.uniform(-2, 2, 6)
    a = stiffkit.cartesian_stiffness(bare, q, method="vjm")
    b = stiffkit.cartesian_stiffness(bare, q, method="joints")
    np.testing.assert_array_equal(a.compliance, b.compliance)


def one_link_arm(length=0.5, k="inf", rpy="0 0 0", shear=False, section="circle"):
    """A 1-DoF arm: joint about z at the origin (placed with ``rpy``), a straight link of
    ``length`` along its x to a tool frame."""
    text = f"""<robot name="one">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 -0.2 0.3" rpy="{rpy}"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="arm"/>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="{length} 0 0"/></joint>
  <link name="tool"/>
</robot>"""
    sec = ("{ shape = 'circle', diameter = 0.03 }" if section == "circle"
           else "{ shape = 'rectangle', width = 0.02, height = 0.05 }")
    toml = f"""
[joints.j]
stiffness = {k if k != "inf" else '"inf"'}
[links.arm]
material = "steel"
section = {sec}
shear = {str(shear).lower()}
[tip]
frame = "tool"
"""
    return stiffkit.load_robot(text, stiffkit.StiffnessSpec.from_toml(toml))


@pytest.mark.parametrize("section", ["circle", "rectangle"])
def test_cantilever_six_directions_any_orientation(section):
    """A rigid-joint arm is a cantilever: in the tool's LOCAL axes (x along the beam) the
    compliance is the closed-form cantilever matrix, whatever the arm's orientation in space."""
    robot = one_link_arm(rpy="0.4 -0.7 1.1", section=section)
    r = stiffkit.cartesian_stiffness(robot, [0.3], method="vjm", reference_frame="LOCAL")
    s = robot.spec.links["arm"].section
    Ln = 0.5
    Eb, Gb = 2.0e11, 7.7e10
    expected = np.zeros((6, 6))
    expected[0, 0] = Ln / (Eb * s.area)
    expected[1, 1] = Ln**3 / (3 * Eb * s.Iz)
    expected[2, 2] = Ln**3 / (3 * Eb * s.Iy)
    expected[3, 3] = Ln / (Gb * s.J)
    expected[4, 4] = Ln / (Eb * s.Iy)
    expected[5, 5] = Ln / (Eb * s.Iz)
    expected[1, 5] = expected[5, 1] = Ln**2 / (2 * Eb * s.Iz)
    expected[2, 4] = expected[4, 2] = -(Ln**2) / (2 * Eb * s.Iy)
    np.testing.assert_allclose(r.compliance, expected, rtol=1e-9, atol=1e-12 * expected.max())
    assert r.rank == 6


def test_timoshenko_shear_term():
    """Stubby beam with shear: δy = PL³/3EI + PL/(κGA) (Timoshenko), κ = Cowper's circle."""
    robot = one_link_arm(length=0.05, shear=True)
    r = stiffkit.cartesian_stiffness(robot, [0.0], method="vjm", reference_frame="LOCAL")
    s = robot.spec.links["arm"].section
    nu = 2.0e11 / (2 * 7.7e10) - 1
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    expected = 0.05**3 / (3 * 2.0e11 * s.Iz) + 0.05 / (kappa * 7.7e10 * s.area)
    np.testing.assert_allclose(r.compliance[1, 1], expected, rtol=1e-12)


def test_one_dof_arm_k_over_l2():
    """A 1-DoF arm with a joint spring and a rigid link: tip stiffness normal to the arm k/L²."""
    text = one_link_arm(length=0.8, k=5000.0)
    bare = text.with_spec(stiffkit.StiffnessSpec.from_toml(
        "[joints.j]\nstiffness = 5000.0\n[tip]\nframe = 'tool'"))
    r = stiffkit.cartesian_stiffness(bare, [0.0], method="vjm", reference_frame="LOCAL")
    np.testing.assert_allclose(1.0 / r.compliance[1, 1], 5000.0 / 0.8**2, rtol=1e-12)


def test_frame_inside_a_link_sees_part_of_its_beam():
    """A frame at link 2's midpoint rides on the centre line there: it sees link 1 whole and
    half of link 2 (cantilever of length L/2), nothing beyond."""
    text = open(stiffkit.sources.bundled_dir() / "planar_2r.urdf").read().replace(
        "</robot>", '<joint name="m" type="fixed"><parent link="link2"/><child link="mid"/>'
        '<origin xyz="0.15 0 0"/></joint><link name="mid"/></robot>')
    robot = stiffkit.load_robot(text, stiffkit.load_robot("planar_2r").spec)
    robot = only_links(robot)
    q = np.radians([0.0, 0.0])  # both links along x: transverse y load
    d = stiffkit.deflection(robot, q, [0, 1.0, 0, 0, 0, 0], frame="mid", method="vjm")
    # link 1: force 1 N and moment 0.15 N·m at its end, then rigid lever 0.15 m
    v1 = L**3 / (3 * E * I) + 0.15 * L**2 / (2 * E * I)
    t1 = L**2 / (2 * E * I) + 0.15 * L / (E * I)
    half = 0.15
    expected_y = v1 + t1 * half + half**3 / (3 * E * I)
    np.testing.assert_allclose(d.translation[1], expected_y, rtol=1e-12)


def _virtual_joint_model(segments):
    """Pinocchio model of a spatial 2R arm in which every beam segment end carries six virtual
    joints (PX PY PZ RX RY RZ along a frame with x on the segment) and joint 2 carries five
    bearing joints. Built independently of stiffkit's adjoint code."""
    model = pin.Model()
    six = [pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ,
           pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ]

    def chain(parent, segs, name):
        here = pin.SE3.Identity()  # current frame in the link's joint frame
        for i, (a, b) in enumerate(segs):
            x = (b - a) / np.linalg.norm(b - a)
            y = np.cross([0.3, 0.5, 0.8], x)
            y /= np.linalg.norm(y)
            end = pin.SE3(np.column_stack([x, y, np.cross(x, y)]), b)
            for k, jm in enumerate(six):
                M = here.inverse() * end if k == 0 else pin.SE3.Identity()
                parent = model.addJoint(parent, jm(), M, f"{name}_{i}_{k}")
            here = end
        return parent, here

    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    parent, here = chain(j1, segments[0], "s0")
    j2 = model.addJoint(parent, pin.JointModelRY(),
                        here.inverse() * pin.SE3(np.eye(3), segments[0][-1][1]), "j2")
    parent = j2
    # bearings of j2 (axis y): radial along x, z; axial along y; tilt about x, z
    for k, jm in enumerate([pin.JointModelPX, pin.JointModelPZ, pin.JointModelPY,
                            pin.JointModelRX, pin.JointModelRZ]):
        parent = model.addJoint(parent, jm(), pin.SE3.Identity(), f"b_{k}")
    parent, here = chain(parent, segments[1], "s1")
    tool = here.inverse() * pin.SE3(np.eye(3), segments[1][-1][1])
    model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    return model


def test_adjoints_equal_virtual_joint_model(rng):
    """Link compliance carried by adjoints equals the same links modelled as six virtual joints
    (and bearings as five) in a Pinocchio model built by hand: C = J_z K_z⁻¹ J_zᵀ at zero
    virtual displacement. Spatial arm, polyline link, tube sections (axisymmetric, so the
    virtual frames' y axis is free), world-aligned and local frames."""
    p1 = np.array([[0, 0, 0], [0.1, 0.2, 0.4]])
    p2 = np.array([[0, 0, 0], [0.3, 0.0, 0.0], [0.3, 0.1, -0.05]])
    text = """<robot name="spatial">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0.2 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2"/>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.3 0.1 -0.05"/></joint>
  <link name="tool"/>
</robot>"""
    spec = stiffkit.StiffnessSpec.from_toml("""
[joints.j1]
stiffness = 4000.0
[joints.j2]
stiffness = 2500.0
tilt = 3.0e4
radial = 2.0e6
axial = 5.0e6
[links.l1]
material = "aluminium"
section = { shape = "tube", outer_diameter = 0.02, wall = 0.002 }
points = [[0, 0, 0], [0.1, 0.2, 0.4]]
[links.l2]
material = "steel"
section = { shape = "circle", diameter = 0.012 }
points = [[0, 0, 0], [0.3, 0.0, 0.0], [0.3, 0.1, -0.05]]
[tip]
frame = "tool"
""")
    robot = stiffkit.load_robot(text, spec)
    segs = [list(zip(p1[:-1], p1[1:], strict=True)), list(zip(p2[:-1], p2[1:], strict=True))]
    vmodel = _virtual_joint_model(segs)
    # stiffness of every virtual coordinate, in the model's joint order
    def cant(link, a, b):
        ls = spec.links[link]
        s, m = ls.section, ls.material
        Ln = float(np.linalg.norm(b - a))
        return stiffkit.core.beams.cantilever_compliance(Ln, m.E, m.G, s.area, s.Iy, s.Iz, s.J)
    blocks = [np.array([[1 / 4000.0]])]
    blocks += [cant("l1", a, b) for a, b in segs[0]]
    blocks += [np.array([[1 / 2500.0]]), np.diag([1 / 2e6, 1 / 2e6, 1 / 5e6, 1 / 3e4, 1 / 3e4])]
    blocks += [cant("l2", a, b) for a, b in segs[1]]
    n = sum(b.shape[0] for b in blocks)
    Cz = np.zeros((n, n))
    i = 0
    for b in blocks:
        Cz[i:i + len(b), i:i + len(b)] = b
        i += len(b)
    data = vmodel.createData()
    for _ in range(3):
        q = rng.uniform(-2, 2, 2)
        z = np.zeros(vmodel.nq)
        z[0] = q[0]
        z[vmodel.joints[vmodel.getJointId("j2")].idx_q] = q[1]
        for rf, name in ((pin.LOCAL_WORLD_ALIGNED, "LOCAL_WORLD_ALIGNED"), (pin.LOCAL, "LOCAL")):
            Jz = pin.computeFrameJacobian(vmodel, data, z, vmodel.getFrameId("tool"), rf)
            expected = Jz @ Cz @ Jz.T
            r = stiffkit.cartesian_stiffness(robot, q, method="vjm", reference_frame=name)
            np.testing.assert_allclose(r.compliance, expected, rtol=1e-10,
                                       atol=1e-12 * np.abs(expected).max())


def test_budget_adds_up(ur5, rng):
    """Budget shares sum to 1 and the per-element deflections add up to the deflection."""
    q = rng.uniform(-2, 2, 6)
    w = [20.0, -50.0, -100.0, 3.0, 0.0, 1.0]
    d = stiffkit.deflection(ur5, q, w, method="vjm")
    b = compliance_budget(d)
    assert {e.kind for e in b.entries} == {"joint", "link"}
    np.testing.assert_allclose(sum(e.translation_share for e in b.entries), 1.0, rtol=1e-12)
    np.testing.assert_allclose(sum(e.rotation_share for e in b.entries), 1.0, rtol=1e-12)
    np.testing.assert_allclose(sum(e.energy_share for e in b.entries), 1.0, rtol=1e-12)
    np.testing.assert_allclose(sum(e.deflection for e in b.entries), d.displacement,
                               rtol=1e-12, atol=1e-18)
    assert "energy %" in b.table()


def test_vjm_properties(ur5, rng):
    """vjm compliance: symmetric, positive definite with beams, K·C = I, and each element adds
    a positive semidefinite term (vjm ⪰ joints)."""
    q = rng.uniform(-2, 2, 6)
    v = stiffkit.cartesian_stiffness(ur5, q, method="vjm")
    j = stiffkit.cartesian_stiffness(ur5, q, method="joints")
    np.testing.assert_allclose(v.compliance, v.compliance.T, rtol=0, atol=1e-22)
    np.testing.assert_allclose(v.stiffness @ v.compliance, np.eye(6), atol=1e-8)
    assert np.linalg.eigvalsh(v.compliance - j.compliance).min() > -1e-18


def test_bearing_errors():
    text = one_link_arm().source.xml.replace('type="revolute"', 'type="prismatic"')
    spec = stiffkit.StiffnessSpec.from_toml("""
[joints.j]
stiffness = 1e6
axial = 1e7
[tip]
frame = "tool"
""")
    robot = stiffkit.load_robot(text, spec)
    with pytest.raises(stiffkit.SpecError, match="prismatic joint's axial direction"):
        stiffkit.cartesian_stiffness(robot, [0.0], method="vjm")
