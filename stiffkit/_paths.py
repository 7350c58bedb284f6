"""Paths the user gives: what they are, and whether an output may be written there."""

from __future__ import annotations

import stat
from pathlib import Path

from .errors import InputError

__all__ = ["describe_path", "check_output"]


def describe_path(path: Path) -> str:
    """What ``path`` is: ``"a regular file"``, ``"a directory"``, ``"a character device"``,
    ``"a block device"``, ``"a named pipe (FIFO)"``, ``"a socket"``, ``"a broken symbolic link"``
    or ``"missing"``."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return "a broken symbolic link" if path.is_symlink() else "missing"
    except OSError as exc:
        return f"unreadable ({exc.strerror})"
    for test, words in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a directory"),
                        (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                        (stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return words
    return "not a regular file"  # pragma: no cover - no other file types on POSIX


def check_output(path: str | Path | None, *, overwrite: bool) -> Path | None:
    """An output path, checked before any work is done.

    An existing regular file needs ``overwrite`` (``--overwrite``); a directory is refused;
    a device or pipe (``/dev/null``, ``/dev/stdout``) holds no file to lose and is accepted;
    a missing parent folder is refused.
    """
    if path is None:
        return None
    out = Path(path)
    kind = describe_path(out)
    if kind == "a directory":
        raise InputError(f"{str(out)!r} is a directory; give a file name to write")
    if kind == "a regular file" and not overwrite:
        raise InputError(f"{str(out)!r} exists; pass --overwrite to replace it")
    if kind in ("missing", "a broken symbolic link") and not out.parent.is_dir():
        raise InputError(f"cannot write {str(out)!r}: the folder {str(out.parent)!r} does not "
                         "exist")
    return out
