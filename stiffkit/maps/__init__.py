"""Workspace maps: stiffness at many configurations, as a labelled dataset, at scale.

::

    import stiffkit
    from stiffkit.maps import stiffness_map, SobolSampler, map_summary, load_map

    robot = stiffkit.load_robot("ur5")
    ds = stiffness_map(robot, SobolSampler(4096, seed=1), method="vjm", payload=5.0)
    map_summary(ds)                      # mean, min, max, percentiles of every index
    ds.k_min.attrs["units"]              # 'N/m'

    # long maps: stream to disk (resumable), on local processes or a Dask cluster
    stiffness_map(robot, SobolSampler(2**20, seed=1), workers=2, out="ur5.zarr")
    stiffness_map(robot, SobolSampler(2**20, seed=1), scheduler="local", out="ur5.nc")

Every map entry is the compliance ``stiffkit.cartesian_stiffness`` gives at that configuration
(bit for bit), at the frame's origin with world axes (``LOCAL_WORLD_ALIGNED``). The layout of a
map and its files is described in :mod:`stiffkit.maps.dataset`.

Optional packages are imported on first use: xarray, h5netcdf (with h5py), zarr and tqdm with
``pip install "stiffkit[maps]"``; Dask with ``pip install "stiffkit[distributed]"``;
matplotlib for the plots with ``pip install "stiffkit[plot]"``.
"""

from .binned import binned_index, plot_binned
from .driver import stiffness_map
from .errors import (
    DiskFull,
    IncompleteMap,
    MapError,
    MapLocked,
    MapMismatch,
    NotAMap,
    NoWorkers,
    NoWorkerWarning,
    UnknownIndex,
)
from .files import load_map, save_map
from .plots import plot_grid_slice, plot_index_histograms, plot_map, plot_positions
from .samplers import ArraySampler, GridSampler, Sampler, SobolSampler, UniformSampler
from .summary import INDEX_NAMES, index_histogram, map_summary

__all__ = [
    "stiffness_map",
    "load_map",
    "save_map",
    "map_summary",
    "index_histogram",
    "INDEX_NAMES",
    "Sampler",
    "UniformSampler",
    "SobolSampler",
    "GridSampler",
    "ArraySampler",
    "plot_index_histograms",
    "plot_positions",
    "plot_grid_slice",
    "plot_map",
    "plot_binned",
    "binned_index",
    "MapError",
    "NotAMap",
    "IncompleteMap",
    "MapMismatch",
    "UnknownIndex",
    "MapLocked",
    "DiskFull",
    "NoWorkers",
    "NoWorkerWarning",
]
