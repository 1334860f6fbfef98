"""Peak memory: the resident set of a fresh process rendering a long run of frames."""

from __future__ import annotations

import json
import subprocess
import sys


def peak_rss_mb() -> float:
    """This process's peak resident memory (MB) since it started (exec)."""
    # VmHWM restarts at exec; ru_maxrss does not on Linux, where it carries the parent's
    # peak over through fork and exec, so a child would report its caller's memory.
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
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
