"""The viser backend and the explorer without a browser (stiffkit.viz.viser_backend, .explorer).

References: the meshcat backend's scene for the same SceneOverlays (the viser backend must place
every overlay node where meshcat does — two backends written independently of each other over
one overlay computation); direct calls to stiffkit.cartesian_stiffness / deflection and numpy's
eigh for the readout; the Linux socket table (/proc/net/tcp) for what listens where.
"""

from __future__ import annotations

import errno
import io
import math
import socket
import sys
from pathlib import Path

import numpy as np
import pytest

import stiffkit
from stiffkit.errors import FrameNotFound, InputError, MissingExtra

pytest.importorskip("viser", reason="viser is missing: pip install stiffkit[explore]")
pytest.importorskip("meshcat", reason="meshcat is missing: pip install stiffkit[viz]")

from stiffkit.viz.explorer import Explorer, available_methods  # noqa: E402
from stiffkit.viz.readout import q_text, readout  # noqa: E402
from stiffkit.viz.viser_backend import (  # noqa: E402
    PortInUse,
    ViserViewer,
    compose,
    free_port,
    segment_poses,
    start_server,
    stop_server,
)

Q_UR5 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
Q_2R = np.radians([90.0, -90.0])


def _meshcat_transforms(viewer) -> dict[str, np.ndarray]:
    """Every transform the meshcat backend recorded: path (without /meshcat) -> 4x4."""
    import umsgpack

    out = {}

    def walk(node, path):
        if node.transform is not None:
            m = umsgpack.unpackb(node.transform)["matrix"]
            out[path.removeprefix("/meshcat")] = np.array(m, dtype=float).reshape(4, 4).T
        for name, child in node.items():
            walk(child, f"{path}/{name}")

    walk(viewer.window._tree, "")
    return out


def _listening(port: int) -> set[str]:
    """Local addresses (hex, /proc/net/tcp[6] format) listening on ``port``."""
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                cols = line.split()
                addr, p = cols[1].rsplit(":", 1)
                if cols[3] == "0A" and int(p, 16) == port:
                    out.add(addr)
    return out


@pytest.fixture(scope="module")
def both_backends(ur5):
    """One SceneOverlays (vjm, both ellipsoids, 100 N and 5 N·m) drawn by both backends."""
    from stiffkit.viz import Viewer
    from stiffkit.viz.overlays import build_overlays

    ov = build_overlays(ur5, Q_UR5, wrench=[0, 0, -100, 0, 5, 0], method="vjm",
                        rotational=True)
    mc = Viewer(ur5, server=False)
    mc.draw(ov)
    mc.display(ov.q)
    vs = ViserViewer(ur5)
    vs.draw(ov)
    try:
        yield ov, mc, vs
    finally:
        vs.close()
        mc.close()


# --------------------------------------------------------------------------- same geometry
def test_viser_places_every_overlay_where_meshcat_does(both_backends):
    """Robot, ghost, both ellipsoids, force and moment arrows, bent centre lines: the viser
    node placements (read back from its handles) equal the meshcat backend's transforms."""
    ov, mc, vs = both_backends
    m = _meshcat_transforms(mc)
    v = vs.transforms()
    robot = [p for p in m if p.startswith("/stiffkit/robot/visuals/")]
    ghost = [p for p in m if p.startswith("/stiffkit/ghost/visuals/")]
    lines = [p for p in m if p.startswith("/stiffkit/ghost/centre_lines/")]
    arrows = [p for p in m if p.startswith("/stiffkit/wrench/")]
    assert len(robot) == 7 and len(ghost) == 7  # UR5 meshes (bent links keep them)
    assert len(lines) == 8 * len(ov.ghost.centre_lines) > 0
    assert len(arrows) == 5  # force: shaft, head; moment: shaft, two heads
    for path in robot + ghost + lines + arrows:
        assert path in v, path
        np.testing.assert_allclose(v[path], m[path], rtol=0, atol=1e-6, err_msg=path)
    for e in ov.ellipsoids:  # meshcat: one transform over sphere and axes; viser: the surface
        np.testing.assert_allclose(v[f"/stiffkit/{e.name}/surface"], m[f"/stiffkit/{e.name}"],
                                   atol=1e-6)
    assert set(robot + ghost) == {p for p in v if "/visuals/" in p}


def test_labels_and_legend_are_the_meshcat_ones(both_backends):
    from PIL import Image

    ov, mc, vs = both_backends
    m = _meshcat_transforms(mc)
    for label in ov.labels:
        handle = vs._nodes[f"/stiffkit/{label.name}"][1]
        assert handle.text == label.text
        np.testing.assert_allclose(handle.position, m[f"/stiffkit/{label.name}"][:3, 3],
                                   atol=1e-6)
    assert vs.legend_items() == mc.legend_items()
    shown = np.asarray(vs._legend.image)
    expected = np.asarray(Image.open(io.BytesIO(vs.legend_png(title=ov.robot))).convert("RGBA"))
    np.testing.assert_array_equal(shown, expected)


def test_map_points_and_colour_legend(ur5):
    """The map cloud carries the overlay's positions and colours (8-bit), the legend its
    colour bar (the meshcat legend drawn with the cloud)."""
    from stiffkit.viz import Viewer

    rng = np.random.default_rng(3)
    pos = rng.uniform(-0.5, 0.5, (40, 3))
    val = rng.uniform(1e4, 1e5, 40)
    val[5] = np.inf  # drawn grey, like meshcat
    with ViserViewer(ur5) as vs:
        cloud = vs.show_map(positions=pos, values=val, index="k_min", unit="N/m")
        h = vs._nodes["/stiffkit/map/points"][1]
        np.testing.assert_allclose(h.points, pos, atol=1e-6)
        np.testing.assert_array_equal(h.colors, np.round(255 * cloud.colors).astype(np.uint8))
        assert "map: k_min [N/m]" in vs.legend_items()[-1][1]
        mc = Viewer(ur5, server=False)
        mc.show_map(positions=pos, values=val, index="k_min", unit="N/m")
        assert vs.legend_png() == mc.legend_png()


def test_segment_poses_equal_the_primitive_transforms():
    from stiffkit.viz.ghost import CentreLine

    pts = np.random.default_rng(1).normal(size=(25, 3))
    pts[4] = pts[3] + [0.0, 0.0, 1e-4]   # a nearly vertical short piece
    pts[9] = pts[8] + [0.0, -2.0, 0.0]   # exactly along -y
    P, Q, S = segment_poses(pts)
    for p, q, s, piece in zip(P, Q, S, CentreLine("l", "l", pts, 0.01).pieces(), strict=True):
        np.testing.assert_allclose(compose(p, q, s), piece.transform(), atol=1e-12)


# --------------------------------------------------------------------------- readout
def test_readout_against_direct_calls(ur5):
    """k_min = 1/λ_max(C_tt) along its eigenvector (numpy eigh), δp and δφ from deflection,
    the nearest limit by hand (UR5 elbow ±180°, the others ±360°), budget shares."""
    w = [0, 0, -100, 0, 0, 0]
    d = stiffkit.deflection(ur5, Q_UR5, w, method="vjm")
    ro = readout(ur5, d.result, d)
    lam, vec = np.linalg.eigh(d.result.compliance[:3, :3])
    assert ro.k_min == pytest.approx(1 / lam[-1], rel=1e-12)
    assert abs(float(ro.k_min_direction @ vec[:, -1])) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(ro.translation, d.displacement[:3], rtol=1e-12)
    np.testing.assert_allclose(ro.rotation, d.displacement[3:], rtol=1e-12)
    margins = {j.name: min(Q_UR5[j.idx_q] - j.lower, j.upper - Q_UR5[j.idx_q]) /
               (j.upper - j.lower) for j in ur5.joints}
    name = min(margins, key=margins.get)
    assert ro.nearest_limit[0] == name == "elbow_joint"
    assert ro.nearest_limit[1] == pytest.approx(math.degrees(math.pi - 1.5))
    shares = [s for _, s in ro.budget]
    assert shares == sorted(shares, reverse=True) and 0 < sum(shares) <= 1 + 1e-12
    text = ro.markdown()
    assert f"{1e3 * d.translation[2]:.4g}" in text and "mm" in text and "mrad" in text
    assert "rank = 6" in text
    msa = stiffkit.deflection(ur5, Q_UR5, w, method="msa")
    assert "joints and vjm" in readout(ur5, msa.result, msa).markdown()


def test_q_text(planar):
    assert q_text(planar, Q_2R) == "--q-deg=90,-90"


# --------------------------------------------------------------------------- explorer
@pytest.fixture(scope="module")
def explorer(planar):
    ex = Explorer(planar, q=Q_2R, method="joints", wrench=[1.0, 0, 0, 0, 0, 0])
    try:
        yield ex
    finally:
        ex.close()


def test_explorer_updates_to_direct_calls(explorer, planar):
    """Moving a slider (the handle's value, as the page sets it) redraws: the ellipsoid's
    placement and the readout equal direct calls at the new q; method vjm changes both."""
    ex = explorer
    ex.set(q=Q_2R, method="joints")
    ex._sliders[1].value = -60.0  # degrees, as on the page
    q = np.radians([90.0, -60.0])
    np.testing.assert_allclose(ex.q, q, atol=1e-12)
    for method in ("joints", "vjm"):
        if method == "vjm":
            ex._method.value = "vjm"
        d = stiffkit.deflection(planar, q, [1.0, 0, 0, 0, 0, 0], method=method)
        np.testing.assert_allclose(ex.readout.translation, d.translation, rtol=1e-12)
        lam, V = np.linalg.eigh(d.result.compliance[:3, :3])
        e = ex.overlays.ellipsoids[0]
        s = np.maximum(lam * e.scale, 0.02 * lam[-1] * e.scale)
        A = ex.viewer.transforms()["/stiffkit/ellipsoid/translation/surface"]
        np.testing.assert_allclose(A[:3, :3] @ A[:3, :3].T, V @ np.diag(s**2) @ V.T,
                                   atol=1e-12)
        assert ex.readout.method == method
    assert ex.error is None


def test_explorer_errors_stay_in_the_panel(explorer, planar, tmp_path, monkeypatch):
    """A spec that does not load, and a dependency failing, are shown; the scene stays."""
    ex = explorer
    ex.set(q=Q_2R, method="joints")
    before = ex.overlays
    bad = tmp_path / "bad.stiffness.toml"
    bad.write_text("[joints.no_such_joint]\nstiffness = 1.0\n")
    ex._spec_path = bad
    ex._clicked(type("E", (), {"target": type("T", (), {"value": "reload spec"}),
                              "client": None})())
    assert ex.error is not None and "no_such_joint" in ex.error
    assert ex._error_md.visible and "no_such_joint" in ex._error_md.content
    assert ex.overlays is before and ex.robot is planar

    import stiffkit.viz.overlays as overlays

    def broken(*a, **k):
        raise np.linalg.LinAlgError("singular matrix")

    monkeypatch.setattr(overlays, "build_overlays", broken)
    ex._sliders[0].value = 45.0
    assert "internal error (LinAlgError)" in ex.error and ex.overlays is before
    monkeypatch.undo()
    ex._sliders[0].value = 90.0
    assert ex.error is None and not ex._error_md.visible


def test_explorer_reload_spec_redraws_the_beam_shapes(planar, tmp_path):
    """"reload spec" with thicker rods: the compliance follows the new spec (a direct call)
    and so do the drawn beam shapes (the mesh sent to viser equals the visual model built
    from the new spec, and is wider than before); the old spec is put back at the end."""
    import re

    from stiffkit.viz.geometry import visual_model
    from stiffkit.viz.viser_backend import object_mesh

    bare = re.sub(r"<visual>.*?</visual>", "", Path(planar.source.path).read_text(), flags=re.S)
    robot = stiffkit.load_robot(bare, spec=planar.spec.source)  # no visuals: beam shapes
    ex = Explorer(robot, q=Q_2R, method="vjm", wrench=[1.0, 0, 0, 0, 0, 0])
    prefix = "/stiffkit/robot/visuals/"

    def widths():
        return {p: float(np.ptp(h.vertices, axis=0).min()) for p, (_, h) in
                ex.viewer._nodes.items() if p.startswith(prefix)}

    before = widths()
    thick = tmp_path / "thick.stiffness.toml"
    thick.write_text(Path(planar.spec.source).read_text().replace("diameter = 0.005",
                                                                  "diameter = 0.02"))
    ex._spec_path = thick
    try:
        ex.reload_spec()
        assert ex.error is None
        d = stiffkit.deflection(ex.robot, ex.q, [1.0, 0, 0, 0, 0, 0], method="vjm")
        np.testing.assert_allclose(ex.readout.translation, d.translation, rtol=1e-12)
        expected = {f"{prefix}{o.name}": o for o in visual_model(ex.robot).geometryObjects}
        assert set(widths()) == set(expected)
        for path, obj in expected.items():
            np.testing.assert_allclose(ex.viewer._nodes[path][1].vertices,
                                       object_mesh(obj)[0], atol=1e-7)
        grown = [p for p in before if widths()[p] > 2 * before[p]]
        assert grown, "no beam shape follows the thicker section"
        ex._spec_path = Path(planar.spec.source)
        ex.reload_spec()
        assert widths() == before
    finally:
        ex.close()


def test_explorer_stiffest_posture_is_optimize_posture_at_the_current_pose(ur5):
    """"stiffest posture here": the sliders jump to stiffkit.task.optimize_posture's optimum
    for the frame's current pose (rotation about its z free); the frame stays where it was
    (forward kinematics), and the compliance along the tool axis nᵀ C_tt n read from direct
    cartesian_stiffness calls is the result's value there and its reference value before;
    a method the search does not take stays in the panel as an error."""
    from stiffkit.task import optimize_posture

    ex = Explorer(ur5, q=Q_UR5, method="joints", wrench=[0, 0, -50.0, 0, 0, 0])
    try:
        q0 = ex.q
        M0 = stiffkit.KinematicState(ur5, q0).frame_placement("tool0")
        res = ex.stiffest_posture(starts=4)
        direct = optimize_posture(ur5, np.array(M0.homogeneous), frame="tool0", free_axis="z",
                                  objective="compliance", method="joints", reference=q0,
                                  near=q0, starts=4)
        np.testing.assert_allclose(res.q, direct.q, atol=1e-12)
        np.testing.assert_allclose(ex.q, res.q, atol=np.radians(0.05))  # slider step 0.1°
        M1 = stiffkit.KinematicState(ur5, res.q).frame_placement("tool0")
        np.testing.assert_allclose(M1.translation, M0.translation, atol=1e-6)
        np.testing.assert_allclose(M1.rotation[:, 2], M0.rotation[:, 2], atol=1e-6)

        def along_axis(q):
            C = stiffkit.cartesian_stiffness(ur5, q, frame="tool0").compliance[:3, :3]
            n = M0.rotation[:, 2]
            return float(n @ C @ n)

        assert res.value == pytest.approx(along_axis(res.q), rel=1e-9)
        assert res.reference_value == pytest.approx(along_axis(q0), rel=1e-9)
        assert res.value <= res.reference_value and ex.posture is res
        assert ex._posture_md.visible and f"{res.value:.4g} m/N" in ex._posture_md.content
        ex.set(method="msa")
        ex._clicked(type("E", (), {"target": type("T", (), {"value": "stiffest posture here"}),
                                  "client": None})())
        assert ex.error is not None and "joints or vjm" in ex.error
    finally:
        ex.close()


def test_explorer_actions(explorer, planar):
    ex = explorer
    ex.set(q=np.radians([30.0, -45.0]))
    assert ex.copy_q() == "--q-deg=30,-45" and ex._q_text.value == "--q-deg=30,-45"
    html = ex.static_html()
    assert "MeshCat.Viewer" in html and "stiffkit" in html
    ex.save_scene()  # no client connected: nothing to send, no error
    ex._sliders[0].value = 10.0
    ex.reset()
    np.testing.assert_allclose(ex.coords, Q_2R, atol=1e-12)
    assert "notebook" not in ex._repr_html_() and f'src="{ex.url}"' in ex._repr_html_()


def test_bad_input_before_anything_starts(planar):
    with pytest.raises(InputError, match="valid methods: joints, vjm, msa, components"):
        Explorer(planar, method="fem")
    with pytest.raises(FrameNotFound, match="Available frames"):
        Explorer(planar, frame="no_such_frame")
    assert available_methods(stiffkit.load_robot("rss6")) == ("msa",)


def test_port_in_use_names_a_free_one():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(PortInUse, match=f"port {port} on 127.0.0.1 is in use") as info:
            start_server(port)
        offered = int(str(info.value).split("port ")[2].split(" is free")[0])
        probe = socket.socket()
        try:
            probe.bind(("127.0.0.1", offered))  # the offered port is free
        finally:
            probe.close()
    assert free_port(offered) >= offered


def test_server_listens_on_loopback_only_and_stops():
    server = start_server(0)
    port = server.get_port()
    try:
        assert _listening(port) == {"0100007F"}  # 127.0.0.1, no 0.0.0.0, no IPv6
        assert server.request_share_url() is None  # no public tunnel
    finally:
        stop_server(server)
    assert _listening(port) == set()
    with socket.socket() as c, pytest.raises(OSError) as info:
        c.connect(("127.0.0.1", port))
    assert info.value.errno == errno.ECONNREFUSED


def test_cli_bad_input_is_one_line(capsys, planar):
    from stiffkit.cli import main

    assert main(["explore", "planar_2r", "--method", "fem", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stiffkit: error: method 'fem'") and err.count("\n") == 1
    assert main(["explore", "planar_2r", "--frame", "nope", "--port", "0"]) == 2
    assert "frame 'nope' does not exist" in capsys.readouterr().err
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["explore", "planar_2r", "--port", str(port)]) == 2
        assert "is in use" in capsys.readouterr().err
        assert main(["view", "planar_2r", "--q-deg", "90,-90", "--backend", "viser",
                     "--port", str(port)]) == 2
        assert f"port {port} on 127.0.0.1 is in use" in capsys.readouterr().err


def test_missing_viser_names_the_extra(monkeypatch, planar):
    monkeypatch.setitem(sys.modules, "viser", None)
    with pytest.raises(MissingExtra, match=r"stiffkit\[explore\]"):
        stiffkit.viz.explore(planar)


def test_no_thread_left_serving(planar):
    """Closing an explorer stops its server: the port stops listening."""
    ex = Explorer(planar, q=Q_2R)
    port = ex.server.get_port()
    assert _listening(port) == {"0100007F"}
    ex.close()
    assert _listening(port) == set()


def test_q_text_round_trips_through_q_deg():
    """``copy q`` text read back by the CLI's ``--q-deg`` reader gives the same coordinates
    (prismatic joints stay in metres: the reader converts revolute/continuous joints only)."""
    from stiffkit._cli_joints import read_configuration

    xml = """<robot name="rp"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="r" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="p" type="prismatic"><parent link="b"/><child link="c"/>
      <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/>
      <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint></robot>"""
    robot = stiffkit.load_robot(xml)
    coords = np.array([0.7, 0.123])
    text = q_text(robot, coords)
    assert text.startswith("--q-deg=")
    back, _ = read_configuration(robot, q=None, q_deg=text.split("=", 1)[1])
    np.testing.assert_allclose(back, coords, rtol=1e-6, atol=1e-9)
