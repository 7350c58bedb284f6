"""Drawing stiffness over the robot in a browser (meshcat): ``pip install stiffkit[viz]``.

::

    import numpy as np, stiffkit, stiffkit.viz
    robot = stiffkit.load_robot("ur5")
    q = [0.0, -1.2, 1.5, -1.9, -1.57, 0.0]
    with stiffkit.viz.Viewer(robot) as viewer:         # a meshcat server on 127.0.0.1
        viewer.show(q, wrench=[0, 0, -100, 0, 0, 0], method="vjm")
        print(viewer.url)                             # the live scene
        viewer.save_html("ur5.html")                  # the same scene, no server needed

What is drawn, where and in which colour is computed without any viewer in
:mod:`stiffkit.viz.overlays` and :mod:`stiffkit.viz.ghost` (plain dataclasses, world frame, SI
units, stated scales); :mod:`stiffkit.viz.meshcat_backend` turns them into a meshcat scene and
:mod:`stiffkit.viz.server` makes sure no server process outlives its owner.

The live explorer (``pip install stiffkit[explore]``, viser): ``stiffkit.viz.explore(robot)``
(:mod:`stiffkit.viz.explorer`) shows joint sliders and the same overlays, updated live, in a
browser page or a notebook cell; :class:`ViserViewer` is viser as a full alternative backend
(``stiffkit view --backend viser``).

Imports are lazy: ``import stiffkit.viz`` works without meshcat or viser; using either without
it raises :class:`stiffkit.errors.MissingExtra` naming the extra to install.
"""

from __future__ import annotations

import importlib
from typing import Any

from ..errors import MissingExtra

__all__ = [
    "Viewer",
    "view",
    "build_overlays",
    "ellipsoid_overlay",
    "point_cloud_overlay",
    "ghost_overlay",
    "MeshcatServer",
    "ViewerUnavailable",
    "close_all",
    "screenshot",
    "explore",
    "Explorer",
    "ViserViewer",
]

# name -> (module, needs meshcat)
_LAZY = {
    "Viewer": ("meshcat_backend", True),
    "view": ("meshcat_backend", True),
    "build_overlays": ("overlays", False),
    "ellipsoid_overlay": ("overlays", False),
    "point_cloud_overlay": ("overlays", False),
    "ghost_overlay": ("ghost", False),
    "MeshcatServer": ("server", True),
    "ViewerUnavailable": ("server", False),
    "close_all": ("server", False),
    "screenshot": ("browser", False),
    "explore": ("explorer", False),  # these check for viser themselves
    "Explorer": ("explorer", False),
    "ViserViewer": ("viser_backend", False),
}


def _require_meshcat() -> None:
    try:
        import meshcat  # noqa: F401
        import meshcat.servers.zmqserver  # noqa: F401  (tornado, pyzmq)
    except ImportError as exc:
        raise MissingExtra(
            f"drawing with meshcat needs the 'viz' extra ({exc.name or exc} is missing): "
            "pip install stiffkit[viz]"
        ) from None


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'stiffkit.viz' has no attribute {name!r}")
    module, needs = _LAZY[name]
    if needs:
        _require_meshcat()
    return getattr(importlib.import_module(f".{module}", __name__), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
