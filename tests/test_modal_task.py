"""Vibration results where other features use them: the first natural frequency as a posture
objective, as a joint-space and task-space map index, as an explorer readout, and its standard
deviation from the identified compliances.

Independent references, named per test: a brute-force scan of the free angle over every branch
of the UR5 near the best 1° points (the closed-form IK of Hawkins 2013, tests/_ur5_ik.py) with
one ``stiffkit.modal`` call per configuration; single ``stiffkit.modal`` calls at map samples,
map cells and the explorer's pose; central differences of ``stiffkit.modal`` on robots with
stepped compliances; Monte Carlo of the frequencies through ``scipy.linalg.eigh(diag(1/c),
crba(q))``."""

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


def test_stiffness_map_frequencies_equal_single_modal_calls(ur5, tmp_path):
    """stiffness_map(frequencies=True), in memory and through a NetCDF file: every sample's
    first_frequency and first_frequency_x/_y/_z [Hz] equal one stiffkit.modal call
    (first_frequency, lowest_along(axis)) with the payload as a point mass; the stiffness
    variables are unchanged by the option; the request hash changes with it."""
    pytest.importorskip("xarray", reason="install stiffkit[maps]")
    pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
    from stiffkit.maps import stiffness_map

    Q = np.random.default_rng(7).uniform(-2.5, 2.5, (12, 6))
    plain = stiffness_map(ur5, Q, payload=2.0, progress=False)
    ds = stiffness_map(ur5, Q, payload=2.0, progress=False, frequencies=True)
    on_disk = stiffness_map(ur5, Q, payload=2.0, progress=False, frequencies=True,
                            out=tmp_path / "f.nc")
    assert ds.first_frequency.attrs["units"] == "Hz" and "frequency_model" in ds.attrs
    assert ds.attrs["map_sha256"] != plain.attrs["map_sha256"]
    np.testing.assert_array_equal(ds.compliance.values, plain.compliance.values)
    for i, q in enumerate(Q):
        r = stiffkit.modal(ur5, q, payload=2.0)
        assert ds.first_frequency.values[i] == pytest.approx(r.first_frequency, rel=1e-10)
        for a in "xyz":
            assert ds[f"first_frequency_{a}"].values[i] == pytest.approx(r.lowest_along(a),
                                                                       rel=1e-10)
    np.testing.assert_array_equal(on_disk.first_frequency.values, ds.first_frequency.values)
    on_disk.close()


def test_task_map_frequencies_against_modal(capsys, tmp_path):
    """task_map(frequencies=True) on the FANUC: each reachable cell's first_frequency [Hz] and
    first_frequency_z equal stiffkit.modal at the cell's IK solution (vjm with its beams, a
    payload); unreachable cells are NaN. `stiffkit task-map --frequencies` writes the same
    variable; a first_frequency objective chooses the free angle per cell."""
    pytest.importorskip("xarray", reason="install stiffkit[maps]")
    pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
    from stiffkit.maps import load_map
    from stiffkit.task import TaskGrid, task_map

    fanuc = stiffkit.load_robot("fanuc_r2000ic")
    q0 = np.radians([0, 20, -10, 0, -60, 0])
    T0 = pose_of(fanuc, q0)
    grid = TaskGrid.plane(T0[:3, 3], [1, 0, 0], [0, 1, 0], (-0.8, 1.2, 4), (-1.5, 1.5, 3))
    ds = task_map(fanuc, grid, reference=q0, method="vjm", payload=20.0, frequencies=True)
    reach = ds.reachable.values > 0.5
    assert 0 < reach.sum() < grid.n
    assert np.all(np.isnan(ds.first_frequency.values[~reach]))
    for i in np.flatnonzero(reach):
        r = stiffkit.modal(fanuc, ds.q.values[i], method="vjm", payload=20.0)
        assert ds.first_frequency.values[i] == pytest.approx(r.first_frequency, rel=1e-10)
        assert ds.first_frequency_z.values[i] == pytest.approx(r.lowest_along("z"), rel=1e-10)
    best = task_map(fanuc, grid, reference=q0, free_axis="z", objective="first_frequency",
                    free_step=np.radians(45.0))
    for i in np.flatnonzero(best.reachable.values > 0.5):
        r = stiffkit.modal(fanuc, best.q.values[i])
        assert best.objective.values[i] == pytest.approx(r.first_frequency, rel=1e-10)
    out = tmp_path / "plane.nc"
    code = main(["task-map", "fanuc_r2000ic", "--at-q-deg", "0,20,-10,0,-60,0",
                 "--u-range=-0.8,1.2,4", "--v-range=-1.5,1.5,3", "--frequencies", "--out",
                 str(out), "--json"])
    assert code == 0 and json.loads(capsys.readouterr().out)["reachable"] == int(reach.sum())
    cli = load_map(out)
    plain = task_map(fanuc, grid, reference=q0, frequencies=True)
    np.testing.assert_allclose(cli.first_frequency.values, plain.first_frequency.values,
                               rtol=1e-12)
    cli.close()


def test_map_cli_frequencies(capsys, tmp_path):
    """`stiffkit map --frequencies`: the file holds first_frequency [Hz] equal to the Python
    map of the same samples."""
    pytest.importorskip("xarray", reason="install stiffkit[maps]")
    pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
    from stiffkit.maps import SobolSampler, load_map, stiffness_map

    out = tmp_path / "m.nc"
    assert main(["map", "ur5", "--samples", "16", "--seed", "3", "--frequencies", "--out",
                 str(out), "--no-progress"]) == 0
    capsys.readouterr()
    ds = load_map(out)
    ref = stiffness_map(stiffkit.load_robot("ur5"), SobolSampler(16, seed=3), progress=False,
                        frequencies=True)
    np.testing.assert_array_equal(ds.first_frequency.values, ref.first_frequency.values)
    assert ds.first_frequency.attrs["units"] == "Hz"
    ds.close()


@pytest.mark.parametrize("method, rf", [("joints", "LOCAL_WORLD_ALIGNED"),
                                        ("vjm", "LOCAL"), ("msa", "LOCAL_WORLD_ALIGNED")])
def test_explorer_readout_first_frequency(ur5, method, rf):
    """The explorer's readout (stiffkit.viz.readout, no browser) prints f1 [Hz] of
    stiffkit.modal at the result's q, method, frame and axes, and the lowest frequency along
    the k_min direction (the top eigenvector of C_tt by numpy eigh), to its 4 digits."""
    from stiffkit.viz.readout import readout

    q = np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4])
    res = stiffkit.cartesian_stiffness(ur5, q, method=method, reference_frame=rf)
    text = readout(ur5, res).markdown()
    r = stiffkit.modal(ur5, q, method=method, reference_frame=rf)
    _, vec = np.linalg.eigh(res.compliance[:3, :3])
    assert f"f1 = {r.first_frequency:.4g} Hz ({method}" in text
    assert f"k_min direction {r.lowest_along(vec[:, -1]):.4g} Hz" in text


def _uncertain_ur5(ur5):
    """The UR5 (bundled spec, beams included) with correlated joint-compliance stds of 3-6 %
    and a 5 % upper-arm link multiplier."""
    from stiffkit.uncertainty import SpecUncertainty

    names = (*ur5.joint_names, "link upper_arm_link")
    c = np.append(1.0 / ur5.joint_stiffness, 1.0)
    s = c * np.array([0.03, 0.04, 0.05, 0.06, 0.04, 0.03, 0.05])
    corr = np.eye(7)
    corr[1, 2] = corr[2, 1] = 0.5
    return SpecUncertainty(names, corr * np.outer(s, s)), c


def test_frequency_std_joints_analytic_against_differences_and_monte_carlo(ur5):
    """joints: the analytic sensitivity ∂f_r/∂c_i = -φ_ir²/(4π ω_r c_i²) equals central
    differences of stiffkit.modal on robots with c_i ± 1e-5 c_i (1e-6 relative, or 1e-6 of the
    largest entry: round-off of the differences); the link
    multiplier's is zero; the delta-method std of the well separated f1, f5, f6 agrees with Monte
    Carlo of 4000 draws
    of the parameters through scipy.linalg.eigh(diag(1/c), crba(q)) (3 % of the std: the
    first-order error at these stds plus the Monte Carlo error of about 1.1 %)."""
    import pinocchio as pin
    import scipy.linalg

    from stiffkit.uncertainty import ComplianceParameters, frequency_uncertainty

    unc, c = _uncertain_ur5(ur5)
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4])
    res = frequency_uncertainty(ur5, q, modes=6, uncertainty=unc)
    params = ComplianceParameters.of(ur5, unc)
    for p in range(6):
        up, down = c.copy(), c.copy()
        h = 1e-5 * c[p]
        up[p] += h
        down[p] -= h
        fd = (stiffkit.modal(params.robot_with(up), q).frequencies
              - stiffkit.modal(params.robot_with(down), q).frequencies) / (2 * h)
        np.testing.assert_allclose(res.sensitivity[:, p], fd, rtol=1e-6,
                                   atol=1e-6 * np.abs(fd).max())
    assert np.all(res.sensitivity[:, 6] == 0.0)
    np.testing.assert_allclose(res.value, stiffkit.modal(ur5, q).frequencies, rtol=1e-14)
    M = pin.crba(ur5.model, ur5.model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    draws = np.random.default_rng(11).multivariate_normal(c, unc.covariance, 4000)[:, :6]
    f = np.array([np.sqrt(scipy.linalg.eigh(np.diag(1 / d), M, eigvals_only=True))
                  / (2 * np.pi) for d in draws])
    apart = [0, 4, 5]  # f2 = 38.7 and f3 = 39.9 Hz veer: first order does not hold there
    np.testing.assert_allclose(res.std[apart], f.std(axis=0, ddof=1)[apart], rtol=0.03)


def test_frequency_std_vjm_by_differences(ur5):
    """vjm (beams take part: the link multiplier matters): the delta-method sensitivity of f1
    equals central differences of stiffkit.modal(method="vjm") with steps of 1e-5 of each
    parameter (1e-5 relative, or 1e-6 of the largest), and std = sqrt(S Σ Sᵀ); Monte Carlo
    (300 draws) agrees to its own error (15 %)."""
    from stiffkit.uncertainty import ComplianceParameters, frequency_uncertainty

    unc, c = _uncertain_ur5(ur5)
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4])
    res = frequency_uncertainty(ur5, q, method="vjm", uncertainty=unc)
    params = ComplianceParameters.of(ur5, unc)
    fd = np.empty(7)
    for p in range(7):
        up, down = c.copy(), c.copy()
        up[p] += 1e-5 * c[p]
        down[p] -= 1e-5 * c[p]
        fd[p] = (stiffkit.modal(params.robot_with(up), q, method="vjm").first_frequency
                 - stiffkit.modal(params.robot_with(down), q, method="vjm").first_frequency
                 ) / (2e-5 * c[p])
    np.testing.assert_allclose(res.sensitivity[0], fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    assert fd[6] < 0  # a softer upper arm lowers f1
    assert res.std[0] == pytest.approx(np.sqrt(fd @ unc.covariance @ fd), rel=1e-5)
    mc = frequency_uncertainty(ur5, q, method="vjm", uncertainty=unc,
                               propagation="monte carlo", samples=300, seed=2)
    assert mc.std[0] == pytest.approx(res.std[0], rel=0.15)
    with pytest.raises(InputError, match="modes"):
        frequency_uncertainty(ur5, q, modes=0, uncertainty=unc)
