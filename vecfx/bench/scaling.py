"""Model cost against element count, and its log-log plot drawn with vecfx's own display
list and Cairo backend."""

from __future__ import annotations

from typing import Any

import cairocffi
import numpy as np

from .. import effects as effect_registry
from ..display import Color, Dots, Frame, Group, Path, Stroke, polyline
from ..output.labels import text_line
from ..render import cairo_backend
from .layers import elements
from .stopwatch import median_ms, timed
from .workloads import SCALING, effect_scene


def scaling(frames: int = 3, size: tuple[int, int] = (1920, 1080)) -> list[dict]:
    """Model ms/frame against element count for the SCALING workloads."""
    width, height = size
    rows = []
    for name, parameter, values in SCALING:
        if name not in effect_registry.names():
            continue
        for value in values:
            try:
                scene = effect_scene(name, width, height, frames, **{parameter: value})
            except Exception as error:  # a value outside this effect's range: skip it, say so
                print(f"  scaling {name} {parameter}={value}: skipped ({error})")
                continue
            scene.frame(0)
            times, count = [], 0
            for index in range(1, frames + 1):
                seconds, frame = timed(scene.frame, index)
                times.append(seconds)
                count = elements(frame)
            row: dict[str, Any] = {"effect": name, "parameter": parameter, "value": value, "elements": count,
                                   "model_ms": median_ms(times)}
            row["us_per_element"] = 1000.0 * row["model_ms"] / max(1, count)
            print(f"  {name:12s} {parameter}={value!s:22s} elements {count:7d} model {row['model_ms']:8.2f} ms "
                  f"({row['us_per_element']:.2f} µs/element)", flush=True)
            rows.append(row)
    return rows


_PLOT_SIZE, _PLOT_MARGIN = (720, 480), 64
_PALETTE = ["#d1495b", "#00798c", "#edae49", "#66a182", "#2e4057", "#8d96a3"]


def scaling_plot(rows: list[dict], path: str) -> None:
    """Log-log plot of model ms against elements, one line per effect and a dashed
    slope-1 guide (linear growth): the curves are a vecfx display list drawn by the Cairo
    backend, the labels Cairo's toy text; PNG or (Cairo's SVG surface) SVG by extension."""
    width, height = _PLOT_SIZE
    margin = _PLOT_MARGIN
    xs = np.log10([max(1, r["elements"]) for r in rows]) if rows else np.array([0.0])
    ys = np.log10([max(1e-3, r["model_ms"]) for r in rows]) if rows else np.array([0.0])
    x0, x1 = np.floor(xs.min()), max(np.ceil(xs.max()), np.floor(xs.min()) + 1)
    y0, y1 = np.floor(ys.min()), max(np.ceil(ys.max()), np.floor(ys.min()) + 1)

    def place(x, y):
        return np.stack([margin + (np.asarray(x) - x0) / (x1 - x0) * (width - 2 * margin),
                         height - margin - (np.asarray(y) - y0) / (y1 - y0) * (height - 2 * margin)], axis=-1)

    def line(name, x, y, color, line_width, dash=None):
        v, c = polyline(place(x, y))
        return Path(name, v, c, None, Stroke(Color.parse(color), line_width, dash=dash))

    children = [line(f"x-{int(d)}", [d, d], [y0, y1], "#cccccc", 1.0) for d in np.arange(x0, x1 + 1)]
    children += [line(f"y-{int(d)}", [x0, x1], [d, d], "#cccccc", 1.0) for d in np.arange(y0, y1 + 1)]
    if rows:  # slope 1 through the first point, cut to the plot box
        low, high = max(x0, y0 - ys[0] + xs[0]), min(x1, y1 - ys[0] + xs[0])
        if high > low:
            children.append(line("linear", [low, high], ys[0] + np.array([low, high]) - xs[0], "#888888", 1.0,
                                 (6.0, 4.0)))
    names = list(dict.fromkeys(r["effect"] for r in rows))
    for number, name in enumerate(names):
        chosen = [i for i, r in enumerate(rows) if r["effect"] == name]
        color = _PALETTE[number % len(_PALETTE)]
        if len(chosen) > 1:
            children.append(line(name, xs[chosen], ys[chosen], color, 2.5))
        children.append(Dots(f"{name}-points", place(xs[chosen], ys[chosen]), 4.0, Color.parse(color)))
        key = np.array([[margin + 14, margin + 14 + 18 * number]])
        children.append(Dots(f"{name}-key", key, 6.0, Color.parse(color)))
    frame = Frame(width, height, Group("scaling", tuple(children)), Color.parse("#ffffff"))
    if path.lower().endswith(".svg"):
        surface = cairocffi.SVGSurface(path, width, height)
    else:
        surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, width, height)
    context = cairocffi.Context(surface)
    cairo_backend.draw_frame(context, frame)
    _plot_labels(context, place, (x0, x1, y0, y1), names)
    if path.lower().endswith(".svg"):
        surface.finish()
    else:
        surface.write_to_png(path)


def _plot_labels(context: cairocffi.Context, place, box, names: list[str]) -> None:
    """Axis decades, the effects' key and the titles, in Cairo's toy text."""
    x0, x1, y0, y1 = box
    width, height = _PLOT_SIZE
    margin = _PLOT_MARGIN
    context.set_source_rgb(0.15, 0.15, 0.15)
    for decade in np.arange(x0, x1 + 1):
        (x, y), = place([decade], [y0])
        text_line(context, x - 12, y + 18, f"1e{int(decade)}", 12)
    for decade in np.arange(y0, y1 + 1):
        (x, y), = place([x0], [decade])
        text_line(context, x - 44, y + 4, f"{10.0 ** decade:g} ms", 12)
    for number, name in enumerate(names):
        text_line(context, margin + 26, margin + 18 + 18 * number, name, 12)
    text_line(context, width / 2 - 150, height - 16, "drawn elements per frame (subpaths + dots), 1920x1080", 12)
    text_line(context, margin, 28, "model ms per frame against element count; dashed: linear growth", 12)
