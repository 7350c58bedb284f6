"""Global indices over a map: statistics and histograms of the scalar indices.

Statistics are taken over the samples where an index is finite: a rigid direction (a singular
compliance block) gives ``k_max = inf`` and ``condition = inf`` while ``k_min``, the softest
stiffness, stays finite (the convention of :mod:`stiffkit.indices`); infinite samples are
counted (``n_inf``) rather than averaged.
"""

from __future__ import annotations

import numpy as np

from .._optional import require
from ..errors import InputError
from ..indices import INDEX_UNITS
from ..modal.batch import FREQUENCY_INDEX_UNITS
from .errors import UnknownIndex

__all__ = ["INDEX_NAMES", "map_summary", "index_histogram", "index_values", "check_index"]

#: Names of the scalar indices a map can hold (the stiffness indices, and the first natural
#: frequencies of a map computed with them, :mod:`stiffkit.modal.batch`).
INDEX_NAMES = tuple(INDEX_UNITS) + tuple(FREQUENCY_INDEX_UNITS)


def check_index(ds, name: str) -> str:
    """``name`` if ``ds`` holds that index, else :class:`UnknownIndex` listing the valid names."""
    valid = [n for n in INDEX_NAMES if n in ds.data_vars]
    if name not in valid:
        raise UnknownIndex(f"unknown index {name!r}; this map holds {', '.join(valid)}")
    return name


def index_values(ds, name: str) -> np.ndarray:
    """The index ``name`` over all samples, shape (n,), in its unit (``ds[name].units``)."""
    return np.asarray(ds[check_index(ds, name)].values, dtype=float)


def map_summary(ds, *, indices=None, percentiles=(5, 25, 50, 75, 95)):
    """Mean, min, max and percentiles of each index over the map, in one table.

    Parameters
    ----------
    ds : xarray.Dataset
        A map from :func:`stiffkit.maps.stiffness_map` or :func:`stiffkit.maps.load_map`.
    indices : sequence of str, optional
        Which indices (default: all of :data:`INDEX_NAMES` the map holds).
    percentiles : sequence of float
        Percentiles in [0, 100] (``numpy.percentile``, linear interpolation).

    Returns
    -------
    pandas.DataFrame
        One row per index: ``unit``, ``n`` (samples), ``n_finite``, ``n_inf``, ``mean``,
        ``std``, ``min``, ``p<k>`` for each percentile, ``max`` — statistics over the finite
        samples, in the index's unit (NaN when no sample is finite).
    """
    pd = require("pandas", needed_for="map summaries")
    names = list([n for n in INDEX_NAMES if n in ds.data_vars] if indices is None else indices)
    pcts = [float(p) for p in percentiles]
    if any(not 0.0 <= p <= 100.0 for p in pcts):
        raise InputError(f"percentiles must lie in [0, 100], got {list(percentiles)}")
    rows = {}
    for name in names:
        v = index_values(ds, name)
        ok = v[np.isfinite(v)]
        unit = INDEX_UNITS.get(name, FREQUENCY_INDEX_UNITS.get(name, ""))
        row = {"unit": ds[name].attrs.get("units", unit), "n": v.size,
               "n_finite": ok.size, "n_inf": int(np.sum(np.isinf(v)))}
        if ok.size:
            row.update(mean=float(ok.mean()), std=float(ok.std()), min=float(ok.min()))
            row.update({f"p{p:g}": float(x) for p, x in zip(pcts, np.percentile(ok, pcts),
                                                             strict=True)})
            row["max"] = float(ok.max())
        else:
            row.update(mean=np.nan, std=np.nan, min=np.nan,
                       **{f"p{p:g}": np.nan for p in pcts}, max=np.nan)
        rows[name] = row
    return pd.DataFrame.from_dict(rows, orient="index")


def index_histogram(ds, name: str, *, bins=50, range=None, log=False):
    """Histogram of the finite values of index ``name``.

    Parameters
    ----------
    bins : int or sequence
        As :func:`numpy.histogram`.
    range : (float, float), optional
        Lower and upper edge, in the index's unit.
    log : bool
        Logarithmically spaced bins (positive values only) — stiffness spans decades.

    Returns
    -------
    counts : ndarray of int
    edges : ndarray of float
        Bin edges in the index's unit (``ds[name].units``).
    """
    v = index_values(ds, name)
    v = v[np.isfinite(v)]
    if log:
        v = v[v > 0]
        if isinstance(bins, int) and v.size:
            lo, hi = range if range is not None else (v.min(), v.max())
            bins = np.geomspace(lo, hi if hi > lo else lo * 1.0001, bins + 1)
            range = None
    if v.size == 0:
        return np.zeros(bins if isinstance(bins, int) else len(bins) - 1, dtype=int), \
            np.linspace(0.0, 1.0, (bins if isinstance(bins, int) else len(bins) - 1) + 1)
    return np.histogram(v, bins=bins, range=range)
