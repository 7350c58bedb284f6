"""Map files: NetCDF (h5netcdf) and Zarr, written atomically, read with checks.

A map is written under a temporary name, its ``complete`` attribute is set last, and it is
renamed into place, so ``out`` is either a whole map or absent. :func:`load_map` refuses files
that are not stiffkit maps or are incomplete, with a message that says how to resume.

A full disk (``ENOSPC``, a quota, or a file-size limit: ``EFBIG``) raises :class:`DiskFull`
naming the file. HDF5 fails badly when a write runs out of room (its C error stack on stderr,
and h5py may crash when it frees the half-written file), so a NetCDF map reserves its whole
size with ``posix_fallocate`` before HDF5 writes any data: the disk runs out in that one
Python call, or not at all.
"""

from __future__ import annotations

import errno
import os
import shutil
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .._optional import require
from ..errors import InputError, MissingExtra
from .dataset import FORMAT_VERSION, SUFFIXES
from .errors import DiskFull, IncompleteMap, MapError, MapMismatch, NotAMap

__all__ = ["map_path", "parts_dir", "write_map", "save_map", "load_map", "check_out",
           "create_zarr_store", "write_zarr_region", "finish_zarr_store", "replace",
           "no_space", "remove_on_error"]

#: errno values that mean "no room to write": a full disk, a quota, a file-size limit.
NO_SPACE_ERRNOS = frozenset(e for e in (errno.ENOSPC, errno.EFBIG, getattr(errno, "EDQUOT", None))
                            if e is not None)


# ------------------------------------------------------------------------------ paths
def map_path(path) -> Path:
    """``path`` as a :class:`Path` with a valid suffix (``.nc`` or ``.zarr``)."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise InputError(
            f"map file {str(p)!r} must end in .nc (NetCDF) or .zarr (Zarr store), got "
            f"{p.suffix or 'no suffix'!r}"
        )
    return p


def parts_dir(path: Path) -> Path:
    """The folder of finished chunks of a map being computed: ``<path>.parts``."""
    return path.with_name(path.name + ".parts")


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


@contextmanager
def no_space(path):
    """Turn an ``OSError`` that means "no room" (:data:`NO_SPACE_ERRNOS`) into
    :class:`DiskFull` naming ``path``; other errors pass unchanged."""
    try:
        yield
    except OSError as exc:
        if exc.errno not in NO_SPACE_ERRNOS:
            raise
        why = os.strerror(exc.errno)
        raise DiskFull(f"no space left writing {str(path)!r} ({why})") from None


@contextmanager
def remove_on_error(tmp: Path):
    """Remove the temporary file ``tmp`` when the block fails (a half-written file takes the
    room a full disk needs back)."""
    try:
        yield
    except BaseException:
        try:
            _remove(tmp)
        except OSError:
            pass
        raise


def _is_zarr_store(path: Path) -> bool:
    return path.is_dir() and any((path / n).exists() for n in ("zarr.json", ".zgroup", ".zattrs"))


# ------------------------------------------------------------------------------ writing
def _rows(arrays: dict[str, np.ndarray]) -> int:
    return len(next(iter(arrays.values())))


def netcdf_size_bound(schema, dims, attrs, n: int, chunk_rows: int) -> int:
    """An upper bound of the size [bytes] of a NetCDF map: its float64 data plus HDF5's
    metadata (measured here: about 55 KiB, plus 60-400 bytes per variable and chunk, plus the
    attributes; the bound allows 1 MiB, 1 KiB per variable and chunk, four times the
    attributes' text)."""
    data = sum(8 * n * int(np.prod([dims[d] for d in vdims[1:]], dtype=np.int64))
               for vdims, _ in schema.values())
    chunks = len(schema) * -(-n // max(1, min(chunk_rows, n)))
    text = sum(len(str(v)) for v in attrs.values()) + sum(
        len(str(v)) for _, vattrs in schema.values() for v in vattrs.values())
    return int(data + 2**20 + 1024 * chunks + 4 * text)


def _reserve(path: Path, size: int) -> None:
    """Make ``path`` at least ``size`` bytes long with its blocks allocated (raises the
    ``OSError`` of a full disk or a file-size limit here, in Python). HDF5 appends after its
    own end of allocation and truncates the file to it on close, so the reserve is given back.
    """
    if not hasattr(os, "posix_fallocate"):  # pragma: no cover - macOS, Windows
        return
    fd = os.open(path, os.O_RDWR)
    try:
        os.posix_fallocate(fd, 0, size)
    except OSError as exc:
        if exc.errno in NO_SPACE_ERRNOS:
            raise
        # EINVAL/EOPNOTSUPP: a filesystem that cannot reserve; HDF5 then meets the disk itself
    finally:
        os.close(fd)


def _write_netcdf(tmp: Path, schema, dims, attrs, n: int, chunk_rows: int,
                  blocks: Iterable[tuple[int, dict]]) -> None:
    h5netcdf = require("h5netcdf", needed_for="writing NetCDF maps")
    require("h5py", needed_for="writing NetCDF maps")
    with h5netcdf.File(tmp, "w") as f:  # the layout only: a few KiB
        f.dimensions = dict({"sample": n}, **{d: dims[d] for d in dims})
        for name, (vdims, vattrs) in schema.items():
            shape = (n,) + tuple(dims[d] for d in vdims[1:])
            var = f.create_variable(name, vdims, dtype="f8",
                                    chunks=(max(1, min(chunk_rows, n)),) + shape[1:])
            for k, v in vattrs.items():
                var.attrs[k] = v
    _reserve(tmp, netcdf_size_bound(schema, dims, attrs, n, chunk_rows))
    with h5netcdf.File(tmp, "r+") as f:
        for start, arrays in blocks:
            stop = start + _rows(arrays)
            for name in schema:
                f.variables[name][start:stop] = arrays[name]
        for k, v in attrs.items():  # the 'complete' marker is among these, written last
            f.attrs[k] = v


def _zarr():
    zarr = require("zarr", needed_for="Zarr maps")
    if int(zarr.__version__.split(".")[0]) < 3:
        raise MissingExtra(f"Zarr maps need zarr >= 3 (found {zarr.__version__}): "
                           'pip install -U "zarr>=3"')
    return zarr


def _json_attr(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def create_zarr_store(path: Path, schema, dims, attrs, n: int, chunk_rows: int) -> None:
    """An empty Zarr store with every variable of the map (uncompressed, ``chunk_rows``
    samples per Zarr chunk, so chunks written by different processes never share a file) and
    ``complete = 0``."""
    zarr = _zarr()
    group = zarr.open_group(str(path), mode="w")
    for name, (vdims, vattrs) in schema.items():
        shape = (n,) + tuple(dims[d] for d in vdims[1:])
        arr = group.create_array(name, shape=shape, chunks=(max(1, min(chunk_rows, n)),)
                                 + shape[1:], dtype="f8", compressors=None, fill_value=np.nan,
                                 dimension_names=vdims)
        arr.attrs.update({k: _json_attr(v) for k, v in vattrs.items()})
    group.attrs.update({k: _json_attr(v) for k, v in attrs.items() if k != "complete"})
    group.attrs["complete"] = 0


_OPEN_STORES: dict[tuple[str, str], dict] = {}


def _raw_chunk_layout(array_dir: Path) -> tuple[int, tuple[int, ...], int] | None:
    """``(chunk_rows, chunk_shape, rows)`` when an array's chunks are plain files we may write
    ourselves, else None (``rows``: the array's length along samples).

    That is the Zarr v3 layout :func:`create_zarr_store` makes: a regular chunk grid split
    along samples only, the default ``/`` chunk key encoding, float64 and the single ``bytes``
    codec (little endian) with no storage transformer. A chunk is then the file
    ``c/<i>/0/...`` holding its C-order little-endian values, edge chunks padded with the fill
    value (Zarr v3 specification, "regular" grid and "bytes" codec).
    """
    import json

    try:
        meta = json.loads((array_dir / "zarr.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    grid = meta.get("chunk_grid", {})
    shape = tuple(meta.get("shape", ()))
    chunks = tuple(grid.get("configuration", {}).get("chunk_shape", ()))
    key = meta.get("chunk_key_encoding", {})
    plain = (
        meta.get("zarr_format") == 3 and meta.get("data_type") == "float64"
        and grid.get("name") == "regular" and len(chunks) == len(shape) >= 1
        and chunks[1:] == shape[1:]
        and key.get("name") == "default" and key.get("configuration", {}).get("separator") == "/"
        and meta.get("codecs") == [{"name": "bytes", "configuration": {"endian": "little"}}]
        and not meta.get("storage_transformers") and meta.get("fill_value") == "NaN"
    )
    return (int(chunks[0]), chunks, int(shape[0])) if plain else None


def _write_raw_chunk(array_dir: Path, index: int, chunk_shape: tuple[int, ...],
                     values: np.ndarray) -> None:
    """Chunk ``index`` of a plain-layout array (see :func:`_raw_chunk_layout`), atomically."""
    data = np.ascontiguousarray(values, dtype="<f8")
    if data.shape != chunk_shape:  # the last chunk: padded with the fill value
        full = np.full(chunk_shape, np.nan, dtype="<f8")
        full[: len(data)] = data
        data = full
    path = array_dir.joinpath("c", str(index), *(["0"] * (len(chunk_shape) - 1)))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with remove_on_error(tmp):
        with open(tmp, "wb") as fh:
            fh.write(memoryview(data).cast("B"))
        os.replace(tmp, path)


def write_zarr_region(path: Path, start: int, arrays: dict[str, np.ndarray],
                      token: str | None = None) -> None:
    """Write one block of samples ``start ..`` into an existing store (see
    :func:`create_zarr_store`). With a ``token`` naming this very store (it changes when the
    store is created anew), what was learnt about the store is kept for the next block of
    this process.

    A block that is exactly one Zarr chunk of arrays in the plain layout of
    :func:`_raw_chunk_layout` is written as chunk files directly (about 4x faster than
    Zarr's own write path, measured 21 ms against 5 ms for 10,000 UR5 samples); anything
    else goes through Zarr.
    """
    key = (str(path), token or "")
    opened = _OPEN_STORES.get(key) if token else None
    if opened is None:
        opened = {name: _raw_chunk_layout(Path(path) / name) for name in arrays}
        if token:
            if len(_OPEN_STORES) > 8:
                _OPEN_STORES.clear()
            _OPEN_STORES[key] = opened
    rows = _rows(arrays)
    stop = start + rows
    zarr_arrays = None
    for name, values in arrays.items():
        layout = opened.get(name)
        if layout is not None:
            chunk_rows, chunk_shape, length = layout
            # exactly one chunk: a whole one, or the last one (padded)
            if start % chunk_rows == 0 and (rows == chunk_rows or
                                            (rows < chunk_rows and stop == length)):
                _write_raw_chunk(Path(path) / name, start // chunk_rows, chunk_shape, values)
                continue
        if zarr_arrays is None:
            zarr_arrays = _zarr().open_group(str(path), mode="r+")
        zarr_arrays[name][start:stop] = values



def finish_zarr_store(path: Path) -> None:
    """Mark a store complete (the last write: a store without it is never taken as whole)."""
    _zarr().open_group(str(path), mode="r+").attrs["complete"] = 1


def replace(src: Path, dst: Path) -> None:
    """Move a finished file or store into place (removing what was there)."""
    if dst.exists():
        _remove(dst)
    os.replace(src, dst)


def write_map(path: Path, schema, dims, attrs, n: int, chunk_rows: int,
              blocks: Iterable[tuple[int, dict]]) -> Path:
    """Write a map from ``(start, arrays)`` blocks (in order) under a temporary name, then
    rename it to ``path``. Memory use is one block."""
    path = map_path(path)
    attrs = dict(attrs, complete=1)
    for stale in path.parent.glob(f".{path.name}.tmp-*"):  # left by a killed writer
        _remove(stale)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with no_space(path):
            if path.suffix.lower() == ".nc":
                _write_netcdf(tmp, schema, dims, attrs, n, chunk_rows, blocks)
            else:
                create_zarr_store(tmp, schema, dims, attrs, n, chunk_rows)
                for start, arrays in blocks:
                    write_zarr_region(tmp, start, arrays)
                finish_zarr_store(tmp)
            replace(tmp, path)
    finally:
        if tmp.exists():
            _remove(tmp)
    return path


def save_map(ds, path, *, chunk_rows: int = 10_000) -> Path:
    """Save a map (from :func:`stiffkit.maps.stiffness_map`) to ``.nc`` or ``.zarr``.

    The file is written under a temporary name and renamed, so it is complete or absent.
    Raises :class:`MapLocked` while a :func:`stiffness_map` run writes ``path``, and
    :class:`DiskFull` when the disk runs out (nothing is left behind).
    """
    path = map_path(path)
    if "stiffkit_map" not in ds.attrs:
        raise NotAMap("the dataset is not a stiffkit map (no 'stiffkit_map' attribute)")
    schema = {name: (tuple(ds[name].dims), dict(ds[name].attrs)) for name in ds.data_vars}
    dims = {d: int(s) for d, s in ds.sizes.items() if d != "sample"}
    n = int(ds.sizes["sample"])

    def blocks() -> Iterator[tuple[int, dict]]:
        for a in range(0, n, chunk_rows):
            part = ds.isel(sample=slice(a, a + chunk_rows))
            yield a, {name: np.asarray(part[name].values) for name in schema}

    attrs = {k: v for k, v in ds.attrs.items() if k != "complete"}
    from .lock import OutputLock

    with OutputLock(path):  # not over a map that a stiffness_map run is writing
        return write_map(path, schema, dims, attrs, n, chunk_rows, blocks())


# ------------------------------------------------------------------------------ reading
def _resume_hint(path: Path) -> str:
    return (
        f"resume it by calling stiffkit.maps.stiffness_map(..., out={str(path)!r}) again with "
        "the same arguments (resume=True is the default), or by rerunning the same "
        f"`stiffkit map ... --out {path}` command"
    )


def load_map(path, *, lazy: bool = True):
    """Open a map saved by :func:`stiffness_map` or :func:`save_map`.

    Parameters
    ----------
    path : str or path-like
        A ``.nc`` file or a ``.zarr`` store.
    lazy : bool
        True (default): arrays are read from disk when used (``.load()`` reads them all);
        False: read everything into memory and close the file.

    Raises
    ------
    IncompleteMap
        The map was interrupted (its chunks are in ``<path>.parts``) or lacks the ``complete``
        marker; the message says how to resume it.
    NotAMap
        The file does not exist, has another suffix, is not NetCDF/Zarr, or was not written by
        stiffkit.
    """
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise NotAMap(f"{str(p)!r} is not a stiffkit map: a map ends in .nc or .zarr")
    parts = parts_dir(p)
    if not p.exists():
        if parts.is_dir():
            from .parts import PartStore

            store = PartStore(p)
            done, total = store.progress()
            raise IncompleteMap(
                f"map {str(p)!r} is incomplete: {done} of {total} chunks are computed in "
                f"{str(parts)!r}; {_resume_hint(p)}", done=done, total=total)
        raise NotAMap(f"no stiffness map at {str(p)!r} (file not found)")
    xr = require("xarray", needed_for="reading stiffness maps")
    try:
        if p.suffix.lower() == ".nc":
            require("h5netcdf", needed_for="reading NetCDF maps")
            ds = xr.open_dataset(p, engine="h5netcdf")
        else:
            require("zarr", needed_for="reading Zarr maps")
            ds = xr.open_dataset(p, engine="zarr", consolidated=False, chunks=None)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise NotAMap(f"{str(p)!r} is not a readable {p.suffix} map: {exc}") from None
    if "stiffkit_map" not in ds.attrs:
        ds.close()
        raise NotAMap(
            f"{str(p)!r} is not a stiffkit map (it has no 'stiffkit_map' attribute; maps are "
            "written by stiffkit.maps.stiffness_map or save_map)"
        )
    if int(ds.attrs.get("complete", 0)) != 1:
        ds.close()
        raise IncompleteMap(f"map {str(p)!r} is incomplete (no 'complete' marker); "
                            + _resume_hint(p))
    if int(ds.attrs["stiffkit_map"]) > FORMAT_VERSION:
        ds.close()
        raise NotAMap(f"{str(p)!r} is a stiffkit map of format {ds.attrs['stiffkit_map']}, "
                      f"newer than this stiffkit reads ({FORMAT_VERSION}); upgrade stiffkit")
    if not lazy:
        ds.load()
        ds.close()
    return ds


def check_out(path: Path, map_sha256: str, *, resume: bool):
    """What to do about an existing ``out``: returns ``"load"`` (it is this very map, complete)
    or ``"compute"`` (nothing there, or overwriting with ``resume=False``)."""
    if not path.exists():
        return "compute"
    if not resume:
        if path.is_dir() and not _is_zarr_store(path):
            raise MapError(f"{str(path)!r} is a folder that is not a Zarr store; refusing to "
                           "overwrite it")
        return "compute"
    try:
        ds = load_map(path)
    except IncompleteMap:
        return "compute"
    except NotAMap:
        raise MapMismatch(
            f"{str(path)!r} exists and is not a stiffkit map; choose another out, or pass "
            "resume=False (CLI: --no-resume) to overwrite it") from None
    same = ds.attrs.get("map_sha256") == map_sha256
    ds.close()
    if not same:
        raise MapMismatch(
            f"{str(path)!r} already holds a different map (another robot, spec, method, frame, "
            "load or sampler); choose another out, or pass resume=False (CLI: --no-resume) to "
            "overwrite it")
    return "load"
