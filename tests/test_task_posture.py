"""Posture optimisation (stiffkit.task.posture, objectives, refinement).

Independent references, named per test: brute-force scans of the free angle in 0.1° steps over
every branch (the UR5 through the closed-form IK of Hawkins 2013, tests/_ur5_ik.py; the FANUC
through plain Newton continuation from many random seeds, no predictor, no refinement);
``(J M⁻¹ Jᵀ)⁻¹`` assembled here from ``pin.crba`` and ``pin.computeFrameJacobian``; central
finite differences on the joint coordinates; single ``stiffkit.cartesian_stiffness`` calls.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from _ur5_ik import ur5_analytic_ik_batch

import stiffkit
from stiffkit.errors import InputError
from stiffkit.task import (
    Compliance,
    Deflection,
    EffectiveMass,
    MinStiffness,
    NoSolutionInLimits,
    optimize_posture,
    pose_of,
    solve_ik,
)
from stiffkit.task.evaluation import Derivatives, Evaluation
from stiffkit.task.kinematics import Chain, newton
from stiffkit.task.objectives import finite_difference_gradient
from stiffkit.task.targets import TaskTarget

UR5_Q = np.array([0.3, -1.2, 1.4, -1.8, -1.3, 0.4])
FANUC_Q = np.radians([10, 20, -10, 30, -40, 20])


def _brute_ur5(robot, T, axis):
    """Every analytic solution at free angles -180° .. 180° in 0.1° steps (within limits)."""
    tgt = TaskTarget(T, axis)
    phis = np.radians(np.arange(-180.0, 180.0, 0.1))
    Ts = np.tile(T, (len(phis), 1, 1))
    Ts[:, :3, :3] = tgt.rotation_at(phis)
    Q = ur5_analytic_ik_batch(Ts).reshape(-1, 6)
    Q = Q[np.all(np.isfinite(Q), axis=1)]
    lo = np.array([j.lower for j in robot.joints])
    hi = np.array([j.upper for j in robot.joints])
    return Q[np.all((Q >= lo) & (Q <= hi), axis=1)], tgt.axis_world


def _brute_fanuc(robot, T, axis):
    """Seeds from 64 random starts at 8 free angles, each followed by plain Newton (start =
    the previous solution, no predictor) in 1° steps round the circle, and every 0.1° point
    in between solved by Newton from the nearest 1° point."""
    chain = Chain(robot)
    tgt = TaskTarget(T, axis)
    phis = np.radians(np.arange(-180.0, 180.0, 1.0))
    N = len(phis)
    rng = np.random.default_rng(11)
    pts = []
    for k0 in range(0, N, N // 8):
        res = newton(chain, chain.random(64, rng), T[:3, 3], tgt.rotation_at(phis[k0]),
                     tol=1e-10, max_iter=40, max_step=1.0, damping=0.1)
        seeds = res.theta[res.converged]
        known = [x for k, x in pts if k == k0]  # follow only seeds no sweep passed through
        if known and len(seeds):
            d = np.abs((seeds[:, None, :] - np.array(known)[None] + np.pi) % (2 * np.pi)
                       - np.pi).max(axis=2)
            seeds = seeds[np.min(d, axis=1) > 1e-6]
        if len(seeds) == 0:
            continue
        pts.extend((k0, x) for x in seeds)
        for sgn in (1, -1):
            cur, alive = seeds.copy(), np.ones(len(seeds), bool)
            for s in range(1, N // 2 + 1):
                k = (k0 + sgn * s) % N
                r = newton(chain, cur[alive], T[:3, 3], tgt.rotation_at(phis[k]), tol=1e-10,
                           max_iter=8, max_step=0.1)
                ok = r.converged & (np.max(np.abs(r.theta - cur[alive]), axis=1) < 0.2)
                idx = np.flatnonzero(alive)
                cur[idx[ok]] = r.theta[ok]
                alive[idx[~ok]] = False
                pts.extend((k, x) for x in r.theta[ok])
                if not alive.any():
                    break
    base = np.array([x for _, x in pts])
    phi0 = phis[np.array([k for k, _ in pts])]
    fine = np.radians(np.arange(-0.5, 0.5, 0.1))  # the 0.1° points nearest each 1° point
    start = np.repeat(base, len(fine), axis=0)
    at = (phi0[:, None] + fine[None]).reshape(-1)
    r = newton(chain, start, T[:3, 3], tgt.rotation_at(at), tol=1e-10, max_iter=8,
               max_step=0.1)
    theta = np.concatenate([base, r.theta[r.converged]])
    rep, within = chain.representative(theta)
    return chain.configurations(rep[within]), tgt.axis_world


def _best(obj, robot, Q, axis, method, wrench=None):
    ev = Evaluation(robot, robot.tip_frame, method, Q, axis=axis, wrench=wrench)
    v = obj.values(ev)
    return float(v.min() if obj.sense == "min" else v.max())


@pytest.mark.parametrize("name", ["ur5", "fanuc_r2000ic"])
def test_optimum_within_0p1_percent_of_bruteforce(name):
    """Four objectives (compliance along the drill axis, k_min, compliance/effective mass,
    deflection under a process wrench): the optimum is at least as good as the best of a
    0.1° brute-force scan of every branch, and within 0.1 % of it."""
    robot = stiffkit.load_robot(name)
    q0 = UR5_Q if name == "ur5" else FANUC_Q
    axis = "x" if name == "ur5" else "z"
    T = pose_of(robot, q0)
    Q, a = (_brute_ur5 if name == "ur5" else _brute_fanuc)(robot, T, axis)
    w = np.array([50.0, -30.0, -200.0, 0, 0, 0])
    cases = [(Compliance("axis"), "joints"), (MinStiffness(), "joints"),
             (Compliance("axis") / EffectiveMass("axis"), "joints"), (Deflection(w), "vjm")]
    for obj, method in cases:
        brute = _best(obj, robot, Q, a, method)
        res = optimize_posture(robot, T, free_axis=axis, objective=obj, method=method)
        gain = obj.sign * (brute - res.value) / abs(brute)  # > 0: better than the scan
        assert -1e-3 <= gain <= 1e-3, (obj.name, res.value, brute)
        M = stiffkit.KinematicState(robot, res.q).frame_placement(robot.tip_frame)
        assert np.linalg.norm(M.translation - T[:3, 3]) < 1e-9


def test_effective_mass_is_crba_inverse(ur5):
    """Λ⁻¹ = J M⁻¹ Jᵀ with M from pin.crba and J from pin.computeFrameJacobian (world-aligned
    at the tool): the point-force mass is 1/(nᵀ(Λ⁻¹)_tt n), the operational one nᵀ Λ_tt n."""
    model, data = ur5.model, ur5.model.createData()
    rng = np.random.default_rng(3)
    Q = rng.uniform(-2, 2, (5, 6))
    n = np.array([0.2, -0.5, 0.84])
    n /= np.linalg.norm(n)
    ev = Evaluation(ur5, "tool0", "joints", Q)
    got_p = EffectiveMass(n).values(ev)
    got_o = EffectiveMass(n, kind="operational").values(ev)
    for i, q in enumerate(Q):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        J = pin.computeFrameJacobian(model, data, q, model.getFrameId("tool0"),
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        Ainv = J @ np.linalg.inv(M) @ J.T
        np.testing.assert_allclose(got_p[i], 1.0 / (n @ Ainv[:3, :3] @ n), rtol=1e-12)
        np.testing.assert_allclose(got_o[i], n @ np.linalg.inv(Ainv)[:3, :3] @ n, rtol=1e-9)


@pytest.mark.parametrize("method", ["joints", "vjm"])
def test_gradients_match_finite_differences(method, ur5, planar, panda):
    """Every built-in objective's analytic gradient against central differences (step 1e-6)
    of the objective in the joint coordinates: the UR5 (beams in vjm), the planar 2R (nv = 2,
    beams; catches a transposed Hessian) and the Panda (nv = 8, a mimic finger: its ∂J comes
    from differences of Pinocchio's Jacobian)."""
    w = [10.0, -20.0, 300.0, 1.0, 2.0, 3.0]
    full = [Compliance("axis"), Compliance("tool_z"), Compliance([1, 0, 0]), Deflection(w),
            Deflection(w, direction="tool_x"), MinStiffness(), EffectiveMass("axis"),
            EffectiveMass("tool_y", kind="operational"),
            Compliance("axis") / EffectiveMass("axis"), 2 * Compliance() + Compliance("tool_x")]
    plane = [Compliance([0.6, 0.8, 0]), Compliance("tool_x"), Deflection(w, direction="tool_y"),
             EffectiveMass([0.6, 0.8, 0]), Compliance("tool_x") / EffectiveMass("tool_x")]
    axis = np.array([0.3, -0.2, 0.9]) / np.linalg.norm([0.3, -0.2, 0.9])
    cases = ((ur5, UR5_Q, full), (planar, np.array([0.7, -1.1]), plane),
             (panda, np.array([0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6, 0.02]), full[:6]))
    for robot, q, objs in cases:
        d = Derivatives(robot, robot.tip_frame, method, q, axis=axis)
        for obj in objs:
            g = obj.gradient(d)
            fd = finite_difference_gradient(obj, robot, robot.tip_frame, method, q, axis=axis)
            np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)),
                                       err_msg=f"{robot.name} {obj.name}")


def test_result_against_single_calls_and_reference():
    """Value = nᵀ C_tt n from one cartesian_stiffness call at the optimum; the reference's
    value likewise; improvement = (ref - best)/ref; the optimum reaches the target."""
    robot = stiffkit.load_robot("fanuc_r2000ic")
    T = pose_of(robot, FANUC_Q)
    res = optimize_posture(robot, T, objective="compliance", reference=FANUC_Q)
    a = T[:3, 2]
    C = stiffkit.cartesian_stiffness(robot, res.q).compliance
    assert res.value == pytest.approx(a @ C[:3, :3] @ a, rel=1e-12)
    Cr = stiffkit.cartesian_stiffness(robot, FANUC_Q).compliance
    assert res.reference_value == pytest.approx(a @ Cr[:3, :3] @ a, rel=1e-12)
    assert res.improvement == pytest.approx((res.reference_value - res.value)
                                            / res.reference_value, rel=1e-12)
    assert res.improvement > 0 and res.unit == "m/N" and res.branch.startswith("front")
    assert abs(res.reference_free_angle) < 1e-9
    best_grid = min(np.nanmin(c.value) for c in res.curves)
    assert res.value <= best_grid * (1 + 1e-12)
    ana = optimize_posture(robot, T, objective="compliance", gradient="analytic")
    assert ana.value == pytest.approx(res.value, rel=1e-9)


def test_constraints_range_sigma_margin():
    robot = stiffkit.load_robot("fanuc_r2000ic")
    T = pose_of(robot, FANUC_Q)
    free = optimize_posture(robot, T, objective="compliance")
    lo, hi = math.radians(-10), math.radians(30)
    ranged = optimize_posture(robot, T, objective="compliance", free_range=(lo, hi))
    assert lo - 1e-9 <= ranged.free_angle <= hi + 1e-9
    assert ranged.value >= free.value * (1 - 1e-12)
    margin = math.radians(20)
    m = optimize_posture(robot, T, objective="compliance", margin=margin)
    for j in robot.joints:
        assert j.lower + margin - 1e-9 <= m.q[j.idx_q] <= j.upper - margin + 1e-9
    top = max(np.nanmax(np.where(c.feasible, c.sigma_min, np.nan)) for c in free.curves)
    bound = 0.5 * (free.sigma_min + top)  # above the unconstrained optimum's σ_min
    s = optimize_posture(robot, T, objective="compliance", min_sigma=bound)
    assert s.sigma_min >= bound - 1e-9 and s.value >= free.value
    with pytest.raises(NoSolutionInLimits, match="σ_min"):
        optimize_posture(robot, T, objective="compliance", min_sigma=50.0)


def test_full_pose_and_callable(ur5):
    """free_axis=None: the best of the IK branches (compared with every solve_ik solution);
    a Python callable is minimised like any objective."""
    T = pose_of(ur5, UR5_Q)
    res = optimize_posture(ur5, T, free_axis=None, objective=MinStiffness())
    ks = [stiffkit.indices.scalar_indices(stiffkit.cartesian_stiffness(ur5, s.q).compliance)
          ["k_min"] for s in solve_ik(ur5, T)]
    assert res.value == pytest.approx(max(ks), rel=1e-12)

    def elbow(robot, q):  # |elbow angle|: the stretched-most branch wins
        return abs(float(q[2]))

    res = optimize_posture(ur5, T, free_axis=None, objective=elbow)
    assert res.value == pytest.approx(min(abs(s.q[2]) for s in solve_ik(ur5, T)), rel=1e-12)


def test_bad_input(ur5):
    T = pose_of(ur5, UR5_Q)
    with pytest.raises(InputError, match="reference posture does not reach"):
        optimize_posture(ur5, T, reference=np.zeros(6))
    with pytest.raises(InputError, match="method"):
        optimize_posture(ur5, T, method="msa")
    with pytest.raises(InputError, match="unknown objective"):
        optimize_posture(ur5, T, objective="stiffest")
    with pytest.raises(InputError, match="wrench"):
        Deflection([1, 2, 3])
    with pytest.raises(InputError, match="needs a wrench"):
        optimize_posture(ur5, T, objective="deflection")


def test_redundant_arm_full_pose(panda):
    """The 7-DoF Panda: the best of the self-motion points found reaches the target, its value
    is the single-call compliance there, and no point of the scan is better."""
    q = np.array([0.3, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6, 0.02])
    T = pose_of(panda, q)
    res = optimize_posture(panda, T, free_axis=None, objective=Compliance([0, 0, 1.0]),
                           reference=q, starts=32)
    M = stiffkit.KinematicState(panda, res.q).frame_placement(panda.tip_frame)
    assert np.linalg.norm(M.translation - T[:3, 3]) < 1e-9
    assert np.linalg.norm(pin.log3(M.rotation @ T[:3, :3].T)) < 1e-9
    C = stiffkit.cartesian_stiffness(panda, res.q).compliance
    assert res.value == pytest.approx(C[2, 2], rel=1e-12)
    scan = np.concatenate([c.value for c in res.curves])
    assert res.value <= np.min(scan[np.isfinite(scan)]) * (1 + 1e-12)
    assert len(res.curves) >= 2 and all(c.branch.startswith("branch ") for c in res.curves)
