"""Errors of the workspace maps (all :class:`~stiffkit.errors.StiffkitError` subclasses)."""

from __future__ import annotations

from ..errors import InputError, StiffkitError

__all__ = ["MapError", "NotAMap", "IncompleteMap", "UnknownIndex", "MapMismatch", "MapLocked",
           "DiskFull", "NoWorkers", "NoWorkerWarning"]


class MapError(StiffkitError):
    """A stiffness map cannot be computed, written or read."""


class NotAMap(MapError):
    """A file is not a stiffkit stiffness map (wrong extension, not NetCDF/Zarr, no marker)."""


class IncompleteMap(MapError):
    """A map was interrupted before it finished; the message says how to resume it."""

    def __init__(self, message: str, *, done: int | None = None, total: int | None = None):
        super().__init__(message)
        self.done = done
        self.total = total


class MapMismatch(MapError):
    """An existing map or set of finished chunks belongs to a different request."""


class UnknownIndex(MapError, InputError):
    """An index name that the map does not hold; the message lists the valid names."""


class MapLocked(MapError):
    """Another process is writing the same map (``out``); ``pid`` is its process id (or None)."""

    def __init__(self, message: str, *, pid: int | None = None):
        super().__init__(message)
        self.pid = pid


class DiskFull(MapError):
    """The disk (or a file-size limit) ran out while a map was written; the chunks finished
    before are kept in ``<out>.parts/`` and the same call resumes once there is room."""


class NoWorkers(MapError):
    """A Dask cluster had no worker for longer than the map waits for one; the chunks finished
    before are kept in ``<out>.parts/``."""


class NoWorkerWarning(UserWarning):
    """A Dask cluster has no worker left; the map waits
    :data:`stiffkit.maps.parallel.NO_WORKER_WAIT` seconds for one to join."""
