"""Memory: the resident set of a fresh process rendering a long run of frames — one
effect's peak, and a long-lived library process going round many scenes (its resident
set after the first round against the later ones: any growth is memory kept between
frames, a cache without bound)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence

from ..render import to_bytes
from ..scene import load


def _status_mb(field: str) -> float | None:
    """A `/proc/self/status` memory field (MB), or None without /proc."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith(f"{field}:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def rss_mb() -> float:
    """This process's resident memory now (MB); its peak where /proc does not say."""
    now = _status_mb("VmRSS")
    return peak_rss_mb() if now is None else now


def peak_rss_mb() -> float:
    """This process's peak resident memory (MB) since it started (exec)."""
    # VmHWM restarts at exec; ru_maxrss does not on Linux, where it carries the parent's
    # peak over through fork and exec, so a child would report its caller's memory.
    peak = _status_mb("VmHWM")
    if peak is not None:
        return peak
    # Without /proc: ru_maxrss, in kilobytes (bytes on macOS).
    import resource  # Unix only, and only needed here

    unit = 1024.0 * 1024.0 if sys.platform == "darwin" else 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / unit


_MEMORY_SCRIPT = """
import json, sys
from vecfx.bench import effect_scene, peak_rss_mb
from vecfx.render import to_bytes
name, width, height, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
scene = effect_scene(name, width, height, count)
marks = []
for index in range(count):
    frame = scene.frame(index % scene.frames)
    for fmt in ("png", "svg"):
        to_bytes(frame, fmt)
    if index in (count // 10, count // 2, count - 1):
        marks.append(peak_rss_mb())
print(json.dumps({"effect": name, "frames": count, "size": f"{width}x{height}", "peak_rss_mb": marks}))
"""


def peak_memory(name: str = "river", frames: int = 1000, size=(1920, 1080)) -> dict:
    """Peak RSS (MB) of a fresh process rendering `frames` frames (png+svg) of an effect,
    read at 10%, 50% and 100% of the run: flat means no growth per frame. The peak is the
    render's own, whatever the caller holds."""
    output = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT, name, str(size[0]), str(size[1]), str(frames)],
                            check=True, capture_output=True, text=True).stdout
    return json.loads(output.strip().splitlines()[-1])


# Frames a long-lived process renders, and how far its resident set may grow past its
# level after the first round (MB).
LONG_RUN_FRAMES = 1000
LONG_RUN_GROWTH_MB = 150.0


def sample_scenes(folder: str = "samples") -> list[str]:
    """The scene files in `folder`, sorted."""
    return sorted(os.path.join(folder, name) for name in os.listdir(folder) if name.endswith(".toml"))


def long_run(paths: Sequence[str], frames: int = LONG_RUN_FRAMES, formats=("png", "svg")) -> dict:
    """Render `frames` frames in this process going round the scenes at `paths` (each at
    its own size, loaded once): a round is one frame of each, and each shot's frames are
    spread over the rounds from its first to its last (camera moves and keyframes
    included), as a pipeline going through its shots meets them. Returns the resident set
    (MB) after each round, the growth after the first and the seconds taken."""
    scenes = [load(path) for path in paths]
    count = -(-frames // max(1, len(scenes)))          # rounds, the last one perhaps short
    rounds: list[float] = []
    began, drawn = time.perf_counter(), 0
    for number in range(count):
        for scene in scenes[:frames - drawn]:
            frame = scene.frame(number * scene.frames // count)
            for fmt in formats:
                to_bytes(frame, fmt)
        drawn += min(len(scenes), frames - drawn)
        rounds.append(rss_mb())
    return {"scenes": len(scenes), "frames": drawn, "formats": list(formats), "rss_mb": rounds,
            "first_round_mb": rounds[0], "growth_mb": max(rounds) - rounds[0], "peak_rss_mb": peak_rss_mb(),
            "seconds": time.perf_counter() - began}


def long_run_memory(paths: Sequence[str] | None = None, frames: int = LONG_RUN_FRAMES) -> dict:
    """`long_run` in a fresh process (the caller's memory and caches are not its)."""
    script = "import json, sys; from vecfx.bench import long_run; print(json.dumps(long_run(json.loads(sys.argv[1]), " \
             "int(sys.argv[2]))))"
    chosen = list(paths) if paths is not None else sample_scenes()
    output = subprocess.run([sys.executable, "-c", script, json.dumps(chosen), str(frames)],
                            check=True, capture_output=True, text=True).stdout
    return json.loads(output.strip().splitlines()[-1])
