"""Flipbook: the page is self-contained and plays in a real headless Chromium.

Chromium (Debian's `chromium`) loads the page from file://, runs it under a virtual time
budget and dumps the DOM; the page writes what it shows onto <body> and every error
(window errors, console.error, images that fail to load) into <pre id="errors">.
"""

import html
import os
import re
import shutil
import subprocess

import pytest

from vecfx.cli import main

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
FRAMES = 12


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book")
    assert main(["flipbook", "--effect", "river", "--size", "160x128", "--frames", f"0:{FRAMES}",
                 "--out", str(out), "--quiet"]) == 0
    return out


def browse(folder, query="", budget_ms=2000, tmp_path=None):
    """(body attributes, errors text, shown number text, chromium's stderr) after loading the page."""
    profile = tmp_path / "profile"
    profile.mkdir(exist_ok=True)
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
               f"--virtual-time-budget={budget_ms}", "--dump-dom",
               f"file://{os.path.join(folder, 'index.html')}{query}"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr[-2000:]
    dom = result.stdout
    body = dict(re.findall(r'(data-[a-z]+)="([^"]*)"', re.search(r"<body[^>]*>", dom).group(0)))
    errors = html.unescape(re.search(r'<pre id="errors">(.*?)</pre>', dom, re.S).group(1))
    number = html.unescape(re.search(r'<output id="number">(.*?)</output>', dom, re.S).group(1))
    source = re.search(r'<img id="frame"[^>]*src="([^"]*)"', dom).group(1)
    page_errors = [line for line in result.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    return body, errors, number, source, page_errors


def test_page_is_self_contained(book):
    page = (book / "index.html").read_text()
    assert "<script src" not in page and "http://" not in page and "https://" not in page
    assert all((book / f"frame_{i:04d}.svg").exists() for i in range(FRAMES))
    assert "frame_0011.svg" in page


@needs_chromium
@pytest.mark.slow
def test_opens_on_first_frame_with_every_frame_loaded(book, tmp_path):
    body, errors, number, source, page_errors = browse(book, tmp_path=tmp_path)
    assert errors == "" and page_errors == []
    assert body["data-frame"] == "0" and source.endswith("frame_0000.svg") and number == f"frame 0 (1/{FRAMES})"
    assert body["data-loaded"] == str(FRAMES)


@needs_chromium
@pytest.mark.slow
def test_stepping_changes_the_shown_frame(book, tmp_path):
    body, errors, number, source, page_errors = browse(book, "?step=3", tmp_path=tmp_path)
    assert errors == "" and page_errors == []
    assert body["data-frame"] == "3" and source.endswith("frame_0003.svg") and number.startswith("frame 3 ")
    body, errors, *_ = browse(book, "?frame=10&step=3", tmp_path=tmp_path)
    assert errors == "" and body["data-frame"] == "1"      # loops past the end


@needs_chromium
@pytest.mark.slow
def test_plays(book, tmp_path):
    body, errors, _, _, page_errors = browse(book, "?play=1&fps=10", budget_ms=550, tmp_path=tmp_path)
    assert errors == "" and page_errors == []
    assert body["data-playing"] == "1" and 3 <= int(body["data-frame"]) <= 7


@needs_chromium
@pytest.mark.slow
def test_errors_are_caught(book, tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(book, broken)
    os.unlink(broken / "frame_0004.svg")
    _, errors, *_ = browse(broken, tmp_path=tmp_path)
    assert "could not load frame_0004.svg" in errors
