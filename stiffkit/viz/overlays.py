r"""What to draw over a robot, where and in which colour — plain dataclasses, no viewer.

Every overlay is in the **world (base) frame** of the robot [m], so any backend (meshcat is the
default, :mod:`stiffkit.viz.meshcat_backend`) only has to turn these records into its own
objects. Quantities that are not lengths are drawn at a stated **scale**:

Compliance ellipsoid
    :math:`\{C_{tt} f : \|f\| = 1\}` at the result frame: principal axes along the eigenvectors
    of :math:`C_{tt}`, semi-axes equal to its eigenvalues [m/N] (see :mod:`stiffkit.indices`),
    drawn at ``scale`` metres per m/N (with ``scale = 1e4`` m per m/N a compliance of
    1e-5 m/N, i.e. 0.01 mm/N, is drawn as a 0.1 m semi-axis). The stiffness ellipsoid has
    semi-axes :math:`1/\lambda_i` [N/m] at ``scale`` m per N/m; the rotational ones use
    :math:`C_{rr}` [rad/(N·m)].
Wrench arrows
    The force ``f`` [N] as an arrow from the frame origin along ``f``, ``force_scale`` m per N;
    the moment ``m`` [N·m] as a double-headed arrow along ``m`` (right-hand rule),
    ``moment_scale`` m per N·m.
Deflected ghost
    See :mod:`stiffkit.viz.ghost` (exaggeration factor stated).
Map point cloud
    Tool positions [m] coloured by an index on ``[vmin, vmax]`` with a stated unit.

Scales chosen automatically are "nice" numbers (1, 2 or 5 × 10^k) and are stated in each
overlay's ``label`` and in :attr:`SceneOverlays.legend`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly as _readonly
from .._checks import positive_number
from ..errors import InputError
from ..indices import compliance_ellipsoid
from .colors import map_colors

__all__ = [
    "RGBA",
    "COLORS",
    "Primitive",
    "Label",
    "EllipsoidOverlay",
    "ArrowOverlay",
    "PointCloudOverlay",
    "SceneOverlays",
    "ellipsoid_overlay",
    "force_arrow",
    "moment_arrow",
    "point_cloud_overlay",
    "build_overlays",
    "nice_scale",
    "format_number",
]

RGBA = tuple[float, float, float, float]

#: Default colours (RGBA in [0, 1]).
COLORS: dict[str, RGBA] = {
    "ellipsoid translation": (1.0, 0.55, 0.0, 0.45),   # orange
    "ellipsoid rotation": (0.58, 0.30, 0.85, 0.40),    # purple
    "force": (0.85, 0.10, 0.10, 1.0),                  # red
    "moment": (0.10, 0.35, 0.90, 1.0),                 # blue
    "ghost": (0.20, 0.75, 1.0, 0.35),                  # translucent sky blue
    "beam": (0.55, 0.60, 0.68, 1.0),                   # steel grey
    "label": (0.05, 0.05, 0.05, 1.0),
}




def nice_scale(x: float) -> float:
    """The largest 1, 2 or 5 × 10^k not above ``x > 0`` (a scale easy to read and state)."""
    x = positive_number("a scale", x)
    k = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= x * (1 + 1e-12):
            return m * 10.0**k
    return 10.0**k  # pragma: no cover - m = 1 always fits


def format_number(x: float) -> str:
    """Short text for a number: ``1e4``, ``2.5e-05`` → ``2.5e-5``, ``0.3``."""
    if x == 0 or not np.isfinite(x):
        return f"{x:g}"
    if 1e-3 <= abs(x) < 1e4:
        return f"{x:.4g}"
    mant, exp = f"{x:.3e}".split("e")
    mant = mant.rstrip("0").rstrip(".")
    return f"{mant}e{int(exp)}"


def axis_frame(direction) -> np.ndarray:
    """A rotation (3, 3) whose second column (y) is the unit ``direction``; right-handed."""
    d = np.asarray(direction, dtype=float)
    n = np.linalg.norm(d)
    if not n > 0:
        raise InputError("a direction must be a non-zero vector")
    y = d / n
    helper = np.eye(3)[int(np.argmin(np.abs(y)))]
    x = helper - np.dot(helper, y) * y
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    return np.column_stack([x, y, z])


@dataclass(frozen=True)
class Primitive:
    """A solid from ``start`` to ``end`` in the world [m]: a ``cylinder`` or a ``cone``.

    A cone has its base (``radius``) at ``start`` and its apex at ``end``.
    """

    name: str
    shape: str
    start: np.ndarray
    end: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        if self.shape not in ("cylinder", "cone"):
            raise InputError(f"primitive shape must be 'cylinder' or 'cone', got {self.shape!r}")
        object.__setattr__(self, "start", _readonly(self.start))
        object.__setattr__(self, "end", _readonly(self.end))

    @property
    def length(self) -> float:
        """Distance from start to end [m]."""
        return float(np.linalg.norm(self.end - self.start))

    def transform(self) -> np.ndarray:
        """4x4 map from a unit-height primitive centred at the origin along local ``y`` (the
        three.js convention; cone apex at +y) to this one: columns ``[x, y·length, z, mid]``."""
        T = np.eye(4)
        R = axis_frame(self.end - self.start)
        T[:3, :3] = R @ np.diag([1.0, max(self.length, 1e-12), 1.0])
        T[:3, 3] = 0.5 * (self.start + self.end)
        return T


@dataclass(frozen=True)
class Label:
    """A text label at ``position`` [m, world], ``height`` [m] tall."""

    name: str
    text: str
    position: np.ndarray
    height: float
    color: RGBA = COLORS["label"]

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _readonly(self.position))


@dataclass(frozen=True)
class EllipsoidOverlay:
    r"""An ellipsoid ``{center + axes diag(semi_axes) s : |s| = 1}`` drawn at a stated scale.

    Attributes
    ----------
    name : str
        ``"ellipsoid/translation"`` or ``"ellipsoid/rotation"``.
    center : ndarray (3,)
        Result frame origin in the world [m].
    axes : ndarray (3, 3)
        Columns: unit principal directions in world axes (a proper rotation).
    radii : ndarray (3,)
        Physical semi-axes in ``unit`` (eigenvalues of C_tt [m/N], or 1/λ for stiffness).
    unit : str
        ``m/N``, ``N/m``, ``rad/(N·m)`` or ``N·m/rad``.
    scale : float
        Metres drawn per ``unit``.
    kind : str
        E.g. ``"compliance translation"``.
    frame : str
        The result frame.
    color : RGBA
    min_fraction : float
        Drawn semi-axes are at least this fraction of the largest one, so a flat ellipsoid
        (rank-deficient compliance) stays visible; :attr:`semi_axes` keeps the exact values.
    style : {"surface", "rings"}
        A translucent surface, or its three principal sections as lines (so what lies inside,
        the tool and the translational ellipsoid, stays visible): the rotational default.
    """

    name: str
    center: np.ndarray
    axes: np.ndarray
    radii: np.ndarray
    unit: str
    scale: float
    kind: str
    frame: str
    color: RGBA
    min_fraction: float = 0.02
    style: str = "surface"

    def __post_init__(self) -> None:
        for k in ("center", "axes", "radii"):
            object.__setattr__(self, k, _readonly(getattr(self, k)))
        if self.style not in ("surface", "rings"):
            raise InputError(f"ellipsoid style must be 'surface' or 'rings', got {self.style!r}")

    @property
    def semi_axes(self) -> np.ndarray:
        """Exact drawn semi-axes ``radii · scale`` [m]."""
        return self.radii * self.scale

    @property
    def drawn_semi_axes(self) -> np.ndarray:
        """Semi-axes [m] used for drawing (clipped below at ``min_fraction`` of the largest)."""
        s = self.semi_axes
        floor = self.min_fraction * float(np.max(s)) if np.max(s) > 0 else 1e-6
        return np.maximum(s, max(floor, 1e-9))

    @property
    def transform(self) -> np.ndarray:
        """4x4 map from the unit sphere to the drawn ellipsoid: ``[axes diag(s), center]``."""
        T = np.eye(4)
        T[:3, :3] = self.axes @ np.diag(self.drawn_semi_axes)
        T[:3, 3] = self.center
        return T

    @property
    def label(self) -> str:
        block = "C_tt" if "translation" in self.kind else "C_rr"
        what = (f"eigenvalues of {block}" if self.kind.startswith("compliance")
                else f"1/eigenvalues of {block}")
        return (f"{self.kind} ellipsoid at {self.frame}: semi-axes = {what} [{self.unit}], "
                f"drawn at {format_number(self.scale)} m per {self.unit}")


@dataclass(frozen=True)
class ArrowOverlay:
    """An arrow from ``start`` along ``direction``, ``length`` [m] long.

    Attributes
    ----------
    magnitude : float
        The physical size (|f| [N] or |m| [N·m]); ``length = magnitude · scale``.
    unit : str
        ``N`` or ``N·m``.
    scale : float
        Metres drawn per ``unit``.
    double_headed : bool
        True for a moment (right-hand rule about ``direction``).
    """

    name: str
    start: np.ndarray
    direction: np.ndarray
    length: float
    magnitude: float
    unit: str
    scale: float
    double_headed: bool
    shaft_radius: float
    color: RGBA

    def __post_init__(self) -> None:
        d = np.asarray(self.direction, dtype=float)
        object.__setattr__(self, "direction", _readonly(d / np.linalg.norm(d)))
        object.__setattr__(self, "start", _readonly(self.start))

    @property
    def end(self) -> np.ndarray:
        """The arrow tip [m]."""
        return self.start + self.length * self.direction

    @property
    def head_length(self) -> float:
        return min(0.3 * self.length, 7.0 * self.shaft_radius)

    def parts(self) -> tuple[Primitive, ...]:
        """Shaft (cylinder) and head(s) (cones, apex towards ``end``)."""
        h, r, d = self.head_length, 2.4 * self.shaft_radius, self.direction
        n_heads = 2 if self.double_headed else 1
        shaft_end = self.end - h * d  # the cones' wider bases cover the shaft's end
        out = [Primitive(f"{self.name}/shaft", "cylinder", self.start, shaft_end,
                         self.shaft_radius)]
        for k in range(n_heads):
            tip = self.end - k * 0.6 * h * d
            out.append(Primitive(f"{self.name}/head{k + 1}", "cone", tip - h * d, tip, r))
        return tuple(out)

    @property
    def label(self) -> str:
        what = "moment (right-hand rule)" if self.double_headed else "force"
        return (f"{what} {format_number(self.magnitude)} {self.unit}, drawn at "
                f"{format_number(self.scale)} m per {self.unit}")


@dataclass(frozen=True)
class PointCloudOverlay:
    """Tool positions [m, world] coloured by an index.

    Attributes
    ----------
    positions : ndarray (n, 3)
    values : ndarray (n,)
        Index values in ``unit`` (NaN/inf drawn grey).
    colors : ndarray (n, 3)
        RGB in [0, 1].
    index, unit : str
        What is coloured and its unit (stated in the legend).
    vmin, vmax : float
        Colour range: ``vmin`` → first colour of ``colormap``, ``vmax`` → last.
    point_size : float
        Drawn point size [m].
    method, frame : str
        The map's stiffness method and frame (from the map file's attributes; "" if unknown).
    n_samples : int
        Samples in the map (``positions`` may hold fewer: see ``selection``).
    selection : str
        How the drawn points were chosen from the map ("" when all are drawn).
    """

    name: str
    positions: np.ndarray
    values: np.ndarray
    colors: np.ndarray
    index: str
    unit: str
    vmin: float
    vmax: float
    colormap: str
    log: bool
    point_size: float
    method: str = ""
    frame: str = ""
    n_samples: int = 0
    selection: str = ""

    def __post_init__(self) -> None:
        for k in ("positions", "values", "colors"):
            object.__setattr__(self, k, _readonly(getattr(self, k)))
        if not self.n_samples:
            object.__setattr__(self, "n_samples", len(self.values))

    @property
    def label(self) -> str:
        scale = "log scale" if self.log else "linear"
        what = ", ".join(x for x in (self.method, f"frame {self.frame}" if self.frame else "")
                         if x)
        return (f"map{f' ({what})' if what else ''}: {self.index} [{self.unit}], "
                f"{self.colormap} {scale}, {format_number(self.vmin)} to "
                f"{format_number(self.vmax)} {self.unit}")

    @property
    def drawn_label(self) -> str:
        """How many of the map's samples are drawn and which ("" when all are)."""
        if not self.selection:
            return ""
        return (f"map: {len(self.values):,} of {self.n_samples:,} samples drawn, "
                f"{self.selection}")


@dataclass(frozen=True)
class SceneOverlays:
    """Everything drawn over a robot at one configuration (see :func:`build_overlays`).

    Attributes
    ----------
    q : ndarray (nq,)
    frame : str
        Result frame.
    frame_placement : ndarray (4, 4)
        Its placement in the world.
    reach : float
        Characteristic robot length [m] used to size automatic scales and arrows.
    ellipsoids, arrows, labels : tuples of overlays
    ghost : GhostOverlay or None
    legend : tuple of (RGBA, str)
        One line per drawn item, stating its scale.
    result : CartesianStiffness
    deflection : Deflection or None
    """

    robot: str
    q: np.ndarray
    frame: str
    frame_placement: np.ndarray
    reach: float
    ellipsoids: tuple = ()
    arrows: tuple = ()
    labels: tuple = ()
    ghost: object = None
    legend: tuple = ()
    result: object = field(default=None, repr=False)
    deflection: object = field(default=None, repr=False)


# ---------------------------------------------------------------------------------- builders
def ellipsoid_overlay(
    compliance, *, center=(0.0, 0.0, 0.0), rotation_to_world=None, block: str = "translation",
    stiffness: bool = False, scale: float | None = None, reach: float = 1.0, frame: str = "",
    color: RGBA | None = None, min_fraction: float = 0.02,
) -> EllipsoidOverlay:
    r"""The compliance (or stiffness) ellipsoid of a 6x6 compliance, in world axes.

    Parameters
    ----------
    compliance : array (6, 6)
        ``C`` [m/N, m/(N·m); rad/N, rad/(N·m)] in the axes ``rotation_to_world`` maps to world.
    center : array (3,)
        The result frame origin in the world [m].
    rotation_to_world : array (3, 3), optional
        Rotation from the compliance's reference axes to world axes (identity for
        ``LOCAL_WORLD_ALIGNED``, the frame's rotation for ``LOCAL``).
    block : {"translation", "rotation"}
    stiffness : bool
        Draw the stiffness ellipsoid (semi-axes 1/λ) instead of the compliance one.
    scale : float, optional
        Metres drawn per unit of the semi-axes; by default a nice number that makes the largest
        semi-axis about ``0.15 · reach``.
    reach : float
        Characteristic robot length [m] for the automatic scale.
    """
    e = compliance_ellipsoid(compliance, block=block, stiffness=stiffness)
    R = np.eye(3) if rotation_to_world is None else np.asarray(rotation_to_world, dtype=float)
    if scale is None:
        top = float(np.max(e.radii))
        scale = nice_scale(0.15 * reach / top) if top > 0 else 1.0
    elif not (np.isfinite(scale) and scale > 0):
        raise InputError(f"ellipsoid scale must be positive (m per {e.unit}), got {scale!r}")
    kind = e.kind
    return EllipsoidOverlay(
        name=f"ellipsoid/{block}", center=np.asarray(center, dtype=float), axes=R @ e.rotation,
        radii=e.radii, unit=e.unit, scale=float(scale), kind=kind, frame=frame,
        color=color or COLORS[f"ellipsoid {block}"], min_fraction=min_fraction,
        style="surface" if block == "translation" else "rings",
    )


def _arrow(name, start, vector, unit, scale, reach, double, color) -> ArrowOverlay | None:
    v = np.asarray(vector, dtype=float)
    mag = float(np.linalg.norm(v))
    if mag == 0:
        return None
    if scale is None:
        scale = nice_scale(0.25 * reach / mag)
    elif not (np.isfinite(scale) and scale > 0):
        raise InputError(f"arrow scale must be positive (m per {unit}), got {scale!r}")
    return ArrowOverlay(name, np.asarray(start, dtype=float), v, mag * scale, mag, unit,
                        float(scale), double, 0.006 * reach, color)


def force_arrow(force, start, *, scale: float | None = None, reach: float = 1.0,
                color: RGBA | None = None) -> ArrowOverlay | None:
    """Arrow of a force [N] (world axes) from ``start`` [m]; None for a zero force."""
    return _arrow("wrench/force", start, force, "N", scale, reach, False,
                  color or COLORS["force"])


def moment_arrow(moment, start, *, scale: float | None = None, reach: float = 1.0,
                 color: RGBA | None = None) -> ArrowOverlay | None:
    """Double-headed arrow of a moment [N·m] (world axes) at ``start`` [m]; None for zero."""
    return _arrow("wrench/moment", start, moment, "N·m", scale, reach, True,
                  color or COLORS["moment"])


def _map_arrays(source, index):
    if isinstance(source, Mapping) or hasattr(source, "__getitem__"):
        try:
            pos = source["position"]
        except (KeyError, IndexError, TypeError):
            raise InputError("a map needs a 'position' array (sample, 3) of tool positions in "
                             "m") from None
        names = [k for k in getattr(source, "data_vars", getattr(source, "keys", list)())
                 if k != "position"]
        if index is None:
            one_d = [k for k in names if np.ndim(source[k]) == 1]
            if not one_d:
                raise InputError("the map has no index variable (sample,) to colour by")
            index = one_d[0]
        if index not in names:
            raise InputError(f"index {index!r} is not in the map; available: "
                             + ", ".join(map(str, names)))
        var = source[index]
        unit = getattr(var, "attrs", {}).get("units")
        return np.asarray(pos, dtype=float), np.asarray(var, dtype=float), str(index), unit
    raise InputError(f"a map must be a Dataset-like object with 'position', got "
                     f"{type(source).__name__}")


def point_cloud_overlay(
    source=None, index: str | None = None, *, positions=None, values=None,
    unit: str | None = None, vmin: float | None = None, vmax: float | None = None,
    colormap: str = "viridis", log: bool = False, point_size: float | None = None,
    reach: float = 1.0, keep=None, selection: str = "",
) -> PointCloudOverlay:
    """A workspace map as coloured points.

    Parameters
    ----------
    source : Dataset-like, optional
        Anything with ``source["position"]`` (sample, 3) [m, world] and index variables
        ``source[index]`` (sample,) carrying ``.attrs["units"]`` (an ``xarray.Dataset`` from
        :mod:`stiffkit.maps`, a dict of arrays, an ``np.load`` archive). The map's ``method``
        and ``frame`` attributes, when it has them, are stated in the legend.
    index : str, optional
        The variable to colour by (default: the first 1-D variable).
    positions, values : arrays, optional
        Instead of ``source``: positions (n, 3) [m] and values (n,), with ``index`` its name.
    unit : str, optional
        Unit of the index (overrides ``attrs["units"]``); required with plain arrays.
    vmin, vmax : float, optional
        Colour range (default: the finite values' range over the whole map).
    keep : bool array (n,), optional
        The samples to draw (the colour range still spans all); ``selection`` says in the
        legend how they were chosen.
    """
    attrs = dict(getattr(source, "attrs", None) or {}) if source is not None else {}
    if source is not None:
        pos, val, index, src_unit = _map_arrays(source, index)
        unit = unit if unit is not None else src_unit
    else:
        if positions is None or values is None or index is None:
            raise InputError("give a map dataset, or positions=, values= and index= (its name)")
        pos, val = np.asarray(positions, dtype=float), np.asarray(values, dtype=float)
    if unit is None:
        raise InputError(f"the unit of index {index!r} is unknown; give unit= (e.g. 'N/m')")
    pos = pos.reshape(-1, 3) if pos.size % 3 == 0 else pos
    val = val.reshape(-1)
    if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] != val.size:
        raise InputError(f"positions must be (n, 3) and values (n,); got {pos.shape} and "
                         f"{val.shape}")
    drawn = np.all(np.isfinite(pos), axis=1)  # samples with no position (masked cells of a
    #                                           task-space map) are not drawn
    finite = val[drawn & np.isfinite(val) & ((val > 0) if log else True)]
    lo = float(np.min(finite)) if vmin is None and finite.size else vmin
    hi = float(np.max(finite)) if vmax is None and finite.size else vmax
    lo = 0.0 if lo is None else float(lo)
    hi = lo + 1.0 if hi is None else float(hi)
    n_samples = len(val)
    if keep is not None:
        keep = np.asarray(keep, dtype=bool).reshape(-1)
        if keep.shape != val.shape:
            raise InputError(f"keep must be a bool array of {val.size} samples, got "
                             f"{keep.shape}")
        drawn &= keep
    pos, val = pos[drawn], val[drawn]
    colors = map_colors(val, lo, hi, colormap, log=log)
    size = 0.012 * reach if point_size is None else float(point_size)
    return PointCloudOverlay("map/points", pos, val, colors, str(index), str(unit), lo, hi,
                             colormap, bool(log), size, method=str(attrs.get("method", "")),
                             frame=str(attrs.get("frame", "")), n_samples=n_samples,
                             selection=selection if keep is not None else "")


def _free_direction(taken) -> np.ndarray:
    """Of ±z, ±x, ±y (in this order of preference) the one farthest from ``taken``."""
    cands = [np.array(v, dtype=float) for v in
             ([0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0])]
    if not taken:
        return cands[0]
    worst = [max(float(c @ t) for t in taken) for c in cands]
    return cands[int(np.argmin(np.round(worst, 6)))]


def build_overlays(
    robot, q, *, wrench=None, method: str = "joints", frame: str | None = None,
    reference_frame="LOCAL_WORLD_ALIGNED", ellipsoid: str | None = "compliance",
    rotational: bool = False, scale: float | None = None, rotational_scale: float | None = None,
    exaggerate: float | None = None, force_scale: float | None = None,
    moment_scale: float | None = None, gravity: str | None = None,
) -> SceneOverlays:
    """Ellipsoid(s), deflected ghost and wrench arrows of ``robot`` at ``q``.

    Parameters
    ----------
    robot : Robot
    q : array-like (nq,)
        Configuration [rad or m].
    wrench : array-like (6,), optional
        External wrench ``[f; m]`` [N, N·m] at ``frame``'s origin in ``reference_frame``; with
        it the ghost and the arrows are drawn.
    method : {"joints", "vjm"}
        Stiffness method; with ``vjm`` the ghost's beam links bend (:mod:`stiffkit.viz.ghost`).
    ellipsoid : {"compliance", "stiffness", None}
        The translational ellipsoid to draw at ``frame``.
    rotational : bool
        Also draw the rotational ellipsoid (C_rr), at ``rotational_scale`` m per rad/(N·m).
    scale : float, optional
        Metres drawn per m/N (compliance) or per N/m (stiffness); automatic by default.
    exaggerate : float, optional
        Ghost exaggeration factor (automatic: the largest ghost displacement is ~8 % of the
        robot's reach).
    force_scale, moment_scale : float, optional
        Metres drawn per N and per N·m.
    gravity : {None, "lumped", "distributed"}
        Add self-weight to the deflection (:func:`stiffkit.deflection`); the ghost's joints
        then include it, its bent beams show the wrench's bending only.
    """
    from ..frames import LOCAL, as_reference_frame
    from ..state import KinematicState
    from ..stiffness import cartesian_stiffness, deflection
    from .ghost import auto_exaggeration, ghost_overlay

    rf = as_reference_frame(reference_frame)
    frame = robot.tip_frame if frame is None else frame
    kw = dict(frame=frame, method=method, reference_frame=rf)
    d = (deflection(robot, q, wrench, gravity=gravity, **kw)
         if wrench is not None or gravity is not None else None)
    result = d.result if d is not None else cartesian_stiffness(robot, q, **kw)
    state = KinematicState(robot, result.q, warn_limits=False)
    oMf = state.frame_placement(frame)
    R_ref = np.array(oMf.rotation) if rf == LOCAL else np.eye(3)
    center = np.array(oMf.translation)
    reach = float(robot.length_scale)
    ellipsoids, arrows, labels, legend = [], [], [], []
    if ellipsoid is not None:
        if ellipsoid not in ("compliance", "stiffness"):
            raise InputError(f"ellipsoid must be 'compliance', 'stiffness' or None, got "
                             f"{ellipsoid!r}")
        blocks = [("translation", scale)] + ([("rotation", rotational_scale)] if rotational
                                             else [])
        for block, s in blocks:
            e = ellipsoid_overlay(result.compliance, center=center, rotation_to_world=R_ref,
                                  block=block, stiffness=ellipsoid == "stiffness", scale=s,
                                  reach=reach, frame=frame)
            ellipsoids.append(e)
            legend.append((e.color, e.label))
    ghost = None
    if d is not None:
        X = auto_exaggeration(d, reach) if exaggerate is None else float(exaggerate)
        ghost = ghost_overlay(robot, d, exaggeration=X)
        legend.append((ghost.color, ghost.label))
        w_world = np.concatenate([R_ref @ d.wrench[:3], R_ref @ d.wrench[3:]])
        for arrow in (force_arrow(w_world[:3], center, scale=force_scale, reach=reach),
                      moment_arrow(w_world[3:], center, scale=moment_scale, reach=reach)):
            if arrow is not None:
                arrows.append(arrow)
                legend.append((arrow.color, arrow.label))
                labels.append(Label(f"labels/{arrow.name.split('/')[-1]}",
                                    f"{format_number(arrow.magnitude)} {arrow.unit}",
                                    arrow.end + 0.03 * reach * arrow.direction, 0.035 * reach,
                                    arrow.color))
    taken = [a.direction for a in arrows]
    for e in ellipsoids:
        top = float(np.max(e.drawn_semi_axes))
        side = _free_direction(taken)
        taken.append(side)
        labels.append(Label(f"labels/{e.name.split('/')[-1]}_ellipsoid",
                            f"{'C' if e.kind.startswith('compliance') else 'K'}_"
                            f"{'tt' if 'translation' in e.kind else 'rr'} ×"
                            f"{format_number(e.scale)}",
                            e.center + (top + 0.06 * reach) * side, 0.035 * reach,
                            e.color[:3] + (1.0,)))
    return SceneOverlays(robot.name, result.q, frame, np.array(oMf.homogeneous), reach,
                         tuple(ellipsoids), tuple(arrows), tuple(labels), ghost, tuple(legend),
                         result, d)
