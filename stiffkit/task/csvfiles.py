r"""Path and joint CSV files, with units in the header.

A path file has one waypoint per row and a header naming each column with its unit in
brackets (lines starting with ``#`` are comments)::

    x [mm], y [mm], z [mm], ax [1], ay [1], az [1], fx [N], fy [N], fz [N]
    1500, -200, 800, 0, 0, -1, 0, 0, 300

- the tool position ``x, y, z`` (lengths: ``m``, ``mm``, ``cm``), world (base) frame;
- either the tool axis ``ax, ay, az`` (unit vector, ``1``; the rotation about it is free), or
  the full orientation as a quaternion ``qw, qx, qy, qz`` (``1``);
- optionally the process wrench at the tool point, world axes: ``fx, fy, fz`` (``N``,
  ``kN``) and ``mx, my, mz`` (``N·m``, ``N*m``, ``Nm``, ``kN·m``; 0 when absent).

Joint files (:func:`write_joints`, :func:`read_joints`) have one column per joint,
``<joint> [rad]`` or ``[deg]`` (``[m]``/``[mm]`` for prismatic joints).
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import PathFileError

__all__ = ["PathData", "read_path", "write_joints", "read_joints", "UNITS"]

#: Accepted units per quantity and their factor to SI.
UNITS = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
    "unitless": {"1": 1.0, "-": 1.0},
    "force": {"N": 1.0, "kN": 1e3},
    "moment": {"N·m": 1.0, "N*m": 1.0, "Nm": 1.0, "N.m": 1.0, "N m": 1.0, "kN·m": 1e3,
               "kNm": 1e3},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
}
_KIND = {"x": "length", "y": "length", "z": "length", "ax": "unitless", "ay": "unitless",
         "az": "unitless", "qw": "unitless", "qx": "unitless", "qy": "unitless",
         "qz": "unitless", "fx": "force", "fy": "force", "fz": "force", "mx": "moment",
         "my": "moment", "mz": "moment"}
_HEAD = re.compile(r"^\s*([^\[\]]+?)\s*(?:\[\s*([^\[\]]*?)\s*\])?\s*$")


@dataclass(frozen=True)
class PathData:
    """Waypoints read from a path file.

    ``position`` (n, 3) [m]; ``axis`` (n, 3) unit tool axes or None; ``quaternion`` (n, 4)
    ``(w, x, y, z)`` or None; ``wrench`` (n, 6) [N, N·m] at the tool point, world axes, or
    None; ``source``: the file.
    """

    position: np.ndarray
    axis: np.ndarray | None
    quaternion: np.ndarray | None
    wrench: np.ndarray | None
    source: str = ""

    def __len__(self) -> int:
        return len(self.position)


def _rows(path: Path):
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PathFileError(f"cannot read path file {str(path)!r}: {exc.strerror}") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise PathFileError(f"{path}: no header and no rows")
    reader = csv.reader([ln for _, ln in lines], skipinitialspace=True)
    return [(n, row) for (n, _), row in zip(lines, reader, strict=True)]


def _header(path: Path, row: list[str], kinds: dict) -> list[tuple[str, float]]:
    out = []
    for cell in row:
        m = _HEAD.match(cell)
        if m is None:
            raise PathFileError(f"{path}: header cell {cell!r} is not 'name [unit]'")
        name, unit = m.group(1).strip(), m.group(2)
        key = name.lower()
        kind = kinds.get(key) or kinds.get(name)
        if kind is None:
            out.append((key, math.nan))  # an extra column: ignored
            continue
        valid = ", ".join(UNITS[kind])
        if unit is None or unit == "":
            raise PathFileError(f"{path}: column {name!r} has no unit; write it as "
                                f"'{name} [unit]' with unit one of {valid}")
        if unit not in UNITS[kind]:
            raise PathFileError(f"{path}: column {name!r} has unit {unit!r}; valid units for "
                                f"a {kind} are {valid}")
        out.append((key if key in kinds else name, UNITS[kind][unit]))
    return out


def _table(path: Path, kinds: dict) -> tuple[dict[str, np.ndarray], int]:
    rows = _rows(path)
    (_, head), body = rows[0], rows[1:]
    cols = _header(path, head, kinds)
    if not body:
        raise PathFileError(f"{path}: the header has no rows under it")
    data = {name: np.empty(len(body)) for name, f in cols if not math.isnan(f)}
    for r, (line, row) in enumerate(body):
        if len(row) != len(cols):
            raise PathFileError(f"{path} row {r + 1} (line {line}) has {len(row)} values; the "
                                f"header has {len(cols)} columns")
        for (name, factor), cell in zip(cols, row, strict=True):
            if math.isnan(factor):
                continue
            try:
                v = float(cell)
            except ValueError:
                raise PathFileError(f"{path} row {r + 1} (line {line}): {cell!r} in column "
                                    f"{name!r} is not a number") from None
            if not math.isfinite(v):
                raise PathFileError(f"{path} row {r + 1} (line {line}): column {name!r} is "
                                    f"not finite ({cell!r})")
            data[name][r] = v * factor
    return data, len(body)


def _unit_rows(path, v: np.ndarray, what: str) -> np.ndarray:
    n = np.linalg.norm(v, axis=1)
    bad = np.flatnonzero(np.abs(n - 1.0) > 1e-4)
    if bad.size:
        r = int(bad[0])
        raise PathFileError(f"{path} row {r + 1}: the {what} {v[r].tolist()} has norm "
                            f"{n[r]:.6g}, not 1")
    return v / n[:, None]


def read_path(path) -> PathData:
    """Read a path file (module docstring); errors name the row or column and what is valid."""
    path = Path(path)
    data, n = _table(path, _KIND)
    missing = [c for c in ("x", "y", "z") if c not in data]
    has_axis = all(c in data for c in ("ax", "ay", "az"))
    has_quat = all(c in data for c in ("qw", "qx", "qy", "qz"))
    if missing or not (has_axis or has_quat):
        need = missing + ([] if has_axis or has_quat else
                          ["ax, ay, az (tool axis) or qw, qx, qy, qz (orientation)"])
        raise PathFileError(f"{path}: missing column(s) {', '.join(need)}; a path needs x, y, z "
                            "[m or mm] and the tool axis ax, ay, az [1] or a quaternion "
                            "qw, qx, qy, qz [1]")
    if has_axis and has_quat:
        raise PathFileError(f"{path}: give either the tool axis (ax, ay, az) or a quaternion "
                            "(qw, qx, qy, qz), not both")
    pos = np.column_stack([data["x"], data["y"], data["z"]])
    axis = quat = None
    if has_axis:
        axis = _unit_rows(path, np.column_stack([data["ax"], data["ay"], data["az"]]),
                          "tool axis")
    else:
        quat = _unit_rows(path, np.column_stack([data[c] for c in ("qw", "qx", "qy", "qz")]),
                          "quaternion")
    wrench = None
    forces = [c in data for c in ("fx", "fy", "fz")]
    moments = [c in data for c in ("mx", "my", "mz")]
    if any(forces) and not all(forces):
        absent = [c for c in ("fx", "fy", "fz") if c not in data]
        raise PathFileError(f"{path}: a wrench needs all of fx, fy, fz [N] (missing "
                            f"{', '.join(absent)})")
    if any(moments) and not all(forces):
        raise PathFileError(f"{path}: moments mx, my, mz need the forces fx, fy, fz [N] too")
    if all(forces):
        wrench = np.zeros((n, 6))
        wrench[:, 0], wrench[:, 1], wrench[:, 2] = data["fx"], data["fy"], data["fz"]
        for i, c in enumerate(("mx", "my", "mz")):
            if c in data:
                wrench[:, 3 + i] = data[c]
    return PathData(pos, axis, quat, wrench, str(path))


def write_joints(path, robot, theta, *, degrees: bool = False) -> Path:
    """Write joint coordinates (n, nv) as CSV (one column per joint with its unit), atomically."""
    path = Path(path)
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    head = []
    scale = np.ones(robot.nv)
    for j in robot.joints:
        unit = j.position_unit
        if degrees and j.kind != "prismatic":
            unit, scale[j.idx_v] = "deg", 180.0 / math.pi
        head.append(f"{j.name} [{unit}]")
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for row in theta * scale:
            w.writerow([repr(float(v)) for v in row])
    os.replace(tmp, path)
    return path


def read_joints(path, robot) -> np.ndarray:
    """Joint coordinates (n, nv) [rad or m] from a joint CSV (:func:`write_joints`)."""
    path = Path(path)
    kinds = {}
    for j in robot.joints:
        kinds[j.name] = "length" if j.kind == "prismatic" else "angle"
    data, n = _table(path, kinds)
    missing = [j.name for j in robot.joints if j.name not in data]
    if missing:
        raise PathFileError(f"{path}: missing joint column(s) {', '.join(missing)}; give one "
                            "column per joint, '<joint> [rad]' or '[deg]'")
    return np.column_stack([data[j.name] for j in robot.joints])
