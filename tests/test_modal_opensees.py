"""Peer check of the modal analysis against OpenSeesPy's ``eigen`` on the same frame.

A three-joint spatial arm with tube beams, offset link inertias and a payload, at a pose where
every joint axis and every inertia tensor is aligned with the world axes (OpenSees' nodal
masses and equalDOF act on global DOFs). stiffkit's msa structure is handed to OpenSees as it
is: ``elasticBeamColumn`` elements with the same lumped or consistent masses (``-mass ρA``,
``-cMass``; OpenSees' lumped matrix has no rotational terms, so the lumped torsional inertia
``ρ I_p L / 2`` is added as nodal mass), the joint springs as ``zeroLength`` elements and their
rigid directions as ``equalDOF``, rigid offsets as ``rigidLink beam``, the URDF inertias as
nodal masses at the centres of mass; Transformation constraints, ``genBandArpack``.
OpenSeesPy runs in a subprocess with ``LD_LIBRARY_PATH=<site-packages>/openseespylinux/lib``
(see tests/test_msa_opensees.py).
"""

import numpy as np
import pytest
from opensees_peer import NODES, run_opensees

import stiffkit
from stiffkit.modal import modal

SCRIPT = NODES + r"""
for node in m["fix"]:
    ops.fix(node, 1, 1, 1, 1, 1, 1)
for e, el in enumerate(m["elements"]):
    ops.geomTransf("Linear", e, *el["vecxz"])
    args = ["-mass", el["rhoA"]] + (["-cMass"] if m["consistent"] else [])
    ops.element("elasticBeamColumn", e, el["a"], el["b"], el["A"], el["E"], el["G"], el["J"],
                el["Iy"], el["Iz"], e, *args)
for retained, constrained, dofs in m["equal"]:
    ops.equalDOF(retained, constrained, *dofs)
for master, slave in m["rigid"]:
    ops.rigidLink("beam", master, slave)
for k, (a, b, stiffness, direction) in enumerate(m["springs"]):
    ops.uniaxialMaterial("Elastic", k + 1, stiffness)
    ops.element("zeroLength", 10000 + k, a, b, "-mat", k + 1, "-dir", direction)
for node, values in m["masses"]:
    ops.mass(node, *values)
ops.constraints("Transformation")
ops.numberer("RCM")
ops.system("BandGeneral")
lam = ops.eigen("-genBandArpack", m["modes"])
print("RESULT" + json.dumps(lam))
"""

URDF = """<robot name="arm3">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.03 0 0.2"/><mass value="4.0"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.02"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.25 0.04 0"/><mass value="3.0"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.06"/></inertial></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l3"><inertial><origin xyz="0.12 0 -0.02"/><mass value="1.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="t" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
  <link name="tool"/>
</robot>"""

SPEC = """
[joints.j1]
stiffness = 4.0e4
[joints.j2]
stiffness = 2.5e4
[joints.j3]
stiffness = 6.0e3
[links.l1]
material = "steel"
section = { shape = "tube", outer_diameter = 0.06, wall = 0.004 }
[links.l2]
material = "aluminium"
section = { shape = "tube", outer_diameter = 0.05, wall = 0.003 }
[links.l3]
material = "aluminium"
section = { shape = "circle", diameter = 0.025 }
[tip]
frame = "tool"
"""

N_MODES = 8


def _global_dir(axis) -> int:
    """OpenSees DOF (1-based rotation 4..6) of a joint axis along a world axis."""
    k = int(np.argmax(np.abs(axis)))
    assert abs(abs(axis[k]) - 1) < 1e-12, "the test pose must align joint axes with the world"
    return k


def _opensees_model(robot, r, *, consistent: bool):
    """The msa structure behind the modal result ``r``, as OpenSees input (module docstring)."""
    s = r.details["structure"]
    rs = r.details["robot_structure"]
    el = s.elements
    lines = r.details["line_elements"]
    link_of = {int(e): link for link, es in lines.items() for e in es}
    elements, nodal = [], np.zeros((s.n_nodes, 6))
    for e, (a, b) in enumerate(el.connectivity):
        ls = robot.spec.links[link_of[e]]
        rho = ls.material.density if r.mass == "beams" else 0.0
        elements.append({"a": int(a), "b": int(b), "E": float(el.E[e]), "G": float(el.G[e]),
                         "A": float(el.A[e]), "J": float(el.J[e]), "Iy": float(el.Iy[e]),
                         "Iz": float(el.Iz[e]), "vecxz": s.rotations[e][2].tolist(),
                         "rhoA": rho * float(el.A[e])})
        if not consistent and rho:  # lumped torsional inertia about the element's axis
            ax = _global_dir(s.rotations[e][0])
            half = 0.5 * rho * float(el.Iy[e] + el.Iz[e]) * float(s.lengths[e])
            nodal[a, 3 + ax] += half
            nodal[b, 3 + ax] += half
    equal, springs = [], []
    for j in s.joints:
        d = _global_dir(j.axis)
        free = [] if not np.isfinite(j.spring[0]) else [4 + d]
        equal.append([j.node_a, j.node_b, [k for k in range(1, 7) if k not in free]])
        if free:
            springs.append([j.node_a, j.node_b, float(j.spring[0]), 4 + d])
    # URDF inertias at their nodes (centres of mass), the payload at the tool node
    state = r.details["state"]
    from stiffkit.modal.bodies import rigid_bodies

    loads = {n: node for n, node in zip([pl for pl in _names(robot)], rs.load_nodes,
                                        strict=True)}
    for jid in range(1, robot.model.njoints):
        R = state.joint_placement(jid).rotation
        for name, Y in rigid_bodies(robot, jid, r.mass):
            I = R @ np.asarray(Y.inertia) @ R.T
            assert np.allclose(I, np.diag(np.diag(I)), atol=1e-15)
            nodal[loads[name]] += np.concatenate([[Y.mass] * 3, np.diag(I)])
    nodal[rs.tip, :3] += r.payload
    masses = [[i, row.tolist()] for i, row in enumerate(nodal) if np.any(row)]
    return {"nodes": s.nodes.tolist(), "fix": [sp.node for sp in s.supports],
            "elements": elements, "equal": equal, "springs": springs,
            "rigid": [list(p) for p in s.rigid_links], "masses": masses,
            "consistent": consistent, "modes": N_MODES}


def _names(robot):
    from stiffkit.modal.msa_model import _mass_points

    return [pl.name for pl in _mass_points(robot)]


def _run(model):
    return np.sqrt(np.array(run_opensees(SCRIPT, model)))


@pytest.mark.parametrize("mass,beam_mass", [("urdf", "consistent"), ("beams", "consistent"),
                                            ("beams", "lumped")])
def test_frequencies_match_opensees(mass, beam_mass):
    """The first eight natural frequencies of stiffkit's msa (and vjm) equal OpenSees' eigen on
    the same frame to 1e-6 relative: URDF inertias with massless beams, and beams with their
    own consistent or lumped mass."""
    robot = stiffkit.load_robot(URDF, stiffkit.StiffnessSpec.from_toml(SPEC))
    q = np.zeros(3)
    kw = dict(mass=mass, beam_mass=beam_mass, payload=0.8)
    if mass == "beams":
        kw["beam_elements"] = 3
    r = modal(robot, q, method="msa", **kw)
    omega = _run(_opensees_model(robot, r, consistent=beam_mass == "consistent"))
    np.testing.assert_allclose(r.angular_frequencies[:N_MODES], omega, rtol=1e-6)
    v = modal(robot, q, method="vjm", **kw)
    np.testing.assert_allclose(v.angular_frequencies[:N_MODES], omega, rtol=1e-6)
