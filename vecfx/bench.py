"""`vecfx bench`: the performance report (issue 10).

For every registered effect (defaults), the named workloads and any scene files, at each
size: milliseconds per frame to build the display list (model) and to render it — PNG
raster, PNG encode, SVG, PDF, JSON — file sizes, Cairo calls per frame, and ratios:

- **floor**: the same frame's display list replayed by a minimal direct Cairo loop with
  the path data precomputed, call by call through cairocffi (move_to/line_to/curve_to/
  close_path/fill/stroke, dots as four curve_to each) and Cairo's own write_to_png;
  `png/floor` = (model + raster + encode) / floor.
- `svg/raster` = (model + SVG) / raster and `pdf/raster` = (model + PDF) / raster.
- **peer** (`--peer`, needs drawsvg and cairosvg): the same frame built with drawsvg,
  saved as SVG and as PNG through CairoSVG; `peer_svg_vs_svg` and `peer_png_vs_png`
  compare writers only (vecfx's SVG writer; raster + encode), since both start from the
  built frame.

All timings are wall-clock medians over the timed frames (a warm-up frame excluded),
measured interleaved in one run, so ratios compare like with like on a loaded machine.
`--scaling` times models against element count, `--plot FILE` draws that as a PNG or SVG
with vecfx's own display list and backends, `--memory` measures peak RSS of a long
render in a subprocess, `--throughput` frames/s with 1 and 2 workers.
"""

from __future__ import annotations

import io
import json
import os
import statistics
import time

import cairocffi
import numpy as np

from . import effects as effect_registry
from .display import CLOSE, CUBIC, LINE, MOVE, Color, Dots, Frame, Group, LinearGradient, Path, Stroke
from .render import FORMATS, Renderer, cairo_backend, to_bytes
from .render.base import dot_color_groups
from .render.png_encode import encode_argb32
from .effects.base import ParamError
from .scene import Scene, load

DEFAULT_SIZES = ((500, 400), (1920, 1080))
# Named workloads the issues set targets for: (label, effect, size, parameters).
CASES = (
    ("pavement 1280x720", "pavement", (1280, 720), {}),
    ("spray sheet 2000", "strokes", (1280, 720), {"count": 2000, "mode": "spray"}),
    ("heavy rain 1500 drops", "heavy-rain", (1920, 1080), {}),
)
# Model cost against element count: (effect, parameter, values giving ~10 to ~100k elements).
SCALING = (
    ("heavy-rain", "density", [[v, v, v] for v in (3, 30, 300, 1500, 5000)]),
    ("snow", "density", [[v, v, v] for v in (3, 30, 300, 3000, 20000)]),
    ("light-rain", "density", [2, 20, 200, 2000, 5000]),
    ("fire", "flames", [3, 7, 11, 15]),
    ("river", "wavelength", [64, 16, 4, 2]),
)
COLUMNS = ("model", "raster", "encode", "png", "svg", "pdf", "json", "floor")


def _median_ms(samples: list[float]) -> float:
    return 1000.0 * statistics.median(samples) if samples else float("nan")


# --- the floor: call-by-call replay through cairocffi --------------------------------

class _FloorRecorder(Renderer):
    """Records drawing as (cairocffi.Context method, arguments): one call per segment,
    dots through the contract's default, four-Bézier circles as curve_to calls."""

    skips_invisible_groups = True

    def __init__(self):
        self.ops: list = []

    def source(self, paint) -> None:
        if isinstance(paint, Color):
            self.ops.append((cairocffi.Context.set_source_rgba, paint.rgba))
        else:
            self.ops.append((cairocffi.Context.set_source, (cairo_backend.pattern(paint),)))

    def outline(self, vertices: np.ndarray, codes: np.ndarray) -> None:
        C, ops = cairocffi.Context, self.ops
        points = vertices.tolist()
        index, count = 0, len(codes)
        kinds = codes.tolist()
        while index < count:
            kind = kinds[index]
            if kind == MOVE:
                ops.append((C.move_to, points[index]))
            elif kind == LINE:
                ops.append((C.line_to, points[index]))
            elif kind == CUBIC:
                ops.append((C.curve_to, points[index] + points[index + 1] + points[index + 2]))
                index += 2
            elif kind == CLOSE:
                ops.append((C.close_path, ()))
            index += 1

    def begin_group(self, group: Group, state=None) -> None:
        C = cairocffi.Context
        self.ops.append((C.save, ()))
        if group.transform is not None:
            self.ops.append((C.transform, (cairocffi.Matrix(*group.transform),)))
        if group.opacity < 1:
            self.ops.append((C.push_group, ()))

    def end_group(self, group: Group, state=None) -> None:
        C = cairocffi.Context
        if group.opacity < 1:
            self.ops.append((C.pop_group_to_source, ()))
            self.ops.append((C.paint_with_alpha, (group.opacity,)))
        self.ops.append((C.restore, ()))

    def draw_path(self, path: Path, state=None) -> None:
        C, ops = cairocffi.Context, self.ops
        if len(path.codes) == 0 or (path.fill is None and path.stroke is None):
            return
        ops.append((C.new_path, ()))
        self.outline(path.vertices, path.codes)
        if path.fill is not None:
            self.source(path.fill)
            ops.append((C.fill_preserve if path.stroke is not None else C.fill, ()))
        if path.stroke is not None:
            stroke: Stroke = path.stroke
            self.source(stroke.paint)
            ops.append((C.set_line_width, (stroke.width,)))
            ops.append((C.set_line_cap, (cairo_backend.LINE_CAPS[stroke.cap],)))
            ops.append((C.set_line_join, (cairo_backend.LINE_JOINS[stroke.join],)))
            ops.append((C.set_dash, (list(stroke.dash) if stroke.dash else [],)))
            ops.append((C.stroke, ()))


def floor_ops(frame: Frame) -> list:
    """The frame as a flat list of (cairocffi.Context method, arguments): geometry and
    styles precomputed, so replaying it costs only Cairo and one cairocffi call each."""
    recorder = _FloorRecorder()
    if frame.background is not None:
        recorder.ops += [(cairocffi.Context.set_source_rgba, frame.background.rgba),
                         (cairocffi.Context.rectangle, (0, 0, frame.width, frame.height)), (cairocffi.Context.fill, ())]
    recorder.draw(frame.root)
    return recorder.ops


def floor_png(frame: Frame, ops: list) -> bytes:
    """Replay `ops` on an image surface and encode with Cairo's own PNG writer."""
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, frame.width, frame.height)
    context = cairocffi.Context(surface)
    for method, arguments in ops:
        method(context, *arguments)
    buffer = io.BytesIO()
    surface.write_to_png(buffer)
    return buffer.getvalue()


# --- Cairo calls per frame ------------------------------------------------------------

class _CountingLibrary:
    def __init__(self, library):
        self.library, self.calls = library, 0

    def __getattr__(self, name):
        self.calls += 1
        return getattr(self.library, name)


def cairo_calls(frame: Frame) -> int:
    """Cairo functions vecfx's renderer calls to draw `frame` (surface set-up excluded)."""
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, frame.width, frame.height)
    counter = _CountingLibrary(cairocffi.cairo)
    cairo_backend.CairoRenderer(cairocffi.Context(surface), counter).draw(frame.root)
    return counter.calls + (3 if frame.background is not None else 0)


# --- the peer: drawsvg (+ CairoSVG for PNG) ------------------------------------------

def peer_available() -> bool:
    try:
        import cairosvg  # noqa: F401
        import drawsvg  # noqa: F401
    except ImportError:
        return False
    return True


class _PeerBuilder(Renderer):
    """The frame built with drawsvg the way a user of it would: one path command per
    segment, one Circle per dot, one Group per group; the state is the drawsvg parent."""

    def __init__(self, dw):
        self.dw = dw

    def paint(self, value):
        if isinstance(value, Color):
            return value.hex_rgb(), value.a
        if isinstance(value, LinearGradient):
            gradient = self.dw.LinearGradient(*value.start, *value.end, gradientUnits="userSpaceOnUse")
        else:
            gradient = self.dw.RadialGradient(*value.center, value.radius, gradientUnits="userSpaceOnUse")
        for offset, color in value.stops:
            gradient.add_stop(offset, color.hex_rgb(), color.a)
        return gradient, 1.0

    def begin_group(self, group: Group, parent):
        extra = {} if group.transform is None else {"transform": "matrix(%s)" % " ".join(map(str, group.transform))}
        element = self.dw.Group(id=group.name, opacity=group.opacity, **extra)
        parent.append(element)
        return element

    def end_group(self, group: Group, element) -> None:
        pass

    def draw_path(self, node: Path, parent) -> None:
        style = {"fill": "none"}
        if node.fill is not None:
            style["fill"], style["fill_opacity"] = self.paint(node.fill)
        if node.stroke is not None:
            style["stroke"], style["stroke_opacity"] = self.paint(node.stroke.paint)
            style.update(stroke_width=node.stroke.width, stroke_linecap=node.stroke.cap,
                         stroke_linejoin=node.stroke.join)
        path = self.dw.Path(**style)
        points, kinds, index = node.vertices.tolist(), node.codes.tolist(), 0
        while index < len(kinds):
            kind = kinds[index]
            if kind == MOVE:
                path.M(*points[index])
            elif kind == LINE:
                path.L(*points[index])
            elif kind == CUBIC:
                path.C(*points[index], *points[index + 1], *points[index + 2])
                index += 2
            else:
                path.Z()
            index += 1
        parent.append(path)

    def draw_dots(self, dots: Dots, parent) -> None:
        for fill, members in dot_color_groups(dots):
            color, opacity = self.paint(fill)
            for (x, y), r in zip(dots.centers[members].tolist(), dots.radii[members].tolist()):
                parent.append(self.dw.Circle(x, y, r, fill=color, fill_opacity=opacity))


def peer_drawing(frame: Frame):
    """The frame built with drawsvg (see _PeerBuilder)."""
    import drawsvg as dw

    drawing = dw.Drawing(frame.width, frame.height)
    if frame.background is not None:
        drawing.append(dw.Rectangle(0, 0, frame.width, frame.height, fill=frame.background.hex_rgb()))
    _PeerBuilder(dw).draw(frame.root, drawing)
    return drawing


def peer_svg(frame: Frame) -> bytes:
    return peer_drawing(frame).as_svg().encode("utf-8")


def peer_png(frame: Frame) -> bytes:
    import cairosvg

    return cairosvg.svg2png(bytestring=peer_drawing(frame).as_svg().encode("utf-8"))


# --- one scene -------------------------------------------------------------------------

def _timed(function, *arguments):
    began = time.perf_counter()
    result = function(*arguments)
    return time.perf_counter() - began, result


def bench_scene(scene: Scene, frames: int, floor: bool = True, peer: bool = False) -> dict:
    """Timings for `frames` frames of `scene` after one warm-up frame: model, raster,
    encode, png (= model + raster + encode), svg, pdf, json, floor; sizes; ratios."""
    indices = [min(scene.frames - 1, 1 + i * max(1, (scene.frames - 1) // max(1, frames))) for i in range(frames)]
    warm = scene.frame(0)
    for fmt in FORMATS:
        to_bytes(warm, fmt)
    samples = {name: [] for name in COLUMNS + ("peer_svg", "peer_png")}
    sizes = {fmt: [] for fmt in FORMATS}
    sizes["floor_png"], sizes["peer_svg"] = [], []
    calls = floor_calls = 0
    for position, index in enumerate(indices):
        seconds, frame = _timed(scene.frame, index)
        samples["model"].append(seconds)
        seconds, surface = _timed(cairo_backend.raster, frame)
        samples["raster"].append(seconds)
        seconds, data = _timed(encode_argb32, surface.get_data(), surface.get_width(), surface.get_height(),
                               surface.get_stride())
        samples["encode"].append(seconds)
        samples["png"].append(samples["model"][-1] + samples["raster"][-1] + seconds)
        sizes["png"].append(len(data))
        for fmt in ("svg", "pdf", "json"):
            seconds, data = _timed(to_bytes, frame, fmt)
            samples[fmt].append(seconds + (samples["model"][-1] if fmt != "json" else 0.0))
            sizes[fmt].append(len(data))
        if floor:
            ops = floor_ops(frame)
            seconds, data = _timed(floor_png, frame, ops)
            samples["floor"].append(seconds)
            sizes["floor_png"].append(len(data))
            floor_calls = len(ops)
        if peer:
            seconds, data = _timed(peer_svg, frame)
            samples["peer_svg"].append(seconds)
            sizes["peer_svg"].append(len(data))
            samples["peer_png"].append(_timed(peer_png, frame)[0])
        if position == 0:
            calls = cairo_calls(frame)
    result = {f"{name}_ms": _median_ms(values) for name, values in samples.items() if values}
    result.update({f"{fmt}_bytes": int(statistics.median(values)) for fmt, values in sizes.items() if values})
    result["cairo_calls"] = calls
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


_HEADER = (f"{'effect or scene':22s} {'size':>9s} {'model':>7s} {'raster':>7s} {'encode':>7s} {'png':>7s} "
           f"{'svg':>7s} {'pdf':>7s} {'json':>7s} {'floor':>7s} {'png/fl':>6s} {'svg/r':>6s} {'pdf/r':>6s} "
           f"{'calls':>6s} {'png kB':>7s} {'svg kB':>7s}")


def _print_row(label: str, width: int, height: int, result: dict, peer: bool) -> None:
    cells = [f"{result.get(f'{name}_ms', float('nan')):7.2f}" for name in COLUMNS]
    ratios = [f"{result.get(key, float('nan')):6.2f}" for key in ("png_vs_floor", "svg_vs_raster", "pdf_vs_raster")]
    line = (f"{label[:22]:22s} {f'{width}x{height}':>9s} " + " ".join(cells) + " " + " ".join(ratios)
            + f" {result['cairo_calls']:6d} {result['png_bytes'] / 1e3:7.1f} {result['svg_bytes'] / 1e3:7.1f}")
    if peer and "peer_svg_ms" in result:
        line += f"   peer svg {result['peer_svg_ms']:7.1f} png {result['peer_png_ms']:7.1f}"
    print(line, flush=True)


def _effect_scene(name: str, width: int, height: int, frames: int, **params) -> Scene:
    model = effect_registry.get(name)
    scene = Scene(width=width, height=height, fps=24, frames=max(48, frames + 2), seed=1,
                  background=model.background, name=name)
    scene.add(name, space="screen" if "screen" in model.spaces else model.spaces[0], **params)
    return scene


def _case_rows(frames: int, floor: bool, peer: bool) -> list[dict]:
    rows = []
    for label, name, (width, height), params in CASES:
        if name not in effect_registry.names():
            continue
        scene = _effect_scene(name, width, height, frames, **params)
        result = {"case": label, "effect": name, "width": width, "height": height,
                  **bench_scene(scene, frames, floor, peer)}
        _print_row(label, width, height, result, peer)
        rows.append(result)
    return rows


# --- scaling ---------------------------------------------------------------------------

class _ElementCounter(Renderer):
    """Counts drawn elements: subpaths plus dots."""

    def __init__(self):
        self.count = 0

    def begin_group(self, group: Group, state=None) -> None:
        pass

    def end_group(self, group: Group, state=None) -> None:
        pass

    def draw_path(self, path: Path, state=None) -> None:
        self.count += int(np.count_nonzero(path.codes == MOVE))

    def draw_dots(self, dots: Dots, state=None) -> None:
        self.count += len(dots.centers)


def _elements(frame: Frame) -> int:
    """Drawn elements: subpaths plus dots."""
    counter = _ElementCounter()
    counter.draw(frame.root)
    return counter.count


def scaling(frames: int = 3, size=(1920, 1080)) -> list[dict]:
    """Model ms/frame against element count for the SCALING workloads."""
    rows = []
    for name, parameter, values in SCALING:
        if name not in effect_registry.names():
            continue
        for value in values:
            try:
                scene = _effect_scene(name, *size, frames, **{parameter: value})
            except Exception as error:  # a value outside this effect's range: skip it, say so
                print(f"  scaling {name} {parameter}={value}: skipped ({error})")
                continue
            scene.frame(0)
            times, count = [], 0
            for index in range(1, frames + 1):
                seconds, frame = _timed(scene.frame, index)
                times.append(seconds)
                count = _elements(frame)
            row = {"effect": name, "parameter": parameter, "value": value, "elements": count,
                   "model_ms": _median_ms(times)}
            row["us_per_element"] = 1000.0 * row["model_ms"] / max(1, count)
            print(f"  {name:12s} {parameter}={value!s:22s} elements {count:7d} model {row['model_ms']:8.2f} ms "
                  f"({row['us_per_element']:.2f} µs/element)", flush=True)
            rows.append(row)
    return rows


def scaling_plot(rows: list[dict], path: str) -> None:
    """Log-log plot of model ms against elements, one line per effect and a dashed
    slope-1 guide (linear growth): the curves are a vecfx display list drawn by the Cairo
    backend, the labels Cairo's toy text; PNG or (Cairo's SVG surface) SVG by extension."""
    from .display import polyline

    width, height, margin = 720, 480, 64
    palette = ["#d1495b", "#00798c", "#edae49", "#66a182", "#2e4057", "#8d96a3"]
    xs = np.log10([max(1, r["elements"]) for r in rows]) if rows else np.array([0.0])
    ys = np.log10([max(1e-3, r["model_ms"]) for r in rows]) if rows else np.array([0.0])
    x0, x1 = np.floor(xs.min()), max(np.ceil(xs.max()), np.floor(xs.min()) + 1)
    y0, y1 = np.floor(ys.min()), max(np.ceil(ys.max()), np.floor(ys.min()) + 1)

    def place(x, y):
        return np.stack([margin + (np.asarray(x) - x0) / (x1 - x0) * (width - 2 * margin),
                         height - margin - (np.asarray(y) - y0) / (y1 - y0) * (height - 2 * margin)], axis=-1)

    def line(name, x, y, colour, line_width, dash=None):
        v, c = polyline(place(x, y))
        return Path(name, v, c, None, Stroke(Color.parse(colour), line_width, dash=dash))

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
        colour = palette[number % len(palette)]
        if len(chosen) > 1:
            children.append(line(name, xs[chosen], ys[chosen], colour, 2.5))
        children.append(Dots(f"{name}-points", place(xs[chosen], ys[chosen]), 4.0, Color.parse(colour)))
        children.append(Dots(f"{name}-key", [[margin + 14, margin + 14 + 18 * number]], 6.0, Color.parse(colour)))
    frame = Frame(width, height, Group("scaling", tuple(children)), Color.parse("#ffffff"))
    if path.lower().endswith(".svg"):
        surface = cairocffi.SVGSurface(path, width, height)
    else:
        surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, width, height)
    context = cairocffi.Context(surface)
    cairo_backend.draw_frame(context, frame)
    context.set_source_rgb(0.15, 0.15, 0.15)
    context.select_font_face("DejaVu Sans")
    context.set_font_size(12)
    for decade in np.arange(x0, x1 + 1):
        (x, y), = place([decade], [y0])
        context.move_to(x - 12, y + 18)
        context.show_text(f"1e{int(decade)}")
    for decade in np.arange(y0, y1 + 1):
        (x, y), = place([x0], [decade])
        context.move_to(x - 44, y + 4)
        context.show_text(f"{10.0 ** decade:g} ms")
    for number, name in enumerate(names):
        context.move_to(margin + 26, margin + 18 + 18 * number)
        context.show_text(name)
    context.move_to(width / 2 - 150, height - 16)
    context.show_text("drawn elements per frame (subpaths + dots), 1920x1080")
    context.move_to(margin, 28)
    context.show_text("model ms per frame against element count; dashed: linear growth")
    if path.lower().endswith(".svg"):
        surface.finish()
    else:
        surface.write_to_png(path)


# --- memory ----------------------------------------------------------------------------

def peak_rss_mb() -> float:
    """This process's peak resident memory (MB) since it started (exec)."""
    import resource
    import sys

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
    unit = 1024.0 * 1024.0 if sys.platform == "darwin" else 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / unit


_MEMORY_SCRIPT = """
import json, sys
from vecfx.bench import _effect_scene, peak_rss_mb
from vecfx.render import to_bytes
name, width, height, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
scene = _effect_scene(name, width, height, count)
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
    import subprocess
    import sys

    output = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT, name, str(size[0]), str(size[1]), str(frames)],
                            check=True, capture_output=True, text=True).stdout
    return json.loads(output.strip().splitlines()[-1])


# --- the whole report ------------------------------------------------------------------

def run_bench(sizes=None, frames: int = 8, json_path: str | None = None, only=None, scenes=(),
              cases: bool = True, throughput: bool = False, floor: bool = True, peer: bool = False,
              scale: bool = False, plot: str | None = None, memory: bool = False) -> int:
    """Time every registered effect (defaults) at each size, the named cases, each scene
    file given; optionally the peer, scaling (and its plot), memory and throughput."""
    sizes = sizes or DEFAULT_SIZES
    names = only if only is not None else effect_registry.names()
    if peer and not peer_available():
        print("peer column skipped: drawsvg and cairosvg are not installed (pip install drawsvg cairosvg)")
        peer = False
    rows = []
    print(f"milliseconds per frame (median of {frames} frames; png/svg/pdf include the model; "
          "floor = precomputed call-by-call Cairo + Cairo's PNG writer; calls = Cairo calls per frame)")
    print(_HEADER)
    for name in names:
        for width, height in sizes:
            try:
                scene = _effect_scene(name, width, height, frames)
            except ParamError as error:  # e.g. a world-space effect that needs a camera
                print(f"{name}: skipped ({error})")
                break
            result = {"effect": name, "width": width, "height": height, **bench_scene(scene, frames, floor, peer)}
            rows.append(result)
            _print_row(name, width, height, result, peer)
    if cases:
        rows += _case_rows(frames, floor, peer)
    for path in scenes:
        scene = load(path)
        result = {"scene": os.path.basename(path), "width": scene.width, "height": scene.height,
                  **bench_scene(scene, min(frames, scene.frames), floor, peer)}
        rows.append(result)
        _print_row(os.path.basename(path), scene.width, scene.height, result, peer)
    report = {"frames": frames, "results": rows, "summary": _summary(rows)}
    _print_summary(report["summary"])
    if scale or plot:
        print("model cost against element count (1920x1080):")
        report["scaling"] = scaling()
        if plot:
            scaling_plot(report["scaling"], plot)
            print(f"wrote {plot}")
    if memory:
        report["memory"] = peak_memory()
        print(f"peak RSS, {report['memory']['frames']} frames {report['memory']['size']} png+svg "
              f"({report['memory']['effect']}): " + ", ".join(f"{v:.0f}" for v in report["memory"]["peak_rss_mb"])
              + " MB at 10%/50%/100%")
    if throughput:
        from .output.throughput import render_throughput

        measured = render_throughput(frames=96, workers=(1, 2), size=(1920, 1080))
        report["throughput"] = {**measured, "fps": {str(k): v for k, v in measured["fps"].items()}}
        print(f"render throughput, {measured['frames']} frames {measured['size']} png+svg: "
              + ", ".join(f"{k} worker{'' if k == 1 else 's'} {v:.1f} frames/s" if isinstance(k, int)
                          else f"{k} {v:.1f} frames/s" for k, v in measured["fps"].items())
              + f"; scaling {measured['scaling']:.2f}x (target >= 1.8), against one thread "
              f"{measured['process_scaling']:.2f}x")
    if json_path:
        with open(json_path, "w", encoding="utf-8") as stream:
            json.dump(report, stream, indent=2)
        print(f"wrote {json_path}")
    return 0


def _summary(rows: list[dict]) -> dict:
    """Worst ratios over all rows, against the issue-10 targets."""
    summary = {}
    for key, target in (("png_vs_floor", 1.0), ("svg_vs_raster", 1.5), ("pdf_vs_raster", 3.0)):
        values = [(row[key], row.get("case") or row.get("scene") or row["effect"], f"{row['width']}x{row['height']}")
                  for row in rows if key in row]
        if values:
            worst = max(values)
            met = sum(1 for value, *_ in values if value <= target)
            summary[key] = {"target": target, "worst": worst[0], "worst_at": f"{worst[1]} {worst[2]}",
                            "median": statistics.median(v for v, *_ in values), "met": met, "of": len(values)}
    return summary


def _print_summary(summary: dict) -> None:
    for key, values in summary.items():
        print(f"{key}: target <= {values['target']:.1f}; median {values['median']:.2f}, worst {values['worst']:.2f} "
              f"({values['worst_at']}); met in {values['met']} of {values['of']}")
