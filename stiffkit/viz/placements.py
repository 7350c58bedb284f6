"""Where each piece of the robot's geometry goes, for any viewer backend (no viewer here).

Every backend (meshcat, viser) places the same things: the robot's visual geometry objects at
``oMi[parent] · placement · diag(meshScale)``, the ghost's objects at the ghost joint frames
(links whose beam bends are drawn as their bent centre line instead), and a camera that keeps
the whole scene in view. All in the robot's world (base) frame [m].
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin

from .geometry import BEAM_PREFIX

__all__ = ["safe_name", "geometry_transforms", "ghost_objects", "is_shape", "joint_placements",
           "scene_points", "fit_camera", "view_direction", "legend_items"]


def safe_name(name: str) -> str:
    """``name`` as one scene-path component (runs of other characters become ``_``)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")


def is_shape(obj) -> bool:
    """True for a primitive shape (box, cylinder, sphere...), False for a mesh."""
    import coal

    return isinstance(obj.geometry, coal.ShapeBase)


def joint_placements(robot, q) -> list:
    """``oMi`` (pinocchio.SE3) of every joint of ``robot`` at ``q`` [rad or m], index 0 the base."""
    from ..state import as_configuration

    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, as_configuration(robot, q, warn_limits=False))
    return [pin.SE3(m) for m in data.oMi]


def geometry_transforms(objects, placements, *, scaled=None) -> dict[str, np.ndarray]:
    """``{name: [R diag(meshScale), p]}`` (4x4, world) of geometry ``objects`` at joint frames
    ``placements`` (SE3 or 4x4 arrays, one per joint).

    ``scaled`` (name → bool), when given, says which transforms carry ``meshScale``: False for
    meshes sent as triangles whose vertices carry it already (the meshcat backend)."""
    out = {}
    for obj in objects:
        P = placements[obj.parentJoint]
        P = np.asarray(P.homogeneous if hasattr(P, "homogeneous") else P)
        T = P @ np.array(obj.placement.homogeneous)
        if scaled is None or scaled[obj.name]:
            T = T @ np.diag(np.concatenate([np.asarray(obj.meshScale).reshape(3), [1.0]]))
        out[obj.name] = T
    return out


def ghost_objects(robot, gmodel, bent_links) -> list:
    """Geometry objects of the ghost: all of ``gmodel``'s but the beam shapes and primitive
    shapes of ``bent_links`` (drawn as their bent centre lines)."""
    model = robot.model
    bent = set(bent_links)
    out = []
    for obj in gmodel.geometryObjects:
        link = (model.frames[obj.parentFrame].name if obj.parentFrame < len(model.frames)
                else "")
        if link in bent and (obj.name.startswith(BEAM_PREFIX) or is_shape(obj)):
            continue
        out.append(obj)
    return out


def _label_size_estimate(label) -> tuple[float, float]:
    """Width and height [m] of a text label: about 0.6 of its height per character, plus a
    margin (DejaVu Sans averages 0.55 em per character)."""
    h = float(label.height)
    return 0.6 * h * len(label.text) + h, h


def scene_points(robot, overlays=None, cloud=None, *, robot_only: bool = False,
                 label_size=None) -> np.ndarray:
    """Points (n, 3) [m] a view must keep in sight: the joints (at the overlays' ``q``, else
    neutral), the result frame, the ellipsoids' principal tips, arrow ends, ghost joints, the
    labels' whole extent (``label_size(label)`` gives a label's width and height [m]; default
    an estimate from its text) and the map's finite points."""
    q = overlays.q if overlays is not None else pin.neutral(robot.model)
    pts = [np.array(m.translation) for m in joint_placements(robot, q)]
    if overlays is not None:
        pts.append(overlays.frame_placement[:3, 3])
    if robot_only:
        return np.array(pts)
    if overlays is not None:
        for e in overlays.ellipsoids:
            tips = (e.axes * e.drawn_semi_axes).T  # rows: the scaled principal axes
            pts.extend(e.center + tips)
            pts.extend(e.center - tips)
        pts.extend(a.end for a in overlays.arrows)
        if overlays.ghost is not None:
            pts.extend(overlays.ghost.joint_placements[:, :3, 3])
        for label in overlays.labels:  # the whole text, whichever way the camera looks
            half = 0.5 * max((label_size or _label_size_estimate)(label))
            pts.extend(label.position + half * s for s in np.vstack([np.eye(3), -np.eye(3)]))
    if cloud is not None:
        pts.extend(cloud.positions[np.all(np.isfinite(cloud.positions), axis=1)])
    return np.array(pts)


def view_direction(arm_points) -> np.ndarray:
    """The default unit vector from the scene towards the camera (world axes): from above for
    a flat arm (``arm_points`` spread in z under 5 % of x, y), else obliquely."""
    arm = np.asarray(arm_points, dtype=float)
    flat = np.ptp(arm[:, 2]) < 0.05 * max(np.ptp(arm[:, 0]), np.ptp(arm[:, 1]))
    direction = np.array([0.3, -0.6, 1.0]) if flat else np.array([1.0, -1.25, 0.65])
    return direction / np.linalg.norm(direction)


def fit_camera(points, arm_points, *, target=None, fov_deg: float = 75.0,
               direction=None) -> tuple[np.ndarray, np.ndarray]:
    """Camera ``(position, target)`` [m, world] looking at ``target`` (default: the centre of
    ``points``) from the nearest distance that keeps every point in a vertical field of view
    ``fov_deg``, along ``direction`` (default :func:`view_direction` of ``arm_points``)."""
    pts = np.asarray(points, dtype=float)
    target = (0.5 * (pts.min(axis=0) + pts.max(axis=0)) if target is None
              else np.asarray(target, dtype=float))
    direction = (view_direction(arm_points) if direction is None
                 else np.asarray(direction, dtype=float) / np.linalg.norm(direction))
    rel = pts - target
    along = rel @ direction
    across = np.linalg.norm(rel - np.outer(along, direction), axis=1)
    fit = along + across / (0.85 * np.tan(np.radians(0.5 * fov_deg)))
    return target + max(float(np.max(fit)), 0.2) * direction, target


def legend_items(overlays=None, cloud=None) -> list:
    """``(RGBA, text)`` legend lines of a scene: the overlays' (scales and exaggeration
    stated) and the map's."""
    items = list(overlays.legend) if overlays is not None else []
    if cloud is not None:
        items.append(((0.267, 0.005, 0.329, 1.0), cloud.label))
        if getattr(cloud, "drawn_label", ""):  # how many samples are drawn, and which
            items.append((None, cloud.drawn_label))
    return items
