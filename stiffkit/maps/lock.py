"""One writer per map: an exclusive lock on ``out`` and its ``<out>.parts/`` for a whole run.

:func:`stiffness_map` (and :func:`save_map`) hold ``<out>.lock`` from the first look at
``out`` until the map is assembled (or the run stops). The lock is an advisory ``flock`` on
that file, which holds the PID of the process that owns it; the kernel releases it when that
process ends, however it ends (SIGKILL included), so a killed run never leaves a stale lock. A
second run on the same ``out`` is refused at once with :class:`MapLocked` naming the holder's
PID.

Only the process that drives a map holds the lock: local worker processes and Dask workers
write their chunks into ``<out>.parts/`` under the driver's lock.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from .errors import MapLocked

__all__ = ["OutputLock", "lock_path"]

try:  # POSIX
    import fcntl

    def _try_lock(fd: int) -> bool:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True
except ImportError:  # pragma: no cover - Windows
    import msvcrt

    def _try_lock(fd: int) -> bool:
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True


def lock_path(out: Path) -> Path:
    """The lock file of a map: ``<out>.lock`` beside it."""
    return out.with_name(out.name + ".lock")


def _holder(fd: int) -> str:
    """The PID written in a lock file held by another process (it may be writing it now)."""
    for _ in range(20):
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 64).decode("ascii", "replace").strip()
        if text.isdigit():
            return text
        time.sleep(0.05)
    return "unknown"


class OutputLock:
    """``with OutputLock(out):`` — the run owns ``out`` and ``<out>.parts/`` inside the block.

    Raises
    ------
    MapLocked
        Another process holds the lock; the message names its PID.
    """

    def __init__(self, out: Path):
        self.out = Path(out)
        self.path = lock_path(self.out)
        self._fd: int | None = None

    def acquire(self) -> OutputLock:
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            if not _try_lock(fd):
                pid = _holder(fd)
                os.close(fd)
                raise MapLocked(
                    f"{str(self.out)!r} is being written by another stiffkit map run (PID "
                    f"{pid}, lock {str(self.path)!r}); wait for it to finish or stop it, or "
                    "choose another out", pid=int(pid) if pid.isdigit() else None)
            try:  # the file may have been removed by its last owner between open and lock
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)  # while still held: no one locks a removed file
        finally:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> OutputLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
