"""report.html in real headless Chromium, driven over the DevTools protocol.

Checks: no console errors or exceptions, no network request but the file itself, the WebGL
view draws (non-background pixels read back through the viewer's test hook), the fallback
shows without WebGL, and hostile strings in the document stay text (no dialog ever opens).
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest
from test_report import XSS, hostile_document, sample_document, sample_grids
from websockets.sync.client import connect

from cara.report import write_report

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or "chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--remote-debugging-port=0",
    "--window-size=1400,1000",
]


class Browser:
    """A headless Chromium and one page, over one DevTools websocket (flat sessions)."""

    def __init__(self, profile: Path, extra: tuple[str, ...] = ()):
        self.proc = subprocess.Popen(
            [CHROMIUM, *FLAGS, *extra, f"--user-data-dir={profile}", "about:blank"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        url = None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            if not line and self.proc.poll() is not None:
                break
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                url = m.group(1)
                break
        if url is None:
            self.close()
            raise RuntimeError("chromium did not start its DevTools endpoint")
        self.ws = connect(url, max_size=None, open_timeout=20).__enter__()
        self.next_id = 0
        self.events: list[dict] = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)[
            "sessionId"
        ]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=True)
        self.call(
            "Emulation.setDeviceMetricsOverride",
            session=True,
            width=1400,
            height=1000,
            deviceScaleFactor=1,
            mobile=False,
        )

    def call(self, method: str, session: bool = False, timeout: float = 30, **params) -> dict:
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        deadline = time.monotonic() + timeout
        while True:
            reply = json.loads(self.ws.recv(timeout=max(deadline - time.monotonic(), 0.01)))
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            try:
                self.events.append(json.loads(self.ws.recv(timeout=left)))
            except TimeoutError:
                return

    def evaluate(self, expression: str):
        r = self.call(
            "Runtime.evaluate",
            session=True,
            expression=expression,
            returnByValue=True,
            awaitPromise=True,
        )
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def open(self, path: Path) -> str:
        self.events.clear()
        url = path.resolve().as_uri()
        self.call("Page.navigate", session=True, url=url)
        deadline = time.monotonic() + 20
        while not any(e.get("method") == "Page.loadEventFired" for e in self.events):
            if time.monotonic() > deadline:
                raise TimeoutError("no load event")
            self.pump(0.1)
        return url

    def wait_for(self, expression: str, timeout: float = 10):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            v = self.evaluate(expression)
            if v:
                return v
            self.pump(0.1)
        raise TimeoutError(expression)

    def screenshot(self, path: Path) -> None:
        size = self.call("Page.getLayoutMetrics", session=True)["cssContentSize"]
        shot = self.call(
            "Page.captureScreenshot",
            session=True,
            format="png",
            captureBeyondViewport=True,
            clip={"x": 0, "y": 0, "width": 1400, "height": min(size["height"], 6000), "scale": 1},
        )
        path.write_bytes(base64.b64decode(shot["data"]))

    def problems(self) -> list[str]:
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(
                    f"exception: {p['exceptionDetails'].get('text')} {p['exceptionDetails']}"
                )
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(f"console.{p['type']}: {p.get('args')}")
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                out.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
        return out

    def requests(self) -> list[str]:
        return [
            e["params"]["request"]["url"]
            for e in self.events
            if e.get("method") == "Network.requestWillBeSent"
        ]

    def dialogs(self) -> list[dict]:
        return [e for e in self.events if e.get("method") == "Page.javascriptDialogOpening"]

    def close(self) -> None:
        try:
            self.ws.__exit__(None, None, None)
        except Exception:  # noqa: BLE001 - best effort on shutdown
            pass
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    b = Browser(tmp_path_factory.mktemp("chromium-profile"))
    yield b
    b.close()


def test_report_loads_offline_and_the_3d_view_draws(browser, tmp_path):
    grids, origin, vs = sample_grids()
    path = write_report(tmp_path / "report.html", sample_document(), grids, origin, vs)
    url = browser.open(path)
    stats = browser.wait_for(
        "window.__caraViewerStats && window.__caraViewerStats.frames > 0 "
        "&& window.__caraViewerStats"
    )
    browser.pump(0.3)
    assert stats["drawn"] is True and stats["error"] is None
    assert stats["layers"] >= 8 and stats["triangles"] > 1000
    pixels = browser.evaluate("window.__caraViewerPixels()")
    assert pixels["width"] > 600 and pixels["height"] > 300
    assert pixels["nonBackground"] > 0.05 * pixels["width"] * pixels["height"]
    # highlighting a zone redraws without errors and changes the picture
    browser.evaluate("window.caraHighlight('ur5-crushing-1')")
    assert (
        browser.evaluate("window.__caraViewerPixels()")["nonBackground"] != pixels["nonBackground"]
    )
    browser.screenshot(tmp_path / "report.png")
    assert (tmp_path / "report.png").stat().st_size > 20_000
    assert browser.problems() == []
    assert browser.requests() == [url]
    assert browser.dialogs() == []
    # layer toggles exist, one per layer, and hiding everything leaves the background
    n = browser.evaluate("document.querySelectorAll('#cara-layers input').length")
    assert n == stats["layers"]
    browser.evaluate(
        "document.querySelectorAll('#cara-layers input').forEach(b => { b.checked = false; "
        "b.dispatchEvent(new Event('change')); })"
    )
    assert browser.evaluate("window.__caraViewerPixels()")["nonBackground"] == 0


def test_hostile_strings_render_as_text_and_open_no_dialog(browser, tmp_path):
    grids, origin, vs = sample_grids()
    grids[XSS[0]] = grids.pop("ur5-impact-1")
    path = write_report(tmp_path / "report.html", hostile_document(), grids, origin, vs)
    url = browser.open(path)
    browser.wait_for("window.__caraViewerStats && window.__caraViewerStats.frames > 0")
    browser.pump(0.5)
    text = browser.evaluate("document.body.innerText")
    assert XSS[0] in text and XSS[1] in text
    assert browser.evaluate("document.title") == f"Risk assessment: {XSS[0]}"
    assert browser.evaluate("document.querySelectorAll('img').length") == 0
    assert browser.evaluate("document.scripts.length") == 2
    labels = browser.evaluate(
        "[...document.querySelectorAll('#cara-layers label')].map(l => l.textContent)"
    )
    assert f"zone {XSS[0]}" in labels
    assert browser.dialogs() == []
    assert browser.problems() == []
    assert browser.requests() == [url]


def test_without_webgl_the_fallback_shows(tmp_path):
    path = write_report(tmp_path / "report.html", sample_document())
    b = Browser(tmp_path / "profile", extra=("--disable-3d-apis", "--disable-webgl"))
    try:
        b.open(path)
        b.pump(0.3)
        stats = b.evaluate("window.__caraViewerStats")
        assert stats["error"] == "WebGL unavailable" and stats["drawn"] is False
        assert (
            b.evaluate("getComputedStyle(document.getElementById('cara-fallback')).display")
            == "block"
        )
        assert b.evaluate("document.body.innerText").count("The 3D view needs WebGL") == 1
        assert b.problems() == []
    finally:
        b.close()
