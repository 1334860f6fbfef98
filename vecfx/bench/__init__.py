"""`vecfx bench`: the performance report.

For every registered effect (defaults), the named workloads and any scene files, at each
size: milliseconds per frame to build the display list (model) and to render it — PNG
raster, PNG encode, SVG, PDF, JSON — file sizes, Cairo calls per frame, and ratios:

- **floor** (`floor`): the same frame's display list replayed by a minimal direct Cairo
  loop with the path data precomputed, call by call through cairocffi (move_to/line_to/
  curve_to/close_path/fill/stroke, dots as four curve_to each) and Cairo's own
  write_to_png; `png/floor` = (model + raster + encode) / floor.
- `svg/raster` = (model + SVG) / raster and `pdf/raster` = (model + PDF) / raster.
- **peer** (`peer`, `--peer`, needs drawsvg and cairosvg): the same frame built with
  drawsvg, saved as SVG and as PNG through CairoSVG; `peer_svg_vs_svg` and
  `peer_png_vs_png` compare writers only (vecfx's SVG writer; raster + encode), since
  both start from the built frame.

All timings (`timing`) are wall-clock medians over the timed frames (a warm-up frame
excluded), measured interleaved in one run, so ratios compare like with like on a loaded
machine. A scene of several layers is also timed layer by layer (`layers`): each
composed layer's model (its drawing, its solids, its share of the composition) and
raster time, its paths, dots, Cairo calls and SVG bytes, which add up to the frame's.
`--scaling` times models against element count and `--plot FILE` draws that as a PNG or
SVG with vecfx's own display list and backends (`scaling`); `--memory` measures, each in
a subprocess, peak RSS of a long render and the RSS growth of a long-lived process going
round the sample scenes (`memory`); `--throughput` frames/s with 1 and 2 workers.
`report` runs it all; the floor and the peer are backends on the same contract as
vecfx's own (vecfx.render.base) and use only public backend API.
"""

from __future__ import annotations

from .floor import cairo_calls, drawing_calls, floor_ops, floor_png
from .layers import LayerClock, drawn, elements
from .memory import long_run, long_run_memory, peak_memory, peak_rss_mb, rss_mb, sample_scenes
from .peer import peer_available, peer_drawing, peer_png, peer_svg
from .report import run_bench
from .scaling import scaling, scaling_plot
from .timing import COLUMNS, bench_scene, timed_frames
from .workloads import CASES, DEFAULT_SIZES, SCALING, effect_scene

__all__ = ["CASES", "COLUMNS", "DEFAULT_SIZES", "SCALING", "LayerClock", "bench_scene", "cairo_calls",
           "drawing_calls", "drawn", "effect_scene", "elements", "floor_ops", "floor_png", "long_run",
           "long_run_memory", "peak_memory", "peak_rss_mb", "peer_available", "peer_drawing", "peer_png", "peer_svg",
           "rss_mb", "run_bench", "sample_scenes", "scaling", "scaling_plot", "timed_frames"]
