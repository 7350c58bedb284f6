"""Figures of a map: index histograms, the index binned over the workspace, tool positions
coloured by an index, grid slices.

matplotlib is imported on first use (``pip install "stiffkit[plot]"``). Each ``plot_*``
function draws into the given Axes (a new figure if omitted) and returns what it drew into;
every axis and colour bar names the quantity and its unit.
"""

from __future__ import annotations

import math

import numpy as np

from .._optional import require
from .errors import MapError
from .summary import INDEX_NAMES, check_index, index_histogram, index_values

__all__ = ["plot_index_histograms", "plot_positions", "plot_grid_slice", "plot_map",
           "index_label"]


def _plt(what: str):
    return require("matplotlib.pyplot", needed_for=what)


def index_label(ds, name: str) -> str:
    """``"k_min [N/m]"``: an index with its unit, for axes and colour bars."""
    return f"{name} [{ds[name].attrs.get('units', '')}]"


def plot_index_histograms(ds, indices=None, *, bins: int = 40, log: bool = True, axes=None):
    """Histograms of the finite values of ``indices`` (default: all), one panel each.

    ``log`` spaces the bins logarithmically (stiffness spans decades). Samples where an index is
    infinite (a singular block) are counted in the panel's title, not drawn.
    Returns the array of Axes.
    """
    names = [check_index(ds, n) for n in (indices or [n for n in INDEX_NAMES
                                                      if n in ds.data_vars])]
    if axes is None:
        plt = _plt("plot_index_histograms")
        cols = min(3, len(names))
        rows = math.ceil(len(names) / cols)
        _, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False,
                               layout="constrained")
    flat = np.ravel(axes)
    for ax, name in zip(flat, names, strict=False):
        v = index_values(ds, name)
        use_log = log and np.any(np.isfinite(v) & (v > 0))
        counts, edges = index_histogram(ds, name, bins=bins, log=use_log)
        ax.stairs(counts, edges, fill=True, alpha=0.7)
        if use_log:
            ax.set_xscale("log")
        ax.set_xlabel(index_label(ds, name))
        ax.set_ylabel("samples")
        n_inf = int(np.sum(np.isinf(v)))
        ax.set_title(name + (f"  ({n_inf} of {v.size} infinite)" if n_inf else ""), fontsize=9)
    for ax in flat[len(names):]:
        ax.set_visible(False)
    return axes


def plot_positions(ds, index: str = "k_min", *, ax=None, log: bool = True, cmap: str = "viridis",
                   size: float = 6.0):
    """Tool positions [m] in the world (base) frame, coloured by ``index``.

    A 3-D scatter; the colour bar states the index and its unit. Samples where the index is
    not finite are drawn in grey. Returns the (3-D) Axes.
    """
    check_index(ds, index)
    if ax is None:
        plt = _plt("plot_positions")
        fig = plt.figure(figsize=(6.4, 5.2), layout="constrained")
        ax = fig.add_subplot(projection="3d")
    mpl_colors = require("matplotlib.colors", needed_for="plot_positions")
    p = np.asarray(ds["position"].values)
    v = index_values(ds, index)
    ok = np.isfinite(v)
    norm = None
    if log and np.any(ok & (v > 0)) and np.all(v[ok] > 0):
        norm = mpl_colors.LogNorm(vmin=v[ok].min(), vmax=v[ok].max())
    if np.any(~ok):
        ax.scatter(p[~ok, 0], p[~ok, 1], p[~ok, 2], s=size, c="0.7", label="not finite")
    sc = ax.scatter(p[ok, 0], p[ok, 1], p[ok, 2], s=size, c=v[ok], cmap=cmap, norm=norm)
    bar = ax.figure.colorbar(sc, ax=ax, shrink=0.7, pad=0.1)
    bar.set_label(f"{index_label(ds, index)}: {ds[index].attrs.get('long_name', '')}",
                  fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if hasattr(ax, "set_zlabel"):
        ax.set_zlabel("z [m]")
    ax.set_title(f"{ds.attrs.get('robot', '')}: frame {ds.attrs.get('frame', '')} "
                 f"(world frame), {ds.attrs.get('method', '')}", fontsize=9)
    return ax


def grid_axes(ds) -> tuple[list[str], list[np.ndarray]]:
    """Joint names and grid values [rad or m] of a grid map (:class:`GridSampler`)."""
    if ds.attrs.get("sampler") != "grid":
        raise MapError("a grid slice needs a grid map (GridSampler / `stiffkit map --grid`); "
                       f"this map was sampled by {ds.attrs.get('sampler', 'unknown')!r}")
    names = [n.strip() for n in str(ds.attrs["joint_names"]).split(",")]
    return names, [np.atleast_1d(np.asarray(ds.attrs[f"grid_{n}"], dtype=float)) for n in names]


def plot_grid_slice(ds, index: str = "k_min", *, joints=None, at=None, ax=None,
                    log: bool = True, cmap: str = "viridis"):
    """A 2-D slice of a grid map: ``index`` over two joints, the others held fixed.

    Parameters
    ----------
    joints : (str, str), optional
        The two joints on the axes (default: the first two with more than one grid value).
    at : dict of str to int, optional
        Grid position (index into that joint's values) of each other joint; default: the
        middle value.

    Returns the Axes; the colour bar states the index and its unit.
    """
    check_index(ds, index)
    names, values = grid_axes(ds)
    shape = tuple(len(v) for v in values)
    if joints is None:
        varying = [n for n, v in zip(names, values, strict=True) if len(v) > 1]
        if len(varying) < 2:
            raise MapError("a grid slice needs two joints with more than one grid value")
        joints = varying[:2]
    for j in joints:
        if j not in names:
            raise MapError(f"joint {j!r} is not in this map; joints: {', '.join(names)}")
    a, b = (names.index(j) for j in joints)
    pos = [len(v) // 2 for v in values]
    for name, k in (at or {}).items():
        if name not in names:
            raise MapError(f"joint {name!r} is not in this map; joints: {', '.join(names)}")
        pos[names.index(name)] = int(k)
    grid = index_values(ds, index).reshape(shape)
    sl = [slice(None) if i in (a, b) else pos[i] for i in range(len(shape))]
    Z = grid[tuple(sl)]
    if a > b:
        Z = Z.T
    if ax is None:
        plt = _plt("plot_grid_slice")
        _, ax = plt.subplots(figsize=(5.6, 4.4), layout="constrained")
    mpl_colors = require("matplotlib.colors", needed_for="plot_grid_slice")
    finite = Z[np.isfinite(Z)]
    norm = None
    if log and finite.size and np.all(finite > 0):
        norm = mpl_colors.LogNorm(vmin=finite.min(), vmax=finite.max())
    Zm = np.ma.masked_invalid(Z)
    mesh = ax.pcolormesh(values[a], values[b], Zm.T, shading="nearest", cmap=cmap, norm=norm)
    bar = ax.figure.colorbar(mesh, ax=ax)
    bar.set_label(index_label(ds, index))
    units = [u.strip() for u in str(ds.attrs.get("joint_units", "")).split(",")]
    if len(units) != len(names):
        units = ["rad or m"] * len(names)
    ax.set_xlabel(f"{joints[0]} [{units[a]}]")
    ax.set_ylabel(f"{joints[1]} [{units[b]}]")
    fixed = [f"{n} = {values[i][pos[i]]:.3g}" for i, n in enumerate(names) if i not in (a, b)]
    ax.set_title(("slice at " + ", ".join(fixed)) if fixed else f"{index} over the grid",
                 fontsize=8)
    return ax


def plot_map(ds, index: str = "k_min", *, log: bool = True):
    """One figure: the histogram of ``index``; its median and its minimum over the samples in
    each bin of radius and height (or x and y for a planar map; see
    :func:`stiffkit.maps.binned.plot_binned`), which show the inside of the workspace, not only
    its outer shell, on one colour scale; and, for grid maps, a 2-D slice (for task-space
    maps: the heatmap over the tool plane, :func:`stiffkit.task.plots.plot_task_figure`).
    Returns the Figure."""
    from .binned import binned_index, colour_norm, plot_binned

    check_index(ds, index)
    if ds.attrs.get("sampler") == "task":
        from ..task.plots import plot_task_figure

        return plot_task_figure(ds, index, log=log)
    plt = _plt("plot_map")
    grid = ds.attrs.get("sampler") == "grid" and sum(
        len(v) > 1 for v in grid_axes(ds)[1]) >= 2
    rows, cols = (2, 2) if grid else (1, 3)
    fig = plt.figure(figsize=(11.0, 9.6) if grid else (13.0, 5.4), layout="constrained")
    plot_index_histograms(ds, [index], log=log,
                          axes=np.array([fig.add_subplot(rows, cols, 1)]))
    if grid:
        plot_grid_slice(ds, index, ax=fig.add_subplot(rows, cols, 2), log=log)
    stats = ("median", "min")
    norm = colour_norm([binned_index(ds, index, statistic=s).values for s in stats], log=log)
    first = 3 if grid else 2
    panels = [plot_binned(ds, index, statistic=stat, ax=fig.add_subplot(rows, cols, first + k),
                          log=log, norm=norm, colorbar=False)
              for k, stat in enumerate(stats)]
    bar = fig.colorbar(panels[0].stiffkit_mesh, ax=panels, shrink=0.9)
    bar.set_label(index_label(ds, index) + " (median and min per bin)")
    fig.suptitle(f"{ds.attrs.get('title', 'stiffness map')}: {ds.sizes['sample']:,} samples",
                 fontsize=10)
    return fig
