"""Method ``components``: the Component Matrix Formulation ``C = D B A`` (Gonçalves et al.
2016, §2.1.3, eqs. 24–28), against method ``vjm``, the statics of the chain written out here,
Pinocchio's RNEA, and finite differences of Pinocchio's forward kinematics."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest
from spatial_arm import spatial_arm

import stiffkit
from stiffkit.methods.components import component_loads


def _close(a, b, rtol=1e-12):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max())


def _pair(robot, q, rf="LOCAL_WORLD_ALIGNED", frame=None):
    a = stiffkit.cartesian_stiffness(robot, q, method="components", reference_frame=rf,
                                     frame=frame)
    b = stiffkit.cartesian_stiffness(robot, q, method="vjm", reference_frame=rf, frame=frame)
    return a, b


def _random_q(robot, rng):
    lo = np.maximum(robot.model.lowerPositionLimit, -2.0)
    hi = np.minimum(robot.model.upperPositionLimit, 2.0)
    return rng.uniform(lo, hi)


@pytest.mark.parametrize("name", [*stiffkit.bundled_models(), "ur5"])
def test_equals_vjm_on_every_bundled_robot(name, rng):
    """C = D B A equals vjm's J K⁻¹ Jᵀ + Σ X C Xᵀ to round-off (1e-12 of max |C|), in both
    reference frames, at five random poses; where vjm refuses a robot (free joints of the
    6-RSS, joints without a stiffness in the slider crank) components refuses it the same
    way."""
    robot = stiffkit.load_robot(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # closures of the 6-RSS are ignored by both
        try:
            stiffkit.cartesian_stiffness(robot, np.zeros(robot.nq), method="vjm")
        except stiffkit.StiffkitError as exc:
            with pytest.raises(type(exc)):
                stiffkit.cartesian_stiffness(robot, np.zeros(robot.nq), method="components")
            return
    for _ in range(5):
        q = _random_q(robot, rng)
        for rf in ("LOCAL_WORLD_ALIGNED", "LOCAL"):
            a, b = _pair(robot, q, rf)
            _close(a.compliance, b.compliance)
            assert a.rank == b.rank


def test_equals_vjm_on_a_spatial_arm(rng):
    """Offsets, tilted axes, a prismatic joint, bearings (tilt, radial, axial), a polyline
    link with a y axis, rectangular, box and tube sections, Timoshenko shear: 1e-12, both
    reference frames, at the tool and at an intermediate link frame (which sees only part of
    link l2's beam)."""
    robot = spatial_arm()
    for _ in range(8):
        q = _random_q(robot, rng)
        for frame in ("tool", "l3"):
            for rf in ("LOCAL_WORLD_ALIGNED", "LOCAL"):
                a, b = _pair(robot, q, rf, frame)
                _close(a.compliance, b.compliance)


def test_block_structure_and_names():
    """A is 6n×6, B 6n×6n block-diagonal, D 6×6n; the components are, base first, each joint's
    spring, its bearing and its link's segments; a joint spring's B block is c S Sᵀ (rank 1)
    and D = Aᵀ (virtual work)."""
    robot = spatial_arm()
    r = stiffkit.cartesian_stiffness(robot, [0.2, 0.3, 0.05, -0.4], method="components")
    d = r.details
    names = d["components"]
    n = len(names)
    assert names == ("joint j1", "bearing j1", "link l1[0]", "link l1[1]", "joint j2",
                     "bearing j2", "link l2[0]", "joint j3", "bearing j3", "link l3[0]",
                     "joint j4", "link l4[0]")
    assert d["A"].shape == (6 * n, 6) and d["B"].shape == (6 * n, 6 * n)
    assert d["D"].shape == (6, 6 * n)
    mask = np.kron(np.eye(n), np.ones((6, 6))) == 0
    assert not np.any(d["B"][mask])
    np.testing.assert_allclose(d["D"], d["A"].T, rtol=0, atol=1e-15)
    k = robot.joint_stiffness
    for i, name in enumerate(names):
        if name.startswith("joint "):
            j = robot.joint(name[6:])
            blk = d["B"][6 * i:6 * i + 6, 6 * i:6 * i + 6]
            S = np.r_[j.axis, np.zeros(3)] if j.kind == "prismatic" else np.r_[np.zeros(3),
                                                                                j.axis]
            np.testing.assert_allclose(blk, np.outer(S, S) / k[j.idx_v], rtol=1e-15)


def _placements(robot, q, frame):
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    return data, data.oMf[model.getFrameId(frame)]


def test_a_is_the_statics_of_the_chain_beyond_each_component(rng):
    """A_e w is the wrench the end wrench exerts about component e's origin, in its axes,
    written out with numpy: f_E = R_Eᵀ f, m_E = R_Eᵀ (m + (p_tip − p_E) × f) (world-aligned end
    wrench) — the equilibrium of everything beyond the component — and, for the joint
    springs, Pinocchio's RNEA with the wrench as an external force (no gravity, q̇ = q̈ = 0):
    the force data.f[j] the parent transmits to joint j balances it, A_j w = −data.f[j]; and
    as a finite difference of the static equilibrium: the generalized force on a component's
    deflection is the derivative of the end wrench's work, (A w)_e,k = wᵀ ∂x_tip/∂δ_e,k
    (virtual work; central differences, h = 1e-6, of Pinocchio's forward kinematics)."""
    robot = spatial_arm()
    model = robot.model
    for _ in range(4):
        q = _random_q(robot, rng)
        w = rng.normal(size=6)
        r = stiffkit.cartesian_stiffness(robot, q, method="components")
        d = r.details
        tau = (d["A"] @ w).reshape(-1, 6)
        _, oMtip = _placements(robot, q, "tool")
        for i, M in enumerate(d["component_placements"]):
            R, p = M[:3, :3], M[:3, 3]
            f, m = w[:3], w[3:] + np.cross(oMtip.translation - p, w[:3])
            np.testing.assert_allclose(tau[i], np.r_[R.T @ f, R.T @ m], rtol=1e-12,
                                       atol=1e-12 * np.abs(tau).max())
        h = 1e-6
        for i, M in enumerate(d["component_placements"]):
            work = []
            for k in range(6):
                e = np.zeros(6)
                e[k] = h
                work.append(w @ (_tip_after_deflecting(robot, q, M, e)
                                 - _tip_after_deflecting(robot, q, M, -e)) / (2 * h))
            np.testing.assert_allclose(tau[i], work, rtol=0, atol=1e-7 * np.abs(tau).max())
        data = model.createData()
        tip = model.frames[model.getFrameId("tool")]
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        oMi = data.oMi
        pin.forwardKinematics(model, data, q)
        # the world-aligned end wrench about the tool origin, in the tool joint's frame
        iMtool = oMi[tip.parentJoint].actInv(oMtip)
        w_tool = pin.Force(oMtip.rotation.T @ w[:3], oMtip.rotation.T @ w[3:])
        fext[tip.parentJoint] = iMtool.act(w_tool)
        model_ng = pin.Model(model)
        model_ng.gravity = pin.Motion.Zero()
        data_ng = model_ng.createData()
        pin.rnea(model_ng, data_ng, q, np.zeros(model.nv), np.zeros(model.nv), fext)
        for i, name in enumerate(d["components"]):
            if name.startswith("joint "):
                jid = model.getJointId(name[6:])
                np.testing.assert_allclose(tau[i], -np.array(data_ng.f[jid].vector),
                                           rtol=1e-12, atol=1e-12 * np.abs(tau).max())


def _tip_after_deflecting(robot, q, M_e, delta):
    """World-aligned tip displacement when component frame M_e (world) deflects by the twist
    ``delta`` (in its own axes): everything beyond it moves by M_e exp(δ) M_e⁻¹."""
    _, oMtip = _placements(robot, q, "tool")
    M = pin.SE3(M_e[:3, :3], M_e[:3, 3])
    moved = M * pin.exp6(pin.Motion(delta)) * M.inverse() * oMtip
    return np.r_[moved.translation - oMtip.translation,
                 pin.log3(moved.rotation @ oMtip.rotation.T)]


def test_d_is_the_kinematics_of_each_component_deflection(rng):
    """D_e is the first-order tip displacement (world-aligned) when component e alone deflects:
    central finite differences (h = 1e-6) of Pinocchio's forward kinematics with the deflection
    inserted at the component frame, SE3 exponential and rotation log, to 1e-7 of max |D|; and
    D_e of joint j times its axis is the frame Jacobian's column (Pinocchio)."""
    robot = spatial_arm()
    q = _random_q(robot, rng)
    r = stiffkit.cartesian_stiffness(robot, q, method="components")
    d = r.details
    n = len(d["components"])
    h = 1e-6
    fd = np.zeros((6, 6 * n))
    for i, M in enumerate(d["component_placements"]):
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            fd[:, 6 * i + k] = (_tip_after_deflecting(robot, q, M, e)
                                - _tip_after_deflecting(robot, q, M, -e)) / (2 * h)
    np.testing.assert_allclose(d["D"], fd, rtol=0, atol=1e-7 * np.abs(fd).max())
    J = d["jacobian"]
    for i, name in enumerate(d["components"]):
        if name.startswith("joint "):
            j = robot.joint(name[6:])
            S = np.r_[j.axis, np.zeros(3)] if j.kind == "prismatic" else np.r_[np.zeros(3),
                                                                                j.axis]
            np.testing.assert_allclose(d["D"][:, 6 * i:6 * i + 6] @ S, J[:, j.idx_v],
                                       rtol=1e-12, atol=1e-12)


def test_component_loads_sum_to_the_deflection(planar):
    """Gonçalves et al. 2R at θ = (90°, −90°), Fx = 1 N at the tip: joint 1 carries the
    moment 0.3 N·m about its axis (r × F with r = (0.3, 0.3) m), joint 2 none (the force passes
    through it); each link carries the 1 N; the parts add up to the deflection C w."""
    q = np.radians([90.0, -90.0])
    d = stiffkit.deflection(planar, q, [1.0, 0, 0, 0, 0, 0], method="components")
    loads = component_loads(d)
    assert loads.names == ("joint joint1", "link link1[0]", "joint joint2", "link link2[0]")
    np.testing.assert_allclose(loads.displacements.sum(axis=0), d.displacement, rtol=1e-13,
                               atol=1e-18)
    np.testing.assert_allclose(loads.wrenches[0][5], -0.3, rtol=1e-12)
    np.testing.assert_allclose(loads.wrenches[2][3:], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(loads.wrenches[:, :3], axis=1), 1.0, rtol=1e-12)
    assert "joint joint1" in loads.table()


def test_errors(planar, panda):
    """Component loads need a components result and a wrench; a mimic joint on the path
    (the Panda's right finger follows the left) is refused with a message naming it."""
    q = np.radians([90.0, -90.0])
    r = stiffkit.cartesian_stiffness(planar, q, method="vjm")
    with pytest.raises(stiffkit.InputError, match="method 'components'"):
        component_loads(r, [1, 0, 0, 0, 0, 0])
    r = stiffkit.cartesian_stiffness(planar, q, method="components")
    with pytest.raises(stiffkit.InputError, match="wrench"):
        component_loads(r)
    with pytest.raises(stiffkit.NotImplementedMethod, match="panda_finger_joint2"):
        q_mid = 0.5 * (panda.model.lowerPositionLimit + panda.model.upperPositionLimit)
        stiffkit.cartesian_stiffness(panda, q_mid, method="components",
                                     frame="panda_rightfinger")


def test_gravity_and_cli(planar, capsys):
    """Self-weight with components goes through the same load model as vjm (equal
    deflections); the command line prints the wrench each component carries."""
    q = np.radians([90.0, -90.0])
    a = stiffkit.deflection(planar, q, method="components", gravity="lumped")
    b = stiffkit.deflection(planar, q, method="vjm", gravity="lumped")
    np.testing.assert_allclose(a.displacement, b.displacement, rtol=1e-13, atol=1e-18)
    from stiffkit.cli import main

    assert main(["stiffness", "planar_2r", "--q-deg", "90,-90", "--method", "components",
                 "--wrench", "1,0,0,0,0,0"]) == 0
    out = capsys.readouterr().out
    assert "wrench each component carries" in out and "link link1[0]" in out
