r"""An index binned over the workspace: what a map says *inside* the reachable volume.

A 3-D scatter of tool positions shows only its outer shell. Binning the samples over two
coordinates of the tool position (world frame) and taking a statistic of the index in each bin
shows every region at once: over radius :math:`r = \sqrt{x^2 + y^2}` and height :math:`z`
for an arm that turns about the world's z axis (the default), or over :math:`(x, y)` for a
planar map. The median says how stiff the robot typically is there, the minimum how soft it
gets there in its worst pose.

Bins that no sample reaches are empty (NaN); samples where the index is not finite (a
singular block, see :func:`stiffkit.indices.scalar_indices`) are counted per bin but left out
of the statistic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .summary import check_index, index_values

__all__ = ["BinnedIndex", "binned_index", "plot_binned", "auto_bins", "COORDINATES",
           "STATISTICS"]

#: Coordinate pairs of the tool position to bin over: name -> (axis labels).
COORDINATES = {
    "rz": ("radius √(x² + y²)", "height z"),
    "xy": ("x", "y"),
    "xz": ("x", "z"),
    "yz": ("y", "z"),
}
#: Statistics per bin.
STATISTICS = ("median", "min", "max", "mean")


@dataclass(frozen=True)
class BinnedIndex:
    """An index binned over two coordinates of the tool position.

    Attributes
    ----------
    index, unit : str
        The index and its unit.
    statistic : str
        One of :data:`STATISTICS`, over the finite values in each bin.
    coordinates : str
        A key of :data:`COORDINATES`.
    values : ndarray (nx, ny)
        The statistic per bin [unit]; NaN where a bin has no finite value.
    counts : ndarray (nx, ny)
        Samples per bin (all of them, finite or not).
    x_edges, y_edges : ndarray
        Bin edges [m] (world frame).
    frame : str
        The map's frame (whose origin is the tool position).
    """

    index: str
    unit: str
    statistic: str
    coordinates: str
    values: np.ndarray
    counts: np.ndarray
    x_edges: np.ndarray
    y_edges: np.ndarray
    frame: str

    def __post_init__(self) -> None:
        for k in ("values", "counts", "x_edges", "y_edges"):
            object.__setattr__(self, k, readonly(getattr(self, k)))

    @property
    def labels(self) -> tuple[str, str]:
        """Axis labels with the frame, the world frame and the unit."""
        a, b = COORDINATES[self.coordinates]
        where = f" of {self.frame}" if self.frame else ""
        return f"{a}{where}, world [m]", f"{b}{where}, world [m]"


def _coordinates(p: np.ndarray, coordinates: str) -> tuple[np.ndarray, np.ndarray, str]:
    if coordinates == "auto":
        span = np.ptp(p, axis=0) if len(p) else np.zeros(3)
        flat_z = span[2] <= 1e-6 * max(float(np.max(span)), 1e-300)
        coordinates = "xy" if flat_z else "rz"
    if coordinates not in COORDINATES:
        raise InputError(f"coordinates must be 'auto' or one of {', '.join(COORDINATES)}, got "
                         f"{coordinates!r}")
    if coordinates == "rz":
        return np.hypot(p[:, 0], p[:, 1]), p[:, 2], coordinates
    i, j = ("xyz".index(c) for c in coordinates)
    return p[:, i], p[:, j], coordinates


def _edges(a: np.ndarray, bins: int) -> np.ndarray:
    lo, hi = (float(np.min(a)), float(np.max(a))) if a.size else (0.0, 1.0)
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi), 1.0):
        lo, hi = lo - 0.5, hi + 0.5
    return np.linspace(lo, hi, bins + 1)


def _per_bin(flat: np.ndarray, v: np.ndarray, n_bins: int, statistic: str) -> np.ndarray:
    """The statistic of ``v`` grouped by the bin numbers ``flat`` (NaN for empty groups)."""
    out = np.full(n_bins, np.nan)
    if v.size == 0:
        return out
    order = np.lexsort((v, flat))  # by bin, then by value
    b, s = flat[order], v[order]
    starts = np.flatnonzero(np.r_[True, b[1:] != b[:-1]])
    counts = np.diff(np.r_[starts, len(b)])
    ids = b[starts]
    if statistic == "min":
        out[ids] = s[starts]
    elif statistic == "max":
        out[ids] = s[starts + counts - 1]
    elif statistic == "mean":
        out[ids] = np.add.reduceat(s, starts) / counts
    else:  # median: the middle value, or the mean of the two middle ones
        out[ids] = 0.5 * (s[starts + (counts - 1) // 2] + s[starts + counts // 2])
    return out


def auto_bins(n: int) -> int:
    """Bins per coordinate for ``n`` samples: about four samples per bin, 6 to 40."""
    return int(np.clip(np.sqrt(max(n, 1) / 4.0), 6, 40))


def binned_index(ds, index: str = "k_min", *, statistic: str = "median",
                 coordinates: str = "auto", bins=None) -> BinnedIndex:
    """``statistic`` of ``index`` over the samples in each bin of two tool coordinates.

    Parameters
    ----------
    ds : xarray.Dataset
        A map (:func:`stiffkit.maps.stiffness_map`, :func:`stiffkit.maps.load_map`).
    index : str
        One of the map's indices.
    statistic : {"median", "min", "max", "mean"}
        Over the finite values of each bin.
    coordinates : {"auto", "rz", "xy", "xz", "yz"}
        ``auto``: radius and height (``rz``), or ``xy`` when every position has the same
        height (a planar map).
    bins : int or (int, int), optional
        Bins along each coordinate, spanning the samples' range (default :func:`auto_bins`).
    """
    check_index(ds, index)
    if statistic not in STATISTICS:
        raise InputError(f"statistic must be one of {', '.join(STATISTICS)}, got {statistic!r}")
    if bins is None:
        bins = auto_bins(int(ds.sizes["sample"]))
    nx, ny = (bins, bins) if np.ndim(bins) == 0 else tuple(bins)
    if any(isinstance(b, bool) or not isinstance(b, (int, np.integer)) or b < 1
           for b in (nx, ny)):
        raise InputError(f"bins must be a positive integer or two, got {bins!r}")
    p = np.asarray(ds["position"].values, dtype=float)
    v = index_values(ds, index)
    ok = np.all(np.isfinite(p), axis=1)
    a, b, coordinates = _coordinates(p[ok], coordinates)
    v = v[ok]
    xe, ye = _edges(a, int(nx)), _edges(b, int(ny))
    ia = np.clip(np.searchsorted(xe, a, side="right") - 1, 0, int(nx) - 1)
    ib = np.clip(np.searchsorted(ye, b, side="right") - 1, 0, int(ny) - 1)
    flat = ia * int(ny) + ib
    counts = np.bincount(flat, minlength=int(nx) * int(ny)).reshape(int(nx), int(ny))
    finite = np.isfinite(v)
    values = _per_bin(flat[finite], v[finite], int(nx) * int(ny), statistic)
    return BinnedIndex(index, str(ds[index].attrs.get("units", "")), statistic, coordinates,
                       values.reshape(int(nx), int(ny)), counts, xe, ye,
                       str(ds.attrs.get("frame", "")))


def plot_binned(ds, index: str = "k_min", *, statistic: str = "median",
                coordinates: str = "auto", bins=None, ax=None, log: bool = True,
                cmap: str = "viridis", norm=None, colorbar: bool = True):
    """Draw :func:`binned_index` as an image: the colour bar states the index, statistic and
    unit; white bins are out of reach (no sample), grey ones hold no finite value. ``norm``
    (a matplotlib norm) fixes the colour scale, e.g. to share it between panels.

    Returns the Axes (the image is ``ax.stiffkit_mesh``, for a shared colour bar).
    """
    from .._optional import require

    plt = require("matplotlib.pyplot", needed_for="plot_binned")
    mpl_colors = require("matplotlib.colors", needed_for="plot_binned")
    b = binned_index(ds, index, statistic=statistic, coordinates=coordinates, bins=bins)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.6), layout="constrained")
    Z = b.values
    if norm is None:
        norm = colour_norm([Z], log=log)
    reached = b.counts > 0
    ax.pcolormesh(b.x_edges, b.y_edges, np.where(reached & ~np.isfinite(Z), 1.0, np.nan).T,
                  cmap=mpl_colors.ListedColormap(["0.75"]), vmin=0, vmax=1)
    mesh = ax.pcolormesh(b.x_edges, b.y_edges, np.ma.masked_invalid(Z).T, cmap=cmap,
                         norm=norm)
    ax.stiffkit_mesh = mesh
    if colorbar:
        bar = ax.figure.colorbar(mesh, ax=ax)
        bar.set_label(f"{statistic} {b.index} per bin [{b.unit}]")
    xl, yl = b.labels
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_aspect("equal", adjustable="box")  # lengths on both axes, in the world frame
    grey = "; grey: no finite value" if np.any(reached & ~np.isfinite(Z)) else ""
    ax.set_title(f"{statistic} of {b.index} per bin ({b.values.shape[0]}×{b.values.shape[1]} "
                 f"bins; white: out of reach{grey})", fontsize=8)
    return ax


def colour_norm(arrays, *, log: bool):
    """One matplotlib norm for the finite values of ``arrays``: logarithmic when ``log`` and
    every finite value is positive, else linear (a log scale cannot show zero)."""
    from .._optional import require

    mpl_colors = require("matplotlib.colors", needed_for="plot_binned")
    finite = np.concatenate([np.ravel(a)[np.isfinite(np.ravel(a))] for a in arrays])
    if finite.size == 0:
        return None
    lo, hi = float(finite.min()), float(finite.max())
    if log and lo > 0:
        return mpl_colors.LogNorm(vmin=lo, vmax=hi)
    return mpl_colors.Normalize(vmin=lo, vmax=hi)
