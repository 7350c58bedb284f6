r"""The map as a labelled dataset: variables, attributes, NetCDF/Zarr files, and resumable parts.

Layout of a map (``xarray.Dataset``), every variable with a ``units`` attribute:

============  ========================  ===========================================================
variable      dims                      meaning
============  ========================  ===========================================================
``q``         (sample, coordinate)      configuration [rad or m; (cos θ, sin θ) for continuous]
``position``  (sample, axis)            origin of ``frame`` in the world (base) frame [m]
``compliance`` (sample, row, col)       ``C`` at ``frame``'s origin, world axes
                                        [m/N, m/(N·m); rad/N, rad/(N·m)]
``k_min`` ...  (sample,)                :func:`stiffkit.indices.scalar_indices` (units in
                                        :data:`stiffkit.indices.INDEX_UNITS`)
``deflection`` (sample, component)      ``δx = C w`` [m, rad] when a wrench or payload is given
``k_min_std`` (sample,)                 with ``uncertainty=True``: std of ``k_min`` [N/m]
``deflection_std`` (sample, component)  with ``uncertainty=True`` and a wrench: std of ``δx``
                                        [m, rad] (:mod:`stiffkit.uncertainty.maps`)
============  ========================  ===========================================================

``row``, ``col`` and ``component`` run over ``x, y, z, rx, ry, rz`` ([linear; angular]);
``axis`` over ``x, y, z``. The dataset's attributes name the robot, method, frame, reference
frame (``LOCAL_WORLD_ALIGNED``), the spec (source, text, SHA-256), the sampler and seed, and the
stiffkit and Pinocchio versions.

Files (:mod:`stiffkit.maps.files`): ``.nc`` is NetCDF-4 written with h5netcdf, ``.zarr`` a
Zarr (v3) store, uncompressed. A map still being computed lives in ``<out>.parts/``
(:mod:`stiffkit.maps.parts`): for NetCDF one ``.npz`` per chunk, each written to a temporary
name and renamed, so a killed process never leaves half a chunk, merged at the end; for Zarr
the workers write their rows straight into ``<out>.parts/store.zarr`` and then mark the chunk
done, so nothing is merged. Either way the final file gets its ``complete`` attribute last and
is renamed into place, and ``load_map`` refuses anything incomplete with a message that says
how to resume it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._optional import require
from ..indices import INDEX_UNITS

__all__ = [
    "FORMAT_VERSION",
    "SUFFIXES",
    "INDEX_DESCRIPTIONS",
    "variable_schema",
    "build_dataset",
    "attrs_for_netcdf",
]

#: Version of the on-disk layout (attribute ``stiffkit_map``).
FORMAT_VERSION = 1
#: File suffixes a map can be saved to.
SUFFIXES = (".nc", ".zarr")
COMPONENTS = "x, y, z, rx, ry, rz"

#: One-line meaning of every scalar index (``long_name`` attributes).
INDEX_DESCRIPTIONS = {
    "k_min": "smallest translational stiffness under a pure force",
    "k_max": "largest translational stiffness under a pure force (inf: a rigid direction)",
    "k_mean": "harmonic-mean translational stiffness, 3 / tr(C_tt)",
    "condition": "translational stiffness condition number k_max / k_min (inf: a rigid "
                 "direction)",
    "kr_min": "smallest rotational stiffness under a pure moment",
    "kr_max": "largest rotational stiffness under a pure moment (inf: a rigid direction)",
    "kr_mean": "harmonic-mean rotational stiffness, 3 / tr(C_rr)",
    "condition_rot": "rotational stiffness condition number kr_max / kr_min (inf: a rigid "
                     "direction)",
    "compliance_max": "largest displacement per unit force",
    "compliance_rot_max": "largest rotation per unit moment",
}


def _q_units(robot) -> tuple[str, str]:
    names, units = [], []
    for j in robot.joints:
        if j.kind == "continuous":
            names += [f"{j.name}.cos", f"{j.name}.sin"]
            units += ["1", "1"]
        else:
            names.append(j.name)
            units.append(j.position_unit)
    unit = units[0] if len(set(units)) == 1 else ", ".join(units)
    return ", ".join(names), unit


def variable_schema(robot, *, deflection: bool, uncertainty: bool = False,
                    frequencies: bool = False, stiffness: bool = True,
                    directions: bool = True) -> dict[str, tuple[tuple[str, ...], dict]]:
    """Name → (dims, attributes) of every variable of a map of ``robot``, in file order
    (``frequencies``: the first natural frequency indices of :mod:`stiffkit.modal.batch`, with
    ``directions`` the lowest along each world axis too; ``stiffness=False``: without the
    compliance and its indices)."""
    names, q_unit = _q_units(robot)
    schema: dict[str, tuple[tuple[str, ...], dict]] = {
        "q": (("sample", "coordinate"),
              {"units": q_unit, "long_name": "configuration", "coordinate_names": names}),
        "position": (("sample", "axis"),
                     {"units": "m", "long_name": "frame origin in the world (base) frame",
                      "axis_names": "x, y, z"}),
    }
    if stiffness:
        schema["compliance"] = (("sample", "row", "col"),
                                {"units": "m/N, m/(N·m); rad/N, rad/(N·m)",
                                 "long_name": "Cartesian compliance C at the frame origin, "
                                              "world axes",
                                 "row_names": COMPONENTS, "col_names": COMPONENTS})
        for name, unit in INDEX_UNITS.items():
            schema[name] = (("sample",),
                            {"units": unit, "long_name": INDEX_DESCRIPTIONS.get(name, name)})
    if frequencies:
        from ..modal.batch import FREQUENCY_INDEX_DESCRIPTIONS, FREQUENCY_INDEX_UNITS

        for name, unit in FREQUENCY_INDEX_UNITS.items():
            if name != "first_frequency" and not directions:
                continue
            schema[name] = (("sample",),
                            {"units": unit, "long_name": FREQUENCY_INDEX_DESCRIPTIONS[name]})
    if deflection and stiffness:
        schema["deflection"] = (("sample", "component"),
                                {"units": "m, m, m, rad, rad, rad",
                                 "long_name": "compliant displacement C w at the frame origin, "
                                              "world axes", "component_names": COMPONENTS})
    if uncertainty and stiffness:
        from ..uncertainty.maps import VARIABLES

        units, meaning = VARIABLES["k_min_std"]
        schema["k_min_std"] = (("sample",), {"units": units, "long_name": meaning})
        if deflection:
            units, meaning = VARIABLES["deflection_std"]
            schema["deflection_std"] = (("sample", "component"),
                                        {"units": units, "long_name": meaning,
                                         "component_names": COMPONENTS})
    return schema


def _dim_sizes(robot) -> dict[str, int]:
    return {"coordinate": robot.nq, "axis": 3, "row": 6, "col": 6, "component": 6}


def build_dataset(arrays: dict[str, np.ndarray], schema: dict, attrs: dict):
    """An in-memory ``xarray.Dataset`` from the map's arrays (see the module docstring)."""
    xr = require("xarray", needed_for="stiffness maps")
    data_vars = {name: (dims, arrays[name], dict(vattrs)) for name, (dims, vattrs) in
                 schema.items()}
    return xr.Dataset(data_vars, attrs=dict(attrs))


def attrs_for_netcdf(attrs: dict[str, Any]) -> dict[str, Any]:
    """Attributes with NetCDF-safe types (str, int, float, 1-D numeric arrays)."""
    out = {}
    for k, v in attrs.items():
        if v is None:
            continue
        if isinstance(v, bool):
            v = int(v)
        elif isinstance(v, (list, tuple)):
            v = np.asarray(v)
        out[k] = v
    return out
