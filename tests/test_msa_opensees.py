"""Peer check of stiffkit.msa against OpenSeesPy on a 3D frame with a closed loop and
released joints (revolute with and without spring, spherical), with Euler–Bernoulli
(``elasticBeamColumn``) and Timoshenko (``ElasticTimoshenkoBeam``) elements.

OpenSeesPy only imports with its bundled libraries on the loader path, so it runs in a
subprocess with ``LD_LIBRARY_PATH=<site-packages>/openseespylinux/lib``; the script is below.
Rigid joint directions are ``equalDOF`` (exact elimination with the Transformation handler),
joint springs ``zeroLength`` elements, line loads ``eleLoad -beamUniform``.
"""

import numpy as np
from opensees_peer import ELEMENTS, NODES, STATIC, run_opensees

from stiffkit.msa import (
    Analysis,
    FrameElements,
    Joint,
    LoadCase,
    NodalLoad,
    Structure,
    Support,
    UniformLoad,
)

OPENSEES_SCRIPT = NODES + r"""
for node, mask in m["fix"]:
    ops.fix(node, *mask)
""" + ELEMENTS + r"""
for retained, constrained, dofs in m["equal"]:
    ops.equalDOF(retained, constrained, *dofs)
for k, (a, b, stiffness, direction) in enumerate(m["springs"]):
    ops.uniaxialMaterial("Elastic", k + 1, stiffness)
    ops.element("zeroLength", 1000 + k, a, b, "-mat", k + 1, "-dir", direction)
ops.timeSeries("Linear", 1)
ops.pattern("Plain", 1, 1)
for node, wrench in m["loads"]:
    ops.load(node, *wrench)
for e, (wx, wy, wz) in m["uniform"]:
    ops.eleLoad("-ele", e, "-type", "-beamUniform", wy, wz, wx)
""" + STATIC + r"""
if ops.analyze(1) != 0:
    raise SystemExit("OpenSees analysis failed")
ops.reactions()
out = {
    "disp": [ops.nodeDisp(i) for i in range(len(m["nodes"]))],
    "reaction": [ops.nodeReaction(i) for i in range(len(m["nodes"]))],
}
print("RESULT" + json.dumps(out))
"""

E, G = 2.1e11, 8.1e10  # [Pa]
SECTION = dict(A=4.0e-4, Iy=3.0e-7, Iz=5.0e-7, J=6.0e-7)  # [m², m⁴]


def _frame(shear=None):
    """A 2 m x 1.5 m x 2 m one-storey 3D frame: four clamped columns, a closed ring of top
    beams, a braced bay. Releases: a revolute joint about y with a 2e4 N·m/rad spring (nodes
    5-8), a spherical pin (nodes 4-9), a brace pinned about x at both ends (nodes 1-10, 6-11)."""
    base = np.array([[0, 0, 0], [2, 0, 0], [2, 1.5, 0], [0, 1.5, 0]], float)
    top = base + [0, 0, 2.0]
    nodes = np.vstack([base, top, top[1], top[0], base[1], top[2]])  # 8..11 coincident copies
    conn = [
        [0, 4],
        [1, 5],
        [2, 6],
        [3, 7],  # columns
        [4, 5],
        [8, 6],
        [6, 7],
        [7, 9],  # top ring, released at 5 (node 8) and 4 (node 9)
        [10, 11],
    ]  # brace, base of column 1 to top of column 2
    refs = [[1, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
            [0, 0.3, 1], [0, 0, 1], [0, -1, 1], [0, 0, 1], [1, 0, 0]]  # fmt: skip
    el = FrameElements(np.array(conn), E=E, G=G, **SECTION, reference=refs, **(shear or {}))
    joints = [
        Joint(5, 8, "revolute", axis=[0, 1, 0], spring=2.0e4),
        Joint(4, 9, "spherical"),
        Joint(1, 10, "revolute", axis=[1, 0, 0]),
        Joint(6, 11, "revolute", axis=[1, 0, 0]),
    ]
    supports = [Support(i) for i in range(4)]
    loads = LoadCase(
        nodal=[
            NodalLoad(5, [3.0e3, -1.0e3, -5.0e3, 200.0, 0.0, 0.0]),
            NodalLoad(7, [0.0, 2.0e3, -4.0e3, 0.0, -300.0, 150.0]),
            NodalLoad(9, [1.0e3, 1.0e3, 0.0, 0.0, 0.0, 0.0]),
        ],
        uniform=[UniformLoad(6, [200.0, -1.5e3, 800.0], axes="local")],
    )
    return Structure(nodes, el, joints=joints, supports=supports), loads


def _opensees_model(s, loads):
    el = s.elements
    elements = [
        {"a": int(a), "b": int(b), "E": E, "G": G, "vecxz": s.rotations[e][2].tolist(),
         **{k: float(getattr(el, k)[e]) for k in SECTION}}
        for e, (a, b) in enumerate(el.connectivity)
    ]  # fmt: skip
    if el.shear:
        for e, d in enumerate(elements):
            d.update(Avy=float(el.Ay[e]), Avz=float(el.Az[e]))
    return {
        "nodes": s.nodes.tolist(),
        "fix": [[i, [1] * 6] for i in range(4)],
        "elements": elements,
        # retained, constrained, coupled DOFs (1-based): revolute y, spherical, revolute x
        "equal": [[5, 8, [1, 2, 3, 4, 6]], [4, 9, [1, 2, 3]], [1, 10, [1, 2, 3, 5, 6]],
                  [6, 11, [1, 2, 3, 5, 6]]],
        "springs": [[5, 8, 2.0e4, 5]],
        "loads": [[ld.node, ld.wrench.tolist()] for ld in loads.nodal],
        "uniform": [[int(e), ld.force.tolist()] for ld in loads.uniform for e in ld.elements],
    }  # fmt: skip


def _run_opensees(model):
    out = run_opensees(OPENSEES_SCRIPT, model)
    return np.array(out["disp"]), np.array(out["reaction"])


def test_frame_with_loop_and_releases_matches_opensees():
    """Displacements of every node and the base reactions agree with OpenSeesPy
    (elasticBeamColumn, equalDOF, zeroLength, beamUniform; Transformation handler, UmfPack)
    to a relative 1e-6."""
    _check_against_opensees(*_frame())


def test_timoshenko_frame_matches_opensees():
    """The same frame with Timoshenko elements (shear areas A_y = 0.4 A, A_z = 0.25 A, every
    element) against OpenSeesPy's ElasticTimoshenkoBeam (issue 14, item 1): displacements
    and reactions to a relative 1e-6; shear moves the frame by far more than that (a test
    that Euler–Bernoulli elements fail)."""
    shear = {"Ay": 0.4 * SECTION["A"], "Az": 0.25 * SECTION["A"]}
    s, loads = _frame(shear)
    _check_against_opensees(s, loads)
    plain = Analysis(_frame()[0]).solve(loads).displacements
    sheared = Analysis(s).solve(loads).displacements
    assert np.abs(sheared - plain).max() > 1e-3 * np.abs(plain).max()


def _check_against_opensees(s, loads):
    res = Analysis(s).solve(loads)
    disp, reaction = _run_opensees(_opensees_model(s, loads))
    scale = np.abs(disp).max()
    assert scale > 1e-5  # the frame does deform (metres)
    np.testing.assert_allclose(res.displacements, disp, rtol=1e-6, atol=1e-6 * scale)
    # OpenSees reports the brace's force at its own node 10 (tied to support node 1 by
    # equalDOF); the support holding node 1 carries both
    expected = reaction[:4].copy()
    expected[1] += reaction[10]
    r_scale = np.abs(expected).max()
    np.testing.assert_allclose(res.reactions[:4], expected, rtol=1e-6, atol=1e-6 * r_scale)
    np.testing.assert_array_equal(res.reactions[4:], 0.0)
