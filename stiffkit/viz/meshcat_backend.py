"""The meshcat backend: draws :mod:`stiffkit.viz.overlays` over the robot in a browser.

Scene layout (meshcat paths, all under ``/meshcat/stiffkit``)::

    robot/visuals/<geometry>          the robot at q (Pinocchio's MeshcatVisualizer)
    ghost/visuals/<geometry>          the deflected ghost (translucent)
    ghost/centre_lines/<segment>/<k>  bent beam centre lines (tube pieces)
    ellipsoid/translation/{surface,axes}   (and ellipsoid/rotation) — unit sphere + axes under
                                      one transform [axes diag(semi-axes), centre]
    wrench/force/{shaft,head1}, wrench/moment/{shaft,head1,head2}
    map/points                        workspace map point cloud
    labels/<name>                     text sprites
    legend                            the legend sprite (live view; the static page shows it as
                                      an HTML overlay instead)

Everything is in the robot's world (base) frame [m]. The viewer always keeps a local copy of
the scene, so :meth:`Viewer.static_html` works with or without a live server. Meshes are read
only from the robot's own folders (:mod:`stiffkit.viz.mesh_files`) and sent as triangles
re-encoded from Pinocchio's parsed geometry, never as the files' bytes.
"""

from __future__ import annotations

import weakref
from pathlib import Path

import numpy as np
import pinocchio as pin

from .colors import to_hex
from .geometry import visual_model
from .legend import legend_png, text_png
from .mapview import HIDING_COVERAGE, MAX_POINTS, behind, coverage, point_size, subsample
from .overlays import Primitive, build_overlays, nice_scale, point_cloud_overlay
from .placements import (
    fit_camera,
    geometry_transforms,
    ghost_objects,
    is_shape,
    joint_placements,
    legend_items,
    scene_points,
    view_direction,
)
from .placements import safe_name as _safe

__all__ = ["Viewer", "view", "ROOT"]

ROOT = "stiffkit"
_MESHCAT_PREFIX = "/meshcat/"


def _material(rgba, **kw):
    import meshcat.geometry as mg

    a = float(rgba[3])
    return mg.MeshPhongMaterial(color=to_hex(rgba), opacity=a, transparent=a < 1.0, **kw)


def _sprite(png: bytes):
    import meshcat.geometry as mg

    class SpriteMaterial(mg.Material):
        def __init__(self, texture):
            super().__init__()
            self.texture = texture

        def lower(self, object_data):
            return {"uuid": self.uuid, "type": "SpriteMaterial", "transparent": True,
                    "depthTest": False, "map": self.texture.lower_in_object(object_data)}

    class Sprite(mg.Object):
        _type = "Sprite"

        def lower(self):
            data = {"metadata": {"version": 4.5, "type": "Object"}, "geometries": [],
                    "materials": [], "textures": [], "images": [],
                    "object": {"uuid": self.uuid, "type": "Sprite",
                               "material": self.material.uuid, "renderOrder": 10}}
            self.material.lower_in_object(data)
            return data

    texture = mg.ImageTexture(mg.PngImage(png))
    return Sprite(mg.Sphere(1.0), SpriteMaterial(texture))


def _geometry(pviz, obj):
    """meshcat geometry of a ``GeometryObject`` and whether its transform must carry
    ``meshScale``: shapes as meshcat primitives; meshes as the triangles Pinocchio parsed
    (their vertices carry ``meshScale``), so no byte of the mesh file reaches the scene."""
    from pinocchio.visualize.meshcat_visualizer import loadMesh

    if is_shape(obj):
        return pviz.loadPrimitive(obj), True
    return loadMesh(obj.geometry), False


def _unit_rings(n: int = 96) -> np.ndarray:
    """The unit circles in the xy, yz and zx planes as line-segment end points (3, 6 n)."""
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    c, s = np.cos(t), np.sin(t)
    z = np.zeros_like(t)
    pieces = []
    for ring in (np.stack([c, s, z]), np.stack([z, c, s]), np.stack([s, z, c])):
        pieces.append(np.stack([ring[:, :-1], ring[:, 1:]], axis=2).reshape(3, -1))
    return np.hstack(pieces).astype(np.float32)


def _decompose(T: np.ndarray):
    """Position, quaternion (x, y, z, w) and scale of ``T = [R diag(s), p]``."""
    M = np.asarray(T, dtype=float)
    s = np.linalg.norm(M[:3, :3], axis=0)
    R = M[:3, :3] / np.where(s > 0, s, 1.0)
    qx = pin.Quaternion(R).coeffs()  # x, y, z, w
    return list(map(float, M[:3, 3])), list(map(float, qx)), list(map(float, s))


def _animate(frame_vis, T: np.ndarray) -> None:
    p, q, s = _decompose(T)
    frame_vis.set_property("position", "vector3", p)
    frame_vis.set_property("quaternion", "quaternion", q)
    frame_vis.set_property("scale", "vector3", s)


class Viewer:
    """A meshcat scene of one robot with stiffness overlays.

    Parameters
    ----------
    robot : Robot
    server : bool or str
        ``True`` (default): start a meshcat server on 127.0.0.1 owned by this viewer (stopped by
        :meth:`close`, at exit, or when this process dies); ``False``: offline, nothing is
        started and :meth:`static_html` is the output; a ``"tcp://127.0.0.1:PORT"`` string:
        use a running server (not stopped by :meth:`close`).
    timeout : float
        Seconds to wait for each server reply before :class:`ViewerUnavailable` is raised.
    beams : "auto", True or False
        Beam shapes for links without meshes (see :func:`stiffkit.viz.geometry.visual_model`).
    allow_outside_meshes : bool
        Also draw mesh files outside the URDF's folder and package directories (by default
        they are skipped with a warning naming them: a saved page must not carry other local
        files; see :mod:`stiffkit.viz.mesh_files`).
    open : bool
        Open the live viewer in the default web browser.

    Examples
    --------
    >>> import numpy as np, stiffkit, stiffkit.viz                     # doctest: +SKIP
    >>> robot = stiffkit.load_robot("ur5")
    >>> with stiffkit.viz.Viewer(robot) as v:
    ...     v.show([0, -1.2, 1.5, -1.9, -1.57, 0], wrench=[0, 0, -100, 0, 0, 0])
    ...     v.save_html("ur5.html")
    """

    def __init__(self, robot, *, server: bool | str = True, timeout: float = 5.0,
                 beams: str | bool = "auto", allow_outside_meshes: bool = False,
                 open: bool = False):
        import meshcat
        from pinocchio.visualize import MeshcatVisualizer

        from .server import Connection, MeshcatServer
        from .static import RecordingWindow

        own = conn = None
        web_url = None
        if server is True:
            own = MeshcatServer()
            conn, web_url = Connection(own.zmq_url, timeout=timeout), own.web_url
        elif isinstance(server, str):
            conn = Connection(server, timeout=timeout)
            web_url = conn.request([b"url"]).decode("utf-8")
        self.window = RecordingWindow(conn, web_url, own)
        self._finalizer = weakref.finalize(self, self.window.close)
        self.robot = robot
        self.vis = meshcat.Visualizer(window=self.window)
        self.visual_model = visual_model(robot, beams=beams,
                                         allow_outside_meshes=allow_outside_meshes)
        self._pviz = MeshcatVisualizer(robot.model, None, self.visual_model)
        self._pviz.initViewer(viewer=self.vis)
        self._scaled: dict[str, bool] = {}  # geometry name → transform carries meshScale
        self._load_robot()
        self._ghost = None
        self._overlays = None
        self._cloud = None
        self._title = robot.name
        self._camera_set = False
        self._view_direction: np.ndarray | None = None
        self.view_offset = np.zeros(3)
        self.camera_target: np.ndarray | None = None  # world [m], set by set_camera
        self.camera_position: np.ndarray | None = None
        self.vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
        self.vis["/Background"].set_property("bottom_color", [0.80, 0.84, 0.90])
        self.vis["/Grid"].set_property("visible", False)  # meshcat's grid renders poorly here
        self.display(pin.neutral(robot.model))
        if open:
            self.window.open()

    # ----------------------------------------------------------------- basics
    @property
    def url(self) -> str | None:
        """The live viewer's URL (``http://127.0.0.1:PORT/static/``), None offline."""
        return self.window.web_url

    def node(self, path: str):
        """The meshcat node ``stiffkit/<path>``."""
        return self.vis[f"{ROOT}/{path}"]

    def _load_robot(self) -> None:
        """Send the robot's visuals once (re-encoded geometry, :func:`_geometry`)."""
        import meshcat.geometry as mg

        for obj in self.visual_model.geometryObjects:
            geom, scaled = _geometry(self._pviz, obj)
            if geom is None:
                continue
            node = self.vis[f"{ROOT}/robot/visuals/{obj.name}"]
            if isinstance(geom, mg.Object):
                node.set_object(geom)
            else:
                node.set_object(geom, _material(obj.meshColor))
            self._scaled[obj.name] = scaled

    def _robot_transforms(self, root: str, gmodel, placements) -> dict[str, np.ndarray]:
        objects = [o for o in gmodel.geometryObjects if o.name in self._scaled]
        return {f"{ROOT}/{root}/visuals/{name}": T
                for name, T in geometry_transforms(objects, placements,
                                                   scaled=self._scaled).items()}

    def _joint_placements(self, q) -> list:
        return joint_placements(self.robot, q)

    def display(self, q) -> None:
        """Place the robot at configuration ``q`` [rad or m]."""
        for path, T in self._robot_transforms("robot", self.visual_model,
                                              self._joint_placements(q)).items():
            self.vis[path].set_transform(T)

    def set_camera(self, position=None, target=None) -> None:
        """Camera at ``position`` looking at ``target`` (world, [m]); defaults frame the scene.

        meshcat 0.3's orbit controls always look at the browser scene's origin (and
        Pinocchio's camera setters fail with it), so the view is centred by shifting the
        ``/meshcat`` tree and the world axes (drawn 0.3 reach long) by ``-target``, and the
        camera is placed with ``/Cameras/default/rotated/<object>``'s position. Relative
        placements are unchanged.
        """
        if target is None or position is None:
            fit_position, target = fit_camera(self._scene_points(),
                                              self._scene_points(robot_only=True), target=target,
                                              direction=self.camera_direction())
            position = fit_position if position is None else position
        target = np.asarray(target, dtype=float)
        d = np.asarray(position, dtype=float) - target
        T = np.eye(4)
        T[:3, 3] = -target
        self.vis["/meshcat"].set_transform(T)
        T[:3, :3] *= 0.3 * float(self.robot.length_scale)  # world axes, 0.3 reach long
        self.vis["/Axes"].set_transform(T)
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(d[0]), float(d[2]), float(-d[1])])
        self.view_offset = -target
        self.camera_target, self.camera_position = target, target + d
        self._camera_set = True
        self._view_direction = d / max(float(np.linalg.norm(d)), 1e-12)

    def camera_direction(self) -> np.ndarray:
        """Unit vector from the scene towards the camera (world axes): the one of the last
        :meth:`set_camera`, else the default (:func:`stiffkit.viz.placements.view_direction`)."""
        if self._view_direction is not None:
            return self._view_direction
        return view_direction(self._scene_points(robot_only=True))

    def _scene_points(self, *, robot_only: bool = False, cloud: bool = True) -> np.ndarray:
        return scene_points(self.robot, self._overlays, self._cloud if cloud else None,
                            robot_only=robot_only, label_size=self._label_size)

    # ----------------------------------------------------------------- overlays
    def show(self, q, *, wrench=None, method: str = "joints", frame: str | None = None,
             reference_frame="LOCAL_WORLD_ALIGNED", ellipsoid: str | None = "compliance",
             rotational: bool = False, scale: float | None = None,
             rotational_scale: float | None = None, exaggerate: float | None = None,
             force_scale: float | None = None, moment_scale: float | None = None):
        """Draw the robot at ``q`` with its ellipsoid(s), and under ``wrench`` its ghost and
        arrows. Parameters as :func:`stiffkit.viz.overlays.build_overlays`.

        Returns
        -------
        SceneOverlays
            What was drawn (scales, exaggeration, legend lines).
        """
        ov = build_overlays(self.robot, q, wrench=wrench, method=method, frame=frame,
                            reference_frame=reference_frame, ellipsoid=ellipsoid,
                            rotational=rotational, scale=scale,
                            rotational_scale=rotational_scale, exaggerate=exaggerate,
                            force_scale=force_scale, moment_scale=moment_scale)
        self.display(ov.q)
        self.draw(ov)
        return ov

    def draw(self, overlays) -> None:
        """Draw a :class:`SceneOverlays` (replacing the previous ellipsoids, ghost, arrows)."""
        for sub in ("ellipsoid", "wrench", "labels"):
            self.node(sub).delete()
        self._overlays = overlays
        for e in overlays.ellipsoids:
            self.draw_ellipsoid(e)
        for a in overlays.arrows:
            self.draw_arrow(a)
        if overlays.ghost is not None:
            self.draw_ghost(overlays.ghost)
        else:
            self.node("ghost").set_property("visible", False)
        for label in overlays.labels:
            self.draw_label(label)
        from .._cli_joints import format_configuration

        q_text = format_configuration(self.robot, overlays.q, degrees_only=True)
        self._title = (f"{self.robot.name}  q = {q_text}, method {overlays.result.method}, "
                       f"frame {overlays.frame}")
        self._update_legend()
        if not self._camera_set:
            self.set_camera()

    def draw_ellipsoid(self, e) -> None:
        """Draw an :class:`EllipsoidOverlay` (unit sphere + principal axes, one transform)."""
        import meshcat.geometry as mg

        node = self.node(e.name)
        if e.style == "rings":  # its three principal sections: what is inside stays visible
            node["surface"].delete()
            node["rings"].set_object(mg.LineSegments(
                mg.PointsGeometry(_unit_rings()),
                mg.LineBasicMaterial(color=to_hex(e.color), linewidth=2)))
        else:
            node["rings"].delete()
            node["surface"].set_object(mg.Sphere(1.0), _material(e.color, depthWrite=False))
        axes = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]],
                        dtype=np.float32).T
        node["axes"].set_object(mg.LineSegments(
            mg.PointsGeometry(axes), mg.LineBasicMaterial(color=to_hex(e.color))))
        node.set_transform(e.transform)

    def _primitive(self, path: str, p: Primitive, rgba, material=None) -> None:
        import meshcat.geometry as mg

        geom = (mg.Cylinder(1.0, radius=p.radius) if p.shape == "cylinder"
                else mg.Cylinder(1.0, radiusTop=0.0, radiusBottom=p.radius))
        node = self.vis[path]
        node.set_object(geom, material or _material(rgba))
        node.set_transform(p.transform())

    def draw_arrow(self, a) -> None:
        """Draw an :class:`ArrowOverlay` (cylinder shaft, cone head(s))."""
        for part in a.parts():
            self._primitive(f"{ROOT}/{part.name}", part, a.color)

    def draw_label(self, label) -> None:
        """Draw a :class:`Label` as a camera-facing sprite ``label.height`` [m] tall."""
        png, aspect = text_png(label.text, label.color)
        node = self.node(label.name)
        node.set_object(_sprite(png))
        T = np.diag([label.height * aspect, label.height, 1.0, 1.0])
        T[:3, 3] = label.position
        node.set_transform(T)

    def _ghost_objects(self, bent_links) -> list:
        return ghost_objects(self.robot, self.visual_model, bent_links)

    def _load_ghost(self, g) -> None:
        """Load the ghost's geometry once (as the robot's, in one translucent material)."""
        mat = _material(g.color, depthWrite=False)
        self._ghost = []
        for obj in self._ghost_objects(g.bent_links):
            path = f"{ROOT}/ghost/visuals/{obj.name}"
            geom, scaled = _geometry(self._pviz, obj)
            if geom is None:
                continue
            self.vis[path].set_object(geom, mat)
            self._ghost.append((path, obj, scaled))

    def _ghost_transforms(self, joint_placements) -> dict[str, np.ndarray]:
        out = {}
        for path, obj, scaled in self._ghost:
            T = np.asarray(joint_placements[obj.parentJoint]) @ np.array(obj.placement.homogeneous)
            if scaled:
                T = T @ np.diag(np.concatenate([np.asarray(obj.meshScale).reshape(3), [1.0]]))
            out[path] = T
        return out

    def draw_ghost(self, g) -> None:
        """Draw a :class:`GhostOverlay`: translucent robot + bent centre lines."""
        if self._ghost is None:
            self._load_ghost(g)
        self.node("ghost").set_property("visible", True)
        for path, T in self._ghost_transforms(g.joint_placements).items():
            self.vis[path].set_transform(T)
        self.node("ghost/centre_lines").delete()
        mat = _material(g.color[:3] + (min(1.0, g.color[3] + 0.35),))
        for line in g.centre_lines:
            for k, p in enumerate(self._line_pieces(line)):
                self._primitive(f"{ROOT}/ghost/centre_lines/{_safe(line.name)}/{k}", p, None,
                                mat)

    @staticmethod
    def _line_pieces(line) -> list[Primitive]:
        return list(line.pieces())

    # ----------------------------------------------------------------- maps
    def show_map(self, source=None, index: str | None = None, *, cutaway: bool = True,
                 max_points: int = MAX_POINTS, **kwargs):
        """Draw a workspace map as a point cloud coloured by ``index``, with a colour legend.

        Parameters as :func:`stiffkit.viz.overlays.point_cloud_overlay` (a dataset with
        ``position`` and index variables, or ``positions=, values=, index=, unit=``).
        With ``cutaway``, a cloud dense enough to hide the robot is drawn only behind it, as
        the camera sees it, so the robot stays in sight and the cut face shows the index inside
        the workspace (see :mod:`stiffkit.viz.mapview`); at most ``max_points`` samples are
        drawn. The legend
        states the map's method and frame (from the file) and how many samples are drawn.
        """
        import meshcat.geometry as mg

        reach = float(self.robot.length_scale)
        kwargs.setdefault("reach", reach)
        cell = getattr(source, "attrs", {}).get("cell_size")
        if cell is not None and kwargs.get("point_size") is None:
            kwargs["point_size"] = float(cell)  # a task-space map: cells drawn edge to edge
            cutaway = False  # one plane of cells, drawn whole
        if "keep" not in kwargs:
            pos = source["position"] if source is not None else kwargs.get("positions")
            pos = np.asarray(pos, dtype=float).reshape(-1, 3)
            keep = np.all(np.isfinite(pos), axis=1)  # (masked cells are not drawn anyway)
            size = point_size(pos[keep], reach)
            how = []
            if cutaway and self._overlays is not None \
                    and coverage(pos[keep], size) > HIDING_COVERAGE:
                keep &= behind(pos, self.camera_direction(), self._scene_points(cloud=False),
                               margin=0.05 * reach)
                how.append("behind the robot, as the camera sees it")
            if keep.sum() > max_points:
                keep = subsample(keep, max_points)
                how.append(f"a random {max_points:,}")
            if how:
                kwargs["keep"], kwargs["selection"] = keep, ", ".join(how)
            if kwargs.get("point_size") is None and keep.any():
                kwargs["point_size"] = point_size(pos[keep], reach)
        cloud = point_cloud_overlay(source, index, **kwargs)
        self._cloud = cloud
        self.node(cloud.name).set_object(mg.PointCloud(
            cloud.positions.T.astype(np.float32), cloud.colors.T.astype(np.float32),
            size=float(cloud.point_size)))
        self._update_legend()
        if not self._camera_set:
            self.set_camera()
        return cloud

    # ----------------------------------------------------------------- legend
    def legend_items(self) -> list:
        """``(RGBA, text)`` lines of the legend (scales and exaggeration stated)."""
        return legend_items(self._overlays, self._cloud)

    def legend_png(self) -> bytes:
        """The legend image (PNG)."""
        return legend_png(self.legend_items(), title=self._title, cloud=self._cloud)

    def _update_legend(self) -> None:
        if self.window.connection is None:
            return  # offline: the static page shows the legend as an HTML overlay
        import io

        from PIL import Image

        png = self.legend_png()
        w, h = Image.open(io.BytesIO(png)).size
        reach = float(self.robot.length_scale)
        height = 0.35 * reach * h / max(w, h) * 2
        node = self.node("legend")
        node.set_object(_sprite(png))
        T = np.diag([height * w / h, height, 1.0, 1.0])
        T[:3, 3] = [0.0, -0.9 * reach, 0.9 * reach]
        node.set_transform(T)

    # ----------------------------------------------------------------- animation
    def animate(self, trajectory, *, wrench=None, method: str = "joints",
                frame: str | None = None, fps: float = 20.0, repetitions: int = 1,
                ellipsoid: str | None = "compliance", scale: float | None = None,
                exaggerate: float | None = None, force_scale: float | None = None,
                moment_scale: float | None = None, play: bool = True):
        """Animate the robot, its ellipsoid, ghost and arrows along ``trajectory``.

        Parameters
        ----------
        trajectory : array-like (n, nq)
            Configurations [rad or m], played at ``fps`` frames per second.
        wrench : array-like (6,), optional
            A constant wrench [N, N·m] at the frame (world axes) for the moving deflection.
        scale, exaggerate, force_scale, moment_scale : float, optional
            Fixed over the animation; by default chosen from the whole trajectory.

        Returns
        -------
        list of SceneOverlays
            One per frame.
        """
        from meshcat.animation import Animation

        qs = [np.asarray(q, dtype=float) for q in trajectory]
        kw = dict(wrench=wrench, method=method, frame=frame, ellipsoid=ellipsoid,
                  force_scale=force_scale, moment_scale=moment_scale)
        first = [build_overlays(self.robot, q, **kw, scale=scale, exaggerate=exaggerate)
                 for q in qs]
        if scale is None and ellipsoid is not None:
            top = max(float(np.max(o.ellipsoids[0].radii)) for o in first)
            scale = nice_scale(0.15 * first[0].reach / top) if top > 0 else 1.0
        if exaggerate is None and wrench is not None:
            exaggerate = min(o.ghost.exaggeration for o in first)
        frames = [build_overlays(self.robot, q, **kw, scale=scale, exaggerate=exaggerate)
                  for q in qs]
        self.display(frames[0].q)
        self.draw(frames[0])
        anim = Animation(default_framerate=fps)
        for i, ov in enumerate(frames):
            with anim.at_frame(self.vis, i) as fv:
                for path, T in self._frame_transforms(ov).items():
                    _animate(fv[path], T)
        self.vis.set_animation(anim, play=play, repetitions=int(repetitions))
        return frames

    def _frame_transforms(self, ov) -> dict[str, np.ndarray]:
        out = self._robot_transforms("robot", self.visual_model, self._joint_placements(ov.q))
        for e in ov.ellipsoids:
            out[f"{ROOT}/{e.name}"] = e.transform
        for a in ov.arrows:
            for part in a.parts():
                out[f"{ROOT}/{part.name}"] = part.transform()
        for label in ov.labels:  # the scale is animated too: keep the drawn size
            T = np.diag(self._label_scale(label) + [1.0])
            T[:3, 3] = label.position
            out[f"{ROOT}/{label.name}"] = T
        g = ov.ghost
        if g is not None:
            out.update(self._ghost_transforms(g.joint_placements))
            for line in g.centre_lines:
                for k, p in enumerate(self._line_pieces(line)):
                    out[f"{ROOT}/ghost/centre_lines/{_safe(line.name)}/{k}"] = p.transform()
        return out

    @staticmethod
    def _label_scale(label) -> list[float]:
        _, aspect = text_png(label.text, label.color)
        return [label.height * aspect, label.height, 1.0]

    @classmethod
    def _label_size(cls, label) -> tuple[float, float]:
        """Width and height [m] of a label's sprite."""
        w, h, _ = cls._label_scale(label)
        return w, h

    # ----------------------------------------------------------------- sharing
    def static_html(self, *, title: str | None = None) -> str:
        """The scene as one self-contained HTML page (opens without a server or network).

        The legend is an HTML overlay (bottom left) stating every item and its scale.
        """
        items = self.legend_items()
        png = self.legend_png() if items or self._cloud is not None else None
        alt = "; ".join(t for _, t in items)
        return self.window.static_html(skip=(f"/meshcat/{ROOT}/legend",),
                                       title=title or self._title, legend_png=png,
                                       legend_alt=alt)

    def save_html(self, path) -> Path:
        """Write :meth:`static_html` to ``path`` and return it."""
        p = Path(path)
        p.write_text(self.static_html(), encoding="utf-8")
        return p

    def render_static(self, height: int = 480):
        """The static scene in a notebook cell (an ``IPython.display.HTML`` iframe)."""
        try:
            from IPython.display import HTML
        except ImportError:  # pragma: no cover - notebooks extra
            from ..errors import MissingExtra

            raise MissingExtra("render_static needs IPython: pip install stiffkit[notebooks]") \
                from None
        import html as _html

        doc = _html.escape(self.static_html(), quote=True)
        return HTML(f'<div style="height: {int(height)}px; width: 100%; resize: both; '
                    f'overflow: hidden"><iframe srcdoc="{doc}" style="width: 100%; '
                    'height: 100%; border: none"></iframe></div>')

    def open(self) -> Viewer:
        """Open the live viewer in the default web browser."""
        self.window.open()
        return self

    def close(self) -> None:
        """Disconnect and stop the server this viewer started (idempotent)."""
        self._finalizer()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        where = self.url or "offline"
        return f"Viewer({self.robot.name!r}, {where})"


def view(robot, q, *, server: bool | str = True, **kwargs) -> Viewer:
    """Open a :class:`Viewer` of ``robot`` and :meth:`Viewer.show` it at ``q``.

    ``kwargs`` go to :meth:`Viewer.show` (``wrench``, ``method``, ``exaggerate``, ...).
    Close the viewer (or use it as a context manager) to stop its server.
    """
    v = Viewer(robot, server=server)
    try:
        v.show(q, **kwargs)
    except BaseException:
        v.close()
        raise
    return v
