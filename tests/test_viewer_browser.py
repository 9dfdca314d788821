"""The viewer page in a real headless Chromium, driven through the DevTools protocol.

The browser is driven over ``--remote-debugging-pipe`` (JSON messages separated by NUL bytes on
file descriptors 3 and 4, the transport Puppeteer and Playwright use), so the only requirement is
a ``chromium`` binary: no driver, no websocket library (docs/viewer.md). Every test skips cleanly
when no Chromium is installed (Debian: ``apt-get install chromium``; or set ``POLHODE_CHROMIUM``).
"""
from __future__ import annotations

import base64
import dataclasses
import fcntl
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import polhode
from polhode import viewer

PAYLOAD = ('</script><script>window.__pwned = 1</script><img src=x '
           'onerror="window.__pwned = 2"><!-- & "quoted"')

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--hide-scrollbars",
                  "--mute-audio", "--remote-debugging-pipe")


def find_chromium():
    """The Chromium executable: ``$POLHODE_CHROMIUM`` or the first on PATH, else None."""
    env = os.environ.get("POLHODE_CHROMIUM")
    if env:
        return env if os.path.exists(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


_TRAMPOLINE = ("import os, sys; os.dup2(int(sys.argv[1]), 3); os.dup2(int(sys.argv[2]), 4); "
               "os.execv(sys.argv[3], sys.argv[3:])")


def _high_fd(fd):
    """A duplicate of ``fd`` numbered 10 or more (the original is closed)."""
    high = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return high


class Browser:
    """A minimal DevTools-protocol client over Chromium's debugging pipe (fds 3 and 4)."""

    def __init__(self, executable, timeout=20.0):
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="polhode-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        # the child's ends move above 9 so that the redirections 3<& and 4>& cannot clash
        to_chrome_r, from_chrome_w = (_high_fd(to_chrome_r), _high_fd(from_chrome_w))
        flags = [*CHROMIUM_FLAGS, f"--user-data-dir={self.profile}", "about:blank"]
        # a Python trampoline maps our pipe ends onto the descriptors 3 (commands) and
        # 4 (replies) and execs Chromium (dash cannot redirect descriptors above 9)
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _TRAMPOLINE, str(to_chrome_r), str(from_chrome_w),
             executable, *flags],
            pass_fds=(to_chrome_r, from_chrome_w), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._replies = {}
        self._cond = threading.Condition(threading.RLock())   # predicates may take it again
        self.events = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.session = None

    def _read(self):
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_chrome, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._replies[None] = "closed"
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                with self._cond:
                    if "id" in msg:
                        self._replies[msg["id"]] = msg
                    else:
                        self.events.append(msg)
                    self._cond.notify_all()

    def call(self, method, params=None, *, session=True, timeout=None):
        """Send one command and wait for its reply; raises on a protocol error."""
        with self._cond:
            self._next_id += 1
            mid = self._next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + (timeout or self.timeout)
        with self._cond:
            while mid not in self._replies:
                if None in self._replies:
                    raise RuntimeError(f"chromium closed the pipe during {method}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no reply to {method}")
                self._cond.wait(left)
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def open_page(self, width=1200, height=1000):
        target = self.call("Target.createTarget", {"url": "about:blank"}, session=False)
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target["targetId"], "flatten": True},
                                 session=False)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable")
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def goto(self, url):
        """Navigate, wait for the load event; returns the events seen since (console etc.)."""
        with self._cond:
            self.events.clear()
        self.call("Page.navigate", {"url": url})
        self.wait_for(lambda: any(e.get("method") == "Page.loadEventFired" for e in self.events))

    def wait_for(self, predicate, timeout=None, what="condition"):
        deadline = time.monotonic() + (timeout or self.timeout)
        while time.monotonic() < deadline:
            with self._cond:
                if predicate():
                    return
            time.sleep(0.02)
        raise TimeoutError(f"waiting for {what}")

    def eval(self, expression):
        """Value of a JavaScript expression in the page (JSON round trip)."""
        res = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True})
        if "exceptionDetails" in res:
            raise RuntimeError(f"{expression}: {res['exceptionDetails']}")
        return res["result"].get("value")

    def wait_js(self, expression, timeout=None):
        deadline = time.monotonic() + (timeout or self.timeout)
        while time.monotonic() < deadline:
            if self.eval(expression):
                return
            time.sleep(0.02)
        raise TimeoutError(f"waiting for {expression}")

    def rect(self, selector):
        """``[x, y, width, height]`` (CSS px) of the first element matching ``selector``."""
        return self.eval("(function () { var b = document.querySelector(" + json.dumps(selector)
                         + ").getBoundingClientRect(); return [b.x, b.y, b.width, b.height]; })()")

    def click(self, selector):
        """A real mouse click (press and release) at the centre of the element."""
        x, y, w, h = self.rect(selector)
        r = (x + w / 2, y + h / 2)
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": r[0], "y": r[1],
                                                   "button": "left", "clickCount": 1})

    def drag(self, selector, dx, dy, steps=5):
        x, y, w, h = self.rect(selector)
        r = (x + w / 2, y + h / 2)
        x, y = r
        self.call("Input.dispatchMouseEvent", {"type": "mousePressed", "x": x, "y": y,
                                               "button": "left", "clickCount": 1})
        for i in range(1, steps + 1):
            self.call("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": x + dx * i / steps,
                                                   "y": y + dy * i / steps, "button": "left",
                                                   "buttons": 1})
        self.call("Input.dispatchMouseEvent", {"type": "mouseReleased", "x": x + dx,
                                               "y": y + dy, "button": "left", "clickCount": 1})

    def screenshot(self, selector):
        """RGB pixels (h, w, 3) uint8 of the element's box, from a real page screenshot."""
        from PIL import Image

        b = self.rect(selector)
        png = self.call("Page.captureScreenshot", {"format": "png", "clip": {
            "x": b[0], "y": b[1], "width": b[2], "height": b[3], "scale": 1}})["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(png))).convert("RGB"))

    def problems(self):
        """Console errors and warnings, uncaught exceptions and log errors seen so far."""
        out = []
        with self._cond:
            events = list(self.events)
        for e in events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(f"exception: {p['exceptionDetails'].get('text')} "
                           f"{p['exceptionDetails'].get('exception', {}).get('description')}")
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning",
                                                                        "assert"):
                out.append(f"console.{p['type']}: {p.get('args')}")
            elif m == "Log.entryAdded" and p["entry"].get("level") in ("error", "warning"):
                out.append(f"log {p['entry']['level']}: {p['entry'].get('text')}")
        return out

    def requests(self):
        """URLs of every network request the page made since the last navigation."""
        with self._cond:
            return [e["params"]["request"]["url"] for e in self.events
                    if e.get("method") == "Network.requestWillBeSent"]

    def close(self):
        try:
            self.call("Browser.close", session=False, timeout=5)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=5)
        for fd in (self._to_chrome, self._from_chrome):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)


# ----- fixtures ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def browser():
    exe = find_chromium()
    if exe is None:
        pytest.skip("no Chromium found: apt-get install chromium, or set POLHODE_CHROMIUM "
                    "to an existing Chromium or Chrome binary")
    b = Browser(exe)
    try:
        b.open_page()
    except Exception:
        b.close()
        raise
    yield b
    b.close()


def uniform_spin(n, rate, t_final, inertia, name="test body"):
    """Spin about body axis 3: q(t) = [cos(rate t/2), 0, 0, sin(rate t/2)]."""
    t = np.linspace(0.0, t_final, n)
    q = np.column_stack([np.cos(rate * t / 2), np.zeros(n), np.zeros(n), np.sin(rate * t / 2)])
    return polhode.Trajectory(polhode.Spacecraft(inertia, name=name), t, q,
                              np.tile([0.0, 0.0, rate], (n, 1)), np.zeros((n, 0)),
                              np.zeros((n, 0)), None, None, {"method": "exact"})


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """The pages under test, written once: the flip, a payload name, corrupted copies."""
    d = tmp_path_factory.mktemp("pages")
    flip = polhode.simulate([10.0, 12.0, 15.0], [0.02, 3.0, 0.02], 20.0, method="exact",
                            q0=Rotation.from_rotvec([0.3, -0.2, 0.5]).as_quat(scalar_first=True),
                            sample_dt=0.05)
    flip = dataclasses.replace(flip, spacecraft=polhode.Spacecraft([10.0, 12.0, 15.0],
                                                                   name="flip"))
    out = {"flip": d / "flip.html", "payload": d / "payload.html", "traj": flip}
    viewer.write_html(flip, out["flip"])
    payload = uniform_spin(50, 1.0, 5.0, [1.0, 2.0, 2.5], name=PAYLOAD)
    viewer.write_html(payload, out["payload"], notes=[PAYLOAD])
    good = out["flip"].read_text(encoding="utf-8")
    block = re.compile(r'(<script type="application/json" id="polhode-data">)(.*?)(</script>)',
                       re.DOTALL)
    data = json.loads(block.search(good).group(2))

    def variant(name, text):
        out[name] = d / f"{name}.html"
        out[name].write_text(text, encoding="utf-8")

    variant("truncated", block.sub(lambda m: m.group(1) + m.group(2)[:5000] + m.group(3), good))
    variant("missing", block.sub("", good))
    variant("empty", block.sub(lambda m: m.group(1) + m.group(3), good))
    bad = dict(data, q=data["q"][:-4])
    variant("short_q", block.sub(lambda m: m.group(1) + json.dumps(bad) + m.group(3), good))
    bad = dict(data, version=2)
    variant("version", block.sub(lambda m: m.group(1) + json.dumps(bad) + m.group(3), good))
    return out


def load(browser, path):
    browser.goto(path.resolve().as_uri())
    browser.wait_js("window.__polhode && (window.__polhode.ready || "
                    "window.__polhode.error !== null)")


def visible_text(browser, selector):
    """The rendered text of ``selector`` ('' when it is not displayed)."""
    return browser.eval("(function () { var e = document.querySelector(" + json.dumps(selector)
                        + "); return e && e.offsetParent !== null ? e.innerText : ''; })()")


# ----- tests -------------------------------------------------------------------------------------
def test_page_loads_without_errors_or_requests(browser, pages):
    load(browser, pages["flip"])
    assert browser.eval("window.__polhode.error") is None
    assert browser.eval("window.__polhode.ready") is True
    assert browser.eval("window.__polhode.samples") == len(pages["traj"])
    assert visible_text(browser, "#name") == "flip"
    assert visible_text(browser, "#error") == "" and visible_text(browser, "#status") == ""
    assert "t = 0.000 s" in visible_text(browser, "#time")
    time.sleep(0.2)                                    # let late console messages arrive
    assert browser.problems() == []
    assert browser.requests() == [pages["flip"].resolve().as_uri()]


def test_pressing_play_advances_time_and_pause_stops_it(browser, pages):
    load(browser, pages["flip"])
    speed = browser.eval("window.__polhode.speed")
    before = browser.eval("document.getElementById('time').textContent")
    start = time.monotonic()
    browser.click("#play")
    browser.wait_js("window.__polhode.t > 0.2")
    browser.click("#play")                             # the same button now pauses
    elapsed = time.monotonic() - start
    t = browser.eval("window.__polhode.t")
    assert browser.eval("window.__polhode.playing") is False
    assert 0.2 < t <= speed * elapsed + 1e-9           # playback never runs ahead of the clock
    after = browser.eval("document.getElementById('time').textContent")
    assert after != before and f"t = {t:.3f} s" in after
    time.sleep(0.15)
    assert browser.eval("window.__polhode.t") == t     # paused: time stands still
    assert browser.eval("document.getElementById('play').textContent") == "Play"
    assert browser.problems() == []


def test_displayed_state_matches_scipy(browser, pages):
    # the page's quaternion -> matrix and its attitude between samples against the Python
    # implementation of the same reconstruction (scipy Rotation), and against the closed form
    # the trajectory came from (method="exact"), to the scheme's own error
    traj = pages["traj"]
    load(browser, pages["flip"])
    motion = polhode.free.exact([10.0, 12.0, 15.0], [0.02, 3.0, 0.02], q0=traj.q[0])
    # the reconstruction's leading error at mid-interval: |dw/dt| dt^2 / 8 (as for slerp)
    dt = traj.t[1] - traj.t[0]
    bound = 1.05 * np.max(np.linalg.norm(np.diff(traj.omega, axis=0), axis=1)) * dt / 8
    for t in map(float, (traj.t[37], 0.5 * (traj.t[100] + traj.t[101]), 13.3217)):
        cur = browser.eval(f"(window.__polhode.seek({t!r}), window.__polhode.current)")
        R = viewer.interpolate_attitude(traj.t, traj.q, traj.omega, [t])
        np.testing.assert_allclose(cur["C_NB"], R.as_matrix()[0], atol=1e-9)
        if t != traj.t[37]:
            closed = Rotation.from_quat(motion.attitude([t])[0], scalar_first=True)
            assert (R * closed.inv()).magnitude()[0] < bound           # 6e-4 rad here
        w = np.array([np.interp(t, traj.t, traj.omega[:, k]) for k in range(3)])
        np.testing.assert_allclose(cur["omega_B"], w, rtol=1e-9)
        np.testing.assert_allclose(cur["H_N"], R.apply(traj.spacecraft.inertia @ w)[0],
                                   rtol=1e-9, atol=1e-9 * np.linalg.norm(w) * 15)
        assert f"t = {t:.3f} s" in visible_text(browser, "#time")
        assert f"{w[1]:.4f}" in visible_text(browser, "#rates")


def test_fast_spinner_turns_forward_between_samples(browser, tmp_path):
    """A 0.08 s spin period sampled every 0.05 s (225 deg per sample): the shortest-arc slerp
    showed it turning 135 deg backwards per sample; the page rebuilds it from the rate."""
    rate = 2 * np.pi / 0.08
    traj = uniform_spin(201, rate, 10.0, [1.0, 1.0, 1.5], name="fast spinner")
    page = tmp_path / "fast.html"
    viewer.write_html(traj, page)
    load(browser, page)
    assert browser.eval("window.__polhode.error") is None
    for t in (0.025, 0.0371, 5.0123):
        cur = browser.eval(f"(window.__polhode.seek({t!r}), window.__polhode.current)")
        exact = Rotation.from_rotvec([0.0, 0.0, rate * t]).as_matrix()
        np.testing.assert_allclose(cur["C_NB"], exact, atol=1e-9)


def box_pixels(img, base):
    """Mask of pixels that are a shade ``f`` in [0.4, 1.02] of the box colour ``base``."""
    p = img.astype(float)
    b = np.asarray(base, float)
    f = p @ b / (b @ b)
    resid = np.linalg.norm(p - f[..., None] * b, axis=-1)
    return (resid < 6.0) & (f > 0.4) & (f < 1.02)


def test_screenshot_shows_the_box_with_its_projected_area(browser, pages):
    load(browser, pages["flip"])
    browser.eval("(function (s) { s.seek(7.0); var c = s.panels.view3d.camera; c.az = 0.9; "
                 "c.el = 0.35; for (var k in s.show) { s.show[k] = false; } s.show.box = true; "
                 "s.render(); })(window.__polhode)")
    sc = browser.eval("window.__polhode.scene3d")
    img = browser.screenshot("#view3d")
    assert img.shape[:2] == (sc["height"], sc["width"])
    color = browser.eval("JSON.parse(document.getElementById('polhode-data').textContent)"
                         ".colors.box")
    mask = box_pixels(img, [int(color[i:i + 2], 16) for i in (1, 3, 5)])
    # orthographic silhouette of a box: sum over faces of |c . a_k| times the face area
    A = np.asarray(sc["axes_N"]).T                     # rows: principal axes in N
    h = np.asarray(sc["half"])
    c = np.asarray(sc["c"])
    faces = [4 * h[(k + 1) % 3] * h[(k + 2) % 3] for k in range(3)]
    area = sum(abs(c @ A[k]) * faces[k] for k in range(3)) * sc["scale"] ** 2
    count = int(mask.sum())
    assert area > 5000                                 # a real target: ~10^4 pixels
    assert abs(count - area) < 1.5 * np.sqrt(area)     # under half a pixel around the outline
    ys, xs = np.nonzero(mask)                          # centred on the origin of N
    assert abs(xs.mean() + 0.5 - sc["width"] / 2) < 2
    assert abs(ys.mean() + 0.5 - sc["height"] / 2) < 2
    # the same view without the box has no box-coloured pixel at all
    browser.eval("(function (s) { s.show.box = false; s.render(); })(window.__polhode)")
    assert box_pixels(browser.screenshot("#view3d"),
                      [int(color[i:i + 2], 16) for i in (1, 3, 5)]).sum() == 0
    assert browser.problems() == []


def test_dragging_orbits_the_camera(browser, pages):
    load(browser, pages["flip"])
    before = browser.screenshot("#view3d")
    az, el = browser.eval("[window.__polhode.panels.view3d.camera.az, "
                          "window.__polhode.panels.view3d.camera.el]")
    browser.drag("#view3d", 60, -30)
    az2, el2 = browser.eval("[window.__polhode.panels.view3d.camera.az, "
                            "window.__polhode.panels.view3d.camera.el]")
    assert az2 == pytest.approx(az - 0.6) and el2 == pytest.approx(el - 0.3)
    assert np.any(browser.screenshot("#view3d") != before)
    assert browser.problems() == []


@pytest.mark.parametrize("variant, reason", [
    ("truncated", "not valid JSON"), ("missing", "is missing"), ("empty", "is empty"),
    ("short_q", "q: expected"), ("version", "version: this viewer reads version 1")])
def test_corrupted_data_shows_an_error_message(browser, pages, variant, reason):
    load(browser, pages[variant])
    assert browser.eval("window.__polhode.ready") is False
    text = visible_text(browser, "#error")
    assert "This page cannot show the trajectory" in text and reason in text
    assert visible_text(browser, "#app") == "" and visible_text(browser, "#status") == ""


def test_script_payload_in_the_name_does_not_execute(browser, pages):
    load(browser, pages["payload"])
    assert browser.eval("window.__polhode.ready") is True
    assert browser.eval("typeof window.__pwned") == "undefined"
    assert browser.eval("document.getElementById('name').textContent") == PAYLOAD
    assert browser.eval("document.querySelector('#notes li').textContent") == PAYLOAD
    assert browser.eval("document.querySelectorAll('script').length") == 2
    assert browser.eval("document.querySelectorAll('img').length") == 0
    assert browser.problems() == []


def test_the_harness_sees_errors_and_requests(browser, tmp_path):
    # negative control: the checks above would notice a console error, an uncaught exception,
    # a CSP violation and a network request
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><meta http-equiv="Content-Security-Policy" '
                    'content="default-src \'none\'; script-src \'unsafe-inline\'">'
                    '<script>console.error("boom"); setTimeout(function () { null.x; }, 0);'
                    '</script><img src="http://polhode.invalid/x.png">', encoding="utf-8")
    browser.goto(page.resolve().as_uri())
    browser.wait_for(lambda: len(browser.problems()) >= 3, what="three problems")
    kinds = " ".join(browser.problems())
    assert "console.error" in kinds and "exception" in kinds and "Content Security" in kinds
    assert "http://polhode.invalid/x.png" in browser.requests()
