"""Flipbook: the page is self-contained, escapes what it is given, and plays in a real
headless Chromium.

The tests drive Chromium over the DevTools protocol on a pipe (`--remote-debugging-pipe`)
and wait for states, never for a time: the page writes what it shows onto <body>
(`data-frame`, `data-loaded`) and every error into <pre id="errors">, and a recorder
installed before the page's own script notes each frame the page shows.
"""

import base64
import fcntl
import io
import json
import os
import select
import shutil
import subprocess
import time
from html.parser import HTMLParser

import numpy as np
import pytest
from scipy import ndimage

import vecfx
from vecfx.cli import main
from vecfx.output.flipbook import page_html, write_flipbook
from vecfx.output.video import rgba

from helpers import resvg_pixels

FRAMES = 12
TIMEOUT = 60.0      # seconds for any state to be reached: generous, as the machine may be busy
HOSTILE_NAMES = ["</script><script>alert(1)</script>", "@DATA@", "x@WIDTH@y@DATA@", "\"quoted\" 'name' & <b>",
                 "<!--<script>", "line\u2028separator\u2029"]
# Notes, after each change of <body data-frame>, the frame shown and the time; and any
# alert() a script injected into the page calls.
RECORDER = """
window.vecfxShown = [];
window.vecfxAlerts = [];
window.alert = (text) => window.vecfxAlerts.push(String(text));
new MutationObserver((records) => {
  for (const record of records) window.vecfxShown.push([record.target.dataset.frame, performance.now()]);
}).observe(document, {subtree: true, attributes: true, attributeFilter: ["data-frame"]});
"""
STATE = """({frame: document.body.dataset.frame, loaded: document.body.dataset.loaded,
  playing: document.body.dataset.playing, errors: document.getElementById("errors").textContent,
  number: document.getElementById("number").textContent, source: document.getElementById("frame").src,
  title: document.title, shown: window.vecfxShown, alerts: window.vecfxAlerts})"""


class DevTools:
    """A headless Chromium driven over the DevTools protocol: JSON messages ending in NUL,
    commands on the browser's fd 3, replies and events on its fd 4."""

    def __init__(self, chromium: str, profile):
        commands_read, self._commands = os.pipe()
        self._replies, replies_write = os.pipe()
        # bash moves the browser's ends onto 3 and 4 from numbers above both, so
        # neither move can overwrite the other end.
        ends = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (commands_read, replies_write)]
        os.close(commands_read)
        os.close(replies_write)
        self._log = open(profile / "chromium.log", "wb")
        self.process = subprocess.Popen(
            ["bash", "-c", f'exec "$@" 3<&{ends[0]} 4>&{ends[1]} {ends[0]}<&- {ends[1]}>&-', "bash",
             chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--remote-debugging-pipe", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log, pass_fds=ends)
        for fd in ends:
            os.close(fd)
        self._received = b""
        self._last_id = 0
        self.events = []

    def send(self, method: str, session: str | None = None, **params) -> dict:
        self._last_id += 1
        message = {"id": self._last_id, "method": method, "params": params}
        if session is not None:
            message["sessionId"] = session
        os.write(self._commands, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._receive()
            if reply.get("id") == self._last_id:
                assert "error" not in reply, f"{method}: {reply['error']}"
                return reply["result"]
            self.events.append(reply)

    def _receive(self) -> dict:
        deadline = time.monotonic() + TIMEOUT + 30     # the page reports its own time-outs first
        while b"\0" not in self._received:
            ready, _, _ = select.select([self._replies], [], [], max(0.0, deadline - time.monotonic()))
            assert ready, "Chromium stopped answering"
            chunk = os.read(self._replies, 1 << 16)
            assert chunk, "Chromium closed the DevTools pipe"
            self._received += chunk
        message, self._received = self._received.split(b"\0", 1)
        return json.loads(message)

    def wait_for_event(self, method: str, session: str) -> dict:
        while True:
            for event in self.events:
                if event.get("method") == method and event.get("sessionId") == session:
                    self.events.remove(event)
                    return event
            self.events.append(self._receive())

    def close(self):
        self.process.kill()
        self.process.wait()
        os.close(self._commands)
        os.close(self._replies)
        self._log.close()


class Page:
    """One tab: opened with the recorder in place, then asked for states."""

    def __init__(self, browser: DevTools, url: str):
        self.browser = browser
        target = browser.send("Target.createTarget", url="about:blank")["targetId"]
        self.session = browser.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            browser.send(f"{domain}.enable", self.session)
        browser.send("Page.addScriptToEvaluateOnNewDocument", self.session, source=RECORDER)
        browser.send("Page.navigate", self.session, url=url)
        browser.wait_for_event("Page.loadEventFired", self.session)

    def wait_until(self, condition: str) -> dict:
        """The page's STATE once the JavaScript `condition` on it (`state`) holds; fails
        after TIMEOUT seconds, showing the state reached."""
        expression = f"""new Promise((resolve) => {{
          const started = performance.now();
          const check = () => {{
            const state = {STATE};
            if ({condition}) resolve({{reached: true, state}});
            else if (performance.now() - started > {TIMEOUT * 1000}) resolve({{reached: false, state}});
            else setTimeout(check, 10);
          }};
          check();
        }})"""
        answer = self.browser.send("Runtime.evaluate", self.session, expression=expression, awaitPromise=True,
                                   returnByValue=True)["result"]["value"]
        assert answer["reached"], f"not reached in {TIMEOUT:.0f} s: {condition}; the page shows {answer['state']}"
        return answer["state"]

    def problems(self) -> list[str]:
        """Exceptions, console messages and browser log errors the page caused."""
        found = []
        for event in self.browser.events:
            if event.get("sessionId") != self.session:
                continue
            if event["method"] == "Runtime.exceptionThrown":
                found.append(event["params"]["exceptionDetails"]["text"])
            elif event["method"] == "Runtime.consoleAPICalled":
                found.append(f"console.{event['params']['type']}")
            elif event["method"] == "Log.entryAdded" and event["params"]["entry"]["level"] == "error":
                found.append(event["params"]["entry"]["text"])
        return found


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book")
    assert main(["flipbook", "--effect", "river", "--size", "160x128", "--frames", f"0:{FRAMES}",
                 "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def browser(chromium, tmp_path_factory):
    devtools = DevTools(chromium, tmp_path_factory.mktemp("profile"))
    yield devtools
    devtools.close()


def page_url(folder, query=""):
    return f"file://{os.path.join(folder, 'index.html')}{query}"


LOADED = f"state.loaded === '{FRAMES}' || state.errors !== ''"


def test_page_is_self_contained(book):
    page = (book / "index.html").read_text()
    assert "<script src" not in page and "http://" not in page and "https://" not in page
    assert all((book / f"frame_{i:04d}.svg").exists() for i in range(FRAMES))
    assert "frame_0011.svg" in page


class Outline(HTMLParser):
    """The parts of a page an injection would change: its elements, the text of <title>
    and <h1>, and the content of each <script>."""

    def __init__(self):
        super().__init__()
        self.tags, self.texts, self.scripts, self._open = [], {}, [], None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self._open = tag
        if tag == "script":
            self.scripts.append("")

    def handle_endtag(self, tag):
        self._open = None

    def handle_data(self, data):
        if self._open == "script":
            self.scripts[-1] += data
        elif self._open in ("title", "h1"):
            self.texts[self._open] = self.texts.get(self._open, "") + data


def outline(page: str) -> Outline:
    parsed = Outline()
    parsed.feed(page)
    parsed.close()
    return parsed


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_user_text_stays_text(name):
    """The scene name and the file names are shown as given and change nothing else: no
    marker in them is substituted, no tag or script comes out of them."""
    scene = vecfx.Scene(width=160, height=128, frames=4, name="river")
    files = [f"frame_{index}.svg" for index in range(3)] + [name]
    plain = outline(page_html(scene, range(4), files))
    scene.name = name
    hostile = outline(page_html(scene, range(4), files))
    assert hostile.tags == plain.tags
    assert hostile.texts["title"] == f"{name} — vecfx flipbook"
    assert hostile.texts["h1"].startswith(f"{name} ")
    assert len(hostile.scripts) == 2 and hostile.scripts[1] == plain.scripts[1]
    assert json.loads(hostile.scripts[0])["files"] == files
    assert "<" not in hostile.scripts[0] and "\u2028" not in hostile.scripts[0]


def test_opens_on_first_frame_with_every_frame_loaded(book, browser):
    page = Page(browser, page_url(book))
    state = page.wait_until(LOADED)
    assert state["errors"] == "" and page.problems() == []
    assert state["frame"] == "0" and state["source"].endswith("frame_0000.svg")
    assert state["number"] == f"frame 0 (1/{FRAMES})" and state["loaded"] == str(FRAMES)


def test_stepping_changes_the_shown_frame(book, browser):
    page = Page(browser, page_url(book, "?step=3"))
    state = page.wait_until(LOADED)
    assert state["errors"] == "" and page.problems() == []
    assert state["frame"] == "3" and state["source"].endswith("frame_0003.svg")
    assert state["number"].startswith("frame 3 ")
    state = Page(browser, page_url(book, "?frame=10&step=3")).wait_until(LOADED)
    assert state["errors"] == "" and state["frame"] == "1"       # loops past the end


def test_plays_every_frame_in_order_at_the_asked_rate_and_loops(book, browser):
    page = Page(browser, page_url(book, "?play=1&fps=10"))
    state = page.wait_until(f"state.shown.length >= {FRAMES + 4}")
    assert state["errors"] == "" and page.problems() == [] and state["playing"] == "1"
    shown = [frame for frame, _ in state["shown"]]
    assert shown[:FRAMES + 4] == [str(k % FRAMES) for k in range(FRAMES + 4)]
    # Each step waits at least 1/10 s; a busy machine only makes the steps longer.
    times = [moment for _, moment in state["shown"][1:FRAMES + 4]]
    assert times[-1] - times[0] >= 0.9 * 100 * (len(times) - 1)


def test_errors_are_caught(book, browser, tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(book, broken)
    os.unlink(broken / "frame_0004.svg")
    state = Page(browser, page_url(broken)).wait_until("state.errors.includes('could not load')")
    assert "could not load frame_0004.svg" in state["errors"]


def test_hostile_scene_name_in_a_browser(browser, tmp_path):
    name = HOSTILE_NAMES[0] + HOSTILE_NAMES[2]
    scene = vecfx.Scene(width=96, height=64, frames=3, name=name)
    scene.add("river")
    for _ in write_flipbook(scene, str(tmp_path)):
        pass
    page = Page(browser, page_url(tmp_path))
    state = page.wait_until("state.loaded === '3' || state.errors !== ''")
    assert state["errors"] == "" and page.problems() == [] and state["alerts"] == []
    assert state["title"] == f"{name} — vecfx flipbook"


# --- transparency --------------------------------------------------------------------

CHECKER = {(0x9c, 0x9c, 0x9c), (0x64, 0x64, 0x64)}      # the two squares of the page's CSS


def transparent_river(width=160, height=128):
    scene = vecfx.Scene(width=width, height=height, frames=FRAMES, name="river")
    scene.add("river")
    scene.background = None                 # no background at all, what "none" gives
    return scene


def test_only_transparent_frames_get_the_checkerboard():
    opaque = vecfx.Scene(width=160, height=128, frames=4, background="#6f9a48", name="river")
    assert 'id="stage" class="opaque"' in page_html(opaque, range(4), [])
    assert 'id="stage" class="transparent"' in page_html(transparent_river(), range(4), [])
    half = vecfx.Scene(width=160, height=128, frames=4, background="#6f9a4880", name="river")
    assert 'id="stage" class="transparent"' in page_html(half, range(4), [])


def stage_screenshot(page: Page) -> np.ndarray:
    """(H, W, 3) pixels of the page's stage as Chromium draws them."""
    from PIL import Image

    box = page.browser.send("Runtime.evaluate", page.session, returnByValue=True, expression="""(() => {
        const box = document.getElementById("stage").getBoundingClientRect();
        return {x: box.x, y: box.y, width: box.width, height: box.height, scale: 1};
    })()""")["result"]["value"]
    shot = page.browser.send("Page.captureScreenshot", page.session, format="png", clip=box)["data"]
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(shot))).convert("RGB"))


def test_transparent_frames_play_over_a_checkerboard(browser, tmp_path):
    scene = transparent_river()
    for _ in write_flipbook(scene, str(tmp_path)):
        pass
    page = Page(browser, page_url(tmp_path))
    state = page.wait_until(LOADED)
    assert state["errors"] == "" and page.problems() == []
    shown = stage_screenshot(page)
    assert shown.shape[:2] == (128, 160)
    # Where the frame is empty (away from its edges) the page's checkerboard shows, both squares.
    alpha = rgba(scene.frame(0))[..., 3]
    empty = ndimage.distance_transform_edt(alpha == 0) > 2
    colors = [tuple(pixel) for pixel in shown[empty]]
    assert 0.2 < empty.mean() and all(color in CHECKER for color in colors), set(colors) - CHECKER
    assert min(colors.count(color) for color in CHECKER) > 0.2 * len(colors)
    # The checkerboard is the page's, not the frame's: the SVG frame stays transparent there.
    frame = resvg_pixels(scene.frame(0))
    assert frame[..., 3][empty].max() == 0
