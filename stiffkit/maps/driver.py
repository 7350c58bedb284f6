r"""``stiffness_map``: the compliance, indices and deflection at many configurations.

The samples are cut into chunks; each chunk runs the batched kernel of
:mod:`stiffkit.maps.compute` in this process, on local worker processes or on a Dask cluster
(:mod:`stiffkit.maps.parallel`). With ``out=`` every finished chunk is written to
``<out>.parts/`` at once, so an interrupted map (Ctrl-C, a killed process) resumes where it
stopped, and the map is assembled into ``out`` chunk by chunk when all are done. The run holds
``<out>.lock`` throughout (:mod:`stiffkit.maps.lock`): a second run on the same ``out`` is
refused with :class:`MapLocked` naming the holder's PID. A full disk raises :class:`DiskFull`
and a Dask cluster without workers :class:`NoWorkers`, both saying how many chunks are kept.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Generator, Iterator
from pathlib import Path

import numpy as np

from .._checks import payload_mass
from .._optional import require
from ..errors import InputError, NotImplementedMethod
from ..frames import LOCAL_WORLD_ALIGNED
from ..robot import Robot
from ..state import as_wrench
from .compute import METHODS, MapKernel
from .dataset import FORMAT_VERSION, _dim_sizes, attrs_for_netcdf, build_dataset, variable_schema
from .errors import DiskFull, NoWorkers
from .files import _resume_hint, check_out, load_map, map_path
from .lock import OutputLock
from .parallel import ChunkTask, run_dask, run_processes, run_serial
from .parts import PartStore
from .progress import Progress
from .recipe import RobotRecipe
from .samplers import ArraySampler, as_sampler

__all__ = ["stiffness_map", "DEFAULT_CHUNK_SIZE", "GRAVITY"]

#: Largest automatic chunk [samples]: about 10 MB of arrays per chunk.
DEFAULT_CHUNK_SIZE = 10_000
#: Smallest automatic chunk [samples].
MIN_CHUNK_SIZE = 256
#: Largest automatic chunk on a Dask cluster [samples]: each task costs the client and the
#: scheduler about 5 ms of CPU (measured with a LocalCluster here), so tasks are made bigger.
DASK_CHUNK_SIZE = 50_000
#: Gravity for ``payload`` [m/s²], world axes (as :func:`stiffkit.indices.payload_deflection`).
GRAVITY = (0.0, 0.0, -9.81)


def _after_chunk(index: int) -> None:
    """Called after every chunk is saved (a hook for tests that simulate an interruption)."""


def _check_method(method: str) -> str:
    if method in METHODS:
        return method
    from ..stiffness import METHOD_NAMES

    if method in METHOD_NAMES:
        raise NotImplementedMethod(
            f"method {method!r} is not available for maps yet; use one of {', '.join(METHODS)}")
    raise InputError(f"unknown method {method!r}; maps support {', '.join(METHODS)}")


def _total_wrench(wrench, payload) -> np.ndarray | None:
    if wrench is None and payload is None:
        return None
    w = np.zeros(6) if wrench is None else np.array(as_wrench(wrench))
    if payload is not None:
        w[:3] += payload_mass(payload) * np.asarray(GRAVITY)
    return w


def _parallelism(workers: int, scheduler) -> int:
    if scheduler is None:
        return workers
    if scheduler == "local":
        return workers if workers > 1 else (os.cpu_count() or 1)
    try:
        return max(1, sum(scheduler.nthreads().values()))
    except AttributeError:
        return 8  # a remote scheduler: assume a few workers


def _chunk_size(n: int, chunk_size, parallel: int, recorded, dask: bool = False) -> int:
    if chunk_size is None:
        if recorded is not None:
            return int(recorded)
        largest = DASK_CHUNK_SIZE if dask else DEFAULT_CHUNK_SIZE
        return min(largest, max(MIN_CHUNK_SIZE, math.ceil(n / (4 * parallel))))
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) \
            or chunk_size <= 0:
        raise InputError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    return int(chunk_size)


def _robot_source(robot: Robot) -> str:
    src = robot.source
    where = src.lookup_name or (str(src.path) if src.path else "URDF text")
    return f"{src.kind}: {where}"


def _attributes(robot, recipe, sampler, kernel, wrench, payload) -> dict:
    import pinocchio as pin

    from .. import __version__

    attrs = {
        "stiffkit_map": FORMAT_VERSION,
        "title": f"stiffness map of {robot.name} ({kernel.method}) at frame {kernel.frame}",
        "robot": robot.name,
        "robot_source": _robot_source(robot),
        "urdf_sha256": recipe.urdf_sha256,
        "joint_names": ", ".join(robot.joint_names),
        "joint_units": ", ".join(j.position_unit for j in robot.joints),
        "method": kernel.method,
        "frame": kernel.frame,
        "reference_frame": LOCAL_WORLD_ALIGNED,
        "spec_source": recipe.spec_source or "in memory",
        "spec_sha256": recipe.spec_sha256,
        "spec_text": recipe.spec_text,
        "stiffkit_version": __version__,
        "pinocchio_version": pin.__version__,
    }
    attrs.update(sampler.attrs(robot))
    if kernel.wrench is not None:
        attrs["wrench"] = np.array(kernel.wrench)
        attrs["wrench_units"] = "N, N, N, N·m, N·m, N·m (at the frame origin, world axes)"
    if wrench is not None:
        attrs["applied_wrench"] = np.array(as_wrench(wrench))
    if payload is not None:
        attrs["payload"] = float(payload)
        attrs["payload_units"] = "kg"
        attrs["gravity"] = np.array(GRAVITY)
    request = {
        "format": FORMAT_VERSION, "urdf": recipe.urdf_sha256, "spec": recipe.spec_sha256,
        "method": kernel.method, "frame": kernel.frame, "reference_frame": LOCAL_WORLD_ALIGNED,
        "wrench": None if kernel.wrench is None else kernel.wrench.tolist(),
        "payload": payload, "sampler": sampler.fingerprint(robot), "n": sampler.count(robot),
        "stiffkit": __version__, "pinocchio": pin.__version__,
    }
    if kernel.uncertainty:
        request["uncertainty"] = True
    if kernel.frequencies:
        request["frequencies"] = True
        attrs["frequency_model"] = ("rigid links on the joint springs" if kernel.method ==
                                    "joints" else "joint springs and link beams (vjm)") + \
            ", URDF inertias, reflected armature, payload at the frame origin"
    text = json.dumps(request, sort_keys=True)
    attrs["map_sha256"] = hashlib.sha256(text.encode()).hexdigest()
    return attrs_for_netcdf(attrs)


def _tasks(chunks, recipe, kernel, sampler, store) -> Iterator[ChunkTask]:
    array = isinstance(sampler, ArraySampler)
    for index, start, stop in chunks:
        yield ChunkTask(
            index, start, stop, recipe, kernel,
            sampler=None if array else sampler,
            q=sampler.q[start:stop] if array else None,
            sink=None if store is None else store.sink(index, start),
            extra=sampler.extra_block(None, start, stop) if array else None,
        )


def stiffness_map(
    robot: Robot,
    configurations,
    *,
    frame: str | None = None,
    method: str = "joints",
    wrench=None,
    payload: float | None = None,
    workers: int = 1,
    scheduler=None,
    chunk_size: int | None = None,
    progress: bool = True,
    out=None,
    resume: bool = True,
    uncertainty: bool = False,
    frequencies: bool = False,
):
    r"""Compliance, stiffness indices and deflection of ``frame`` over many configurations.

    At every sample ``s``: :math:`C_s = J_s K_\theta^{-1} J_s^T` (``joints``) or
    :math:`C_s = J_s K_\theta^{-1} J_s^T + \sum_e X_{e,s} C_e X_{e,s}^T` (``vjm``), at
    ``frame``'s origin with world axes (``LOCAL_WORLD_ALIGNED``); each entry equals
    ``stiffkit.cartesian_stiffness(robot, q_s, frame=frame, method=method).compliance`` bit for
    bit (see :mod:`stiffkit.maps.compute`).

    Parameters
    ----------
    robot : Robot
        From :func:`stiffkit.load_robot`, with a stiffness spec.
    configurations : Sampler or array-like (n, nq)
        A :class:`UniformSampler`, :class:`SobolSampler` or :class:`GridSampler`, or the
        configurations themselves [rad or m] (``nv`` angles per row are accepted when
        ``nq != nv``).
    frame : str, optional
        Result frame; defaults to the spec's tip frame.
    method : {"joints", "vjm"}
        See :func:`stiffkit.cartesian_stiffness`.
    wrench : array-like (6,), optional
        External wrench ``[fx, fy, fz, mx, my, mz]`` [N, N·m] at ``frame``'s origin, world axes;
        adds ``deflection = C w`` [m, rad].
    payload : float, optional
        A mass [kg] at ``frame``'s origin whose weight ``m g``, ``g = (0, 0, -9.81)`` m/s² in
        world axes, is added to ``wrench``.
    workers : int
        Local worker processes (1: this process). With ``scheduler="local"``, the number of
        Dask workers.
    scheduler : None, "local", str or distributed.Client
        Run the chunks on Dask: ``"local"`` starts a ``LocalCluster``, a string is a scheduler
        address (``"tcp://host:8786"``; workers need stiffkit installed and, with ``out``, the
        folder of ``out`` on a shared filesystem), or pass a ``distributed.Client``.
    chunk_size : int, optional
        Samples per chunk (default: at most 10,000, or 50,000 on a Dask cluster, and at least
        four chunks per worker).
    progress : bool
        Show a progress bar (tqdm if installed) on runs longer than half a second.
    out : str or path-like, optional
        Stream the map to this ``.nc`` (NetCDF, h5netcdf) or ``.zarr`` file: chunks are saved
        to ``<out>.parts/`` as they finish and assembled into ``out`` at the end, with memory
        flat in the number of samples.
    resume : bool
        With ``out``: reuse the chunks already in ``<out>.parts/`` from an interrupted run of
        the same request, and return ``out`` as it is when it already holds this very map.
        False starts over (and overwrites ``out``).
    uncertainty : bool
        Add ``k_min_std`` [N/m] and, with a wrench or payload, ``deflection_std`` [m, rad]: the
        standard deviations from the spec's ``[uncertainty]`` (the identified covariance;
        :mod:`stiffkit.uncertainty.maps`).
    frequencies : bool
        Add the first natural frequency indices [Hz] ``first_frequency`` and
        ``first_frequency_x/_y/_z`` (the lowest along each world axis) of
        :mod:`stiffkit.modal.batch`: the joint springs of ``method`` (``joints`` batched,
        ``vjm`` one :func:`stiffkit.modal` per sample), URDF inertias, the spec's reflected
        armature, ``payload`` as a point mass at the frame's origin.

    Returns
    -------
    xarray.Dataset
        ``q`` (sample, coordinate), ``position`` (sample, axis) [m], ``compliance``
        (sample, row, col), the indices of :func:`stiffkit.indices.scalar_indices` (sample,),
        and ``deflection`` (sample, component) [m, rad] with a wrench or payload; attributes
        name the robot, method, frame, reference frame, spec (source, text, SHA-256), sampler,
        seed and versions (see :mod:`stiffkit.maps.dataset`). With ``out``, the map opened
        lazily from the file.

    Raises
    ------
    InputError, SpecMissing, FrameNotFound, MapMismatch, MissingExtra
        With a message that names what is wrong.
    MapLocked
        Another run is writing ``out`` (the message names its PID).
    DiskFull, NoWorkers
        The disk ran out, or a Dask cluster had no worker for
        :data:`stiffkit.maps.parallel.NO_WORKER_WAIT` s; the finished chunks are kept and the
        same call resumes.

    Examples
    --------
    >>> import stiffkit
    >>> from stiffkit.maps import stiffness_map, SobolSampler
    >>> robot = stiffkit.load_robot("ur5")
    >>> ds = stiffness_map(robot, SobolSampler(256, seed=1), progress=False)
    >>> ds.compliance.shape
    (256, 6, 6)
    """
    from ..methods.joints import joint_compliances

    require("xarray", needed_for="stiffness maps")
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    method = _check_method(method)
    frame = robot.result_frame(frame, method=method)
    joint_compliances(robot)  # SpecMissing before any work
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"workers must be a positive integer, got {workers!r}")
    workers = int(workers)
    sampler = as_sampler(configurations, robot)
    if uncertainty:
        from ..uncertainty.parameters import ComplianceParameters

        ComplianceParameters.of(robot)  # SpecMissing before any work
    kernel = MapKernel(method, frame, _total_wrench(wrench, payload), bool(uncertainty),
                       frequencies=bool(frequencies), payload=float(payload or 0.0))
    recipe = RobotRecipe.from_robot(robot)
    attrs = _attributes(robot, recipe, sampler, kernel, wrench, payload)
    schema = variable_schema(robot, deflection=kernel.wrench is not None,
                             uncertainty=kernel.uncertainty, frequencies=kernel.frequencies)
    schema.update(sampler.extra_variables(robot))

    job = dict(robot=robot, sampler=sampler, kernel=kernel, recipe=recipe, attrs=attrs,
               schema=schema, chunk_size=chunk_size, workers=workers, scheduler=scheduler,
               progress=progress)
    if out is None:
        return _run(store=None, **job)
    out = map_path(out)
    if not out.parent.is_dir():
        raise InputError(f"the folder of out={str(out)!r} does not exist")
    # absolute before any work goes out: workers may run in another directory
    out = Path(os.path.abspath(out))
    with OutputLock(out):  # MapLocked, naming the PID, while another run writes out
        if check_out(out, attrs["map_sha256"], resume=resume) == "load":
            PartStore(out).remove()
            return load_map(out)
        store = PartStore(out)
        try:
            return _run(store=store, resume=resume, **job)
        except (DiskFull, NoWorkers) as exc:
            done, total = store.progress()
            kept = (f"{done} of {total} chunks are finished and kept in {str(store.dir)!r}"
                    if total else "no chunk was computed yet")
            raise type(exc)(f"{exc}; {kept}; {_resume_hint(out)}") from None


def _run(*, robot, sampler, kernel, recipe, attrs, schema, store, chunk_size, workers,
         scheduler, progress, resume: bool = True):
    """Cut the samples into chunks, run those not finished yet (saving each to ``store``
    when there is one), and assemble the map."""
    n = sampler.count(robot)
    recorded = None
    if store is not None:
        old = store.request() if resume else None
        if old is not None and old.get("map_sha256") == attrs["map_sha256"]:
            recorded = old.get("chunk_size")
    size = _chunk_size(n, chunk_size, _parallelism(workers, scheduler), recorded,
                       dask=scheduler is not None)
    chunks = [(i, a, min(a + size, n)) for i, a in enumerate(range(0, n, size))]
    layout = (schema, _dim_sizes(robot), attrs, n, size)
    done: set[int] = set()
    if store is not None:
        request = {"map_sha256": attrs["map_sha256"], "n_samples": n, "chunk_size": size,
                   "n_chunks": len(chunks), "out": str(store.out)}
        done = store.prepare(request, layout, resume=resume)
    todo = [c for c in chunks if c[0] not in done]
    bar = Progress(n, initial=sum(c[2] - c[1] for c in chunks if c[0] in done),
                   enabled=progress, desc=f"map {robot.name} ({kernel.method})")
    runner = _runner(_tasks(todo, recipe, kernel, sampler, store), len(todo), workers,
                     scheduler)
    try:
        arrays = _collect(runner, chunks, n, bar)
    except KeyboardInterrupt as exc:
        if store is not None:
            exc.add_note(f"stiffkit: {len(store.done())} of {len(chunks)} chunks are saved in "
                         f"{store.dir}; call again with the same arguments to resume")
        raise
    finally:
        runner.close()
        bar.close()
    if store is None:
        return build_dataset(arrays, schema, dict(attrs, complete=1))
    return load_map(store.finish(layout, chunks))


def _runner(tasks, n_tasks: int, workers: int, scheduler) -> Generator:
    if scheduler is not None:
        return run_dask(tasks, scheduler, workers)
    if workers > 1 and n_tasks > 1:
        return run_processes(tasks, workers)
    return run_serial(tasks)


def _collect(runner, chunks, n: int, bar: Progress) -> dict[str, np.ndarray]:
    """Consume the finished chunks; returns the arrays (n, ...) of those returned in memory."""
    arrays: dict[str, np.ndarray] = {}
    for index, result in runner:
        _, start, stop = chunks[index]
        if result is not None:
            if not arrays:
                arrays = {k: np.empty((n,) + v.shape[1:]) for k, v in result.items()}
            for k, v in result.items():
                arrays[k][start:stop] = v
        bar.update(stop - start)
        _after_chunk(index)
    return arrays
