"""Issue 14, "how it is shown to work": every example-robot-data model offered by name, and the
arms and legged robots of pybullet_data, load; where they have movable joints, the joints
method equals a hand assembly at random poses, mimic and continuous joints included.

The hand assembly is independent of stiffkit's model building: Pinocchio's own
``buildModelFromXML(text, mimic=False)`` (every joint independent, floating roots kept), the
``<mimic>`` tags read here from the XML (``q_f = m q_l + o``, chains resolved), and
``C = (J G) diag(1/k) (J G)ᵀ`` with ``J`` from ``pin.computeFrameJacobian`` and ``G`` the map
from stiffkit's coordinates to the free model's velocities (1 for a joint itself, ``m`` for its
followers, 0 for the floating roots stiffkit locks).
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffkit


def _mimic_tags(xml: str) -> dict[str, tuple[str, float, float]]:
    root = ET.fromstring(xml)
    out = {}
    for joint in root.iter("joint"):
        m = joint.find("mimic")
        if m is not None:
            out[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                      float(m.get("offset", 0.0)))
    return out


def _leader_chain(name: str, tags) -> tuple[str, float, float]:
    """(root leader, scaling, offset) of a follower: q_f = s q_root + o."""
    s, o = 1.0, 0.0
    while name in tags:
        nxt, m, off = tags[name]
        s, o = s * m, s * off + o
        name = nxt
    return name, s, o


def _random_q(robot, rng) -> np.ndarray:
    q = np.zeros(robot.nq)
    for j in robot.joints:
        lo, hi = (j.lower, j.upper) if math.isfinite(j.lower) else (-math.pi, math.pi)
        t = rng.uniform(lo, hi)
        if j.kind == "continuous":
            q[j.idx_q:j.idx_q + 2] = math.cos(t), math.sin(t)
        else:
            q[j.idx_q] = t
    return q


def hand_compliance(robot, free, data, tags, q, frame: str, c: np.ndarray) -> np.ndarray:
    """C at ``frame`` (LOCAL_WORLD_ALIGNED) from the free model (module docstring)."""
    qf = pin.neutral(free)
    G = np.zeros((free.nv, robot.nv))
    value = {}
    for j in robot.joints:
        fj = free.joints[free.getJointId(j.name)]
        if j.kind == "continuous":
            assert fj.nq == 2
            qf[fj.idx_q:fj.idx_q + 2] = q[j.idx_q:j.idx_q + 2]
            value[j.name] = math.atan2(q[j.idx_q + 1], q[j.idx_q])
        else:
            qf[fj.idx_q] = q[j.idx_q]
            value[j.name] = q[j.idx_q]
        G[fj.idx_v, j.idx_v] = 1.0
    for follower in robot.mimic_joints:
        leader, s, o = _leader_chain(follower, tags)
        fj = free.joints[free.getJointId(follower)]
        qf[fj.idx_q] = s * value[leader] + o
        G[fj.idx_v, robot.joint(leader).idx_v] = s
    f = robot.model.frames[robot.frame_id(frame)]
    J = pin.computeFrameJacobian(free, data, qf, free.getFrameId(f.name, f.type),
                                 pin.LOCAL_WORLD_ALIGNED) @ G
    return J @ np.diag(c) @ J.T


def check_model(robot, rng, poses: int = 2) -> None:
    """The checks every model gets (module docstring)."""
    if robot.nv == 0:
        with pytest.raises(stiffkit.NoMovableJoints, match="no movable joints"):
            stiffkit.cartesian_stiffness(robot, [])
        return
    xml = robot.source.xml
    free = pin.buildModelFromXML(xml, mimic=False)
    tags = _mimic_tags(xml)
    # every movable follower either follows its leader or was loaded independently because its
    # leader is missing or downstream of it (stiffkit warns then)
    for follower, (leader, _m, _o) in tags.items():
        if not free.existJointName(follower) or free.joints[free.getJointId(follower)].nv != 1:
            continue
        if follower in robot.joint_names:
            missing = not free.existJointName(leader)
            downstream = not missing and free.getJointId(follower) in free.supports[
                free.getJointId(leader)].tolist()
            assert missing or downstream, (robot.name, follower)
        else:
            assert robot.mimic_joints.get(follower) == _leader_chain(follower, tags)[0]
    ks = 10.0 ** rng.uniform(3.0, 6.0, robot.nv)
    spec = stiffkit.StiffnessSpec(joints={j.name: stiffkit.JointSpec(j.name, float(ks[j.idx_v]))
                                          for j in robot.joints})
    robot = robot.with_spec(spec)
    tip = robot.model.frames[robot.frame_id(robot.tip_frame)]
    assert tip.parentJoint != 0, f"{robot.name}: default frame {robot.tip_frame!r} fixed to base"
    frames = list(dict.fromkeys([robot.tip_frame, robot.end_frames[0],
                                 robot.end_frames[rng.integers(len(robot.end_frames))]]))
    data = free.createData()
    for _ in range(poses if robot.nv <= 60 else 1):  # Data costs ~64 nv³ bytes
        q = _random_q(robot, rng)
        for frame in frames:
            r = stiffkit.cartesian_stiffness(robot, q, frame=frame)
            C = hand_compliance(robot, free, data, tags, q, frame, 1.0 / ks)
            scale = np.abs(C).max()
            assert scale > 0.0, f"{robot.name}: zero compliance at {frame!r}"
            np.testing.assert_allclose(r.compliance, C, rtol=1e-10, atol=1e-12 * scale,
                                       err_msg=f"{robot.name} at {frame}")


def _load_quietly(source):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", stiffkit.ModelWarning)
        return stiffkit.load_robot(source)


def test_every_example_robot_data_model(rng):
    """All example-robot-data names load (romeo, talos_full and alex_psyonic_hands included,
    which stiffkit refused before: mimic leaders later in Pinocchio's order), and each agrees
    with the hand assembly; hector and iris (no movable joint) give a one-line error instead of
    a segmentation fault (issue 14 items 4, 7, 9, 11)."""
    names = stiffkit.example_robot_names()
    assert len(names) >= 60
    no_joints = []
    for name in names:
        robot = _load_quietly(name)
        if robot.nv == 0:
            no_joints.append(name)
        check_model(robot, rng)
    assert {"hector", "iris"} <= set(no_joints)


def test_mimic_leader_later_in_order_loads():
    """romeo and talos_full: every mimic joint follows its leader (the hand assembly in
    test_every_example_robot_data_model checks the numbers), although Pinocchio's own builder
    refuses both ("The parent joint of the mimic joint is not in the kinematic tree")."""
    for name, n_mimic in (("romeo", 22), ("talos_full", 12)):
        robot = stiffkit.load_robot(name)
        with pytest.raises(ValueError, match="mimic"):
            pin.buildModelFromXML(robot.source.xml, mimic=True)
        assert len(robot.mimic_joints) == n_mimic
    assert stiffkit.load_robot("romeo").mimic_joints["LFinger21"] == "LHand"


PYBULLET_MODELS = [
    "kuka_iiwa/model.urdf", "franka_panda/panda.urdf", "xarm/xarm6_robot.urdf",
    "xarm/xarm6_with_gripper.urdf", "laikago/laikago.urdf", "laikago/laikago_toes.urdf",
    "laikago/laikago_toes_zup.urdf", "quadruped/minitaur.urdf", "quadruped/minitaur_v1.urdf",
    "a1/a1.urdf", "aliengo/aliengo.urdf", "mini_cheetah/mini_cheetah.urdf",
    "quadruped/spirit40.urdf", "quadruped/vision60.urdf",
]


def test_pybullet_data_arms_and_legged_robots(rng):
    """kuka_iiwa, franka_panda, xarm, laikago (continuous joints about 0 0 -1, which failed with
    AttributeError before), minitaur (continuous joints), a1, aliengo, mini_cheetah, spirit40,
    vision60: load and agree with the hand assembly."""
    pybullet_data = pytest.importorskip(
        "pybullet_data", reason="pybullet not installed (pip install '.[test]' installs it)")
    root = Path(pybullet_data.getDataPath())
    kinds = set()
    for rel in PYBULLET_MODELS:
        robot = _load_quietly(root / rel)
        kinds |= {j.kind for j in robot.joints}
        check_model(robot, rng)
    assert "continuous" in kinds


def test_loaded_mode_on_reordered_mimic_model():
    """Loaded mode rebuilds the model with the mimic joints' own joint models; on romeo (tree
    rebuilt leaders first) it works, and a small dead load gives the linear vjm deflection
    (the small-load limit of the nonlinear equilibrium: second method)."""
    robot = _load_quietly("romeo")
    spec = stiffkit.StiffnessSpec(joints={j.name: stiffkit.JointSpec(j.name, 1e4)
                                          for j in robot.joints}, tip="r_gripper")
    robot = robot.with_spec(spec)
    q = 0.5 * (robot.model.lowerPositionLimit + robot.model.upperPositionLimit)
    w = [1e-3, 0, -2e-3, 0, 0, 0]
    loaded = stiffkit.deflection(robot, q, w, method="vjm", loaded=True)
    linear = stiffkit.deflection(robot, q, w, method="vjm")
    np.testing.assert_allclose(loaded.displacement, linear.displacement, rtol=1e-5,
                               atol=1e-6 * np.abs(linear.displacement).max())
