"""MuJoCo MJCF models (issue 14 item 13), on the models gymnasium ships.

Reference: Pinocchio's own ``buildModelFromMJCF`` model of the same file, untouched — its
multi-joint bodies stay composite joints, its free joints stay — with the columns of the free
joints dropped: ``C = J diag(1/k) Jᵀ`` from ``pin.computeFrameJacobian``, and the self-weight
torques ``−g(q)`` from ``pin.computeGeneralizedGravity``. The names stiffkit gives the joints
of a composite are those of the body's ``<joint>`` elements in document order (MuJoCo's
order), read here from the file.
"""

from __future__ import annotations

import math
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.template import spec_template

gymnasium = pytest.importorskip(
    "gymnasium", reason="gymnasium (MJCF assets) not installed: pip install '.[test]'")
ASSETS = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets"
MODELS = ["reacher.xml", "pusher.xml", "ant.xml", "humanoid.xml", "half_cheetah.xml",
          "hopper.xml", "inverted_double_pendulum.xml", "swimmer.xml"]
_FLOATING = ("FreeFlyer", "Spherical", "Planar")


def reference(path: Path):
    """Pinocchio's model of ``path``, the velocity columns stiffkit keeps, and the joint names
    in MuJoCo's order."""
    orig = pin.buildModelFromMJCF(str(path))
    root = ET.parse(path).getroot()
    cols, names = [], []
    for i in range(1, orig.njoints):
        jm = orig.joints[i]
        if any(t in jm.shortname() for t in _FLOATING):
            continue
        cols += range(jm.idx_v, jm.idx_v + jm.nv)
        if "Composite" in jm.shortname():
            body = next(f.name for f in orig.frames
                        if f.parentJoint == i and f.type == pin.FrameType.BODY)
            el = next(b for b in root.iter("body") if b.get("name") == body)
            names += [j.get("name") for j in el.findall("joint")]
        else:
            names.append(orig.names[i])
    return orig, np.array(cols), names


def _q(robot, rng):
    lo = np.where(np.isfinite([j.lower for j in robot.joints]), [j.lower for j in robot.joints],
                  -math.pi)
    hi = np.where(np.isfinite([j.upper for j in robot.joints]), [j.upper for j in robot.joints],
                  math.pi)
    return rng.uniform(lo, hi)


@pytest.mark.parametrize("name", MODELS)
def test_mjcf_joints_method_and_gravity_against_pinocchio(name, rng):
    """Joints method at random poses at every end frame, and lumped self-weight, against
    Pinocchio's untouched MJCF model (module docstring)."""
    path = ASSETS / name
    robot = stiffkit.load_robot(path)
    assert robot.source.format == "mjcf"
    orig, cols, names = reference(path)
    assert list(robot.joint_names) == names
    assert all(j.kind in ("revolute", "prismatic") for j in robot.joints)
    ks = 10.0 ** rng.uniform(3, 5, robot.nv)
    robot = robot.with_spec(stiffkit.StiffnessSpec(
        joints={j.name: stiffkit.JointSpec(j.name, float(ks[j.idx_v])) for j in robot.joints}))
    data = orig.createData()
    for _ in range(2):
        q = _q(robot, rng)
        qo = pin.neutral(orig)  # a free root (first) at its neutral pose, then the joints
        start = orig.joints[1].nq if "FreeFlyer" in orig.joints[1].shortname() else 0
        qo[start:start + robot.nq] = q
        for frame in dict.fromkeys([robot.tip_frame, *robot.end_frames]):
            f = robot.model.frames[robot.frame_id(frame)]
            J = pin.computeFrameJacobian(orig, data, qo, orig.getFrameId(f.name, f.type),
                                         pin.LOCAL_WORLD_ALIGNED)[:, cols]
            C = J @ np.diag(1.0 / ks) @ J.T
            r = stiffkit.cartesian_stiffness(robot, q, frame=frame)
            np.testing.assert_allclose(r.compliance, C, rtol=1e-10,
                                       atol=1e-12 * np.abs(C).max(), err_msg=f"{name} {frame}")
        d = stiffkit.deflection(robot, q, gravity="lumped")
        g = pin.computeGeneralizedGravity(orig, data, qo)[cols]
        np.testing.assert_allclose(d.joint_torque, -g, rtol=1e-9, atol=1e-9 * np.abs(g).max())


def test_mjcf_wherever_a_urdf_is(tmp_path, capsys):
    """An MJCF file, MJCF text and the sidecar spec found by the file's stem, as for a URDF; the
    `spec` template loads back; `info` says the format; drawing uses simple shapes only."""
    path = tmp_path / "arm.xml"
    shutil.copy(ASSETS / "reacher.xml", path)
    bare = stiffkit.load_robot(path)
    assert bare.spec is None and bare.source.sidecar == tmp_path / "arm.stiffness.toml"
    (tmp_path / "arm.stiffness.toml").write_text(spec_template(bare))
    robot = stiffkit.load_robot(path)
    assert robot.spec.source == str(tmp_path / "arm.stiffness.toml")
    assert set(robot.spec.joints) == {"joint0", "joint1"}
    text = stiffkit.load_robot(path.read_text())
    assert text.source.kind == "xml" and text.joint_names == robot.joint_names
    q = [0.3, -0.6]
    np.testing.assert_allclose(
        stiffkit.cartesian_stiffness(text.with_spec(robot.spec), q).compliance,
        stiffkit.cartesian_stiffness(robot, q).compliance, rtol=0, atol=0)
    for method in ("vjm", "msa"):
        assert stiffkit.cartesian_stiffness(robot, q, method=method).rank >= 2
    from stiffkit.cli import main

    assert main(["info", str(path)]) == 0
    assert "MJCF" in capsys.readouterr().out
    from stiffkit.viz.geometry import BEAM_PREFIX, visual_model

    geom = visual_model(robot)
    assert geom.ngeoms > 0
    assert all(o.name.startswith(BEAM_PREFIX) for o in geom.geometryObjects)


def test_bad_mjcf_one_line():
    """A zero joint axis or an inverted range in MJCF: one line naming the joint."""
    text = (ASSETS / "reacher.xml").read_text()
    with pytest.raises(stiffkit.UrdfError, match="joint 'joint1' axis '0 0 0' is zero"):
        stiffkit.load_robot(text.replace('axis="0 0 1" limited="true" name="joint1"',
                                         'axis="0 0 0" limited="true" name="joint1"'))
    with pytest.raises(stiffkit.UrdfError, match="joint 'joint1' range '3.0 -3.0'"):
        stiffkit.load_robot(text.replace('range="-3.0 3.0"', 'range="3.0 -3.0"'))
