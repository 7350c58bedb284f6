r"""Method ``msa``: the robot at ``q`` as a frame structure (matrix structural analysis).

The structure is built from the same description as ``vjm`` (:mod:`stiffkit.links`):

- the base is a clamped node at the world origin; every body is rigid except along its beam
  centre line, which becomes a chain of 3D frame elements (:mod:`stiffkit.msa`):
  Euler–Bernoulli, or Timoshenko with the section's shear areas where the spec says
  ``shear = true``; the section's local y axis follows the link-frame rule of
  :func:`stiffkit.links.section_y_axis`, so a section turns with its link;
- every movable joint is a joint element between two coincident nodes (parent side, child
  side) that releases the joint's axis with its spring, and couples the other five directions
  rigidly, or elastically where the spec gives bearing stiffnesses (``tilt``, ``radial``,
  ``axial``);
- whatever rides on a body — a child joint, the result frame, a load, a closure frame — gets a
  node at its own point, tied rigidly (an exact constraint, no penalty) to the body's node at
  the nearest point of its centre line (or to the body's root node when it has no beam);
- spec ``closures`` become joint elements between their two frames' nodes (weld, revolute
  about the axis given in ``frame_a``, spherical), which is what lets ``msa`` solve closed
  loops (parallel robots) that the Jacobian methods cannot;
- a link given by a 6x6 matrix (:mod:`stiffkit.link_matrix`) is a weld with that stiffness
  between the body and a node at its loaded frame, which carries what moves with that end;
- ``mesh`` (or the spec's per-link ``mesh``) cuts every beam span into that many elements
  (:func:`stiffkit.msa.subdivide`), FEA style; the result's ``details["mesh"]`` says how many.

The 6x6 compliance at the result frame is condensed from six unit load cases on one
factorisation (world-aligned axes; ``LOCAL`` is rotated). For a serial chain it equals ``vjm``
to round-off (a test, not a hope).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import NotImplementedMethod, SpecError
from ..frames import LOCAL
from ..links import centre_line, section_y_axis, shear_areas
from ..robot import Robot
from ..state import KinematicState
from .joints import joint_compliances

__all__ = ["msa_compliance", "build_structure", "RobotStructure"]

_TOL = 1e-9  # m: points closer than this share a node


@dataclass(frozen=True, eq=False)
class RobotStructure:
    """A structure built from a robot, with the nodes stiffkit needs to read back.

    Attributes
    ----------
    structure : stiffkit.msa.Structure
    tip : int
        Node of the result frame.
    load_nodes : tuple of int
        Node of each point load, in the order given.
    line_elements : dict of str to ndarray
        Beam element indices of each link (for line loads).
    joint_elements : dict of str to int
        Index of each robot joint's joint element in ``structure.joints``.
    mesh : dict of str to int
        Elements per beam span of each beam link.
    """

    structure: object
    tip: int
    load_nodes: tuple
    line_elements: dict
    joint_elements: dict
    mesh: dict = field(default_factory=dict)


class _Builder:
    def __init__(self):
        self.nodes: list[np.ndarray] = []
        self.elements: list[tuple] = []  # (a, b, E, G, A, Iy, Iz, J, reference, Ay, Az)
        self.joints: list = []
        self.rigid: list[tuple[int, int]] = []  # (master, slave)

    def node(self, p) -> int:
        self.nodes.append(np.array(p, dtype=float))
        return len(self.nodes) - 1


class _Body:
    """The nodes of one rigid body with an optional beam centre line."""

    def __init__(self, b: _Builder, root: int, line: np.ndarray | None, section=None,
                 material=None, y_axes=None, shear=None):
        self.b, self.root, self.section, self.material = b, root, section, material
        self.line = line
        self.y_axes = y_axes  # world direction of the local y of each polyline segment
        self.shear = (np.inf, np.inf) if shear is None else shear  # shear areas [m²]
        self.line_nodes: list[tuple[float, int]] = []  # (arc, node)
        self.elements: list[int] = []

    def attach_points(self, points: list[np.ndarray], anchors: list[np.ndarray] | None = None
                      ) -> list[int]:
        """Nodes for ``points`` riding on this body (creates the beam on first call).

        Each point rides on the centre line at the point nearest to its ``anchor`` (default:
        the point itself; a prismatic joint's anchor is its origin fixed in this body, which
        its slide does not move), through a rigid offset when it lies off the line.
        """
        b = self.b
        anchors = points if anchors is None else anchors
        if self.line is None:
            out = []
            for p in points:
                if np.linalg.norm(p - b.nodes[self.root]) <= _TOL:
                    out.append(self.root)
                else:
                    n = b.node(p)
                    b.rigid.append((self.root, n))
                    out.append(n)
            return out
        pts = self.line
        arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        near = [_nearest(pts, arcs, p) for p in anchors]
        stations = sorted(set(arcs.tolist()) | {s for s, _ in near})
        merged: list[float] = []
        for s in stations:
            if not merged or s - merged[-1] > _TOL:
                merged.append(s)
        # beam nodes along the centre line
        first = _point_at(pts, arcs, merged[0])
        if np.linalg.norm(first - b.nodes[self.root]) <= _TOL:
            prev = self.root
        else:
            prev = b.node(first)
            b.rigid.append((self.root, prev))
        self.line_nodes = [(merged[0], prev)]
        mat, sec = self.material, self.section
        for s in merged[1:]:
            n = b.node(_point_at(pts, arcs, s))
            seg = int(np.clip(np.searchsorted(arcs, s - _TOL) - 1, 0, len(pts) - 2))
            ref = _reference(pts[seg + 1] - pts[seg], self.y_axes[seg])
            b.elements.append((prev, n, mat.E, mat.G, sec.area, sec.Iy, sec.Iz, sec.J, ref,
                               *self.shear))
            self.elements.append(len(b.elements) - 1)
            self.line_nodes.append((s, n))
            prev = n
        out = []
        for p, (s, foot) in zip(points, near, strict=True):
            k = int(np.argmin([abs(s - t) for t, _ in self.line_nodes]))
            node = self.line_nodes[k][1]
            if np.linalg.norm(p - foot) <= _TOL:
                out.append(node)
            else:
                n = b.node(p)
                b.rigid.append((node, n))
                out.append(n)
        return out


class _MatrixBody:
    """A body whose link is a 6x6 matrix: a node at the loaded frame E, welded to the body
    with the matrix's stiffness, carries what moves with the loaded end."""

    def __init__(self, b: _Builder, root: int, robot: Robot, link: str, oMj):
        from .. import msa
        from ..link_matrix import resolve

        _, self.start, E, C = resolve(robot, link)
        self.b, self.root, self.oMj, self.elements = b, root, oMj, []
        self.end = np.array(E.translation)
        oME = oMj * E
        fixed = b.node(oME.translation)
        b.rigid.append((root, fixed))
        self.end_node = b.node(oME.translation)
        K = np.linalg.inv(C)
        b.joints.append(msa.Joint(fixed, self.end_node, "weld", frame=oME.rotation,
                                  stiffness_matrix=0.5 * (K + K.T)))

    def attach_points(self, points: list[np.ndarray], anchors=None) -> list[int]:
        from ..link_matrix import rides_on_loaded_end

        b, out = self.b, []
        for p, anchor in zip(points, points if anchors is None else anchors, strict=True):
            loaded = rides_on_loaded_end(self.start, self.end, self.oMj.actInv(anchor))
            master = self.end_node if loaded else self.root
            if np.linalg.norm(p - b.nodes[master]) <= _TOL:
                out.append(master)
            else:
                out.append(b.node(p))
                b.rigid.append((master, out[-1]))
        return out


def _nearest(pts, arcs, p) -> tuple[float, np.ndarray]:
    best = (np.inf, 0.0, pts[0])
    for k in range(len(pts) - 1):
        a, d = pts[k], pts[k + 1] - pts[k]
        t = float(np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0))
        foot = a + t * d
        dist = float(np.linalg.norm(foot - p))
        if dist < best[0] - 1e-12:
            best = (dist, arcs[k] + t * (arcs[k + 1] - arcs[k]), foot)
    return best[1], best[2]


def _point_at(pts, arcs, s) -> np.ndarray:
    k = int(np.clip(np.searchsorted(arcs, s - 1e-15) - 1, 0, len(pts) - 2))
    t = (s - arcs[k]) / (arcs[k + 1] - arcs[k])
    return pts[k] + min(max(t, 0.0), 1.0) * (pts[k + 1] - pts[k])


def _reference(direction, y_axis) -> np.ndarray:
    """The element's local-y reference [-]: ``y_axis`` made normal to ``direction``."""
    from ..core.beams import beam_frame_rotation

    return beam_frame_rotation(direction, y_axis)[:, 1]


def build_structure(robot: Robot, state: KinematicState, frame: str, point_loads=(),
                    line_loads=(), *, mesh: int | None = None) -> RobotStructure:
    """The frame structure of ``robot`` at ``state.q`` (module docstring); ``mesh``: elements
    per beam span for every link (default: each link's spec ``mesh``, 1 if not given)."""
    from .. import msa
    from ..link_matrix import matrix_links
    from ..loads import _beam_links

    model = robot.model
    if robot.mimic_joints:
        raise NotImplementedMethod(
            f"method 'msa' does not model mimic joints yet ({', '.join(robot.mimic_joints)}); "
            "use method 'vjm'"
        )
    c = joint_compliances(robot, allow_free=True)
    beams = _beam_links(robot)
    b = _Builder()
    oMi = [state.joint_placement(i) for i in range(model.njoints)]
    ground = b.node(np.zeros(3))
    roots = {0: ground}
    fid = robot.frame_id(frame)
    fr = model.frames[fid]
    # what rides on each body: child joints, the result frame, point loads, closure frames
    riders: dict[int, list[tuple[str, object, np.ndarray]]] = {j: [] for j in range(model.njoints)}
    anchors: dict[int, np.ndarray] = {}  # child joint → its origin fixed in the parent body
    for cj in range(1, model.njoints):
        riders[model.parents[cj]].append(("joint", cj, oMi[cj].translation))
        anchors[cj] = oMi[model.parents[cj]].act(np.asarray(model.jointPlacements[cj].translation))
    riders[fr.parentJoint].append(("tip", None, state.frame_placement(frame).translation))
    for k, pl in enumerate(point_loads):
        riders[pl.joint_id].append(("load", k, oMi[pl.joint_id].act(np.asarray(pl.point))))
    closures = robot.spec.closures if robot.spec else ()
    for k, cl in enumerate(closures):
        for side, name in (("a", cl.frame_a), ("b", cl.frame_b)):
            f = model.frames[robot.frame_id(name)]
            riders[f.parentJoint].append((f"closure_{side}", k,
                                          state.frame_placement(name).translation))
    tip = -1
    load_nodes = [0] * len(point_loads)
    line_elements: dict[str, np.ndarray] = {}
    joint_elements: dict[str, int] = {}
    closure_nodes: dict[tuple[int, str], int] = {}
    pending: dict[int, int] = {}  # child joint id → its parent-side node
    for j in range(model.njoints):  # parents come before children in Pinocchio
        if j > 0:
            a_node = pending.pop(j)
            roots[j] = b.node(oMi[j].translation)
            b.joints.append(_joint_element(robot, j, a_node, roots[j], oMi[j], c))
            joint_elements[model.names[j]] = len(b.joints) - 1
        link = beams.get(j)
        if link is not None:
            ls = robot.spec.links[link]
            local = centre_line(robot, link)  # in the joint frame
            line = np.array([oMi[j].act(p) for p in local])
            Rj = oMi[j].rotation
            y = [Rj @ section_y_axis(robot, link, pb - pa)
                 for pa, pb in zip(local[:-1], local[1:], strict=True)]
            body = _Body(b, roots[j], line, ls.section, ls.material, y,
                         shear_areas(robot, link))
        elif j in matrix_links(robot):
            body = _MatrixBody(b, roots[j], robot, matrix_links(robot)[j], oMi[j])
        else:
            body = _Body(b, roots[j], None)
        items = riders[j]
        points = [p for _, _, p in items]
        ends = [anchors[key] if kind == "joint" else p for kind, key, p in items]
        nodes = body.attach_points(points, ends) if items else []
        if link is not None:
            line_elements[link] = np.array(body.elements, dtype=int)
        for (kind, key, _), n in zip(items, nodes, strict=True):
            if kind == "joint":
                pending[key] = n
            elif kind == "tip":
                tip = n
            elif kind == "load":
                load_nodes[key] = n
            else:
                closure_nodes[(key, kind[-1])] = n
    for k, cl in enumerate(closures):
        na, nb = closure_nodes[(k, "a")], closure_nodes[(k, "b")]
        gap = float(np.linalg.norm(b.nodes[na] - b.nodes[nb]))
        if gap > 1e-6 * max(robot.length_scale, 1.0):
            raise SpecError(
                f"closure {cl.frame_a!r}–{cl.frame_b!r}: the frames are {gap:.4g} m apart at this "
                "q; a closure joins frames that coincide (assemble the loop first)"
            )
        b.nodes[nb] = b.nodes[na].copy()
        kind = {"weld": "weld", "revolute": "revolute", "spherical": "spherical"}[cl.type]
        kw = {}
        if cl.type == "revolute":
            Ra = state.frame_placement(cl.frame_a).rotation
            kw["axis"] = Ra @ cl.axis
        b.joints.append(msa.Joint(na, nb, kind, **kw))
    elements = None
    if b.elements:
        columns = list(zip(*b.elements, strict=True))
        shear = {}
        if np.isfinite(columns[9]).any():  # Timoshenko elements (inf: Euler–Bernoulli)
            shear = {"Ay": np.array(columns[9]), "Az": np.array(columns[10])}
        elements = msa.FrameElements(
            np.array([columns[0], columns[1]], dtype=int).T,
            **{k: np.array(columns[2 + i]) for i, k in enumerate(("E", "G", "A", "Iy", "Iz",
                                                                   "J"))},
            reference=np.array(columns[8]), **shear,
        )
    structure = msa.Structure(
        np.array(b.nodes), elements, joints=tuple(b.joints),
        supports=(msa.Support(ground),), rigid_links=tuple(b.rigid),
    )
    counts = {link: robot.spec.links[link].mesh if mesh is None else mesh
              for link in line_elements}
    if any(n > 1 for n in counts.values()):
        pieces = np.ones(structure.n_elements, dtype=np.int64)
        for link, idx in line_elements.items():
            pieces[idx] = counts[link]
        structure, emap = msa.subdivide(structure, pieces)
        line_elements = {link: np.concatenate([emap[e] for e in idx]).astype(int)
                         for link, idx in line_elements.items()}
    return RobotStructure(structure, tip, tuple(load_nodes), line_elements, joint_elements,
                          counts)


def _joint_element(robot: Robot, j: int, a: int, bnode: int, oMj, c):
    from .. import msa

    name = robot.model.names[j]
    joint = robot.joint(name)
    axis = oMj.rotation @ joint.axis
    k = 1.0 / c[joint.idx_v] if c[joint.idx_v] > 0 else np.inf
    js = robot.spec.joints.get(name)
    tilt = radial = axial = np.inf
    if js is not None:
        tilt = js.tilt if js.tilt is not None else np.inf
        radial = js.radial if js.radial is not None else np.inf
        axial = js.axial if js.axial is not None else np.inf
    if joint.kind == "prismatic":
        return msa.Joint(a, bnode, "prismatic", axis=axis, spring=k,
                         translational=[radial, radial, np.inf], rotational=[tilt, tilt, np.inf])
    return msa.Joint(a, bnode, "revolute", axis=axis, spring=k,
                     translational=[radial, radial, axial], rotational=[tilt, tilt, np.inf])


def msa_compliance(robot: Robot, state: KinematicState, frame: str, reference_frame: str, *,
                   mesh: int | None = None):
    """6x6 compliance at ``frame`` by MSA; returns (C, c, J, details). ``details["mesh"]``:
    elements per beam span of each beam link; ``details["structure"]``: the structure."""
    from .. import msa

    rs = build_structure(robot, state, frame, mesh=mesh)
    C = np.array(msa.Analysis(rs.structure).node_compliance(rs.tip))
    if reference_frame == LOCAL:
        R = state.frame_placement(frame).rotation
        T = np.kron(np.eye(2), R)
        C = T.T @ C @ T
    c = joint_compliances(robot, allow_free=True)
    J = state.frame_jacobian(frame, reference_frame)
    return 0.5 * (C + C.T), c, J, {"structure": rs, "mesh": dict(rs.mesh)}


def msa_load_response(robot: Robot, state: KinematicState, frame: str, point_loads,
                      line_loads, *, mesh: int | None = None):
    """Deflection of ``frame`` under loads by MSA: (displacement [m, rad] world axes,
    joint torques τ [N·m or N], joint deflections δq [rad or m]).

    ``τ`` is the generalised force the joint carries (its spring's, or its constraint's when
    rigid), ``δq`` the relative motion of the joint's two nodes about/along its axis.
    """
    from .. import msa

    rs = build_structure(robot, state, frame, point_loads, line_loads, mesh=mesh)
    nodal = [msa.NodalLoad(n, pl.wrench) for n, pl in zip(rs.load_nodes, point_loads,
                                                          strict=True)]
    uniform = [msa.UniformLoad(rs.line_elements[ll.link], ll.force) for ll in line_loads
               if len(rs.line_elements.get(ll.link, ()))]
    res = msa.Analysis(rs.structure).solve(msa.LoadCase(tuple(nodal), tuple(uniform)))
    u = np.asarray(res.displacements)
    tau = np.zeros(robot.nv)
    dq = np.zeros(robot.nv)
    for j in robot.joints:
        k = rs.joint_elements[j.name]
        joint = rs.structure.joints[k]
        axis_dir = 2 if j.kind == "prismatic" else 5
        t = joint.transform
        delta = t.T @ (u[joint.node_b] - u[joint.node_a])
        dq[j.idx_v] = delta[axis_dir]
        tau[j.idx_v] = -res.joint_wrenches[k, axis_dir]
    return u[rs.tip].copy(), tau, dq
