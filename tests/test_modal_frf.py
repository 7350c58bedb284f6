"""Tool-point frequency response and damping.

Independent sources: the damped equations of motion solved directly,
``H(ω) = J (K − ω² M + i ω C)⁻¹ Jᵀ`` with Rayleigh ``C = α M + β K`` written here (modal
superposition is exact for proportional damping); the one-DoF oscillator's closed forms
(peak ``1/(2ζ√(1−ζ²) k)`` at ``ω_n √(1−2ζ²)``); ``H(0)`` = the static compliance of
:func:`stiffkit.cartesian_stiffness`.
"""

import numpy as np
import pinocchio as pin
import pytest
from modal_robots import pendulum

import stiffkit
from stiffkit.errors import InputError, SpecError
from stiffkit.modal import frequency_grid, modal

UR5_Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def test_static_limit_is_the_static_compliance(ur5):
    """H(0) equals the method's static compliance (the modes plus the residual), for joints,
    vjm and msa, with beams carrying mass too."""
    for method, kw in (("joints", {}), ("vjm", {}), ("msa", {}),
                       ("vjm", {"mass": "beams"})):
        r = modal(ur5, UR5_Q, method=method, damping=0.03, **kw)
        H = r.frequency_response([0.0, 1e-6])
        C = stiffkit.cartesian_stiffness(ur5, UR5_Q, method=method).compliance
        np.testing.assert_allclose(H.receptance[0].real, C, atol=1e-10 * np.abs(C).max())
        np.testing.assert_array_equal(H.receptance[0].imag, 0.0)
        np.testing.assert_allclose(H.static_compliance, C, atol=1e-10 * np.abs(C).max())


def test_rayleigh_damping_equals_the_direct_solution(ur5):
    """Method joints with C = αM + βK: the modal FRF equals J (K − ω²M + iωC)⁻¹ Jᵀ solved
    directly with pin.crba's M (ζ_r = α/(2ω_r) + βω_r/2)."""
    alpha, beta = 3.0, 2.0e-5
    r = modal(ur5, UR5_Q, damping={"alpha": alpha, "beta": beta})
    np.testing.assert_allclose(r.damping_ratios, alpha / (2 * r.angular_frequencies)
                               + beta * r.angular_frequencies / 2, rtol=1e-14)
    f = np.array([0.0, 5.0, r.frequencies[0], 33.3, r.frequencies[3], 400.0])
    H = r.frequency_response(f).receptance
    M = pin.crba(ur5.model, ur5.model.createData(), UR5_Q)
    M = np.triu(M) + np.triu(M, 1).T
    K = np.diag(ur5.joint_stiffness)
    J = stiffkit.KinematicState(ur5, UR5_Q).frame_jacobian("tool0")
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        direct = J @ np.linalg.solve(K - w * w * M + 1j * w * (alpha * M + beta * K), J.T)
        np.testing.assert_allclose(H[k], direct, rtol=1e-9, atol=1e-12 * np.abs(direct).max())


def test_mass_proportional_damping_with_massless_directions(ur5):
    """vjm (massless beam pieces condensed into the residual) against the direct damped solve
    over all virtual coordinates with C = α M: equal."""
    alpha = 4.0
    r = modal(ur5, UR5_Q, method="vjm", damping={"alpha": alpha})
    assert r.n_massless > 0
    s = r.details["system"]
    K, M = np.linalg.inv(s.F), s.M
    J = s.G @ K  # the tool Jacobian J_z (G = J F)
    f = np.array([0.0, 12.0, r.frequencies[1], 250.0])
    H = r.frequency_response(f).receptance
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        direct = J @ np.linalg.solve(K - w * w * M + 1j * w * alpha * M, J.T)
        np.testing.assert_allclose(H[k], direct, rtol=1e-8, atol=1e-11 * np.abs(direct).max())


def test_one_dof_resonance_peak():
    """A pendulum is a one-DoF oscillator at the tool: |H| peaks at ω_n √(1 − 2ζ²) with
    1 / (2ζ √(1 − ζ²) k_t), k_t = 1 / C the tool stiffness along the motion; the dynamic
    stiffness 1/|H| is its inverse."""
    zeta = 0.05
    robot = pendulum(2.0e4, 3.0, 0.4, 0.05)
    r = modal(robot, [0.0], damping=zeta)
    fn = r.frequencies[0]
    f = np.linspace(0.8 * fn, 1.2 * fn, 200001)
    resp = r.frequency_response(f)
    d = int(np.argmax(np.abs(r.tool_shapes[:3, 0])))
    k_t = 1.0 / r.static_compliance[d, d]
    peak = np.max(resp.magnitude(d))
    np.testing.assert_allclose(peak, 1 / (2 * zeta * np.sqrt(1 - zeta**2) * k_t), rtol=1e-9)
    np.testing.assert_allclose(f[np.argmax(resp.magnitude(d))], fn * np.sqrt(1 - 2 * zeta**2),
                               rtol=1e-5)
    kmin, fmin = resp.min_dynamic_stiffness(d)
    assert kmin == pytest.approx(1 / peak) and fmin == f[np.argmax(resp.magnitude(d))]
    np.testing.assert_allclose(resp.phase(d)[[0, -1]], [-np.degrees(np.arctan2(
        2 * zeta * 0.8, 1 - 0.64)), -180 + np.degrees(np.arctan2(2 * zeta * 1.2, 1.44 - 1))],
        rtol=1e-6)


def test_damping_forms_and_spec():
    """One ratio, a list (the last repeats), Rayleigh; the spec's [damping] is the default and
    damping= overrides it."""
    robot = stiffkit.load_robot("fanuc_r2000ic")
    q = np.radians([10.0, -20.0, 15.0, 30.0, -40.0, 25.0])
    assert modal(robot, q).damping_ratios is None
    np.testing.assert_array_equal(modal(robot, q, damping=0.04).damping_ratios, [0.04] * 6)
    np.testing.assert_array_equal(modal(robot, q, damping=[0.02, 0.03]).damping_ratios,
                                  [0.02, 0.03, 0.03, 0.03, 0.03, 0.03])
    spec = robot.spec
    with_d = robot.with_spec(stiffkit.StiffnessSpec.from_toml(
        "[damping]\nratio = [0.01, 0.02, 0.05]\n[tip]\nframe = 'tool'\n" + "".join(
            f"[joints.{n}]\nstiffness = {j.stiffness}\n" for n, j in spec.joints.items())))
    np.testing.assert_array_equal(modal(with_d, q).damping_ratios, [0.01, 0.02] + [0.05] * 4)
    np.testing.assert_array_equal(modal(with_d, q, damping=0.1).damping_ratios, [0.1] * 6)
    assert with_d.spec.damping.to_dict() == {"ratio": [0.01, 0.02, 0.05]}
    from stiffkit.maps.recipe import spec_document

    assert stiffkit.StiffnessSpec.from_dict(spec_document(with_d.spec)).damping == \
        with_d.spec.damping


@pytest.mark.parametrize("bad", [0.0, -0.01, 1.0, 5, float("nan"), [], [0.02, 0.0], True,
                                 {"alpha": -1.0}, {"alpha": 0.0, "beta": 0.0},
                                 {"ratio": 0.02, "alpha": 1.0}, {"gamma": 1.0}])
def test_bad_damping(bad):
    """A zero, negative or ≥ 1 ratio, an empty list, negative or all-zero Rayleigh
    coefficients, a mix, unknown keys: one-line InputError naming the value."""
    robot = pendulum(2.0e4, 3.0, 0.4, 0.05)
    with pytest.raises(InputError, match="damping"):
        modal(robot, [0.0], damping=bad)


def test_bad_spec_damping():
    with pytest.raises(SpecError, match=r"damping.ratio: 0 is not a damping ratio"):
        stiffkit.StiffnessSpec.from_toml("[damping]\nratio = 0\n")
    with pytest.raises(SpecError, match="unknown key"):
        stiffkit.StiffnessSpec.from_toml("[damping]\nzeta = 0.02\n")


@pytest.mark.parametrize("lo,hi", [(10.0, 5.0), (-1.0, 5.0), (5.0, 5.0), (0.0, 10.0),
                                   (float("nan"), 3.0), ("a", 3.0)])
def test_bad_frequency_range(lo, hi):
    """Empty, negative, non-finite ranges (and 0 on a log scale): InputError."""
    with pytest.raises(InputError, match="frequency range"):
        frequency_grid(lo, hi)


def test_frequency_response_needs_damping_and_frequencies():
    r = modal(pendulum(2.0e4, 3.0, 0.4, 0.05), [0.0])
    with pytest.raises(InputError, match="needs damping"):
        r.frequency_response([1.0, 2.0])
    with pytest.raises(InputError, match="non-empty"):
        r.frequency_response([], damping=0.02)
    with pytest.raises(InputError, match=">= 0 Hz"):
        r.frequency_response([-1.0, 2.0], damping=0.02)
    assert r.frequency_response(fmin=1, fmax=100, n=50, damping=0.02).frequencies.size == 50
    np.testing.assert_allclose(frequency_grid(1, 100, 3), [1, 10, 100])
    np.testing.assert_allclose(frequency_grid(0, 100, 3, log=False), [0, 50, 100])


def test_bode_plot(tmp_path, ur5):
    """Bode plot (magnitude and phase) and dynamic stiffness; the axes state the units."""
    import matplotlib

    matplotlib.use("Agg")
    r = modal(ur5, UR5_Q, method="vjm", damping=0.03)
    H = r.frequency_response(fmin=2, fmax=2000, n=300)
    fig = H.plot(("x", "z", ("x", "z")))
    ax_m, ax_p = fig.axes
    assert "[m/N]" in ax_m.get_ylabel() and "phase [deg]" == ax_p.get_ylabel()
    assert ax_p.get_xlabel() == "frequency [Hz]"
    fig.savefig(tmp_path / "bode.png")
    fig2 = H.plot(("z",), stiffness=True)
    assert "N/m" in fig2.axes[0].get_ylabel()
    d = H.to_dict()
    assert len(d["receptance_real"]) == 300 and d["units"].startswith("m/N")
