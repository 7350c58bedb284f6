"""The chunks of a map being computed: ``<out>.parts/``, for resuming after an interruption.

For a NetCDF map each finished chunk is an ``.npz`` file, written to a temporary name and
renamed (a killed process never leaves half a chunk), merged into the file at the end. For a
Zarr map the workers write straight into ``<out>.parts/store.zarr`` — one Zarr chunk per map
chunk, so writers never share a file — and then create a marker file; at the end the store is
marked complete and renamed, with nothing to merge.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import IncompleteMap, MapError, MapMismatch
from .files import (
    _resume_hint,
    create_zarr_store,
    finish_zarr_store,
    no_space,
    parts_dir,
    remove_on_error,
    replace,
    write_map,
    write_zarr_region,
)

__all__ = ["ChunkSink", "PartStore", "write_part"]


@dataclass(frozen=True)
class ChunkSink:
    """Where a worker saves one finished chunk.

    Attributes
    ----------
    kind : str
        ``"npz"``: a part file ``path`` (for NetCDF maps, merged at the end); ``"zarr"``: rows
        ``start ..`` of the store ``path``, then the empty file ``marker`` that marks it done.
    token : str or None
        Identifies the store's creation (workers keep it open between chunks).
    """

    kind: str
    path: str
    start: int = 0
    marker: str | None = None
    token: str | None = None

    def write(self, arrays: dict[str, np.ndarray]) -> None:
        """Save the chunk (raises :class:`DiskFull` naming the file when the disk is full)."""
        with no_space(self.path):
            if self.kind == "npz":
                write_part(self.path, arrays)
            else:
                write_zarr_region(Path(self.path), self.start, arrays, self.token)
                _atomic_write_text(Path(str(self.marker)), "")


class PartStore:
    """The finished chunks of a map being computed, in ``<out>.parts/``.

    ``request.json`` identifies the request (``map_sha256``) and the chunking. For a NetCDF map
    each finished chunk ``i`` is ``chunk_<i>.npz`` (written to a temporary name and renamed),
    merged into ``out`` at the end. For a Zarr map the workers write straight into
    ``store.zarr`` (one Zarr chunk per map chunk, so writers never share a file) and then
    create ``chunk_<i>.done``; at the end the store is marked complete and renamed to ``out``.
    """

    REQUEST = "request.json"

    def __init__(self, out: Path):
        self.out = Path(out)
        self.dir = parts_dir(self.out)
        self.kind = "zarr" if self.out.suffix.lower() == ".zarr" else "npz"
        self.store = self.dir / "store.zarr"
        self._token: str | None = None

    def chunk_path(self, index: int) -> Path:
        """The file whose presence says chunk ``index`` is finished."""
        return self.dir / f"chunk_{index:06d}.{'done' if self.kind == 'zarr' else 'npz'}"

    def sink(self, index: int, start: int) -> ChunkSink:
        """Where the worker of chunk ``index`` (samples ``start ..``) saves it."""
        if self.kind == "npz":
            return ChunkSink("npz", str(self.chunk_path(index)))
        token = (self.request() or {}).get("token") if self._token is None else self._token
        self._token = token
        return ChunkSink("zarr", str(self.store), start, str(self.chunk_path(index)), token)

    def request(self) -> dict | None:
        try:
            return json.loads((self.dir / self.REQUEST).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def done(self) -> set[int]:
        """Indices of the finished chunks."""
        if not self.dir.is_dir():
            return set()
        out = set()
        for p in self.dir.glob(f"chunk_*{self.chunk_path(0).suffix}"):
            try:
                out.add(int(p.stem.split("_")[1]))
            except (IndexError, ValueError):
                continue
        return out

    def progress(self) -> tuple[int, int]:
        req = self.request() or {}
        return len(self.done()), int(req.get("n_chunks", 0))

    def prepare(self, request: dict, layout: tuple, *, resume: bool) -> set[int]:
        """Create or check the folder; returns the chunks already finished (empty unless
        resuming the same request). ``layout`` is ``(schema, dims, attrs, n, chunk_rows)``."""
        if self.dir.exists() and (not resume or self.request() is None
                                  or (self.kind == "zarr" and not self.store.is_dir())):
            shutil.rmtree(self.dir)  # starting over, or a folder no chunk was saved in
        if self.dir.is_dir():
            old = self.request() or {}
            if old.get("map_sha256") != request["map_sha256"]:
                raise MapMismatch(
                    f"{str(self.dir)!r} holds finished chunks of a different map (another robot, "
                    "spec, method, frame, load or sampler); delete that folder, choose another "
                    "out, or pass resume=False (CLI: --no-resume) to start over"
                )
            if old.get("chunk_size") != request["chunk_size"]:
                raise MapMismatch(
                    f"the chunks in {str(self.dir)!r} were computed with chunk_size="
                    f"{old.get('chunk_size')}, not {request['chunk_size']}; pass "
                    f"chunk_size={old.get('chunk_size')} (or leave it None) to resume"
                )
            for stale in self.dir.glob(".*.tmp"):
                stale.unlink(missing_ok=True)  # left by a killed writer
            self._token = old.get("token")
            return {i for i in self.done() if i < request["n_chunks"]}
        with no_space(self.dir):
            self.dir.mkdir(parents=True)
            if self.kind == "zarr":
                create_zarr_store(self.store, *layout)
            request = dict(request, token=uuid.uuid4().hex)
            _atomic_write_text(self.dir / self.REQUEST, json.dumps(request, indent=1))
        self._token = request["token"]
        return set()

    def read(self, index: int, names: Iterable[str], rows: int) -> dict[str, np.ndarray]:
        """The arrays of a finished NetCDF-map chunk."""
        path = self.chunk_path(index)
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {name: z[name] for name in names}
        except (OSError, KeyError, ValueError) as exc:
            path.unlink(missing_ok=True)
            raise IncompleteMap(
                f"chunk {index} in {str(self.dir)!r} was unreadable ({exc}) and has been "
                f"removed; {_resume_hint(self.out)}") from None
        if any(len(a) != rows for a in arrays.values()):
            path.unlink(missing_ok=True)
            raise IncompleteMap(f"chunk {index} in {str(self.dir)!r} had the wrong size and "
                                f"has been removed; {_resume_hint(self.out)}")
        return arrays

    def finish(self, layout: tuple, chunks: list[tuple[int, int, int]]) -> Path:
        """Assemble ``out`` from the finished chunks and remove the folder.

        Refuses (:class:`IncompleteMap`) when a chunk is missing, and (:class:`MapError`) when
        the folder is no longer the one this run prepared: a map is never declared complete
        over chunks this run did not see finished.
        """
        schema, dims, attrs, n, chunk_rows = layout
        token = (self.request() or {}).get("token")
        if self._token is not None and token != self._token:
            raise MapError(f"{str(self.dir)!r} was replaced while this map ran (another "
                           "writer?); its chunks are not this run's, so the map was not "
                           f"assembled; {_resume_hint(self.out)}")
        missing = sorted({i for i, _, _ in chunks} - self.done())
        if missing:
            raise IncompleteMap(
                f"{len(missing)} of {len(chunks)} chunks are missing from {str(self.dir)!r} "
                f"(chunk {missing[0]} first), so the map was not assembled; "
                f"{_resume_hint(self.out)}", done=len(chunks) - len(missing), total=len(chunks))
        if self.kind == "zarr":
            with no_space(self.out):
                finish_zarr_store(self.store)
                replace(self.store, self.out)
        else:
            blocks = ((start, self.read(i, schema, stop - start)) for i, start, stop in chunks)
            write_map(self.out, schema, dims, attrs, n, chunk_rows, blocks)
        self.remove()
        return self.out

    def remove(self) -> None:
        if self.dir.exists():
            shutil.rmtree(self.dir)


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with remove_on_error(tmp):
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)


def write_part(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> None:
    """Write one chunk's arrays to ``path`` (``.npz``) atomically: temp file, then rename
    (the temp file is removed when the write fails)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with remove_on_error(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]
        os.replace(tmp, path)
