"""Tests of the slider-crank mechanism (stiffkit.mechanisms).

Reference mechanism: Venu & Sastry (2013), "Analysis & optimization of design parameters of
mechanisms using GA", IJCER 3(7) (seed 002): r = 3.5 in, l = 10 in, rod 5.5 lb, piston 6.3 lb,
1000 rpm, gravity off. Every expected number below comes from a source named in the docstring.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from stiffkit.errors import FrameNotFound, InputError, JointNotFound, MissingExtra
from stiffkit.mechanisms import (
    SliderCrank,
    SliderCrankReactions,
    one_revolution,
    plot_slider_crank,
    slider_crank_reactions,
    slider_crank_reactions_pinocchio,
    slider_crank_urdf,
)

pin = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "urdf" / "slider_crank.urdf"
SPEC = ROOT / "urdf" / "slider_crank.stiffness.toml"
R, L_ROD, M_ROD, M_PISTON = 0.0889, 0.254, 2.495, 2.858
OMEGA = 1000.0 * 2.0 * math.pi / 60.0
LAMBDA = R / L_ROD
FORCE_ARRAYS = ("Bx", "By", "Dx", "Dy", "torque")
ALL_ARRAYS = FORCE_ARRAYS + (
    "piston_position", "piston_velocity", "piston_acceleration", "rod_angle",
    "rod_angular_velocity", "rod_angular_acceleration", "rod_com_acceleration_x",
    "rod_com_acceleration_y", "guide_force", "kinetic_energy",
)  # fmt: skip


def _close(actual, expected, rtol):
    """Relative agreement against the curve's own scale (a pure rtol fails at zero crossings)."""
    expected = np.asarray(expected, dtype=float)
    scale = float(np.max(np.abs(expected))) or 1.0
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


@pytest.fixture(scope="module")
def revolution():
    """Closed form over one revolution, 1° steps."""
    return slider_crank_reactions(one_revolution(1.0))


# --- closed-form values --------------------------------------------------------------------


def test_dead_centres_closed_form():
    """Dead centres, from the exact kinematics by hand (φ = 0, φ̇ = ∓rω/l, φ̈ = 0):
    θ = 0: a_D = -r ω² (1 + r/l); θ = 180°: a_D = +r ω² (1 - r/l) (the brief's "-rω²(1 ± r/l)"
    with the sign of the second written out). Piston on rod: D_x = -m_p a_D, D_y = 0. Rod CoM
    (midpoint) a_Gx = a_Bx ∓ (l/2) φ̇², so B_x = m a_Gx - D_x, B_y = 0; the torque vanishes
    (B is on the stroke line)."""
    res = slider_crank_reactions(np.deg2rad([0.0, 180.0]))
    rw2 = R * OMEGA**2
    a_d = np.array([-rw2 * (1 + LAMBDA), rw2 * (1 - LAMBDA)])
    a_gx = np.array([-rw2 * (1 + LAMBDA / 2), rw2 * (1 - LAMBDA / 2)])
    np.testing.assert_allclose(res.piston_acceleration, a_d, rtol=1e-13)
    np.testing.assert_allclose(res.piston_position, [R + L_ROD, L_ROD - R], rtol=1e-14)
    np.testing.assert_allclose(res.Dx, -M_PISTON * a_d, rtol=1e-13)
    np.testing.assert_allclose(res.Bx, M_ROD * a_gx + M_PISTON * a_d, rtol=1e-13)
    scale = M_PISTON * rw2
    for name in ("By", "Dy", "torque", "piston_velocity", "rod_angle", "guide_force"):
        np.testing.assert_allclose(getattr(res, name), 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(res.rod_angular_velocity, [-LAMBDA * OMEGA, LAMBDA * OMEGA],
                               rtol=1e-13)  # fmt: skip


def test_quarter_turn_closed_form():
    """θ = 90°, by hand: φ̇ = 0, sin φ = -r/l, φ̈ = r ω² / (l cos φ), so
    a_D = -l sin φ φ̈ = r ω² λ / sqrt(1 - λ²) and x_D = sqrt(l² - r²); piston velocity -r ω."""
    res = slider_crank_reactions(np.deg2rad(90.0))
    root = math.sqrt(1 - LAMBDA**2)
    np.testing.assert_allclose(res.piston_acceleration, R * OMEGA**2 * LAMBDA / root, rtol=1e-13)
    np.testing.assert_allclose(res.piston_position, math.sqrt(L_ROD**2 - R**2), rtol=1e-14)
    np.testing.assert_allclose(res.piston_velocity, -R * OMEGA, rtol=1e-14)
    np.testing.assert_allclose(res.rod_angular_acceleration, LAMBDA * OMEGA**2 / root, rtol=1e-13)
    np.testing.assert_allclose(res.rod_angle, -math.asin(LAMBDA), rtol=1e-14)


def test_kinematics_against_finite_differences(revolution):
    """Velocities and accelerations against central differences in time (t = θ/ω) of the
    positions (x_D, φ) and velocities: an independent check of the differentiated formulas."""
    h = 1e-5  # rad
    th = revolution.theta
    plus = slider_crank_reactions(th + h)
    minus = slider_crank_reactions(th - h)
    dt = h / OMEGA
    for pos, vel, acc in (
        ("piston_position", "piston_velocity", "piston_acceleration"),
        ("rod_angle", "rod_angular_velocity", "rod_angular_acceleration"),
    ):
        fd_v = (getattr(plus, pos) - getattr(minus, pos)) / (2 * dt)
        fd_a = (getattr(plus, vel) - getattr(minus, vel)) / (2 * dt)
        _close(getattr(revolution, vel), fd_v, 1e-7)
        _close(getattr(revolution, acc), fd_a, 1e-7)


def test_mirror_symmetry(revolution):
    """Mirror about the stroke line (θ -> 360° - θ), gravity off: x components and the guide
    force's magnitude are even, y components and the torque (about z) odd. Source: symmetry of
    the equations of motion under y -> -y; the accelerations do not change sign under the
    time reversal that the mirrored crank rotation needs."""
    rev = slice(None, None, -1)  # θ_k -> 360° - θ_k on the 1° grid
    for name in ("Bx", "Dx", "piston_acceleration", "piston_position", "kinetic_energy"):
        _close(getattr(revolution, name)[rev], getattr(revolution, name), 1e-12)
    for name in ("By", "Dy", "torque", "rod_angle", "rod_angular_acceleration"):
        _close(getattr(revolution, name)[rev], -getattr(revolution, name), 1e-12)


def test_rod_and_piston_equilibrium():
    """Newton–Euler balance re-assembled from the outputs, with gravity on and an off-centre
    rod CoM: rod forces B + D + m g = m a_G, moments about G = I φ̈ (planar cross products),
    piston x: -D_x + m_p g_x = m_p a_D, piston y: -D_y + N + m_p g_y = 0, crank moment
    τ = r × B (massless crank)."""
    g = (-3.0, -9.81)
    d, inertia = 0.08, 0.011
    res = slider_crank_reactions(one_revolution(7.5), rod_com_distance=d, rod_inertia=inertia,
                                 gravity=g, rpm=-700.0)  # fmt: skip
    th, phi = res.theta, res.rod_angle
    _close(res.Bx + res.Dx + M_ROD * g[0], M_ROD * res.rod_com_acceleration_x, 1e-13)
    _close(res.By + res.Dy + M_ROD * g[1], M_ROD * res.rod_com_acceleration_y, 1e-13)
    ux, uy = np.cos(phi), np.sin(phi)
    moment = (-d * (ux * res.By - uy * res.Bx)) + (L_ROD - d) * (ux * res.Dy - uy * res.Dx)
    _close(moment, inertia * res.rod_angular_acceleration, 1e-12)
    _close(-res.Dx + M_PISTON * g[0], M_PISTON * res.piston_acceleration, 1e-13)
    _close(-res.Dy + res.guide_force + M_PISTON * g[1], 0.0 * th, 1e-13)
    _close(res.torque, R * (np.cos(th) * res.By - np.sin(th) * res.Bx), 1e-13)
    # and the geometry: D on the stroke line at distance l from B
    bx, by = R * np.cos(th), R * np.sin(th)
    np.testing.assert_allclose(np.hypot(res.piston_position - bx, by), L_ROD, rtol=1e-14)


# --- energy --------------------------------------------------------------------------------


def _potential(res: SliderCrankReactions) -> np.ndarray:
    m = res.mechanism
    gx, gy = res.gravity
    xg = m.crank_radius * np.cos(res.theta) + m.rod_com_distance * np.cos(res.rod_angle)
    yg = m.crank_radius * np.sin(res.theta) + m.rod_com_distance * np.sin(res.rod_angle)
    return -m.rod_mass * (gx * xg + gy * yg) - m.piston_mass * gx * res.piston_position


@pytest.mark.parametrize("gravity", [0.0, 9.81, (-9.81, 0.0)])
def test_power_equals_rate_of_energy(gravity):
    """Crank power τ ω = d(T + V)/dt of rod + piston, with dE/dt by a central difference in
    time (dt = dθ/ω) of the energies computed from the positions and velocities (T analytic
    from v_G, φ̇, ẋ_D; V from the CoM heights). Independent of the force equations."""
    th = one_revolution(2.0)
    h = 1e-4
    res, plus, minus = (slider_crank_reactions(t, gravity=gravity) for t in (th, th + h, th - h))
    energy = [x.kinetic_energy + _potential(x) for x in (plus, minus)]
    rate = (energy[0] - energy[1]) / (2 * h / OMEGA)
    _close(res.torque * OMEGA, rate, 1e-7)
    # the mean drive power over a revolution is zero (no losses): trapezoid on the 2° grid
    power = res.torque * OMEGA
    mean = np.sum(0.5 * (power[1:] + power[:-1])) / (len(power) - 1)
    assert abs(mean) <= 1e-9 * np.max(np.abs(power))


# --- Pinocchio cross-check -----------------------------------------------------------------


def test_pinocchio_bundled_urdf_over_revolution(revolution):
    """Second method: the bundled URDF loaded with pin.buildModelFromUrdf, the loop closed by
    constraint equations, inverse dynamics with the closure Jacobian and the rod joint's wrench
    data.f after rnea (stiffkit.mechanisms.slider_crank_pinocchio). Relative 1e-8 (against each
    curve's scale) over one revolution, for reactions, torque and kinematics."""
    res = slider_crank_reactions_pinocchio(revolution.theta, urdf=URDF)
    assert res.method == "pinocchio"
    for name in ALL_ARRAYS:
        _close(getattr(res, name), getattr(revolution, name), 1e-8)
    read_back = res.mechanism
    for name in ("crank_radius", "rod_length", "rod_mass", "piston_mass", "rod_inertia",
                 "rod_com_distance"):  # fmt: skip
        np.testing.assert_allclose(getattr(read_back, name), getattr(revolution.mechanism, name),
                                   rtol=1e-14)  # fmt: skip


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(rpm=-650.0, gravity=9.81),
        dict(rpm=2400.0, gravity=(-9.81, 2.0), rod_com_distance=0.07, rod_inertia=0.02),
        dict(rpm=0.0, gravity=9.81, crank_radius=0.05, rod_length=0.12, piston_mass=0.4),
    ],
)
def test_pinocchio_matches_closed_form_other_cases(kwargs):
    """Second method (Pinocchio, model built from generated URDF text) against the closed form
    for reversed rotation, gravity along y and x, an off-centre rod CoM, a statics case
    (rpm = 0) and other geometry. Relative 1e-8."""
    th = one_revolution(15.0)
    params = {k: v for k, v in kwargs.items() if k not in ("rpm", "gravity")}
    ref = slider_crank_reactions(th, rpm=kwargs["rpm"], gravity=kwargs["gravity"], **params)
    res = slider_crank_reactions_pinocchio(
        th, rpm=kwargs["rpm"], gravity=kwargs["gravity"], mechanism=SliderCrank(**params)
    )
    for name in ALL_ARRAYS:
        _close(getattr(res, name), getattr(ref, name), 1e-8)


def test_pinocchio_constraint_dynamics_agrees():
    """Third method: Pinocchio's own constrained forward dynamics (constraintDynamics with a
    CONTACT_3D RigidConstraintModel rod_small_end <-> piston_pin, LOCAL_WORLD_ALIGNED), driven
    by stiffkit's crank torque, must give zero crank acceleration, stiffkit's rod and piston
    accelerations and stiffkit's closure force (D_x, D_y)."""
    from stiffkit.mechanisms.slider_crank_pinocchio import _Loop

    model = pin.buildModelFromUrdf(str(URDF))
    loop = _Loop(model, np.zeros(2))
    m, d = loop.model, loop.data
    fa, fb = m.frames[loop.frame_a], m.frames[loop.frame_b]
    cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, m, fa.parentJoint, fa.placement,
                                  fb.parentJoint, fb.placement,
                                  pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)  # fmt: skip
    cms = pin.StdVec_RigidConstraintModel()
    cms.append(cm)
    cds = pin.StdVec_RigidConstraintData()
    cds.append(cm.createData())
    pin.initConstraintDynamics(m, d, cms, cds)
    prox = pin.ProximalSettings(1e-14, 1e-12, 1e-8, 200)
    th = np.deg2rad([0.0, 37.0, 90.0, 163.0, 251.0, 300.0])
    ref = slider_crank_reactions(th)
    for k, t in enumerate(th):
        q = loop.configuration(float(t))
        _, jac = loop._closure(q)
        v = np.zeros(3)
        v[0] = OMEGA
        v[1:] = -np.linalg.solve(jac[:2, 1:], jac[:2, 0] * OMEGA)
        ddq = pin.constraintDynamics(m, d, q, v, np.array([ref.torque[k], 0.0, 0.0]), cms, cds,
                                     prox)  # fmt: skip
        scale = OMEGA**2
        np.testing.assert_allclose(ddq[0], 0.0, atol=1e-9 * scale)
        np.testing.assert_allclose(ddq[1], ref.rod_angular_acceleration[k], atol=1e-9 * scale)
        np.testing.assert_allclose(ddq[2], ref.piston_acceleration[k], atol=1e-9 * scale * R)
        force = np.asarray(cds[0].contact_force.linear)
        np.testing.assert_allclose(force[:2], [ref.Dx[k], ref.Dy[k]], atol=1e-8 * 4000.0)


def test_crank_token_mass_has_no_effect():
    """The bundled crank carries a token mass (1e-3 kg, 1e-6 kg·m²) on its axis. Multiplying it
    by 1000 (and its inertia by 1e5), or moving its CoM off the axis with gravity off, leaves
    the reactions and the torque unchanged: at constant ω a crank's own inertia needs no torque
    and its centripetal force goes through the main bearing, not through B or D."""
    th = one_revolution(20.0)
    ref = slider_crank_reactions_pinocchio(th, urdf=URDF)
    for lever in (np.zeros(3), np.array([0.03, -0.01, 0.0])):
        model = pin.buildModelFromUrdf(str(URDF))
        crank = model.getJointId("crank_joint")
        model.inertias[crank] = pin.Inertia(1.0, lever, np.diag([0.1, 0.1, 0.1]))
        res = slider_crank_reactions_pinocchio(th, model=model)
        for name in FORCE_ARRAYS:
            _close(getattr(res, name), getattr(ref, name), 1e-12)


def test_bundled_files_are_consistent():
    """urdf/slider_crank.urdf is exactly slider_crank_urdf() (the generator is the source);
    the spec parses with tomllib and stiffkit.spec, and names frames and joints that exist."""
    from stiffkit.spec import load_spec

    assert URDF.read_text(encoding="utf-8") == slider_crank_urdf()
    model = pin.buildModelFromUrdf(str(URDF))
    raw = tomllib.loads(SPEC.read_text(encoding="utf-8"))
    spec = load_spec(SPEC)
    assert spec.tip == raw["tip"]["frame"] == "piston_pin"
    (closure,) = spec.closures
    assert (closure.frame_a, closure.frame_b, closure.type) == ("rod_small_end", "piston_pin",
                                                                "revolute")  # fmt: skip
    for frame in (spec.tip, closure.frame_a, closure.frame_b, "crank_pin"):
        assert model.existFrame(frame), frame
    for joint in spec.joints:
        assert model.existJointName(joint), joint
    assert math.isinf(spec.joints["crank_joint"].stiffness)
    # the frames that close the loop sit on different bodies and coincide when closed
    res = slider_crank_reactions_pinocchio(np.deg2rad([33.0]), model=model)
    assert res.piston_position.shape == (1,)


# --- the seed paper ------------------------------------------------------------------------

_LB = 0.45359237  # kg per lb (exact)
_G_IN = 386.4  # in/s², the paper's g: its forces are in grams-force with 1 gf = g * 1 g


def _paper_script(theta_deg: np.ndarray) -> dict[str, np.ndarray]:
    """The seed's MATLAB script, transcribed; the transcript drops every digit 0 (1000 rpm is
    printed "1", 180 "18", l = 10 in "1"), restored here, and its case typos (a_D, alpha_BD, bx)
    fixed. Units as in the paper: in, s, grams-force (weights in grams, masses w/g)."""
    g, wbd, wp = _G_IN, 5.5 * _LB * 1000, 6.3 * _LB * 1000
    mp, mbd, l_, b = wp / g, wbd / g, 10.0, 3.5
    i_bar = (1 / 12) * mbd * l_**2
    omega_ab = 1000 * (2 * np.pi) / 60
    v_b = b * omega_ab
    t = theta_deg * np.pi / 180
    beta = np.arcsin(b * np.sin(t) / l_)
    omega_bd = v_b * np.cos(t) / (l_ * np.cos(beta))
    a_b = b * omega_ab**2
    alpha_bd = (l_ * omega_bd**2 * np.sin(beta) - a_b * np.sin(t)) / (l_ * np.cos(beta))
    a_d = a_b * np.cos(t) + l_ * omega_bd**2 * np.cos(beta) + l_ * alpha_bd * np.sin(beta)
    ax_bar = -0.5 * a_b * np.sin(t)
    ay_bar = 0.5 * a_b * np.cos(t) + 0.5 * a_d
    dy = -mp * a_d
    dx = (-dy * np.tan(beta) + (i_bar * alpha_bd) / (l_ * np.cos(beta)) - mbd * ax_bar / 2
          + mbd * ay_bar * np.tan(beta) / 2)  # fmt: skip
    return dict(Bx=mbd * ax_bar + dx, By=mbd * ay_bar - dy, Dx=dx, Dy=dy, ax_bar=ax_bar,
                ay_bar=ay_bar)  # fmt: skip


def _paper_units(theta_deg):
    """stiffkit's result at the paper's angles, in the paper's axes and units: its y runs along
    the stroke towards the crank (y_p = -x), x_p = +y; forces in grams-force, accelerations in
    in/s² (the script labels them m/s², but every length in it is in inches); its D_x is drawn
    in the -x_p sense (its Bx = m ax + Dx)."""
    res = slider_crank_reactions(np.deg2rad(theta_deg), rod_mass=5.5 * _LB,
                                 piston_mass=6.3 * _LB)  # fmt: skip
    gf = 1000.0 / (_G_IN * 0.0254)  # grams-force per newton with the paper's g
    return dict(Bx=res.By * gf, By=-res.Bx * gf, Dx=-res.Dy * gf, Dy=-res.Dx * gf,
                ax_bar=res.rod_com_acceleration_y / 0.0254,
                ay_bar=-res.rod_com_acceleration_x / 0.0254)  # fmt: skip


def test_paper_script_reproduces_exact_theory():
    """The seed's script (transcribed, zeros restored) gives the same reactions as stiffkit at
    θ = 0:10:180° once axes, units and its D_x sense are mapped (see _paper_units): the paper's
    equations are exact; only its conventions differ."""
    theta = np.arange(0.0, 181.0, 10.0)
    paper, ours = _paper_script(theta), _paper_units(theta)
    for name in paper:
        _close(ours[name], paper[name], 1e-12)


def _as_printed(value: float, fmt: str) -> str:
    """``value`` formatted as the paper prints it, then with every 0 removed as the transcript
    did ("9.039E+10" -> "9.39E+1")."""
    return format(value, fmt).replace("0", "")


def test_paper_printed_anova_statistics():
    """The seed's output table and plots did not survive transcription, but its response-surface
    ANOVA did (every digit 0 dropped). Its responses R1..R4 are its Bx, By, Dx, Dy [grams-force]
    at θ = 0:10:180° (19 runs: "COR TOTAL ... 18" degrees of freedom), each fitted by a sextic in
    the crank angle coded to [-1, 1]. Recomputed here from stiffkit's reactions (least squares
    in numpy), the statistics read exactly as printed, e.g. R1 COR TOTAL "9.39E+1" = 9.039E+10,
    R3 R-squared ".9996", C.V.% "9.43". PRESS reads the same way: with the paper's inputs (lb,
    g = 386.4 in/s²) R1's is 2.903E+8, printed "2.93E+8" once its 0 is dropped, and R2's and
    R3's 1.037E+8 and 2.901E+8 read "1.37E+8" and "2.91E+8"; the bundled SI defaults (2.495 kg,
    2.858 kg, standard gram-force) give 2.908E+8 for R1, which would read "2.98E+8", so the
    paper's figure is the one of its own inputs (notebooks/slider_crank_ga prints both).
    (R4's PRESS is printed "5.2E+7"; ours is 5.019E+7, i.e. "5.02E+7" at the three digits the
    paper seems to use there, so it is left out; Dy's A^6 sum of squares lies on a rounding
    boundary and is compared as a number.)"""
    theta = np.arange(0.0, 181.0, 10.0)
    ours = _paper_units(theta)
    x = (theta - 90.0) / 90.0
    X = np.vander(x, 7, increasing=True)
    hat = np.diag(X @ np.linalg.pinv(X))

    def stats(y):
        def sse(cols):
            coef = np.linalg.lstsq(X[:, cols], y, rcond=None)[0]
            return float(np.sum((y - X[:, cols] @ coef) ** 2))

        full = sse(list(range(7)))
        resid = y - X @ np.linalg.lstsq(X, y, rcond=None)[0]
        sst = float(np.sum((y - y.mean()) ** 2))
        out = {"COR TOTAL": sst, "Model": sst - full, "RESIDUAL": full,
               "R-squared": 1 - full / sst, "Adj R-squared": 1 - (full / 12) / (sst / 18),
               "PRESS": float(np.sum((resid / (1 - hat)) ** 2))}  # fmt: skip
        out["Pred R-squared"] = 1 - out["PRESS"] / sst
        out["C.V.%"] = 100 * math.sqrt(full / 12) / abs(float(y.mean()))
        for j in range(1, 7):  # partial (type III) sums of squares of A, A^2, ..., A^6
            out["A" if j == 1 else f"A^{j}"] = sse([c for c in range(7) if c != j]) - full
        return out

    e4, f4 = ".3E", ".4f"
    printed = {  # response: {statistic: (format, text in the transcript)}
        "Bx": {"COR TOTAL": (e4, "9.39E+1"), "Model": (e4, "9.37E"), "A": (e4, "1.888E"),
               "A^4": (e4, "1.22E"), "A^6": (e4, "4.82E"), "R-squared": (f4, ".9997"),
               "Adj R-squared": (f4, ".9996"), "Pred R-squared": (f4, ".9968"),
               "C.V.%": (".2f", "2.33"), "PRESS": (e4, "2.93E+8")},
        "By": {"COR TOTAL": (e4, "3.42E"), "A": (e4, "2.433E"), "A^3": (e4, "3.88E"),
               "RESIDUAL": (e4, "1.111E"), "R-squared": (f4, "1."), "PRESS": (e4, "1.37E+8")},
        "Dx": {"COR TOTAL": (e4, "5.289E+1"), "Model": (e4, "5.287E"), "A": (e4, "1.888E"),
               "A^2": (e4, "1.91E"), "A^4": (e4, "8.96E"), "RESIDUAL": (e4, "2.327E"),
               "R-squared": (f4, ".9996"), "Adj R-squared": (f4, ".9993"),
               "Pred R-squared": (f4, ".9945"), "C.V.%": (".2f", "9.43"),
               "PRESS": (e4, "2.91E+8")},
        "Dy": {"Model": (e4, "9.99E"), "A": (e4, "6.936E"), "A^2": (e4, "9.64E"),
               "A^3": (e4, "8.83E"), "A^4": (e4, "1.17E"), "A^5": (e4, "1.76E"),
               "RESIDUAL": (e4, "5.381E"),
               "Pred R-squared": (f4, ".9999")},
    }  # fmt: skip
    for response, table in printed.items():
        computed = stats(ours[response])
        for stat, (fmt, text) in table.items():
            got = _as_printed(computed[stat], fmt)
            assert got.startswith(text), (response, stat, got, text)
    # the SI defaults' R1 PRESS (forces in standard gram-force) does not read as printed
    si = slider_crank_reactions(np.deg2rad(theta))
    assert _as_printed(stats(si.By / 0.00980665)["PRESS"], e4) == "2.98E+8"
    # Dy's A^6 term is printed "2.68E", 2.608E+8 with its zero restored; ours, 2.6075E+8, sits on
    # the rounding boundary of the 4th digit (it rounds to 2.607), so compare it as a number.
    np.testing.assert_allclose(stats(ours["Dy"])["A^6"], 2.608e8, rtol=2e-4)


# --- result object, inputs, plotting -------------------------------------------------------


def test_result_is_frozen_and_read_only(revolution):
    """Frozen dataclass with read-only arrays (STYLE: results never change after the fact)."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        revolution.rpm = 5.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        revolution.Bx[0] = 1.0
    assert len(revolution) == 361
    np.testing.assert_allclose(revolution.theta_deg, np.arange(361.0), atol=1e-12)
    np.testing.assert_allclose(revolution.omega, OMEGA, rtol=1e-15)


def test_to_dict_and_table(revolution):
    """to_dict holds copies of every array plus the parameters; to_table prints degrees."""
    out = revolution.to_dict()
    for name in ALL_ARRAYS + ("theta", "theta_deg"):
        assert out[name].shape == (361,)
    out["Bx"][0] = 123.0
    assert revolution.Bx[0] != 123.0
    assert out["crank_radius"] == R and out["rpm"] == 1000.0 and out["method"] == "newton-euler"
    table = slider_crank_reactions(np.deg2rad([0.0, 90.0])).to_table(precision=2)
    lines = table.splitlines()
    assert lines[0].split() == ["theta", "Bx", "By", "Dx", "Dy", "ax_G", "ay_G", "torque"]
    assert lines[1].split()[:2] == ["[deg]", "[N]"]
    assert float(lines[3].split()[0]) == 90.0
    with pytest.raises(InputError, match="valid columns"):
        revolution.to_table(["Bz"])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(crank_radius=-0.1), "crank_radius must be a finite positive"),
        (dict(rod_length=0.0), "rod_length must be a finite positive"),
        (dict(rod_length=0.05), "must be longer than crank_radius"),
        (dict(rod_length=0.0889), "must be longer than crank_radius"),
        (dict(rod_mass=float("nan")), "rod_mass"),
        (dict(piston_mass=float("inf")), "piston_mass"),
        (dict(rod_inertia=-1.0), "rod_inertia"),
        (dict(rod_com_distance=0.3), "rod_com_distance"),
        (dict(rpm=float("inf")), "rpm must be finite"),
        (dict(rpm=True), "rpm must be a real number"),
        (dict(gravity=(1.0, 2.0, 3.0)), "gravity"),
        (dict(rod_mass="2.5"), r"rod_mass must be a finite positive number \[kg\], got '2.5'"),
    ],
)
def test_invalid_parameters(kwargs, match):
    """Bad lengths, masses, speed or gravity raise InputError naming the parameter."""
    with pytest.raises(InputError, match=match):
        slider_crank_reactions(0.0, **kwargs)


@pytest.mark.parametrize(
    ("theta", "match"),
    [
        ([0.0, float("nan")], "finite"),
        ([[0.0, 1.0]], "1-D"),
        ([], "empty"),
        (["a"], "real numbers"),
        ([True, False], "real numbers"),
    ],
)
def test_invalid_theta(theta, match):
    """Non-finite, 2-D, empty or non-numeric crank angles raise InputError."""
    with pytest.raises(InputError, match=match):
        slider_crank_reactions(theta)


def test_pinocchio_input_errors():
    """Model sources are exclusive; missing files, joints and frames raise stiffkit errors."""
    with pytest.raises(InputError, match="at most one"):
        slider_crank_reactions_pinocchio(0.0, urdf=URDF, mechanism=SliderCrank())
    with pytest.raises(InputError, match="not found"):
        slider_crank_reactions_pinocchio(0.0, urdf=ROOT / "urdf" / "no_such.urdf")
    renamed = pin.buildModelFromXML(slider_crank_urdf().replace('"rod_joint"', '"conrod"'))
    with pytest.raises(JointNotFound, match="rod_joint"):
        slider_crank_reactions_pinocchio(0.0, model=renamed)
    no_frame = pin.buildModelFromXML(slider_crank_urdf().replace("rod_small_end", "small"))
    with pytest.raises(FrameNotFound, match="rod_small_end"):
        slider_crank_reactions_pinocchio(0.0, model=no_frame)


def test_one_revolution_grid():
    """0° to 360° inclusive; a step that does not divide 360 is refused."""
    np.testing.assert_allclose(np.rad2deg(one_revolution(90.0)), [0, 90, 180, 270, 360])
    with pytest.raises(InputError, match="divide 360"):
        one_revolution(7.0)


def test_plot_draws_the_seed_panels(revolution):
    """Four panels against θ in degrees: B, D, rod CoM acceleration, torque (the seed's
    figures 1-3 plus the torque)."""
    pytest.importorskip("matplotlib")
    fig = plot_slider_crank(revolution)
    axes = fig.get_axes()
    assert len(axes) == 4
    labels = [[line.get_label() for line in ax.get_lines()] for ax in axes]
    assert labels == [["Bx", "By"], ["Dx", "Dy"], ["a_Gx", "a_Gy"], ["torque"]]
    np.testing.assert_allclose(axes[0].get_lines()[0].get_xdata(), revolution.theta_deg)
    np.testing.assert_allclose(axes[1].get_lines()[1].get_ydata(), revolution.Dy)


def test_plot_without_matplotlib(monkeypatch, revolution):
    """Without matplotlib, plot raises MissingExtra naming the extra to install."""
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(MissingExtra, match=r"stiffkit\[plot\]"):
        plot_slider_crank(revolution)
