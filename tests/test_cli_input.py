"""Command-line input read as a user means it: negative numbers, strict number lists, joint
units, output paths, one overwrite flag, optional packages checked before any work."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import pytest

import stiffkit
from stiffkit._cli_args import number_list
from stiffkit.cli import _parser, main
from stiffkit.errors import InputError


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


# ------------------------------------------------------------------ negative numbers (item 8)
def _value_options():
    for name, parser in _subcommands().items():
        for action in parser._actions:
            if action.option_strings and action.nargs is None and action.choices is None:
                yield name, action


@pytest.mark.parametrize("value", ["-10,-70,90", "-1e-3", "-.5", "-inf"])
def test_every_value_option_takes_a_leading_minus(capsys, value):
    """Every option of every subcommand that takes a value (those other modules register too)
    reads a word starting with a minus as its value: argparse's own rule knows only single
    negative numbers and answers "expected one argument" for "-10,-70,90"."""
    seen = 0
    for name, action in _value_options():
        try:  # may fail for a missing positional or a bad value, not for the minus
            _parser().parse_args([name, action.option_strings[-1], value])
        except SystemExit:
            pass
        err = capsys.readouterr().err
        assert "expected one argument" not in err, (name, action.option_strings, err)
        seen += 1
    assert seen > 30  # stiffness, view, map, identify, plan-experiment, slider-crank, ...


def test_issue_command_with_negative_lists(capsys):
    """`stiffness ur5 --q-deg -10,-70,... --wrench -100,0,...`, no `=` needed; the deflection is
    the Python API's at the same radians."""
    code, out, err = run(capsys, "stiffness", "ur5", "--q-deg", "-10,-70,90,-110,-90,0",
                         "--wrench", "-100,0,0,0,0,0", "--json")
    assert code == 0, err
    d = json.loads(out)
    ref = stiffkit.deflection(stiffkit.load_robot("ur5"), np.radians([-10, -70, 90, -110, -90, 0]),
                              [-100, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(d["deflection"], ref.displacement, rtol=1e-12, atol=1e-18)


# ------------------------------------------------------------------ strict numbers (item 6)
@pytest.mark.parametrize("text, match", [
    ("1_0,0.5", r"'1_0' is not a decimal number; '_' digit separators are not accepted"),
    ("0x10,0", r"'0x10' is not a decimal number"),
    ("0,nan", r"'nan' is non-finite"),
    ("-inf,0", r"'-inf' is non-finite"),
    ("1e400,0", r"'1e400' is out of range"),
    ("0,,1", r"entry 2 is empty"),
])
def test_number_lists_are_read_strictly(text, match):
    """Python's float reads '1_0' as 10 and '1e400' as inf; a number list refuses both."""
    with pytest.raises(InputError, match=match):
        number_list(text, "--q")


def test_number_lists_accept_decimal_forms():
    assert number_list(" 1, -2.5 ,+.5, 3e-2, 4.", "--q") == [1.0, -2.5, 0.5, 0.03, 4.0]
    assert number_list(" ", "--q") == []  # a robot without movable joints


def test_underscores_refused_on_the_command_line(capsys, tmp_path):
    code, _, err = run(capsys, "stiffness", "planar_2r", "--q", "1_0,0.5")
    assert code == 2 and err.count("\n") == 1 and "'_' digit separators" in err
    with pytest.raises(SystemExit) as info:  # a type=float option, through the parser
        main(["slider-crank", "--rpm", "1_0"])
    assert info.value.code == 2 and "'_' digit separators" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # a type=int option
        main(["plan-experiment", "ur5", "--candidates", "2_00"])
    assert "expected an integer" in capsys.readouterr().err
    code, _, err = run(capsys, "map", "planar_2r", "--grid", "1_0,3", "--out",
                       str(tmp_path / "m.nc"))  # a count list: int('1_0') is 10 in Python
    assert code == 2 and err.count("\n") == 1 and "'1_0' is not a plain integer" in err
    assert not (tmp_path / "m.nc").exists()


def test_dev_null_is_named_for_what_it_is(capsys, tmp_path):
    """/dev/null given as the robot is a character device, not "a directory"; as an output it
    holds no file to lose, so it needs no --overwrite; a folder as an output is refused."""
    code, _, err = run(capsys, "info", "/dev/null")
    assert code == 2 and "'/dev/null' is a character device, not a regular file" in err
    code, _, err = run(capsys, "info", str(tmp_path))
    assert code == 2 and "is a directory, not a regular file" in err
    code, _, err = run(capsys, "spec", "planar_2r", "-o", "/dev/null")
    assert code == 0 and "wrote /dev/null" in err
    code, _, err = run(capsys, "spec", "planar_2r", "-o", str(tmp_path))
    assert code == 2 and "is a directory; give a file name" in err
    code, _, err = run(capsys, "spec", "planar_2r", "-o", str(tmp_path / "no" / "x.toml"))
    assert code == 2 and "does not exist" in err


# ------------------------------------------------------------------ joint units (items 9, 10)
RPRC = """<robot name="rprc">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="wheel" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/></joint>
  <joint name="flange" type="fixed"><parent link="d"/><child link="tool"/>
    <origin xyz="0.1 0 0.05"/></joint>
</robot>
"""
RPRC_SPEC = """[joints.shoulder]
stiffness = 1e4
[joints.slide]
stiffness = 1e6
[joints.elbow]
stiffness = 5e3
[joints.wheel]
stiffness = 2e3
[tip]
frame = "tool"
"""


@pytest.fixture
def rprc(tmp_path):
    urdf = tmp_path / "rprc.urdf"
    urdf.write_text(RPRC)
    (tmp_path / "rprc.stiffness.toml").write_text(RPRC_SPEC)
    return urdf


def test_q_deg_leaves_prismatic_joints_in_metres(capsys, rprc):
    """--q-deg converts revolute and continuous joints only: the slide stays 0.1 m (not 0.1° =
    0.00175 m); printed per joint in its unit, the continuous joint as an angle (not a cos/sin
    pair in degrees). Reference: Pinocchio's configuration of those coordinates."""
    code, out, _ = run(capsys, "stiffness", rprc, "--q-deg", "30,0.1,-45,90", "--json")
    assert code == 0
    robot = stiffkit.load_robot(rprc)
    expected = [np.radians(30), 0.1, np.radians(-45), 0.0, 1.0]  # wheel: (cos 90°, sin 90°)
    np.testing.assert_allclose(json.loads(out)["q"], expected, rtol=0, atol=1e-15)
    assert robot.nq == 5 and robot.nv == 4
    code, out, _ = run(capsys, "stiffness", rprc, "--q-deg", "30,0.1,-45,90")
    line = next(s for s in out.splitlines() if s.startswith("q = "))
    assert line == "q = [0.523599 rad (30°), 0.1 m, -0.785398 rad (-45°), 1.5708 rad (90°)]"
    code, _, err = run(capsys, "stiffness", rprc, "--q-deg", "30,0.1,-45,0,1")
    assert code == 2 and "one value per joint (not cos/sin pairs)" in err


def test_degrees_given_to_q_get_one_hint(capsys):
    """UR5 angles in degrees passed to --q break the limits (±2π) as radians and fit them as
    degrees: one warning asking for --q-deg, no per-joint limit warnings."""
    code, _, err = run(capsys, "stiffness", "ur5", "--q", "0,-70,90,-110,-90,0")
    assert code == 0
    lines = [s for s in err.splitlines() if s.startswith("stiffkit: warning:")]
    assert len(lines) == 1 and lines[0].endswith("did you mean --q-deg?")
    assert "elbow_joint = 90 rad" in lines[0] and "is outside its limits" not in err
    code, _, err = run(capsys, "stiffness", "ur5", "--q", "0,-1.2,1.5,-1.9,-1.57,0")
    assert code == 0 and err == ""


# ------------------------------------------------------------------ one overwrite flag (item 15)
def test_one_overwrite_flag_across_commands():
    """Every command with a replace-the-output switch calls it --overwrite (spec's old --force
    stays as a hidden, deprecated alias; plan-experiment's --force is the probe force [N])."""
    found = {}
    for name, parser in _subcommands().items():
        for action in parser._actions:
            if action.dest == "overwrite" and action.help != argparse.SUPPRESS:
                found[name] = action.option_strings
    assert {"spec", "identify", "plan-experiment"} <= set(found)
    assert all(opts == ["--overwrite"] for opts in found.values())


def test_slider_crank_plot_checks_matplotlib_first(capsys, monkeypatch, tmp_path):
    """Without matplotlib, --plot fails before the table is computed and printed."""
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    code, out, err = run(capsys, "slider-crank", "--plot", tmp_path / "r.png")
    assert code == 2 and out == "" and "pip install stiffkit[plot]" in err


def test_screenshot_checks_websocket_first(capsys, monkeypatch, tmp_path):
    """`view --screenshot` names the viz extra (where websocket-client now is) before drawing."""
    pytest.importorskip("meshcat", reason="install stiffkit[viz]")
    monkeypatch.setitem(sys.modules, "websocket", None)
    code, out, err = run(capsys, "view", "planar_2r", "--q-deg", "90,-90", "--screenshot",
                         tmp_path / "s.png")
    assert code == 2 and out == "" and "pip install stiffkit[viz]" in err


@pytest.mark.parametrize("argv", [
    ["identify", "fanuc_r2000ic", "--measurements", "urdf/fanuc_r2000ic.measurements.csv",
     "--plot-residuals", "{missing}"],
    ["optimize", "examples/arm_sizing.toml", "--plot", "{missing}"],
    ["modal", "ur5", "--q-deg", "0,-69,86,-109,-90,0", "--damping", "0.02", "--frf", "1:100",
     "--plot", "{missing}"],
    ["posture", "ur5", "--at-q-deg", "0,-69,86,-109,-90,0", "--plot", "{missing}"],
    ["map-plot", "{map}", "--out", "{missing}"],
    ["map-plot", "{map}", "--out", "{folder}"],
])
def test_picture_outputs_in_a_missing_folder_are_refused_before_the_work(argv, capsys,
                                                                         tmp_path, monkeypatch):
    """A plot path whose folder does not exist, or a folder: one line, exit 2, before the fit,
    the GA or the scan (was a FileNotFoundError traceback from savefig after the work; map-plot
    'wrote' a folder)."""
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    missing = str(tmp_path / "no_such_folder" / "out.png")
    names = dict(missing=missing, folder=str(tmp_path), map=str(tmp_path / "m.nc"))
    if "map-plot" in argv:
        assert main(["map", "planar_2r", "--grid", "3", "--out", names["map"],
                     "--no-progress"]) == 0
        capsys.readouterr()
    code, _, err = run(capsys, *[a.format(**names) for a in argv])
    why = "is a directory" if "{folder}" in argv else "does not exist"
    assert code == 2 and err.count("\n") == 1 and why in err, err
