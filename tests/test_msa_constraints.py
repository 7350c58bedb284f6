"""Exact constraint elimination of stiffkit.msa along a spanning tree (stiffkit.msa.tree) and
the constraint forces of its clusters (stiffkit.msa.clusters).

References: the dense elimination stiffkit used before (tests/msa_dense_reference.py: one
Gauss–Jordan elimination of each cluster's whole constraint matrix), Pinocchio's generalised
gravity and Jacobian (``δq = −K⁻¹ g(q)``, ``δx = J δq`` for a chain of rigid links with joint
springs), Pinocchio's total mass and centre of mass (the reactions that carry the weight),
method ``vjm``, and NumPy's least squares for the multipliers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from msa_dense_reference import dense_dof_map

import stiffkit
from stiffkit.core.sections import Section
from stiffkit.loads import gravity_loads
from stiffkit.methods.msa import build_structure
from stiffkit.msa import Analysis, FrameElements, Joint, LoadCase, NodalLoad, Structure, Support
from stiffkit.msa import clusters as msa_clusters
from stiffkit.msa.assembly import assemble_full
from stiffkit.msa.constraints import build_dof_map
from stiffkit.msa.loads import load_vector
from stiffkit.spec import BUILTIN_MATERIALS

K_JOINT = 1.0e5  # N·m/rad, every joint spring
AXES = ["0 1 0", "1 0 0", "0 0.6 0.8", "0 0 1", "0.48 0.6 0.64", "1 0 0"]


def tree_urdf(parents: list[int], revolute: set[int], *, seed: int, massless=()) -> str:
    """URDF of massive links ``l0 … l{n-1}`` (link ``i > 0`` hangs from ``parents[i]``)
    welded by fixed joints, but for the links in ``revolute``, which hang on revolute joints
    ``j{i}`` about tilted axes: links about 1 cm apart along x with small lateral offsets,
    frames rolled and pitched, centres of mass off the link origins, so that gravity loads
    every joint and every direction is exercised. Links in ``massless`` have no inertial."""
    rng = np.random.default_rng(seed)
    links = []
    for i in range(len(parents)):
        c = rng.uniform([0.002, -0.002, -0.002], [0.008, 0.002, 0.002])
        m = rng.uniform(0.5, 1.5)
        inertial = (
            f'<inertial><mass value="{m:.6f}"/><origin xyz="{c[0]:.6f} {c[1]:.6f} {c[2]:.6f}"/>'
            '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>'
        )
        links.append(f'<link name="l{i}">{"" if i in massless else inertial}</link>')
    joints = []
    for i in range(1, len(parents)):
        o = rng.uniform([0.008, -0.002, -0.002], [0.012, 0.002, 0.002])
        rpy = rng.uniform(-0.05, 0.05, 3)
        origin = (f'<origin xyz="{o[0]:.6f} {o[1]:.6f} {o[2]:.6f}" '
                  f'rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/>')
        pc = f'<parent link="l{parents[i]}"/><child link="l{i}"/>{origin}'
        if i in revolute:
            joints.append(
                f'<joint name="j{i}" type="revolute">{pc}<axis xyz="{AXES[i % len(AXES)]}"/>'
                '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
            )
        else:
            joints.append(f'<joint name="f{i}" type="fixed">{pc}</joint>')
    return '<robot name="tree">' + "".join(links) + "".join(joints) + "</robot>"


def chain_joints(n_links: int, n_joints: int = 6) -> set[int]:
    """The links of a ``n_links`` chain that hang on revolute joints: ``n_joints`` of them,
    evenly spread."""
    step = max(1, n_links // (n_joints + 1))
    return set(range(step, n_links, step)[:n_joints])


def welded_chain(n_links: int, n_joints: int = 6, massless=()) -> str:
    """A spatial chain of ``n_links`` welded massive links with ``n_joints`` revolute joints
    (:func:`tree_urdf`)."""
    return tree_urdf([max(i - 1, 0) for i in range(n_links)], chain_joints(n_links, n_joints),
                     seed=n_links, massless=massless)


def _chain_robot(n_links: int):
    robot = stiffkit.load_robot(welded_chain(n_links))
    spec = stiffkit.StiffnessSpec(joints={j: stiffkit.JointSpec(j, K_JOINT)
                                          for j in robot.joint_names})
    q = np.random.default_rng(1).uniform(-0.4, 0.4, robot.nq)
    return robot.with_spec(spec), q, f"l{n_links - 1}"


def _pinocchio_gravity_deflection(robot, q, frame):
    """Tip deflection of a chain of rigid bodies on joint springs under its weight:
    ``δq = −K⁻¹ g(q)`` with Pinocchio's generalised gravity, ``δx = J(q) δq``
    (LOCAL_WORLD_ALIGNED), and the joint torques ``τ = −g(q)``."""
    model = robot.model
    data = model.createData()
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = pin.getFrameJacobian(model, data, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED)
    dq = -g / K_JOINT
    return J @ dq, -g, dq


def _loaded_structure(robot, q, frame):
    """The msa structure ``deflection(..., gravity="lumped", method="msa")`` solves."""
    state = stiffkit.cartesian_stiffness(robot, q, frame=frame).details["_state"]
    points, lines = gravity_loads(robot, "lumped", np.array(robot.model.gravity.linear))
    return build_structure(robot, state, frame, points, lines), points


def test_welded_chain_equals_the_dense_elimination_vjm_and_pinocchio():
    """A 50-link welded chain with 6 sprung joints under its own weight: the whole robot is one
    cluster of rigid offsets and rigid joint directions. The tree elimination gives the same
    masters and the same T as the dense elimination of the whole cluster; the msa deflection
    equals vjm and Pinocchio's ``J K⁻¹ (−g(q))``; its joint torques equal ``−g(q)``."""
    robot, q, frame = _chain_robot(50)
    rs, _ = _loaded_structure(robot, q, frame)
    s = rs.structure
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    assert len(dm.clusters) == 1 and dm.clusters[0].nodes.size == s.n_nodes
    T_ref, master_ref, _ = dense_dof_map(s)
    np.testing.assert_array_equal(dm.master, master_ref)
    np.testing.assert_allclose(dm.T.toarray(), T_ref, rtol=0, atol=1e-13 * np.abs(T_ref).max())

    dx, tau, dq = _pinocchio_gravity_deflection(robot, q, frame)
    assert np.abs(dx[:3]).max() > 1e-5  # gravity really loads the joints [m]
    msa = stiffkit.deflection(robot, q, frame=frame, gravity="lumped", method="msa")
    vjm = stiffkit.deflection(robot, q, frame=frame, gravity="lumped", method="vjm")
    for d in (msa, vjm):
        np.testing.assert_allclose(d.displacement, dx, rtol=1e-10, atol=1e-12 * np.abs(dx).max())
    np.testing.assert_allclose(msa.joint_torque, tau, rtol=1e-10, atol=1e-10 * np.abs(tau).max())
    np.testing.assert_allclose(msa.joint_deflection, dq, rtol=1e-10,
                               atol=1e-10 * np.abs(dq).max())


@pytest.mark.parametrize("path", ["tree", "dense"])
def test_welded_chain_reactions_carry_the_weight(monkeypatch, path):
    """The ground reaction of the welded chain (a multiplier of the cluster's support rows)
    balances the weight: force ``−m g``, moment ``−c × m g`` about the ground node with
    Pinocchio's total mass ``m`` and centre of mass ``c``; the rigid joint directions carry
    what passes through them. Both multiplier solves: the sparse tree solve and least squares."""
    monkeypatch.setattr(msa_clusters, "DENSE_DOFS", 10**9 if path == "dense" else -1)
    robot, q, frame = _chain_robot(50)
    rs, points = _loaded_structure(robot, q, frame)
    res = Analysis(rs.structure).solve(LoadCase(tuple(
        NodalLoad(n, p.wrench) for n, p in zip(rs.load_nodes, points, strict=True))))
    model, data = robot.model, robot.model.createData()
    mass = pin.computeTotalMass(model)
    com = pin.centerOfMass(model, data, q)
    weight = mass * np.array(model.gravity.linear)
    ground = res.reactions[0]
    np.testing.assert_allclose(ground[:3], -weight, rtol=1e-12, atol=1e-12 * mass * 9.81)
    np.testing.assert_allclose(ground[3:], -np.cross(com, weight), rtol=1e-10,
                               atol=1e-12 * mass * 9.81)
    np.testing.assert_allclose(res.reactions[1:], 0.0, atol=0)


def test_two_thousand_link_chain():
    """2,000 welded links (one cluster of about 1,700 nodes; the dense elimination needed hours
    here): msa still equals Pinocchio's ``J K⁻¹ (−g(q))`` and its torques ``−g(q)``."""
    robot, q, frame = _chain_robot(2000)
    dx, tau, _ = _pinocchio_gravity_deflection(robot, q, frame)
    msa = stiffkit.deflection(robot, q, frame=frame, gravity="lumped", method="msa")
    np.testing.assert_allclose(msa.displacement, dx, rtol=1e-9, atol=1e-11 * np.abs(dx).max())
    np.testing.assert_allclose(msa.joint_torque, tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())


def _rigid_ring(n: int, n_joints: int | None = None, *, redundant: bool = False):
    """A closed ring of ``n`` rigid bodies (no beams): body ``i`` is a node with rigid offsets
    to the two joint nodes on its sides; consecutive bodies meet in revolute joints with
    springs about axes that turn around the ring (``n_joints`` of them, spread evenly; welds
    elsewhere); body 0 is clamped. The joint back to body 0 closes the loop (rows the spanning
    tree leaves over); ``redundant`` adds a second copy of one rigid offset."""
    rng = np.random.default_rng(n)
    angle = 2 * np.pi * np.arange(n) / n
    centre = np.column_stack([np.cos(angle), np.sin(angle), 0.1 * np.sin(3 * angle)])
    mid = 0.5 * (centre + np.roll(centre, -1, axis=0))  # joint i between body i and i + 1
    nodes = [*centre, *mid, *mid]  # bodies, joint side a (body i), joint side b (body i + 1)
    a_side, b_side = n + np.arange(n), 2 * n + np.arange(n)
    links = [(i, int(a_side[i])) for i in range(n)] + [((i + 1) % n, int(b_side[i]))
                                                       for i in range(n)]
    if redundant:
        links.append(links[3])
    sprung = set(np.linspace(0, n - 1, n_joints or n).round().astype(int).tolist())
    joints = []
    for i in range(n):
        if i in sprung:
            axis = np.array([0.0, 0.0, 1.0]) + 0.3 * rng.standard_normal(3)
            joints.append(Joint(int(a_side[i]), int(b_side[i]), "revolute", axis=axis,
                                spring=rng.uniform(0.5, 2.0) * 1e4))
        else:
            joints.append(Joint(int(a_side[i]), int(b_side[i]), "weld"))
    s = Structure(np.array(nodes), FrameElements.empty(), joints=joints,
                  supports=[Support(0)], rigid_links=links)
    f = rng.standard_normal((n, 6)) * [10, 10, 10, 1, 1, 1]
    return s, LoadCase(tuple(NodalLoad(i, f[i]) for i in range(1, n)))


@pytest.mark.parametrize("redundant", [False, True])
def test_closed_ring_equals_the_dense_elimination(monkeypatch, redundant):
    """A closed ring of rigid bodies on sprung revolute joints (a loop inside one cluster, and
    with a redundant rigid offset): T spans the same motions as the dense elimination's (and
    satisfies every constraint row), the displacements equal those of a dense solve of
    ``Tᵀ K T`` with the reference T, and the multipliers (joint wrenches in rigid directions,
    reactions) equal NumPy's least-squares (minimum-norm) solution on the dense rows."""
    monkeypatch.setattr(msa_clusters, "DENSE_DOFS", -1)  # the sparse tree solve, always
    s, case = _rigid_ring(12, redundant=redundant)
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    T_ref, _, [(dofs, rows, labels)] = dense_dof_map(s)
    T = dm.T.toarray()
    assert T.shape == T_ref.shape
    (cl,) = dm.clusters
    assert cl.labels == labels
    assert cl._solve.n_rows > cl._solve.n_tree  # rows left over by the loop
    np.testing.assert_allclose(rows @ T[dofs], 0.0, atol=1e-13)
    x, *_ = np.linalg.lstsq(T_ref, T, rcond=None)  # same column space
    np.testing.assert_allclose(T_ref @ x, T, rtol=0, atol=1e-12)

    res = Analysis(s).solve(case)
    K = assemble_full(s).toarray()
    f = load_vector(s, case)[0]
    u_ref = T_ref @ np.linalg.solve(T_ref.T @ K @ T_ref, T_ref.T @ f)
    np.testing.assert_allclose(res.displacements.reshape(-1), u_ref, rtol=1e-9,
                               atol=1e-10 * np.abs(u_ref).max())
    r = K @ res.displacements.reshape(-1) - f
    lam_ref, *_ = np.linalg.lstsq(rows.T, r[dofs], rcond=None)
    lam = cl.multipliers(r[dofs])
    np.testing.assert_allclose(lam, lam_ref, rtol=1e-8, atol=1e-9 * np.abs(lam_ref).max())
    np.testing.assert_allclose(rows.T @ lam, r[dofs], atol=1e-9 * np.abs(r).max())


def test_long_ring():
    """A ring of 2,000 rigid bodies, welded but for 8 sprung joints (one loop through the whole
    cluster of 6,000 nodes, whose closure rows are left over): every constraint row holds and
    the clamp's reaction balances the applied loads (force, and moment about the origin)."""
    s, case = _rigid_ring(2000, 8)
    res = Analysis(s).solve(case)
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    (cl,) = dm.clusters
    u = res.displacements.reshape(-1)
    np.testing.assert_allclose(cl.rows @ u[cl.dofs], 0.0, atol=1e-12 * np.abs(u).max())
    force = sum(ld.wrench[:3] for ld in case.nodal)
    moment = sum(ld.wrench[3:] + np.cross(s.nodes[ld.node], ld.wrench[:3]) for ld in case.nodal)
    p0 = s.nodes[0]
    ground = res.reactions[0]
    np.testing.assert_allclose(ground[:3], -force, rtol=1e-9, atol=1e-9 * np.abs(force).max())
    np.testing.assert_allclose(ground[3:] + np.cross(p0, ground[:3]), -moment, rtol=1e-8,
                               atol=1e-9 * np.abs(moment).max())


WRENCH = [3.0, -2.0, -5.0, 0.1, 0.2, -0.3]  # N, N·m at the tip frame (LOCAL_WORLD_ALIGNED)


def _close(a, b, rtol):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max())


def test_500_link_welded_chain_equals_joints_and_vjm():
    """Issue 14: 500 welded massive links on 6 sprung joints (one cluster of ~440 nodes; the
    dense elimination took minutes, lumped gravity raised SingularStructure). With rigid links
    method ``joints`` (Pinocchio's Jacobian and generalised gravity) is exact: msa equals it,
    and vjm, to round-off — compliance, and the deflection under the weight plus a tip wrench
    (displacement, joint torques, joint deflections)."""
    robot, q, frame = _chain_robot(500)
    ref = stiffkit.cartesian_stiffness(robot, q, frame=frame, method="joints").compliance
    for method in ("msa", "vjm"):
        c = stiffkit.cartesian_stiffness(robot, q, frame=frame, method=method).compliance
        _close(c, ref, 1e-10)
    a = stiffkit.deflection(robot, q, WRENCH, frame=frame, gravity="lumped", method="joints")
    for method in ("msa", "vjm"):
        b = stiffkit.deflection(robot, q, WRENCH, frame=frame, gravity="lumped", method=method)
        _close(b.displacement, a.displacement, 1e-10)
        _close(b.joint_torque, a.joint_torque, 1e-10)
        _close(b.joint_deflection, a.joint_deflection, 1e-10)


def _beam_chain(n_links: int):
    """The welded chain of :func:`welded_chain` with a straight steel tube (Ø 30 mm, 3 mm wall)
    on every other body between its sprung joints (the body's first link carries the beam from
    its joint to the next joint; the body's links are massless, so that in ``distributed`` mode
    the beam's ρAg replaces all of the body's weight)."""
    sprung = sorted(chain_joints(n_links))
    starts = sprung[::2]
    ends = [*sprung[1::2], n_links - 1][: len(starts)]
    massless = {i for s, e in zip(starts, ends, strict=True) for i in range(s, e)}
    robot = stiffkit.load_robot(welded_chain(n_links, massless=massless))
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(model.nq))
    sec = Section("tube", {"outer_diameter": 0.03, "wall": 0.003})
    links = {}
    for s, e in zip(starts, ends, strict=True):
        a, b = (data.oMf[model.getFrameId(f"l{i}")] for i in (s, e))
        pts = np.array([[0.0, 0.0, 0.0], (a.inverse() * b).translation])
        links[f"l{s}"] = stiffkit.LinkSpec(f"l{s}", BUILTIN_MATERIALS["steel"], sec,
                                           points=pts)
    spec = stiffkit.StiffnessSpec(joints={j: stiffkit.JointSpec(j, K_JOINT)
                                          for j in robot.joint_names}, links=links)
    q = np.random.default_rng(2).uniform(-0.4, 0.4, robot.nq)
    return robot.with_spec(spec), q, f"l{n_links - 1}"


@pytest.mark.parametrize("gravity", [None, "lumped", "distributed"])
def test_long_chain_with_beams_equals_vjm(gravity):
    """300 welded links, 6 sprung joints, beams on three of the bodies between them (rigid
    welded links on either side, one cluster each): msa equals vjm's exact piecewise
    cantilevers (DESIGN.md: serial chain, same assumptions) — compliance, and the deflection
    with every beam meshed into four elements too, and the deflection
    under a tip wrench and self-weight (displacement, joint torques, joint deflections)."""
    robot, q, frame = _beam_chain(300)
    if gravity is None:
        a = stiffkit.cartesian_stiffness(robot, q, frame=frame, method="vjm").compliance
        for mesh in (None, 4):  # meshed: cubic elements are exact for end loads
            b = stiffkit.cartesian_stiffness(robot, q, frame=frame, method="msa",
                                             mesh=mesh).compliance
            _close(b, a, 1e-9)
    a = stiffkit.deflection(robot, q, WRENCH, frame=frame, gravity=gravity, method="vjm")
    b = stiffkit.deflection(robot, q, WRENCH, frame=frame, gravity=gravity, method="msa")
    _close(b.displacement, a.displacement, 1e-9)
    _close(b.joint_torque, a.joint_torque, 1e-9)
    _close(b.joint_deflection, a.joint_deflection, 1e-9)


def _branched(trunk: int, branch: int, n_branches: int = 3):
    """A tree: a welded trunk of ``trunk`` links with two sprung joints, then ``n_branches``
    welded branches of ``branch`` links from the trunk's last link, two sprung joints on
    each (:func:`tree_urdf`). Returns the robot, a posture and every branch's last link."""
    parents = [0, *range(trunk - 1)]
    revolute = {trunk // 3, 2 * trunk // 3}
    tips = []
    for _ in range(n_branches):
        first = len(parents)
        parents += [trunk - 1] + list(range(first, first + branch - 1))
        revolute |= {first + 1, first + branch // 2}
        tips.append(f"l{first + branch - 1}")
    robot = stiffkit.load_robot(tree_urdf(parents, revolute, seed=len(parents)))
    spec = stiffkit.StiffnessSpec(joints={j: stiffkit.JointSpec(j, K_JOINT)
                                          for j in robot.joint_names})
    q = np.random.default_rng(3).uniform(-0.4, 0.4, robot.nq)
    return robot.with_spec(spec), q, tips


def test_branched_tree_equals_the_dense_elimination_and_pinocchio():
    """A branched tree of welded links (trunk and three branches, eight sprung joints): the
    tree elimination's masters and T equal the dense elimination's; at the end of each branch
    msa equals Pinocchio's ``J K⁻¹ (−g(q))`` (every branch's weight loads the trunk's joints)
    and its joint torques ``−g(q)``."""
    robot, q, tips = _branched(8, 6)
    rs, _ = _loaded_structure(robot, q, tips[0])
    s = rs.structure
    dm = build_dof_map(s.n_nodes, s.joints, s.support_mask, s.rigid_links, s.nodes)
    T_ref, master_ref, _ = dense_dof_map(s)
    np.testing.assert_array_equal(dm.master, master_ref)
    np.testing.assert_allclose(dm.T.toarray(), T_ref, rtol=0, atol=1e-13 * np.abs(T_ref).max())
    for frame in tips:
        dx, tau, dq = _pinocchio_gravity_deflection(robot, q, frame)
        assert np.abs(dx[:3]).max() > 1e-6  # gravity really loads the joints [m]
        d = stiffkit.deflection(robot, q, frame=frame, gravity="lumped", method="msa")
        _close(d.displacement, dx, 1e-10)
        _close(d.joint_torque, tau, 1e-10)
        _close(d.joint_deflection, dq, 1e-10)


def test_long_branched_tree_equals_joints():
    """Three branches of 150 welded links on a 60-link trunk: msa equals method ``joints``
    (exact with rigid links) at every branch's end — compliance and the deflection under the
    weight plus a tip wrench."""
    robot, q, tips = _branched(60, 150)
    for frame in tips:
        a = stiffkit.cartesian_stiffness(robot, q, frame=frame, method="joints").compliance
        b = stiffkit.cartesian_stiffness(robot, q, frame=frame, method="msa").compliance
        _close(b, a, 1e-10)
    a = stiffkit.deflection(robot, q, WRENCH, frame=tips[1], gravity="lumped", method="joints")
    b = stiffkit.deflection(robot, q, WRENCH, frame=tips[1], gravity="lumped", method="msa")
    _close(b.displacement, a.displacement, 1e-10)
    _close(b.joint_torque, a.joint_torque, 1e-10)
