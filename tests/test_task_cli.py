"""``stiffkit ik``, ``posture``, ``path`` and ``task-map``: JSON outputs, files, one-line errors.

Values are checked against the Python API (whose own tests hold the independent references);
here the command line must carry them through unchanged and fail cleanly.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import stiffkit
from stiffkit.cli import main
from stiffkit.task import optimize_posture, pose_of

Q_DEG = "10,20,-10,30,-40,20"


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_ik_json(capsys):
    code, out, _ = run(capsys, "ik", "fanuc_r2000ic", "--at-q-deg", Q_DEG, "--json")
    assert code == 0
    d = json.loads(out)
    assert d["frame"] == "tool" and d["solutions"]
    assert any(np.allclose(s["q"], np.radians([10, 20, -10, 30, -40, 20]), atol=1e-8)
               for s in d["solutions"])
    code, out, _ = run(capsys, "ik", "ur5", "--xyz", "0.4,0.2,0.3", "--axis", "0,0,-1",
                       "--free-axis", "z")
    assert code == 0 and "IK solution(s) of ur5" in out


def test_posture_json_and_plot(capsys, tmp_path):
    png = tmp_path / "curves.png"
    code, out, err = run(capsys, "posture", "fanuc_r2000ic", "--at-q-deg", Q_DEG,
                         "--objective", "surge", "--plot", str(png), "--json")
    assert code == 0 and png.stat().st_size > 1000
    d = json.loads(out)
    robot = stiffkit.load_robot("fanuc_r2000ic")
    q = np.radians([10, 20, -10, 30, -40, 20])
    ref = optimize_posture(robot, pose_of(robot, q), objective="surge", reference=q)
    assert d["value"] == pytest.approx(ref.value, rel=1e-12)
    assert d["improvement"] == pytest.approx(ref.improvement, rel=1e-9)
    assert d["unit"] == "(m/N)/(kg)" and d["branch"] == ref.branch


def test_path_compensate_writes_joints(capsys, tmp_path):
    robot = stiffkit.load_robot("fanuc_r2000ic")
    T0 = pose_of(robot, np.radians([10, 20, -10, 30, -40, 20]))
    csv = tmp_path / "path.csv"
    lines = ["x [mm], y [mm], z [mm], ax [1], ay [1], az [1], fx [N], fy [N], fz [N]"]
    for t in np.linspace(0, 1, 8):
        p = (T0[:3, 3] + t * np.array([0, 0.2, 0])) * 1e3
        lines.append(", ".join(f"{v:.9f}" for v in [*p, *T0[:3, 2], 200, 100, -400]))
    csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    cmd = tmp_path / "cmd.csv"
    code, out, _ = run(capsys, "path", "fanuc_r2000ic", "--csv", str(csv), "--max-step-deg",
                       "5", "--compensate", "--out-joints", str(cmd), "--json")
    assert code == 0
    d = json.loads(out)
    assert d["compensation"]["ratio"] < 1e-6
    theta = stiffkit.task.read_joints(cmd, robot)
    np.testing.assert_allclose(theta, np.array(d["compensation"]["q_commanded"]), atol=0)
    code, out, _ = run(capsys, "path", "fanuc_r2000ic", "--csv", str(csv), "--compensate")
    assert code == 0 and "compensation (linear" in out and "branch switch" in out
    # a bound no sequence meets: one line, exit 2, and no joints file left behind
    bad = tmp_path / "never.csv"
    code, _, err = run(capsys, "path", "fanuc_r2000ic", "--csv", str(csv), "--max-step-deg",
                       "0.01", "--out-joints", str(bad))
    assert code == 2 and err.startswith("stiffkit: error: no posture sequence meets")
    assert len(err.strip().splitlines()) == 1 and not bad.exists()


def test_task_map_json(capsys, tmp_path):
    out = tmp_path / "plane.nc"
    code, text, _ = run(capsys, "task-map", "fanuc_r2000ic", "--at-q-deg", "0,20,-10,0,-60,0",
                        "--u-range=-0.5,0.5,6", "--v-range=-0.5,0.5,5", "--out", str(out),
                        "--json")
    assert code == 0
    d = json.loads(text)
    assert d["cells"] == 30 and 0 < d["reachable"] <= 30 and out.exists()
    png = tmp_path / "plane.png"
    assert run(capsys, "map-plot", str(out), "--out", str(png))[0] == 0
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("argv, match", [
    (["ik", "ur5", "--xyz", "3,0,0.5", "--rpy", "0,180,0"], "out of reach"),
    (["ik", "ur5", "--xyz", "0.4,0.2,0.3", "--axis", "0,1,1", "--free-axis", "z"],
     "unit vector"),
    (["ik", "ur5", "--xyz", "0.4,0.2,0.3"], "orientation"),
    (["posture", "ur5", "--at-q-deg", "0,-60,80,-100,-80,0", "--free-axis", "w"],
     "not one of x, y, z"),
    (["posture", "ur5", "--at-q-deg", "0,-60,80,-100,-80,0", "--objective", "deflection",
      "--wrench", "1,2,3"], "6 [fx"),
    (["path", "ur5", "--csv", "/nonexistent/path.csv"], "cannot read path file"),
])
def test_errors_are_one_line(capsys, argv, match):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert err.startswith("stiffkit: error:") and match in err
    assert len(err.strip().splitlines()) == 1


def test_outputs_are_checked_before_the_work(capsys, tmp_path):
    """A joints CSV or plot in a missing folder, or a folder given as the file: one line, exit
    2, before any IK (was a FileNotFoundError / IsADirectoryError traceback after the work);
    an existing joints CSV needs --overwrite, like every data file the CLI writes."""
    csv = tmp_path / "p.csv"
    csv.write_text("x [m], y [m], z [m], ax [1], ay [1], az [1]\n0.4,0.1,0.3,0,0,-1\n"
                   "0.4,0.12,0.3,0,0,-1\n", encoding="utf-8")
    missing = str(tmp_path / "no" / "j.csv")
    cases = [
        (["path", "ur5", "--csv", str(csv), "--out-joints", missing], "does not exist"),
        (["path", "ur5", "--csv", str(csv), "--out-joints", str(tmp_path)], "is a directory"),
        (["path", "ur5", "--csv", str(csv), "--plot", missing[:-3] + "png"], "does not exist"),
        (["posture", "ur5", "--at-q-deg", "0,-69,86,-109,-90,0", "--plot",
          missing[:-3] + "png"], "does not exist"),
    ]
    for argv, match in cases:
        code, _, err = run(capsys, *argv)
        assert code == 2 and err.count("\n") == 1 and match in err, (argv, err)
    out = tmp_path / "j.csv"
    assert run(capsys, "path", "ur5", "--csv", str(csv), "--out-joints", str(out))[0] == 0
    first = out.read_bytes()
    code, _, err = run(capsys, "path", "ur5", "--csv", str(csv), "--out-joints", str(out))
    assert code == 2 and "pass --overwrite" in err and out.read_bytes() == first
    assert run(capsys, "path", "ur5", "--csv", str(csv), "--out-joints", str(out),
               "--overwrite")[0] == 0
