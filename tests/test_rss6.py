"""The bundled 6-RSS of Gonçalves et al. (2016) §3.2: the model, its loop closures, the
symmetry Table V shows, two constructions independent of the URDF/spec pipeline (a closed form
and a hand-built msa structure), reciprocity, and Table V itself."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import stiffkit
from stiffkit import msa
from stiffkit.examples import rss6
from stiffkit.state import KinematicState

ROOT = Path(__file__).resolve().parents[1]
L, D, E, G, S = 0.3, 0.005, 2.0e11, 0.8e11, 0.038  # paper §3.2.3: m, m, Pa, Pa; S = 0.076/2 m
A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
LEGS = range(1, 7)


def _robot(p: rss6.RSS6) -> stiffkit.Robot:
    return stiffkit.load_robot(rss6.urdf(p), stiffkit.StiffnessSpec.from_toml(rss6.spec_toml(p)))


def _compliance(robot) -> np.ndarray:
    return stiffkit.cartesian_stiffness(robot, np.zeros(robot.nq), method="msa").compliance


@pytest.fixture(scope="module")
def bundled():
    return stiffkit.load_robot("rss6")


@pytest.fixture(scope="module")
def generic():
    """The same robot with the base pairs at c = 0.15 m instead of the home pose's c = L: the
    forearms are then oblique, the compliance has off-diagonal terms and the symmetry tests
    bite."""
    return _robot(rss6.RSS6(base_offset=0.15))


@pytest.fixture(scope="module")
def welded(bundled):
    """The bundled tree with every joint rigid and weld closures: a welded frame."""
    spec = bundled.spec
    return bundled.with_spec(stiffkit.StiffnessSpec(
        {n: stiffkit.JointSpec(n, "inf") for n in spec.joints}, spec.links, spec.materials,
        spec.tip, tuple(stiffkit.spec.Closure(c.frame_a, c.frame_b, "weld")
                        for c in spec.closures)))


def _symmetry() -> np.ndarray:
    """blockdiag(R₃, R₃), R₃ the 120° rotation about (1, 1, 1): x → y → z → x."""
    R = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return np.kron(np.eye(2), R)


def test_bundled_files_equal_the_generator():
    """urdf/rss6.* are exactly stiffkit.examples.rss6's output (the generator is the source)."""
    d = ROOT / "urdf"
    assert (d / "rss6.urdf").read_text(encoding="utf-8") == rss6.urdf()
    assert (d / "rss6.stiffness.toml").read_text(encoding="utf-8") == rss6.spec_toml()


def test_model(bundled):
    """Six legs R–U–forearm plus leg 1's three S revolutes: 6 + 12 + 3 joints; R joints
    blocked, passive ones at the stand-in spring; twelve 5 mm beams of 0.3 m; five spherical
    closures; results at the platform centre (the paper's node 4)."""
    assert "rss6" in stiffkit.bundled_models()
    assert bundled.nv == 21 and bundled.tip_frame == "platform_centre"
    k = dict(zip(bundled.joint_names, bundled.joint_stiffness, strict=True))
    assert all(k[f"leg{i}_r"] == math.inf for i in LEGS)
    passive = [f"leg{i}_u{j}" for i in LEGS for j in (1, 2)] + [f"leg1_s{j}" for j in (1, 2, 3)]
    assert sorted(passive + [f"leg{i}_r" for i in LEGS]) == sorted(bundled.joint_names)
    assert all(k[n] == rss6.RSS6().free_stiffness for n in passive)
    links = bundled.spec.links
    assert sorted(links) == sorted(f"leg{i}_{b}" for i in LEGS for b in ("arm", "forearm"))
    for ls in links.values():
        assert ls.section.dimensions == {"diameter": D}
        assert (ls.material.E, ls.material.G) == (E, G)
        np.testing.assert_allclose(np.linalg.norm(np.diff(ls.points, axis=0)), L, rtol=1e-15)
    assert [c.type for c in bundled.spec.closures] == ["spherical"] * 5


@pytest.mark.parametrize("which", ["bundled", "generic"])
def test_loops_close_at_q0(which, request):
    """Pinocchio's forward kinematics at q = 0: every closure's frames coincide to 1e-12 m,
    arms and forearms are 0.3 m, |b1b2| = |p1p2| = 0.076 m (paper §3.2.3), and the platform
    centre lies on the symmetry axis (1, 1, 1)."""
    robot = request.getfixturevalue(which)
    st = KinematicState(robot, np.zeros(robot.nq))
    for c in robot.spec.closures:
        gap = st.frame_placement(c.frame_a).translation - st.frame_placement(c.frame_b).translation
        assert np.linalg.norm(gap) < 1e-12
    b, a, p = _leg_points(robot, st)
    np.testing.assert_allclose(np.linalg.norm(a - b, axis=1), L, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(p - a, axis=1), L, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(b[0::2] - b[1::2], axis=1), 2 * S, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(p[0::2] - p[1::2], axis=1), 2 * S, rtol=1e-13)
    h = st.frame_placement("platform_centre").translation
    np.testing.assert_allclose(h, h[0], rtol=1e-14)


def _leg_points(robot, st):
    """R centres b, arm tips a, platform S points p from forward kinematics, (6, 3) each [m]."""
    b = np.array([st.joint_placement(robot.joint(f"leg{i}_r").id).translation for i in LEGS])
    a = np.array([st.joint_placement(robot.joint(f"leg{i}_u1").id).translation for i in LEGS])
    p = np.array([st.frame_placement(f"platform_p{i}").translation for i in LEGS])
    return b, a, p


@pytest.mark.parametrize("which", ["bundled", "generic", "welded"])
def test_full_rank_positive_definite(which, request):
    """A structure of six legs on a rigid platform holds all six DOFs: rank 6, C = Cᵀ > 0."""
    r = stiffkit.cartesian_stiffness(request.getfixturevalue(which), np.zeros(21),
                                     method="msa")
    assert r.rank == 6
    assert np.linalg.eigvalsh(r.compliance).min() > 0
    np.testing.assert_allclose(r.stiffness @ r.compliance, np.eye(6), atol=1e-9)


def test_home_pose_closed_form(bundled):
    """At the home pose every forearm is normal to its arm and lies along a cube edge; each
    S–S forearm is a two-force member on a cantilever arm, so a pair of legs k gives
    2k along its forearm and 2k s² about the pair axis normal to it:
    C = diag(I/2k, I/(2k s²)), k = 1/(L³/3EI + L/EA) (Euler–Bernoulli cantilever in series
    with the forearm's axial compliance)."""
    k = 1.0 / (L**3 / (3 * E * I) + L / (E * A))
    expected = np.diag([1 / (2 * k)] * 3 + [1 / (2 * k * S**2)] * 3)
    C = _compliance(bundled)
    np.testing.assert_allclose(C, expected, rtol=1e-9, atol=1e-9 * 1 / (2 * k))


def _line_wrench_compliance(robot) -> np.ndarray:
    """K = Σ k_i ŝ_i ŝ_iᵀ at the platform centre from forward-kinematics points only:
    ŝ_i = [n_i; (p_i − H) × n_i], k_i = 1/(n_iᵀ C_a n_i + L/EA),
    C_a = (L³/3EI)(I − t tᵀ) + (L/EA) t tᵀ (cantilever arm along t)."""
    st = KinematicState(robot, np.zeros(robot.nq))
    b, a, p = _leg_points(robot, st)
    H = st.frame_placement("platform_centre").translation
    K = np.zeros((6, 6))
    for i in range(6):
        t = (a[i] - b[i]) / L
        n = (p[i] - a[i]) / L
        Ca = L**3 / (3 * E * I) * (np.eye(3) - np.outer(t, t)) + L / (E * A) * np.outer(t, t)
        s = np.concatenate([n, np.cross(p[i] - H, n)])
        K += np.outer(s, s) / (n @ Ca @ n + L / (E * A))
    return np.linalg.inv(K)


@pytest.mark.parametrize("which", ["bundled", "generic"])
def test_two_force_member_closed_form(which, request):
    """The msa compliance of the URDF + closures model equals the screw-theory closed form
    (S–S forearms carry axial force only) to 1e-9; the 1e-12 N·m/rad stand-in springs of the
    passive joints are far below that."""
    robot = request.getfixturevalue(which)
    ref = _line_wrench_compliance(robot)
    np.testing.assert_allclose(_compliance(robot), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize("which", ["bundled", "generic", "welded"])
def test_symmetry_120_degrees_about_the_diagonal(which, request):
    """R₃ (x → y → z) maps the robot onto itself and fixes the platform centre, so a wrench
    T w gives the displacement T δx: T C Tᵀ = C. Every 3×3 block then commutes with R₃ and is
    circulant; the symmetric blocks C_tt and C_rr (reciprocity) have one diagonal and one
    off-diagonal value. That is Table V's pattern: the same δ along the applied axis for
    Fx, Fy, Fz, and δy = δz under Fx."""
    C = _compliance(request.getfixturevalue(which))
    T = _symmetry()
    scale = np.abs(C).max()
    np.testing.assert_allclose(T @ C @ T.T, C, rtol=0, atol=1e-9 * scale)
    for block in (C[:3, :3], C[3:, 3:]):
        np.testing.assert_allclose(np.diag(block), block[0, 0], rtol=1e-9)
        off = block[~np.eye(3, dtype=bool)]
        np.testing.assert_allclose(off, block[0, 1], rtol=1e-9, atol=1e-9 * scale)
    Crt = C[3:, :3]  # rotation per force: circulant, Crt[i, j] = Crt[i+1, j+1]
    np.testing.assert_allclose(Crt, np.roll(np.roll(Crt, 1, axis=0), 1, axis=1), atol=1e-9 * scale)


@pytest.mark.parametrize("which", ["bundled", "generic"])
def test_parallelogram_pairs_decouple(which, request):
    """With free S joints the two legs of a pair are parallel line wrenches at ±s e_k from the
    centre, with equal stiffness, so their force–moment cross terms cancel: no rotation under
    a force at the centre (C_rt = 0), whatever the base offset."""
    C = _compliance(request.getfixturevalue(which))
    np.testing.assert_allclose(C[3:, :3], 0.0, atol=1e-9 * np.abs(C).max())


def test_reciprocity_and_superposition(bundled, generic, rng):
    """Maxwell–Betti: two separate msa load solves (not the symmetrised compliance) satisfy
    w₂ᵀ δx₁ = w₁ᵀ δx₂; the deflection under w is C w; the work wᵀ δx is positive."""
    for robot in (bundled, generic):
        q = np.zeros(robot.nq)
        w1, w2 = rng.normal(size=6), rng.normal(size=6)
        d1 = stiffkit.deflection(robot, q, w1, method="msa").displacement
        d2 = stiffkit.deflection(robot, q, w2, method="msa").displacement
        work = abs(w1 @ d1) + abs(w2 @ d2)
        assert w1 @ d1 > 0 and w2 @ d2 > 0
        assert abs(w2 @ d1 - w1 @ d2) <= 1e-9 * work
        C = _compliance(robot)
        np.testing.assert_allclose(d1, C @ w1, rtol=1e-9, atol=1e-9 * np.abs(d1).max())


def _hand_built(c: float):
    """The 6-RSS written directly as an msa.Structure (no URDF, no spec, no generator): each
    leg clamped at b, arm beam to a, a spherical joint at a, forearm beam to p, and at p a
    universal joint (spin about the forearm locked) onto a rigid platform node at H — the spin
    is blocked at the platform end here, at the arm end in the URDF model."""
    h = (c + L + math.sqrt((c + L) ** 2 - 3 * c * c)) / 3  # 3h² − 2(c + L)h + c² = 0
    H = np.full(3, h)
    nodes, elements, joints, supports, rigid = [H], [], [], [], []

    def node(x):
        nodes.append(np.array(x, dtype=float))
        return len(nodes) - 1

    for k in range(3):
        ek, enext = np.eye(3)[k], np.eye(3)[(k + 1) % 3]
        for sigma in (-S, S):
            b, a, p = (c + sigma) * ek, (c + sigma) * ek + L * enext, H + sigma * ek
            nb, na1, na2, np1, np2 = node(b), node(a), node(a), node(p), node(p)
            supports.append(msa.Support(nb))
            elements += [(nb, na1), (na2, np1)]
            joints.append(msa.Joint(na1, na2, "spherical"))
            frame = msa.frame_from_axis(p - a)
            joints.append(msa.Joint(np1, np2, "spherical", frame=frame,
                                    spring=[0.0, 0.0, np.inf]))
            rigid.append((0, np2))
    rods = msa.FrameElements(np.array(elements), E=E, G=G, A=A, Iy=I, Iz=I, J=2 * I)
    return msa.Structure(np.array(nodes), rods, joints=tuple(joints), supports=tuple(supports),
                         rigid_links=tuple(rigid))


@pytest.mark.parametrize("which, c", [("bundled", L), ("generic", 0.15)])
def test_hand_built_structure(which, c, request):
    """Second construction: the URDF tree + spec closures (with stand-in springs) against a
    structure written by hand with exactly free joints, and against the generator's own
    ``rss6.structure`` (spin blocked at the other end), all to 1e-9."""
    C = _compliance(request.getfixturevalue(which))
    ref = msa.Analysis(_hand_built(c)).node_compliance(0)
    scale = np.abs(ref).max()
    np.testing.assert_allclose(C, ref, rtol=1e-9, atol=1e-9 * scale)
    st, centre = rss6.structure(rss6.RSS6(base_offset=c))
    np.testing.assert_allclose(msa.Analysis(st).node_compliance(centre), ref, rtol=1e-9,
                               atol=1e-9 * scale)


def test_welded_robot_equals_welded_structure(welded):
    """Weld closures and rigid tree joints through the robot pipeline give the same welded
    frame as ``rss6.structure(s_joints="weld")`` built directly, to 1e-9."""
    st, centre = rss6.structure(s_joints="weld")
    ref = msa.Analysis(st).node_compliance(centre)
    np.testing.assert_allclose(_compliance(welded), ref, rtol=1e-9,
                               atol=1e-9 * np.abs(ref).max())


def test_table_v_transcription_is_consistent():
    """The transcribed Table V (both columns) obeys the paper's own symmetry and superposition
    to its printed rounding (1e-6 m, 1e-6 rad): the F_y row is the F_x row mapped by R₃, the
    F_z row is the F_y row mapped by R₃, and (10, 10, 10) is the sum of the three."""
    T = _symmetry()
    rows = [rss6.TABLE_V[k] for k in ("F=(10,0,0)", "F=(0,10,0)", "F=(0,0,10)", "F=(10,10,10)")]
    for col in ("MSA", "FEA"):
        x, y, z, xyz = (np.array(r[col]) for r in rows)
        np.testing.assert_array_equal(T @ x, y)
        np.testing.assert_array_equal(T @ y, z)
        np.testing.assert_allclose(x + y + z, xyz, rtol=0, atol=1.5e-6)


def test_table_v_is_a_welded_frame():
    """Gonçalves et al. (2016) Table V, MSA column: reproduced to every printed digit (half a
    unit of the sixth decimal) by the paper's 19-node, 18-element frame at the bundled
    geometry — arm–forearm and forearm–platform nodes shared (welded), platform of the same
    5 mm rods. The FEA column is within 1.6 % of it. (The bundled model, with the free S
    joints of eq. 57, is 3.4 times softer along the load: see notebooks/validation_rss6.)"""
    st, centre = rss6.structure(s_joints="weld", platform="rods")
    C = msa.Analysis(st).node_compliance(centre)
    for row in rss6.TABLE_V.values():
        d = C @ np.concatenate([row["force"], np.zeros(3)])
        np.testing.assert_allclose(d, row["MSA"], rtol=0, atol=5e-7)
        np.testing.assert_allclose(row["FEA"], d, rtol=0.016)


def _worst_table_v_miss(p=None, **kwargs) -> float:
    """Largest |computed - Table V MSA| over all rows and components [m, rad]."""
    st, centre = rss6.structure(rss6.RSS6() if p is None else p, **kwargs)
    C = msa.Analysis(st).node_compliance(centre)
    return max(np.abs(C @ np.concatenate([row["force"], np.zeros(3)]) - row["MSA"]).max()
               for row in rss6.TABLE_V.values())


@pytest.mark.parametrize(
    "params, kwargs",
    [(rss6.RSS6(base_offset=L - 1e-4), dict(s_joints="weld", platform="rods")),
     (rss6.RSS6(base_offset=L + 1e-4), dict(s_joints="weld", platform="rods")),
     (rss6.RSS6(base_offset=0.15), dict(s_joints="weld", platform="rods")),
     (rss6.RSS6(), dict(s_joints="weld", platform="rigid")),
     (rss6.RSS6(), dict(s_joints="spherical", platform="rods")),
     (rss6.RSS6(), dict(s_joints="spherical", platform="rigid"))],
    ids=["c=L-0.1mm", "c=L+0.1mm", "c=0.15m", "rigid platform", "free S, rods", "free S, rigid"],
)
def test_only_the_chosen_frame_matches_table_v(params, kwargs):
    """The three choices made by comparing with Table V (c = L, welded S joints, rod platform)
    are each necessary: changing any one of them misses some component of Gonçalves et al.
    (2016) Table V by more than two printed units (1e-6), while the chosen frame is within half
    a unit (test_table_v_is_a_welded_frame)."""
    assert _worst_table_v_miss(params, **kwargs) > 2e-6


def test_table_vi_transcription():
    """Gonçalves et al. (2016) Table VI as transcribed: its error column is |measured - MSA| /
    MSA to the printed rounding in 11 of 12 rows (node 5 under P2 prints 1.7 % where the
    columns give 1.59 %), every error is below the 9 % the paper states, and its MSA column is
    linear in the load (P1 : P2 : P3) except node 3 under P3 (3.438 mm printed, 3.096 mm —
    node 5's value — from linearity)."""
    loads = np.array(rss6.TABLE_VI_LOADS)
    off = []
    for node, row in rss6.TABLE_VI.items():
        msa_mm, meas = np.array(row["MSA"]), np.array(row["measured"])
        error = 100 * np.abs(meas - msa_mm) / msa_mm
        assert error.max() < 9.0
        for k, printed in enumerate(row["error_percent"]):
            decimals = len(str(printed).split(".")[1]) if "." in str(printed) else 0
            if abs(error[k] - printed) > 0.5 * 10.0**-decimals + 1e-12:
                off.append((node, k))
        linear = msa_mm[0] * loads / loads[0]
        if node != 3:
            np.testing.assert_allclose(msa_mm, linear, atol=1.5e-3)
    assert off == [(5, 1)]
    np.testing.assert_allclose(rss6.TABLE_VI[3]["MSA"][2], 3.438)
    assert abs(rss6.TABLE_VI[3]["MSA"][0] * loads[2] / loads[0] - 3.096) < 1e-3
