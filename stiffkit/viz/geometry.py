"""The robot's visual geometry for drawing: URDF meshes where found, simple shapes elsewhere.

:func:`visual_model` builds a ``pinocchio.GeometryModel`` (no viewer needed) from the URDF text:
every mesh URI is resolved with the robot's ``package_dirs`` (``package://``, ``file://`` and
paths relative to the URDF) and used only inside the robot's folders
(:mod:`stiffkit.viz.mesh_files`); visuals whose mesh cannot be found are dropped (with the
warning of :func:`stiffkit.robot.warn_missing_meshes`), those outside the robot's folders too
(with an :class:`~stiffkit.viz.mesh_files.OutsideMeshWarning`), and replaced by **beam
shapes**: for every link with
a section in the stiffness spec, one cylinder (circle, tube) or box (rectangle, box) per
centre-line segment, of the section's outer size. Links that are left without any shape get a
thin cylinder along their default beam axis so the arm stays visible. MJCF models are drawn with
these simple shapes only (their geoms and meshes are not read).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from ..core.beams import beam_frame_rotation
from ..errors import SpecError, UrdfError
from ..links import centre_line, default_beam_end, section_y_axis
from ..robot import warn_missing_meshes
from ..sources import parse_xml
from .mesh_files import locate_mesh, mesh_roots, warn_outside

__all__ = ["visual_model", "beam_geometry", "BEAM_PREFIX"]

#: Name prefix of the beam shapes added by stiffkit.
BEAM_PREFIX = "beam:"
#: Colour (RGBA) of meshes whose URDF visual gives no material: meshes are drawn from their
#: triangles only (never their files' own materials), and Pinocchio's default (0.9 grey) all but
#: vanishes against the light background.
MESH_RGBA = "0.50 0.54 0.60 1"


def _resolved_xml(robot, allow_outside: bool = False) -> tuple[str, set[str], list]:
    """URDF text with absolute mesh paths and without visuals whose mesh is missing (or,
    unless ``allow_outside``, outside the mesh roots); the links whose visual was dropped for
    a missing mesh, and the mesh files skipped as outside."""
    root = parse_xml(robot.source.xml)  # a fresh tree (edited below); namespaced names allowed
    roots = mesh_roots(robot.source)
    dropped: set[str] = set()
    outside: dict[str, object] = {}
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for vis in list(link.findall(tag)):
                mesh = vis.find("geometry/mesh")
                if mesh is None or not mesh.get("filename"):
                    continue
                found = locate_mesh(mesh.get("filename"), robot.source, roots)
                if found.outside is not None and not allow_outside:
                    link.remove(vis)
                    if tag == "visual":
                        outside.setdefault(found.uri, found)
                elif found.path is None:
                    link.remove(vis)
                    if tag == "visual":
                        dropped.add(link.get("name", ""))
                else:
                    mesh.set("filename", str(found.path))
                    if tag == "visual" and vis.find("material") is None:
                        ET.SubElement(ET.SubElement(vis, "material", name="stiffkit_mesh"),
                                      "color", rgba=MESH_RGBA)
    return ET.tostring(root, encoding="unicode"), dropped, list(outside.values())


def _segment_object(name: str, joint_id: int, a: np.ndarray, b: np.ndarray, section,
                    radius: float | None, y_hint=None) -> pin.GeometryObject:
    import coal

    length = float(np.linalg.norm(b - a))
    R = beam_frame_rotation(b - a, y_hint)  # columns: x along the beam, y, z
    mid = 0.5 * (a + b)
    if section is not None and section.shape in ("rectangle", "box"):
        d = section.dimensions
        geom = coal.Box(length, float(d["width"]), float(d["height"]))
        placement = pin.SE3(R, mid)
    else:
        if radius is None:
            d = section.dimensions
            radius = 0.5 * float(d.get("diameter", d.get("outer_diameter", 0.01)))
        geom = coal.Cylinder(float(radius), length)
        placement = pin.SE3(R[:, [1, 2, 0]], mid)  # coal cylinders lie along their z
    obj = pin.GeometryObject(name, joint_id, placement, geom)
    obj.meshColor = np.array([0.55, 0.60, 0.68, 1.0])
    return obj


def beam_geometry(robot, link: str, *, radius: float | None = None) -> list:
    """Beam shapes of ``link`` along its centre line (one per segment), in its joint frame."""
    model = robot.model
    fid = robot.link_frame_id(link)
    jid = model.frames[fid].parentJoint
    spec = robot.spec.links.get(link) if robot.spec is not None else None
    section = spec.section if spec is not None else None
    if section is not None:
        pts = centre_line(robot, link)
    else:
        end = default_beam_end(robot, link)
        if end is None:
            return []
        frame = model.frames[fid].placement
        pts = np.array([frame.act(np.zeros(3)), frame.act(end)])
        radius = radius or 0.01 * float(robot.length_scale)
    out = []
    for s in range(len(pts) - 1):
        if np.linalg.norm(pts[s + 1] - pts[s]) < 1e-9:
            continue
        y_hint = section_y_axis(robot, link, pts[s + 1] - pts[s]) if section else None
        out.append(_segment_object(f"{BEAM_PREFIX}{link}[{s}]", jid, pts[s], pts[s + 1],
                                   section, radius, y_hint))
    return out


def visual_model(robot, *, beams: str | bool = "auto",
                 allow_outside_meshes: bool = False) -> pin.GeometryModel:
    """Visual ``pinocchio.GeometryModel`` of ``robot`` (see the module docstring).

    Parameters
    ----------
    robot : Robot
    beams : "auto", True or False
        ``"auto"``: beam shapes for links left without any visual (missing meshes, meshes
        outside the robot's folders, or none in the URDF); ``True``: beam shapes for every link
        with a section too; ``False``: never.
    allow_outside_meshes : bool
        Also read mesh files outside the robot's folders (:mod:`stiffkit.viz.mesh_files`).
    """
    if robot.source.format == "mjcf":  # MJCF models are drawn with simple shapes only
        geom = pin.GeometryModel()
    else:
        xml, dropped, outside = _resolved_xml(robot, allow_outside_meshes)
        if dropped:
            warn_missing_meshes(robot)
        warn_outside(robot, outside)
        try:
            geom = pin.buildGeomFromUrdfString(robot.model, xml, pin.GeometryType.VISUAL)
        except (RuntimeError, ValueError) as exc:
            raise UrdfError(f"Pinocchio could not build the visual geometry of {robot.name!r}: "
                            f"{exc}. Pass package_dirs= to load_robot for package:// meshes"
                            ) from None
    if beams is False:
        return geom
    model = robot.model
    drawn = {model.frames[o.parentFrame].name for o in geom.geometryObjects
             if o.parentFrame < len(model.frames)}
    section_links = set(robot.spec.links) if robot.spec is not None else set()
    for link in robot.link_names:
        has_section = link in section_links and robot.spec.links[link].section is not None
        want = (beams is True and has_section) or (link not in drawn)
        if not want:
            continue
        try:
            for obj in beam_geometry(robot, link):
                geom.addGeometryObject(obj)
        except SpecError:  # no beam axis: nothing sensible to draw for this link
            continue
    return geom
