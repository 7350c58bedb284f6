"""The `stiffkit` command line: outputs, JSON keys, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from stiffkit.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_json(capsys):
    code, out, _ = run(capsys, "info", "planar_2r", "--json")
    assert code == 0
    info = json.loads(out)
    assert [j["name"] for j in info["joints"]] == ["joint1", "joint2"]
    assert info["joints"][0]["type"] == "revolute"
    assert info["joints"][1]["nv_index"] == 1
    assert info["joints"][0]["stiffness"] == 1000.0
    assert info["tip_frame"] == "tip" and "link2" in info["links"]
    assert info["spec"]["missing_joints"] == []


def test_info_human(capsys):
    code, out, _ = run(capsys, "info", "panda")
    assert code == 0
    assert "panda_finger_joint2 follows panda_finger_joint1" in out
    assert "spec: none" in out


def test_spec_template_to_file(capsys, tmp_path):
    target = tmp_path / "ur5.stiffness.toml"
    code, _, err = run(capsys, "spec", "ur5", "-o", str(target))
    assert code == 0 and "ESTIMATE" in err
    text = target.read_text()
    assert "[joints.shoulder_pan_joint]" in text
    code, _, err = run(capsys, "spec", "ur5", "-o", str(target))
    assert code == 2 and "pass --overwrite to replace it" in err
    target.write_text("old")
    code, _, err = run(capsys, "spec", "ur5", "-o", str(target), "--overwrite")
    assert code == 0 and "[joints.shoulder_pan_joint]" in target.read_text()
    target.write_text("old")  # the old name still works, and says it is deprecated
    code, _, err = run(capsys, "spec", "ur5", "-o", str(target), "--force")
    assert code == 0 and "--force is deprecated; use --overwrite" in err
    assert "[joints.shoulder_pan_joint]" in target.read_text()


def test_stiffness_json_keys_and_values(capsys):
    """JSON of a deflection: Gonçalves Table II again (δx = 0.09 mm, δy = −0.09 mm)."""
    code, out, _ = run(capsys, "stiffness", "planar_2r", "--q-deg", "90,-90",
                       "--wrench", "1,0,0,0,0,0", "--json")
    assert code == 0
    d = json.loads(out)
    assert {"stiffness", "compliance", "deflection", "rank", "frame", "reference_frame", "q",
            "method", "units"} <= set(d)
    assert d["stiffness"] is None and d["rank"] == 2
    assert d["reference_frame"] == "LOCAL_WORLD_ALIGNED" and d["method"] == "joints"
    np.testing.assert_allclose(np.array(d["deflection"][:2]) * 1e3, [0.09, -0.09], rtol=1e-12)
    np.testing.assert_allclose(d["q"], np.radians([90, -90]), rtol=1e-15)


def test_stiffness_full_rank_human_and_local(capsys):
    code, out, _ = run(capsys, "stiffness", "ur5", "--q", "0,-1.2,1.5,-1.9,-1.57,0",
                       "--reference-frame", "local")
    assert code == 0
    assert "reference frame LOCAL" in out and "stiffness K" in out and "N·m" in out
    code, out, _ = run(capsys, "stiffness", "ur5", "--q", "0,-1.2,1.5,-1.9,-1.57,0",
                       "--json", "--reference-frame", "local")
    d = json.loads(out)
    assert d["reference_frame"] == "LOCAL" and len(d["stiffness"]) == 6


@pytest.mark.parametrize(
    "argv, match",
    [
        (["stiffness", "nope", "--q", "0"], "unknown robot 'nope'"),
        (["stiffness", "planar_2r", "--q", "0,1,2"], "q has 3 values"),
        (["stiffness", "planar_2r", "--q", "0,a"], "expected comma-separated numbers"),
        (["stiffness", "planar_2r", "--q", "0,nan"], "non-finite"),
        (["stiffness", "planar_2r"], "exactly one of --q"),
        (["stiffness", "planar_2r", "--q", "0,0", "--frame", "tool0"], "frame 'tool0'"),
        (["stiffness", "planar_2r", "--q", "0,0", "--method", "fem"],
         "unknown method 'fem'; valid methods are joints, vjm, msa"),
        (["stiffness", "planar_2r", "--q", "0,0", "--loaded"], "--loaded needs --wrench"),
        (["stiffness", "planar_2r", "--q", "0,0", "--loaded", "--wrench", "1,0,0,0,0,0"],
         "use --method vjm"),
        (["stiffness", "planar_2r", "--q", "0,0", "--spec", "none.toml"], "spec not found"),
        (["info", "missing/arm.urdf"], "URDF file not found"),
    ],
)
def test_errors_are_one_line_exit_2(capsys, argv, match):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert err.startswith("stiffkit: error: ") and err.count("\n") == 1
    assert match in err


def test_limit_warning_on_stderr(capsys):
    """Outside the limits as radians and as degrees (400° > 180°): the per-joint warning."""
    code, _, err = run(capsys, "stiffness", "planar_2r", "--q", "400,0")
    assert code == 0 and "stiffkit: warning: joint 'joint1' at 400 rad is outside" in err
    assert "--q-deg" not in err


def test_entry_point_and_demo():
    """The installed console script runs the demo (planar_2r and ur5) in a few seconds."""
    proc = subprocess.run([sys.executable, "-m", "stiffkit", "demo"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "δp = [+0.0900, -0.0900, +0.0000] mm" in proc.stdout
    assert "ur5" in proc.stdout


def test_slider_crank_table_and_plot(capsys, tmp_path):
    """The command prints the Python API's values row for row (the values themselves are
    checked against Pinocchio and closed forms in test_slider_crank) and draws the plot."""
    from stiffkit.mechanisms import slider_crank_reactions

    png = tmp_path / "sc.png"
    code, out, _ = run(capsys, "slider-crank", "--step", "90", "--plot", str(png))
    assert code == 0 and png.stat().st_size > 10_000
    res = slider_crank_reactions(np.radians([0, 90, 180, 270, 360]))
    rows = [line.split() for line in out.splitlines()[3:]]
    np.testing.assert_allclose([float(r[1]) for r in rows], res.Bx, rtol=1e-6, atol=1e-3)
    code, _, err = run(capsys, "slider-crank", "--step", "0")
    assert code == 2 and "--step must be a positive angle" in err
