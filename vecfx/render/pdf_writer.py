"""PDF frames written by vecfx itself, on the backend contract (base.py).

Cairo's PDF surface spends ~5 µs per Bézier segment and ~10 µs per fill; this writer
formats the operators of a whole frame's paths in one numpy pass (as the SVG writer
formats its path data) and pikepdf assembles the document. Storyboard sheets and
reports, which set text, stay on Cairo's PDF surface (cairo_backend.pdf_surface).

What a page holds, all in one content stream in frame pixel units (its first `cm` flips
y and scales pixels to points, `points_per_pixel`):

- paths as `m l c h` then `f` (nonzero, Cairo's default rule), `S`, or `B` for both;
  solid colors `rg`/`RG`, their alpha an ExtGState (/ca fill, /CA stroke); strokes
  with `w J j d`; coordinates to 0.01 px, other numbers to 6 decimals, none with an
  exponent (PDF has none);
- a group with a transform or a clip is `q ... Q`, its clip the path then `W* n`
  (even-odd); a group at opacity below 1 is a transparency group, an isolated Form
  XObject with /Group painted by `Do` at its opacity; a faded group of one path painted
  once takes the opacity into its color's alpha instead (as the Cairo renderer does);
- gradients are shading patterns (axial or radial, padded at both ends); stops of
  varying alpha add a luminosity soft mask painted from the same gradient's alpha;
- dots are round-capped zero-length strokes, one per color and pen-width class
  (cairo_backend's classes, which Cairo's PDF surface draws sheets' dots with).

The same frame gives the same bytes in any process: fixed dates (SOURCE_DATE_EPOCH),
resources named in drawing order, objects numbered by pikepdf's traversal, an /ID
computed from the content.
"""

from __future__ import annotations

import datetime
import io
import math
import zlib
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pikepdf
from pikepdf import Array, Dictionary, Name

from ..display import CLOSE, CUBIC, LINE, MOVE, Color, Dots, Frame, Group, LinearGradient, Path, Stroke, segment_starts
from .base import Renderer, distinct_colors, shown_background, started, view_matrix
from .cairo_backend import pdf_pen_classes, pdf_pen_width, points_per_pixel, printable, single_paint, source_date_epoch
from .number_text import SPACE, Block, grid_units, literal, numbers, picked, rows_bytes, table

# zlib level for content streams. A storm-3d frame's 10 MB of operators (measured on
# the bench machine): level 1 in 0.28 s to 3.7 MB, level 2 0.34 s / 3.5 MB, level 3
# 0.75 s / 3.4 MB, level 6 2.1 s / 3.1 MB; compressing at 6 would cost more than the
# frame's raster for a file 15% smaller.
PDF_COMPRESSION = 1

# --- operators: a whole frame's coordinates in one numpy pass ------------------------------

# Numbers are the SVG writer's (compact, on a grid of 0.01 px; a space before every one
# but a row's first: PDF reads `1-2` as one token), within ±9,999,999 px: beyond that,
# where Cairo's own fixed-point raster gives up too, a coordinate is clamped (NaN is 0).
_DECIMALS = 2
_LARGEST = 9_999_999.0


def _coordinates(values: np.ndarray, prefix, keep: np.ndarray | None = None) -> Block:
    units = grid_units(np.clip(np.nan_to_num(values), -_LARGEST, _LARGEST), _DECIMALS)
    return numbers(units, _DECIMALS, prefix, keep, tight=False)


# What follows a path vertex, by kind: MOVE, LINE, a cubic segment's first or second
# control point, CLOSE (written without its vertex), a cubic segment's end.
_SUFFIXES = table([" m\n", " l\n", " ", "h\n", " c\n"])
_CONTROL, _CLOSE_KIND, _CUBIC_END = 2, 3, 4
_DOT_MOVE, _DOT_LINE, _DOT_STROKE = literal(" m "), literal(" l\n"), table(["S\n"])


def _text(count: int, blocks: list[Block]) -> tuple[bytes, np.ndarray]:
    """The characters of `count` rows of blocks, and where each row ends."""
    text, lengths = rows_bytes(count, blocks)
    return text, np.cumsum(lengths)


def _vertex_kinds(codes: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Each vertex's suffix kind (see _SUFFIXES); a path's first vertex is always a MOVE
    (Cairo starts a path at a leading LINE's point as at a MOVE's)."""
    kinds = codes.astype(np.intp)
    kinds[codes == CUBIC] = _CONTROL
    kinds[np.flatnonzero(segment_starts(codes)) + 2] = _CUBIC_END
    kinds[codes == CLOSE] = _CLOSE_KIND
    kinds[starts[codes[starts] == LINE]] = MOVE
    return kinds


def _path_texts(paths: list[tuple[np.ndarray, np.ndarray]]) -> list[memoryview]:
    """The path-construction operators of many paths, formatted in one pass."""
    if not paths:
        return []
    lengths = np.array([len(codes) for _, codes in paths])
    vertices = np.concatenate([vertices for vertices, _ in paths])
    codes = np.concatenate([codes for _, codes in paths])
    kinds = _vertex_kinds(codes, np.cumsum(lengths) - lengths)
    has_point = kinds != _CLOSE_KIND
    text, row_ends = _text(len(codes), [_coordinates(vertices[:, 0], 0, has_point),
                                        _coordinates(vertices[:, 1], SPACE * has_point, has_point),
                                        picked(_SUFFIXES, kinds)])
    return _slices(text, row_ends, lengths)


class _DotBatch(NamedTuple):
    """Dots in drawing order: centres, pen-width classes and stroke colours (indexes
    into the writer's table of color operators), each in runs."""

    centers: np.ndarray
    classes: np.ndarray
    colors: np.ndarray


def _dot_texts(batches: list[_DotBatch], color_operators: list[str]) -> list[memoryview]:
    """Many batches of dots formatted in one pass: per dot 'x y m x y l'; a run of one
    color begun with its color operators, a run of one pen width (within a color's) with
    its `w`, and stroked with `S`."""
    if not batches:
        return []
    lengths = np.array([len(batch.classes) for batch in batches])
    classes = np.concatenate([batch.classes for batch in batches])
    colors = np.concatenate([batch.colors for batch in batches])
    new_color = np.ones(len(classes), dtype=np.bool_)
    new_color[1:] = colors[1:] != colors[:-1]
    new_color[np.cumsum(lengths[:-1])] = True        # every batch begins with its color
    new_pen = new_color.copy()
    new_pen[1:] |= classes[1:] != classes[:-1]
    stroked = np.empty_like(new_pen)
    stroked[:-1], stroked[-1] = new_pen[1:], True
    pens, pen = np.unique(classes, return_inverse=True)
    pen_rows = table([f"{real(pdf_pen_width(int(k)))} w\n" for k in pens])
    used, color = np.unique(colors, return_inverse=True)
    color_rows = table([color_operators[k] for k in used.tolist()])
    centers = np.concatenate([batch.centers for batch in batches])
    x, y = _coordinates(centers[:, 0], 0), _coordinates(centers[:, 1], SPACE)
    text, row_ends = _text(len(classes), [picked(color_rows, color, new_color), picked(pen_rows, pen, new_pen),
                                          x, y, _DOT_MOVE, x, y, _DOT_LINE,
                                          picked(_DOT_STROKE, np.zeros(len(classes), dtype=np.intp), stroked)])
    return _slices(text, row_ends, lengths)


def _slices(text: bytes, row_ends: np.ndarray, lengths: np.ndarray) -> list[memoryview]:
    view = memoryview(text)
    ends = row_ends[np.cumsum(lengths) - 1].tolist()
    return [view[begin:end] for begin, end in zip([0] + ends[:-1], ends)]


def real(value: float) -> str:
    """A number as PDF writes reals: fixed-point, 6 decimals at most, no '-0'."""
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _reals(values) -> str:
    return " ".join(real(value) for value in values)


_CHANNELS = [real(k / 255.0) for k in range(256)]    # an 8-bit color channel's text


# --- affine maps, as (a, b, c, d, e, f): x' = a x + c y + e, y' = b x + d y + f ---------

IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


def compose(outer, inner):
    """The map that applies `inner`, then `outer` (what `cm inner` does to a CTM `outer`)."""
    a, b, c, d, e, f = outer
    p, q, r, s, t, u = inner
    return (a * p + c * q, b * p + d * q, a * r + c * s, b * r + d * s, a * t + c * u + e, b * t + d * u + f)


def bounds_in(matrix, width: float, height: float) -> list[float]:
    """The box [x0 y0 x1 y1] in the space `matrix` maps from that covers the rectangle
    (0, 0)-(width, height) it maps to; an empty box where nothing maps onto it."""
    a, b, c, d, e, f = matrix
    determinant = a * d - b * c
    if determinant == 0.0 or not math.isfinite(determinant):
        return [0.0, 0.0, 0.0, 0.0]
    xs, ys = [], []
    for x, y in ((0.0, 0.0), (width, 0.0), (0.0, height), (width, height)):
        x, y = x - e, y - f
        xs.append((d * x - c * y) / determinant)
        ys.append((a * y - b * x) / determinant)
    return [min(xs), min(ys), max(xs), max(ys)]


# --- the document being written -----------------------------------------------------------

class _Slot(NamedTuple):
    """Where formatted operators go in a stream: a path's (`paths[index]`) or a batch of
    dots' (`dots[index]`)."""

    dots: bool
    item: int


@dataclass
class _Stream:
    """One content stream (the page's or a transparency group's): its parts, and the
    graphics state its last operators set, as a stack that `q` and `Q` push and pop
    (an operator that would set what is set already is left out)."""

    parts: list = field(default_factory=list)
    known: list = field(default_factory=lambda: [{}])

    def write(self, text: str) -> None:
        self.parts.append(text.encode("ascii"))

    def set(self, key: str, operator: str) -> None:
        if self.known[-1].get(key) != operator:
            self.known[-1][key] = operator
            self.parts.append(operator.encode("ascii"))

    def forget(self, key: str) -> None:
        """What `key` is set to is no longer known (operators set it)."""
        self.known[-1].pop(key, None)

    def save(self) -> None:
        self.parts.append(b"q\n")
        self.known.append(dict(self.known[-1]))

    def restore(self) -> None:
        self.parts.append(b"Q\n")
        self.known.pop()


class _State(NamedTuple):
    """What a group hands its children: the stream they are written to, the map from
    their user space to that stream's own space (a pattern's /Matrix), and to the page's
    default space (a transparency group's bounding box); for the group's own
    `end_group`, the stream where its `begin_group` wrote a `q`, if it did."""

    stream: _Stream
    local: tuple
    page: tuple
    opened: _Stream | None = None


@dataclass(frozen=True)
class _Form:
    stream: _Stream
    bounds: list


@dataclass(frozen=True)
class _SoftMask:
    """A luminosity mask: a gradient's alpha painted over `bounds`."""

    paint: object
    bounds: tuple


class _Paint(NamedTuple):
    """How a stream selects a paint: the operator, the alpha it adds (a solid color's,
    a gradient's where its stops share one) and the soft mask of any other gradient."""

    operator: str
    alpha: float
    mask: _SoftMask | None = None


_CAPS = {"butt": 0, "round": 1, "square": 2}
_JOINS = {"miter": 0, "round": 1, "bevel": 2}


def _stops(paint) -> list[tuple[float, Color]]:
    """A gradient's stops in offset order (Cairo sorts them stably), clamped to [0, 1]."""
    return sorted(((min(1.0, max(0.0, offset)), color) for offset, color in paint.stops), key=lambda stop: stop[0])


def _constant_alpha(paint) -> float | None:
    """A gradient's alpha where all its stops share one, else None (a soft mask)."""
    alphas = {color.a for _, color in paint.stops}
    return alphas.pop() if len(alphas) == 1 else None


def _gradient_function(paint, alpha: bool) -> str:
    """A PDF function of the gradient's offset to its colors (or to its alpha), padded
    beyond its first and last stop: one linear interpolation per stop interval, stitched."""
    def channels(color: Color) -> str:
        return _reals(color.rgba[3:] if alpha else color.rgba[:3])

    stops = _stops(paint)
    points = [(0.0, stops[0][1]), *stops, (1.0, stops[-1][1])]
    pieces = [(low, start, end) for (low, start), (high, end) in zip(points, points[1:]) if high > low]
    functions = [f"<< /FunctionType 2 /Domain [0 1] /N 1 /C0 [{channels(start)}] /C1 [{channels(end)}] >>"
                 for _, start, end in pieces]
    if len(functions) == 1:
        return functions[0]
    return (f"<< /FunctionType 3 /Domain [0 1] /Functions [{' '.join(functions)}] "
            f"/Bounds [{_reals(low for low, _, _ in pieces[1:])}] /Encode [{' '.join(['0 1'] * len(functions))}] >>")


def _average_color(paint) -> Color:
    """What Cairo paints for a padded linear gradient whose start is its end: the mean of
    its first and last stops (cairo-pattern.c, _gradient_color_average), inner stops left out."""
    stops = _stops(paint)
    return Color(*((np.asarray(stops[0][1].rgba) + np.asarray(stops[-1][1].rgba)) / 2.0))


def _degenerate(paint) -> bool:
    return isinstance(paint, LinearGradient) and tuple(paint.start) == tuple(paint.end)


def _shading(paint, alpha: bool) -> str:
    """The gradient's colors (DeviceRGB) or, for its soft mask, its alpha (DeviceGray)."""
    if isinstance(paint, LinearGradient):
        kind, coordinates = 2, [*paint.start, *paint.end]
    else:
        kind, coordinates = 3, [*paint.center, 0.0, *paint.center, paint.radius]
    return (f"<< /ShadingType {kind} /ColorSpace /{'DeviceGray' if alpha else 'DeviceRGB'} "
            f"/Coords [{_reals(coordinates)}] /Function {_gradient_function(paint, alpha)} /Extend [true true] >>")


class PdfWriter(Renderer):
    """Writes a frame's content streams and resources, then the document (`document`).

    Path operators are left as slots while the tree is walked and formatted for the
    whole frame at the end, one numpy pass for paths and one for dots."""

    skips_invisible_groups = True

    def __init__(self, frame: Frame, scale: float = 1.0):
        self.frame, self.scale = frame, scale
        self.paths: list[tuple[np.ndarray, np.ndarray]] = []
        self.dots: list[_DotBatch] = []
        self.alphas: dict[tuple, str] = {}          # (ca, CA, soft mask) -> ExtGState name
        self.patterns: dict[tuple, str] = {}        # (paint, matrix) -> pattern name
        self.pattern_names: dict[tuple, str] = {}   # (id(paint), matrix) -> pattern name
        self.forms: dict[str, _Form] = {}
        self.dot_colors: dict[str, int] = {}       # a dot color's operators -> its index
        self.page = _Stream()

    # -- resources, named in the order they are first used

    def _alpha(self, fill: float, stroke: float | None = None, mask: _SoftMask | None = None) -> str:
        """The ExtGState of a fill and a stroke alpha (by default the same: what paints
        only one of them sets both, so that states are shared) and a soft mask."""
        key = (real(fill), real(fill if stroke is None else stroke), mask)
        if key not in self.alphas:
            self.alphas[key] = f"a{len(self.alphas)}"
        return self.alphas[key]

    def _pattern(self, paint, state: _State) -> str:
        """A pattern per gradient and placement; the names of gradient objects already
        seen are kept by identity (the frame keeps them alive), as hashing a gradient's
        stops costs more than writing the path it paints."""
        seen = (id(paint), state.local)
        if seen not in self.pattern_names:
            key = (paint, tuple(real(v) for v in state.local))
            if key not in self.patterns:
                self.patterns[key] = f"p{len(self.patterns)}"
            self.pattern_names[seen] = self.patterns[key]
        return self.pattern_names[seen]

    # -- paint

    def _color(self, paint, stroking: bool, state: _State) -> _Paint:
        if _degenerate(paint):
            paint = _average_color(paint)
        if isinstance(paint, Color):
            return _Paint(f"{_reals(paint.rgba[:3])} {'RG' if stroking else 'rg'}\n", paint.a)
        name = self._pattern(paint, state)
        operator = f"/Pattern {'CS' if stroking else 'cs'} /{name} {'SCN' if stroking else 'scn'}\n"
        alpha = _constant_alpha(paint)
        if alpha is not None:
            return _Paint(operator, alpha)
        return _Paint(operator, 1.0, _SoftMask(paint, tuple(real(v) for v in self._page_bounds(state))))

    def _page_bounds(self, state: _State) -> list[float]:
        """The page's rectangle in the current user space (a group's or mask's extent)."""
        return bounds_in(state.page, self.frame.width * self.scale, self.frame.height * self.scale)

    def _stroke_style(self, stream: _Stream, stroke: Stroke) -> None:
        stream.set("w", f"{real(stroke.width)} w\n")
        stream.set("J", f"{_CAPS[stroke.cap]} J\n")
        stream.set("j", f"{_JOINS[stroke.join]} j\n")
        stream.set("d", f"[{_reals(stroke.dash or ())}] 0 d\n")

    def _paint(self, path: Path, state: _State, alpha: float) -> None:
        """Fill and/or stroke one path with its colors' alpha times `alpha`. A stroke of
        width 0 paints nothing (as on Cairo's image surface; PDF would draw a hairline)."""
        stroke = path.stroke if path.stroke is not None and path.stroke.width > 0 else None
        if len(path.codes) == 0 or (path.fill is None and stroke is None):
            return
        fill = None if path.fill is None else self._color(path.fill, False, state)
        line = None if stroke is None else self._color(stroke.paint, True, state)
        if fill is not None and line is not None and (fill.mask or line.mask):   # a soft mask per painting
            self._paint(Path(path.name, path.vertices, path.codes, fill=path.fill), state, alpha)
            self._paint(Path(path.name, path.vertices, path.codes, stroke=stroke), state, alpha)
            return
        stream = state.stream
        mask = next(paint.mask for paint in (fill, line) if paint is not None)
        if mask is not None:
            stream.save()
        if fill is not None:
            stream.set("rg", fill.operator)
        if line is not None and stroke is not None:
            stream.set("RG", line.operator)
            self._stroke_style(stream, stroke)
        fill_alpha = alpha * next(paint.alpha for paint in (fill, line) if paint is not None)
        stroke_alpha = alpha * next(paint.alpha for paint in (line, fill) if paint is not None)
        stream.set("gs", f"/{self._alpha(fill_alpha, stroke_alpha, mask)} gs\n")
        self._path(stream, path.vertices, path.codes)
        stream.parts.append(b"B\n" if fill and line else b"f\n" if fill else b"S\n")
        if mask is not None:
            stream.restore()

    def _path(self, stream: _Stream, vertices: np.ndarray, codes: np.ndarray) -> None:
        vertices, codes = started(vertices, codes)
        stream.parts.append(_Slot(False, len(self.paths)))
        self.paths.append((vertices, codes))

    # -- the contract

    def draw_path(self, path: Path, state: _State) -> None:
        self._paint(path, state, 1.0)

    def draw_faded_path(self, group: Group, path: Path, state: _State) -> None:
        """A faded cel of one path painted once: its color's alpha instead of a group."""
        if not single_paint(path):
            super().draw_faded_path(group, path, state)
            return
        inner = self._enter(group, state)
        self._clip(group, inner)
        self._paint(path, inner, group.opacity)
        self._leave(inner)

    def draw_dots(self, dots: Dots, state: _State) -> None:
        """A node of dots of many colors in one batch, drawn as the default draws them (one
        color after another in order of first appearance, 8-bit quantised) without a
        call per color: sorted by color, then pen-width class."""
        if not isinstance(dots.fill, np.ndarray) or len(dots.centers) == 0:
            super().draw_dots(dots, state)
            return
        keys, first, inverse = distinct_colors(dots.fill)
        appearance = np.argsort(first, kind="stable")
        rank = np.empty(len(first), dtype=np.int64)
        rank[appearance] = np.arange(len(first))
        classes = pdf_pen_classes(2.0 * np.asarray(dots.radii))
        order = np.lexsort((classes, rank[inverse]))
        channels = (keys[appearance, None] >> np.array([24, 16, 8, 0])) & 0xFF
        colors = np.empty(len(keys), dtype=np.int64)
        colors[appearance] = [self._dot_color(f"{_CHANNELS[r]} {_CHANNELS[g]} {_CHANNELS[b]} RG\n", a / 255.0)
                              for r, g, b, a in channels.tolist()]
        self._dot_batch(state, dots.centers[order], classes[order], colors[inverse[order]])

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, state: _State) -> None:
        """Round-capped zero-length strokes, one per pen-width class."""
        classes = pdf_pen_classes(2.0 * radii)
        order = np.argsort(classes, kind="stable")
        paint = self._color(paint, True, state)
        if paint.mask is not None:
            state.stream.save()
        color = self._dot_color(paint.operator, paint.alpha, paint.mask)
        self._dot_batch(state, centers[order], classes[order], np.full(len(order), color))
        if paint.mask is not None:
            state.stream.restore()

    def _dot_color(self, operator: str, alpha: float, mask: _SoftMask | None = None) -> int:
        """The index of a dot color's operators (its color, then its alpha) in the table."""
        operators = f"{operator}/{self._alpha(alpha, alpha, mask)} gs\n"
        if operators not in self.dot_colors:
            self.dot_colors[operators] = len(self.dot_colors)
        return self.dot_colors[operators]

    def _dot_batch(self, state: _State, centers: np.ndarray, classes: np.ndarray, colors: np.ndarray) -> None:
        """Dots sorted into runs of color and class; a zero pen would be a hairline dot
        in PDF, so those are left out. The batch's text sets colors and pen widths."""
        drawn = classes > 0
        if not drawn.any():
            return
        stream = state.stream
        stream.set("J", "1 J\n")
        stream.set("d", "[] 0 d\n")
        stream.parts.append(_Slot(True, len(self.dots)))
        for key in ("RG", "gs", "w"):
            stream.forget(key)
        self.dots.append(_DotBatch(centers[drawn], classes[drawn], colors[drawn]))

    def _enter(self, group: Group, state: _State) -> _State:
        """`q` and the group's transform, where it has a transform or a clip."""
        if group.transform is None and group.clip is None:
            return state._replace(opened=None)
        state.stream.save()
        if group.transform is None:
            return state._replace(opened=state.stream)
        state.stream.write(f"{_reals(group.transform)} cm\n")
        return _State(state.stream, compose(state.local, group.transform), compose(state.page, group.transform),
                      state.stream)

    @staticmethod
    def _leave(state: _State) -> None:
        if state.opened is not None:
            state.opened.restore()

    def _clip(self, group: Group, state: _State) -> None:
        """The group's clip (even-odd), in its own coordinates; an empty clip hides all."""
        if group.clip is None:
            return
        if len(group.clip.codes):
            self._path(state.stream, group.clip.vertices, group.clip.codes)
        else:
            state.stream.write("0 0 0 0 re\n")
        state.stream.parts.append(b"W* n\n")

    def begin_group(self, group: Group, state: _State) -> _State:
        """A translucent group's content goes to a Form XObject of its own, painted where
        the group is at its opacity; its clip is set inside, after the transform (so the
        composited group is cut once, as Cairo cuts it)."""
        state = self._enter(group, state)
        if group.opacity < 1.0:
            name = f"x{len(self.forms)}"
            self.forms[name] = form = _Form(_Stream(), self._page_bounds(state))
            state.stream.set("gs", f"/{self._alpha(group.opacity, group.opacity)} gs\n")
            state.stream.write(f"/{name} Do\n")
            state = _State(form.stream, IDENTITY, state.page, state.opened)
        self._clip(group, state)
        return state

    def end_group(self, group: Group, state: _State) -> None:
        """The `Q` of the `q` `begin_group` wrote, in the stream it wrote it to (a
        transparency group's own stream ends by itself)."""
        self._leave(state)

    # -- the page

    def draw_frame(self) -> None:
        """The flip to PDF's y-up points, the background over the page, the root."""
        frame, stream = self.frame, self.page
        height = frame.height * self.scale
        base = (self.scale, 0.0, 0.0, -self.scale, 0.0, height)
        stream.write(f"{_reals(base)} cm\n")
        state = _State(stream, base, base)
        background = shown_background(frame)
        if background is not None:
            stream.set("rg", f"{_reals(background.rgba[:3])} rg\n")
            stream.set("gs", f"/{self._alpha(background.a)} gs\n")
            stream.write(f"0 0 {real(frame.width)} {real(frame.height)} re f\n")
        if frame.view is not None:
            view = view_matrix(frame)
            stream.write(f"{_reals(view)} cm\n")
            state = _State(stream, compose(base, view), compose(base, view))
        self.draw(frame.root, state)

    # -- the document

    def _content(self, stream: _Stream, texts: dict[bool, list]) -> bytes:
        return b"".join(part if isinstance(part, bytes) else texts[part.dots][part.item] for part in stream.parts)

    def document(self, title: str, compression: int = PDF_COMPRESSION) -> bytes:
        """The frame as a one-page PDF: its content streams, then the resources they name."""
        self.draw_frame()
        texts = {False: _path_texts(self.paths), True: _dot_texts(self.dots, list(self.dot_colors))}
        document = _Document(compression)
        resources = document.pdf.make_indirect(Dictionary())
        if self.alphas:
            resources.ExtGState = document.alphas(self.alphas)
        if self.patterns:
            resources.Pattern = document.patterns(self.patterns)
        if self.forms:
            resources.XObject = Dictionary({"/" + name: document.form(self._content(form.stream, texts), form.bounds,
                                                                      resources)
                                            for name, form in self.forms.items()})
        document.page(self.frame.width * self.scale, self.frame.height * self.scale,
                      self._content(self.page, texts), resources)
        return document.save(title)


def _parsed(text: str) -> pikepdf.Object:
    """A PDF object from its syntax: pikepdf parses it in one call, several times faster
    than building it an object at a time from Python."""
    return pikepdf.Object.parse(text.encode("ascii"))


def _group(color_space: Name) -> Dictionary:
    """An isolated transparency group's attributes (a Cairo pushed group's look)."""
    return Dictionary(Type=Name.Group, S=Name.Transparency, I=True, CS=color_space)


class _Document:
    """The pikepdf document a writer's streams and resources go into, then its bytes."""

    def __init__(self, compression: int):
        self.pdf, self.compression = pikepdf.new(), compression
        self.shadings: dict[tuple, pikepdf.Object] = {}

    def stream(self, data: bytes, **entries) -> pikepdf.Stream:
        """A stream compressed here, at the writer's level (pikepdf is told to keep it)."""
        result = pikepdf.Stream(self.pdf, b"")
        result.write(zlib.compress(data, self.compression), filter=Name.FlateDecode)
        for key, value in entries.items():
            result[Name("/" + key)] = value
        return result

    def form(self, content: bytes, bounds, resources, color_space: Name = Name.DeviceRGB) -> pikepdf.Stream:
        return self.stream(content, Type=Name.XObject, Subtype=Name.Form, BBox=Array([float(v) for v in bounds]),
                           Group=_group(color_space), Resources=resources)

    def shading(self, paint, alpha: bool) -> pikepdf.Object:
        """One shading per gradient object and kind, however many patterns and masks use
        it (by identity: the frame keeps its gradients alive, and patterns are already
        one per gradient value)."""
        key = (id(paint), alpha)
        if key not in self.shadings:
            self.shadings[key] = self.pdf.make_indirect(_parsed(_shading(paint, alpha)))
        return self.shadings[key]

    def alphas(self, alphas: dict[tuple, str]) -> pikepdf.Object:
        """The ExtGState resources: alphas, and soft masks for gradients' alpha."""
        states = _parsed("<< " + " ".join(f"/{name} << /ca {fill} /CA {stroke} >>"
                                          for (fill, stroke, _), name in alphas.items()) + " >>")
        for (_, _, mask), name in alphas.items():
            if mask is not None:
                shading = Dictionary(Shading=Dictionary(s=self.shading(mask.paint, True)))
                states[Name("/" + name)].SMask = Dictionary(
                    Type=Name.Mask, S=Name.Luminosity, G=self.form(b"/s sh\n", mask.bounds, shading, Name.DeviceGray))
        return states

    def patterns(self, patterns: dict[tuple, str]) -> pikepdf.Object:
        """The Pattern resources: a gradient's shading, placed by the pattern's matrix."""
        named = _parsed("<< " + " ".join(f"/{name} << /PatternType 2 /Matrix [{' '.join(matrix)}] >>"
                                         for (_, matrix), name in patterns.items()) + " >>")
        for (paint, _), name in patterns.items():
            named[Name("/" + name)].Shading = self.shading(paint, False)
        return named

    def page(self, width: float, height: float, content: bytes, resources) -> None:
        self.pdf.pages.append(pikepdf.Page(Dictionary(
            Type=Name.Page, MediaBox=Array([0, 0, width, height]), Resources=resources, Contents=self.stream(content),
            Group=_group(Name.DeviceRGB))))

    def save(self, title: str) -> bytes:
        """The file, with its title and fixed dates, and an /ID computed from its content."""
        date = datetime.datetime.fromtimestamp(source_date_epoch(), datetime.UTC).strftime("D:%Y%m%d%H%M%SZ")
        self.pdf.docinfo = self.pdf.make_indirect(Dictionary(Title=printable(title), Creator="vecfx",
                                                             Producer="vecfx", CreationDate=date, ModDate=date))
        buffer = io.BytesIO()
        self.pdf.save(buffer, min_version="1.4", deterministic_id=True, compress_streams=False,
                      stream_decode_level=pikepdf.StreamDecodeLevel.none,
                      object_stream_mode=pikepdf.ObjectStreamMode.disable)
        return buffer.getvalue()


def pdf_bytes(frame: Frame, title: str | None = None, dpi: float | None = None) -> bytes:
    """One PDF page: 1 pt per frame pixel, or the frame's size at `dpi` pixels per inch."""
    return PdfWriter(frame, points_per_pixel(dpi)).document(title or f"vecfx frame {frame.index}")
