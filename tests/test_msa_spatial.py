"""msa against vjm, and both against OpenSeesPy, on a hand-built spatial arm (issue 14, item 2).

The arm (tests/feature_arm.py) has offsets, tilted and yawed joint frames, a prismatic joint,
a welded link turned by its fixed joint, a tool off the centre line and a frame mid-link; its
spec uses every feature (tube, rectangle, box and circle sections with default and explicit
``y_axis``, Timoshenko shear, bearings, polylines, a base pedestal, masses off the beams).
"""

from __future__ import annotations

import feature_arm
import numpy as np
import pinocchio as pin
import pytest
from opensees_peer import ELEMENTS, NODES, STATIC, run_opensees

import stiffkit


@pytest.fixture(scope="module")
def arm():
    return feature_arm.load()


def _poses(n, seed):
    """Random poses inside the joint limits (the prismatic j3 within ±0.1 m)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.5, 2.5, (n, 4))
    q[:, 2] = rng.uniform(-0.09, 0.09, n)
    return q


def _close(actual, expected, rtol=1e-9):
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * np.abs(expected).max())


@pytest.mark.parametrize("frame", ["tool", "mid"])
@pytest.mark.parametrize("rf", ["LOCAL_WORLD_ALIGNED", "LOCAL"])
def test_msa_equals_vjm_at_random_poses(arm, frame, rf):
    """DESIGN.md: for a serial chain msa (a frame structure with exact constraints) and vjm
    (adjoint-carried cantilever compliances) describe the same structure, so their
    compliances agree to round-off, at the tool and at a frame in the middle of a link (a
    partial beam), at random poses. Before issue 14 msa ignored ``shear`` and turned
    rectangle and box sections by world axes (errors of percents that depend on the pose),
    and placed a prismatic joint's parent side at its slid position."""
    for q in _poses(5, 1):
        a = stiffkit.cartesian_stiffness(arm, q, frame=frame, method="vjm", reference_frame=rf)
        b = stiffkit.cartesian_stiffness(arm, q, frame=frame, method="msa", reference_frame=rf)
        _close(b.compliance, a.compliance)


def test_meshed_msa_still_equals_vjm(arm):
    """msa with every beam span cut into 4 elements (stiffkit.msa.subdivide) keeps the shear
    areas and section axes of its elements: exact Timoshenko elements in series equal the
    single element, so the compliance still equals vjm's to round-off."""
    for q in _poses(2, 5):
        a = stiffkit.cartesian_stiffness(arm, q, method="vjm")
        b = stiffkit.cartesian_stiffness(arm, q, method="msa", mesh=4)
        _close(b.compliance, a.compliance)


@pytest.mark.parametrize("gravity", [None, "lumped", "distributed"])
def test_msa_equals_vjm_under_loads(arm, gravity):
    """Deflection under a wrench plus self-weight (lumped URDF masses off the beams, or ρAg
    along the beams): msa's nodal and consistent loads against vjm's piecewise exact
    cantilevers; joint torques and deflections too, at the tool and the mid-link frame."""
    w = [3.0, -2.0, -10.0, 0.1, 0.2, 0.3]
    for q in _poses(3, 2):
        for frame in ("tool", "mid"):
            a = stiffkit.deflection(arm, q, w, frame=frame, method="vjm", gravity=gravity)
            b = stiffkit.deflection(arm, q, w, frame=frame, method="msa", gravity=gravity)
            _close(b.displacement, a.displacement)
            _close(b.joint_torque, a.joint_torque)
            _close(b.joint_deflection, a.joint_deflection)


@pytest.mark.parametrize("method", ["vjm", "msa"])
def test_load_path_superposes_to_the_compliance(arm, method):
    """Linearity (a second route through each method): the deflection under self-weight and
    a wrench minus the deflection under self-weight alone is C w. vjm's load path used to
    truncate the beam before a prismatic joint at the joint's slid position while its
    compliance used the joint's origin (15 % apart here)."""
    w = np.array([3.0, -2.0, -10.0, 0.1, 0.2, 0.3])
    for q in _poses(3, 3):
        both = stiffkit.deflection(arm, q, w, method=method, gravity="lumped")
        alone = stiffkit.deflection(arm, q, None, method=method, gravity="lumped")
        C = stiffkit.cartesian_stiffness(arm, q, method=method).compliance
        _close(both.displacement - alone.displacement, C @ w)


def test_sections_turn_with_their_links():
    """The link-frame rule for section axes: turning the first joint (about the base's z)
    turns everything after it rigidly — with a rigid base and the first bearing
    axisymmetric about that axis — so the tool compliance in the tool's LOCAL axes does not
    change (a symmetry of the physics). With sections oriented by world axes it did."""
    start = feature_arm.SPEC.index("[links.base_link]")
    robot = feature_arm.load(feature_arm.SPEC[:start]
                             + feature_arm.SPEC[feature_arm.SPEC.index("[links.link1]"):])
    q = np.array([0.0, 0.7, 0.05, -1.1])
    for method in ("vjm", "msa"):
        ref = stiffkit.cartesian_stiffness(robot, q, method=method, reference_frame="LOCAL")
        for q1 in (0.9, 2.3, -1.7):
            turned = stiffkit.cartesian_stiffness(robot, [q1, *q[1:]], method=method,
                                                  reference_frame="LOCAL")
            _close(turned.compliance, ref.compliance)


# --------------------------------------------------------------------------- OpenSeesPy peer
#: Every revolute joint with all bearing stiffnesses (so each joint is one zeroLength with six
#: springs); the prismatic joint with radial bearings and rigid rotations (an equalDOF).
PEER_SPEC = feature_arm.SPEC.replace("""[joints.j2]
stiffness = 1.5e5""", """[joints.j2]
stiffness = 1.5e5
tilt = 3.0e6
radial = 2.0e8
axial = 1.5e8""").replace("""tilt = 1.0e6
axial = 5.0e7""", """tilt = 1.0e6
radial = 8.0e7
axial = 5.0e7""").replace("""stiffness = 5.0e6               # N/m (prismatic)
tilt = 2.0e6
""", """stiffness = 5.0e6               # N/m (prismatic)
""")

OPENSEES_SCRIPT = NODES + r"""
ops.fix(0, 1, 1, 1, 1, 1, 1)
""" + ELEMENTS + r"""
for master, slave in m["rigid"]:
    ops.rigidLink("beam", master, slave)
for retained, constrained, dofs in m["equal"]:
    ops.equalDOF(retained, constrained, *dofs)
mat = 1
for k, sp in enumerate(m["springs"]):
    tags = []
    for value in sp["k"]:
        ops.uniaxialMaterial("Elastic", mat, value)
        tags.append(mat)
        mat += 1
    ops.element("zeroLength", 1000 + k, sp["a"], sp["b"], "-mat", *tags, "-dir", *sp["dirs"],
                "-orient", *sp["x"], *sp["y"])
ops.timeSeries("Linear", 1)
""" + STATIC + r"""
columns = []
for d in range(6):
    ops.pattern("Plain", 10 + d, 1)
    wrench = [0.0] * 6
    wrench[d] = 1.0
    ops.load(m["tip"], *wrench)
    if ops.analyze(1) != 0:
        raise SystemExit("OpenSees analysis failed")
    columns.append(ops.nodeDisp(m["tip"]))
    ops.remove("loadPattern", 10 + d)
    ops.setTime(0.0)
    ops.reset()
print("RESULT" + json.dumps({"compliance": columns}))
"""


def _opensees_arm(robot, q):
    """An OpenSees model of the arm at ``q`` written from Pinocchio's placements alone: one
    beam element per centre-line segment, section axes by the link-frame rule (local y = the
    spec's y_axis, or the link-frame axis most normal to the segment, both turned by the
    link frame's world rotation ``oMf``), Timoshenko elements where the spec says shear,
    a zeroLength with six springs in the joint's axes per revolute joint, rigidLinks for the
    offsets (the welded link, a prismatic joint's slide), Transformation constraints (exact)."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    spec = robot.spec
    nodes = [np.zeros(3)]
    elements, rigid, equal, springs = [], [], [], []

    def node(p):
        nodes.append(np.array(p, float))
        return len(nodes) - 1

    def oMf(name):
        return data.oMf[model.getFrameId(name)]

    def beam(link, world_points, start):
        """Elements along ``world_points`` from node ``start``; returns the end node."""
        ls = spec.links[link]
        R = oMf(link).rotation
        sec, mat = ls.section, ls.material
        prev = start
        for a, b in zip(world_points[:-1], world_points[1:], strict=True):
            x = (b - a) / np.linalg.norm(b - a)
            if ls.y_axis is not None:
                y = R @ ls.y_axis
            else:
                y = R[:, int(np.argmin(np.abs(R.T @ x)))]
            z = np.cross(x, y)
            el = {"a": prev, "b": node(b), "E": mat.E, "G": mat.G, "A": sec.area,
                  "Iy": sec.Iy, "Iz": sec.Iz, "J": sec.J, "vecxz": (z / np.linalg.norm(z))}
            if ls.shear:
                ky, kz = sec.shear_coefficients(mat.E / (2 * mat.G) - 1)
                el.update(Avy=ky * sec.area, Avz=kz * sec.area)
            elements.append(el)
            prev = el["b"]
        return prev

    def points(link):
        return [oMf(link).act(np.asarray(p, float)) for p in spec.links[link].points]

    def joint(name, parent_end):
        """Joint nodes at the joint origin; returns the child-side node."""
        jid = model.getJointId(name)
        o = data.oMi[jid]
        a = parent_end
        if np.linalg.norm(o.translation - nodes[parent_end]) > 1e-12:  # a prismatic slide
            a = node(o.translation)
            rigid.append((parent_end, a))
        b = node(o.translation)
        axis = o.rotation @ np.asarray(robot.joint(name).axis)
        n1 = np.cross(axis, [0.3, 0.5, 0.7])
        n1 /= np.linalg.norm(n1)
        n2 = np.cross(axis, n1)
        js = spec.joints[name]
        if robot.joint(name).kind == "prismatic":  # rotations rigid (no tilt given)
            equal.append((a, b, [4, 5, 6]))
            k, dirs = [js.radial, js.radial, js.stiffness], [1, 2, 3]
        else:
            k, dirs = [js.radial, js.radial, js.axial, js.tilt, js.tilt, js.stiffness], [1, 2,
                                                                                     3, 4, 5, 6]
        springs.append({"a": a, "b": b, "k": k, "dirs": dirs, "x": n1, "y": n2})
        return b

    end = beam("base_link", points("base_link"), 0)
    c1 = joint("j1", end)
    end = beam("link1", [data.oMi[1].translation, data.oMi[2].translation], c1)
    c2 = joint("j2", end)
    end = beam("link2", points("link2"), c2)
    c3 = joint("j3", end)
    start = node(oMf("link3b").translation)  # the welded link starts off the joint
    rigid.append((c3, start))
    end = beam("link3b", points("link3b"), start)
    c4 = joint("j4", end)
    end = beam("link4", points("link4"), c4)
    tip = node(oMf("tool").translation)  # the tool rides off the centre line, at its end
    rigid.append((end, tip))
    as_list = [{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}
               for d in elements]
    sp = [{k: (np.asarray(v).tolist() if k in ("x", "y") else v) for k, v in d.items()}
          for d in springs]
    return {"nodes": [p.tolist() for p in nodes], "elements": as_list, "rigid": rigid,
            "equal": equal, "springs": sp, "tip": tip}


def test_spatial_arm_matches_opensees():
    """The tool compliance (world axes) of the spatial arm with rectangle, box, tube and
    circle sections and Timoshenko elements, at two random poses, against an independent
    OpenSeesPy model (ElasticTimoshenkoBeam / elasticBeamColumn, zeroLength bearings,
    rigidLink, equalDOF, Transformation handler, UmfPack) built in this test from Pinocchio's
    placements and the link-frame rule: msa and vjm agree with it to 1e-8 (seen: 5e-13)."""
    robot = feature_arm.load(PEER_SPEC)
    for q in _poses(2, 4):
        peer = np.array(run_opensees(OPENSEES_SCRIPT, _opensees_arm(robot, q))["compliance"]).T
        assert np.abs(peer).max() > 0
        for method in ("msa", "vjm"):
            C = stiffkit.cartesian_stiffness(robot, q, method=method).compliance
            _close(C, peer, rtol=1e-8)
