"""load_robot: sources, sidecar specs, continuous, mimic and floating joints, bad input."""

from __future__ import annotations

import time
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.template import spec_template

TWO_LINK = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type="{t1}">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="l1">{visual}</link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
    {mimic}
  </joint>
  <link name="l2"/>
  <joint name="tool_joint" type="fixed">
    <parent link="l2"/><child link="tool"/><origin xyz="0.25 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
"""


def urdf(t1="revolute", mimic="", visual=""):
    return TWO_LINK.format(t1=t1, mimic=mimic, visual=visual)


SPEC = """
[joints.j1]
stiffness = 2000.0
[joints.j2]
stiffness = "inf"
[tip]
frame = "tool"
"""


def test_sources_file_xml_bundled_erd(tmp_path):
    p = tmp_path / "two.urdf"
    p.write_text(urdf())
    by_path = stiffkit.load_robot(p)
    by_text = stiffkit.load_robot(urdf())
    assert by_path.source.kind == "file" and by_text.source.kind == "xml"
    assert by_path.joint_names == by_text.joint_names == ("j1", "j2")
    assert stiffkit.load_robot("planar_2r").source.kind == "bundled"
    assert stiffkit.load_robot("ur10").source.kind == "example-robot-data"
    assert "planar_2r" in stiffkit.bundled_models()
    assert {"ur5", "panda", "kinova"} <= set(stiffkit.example_robot_names())


def test_sidecar_spec(tmp_path):
    """<stem>.stiffness.toml next to the URDF is used when spec is omitted."""
    p = tmp_path / "two.urdf"
    p.write_text(urdf())
    assert stiffkit.load_robot(p).spec is None
    (tmp_path / "two.stiffness.toml").write_text(SPEC)
    robot = stiffkit.load_robot(p)
    assert robot.spec.source.endswith("two.stiffness.toml")
    assert robot.tip_frame == "tool"
    np.testing.assert_array_equal(robot.joint_stiffness, [2000.0, np.inf])
    # j2 rigid: the tool moves like a 0.65 m pendulum on j1 → C_zz = 0.65² / k at q = 0
    r = stiffkit.cartesian_stiffness(robot, [0.0, 0.0])
    np.testing.assert_allclose(r.compliance[2, 2], 0.65**2 / 2000.0, rtol=1e-12)
    assert r.rank == 1


def test_continuous_joint_nq_ne_nv():
    """A continuous joint has nq = 2 (cos, sin) and nv = 1; both forms of q are accepted and
    agree with the revolute version of the same arm."""
    spec = stiffkit.StiffnessSpec.from_toml(SPEC.replace('"inf"', "500.0"))
    cont = stiffkit.load_robot(urdf(t1="continuous"), spec)
    rev = stiffkit.load_robot(urdf(), spec)
    assert (cont.nq, cont.nv) == (3, 2)
    assert cont.joints[0].kind == "continuous"
    t = [0.7, -0.4]
    a = stiffkit.cartesian_stiffness(cont, t)  # nv angles
    b = stiffkit.cartesian_stiffness(cont, [np.cos(0.7), np.sin(0.7), -0.4])  # nq values
    c = stiffkit.cartesian_stiffness(rev, t)
    np.testing.assert_allclose(a.compliance, c.compliance, rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(b.compliance, c.compliance, rtol=1e-12, atol=1e-20)
    with pytest.raises(stiffkit.InputError, match="unit norm"):
        stiffkit.cartesian_stiffness(cont, [2.0, 0.0, 0.1])


def test_continuous_erd_double_pendulum():
    robot = stiffkit.load_robot("double_pendulum_continuous")
    assert (robot.nq, robot.nv) == (4, 2)


def test_mimic_joint():
    """j2 mimics j1 with multiplier 2: the tool moves with J_eff = J1 + 2 J2 (columns from the
    same URDF built without mimic), and only j1 takes a stiffness."""
    mimic = '<mimic joint="j1" multiplier="2.0" offset="0"/>'
    robot = stiffkit.load_robot(
        urdf(mimic=mimic),
        stiffkit.StiffnessSpec(joints={"j1": stiffkit.JointSpec("j1", 800.0)}, tip="tool"),
    )
    assert robot.nv == 1 and robot.mimic_joints == {"j2": "j1"}
    q1 = 0.3
    r = stiffkit.cartesian_stiffness(robot, [q1])
    free = pin.buildModelFromXML(urdf(mimic=mimic), mimic=False)
    data = free.createData()
    J = pin.computeFrameJacobian(
        free, data, np.array([q1, 2 * q1]), free.getFrameId("tool"), pin.LOCAL_WORLD_ALIGNED
    )
    Jeff = J[:, 0] + 2.0 * J[:, 1]
    np.testing.assert_allclose(r.compliance, np.outer(Jeff, Jeff) / 800.0, rtol=1e-12, atol=1e-20)
    with pytest.raises(stiffkit.SpecError, match="mimics 'j1'"):
        robot.with_spec(stiffkit.StiffnessSpec(joints={"j2": stiffkit.JointSpec("j2", 1.0)}))


def test_floating_root_is_locked():
    text = urdf().replace(
        'type="revolute">\n    <parent link="base"/><child link="l1"/>',
        'type="floating">\n    <parent link="base"/><child link="l1"/>',
    )
    robot = stiffkit.load_robot(text)
    assert robot.locked_joints == ("j1",)
    assert robot.joint_names == ("j2",) and robot.nv == 1


def test_missing_meshes_still_load():
    """Kinematics load without meshes; the missing ones are listed for drawing to warn."""
    visual = '<visual><geometry><mesh filename="package://nowhere/arm.stl"/></geometry></visual>'
    robot = stiffkit.load_robot(urdf(visual=visual), stiffkit.StiffnessSpec.from_toml(SPEC))
    assert robot.missing_meshes == ("package://nowhere/arm.stl",)
    assert stiffkit.cartesian_stiffness(robot, [0.1, 0.2]).rank == 1


def test_template_names_everything_and_round_trips(ur5, panda):
    """`stiffkit spec` template names every movable joint and link, marks estimates, and loads
    back as a valid spec."""
    for robot in (ur5, panda, stiffkit.load_robot("planar_2r")):
        text = spec_template(robot)
        assert "ESTIMATE" in text
        for j in robot.joint_names:
            assert f"[joints.{j}]" in text
        for link in robot.link_names:
            assert f"links.{link}]" in text
        again = robot.with_spec(stiffkit.StiffnessSpec.from_toml(text))
        assert set(again.spec.joints) == set(robot.joint_names)
        assert not np.any(np.isnan(again.joint_stiffness))


def test_wheel_ships_bundled_models():
    """A non-editable install carries urdf/ inside the package (stiffkit/urdf/...)."""
    try:
        dist = metadata.distribution("stiffkit")
    except metadata.PackageNotFoundError:  # pragma: no cover
        pytest.skip("stiffkit is not installed; run pip install .")
    direct = dist.read_text("direct_url.json") or ""
    if '"editable": true' in direct.replace(" ", "").replace(":true", ": true"):
        pytest.skip("editable install: urdf/ is read from the checkout")
    files = {str(f) for f in dist.files or ()}
    assert "stiffkit/urdf/planar_2r.urdf" in files
    assert "stiffkit/urdf/planar_2r.stiffness.toml" in files
    installed = Path(dist.locate_file("stiffkit/urdf/planar_2r.urdf"))
    assert installed.is_file()


# ------------------------------------------------------------------------------ bad input
def test_path_does_not_exist():
    with pytest.raises(stiffkit.RobotSourceError, match="not found: 'no/such/arm.urdf'"):
        stiffkit.load_robot("no/such/arm.urdf")


def test_unknown_name_gives_closest_matches():
    """Issue 15 item 11: an unknown name gives the closest names, not all ~75 of them."""
    with pytest.raises(stiffkit.RobotSourceError, match="closest names: ur5") as err:
        stiffkit.load_robot("ur_5")
    assert "panda" not in str(err.value) and "talos" not in str(err.value)
    with pytest.raises(stiffkit.RobotSourceError, match="bundled models: .*planar_2r") as err:
        stiffkit.load_robot("not_a_robot")
    assert "talos" not in str(err.value)


def test_not_xml(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("this is not xml")
    with pytest.raises(stiffkit.UrdfError, match="not well-formed XML"):
        stiffkit.load_robot(p)
    with pytest.raises(stiffkit.UrdfError, match="not well-formed XML"):
        stiffkit.load_robot("<robot name='x'><link name='a'></robot>")


def test_binary_file(tmp_path):
    p = tmp_path / "bin.urdf"
    p.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(stiffkit.UrdfError, match="not a text"):
        stiffkit.load_robot(p)


def test_xml_not_urdf():
    with pytest.raises(stiffkit.UrdfError, match="root element is <sdf>"):
        stiffkit.load_robot("<sdf version='1.6'><model name='m'/></sdf>")


def test_link_loop_and_two_roots():
    loop = urdf().replace(
        "</robot>",
        """
  <joint name="back" type="fixed"><parent link="l2"/><child link="l1"/></joint>
</robot>""",
    )
    with pytest.raises(stiffkit.UrdfError, match="link 'l1' has two parent joints"):
        stiffkit.load_robot(loop)
    two_roots = urdf().replace("</robot>", '<link name="orphan"/></robot>')
    with pytest.raises(stiffkit.UrdfError, match="2 root links \\(base, orphan\\)"):
        stiffkit.load_robot(two_roots)
    dangling = urdf().replace('<child link="l2"/>', '<child link="nowhere"/>')
    with pytest.raises(stiffkit.UrdfError, match="child link 'nowhere'"):
        stiffkit.load_robot(dangling)


def test_billion_laughs_fails_fast():
    """Entity expansion is refused before any parser expands it."""
    lol = ['<!ENTITY lol0 "lol">'] + [
        f'<!ENTITY lol{i} "' + f"&lol{i - 1};" * 10 + '">' for i in range(1, 10)
    ]
    text = (
        '<?xml version="1.0"?><!DOCTYPE robot [' + "".join(lol) + "]>"
        '<robot name="&lol9;"><link name="a"/></robot>'
    )
    t0 = time.perf_counter()
    with pytest.raises(stiffkit.UrdfError, match="entity"):
        stiffkit.load_robot(text)
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(
    "toml, match",
    [
        ("[joints.j1]\nstiffness = -5.0", "joints.j1.stiffness: -5.0 is not a positive number"),
        ("[joints.j1]\nstiffness = 0", "joints.j1.stiffness: 0.0 is not a positive number"),
        ("[joints.j1]\nstiffness = nan", "is not a positive number or inf"),
        ('[joints.j1]\nstiffness = "stiff"', "'stiff' is not a positive number, inf or \"free\""),
        ("[joints.j1]\nstiffness = true", "True is not a positive number"),
        ("[joints.j1]\ntilt = 5.0", "missing 'stiffness'"),
        ("[joints.j1]\nstiffness = 1.0\nstifness = 2.0", "unknown key\\(s\\) \\['stifness'\\]"),
        ("[links.l1]\nsection = { shape = 'hexagon', d = 1 }", "unknown shape 'hexagon'"),
        (
            "[links.l1]\nsection = { shape = 'tube', outer_diameter = 0.05, wall = 0.03 }",
            "inner diameter",
        ),
        ("[links.l1]\nsection = { shape = 'circle', diameter = -0.01 }", "positive finite"),
        ("[links.l1]\nmaterial = 'wood'", "unknown material 'wood'"),
        ("[materials.x]\nE = 1e9\nG = -1\ndensity = 1000", "materials.x.G"),
        ("[[closures]]\nframe_a = 'l1'\nframe_b = 'l2'\ntype = 'ball'", "unknown closure type"),
        ("[[closures]]\nframe_a = 'l1'\nframe_b = 'l2'\ntype = 'revolute'", "needs 'axis'"),
        ("[tips]\nframe = 'tool'", "unknown key\\(s\\) \\['tips'\\]"),
        ("joints = 3", "joints: expected tables"),
        ("[joints.j1\nstiffness = 1", "not valid TOML"),
    ],
)
def test_bad_spec_values(toml, match):
    with pytest.raises(stiffkit.SpecError, match=match):
        stiffkit.StiffnessSpec.from_toml(toml)


def test_spec_names_checked_against_robot():
    robot = stiffkit.load_robot(urdf())
    with pytest.raises(stiffkit.JointNotFound, match="joint 'elbow' does not exist.*j1, j2"):
        robot.with_spec(stiffkit.StiffnessSpec.from_toml("[joints.elbow]\nstiffness = 1.0"))
    with pytest.raises(stiffkit.SpecError, match="'tool_joint' is a fixed joint"):
        robot.with_spec(stiffkit.StiffnessSpec.from_toml("[joints.tool_joint]\nstiffness = 1.0"))
    with pytest.raises(stiffkit.LinkNotFound, match="link 'arm' does not exist.*base, l1, l2"):
        robot.with_spec(stiffkit.StiffnessSpec.from_toml("[links.arm]\nmaterial = 'steel'"))
    with pytest.raises(stiffkit.FrameNotFound, match="frame 'flange' does not exist.*tool"):
        robot.with_spec(stiffkit.StiffnessSpec.from_toml("[tip]\nframe = 'flange'"))
    with pytest.raises(stiffkit.SpecError, match="stiffness spec not found"):
        stiffkit.load_robot(urdf(), "missing.stiffness.toml")


def test_bad_numeric_input(planar):
    with pytest.raises(stiffkit.InputError, match="q has 3 values but robot 'planar_2r' needs 2"):
        stiffkit.cartesian_stiffness(planar, [0.0, 0.1, 0.2])
    with pytest.raises(stiffkit.InputError, match="non-finite"):
        stiffkit.cartesian_stiffness(planar, [np.nan, 0.1])
    with pytest.raises(stiffkit.InputError, match="non-finite"):
        stiffkit.cartesian_stiffness(planar, [np.inf, 0.1])
    with pytest.raises(stiffkit.InputError, match="wrench has 3 values"):
        stiffkit.deflection(planar, [0.0, 0.1], [1.0, 0.0, 0.0])
    with pytest.raises(stiffkit.InputError, match="wrench holds non-finite"):
        stiffkit.deflection(planar, [0.0, 0.1], [1.0, 0.0, np.nan, 0, 0, 0])
    with pytest.raises(stiffkit.FrameNotFound, match="frame 'tool0' does not exist.*tip"):
        stiffkit.cartesian_stiffness(planar, [0.0, 0.1], frame="tool0")
    with pytest.raises(stiffkit.InputError, match="unknown method 'fem'.*joints"):
        stiffkit.cartesian_stiffness(planar, [0.0, 0.1], method="fem")
    with pytest.raises(stiffkit.InputError, match="reference frame 'WORLD'"):
        stiffkit.cartesian_stiffness(planar, [0.0, 0.1], reference_frame="WORLD")


def test_outside_limits_warns(planar):
    with pytest.warns(stiffkit.JointLimitWarning, match="joint 'joint1' at 4 rad is outside"):
        r = stiffkit.cartesian_stiffness(planar, [4.0, 0.1])
    assert r.rank == 2


def test_spec_missing_or_incomplete(panda):
    bare = stiffkit.load_robot("panda")
    q = 0.5 * (bare.model.lowerPositionLimit + bare.model.upperPositionLimit)
    with pytest.raises(stiffkit.SpecMissing, match="has no stiffness spec.*stiffkit spec panda"):
        stiffkit.cartesian_stiffness(bare, q)
    partial = bare.with_spec(stiffkit.StiffnessSpec.from_toml("[joints.panda_joint1]\nstiffness=1"))
    with pytest.raises(stiffkit.SpecMissing, match="no stiffness for joint\\(s\\) panda_joint2"):
        stiffkit.cartesian_stiffness(partial, q)


def test_unaligned_joint_axis():
    """A joint axis not along x, y or z (Pinocchio's unaligned revolute): the axis is read back
    and the compliance equals J diag(1/k) Jᵀ from pin.computeFrameJacobian."""
    text = urdf().replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0.6 0.8"/>', 1)
    robot = stiffkit.load_robot(
        text, stiffkit.StiffnessSpec.from_toml(SPEC.replace('"inf"', "700.0"))
    )
    np.testing.assert_allclose(robot.joints[0].axis, [0, 0.6, 0.8], rtol=1e-12)
    q = np.array([0.4, -0.3])
    r = stiffkit.cartesian_stiffness(robot, q)
    J = pin.computeFrameJacobian(
        robot.model, robot.model.createData(), q, robot.frame_id("tool"), pin.LOCAL_WORLD_ALIGNED
    )
    np.testing.assert_allclose(
        r.compliance, J @ np.diag([1 / 2000.0, 1 / 700.0]) @ J.T, rtol=1e-12, atol=1e-20
    )
