"""Bad input to the modal analysis: a one-line stiffkit error naming what is wrong and what to
give; never a NaN frequency or an imaginary one passed off as real."""

import numpy as np
import pytest
from modal_robots import cantilever, pendulum

import stiffkit
from stiffkit.errors import (
    InputError,
    MissingInertia,
    NotImplementedMethod,
    SpecError,
    SpecMissing,
    StiffkitError,
)
from stiffkit.modal import modal

UR5_Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def _one_line(exc) -> str:
    text = str(exc.value)
    assert "\n" not in text and isinstance(exc.value, StiffkitError)
    return text


@pytest.mark.parametrize("method", ["joints", "vjm", "msa"])
def test_massless_chain_end(method):
    """A joint whose links carry no mass: MissingInertia names the joint and its links."""
    robot = pendulum(2.0e4, 0.0, 0.4, 0.0)
    with pytest.raises(MissingInertia, match=r"joint 'j' moves no inertia.*arm, tool") as e:
        modal(robot, [0.0], method=method)
    assert "payload" in _one_line(e)
    # a payload, or a rotor behind the joint, gives it inertia
    assert modal(robot, [0.0], method=method, payload=2.0).first_frequency > 0
    rotor = pendulum(2.0e4, 0.0, 0.4, 0.0, rotor=1e-4, gear=100.0)
    np.testing.assert_allclose(modal(rotor, [0.0], method=method).angular_frequencies**2,
                               [2.0e4 / 1.0], rtol=1e-12)


def test_singular_mass_matrix_at_a_pose():
    """A point mass on the axis of the last joint (no rotational inertia): M(q) is singular;
    method joints says so (the other methods condense the direction as massless)."""
    text = """<robot name="axis">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="a"><inertial><origin xyz="0.3 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="b"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>"""
    spec = stiffkit.StiffnessSpec(joints={"j1": stiffkit.JointSpec("j1", 1e4),
                                          "j2": stiffkit.JointSpec("j2", 1e3)}, tip="b")
    robot = stiffkit.load_robot(text, spec)
    with pytest.raises(MissingInertia, match=r"singular at this configuration.*j2") as e:
        modal(robot, [0.1, 0.2])
    _one_line(e)
    r = modal(robot, [0.1, 0.2], method="vjm")
    assert r.n_modes == 1 and r.n_massless == 1 and np.all(np.isfinite(r.frequencies))


@pytest.mark.parametrize("kw,match", [
    ({"method": "fem"}, "unknown method 'fem'; modal analysis supports joints, vjm, msa"),
    ({"mass": "cad"}, "mass must be one of urdf, beams"),
    ({"beam_mass": "diagonal"}, "beam_mass must be one of consistent, lumped"),
    ({"beam_elements": 0}, "beam_elements must be a positive integer"),
    ({"beam_elements": True}, "beam_elements must be a positive integer"),
    ({"payload": -1.0}, "payload must be a non-negative mass in kg"),
    ({"payload": float("nan")}, "payload must be a non-negative mass in kg"),
    ({"payload": "heavy"}, "payload must be a mass in kg"),
    ({"gravity": "lumped"}, "gravity must be True or False"),
    ({"armature": 1}, "armature must be True or False"),
    ({"reference_frame": "WORLD"}, "reference frame 'WORLD' is not supported"),
    ({"frame": "flange"}, "frame 'flange' does not exist"),
])
def test_bad_options(ur5, kw, match):
    with pytest.raises(StiffkitError, match=match) as e:
        modal(ur5, UR5_Q, **kw)
    _one_line(e)


def test_bad_configuration(ur5):
    with pytest.raises(InputError, match="q has 3 values"):
        modal(ur5, [0.0, 1.0, 2.0])
    with pytest.raises(InputError, match="non-finite"):
        modal(ur5, [0, np.nan, 0, 0, 0, 0])


def test_method_limits(ur5):
    """msa has no gravity stiffness; beams need a section; the joints method needs an elastic
    joint."""
    with pytest.raises(NotImplementedMethod, match="gravity=True.*'joints' and 'vjm'"):
        modal(ur5, UR5_Q, method="msa", gravity=True)
    fanuc = stiffkit.load_robot("fanuc_r2000ic")
    with pytest.raises(SpecMissing, match="mass='beams'.*no link with a section"):
        modal(fanuc, np.zeros(6), mass="beams")
    with pytest.raises(InputError, match="every joint of 'one' is rigid"):
        modal(cantilever(0.3), [0.0])
    bare = stiffkit.load_robot("ur5", spec=None).with_spec(None)
    with pytest.raises(SpecMissing, match="no stiffness spec"):
        modal(bare, UR5_Q)


def test_spec_errors():
    """Rotor inertia and gear ratio are positive numbers; a gear ratio needs a rotor; a material
    without density cannot be given (so a beam always has its mass)."""
    with pytest.raises(SpecError, match=r"joints.j.rotor_inertia: -1.0 is not a positive"):
        stiffkit.JointSpec("j", 1e4, rotor_inertia=-1.0)
    with pytest.raises(SpecError, match="gear_ratio: a gear ratio reflects a rotor inertia"):
        stiffkit.JointSpec("j", 1e4, gear_ratio=50.0)
    assert stiffkit.JointSpec("j", 1e4, rotor_inertia=2e-4, gear_ratio=50.0).armature == \
        pytest.approx(0.5)
    with pytest.raises(SpecError, match=r"materials.light: missing \['density'\]"):
        stiffkit.StiffnessSpec.from_toml("[materials.light]\nE = 7e10\nG = 2.6e10\n")
    text = "[joints.j]\nstiffness = 1e4\nrotor_inertia = 1e-4\ngear_ratio = 80\n"
    js = stiffkit.StiffnessSpec.from_toml(text).joints["j"]
    assert js.to_dict() == {"stiffness": 1e4, "rotor_inertia": 1e-4, "gear_ratio": 80.0}


def test_no_nan_or_imaginary_frequency(ur5, rng):
    """Random poses, every method: finite, positive, ascending frequencies."""
    for q in rng.uniform(-3, 3, (5, 6)):
        for method in ("joints", "vjm"):
            f = modal(ur5, q, method=method, gravity=True).frequencies
            assert np.all(np.isfinite(f)) and np.all(f > 0) and np.all(np.diff(f) >= 0)
