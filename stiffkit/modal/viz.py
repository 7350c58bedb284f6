r"""Mode shapes over the robot in meshcat: a ghost at ± amplitude, animated.

A mode has no absolute amplitude: :func:`mode_overlay` scales it by ``a`` so that the largest
displacement of the ghost's joint origins and tool point is :data:`REACH_FRACTION` of the robot's
reach (or by a given ``amplitude``, in the shape's unit-modal-mass units), and moves the ghost
by ``± a φ``:

``joints``
    the joint deflections ``a φ`` (:func:`stiffkit.viz.ghost.deflected_kinematics`);
``vjm``
    plus each element's deformation ``a u_e`` (its virtual coordinates), beams drawn as bent
    centre lines (:func:`stiffkit.viz.ghost.ghost_from_deformations`);
``msa``
    every body follows the small motion of its joint's node (``a u``, rotation about the node),
    beams drawn through their displaced nodes.

:func:`show_mode` draws it in a :class:`stiffkit.viz.Viewer` with the frequency in the legend
and animates the ghost between ``−a`` and ``+a``; the animation is part of the scene, so
``viewer.save_html`` keeps it (meshcat's animation controls play it).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import InputError
from .result import ModalResult

__all__ = ["mode_overlay", "show_mode", "REACH_FRACTION"]

#: Largest drawn displacement of a mode, as a fraction of the robot's reach [-].
REACH_FRACTION = 0.08


def _mode_index(result: ModalResult, mode: int) -> int:
    if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) \
            or not 0 <= mode < result.n_modes:
        raise InputError(f"mode {mode!r} does not exist; this result has modes 0.."
                         f"{result.n_modes - 1} (0: the lowest, {result.frequencies[0]:.4g} Hz)"
                         if result.n_modes else "this result has no modes")
    return int(mode)


def _vjm_deformations(result: ModalResult, r: int):
    phi = result.shapes[:, r]
    out = []
    for e, directions, at in result.details["elements"]:
        u = np.zeros(6)
        u[list(directions)] = phi[at:at + len(directions)]
        out.append((e, u))
    return out


def _msa_displacements(result: ModalResult, r: int) -> np.ndarray:
    s = result.details["system"]
    w = result.angular_frequencies[r]
    return (s.extra["displacements"] @ (s.M @ result.shapes[:, r])) * w * w


def _small(u: np.ndarray, point: np.ndarray) -> pin.SE3:
    """The small motion ``u = [δ; θ]`` of the material point ``point``, as an SE3 in the world."""
    R = pin.exp3(np.asarray(u[3:], dtype=float))
    return pin.SE3(R, point + u[:3] - R @ point)


def _msa_ghost(robot, result: ModalResult, r: int, a: float, color):
    from ..viz.ghost import CentreLine, GhostOverlay, _beam_radius

    u = _msa_displacements(result, r).reshape(-1, 6) * a
    s, rs = result.details["structure"], result.details["robot_structure"]
    state = result.details["state"]
    G = [pin.SE3.Identity()]
    for j in range(1, robot.model.njoints):
        name = robot.model.names[j]
        node = s.joints[rs.joint_elements[name]].node_b if name in rs.joint_elements else None
        M = state.joint_placement(j)
        G.append(M if node is None else _small(u[node], s.nodes[node]) * M)
    lines, bent = [], []
    for link, els in result.details["line_elements"].items():
        if not len(els):
            continue
        conn = s.elements.connectivity[np.asarray(els)]
        order = [int(conn[0, 0])] + [int(b) for b in conn[:, 1]]
        pts = s.nodes[order] + u[order, :3]
        lines.append(CentreLine(f"link {link}", link, pts, _beam_radius(robot, link)))
        bent.append(link)
    oMf = _small(u[rs.tip], s.nodes[rs.tip]) * state.frame_placement(result.frame)
    qg = pin.integrate(robot.model, result.q, a * result.joint_shapes[:, r])
    return GhostOverlay(a, qg, np.array([g.homogeneous for g in G]), result.frame,
                        np.array(oMf.homogeneous), tuple(lines), tuple(bent),
                        color or (0.85, 0.33, 0.10, 0.45))


def _ghost(robot, result: ModalResult, r: int, a: float, color, samples: int):
    from ..viz.ghost import ghost_from_deformations

    if result.method == "msa":
        return _msa_ghost(robot, result, r, a, color)
    defs = _vjm_deformations(result, r) if result.method == "vjm" else []
    return ghost_from_deformations(robot, result.q, result.frame, result.joint_shapes[:, r],
                                   defs, exaggeration=a, samples=samples,
                                   color=color or (0.85, 0.33, 0.10, 0.45))


def _max_motion(robot, result: ModalResult, r: int, a: float) -> float:
    """Largest displacement [m] of the ghost's joint origins, tool point and beam centre lines
    at amplitude ``a`` (against the undisplaced ghost)."""
    g, g0 = _ghost(robot, result, r, a, None, 5), _ghost(robot, result, r, 0.0, None, 5)
    d = [np.linalg.norm(g.joint_placements[:, :3, 3] - g0.joint_placements[:, :3, 3], axis=1),
         [np.linalg.norm(g.frame_placement[:3, 3] - g0.frame_placement[:3, 3])]]
    d += [np.linalg.norm(x.points - y.points, axis=1)
          for x, y in zip(g.centre_lines, g0.centre_lines, strict=True)]
    return float(max(np.max(v) for v in d))


def mode_overlay(robot, result: ModalResult, mode: int = 0, *, amplitude: float | None = None,
                 sign: float = 1.0, samples: int = 9, color=None):
    """The robot displaced by ``sign · a · φ`` of ``mode`` (0: the lowest), as a
    :class:`stiffkit.viz.ghost.GhostOverlay` (``.exaggeration`` is ``a``; module docstring).

    ``amplitude``: ``a`` in the shape's units (unit modal mass); default: the largest ghost
    displacement is :data:`REACH_FRACTION` of the robot's reach.
    """
    r = _mode_index(result, mode)
    if amplitude is None:
        amplitude = auto_amplitude(robot, result, r)
    elif not (isinstance(amplitude, (int, float)) and np.isfinite(amplitude) and amplitude > 0):
        raise InputError(f"amplitude must be a positive number, got {amplitude!r}")
    return _ghost(robot, result, r, float(sign) * float(amplitude), color, samples)


def auto_amplitude(robot, result: ModalResult, mode: int) -> float:
    """The amplitude ``a`` that moves the ghost by :data:`REACH_FRACTION` of the reach (the
    linear estimate, then three fixed-point steps for the ghost's finite rotations)."""
    a = 1e-6 / max(float(np.max(np.abs(result.shapes[:, mode]))), 1e-300)
    target = REACH_FRACTION * float(robot.length_scale)
    for _ in range(4):
        d = _max_motion(robot, result, mode, a)
        if d <= 0:
            return 1.0
        a *= target / d
    return a


def _legend_text(result: ModalResult, r: int, a: float) -> str:
    zeta = "" if result.damping_ratios is None else f", ζ = {result.damping_ratios[r]:.3g}"
    return (f"mode {r + 1}: {result.frequencies[r]:.4g} Hz{zeta} ({result.method}); ghost at "
            f"± {a:.3g} × shape (unit modal mass), {REACH_FRACTION:.0%} of reach")


def show_mode(viewer, result: ModalResult, mode: int = 0, *, amplitude: float | None = None,
              animate: bool = True, frames: int = 24, fps: float = 24.0,
              repetitions: int = 1000):
    """Draw ``mode`` of ``result`` in ``viewer`` (a :class:`stiffkit.viz.Viewer` of the same
    robot): the robot at ``result.q``, the ghost at ``+a``, the frequency in the legend and by
    the tool; ``animate`` swings the ghost through ``a sin(2π k / frames)``. Returns the
    :class:`~stiffkit.viz.overlays.SceneOverlays` drawn."""
    from ..viz.meshcat_backend import ROOT, _animate, _safe
    from ..viz.overlays import Label, SceneOverlays

    robot = viewer.robot
    if robot.name != result.robot:
        raise InputError(f"the viewer shows {robot.name!r} but the modes are of "
                         f"{result.robot!r}")
    r = _mode_index(result, mode)
    a = auto_amplitude(robot, result, r) if amplitude is None else float(amplitude)
    ghost = mode_overlay(robot, result, r, amplitude=a)
    reach = float(robot.length_scale)
    tool = ghost.frame_placement[:3, 3]
    text = f"f{r + 1} = {result.frequencies[r]:.4g} Hz"
    label = Label("labels/mode", text, tool + np.array([0.0, 0.0, 0.08 * reach]),
                  0.04 * reach, (0.1, 0.1, 0.1, 1.0))
    from ..state import KinematicState

    oMf = KinematicState(robot, result.q, warn_limits=False).frame_placement(result.frame)
    ov = SceneOverlays(robot.name, result.q, result.frame, np.array(oMf.homogeneous), reach,
                       labels=(label,), ghost=ghost,
                       legend=((ghost.color, _legend_text(result, r, a)),), result=result)
    viewer.display(result.q)
    viewer.draw(ov)
    if animate:
        from meshcat.animation import Animation

        n = max(int(frames), 4)
        anim = Animation(default_framerate=float(fps))
        for k in range(n + 1):
            g = _ghost(robot, result, r, a * np.sin(2 * np.pi * k / n), None, 9)
            with anim.at_frame(viewer.vis, k) as fv:
                for path, T in viewer._ghost_transforms(g.joint_placements).items():
                    _animate(fv[path], T)
                for line in g.centre_lines:
                    for i, p in enumerate(viewer._line_pieces(line)):
                        _animate(fv[f"{ROOT}/ghost/centre_lines/{_safe(line.name)}/{i}"],
                                 p.transform())
        viewer.vis.set_animation(anim, play=True, repetitions=int(repetitions))
    return ov
