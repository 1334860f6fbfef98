"""One Cairo renderer for every Cairo surface: image (PNG) and PDF differ only in the
surface and in how dots are drawn (`PdfRenderer`). Both follow the backend contract
(base.py) and use its two batch methods. PDF frames have a writer of their own
(pdf_writer.py); Cairo's PDF surface draws what sets text: storyboard sheets, reports.

Paths go to Cairo in one call each: the display list's vertices and codes are packed
into a `cairo_path_data_t` buffer with numpy and handed over by `cairo_append_path`,
instead of one cairocffi call (0.5–0.9 µs) per segment. Dots become one path of
four-Bézier circles per color. (A coarser flattening tolerance for sub-1.5 px dots was
measured and dropped: ~5% faster rasterising, but it doubled the share of pixels off
by >16/255 against resvg, past the agreement gate.)
"""

from __future__ import annotations

import datetime
import os
import re

import cairocffi
import numpy as np

from ..display import (
    CLOSE,
    CUBIC,
    LINE,
    MOVE,
    Color,
    Frame,
    Group,
    LinearGradient,
    Path,
    RadialGradient,
    Stroke,
    segment_starts,
)
from ..geometry.shapes import UNIT_CIRCLE
from .base import Renderer, shown_background, view_matrix
from .png_encode import encode_argb32

_FFI = cairocffi.ffi

# Cairo's line caps and joins by their display-list names.
LINE_CAPS = {"butt": cairocffi.LINE_CAP_BUTT, "round": cairocffi.LINE_CAP_ROUND,
             "square": cairocffi.LINE_CAP_SQUARE}
LINE_JOINS = {"miter": cairocffi.LINE_JOIN_MITER, "round": cairocffi.LINE_JOIN_ROUND,
              "bevel": cairocffi.LINE_JOIN_BEVEL}
# Pixels per inch a PDF page may be given (`pdf_bytes(frame, dpi)`): an 8192 px frame
# at 1 dpi is already a 208 m page, a 16 px frame at 10000 dpi 0.04 mm.
DPI_RANGE = (1.0, 10000.0)

# Path-data entries per header, by code: MOVE and LINE 2, CUBIC 4, CLOSE 1.
_HEADER_LENGTH = np.array([2, 2, 4, 1], dtype=np.int32)


def _path_layout(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(template, point rows, point vertex indices) for a codes array: the template is the
    path data with every header filled in and the points zero.
    """
    has_header = (codes != CUBIC) | segment_starts(codes)
    has_point = codes != CLOSE
    entries = has_header.view(np.uint8) + has_point.view(np.uint8)
    start = np.cumsum(entries, dtype=np.int64) - entries
    template = np.zeros((int(start[-1] + entries[-1]), 2), dtype=np.float64)
    headers = template.view(np.int32).reshape(-1, 4)
    header_rows = start[has_header]
    header_codes = codes[has_header]
    headers[header_rows, 0] = header_codes
    headers[header_rows, 1] = _HEADER_LENGTH[header_codes]
    return template, (start + has_header)[has_point], np.flatnonzero(has_point)


# Layouts of recently seen code arrays: effects redraw paths of the same structure every
# frame, so the ~15 numpy calls of a layout (~40 µs, most of a small path's cost) are paid
# once. Bounded in entries and in code length (at most ~20 MB).
_LAYOUTS: dict[bytes, tuple] = {}
_LAYOUT_ENTRIES = 256
_LAYOUT_MAX_CODES = 2048


def path_data(vertices: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """Pack vertices/codes into Cairo's path-data layout: (M, 2) float64, headers in place.

    Each MOVE/LINE takes a header and a point, each cubic segment a header and three
    points, each CLOSE a header alone.
    """
    codes = np.asarray(codes, dtype=np.uint8)
    if len(codes) == 0:
        return np.zeros((0, 2), dtype=np.float64)
    if len(codes) > _LAYOUT_MAX_CODES:
        template, rows, points = _path_layout(codes)
    else:
        key = codes.tobytes()
        layout = _LAYOUTS.get(key)
        if layout is None:
            if len(_LAYOUTS) >= _LAYOUT_ENTRIES:
                _LAYOUTS.pop(next(iter(_LAYOUTS)))
            layout = _LAYOUTS[key] = _path_layout(codes)
        template, rows, points = layout
    data = template.copy()
    data[rows] = vertices[points]
    return data


def circles_path_data(centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Path data for many circles, each a move and four Bézier quarter arcs, closed."""
    count = len(centers)
    data = np.empty((count, 19, 2), dtype=np.float64)
    data.view(np.int32).reshape(count, 19, 4)[:, _CIRCLE_HEADER_ROWS] = _CIRCLE_HEADERS
    data[:, _CIRCLE_POINT_ROWS] = centers[:, None, :] + radii[:, None, None] * _CIRCLE_POINTS
    return data.reshape(-1, 2)


# One circle's path data: MOVE to (r, 0), four CUBIC quarter arcs, CLOSE.
_CIRCLE_HEADER_ROWS = np.array([0, 2, 6, 10, 14, 18])
_CIRCLE_HEADERS = np.array([[MOVE, 2, 0, 0]] + [[CUBIC, 4, 0, 0]] * 4 + [[CLOSE, 1, 0, 0]], dtype=np.int32)
_CIRCLE_POINT_ROWS = np.array([1, 3, 4, 5, 7, 8, 9, 11, 12, 13, 15, 16, 17])
_CIRCLE_POINTS = UNIT_CIRCLE


def pattern(paint) -> cairocffi.Pattern:
    """A Cairo pattern for a gradient paint."""
    if isinstance(paint, LinearGradient):
        source = cairocffi.LinearGradient(*paint.start, *paint.end)
    elif isinstance(paint, RadialGradient):
        source = cairocffi.RadialGradient(*paint.center, 0.0, *paint.center, paint.radius)
    else:
        raise TypeError(f"not a paint: {paint!r}")
    for offset, color in paint.stops:
        source.add_color_stop_rgba(offset, *color.rgba)
    return source


# On PDF surfaces a dot is a zero-length segment stroked with round caps (PDF 1.7
# §8.5.3.2: a degenerate subpath is painted as a dot when caps are round): 2 points per
# dot instead of 13, so Cairo's PDF writer, which spends ~25 µs per four-Bézier circle,
# is ~4x faster and the file ~5x smaller. One stroke per color and pen-width class;
# each stroke costs Cairo ~10 µs, so the classes are as coarse as stays invisible: pen
# widths to 1/64 px up to 1.5625 px, above that to 1% (a dot's radius within 1/128 px or
# 0.5% of itself). (Keeping circles for pen widths shared by few dots was measured: slower.)
PDF_DOT_WIDTH_STEP = 1.0 / 64.0
PDF_DOT_WIDTH_RATIO = 1.01
_RELATIVE_FROM = PDF_DOT_WIDTH_STEP / (PDF_DOT_WIDTH_RATIO - 1.0)   # where 1% is coarser than 1/64 px
_FIRST_RELATIVE = round(_RELATIVE_FROM / PDF_DOT_WIDTH_STEP)


def pdf_pen_classes(widths: np.ndarray) -> np.ndarray:
    """Integer pen-width classes: multiples of PDF_DOT_WIDTH_STEP below _RELATIVE_FROM,
    steps of PDF_DOT_WIDTH_RATIO above it (class numbers continue without a gap)."""
    linear = np.round(widths / PDF_DOT_WIDTH_STEP)
    with np.errstate(divide="ignore"):
        relative = _FIRST_RELATIVE + np.round(np.log(np.maximum(widths, 1e-300) / _RELATIVE_FROM)
                                              / np.log(PDF_DOT_WIDTH_RATIO))
    return np.where(widths < _RELATIVE_FROM, linear, np.maximum(relative, _FIRST_RELATIVE)).astype(np.int64)


def pdf_pen_width(pen_class: int) -> float:
    if pen_class < _FIRST_RELATIVE:
        return pen_class * PDF_DOT_WIDTH_STEP
    return _RELATIVE_FROM * PDF_DOT_WIDTH_RATIO ** (pen_class - _FIRST_RELATIVE)


def _dot_segments(centers: np.ndarray) -> np.ndarray:
    """Path data of a MOVE and a LINE to the same point, per centre."""
    count = len(centers)
    data = np.empty((count, 4, 2), dtype=np.float64)
    headers = data.view(np.int32).reshape(count, 4, 4)
    headers[:, 0] = (MOVE, 2, 0, 0)
    headers[:, 2] = (LINE, 2, 0, 0)
    data[:, 1] = centers
    data[:, 3] = centers
    return data.reshape(-1, 2)


def single_paint(path: Path) -> bool:
    """Whether `path` is painted once with a solid color (a fill or a stroke, not both):
    Cairo covers it in one operation, overlapping parts included, so drawing it at alpha
    x matches drawing it into a group composited at opacity x (to 8-bit rounding: pixels
    within 2/255)."""
    if (path.fill is None) == (path.stroke is None):
        return False
    return isinstance(path.stroke.paint if path.stroke is not None else path.fill, Color)


class CairoRenderer(Renderer):
    """Draws on a Cairo context, in its current user space (frame pixel units).

    Cairo is called through the raw cffi library (`library.cairo_*`, by default
    cairocffi's), not cairocffi's wrapper methods, which add a Python layer and a status
    query to every call; Cairo's error status is sticky, so one check per drawn node tree
    (`draw_frame`, `draw_node`) reports any failure. Cairo keeps the transform, the
    clip and the pushed group; a group's state says whether a clip encloses it.
    """

    skips_invisible_groups = True

    def __init__(self, context: cairocffi.Context, library=cairocffi.cairo):
        self.context, self.pointer, self.library = context, context._pointer, library

    def _append(self, data: np.ndarray) -> None:
        buffer = _FFI.cast("cairo_path_data_t *", _FFI.from_buffer(data))
        path = _FFI.new("cairo_path_t *", {"status": 0, "data": buffer, "num_data": len(data)})
        self.library.cairo_append_path(self.pointer, path)

    def _set_source(self, paint, alpha: float = 1.0) -> None:
        """Solid colors in one call (no pattern object), their alpha times `alpha`;
        gradients through a pattern (`alpha` is only ever below 1 for solid colors)."""
        if isinstance(paint, Color):
            self.library.cairo_set_source_rgba(self.pointer, paint.r, paint.g, paint.b, paint.a * alpha)
        else:
            source = pattern(paint)  # kept alive until Cairo holds its own reference
            self.library.cairo_set_source(self.pointer, source._pointer)

    def _apply_stroke(self, stroke: Stroke, alpha: float = 1.0) -> None:
        library, pointer = self.library, self.pointer
        self._set_source(stroke.paint, alpha)
        library.cairo_set_line_width(pointer, stroke.width)
        library.cairo_set_line_cap(pointer, LINE_CAPS[stroke.cap])
        library.cairo_set_line_join(pointer, LINE_JOINS[stroke.join])
        if stroke.dash:
            library.cairo_set_dash(pointer, _FFI.new("double[]", list(stroke.dash)), len(stroke.dash), 0.0)
        else:
            library.cairo_set_dash(pointer, _FFI.NULL, 0, 0.0)

    def _paint_path(self, path: Path, alpha: float) -> None:
        if len(path.codes) == 0 or (path.fill is None and path.stroke is None):
            return
        library, pointer = self.library, self.pointer
        library.cairo_new_path(pointer)
        self._append(path_data(path.vertices, path.codes))
        if path.fill is not None:
            self._set_source(path.fill, alpha)
            if path.stroke is not None:
                library.cairo_fill_preserve(pointer)
            else:
                library.cairo_fill(pointer)
        if path.stroke is not None:
            self._apply_stroke(path.stroke, alpha)
            library.cairo_stroke(pointer)

    def _transform(self, matrix) -> None:
        if matrix is not None:
            matrix = cairocffi.Matrix(*matrix)  # alive during the call
            self.library.cairo_transform(self.pointer, matrix._pointer)

    def _clip(self, clip: Path) -> None:
        """Clip to `clip`'s fill by the even-odd rule, in the current user space. Cairo
        intersects it with the clips of enclosing groups; their cairo_restore lifts it.
        The fill rule goes back to what the group's paths are filled with (nonzero)."""
        library, pointer = self.library, self.pointer
        library.cairo_new_path(pointer)
        if len(clip.codes):
            self._append(path_data(clip.vertices, clip.codes))
        rule = library.cairo_get_fill_rule(pointer)
        library.cairo_set_fill_rule(pointer, cairocffi.FILL_RULE_EVEN_ODD)
        library.cairo_clip(pointer)
        library.cairo_set_fill_rule(pointer, rule)

    def _enter(self, group: Group) -> None:
        """The group's transform, then its clip (given in the group's own coordinates)."""
        self.library.cairo_save(self.pointer)
        self._transform(group.transform)
        if group.clip is not None:
            self._clip(group.clip)

    def begin_group(self, group: Group, clipped=None) -> bool:
        """The state is whether an enclosing group of the display list clips. A clip is
        applied once: Cairo would apply it to what is drawn into a pushed group and again
        when the group is painted, squaring the coverage of anti-aliased clip edges. So a
        translucent group is pushed before its own clip is set, and inside clipping
        groups its content is drawn unclipped (the group's painting is clipped)."""
        library, pointer = self.library, self.pointer
        library.cairo_save(pointer)
        self._transform(group.transform)
        if group.opacity < 1.0:
            library.cairo_push_group(pointer)
            if clipped:
                library.cairo_reset_clip(pointer)
        if group.clip is not None:
            self._clip(group.clip)
        return bool(clipped) or group.clip is not None

    def end_group(self, group: Group, clipped=None) -> None:
        if group.opacity < 1.0:
            self.library.cairo_pop_group_to_source(self.pointer)
            self.library.cairo_paint_with_alpha(self.pointer, group.opacity)
        self.library.cairo_restore(self.pointer)

    def draw_path(self, path: Path, state=None) -> None:
        self._paint_path(path, 1.0)

    def draw_faded_path(self, group: Group, path: Path, state=None) -> None:
        """A cross-dissolving cel of one solid path: its color's alpha instead of a pushed
        group (a whole-frame intermediate surface: about half of such a frame's raster time)."""
        if not single_paint(path):
            super().draw_faded_path(group, path, state)
            return
        self._enter(group)
        self._paint_path(path, group.opacity)
        self.library.cairo_restore(self.pointer)

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, state=None) -> None:
        """The circles packed into Cairo's path data directly, one fill."""
        self.library.cairo_new_path(self.pointer)
        self._append(circles_path_data(centers, radii))
        self._set_source(paint)
        self.library.cairo_fill(self.pointer)

    def draw_frame(self, frame: Frame) -> None:
        """Background and the root group, in frame pixel units: the background over the
        whole output (none if transparent), the root through the frame's view."""
        context, background = self.context, shown_background(frame)
        if background is not None:
            context.save()
            context.set_source_rgba(*background.rgba)
            context.rectangle(0, 0, frame.width, frame.height)
            context.fill()
            context.restore()
        if frame.view is None:
            self.draw(frame.root)
        else:
            context.save()
            self._transform(view_matrix(frame))
            self.draw(frame.root)
            context.restore()
        context._check_status()


class PdfRenderer(CairoRenderer):
    """The Cairo renderer for PDF surfaces: dots as round-capped zero-length strokes, one
    per color and pen-width class (drawn the same way on any surface)."""

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, state=None) -> None:
        library, pointer = self.library, self.pointer
        classes = pdf_pen_classes(2.0 * radii)
        order = np.argsort(classes, kind="stable")
        order = order[classes[order] > 0]  # a zero pen would be a hairline dot in PDF
        bounds = np.flatnonzero(np.diff(classes[order])) + 1
        library.cairo_save(pointer)
        library.cairo_set_line_cap(pointer, cairocffi.LINE_CAP_ROUND)
        library.cairo_set_dash(pointer, _FFI.NULL, 0, 0.0)
        self._set_source(paint)
        for chosen in np.split(order, bounds) if len(order) else ():
            library.cairo_new_path(pointer)
            self._append(_dot_segments(centers[chosen]))
            library.cairo_set_line_width(pointer, pdf_pen_width(int(classes[chosen[0]])))
            library.cairo_stroke(pointer)
        library.cairo_restore(pointer)


def renderer(context: cairocffi.Context) -> CairoRenderer:
    """The Cairo renderer for `context`'s surface: PdfRenderer on PDF surfaces."""
    library = cairocffi.cairo
    if library.cairo_surface_get_type(library.cairo_get_target(context._pointer)) == cairocffi.SURFACE_TYPE_PDF:
        return PdfRenderer(context)
    return CairoRenderer(context)


def draw_node(context: cairocffi.Context, node) -> None:
    """A display-list node on `context` (any surface), in its current user space."""
    renderer(context).draw(node)
    context._check_status()


def draw_frame(context: cairocffi.Context, frame: Frame) -> None:
    """Background and the root group on any surface, in frame pixel units."""
    renderer(context).draw_frame(frame)


def raster(frame: Frame, scale: float = 1.0) -> cairocffi.ImageSurface:
    """The frame drawn on an ARGB32 image surface (`scale` times its nominal size)."""
    width, height = max(1, round(frame.width * scale)), max(1, round(frame.height * scale))
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, width, height)
    context = cairocffi.Context(surface)
    context.scale(scale, scale)
    CairoRenderer(context).draw_frame(frame)
    surface.flush()
    return surface


def png_bytes(frame: Frame, scale: float = 1.0, compression: int = 6) -> bytes:
    surface = raster(frame, scale)
    return encode_argb32(surface.get_data(), surface.get_width(), surface.get_height(),
                         surface.get_stride(), compression)


# What Cairo cannot take as text (it passes C strings: NUL ends one; a lone surrogate,
# e.g. from an undecodable file name, has no UTF-8) or draws as no glyph (control
# characters): shown as U+FFFD, the replacement character.
_UNPRINTABLE = re.compile(r"[\x00-\x1f\x7f-\x9f\ud800-\udfff]")


def printable(text: str) -> str:
    """`text` with what Cairo cannot show (as text or as a PDF's metadata) replaced by U+FFFD."""
    return _UNPRINTABLE.sub("\ufffd", text)


# The last second datetime (and a PDF date) can hold: 9999-12-31T23:59:59Z.
LATEST_EPOCH = 253402300799


def source_date_epoch() -> int:
    """SOURCE_DATE_EPOCH (reproducible-builds.org): the PDF dates, in whole seconds since
    1970 written in ASCII digits; 0 when unset. ValueError naming it otherwise."""
    text = os.environ.get("SOURCE_DATE_EPOCH")
    if text is None:
        return 0
    if not (text.isascii() and text.isdigit() and int(text) <= LATEST_EPOCH):
        raise ValueError(f"SOURCE_DATE_EPOCH must be whole seconds since 1970 (ASCII digits, 0 to "
                         f"{LATEST_EPOCH}), got {text!r}")
    return int(text)


def _pdf_date() -> str:
    epoch = source_date_epoch()
    return datetime.datetime.fromtimestamp(epoch, datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def pdf_surface(target, width_pt: float, height_pt: float, title: str = "vecfx") -> cairocffi.PDFSurface:
    """A PDF surface with fixed metadata dates (SOURCE_DATE_EPOCH, else the epoch)."""
    surface = cairocffi.PDFSurface(target, width_pt, height_pt)
    date = _pdf_date()
    surface.set_metadata(cairocffi.PDF_METADATA_CREATE_DATE, date)
    surface.set_metadata(cairocffi.PDF_METADATA_MOD_DATE, date)
    surface.set_metadata(cairocffi.PDF_METADATA_CREATOR, "vecfx")
    surface.set_metadata(cairocffi.PDF_METADATA_TITLE, printable(title))
    return surface


def points_per_pixel(dpi: float | None) -> float:
    """PDF points per frame pixel: 1 (a page of the frame's size in points, as
    Illustrator and print workflows for pixel art take it) without a dpi, else 72/dpi
    (the physical size at `dpi` pixels per inch). ValueError outside DPI_RANGE."""
    if dpi is None:
        return 1.0
    low, high = DPI_RANGE
    if not low <= dpi <= high:      # NaN fails too
        raise ValueError(f"dpi must lie in [{low:g}, {high:g}], got {dpi}")
    return 72.0 / dpi
