"""Loaded mode: the extended (virtual-joint) model and the nonlinear dead-load equilibrium."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import brentq

import stiffkit
from stiffkit.errors import NotImplementedMethod
from stiffkit.methods.loaded import (
    LoadedInstability,
    geometric_stiffness,
    loaded_equilibrium,
)
from stiffkit.virtual_model import build_virtual_model

PANDA_SPEC = """
[joints.panda_joint1]
stiffness = 3.0e4
[joints.panda_joint2]
stiffness = 2.5e4
tilt = 4.0e6
radial = 2.0e8
axial = 3.0e8
[joints.panda_joint3]
stiffness = inf
[joints.panda_joint4]
stiffness = 1.5e4
tilt = 2.0e6
[joints.panda_joint5]
stiffness = 8.0e3
[joints.panda_joint6]
stiffness = 6.0e3
radial = 1.0e8
axial = 1.5e8
[joints.panda_joint7]
stiffness = 4.0e3
[joints.panda_finger_joint1]
stiffness = 2.0e5
[links.panda_link2]
material = "aluminium"
section = { shape = "tube", outer_diameter = 0.11, wall = 0.004 }
[links.panda_link4]
material = "aluminium"
section = { shape = "tube", outer_diameter = 0.09, wall = 0.004 }
[links.panda_link6]
material = "aluminium"
section = { shape = "tube", outer_diameter = 0.08, wall = 0.004 }
points = [[0, 0, 0], [0.088, 0, 0]]
[tip]
frame = "panda_hand_tcp"
"""
Q_PANDA = np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.5, 0.3, 0.02])
Q_UR5 = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])

ARM_URDF = """<robot name="arm1">
  <link name="base"/>
  <link name="arm"/>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="{L} 0 0"/>
  </joint>
</robot>"""


@pytest.fixture(scope="module")
def panda_bent():
    """Panda (nv = 8, a mimic finger) with bearings on joints 2, 4, 6, beams on links 2, 4, 6
    and a rigid joint 3."""
    return stiffkit.load_robot("panda", spec=stiffkit.StiffnessSpec.from_toml(PANDA_SPEC))


def _arm(L: float, k: float, joint_type: str = "revolute"):
    spec = stiffkit.StiffnessSpec(joints={"joint1": stiffkit.JointSpec("joint1", k)}, tip="tip")
    xml = ARM_URDF.format(L=L).replace('type="revolute"', f'type="{joint_type}"')
    return stiffkit.load_robot(xml, spec=spec)


def _planar_links_only(planar):
    joints = {n: dataclasses.replace(j, stiffness=np.inf) for n, j in planar.spec.joints.items()}
    return planar.with_spec(dataclasses.replace(planar.spec, joints=joints))


def _relclose(actual, expected, rtol):
    np.testing.assert_allclose(actual, expected, rtol=rtol,
                               atol=rtol * float(np.abs(expected).max()))


# ------------------------------------------------------------------ the extended model
@pytest.mark.parametrize("case", ["planar_links", "planar", "ur5", "panda"])
@pytest.mark.parametrize("rf", ["LOCAL_WORLD_ALIGNED", "LOCAL"])
def test_extended_model_reproduces_linear_vjm(case, rf, planar, ur5, panda_bent):
    """At u = 0 and zero load, ``J_z K_z⁻¹ J_zᵀ`` of the extended model equals the linear
    ``vjm`` compliance ``J K_θ⁻¹ Jᵀ + Σ X_e C_e X_eᵀ`` (reference: the adjoint-sum
    implementation of :mod:`stiffkit.methods.vjm`), to round-off."""
    robot, q = {
        "planar_links": (_planar_links_only(planar), np.radians([90.0, -90.0])),
        "planar": (planar, np.radians([30.0, 60.0])),
        "ur5": (ur5, Q_UR5),
        "panda": (panda_bent, Q_PANDA),
    }[case]
    vm = build_virtual_model(robot)
    z0 = vm.configuration(q)
    J = vm.frame_jacobian(z0, rf)
    C = J @ np.linalg.solve(vm.stiffness, J.T)
    C_vjm = stiffkit.cartesian_stiffness(robot, q, method="vjm", reference_frame=rf).compliance
    _relclose(C, C_vjm, 1e-10)


def test_extended_model_reproduces_vjm_at_every_frame(ur5, panda_bent):
    """Every frame of the UR5 and of the panda as the result frame (frames at joint origins,
    on beam polylines, past the tip): ``J_z K_z⁻¹ J_zᵀ`` equals linear ``vjm`` (reference).
    Frames fixed to the base are refused (issue 14 item 4: never a silent zero)."""
    for robot, q in ((ur5, Q_UR5), (panda_bent, Q_PANDA)):
        for f in robot.model.frames[1:]:
            if f.parentJoint == 0:
                with pytest.raises(stiffkit.FrameNotMoved, match=f.name):
                    stiffkit.cartesian_stiffness(robot, q, frame=f.name, method="vjm")
                continue
            vm = build_virtual_model(robot, f.name)
            J = vm.frame_jacobian(vm.configuration(q))
            C_vjm = stiffkit.cartesian_stiffness(robot, q, frame=f.name, method="vjm").compliance
            _relclose(J @ np.linalg.solve(vm.stiffness, J.T), C_vjm, 1e-10)


def test_extended_model_carries_frames_inertias_and_mimic(panda_bent):
    """At u = 0 every frame sits where it is in the robot's model and the generalized gravity
    (which needs every inertia in its place) matches (reference: Pinocchio on the robot's own
    model); the mimic finger follows its leader."""
    vm = build_virtual_model(panda_bent)
    robot_model = panda_bent.model
    assert [f.name for f in vm.model.frames] == [f.name for f in robot_model.frames]
    # neither the mimic finger nor the rigid joint 3 is an unknown
    assert vm.model.nv != 6 and vm.n_unknowns == vm.model.nv - 2
    z0 = vm.configuration(Q_PANDA)
    data, rdata = vm.model.createData(), robot_model.createData()
    pin.framesForwardKinematics(vm.model, data, z0)
    pin.framesForwardKinematics(robot_model, rdata, Q_PANDA)
    for k in range(robot_model.nframes):
        np.testing.assert_allclose(data.oMf[k].homogeneous, rdata.oMf[k].homogeneous,
                                   atol=1e-14)
    g = vm.robot_tangent.T @ pin.computeGeneralizedGravity(vm.model, data, z0)
    g_ref = pin.computeGeneralizedGravity(robot_model, rdata, Q_PANDA)
    np.testing.assert_allclose(g, g_ref, rtol=1e-12, atol=1e-12)
    (qm, qp, s, o), = vm.mimic
    z = vm.integrate(z0, np.full(vm.n_unknowns, 1e-3))
    assert z[qm] == pytest.approx(s * z[qp] + o, abs=1e-15)


def test_geometric_stiffness_matches_finite_differences(panda_bent, rng):
    """``K_F[i, k] = Σ_r w_r ∂J_z[r, i]/∂y_k`` from Pinocchio's kinematic Hessian (reshaped
    from its column-major layout) against central finite differences of ``J_zᵀ w`` computed with
    ``pin.computeFrameJacobian`` (reference), on a 37-coordinate model away from u = 0."""
    vm = build_virtual_model(panda_bent)
    y = rng.normal(scale=1e-3, size=vm.n_unknowns)
    z = vm.integrate(vm.configuration(Q_PANDA), y)
    w = np.array([300.0, -200.0, -600.0, 20.0, -30.0, 10.0])
    KF = geometric_stiffness(vm, z, w)
    h = 1e-6
    FD = np.zeros_like(KF)
    for k in range(vm.n_unknowns):
        e = np.zeros(vm.n_unknowns)
        e[k] = h
        zp = vm.integrate(vm.configuration(Q_PANDA), y + e)
        zm = vm.integrate(vm.configuration(Q_PANDA), y - e)
        FD[:, k] = (vm.frame_jacobian(zp).T @ w - vm.frame_jacobian(zm).T @ w) / (2 * h)
    _relclose(KF, FD, 1e-6)
    assert np.abs(KF - KF.T).max() > 1e-3 * np.abs(KF).max()  # a world moment: not symmetric
    w[3:] = 0.0
    KF = geometric_stiffness(vm, z, w)
    np.testing.assert_allclose(KF, KF.T, atol=1e-12 * np.abs(KF).max())  # pure force: Hessian


# ------------------------------------------------------------------ the equilibrium
def test_tangent_compliance_matches_finite_differences_of_equilibrium(panda_bent):
    """``C_t = J K_t⁻¹ Jᵀ`` against central finite differences of the nonlinear equilibrium with
    respect to the wrench (reference: the equilibrium solved again at ``w ± h e_i``; translation
    ``(p₊ - p₋)/2h``, rotation ``log3(R₊ R₋ᵀ)/2h``), on the panda (nv = 8, 35 unknowns) under a
    load whose geometric term changes the compliance by ~3 %."""
    w = np.array([300.0, -200.0, -600.0, 20.0, -30.0, 10.0])
    res = loaded_equilibrium(panda_bent, Q_PANDA, w)
    C_lin = stiffkit.cartesian_stiffness(panda_bent, Q_PANDA, method="vjm").compliance
    assert np.linalg.norm(res.compliance - C_lin) > 1e-2 * np.linalg.norm(C_lin)
    vm = res.virtual_model
    s = 1.0 / np.sqrt(np.diag(vm.stiffness))
    assert np.linalg.norm((res.tangent_stiffness - vm.stiffness) * np.outer(s, s)) > 1e-2
    FD = np.zeros((6, 6))
    for i in range(6):
        h = 1e-4 * (700.0 if i < 3 else 70.0)
        e = np.zeros(6)
        e[i] = h
        Mp, Mm = (loaded_equilibrium(panda_bent, Q_PANDA, w + sgn * e).placement
                  for sgn in (1.0, -1.0))
        FD[:3, i] = (Mp[:3, 3] - Mm[:3, 3]) / (2 * h)
        FD[3:, i] = pin.log3(Mp[:3, :3] @ Mm[:3, :3].T) / (2 * h)
    for rows in (slice(0, 3), slice(3, 6)):
        for cols in (slice(0, 3), slice(3, 6)):
            block, ref = res.compliance[rows, cols], FD[rows, cols]
            assert np.linalg.norm(block - ref) <= 1e-6 * np.linalg.norm(ref)


def test_local_reference_frame_is_the_rotated_world_result(ur5):
    """``LOCAL``: the wrench is given in the frame's initial axes, the displacement is rotated
    into them and the tangent compliance into the deflected frame's axes (reference: the
    world-aligned result rotated by hand)."""
    w_local = np.array([50.0, -300.0, 120.0, 5.0, 0.0, -8.0])
    loc = loaded_equilibrium(ur5, Q_UR5, w_local, reference_frame="LOCAL")
    R0, R = loc.placement0[:3, :3], loc.placement[:3, :3]
    X0, X = np.kron(np.eye(2), R0), np.kron(np.eye(2), R)
    world = loaded_equilibrium(ur5, Q_UR5, X0 @ w_local)
    _relclose(loc.displacement, X0.T @ world.displacement, 1e-12)
    _relclose(loc.compliance, X.T @ world.compliance @ X, 1e-10)


def test_unloaded_limit_is_linear_vjm(ur5):
    """As ``w → 0`` the tangent compliance is the linear ``vjm`` compliance (reference:
    ``stiffkit.cartesian_stiffness(method="vjm")``), and the displacement under a tiny load is
    ``C w`` (reference: ``stiffkit.deflection(method="vjm")``)."""
    C_vjm = stiffkit.cartesian_stiffness(ur5, Q_UR5, method="vjm").compliance
    res0 = loaded_equilibrium(ur5, Q_UR5, np.zeros(6))
    _relclose(res0.compliance, C_vjm, 1e-10)
    np.testing.assert_allclose(res0.displacement, 0.0, atol=1e-15)
    w = np.array([1e-3, -2e-3, 3e-3, 1e-4, 0.0, -1e-4])
    res = loaded_equilibrium(ur5, Q_UR5, w)
    _relclose(res.displacement, stiffkit.deflection(ur5, Q_UR5, w, method="vjm").displacement,
              1e-6)
    _relclose(res.compliance, C_vjm, 1e-6)


@pytest.mark.parametrize("joint_type", ["revolute", "continuous"])
@pytest.mark.parametrize("k, Fy, th0_deg", [(100.0, -150.0, 30.0), (30.0, -100.0, 85.0)])
def test_one_dof_arm_under_dead_vertical_load_closed_form(k, Fy, th0_deg, joint_type):
    """A rigid 1-DoF arm (length L, joint spring k) under a dead vertical tip load F_y:
    ``k δθ = F_y L cos(θ0 + δθ)`` (reference: scipy ``brentq``), tangent stiffness about the
    joint ``k + F_y L sin θ*``, translated to the tip ``C_t = j jᵀ / (k + F_y L sin θ*)`` with
    ``j = [-L sin θ*, L cos θ*, 0, 0, 0, 1]``. The second case (an almost upright arm with
    k < |F_y| L that falls over by 94°) needs load stepping; a continuous joint has nq = 2."""
    L, th0 = 0.5, np.radians(th0_deg)
    res = loaded_equilibrium(_arm(L, k, joint_type), [th0], [0.0, Fy, 0.0, 0.0, 0.0, 0.0])
    dth = brentq(lambda d: k * d - Fy * L * np.cos(th0 + d), -np.pi, 0.0, xtol=1e-15)
    th = th0 + dth
    assert abs(dth) > 0.3  # far from linear
    assert (res.load_steps == 1) == (th0_deg < 80)
    np.testing.assert_allclose(res.joint_deflection, [dth], rtol=1e-10)
    kt = k + Fy * L * np.sin(th)
    np.testing.assert_allclose(res.tangent_stiffness, [[kt]], rtol=1e-10)
    j = np.array([-L * np.sin(th), L * np.cos(th), 0.0, 0.0, 0.0, 1.0])
    _relclose(res.compliance, np.outer(j, j) / kt, 1e-10)
    expected = [L * (np.cos(th) - np.cos(th0)), L * (np.sin(th) - np.sin(th0)), 0, 0, 0, dth]
    np.testing.assert_allclose(res.displacement, expected, rtol=1e-10, atol=1e-14)


def test_inverted_pendulum_buckles_when_k_below_FL():
    """An arm pointing up under a dead downward tip load F loses stability when k < F L
    (reference: the tangent ``k - λ F L`` of the vertical equilibrium vanishes at
    ``λ = k / (F L)``); with k > F L it stands, with tangent stiffness ``k - F L``."""
    L, F = 0.5, 100.0
    w = [0.0, -F, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(LoadedInstability, match="buckling") as info:
        loaded_equilibrium(_arm(L, 30.0), [np.pi / 2], w)
    assert info.value.load_factor == pytest.approx(30.0 / (F * L), rel=1e-3)
    assert info.value.last_stable < info.value.load_factor
    res = loaded_equilibrium(_arm(L, 80.0), [np.pi / 2], w)
    np.testing.assert_allclose(res.tangent_stiffness, [[80.0 - F * L]], rtol=1e-12)
    assert abs(res.joint_deflection[0]) < 1e-12 and res.min_eigenvalue > 0.0


def test_equilibrium_residual_and_stationary_energy(panda_bent, rng):
    """At the equilibrium under a dead force the residual is below tolerance, recomputed with
    ``pin.computeFrameJacobian`` (reference), and the total potential
    ``Π(y) = ½ yᵀ K_z y - f·(p(y) - p0)``, evaluated from frame positions only, is stationary
    (reference: its central difference along random directions)."""
    f = np.array([150.0, 250.0, -500.0])
    res = loaded_equilibrium(panda_bent, Q_PANDA, np.concatenate([f, np.zeros(3)]), tol=1e-12)
    assert res.residual_norm <= 1e-12
    vm = res.virtual_model
    K = np.asarray(vm.stiffness)
    z0 = vm.configuration(Q_PANDA)
    y = np.concatenate([res.joint_deflection[vm.joint_unknowns], res.virtual_deflection])
    np.testing.assert_allclose(vm.integrate(z0, y), res.z, atol=1e-15)
    r = K @ y - vm.frame_jacobian(res.z)[:3].T @ f
    assert np.linalg.norm(r) <= 1e-10 * np.linalg.norm(K @ y)
    data = vm.model.createData()

    def potential(yy):
        pin.framesForwardKinematics(vm.model, data, vm.integrate(z0, yy))
        p = data.oMf[vm.frame_id].translation - res.placement0[:3, 3]
        return 0.5 * yy @ K @ yy - f @ p

    s = 1.0 / np.sqrt(np.diag(K))
    for _ in range(3):
        d = s * rng.normal(size=y.size)
        h = 1e-3
        slope = (potential(y + h * d) - potential(y - h * d)) / (2 * h)
        assert abs(slope) <= 1e-6 * abs(d @ K @ y)


def test_no_convergence_names_the_residual(planar, monkeypatch):
    """When Newton never converges (patched to give up at once) the error is a StiffkitError
    whose message and attribute give the residual reached, here that of the linear predictor
    at the smallest load step (reference: it must exceed the tolerance, 1e-12)."""
    from stiffkit.methods import loaded

    monkeypatch.setattr(loaded._Solver, "newton",
                        lambda self, y, lam: (self.evaluate(y, lam), False))
    with pytest.raises(loaded.LoadedNotConverged, match="residual reached") as info:
        loaded_equilibrium(planar, [0.0, 0.5], [10.0, 0, 0, 0, 0, 0])
    assert isinstance(info.value, stiffkit.errors.StiffkitError)
    assert info.value.residual_norm > 1e-12
    assert f"{info.value.residual_norm:.3g}" in str(info.value)


def test_loaded_mode_input_errors(planar):
    """Distributed gravity is linear-mode only (NotImplementedMethod); other gravity values are
    refused; bad frames are named."""
    with pytest.raises(NotImplementedMethod, match="distributed self-weight is linear-mode"):
        loaded_equilibrium(planar, [0.0, 0.5], [1.0, 0, 0, 0, 0, 0], gravity="distributed")
    with pytest.raises(stiffkit.InputError, match="gravity must be None or 'lumped'"):
        loaded_equilibrium(planar, [0.0, 0.5], [1.0, 0, 0, 0, 0, 0], gravity=[0, 0, -9.81])
    with pytest.raises(stiffkit.errors.FrameNotFound, match="tool0"):
        loaded_equilibrium(planar, [0.0, 0.5], [1.0, 0, 0, 0, 0, 0], frame="tool0")
    res = loaded_equilibrium(planar, [0.0, 0.5], [1.0, 0, 0, 0, 0, 0])
    assert res.to_deflection().result.compliance.shape == (6, 6)
    with pytest.raises(ValueError):
        res.displacement[0] = 1.0


def test_public_api_and_cli_loaded_mode(capsys):
    """stiffkit.deflection(..., loaded=True): a tiny dead load gives the linear vjm deflection
    (first order), a large one differs; the CLI's JSON carries the equilibrium."""
    import json

    from stiffkit.cli import main

    robot = stiffkit.load_robot("planar_2r")
    q = np.radians([90.0, -90.0])
    w = np.array([1e-3, 0, 0, 0, 0, 0])
    lin = stiffkit.deflection(robot, q, w, method="vjm")
    nl = stiffkit.deflection(robot, q, w, method="vjm", loaded=True)
    np.testing.assert_allclose(nl.displacement, lin.displacement, rtol=1e-4, atol=1e-12)
    assert nl.result.details["loaded"] is True
    big = stiffkit.deflection(robot, q, 1e4 * w, method="vjm", loaded=True)
    assert abs(big.displacement[0] / (1e4 * lin.displacement[0]) - 1) > 1e-3
    with pytest.raises(stiffkit.InputError, match="use method='vjm'"):
        stiffkit.deflection(robot, q, w, loaded=True)
    assert main(["stiffness", "planar_2r", "--q-deg", "90,-90", "--wrench", "10,0,0,0,0,0",
                 "--method", "vjm", "--loaded", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["loaded"]["iterations"] >= 1 and len(out["loaded"]["q_deflected"]) == 2


@pytest.mark.parametrize("name", ["pitch", "rao_arm", "ur5"])
def test_lumped_gravity_in_loaded_mode(name):
    """Self-weight enters the same equilibrium. References: (1) the small-load limit equals the
    linear lumped-gravity deflection of stiffkit.loads (masses split onto the beam pieces at
    their own centres of mass); (2) for a 1-DoF arm with a rigid link, the exact equilibrium
    k δθ = m g r cos(δθ) (scipy brentq) — dead weight on a rotating lever."""
    from scipy.optimize import brentq

    if name == "pitch":
        text = """<robot name="pitch"><link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><origin xyz="0.25 0 0"/><mass value="40.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="0.6 0 0"/></joint><link name="tool"/></robot>"""
        robot = stiffkit.load_robot(text, stiffkit.StiffnessSpec.from_toml(
            "[joints.j]\nstiffness = 300.0\n[tip]\nframe = 'tool'"))
        d = stiffkit.deflection(robot, [0.0], gravity="lumped", method="vjm", loaded=True)
        mgr = 40.0 * 9.81 * 0.25
        dth = brentq(lambda t: 300.0 * t - mgr * np.cos(t), 0.0, 1.5)
        np.testing.assert_allclose(d.joint_deflection, [dth], rtol=1e-9)
        np.testing.assert_allclose(d.translation[[0, 2]],
                                   [0.6 * (np.cos(dth) - 1), -0.6 * np.sin(dth)], rtol=1e-9)
        return
    robot = stiffkit.load_robot(name)
    q = [0.0, 0.0] if name == "rao_arm" else [0.3, -1.2, 1.5, -1.9, -1.57, 0.2]
    lin = stiffkit.deflection(robot, q, gravity="lumped", method="vjm")
    nl = stiffkit.deflection(robot, q, gravity="lumped", method="vjm", loaded=True)
    scale = np.abs(lin.displacement).max()
    # geometric nonlinearity at sub-millimetre deflections: ~1e-4 of the deflection here
    np.testing.assert_allclose(nl.displacement, lin.displacement, rtol=0, atol=1e-3 * scale)
