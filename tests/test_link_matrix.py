"""A link's compliance given as a 6x6 matrix between two frames (a CAD/FEA export,
stiffkit.link_matrix): the same beam given by its section, a stiff coupled CAD-style matrix
against the series sum written out here with Pinocchio's placements, and the validation."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest
from spatial_arm import SPEC, URDF

import stiffkit

TUBE = 'section = { shape = "tube", outer_diameter = 0.04, wall = 0.004 }'


def _skew(p):
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def _adjoint(R, p):
    """Twist transform [[R, [p]× R], [0, R]] of a frame at p with axes R (written out)."""
    X = np.zeros((6, 6))
    X[:3, :3] = X[3:, 3:] = R
    X[:3, 3:] = _skew(p) @ R
    return X


def _spec_text(l3: str) -> str:
    """The spatial arm's spec with tube sections everywhere except link l3, given by ``l3``
    (msa turns non-circular sections by its own rule in this version: keep them off the
    comparison with msa)."""
    text = re.sub(r"section = \{[^}]*\}", TUBE, SPEC).replace("shear = true", "")
    head, tail = text.split("[links.l3]")
    tail = tail.split("[links.l4]")[1]
    return head + "[links.l3]\n" + l3 + "\n[links.l4]" + tail


RECT = ('material = "steel"\nsection = { shape = "rectangle", width = 0.03, height = 0.05 }\n'
        "y_axis = [0, 0.6, 0.8]\n")


def _beam_matrix_mm(robot):
    """Link l3 (a steel rectangle beam from its origin to joint j4's origin) as the matrix an
    FEA of it would export: compliance of its loaded end (j4's origin) relative to its clamp
    (its origin), in mm and N, expressed in the link frame l3 (origin at the clamp). Written
    out: the cantilever matrix (L/EA, L³/3EI, L²/2EI, L/EI, L/GJ) in beam axes (x along the
    link, y the spec's y_axis made normal to it), moved to l3 by the adjoint."""
    ls = robot.spec.links["l3"]
    sec, E, G = ls.section, ls.material.E, ls.material.G
    b = np.array(robot.model.jointPlacements[robot.model.getJointId("j4")].translation)
    L = np.linalg.norm(b)
    x = b / L
    y = ls.y_axis - np.dot(ls.y_axis, x) * x
    y /= np.linalg.norm(y)
    R = np.column_stack([x, y, np.cross(x, y)])
    C = np.diag([L / (E * sec.area), L**3 / (3 * E * sec.Iz), L**3 / (3 * E * sec.Iy),
                 L / (G * sec.J), L / (E * sec.Iy), L / (E * sec.Iz)])
    C[1, 5] = C[5, 1] = L**2 / (2 * E * sec.Iz)
    C[2, 4] = C[4, 2] = -(L**2) / (2 * E * sec.Iy)
    X = _adjoint(R, b)  # beam-end frame → l3 (identity placement in its joint frame)
    C_si = X @ C @ X.T
    disp = np.r_[1e-3, 1e-3, 1e-3, 1, 1, 1]  # one mm, one rad in SI
    load = np.r_[1, 1, 1, 1e-3, 1e-3, 1e-3]  # one N, one N·mm
    return C_si * load[None, :] / disp[:, None]


def _rows(M) -> str:
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in M) + "]"


@pytest.mark.parametrize("kind", ["compliance", "stiffness"])
def test_matrix_equals_the_same_beam_given_by_its_section(kind, rng):
    """Link l3 of the spatial arm as a rectangle section, and as that beam's exported 6x6
    (mm-N, expressed at the clamp, loaded at the next joint): vjm and components agree to
    1e-12, msa with the matrix agrees with vjm to 1e-9 (its solver's round-off), in both
    reference frames, at random poses, at the tool and at frames before and after the link."""
    beam = stiffkit.load_robot(URDF, stiffkit.StiffnessSpec.from_toml(_spec_text(RECT)))
    M = _beam_matrix_mm(beam)
    if kind == "stiffness":
        M = np.linalg.inv(M)  # [N/mm, N/rad; N·mm/mm, N·mm/rad]
    l3 = (f'[links.l3.matrix]\n{kind} = {_rows(M)}\nloaded = "j4"\nexpressed_in = "l3"\n'
          'units = "mm-N"\n')
    matrix = stiffkit.load_robot(URDF, stiffkit.StiffnessSpec.from_toml(_spec_text(l3)))
    for _ in range(4):
        # the prismatic j3 slides outwards only: msa here rides a retracted prismatic child on
        # its moved origin (fixed separately, with the msa section rule)
        q = rng.uniform([-2, -2, 0.0, -2], [2, 2, 0.2, 2])
        for frame in ("tool", "l4", "l3", "l2"):
            for rf in ("LOCAL_WORLD_ALIGNED", "LOCAL"):
                ref = stiffkit.cartesian_stiffness(beam, q, method="vjm", frame=frame,
                                                   reference_frame=rf).compliance
                tol = np.abs(ref).max()
                for method, rtol in (("vjm", 1e-12), ("components", 1e-12), ("msa", 1e-9)):
                    got = stiffkit.cartesian_stiffness(matrix, q, method=method, frame=frame,
                                                       reference_frame=rf).compliance
                    np.testing.assert_allclose(got, ref, rtol=rtol, atol=rtol * tol)


def _cad_stiffness(rng, diag):
    """A stiff, coupled, non-diagonal PD stiffness with the diagonal ``diag``."""
    A = rng.normal(size=(6, 6))
    G = A @ A.T + 1.0 * np.eye(6)
    d = 1.0 / np.sqrt(np.diag(G))
    G = d[:, None] * G * d[None, :]  # correlation-like, off-diagonals up to ~0.9
    s = np.sqrt(diag)
    return s[:, None] * G * s[None, :]


def _ur5_cad(rng):
    K_upper = _cad_stiffness(rng, np.array([4e4, 3e4, 9e4, 6e8, 4e8, 3e8]))  # N/mm, N·mm/rad
    C_fore = np.linalg.inv(_cad_stiffness(rng, np.array([2e7, 1.5e7, 5e7, 2e5, 1.5e5, 1e5])))
    text = "\n".join(f"[joints.{n}]\nstiffness = {k}" for n, k in (
        ("shoulder_pan_joint", 1.2e5), ("shoulder_lift_joint", 1.2e5), ("elbow_joint", 6e4),
        ("wrist_1_joint", 1.5e4), ("wrist_2_joint", 1.5e4), ("wrist_3_joint", 1.5e4)))
    text += f"""
[links.upper_arm_link.matrix]
stiffness = {_rows(K_upper)}
loaded = "elbow_joint"
expressed_in = "upper_arm_link"
units = "mm-N"
[links.forearm_link.matrix]
compliance = {_rows(C_fore)}
clamped = "forearm_link"
loaded = "wrist_1_joint"
[tip]
frame = "tool0"
"""
    robot = stiffkit.load_robot("ur5", stiffkit.StiffnessSpec.from_toml(text))
    mm = np.r_[1e-3, 1e-3, 1e-3, 1, 1, 1]
    nmm = np.r_[1, 1, 1, 1e-3, 1e-3, 1e-3]
    C_upper = mm[:, None] * np.linalg.inv(K_upper) / nmm[None, :]  # SI, at upper_arm_link
    return robot, C_upper, C_fore


def test_cad_matrix_is_the_series_sum(rng):
    """UR5 with joint springs and two CAD-style link matrices (stiff, coupled, non-diagonal; the
    upper arm a stiffness in mm-N expressed at its own origin, the forearm an SI compliance at
    the wrist joint): C = J K⁻¹ Jᵀ + Σ_l Ad_l C_l Ad_lᵀ, with J Pinocchio's world-aligned frame
    Jacobian and Ad_l written out from Pinocchio's placements (data.oMi, jointPlacements) of the
    frame each matrix is expressed in, relative to the tool. vjm and components: 1e-12; msa:
    1e-9."""
    robot, C_upper, C_fore = _ur5_cad(rng)
    model = robot.model
    data = model.createData()
    k = np.array([1.2e5, 1.2e5, 6e4, 1.5e4, 1.5e4, 1.5e4])
    for _ in range(4):
        q = rng.uniform(-2.5, 2.5, 6)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        fid = model.getFrameId("tool0")
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        p_tip = data.oMf[fid].translation
        F_upper = data.oMi[model.getJointId("shoulder_lift_joint")]  # upper_arm_link frame
        F_fore = (data.oMi[model.getJointId("elbow_joint")]
                  * model.jointPlacements[model.getJointId("wrist_1_joint")])
        C = J @ np.diag(1 / k) @ J.T
        for F, Cl in ((F_upper, C_upper), (F_fore, C_fore)):
            X = _adjoint(F.rotation, F.translation - p_tip)
            C = C + X @ Cl @ X.T
        for method, rtol in (("vjm", 1e-12), ("components", 1e-12), ("msa", 1e-9)):
            got = stiffkit.cartesian_stiffness(robot, q, method=method).compliance
            np.testing.assert_allclose(got, C, rtol=rtol, atol=rtol * np.abs(C).max())


def test_cad_matrix_loads_gravity_and_loaded_mode(rng):
    """The three load paths carry a matrix link the same way: a wrench plus lumped self-weight
    give the same deflection with vjm's superposition and with msa (1e-9; the links' masses
    ride on their loaded ends), and loaded mode under a small wrench has the linear tangent
    compliance (the matrix is a six-direction virtual joint of stiffness C⁻¹)."""
    robot, _, _ = _ur5_cad(rng)
    q = rng.uniform(-2.5, 2.5, 6)
    w = [30.0, -20.0, 50.0, 2.0, -1.0, 3.0]
    a = stiffkit.deflection(robot, q, w, method="vjm", gravity="lumped").displacement
    b = stiffkit.deflection(robot, q, w, method="msa", gravity="lumped").displacement
    np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())
    lin = stiffkit.cartesian_stiffness(robot, q, method="vjm").compliance
    small = stiffkit.deflection(robot, q, np.array(w) * 1e-6, method="vjm", loaded=True)
    np.testing.assert_allclose(small.compliance, lin, rtol=1e-5, atol=1e-5 * np.abs(lin).max())
    np.testing.assert_allclose(small.displacement, lin @ (np.array(w) * 1e-6), rtol=1e-5,
                               atol=1e-5 * np.abs(lin @ w).max() * 1e-6)


def test_what_rides_on_the_clamp_side_sees_no_link_compliance(rng):
    """A frame at the clamp (the forearm's own origin, where its matrix is clamped) moves with
    the elbow joint, not with the loaded end: its compliance is the arm's up to the elbow, with
    or without the forearm's matrix."""
    robot, _, _ = _ur5_cad(rng)
    bare = robot.with_spec(stiffkit.StiffnessSpec(
        robot.spec.joints, {"upper_arm_link": robot.spec.links["upper_arm_link"]},
        tip="tool0"))
    q = rng.uniform(-2.5, 2.5, 6)
    for method in ("vjm", "components", "msa"):
        a = stiffkit.cartesian_stiffness(robot, q, method=method, frame="forearm_link")
        b = stiffkit.cartesian_stiffness(bare, q, method=method, frame="forearm_link")
        np.testing.assert_allclose(a.compliance, b.compliance, rtol=1e-9,
                                   atol=1e-9 * np.abs(b.compliance).max())


_GOOD = np.diag([1e-6, 2e-6, 3e-6, 1e-4, 2e-4, 3e-4])


def _link(**kw) -> str:
    table = {"compliance": _rows(_GOOD), "loaded": '"wrist_1_joint"'} | kw
    return "[links.forearm_link.matrix]\n" + "\n".join(f"{k} = {v}" for k, v in table.items()
                                                      if v is not None)


_BAD = [
    (_link(compliance=_rows(_GOOD + np.triu(np.full((6, 6), 1e-7), 1))), "not symmetric"),
    (_link(compliance=_rows(_GOOD - 2e-6 * np.eye(6))), r"not positive definite.*\[x, x\]"),
    (_link(compliance=_rows(np.ones((6, 6)) * 1e-6)), "not positive definite.*eigenvalue"),
    (_link(compliance=_rows(_GOOD[:5])), "6x6"),
    (_link(compliance="[[1, 2], 3]"), "6 rows of 6 numbers"),
    (_link(stiffness=_rows(np.linalg.inv(_GOOD))), "exactly one of 'compliance' or 'stiffness'"),
    (_link(compliance=None, stiffness=None), "exactly one of"),
    (_link(loaded=None), "missing 'loaded'"),
    (_link(units='"inch-lbf"'), "units.*m-N, mm-N"),
    (_link(frame='"x"'), "unknown key"),
    (_link(loaded='"no_such_frame"'), "'no_such_frame' is not a frame fixed to link"),
    (_link(loaded='"tool0"'), "'tool0' is not a frame fixed to link 'forearm_link'"),
    (_link(clamped='"wrist_1_joint"'), "clamped and loaded frames coincide"),
    (_link(expressed_in='"upper_arm_link"'), "expressed_in: 'upper_arm_link' is not a frame"),
    ("[links.forearm_link]\nsection = { shape = 'circle', diameter = 0.05 }\n"
     + _link().split("\n", 1)[1].replace("compliance", "matrix.compliance", 1)
     .replace("loaded", "matrix.loaded", 1), "either a matrix .* or a beam"),
]


@pytest.mark.parametrize("toml, message", _BAD, ids=[m for _, m in _BAD])
def test_bad_matrices_give_one_line_errors_naming_the_link(toml, message):
    """Not symmetric (beyond the 1e-6 printed digits, after scaling by the diagonal), not
    positive definite, the wrong size, both or neither of compliance/stiffness, unknown units
    or keys, a frame that does not exist or is not on the link, coincident frames, a matrix
    beside a section: SpecError, one line, naming links.forearm_link."""
    with pytest.raises(stiffkit.SpecError, match=message) as info:
        stiffkit.load_robot("ur5", stiffkit.StiffnessSpec.from_toml(toml))
    assert "forearm_link" in str(info.value) and "\n" not in str(info.value)


def test_cli_error_and_round_trip(tmp_path, capsys):
    """The command line prints the spec error on one line with exit code 2; a LinkSpec with a
    matrix survives to_dict → from_dict."""
    from stiffkit.cli import main

    spec = tmp_path / "bad.stiffness.toml"
    spec.write_text(_link(compliance=_rows(-_GOOD)), encoding="utf-8")
    assert main(["stiffness", "ur5", "--spec", str(spec), "--q-deg", "0,-60,80,0,0,0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("stiffkit: error: links.forearm_link.matrix.compliance: not positive")
    assert "\n" not in err
    ls = stiffkit.StiffnessSpec.from_toml(_link(units='"mm-N"', expressed_in='"forearm_link"'))
    link = ls.links["forearm_link"]
    again = stiffkit.LinkSpec.from_dict("forearm_link", link.to_dict(), ls.materials)
    np.testing.assert_array_equal(again.matrix.matrix, link.matrix.matrix)
    for key in ("kind", "loaded", "clamped", "expressed_in", "units"):
        assert getattr(again.matrix, key) == getattr(link.matrix, key)
    assert (link.matrix.units, link.matrix.expressed_in) == ("mm-N", "forearm_link")
