"""Geometry of the drawing overlays (no browser, no server): stiffkit.viz.overlays and .ghost.

References: the compliance ellipsoid {C_tt f : |f| = 1} has semi-axes equal to the eigenvalues
of C_tt along its eigenvectors (stiffkit.indices); an Euler–Bernoulli cantilever under a tip
force P bends as v(s) = P s² (3L − s) / (6 E I) (Timoshenko & Gere, Mechanics of Materials,
table of beam deflections), a cubic, so Hermite interpolation of the tip values is exact; the
ghost's joints are Pinocchio's forward kinematics at q ⊕ X δq.
"""

from __future__ import annotations

import math
import sys

import feature_arm
import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.core.beams import cantilever_compliance
from stiffkit.errors import InputError, MissingExtra
from stiffkit.viz.colors import NAN_COLOR, colormap, map_colors, to_hex
from stiffkit.viz.ghost import deflected_kinematics, ghost_overlay, hermite_centre_line
from stiffkit.viz.overlays import (
    build_overlays,
    ellipsoid_overlay,
    force_arrow,
    format_number,
    moment_arrow,
    nice_scale,
    point_cloud_overlay,
)

Q_UR5 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _compliance(C_tt, C_rr=None) -> np.ndarray:
    C = np.zeros((6, 6))
    C[:3, :3] = C_tt
    C[3:, 3:] = np.diag([1e-4, 2e-4, 3e-4]) if C_rr is None else C_rr
    return C


def _axes_and_lengths(T: np.ndarray):
    A = T[:3, :3]
    lengths = np.linalg.norm(A, axis=0)
    return A / lengths, lengths


# ---------------------------------------------------------------------------------- ellipsoid
def test_ellipsoid_of_a_diagonal_compliance():
    """C_tt = diag(1, 4, 2)·1e-5 m/N at 1e4 m per m/N: semi-axes 0.1 m (x), 0.2 m (z),
    0.4 m (y), centred at the frame."""
    C = _compliance(np.diag([1e-5, 4e-5, 2e-5]))
    center = np.array([0.3, -0.2, 0.5])
    e = ellipsoid_overlay(C, center=center, scale=1e4, frame="tool0")
    axes, lengths = _axes_and_lengths(e.transform)
    np.testing.assert_allclose(lengths, [0.1, 0.2, 0.4], rtol=1e-12)
    expected = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]]).T  # columns x, z, y
    np.testing.assert_allclose(np.abs(axes), expected, atol=1e-12)
    np.testing.assert_allclose(e.transform[:3, 3], center, rtol=0, atol=0)
    np.testing.assert_allclose(e.radii, [1e-5, 2e-5, 4e-5], rtol=1e-12)
    assert e.unit == "m/N"
    assert "1e4 m per m/N" in e.label and "tool0" in e.label
    assert np.linalg.det(e.axes) == pytest.approx(1.0, abs=1e-12)


def test_ellipsoid_of_a_rotated_compliance():
    """C_tt = R diag(a, b, c) Rᵀ with R a 30° turn about z: the drawn axes are R's columns,
    lengths a, b, c times the scale; the drawn map A satisfies A Aᵀ = (scale C_tt)²."""
    R = _rot_z(math.radians(30.0))
    a, b, c = 2e-6, 5e-6, 1.1e-5
    C_tt = R @ np.diag([a, b, c]) @ R.T
    scale = 2e4
    e = ellipsoid_overlay(_compliance(C_tt), scale=scale)
    axes, lengths = _axes_and_lengths(e.transform)
    np.testing.assert_allclose(lengths, scale * np.array([a, b, c]), rtol=1e-10)
    for k in range(3):  # each drawn axis is ± the matching principal direction
        assert abs(float(axes[:, k] @ R[:, k])) == pytest.approx(1.0, abs=1e-10)
    A = e.transform[:3, :3]
    np.testing.assert_allclose(A @ A.T, (scale * C_tt) @ (scale * C_tt), rtol=0, atol=1e-14)


def test_ellipsoid_in_local_axes_is_turned_to_the_world():
    """A compliance in LOCAL axes is drawn with the frame's rotation applied."""
    R_frame = _rot_z(math.radians(-50.0)) @ np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
    e = ellipsoid_overlay(_compliance(np.diag([1e-5, 2e-5, 3e-5])), rotation_to_world=R_frame,
                          scale=1e4)
    axes, lengths = _axes_and_lengths(e.transform)
    np.testing.assert_allclose(np.abs(np.sum(axes * R_frame, axis=0)), 1.0, atol=1e-12)
    np.testing.assert_allclose(lengths, [0.1, 0.2, 0.3], rtol=1e-12)


def test_stiffness_and_rotational_ellipsoids():
    C = _compliance(np.diag([1e-5, 4e-5, 2e-5]), np.diag([1e-3, 5e-4, 2.5e-4]))
    k = ellipsoid_overlay(C, stiffness=True, scale=1e-6)
    np.testing.assert_allclose(np.sort(_axes_and_lengths(k.transform)[1]),
                               1e-6 * np.array([2.5e4, 5e4, 1e5]), rtol=1e-12)
    assert k.unit == "N/m" and k.kind == "stiffness translation"
    r = ellipsoid_overlay(C, block="rotation", scale=100.0)
    np.testing.assert_allclose(_axes_and_lengths(r.transform)[1], [0.025, 0.05, 0.1],
                               rtol=1e-12)
    assert r.unit == "rad/(N·m)" and r.name == "ellipsoid/rotation"


def test_flat_ellipsoid_stays_drawable_and_exact_axes_are_kept(planar):
    """The planar arm with joint springs only has rank 2: the zero axis is drawn at
    min_fraction of the largest, the exact semi-axes stay 0."""
    ov = build_overlays(planar, np.radians([90.0, -90.0]), scale=1e3)
    e = ov.ellipsoids[0]
    assert e.semi_axes[0] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(e.drawn_semi_axes[0], 0.02 * np.max(e.semi_axes), rtol=1e-12)
    np.testing.assert_allclose(e.center, [0.3, 0.3, 0.0], atol=1e-12)


def test_automatic_scale_is_nice_and_stated(ur5):
    ov = build_overlays(ur5, Q_UR5)
    e = ov.ellipsoids[0]
    mant = e.scale / 10 ** math.floor(math.log10(e.scale))
    assert round(mant, 9) in (1.0, 2.0, 5.0)
    assert 0.03 * ov.reach < float(np.max(e.semi_axes)) <= 0.15 * ov.reach
    assert any(format_number(e.scale) in text for _, text in ov.legend)


def test_nice_scale_and_format():
    assert nice_scale(7.3e3) == 5e3
    assert nice_scale(1.0) == 1.0
    assert nice_scale(0.0199) == pytest.approx(0.01)
    assert format_number(1e4) == "1e4" and format_number(2.5e-5) == "2.5e-5"
    with pytest.raises(InputError):
        nice_scale(0.0)


# ---------------------------------------------------------------------------------- arrows
def test_force_arrow_points_along_the_force():
    f = np.array([3.0, -4.0, 12.0])  # |f| = 13 N
    start = np.array([0.1, 0.2, 0.3])
    a = force_arrow(f, start, scale=0.01)
    np.testing.assert_allclose(a.direction, f / 13.0, rtol=1e-15)
    np.testing.assert_allclose(a.end, start + 0.13 * f / 13.0, rtol=1e-14)
    assert a.length == pytest.approx(0.13) and a.magnitude == pytest.approx(13.0)
    shaft, head = a.parts()
    np.testing.assert_allclose(shaft.start, start, rtol=0, atol=0)
    np.testing.assert_allclose(head.end, a.end, rtol=1e-14)
    for part in (shaft, head):
        T = part.transform()
        y = T[:3, 1]
        np.testing.assert_allclose(y / np.linalg.norm(y), f / 13.0, atol=1e-12)
        assert np.linalg.norm(y) == pytest.approx(part.length, rel=1e-12)
        np.testing.assert_allclose(T[:3, 3], 0.5 * (part.start + part.end), atol=1e-15)
        assert np.linalg.det(T[:3, :3]) > 0
    assert head.shape == "cone" and "13 N" in a.label and "0.01 m per N" in a.label


def test_moment_arrow_is_double_headed_along_the_moment():
    m = np.array([0.0, 2.0, 0.0])
    a = moment_arrow(m, np.zeros(3), scale=0.1)
    parts = a.parts()
    assert a.double_headed and [p.shape for p in parts] == ["cylinder", "cone", "cone"]
    for p in parts:
        np.testing.assert_allclose((p.end - p.start) / p.length, [0, 1.0, 0], atol=1e-15)
    assert force_arrow(np.zeros(3), np.zeros(3)) is None


def test_wrench_arrows_in_local_axes_are_turned_to_the_world(ur5):
    w_local = np.array([10.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    ov = build_overlays(ur5, Q_UR5, wrench=w_local, reference_frame="LOCAL", exaggerate=10)
    R = ov.frame_placement[:3, :3]
    force, moment = ov.arrows
    np.testing.assert_allclose(force.direction, R[:, 0], atol=1e-12)
    np.testing.assert_allclose(moment.direction, R[:, 2], atol=1e-12)
    np.testing.assert_allclose(force.start, ov.frame_placement[:3, 3], atol=1e-15)


# ---------------------------------------------------------------------------------- ghost
@pytest.mark.parametrize("name", ["ur5", "panda", "planar"])
def test_ghost_joints_are_the_deflected_kinematics(name, request):
    """Method joints: G_j = oMi(q ⊕ X δq) from pinocchio.forwardKinematics."""
    robot = request.getfixturevalue(name)
    q = {"ur5": Q_UR5, "planar": np.radians([90.0, -90.0]),
         "panda": np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7, 0.02])}[name]
    w = np.array([5.0, -20.0, -50.0, 1.0, 0.5, -2.0])
    d = stiffkit.deflection(robot, q, w)
    X = 40.0
    g = ghost_overlay(robot, d, exaggeration=X)
    model = robot.model
    data = model.createData()
    q_ghost = pin.integrate(model, d.q, X * d.joint_deflection)
    pin.forwardKinematics(model, data, q_ghost)
    pin.updateFramePlacements(model, data)
    for j in range(model.njoints):
        np.testing.assert_allclose(g.joint_placements[j], data.oMi[j].homogeneous,
                                   rtol=0, atol=1e-12)
    np.testing.assert_allclose(g.q, q_ghost, atol=1e-15)
    np.testing.assert_allclose(g.frame_placement, data.oMf[robot.frame_id(d.frame)].homogeneous,
                               rtol=0, atol=1e-12)
    assert g.centre_lines == () and "x40" in g.label


def test_ghost_tip_moves_by_the_deflection_to_first_order(ur5):
    """Method vjm (joints + beams): (ghost tip − tip) / X → δx = C w as X → 0."""
    w = np.array([0.0, 30.0, -100.0, 0.0, 2.0, 0.0])
    d = stiffkit.deflection(ur5, Q_UR5, w, method="vjm")
    oMf = stiffkit.KinematicState(ur5, Q_UR5).frame_placement("tool0")
    X = 1e-3
    g = ghost_overlay(ur5, d, exaggeration=X)
    dp = (g.frame_placement[:3, 3] - oMf.translation) / X
    dphi = pin.log3(g.frame_placement[:3, :3] @ oMf.rotation.T) / X
    np.testing.assert_allclose(dp, d.translation, rtol=0, atol=1e-5 * np.abs(d.translation).max())
    np.testing.assert_allclose(dphi, d.rotation, rtol=0, atol=1e-5 * np.abs(d.rotation).max())
    assert set(g.bent_links) == {"upper_arm_link", "forearm_link"}


@pytest.mark.parametrize("gravity,wrench", [("lumped", None), ("distributed", None),
                                            ("distributed", [30.0, -20.0, 40.0, 2.0, 1.0, -3.0])])
def test_ghost_under_self_weight_moves_by_the_deflection_to_first_order(gravity, wrench):
    """Self-weight loads every beam, bearing and joint, not only through the frame's wrench:
    the ghost tip (its elements bent by :attr:`LoadResponse.deformations`) moves by the
    deflection that :func:`stiffkit.deflection` prints, to first order in X (the error halves
    with X). Spatial arm with offsets, tilted frames, polyline, bearings and shear
    (tests/feature_arm.py); before the fix the ghost missed by 83 % of δx."""
    robot = feature_arm.load()
    q = np.zeros(robot.nq) + 0.05 * np.random.default_rng(1).standard_normal(robot.nq)
    d = stiffkit.deflection(robot, q, wrench, method="vjm", gravity=gravity)
    oMf = stiffkit.KinematicState(robot, q, warn_limits=False).frame_placement(d.frame)
    errors = []
    for X in (1e-3, 5e-4):
        g = ghost_overlay(robot, d, exaggeration=X)
        dp = (g.frame_placement[:3, 3] - oMf.translation) / X
        dphi = pin.log3(g.frame_placement[:3, :3] @ oMf.rotation.T) / X
        np.testing.assert_allclose(dp, d.translation, rtol=0,
                                   atol=1e-5 * np.abs(d.translation).max())
        np.testing.assert_allclose(dphi, d.rotation, rtol=0,
                                   atol=1e-5 * np.abs(d.rotation).max())
        errors.append(np.linalg.norm(dp - d.translation))
    assert errors[1] < 0.6 * errors[0]  # second-order remainder, not a fixed miss
    assert len(g.bent_links) >= 2


def test_load_response_deformations_are_the_element_compliance_times_the_wrench():
    """For a tip wrench alone an element's own deformation is u_e = C_e X_eᵀ w (the formula of
    stiffkit.viz.ghost.element_deformations) — a second route to
    LoadResponse.deformations, which walks the loads piece by piece."""
    from stiffkit.stiffness import _load_response
    from stiffkit.viz.ghost import element_deformations

    robot = feature_arm.load()
    q = np.zeros(robot.nq) + 0.05 * np.random.default_rng(2).standard_normal(robot.nq)
    d = stiffkit.deflection(robot, q, [30.0, -20.0, 40.0, 2.0, 1.0, -3.0], method="vjm")
    walked = _load_response(d)[0].deformations
    formula = element_deformations(robot, d)
    assert {e.name for e, _ in formula} == set(walked) and len(walked) >= 4
    for e, u in formula:
        np.testing.assert_allclose(walked[e.name], u, rtol=0, atol=1e-9 * np.abs(u).max())


def test_hermite_centre_line_is_the_exact_cantilever_curve():
    """Tip force P (y and z) on a clamped rod: v(s) = P s²(3L − s)/(6EI) at interior points."""
    L, E, G, d = 0.3, 2.0e11, 7.7e10, 0.005
    A, I, J = math.pi * d**2 / 4, math.pi * d**4 / 64, math.pi * d**4 / 32
    C = cantilever_compliance(L, E, G, A, I, I, J)
    P = np.array([0.0, 1.5, -0.7, 0.0, 0.0, 0.0])  # N
    u = C @ P
    xi = np.array([0.1, 0.25, 0.5, 0.7, 0.9])
    s = xi * L
    pts = hermite_centre_line(np.zeros(3), np.eye(3), [L, 0.0, 0.0], u, xi)
    exact = s**2 * (3 * L - s) / (6 * E * I)
    np.testing.assert_allclose(pts[:, 1], P[1] * exact, rtol=1e-12)
    np.testing.assert_allclose(pts[:, 2], P[2] * exact, rtol=1e-12)
    np.testing.assert_allclose(pts[:, 0], s, rtol=1e-12)  # no axial force
    # the same beam placed and turned anywhere gives the same curve, turned
    R = pin.rpy.rpyToMatrix(0.3, -0.8, 1.9)
    a = np.array([0.2, -0.1, 0.4])
    moved = hermite_centre_line(a, R, a + R @ [L, 0, 0], u, xi)
    np.testing.assert_allclose(moved, a + pts @ R.T, rtol=0, atol=1e-15)


def test_bent_centre_lines_join_the_ghost_joints(planar):
    """vjm on the planar arm: each bent link starts at its ghost joint and ends at the next
    ghost joint (or the ghost tip)."""
    d = stiffkit.deflection(planar, np.radians([90.0, -90.0]), [1.0, 0.5, 0, 0, 0, 0],
                            method="vjm")
    g = ghost_overlay(planar, d, exaggeration=30.0)
    first, second = g.centre_lines
    np.testing.assert_allclose(first.points[0], g.joint_placements[1][:3, 3], atol=1e-15)
    np.testing.assert_allclose(first.points[-1], g.joint_placements[2][:3, 3], atol=1e-14)
    np.testing.assert_allclose(second.points[0], g.joint_placements[2][:3, 3], atol=1e-15)
    np.testing.assert_allclose(second.points[-1], g.frame_placement[:3, 3], atol=1e-14)
    assert first.radius >= 0.0025


def test_deflected_kinematics_without_deformation_is_forward_kinematics(ur5):
    qg, G, links = deflected_kinematics(ur5, Q_UR5, np.zeros(6))
    data = ur5.model.createData()
    pin.forwardKinematics(ur5.model, data, Q_UR5)
    for j in range(ur5.model.njoints):
        np.testing.assert_allclose(G[j].homogeneous, data.oMi[j].homogeneous, atol=1e-15)
    assert all(np.allclose(T.homogeneous, np.eye(4)) for T in links.values())


def test_automatic_exaggeration(planar):
    ov = build_overlays(planar, np.radians([90.0, -90.0]), wrench=[1.0, 0, 0, 0, 0, 0])
    tip_move = np.linalg.norm(ov.ghost.frame_placement[:3, 3] - ov.frame_placement[:3, 3])
    assert 0.02 * ov.reach < tip_move < 0.1 * ov.reach
    with pytest.raises(InputError, match="exaggeration must be a finite positive number"):
        ghost_overlay(planar, ov.deflection, exaggeration=-1.0)


# ---------------------------------------------------------------------------------- colours, maps
def test_colour_map_endpoints():
    table = colormap("viridis")
    rgb = map_colors([10.0, 20.0, 15.0, np.nan, np.inf, -5.0, 99.0], 10.0, 20.0)
    np.testing.assert_allclose(rgb[0], table[0], rtol=0, atol=0)
    np.testing.assert_allclose(rgb[1], table[-1], rtol=0, atol=0)
    np.testing.assert_allclose(rgb[2], table[5], atol=1e-15)  # midpoint = 6th of 11 anchors
    np.testing.assert_allclose(rgb[3], NAN_COLOR)
    np.testing.assert_allclose(rgb[4], NAN_COLOR)
    np.testing.assert_allclose(rgb[5], table[0])  # clipped
    np.testing.assert_allclose(rgb[6], table[-1])
    np.testing.assert_allclose(map_colors([10.0], 10.0, 20.0, "viridis_r")[0], table[-1])
    np.testing.assert_allclose(map_colors([1e2, 1e4], 1e2, 1e4, log=True), table[[0, -1]])
    np.testing.assert_allclose(map_colors([1e3], 1e2, 1e4, log=True)[0], table[5], atol=1e-15)
    assert to_hex((1.0, 0.0, 0.5)) == 0xFF0080
    with pytest.raises(InputError, match="viridis"):
        colormap("jet")


class _Var:  # an xarray.DataArray stand-in: values and attrs
    def __init__(self, values, units):
        self.values = np.asarray(values)
        self.attrs = {"units": units}

    def __array__(self, dtype=None, copy=None):
        return self.values if dtype is None else self.values.astype(dtype)

    @property
    def ndim(self):
        return self.values.ndim


def test_point_cloud_from_a_dataset_like_object_and_from_arrays():
    rng = np.random.default_rng(7)
    pos = rng.uniform(-0.5, 0.5, (50, 3))
    k = rng.uniform(1e3, 1e4, 50)
    ds = {"position": pos, "k_min": _Var(k, "N/m"), "condition": _Var(k / 1e3, "1")}
    cloud = point_cloud_overlay(ds, "k_min")
    assert cloud.unit == "N/m" and cloud.index == "k_min"
    assert (cloud.vmin, cloud.vmax) == (k.min(), k.max())
    np.testing.assert_allclose(cloud.colors[np.argmin(k)], colormap("viridis")[0])
    np.testing.assert_allclose(cloud.positions, pos)
    assert "k_min [N/m]" in cloud.label
    plain = point_cloud_overlay(positions=pos, values=k, index="k_min", unit="N/m", vmin=0)
    assert plain.vmin == 0.0
    with pytest.raises(InputError, match="unit"):
        point_cloud_overlay(positions=pos, values=k, index="k_min")
    with pytest.raises(InputError, match="available: k_min, condition"):
        point_cloud_overlay(ds, "k_max")
    with pytest.raises(InputError, match=r"\(n, 3\)"):
        point_cloud_overlay(positions=pos[:10], values=k, index="k", unit="N/m")


# ---------------------------------------------------------------------------------- packaging
def test_missing_meshcat_names_the_extra(monkeypatch):
    import stiffkit.viz as viz

    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(MissingExtra, match=r"pip install stiffkit\[viz\]"):
        viz.Viewer  # noqa: B018 - the lazy attribute access is the test
    assert callable(viz.build_overlays)  # overlays need no meshcat


def test_visual_model_falls_back_to_beams_without_meshes(tmp_path, ur5):
    """A UR5 URDF whose meshes cannot be found draws beams of the spec's sections."""
    from stiffkit.sources import bundled_dir
    from stiffkit.viz.geometry import BEAM_PREFIX, visual_model

    urdf = tmp_path / "ur5_robot.urdf"
    urdf.write_text(ur5.source.xml, encoding="utf-8")
    robot = stiffkit.load_robot(urdf, spec=bundled_dir() / "ur5.stiffness.toml")
    assert robot.missing_meshes
    with pytest.warns(UserWarning, match="mesh file"):
        geom = visual_model(robot)
    names = [o.name for o in geom.geometryObjects]
    assert f"{BEAM_PREFIX}upper_arm_link[0]" in names and f"{BEAM_PREFIX}forearm_link[0]" in names
    beam = geom.geometryObjects[geom.getGeometryId(f"{BEAM_PREFIX}forearm_link[0]")]
    assert beam.geometry.radius == pytest.approx(0.0375)  # outer diameter 75 mm
    assert beam.geometry.halfLength == pytest.approx(0.5 * 0.39225)
    assert not any(o.meshPath.endswith(".dae") for o in geom.geometryObjects)


def test_offline_viewer_builds_the_scene_without_a_server(planar):
    pytest.importorskip("meshcat", reason="install stiffkit[viz]")
    from stiffkit.viz import Viewer
    from stiffkit.viz.server import live_servers

    with Viewer(planar, server=False) as v:
        ov = v.show(np.radians([90.0, -90.0]), wrench=[1.0, 0, 0, 0, 0, 0.02], method="vjm")
        v.show_map(positions=[[0.3, 0.3, 0.0], [0.5, 0.1, 0.0]], values=[1e3, 2e3],
                   index="k_min", unit="N/m")
        assert v.url is None and v.window.server_proc is None and not live_servers()
        page = v.static_html()
    assert page.count("stiffkit_cmd(") > 20 and "viewer.connect()" not in page
    assert "k_min [N/m]" in page and "exaggerated x" in page  # legend alt text
    assert ov.ghost.exaggeration > 1


def test_view_command_writes_static_html_with_a_map(tmp_path, planar, capsys):
    """``stiffkit view ... --map FILE.npz --html OUT``: offline, no server; the hook's parser."""
    pytest.importorskip("meshcat", reason="install stiffkit[viz]")
    import argparse

    from stiffkit.viz.cli import add_view_parser
    from stiffkit.viz.server import live_servers

    pos = np.array([[0.3, 0.3, 0.0], [0.5, 0.1, 0.0], [0.1, 0.5, 0.0]])
    np.savez(tmp_path / "map.npz", position=pos, k_min=np.array([1e3, 2e3, 3e3]),
             k_min__units=np.array("N/m"))
    parser = argparse.ArgumentParser(prog="stiffkit")
    add_view_parser(parser.add_subparsers(dest="command", required=True))
    out = tmp_path / "planar.html"
    args = parser.parse_args(["view", "planar_2r", "--q-deg", "90,-90", "--method", "vjm",
                              "--wrench", "1,0,0,0,0,0", "--exaggerate", "25", "--map",
                              str(tmp_path / "map.npz"), "--index", "k_min", "--html", str(out)])
    assert args.func(args) == 0
    text = capsys.readouterr().out
    assert "exaggerated x25" in text and "map: k_min [N/m]" in text and "tool deflection" in text
    assert out.stat().st_size > 100_000 and not live_servers()
    with pytest.raises(InputError, match="exactly one of --q"):
        args.func(parser.parse_args(["view", "planar_2r", "--html", str(out)]))
