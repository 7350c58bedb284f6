"""Figures of the task-space tools: objective over the free angle, deflection along a path,
task-space heatmaps. matplotlib is imported on first use (``pip install "stiffkit[plot]"``);
every axis and colour bar states its quantity and unit.
"""

from __future__ import annotations

import math

import numpy as np

from .._optional import require
from ..errors import InputError

__all__ = ["plot_posture", "plot_path", "plot_task_map", "plot_task_figure", "task_grid"]


def _plt(what: str):
    return require("matplotlib.pyplot", needed_for=what)


def plot_posture(result, ax=None):
    """The objective over the free angle per branch; the optimum (star) and the reference
    (diamond) marked."""
    if ax is None:
        _, ax = _plt("PostureResult.plot").subplots(figsize=(7.0, 4.2), layout="constrained")
    for c in result.curves:
        if np.any(np.isfinite(c.value)):
            ax.plot(np.degrees(c.phi), c.value, lw=1.4, label=c.branch)
    ax.plot([math.degrees(result.free_angle)], [result.value], "k*", ms=13,
            label=f"optimum {result.value:.4g} {result.unit}")
    if result.reference_q is not None and math.isfinite(result.reference_value):
        ax.plot([math.degrees(result.reference_free_angle)], [result.reference_value], "kD",
                ms=7, mfc="none", label=f"reference {result.reference_value:.4g} {result.unit}")
    ax.set_xlabel("free angle φ about the tool axis [deg]")
    ax.set_ylabel(f"{result.objective} [{result.unit}]")
    sense = "minimised" if result.sense == "min" else "maximised"
    ax.set_title(f"{result.robot}: {result.objective} ({sense}) over the free angle, every "
                 f"branch ({result.method})", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_path(result, axes=None):
    """Tool deflection [mm] along the path for the chosen and the reference postures, and the
    free angle [deg]; branch switches as vertical lines. Returns the two Axes."""
    if axes is None:
        _, axes = _plt("PathResult.plot").subplots(2, 1, figsize=(7.0, 5.2), sharex=True,
                                                   layout="constrained")
    k = np.arange(len(result))
    top, bottom = axes
    if result.deflection is not None:
        top.plot(k, 1e3 * np.linalg.norm(result.deflection[:, :3], axis=1), label="chosen")
        top.plot(k, 1e3 * np.linalg.norm(result.reference_deflection[:, :3], axis=1), "--",
                 label="reference")
        top.set_ylabel("tool deflection |δp| [mm]")
    else:
        top.plot(k, result.value, label="chosen")
        top.plot(k, result.reference_value, "--", label="reference")
        top.set_ylabel(f"{result.objective} [{result.unit}]")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.plot(k, np.round(np.degrees(result.free_angle), 6))
    bottom.ticklabel_format(axis="y", useOffset=False)
    bottom.set_ylabel("free angle φ [deg]")
    bottom.set_xlabel("waypoint")
    bottom.grid(alpha=0.3)
    for w, _, to in result.switches:
        for ax in axes:
            ax.axvline(w, color="0.5", lw=0.8)
        bottom.annotate(to, (w, bottom.get_ylim()[1]), fontsize=6, rotation=90, va="top")
    top.set_title(f"{result.robot}: {len(result)} waypoints, {len(result.switches)} branch "
                  f"switch(es), objective {result.objective}", fontsize=9)
    return axes


def task_grid(ds) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], tuple[int, ...]]:
    """Origin (3,), axes (k, 3), offsets per axis [m] and the shape of a task map's grid."""
    if ds.attrs.get("sampler") != "task":
        raise InputError("this map is not a task-space map (stiffkit.task.task_map)")
    shape = tuple(int(v) for v in np.atleast_1d(ds.attrs["grid_shape"]))
    axes = np.asarray(ds.attrs["grid_axes"], dtype=float).reshape(len(shape), 3)
    lo = np.atleast_1d(np.asarray(ds.attrs["grid_lower"], dtype=float))
    hi = np.atleast_1d(np.asarray(ds.attrs["grid_upper"], dtype=float))
    offs = [np.linspace(a, b, c) if c > 1 else np.array([0.5 * (a + b)])
            for a, b, c in zip(lo, hi, shape, strict=True)]
    return np.asarray(ds.attrs["grid_origin"], dtype=float), axes, offs, shape


def _axis_name(v: np.ndarray) -> str:
    names = {(1, 0, 0): "x", (0, 1, 0): "y", (0, 0, 1): "z", (-1, 0, 0): "-x",
             (0, -1, 0): "-y", (0, 0, -1): "-z"}
    key = tuple(int(round(c)) for c in v)
    if np.allclose(v, key):
        return names.get(key, str(key))
    return "(" + ", ".join(f"{c:.3g}" for c in v) + ")"


def plot_task_map(ds, index: str = "k_min", *, ax=None, log: bool = True, cmap: str = "viridis",
                  at: int | None = None):
    """A heatmap of ``index`` over a task map's plane (or a slice of a box at ``at`` along the
    third axis); masked (unreachable) cells blank. Returns the Axes."""
    from ..maps.summary import check_index, index_values

    check_index(ds, index)
    origin, axes, offs, shape = task_grid(ds)
    if len(shape) < 2:
        raise InputError("a heatmap needs a plane or a box (two or three grid axes)")
    Z = index_values(ds, index).reshape(shape)
    reach = np.asarray(ds["reachable"].values, dtype=float).reshape(shape) > 0.5
    Z = np.where(reach, Z, np.nan)
    title = ""
    if len(shape) == 3:
        k = shape[2] // 2 if at is None else int(at)
        Z = Z[:, :, k]
        title = f" at {offs[2][k]:.3g} m along {_axis_name(axes[2])}"
    if ax is None:
        _, ax = _plt("plot_task_map").subplots(figsize=(6.0, 4.8), layout="constrained")
    colors = require("matplotlib.colors", needed_for="plot_task_map")
    finite = Z[np.isfinite(Z)]
    norm = None
    if log and finite.size and np.all(finite > 0):
        norm = colors.LogNorm(vmin=finite.min(), vmax=finite.max())
    mesh = ax.pcolormesh(offs[0], offs[1], np.ma.masked_invalid(Z).T, shading="nearest",
                         cmap=cmap, norm=norm)
    bar = ax.figure.colorbar(mesh, ax=ax)
    bar.set_label(f"{index} [{ds[index].attrs.get('units', '')}]")
    o = ", ".join(f"{v:.3g}" for v in origin)
    ax.set_xlabel(f"offset along {_axis_name(axes[0])} from ({o}) [m]")
    ax.set_ylabel(f"offset along {_axis_name(axes[1])} [m]")
    ax.set_aspect("equal")
    n_mask = int(np.sum(~reach))
    ax.set_title(f"{ds.attrs.get('robot', '')}: {index} over the tool plane{title}, "
                 f"{ds.attrs.get('method', '')}; {n_mask} of {reach.size} cells masked "
                 "(unreachable)", fontsize=8)
    return ax


def plot_task_figure(ds, index: str = "k_min", *, log: bool = True):
    """One figure for ``stiffkit map-plot`` of a task map: the heatmap and the histogram."""
    from ..maps.plots import plot_index_histograms

    plt = _plt("plot_task_figure")
    fig = plt.figure(figsize=(11.0, 4.6), layout="constrained")
    plot_task_map(ds, index, ax=fig.add_subplot(1, 2, 1), log=log)
    plot_index_histograms(ds, [index], log=log, axes=np.array([fig.add_subplot(1, 2, 2)]))
    fig.suptitle(f"{ds.attrs.get('title', 'task map')}: {ds.attrs.get('reachable_cells', '')} "
                 f"reachable cells", fontsize=10)
    return fig
