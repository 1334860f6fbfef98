"""One-page vector PDF sheets: the in-between assessment report and the walk sheet.

Drawn with cairocffi straight onto a PDF surface (vecfx.render.cairo_backend.pdf_surface,
fixed metadata dates, so the same input gives the same bytes); shapes go through the
display list and `draw_node`, text through Cairo's toy text API in DejaVu Sans, which
Cairo embeds as vector glyph outlines. Nothing is rasterised.

Assessment report (A4 landscape): a strip per method — key a, the in-betweens, key b,
every part drawn to one scale, a part outlined red at the t where it breaks the
criterion — then one error plot per part (and one for the whole figure): each method's
error against t, the ±tolerance band shaded, the drawn in-betweens marked, and each
method's worst error with its verdict above the plot.
"""

from __future__ import annotations

import io
import math
import textwrap

import cairocffi
import numpy as np

from ..display import Color, Dots, Group, Node, Path, Stroke, polyline
from ..morph import walk as walk_model
from ..morph.criteria import angle_deviation, timing
from ..morph.study import METHOD_NOTES, Study, describe_segments
from ..render.cairo_backend import draw_node, pdf_surface
from .labels import text_line

PAGE = (842.0, 595.0)          # A4 landscape, points
MARGIN = 30.0
INK = (0.12, 0.15, 0.19)
MUTED = (0.42, 0.46, 0.52)
FAIL = Color.parse("#c62828")
PASS = Color.parse("#2e7d32")
WARN = Color.parse("#b35c00")
METHOD_COLORS = {"ccli": Color.parse("#e07b00"), "pcli": Color.parse("#1f5fa8"),
                 "intrinsic": Color.parse("#6a3d9a")}
PART_FILL = Color.parse("#dfe7f1")
PART_INK = Color.parse("#33475b")
KEY_FILL = Color.parse("#c9d3df")
BAND = Color.parse("#e4f2e4")


def _text(context, x, y, text, size=8.0, bold=False, color=INK, align="left") -> float:
    """Draw one line of text in `color` with its baseline at y; returns its advance width."""
    context.set_source_rgb(*color[:3])
    return text_line(context, x, y, text, size, bold, align)


def _rgb(color: Color) -> tuple[float, float, float]:
    return color.rgba[:3]


def _line(context, points, color, width, dash=None) -> None:
    vertices, codes = polyline(np.asarray(points, dtype=np.float64))
    draw_node(context, Path("line", vertices, codes, None, Stroke(color, width, "butt", "round", dash)))


def _rect(context, x, y, w, h, fill=None, stroke=None, width=0.5) -> None:
    vertices, codes = polyline(np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]]), closed=True)
    draw_node(context, Path("box", vertices, codes, fill, None if stroke is None else Stroke(stroke, width)))


def _percent(value: float) -> str:
    if not math.isfinite(value):
        return "∞"
    percent = 100.0 * value
    return "0.0%" if abs(percent) < 0.05 else f"{percent:+.1f}%"


# --- assessment report -----------------------------------------------------------------

def assessment_pdf(study: Study) -> bytes:
    buffer = io.BytesIO()
    surface = pdf_surface(buffer, *PAGE, title=f"vecfx assess: {study.keys.source}")
    context = cairocffi.Context(surface)
    top = _header(context, study)
    strips_bottom = _strips(context, study, top)
    _plots(context, study, strips_bottom + 14, PAGE[1] - MARGIN)
    surface.finish()
    return buffer.getvalue()


def _header(context, study: Study) -> float:
    keys = study.keys
    title = keys.title or keys.source
    _text(context, MARGIN, MARGIN + 12, f"In-between assessment — {title}", 14, bold=True)
    parts = len(keys.names)
    steps = len(study.steps_t)
    measures = sorted({"area" if c else "length" for c in keys.closed.values()})
    spacing = "" if study.easing == "linear" else f", {study.easing} spacing"
    line = (f"{keys.source} · {parts} part{'s' * (parts > 1)} · {steps} in-betweens{spacing} · "
            f"error = (achieved − ideal) / ideal {' / '.join(measures)}, the ideal linear between the keys · "
            f"acceptable within ±{100 * study.tolerance:g}% for every t")
    _text(context, MARGIN, MARGIN + 27, line, 7.5, color=MUTED)
    return MARGIN + 38


def _figure_bounds(study: Study) -> tuple[float, float, float, float]:
    points = [result.shapes.reshape(-1, 2) for figure in study.drawn.values() for result in figure.parts.values()]
    stacked = np.concatenate(points)
    low, high = stacked.min(axis=0), stacked.max(axis=0)
    return float(low[0]), float(low[1]), float(high[0]), float(high[1])


STRIP_INBETWEENS = 11     # at most this many in-betweens drawn in a strip; the curves show all


def _strip_columns(study: Study) -> list[int]:
    """Indices into the drawn t (0 = key a, last = key b) that the strips show."""
    count = len(study.steps_t)
    if count <= STRIP_INBETWEENS:
        return list(range(count + 2))
    chosen = np.unique(np.round(np.linspace(1, count, STRIP_INBETWEENS)).astype(int))
    return [0, *chosen.tolist(), count + 1]


def _strips(context, study: Study, top: float) -> float:
    """A row per method: key a, in-betweens, key b; returns the bottom of the strips."""
    label_width = 92.0
    columns = _strip_columns(study)
    cell_width = (PAGE[0] - 2 * MARGIN - label_width) / len(columns)
    x0, y0, x1, y1 = _figure_bounds(study)
    span_x, span_y = max(x1 - x0, 1e-9), max(y1 - y0, 1e-9)
    budget = 0.5 * (PAGE[1] - top - MARGIN) / len(study.methods)
    cell_height = float(np.clip(cell_width * span_y / span_x, 64.0, max(64.0, budget - 14.0)))
    scale = min((cell_width - 8) / span_x, (cell_height - 6) / span_y)
    row_height = cell_height + 14
    last = len(study.steps_t) + 1
    for row, method in enumerate(study.methods):
        y = top + row * row_height
        _strip_label(context, study, method, y, cell_height)
        for position, column in enumerate(columns):
            cx = MARGIN + label_width + position * cell_width
            is_key = column in (0, last)
            _rect(context, cx + 1, y, cell_width - 2, cell_height,
                  fill=Color.parse("#f3f5f8") if is_key else Color.parse("#fbfcfd"), stroke=Color.parse("#dde2e8"))
            offset = (cx + 0.5 * cell_width - scale * 0.5 * (x0 + x1), y + 0.5 * cell_height - scale * 0.5 * (y0 + y1))
            draw_node(context, _cell_figure(study, method, column, is_key, scale, offset))
            t = study.drawn[method].parts[study.keys.names[0]].t[column]
            label = "key a" if column == 0 else "key b" if is_key else f"t = {t:.3f}".rstrip("0").rstrip(".")
            _text(context, cx + 0.5 * cell_width, y + cell_height + 9, label, 6.5,
                  bold=is_key, color=INK if is_key else MUTED, align="center")
    if len(columns) < last + 1:
        _text(context, PAGE[0] - MARGIN, top - 3, f"{len(columns) - 2} of the {last - 1} in-betweens shown",
              6.5, color=MUTED, align="right")
    return top + len(study.methods) * row_height


def _strip_label(context, study: Study, method: str, y: float, cell_height: float) -> None:
    """Method name and note in its colour, then the verdict (and PCLI's folds)."""
    color = METHOD_COLORS[method]
    _rect(context, MARGIN, y + 2, 3, cell_height - 4, fill=color)
    _text(context, MARGIN + 8, y + 13, method.upper(), 9.5, bold=True, color=_rgb(color))
    notes = textwrap.wrap(METHOD_NOTES[method], 20)
    for k, note in enumerate(notes):
        _text(context, MARGIN + 8, y + 24 + 9 * k, note, 6.5, color=MUTED)
    dense = study.dense[method]
    broken = [name for name, part in dense.parts.items() if not part.passed]
    broken += ["whole figure"] if dense.whole is not None and not dense.whole.passed else []
    verdict = "breaks: " + ", ".join(broken) if broken else "keeps every part"
    room = max(1, int((cell_height + 10 - 28 - 9 * len(notes)) // 8))
    if len(textwrap.wrap(verdict, 24)) > max(1, room - 1):
        verdict = f"breaks {len(broken)} of {len(dense.parts) + (dense.whole is not None)} rows"
    lines = [(line, FAIL if broken else PASS) for line in textwrap.wrap(verdict, 24)]
    if method == "pcli":
        lines += [(line, WARN) for name, segments in study.folds().items()
                  for line in textwrap.wrap(f"folds: {name}, {describe_segments(segments)} turn the short way", 24)]
    for k, (line, line_color) in enumerate(lines[:room]):
        _text(context, MARGIN + 8, y + 28 + 9 * len(notes) + 8 * k, line, 6.5, color=_rgb(line_color))


def _cell_figure(study: Study, method: str, column: int, is_key: bool, scale: float, offset) -> Group:
    figure = study.drawn[method]
    children: list[Node] = []
    for name, part in figure.parts.items():
        bad = bool(part.failing()[column]) and not is_key
        vertices, codes = polyline(part.shapes[column], closed=part.closed)
        fill = (FAIL.mix(Color(1, 1, 1), 0.8) if bad else KEY_FILL if is_key else PART_FILL) if part.closed else None
        ink = FAIL if bad else PART_INK
        width = (1.3 if bad else 0.7) / scale
        children.append(Path(name, vertices, codes, fill, Stroke(ink, width, "round", "round")))
    # Vertex 0 of every part: it shows the correspondence, and PCLI/intrinsic anchor it.
    anchors = np.stack([part.shapes[column, 0] for part in figure.parts.values()])
    children.append(Dots("vertex-0", anchors, 1.4 / scale, PART_INK))
    return Group(method, tuple(children), (scale, 0.0, 0.0, scale, offset[0], offset[1]))


def _plots(context, study: Study, top: float, bottom: float) -> None:
    names = study.row_names()
    count = len(names)
    columns = count if count <= 3 else 4 if count in (4, 7, 8) or count > 9 else 3
    rows = math.ceil(count / columns)
    gap = 18.0
    bottom = min(bottom, top + rows * 230.0)       # a lone plot need not fill the page
    width = (PAGE[0] - 2 * MARGIN - (columns - 1) * gap) / columns
    height = (bottom - top - (rows - 1) * gap) / rows
    for index, name in enumerate(names):
        x = MARGIN + (index % columns) * (width + gap)
        y = top + (index // columns) * (height + gap)
        _plot(context, study, name, x, y, width, height)


def _range(study: Study, name) -> float:
    largest = max((abs(d.worst) for row, _, _, d in study.rows() if row == name and math.isfinite(d.worst)),
                  default=0.0)
    for candidate in (0.2, 0.3, 0.5, 0.6, 1.0, 1.5, 2.0):
        if candidate >= max(min(largest * 1.08, max(largest, 1.0)), 2 * study.tolerance):
            return candidate
    return 2.0


def _plot(context, study: Study, name, x: float, y: float, width: float, height: float) -> None:
    label = study.label(name)
    _text(context, x, y + 9, label, 9, bold=True)
    _text(context, x + 4 + context.text_extents(label)[4], y + 9, f" — {study.measure(name)} error", 7.5, color=MUTED)
    # Verdict line per method, coloured by method, with the worst error.
    cursor = x
    for method in study.methods:
        dense = _row(study, name, method)[1]
        mark = "✓" if dense.passed else "✗"
        cursor += _text(context, cursor, y + 21, f"{method} ", 7, bold=True, color=_rgb(METHOD_COLORS[method]))
        cursor += _text(context, cursor, y + 21, f"{mark} {_percent(dense.worst)}", 7,
                        color=_rgb(PASS if dense.passed else FAIL))
        if method == "pcli" and name in study.folds():
            cursor += _text(context, cursor, y + 21, " (folds)", 7, color=_rgb(WARN))
        cursor += 10
    left, right = x + 30, x + width - 4
    plot_top, plot_bottom = y + 30, y + height - 14
    extent = _range(study, name)

    def to_y(value):
        return plot_top + (extent - np.clip(value, -extent, extent)) / (2 * extent) * (plot_bottom - plot_top)

    def to_x(t):
        return left + np.asarray(t) * (right - left)

    band_top, band_bottom = to_y(study.tolerance), to_y(-study.tolerance)
    _rect(context, left, plot_top, right - left, plot_bottom - plot_top, stroke=Color.parse("#c3cad3"))
    _rect(context, left, band_top, right - left, band_bottom - band_top, fill=BAND)
    _line(context, [[left, to_y(0.0)], [right, to_y(0.0)]], Color.parse("#9aa5b1"), 0.5)
    band_labelled = band_bottom - band_top >= 14
    ticks = [extent, 0.0, -extent] + ([study.tolerance, -study.tolerance] if band_labelled else [])
    if abs(0.5 * extent - study.tolerance) >= 0.3 * extent:
        ticks += [0.5 * extent, -0.5 * extent]
        for value in (0.5 * extent, -0.5 * extent):
            _line(context, [[left, to_y(value)], [right, to_y(value)]], Color.parse("#eceff3"), 0.4)
    for value in ticks:
        _text(context, left - 3, float(to_y(value)) + 2.3, f"{100 * value:+g}%" if value else "0", 6,
              color=MUTED, align="right")
    for t in (0.0, 0.25, 0.5, 0.75, 1.0):
        _text(context, float(to_x(t)), plot_bottom + 8, f"{t:g}", 6, color=MUTED, align="center")
    for t in study.steps_t:
        _line(context, [[to_x(t), plot_top], [to_x(t), plot_bottom]], Color.parse("#e6e9ee"), 0.4)
    context.save()
    context.rectangle(left, plot_top, right - left, plot_bottom - plot_top)
    context.clip()
    # Later methods dashed and with smaller markers, so coinciding curves all stay visible.
    styles = ((None, 2.3), ((4.0, 2.5), 1.7), ((1.2, 2.2), 1.1))
    for order, method in enumerate(study.methods):
        drawn, dense = _row(study, name, method)
        color = METHOD_COLORS[method]
        dash, marker = styles[order % len(styles)]
        curve = np.stack([to_x(dense.t), to_y(np.nan_to_num(dense.error, nan=0.0, posinf=9, neginf=-9))], axis=-1)
        _line(context, curve, color, 1.2, dash=dash)
        _dots(context, np.stack([to_x(drawn.t[1:-1]), to_y(drawn.error[1:-1])], axis=-1), color, marker)
    context.restore()
    if not band_labelled:
        _text(context, right - 3, band_top - 2, f"±{100 * study.tolerance:g}% band", 6, color=MUTED, align="right")


def _row(study: Study, name, method: str):
    for row, row_method, drawn, dense in study.rows():
        if row == name and row_method == method:
            return drawn, dense
    raise KeyError((name, method))


def _dots(context, centers: np.ndarray, color: Color, radius: float = 1.6) -> None:
    draw_node(context, Dots("steps", centers, radius, color))


# --- walk sheet ------------------------------------------------------------------------

WALK_PANELS = 8


def walk_pdf(walks) -> bytes:
    """Storyboard sheet: per walk type, eight panels over one cycle and the leg angles."""
    buffer = io.BytesIO()
    surface = pdf_surface(buffer, *PAGE, title="vecfx walk model")
    context = cairocffi.Context(surface)
    _text(context, MARGIN, MARGIN + 12, "Walk model — leg angle constraints, splined, for three walk types", 14,
          bold=True)
    _text(context, MARGIN, MARGIN + 27,
          "One cycle is two steps. A table of leg angles at the key poses (contact, down, passing, up) is splined "
          "(periodic cubic), so any number of frames per step samples it: that sets the speed.", 7.5, color=MUTED)
    _text(context, MARGIN, MARGIN + 37,
          "Walk types scale the thigh and knee swing by 1 + a·sin(nπ/N), n = frame within the step of N frames, "
          "a in [0, 0.3]: the same stride, higher and bouncier steps. The camera follows the hip.", 7.5, color=MUTED)
    top, bottom = MARGIN + 50, PAGE[1] - MARGIN
    row_height = (bottom - top) / len(walks)
    for index, walk in enumerate(walks):
        _walk_row(context, walk, top + index * row_height, row_height - 10)
    surface.finish()
    return buffer.getvalue()


def _walk_row(context, walk, y: float, height: float) -> None:
    label_width, chart_width = 88.0, 185.0
    _text(context, MARGIN, y + 16, walk.name, 12, bold=True)
    notes = [f"a = {walk.amplitude:g}", f"{walk.frames_per_step} frames per step",
             f"stride {walk_model.stride(walk):.2f} × height", f"arm swing {walk.arm_swing:g}",
             f"lean {walk.lean:g}°"]
    for k, note in enumerate(notes):
        _text(context, MARGIN, y + 30 + 10 * k, note, 7, color=MUTED)
    cycle = 2 * walk.frames_per_step
    frames = np.round(np.arange(WALK_PANELS) * cycle / WALK_PANELS).astype(int)
    joints = walk_model.poses(frames, walk)
    panel_left = MARGIN + label_width
    panel_width = (PAGE[0] - 2 * MARGIN - label_width - chart_width - 14) / WALK_PANELS
    panel_height = height - 12
    scale = 0.74 * panel_height
    for k, frame in enumerate(frames):
        px = panel_left + k * panel_width
        _rect(context, px + 1, y, panel_width - 2, panel_height, fill=Color.parse("#fbfaf6"),
              stroke=Color.parse("#dad6cc"))
        hip_x = float(joints["hip"][k, 0])
        half = 0.5 * (panel_width - 2) / scale
        transform = (scale, 0.0, 0.0, scale, px + 0.5 * panel_width - scale * hip_x, y + panel_height - 10)
        context.save()
        context.rectangle(px + 1, y, panel_width - 2, panel_height)
        context.clip()
        draw_node(context, Group(walk.name, (walk_model.ground(hip_x - half, hip_x + half),
                                             walk_model.figure(joints, k, line_width=1.5 / scale)), transform))
        context.restore()
        _text(context, px + 0.5 * panel_width, y + panel_height + 8, f"frame {frame}", 6.5, color=MUTED,
              align="center")
    _angle_chart(context, walk, PAGE[0] - MARGIN - chart_width, y, chart_width, panel_height)


def _angle_chart(context, walk, x: float, y: float, width: float, height: float) -> None:
    cycle = 2 * walk.frames_per_step
    phase = np.linspace(0.0, 1.0, 241)
    angles = np.degrees(walk_model.leg_angles(phase, walk))
    reference = np.degrees(walk_model.leg_angles(phase, walk_model.WalkType("reference", 0.0, walk.frames_per_step)))
    left, right, top, bottom = x + 24, x + width, y + 12, y + height
    low, high = -40.0, 100.0

    def to_y(value):
        return top + (high - value) / (high - low) * (bottom - top)

    def to_x(p):
        return left + p * (right - left)

    _text(context, x, y + 6, "near leg angles over one cycle (°)", 7, bold=True)
    _rect(context, left, top, right - left, bottom - top, stroke=Color.parse("#c3cad3"))
    for value in (-30, 0, 30, 60, 90):
        _line(context, [[left, to_y(value)], [right, to_y(value)]], Color.parse("#eceff3"), 0.4)
        _text(context, left - 3, to_y(value) + 2.2, f"{value}", 6, color=MUTED, align="right")
    for fraction in (0.0, 0.5, 1.0):
        _text(context, to_x(fraction), bottom + 8, f"{round(fraction * cycle)}", 6, color=MUTED, align="center")
    series = (("thigh", 0, Color.parse("#1f5fa8")), ("knee", 1, Color.parse("#c2571a")))
    for k, (label, column, color) in enumerate(series):
        if walk.amplitude > 0:
            _line(context, np.stack([to_x(phase), to_y(reference[:, column])], -1), color.with_alpha(0.45), 0.7,
                  dash=(2.0, 1.6))
        _line(context, np.stack([to_x(phase), to_y(angles[:, column])], -1), color, 1.1)
        table = walk_model.CONSTRAINTS
        _dots(context, np.stack([to_x(table[:, 0]), to_y(table[:, column + 1])], -1), color)
        _text(context, right - 4, top + 9 + 9 * k, label, 6.5, bold=True, color=_rgb(color), align="right")
    if walk.amplitude > 0:
        _text(context, right - 4, top + 27, "dashed: a = 0", 6, color=MUTED, align="right")
    _text(context, left, bottom + 16, "dots: the constraint table · x: frame in the cycle", 6, color=MUTED)


def walk_summary(walks) -> str:
    """A text table per walk type: speed, stride, the spacing of the hip over one step and
    of the swinging foot over its swing, and the joint angles' largest deviation from the
    a = 0 reference constraints over a cycle."""
    lines = [f"{'walk':<8} {'a':>5} {'frames/step':>12} {'stride':>7}  {'hip spacing':<12} "
             f"{'swing foot spacing':<19} {'deviation thigh / knee':>23}"]
    for walk in walks:
        n = walk.frames_per_step
        joints = walk_model.poses(np.arange(0, 2 * n + 1), walk)
        phase = np.arange(0, 2 * n + 1) / (2.0 * n)
        reference = walk_model.WalkType("reference", 0.0, n)
        deviation = np.degrees(angle_deviation(walk_model.leg_angles(phase, walk)[:, :2],
                                               walk_model.leg_angles(phase, reference)[:, :2]))
        hip, swing = timing(joints["hip"][:n + 1]), timing(joints["toe_near"][n:])   # near foot swings in step 2
        lines.append(f"{walk.name:<8} {walk.amplitude:>5g} {n:>12d} {walk_model.stride(walk):>7.3f}  "
                     f"{hip:<12} {swing:<19} {deviation[0]:>13.1f}° / {deviation[1]:.1f}°")
    return "\n".join(lines)
