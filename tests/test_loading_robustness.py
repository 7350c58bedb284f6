"""Models that loaded wrongly, crashed or did not load (issue 14 items 4, 5, 7–12) and the
loading/input rough edges of issue 15 (items 6, 7, 11, 12). Each test failed before its fix."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import time
import warnings

import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.core.beams import cantilever_compliance
from stiffkit.core.sections import Section
from stiffkit.template import spec_template

LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'


def arm(*, j1="revolute", axis1="0 1 0", limit1=LIMIT, origin2="0.4 0 0", inertial2="",
        extra="", attrs=""):
    """A two-joint arm with a tool frame 0.25 m beyond joint 2 (mass 2 kg on l2 by default)."""
    inertial2 = inertial2 or (
        '<inertial><origin xyz="0.1 0 0"/><mass value="2"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>')
    return f"""<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="{j1}"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="{axis1}"/>{limit1}</joint>
  <link name="l1"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{origin2}"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" {attrs}
    velocity="1"/></joint>
  <link name="l2">{inertial2}</link>
  <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.25 0 0"/></joint>
  <link name="tool"/>{extra}
</robot>"""


SPEC = stiffkit.StiffnessSpec(joints={"j1": stiffkit.JointSpec("j1", 2000.0),
                                      "j2": stiffkit.JointSpec("j2", 500.0)}, tip="tool")


def _hand(robot, q, frame, c):
    J = pin.computeFrameJacobian(robot.model, robot.model.createData(), np.asarray(q),
                                 robot.frame_id(frame), pin.LOCAL_WORLD_ALIGNED)
    return J @ np.diag(c) @ J.T


# ------------------------------------------------------------------ item 4: default frame
def test_default_frame_moves_and_base_frames_are_refused():
    """Issue 14 item 4: a1's last frame (imu_link) is on the base; the default is now the end of
    the longest movable chain, with the reason stated, and an explicit base frame is refused with
    the end frames named (before: an all-zero compliance, rank 0, no warning)."""
    a1 = stiffkit.load_robot("a1")
    assert a1.model.frames[a1.model.nframes - 1].name == "imu_link"
    assert a1.model.frames[a1.frame_id(a1.tip_frame)].parentJoint != 0
    assert a1.chain_length(a1.tip_frame) == 3
    assert "longest movable chain (3 joint(s))" in a1.tip_reason
    spec = stiffkit.StiffnessSpec(joints={n: stiffkit.JointSpec(n, 1e3) for n in a1.joint_names})
    a1 = a1.with_spec(spec)
    q = 0.5 * (a1.model.lowerPositionLimit + a1.model.upperPositionLimit)
    assert stiffkit.cartesian_stiffness(a1, q).rank == 3
    with pytest.raises(stiffkit.FrameNotMoved, match="'imu_link'.*fixed to the base.*_foot"):
        stiffkit.cartesian_stiffness(a1, q, frame="imu_link")
    with pytest.raises(stiffkit.FrameNotMoved, match="imu_link"):
        stiffkit.deflection(a1, q, [0, 0, 1, 0, 0, 0], frame="imu_link", method="vjm",
                            loaded=True)


def test_base_frame_on_a_pedestal_beam_is_answered():
    """A frame on the base still deflects when the spec gives the base a beam (a pedestal):
    vjm there equals the closed-form cantilever L³/3EI (Euler–Bernoulli), the joints method is
    refused (its answer would be zero)."""
    text = arm(extra='<joint name="top" type="fixed"><parent link="base"/><child link="top_l"/>'
                     '<origin xyz="0 0 0.5"/></joint><link name="top_l"/>')
    spec = stiffkit.StiffnessSpec.from_toml("""
[joints.j1]
stiffness = 1e3
[joints.j2]
stiffness = 1e3
[links.base]
material = "steel"
section = { shape = "circle", diameter = 0.05 }
points = [[0, 0, 0], [0, 0, 0.5]]
""")
    robot = stiffkit.load_robot(text, spec)
    r = stiffkit.cartesian_stiffness(robot, [0.0, 0.0], frame="top_l", method="vjm")
    sec = Section.from_dict({"shape": "circle", "diameter": 0.05})
    C = cantilever_compliance(0.5, 2.0e11, 7.7e10, sec.area, sec.Iy, sec.Iz, sec.J)
    np.testing.assert_allclose(r.compliance[0, 0], C[1, 1], rtol=1e-12)
    np.testing.assert_allclose(r.compliance[0, 0], 0.5**3 / (3 * 2e11 * sec.Iy), rtol=1e-12)
    with pytest.raises(stiffkit.FrameNotMoved):
        stiffkit.cartesian_stiffness(robot, [0.0, 0.0], frame="top_l")


def test_info_says_which_frame_and_why(capsys):
    from stiffkit.cli import main

    assert main(["info", "a1"]) == 0
    out = capsys.readouterr().out
    assert "tip frame: RR_foot (the end of the longest movable chain" in out
    assert "end frames (longest chain first" in out


# ------------------------------------------------------------------ item 5: invalid physics
def test_axis_zero_refused_and_inverted_limits_read_as_unlimited():
    """Issue 14 item 5: urdfdom and Pinocchio accept an axis 0 0 0 (a joint that cannot move:
    rank 1 from two springs): refused, naming the joint. lower > upper is what Bullet reads as
    "no limits" (pybullet_data's cube_no_rotation): a ModelWarning says so and the joint is
    unlimited (no limit warning at any q) instead of every q being "outside its limits"."""
    with pytest.raises(stiffkit.UrdfError, match="joint 'j1' axis xyz '0 0 0' is zero"):
        stiffkit.load_robot(arm(axis1="0 0 0"))
    with pytest.warns(stiffkit.ModelWarning, match="joint\\(s\\) j1 have a lower limit above "
                                                   "the upper one; read as no limits"):
        robot = stiffkit.load_robot(
            arm(limit1='<limit lower="1" upper="-1" effort="1" velocity="1"/>'), SPEC)
    j1 = robot.joint("j1")
    assert (j1.lower, j1.upper) == (-math.inf, math.inf)
    assert robot.with_spec(SPEC).joint("j1").upper == math.inf
    stiffkit.cartesian_stiffness(robot, [0.0, 0.0])  # JointLimitWarning is an error in tests


def test_bullet_spherical_joints_locked_with_a_warning():
    """pybullet_data's humanoid uses Bullet's ``spherical`` joint type, which is not URDF
    (urdfdom refuses it): the joints are locked at their neutral pose, with a warning, and the
    model equals the same URDF with those joints fixed (reference: Pinocchio on that text)."""
    text = arm(extra='<joint name="ball" type="spherical"><parent link="tool"/>'
                     '<child link="hand"/><origin xyz="0.1 0 0"/>' + LIMIT.replace(
                         ' velocity="1"', '') + '</joint><link name="hand"/>')
    with pytest.warns(stiffkit.ModelWarning, match="Bullet 'spherical' joint\\(s\\) ball "
                                                   "locked"):
        robot = stiffkit.load_robot(text, SPEC)
    assert "ball" in robot.locked_joints and robot.nv == 2
    fixed = pin.buildModelFromXML(arm(extra='<joint name="ball" type="fixed"><parent '
                                            'link="tool"/><child link="hand"/><origin '
                                            'xyz="0.1 0 0"/></joint><link name="hand"/>'))
    q = np.array([0.3, 0.2])
    J = pin.computeFrameJacobian(fixed, fixed.createData(), q, fixed.getFrameId("hand"),
                                 pin.LOCAL_WORLD_ALIGNED)
    r = stiffkit.cartesian_stiffness(robot, q, frame="hand")
    np.testing.assert_allclose(r.compliance, J @ np.diag([1 / 2000, 1 / 500]) @ J.T,
                               rtol=1e-12, atol=1e-20)


def _inertial(mass="2", xyz="0.1 0 0", ixx="0.01", ixy="0"):
    return (f'<inertial><origin xyz="{xyz}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="0.01" izz="0.01" ixy="{ixy}" ixz="0" iyz="0"/></inertial>')


@pytest.mark.parametrize("inertial, match, logged", [
    (_inertial(mass="-2"), "link 'l2' <inertial> mass -2 kg is negative", None),
    (_inertial(mass="abc"), "link 'l2' <inertial> mass value: 'abc' is not a number",
     "mass \\[abc\\] is not a float"),
    (_inertial(xyz="0 1"), "link 'l2' <inertial> origin xyz: '0 1' has 2 number",
     "Parser found 2 elements but 3 expected"),
    (_inertial(ixx="-1"), "link 'l2' <inertial> inertia ixx = -1 kg·m² is negative", None),
])
def test_bad_inertial_refused_where_inertia_is_used(inertial, match, logged):
    """Issue 14 items 5 and 12: a negative mass gave a gravity deflection of the wrong size with
    exit 0; mass="abc", a two-number xyz and a negative ixx gave ValueError / RuntimeError
    tracebacks (urdfdom only logs the first two, and drops the inertial). Now: a one-line
    UrdfError naming link and entry where inertia is used (gravity, loaded mode), urdfdom's log
    as a ModelWarning at load, and stiffness without gravity still works."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = stiffkit.load_robot(arm(inertial2=inertial), SPEC)
    notes = [str(w.message) for w in caught if w.category is stiffkit.ModelWarning]
    if logged is None:
        assert notes == []
    else:
        assert len(notes) == 1 and re.search(logged, notes[0]), notes
    assert stiffkit.cartesian_stiffness(robot, [0.1, 0.2]).rank == 2
    with pytest.raises(stiffkit.UrdfError, match=match):
        stiffkit.deflection(robot, [0.1, 0.2], gravity="lumped")
    with pytest.raises(stiffkit.UrdfError, match=match):
        stiffkit.deflection(robot, [0.1, 0.2], gravity="lumped", method="vjm", loaded=True)


def test_inertia_not_positive_semidefinite_warns_and_gravity_uses_mass_only():
    """An inertia with a positive diagonal that is not positive semi-definite (ixy = 0.05 with
    ixx = iyy = 0.01, as tiago's antennas): gravity does not use it, so the deflection equals the
    one with a valid inertia (same mass and centre of mass), with a ModelWarning naming the link.
    Reference: the lumped weight m g at the centre of mass gives joint torques
    −g(q) = pin.computeGeneralizedGravity on the same model."""
    bad = stiffkit.load_robot(arm(inertial2=_inertial(ixy="0.05")), SPEC)
    good = stiffkit.load_robot(arm(), SPEC)
    q = [0.3, -0.4]
    with pytest.warns(stiffkit.ModelWarning, match="link 'l2': rotational inertia is not "
                                                   "positive semi-definite"):
        d_bad = stiffkit.deflection(bad, q, gravity="lumped")
    d_good = stiffkit.deflection(good, q, gravity="lumped")
    np.testing.assert_allclose(d_bad.displacement, d_good.displacement, rtol=1e-14, atol=0)
    g = pin.computeGeneralizedGravity(good.model, good.model.createData(), np.array(q))
    np.testing.assert_allclose(d_good.joint_torque, -g, rtol=1e-12)


# ------------------------------------------------------------------ item 7: no movable joints
def test_no_movable_joints_one_line_error(tmp_path):
    """Issue 14 item 7: hector (no movable joint) ended in a segmentation fault for
    ``stiffkit stiffness hector --spec <template> --q=``; now exit 2 with one line."""
    hector = stiffkit.load_robot("hector")
    spec = tmp_path / "hector.stiffness.toml"
    spec.write_text(spec_template(hector))
    with pytest.raises(stiffkit.NoMovableJoints, match="'hector' has no movable joints"):
        stiffkit.cartesian_stiffness(hector.with_spec(spec), [])
    run = subprocess.run([sys.executable, "-m", "stiffkit", "stiffness", "hector", "--spec",
                          str(spec), "--q="], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    assert run.stderr.count("\n") == 1 and "no movable joints" in run.stderr


# ------------------------------------------------------------------ item 8: long chains
def chain(n_links: int, n_movable: int) -> str:
    """A chain of ``n_links`` links, 0.01 m apart, the first ``n_movable`` joints revolute."""
    out = ['<robot name="chain"><link name="l0"/>']
    for i in range(1, n_links + 1):
        kind = "revolute" if i <= n_movable else "fixed"
        out.append(f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/>'
                   f'<child link="l{i}"/><origin xyz="0 0 0.01"/><axis xyz="0 1 0"/>'
                   f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                   f'<link name="l{i}"><inertial><mass value="0.1"/><inertia ixx="1e-4" '
                   f'iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    out.append("</robot>")
    return "".join(out)


def test_5000_link_chain_loads(tmp_path):
    """Issue 14 item 8: a 5,000-link chain overflowed the stack of Pinocchio's recursive URDF
    builder (segmentation fault; the 8 MiB default stack holds about 3,800 levels). Built in a
    thread with a large stack it loads (run in a child process so that a crash cannot take the
    test session with it)."""
    path = tmp_path / "chain.urdf"
    path.write_text(chain(5000, 6))
    code = (f"import stiffkit; r = stiffkit.load_robot({str(path)!r}); "
            "print(r.nv, r.model.nframes, r.tip_frame)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-500:]
    assert run.stdout.split() == ["6", str(2 * 5001), "l5000"]


def test_beyond_the_limits_refused_before_pinocchio():
    """Beyond MAX_LINKS links or MAX_MOVABLE_JOINTS movable joints: one line, at once (before:
    a segmentation fault, or a MemoryError after minutes: Pinocchio's Data holds eight nv³
    tensors, 64·nv³ bytes: 1.7 GB at nv = 300)."""
    t0 = time.perf_counter()
    n = stiffkit.sources.MAX_LINKS  # links l0 ... l{n}: one too many
    with pytest.raises(stiffkit.ModelTooLarge, match=f"{n + 1} links, more than stiffkit accepts"):
        stiffkit.load_robot(chain(n, 6))
    with pytest.raises(stiffkit.ModelTooLarge, match="201 movable joint coordinates.*GiB"):
        stiffkit.load_robot(chain(300, stiffkit.sources.MAX_MOVABLE_JOINTS + 1))
    assert time.perf_counter() - t0 < 5.0


def test_long_chain_scales():
    """What is accepted scales: `spec` on 3,000 links took 103 s (per-link scans of every frame)
    and self-weight on 500 links 29 s (every load summed for every beam piece); linear now.
    The answer is checked too: the lumped weight of the 3,000 links on the 6 joint springs gives
    δq = −K⁻¹ g(q) with g from pin.computeGeneralizedGravity."""
    robot = stiffkit.load_robot(chain(3000, 6))
    t0 = time.perf_counter()
    text = spec_template(robot)
    assert time.perf_counter() - t0 < 5.0
    robot = robot.with_spec(stiffkit.StiffnessSpec.from_toml(text))
    q = np.full(6, 0.1)
    t0 = time.perf_counter()
    d = stiffkit.deflection(robot, q, gravity="lumped")
    assert time.perf_counter() - t0 < 20.0
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(d.joint_deflection, -g / robot.joint_stiffness, rtol=1e-10)


# ------------------------------------------------------------------ item 9: continuous axes
@pytest.mark.parametrize("axis", ["0 0 -1", "0.6 0 -0.8", "0 -1 0"])
def test_continuous_joint_any_axis(axis):
    """Issue 14 item 9: a continuous joint about an axis other than +x/+y/+z is Pinocchio's
    JointModelRevoluteUnboundedUnaligned, which has no ``axis`` attribute (AttributeError, as
    for pybullet_data's laikago). The axis is read from the motion subspace; the compliance
    equals J diag(1/k) Jᵀ from pin.computeFrameJacobian."""
    robot = stiffkit.load_robot(arm(j1="continuous", axis1=axis, limit1=""), SPEC)
    j1 = robot.joint("j1")
    assert j1.kind == "continuous" and robot.nq == 3
    a = np.array([float(v) for v in axis.split()])
    np.testing.assert_allclose(j1.axis, a / np.linalg.norm(a), rtol=1e-12, atol=1e-15)
    q = [math.cos(0.7), math.sin(0.7), -0.4]
    r = stiffkit.cartesian_stiffness(robot, q)
    np.testing.assert_allclose(r.compliance, _hand(robot, q, "tool", [1 / 2000, 1 / 500]),
                               rtol=1e-12, atol=1e-20)


# ------------------------------------------------------------------ item 10: namespaces
def test_namespaced_attributes_load_and_entities_stay_refused():
    """Issue 14 item 10: airo-models' UR5e carries ``drake:acceleration`` with no xmlns
    declaration; urdfdom and Pinocchio read it, stiffkit's XML pre-check raised
    ``ParseError: unbound prefix``. The entity guard still stops billion laughs and XXE."""
    text = arm(attrs='drake:acceleration="3.0"',
               extra='<drake:collision_filter_group name="g"><drake:member link="l1"/>'
                     '</drake:collision_filter_group>')
    robot = stiffkit.load_robot(text, SPEC)
    q = [0.2, 0.5]
    np.testing.assert_allclose(stiffkit.cartesian_stiffness(robot, q).compliance,
                               _hand(robot, q, "tool", [1 / 2000, 1 / 500]), rtol=1e-12,
                               atol=1e-20)
    xxe = ('<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
           '<robot name="&x;"><link name="a"/></robot>')
    with pytest.raises(stiffkit.UrdfError, match="entity declarations are not allowed"):
        stiffkit.load_robot(xxe)


# ------------------------------------------------------------------ item 11: mimic order
MIMIC = """<robot name="m"><link name="base"/>
<joint name="a_follow" type="revolute"><parent link="base"/><child link="fl"/>
  <origin xyz="0 0.2 0.1"/><axis xyz="1 0 0"/>""" + LIMIT + """
  <mimic joint="{leader}" multiplier="-0.5" offset="0.1"/></joint><link name="fl"/>
<joint name="b_lead" type="revolute"><parent link="base"/><child link="ll"/>
  <origin xyz="0.3 0 0.1"/><axis xyz="0 1 0"/>""" + LIMIT + """</joint><link name="ll"/>
<joint name="c_tip" type="revolute"><parent link="fl"/><child link="tl"/>
  <origin xyz="0 0.3 0"/><axis xyz="0 0 1"/>""" + LIMIT + """</joint><link name="tl"/>
</robot>"""


def test_mimic_leader_later_in_pinocchio_order():
    """Issue 14 item 11: Pinocchio orders siblings by name, so a_follow comes before its leader
    b_lead and ``buildModelFromXML(mimic=True)`` refuses the model. stiffkit visits the leader's
    branch first; the frame Jacobian equals the free model's J with column a_follow folded into
    b_lead's times −0.5 (q_f = −0.5 q_l + 0.1)."""
    text = MIMIC.format(leader="b_lead")
    with pytest.raises(ValueError, match="mimic"):
        pin.buildModelFromXML(text, mimic=True)
    robot = stiffkit.load_robot(text)
    assert robot.mimic_joints == {"a_follow": "b_lead"} and robot.joint_names == ("b_lead",
                                                                                   "c_tip")
    free = pin.buildModelFromXML(text, mimic=False)  # order: a_follow, c_tip, b_lead
    v = {n: free.joints[free.getJointId(n)].idx_v for n in ("a_follow", "b_lead", "c_tip")}
    ql, qt = 0.4, -0.3
    qf = np.zeros(3)
    qf[[v["a_follow"], v["b_lead"], v["c_tip"]]] = -0.5 * ql + 0.1, ql, qt
    for frame in ("tl", "ll", "fl"):
        J = pin.computeFrameJacobian(free, free.createData(), qf, free.getFrameId(frame),
                                     pin.LOCAL_WORLD_ALIGNED)
        J_eff = np.column_stack([J[:, v["b_lead"]] - 0.5 * J[:, v["a_follow"]],
                                 J[:, v["c_tip"]]])
        state = stiffkit.KinematicState(robot, [ql, qt])
        np.testing.assert_allclose(state.frame_jacobian(frame), J_eff, rtol=1e-12, atol=1e-15)


def test_mimic_leader_downstream_loads_independent_with_warning():
    """A follower whose leader hangs below it cannot follow (Pinocchio needs the leader first):
    loaded as an independent joint, with a ModelWarning naming it and why."""
    with pytest.warns(stiffkit.ModelWarning, match="a_follow \\(its leader 'c_tip' is "
                                                   "downstream of it\\)"):
        robot = stiffkit.load_robot(MIMIC.format(leader="c_tip"))
    assert robot.mimic_joints == {} and robot.nv == 3
    with pytest.warns(stiffkit.ModelWarning, match="its leader 'nowhere' is not a joint"):
        stiffkit.load_robot(MIMIC.format(leader="nowhere"))


# ------------------------------------------------------------------ item 12: extreme values
@pytest.mark.parametrize("toml, match", [
    ("[joints.j1]\nstiffness = 5e-324", "joints.j1.stiffness: 4.94066e-324 is outside the range"),
    ("[joints.j1]\nstiffness = 1.0\ntilt = 1e308", "joints.j1.tilt: 1e\\+308 is outside"),
    ("[links.l1]\nmaterial = []", "links.l1.material: expected a material name"),
    ("[[closures]]\nframe_a = 'l1'\nframe_b = 'l1'\ntype = 'weld'", "the same frame"),
])
def test_extreme_spec_values_refused(toml, match):
    """Issue 14 item 12 and issue 15 item 6: a 5e-324 spring (1/k overflows) and a 1e308 tilt
    gave LinAlgError tracebacks, ``material = []`` a TypeError, a closure of a frame with itself
    passed validation and failed later. One line naming the entry."""
    with pytest.raises(stiffkit.SpecError, match=match):
        stiffkit.StiffnessSpec.from_toml(toml)


def test_extreme_values_at_the_range_ends_compute():
    """The ends of STIFFNESS_RANGE still give finite numbers in every method (loaded mode with
    a 1e30 bearing tilt included): a result or a one-line stiffkit error, never a traceback."""
    lo, hi = stiffkit.spec.STIFFNESS_RANGE
    spec = stiffkit.StiffnessSpec(joints={"j1": stiffkit.JointSpec("j1", lo, tilt=hi),
                                          "j2": stiffkit.JointSpec("j2", hi)}, tip="tool")
    robot = stiffkit.load_robot(arm(), spec)
    q = [0.3, -0.2]
    for method in ("joints", "vjm", "msa"):
        try:
            r = stiffkit.cartesian_stiffness(robot, q, method=method)
            assert np.all(np.isfinite(r.compliance))
        except stiffkit.StiffkitError as exc:  # msa: a 1e-30 spring beside 1e30 is a mechanism
            assert method == "msa" and "\n" not in str(exc)
    np.testing.assert_allclose(stiffkit.cartesian_stiffness(robot, q).compliance,
                               _hand(robot, q, "tool", [1 / lo, 1 / hi]), rtol=1e-12)
    try:
        d = stiffkit.deflection(robot, q, [1e-33, 0, 0, 0, 0, 0], method="vjm", loaded=True)
        assert np.all(np.isfinite(d.displacement))
    except stiffkit.StiffkitError as exc:
        assert "\n" not in str(exc)


def test_origin_beyond_range_refused():
    """A joint origin of 1e308 m loaded and overflowed later (LinAlgError); refused at load."""
    with pytest.raises(stiffkit.UrdfError, match="joint 'j2' origin xyz '1e308 0 0' is more than"):
        stiffkit.load_robot(arm(origin2="1e308 0 0"))


# ------------------------------------------------------------------ issue 15: inputs
def test_hostile_inputs_one_line(tmp_path):
    """Issue 15 item 6: a 5,000-character name (OSError: File name too long), q = [10**400, 0]
    (OverflowError), package_dirs=3 and load_spec(5) (TypeError), a y_axis message printing
    np.float64(1.0)."""
    with pytest.raises(stiffkit.RobotSourceError, match="unknown robot 'xxxx.*5000 characters"):
        stiffkit.load_robot("x" * 5000)
    planar = stiffkit.load_robot("planar_2r")
    with pytest.raises(stiffkit.InputError, match="beyond the float range"):
        stiffkit.cartesian_stiffness(planar, [10**400, 0])
    with pytest.raises(stiffkit.InputError, match="wrench must be 6 finite numbers"):
        stiffkit.deflection(planar, [0, 0.1], [10**400, 0, 0, 0, 0, 0])
    with pytest.raises(stiffkit.RobotSourceError, match="package_dirs must be a list.*int"):
        stiffkit.load_robot("planar_2r", package_dirs=3)
    with pytest.raises(stiffkit.RobotSourceError, match="package_dirs must be a list.*'int'|a int"):
        stiffkit.load_robot("planar_2r", package_dirs=["/tmp", 3])
    with pytest.raises(stiffkit.SpecError, match="path must be a str or path-like, got int"):
        stiffkit.load_spec(5)
    with pytest.raises(stiffkit.SpecError, match="spec not found"):
        stiffkit.load_spec("y" * 5000)
    spec = stiffkit.StiffnessSpec.from_toml("""
[joints.joint1]
stiffness = 1e3
[joints.joint2]
stiffness = 1e3
[links.link1]
section = { shape = "rectangle", width = 0.01, height = 0.02 }
y_axis = [1, 0, 0]
""")
    robot = planar.with_spec(spec)
    with pytest.raises(stiffkit.InputError, match=r"y_axis \[1\.0, 0\.0, 0\.0\] is parallel") as e:
        stiffkit.cartesian_stiffness(robot, [0.0, 0.0], method="vjm")
    assert "np.float64" not in str(e.value)


@pytest.mark.parametrize("kind, axis, limit, match", [
    ("prismatik", "0 1 0", LIMIT, "joint 'j1' has type 'prismatik' \\(did you mean 'prismatic'"),
    ("revolute", "0 1", LIMIT, "joint 'j1' axis xyz: '0 1' has 2 number\\(s\\), expected 3"),
    ("prismatic", "0 1 0", "", "joint 'j1' is prismatic without <limit"),
    ("revolute", "0 1 0", '<limit lower="-1" upper="1" velocity="1"/>',
     "could not read this URDF: joint \\[j1\\]: limit has no effort"),
])
def test_urdf_semantic_errors_name_the_cause(kind, axis, limit, match, capfd):
    """Issue 15 item 7: urdfdom printed its C++ lines (with source paths) and Pinocchio said
    only "The XML stream does not contain a valid URDF model". Now the cause is in the one line
    (pre-checked, or urdfdom's own message captured at the file-descriptor level: the last
    case) and nothing reaches the terminal."""
    with pytest.raises(stiffkit.UrdfError, match=match) as err:
        stiffkit.load_robot(arm(j1=kind, axis1=axis, limit1=limit))
    assert "\n" not in str(err.value)
    captured = capfd.readouterr()
    assert "urdf_parser" not in captured.err + captured.out


def test_toml_as_robot_and_closest_names():
    """Issue 15 item 11: a TOML file given as ROBOT says to pass it with --spec."""
    with pytest.raises(stiffkit.RobotSourceError, match="stiffness spec \\(TOML\\).*--spec"):
        stiffkit.load_robot("urdf/planar_2r.stiffness.toml")


def test_no_spec_message_names_the_sidecar_the_lookup_finds(tmp_path):
    """Issue 15 item 12: the "no spec" error suggested ``<robot name>.stiffness.toml``
    (rpr_arm) while the sidecar lookup reads ``<URDF stem>.stiffness.toml`` (rpr). Following the
    message now gives a spec that load_robot finds."""
    path = tmp_path / "rpr.urdf"
    path.write_text(arm().replace('name="arm"', 'name="rpr_arm"'))
    robot = stiffkit.load_robot(path)
    with pytest.raises(stiffkit.SpecMissing) as err:
        stiffkit.cartesian_stiffness(robot, [0.0, 0.0])
    message = str(err.value)
    side = tmp_path / "rpr.stiffness.toml"
    assert f"-o {side}" in message and "rpr_arm.stiffness.toml" not in message
    side.write_text(spec_template(robot))
    assert stiffkit.load_robot(path).spec.source == str(side)
