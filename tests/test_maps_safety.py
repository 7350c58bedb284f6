"""Workspace maps under misuse: two writers, killed and terminated runs, a full disk, a Dask
cluster that loses its workers or runs elsewhere, out-of-range seeds, and the pictures.

What each test checks against is independent of the map code: the process table
(``/proc/<pid>/stat``: a process is gone when it is absent or a zombie), the PID the test itself
started, the kernel's file-size limit (``resource.setrlimit(RLIMIT_FSIZE)`` in a child: writes
past it fail with ``EFBIG``, POSIX ``setrlimit``), the in-memory map of the same request
(``xarray.testing.assert_identical``: a resumed map is bit-identical), NetCDF's 64-bit integer
attributes, and ``scipy.stats.binned_statistic_2d`` for the binned pictures.

The runs that must be caught in the middle stop themselves at a known point: a hook after the
second finished chunk (``driver._after_chunk``) writes a file and sleeps, so nothing depends on
how fast this machine is. Every wait polls with a generous deadline.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import stiffkit
from stiffkit.errors import InputError, StiffkitError

xr = pytest.importorskip("xarray", reason="install stiffkit[maps]")
pytest.importorskip("h5netcdf", reason="install stiffkit[maps]")
pytest.importorskip("zarr", reason="install stiffkit[maps]")

from stiffkit.maps import (  # noqa: E402
    DiskFull,
    IncompleteMap,
    MapLocked,
    NoWorkers,
    NoWorkerWarning,
    SobolSampler,
    driver,
    load_map,
    parallel,
    save_map,
    stiffness_map,
)
from stiffkit.maps.lock import OutputLock  # noqa: E402
from stiffkit.maps.parts import PartStore  # noqa: E402

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")

#: The request every subprocess run makes (``stiffkit map`` arguments) and its Python twin.
N, CHUNK = 1200, 100
CLI_ARGS = ["ur5", "--samples", str(N), "--seed", "3", "--method", "vjm", "--chunk-size",
            str(CHUNK), "--no-progress"]
KW = dict(method="vjm", chunk_size=CHUNK, progress=False)

#: A Python process that runs ``stiffkit`` with ``argv`` and holds after the second finished
#: chunk: it writes the file ``$HOLD_FILE`` and sleeps (a run caught in the middle).
HOLD = """
import os, sys, time
from stiffkit.maps import driver
calls = []
def hold(index):
    calls.append(index)
    if len(calls) == 2:
        open(os.environ["HOLD_FILE"], "w").close()
        time.sleep(300)
driver._after_chunk = hold
from stiffkit.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.fixture(scope="module")
def reference(ur5):
    """The in-memory map of the request, the independent result every resumed run must equal
    bit for bit."""
    return stiffness_map(ur5, SobolSampler(N, seed=3), **KW)


def _state(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return None


def _running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    return _state(pid) not in (None, "Z")


def _descendants(pid: int) -> list[int]:
    """Children of ``pid``, their children and so on (from the process table: a fork server's
    workers included)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parents[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    out, frontier = [], {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier}
        out.extend(sorted(frontier))
    return out


def _wait(condition, timeout: float = 60.0, what: str = "condition") -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")


def _env(**extra) -> dict:
    """The environment of a child: this very stiffkit first on the path."""
    path = os.pathsep.join(p for p in (str(Path(stiffkit.__file__).parents[1]),
                                       os.environ.get("PYTHONPATH", "")) if p)
    return dict(os.environ, PYTHONPATH=path, **extra)


def _start_held(tmp_path: Path, argv: list[str]) -> tuple[subprocess.Popen, list[int]]:
    """Start ``stiffkit map argv --workers 2`` in a child that holds after two chunks; wait
    until it holds and its two worker processes are in the process table."""
    argv = ["map", *argv, "--workers", "2"]
    hold = tmp_path / "holding"
    env = _env(HOLD_FILE=str(hold))
    proc = subprocess.Popen([sys.executable, "-c", HOLD, *argv], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait(lambda: hold.exists() or proc.poll() is not None, 120.0, "the run to hold")
    except AssertionError:
        proc.kill()
        raise
    assert proc.poll() is None, proc.communicate()
    try:
        _wait(lambda: len(_descendants(proc.pid)) >= 2, 30.0, "two worker processes")
    except AssertionError:
        proc.kill()
        raise
    return proc, _descendants(proc.pid)


def _assert_resumes(ur5, out, reference) -> None:
    """The same request on ``out`` completes the map, equal to ``reference`` bit for bit."""
    resumed = stiffness_map(ur5, SobolSampler(N, seed=3), out=out, **KW)
    xr.testing.assert_identical(reference, resumed.load())
    resumed.close()


def _cleanup(proc: subprocess.Popen, pids) -> None:
    for pid in [proc.pid, *pids]:
        if _running(pid):
            os.kill(pid, signal.SIGKILL)
    proc.communicate()


# ------------------------------------------------------------------------------ one writer
@linux
def test_second_writer_refused_and_workers_end_with_a_killed_parent(tmp_path, ur5, reference,
                                                                   capsys):
    """Run A (2 worker processes) holds mid-map. A second run on the same out (no-resume, the
    issue's corrupting case), save_map onto it and the CLI are refused with one line naming
    A's PID. SIGKILL to A: its workers (every descendant in the process table) are gone; the
    lock died with A, so the same request resumes and equals the in-memory map bit for bit."""
    out = tmp_path / "m.zarr"
    a, workers = _start_held(tmp_path, [*CLI_ARGS, "--out", out.name])
    try:
        with pytest.raises(MapLocked, match=rf"PID {a.pid}\b") as exc:
            stiffness_map(ur5, SobolSampler(N, seed=3), out=out, resume=False, **KW)
        assert exc.value.pid == a.pid
        with pytest.raises(MapLocked, match=rf"PID {a.pid}\b"):
            save_map(reference, out)
        from stiffkit import cli

        capsys.readouterr()
        assert cli.main(["map", *CLI_ARGS, "--no-resume", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.splitlines() == [err] and f"PID {a.pid}" in err  # one line
        assert a.poll() is None  # A was left alone
        a.send_signal(signal.SIGKILL)
        a.wait(timeout=30)
        _wait(lambda: not any(_running(p) for p in workers), 30.0,
              f"workers {workers} to end after their parent was killed")
    finally:
        _cleanup(a, workers)
    _assert_resumes(ur5, out, reference)
    assert not out.with_name(out.name + ".lock").exists()


def test_lock_names_the_holder_and_is_given_back(tmp_path):
    """flock locks belong to open files: a second OutputLock on the same out is refused even
    in this very process, naming this PID; released, the lock file is gone and can be taken."""
    out = tmp_path / "m.nc"
    with OutputLock(out):
        assert out.with_name("m.nc.lock").read_text().strip() == str(os.getpid())
        with pytest.raises(MapLocked, match=rf"PID {os.getpid()}\b.*another out"):
            OutputLock(out).acquire()
    assert not out.with_name("m.nc.lock").exists()
    with OutputLock(out):
        pass


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_never_complete_over_chunks_it_did_not_finish(ur5, tmp_path, monkeypatch, suffix):
    """A chunk that disappears while the map runs (as when another writer cleared the parts)
    stops the assembly with IncompleteMap; no map is declared complete. Resuming recomputes
    it and equals the in-memory map."""
    out = tmp_path / f"m{suffix}"
    store = PartStore(out)
    seen = []

    def lose_first(index):
        seen.append(index)
        if len(seen) == 3:
            store.chunk_path(0).unlink()

    monkeypatch.setattr(driver, "_after_chunk", lose_first)
    sampler = SobolSampler(500, seed=5)
    with pytest.raises(IncompleteMap, match="1 of 5 chunks are missing"):
        stiffness_map(ur5, sampler, out=out, **dict(KW, chunk_size=100))
    assert not out.exists()
    monkeypatch.setattr(driver, "_after_chunk", lambda index: None)
    resumed = stiffness_map(ur5, sampler, out=out, **dict(KW, chunk_size=100))
    xr.testing.assert_identical(stiffness_map(ur5, sampler, **dict(KW, chunk_size=100)),
                                resumed.load())
    resumed.close()


# ------------------------------------------------------------------------------ SIGTERM
@linux
def test_sigterm_stops_like_ctrl_c_and_resumes_bit_identical(tmp_path, ur5, reference):
    """SIGTERM to a CLI map with 2 workers: one line saying how many chunks are kept and the
    exit code, exit status 143 (128 + SIGTERM), no worker left, chunks kept; the same command
    resumes to the in-memory map bit for bit."""
    out = tmp_path / "m.nc"
    a, workers = _start_held(tmp_path, [*CLI_ARGS, "--out", out.name])
    try:
        a.send_signal(signal.SIGTERM)
        _, err = a.communicate(timeout=60)
        assert a.returncode == 143, err
        assert err.strip().splitlines() == [err.strip()], err  # one line, no traceback
        assert "interrupted (SIGTERM)" in err and "exit code 143" in err
        assert "chunks are finished and kept" in err and "resume" in err
        _wait(lambda: not any(_running(p) for p in workers), 30.0, "the workers to end")
    finally:
        _cleanup(a, workers)
    kept, total = PartStore(out).progress()
    assert 2 <= kept < total == N // CHUNK
    assert f"{kept} of {total} chunks" in err
    _assert_resumes(ur5, out, reference)


# ------------------------------------------------------------------------------ full disk
def _limited(limit: int):
    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


@linux
@pytest.mark.parametrize("suffix,limit,workers,where", [
    (".nc", 300_000, 1, "assembly"),   # the parts (43 kB each) fit, the 0.55 MB file not
    (".zarr", 20_000, 2, "store"),     # a compliance chunk (100 × 36 × 8 B) does not fit:
])                                     # the worker processes meet it
def test_full_disk_is_one_line_and_resume_is_bit_identical(tmp_path, ur5, reference, suffix,
                                                           limit, workers, where):
    """A file-size limit (RLIMIT_FSIZE in the child: writes past it fail with EFBIG, as on a
    full disk) stops `stiffkit map` with exit code 2 and one line 'no space left writing …;
    … kept …; … resume', no traceback and no HDF5 error stack; no temporary file is left;
    the same request then resumes to the in-memory map bit for bit."""
    out = tmp_path / f"m{suffix}"
    run = subprocess.run([sys.executable, "-m", "stiffkit", "map", *CLI_ARGS, "--workers",
                          str(workers), "--out", str(out)], capture_output=True, text=True,
                         timeout=180, preexec_fn=_limited(limit), env=_env())
    err = run.stderr.strip()
    assert run.returncode == 2, err
    assert err.splitlines() == [err], err
    assert err.startswith("stiffkit: error: no space left writing ")
    assert "kept" in err and "resume" in err and "HDF5" not in err
    parts = out.with_name(out.name + ".parts")
    assert parts.is_dir() and not out.exists()
    leftovers = [p.name for p in [*tmp_path.glob(".*"), *parts.glob(".*.tmp")]]
    assert leftovers == [], leftovers
    if where == "assembly":
        assert f"{N // CHUNK} of {N // CHUNK} chunks" in err
    _assert_resumes(ur5, out, reference)


def test_disk_full_in_python(ur5, tmp_path, monkeypatch):
    """The same error from the library: DiskFull (a StiffkitError) naming the file, when the
    NetCDF assembly or a chunk's part file meets ENOSPC; a half-written part is removed."""
    import errno

    from stiffkit.maps import files, parts

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    out = tmp_path / "m.nc"
    with monkeypatch.context() as m:
        m.setattr(files, "_write_netcdf", full)
        with pytest.raises(DiskFull, match=r"no space left writing .*m\.nc.*5 of 5 chunks"):
            stiffness_map(ur5, SobolSampler(50, seed=1), out=out, chunk_size=10,
                          progress=False)
    assert isinstance(DiskFull("x"), StiffkitError)

    def half_then_full(fh, **arrays):
        fh.write(b"half a chunk")
        full()

    monkeypatch.setattr(parts.np, "savez", half_then_full)
    out = tmp_path / "n.nc"
    with pytest.raises(DiskFull, match=r"no space left writing .*chunk_000000\.npz.*0 of 5"):
        stiffness_map(ur5, SobolSampler(50, seed=2), out=out, chunk_size=10, progress=False)
    assert [p.name for p in out.with_name("n.nc.parts").iterdir()] == ["request.json"]


# ------------------------------------------------------------------------------ Dask
@pytest.fixture
def thread_cluster():
    distributed = pytest.importorskip("distributed", reason="install stiffkit[distributed]")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield cluster, client


def test_dask_without_workers_warns_then_stops(ur5, tmp_path, monkeypatch, thread_cluster):
    """The cluster loses its last worker after the first chunk: the map warns that no worker
    is left and how long it waits, then stops with NoWorkers (chunks kept). With a worker back,
    the same request resumes to the in-memory map bit for bit."""
    cluster, client = thread_cluster
    monkeypatch.setattr(parallel, "NO_WORKER_WAIT", 1.5)
    monkeypatch.setattr(parallel, "WORKER_CHECK", 0.2)

    def lose_workers(index):
        if client.nthreads():
            cluster.scale(0)
            _wait(lambda: not client.nthreads(), 30.0, "the workers to leave")

    monkeypatch.setattr(driver, "_after_chunk", lose_workers)
    sampler, out = SobolSampler(600, seed=2), tmp_path / "m.zarr"
    kw = dict(KW, chunk_size=100)
    with pytest.warns(NoWorkerWarning, match=r"no worker left; waiting up to 1\.5 s"):
        with pytest.raises(NoWorkers, match=r"no worker for 1\.5 s.*chunks are finished and "
                                             r"kept.*resume"):
            stiffness_map(ur5, sampler, scheduler=client, out=out, **kw)
    assert not out.exists() and len(PartStore(out).done()) >= 1
    monkeypatch.setattr(driver, "_after_chunk", lambda index: None)
    cluster.scale(1)
    client.wait_for_workers(1, timeout=60)
    resumed = stiffness_map(ur5, sampler, scheduler=client, out=out, **kw)
    xr.testing.assert_identical(stiffness_map(ur5, sampler, **kw), resumed.load())
    resumed.close()


def test_dask_workers_in_another_directory_get_absolute_paths(ur5, tmp_path, monkeypatch,
                                                              thread_cluster):
    """A worker whose working directory is not the caller's (here it changes directory before
    each chunk) and a relative out: the map lands where the caller meant it (before:
    FileNotFoundError on the worker), equal to the in-memory map."""
    _, client = thread_cluster
    start, caller = tmp_path / "workers_here", tmp_path / "caller_here"
    start.mkdir()
    caller.mkdir()
    run_chunk = parallel.run_chunk

    def elsewhere(task):
        os.chdir(start)
        return run_chunk(task)

    monkeypatch.chdir(caller)
    monkeypatch.setattr(parallel, "run_chunk", elsewhere)
    sampler = SobolSampler(300, seed=4)
    stiffness_map(ur5, sampler, scheduler=client, out="rel.nc", chunk_size=100,
                  progress=False).close()
    assert Path.cwd() == start  # the worker did move
    assert (caller / "rel.nc").is_file() and not any(start.iterdir())
    xr.testing.assert_identical(stiffness_map(ur5, sampler, chunk_size=100, progress=False),
                                load_map(caller / "rel.nc").load())


# ------------------------------------------------------------------------------ one-line errors
def test_seed_beyond_int64_is_refused_in_one_line(ur5, tmp_path, capsys):
    """NetCDF attributes hold 64-bit integers: seeds are 0 .. 2**63 - 1; the largest one
    round-trips through a NetCDF map."""
    from stiffkit import cli

    with pytest.raises(InputError, match=r"2\*\*63 - 1"):
        SobolSampler(8, seed=99999999999999999999999999)
    out = tmp_path / "s.nc"
    assert cli.main(["map", "ur5", "--samples", "8", "--seed", "99999999999999999999999999",
                     "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "seed must be an integer from 0 to 2**63 - 1" in err
    biggest = 2**63 - 1
    stiffness_map(ur5, SobolSampler(8, seed=biggest), out=out, progress=False).close()
    assert int(load_map(out).attrs["seed"]) == biggest


def test_view_map_of_a_urdf_is_one_line(tmp_path, capsys):
    pytest.importorskip("meshcat", reason="install stiffkit[viz]")
    from stiffkit import cli
    from stiffkit.sources import bundled_dir

    urdf = bundled_dir() / "planar_2r.urdf"
    fake = tmp_path / "fake.nc"
    fake.write_text("not a map")
    for bad, words in ((urdf, "is not a map: give a .nc or .zarr"),
                       (fake, "is not a readable .nc map")):
        code = cli.main(["view", "planar_2r", "--q-deg", "90,-90", "--map", str(bad), "--html",
                         str(tmp_path / "x.html")])
        err = capsys.readouterr().err.strip()
        assert code == 2 and err.splitlines() == [err] and words in err, err


# ------------------------------------------------------------------------------ top level
def test_stiffness_map_at_the_top_level_stays_lazy(planar):
    """``stiffkit.stiffness_map`` is ``stiffkit.maps.stiffness_map``, and ``import stiffkit``
    imports none of the maps' optional packages (xarray, zarr, h5netcdf, Dask, matplotlib)."""
    heavy = ("xarray", "zarr", "h5netcdf", "h5py", "dask", "distributed", "matplotlib")
    code = ("import sys, stiffkit; assert 'stiffness_map' in stiffkit.__all__; "
            f"print(sorted(m for m in {heavy!r} if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_env())
    assert run.returncode == 0 and run.stdout.strip() == "[]", run.stdout + run.stderr
    assert stiffkit.stiffness_map is stiffness_map
    q = np.radians([[90.0, -90.0], [30.0, 45.0]])
    ds = stiffkit.stiffness_map(planar, q, progress=False)
    single = stiffkit.cartesian_stiffness(planar, q[1]).compliance
    np.testing.assert_array_equal(ds.compliance.values[1], single)


# ------------------------------------------------------------------------------ pictures
def test_binned_index_against_scipy(ur5):
    """The median and minimum of k_min per (radius, height) bin against
    scipy.stats.binned_statistic_2d on the same samples and edges; counts against
    numpy.histogram2d."""
    from scipy.stats import binned_statistic_2d

    from stiffkit.maps.binned import binned_index

    ds = stiffness_map(ur5, SobolSampler(3000, seed=6), progress=False)
    p, k = ds.position.values, ds.k_min.values
    r = np.hypot(p[:, 0], p[:, 1])
    for stat in ("median", "min", "max", "mean"):
        b = binned_index(ds, "k_min", statistic=stat, bins=(12, 15))
        assert b.coordinates == "rz" and b.unit == "N/m" and b.values.shape == (12, 15)
        ref = binned_statistic_2d(r, p[:, 2], k, statistic=stat, bins=[b.x_edges, b.y_edges])
        np.testing.assert_allclose(b.values, ref.statistic, rtol=1e-14, atol=0)
        counts, _, _ = np.histogram2d(r, p[:, 2], bins=[b.x_edges, b.y_edges])
        np.testing.assert_array_equal(b.counts, counts)
    flat = stiffness_map(stiffkit.load_robot("planar_2r"), SobolSampler(200, seed=1),
                         progress=False)
    assert binned_index(flat, "k_min").coordinates == "xy"  # a planar map: over x and y


def test_map_plot_shows_the_inside(ur5, tmp_path):
    """plot_map draws the index binned over radius and height (median and minimum per bin, one
    colour scale), not a 3-D scatter of the outer shell."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from stiffkit.maps import plot_map

    ds = stiffness_map(ur5, SobolSampler(600, seed=6), progress=False)
    fig = plot_map(ds, "k_min")
    titles = [ax.get_title() for ax in fig.axes]
    assert not any(getattr(ax, "name", "") == "3d" for ax in fig.axes)
    assert any(t.startswith("median of k_min per bin") for t in titles)
    assert any(t.startswith("min of k_min per bin") for t in titles)
    binned = [ax for ax in fig.axes if ax.get_title().startswith(("median", "min"))]
    assert {ax.get_xlabel() for ax in binned} == {"radius √(x² + y²) of tool0, world [m]"}
    assert len({ax.stiffkit_mesh.norm.vmin for ax in binned}) == 1  # one colour scale
    fig.savefig(tmp_path / "m.png", dpi=60)
