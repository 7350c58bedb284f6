"""Rao (2014) two-link arm: stiffkit's general machinery against exact beam theory."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import stiffkit
from stiffkit.examples import rao_arm

G = 9.81


def test_stiffkit_equals_exact_beam_theory():
    """Exact small-deflection theory written out here (independent of the library):

    pylon (tube, height h) clamped at the floor, carrying at its top the shoulder moment
    M12 = p a²/2 + P a + 3/2 q a² + 2 Q a and the weight W = (p + q) a + P + Q:
    top rotation M12 h / EI_p, shortening W h/EA_p + w_p h²/2EA_p;
    bearings k1, k2 at spacing d: tilt M12 (1/k1 + 1/k2) / d² (couple M/d on the two bearings);
    link 2 clamped at the shoulder, own weight p, P and link 3's F3 = q a + Q at its end, with
    moment M3 = q a²/2 + Q a: δ2 = p a⁴/8EI + (P + F3) a³/3EI + M3 a²/2EI,
    θ2 = p a³/6EI + (P + F3) a²/2EI + M3 a/EI;
    link 3: δ3 = q a⁴/8EI + Q a³/3EI;
    Y = 2a φ12 + δ2 + a θ2 + δ3 + shortening.
    """
    arm = rao_arm.RaoArm()
    a, h, P, Q = arm.a, arm.h, arm.P, arm.Q

    def tube(od, wall):
        di = od - 2 * wall
        return math.pi * (od**4 - di**4) / 64, math.pi * (od**2 - di**2) / 4

    Ip, Ap = tube(*arm.pylon)
    I2, A2 = tube(*arm.link2)
    I3, A3 = tube(*arm.link3)
    E, rho = arm.E, arm.density
    p, q, wp = rho * A2 * G, rho * A3 * G, rho * Ap * G
    M12 = p * a**2 / 2 + P * a + 1.5 * q * a**2 + 2 * Q * a
    phi12 = M12 * h / (E * Ip) + M12 * (1 / arm.k1 + 1 / arm.k2) / arm.d**2
    F3, M3 = q * a + Q, q * a**2 / 2 + Q * a
    d2 = p * a**4 / (8 * E * I2) + (P + F3) * a**3 / (3 * E * I2) + M3 * a**2 / (2 * E * I2)
    t2 = p * a**3 / (6 * E * I2) + (P + F3) * a**2 / (2 * E * I2) + M3 * a / (E * I2)
    d3 = q * a**4 / (8 * E * I3) + Q * a**3 / (3 * E * I3)
    W = (p + q) * a + P + Q
    Y = 2 * a * phi12 + d2 + a * t2 + d3 + W * h / (E * Ap) + wp * h**2 / (2 * E * Ap)

    got = rao_arm.stiffkit_values()
    np.testing.assert_allclose(got["phi12"], phi12, rtol=1e-12)
    np.testing.assert_allclose(got["theta2"], t2, rtol=1e-12)
    np.testing.assert_allclose(got["Y"], Y, rtol=1e-12)
    ex = rao_arm.exact(arm)
    np.testing.assert_allclose([ex["phi12"], ex["theta2"], ex["Y"]], [phi12, t2, Y], rtol=1e-13)


def test_lumped_masses_match_the_beams_totals():
    """The URDF's lumped masses carry the same weight as the distributed beams, so the joint
    bearing (which sees only the shoulder moment's resultant) is loaded alike; the links bend
    less when their weight is lumped at mid-span (a point load at L/2 gives 5/48 PL³/EI at the
    tip instead of 1/8 wL⁴/EI = 6/48 PL³/EI)."""
    robot = stiffkit.load_robot("rao_arm")
    lumped = stiffkit.deflection(robot, [0, 0], gravity="lumped", method="vjm", frame="link2")
    dist = stiffkit.deflection(robot, [0, 0], gravity="distributed", method="vjm", frame="link2")
    np.testing.assert_allclose(lumped.rotation[1], dist.rotation[1], rtol=1e-12)
    hand_l = stiffkit.deflection(robot, [0, 0], gravity="lumped", method="vjm")
    hand_d = stiffkit.deflection(robot, [0, 0], gravity="distributed", method="vjm")
    assert hand_l.translation[2] > hand_d.translation[2]  # lumped drops less


# Rao (2014), IJERA 4(3) pp. 445–448, §II (the equations are not numbered): lines of the seed
# transcript (../shared/seeds/000_1bd4749b4857fca8.txt), verbatim with line breaks as spaces, and
# what they print.
PRINTED_M12 = "𝑀12 = 2𝑎𝑄 + 𝑎𝑃 + 3𝑎2 𝑞 2 + 𝑎2 𝑝 2"            # M12 = 2aQ + aP + 3a²q/2 + a²p/2
PRINTED_BEARING = "ф12 𝐵 = 16𝑀12 𝑑2 ∗ 1 𝑘1 + 1 𝑘2"          # φ12B = 16 M12/d² (1/k1 + 1/k2)
PRINTED_DELTA12 = "𝛿12 = 𝑎3 24𝐸𝐼 8𝑃 + 24𝑄 + 3𝑎𝑝 + 12𝑎𝑞"     # δ12 = a³/24EI (8P + 24Q + 3ap + 12aq)
# the same δ12 before its "⇒": (a³P/3 + a³Q + a⁴p/8 + a⁴q/2)/EI
PRINTED_DELTA12_FIRST = "𝛿12 = 1 𝐸𝐼 𝑎3 𝑃 3 + 𝑎3 𝑄 + 𝑎4 𝑝 8 + 𝑎4 𝑞 2"
PRINTED_DELTA23 = "𝛿23 = 𝑎3 24𝐸𝐼 8𝑄 + 3𝑎𝑞"                   # δ23 = a³/24EI (8Q + 3aq)


def _coefficients(line: str, *symbols: str) -> list[int]:
    """The integer coefficients printed before each symbol (``8𝑃`` -> 8) in a transcript line."""
    return [int(re.search(rf"(\d+){re.escape(sym)}", line).group(1)) for sym in symbols]


def _transcribed(arm):
    """Rao's printed expressions, evaluated from the coefficients read off the transcript lines
    above (not from stiffkit.examples.rao_arm), with link 2's EI for δ12 and link 3's for δ23."""
    a, P, Q, p, q = arm.a, arm.P, arm.Q, arm.p, arm.q
    EI2, EI3 = arm.E * arm.section("link2").Iy, arm.E * arm.section("link3").Iy
    assert _coefficients(PRINTED_M12, "𝑎𝑄", "𝑎2 𝑞") == [2, 3]
    M12 = 2 * a * Q + a * P + 3 * a**2 * q / 2 + a**2 * p / 2
    (factor,) = _coefficients(PRINTED_BEARING, "𝑀12")
    cP, cQ, cp, cq = _coefficients(PRINTED_DELTA12, "𝑃", "𝑄", "𝑎𝑝", "𝑎𝑞")
    dQ, dq = _coefficients(PRINTED_DELTA23, "𝑄", "𝑎𝑞")
    d1 = [int(v) for v in re.findall(r"[𝑃𝑝𝑞] (\d)", PRINTED_DELTA12_FIRST)]  # denominators 3, 8, 2
    return {"factor": factor, "M12": M12,
            "phi12_bearing": factor * M12 / arm.d**2 * (1 / arm.k1 + 1 / arm.k2),
            "delta12": a**3 / (24 * EI2) * (cP * P + cQ * Q + cp * a * p + cq * a * q),
            "delta12_first": (a**3 * P / d1[0] + a**3 * Q + a**4 * p / d1[1] + a**4 * q / d1[2])
            / EI2,
            "delta23": a**3 / (24 * EI3) * (dQ * Q + dq * a * q)}


ARMS = [rao_arm.RaoArm(), rao_arm.RaoArm(a=0.7, h=0.4, P=40.0, Q=15.0, d=0.05, k1=3e8, k2=9e8)]


@pytest.mark.parametrize("arm", ARMS, ids=["bundled", "other"])
def test_printed_formulas_are_the_transcription(arm):
    """``rao_arm.printed`` evaluates what the paper prints: the bearing tilt with the printed
    factor 16, δ12 with the printed 8P + 24Q + 3ap + 12aq (which equals the paper's own first,
    unsimplified form — its algebra is right), δ23 with 8Q + 3aq."""
    tr, pr = _transcribed(arm), rao_arm.printed(arm)
    assert tr["factor"] == 16
    for key in ("M12", "phi12_bearing", "delta12", "delta23"):
        np.testing.assert_allclose(pr[key], tr[key], rtol=1e-13)
    np.testing.assert_allclose(tr["delta12_first"], tr["delta12"], rtol=1e-13)


def test_printed_terms_against_exact_statics():
    """The transcription against statics written out here: a couple M on two radial bearings
    k1, k2 at spacing d loads each with M/d, which tilt the shaft by (M/d)(1/k1 + 1/k2)/d — the
    printed bearing term is 16 times that; with Q alone (weightless links) link 2 carries Q and
    the moment Q a at its end, δ = Q a³/3EI + Q a·a²/2EI = 5/6 Q a³/EI — the printed 24Q/24
    = Q a³/EI is 6/5 (1.2x) of it; with q alone the printed 12 a q/24 = q a⁴/2EI is 6/7 of
    (1/3 + 1/4) q a⁴/EI; δ23 = Q a³/3EI + q a⁴/8EI exactly."""
    arm = rao_arm.RaoArm()
    tr = _transcribed(arm)
    M = tr["M12"]
    exact_tilt = (M / arm.d) * (1 / arm.k1 + 1 / arm.k2) / arm.d
    np.testing.assert_allclose(tr["phi12_bearing"] / exact_tilt, 16.0, rtol=1e-13)
    np.testing.assert_allclose(rao_arm.exact(arm)["phi12_bearing"], exact_tilt, rtol=1e-13)
    EI2 = arm.E * arm.section("link2").Iy
    only_q_end = rao_arm.RaoArm(P=0.0, Q=100.0, density=1e-9)
    a, Q = only_q_end.a, only_q_end.Q
    exact_q = Q * a**3 / (3 * EI2) + Q * a * a**2 / (2 * EI2)
    np.testing.assert_allclose(_transcribed(only_q_end)["delta12"] / exact_q, 1.2, rtol=1e-6)
    np.testing.assert_allclose(rao_arm.exact(only_q_end)["delta2"], exact_q, rtol=1e-6)
    cq = _coefficients(PRINTED_DELTA12, "𝑎𝑞")[0] / 24
    assert abs(cq / (1 / 3 + 1 / 4) - 6 / 7) < 1e-15
    EI3 = arm.E * arm.section("link3").Iy
    np.testing.assert_allclose(tr["delta23"], arm.Q * arm.a**3 / (3 * EI3)
                               + arm.q * arm.a**4 / (8 * EI3), rtol=1e-13)


def test_bundled_files_are_generated():
    """urdf/rao_arm.* are exactly what the generator writes for the default arm."""
    d = stiffkit.sources.bundled_dir()
    assert (d / "rao_arm.urdf").read_text() == rao_arm.urdf(rao_arm.RaoArm())
    assert (d / "rao_arm.stiffness.toml").read_text() == rao_arm.spec_toml(rao_arm.RaoArm())
    with pytest.raises(stiffkit.InputError, match="RaoArm.a"):
        rao_arm.RaoArm(a=-1.0)
