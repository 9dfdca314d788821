"""The report page in a real headless browser (Debian's chromium), skipped when it is absent.

Install with ``apt-get update && apt-get install -y chromium``. The browser is driven through the
Chrome DevTools protocol over ``--remote-debugging-pipe`` (JSON messages on file descriptors 3 and
4), using only the standard library: no selenium, no chromedriver to keep in step with the
browser, no network port. The tests check that the page loads with no console message, error or
exception, that no script runs (a ``<script>`` in the spacecraft name would set
``document.title``), that every figure decodes to its PNG size, and that a full-page screenshot
shows non-blank pixels where each figure is.
"""
from __future__ import annotations

import base64
import fcntl
import io
import json
import os
import select
import shutil
import subprocess
import tempfile
import time

import numpy as np
import pytest

from polhode.assessment.description import DEFAULT
from polhode.report import build, loads, write

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                                "(apt-get install -y chromium)")

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--mute-audio"]
TIMEOUT_S = 60.0
PAYLOAD = '<script>document.title="pwned"</script>'
WIDTH = 1100


class Browser:
    """Minimal DevTools-protocol client over chromium's debugging pipe."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="polhode-chromium-")
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def fds():  # in the child: our pipe ends become fds 3 (commands) and 4 (replies)
            hi_r = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10)
            hi_w = fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)
            os.dup2(hi_r, 3)
            os.dup2(hi_w, 4)

        self.proc = subprocess.Popen(
            [CHROMIUM, *FLAGS, f"--user-data-dir={self.profile}", "--remote-debugging-pipe",
             "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            close_fds=False, preexec_fn=fds)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self.events = []
        self.session = None

    def _read_message(self, deadline):
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the debugging pipe")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, *, session=True):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + TIMEOUT_S
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method):
        deadline = time.monotonic() + TIMEOUT_S
        while not any(e.get("method") == method for e in self.events):
            self.events.append(self._read_message(deadline))

    def open(self, url):
        target = self.send("Target.createTarget", {"url": "about:blank"}, session=False)
        self.session = self.send("Target.attachToTarget", {"targetId": target["targetId"],
                                                           "flatten": True},
                                 session=False)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.send(f"{domain}.enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": 900, "deviceScaleFactor": 1, "mobile": False})
        self.events.clear()
        self.send("Page.navigate", {"url": url})
        self.wait_for("Page.loadEventFired")

    def evaluate(self, expression):
        res = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True})
        if "exceptionDetails" in res:
            raise RuntimeError(f"evaluate: {res['exceptionDetails']}")
        return res["result"]["value"]

    def screenshot(self):
        """Full-page screenshot as an (h, w, 3) uint8 array."""
        from PIL import Image
        height = int(self.evaluate("document.documentElement.scrollHeight"))
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": height, "deviceScaleFactor": 1, "mobile": False})
        data = self.send("Page.captureScreenshot", {"format": "png",
                                                    "captureBeyondViewport": True})["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))

    def problems(self):
        """Console messages, log errors and uncaught exceptions seen so far."""
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled":
                out.append(f"console.{p.get('type')}: {p.get('args')}")
            elif m == "Runtime.exceptionThrown":
                out.append(f"exception: {p.get('exceptionDetails')}")
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") in ("error",
                                                                               "warning"):
                out.append(f"log: {p['entry'].get('text')}")
        return out

    def close(self):
        try:
            self.send("Browser.close", session=False)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._w)
        os.close(self._r)
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The default report with the payload name, written to disk and opened in chromium."""
    text = f"name = '{PAYLOAD}'\n" + DEFAULT.split("\n", 1)[1]
    rep = build(loads(text))
    path, _ = write(rep, tmp_path_factory.mktemp("browser") / "report.html")
    browser = Browser()
    try:
        browser.open("file://" + os.path.abspath(path))
        yield browser, rep
    finally:
        browser.close()


def test_page_loads_without_console_errors_and_runs_no_script(page):
    browser, rep = page
    state = browser.evaluate(
        "({title: document.title, scripts: document.scripts.length,"
        " h1: document.querySelector('h1').textContent, ready: document.readyState})")
    assert state["ready"] == "complete"
    assert state["title"] == f"polhode stability report: {PAYLOAD}"   # shown, never run
    assert state["scripts"] == 0
    assert PAYLOAD in state["h1"]
    assert browser.problems() == []


def test_every_figure_decodes_to_its_png_size(page):
    browser, rep = page
    imgs = browser.evaluate(
        "[...document.images].map(i => ({w: i.naturalWidth, h: i.naturalHeight,"
        " complete: i.complete, alt: i.alt}))")
    assert len(imgs) == len(rep.figures) == 5
    from polhode.report.html import png_size
    sizes = sorted(png_size(f["png"]) for f in rep.figures.values())
    assert sorted((i["w"], i["h"]) for i in imgs) == sizes
    assert all(i["complete"] and i["w"] > 100 and i["h"] > 100 for i in imgs)


def test_screenshot_shows_the_figures(page):
    browser, rep = page
    rects = browser.evaluate(
        "[...document.images].map(i => { const r = i.getBoundingClientRect();"
        " return {x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height}; })")
    shot = browser.screenshot().astype(float)
    assert shot.shape[1] == WIDTH
    for r in rects:
        x0, y0 = int(r["x"]) + 2, int(r["y"]) + 2
        x1, y1 = int(r["x"] + r["w"]) - 2, int(r["y"] + r["h"]) - 2
        assert y1 <= shot.shape[0] and x1 <= shot.shape[1]
        area = shot[y0:y1, x0:x1]
        ink = np.mean(np.any(area < 200, axis=-1))     # dark or coloured pixels
        assert 0.02 < ink < 0.9, r                      # a plot, neither blank nor a solid box
        assert np.std(area) > 20.0
    # and the page is not blank where the text is
    assert np.mean(np.any(shot[:200] < 128, axis=-1)) > 0.005


@pytest.mark.parametrize("journey", ["cubesat", "minor_spinner"])
def test_journey_reports_read_right_in_the_browser(journey, tmp_path):
    """The reports of the user journeys (tests/test_user_journeys.py), as a reader sees them: the
    page loads clean, its first section after the Summary is the design as specified with that
    design's verdict, every figure decodes, and the links to the 3-D views resolve."""
    from polhode.report import load as load_file
    examples = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "spacecraft")
    name = {"cubesat": "cubesat_12u.toml", "minor_spinner": "minor_axis_spinner.toml"}[journey]
    rep = build(load_file(os.path.join(examples, name)))
    path, _ = write(rep, tmp_path / "report.html")
    browser = Browser()
    try:
        browser.open("file://" + os.path.abspath(path))
        state = browser.evaluate(
            "({sections: [...document.querySelectorAll('section')].map(s => s.id),"
            " design: document.getElementById('design').innerText,"
            " summary: document.getElementById('summary').innerText,"
            " imgs: [...document.images].map(i => i.complete && i.naturalWidth > 100),"
            " links: [...document.querySelectorAll('#views a')].map(a => a.href)})")
        assert browser.problems() == []
    finally:
        browser.close()
    assert state["sections"][:2] == ["summary", "design"]
    top = rep.sections["design"]["assessment"]["verdict"]          # the assessment's verdict
    assert top["verdict"] in state["design"]
    rows = [ln for ln in state["summary"].split("\n") if ln.strip()]
    first = rows[rows.index("item\tresult") + 1]
    assert first.startswith("verdict") and top["verdict"] in first      # the first row
    assert len(state["imgs"]) == len(rep.figures) and all(state["imgs"])
    assert state["links"] and all(os.path.isfile(h[len("file://"):]) for h in state["links"])
