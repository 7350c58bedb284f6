"""Workspace maps (stiffkit.maps): entries, samplers, back-ends, files, resume, summary, CLI.

Reference values come from sources independent of the map code, named in each test: single
``stiffkit.cartesian_stiffness`` / ``stiffkit.deflection`` calls (KinematicState and the methods
package), ``stiffkit.indices`` on those single-call compliances, NumPy's PCG64 generator and
``scipy.stats.qmc.Sobol`` called directly, ``numpy.meshgrid`` and NumPy statistics.
"""

from __future__ import annotations

import argparse
import subprocess
import sys

import numpy as np
import pytest

import stiffkit
from stiffkit.errors import InputError, MissingExtra, StiffkitError
from stiffkit.indices import payload_deflection, scalar_indices

xr = pytest.importorskip("xarray", reason="install stiffkit[maps]")
pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
pytest.importorskip("zarr", reason="install stiffkit[maps]")

from stiffkit.maps import (  # noqa: E402
    GridSampler,
    IncompleteMap,
    MapMismatch,
    NotAMap,
    SobolSampler,
    UniformSampler,
    UnknownIndex,
    driver,  # noqa: E402
    index_histogram,
    load_map,
    map_summary,
    save_map,
    stiffness_map,
)
from stiffkit.maps.compute import MapKernel, compute_block  # noqa: E402
from stiffkit.maps.parts import PartStore  # noqa: E402
from stiffkit.maps.recipe import RobotRecipe  # noqa: E402


#: Map entries against single calls: bit for bit. The map repeats, on the stacked samples, the
#: arithmetic of the single call (Pinocchio's computeJointJacobians, then getFrameJacobian's
#: shift and the SE3 products in the same order; see stiffkit.maps.compute), so any difference
#: is a bug, not round-off.
def _assert_same_per_sample(actual, expected):
    """Equal entry by entry; on failure, the largest difference relative to the sample."""
    if np.array_equal(actual, expected):
        return
    n = len(expected)
    err = np.abs(actual - expected).reshape(n, -1).max(axis=1)
    scale = np.abs(expected).reshape(n, -1).max(axis=1)
    worst = float(np.max(err / np.where(scale > 0, scale, 1.0)))
    raise AssertionError(f"map differs from the single calls (largest relative {worst:.3g})")


@pytest.fixture(scope="module")
def ur5_bearings(ur5):
    """UR5 with bearing compliances on two non-adjacent joints (more vjm elements)."""
    spec = ur5.spec
    joints = dict(spec.joints)
    for name in ("shoulder_pan_joint", "wrist_2_joint"):
        j = joints[name]
        joints[name] = stiffkit.JointSpec(name, j.stiffness, tilt=4.0e6, radial=2.0e8,
                                          axial=3.0e8)
    return ur5.with_spec(stiffkit.StiffnessSpec(joints, spec.links, spec.materials, spec.tip))


@pytest.fixture(scope="module")
def panda_tree(panda):
    """Panda with its mimic tag removed: a tree (the fingers branch off the hand) of nv = 9,
    taking the map's stacked path; joints off the tool's support must give zero columns."""
    import re

    xml = re.sub(r"<mimic[^>]*/>", "", panda.source.xml)
    spec = panda.spec
    joints = dict(spec.joints)
    joints["panda_finger_joint2"] = stiffkit.JointSpec("panda_finger_joint2", 1.5e5)  # N/m
    robot = stiffkit.load_robot(xml, stiffkit.StiffnessSpec(joints=joints, tip=spec.tip))
    assert robot.nv == 9 and not robot.mimic_joints
    return robot


@pytest.fixture
def dask_client():
    distributed = pytest.importorskip("distributed", reason="install stiffkit[distributed]")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield client


# ------------------------------------------------------------------------------ entries
@pytest.mark.parametrize("method", ["joints", "vjm"])
@pytest.mark.parametrize("name", ["ur5", "planar", "ur5_bearings", "panda", "panda_tree"])
def test_entries_equal_single_calls(request, name, method):
    """Every map entry against single calls (independent path: KinematicState, methods/):
    C from ``cartesian_stiffness``, the tool position from ``KinematicState.frame_placement``,
    the indices from ``scalar_indices`` of the single-call C, and the deflection under wrench +
    payload from ``stiffkit.deflection``."""
    robot = request.getfixturevalue(name)
    w, m = np.array([3.0, -2.0, 5.0, 0.1, 0.2, -0.3]), 2.5
    ds = stiffness_map(robot, SobolSampler(48, seed=11), method=method, wrench=w, payload=m,
                       progress=False, chunk_size=20)
    q = ds.q.values
    single = [stiffkit.cartesian_stiffness(robot, qi, method=method) for qi in q]
    C = np.array([r.compliance for r in single])
    _assert_same_per_sample(ds.compliance.values, C)
    pos = np.array([stiffkit.KinematicState(robot, qi).frame_placement(robot.tip_frame)
                    .translation for qi in q])
    _assert_same_per_sample(ds.position.values, pos)
    ref = scalar_indices(C)
    for key, value in ref.items():
        np.testing.assert_array_equal(ds[key].values, value, err_msg=key)
    w_total = w + np.array([0.0, 0.0, -9.81 * m, 0, 0, 0])
    dx = np.array([stiffkit.deflection(robot, qi, w_total, method=method).displacement
                   for qi in q])
    _assert_same_per_sample(ds.deflection.values, dx)
    ds_payload = stiffness_map(robot, q, method=method, payload=m, progress=False)
    _assert_same_per_sample(ds_payload.deflection.values, payload_deflection(C, m))


def test_other_frame_and_no_spec(ur5):
    """A frame mid-chain (only part of the forearm beam carries load to it) against single
    ``cartesian_stiffness(..., frame=...)`` calls; a robot without a spec is refused."""
    ds = stiffness_map(ur5, UniformSampler(16, seed=6), frame="forearm_link", method="vjm",
                       progress=False)
    C = np.array([stiffkit.cartesian_stiffness(ur5, q, frame="forearm_link", method="vjm")
                  .compliance for q in ds.q.values])
    _assert_same_per_sample(ds.compliance.values, C)
    assert ds.attrs["frame"] == "forearm_link"
    with pytest.raises(stiffkit.SpecMissing, match="no stiffness spec"):
        stiffness_map(ur5.with_spec(None), np.zeros((2, 6)), progress=False)


@pytest.mark.parametrize("frame", ["panda_leftfinger", "panda_rightfinger", "panda_link4"])
def test_branch_frames_equal_single_calls(panda_tree, frame):
    """Frames on a branch of a tree (a finger: its own prismatic column, not the other
    finger's) and mid-chain, against single ``cartesian_stiffness(..., frame=...)`` calls."""
    ds = stiffness_map(panda_tree, SobolSampler(24, seed=5), frame=frame, progress=False)
    C = np.array([stiffkit.cartesian_stiffness(panda_tree, q, frame=frame).compliance
                  for q in ds.q.values])
    _assert_same_per_sample(ds.compliance.values, C)


def test_attributes_and_units(ur5):
    """Attributes and units of a map (sources: the robot, its spec file, INDEX_UNITS)."""
    from stiffkit.indices import INDEX_UNITS

    ds = stiffness_map(ur5, UniformSampler(8, seed=2), method="vjm", progress=False)
    a = ds.attrs
    assert (a["robot"], a["method"], a["frame"]) == ("ur5", "vjm", "tool0")
    assert a["reference_frame"] == "LOCAL_WORLD_ALIGNED"
    assert a["spec_source"] == ur5.spec.source
    with open(ur5.spec.source, encoding="utf-8") as fh:
        assert a["spec_text"] == fh.read()
    assert len(a["spec_sha256"]) == 64 and a["stiffkit_version"] == stiffkit.__version__
    assert (a["sampler"], int(a["seed"])) == ("uniform", 2)
    assert "UniformSampler(n=8, seed=2)" in a["sampler_description"]
    for name in ds.data_vars:
        assert ds[name].attrs["units"], name
    for name, unit in INDEX_UNITS.items():
        assert ds[name].attrs["units"] == unit
    assert ds.position.attrs["units"] == "m" and "deflection" not in ds


# ------------------------------------------------------------------------------ samplers
def test_uniform_sampler_seeded_within_limits(ur5):
    """Uniform samples equal NumPy's ``default_rng(seed).random((n, nv))`` scaled to the URDF
    limits (independent source: the generator called directly), blockwise and in one go."""
    s = UniformSampler(500, seed=42)
    q = s.block(ur5, 0, 500)
    lo = np.array([j.lower for j in ur5.joints])
    hi = np.array([j.upper for j in ur5.joints])
    np.testing.assert_array_equal(q, lo + (hi - lo) * np.random.default_rng(42).random((500, 6)))
    assert np.all(q >= lo) and np.all(q <= hi)
    np.testing.assert_array_equal(np.vstack([s.block(ur5, 0, 123), s.block(ur5, 123, 500)]), q)
    assert not np.array_equal(UniformSampler(500, seed=43).block(ur5, 0, 500), q)


def test_sobol_sampler_seeded_within_limits(ur5):
    """Sobol' samples equal ``scipy.stats.qmc.Sobol(nv, scramble=True, rng=seed).random(n)``
    scaled to the limits (independent source: scipy called directly)."""
    qmc = pytest.importorskip("scipy.stats").qmc
    s = SobolSampler(256, seed=5)
    q = s.block(ur5, 0, 256)
    lo = np.array([j.lower for j in ur5.joints])
    hi = np.array([j.upper for j in ur5.joints])
    try:
        u = qmc.Sobol(6, scramble=True, rng=5).random(256)
    except TypeError:  # scipy < 1.15
        u = qmc.Sobol(6, scramble=True, seed=5).random(256)
    np.testing.assert_array_equal(q, lo + (hi - lo) * u)
    assert np.all(q >= lo) and np.all(q <= hi)
    np.testing.assert_array_equal(np.vstack([s.block(ur5, 0, 100), s.block(ur5, 100, 256)]), q)
    # blocks in any order (the per-process engine moves forward, or starts again when asked
    # for an earlier block), interleaved with another seed's blocks
    other = SobolSampler(256, seed=6)
    for a, b in [(200, 256), (40, 90), (90, 91), (91, 200), (0, 40), (150, 151)]:
        np.testing.assert_array_equal(s.block(ur5, a, b), q[a:b])
        other.block(ur5, b - 1, b)


def test_continuous_joints_sampled_as_cos_sin():
    """Continuous joints (bundled slider crank): angles in [-π, π) stored as (cos θ, sin θ);
    the unit norm is the defining property of Pinocchio's continuous-joint configuration."""
    robot = stiffkit.load_robot("slider_crank")
    q = SobolSampler(64, seed=1).block(robot, 0, 64)
    for j in robot.joints:
        if j.kind == "continuous":
            c, s = q[:, j.idx_q], q[:, j.idx_q + 1]
            np.testing.assert_allclose(np.hypot(c, s), 1.0, rtol=0, atol=1e-15)
            assert np.ptp(np.arctan2(s, c)) > 5.0  # covers most of the circle
        else:
            assert np.all((q[:, j.idx_q] >= j.lower) & (q[:, j.idx_q] <= j.upper))


def test_grid_sampler_order_and_values(planar):
    """Grid points in C order (last joint fastest) against ``numpy.meshgrid(indexing='ij')``
    over ``numpy.linspace`` of the URDF limits."""
    g = GridSampler([4, 3])
    q = g.block(planar, 0, g.n)
    lo = [j.lower for j in planar.joints]
    hi = [j.upper for j in planar.joints]
    a, b = np.meshgrid(np.linspace(lo[0], hi[0], 4), np.linspace(lo[1], hi[1], 3), indexing="ij")
    np.testing.assert_array_equal(q, np.column_stack([a.ravel(), b.ravel()]))
    np.testing.assert_array_equal(g.block(planar, 5, 9), q[5:9])
    assert g.shape(planar) == (4, 3)


def test_one_count_grid_is_that_count_on_every_joint(ur5, tmp_path, capsys):
    """``GridSampler(k)`` (``--grid k``, "the same for every joint") is the full k**nv grid,
    the same map as ``GridSampler([k] * nv)``; it drew k samples before (the count taken
    before the robot's joints were known) and map-plot then failed to reshape the grid."""
    from stiffkit.cli import main
    from stiffkit.modal import first_frequency_map

    one, full = GridSampler(2), GridSampler([2] * ur5.nv)
    assert one.count(ur5) == full.count(ur5) == 2**ur5.nv
    a = stiffness_map(ur5, one, progress=False)
    b = stiffness_map(ur5, full, progress=False)
    assert a.sizes["sample"] == 2**ur5.nv
    np.testing.assert_array_equal(a["compliance"].values, b["compliance"].values)
    f = first_frequency_map(ur5, one)
    assert np.asarray(f["first_frequency"]).size == 2**ur5.nv
    out = tmp_path / "g.nc"
    assert main(["map", "ur5", "--grid", "2", "--out", str(out), "--no-progress"]) == 0
    assert f"{2**ur5.nv} samples" in capsys.readouterr().err
    assert main(["map-plot", str(out), "--out", str(tmp_path / "g.png")]) == 0


@pytest.mark.parametrize("bad", [0, -3, 2.5, True])
def test_sample_count_must_be_positive(bad):
    with pytest.raises(InputError, match="positive integer"):
        SobolSampler(bad, seed=0)


def test_bad_inputs(ur5, planar):
    with pytest.raises(InputError, match="columns"):
        stiffness_map(ur5, np.zeros((3, 4)), progress=False)
    with pytest.raises(InputError, match="unknown method"):
        stiffness_map(ur5, np.zeros((3, 6)), method="magic", progress=False)
    with pytest.raises(InputError, match="chunk_size"):
        stiffness_map(ur5, np.zeros((3, 6)), chunk_size=0, progress=False)
    with pytest.raises(InputError, match="payload"):
        stiffness_map(ur5, np.zeros((3, 6)), payload=-1.0, progress=False)
    with pytest.raises(InputError, match="joints"):
        GridSampler([3, 3, 3]).block(planar, 0, 27)
    with pytest.raises(stiffkit.FrameNotFound, match="tool0"):
        stiffness_map(ur5, np.zeros((3, 6)), frame="nope", progress=False)
    with pytest.raises(InputError, match=r"\.nc.*\.zarr"):
        stiffness_map(ur5, np.zeros((3, 6)), out="map.h5", progress=False)


# ------------------------------------------------------------------------------ back-ends
def test_serial_processes_dask_identical(ur5_bearings, dask_client):
    """The same request on one process, two local processes and a Dask cluster gives the
    identical dataset (reference: the serial run)."""
    kw = dict(method="vjm", wrench=[1.0, 2.0, 3.0, 0.0, 0.0, 0.5], chunk_size=100,
              progress=False)
    s = SobolSampler(600, seed=3)
    serial = stiffness_map(ur5_bearings, s, **kw)
    procs = stiffness_map(ur5_bearings, s, workers=2, **kw)
    dask = stiffness_map(ur5_bearings, s, scheduler=dask_client, **kw)
    xr.testing.assert_identical(serial, procs)
    xr.testing.assert_identical(serial, dask)


def test_rebuilt_robot_gives_identical_numbers(ur5_bearings):
    """A worker's robot, rebuilt from URDF text + spec document, computes the same bits as the
    original (reference: the original robot)."""
    rebuilt = RobotRecipe.from_robot(ur5_bearings).build()
    q = UniformSampler(50, seed=9).block(ur5_bearings, 0, 50)
    kernel = MapKernel("vjm", "tool0", np.array([0.0, 0, -20.0, 0, 0, 0]))
    a, b = compute_block(ur5_bearings, q, kernel), compute_block(rebuilt, q, kernel)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


# ------------------------------------------------------------------------------ files
@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_round_trip(planar, tmp_path, suffix):
    """save_map then load_map gives the identical dataset (reference: the in-memory map)."""
    ds = stiffness_map(planar, GridSampler([5, 4]), method="vjm", payload=1.0, progress=False)
    path = save_map(ds, tmp_path / f"g{suffix}", chunk_rows=7)
    back = load_map(path, lazy=False)
    xr.testing.assert_identical(ds, back)


@pytest.mark.parametrize("raw", [True, False], ids=["chunk-files", "zarr-writes"])
def test_streamed_zarr_equals_memory(ur5, tmp_path, monkeypatch, raw):
    """A map streamed to Zarr (chunks written as plain chunk files, or through Zarr when the
    layout check says no) read back with Zarr/xarray equals the in-memory map, including the
    last, partial chunk (reference: the in-memory map; layout: the Zarr v3 specification,
    checked here on the files: one chunk of 300 compliances is 300 x 36 x 8 bytes)."""
    from stiffkit.maps import files

    written = []
    write_raw = files._write_raw_chunk

    def counted(array_dir, index, chunk_shape, values):
        written.append((array_dir.name, index))
        write_raw(array_dir, index, chunk_shape, values)

    monkeypatch.setattr(files, "_write_raw_chunk", counted)
    if not raw:
        monkeypatch.setattr(files, "_raw_chunk_layout", lambda array_dir: None)
    sampler, kw = SobolSampler(700, seed=4), dict(chunk_size=300, progress=False, payload=2.0)
    reference = stiffness_map(ur5, sampler, **kw)
    out = tmp_path / "s.zarr"
    streamed = stiffness_map(ur5, sampler, out=out, **kw)
    xr.testing.assert_identical(reference, streamed.load())
    streamed.close()
    chunk = out / "compliance" / "c" / "1" / "0" / "0"
    assert chunk.stat().st_size == 300 * 36 * 8
    assert not list(out.rglob(".*.tmp"))
    # the direct path wrote every chunk of every variable (three, the last one partial), or none
    expected = {(name, i) for name in reference.data_vars for i in range(3)} if raw else set()
    assert set(written) == expected


@pytest.mark.parametrize("suffix,workers", [(".nc", 1), (".zarr", 1), (".nc", 2)])
def test_interrupted_map_resumes(ur5, tmp_path, monkeypatch, suffix, workers):
    """A map interrupted after two chunks (KeyboardInterrupt in the chunk loop) and resumed
    equals the uninterrupted in-memory map; the resumed run skips the finished chunks."""
    sampler, kw = SobolSampler(700, seed=8), dict(method="vjm", chunk_size=100, progress=False)
    reference = stiffness_map(ur5, sampler, **kw)
    out = tmp_path / f"m{suffix}"
    seen = []

    def interrupt(index):
        seen.append(index)
        if len(seen) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(driver, "_after_chunk", interrupt)
    with pytest.raises(KeyboardInterrupt):
        stiffness_map(ur5, sampler, out=out, workers=workers, **kw)
    assert not out.exists()
    with pytest.raises(IncompleteMap, match="resume"):
        load_map(out)
    parts = out.with_name(out.name + ".parts")
    finished = len(PartStore(out).done())
    assert finished >= 2
    (parts / ".chunk_000006.npz.999.tmp").write_bytes(b"half a chunk")  # a killed writer
    seen.clear()
    monkeypatch.setattr(driver, "_after_chunk", seen.append)
    resumed = stiffness_map(ur5, sampler, out=out, workers=workers, **kw)
    assert len(seen) == 7 - finished
    xr.testing.assert_identical(reference, resumed.load())
    resumed.close()
    assert not parts.exists()
    seen.clear()
    again = stiffness_map(ur5, sampler, out=out, **kw)  # complete: loaded, not recomputed
    assert seen == []
    again.close()


def test_existing_files_are_checked(ur5, tmp_path):
    out = tmp_path / "m.nc"
    stiffness_map(ur5, SobolSampler(16, seed=1), out=out, progress=False).close()
    with pytest.raises(MapMismatch, match="different map"):
        stiffness_map(ur5, SobolSampler(16, seed=2), out=out, progress=False)
    stiffness_map(ur5, SobolSampler(16, seed=2), out=out, progress=False, resume=False).close()
    assert int(load_map(out).attrs["seed"]) == 2
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(other, engine="h5netcdf")
    with pytest.raises(NotAMap, match="not a stiffkit map"):
        load_map(other)
    with pytest.raises(MapMismatch, match="not a stiffkit map"):
        stiffness_map(ur5, SobolSampler(4, seed=1), out=other, progress=False)
    with pytest.raises(NotAMap, match="not found"):
        load_map(tmp_path / "missing.zarr")
    with pytest.raises(NotAMap, match=r"\.nc or \.zarr"):
        load_map(tmp_path / "m.csv")


# ------------------------------------------------------------------------------ summary
def test_summary_against_numpy(ur5, planar):
    """map_summary against numpy mean/std/min/max/percentile on the index arrays; infinite
    values (planar 2R: no compliance along z, so k_max = inf) are counted, not averaged."""
    ds = stiffness_map(ur5, SobolSampler(128, seed=4), progress=False)
    table = map_summary(ds)
    for name in ("k_min", "kr_max", "condition"):
        v = ds[name].values
        row = table.loc[name]
        assert row["unit"] == ds[name].units
        np.testing.assert_allclose(
            [row["mean"], row["std"], row["min"], row["max"], row["p5"], row["p50"], row["p95"]],
            [v.mean(), v.std(), v.min(), v.max(), *np.percentile(v, [5, 50, 95])],
            rtol=1e-15, atol=0)
    counts, edges = index_histogram(ds, "k_min", bins=10)
    ref_counts, ref_edges = np.histogram(ds.k_min.values, bins=10)
    np.testing.assert_array_equal(counts, ref_counts)
    np.testing.assert_array_equal(edges, ref_edges)
    flat = map_summary(stiffness_map(planar, GridSampler([6, 6]), progress=False))
    assert flat.loc["k_max", "n_inf"] == 36 and np.isnan(flat.loc["k_max", "mean"])
    with pytest.raises(UnknownIndex, match="k_min, k_max"):
        map_summary(ds, indices=["stiffness"])


def test_planar_map_k_min_closed_form_and_plot_not_flat(planar, tmp_path):
    """Issue 14, item 3: the planar 2R map (joints only; its z direction is rigid) has the
    finite softest stiffness k_min = 1/λ+ of the closed-form in-plane C_tt in every sample
    (it was 0 everywhere) and k_max = inf; the default map-plot (index k_min) colours the
    grid slice and the median and minimum per (x, y) bin by those values — not one flat
    colour, no bin that samples reach left without a finite value."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from test_indices import _planar_2r_eigenvalues

    from stiffkit.maps.plots import plot_map

    ds = stiffness_map(planar, GridSampler([13, 11]), progress=False)
    q = ds["q"].values
    _, hi = _planar_2r_eigenvalues(q[:, 0], q[:, 1])
    np.testing.assert_allclose(ds.k_min.values, 1 / hi, rtol=1e-11)
    assert np.isinf(ds.k_max.values).all()
    table = map_summary(ds, indices=["k_min"])
    assert table.loc["k_min", "n_finite"] == 143 and table.loc["k_min", "n_inf"] == 0
    fig = plot_map(ds)  # the default index
    drawn = [c.get_array() for ax in fig.axes for c in ax.collections
             if c.get_array() is not None and np.size(c.get_array()) == 143]
    assert len(drawn) == 1  # the grid slice (two joints: every sample)
    binned = [ax.stiffkit_mesh.get_array() for ax in fig.axes if hasattr(ax, "stiffkit_mesh")]
    assert len(binned) == 2  # median and minimum per bin
    for values in drawn + binned:
        v = np.ma.compressed(values)  # the bins that samples reach
        assert v.size and np.isfinite(v).all() and v.max() > 3 * v.min()
    from stiffkit.maps.binned import binned_index

    b = binned_index(ds, "k_min")
    assert b.coordinates == "xy" and np.isfinite(b.values[b.counts > 0]).all()
    plt.close(fig)


# ------------------------------------------------------------------------------ CLI
def _cli(argv):
    """Run a map subcommand as ``stiffkit.cli.main`` does (StiffkitError → exit code 2)."""
    from stiffkit.maps.cli import add_map_parsers

    parser = argparse.ArgumentParser(prog="stiffkit")
    add_map_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except StiffkitError as exc:
        print(f"stiffkit: error: {exc}", file=sys.stderr)
        return 2


def test_cli_map_then_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    nc, png = tmp_path / "ur5.nc", tmp_path / "ur5.png"
    assert _cli(["map", "ur5", "--samples", "64", "--method", "vjm", "--payload", "2",
                 "--out", str(nc), "--no-progress"]) == 0
    assert load_map(nc).sizes["sample"] == 64
    assert _cli(["map-plot", str(nc), "--index", "k_min", "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000
    grid = tmp_path / "planar.zarr"
    assert _cli(["map", "planar_2r", "--grid", "8,6", "--out", str(grid), "--no-progress"]) == 0
    assert _cli(["map-plot", str(grid), "--index", "kr_min"]) == 0
    assert (tmp_path / "planar.png").is_file()
    capsys.readouterr()
    assert _cli(["map", "ur5", "--samples", "0", "--out", str(nc)]) == 2
    assert "positive integer" in capsys.readouterr().err


def test_cli_unknown_index_lists_valid_ones(tmp_path, capsys):
    out = tmp_path / "p.nc"
    assert _cli(["map", "planar_2r", "--samples", "8", "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert _cli(["map-plot", str(out), "--index", "stiff"]) == 2
    err = capsys.readouterr().err
    assert "unknown index 'stiff'" in err and "k_min" in err and "condition_rot" in err


def test_cli_is_wired_into_stiffkit(capsys):
    """``stiffkit map --help`` through stiffkit's own command line: argparse exits 0 after
    --help (an unknown command would exit 2, a failure here)."""
    from stiffkit import cli

    with pytest.raises(SystemExit) as exc:
        cli.main(["map", "--help"])
    assert exc.value.code == 0, "`stiffkit map` is not registered in stiffkit/cli.py"
    assert "--samples" in capsys.readouterr().out


# ------------------------------------------------------------------------------ extras
def test_import_stays_light():
    code = ("import sys, stiffkit, stiffkit.maps; "
            "heavy = [m for m in ('xarray', 'dask', 'matplotlib', 'tqdm', 'zarr', 'h5netcdf') "
            "if m in sys.modules]; print(heavy); sys.exit(bool(heavy))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_missing_extra_names_it(ur5, monkeypatch):
    import importlib

    from stiffkit import _optional

    real = importlib.import_module

    def fake(name, *args):
        if name.split(".")[0] == "xarray":
            raise ImportError("no xarray")
        return real(name, *args)

    monkeypatch.setattr(_optional.importlib, "import_module", fake)
    with pytest.raises(MissingExtra, match=r"stiffkit\[maps\]"):
        stiffness_map(ur5, np.zeros((2, 6)), progress=False)


def test_progress_fallback_line(monkeypatch, capsys):
    from stiffkit.maps import progress

    monkeypatch.setattr(progress, "optional", lambda name: None)
    bar = progress.Progress(10, enabled=True, delay=0.0)
    bar.update(10)
    bar.close()
    assert "10/10 samples" in capsys.readouterr().err
