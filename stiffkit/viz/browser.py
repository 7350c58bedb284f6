"""Headless Chromium driven over the Chrome DevTools Protocol (tests and screenshots).

Needs Debian's ``chromium`` (``.ci/setup-browser.sh`` installs it) and ``websocket-client``.
WebGL renders in software (SwiftShader), so it works on machines without a GPU or a display.
The browser runs in its own process group with a fresh profile directory; :meth:`Browser.close`
(also run by a finalizer and at exit) kills the whole group and removes the profile.
"""

from __future__ import annotations

import base64
import itertools
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
import weakref
from pathlib import Path

from ..errors import MissingExtra, StiffkitError

__all__ = ["Browser", "BrowserError", "find_chromium", "screenshot", "check_screenshot_support",
           "CHROMIUM_FLAGS"]

#: Flags for a quiet, sandbox-free, software-WebGL headless Chromium.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars",
    "--mute-audio", "--disable-extensions", "--no-default-browser-check",
)


class BrowserError(StiffkitError):
    """Chromium could not be started or did not answer."""


def _websocket():
    try:
        import websocket
    except ImportError:
        raise MissingExtra("driving Chromium needs websocket-client: "
                           "pip install stiffkit[viz]") from None
    return websocket


def check_screenshot_support(executable: str | None = None) -> None:
    """Raise now (before any work) if :func:`screenshot` cannot run: websocket-client
    missing (:class:`MissingExtra`) or no Chromium (:class:`BrowserError`)."""
    _websocket()
    if (executable or find_chromium()) is None:
        raise BrowserError("Debian chromium is not installed: run .ci/setup-browser.sh")


def find_chromium() -> str | None:
    """Path of Debian's ``chromium`` (or ``$STIFFKIT_CHROMIUM``), None when absent."""
    env = os.environ.get("STIFFKIT_CHROMIUM")
    if env:
        return env
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _kill_group(proc: subprocess.Popen, profile: str) -> None:
    try:
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5.0)
        # helpers (zygote, GPU, renderers) share the group: make sure none is left
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    except (OSError, subprocess.TimeoutExpired):  # pragma: no cover
        pass
    finally:
        shutil.rmtree(profile, ignore_errors=True)


class Browser:
    """A headless Chromium page.

    Parameters
    ----------
    width, height : int
        Viewport size [px].
    executable : str, optional
        Chromium binary (default :func:`find_chromium`).
    timeout : float
        Seconds to wait for the browser and for each DevTools reply.
    """

    def __init__(self, *, width: int = 1000, height: int = 700, executable: str | None = None,
                 timeout: float = 30.0):
        websocket = _websocket()
        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError("Debian chromium is not installed: run .ci/setup-browser.sh")
        self.timeout = float(timeout)
        self.width, self.height = int(width), int(height)
        self.profile = tempfile.mkdtemp(prefix="stiffkit-chromium-")
        args = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={self.profile}",
                "--remote-debugging-port=0", "--remote-debugging-address=127.0.0.1",
                f"--window-size={self.width},{self.height}", "about:blank"]
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, start_new_session=True)
        self._finalizer = weakref.finalize(self, _kill_group, self.proc, self.profile)
        self._ids = itertools.count(1)
        self.events: list[dict] = []
        try:
            port = self._port()
            url = self._page_socket(port)
            self._ws = websocket.create_connection(url, timeout=self.timeout,
                                                   suppress_origin=True)
            self.call("Page.enable")
            self.call("Runtime.enable")
            self.call("Emulation.setDeviceMetricsOverride", width=self.width,
                      height=self.height, deviceScaleFactor=1, mobile=False)
        except BaseException:
            self.close()
            raise

    def _port(self) -> int:
        path = Path(self.profile) / "DevToolsActivePort"
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise BrowserError(f"chromium exited at start (code {self.proc.returncode})")
            if path.is_file():
                text = path.read_text().split()
                if text:
                    return int(text[0])
            time.sleep(0.05)
        raise BrowserError(f"chromium did not open its DevTools port in {self.timeout:g} s")

    def _page_socket(self, port: int) -> str:
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list",
                                        timeout=self.timeout) as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
            time.sleep(0.05)
        raise BrowserError("chromium opened no page")

    # ----------------------------------------------------------------- protocol
    def call(self, method: str, **params):
        """Send one DevTools command and return its ``result`` (events are kept in
        :attr:`events`)."""
        import websocket

        msg_id = next(self._ids)
        self._ws.send(json.dumps({"id": msg_id, "method": method, "params": params}))
        deadline = time.monotonic() + self.timeout
        while True:
            if time.monotonic() > deadline:
                raise BrowserError(f"no reply to {method} in {self.timeout:g} s")
            try:
                msg = json.loads(self._ws.recv())
            except websocket.WebSocketTimeoutException:
                raise BrowserError(f"no reply to {method} in {self.timeout:g} s") from None
            if msg.get("id") == msg_id:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error'].get('message')}")
                return msg.get("result", {})
            self.events.append(msg)

    def evaluate(self, expression: str, *, await_promise: bool = True):
        """Evaluate JavaScript in the page and return its (JSON) value."""
        r = self.call("Runtime.evaluate", expression=expression, awaitPromise=await_promise,
                      returnByValue=True)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            text = d.get("exception", {}).get("description") or d.get("text")
            raise BrowserError(f"JavaScript error: {text}")
        return r.get("result", {}).get("value")

    def navigate(self, url: str) -> None:
        """Load ``url`` and wait until the document has loaded."""
        self.call("Page.navigate", url=url)
        self.wait_for("document.readyState === 'complete'")

    def wait_for(self, condition: str, *, timeout: float | None = None) -> None:
        """Wait until the JavaScript ``condition`` is true."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while time.monotonic() < deadline:
            try:
                if self.evaluate(f"!!({condition})"):
                    return
            except BrowserError:
                pass
            time.sleep(0.1)
        raise BrowserError(f"timed out waiting for {condition!r}")

    def screenshot(self) -> bytes:
        """PNG of the viewport."""
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    @property
    def pids(self) -> list[int]:
        """PIDs of the browser's process group (empty once closed)."""
        out = []
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                try:
                    if os.getpgid(int(d.name)) == self.proc.pid:
                        out.append(int(d.name))
                except (ProcessLookupError, PermissionError):
                    continue
        return out

    def close(self) -> None:
        """Close the page and kill every browser process (idempotent)."""
        ws = getattr(self, "_ws", None)
        if ws is not None:
            try:
                ws.close()
            except OSError:  # pragma: no cover
                pass
            self._ws = None
        self._finalizer()

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


#: JavaScript: resolves after the meshcat viewer has rendered two more frames.
RENDERED = ("new Promise(r => { viewer.set_dirty(); requestAnimationFrame(() => "
            "requestAnimationFrame(() => { viewer.render(); r(true); })); })")


def screenshot(page: str, path=None, *, width: int = 1000, height: int = 700,
               settle: float = 0.5, hide_controls: bool = True) -> bytes:
    """Screenshot of a meshcat page: a URL, a file path, or HTML text (written to a temp file).

    Returns the PNG bytes (and writes them to ``path`` when given). ``hide_controls`` hides
    meshcat's "Open Controls" bar.
    """
    tmp = None
    if page.lstrip().startswith("<"):
        tmp = tempfile.NamedTemporaryFile("w", suffix=".html", delete=False, encoding="utf-8")
        tmp.write(page)
        tmp.close()
        page = tmp.name
    url = page if "://" in page else Path(page).resolve().as_uri()
    try:
        with Browser(width=width, height=height) as b:
            b.navigate(url)
            b.wait_for("typeof viewer !== 'undefined' && window.stiffkit_loaded !== false")
            if hide_controls:
                b.evaluate("viewer.gui.domElement.style.display = 'none', true")
            time.sleep(settle)
            b.evaluate(RENDERED)
            png = b.screenshot()
    finally:
        if tmp is not None:
            os.unlink(tmp.name)
    if path is not None:
        Path(path).write_bytes(png)
    return png
