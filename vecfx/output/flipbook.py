"""Flipbooks (`vecfx flipbook`): the SVG frames plus a self-contained `index.html` that plays them.

The page needs nothing but the files beside it (no network, no libraries): play/pause,
step back and forward, loop, frames per second, a scrub slider, and the frame number and
timecode shown. Keys: space plays/pauses, arrows step, Home/End jump. Transparent frames
are shown over a checkerboard drawn by the page's CSS, so the frames stay transparent.

The query string drives it for checking and sharing: `?frame=N` opens at frame N (the
scene's frame index), `?step=K` steps K frames forward from there, `?play=1` starts
playing, `?fps=F` sets the speed. The page records what it shows on `<body>` (`data-frame`,
`data-loaded` = frames whose image finished loading) and collects JavaScript errors,
console errors and images that failed to load in `<pre id="errors">`, so a headless
browser's dumped DOM tells whether it worked.
"""

from __future__ import annotations

import html
import json
import os
import re

from ..files import write_file
from ..render import PRECISION
from .frames import DEFAULT_PATTERN, frame_paths, render_frames
from .timecode import timecode
from .video import is_transparent

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="vecfx">
<title>@TITLE@ — vecfx flipbook</title>
<style>
  body { margin: 0; font: 14px/1.4 "DejaVu Sans", system-ui, sans-serif; background: #20242a; color: #e8e8e8; }
  main { max-width: @WIDTH@px; margin: 0 auto; padding: 12px; }
  h1 { font-size: 16px; margin: 0 0 8px; font-weight: 600; }
  #stage { background: #000; line-height: 0; aspect-ratio: @WIDTH@ / @HEIGHT@; }
  #stage.transparent { background: repeating-conic-gradient(#9c9c9c 0 25%, #646464 0 50%) 0 0 / 16px 16px; }
  #stage img { width: 100%; height: auto; }
  #controls { display: flex; flex-wrap: wrap; gap: 8px; align-items: center; margin-top: 8px; }
  #controls button { min-width: 3em; }
  #scrub { flex: 1 1 200px; }
  #fps { width: 4.5em; }
  output { font-variant-numeric: tabular-nums; }
  #errors:empty { display: none; }
  #errors { color: #ff8a80; white-space: pre-wrap; }
</style>
</head>
<body data-frame="" data-loaded="0">
<main>
<h1>@TITLE@ <small>@SIZE@</small></h1>
<div id="stage" class="@STAGE@"><img id="frame" alt="frame" width="@WIDTH@" height="@HEIGHT@"></div>
<div id="controls">
  <button id="back" type="button" title="previous frame (←)">◀︎</button>
  <button id="play" type="button" title="play / pause (space)">play</button>
  <button id="forward" type="button" title="next frame (→)">▶︎</button>
  <input id="scrub" type="range" min="0" value="0" step="1" aria-label="scrub">
  <label><input id="loop" type="checkbox" checked> loop</label>
  <label>fps <input id="fps" type="number" min="1" max="120" step="1"></label>
  <output id="number">frame</output>
  <output id="timecode"></output>
</div>
<pre id="errors"></pre>
</main>
<script id="vecfx-frames" type="application/json">@DATA@</script>
<script>
"use strict";
(function () {
  const errors = document.getElementById("errors");
  function report(text) { errors.textContent += text + "\\n"; }
  window.addEventListener("error", (event) => report("error: " + event.message));
  window.addEventListener("unhandledrejection", (event) => report("error: " + event.reason));
  const consoleError = console.error.bind(console);
  console.error = (...parts) => { report("console.error: " + parts.join(" ")); consoleError(...parts); };

  const data = JSON.parse(document.getElementById("vecfx-frames").textContent);
  const files = data.files, indices = data.frames, timecodes = data.timecodes;
  const image = document.getElementById("frame"), scrub = document.getElementById("scrub");
  const playButton = document.getElementById("play"), loop = document.getElementById("loop");
  const fpsInput = document.getElementById("fps");
  const number = document.getElementById("number"), timecode = document.getElementById("timecode");
  const query = new URLSearchParams(location.search);
  let position = 0, timer = null, loaded = new Set();

  // Preload every frame so playback does not wait on the disk.
  const cache = files.map((file, k) => {
    const picture = new Image();
    picture.onload = () => { loaded.add(k); document.body.dataset.loaded = loaded.size; };
    picture.onerror = () => report("could not load " + file);
    picture.src = file;
    return picture;
  });

  function show(k) {
    position = Math.max(0, Math.min(files.length - 1, k));
    image.src = cache[position].src;
    scrub.value = position;
    number.textContent = "frame " + indices[position] + " (" + (position + 1) + "/" + files.length + ")";
    timecode.textContent = timecodes[position];
    document.body.dataset.frame = indices[position];
  }
  function step(delta) {
    let next = position + delta;
    if (next >= files.length || next < 0) {
      if (!loop.checked) { pause(); return; }
      next = (next + files.length) % files.length;
    }
    show(next);
  }
  function fps() { return Math.max(1, Math.min(120, Number(fpsInput.value) || data.fps)); }
  function play() {
    pause();
    if (!loop.checked && position === files.length - 1) show(0);
    timer = setInterval(() => step(1), 1000 / fps());
    playButton.textContent = "pause";
    document.body.dataset.playing = "1";
  }
  function pause() {
    if (timer !== null) clearInterval(timer);
    timer = null;
    playButton.textContent = "play";
    document.body.dataset.playing = "0";
  }

  scrub.max = files.length - 1;
  fpsInput.value = query.get("fps") || data.fps;
  playButton.addEventListener("click", () => (timer === null ? play() : pause()));
  document.getElementById("back").addEventListener("click", () => { pause(); step(-1); });
  document.getElementById("forward").addEventListener("click", () => { pause(); step(1); });
  scrub.addEventListener("input", () => { pause(); show(Number(scrub.value)); });
  fpsInput.addEventListener("change", () => { if (timer !== null) play(); });
  document.addEventListener("keydown", (event) => {
    if (event.target === fpsInput) return;
    const keys = { " ": () => playButton.click(), ArrowLeft: () => { pause(); step(-1); },
                   ArrowRight: () => { pause(); step(1); }, Home: () => show(0), End: () => show(files.length - 1) };
    if (keys[event.key]) { event.preventDefault(); keys[event.key](); }
  });

  const start = indices.indexOf(Number(query.get("frame")));
  show(start >= 0 ? start : 0);
  for (let k = 0; k < Number(query.get("step") || 0); k++) document.getElementById("forward").click();
  if (query.get("play") === "1") play();
})();
</script>
</body>
</html>
"""


_MARKER = re.compile(r"@(TITLE|WIDTH|HEIGHT|SIZE|STAGE|DATA)@")
# Inside <script> nothing is escaped by HTML: "</script>" or "<!--" in the text would end or
# derail the element, so "<", ">" and "&" go as JSON escapes; U+2028/2029 too, which end a
# line in older JavaScript.
_SCRIPT_SAFE = str.maketrans({"<": "\\u003c", ">": "\\u003e", "&": "\\u0026",
                              "\u2028": "\\u2028", "\u2029": "\\u2029"})


def _script_json(value) -> str:
    """`value` as JSON that can stand inside a <script> element and parses back the same."""
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False).translate(_SCRIPT_SAFE)


def page_html(scene, frames: range, files: list[str]) -> str:
    data = {"fps": scene.fps, "frames": list(frames), "files": files,
            "timecodes": [timecode(index, scene.fps) for index in frames]}
    width, height = scene.output_size
    values = {"TITLE": html.escape(scene.name), "WIDTH": str(width), "HEIGHT": str(height),
              "SIZE": f"{width}×{height} · {scene.fps:g} fps",
              "STAGE": "transparent" if is_transparent(scene, frames) else "opaque", "DATA": _script_json(data)}
    # One pass over the template: a marker inside a value (a scene named "@DATA@") stays text.
    return _MARKER.sub(lambda marker: values[marker.group(1)], _PAGE)


def write_flipbook(scene, out: str, frames: range | None = None, workers: int = 1, resume: bool = False,
                   precision: float = PRECISION):
    """Render `frames` as SVG (path data on a grid of `precision` pixels) into `out` and
    write `out/index.html`; yields FrameResults."""
    frames = range(scene.frames) if frames is None else frames
    yield from render_frames(scene, out, ("svg",), frames, workers=workers, resume=resume, precision=precision)
    files = [os.path.basename(frame_paths(out, DEFAULT_PATTERN, index, ("svg",))[0]) for index in frames]
    write_file(os.path.join(out, "index.html"), page_html(scene, frames, files).encode("utf-8"))
