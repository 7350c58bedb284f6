"""Where the chunks run: in this process, on local processes, or on a Dask cluster.

Each chunk is a :class:`ChunkTask` — small and picklable: the robot's :class:`RobotRecipe`, the
sampler and the sample range (or the configurations themselves when they were given as an
array), the kernel, and, when the map streams to disk, where the worker saves the chunk.
Workers rebuild the robot once per process (:func:`~stiffkit.maps.recipe.robot_from_recipe`)
and compute with the same kernel as the serial run, so every back-end gives the same numbers.

The runners yield ``(index, arrays or None)`` as chunks finish, with at most a few chunks in
flight per worker, so memory stays flat in the number of samples.

Local worker processes never outlive the process that started them, however it ends (a
SIGKILL included): on Linux the kernel kills them when it dies (``prctl(PR_SET_PDEATHSIG)``),
and everywhere a watchdog thread ends them within a second once their parent is gone. They
ignore Ctrl-C, which the terminal sends to the whole process group: the parent stops
handing out chunks and lets the running ones finish and be saved.

On a Dask cluster with no worker left the map warns (:class:`NoWorkerWarning`) that it waits
:data:`NO_WORKER_WAIT` seconds for one to join, then stops with :class:`NoWorkers`; the chunks
finished before are kept.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import signal
import sys
import threading
import time
import uuid
import warnings
from collections.abc import Generator, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

import numpy as np

from .._optional import require
from ..errors import InputError, JointLimitWarning
from .compute import MapKernel, compute_block
from .errors import NoWorkers, NoWorkerWarning
from .parts import ChunkSink
from .recipe import RobotRecipe, robot_from_recipe
from .samplers import Sampler

__all__ = ["ChunkTask", "run_chunk", "run_serial", "run_processes", "run_dask", "dask_client",
           "local_cluster", "NO_WORKER_WAIT"]

#: How long a map waits for a Dask worker to join when its cluster has none [s].
NO_WORKER_WAIT = 120.0
#: How often a Dask map looks for workers while no chunk finishes [s].
WORKER_CHECK = 1.0
#: How often a local worker process checks that its parent is alive [s].
PARENT_CHECK = 1.0
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>

#: What a runner yields: ``(chunk index, arrays or None when the worker wrote them)``.
Results = Generator[tuple[int, dict | None], None, None]


@dataclass(frozen=True, eq=False)
class ChunkTask:
    """One chunk of a map.

    Attributes
    ----------
    index : int
        Chunk number.
    start, stop : int
        Sample range ``start .. stop-1``.
    recipe : RobotRecipe
        How to rebuild the robot.
    kernel : MapKernel
        Method, frame and wrench.
    sampler : Sampler or None
        Draws the configurations (None when ``q`` is given).
    q : ndarray (stop - start, nq) or None
        The configurations, when the map was given an array.
    sink : ChunkSink or None
        Where to save the chunk; None returns the arrays instead.
    extra : dict of str to ndarray, optional
        The sampler's extra variables for these samples (:meth:`Sampler.extra_block`), when
        the map was given an array sampler.
    """

    index: int
    start: int
    stop: int
    recipe: RobotRecipe
    kernel: MapKernel
    sampler: Sampler | None = None
    q: np.ndarray | None = None
    sink: ChunkSink | None = None
    extra: dict | None = None


def run_chunk(task: ChunkTask) -> tuple[int, dict | None]:
    """Compute one chunk (in whatever process runs it); write it or return its arrays."""
    robot = robot_from_recipe(task.recipe)
    if task.q is not None:
        q = task.q
    elif task.sampler is None:  # pragma: no cover - built by stiffness_map, never so
        raise InputError("a chunk needs a sampler or configurations")
    else:
        with warnings.catch_warnings():  # the caller already warned about limits once
            warnings.simplefilter("ignore", JointLimitWarning)
            q = task.sampler.block(robot, task.start, task.stop)
    arrays = compute_block(robot, q, task.kernel)
    if task.extra:
        arrays.update(task.extra)
    elif task.sampler is not None:
        arrays.update(task.sampler.extra_block(robot, task.start, task.stop))
    if task.sink is not None:
        task.sink.write(arrays)
        return task.index, None
    return task.index, arrays


def run_serial(tasks: Iterable[ChunkTask]) -> Results:
    """Chunks one after the other in this process."""
    for task in tasks:
        yield run_chunk(task)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, owned by someone else
        return True
    return True


def _watch(parent: int, driver: int) -> None:
    while os.getppid() == parent and (driver == parent or _alive(driver)):
        time.sleep(PARENT_CHECK)
    os._exit(1)


def _worker_init(driver: int) -> None:
    """Initializer of every local worker process: end with the map's process ``driver`` (the
    kernel's parent-death signal on Linux, a watchdog thread everywhere; with the forkserver
    start method the parent is the fork server, which ends with the driver), leave Ctrl-C and
    SIGTERM to the driver, and report a file-size limit as an error, not a kill."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, inherited by fork
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead (Python's own default)
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL),
                                                    0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog serves
            pass
    if os.getppid() != parent or not _alive(driver):  # gone before the signal was armed
        os._exit(1)
    threading.Thread(target=_watch, args=(parent, driver), daemon=True,
                     name="stiffkit-parent-watch").start()


def run_processes(tasks: Iterable[ChunkTask], workers: int) -> Results:
    """Chunks on ``workers`` local processes (``concurrent.futures.ProcessPoolExecutor``) that
    end with this process (see the module docstring)."""
    it = iter(tasks)
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                               initargs=(os.getpid(),))
    pending: set = set()
    try:
        for task in itertools.islice(it, 2 * workers):
            pending.add(pool.submit(run_chunk, task))
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                result = fut.result()
                nxt = next(it, None)
                if nxt is not None:
                    pending.add(pool.submit(run_chunk, nxt))
                yield result
    finally:
        for fut in pending:
            fut.cancel()
        pool.shutdown(wait=True, cancel_futures=True)


def local_cluster(n_workers: int, **kwargs):
    """A ``distributed.LocalCluster`` of ``n_workers`` single-threaded worker processes, tuned
    for maps.

    Dask starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which turns off glibc's
    adaptive mmap threshold: every large temporary array of a chunk is then a fresh ``mmap``
    and its pages are faulted in again, which costs maps about 30-40 % of their throughput.
    This cluster leaves the variable unset (the glibc default). For a cluster of your own, set
    the Dask config ``distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_: null`` before
    starting its workers. ``kwargs`` go to ``LocalCluster``.
    """
    dask = require("dask", needed_for="running maps on a Dask cluster")
    distributed = require("distributed", needed_for="running maps on a Dask cluster")
    options = dict(n_workers=n_workers, threads_per_worker=1, processes=True,
                   dashboard_address=None)
    options.update(kwargs)
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                          "distributed.worker.profile.enabled": False}):
        return distributed.LocalCluster(**options)


def dask_client(scheduler, workers: int):
    """A ``distributed.Client`` for ``scheduler`` and whether this call owns (must close) it.

    ``scheduler`` is ``"local"`` (a new :func:`local_cluster` of ``workers`` single-threaded
    processes, or one per CPU when ``workers`` is 1), a scheduler address
    (``"tcp://host:8786"``), a ``distributed.Client`` or a cluster object.
    """
    distributed = require("distributed", needed_for="running maps on a Dask cluster")
    if isinstance(scheduler, distributed.Client):
        return scheduler, None
    if isinstance(scheduler, str) and scheduler == "local":
        cluster = local_cluster(workers if workers > 1 else (os.cpu_count() or 1))
        return distributed.Client(cluster), cluster
    if isinstance(scheduler, str):
        try:
            return distributed.Client(scheduler, timeout="20s"), None
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
    if hasattr(scheduler, "scheduler_address"):  # a cluster object
        return distributed.Client(scheduler), None
    raise InputError(
        f"scheduler must be 'local', a scheduler address or a distributed.Client, got "
        f"{scheduler!r}"
    )


class _WorkerWatch:
    """Notices a Dask cluster without workers: warns once, then raises after a wait."""

    def __init__(self, client):
        self.client = client
        self.since: float | None = None

    def check(self) -> None:
        if self.client.nthreads():
            self.since = None
            return
        address = getattr(self.client.scheduler, "address", None) or "the scheduler"
        now = time.monotonic()
        if self.since is None:
            self.since = now
            warnings.warn(NoWorkerWarning(
                f"the Dask cluster at {address} has no worker left; waiting up to "
                f"{NO_WORKER_WAIT:g} s for one to join (finished chunks are kept)"),
                stacklevel=2)
        elif now - self.since >= NO_WORKER_WAIT:
            raise NoWorkers(f"the Dask cluster at {address} has had no worker for "
                            f"{NO_WORKER_WAIT:g} s, so the map stopped")


def run_dask(tasks: Iterable[ChunkTask], scheduler, workers: int) -> Results:
    """Chunks on a Dask cluster (see :func:`dask_client`); raises :class:`NoWorkers` when the
    cluster has had no worker for :data:`NO_WORKER_WAIT` seconds (warning when it starts)."""
    distributed = require("distributed", needed_for="running maps on a Dask cluster")
    client, cluster = dask_client(scheduler, workers)
    owned = cluster is not None or not isinstance(scheduler, distributed.Client)
    tag = uuid.uuid4().hex[:8]
    it = iter(tasks)
    pending: set = set()
    watch = _WorkerWatch(client)
    try:
        slots = 2 * max(1, sum(client.nthreads().values()))

        def submit(task: ChunkTask) -> None:
            pending.add(client.submit(run_chunk, task, key=f"stiffkit-map-{tag}-{task.index}",
                                      pure=False))

        for task in itertools.islice(it, slots):
            submit(task)
        while pending:
            try:
                done, _ = distributed.wait(pending, timeout=WORKER_CHECK,
                                           return_when="FIRST_COMPLETED")
            except TimeoutError:
                watch.check()
                continue
            watch.since = None
            for fut in done:
                result = fut.result()
                pending.discard(fut)
                fut.release()
                nxt = next(it, None)
                if nxt is not None:
                    submit(nxt)
                yield result
    finally:
        if pending:
            client.cancel(list(pending))
        if owned:
            client.close()
        if cluster is not None:
            cluster.close()
