"""Throughput of frame-sequence rendering (for `vecfx bench`): frames per second of a full
`render` — build, encode, atomic write, manifest — with 1 and more worker processes."""

from __future__ import annotations

import tempfile
import time

from ..render.png_encode import one_thread
from .frames import render_frames

# Frames rendered untimed before each timed run: the pool's start and each process's
# first frames (imports, path-layout caches) are not throughput.
_WARM_UP = 4


def _rate(scene, formats, frames: range, workers: int) -> float:
    with tempfile.TemporaryDirectory(prefix="vecfx-throughput-") as out:
        for _ in render_frames(scene, out, formats, range(_WARM_UP), workers=workers):
            pass
        began = time.perf_counter()
        for _ in render_frames(scene, out, formats, frames, workers=workers):
            pass
        return len(frames) / (time.perf_counter() - began)


def render_throughput(scene=None, frames: int = 96, workers=(1, 2), formats=("png", "svg"),
                      size: tuple[int, int] = (500, 400), repeats: int = 2) -> dict:
    """Frames per second rendering `frames` frames of `scene` (default: the demo river at
    `size`) into a temporary folder with each worker count — the best of `repeats` runs,
    taken in turns so that a slow spell of a shared machine does not favour one count.

    A single process deflates large PNGs on two threads, so it already keeps a second
    core partly busy; it is also timed with one thread ("1 one-thread"). "scaling" is the
    last count against the first as users run it; "process_scaling" against the first
    count on one thread (how well the processes themselves scale)."""
    from ..scene import demo_scene

    scene = scene or demo_scene(*size, frames + _WARM_UP)
    count = min(frames, scene.frames - _WARM_UP)
    if count < 1:
        raise ValueError(f"throughput: the scene needs more than {_WARM_UP} frames (the warm-up), "
                         f"it has {scene.frames}")
    timed = range(_WARM_UP, _WARM_UP + count)
    single = f"{workers[0]} one-thread"
    rates = {number: 0.0 for number in workers}
    rates[single] = 0.0
    for _ in range(repeats):
        for number in workers:
            rates[number] = max(rates[number], _rate(scene, formats, timed, number))
        with one_thread():
            rates[single] = max(rates[single], _rate(scene, formats, timed, workers[0]))
    first, last = rates[workers[0]], rates[workers[-1]]
    return {"frames": count, "formats": list(formats), "size": f"{scene.width}x{scene.height}",
            "fps": rates, "scaling": last / first, "process_scaling": last / rates[single], "repeats": repeats}
