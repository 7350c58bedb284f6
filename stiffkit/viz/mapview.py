r"""Which samples of a workspace map the viewer draws, so the robot stays in sight.

A map of 10^5 tool positions fills the workspace: drawn whole, its outer shell hides the robot
and every value inside it. The viewer therefore draws a **cutaway**: only the samples farther
from the camera than everything else in the scene (robot, ellipsoids, ghost, arrows, labels)
by a margin, i.e. behind the plane facing the camera

.. math:: -\mathbf{p} \cdot \mathbf{d} > \max_{\mathbf{o}} (-\mathbf{o} \cdot \mathbf{d}) + m,

with :math:`\mathbf{d}` the unit vector from the scene towards the camera and
:math:`\mathbf{o}` the points of the scene. The cut face shows the index *inside* the
workspace at that depth, with the robot in front of it. The cut is made when the points,
laid side by side, would cover more than half of the cloud's projected area
(:func:`coverage`): a sparse cloud hides nothing and is drawn whole. At most ``max_points``
samples are drawn (a seeded random subset) and the point size follows their mean spacing.
The legend states how many samples are drawn and how they were chosen.
"""

from __future__ import annotations

import numpy as np

__all__ = ["behind", "subsample", "mean_spacing", "point_size", "coverage", "MAX_POINTS",
           "HIDING_COVERAGE"]

#: Most map samples drawn at once (a seeded random subset beyond that).
MAX_POINTS = 50_000
#: The cloud is cut away behind the robot when its points would cover more than this fraction
#: of its projected area (:func:`coverage`).
HIDING_COVERAGE = 0.5


def _depth(points: np.ndarray, toward_camera) -> np.ndarray:
    d = np.asarray(toward_camera, dtype=float)
    d = d / np.linalg.norm(d)
    return -(np.asarray(points, dtype=float).reshape(-1, 3) @ d)


def behind(positions, toward_camera, scene_points, *, margin: float) -> np.ndarray:
    """Bool mask (n,): the ``positions`` [m] farther from the camera than every one of the
    ``scene_points`` [m] by at least ``margin`` [m], along ``toward_camera`` (the direction
    from the scene towards the camera, world axes)."""
    limit = float(np.max(_depth(scene_points, toward_camera))) + float(margin)
    return _depth(positions, toward_camera) > limit


def subsample(mask: np.ndarray, max_points: int, *, seed: int = 0) -> np.ndarray:
    """``mask`` with at most ``max_points`` True entries (a random subset, seeded)."""
    idx = np.flatnonzero(mask)
    if len(idx) <= max_points:
        return np.asarray(mask, dtype=bool)
    chosen = np.random.default_rng(seed).choice(idx, size=int(max_points), replace=False)
    out = np.zeros(len(mask), dtype=bool)
    out[chosen] = True
    return out


def mean_spacing(positions) -> float:
    """Mean distance between neighbouring points of a cloud [m]: the cube root of its bounding
    box volume per point (the box's smallest side stands in for a flat cloud's missing one)."""
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    if len(p) < 2:
        return 0.0
    sides = np.ptp(p, axis=0)
    floor = max(float(np.max(sides)) * 1e-3, 1e-9)
    sides = np.where(sides > floor, sides, 0.0)
    nonzero = sides[sides > 0]
    if nonzero.size == 0:
        return 0.0
    return float((np.prod(nonzero) / len(p)) ** (1.0 / nonzero.size))


def point_size(positions, reach: float) -> float:
    """Drawn point size [m]: 0.7 of the mean spacing, within 0.4 % to 1.5 % of ``reach``."""
    return float(np.clip(0.7 * mean_spacing(positions), 0.004 * reach, 0.015 * reach))


def coverage(positions, size: float) -> float:
    """How much of the cloud's projected area its points cover when drawn ``size`` [m] wide:
    ``n size² / A``, with ``A`` the product of the two longest sides of the bounding box (above
    1: points overlap on screen, whatever the viewing direction)."""
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    if len(p) == 0:
        return 0.0
    sides = np.sort(np.ptp(p, axis=0))[::-1]
    area = max(float(sides[0] * sides[1]), float(sides[0]) * size, size * size)
    return len(p) * size * size / area
