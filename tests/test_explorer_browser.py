"""The explorer driven in a real browser: headless Debian Chromium over the DevTools protocol.

The page is loaded from the explorer's server (127.0.0.1), a joint slider is moved with CDP
mouse events on its track, the method is changed by clicking its dropdown option, and after
each the scene and the text are read back from the page: the ellipsoid's placement from the
three.js object viser draws (found through the page's React tree), the deflection from the
panel's text. References: direct stiffkit.cartesian_stiffness / deflection calls at the q the
page's slider reports, numpy's eigh of C_tt and Pinocchio's forward kinematics. Finally no
server is left listening. Skipped, saying so, only where Chromium is not installed (a failure
instead under ``STIFFKIT_REQUIRE_BROWSER=1``, as ``.ci/run`` sets: tests/browser_required.py).
"""

from __future__ import annotations

import json
import re
import shutil
import time

import browser_required
import numpy as np
import pinocchio as pin
import pytest

import stiffkit

browser_required.require("viser", "viser is missing: pip install stiffkit[explore]")
browser_required.require("websocket", "websocket-client is missing: pip install stiffkit[test]")

WRENCH = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # N along world x at the tip
Q0 = np.radians([90.0, -90.0])

# The viewer context of viser's React app (its scene nodes by name), from any DOM element.
_FIND = r"""
(() => {
  if (window.__viser) return true;
  for (const el of document.querySelectorAll('*')) {
    const k = Object.keys(el).find(k => k.startsWith('__reactFiber$'));
    if (!k) continue;
    for (let f = el[k]; f; f = f.return) {
      const v = f.memoizedProps && f.memoizedProps.value;
      if (v && v.mutable && v.mutable.current && v.mutable.current.nodeRefFromName) {
        window.__viser = v; return true;
      }
    }
  }
  return false;
})()
"""

# Placement of a node's mesh relative to viser's world root (its z-up frame): 4x4 row-major.
_PLACEMENT = r"""
(() => {
  const refs = window.__viser.mutable.current.nodeRefFromName;
  const root = refs[''], node = refs[NAME];
  if (!node) return null;
  let mesh = null;
  node.traverse(o => { if (!mesh && o.isMesh) mesh = o; });
  if (!mesh) return null;
  root.updateMatrixWorld(true);
  const m = root.matrixWorld.clone().invert().multiply(mesh.matrixWorld);
  const e = m.elements;  // column-major
  return [0, 1, 2, 3].map(r => [0, 1, 2, 3].map(c => e[4 * c + r]));
})()
"""

_RECT = r"""
(() => {
  const els = Array.from(document.querySelectorAll(SELECTOR)).filter(
      e => TEXT === null || (e.value !== undefined ? e.value : e.textContent.trim()) === TEXT);
  const e = els[INDEX];
  if (!e) return null;
  e.scrollIntoView({block: 'center'});
  const r = e.getBoundingClientRect();
  return [r.left, r.top, r.width, r.height];
})()
"""


def _rect(browser, selector, index=0, text=None):
    return browser.evaluate(_RECT.replace("SELECTOR", json.dumps(selector))
                            .replace("TEXT", json.dumps(text)).replace("INDEX", str(index)))


def _click(browser, x, y) -> None:
    for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
        browser.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left",
                     clickCount=1)


def _text(browser) -> str:
    return browser.evaluate("document.body.innerText")


def _numbers(text: str, name: str, unit: str) -> np.ndarray:
    m = re.search(re.escape(name) + r" = \[([^\]]+)\] " + re.escape(unit), text)
    assert m, f"{name} [{unit}] not in the page: {text[:400]}"
    return np.array([float(v) for v in m.group(1).split(",")])


def _assert_printed(printed, exact, digits=4):
    """``printed`` equals ``exact`` to the printed precision (``digits`` significant)."""
    for p, e in zip(printed, exact, strict=True):
        half = 0.5 * 10.0 ** (math_floor_log10(e) - digits + 1) if e != 0 else 1e-12
        assert abs(p - e) <= half * (1 + 1e-9), (printed, exact)


def math_floor_log10(x: float) -> int:
    return int(np.floor(np.log10(abs(x))))


@pytest.fixture(scope="module")
def browser():
    if shutil.which("chromium") is None:
        browser_required.unavailable("Debian chromium not installed: run .ci/setup-browser.sh")
    from stiffkit.viz.browser import Browser

    b = Browser(width=900, height=800, timeout=120.0)
    try:
        yield b
    finally:
        b.close()


def _expected(robot, q, method, ex):
    """Ellipsoid placement and deflection from direct calls (no overlay code)."""
    r = stiffkit.cartesian_stiffness(robot, q, method=method)
    d = stiffkit.deflection(robot, q, WRENCH, method=method)
    lam, V = np.linalg.eigh(r.compliance[:3, :3])
    scale = ex.overlays.ellipsoids[0].scale  # stated in the legend, fixed while exploring
    s = np.maximum(np.clip(lam, 0, None) * scale, 0.02 * lam[-1] * scale)  # drawn floor
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    centre = np.array(data.oMf[robot.model.getFrameId(robot.tip_frame)].translation)
    return V @ np.diag(s**2) @ V.T, centre, d


def _check_page(browser, robot, ex, q, method):
    A_exp, c_exp, d = _expected(robot, q, method, ex)
    text = _text(browser)
    assert f"method {method}" in text
    _assert_printed(_numbers(text, "δp", "mm"), 1e3 * d.translation)
    _assert_printed(_numbers(text, "δφ", "mrad"), 1e3 * d.rotation)
    T = np.array(browser.evaluate(_PLACEMENT.replace(
        "NAME", json.dumps("/stiffkit/ellipsoid/translation/surface"))))
    A = T[:3, :3]
    np.testing.assert_allclose(A @ A.T, A_exp, rtol=0, atol=1e-6 * np.max(A_exp))
    np.testing.assert_allclose(T[:3, 3], c_exp, atol=1e-6)
    return text


def _wait_text(browser, pattern, timeout=60.0):
    browser.wait_for(f"/{pattern}/.test(document.body.innerText)", timeout=timeout)


def test_slider_and_method_through_the_page(browser):
    from stiffkit.viz.explorer import Explorer

    robot = stiffkit.load_robot("planar_2r")
    ex = Explorer(robot, q=Q0, method="joints", wrench=WRENCH, port=0)
    port = ex.server.get_port()
    try:
        browser.navigate(ex.url)
        browser.wait_for(_FIND, timeout=60)
        browser.wait_for("window.__viser.mutable.current.nodeRefFromName"
                         "['/stiffkit/ellipsoid/translation/surface'] !== undefined", timeout=60)
        _wait_text(browser, "δp = \\[")
        first = _check_page(browser, robot, ex, Q0, "joints")

        # drag the elbow slider: press on its track at 30 % of the width
        track = _rect(browser, ".mantine-Slider-root", index=1)
        assert track is not None, "no slider on the page"
        n0 = ex.updates
        _click(browser, track[0] + 0.3 * track[2], track[1] + 0.5 * track[3])
        browser.wait_for("document.querySelectorAll('[role=slider]')[1]"
                         ".getAttribute('aria-valuenow') !== '-90'", timeout=30)
        deadline = time.monotonic() + 30
        while ex.updates == n0 and time.monotonic() < deadline:
            time.sleep(0.05)
        value = float(browser.evaluate("document.querySelectorAll('[role=slider]')[1]"
                                       ".getAttribute('aria-valuenow')"))
        assert -170 < value < -20 and value != -90.0
        q1 = np.radians([90.0, value])
        np.testing.assert_allclose(ex.q, q1, atol=1e-9)  # the server got the page's value
        _wait_text(browser, "δp = \\[", timeout=5)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # the text follows the scene
            if _text(browser) != first:
                break
            time.sleep(0.1)
        moved = _check_page(browser, robot, ex, q1, "joints")
        assert moved != first

        # the method dropdown: open it, click "vjm"
        box = _rect(browser, "input.mantine-Select-input", text="joints")
        assert box is not None, "no method dropdown"
        _click(browser, box[0] + 0.5 * box[2], box[1] + 0.5 * box[3])
        browser.wait_for("Array.from(document.querySelectorAll('[role=option]'))"
                         ".some(o => o.textContent.trim() === 'vjm')", timeout=20)
        opt = _rect(browser, "[role=option]", text="vjm")
        _click(browser, opt[0] + 0.5 * opt[2], opt[1] + 0.5 * opt[3])
        _wait_text(browser, "method vjm", timeout=30)
        vjm = _check_page(browser, robot, ex, q1, "vjm")
        assert _numbers(vjm, "δp", "mm")[0] > _numbers(moved, "δp", "mm")[0] > 0  # beams add
        assert not ex.error
        shot = browser.screenshot()
        assert shot[:8] == b"\x89PNG\r\n\x1a\n"
    finally:
        ex.close()
    from test_viz_viser import _listening

    assert _listening(port) == set(), "the explorer's server is still listening"
