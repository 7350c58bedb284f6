"""The live stiffness explorer: drag the joints in a browser, watch the robot bend (viser).

``pip install stiffkit[explore]``; ``stiffkit explore ROBOT`` or, in Python or a notebook::

    import stiffkit, stiffkit.viz
    ex = stiffkit.viz.explore(stiffkit.load_robot("ur5"), method="vjm",
                              wrench=[0, 0, -100, 0, 0, 0])
    ex          # the last expression of a notebook cell shows it in the cell
    ex.url      # http://127.0.0.1:PORT, the same page in a browser
    ex.close()  # stops the server (also at exit)

The page has one slider per joint (degrees for revolute and continuous joints, millimetres for
prismatic ones, the URDF limits), the method (those the spec allows), the result frame and its
axes, the load (force [N], moment [N·m] at the frame, a payload [kg] whose weight acts there,
self-weight), the ghost's exaggeration, and the buttons "copy q", "save scene" (the meshcat
backend's static HTML), "reset", "reload spec" and "stiffest posture here" (the frame stays
where it is, the rotation about its z axis is free: :meth:`Explorer.stiffest_posture`). Every
change recomputes the overlays
(:func:`stiffkit.viz.overlays.build_overlays`, the same as ``stiffkit view``) and the readout
(:mod:`stiffkit.viz.readout`), and moves the scene's nodes (:mod:`stiffkit.viz.viser_backend`).

Scales stay fixed while exploring (set from the first scene, stated in the legend), so a
bigger ellipsoid means a softer robot; "reset" chooses them again. An error (a spec that
cannot be loaded, a load the method cannot take) is shown in the panel and the last good
scene stays; nothing is raised into the server's threads.
"""

from __future__ import annotations

import math
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from .._checks import payload_mass
from ..errors import ClosureIgnoredWarning, InputError, StiffkitError
from ..frames import LOCAL, LOCAL_WORLD_ALIGNED
from .readout import joint_unit, joint_value, q_text, readout

__all__ = ["Explorer", "explore", "available_methods"]

_AXES = {"world-aligned": LOCAL_WORLD_ALIGNED, "local": LOCAL}
_GRAVITY = {"off": None, "lumped": "lumped", "distributed": "distributed"}


def available_methods(robot) -> tuple[str, ...]:
    """Methods the spec allows: all for a tree, ``msa`` alone with spec ``[[closures]]``."""
    from ..stiffness import METHOD_NAMES

    if robot.spec is not None and robot.spec.closures:
        return ("msa",)
    return tuple(METHOD_NAMES)


def _slider_range(robot, joint) -> tuple[float, float]:
    lo, hi = joint.lower, joint.upper
    if joint.kind == "continuous" or not (math.isfinite(lo) and math.isfinite(hi)):
        if joint.kind == "prismatic":
            lo, hi = -float(robot.length_scale), float(robot.length_scale)
        else:
            lo, hi = -math.pi, math.pi
    return joint_value(joint, lo), joint_value(joint, hi)


def _coords(robot, q) -> np.ndarray:
    """Joint coordinates (nv) [rad or m] of a configuration (nq, or nv coordinates)."""
    import pinocchio as pin

    from ..state import as_configuration

    cfg = as_configuration(robot, q, warn_limits=False)
    return np.asarray(pin.difference(robot.model, pin.neutral(robot.model), cfg))


class Explorer:
    """The explorer page of one robot (module docstring).

    Parameters
    ----------
    robot : Robot
    q : array-like, optional
        Start configuration (nq, or nv joint coordinates) [rad or m]; default: the middle of
        each joint's range clipped to include 0.
    method, frame, reference_frame
        As :func:`stiffkit.cartesian_stiffness`; ``method`` among :func:`available_methods`.
    wrench : array-like (6,), optional
        ``[f; m]`` [N, N·m] at ``frame`` (in ``reference_frame``'s axes).
    payload : float
        Mass [kg] at the frame origin; its weight (the model's gravity) adds to the force.
    gravity : {None, "lumped", "distributed"}
        Self-weight (:func:`stiffkit.deflection`).
    rotational : bool
        Also draw the rotational ellipsoid.
    port : int
        Port on 127.0.0.1 (0: any free one); :class:`PortInUse` names a free one if taken.
    spec : path, optional
        The spec file "reload spec" reads again (default: the robot's own spec file).
    """

    def __init__(self, robot, *, q=None, method: str = "joints", frame: str | None = None,
                 reference_frame=LOCAL_WORLD_ALIGNED, wrench=None, payload: float = 0.0,
                 gravity: str | None = None, rotational: bool = False, port: int = 0,
                 spec=None, exaggerate: float | None = None):
        from ..frames import as_reference_frame
        from ..state import as_wrench
        from .viser_backend import ViserViewer, require_viser

        require_viser()
        self.robot = robot
        self.methods = available_methods(robot)
        if method not in self.methods:
            raise InputError(f"method {method!r} is not available for robot {robot.name!r}; "
                             f"valid methods: {', '.join(self.methods)}")
        frame = robot.tip_frame if frame is None else frame
        robot.frame_id(frame)  # FrameNotFound lists the frames
        rf = as_reference_frame(reference_frame)
        w = np.zeros(6) if wrench is None else as_wrench(wrench)
        if gravity not in _GRAVITY.values():
            raise InputError(f"gravity must be None, 'lumped' or 'distributed', got {gravity!r}")
        payload = payload_mass(payload)
        self._spec_path = Path(spec) if spec is not None else (
            Path(robot.spec.source) if robot.spec is not None and robot.spec.source else None)
        self._initial = dict(q=self._start_coords(q), method=method, frame=frame, axes=rf,
                             force=w[:3], moment=w[3:], payload=payload, gravity=gravity,
                             rotational=bool(rotational), exaggerate=exaggerate)
        self._lock = threading.Lock()
        self._busy = self._dirty = False
        self._suspended = 0
        self._scales: dict = {}
        self.overlays = None
        self.readout = None
        self.error: str | None = None
        self.timings: dict[str, float] = {}
        self.updates = 0
        self._meshcat = None
        self.posture = None
        self.viewer = ViserViewer(robot, port=port)
        self.server = self.viewer.server
        try:
            self._build_gui()
            self.reset()
            if self.error is not None:
                raise InputError(self.error)
        except BaseException:
            self.close()
            raise

    # ----------------------------------------------------------------- state
    def _start_coords(self, q) -> np.ndarray:
        if q is not None:
            return _coords(self.robot, q)
        out = np.zeros(self.robot.nv)
        for j in self.robot.joints:
            if j.kind != "continuous" and math.isfinite(j.lower) and math.isfinite(j.upper) \
                    and not j.lower <= 0.0 <= j.upper:
                out[j.idx_v] = 0.5 * (j.lower + j.upper)
        return out

    @property
    def url(self) -> str:
        """``http://127.0.0.1:PORT``: the explorer page."""
        return self.viewer.url

    @property
    def coords(self) -> np.ndarray:
        """Joint coordinates (nv) [rad or m] the sliders show."""
        out = np.zeros(self.robot.nv)
        for j, s in zip(self.robot.joints, self._sliders, strict=True):
            out[j.idx_v] = float(s.value) / (1e3 if j.kind == "prismatic" else 180 / math.pi)
        return out

    @property
    def q(self) -> np.ndarray:
        """The configuration (nq) [rad or m] the sliders show."""
        import pinocchio as pin

        return np.asarray(pin.integrate(self.robot.model, pin.neutral(self.robot.model),
                                        self.coords))

    @property
    def settings(self) -> dict:
        """What the panel is set to: method, frame, reference_frame, wrench [N, N·m] (force
        including the payload's weight), gravity, rotational, exaggeration."""
        rf = _AXES[self._axes.value]
        f = np.array(self._force.value, dtype=float)
        payload = float(self._payload.value)
        if payload:
            g = payload * np.array(self.robot.model.gravity.linear)
            if rf == LOCAL:
                from ..state import KinematicState

                R = KinematicState(self.robot, self.q, warn_limits=False).frame_placement(
                    self._frame.value).rotation
                g = np.asarray(R).T @ g
            f = f + g
        w = np.concatenate([f, np.array(self._moment.value, dtype=float)])
        loaded = bool(np.any(w)) or self._gravity.value != "off"
        return dict(method=self._method.value, frame=self._frame.value, reference_frame=rf,
                    wrench=w if loaded else None, gravity=_GRAVITY[self._gravity.value],
                    rotational=bool(self._rotational.value),
                    exaggerate=10.0 ** float(self._exaggeration.value))

    # ----------------------------------------------------------------- GUI
    def _build_gui(self) -> None:
        gui, robot = self.server.gui, self.robot
        with gui.add_folder("Joints", order=1):
            self._sliders = []
            for j in robot.joints:
                lo, hi = _slider_range(robot, j)
                s = gui.add_slider(f"{j.name} [{joint_unit(j)}]", min=lo, max=hi, step=0.1,
                                   initial_value=min(max(0.0, lo), hi))
                s.on_update(self._changed)
                self._sliders.append(s)
        with gui.add_folder("Analysis", order=3):
            self._method = gui.add_dropdown("method", self.methods,
                                            initial_value=self._initial["method"])
            self._frame = gui.add_dropdown("frame", robot.frame_names[1:],
                                           initial_value=self._initial["frame"])
            self._axes = gui.add_dropdown("axes", tuple(_AXES))
            self._rotational = gui.add_checkbox("rotational ellipsoid", False)
            self._exaggeration = gui.add_slider("ghost exaggeration (log10)", min=0.0,
                                                max=5.0, step=0.05, initial_value=1.0)
        with gui.add_folder("Load", order=2):
            self._force = gui.add_vector3("force [N]", (0.0, 0.0, 0.0), step=1.0)
            self._moment = gui.add_vector3("moment [N·m]", (0.0, 0.0, 0.0), step=0.1)
            self._payload = gui.add_number("payload [kg]", 0.0, min=0.0, step=0.1)
            self._gravity = gui.add_dropdown("self-weight", tuple(_GRAVITY))
        for h in (self._method, self._frame, self._axes, self._rotational, self._exaggeration,
                  self._force, self._moment, self._payload, self._gravity):
            h.on_update(self._changed)
        with gui.add_folder("Actions", order=4):
            buttons = gui.add_button_group("", ("copy q", "save scene", "reset", "reload spec"))
            buttons.on_click(self._clicked)
            self._q_text = gui.add_text("q", "", disabled=True)
            task = gui.add_button_group("", ("stiffest posture here",))
            task.on_click(self._clicked)
            self._posture_md = gui.add_markdown("", visible=False)
        with gui.add_folder("Readout", order=0):
            self._error_md = gui.add_markdown("", visible=False)
            self._readout_md = gui.add_markdown("")

    def _set_gui(self, values: dict) -> None:
        """Set the panel (without an update per control)."""
        coords = values["q"]
        for j, s in zip(self.robot.joints, self._sliders, strict=True):
            lo, hi = _slider_range(self.robot, j)
            s.value = min(max(joint_value(j, coords[j.idx_v]), lo), hi)
        rf = values["axes"]
        self._method.value = values["method"]
        self._frame.value = values["frame"]
        self._axes.value = "local" if rf == LOCAL else "world-aligned"
        self._rotational.value = values["rotational"]
        self._force.value = tuple(float(v) for v in values["force"])
        self._moment.value = tuple(float(v) for v in values["moment"])
        self._payload.value = values["payload"]
        self._gravity.value = next(k for k, v in _GRAVITY.items() if v == values["gravity"])

    def set(self, **values) -> None:
        """Set panel values (keys as the constructor's: ``q``, ``method``, ``frame``, ``axes``,
        ``force``, ``moment``, ``payload``, ``gravity``, ``rotational``) and update once."""
        current = dict(self._initial, q=self.coords, method=self._method.value,
                       frame=self._frame.value, axes=_AXES[self._axes.value],
                       force=self._force.value, moment=self._moment.value,
                       payload=self._payload.value, gravity=_GRAVITY[self._gravity.value],
                       rotational=self._rotational.value)
        unknown = set(values) - set(current)
        if unknown:
            raise InputError(f"unknown explorer setting(s) {sorted(unknown)}; valid: "
                             + ", ".join(sorted(current)))
        if "q" in values:
            values["q"] = _coords(self.robot, values["q"])
        if "method" in values and values["method"] not in self.methods:
            raise InputError(f"method {values['method']!r} is not available; valid methods: "
                             + ", ".join(self.methods))
        if "frame" in values:
            self.robot.frame_id(values["frame"])
        with self._batch():
            self._set_gui(dict(current, **values))
        self.update()

    class _Batch:
        def __init__(self, owner):
            self.owner = owner

        def __enter__(self):
            self.owner._suspended += 1

        def __exit__(self, *exc):
            self.owner._suspended -= 1

    def _batch(self):
        return Explorer._Batch(self)

    # ----------------------------------------------------------------- updates
    def _changed(self, _event=None) -> None:
        if self._suspended:
            return
        self.update()

    def update(self) -> None:
        """Recompute and redraw with the panel's values (coalesced: a change that arrives
        while an update runs is drawn right after it, once)."""
        with self._lock:
            self._dirty = True
            if self._busy:
                return
            self._busy = True
        try:
            while True:
                with self._lock:
                    if not self._dirty:
                        self._busy = False
                        return
                    self._dirty = False
                self._update_once()
        except BaseException:
            with self._lock:
                self._busy = False
            raise

    def _update_once(self) -> None:
        from .overlays import build_overlays

        t0 = time.perf_counter()
        try:
            s = self.settings
            q = self.q
            with warnings.catch_warnings():
                warnings.simplefilter("error", ClosureIgnoredWarning)
                ov = build_overlays(
                    self.robot, q, wrench=s["wrench"], method=s["method"], frame=s["frame"],
                    reference_frame=s["reference_frame"], rotational=s["rotational"],
                    gravity=s["gravity"], exaggerate=s["exaggerate"], **self._scales)
                t1 = time.perf_counter()
                ro = readout(self.robot, ov.result, ov.deflection)
        except (StiffkitError, ClosureIgnoredWarning) as exc:
            self._show_error(str(exc))
            return
        except Exception as exc:  # a dependency failed: say so in the panel, not the console
            self._show_error(f"internal error ({type(exc).__name__}): {exc}")
            return
        self._keep_scales(ov)
        t2 = time.perf_counter()
        self.viewer.draw(ov)
        self._readout_md.content = ro.markdown()
        if self._error_md.visible:
            self._error_md.visible = False
        self.error = None
        self.overlays, self.readout = ov, ro
        self.updates += 1
        t3 = time.perf_counter()
        self.timings = {"compute": t1 - t0, "readout": t2 - t1, "draw": t3 - t2,
                        "total": t3 - t0}

    def _keep_scales(self, ov) -> None:
        """Fix the automatic scales of the first scene (stated in the legend)."""
        sc = self._scales
        for e in ov.ellipsoids:
            sc.setdefault("scale" if e.name.endswith("translation") else "rotational_scale",
                          e.scale)
        for a in ov.arrows:
            sc.setdefault("force_scale" if a.name.endswith("force") else "moment_scale",
                          a.scale)

    def _show_error(self, message: str) -> None:
        self.error = message
        self._error_md.content = (f"<span style='color:#c0392b'>**error:** {message}</span>"
                                  "  \n(the scene shows the last good result)")
        self._error_md.visible = True

    # ----------------------------------------------------------------- actions
    def _clicked(self, event) -> None:
        action = event.target.value
        try:
            {"copy q": self.copy_q, "save scene": lambda: self.save_scene(event.client),
             "reset": self.reset, "reload spec": self.reload_spec,
             "stiffest posture here": self.stiffest_posture}[action]()
        except StiffkitError as exc:
            self._show_error(str(exc))
        except Exception as exc:  # pragma: no cover - a dependency failed
            self._show_error(f"internal error ({type(exc).__name__}): {exc}")

    def stiffest_posture(self, **options):
        """Move to the stiffest posture that keeps the frame where it is: the frame's
        current world pose is the target, the rotation about its z axis is free (drilling,
        milling), the objective is the compliance along that axis [m/N]
        (:func:`stiffkit.task.optimize_posture` with method joints or vjm, the panel's; other
        ``options`` go to it). The sliders jump to the optimum and the panel states the gain
        over the posture the explorer started from. Returns the :class:`PostureResult`."""
        from ..state import KinematicState
        from ..task import optimize_posture

        method = self._method.value
        if method not in ("joints", "vjm"):
            raise InputError(f"the stiffest posture is searched with method joints or vjm; "
                             f"choose one of them (method is {method!r})")
        q0, frame = self.q, self._frame.value
        target = np.array(KinematicState(self.robot, q0, warn_limits=False)
                          .frame_placement(frame).homogeneous)
        kw = dict(frame=frame, free_axis="z", objective="compliance", method=method,
                  reference=q0, near=q0)
        kw.update(options)
        res = optimize_posture(self.robot, target, **kw)
        self._posture_md.content = (
            f"**stiffest posture** ({res.objective} about {frame} z, {res.method}): "
            f"{res.value:.4g} {res.unit}, {100 * res.improvement:.1f} % below the "
            f"{res.reference_value:.4g} {res.unit} where it was; free angle "
            f"{math.degrees(res.free_angle):+.1f}°, branch {res.branch}")
        self._posture_md.visible = True
        self.set(q=res.q)
        self.posture = res
        return res

    def copy_q(self) -> str:
        """The sliders' configuration as command-line text (``--q-deg=...``), shown in the
        panel's text field (select it to copy) and printed to standard output."""
        text = q_text(self.robot, self.coords)
        self._q_text.value = text
        print(text, flush=True)
        return text

    def static_html(self) -> str:
        """The current scene as the meshcat backend's static page (opens without a server):
        the same :class:`SceneOverlays`, drawn by :class:`stiffkit.viz.Viewer`."""
        from . import _require_meshcat

        if self.overlays is None:
            raise InputError("nothing to save yet: the explorer has no scene")
        _require_meshcat()
        from .meshcat_backend import Viewer

        if self._meshcat is None:
            self._meshcat = Viewer(self.robot, server=False)
        self._meshcat.display(self.overlays.q)
        self._meshcat.draw(self.overlays)
        return self._meshcat.static_html()

    def save_scene(self, client=None) -> bytes:
        """Send :meth:`static_html` to the browser as a download (``<robot>-scene.html``);
        returns its bytes."""
        data = self.static_html().encode("utf-8")
        name = f"{self.robot.name}-scene.html"
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            c.send_file_download(name, data, save_immediately=True)
        return data

    def reset(self) -> None:
        """Back to the start values; scales chosen again."""
        self._scales = {}
        with self._batch():
            self._set_gui(self._initial)
            x = self._initial["exaggerate"]
            self._exaggeration.value = 1.0 if x is None else math.log10(max(float(x), 1.0))
        if self._initial["exaggerate"] is None:
            self._auto_exaggeration()
        self.update()

    def _auto_exaggeration(self) -> None:
        from .overlays import build_overlays

        s = self.settings
        if s["wrench"] is None:
            return
        try:
            ov = build_overlays(self.robot, self.q, wrench=s["wrench"], method=s["method"],
                                frame=s["frame"], reference_frame=s["reference_frame"],
                                gravity=s["gravity"], ellipsoid=None)
        except (StiffkitError, ClosureIgnoredWarning, ValueError):
            return  # update() shows the error
        with self._batch():
            self._exaggeration.value = round(math.log10(ov.ghost.exaggeration), 2)

    def reload_spec(self) -> None:
        """Read the spec file again; on an error keep the current spec (and scene)."""
        from ..spec import load_spec

        if self._spec_path is None:
            raise InputError(f"robot {self.robot.name!r} has no spec file to reload; start "
                             "with --spec FILE (or spec=)")
        robot = self.robot.with_spec(load_spec(self._spec_path))
        old, self.robot = self.robot, robot
        self.update()
        if self.error is not None:
            self.robot = old
            msg = self.error
            self.update()
            self._show_error(f"{self._spec_path}: {msg}")
            return
        self.viewer.set_robot(robot)  # beam shapes follow the new sections
        self.update()

    # ----------------------------------------------------------------- notebook, lifecycle
    def _repr_html_(self) -> str:
        return (f'<iframe src="{self.url}" style="width: 100%; height: 640px; border: 1px solid '
                f'#ddd" title="stiffkit explorer: {self.robot.name}"></iframe>')

    def show(self, height: int = 640):
        """Display the explorer in the notebook cell (an iframe of :attr:`url`)."""
        from IPython.display import HTML, display

        display(HTML(self._repr_html_().replace("640px", f"{int(height)}px")))

    def close(self) -> None:
        """Stop the server (idempotent; also at exit)."""
        viewer = getattr(self, "viewer", None)
        if viewer is not None:
            viewer.close()
        if self._meshcat is not None:
            self._meshcat.close()

    def __enter__(self) -> Explorer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Explorer({self.robot.name!r}, {self.url})"


def explore(robot, **kwargs) -> Explorer:
    """Open an :class:`Explorer` of ``robot`` (keyword arguments as the class's).

    In a notebook, the returned explorer shows itself as the cell's output.
    """
    return Explorer(robot, **kwargs)
