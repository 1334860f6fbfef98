"""`vecfx bench`: milliseconds per frame to build each effect's display list and to render
it in every format, at the sizes asked for (medians over several frames, warm-up excluded)."""

from __future__ import annotations

import json
import os
import statistics
import time

from . import effects as effect_registry
from .render import FORMATS, to_bytes
from .scene import Scene, load

DEFAULT_SIZES = ((500, 400), (1920, 1080))
# Named workloads the issues set targets for: (label, effect, size, parameters).
CASES = (
    ("pavement 1280x720", "pavement", (1280, 720), {}),
    ("spray sheet 2000", "strokes", (1280, 720), {"count": 2000, "mode": "spray"}),
    ("heavy rain 1500 drops", "heavy-rain", (1920, 1080), {}),
)


def _median_ms(samples: list[float]) -> float:
    return 1000.0 * statistics.median(samples)


def bench_scene(scene: Scene, frames: int) -> dict:
    """Build and render timings for `frames` frames of `scene` (after one warm-up frame)."""
    indices = [min(scene.frames - 1, 1 + i * max(1, (scene.frames - 1) // max(1, frames))) for i in range(frames)]
    scene.frame(0)
    for fmt in FORMATS:
        to_bytes(scene.frame(0), fmt)
    build, render = [], {fmt: [] for fmt in FORMATS}
    sizes = {fmt: [] for fmt in FORMATS}
    for index in indices:
        began = time.perf_counter()
        frame = scene.frame(index)
        build.append(time.perf_counter() - began)
        for fmt in FORMATS:
            began = time.perf_counter()
            data = to_bytes(frame, fmt)
            render[fmt].append(time.perf_counter() - began)
            sizes[fmt].append(len(data))
    result = {"build_ms": _median_ms(build)}
    for fmt in FORMATS:
        result[f"{fmt}_ms"] = _median_ms(render[fmt])
        result[f"{fmt}_bytes"] = int(statistics.median(sizes[fmt]))
    return result


def _print_row(label: str, width: int, height: int, result: dict) -> None:
    print(f"{label:22s} {f'{width}x{height}':>10s} {result['build_ms']:8.2f} "
          + " ".join(f"{result[f'{fmt}_ms']:8.2f}" for fmt in FORMATS), flush=True)


def _case_rows(frames: int) -> list[dict]:
    rows = []
    for label, name, (width, height), params in CASES:
        if name not in effect_registry.names():
            continue
        model = effect_registry.get(name)
        scene = Scene(width=width, height=height, fps=24, frames=max(48, frames + 2), seed=1,
                      background=model.background, name=name)
        scene.add(name, **params)
        result = {"case": label, "effect": name, "width": width, "height": height, **bench_scene(scene, frames)}
        _print_row(label, width, height, result)
        rows.append(result)
    return rows


def run_bench(sizes=None, frames: int = 8, json_path: str | None = None, only=None, scenes=(),
              cases: bool = True, throughput: bool = False) -> int:
    """Time every registered effect (defaults) at each size, the named cases, each scene
    file given, and optionally the render throughput with 1 and 2 workers."""
    sizes = sizes or DEFAULT_SIZES
    names = only if only is not None else effect_registry.names()
    rows = []
    header = f"{'effect or scene':22s} {'size':>10s} {'build':>8s} " + " ".join(f"{fmt:>8s}" for fmt in FORMATS)
    print("milliseconds per frame (median of", frames, "frames)")
    print(header)
    for name in names:
        model = effect_registry.get(name)
        for width, height in sizes:
            scene = Scene(width=width, height=height, fps=24, frames=max(48, frames + 2), seed=1,
                          background=model.background, name=name)
            scene.add(name)
            result = {"effect": name, "width": width, "height": height, **bench_scene(scene, frames)}
            rows.append(result)
            _print_row(name, width, height, result)
    if cases:
        rows += _case_rows(frames)
    for path in scenes:
        scene = load(path)
        result = {"scene": os.path.basename(path), "width": scene.width, "height": scene.height,
                  **bench_scene(scene, min(frames, scene.frames))}
        rows.append(result)
        _print_row(os.path.basename(path), scene.width, scene.height, result)
    report = {"frames": frames, "results": rows}
    if throughput:
        from .output.throughput import render_throughput

        measured = render_throughput(frames=96, workers=(1, 2))
        report["throughput"] = {**measured, "fps": {str(k): v for k, v in measured["fps"].items()}}
        print(f"render throughput, {measured['frames']} frames {measured['size']} png+svg: "
              + ", ".join(f"{k} worker{'s' if k > 1 else ''} {v:.1f} frames/s" for k, v in measured["fps"].items())
              + f"; scaling {measured['scaling']:.2f}x")
    if json_path:
        with open(json_path, "w", encoding="utf-8") as stream:
            json.dump(report, stream, indent=2)
        print(f"wrote {json_path}")
    return 0
