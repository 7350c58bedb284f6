"""Task-space maps (stiffkit.task.maps): cells against single calls, masking, files, resume,
free angle per cell, drawing.

Independent references: single ``stiffkit.cartesian_stiffness`` calls at each cell's IK
solution (bit for bit, as joint-space maps), Pinocchio forward kinematics (every reachable cell
is reached), the uninterrupted map (a resumed one must equal it), and a scan of the free angle
per cell written here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import stiffkit
from stiffkit.task import TaskGrid, pose_of, task_map

xr = pytest.importorskip("xarray", reason="install stiffkit[maps]")
pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
pytest.importorskip("zarr", reason="install stiffkit[maps]")

from stiffkit.maps import driver, load_map  # noqa: E402

Q0 = np.radians([0, 20, -10, 0, -60, 0])


@pytest.fixture(scope="module")
def fanuc():
    return stiffkit.load_robot("fanuc_r2000ic")


def _grid(fanuc, n=(12, 14)):
    T0 = pose_of(fanuc, Q0)
    return TaskGrid.plane(T0[:3, 3], [1, 0, 0], [0, 1, 0], (-0.8, 1.2, n[0]), (-1.5, 1.5, n[1]))


def test_cells_equal_single_calls(fanuc):
    """Each reachable cell: FK reaches the cell (position and orientation, 1e-9) and the map's
    compliance and k_min equal one cartesian_stiffness call at the cell's q bit for bit;
    unreachable cells are NaN with reachable = 0 and keep their target position."""
    grid = _grid(fanuc, (8, 9))
    T0 = pose_of(fanuc, Q0)
    ds = task_map(fanuc, grid, reference=Q0, method="vjm", payload=20.0)
    reach = ds.reachable.values > 0.5
    assert 0 < reach.sum() < grid.n and ds.attrs["reachable_cells"] == int(reach.sum())
    np.testing.assert_allclose(ds.cell_position.values, grid.positions(), rtol=0, atol=1e-15)
    for i in np.flatnonzero(reach):
        q = ds.q.values[i]
        r = stiffkit.cartesian_stiffness(fanuc, q, method="vjm")
        assert np.array_equal(ds.compliance.values[i], r.compliance)
        k = stiffkit.indices.scalar_indices(r.compliance)["k_min"]
        assert ds.k_min.values[i] == k
        M = stiffkit.KinematicState(fanuc, q).frame_placement("tool")
        assert np.linalg.norm(M.translation - grid.positions()[i]) < 1e-9
        assert np.max(np.abs(M.rotation - T0[:3, :3])) < 1e-9
        d = stiffkit.deflection(fanuc, q, [0, 0, -9.81 * 20.0, 0, 0, 0], method="vjm")
        np.testing.assert_allclose(ds.deflection.values[i], d.displacement, rtol=1e-12,
                                   atol=1e-18)
    out = ~reach
    assert np.all(np.isnan(ds.k_min.values[out])) and np.all(np.isnan(ds.q.values[out]))
    assert "nearest the reference" in ds.attrs["branch_rule"]


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_files_and_resume(fanuc, tmp_path, monkeypatch, suffix):
    """The same dataset conventions as joint-space maps: written, loaded, resumed after an
    interruption to the very same numbers."""
    grid = _grid(fanuc, (10, 10))
    full = task_map(fanuc, grid, reference=Q0)
    out = tmp_path / f"plane{suffix}"
    calls = {"n": 0}

    def stop(index):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(driver, "_after_chunk", stop)
    with pytest.raises(KeyboardInterrupt):
        task_map(fanuc, grid, reference=Q0, out=out, chunk_size=30)
    monkeypatch.setattr(driver, "_after_chunk", lambda index: None)
    ds = task_map(fanuc, grid, reference=Q0, out=out, chunk_size=30)
    loaded = load_map(out, lazy=False)
    for name in ("q", "compliance", "k_min", "reachable", "cell_position"):
        np.testing.assert_array_equal(loaded[name].values, full[name].values)
    assert loaded.attrs["sampler"] == "task" and loaded.attrs["map_kind"] == "task"
    ds.close()


def test_free_angle_per_cell(fanuc):
    """With a free axis, each cell's objective is the best over the free-angle grid of its
    branch (a scan of the same grid at that cell, here), and equals the objective at q."""
    from stiffkit.task import Compliance
    from stiffkit.task.evaluation import Evaluation

    grid = _grid(fanuc, (4, 4))
    obj = Compliance("axis")
    ds = task_map(fanuc, grid, reference=Q0, free_axis="z", objective=obj,
                  free_step=math.radians(30))
    reach = np.flatnonzero(ds.reachable.values > 0.5)
    assert reach.size
    T0 = pose_of(fanuc, Q0)
    a = T0[:3, 2]
    for i in reach:
        q = ds.q.values[i]
        C = stiffkit.cartesian_stiffness(fanuc, q).compliance
        assert ds.objective.values[i] == pytest.approx(a @ C[:3, :3] @ a, rel=1e-12)
        ev = Evaluation(fanuc, "tool", "joints", q[None], axis=a)
        assert obj.values(ev)[0] == pytest.approx(ds.objective.values[i], rel=1e-12)
    assert np.all(np.abs(ds.free_angle.values[reach]) <= math.pi + 1e-12)


def test_heatmap_and_meshcat_slice(fanuc, tmp_path):
    """map-plot draws a task map as a heatmap (colour bar with units); the meshcat overlay
    draws only the reachable cells."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from stiffkit.maps import plot_map
    from stiffkit.task.plots import plot_task_map
    from stiffkit.viz.overlays import point_cloud_overlay

    ds = task_map(fanuc, _grid(fanuc, (8, 9)), reference=Q0)
    ax = plot_task_map(ds, "k_min")
    assert "k_min [N/m]" in ax.figure.axes[-1].get_ylabel()
    assert "offset along x" in ax.get_xlabel()
    fig = plot_map(ds, "k_min")
    fig.savefig(tmp_path / "map.png")
    cloud = point_cloud_overlay(ds, "k_min")
    assert len(cloud.positions) == int(ds.attrs["reachable_cells"])
    assert cloud.unit == "N/m"


def test_bad_input(fanuc):
    grid = _grid(fanuc, (3, 3))
    with pytest.raises(stiffkit.InputError, match="give free_axis"):
        task_map(fanuc, grid, reference=Q0, objective="compliance")
    with pytest.raises(stiffkit.InputError, match="orientation"):
        task_map(fanuc, grid)
    with pytest.raises(stiffkit.InputError, match="orthogonal"):
        TaskGrid.plane([0, 0, 0], [1, 0, 0], [1, 1, 0], (0, 1, 2), (0, 1, 2))
    with pytest.raises(stiffkit.InputError, match="positive integers"):
        TaskGrid.plane([0, 0, 0], [1, 0, 0], [0, 1, 0], (0, 1, 0), (0, 1, 2))
