"""Throughput of frame-sequence rendering (for `vecfx bench`): frames per second of a full
`render` — build, encode, atomic write, manifest — with 1 and more worker processes."""

from __future__ import annotations

import tempfile
import time

from .frames import render_frames


def render_throughput(scene=None, frames: int = 96, workers=(1, 2), formats=("png", "svg"),
                      size: tuple[int, int] = (500, 400)) -> dict:
    """Frames per second rendering `frames` frames of `scene` (default: the demo river at
    `size`) into a temporary folder with each worker count, and the scaling ratio of the
    last count over the first: {"frames", "formats", "size", "fps": {N: f/s}, "scaling"}."""
    from ..scene import demo_scene

    scene = scene or demo_scene(*size, frames)
    count = min(frames, scene.frames)
    rates = {}
    for number in workers:
        with tempfile.TemporaryDirectory(prefix="vecfx-throughput-") as out:
            began = time.perf_counter()
            for _ in render_frames(scene, out, formats, range(count), workers=number):
                pass
            rates[number] = count / (time.perf_counter() - began)
    first, last = rates[workers[0]], rates[workers[-1]]
    return {"frames": count, "formats": list(formats), "size": f"{scene.width}x{scene.height}",
            "fps": rates, "scaling": last / first}
