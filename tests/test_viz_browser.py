"""The meshcat scene really drawn in a real browser, and the server's lifecycle.

Headless Debian Chromium (software WebGL) is driven over the Chrome DevTools Protocol
(stiffkit.viz.browser). For the live viewer (meshcat server URL) and the static HTML export it
checks, through the page's ``viewer`` object, that the robot, the compliance ellipsoid, the
deflected ghost, the wrench arrows and the map point cloud are in the three.js scene with their
geometry, visible, at the placements the overlays computed; and that each is drawn: a
screenshot with only that item shown differs from one of the empty scene inside the item's
projected screen box. Skipped, saying so, only where Chromium (or meshcat, websocket-client,
pillow) is not installed — except under ``STIFFKIT_REQUIRE_BROWSER=1``, which ``.ci/run`` sets:
there a missing browser fails the run instead of hiding every browser test behind a skip.

The server tests (loopback only, no process left behind when the owner is killed, no hang on a
dead server) need no browser.
"""

from __future__ import annotations

import gc
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import browser_required
import numpy as np
import pytest

import stiffkit

Q = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
WRENCH = np.array([0.0, 0.0, -100.0, 0.0, 0.0, 0.0])  # N at tool0, world axes
N_MAP = 150

_unavailable, _require = browser_required.unavailable, browser_required.require


_require("meshcat", "meshcat is missing: pip install stiffkit[viz]")


def _running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie waiting to be reaped."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _wait_gone(pid: int, timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not _running(pid):
            return True
        time.sleep(0.05)
    return False


# ---------------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def chromium():
    if shutil.which("chromium") is None:
        _unavailable("Debian chromium not installed: run .ci/setup-browser.sh")
    _require("websocket", "websocket-client is missing: pip install stiffkit[test]")
    _require("PIL", "pillow is missing: pip install stiffkit[viz]")
    return shutil.which("chromium")


@pytest.fixture(scope="module")
def browser(chromium):
    from stiffkit.viz.browser import Browser

    b = Browser(width=900, height=640, timeout=30.0)
    leader = b.proc.pid
    try:
        yield b
    finally:
        b.close()
        assert _wait_gone(leader), "chromium is still running"
        assert not [p for p in b.pids if _running(p)], "chromium helpers left behind"


def _map_samples(robot, n: int):
    from stiffkit.indices import scalar_indices

    rng = np.random.default_rng(11)
    qs = Q + rng.uniform(-0.6, 0.6, (n, 6))
    pos, k = [], []
    for q in qs:
        r = stiffkit.cartesian_stiffness(robot, q)
        pos.append(stiffkit.KinematicState(robot, q).frame_placement("tool0").translation)
        k.append(float(scalar_indices(r.compliance)["k_min"]))
    return np.array(pos), np.array(k)


@pytest.fixture(scope="module")
def scene(chromium, ur5):
    """ur5 with ellipsoid, ghost (vjm), force arrow and a map, on a live server."""
    from stiffkit.viz import Viewer

    viewer = Viewer(ur5)  # a server on 127.0.0.1
    server = viewer.window.server
    try:
        ov = viewer.show(Q, wrench=WRENCH, method="vjm")
        pos, k = _map_samples(ur5, N_MAP)
        cloud = viewer.show_map(positions=pos, values=k, index="k_min", unit="N/m")
        yield viewer, ov, cloud
    finally:
        viewer.close()
        assert _wait_gone(server.pid), "the meshcat server is still running"


@pytest.fixture(scope="module")
def static_page(scene, tmp_path_factory):
    viewer, _, _ = scene
    return viewer.save_html(tmp_path_factory.mktemp("viz") / "ur5.html")


# ---------------------------------------------------------------------------------- page helpers
_NODES_JS = r"""
(() => {
  const THREE = MeshCat.THREE;
  function lookup(path) {
    let node = viewer.scene_tree;
    for (const part of path.split("/")) {
      node = node.children[part];
      if (node === undefined) return null;
    }
    return node;
  }
  function shown(obj) { for (let o = obj; o; o = o.parent) if (!o.visible) return false;
                        return true; }
  function describe(path) {
    const node = lookup(path);
    if (node === null) return null;
    let meshes = 0, vertices = 0, points = 0, sprites = 0, opacity = [], kinds = [];
    node.object.traverse(o => {
      if (o.isSprite) { sprites++; return; }
      if (o.geometry && o.geometry.attributes && o.geometry.attributes.position) {
        const n = o.geometry.attributes.position.count;
        if (o.isPoints) points += n; else { meshes++; vertices += n; }
        kinds.push(o.geometry.type);
        const m = Array.isArray(o.material) ? o.material[0] : o.material;
        if (m) opacity.push(m.transparent ? m.opacity : 1.0);
      }
    });
    return {matrix: Array.from(node.object.matrix.elements), shown: shown(node.object),
            children: Object.keys(node.children), meshes, vertices, points, sprites, opacity,
            kinds};
  }
  viewer.scene.updateMatrixWorld(true);
  const out = {};
  for (const p of PATHS) out[p] = describe(p);
  return out;
})()
"""

_BOX_JS = r"""
(() => {
  const THREE = MeshCat.THREE;
  viewer.scene.updateMatrixWorld(true);
  const node = viewer.scene_tree.find(PATH.split("/"));
  const box = new THREE.Box3().setFromObject(node.object);
  if (box.isEmpty()) return null;
  const w = viewer.renderer.domElement.clientWidth, h = viewer.renderer.domElement.clientHeight;
  let x0 = w, y0 = h, x1 = 0, y1 = 0;
  for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y])
    for (const z of [box.min.z, box.max.z]) {
      const p = new THREE.Vector3(x, y, z).project(viewer.camera);
      const px = (p.x + 1) / 2 * w, py = (1 - p.y) / 2 * h;
      x0 = Math.min(x0, px); x1 = Math.max(x1, px); y0 = Math.min(y0, py); y1 = Math.max(y1, py);
    }
  return [Math.max(0, Math.floor(x0)), Math.max(0, Math.floor(y0)),
          Math.min(w, Math.ceil(x1)), Math.min(h, Math.ceil(y1))];
})()
"""

_SHOW_ONLY_JS = r"""
(async () => {
  const root = viewer.scene_tree.find(["meshcat", "stiffkit"]);
  root.object.visible = ONLY !== "none";
  for (const [name, child] of Object.entries(root.children))
    child.object.visible = ONLY === "all" || name === ONLY;
  const legend = document.getElementById("stiffkit-legend");
  if (legend) legend.style.visibility = "hidden";
  viewer.set_dirty();
  for (let i = 0; i < 3; i++) await new Promise(r => requestAnimationFrame(r));
  return true;
})()
"""

BASE = "meshcat/stiffkit"


def _nodes(browser, paths):
    return browser.evaluate(_NODES_JS.replace("PATHS", json.dumps(paths)))


def _matrix(desc) -> np.ndarray:
    return np.array(desc["matrix"]).reshape(4, 4).T  # three.js stores column-major


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _changed_fraction(a: np.ndarray, b: np.ndarray, box) -> float:
    x0, y0, x1, y1 = box
    diff = np.abs(a[y0:y1, x0:x1] - b[y0:y1, x0:x1]).max(axis=2)
    return float(np.mean(diff > 24)) if diff.size else 0.0


def _show_only(browser, name: str) -> np.ndarray:
    browser.evaluate(_SHOW_ONLY_JS.replace("ONLY", json.dumps(name)))
    return _image(browser.screenshot())


def _wait_for_scene(browser, viewer) -> None:
    """All commands handled (live: counted by the page; static: the page's flag), and the
    sprites' images decoded (they are added to the scene once loaded)."""
    if browser.evaluate("typeof window.stiffkit_loaded") == "boolean":
        browser.wait_for("window.stiffkit_loaded === true")
    else:
        n = len(viewer.window.commands())
        browser.wait_for(f"viewer.num_messages_received >= {n}", timeout=30)
    browser.wait_for(f"viewer.scene_tree.find({json.dumps(BASE.split('/'))})"
                     ".children.labels.object.children.length > 0", timeout=20)


def _check_scene_graph(browser, viewer, ov, cloud) -> dict:
    ghost_objects = [p.split("/")[-1] for p, _, _ in viewer._ghost]
    force = ov.arrows[0]
    paths = [f"{BASE}/robot/visuals", f"{BASE}/ghost/visuals", f"{BASE}/ghost/centre_lines",
             f"{BASE}/ellipsoid/translation", f"{BASE}/ellipsoid/translation/surface",
             f"{BASE}/wrench/force/shaft", f"{BASE}/wrench/force/head1", f"{BASE}/map/points",
             f"{BASE}/labels"]
    nodes = _nodes(browser, paths)
    missing = [p for p, d in nodes.items() if d is None]
    assert not missing, f"not in the scene: {missing}"
    assert all(d["shown"] for d in nodes.values()), {p: d["shown"] for p, d in nodes.items()}
    robot = nodes[f"{BASE}/robot/visuals"]
    assert sorted(robot["children"]) == sorted(o.name for o in viewer.visual_model.geometryObjects)
    assert robot["meshes"] >= 7 and robot["vertices"] > 10_000  # the UR5 Collada meshes
    ghost = nodes[f"{BASE}/ghost/visuals"]
    assert sorted(ghost["children"]) == sorted(ghost_objects)
    assert ghost["vertices"] > 10_000
    np.testing.assert_allclose(ghost["opacity"], ov.ghost.color[3], atol=1e-6)
    lines = nodes[f"{BASE}/ghost/centre_lines"]
    assert len(lines["children"]) == len(ov.ghost.centre_lines) == 3 and lines["meshes"] == 24
    ell = nodes[f"{BASE}/ellipsoid/translation"]
    np.testing.assert_allclose(_matrix(ell), ov.ellipsoids[0].transform, rtol=0, atol=1e-9)
    assert nodes[f"{BASE}/ellipsoid/translation/surface"]["kinds"] == ["SphereGeometry"]
    shaft = _matrix(nodes[f"{BASE}/wrench/force/shaft"])
    np.testing.assert_allclose(shaft[:3, 1] / np.linalg.norm(shaft[:3, 1]), force.direction,
                               atol=1e-9)
    np.testing.assert_allclose(shaft, force.parts()[0].transform(), atol=1e-9)
    assert nodes[f"{BASE}/wrench/force/head1"]["kinds"] == ["CylinderGeometry"]
    assert nodes[f"{BASE}/map/points"]["points"] == N_MAP == len(cloud.values)
    assert nodes[f"{BASE}/labels"]["sprites"] == len(ov.labels)
    return nodes


def _check_drawn(browser) -> dict:
    """Each item alone against the empty scene, inside its projected screen box."""
    empty = _show_only(browser, "none")
    out = {}
    for name in ("robot", "ghost", "ellipsoid", "wrench", "map"):
        shot = _show_only(browser, name)
        box = browser.evaluate(_BOX_JS.replace("PATH", json.dumps(f"{BASE}/{name}")))
        assert box is not None and box[2] > box[0] and box[3] > box[1], (name, box)
        out[name] = _changed_fraction(shot, empty, box)
    _show_only(browser, "all")
    thresholds = {"robot": 0.05, "ghost": 0.05, "ellipsoid": 0.05, "wrench": 0.05, "map": 0.008}
    low = {k: round(v, 4) for k, v in out.items() if v < thresholds[k]}
    assert not low, f"drawn pixel fraction below threshold: {low} (all: {out})"
    return out


# ---------------------------------------------------------------------------------- browser tests
def test_live_viewer_draws_every_overlay(browser, scene):
    viewer, ov, cloud = scene
    assert viewer.url.startswith("http://127.0.0.1:")
    browser.navigate(viewer.url)
    _wait_for_scene(browser, viewer)
    nodes = _check_scene_graph(browser, viewer, ov, cloud)
    legend = _nodes(browser, [f"{BASE}/legend"])[f"{BASE}/legend"]
    assert legend is not None and legend["sprites"] == 1  # the live legend is a sprite
    assert nodes[f"{BASE}/robot/visuals"]["shown"]
    _check_drawn(browser)


def test_static_html_draws_every_overlay_without_a_server(browser, scene, static_page):
    viewer, ov, cloud = scene
    html = static_page.read_text(encoding="utf-8")
    assert "viewer.connect()" not in html
    browser.navigate(static_page.as_uri())
    _wait_for_scene(browser, viewer)
    assert browser.evaluate("window.stiffkit_errors") == []
    _check_scene_graph(browser, viewer, ov, cloud)
    assert _nodes(browser, [f"{BASE}/legend"])[f"{BASE}/legend"] is None  # an HTML overlay
    img = browser.evaluate("(() => { const i = document.querySelector('#stiffkit-legend img');"
                           " return i ? [i.naturalWidth, i.naturalHeight, i.alt] : null; })()")
    assert img is not None and img[0] > 200 and img[1] > 50
    assert "k_min [N/m]" in img[2] and "exaggerated x" in img[2] and "m per m/N" in img[2]
    _check_drawn(browser)


def test_static_animation_moves_robot_ellipsoid_and_ghost(browser, planar, tmp_path):
    from stiffkit.viz import Viewer

    qs = np.radians([[90.0, -90.0], [60.0, -60.0], [30.0, -30.0]])
    with Viewer(planar, server=False) as v:
        frames = v.animate(qs, wrench=[1.0, 0, 0, 0, 0, 0], method="vjm", fps=2.0, play=False)
        page = v.save_html(tmp_path / "anim.html")
    browser.navigate(page.as_uri())
    browser.wait_for("window.stiffkit_loaded === true")
    assert browser.evaluate("window.stiffkit_errors") == []
    duration = browser.evaluate("Math.max(...viewer.animator.actions.map(a => a._clip.duration))")
    assert duration == pytest.approx(1.0)  # 3 frames at 2 fps
    browser.evaluate("viewer.animator.play(), viewer.animator.seek(1.0), true")
    ell, link, piece = (f"{BASE}/ellipsoid/translation", f"{BASE}/robot/visuals/link2_0",
                        f"{BASE}/ghost/centre_lines/link_link2_0/0")
    nodes = _nodes(browser, [ell, link, piece])
    last = frames[-1]
    np.testing.assert_allclose(_matrix(nodes[ell]), last.ellipsoids[0].transform, atol=1e-6)
    expected = v._robot_transforms("robot", v.visual_model, v._joint_placements(last.q))
    np.testing.assert_allclose(_matrix(nodes[link]), expected["stiffkit/robot/visuals/link2_0"],
                               atol=1e-6)
    bent = v._line_pieces(last.ghost.centre_lines[1])[0].transform()
    np.testing.assert_allclose(_matrix(nodes[piece]), bent, atol=1e-6)


def test_screenshot_helper_writes_a_png(browser, planar, tmp_path):
    from stiffkit.viz import Viewer
    from stiffkit.viz.browser import screenshot

    with Viewer(planar, server=False) as v:
        v.show(np.radians([90.0, -90.0]), wrench=[1.0, 0, 0, 0, 0, 0])
        png = screenshot(v.static_html(), tmp_path / "shot.png", width=400, height=300)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and (tmp_path / "shot.png").read_bytes() == png
    assert _image(png).shape == (300, 400, 3)


# ------------------------------------------------------------------------------- server lifecycle
def _listening_ports(pid: int) -> dict[int, str]:
    """TCP ports the process listens on → local address (hex, as in /proc/net/tcp)."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                cols = line.split()
                if cols[3] == "0A" and cols[9] in inodes:  # LISTEN
                    addr, port = cols[1].rsplit(":", 1)
                    out[int(port, 16)] = addr
    return out


def test_server_listens_on_loopback_only():
    from stiffkit.viz import MeshcatServer

    with MeshcatServer() as server:
        ports = _listening_ports(server.pid)
        web = int(server.web_url.split(":")[2].split("/")[0])
        zmq = int(server.zmq_url.rsplit(":", 1)[1])
        assert {web, zmq} <= set(ports), ports
        assert set(ports.values()) == {"0100007F"}, ports  # 127.0.0.1, no IPv6, no 0.0.0.0
    assert _wait_gone(server.pid)


def test_no_server_left_when_the_owner_is_killed(tmp_path):
    code = ("import time\nfrom stiffkit.viz.server import MeshcatServer\n"
            "s = MeshcatServer()\nprint(s.pid, flush=True)\ntime.sleep(60)\n")
    owner = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    pid = None
    try:
        pid = int(owner.stdout.readline())
        assert _running(pid)
        owner.send_signal(signal.SIGKILL)  # no atexit, no finalizer: only the watchdog
        owner.wait(timeout=5)
        assert _wait_gone(pid, timeout=5.0), "the server outlived its killed owner"
    finally:
        if owner.poll() is None:
            owner.kill()
        owner.stdout.close()
        if pid is not None and _running(pid):
            os.kill(pid, signal.SIGKILL)


def test_dead_server_raises_instead_of_hanging(planar):
    from stiffkit.viz import Viewer, ViewerUnavailable

    v = Viewer(planar, timeout=1.0)
    try:
        os.kill(v.window.server.pid, signal.SIGKILL)
        assert _wait_gone(v.window.server.pid)
        t0 = time.monotonic()
        with pytest.raises(ViewerUnavailable, match="did not answer"):
            v.show(np.radians([90.0, -90.0]))
        assert time.monotonic() - t0 < 5.0
    finally:
        v.close()


def test_viewer_closes_its_server_when_collected(planar):
    from stiffkit.viz import Viewer
    from stiffkit.viz.server import live_servers

    v = Viewer(planar)
    pid = v.window.server.pid
    assert _running(pid) and pid in [s.pid for s in live_servers()]
    del v
    gc.collect()
    assert _wait_gone(pid), "the server outlived its garbage-collected viewer"
