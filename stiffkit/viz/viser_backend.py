"""The viser backend: the same overlays as meshcat, in a viser scene with native GUI controls.

``pip install stiffkit[explore]``. :class:`ViserViewer` draws what :mod:`stiffkit.viz.overlays`
and :mod:`stiffkit.viz.ghost` computed — it computes nothing of its own — and keeps every scene
node so that a new configuration only moves nodes (the live explorer's fast path,
:mod:`stiffkit.viz.explorer`). Scene layout (viser names, world frame [m])::

    /stiffkit/robot/visuals/<geometry>            the robot at q
    /stiffkit/ghost/visuals/<geometry>            the deflected ghost (translucent)
    /stiffkit/ghost/centre_lines/<segment>/<k>    bent beam centre lines (cylinder pieces)
    /stiffkit/ellipsoid/translation/{surface,axes}  (and rotation): unit sphere and axes, each
                                                  placed at [axes diag(semi-axes), centre]
    /stiffkit/wrench/force/{shaft,head1}, /stiffkit/wrench/moment/{shaft,head1,head2}
    /stiffkit/map/points                          workspace map point cloud
    /stiffkit/labels/<name>                       text labels

A node's placement is its pose (``position``, ``wxyz``) times ``diag(scale)``; it equals the
matrix the meshcat backend sets on the node of the same path (:meth:`ViserViewer.transforms`).
The legend (the meshcat legend image, with the map's colour bar) is in the GUI panel.

The server (:func:`start_server`) runs in this process (threads), listens on 127.0.0.1 only,
never offers viser's public share link, and stops with :meth:`ViserViewer.close` or at exit.
"""

from __future__ import annotations

import contextlib
import errno
import io
import socket
import weakref
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ..errors import InputError, MissingExtra
from .geometry import visual_model
from .legend import legend_png
from .overlays import build_overlays, point_cloud_overlay
from .placements import (
    fit_camera,
    geometry_transforms,
    ghost_objects,
    joint_placements,
    legend_items,
)
from .placements import safe_name as _safe
from .placements import scene_points as _scene_points

__all__ = ["ViserViewer", "PortInUse", "start_server", "free_port", "require_viser", "ROOT",
           "HOST"]

ROOT = "/stiffkit"
HOST = "127.0.0.1"


class PortInUse(InputError):
    """The requested port on 127.0.0.1 is taken; the message names a free one."""


def require_viser() -> None:
    """Raise :class:`MissingExtra` naming the extra when viser is not installed."""
    try:
        import viser  # noqa: F401
    except ImportError as exc:
        raise MissingExtra(f"the viser explorer and backend need the 'explore' extra "
                           f"({exc.name or exc} is missing): pip install stiffkit[explore]") \
            from None


def _port_taken(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            s.bind((HOST, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                return True
            raise
    return False


def free_port(start: int = 8080) -> int:
    """The first free port on 127.0.0.1 from ``start`` on (an ephemeral one if none below
    65536)."""
    for port in range(max(int(start), 1024), 65536):
        if not _port_taken(port):
            return port
    with socket.socket() as s:  # pragma: no cover - every port from start on is taken
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


def _port_error(port: int) -> PortInUse:
    other = free_port(port + 1)
    return PortInUse(f"port {port} on {HOST} is in use (another program listens there); "
                     f"port {other} is free: use --port {other} (or port={other}), or 0 for "
                     "any free port")


def start_server(port: int = 0):
    """A ``viser.ViserServer`` on 127.0.0.1:``port`` (0: any free port), quiet, no share link.

    Raises :class:`PortInUse` naming a free port when ``port`` is taken (viser itself would
    silently move to the next one).
    """
    require_viser()
    import viser

    if isinstance(port, bool) or not isinstance(port, (int, np.integer)) or not (
            0 <= port < 65536):
        raise InputError(f"port must be an integer in 0..65535 (0: any free port), got {port!r}")
    port = int(port)
    if port and _port_taken(port):
        raise _port_error(port)
    with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner
        server = viser.ViserServer(host=HOST, port=port, verbose=False)
    if port and server.get_port() != port:  # taken between the check and the bind
        stop_server(server)
        raise _port_error(port)
    server.request_share_url = _no_share_url  # 127.0.0.1 only: never open a public tunnel
    server.gui.configure_theme(show_share_button=False, control_width="large")
    server.scene.configure_default_lights(enabled=True, cast_shadow=False)  # software WebGL
    return server


def _no_share_url(*args, **kwargs) -> None:
    return None


def stop_server(server) -> None:
    """Stop a viser server quietly (idempotent)."""
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


# ---------------------------------------------------------------------------------- geometry
def _wxyz(R: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def decompose(T) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, quaternion (w, x, y, z) and scale of ``T = [R diag(s), p]`` (R proper)."""
    M = np.asarray(T, dtype=float)
    s = np.linalg.norm(M[:3, :3], axis=0)
    R = M[:3, :3] / np.where(s > 0, s, 1.0)
    return M[:3, 3].copy(), _wxyz(R), s


def _wxyz_rows(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (n, 4) (w, x, y, z) of proper rotations R (n, 3, 3) (Shepperd's
    method: the largest of w², x², y², z² is found first, so no division loses digits)."""
    tr = np.trace(R, axis1=1, axis2=2)
    diag = np.diagonal(R, axis1=1, axis2=2)
    cand = np.column_stack([tr, diag])  # 4w²-1 ~ tr, 4x²-1 ~ 2Rxx - tr, ...
    cand[:, 1:] = 2 * diag - tr[:, None]
    k = np.argmax(cand, axis=1)
    out = np.empty((len(R), 4))
    for i in range(4):
        m = k == i
        if not np.any(m):
            continue
        Rm = R[m]
        big = 0.5 * np.sqrt(np.maximum(1.0 + cand[m, i], 0.0))
        f = 0.25 / big
        a, b, c = Rm[:, 2, 1] - Rm[:, 1, 2], Rm[:, 0, 2] - Rm[:, 2, 0], Rm[:, 1, 0] - Rm[:, 0, 1]
        d, e, g = Rm[:, 0, 1] + Rm[:, 1, 0], Rm[:, 0, 2] + Rm[:, 2, 0], Rm[:, 1, 2] + Rm[:, 2, 1]
        cols = {0: (big, a * f, b * f, c * f), 1: (a * f, big, d * f, e * f),
                2: (b * f, d * f, big, g * f), 3: (c * f, e * f, g * f, big)}[i]
        out[m] = np.column_stack(cols)
    return out


def segment_poses(points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses of the cylinders between consecutive ``points`` (n+1, 3) [m]: positions (n, 3),
    quaternions (n, 4) and scales (n, 3) with ``[R(wxyz) diag(scale), position]`` equal to
    :meth:`Primitive.transform` of each piece (vectorised :func:`overlays.axis_frame`)."""
    pts = np.asarray(points, dtype=float)
    d = pts[1:] - pts[:-1]
    length = np.linalg.norm(d, axis=1)
    y = d / np.where(length > 0, length, 1.0)[:, None]
    helper = np.eye(3)[np.argmin(np.abs(y), axis=1)]
    x = helper - np.sum(helper * y, axis=1)[:, None] * y
    x /= np.linalg.norm(x, axis=1)[:, None]
    z = np.cross(x, y)
    R = np.stack([x, y, z], axis=2)
    scale = np.column_stack([np.ones_like(length), np.maximum(length, 1e-12),
                             np.ones_like(length)])
    return 0.5 * (pts[1:] + pts[:-1]), _wxyz_rows(R), scale


def compose(position, wxyz, scale) -> np.ndarray:
    """``[R(wxyz) diag(scale), position]`` (4x4): a node's placement."""
    w, x, y, z = (float(v) for v in wxyz)
    T = np.eye(4)
    T[:3, :3] = pin.Quaternion(w, x, y, z).normalized().matrix() @ np.diag(
        np.broadcast_to(np.asarray(scale, dtype=float), 3))
    T[:3, 3] = position
    return T


@lru_cache(maxsize=64)
def _unit_mesh(shape: str, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a unit shape in the three.js convention the overlays use: a
    sphere of radius 1; a cylinder (``radius``, height 1) or a cone (base ``radius`` at
    y = -1/2, apex at y = +1/2) centred on the origin along y."""
    import trimesh

    if shape == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        return np.asarray(m.vertices, dtype=np.float32), np.asarray(m.faces, dtype=np.uint32)
    if shape == "cylinder":
        m = trimesh.creation.cylinder(radius=radius, height=1.0, sections=24)
    else:
        m = trimesh.creation.cone(radius=radius, height=1.0, sections=24)
        m.apply_translation([0.0, 0.0, -0.5])
    v = np.asarray(m.vertices)
    v = np.column_stack([v[:, 0], v[:, 2], -v[:, 1]])  # z along the shape -> y
    return v.astype(np.float32), np.asarray(m.faces, dtype=np.uint32)


def _coal_mesh(geom) -> tuple[np.ndarray, np.ndarray]:
    import coal

    if isinstance(geom, coal.Box):
        import trimesh

        m = trimesh.creation.box(extents=2.0 * np.asarray(geom.halfSide))
    elif isinstance(geom, (coal.Cylinder, coal.Capsule, coal.Sphere)):
        import trimesh

        if isinstance(geom, coal.Sphere):
            m = trimesh.creation.icosphere(subdivisions=3, radius=geom.radius)
        elif isinstance(geom, coal.Cylinder):  # coal shapes lie along their z
            m = trimesh.creation.cylinder(radius=geom.radius, height=2 * geom.halfLength)
        else:
            m = trimesh.creation.capsule(radius=geom.radius, height=2 * geom.halfLength)
    elif isinstance(geom, coal.BVHModelBase):
        v = np.asarray(geom.vertices(), dtype=np.float32)
        f = np.array([[t[0], t[1], t[2]] for t in (geom.tri_indices(k)
                                                  for k in range(geom.num_tris))], np.uint32)
        return v, f.reshape(-1, 3)
    elif isinstance(geom, coal.Convex):
        v = np.asarray(geom.points(), dtype=np.float32)
        f = np.array([[t[0], t[1], t[2]] for t in (geom.polygons(k)
                                                  for k in range(geom.num_polygons))], np.uint32)
        return v, f.reshape(-1, 3)
    else:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)
    return np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32)


_MESHES: dict = {}


def object_mesh(obj) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (in the object's own units: ``meshScale`` is in the node's scale) and faces of
    a geometry object; cached per mesh file."""
    import coal

    scale = np.asarray(obj.meshScale, dtype=float).reshape(3)
    key = (obj.meshPath, tuple(scale)) if obj.meshPath and not isinstance(
        obj.geometry, coal.ShapeBase) else None
    if key is not None and key in _MESHES:
        return _MESHES[key]
    v, f = _coal_mesh(obj.geometry)
    if not isinstance(obj.geometry, coal.ShapeBase):  # pinocchio's vertices carry meshScale
        v = (v / np.where(scale != 0, scale, 1.0)).astype(np.float32)
    if key is not None:
        _MESHES[key] = (v, f)
    return v, f


def _rgb255(rgba) -> tuple[int, int, int]:
    return tuple(int(round(255 * min(max(float(c), 0.0), 1.0))) for c in tuple(rgba)[:3])


# ---------------------------------------------------------------------------------- viewer
class ViserViewer:
    """A viser scene of one robot with stiffness overlays (same API as the meshcat
    :class:`~stiffkit.viz.meshcat_backend.Viewer` where it applies).

    Parameters
    ----------
    robot : Robot
    server : viser.ViserServer, optional
        Draw into this server (not stopped by :meth:`close`); by default a new one on
        127.0.0.1:``port`` owned by this viewer.
    port : int
        Port of the new server (0: any free port); :class:`PortInUse` names a free one when
        it is taken.
    beams : "auto", True or False
        Beam shapes for links without meshes (:func:`stiffkit.viz.geometry.visual_model`).
    legend : bool
        Show the legend image in the GUI panel.
    """

    def __init__(self, robot, *, server=None, port: int = 0, beams: str | bool = "auto",
                 legend: bool = True, allow_outside_meshes: bool = False):
        require_viser()
        self.robot = robot
        self.server = start_server(port) if server is None else server
        self._finalizer = weakref.finalize(self, stop_server, self.server) if server is None \
            else None
        self._visual_options = dict(beams=beams, allow_outside_meshes=allow_outside_meshes)
        self.visual_model = visual_model(robot, **self._visual_options)
        self._nodes: dict[str, tuple] = {}  # path -> (key, handle)
        self._sent: dict[tuple, np.ndarray] = {}  # (path, property) -> value last sent
        self._touched: set[str] = set()
        self._overlays = None
        self._cloud = None
        self._ghost_names: tuple | None = None
        self._title = robot.name
        self._camera_set = False
        self._legend_key = None
        self._legend = None
        self._show_legend = bool(legend)
        for obj in self.visual_model.geometryObjects:
            self._mesh(f"{ROOT}/robot/visuals/{obj.name}", obj, obj.meshColor)
        self.display(pin.neutral(robot.model))

    # ----------------------------------------------------------------- basics
    @property
    def url(self) -> str:
        """``http://127.0.0.1:PORT`` of the live scene."""
        return f"http://{HOST}:{self.server.get_port()}"

    def _node(self, path: str, key, make):
        """The node at ``path``, (re)made by ``make()`` when its ``key`` changed."""
        old = self._nodes.get(path)
        if old is None or old[0] != key:
            if old is not None:
                old[1].remove()
            self._sent = {k: v for k, v in self._sent.items() if k[0] != path}
            old = (key, make())
            self._nodes[path] = old
        self._touched.add(path)
        handle = old[1]
        if not handle.visible:
            handle.visible = True
        return handle

    def _mesh(self, path: str, obj, rgba):
        v, f = object_mesh(obj)
        a = float(rgba[3])
        return self._node(path, ("object", obj.name, tuple(rgba)),
                          lambda: self.server.scene.add_mesh_simple(
                              path, v, f, color=_rgb255(rgba), opacity=a if a < 1 else None,
                              side="double" if a < 1 else "front", cast_shadow=False,
                              receive_shadow=False))

    def _set(self, handle, name: str, value) -> None:
        """Assign a node property unless it already holds ``value`` (viser's setters cost a
        message each)."""
        key = (handle.name, name)
        arr = np.asarray(value, dtype=float)
        old = self._sent.get(key)
        if old is not None and old.shape == arr.shape and np.array_equal(old, arr):
            return
        self._sent[key] = arr
        setattr(handle, name, arr if arr.ndim > 1 else tuple(float(v) for v in arr))

    def _place(self, handle, T) -> None:
        p, q, s = decompose(T)
        self._set(handle, "position", p)
        self._set(handle, "wxyz", q)
        self._set(handle, "scale", s)

    def transforms(self, prefix: str = ROOT) -> dict[str, np.ndarray]:
        """``{path: placement}`` (4x4) of every shown node under ``prefix``, read back from the
        viser handles (what the browser receives); a batched node (a bent centre line) gives
        one entry ``<path>/<k>`` per instance."""
        out = {}
        for path, (_, h) in self._nodes.items():
            if not (path.startswith(prefix) and h.visible):
                continue
            if hasattr(h, "batched_positions"):
                for k, (p, q, sc) in enumerate(zip(h.batched_positions, h.batched_wxyzs,
                                                   h.batched_scales, strict=True)):
                    out[f"{path}/{k}"] = compose(p, q, sc)
            elif hasattr(h, "scale"):
                out[path] = compose(h.position, h.wxyz, h.scale)
        return out

    def set_robot(self, robot) -> None:
        """Show ``robot``: the same kinematic model with another spec (the explorer's
        "reload spec"); the visuals are made again, so beam shapes follow its sections."""
        if robot.model.nq != self.robot.model.nq or robot.link_names != self.robot.link_names:
            raise InputError(f"set_robot needs the same model as {self.robot.name!r} (its "
                             "links and joints); open a new viewer for another robot")
        prefix = f"{ROOT}/robot/visuals/"
        for path in [p for p in self._nodes if p.startswith(prefix)]:
            self._nodes.pop(path)[1].remove()
            self._sent = {k: v for k, v in self._sent.items() if k[0] != path}
        self.robot = robot
        self.visual_model = visual_model(robot, **self._visual_options)
        for obj in self.visual_model.geometryObjects:
            self._mesh(f"{prefix}{obj.name}", obj, obj.meshColor)

    def display(self, q) -> None:
        """Place the robot at configuration ``q`` [rad or m]."""
        with self.server.atomic():
            for name, T in geometry_transforms(self.visual_model.geometryObjects,
                                               joint_placements(self.robot, q)).items():
                self._place(self._nodes[f"{ROOT}/robot/visuals/{name}"][1], T)

    def set_camera(self, position=None, target=None) -> None:
        """Initial camera at ``position`` looking at ``target`` (world [m]) for every client;
        defaults frame the scene (:func:`stiffkit.viz.placements.fit_camera`)."""
        if position is None or target is None:
            fit, target = fit_camera(self._scene_points(), self._scene_points(robot_only=True),
                                     target=target, fov_deg=45.0)  # room for the panel
            position = fit if position is None else position
        cam = self.server.initial_camera
        cam.look_at = tuple(float(v) for v in target)
        cam.position = tuple(float(v) for v in position)
        cam.up = (0.0, 0.0, 1.0)
        for client in self.server.get_clients().values():
            client.camera.look_at, client.camera.position = cam.look_at, cam.position
        self._camera_set = True

    def _scene_points(self, *, robot_only: bool = False) -> np.ndarray:
        return _scene_points(self.robot, self._overlays, self._cloud, robot_only=robot_only)

    # ----------------------------------------------------------------- overlays
    def show(self, q, **kwargs):
        """Draw the robot at ``q`` with its overlays; keyword arguments as
        :func:`stiffkit.viz.overlays.build_overlays`. Returns the :class:`SceneOverlays`."""
        ov = build_overlays(self.robot, q, **kwargs)
        self.draw(ov)
        return ov

    def draw(self, overlays) -> None:
        """Draw a :class:`SceneOverlays` (robot, ellipsoids, ghost, arrows, labels): nodes are
        moved in place; those no longer part of the scene are hidden."""
        self._touched = {p for p in self._nodes if p.startswith(f"{ROOT}/robot/")
                         or p.startswith(f"{ROOT}/map/")}
        self._overlays = overlays
        with self.server.atomic():
            self.display(overlays.q)
            for e in overlays.ellipsoids:
                self.draw_ellipsoid(e)
            for a in overlays.arrows:
                self.draw_arrow(a)
            if overlays.ghost is not None:
                self.draw_ghost(overlays.ghost)
            for label in overlays.labels:
                self.draw_label(label)
            for path, (_, h) in self._nodes.items():
                if path not in self._touched and h.visible:
                    h.visible = False
        q_deg = ", ".join(f"{v:.4g}" for v in np.degrees(overlays.q))
        self._title = (f"{self.robot.name}  q = [{q_deg}] deg, method {overlays.result.method}, "
                       f"frame {overlays.frame}")
        self._update_legend()
        if not self._camera_set:
            self.set_camera()

    def draw_ellipsoid(self, e) -> None:
        """An :class:`EllipsoidOverlay`: unit sphere and principal axes at ``e.transform``."""
        v, f = _unit_mesh("sphere")
        rgb, a = _rgb255(e.color), float(e.color[3])
        surface = self._node(f"{ROOT}/{e.name}/surface", ("sphere", rgb, a),
                             lambda: self.server.scene.add_mesh_simple(
                                 f"{ROOT}/{e.name}/surface", v, f, color=rgb, opacity=a,
                                 side="double", cast_shadow=False, receive_shadow=False))
        self._place(surface, e.transform)
        tips = (e.axes * e.drawn_semi_axes).T  # rows: the drawn principal semi-axes
        pts = np.stack([e.center - tips, e.center + tips], axis=1).astype(np.float32)
        axes = self._node(f"{ROOT}/{e.name}/axes", ("axes", rgb),
                          lambda: self.server.scene.add_line_segments(
                              f"{ROOT}/{e.name}/axes", pts, colors=rgb, thickness=2.0,
                              thickness_units="screen"))
        self._set(axes, "points", pts)

    def _primitive(self, path: str, p, rgba) -> None:
        v, f = _unit_mesh(p.shape, round(float(p.radius), 12))
        rgb, a = _rgb255(rgba), float(rgba[3])
        h = self._node(path, (p.shape, round(float(p.radius), 12), rgb, a),
                       lambda: self.server.scene.add_mesh_simple(
                           path, v, f, color=rgb, opacity=a if a < 1 else None,
                           cast_shadow=False, receive_shadow=False))
        self._place(h, p.transform())

    def draw_arrow(self, a) -> None:
        """An :class:`ArrowOverlay` (cylinder shaft, cone head(s))."""
        for part in a.parts():
            self._primitive(f"{ROOT}/{part.name}", part, a.color)

    def draw_label(self, label) -> None:
        """A :class:`Label`: text ``label.height`` [m] tall at its position."""
        path = f"{ROOT}/{label.name}"
        h = self._node(path, ("label", float(label.height)),
                       lambda: self.server.scene.add_label(
                           path, label.text, font_size_mode="scene",
                           font_scene_height=0.6 * float(label.height),  # the text in the
                           anchor="center-center"))  # meshcat sprite, without its padding
        if h.text != label.text:
            h.text = label.text
        self._set(h, "position", label.position)

    def draw_ghost(self, g) -> None:
        """A :class:`GhostOverlay`: the translucent robot and the bent centre lines."""
        objects = ghost_objects(self.robot, self.visual_model, g.bent_links)
        placed = geometry_transforms(objects, g.joint_placements)
        for obj in objects:
            path = f"{ROOT}/ghost/visuals/{obj.name}"
            self._place(self._mesh(path, obj, g.color), placed[obj.name])
        line_rgba = g.color[:3] + (min(1.0, g.color[3] + 0.35),)
        for line in g.centre_lines:
            self._centre_line(f"{ROOT}/ghost/centre_lines/{_safe(line.name)}", line, line_rgba)

    def _centre_line(self, path: str, line, rgba) -> None:
        """A bent centre line: its cylinder pieces as one batched mesh (one instance each)."""
        pos, wxyz, scale = segment_poses(line.points)
        r = round(float(line.radius), 12)
        v, f = _unit_mesh("cylinder", r)
        rgb, a = _rgb255(rgba), float(rgba[3])
        h = self._node(path, ("line", len(pos), r, rgb, a),
                       lambda: self.server.scene.add_batched_meshes_simple(
                           path, v, f, batched_wxyzs=wxyz, batched_positions=pos,
                           batched_scales=scale, batched_colors=rgb,
                           opacity=a if a < 1 else None, cast_shadow=False,
                           receive_shadow=False, lod="off"))
        self._set(h, "batched_positions", pos)
        self._set(h, "batched_wxyzs", wxyz)
        self._set(h, "batched_scales", scale)

    # ----------------------------------------------------------------- maps
    def show_map(self, source=None, index: str | None = None, **kwargs):
        """A workspace map as coloured points with its colour legend; arguments as
        :func:`stiffkit.viz.overlays.point_cloud_overlay`."""
        kwargs.setdefault("reach", float(self.robot.length_scale))
        cloud = point_cloud_overlay(source, index, **kwargs)
        self._cloud = cloud
        path = f"{ROOT}/{cloud.name}"
        old = self._nodes.pop(path, None)
        if old is not None:
            old[1].remove()
        ok = np.all(np.isfinite(cloud.positions), axis=1)
        colors = np.clip(np.round(255 * cloud.colors[ok]), 0, 255).astype(np.uint8)
        handle = self.server.scene.add_point_cloud(
            path, cloud.positions[ok].astype(np.float32), colors,
            point_size=float(cloud.point_size), point_shape="circle", precision="float32")
        self._nodes[path] = (("map",), handle)
        self._update_legend()
        if not self._camera_set:
            self.set_camera()
        return cloud

    # ----------------------------------------------------------------- legend
    def legend_items(self) -> list:
        """``(RGBA, text)`` lines of the legend (scales and exaggeration stated)."""
        return legend_items(self._overlays, self._cloud)

    def legend_png(self, *, title: str | None = None) -> bytes:
        """The legend image (PNG): the meshcat backend's, with the map's colour bar."""
        return legend_png(self.legend_items(), title=self._title if title is None else title,
                          cloud=self._cloud)

    def _update_legend(self) -> None:
        if not self._show_legend:
            return
        key = (tuple(t for _, t in self.legend_items()), id(self._cloud))
        if key == self._legend_key:
            return
        from PIL import Image

        img = np.asarray(Image.open(io.BytesIO(self.legend_png(title=self.robot.name)))
                         .convert("RGBA"))
        if self._legend is None:
            folder = self.server.gui.add_folder("Legend", order=1000)
            with folder:
                self._legend = self.server.gui.add_image(img, format="png")
        else:
            self._legend.image = img
        self._legend_key = key

    # ----------------------------------------------------------------- lifecycle
    def open(self) -> ViserViewer:
        """Open the live scene in the default web browser."""
        import webbrowser

        webbrowser.open(self.url, new=2)
        return self

    def close(self) -> None:
        """Stop the server this viewer started (idempotent)."""
        if self._finalizer is not None:
            self._finalizer()

    def __enter__(self) -> ViserViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"ViserViewer({self.robot.name!r}, {self.url})"
