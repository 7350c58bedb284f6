r"""Measured deflections: one sample is a configuration, a wrench and the displacement it caused.

The CSV format (one row per sample, a header row first, comma separated)::

    sample,q_J1,q_J2,...,q_J6,fx,fy,fz,mx,my,mz,dx,dy,dz[,rx,ry,rz]

``q_<joint name>``
    One column per movable joint of the robot (:attr:`stiffkit.Robot.joint_names`), the joint
    coordinate [rad or m] (for a continuous joint: its angle).
``fx, fy, fz, mx, my, mz``
    The external wrench [N, N·m] applied at the measured frame's origin, world (base) axes.
``dx, dy, dz``
    The measured displacement of the frame's origin [m], world axes.
``rx, ry, rz`` (optional, all three or none)
    The measured small rotation of the frame [rad], world axes.
``sample`` (optional)
    A label for reports; any text.

So ``[dx, dy, dz, rx, ry, rz] = C [fx, fy, fz, mx, my, mz]`` in ``LOCAL_WORLD_ALIGNED`` (see
:mod:`stiffkit.frames`). Displacements are *differential*: the deflection caused by this wrench
alone (a loaded minus an unloaded reading), so gravity and kinematic errors cancel.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..robot import Robot

__all__ = [
    "MeasurementError",
    "Measurements",
    "read_measurements",
    "as_measurements",
    "measurements_template",
    "WRENCH_COLUMNS",
    "DISPLACEMENT_COLUMNS",
    "ROTATION_COLUMNS",
]

WRENCH_COLUMNS = ("fx", "fy", "fz", "mx", "my", "mz")
DISPLACEMENT_COLUMNS = ("dx", "dy", "dz")
ROTATION_COLUMNS = ("rx", "ry", "rz")
_LABEL_COLUMN = "sample"


class MeasurementError(InputError):
    """Measurements (a CSV file or arrays) are malformed: the message names file, row, column."""


def _readonly(a, shape=None) -> np.ndarray:
    arr = np.array(a, dtype=float, copy=True)
    if shape is not None:
        arr = arr.reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Measurements:
    r"""Measured deflections of one frame under known wrenches.

    Attributes
    ----------
    joint_names : tuple of str
        Movable joints, in the order of the columns of ``q``.
    q : ndarray (S, nv)
        Joint coordinates per sample [rad or m] (continuous joints: the angle).
    wrench : ndarray (S, 6)
        Applied wrench ``[f; m]`` [N, N·m] at the frame's origin, world axes.
    displacement : ndarray (S, 3)
        Measured displacement of the frame's origin [m], world axes.
    rotation : ndarray (S, 3) or None
        Measured small rotation [rad], world axes; None when not measured.
    labels : tuple of str
        One label per sample (the ``sample`` column, else the sample index).
    rows : tuple of int
        Line of each sample in its CSV file (the header is line 1); 0 for arrays.
    source : str or None
        The file read, for messages.
    """

    joint_names: tuple[str, ...]
    q: np.ndarray
    wrench: np.ndarray
    displacement: np.ndarray
    rotation: np.ndarray | None = None
    labels: tuple[str, ...] = ()
    rows: tuple[int, ...] = ()
    source: str | None = None

    def __post_init__(self) -> None:
        where = self.source or "measurements"
        names = tuple(self.joint_names)
        object.__setattr__(self, "joint_names", names)
        q = np.array(self.q, dtype=float)
        if q.ndim != 2 or q.shape[1] != len(names):
            raise MeasurementError(
                f"{where}: q must have shape (samples, {len(names)}) for joints "
                f"{', '.join(names)}; got {q.shape}"
            )
        n = q.shape[0]
        object.__setattr__(self, "q", _readonly(q))
        for key, width in (("wrench", 6), ("displacement", 3), ("rotation", 3)):
            value = getattr(self, key)
            if value is None:
                continue
            arr = np.array(value, dtype=float)
            if arr.shape != (n, width):
                raise MeasurementError(
                    f"{where}: {key} must have shape ({n}, {width}), got {arr.shape}"
                )
            object.__setattr__(self, key, _readonly(arr))
        for key in ("q", "wrench", "displacement", "rotation"):
            arr = getattr(self, key)
            if arr is not None and not np.all(np.isfinite(arr)):
                s, k = np.argwhere(~np.isfinite(arr))[0]
                raise MeasurementError(
                    f"{where}: sample {s}: {key}[{k}] is not finite ({arr[s, k]!r})"
                )
        labels = tuple(str(x) for x in self.labels) or tuple(str(i) for i in range(n))
        rows = tuple(int(r) for r in self.rows) or (0,) * n
        if len(labels) != n or len(rows) != n:
            raise MeasurementError(f"{where}: labels and rows need one entry per sample ({n})")
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "rows", rows)

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def has_rotation(self) -> bool:
        """True when rotations ``rx, ry, rz`` were measured."""
        return self.rotation is not None

    def observed(self, components: str) -> np.ndarray:
        """The measured components per sample: (S, 3) [m] or, for ``"full"``, (S, 6) [m, rad]."""
        if components == "translation":
            return self.displacement
        if self.rotation is None:
            raise MeasurementError(
                f"{self.source or 'measurements'}: components='full' needs measured rotations "
                "(columns rx, ry, rz in rad); these measurements have translations only — use "
                "components='translation'"
            )
        return np.hstack([self.displacement, self.rotation])

    def subset(self, index) -> Measurements:
        """The samples ``index`` (an index array or boolean mask) as new Measurements."""
        idx = np.arange(len(self))[index]
        return Measurements(
            self.joint_names, self.q[idx], self.wrench[idx], self.displacement[idx],
            None if self.rotation is None else self.rotation[idx],
            tuple(self.labels[i] for i in idx), tuple(self.rows[i] for i in idx), self.source,
        )

    def with_displacement(self, displacement, rotation=None) -> Measurements:
        """The same configurations and wrenches with other displacements (e.g. synthetic)."""
        return Measurements(self.joint_names, self.q, self.wrench, displacement, rotation,
                            self.labels, self.rows, self.source)


def _cell(text: str, where: str, row: int, column: str) -> float:
    stripped = text.strip()
    if stripped == "":
        raise MeasurementError(
            f"{where}, row {row}, column {column!r}: empty cell; every sample needs a number "
            "(fill in the measured values)"
        )
    try:
        value = float(stripped)
    except ValueError:
        raise MeasurementError(
            f"{where}, row {row}, column {column!r}: {stripped!r} is not a number"
        ) from None
    if math.isnan(value):
        raise MeasurementError(f"{where}, row {row}, column {column!r}: NaN is not a measurement")
    if math.isinf(value):
        raise MeasurementError(f"{where}, row {row}, column {column!r}: {stripped!r} is infinite")
    return value


def _check_header(header: list[str], robot: Robot, where: str) -> list[str]:
    joint_cols = [f"q_{n}" for n in robot.joint_names]
    required = joint_cols + list(WRENCH_COLUMNS) + list(DISPLACEMENT_COLUMNS)
    optional = list(ROTATION_COLUMNS) + [_LABEL_COLUMN]
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise MeasurementError(f"{where}: duplicate column(s) {', '.join(dup)}")
    unknown_joints = [h[2:] for h in header if h.startswith("q_") and h not in joint_cols]
    if unknown_joints:
        raise MeasurementError(
            f"{where}: column(s) {', '.join('q_' + n for n in unknown_joints)} name joint(s) "
            f"{', '.join(map(repr, unknown_joints))} that robot {robot.name!r} does not have; "
            f"valid joint names: {', '.join(robot.joint_names)}"
        )
    unknown = [h for h in header if h not in required and h not in optional]
    if unknown:
        raise MeasurementError(
            f"{where}: unknown column(s) {', '.join(map(repr, unknown))}; valid columns are "
            f"{', '.join(required + optional)}"
        )
    missing = [c for c in required if c not in header]
    if missing:
        raise MeasurementError(f"{where}: missing column(s) {', '.join(missing)}")
    rot = [c for c in ROTATION_COLUMNS if c in header]
    if rot and len(rot) != 3:
        raise MeasurementError(
            f"{where}: rotation columns come as all three rx, ry, rz or none; missing "
            f"{', '.join(c for c in ROTATION_COLUMNS if c not in header)}"
        )
    return joint_cols


def read_measurements(path: str | Path, robot: Robot) -> Measurements:
    """Read measured deflections from a CSV file (format in :mod:`.measurements`).

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    robot : Robot
        The robot measured; its movable joint names fix the ``q_<joint>`` columns.

    Returns
    -------
    Measurements

    Raises
    ------
    MeasurementError
        A missing file, an empty file, missing or unknown columns (listed, with the valid joint
        names), ragged rows, empty, non-numeric, NaN or infinite cells — naming file, row (the
        line number, header = 1) and column.
    """
    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise MeasurementError(f"measurements file not found: {where!r}")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise MeasurementError(f"cannot read measurements file {where!r}: {exc}") from None
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines())]
    lines = [(i, line) for i, line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise MeasurementError(f"{where}: the file is empty (expected a header row and samples)")
    table = list(csv.reader([line for _, line in lines]))
    header = [h.strip() for h in table[0]]
    joint_cols = _check_header(header, robot, where)
    if len(table) == 1:
        raise MeasurementError(f"{where}: the file has a header but no samples")
    col = {h: k for k, h in enumerate(header)}
    has_rot = "rx" in col
    q: list[list[float]] = []
    wrench: list[list[float]] = []
    disp: list[list[float]] = []
    rot: list[list[float]] = []
    labels: list[str] = []
    rows: list[int] = []
    for (line_no, _), cells in zip(lines[1:], table[1:], strict=True):
        if len(cells) != len(header):
            raise MeasurementError(
                f"{where}, row {line_no}: {len(cells)} cells but the header has {len(header)}"
            )

        def values(names, cells=cells, line_no=line_no):
            return [_cell(cells[col[c]], where, line_no, c) for c in names]

        q.append(values(joint_cols))
        wrench.append(values(WRENCH_COLUMNS))
        disp.append(values(DISPLACEMENT_COLUMNS))
        if has_rot:
            rot.append(values(ROTATION_COLUMNS))
        labels.append(cells[col[_LABEL_COLUMN]].strip() if _LABEL_COLUMN in col
                      else str(len(labels)))
        rows.append(line_no)
    return Measurements(robot.joint_names, np.array(q), np.array(wrench), np.array(disp),
                        np.array(rot) if has_rot else None, tuple(labels), tuple(rows), where)


def as_measurements(measurements, robot: Robot) -> Measurements:
    """``measurements`` as :class:`Measurements`: a path is read with
    :func:`read_measurements`; anything else is an :class:`InputError`."""
    if isinstance(measurements, (str, Path)):
        measurements = read_measurements(measurements, robot)
    if not isinstance(measurements, Measurements):
        raise InputError(
            "measurements must be Measurements (stiffkit.identification.read_measurements) or "
            f"a CSV path, got {type(measurements).__name__}"
        )
    return measurements


def measurements_template(joint_names, q, wrench, *, rotation: bool = False,
                          labels=None) -> str:
    """CSV text with configurations and wrenches filled in and empty displacement cells.

    Parameters
    ----------
    joint_names : sequence of str
    q : array-like (S, nv)
        Joint coordinates [rad or m].
    wrench : array-like (S, 6)
        Wrenches to apply [N, N·m] at the frame, world axes.
    rotation : bool
        Add empty ``rx, ry, rz`` columns too.
    labels : sequence of str, optional
        The ``sample`` column (default ``1..S``).
    """
    q = np.asarray(q, dtype=float)
    wrench = np.asarray(wrench, dtype=float)
    labels = [str(i + 1) for i in range(len(q))] if labels is None else list(labels)
    out_cols = list(DISPLACEMENT_COLUMNS) + (list(ROTATION_COLUMNS) if rotation else [])
    header = ([_LABEL_COLUMN] + [f"q_{n}" for n in joint_names] + list(WRENCH_COLUMNS)
              + out_cols)
    lines = [",".join(header)]
    for lab, qs, ws in zip(labels, q, wrench, strict=True):
        cells = [lab] + [repr(float(v)) for v in qs] + [repr(float(v)) for v in ws]
        lines.append(",".join(cells + [""] * len(out_cols)))
    return "\n".join(lines) + "\n"
