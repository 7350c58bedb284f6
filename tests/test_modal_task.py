"""Vibration results where other features use them: the first natural frequency as a posture
objective, as a task-map index and as an explorer readout.

Independent references, named per test: a brute-force scan of the free angle in 0.1° steps over
every branch of the UR5 near the best 1° points (the closed-form IK of Hawkins 2013,
tests/_ur5_ik.py) with one
``stiffkit.modal`` call per configuration; single ``stiffkit.modal`` calls at map cells and at
the explorer's pose.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from _ur5_ik import ur5_analytic_ik_batch
from test_task_posture import UR5_Q

import stiffkit
from stiffkit.cli import main
from stiffkit.errors import InputError
from stiffkit.task import FirstFrequency, make_objective, optimize_posture, pose_of
from stiffkit.task.targets import TaskTarget


def _modal_scan(robot, T, axis_name):
    """Both objectives by one ``stiffkit.modal`` call per posture of every UR5 branch: the
    free angle in 1° steps, then 0.1° steps within ±1.5° of the five best 1° points of each
    objective (the optimum's basin is degrees wide). Returns the best [f1, f_axis] [Hz]."""
    tgt = TaskTarget(T, axis_name)
    lo = np.array([j.lower for j in robot.joints])
    hi = np.array([j.upper for j in robot.joints])

    def values(phis):
        Ts = np.tile(T, (len(phis), 1, 1))
        Ts[:, :3, :3] = tgt.rotation_at(phis)
        Q = ur5_analytic_ik_batch(Ts).reshape(len(phis), -1, 6)
        out = np.full(Q.shape[:2] + (2,), -np.inf)
        for i, j in zip(*np.nonzero(np.all(np.isfinite(Q) & (Q >= lo) & (Q <= hi), axis=2)),
                        strict=True):
            r = stiffkit.modal(robot, Q[i, j])
            out[i, j] = r.first_frequency, r.lowest_along(tgt.axis_world)
        return out.max(axis=1)  # (phis, 2): the best branch at each angle

    coarse_phi = np.radians(np.arange(-180.0, 180.0, 1.0))
    coarse = values(coarse_phi)
    best = coarse.max(axis=0)
    for k in range(2):
        top = coarse_phi[np.argsort(coarse[:, k])[-5:]]
        fine = (top[:, None] + np.radians(np.arange(-1.5, 1.51, 0.1))[None]).reshape(-1)
        best[k] = max(best[k], values(fine)[:, k].max())
    return best, tgt.axis_world


@pytest.fixture(scope="module")
def ur5_scan():
    robot = stiffkit.load_robot("ur5")
    T = pose_of(robot, UR5_Q)
    return robot, T, *_modal_scan(robot, T, "x")


def test_first_frequency_posture_against_a_modal_scan(ur5_scan):
    """optimize_posture(objective="first_frequency") maximises f1 [Hz]: at least as good as
    the best of a brute-force scan of the free angle (0.1° near the best 1° points) over every
    UR5 branch with stiffkit.modal per posture, and within 0.1 % of it; the reported value is
    stiffkit.modal's at the returned posture. The same with the lowest frequency along the
    free axis (ModalResult.lowest_along)."""
    robot, T, best, axis = ur5_scan
    for k, obj in enumerate((make_objective("first_frequency"), FirstFrequency("axis"))):
        res = optimize_posture(robot, T, free_axis="x", objective=obj)
        gain = (res.value - best[k]) / best[k]  # > 0: better than the scan
        assert -1e-3 <= gain <= 1e-3, (obj.name, res.value, best[k])
        r = stiffkit.modal(robot, res.q)
        assert res.value == pytest.approx(r.first_frequency if k == 0
                                          else r.lowest_along(axis), rel=1e-9)
        assert res.unit == "Hz" and res.sense == "max"


def test_first_frequency_objective_values_and_errors(ur5):
    """Batched values equal single stiffkit.modal calls (joints and vjm, with a payload, along
    a world direction); bad payloads are one-line errors."""
    from stiffkit.task.evaluation import Evaluation

    rng = np.random.default_rng(3)
    Q = rng.uniform(-2, 2, (5, 6))
    n = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    for method in ("joints", "vjm"):
        ev = Evaluation(ur5, ur5.tip_frame, method, Q)
        f = FirstFrequency(payload=3.0).values(ev)
        g = FirstFrequency(n).values(ev)
        for i, q in enumerate(Q):
            r = stiffkit.modal(ur5, q, method=method, payload=3.0)
            assert f[i] == pytest.approx(r.first_frequency, rel=1e-10)
            r0 = stiffkit.modal(ur5, q, method=method)
            assert g[i] == pytest.approx(r0.lowest_along(n), rel=1e-10)
    for bad in (-1.0, float("nan"), True):
        with pytest.raises(InputError, match="payload"):
            FirstFrequency(payload=bad)


def test_posture_cli_first_frequency(capsys):
    """stiffkit posture --objective first_frequency --json: the Python result, in Hz."""
    robot = stiffkit.load_robot("ur5")
    code = main(["posture", "ur5", "--at-q-deg", ",".join(f"{v:.12g}" for v in
                                                         np.degrees(UR5_Q)),
                 "--free-axis", "x", "--objective", "first_frequency", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["unit"] == "Hz" and d["objective"] == "first_frequency"
    ref = optimize_posture(robot, pose_of(robot, UR5_Q), free_axis="x",
                           objective="first_frequency", reference=UR5_Q)
    assert d["value"] == pytest.approx(ref.value, rel=1e-9)
