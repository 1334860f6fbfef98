"""Timing one scene: every column of a bench row, measured interleaved frame by frame."""

from __future__ import annotations

import statistics
from typing import Any

from ..render import FORMATS, cairo_backend, to_bytes
from ..render.png_encode import encode_argb32
from ..scene import Scene
from .floor import cairo_calls, floor_ops, floor_png
from .layers import LayerClock
from .peer import peer_png, peer_svg
from .stopwatch import median_ms, timed

COLUMNS = ("model", "raster", "encode", "png", "svg", "pdf", "json", "floor")


def timed_frames(scene: Scene, frames: int) -> list[int]:
    """The indices of the `frames` frames timed (frame 0 is the warm-up): spread over the shot."""
    return [min(scene.frames - 1, 1 + i * max(1, (scene.frames - 1) // max(1, frames))) for i in range(frames)]


def bench_scene(scene: Scene, frames: int, floor: bool = True, peer: bool = False, layers: bool = False) -> dict:
    """Timings for `frames` frames of `scene` after one warm-up frame: model, raster,
    encode, png (= model + raster + encode), svg, pdf, json, floor; sizes; ratios; with
    `layers`, the frames layer by layer (`layers`, and the frame's own part `frame_own`:
    see vecfx.bench.layers)."""
    indices = timed_frames(scene, frames)
    clock = LayerClock(scene) if layers else None
    build = clock.frame if clock is not None else scene.frame
    warm = build(0)
    for fmt in FORMATS:
        to_bytes(warm, fmt)
    samples: dict[str, list[float]] = {name: [] for name in COLUMNS + ("peer_svg", "peer_png")}
    sizes: dict[str, list[int]] = {fmt: [] for fmt in FORMATS}
    sizes["floor_png"], sizes["peer_svg"] = [], []
    calls = floor_calls = 0
    for position, index in enumerate(indices):
        seconds, frame = timed(build, index)
        samples["model"].append(seconds)
        seconds, surface = timed(cairo_backend.raster, frame)
        samples["raster"].append(seconds)
        seconds, data = timed(encode_argb32, surface.get_data(), surface.get_width(), surface.get_height(),
                              surface.get_stride())
        samples["encode"].append(seconds)
        samples["png"].append(samples["model"][-1] + samples["raster"][-1] + seconds)
        sizes["png"].append(len(data))
        for fmt in ("svg", "pdf", "json"):
            seconds, data = timed(to_bytes, frame, fmt)
            samples[fmt].append(seconds + (samples["model"][-1] if fmt != "json" else 0.0))
            sizes[fmt].append(len(data))
        if floor:
            ops = floor_ops(frame)
            seconds, data = timed(floor_png, frame, ops)
            samples["floor"].append(seconds)
            sizes["floor_png"].append(len(data))
            floor_calls = len(ops)
        if peer:
            seconds, data = timed(peer_svg, frame)
            samples["peer_svg"].append(seconds)
            sizes["peer_svg"].append(len(data))
            samples["peer_png"].append(timed(peer_png, frame)[0])
        if position == 0:
            calls = cairo_calls(frame)
        if clock is not None:       # after the row's own measurements, so they are taken as without it
            clock.measure(frame, samples["model"][-1])
    result: dict[str, Any] = {f"{name}_ms": median_ms(values) for name, values in samples.items() if values}
    result.update({f"{fmt}_bytes": int(statistics.median(values)) for fmt, values in sizes.items() if values})
    result["cairo_calls"] = calls
    if clock is not None:
        result["layers"], result["frame_own"] = clock.rows()
    if floor:
        result["floor_calls"] = floor_calls
        result["png_vs_floor"] = result["png_ms"] / result["floor_ms"]
    result["svg_vs_raster"] = result["svg_ms"] / result["raster_ms"]
    result["pdf_vs_raster"] = result["pdf_ms"] / result["raster_ms"]
    if peer:
        # Writer against writer: the peer starts from the built frame, so the model is left out.
        result["peer_svg_vs_svg"] = result["peer_svg_ms"] / (result["svg_ms"] - result["model_ms"])
        result["peer_png_vs_png"] = result["peer_png_ms"] / (result["raster_ms"] + result["encode_ms"])
    return result
