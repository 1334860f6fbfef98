"""One Cairo renderer for every Cairo surface: image (PNG) and PDF differ only in the surface.

Paths go to Cairo in one call each: the display list's vertices and codes are packed
into a `cairo_path_data_t` buffer with numpy and handed over by `cairo_append_path`,
instead of one cairocffi call (0.5–0.9 µs) per segment. Dots become one path of
four-Bézier circles per colour.
"""

from __future__ import annotations

import datetime
import io
import os

import cairocffi
import numpy as np

from ..display import (CLOSE, CUBIC, MOVE, Color, Dots, Frame, Group, LinearGradient,
                       Path, RadialGradient, Stroke)
from ..geometry.shapes import KAPPA
from .colour_groups import dot_colour_groups
from .png_encode import encode_argb32

_LIB = cairocffi.cairo
_FFI = cairocffi.ffi

_CAPS = {"butt": cairocffi.LINE_CAP_BUTT, "round": cairocffi.LINE_CAP_ROUND,
         "square": cairocffi.LINE_CAP_SQUARE}
_JOINS = {"miter": cairocffi.LINE_JOIN_MITER, "round": cairocffi.LINE_JOIN_ROUND,
          "bevel": cairocffi.LINE_JOIN_BEVEL}
# PDF points per nominal pixel (CSS: 96 px per inch, 72 pt per inch).
PT_PER_PX = 0.75

_UNIT_CIRCLE = np.array([
    [1, KAPPA], [KAPPA, 1], [0, 1], [-KAPPA, 1], [-1, KAPPA], [-1, 0],
    [-1, -KAPPA], [-KAPPA, -1], [0, -1], [KAPPA, -1], [1, -KAPPA], [1, 0],
], dtype=np.float64)


def path_data(vertices: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """Pack vertices/codes into Cairo's path-data layout: (M, 2) float64, headers in place.

    Each MOVE/LINE takes a header and a point, each cubic segment a header and three
    points, each CLOSE a header alone.
    """
    count = len(codes)
    is_cubic = codes == CUBIC
    index = np.arange(count)
    run_start = np.maximum.accumulate(np.where(~is_cubic | np.r_[True, ~is_cubic[:-1]], index, 0))
    segment_first = is_cubic & ((index - run_start) % 3 == 0)
    has_header = ~is_cubic | segment_first
    has_point = codes != CLOSE
    entries = has_header.astype(np.int64) + has_point
    start = np.cumsum(entries) - entries
    data = np.zeros((int(entries.sum()), 2), dtype=np.float64)
    points_at = (start + has_header)[has_point]
    data[points_at] = vertices[has_point]
    headers = data.view(np.int32).reshape(-1, 4)
    header_rows = start[has_header]
    header_codes = codes[has_header].astype(np.int32)
    headers[header_rows, 0] = header_codes
    headers[header_rows, 1] = np.choose(header_codes, [2, 2, 4, 1])
    return data


def append_path(context: cairocffi.Context, data: np.ndarray) -> None:
    if len(data) == 0:
        return
    buffer = _FFI.cast("cairo_path_data_t *", _FFI.from_buffer(data))
    path = _FFI.new("cairo_path_t *", {"status": 0, "data": buffer, "num_data": len(data)})
    _LIB.cairo_append_path(context._pointer, path)


def circles_path_data(centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Path data for many circles, each a move and four Bézier quarter arcs, closed."""
    count = len(centers)
    points = centers[:, None, :] + radii[:, None, None] * _UNIT_CIRCLE[None]
    data = np.zeros((count, 19, 2), dtype=np.float64)
    headers = data.view(np.int32).reshape(count, 19, 4)
    headers[:, 0, 0], headers[:, 0, 1] = MOVE, 2
    data[:, 1] = centers + np.stack([radii, np.zeros(count)], axis=-1)
    for quarter in range(4):
        row = 2 + quarter * 4
        headers[:, row, 0], headers[:, row, 1] = CUBIC, 4
        data[:, row + 1:row + 4] = points[:, quarter * 3:quarter * 3 + 3]
    headers[:, 18, 0], headers[:, 18, 1] = CLOSE, 1
    return data.reshape(-1, 2)


def _source(paint) -> cairocffi.Pattern:
    if isinstance(paint, Color):
        return cairocffi.SolidPattern(*paint.rgba)
    if isinstance(paint, LinearGradient):
        pattern = cairocffi.LinearGradient(*paint.start, *paint.end)
    elif isinstance(paint, RadialGradient):
        pattern = cairocffi.RadialGradient(*paint.center, 0.0, *paint.center, paint.radius)
    else:
        raise TypeError(f"not a paint: {paint!r}")
    for offset, color in paint.stops:
        pattern.add_color_stop_rgba(offset, *color.rgba)
    return pattern


def _apply_stroke(context: cairocffi.Context, stroke: Stroke) -> None:
    context.set_source(_source(stroke.paint))
    context.set_line_width(stroke.width)
    context.set_line_cap(_CAPS[stroke.cap])
    context.set_line_join(_JOINS[stroke.join])
    context.set_dash(list(stroke.dash) if stroke.dash else [])


def _draw_path(context: cairocffi.Context, path: Path) -> None:
    if len(path.codes) == 0 or (path.fill is None and path.stroke is None):
        return
    context.new_path()
    append_path(context, path_data(path.vertices, path.codes))
    if path.fill is not None:
        context.set_source(_source(path.fill))
        if path.stroke is not None:
            context.fill_preserve()
        else:
            context.fill()
    if path.stroke is not None:
        _apply_stroke(context, path.stroke)
        context.stroke()


def _draw_dots(context: cairocffi.Context, dots: Dots) -> None:
    if len(dots.centers) == 0:
        return
    for paint, mask in dot_colour_groups(dots):
        context.new_path()
        append_path(context, circles_path_data(dots.centers[mask], dots.radii[mask]))
        context.set_source(_source(paint))
        context.fill()


def draw_node(context: cairocffi.Context, node) -> None:
    if isinstance(node, Path):
        _draw_path(context, node)
    elif isinstance(node, Dots):
        _draw_dots(context, node)
    elif isinstance(node, Group):
        _draw_group(context, node)
    else:
        raise TypeError(f"not a display-list node: {node!r}")


def _draw_group(context: cairocffi.Context, group: Group) -> None:
    if group.opacity <= 0.0:
        return
    context.save()
    if group.transform is not None:
        context.transform(cairocffi.Matrix(*group.transform))
    if group.opacity < 1.0:
        context.push_group()
    for child in group.children:
        draw_node(context, child)
    if group.opacity < 1.0:
        context.pop_group_to_source()
        context.paint_with_alpha(group.opacity)
    context.restore()


def draw_frame(context: cairocffi.Context, frame: Frame) -> None:
    """Background and the root group on any surface, in frame pixel units."""
    if frame.background is not None:
        context.save()
        context.set_source_rgba(*frame.background.rgba)
        context.rectangle(0, 0, frame.width, frame.height)
        context.fill()
        context.restore()
    draw_node(context, frame.root)


def raster(frame: Frame, scale: float = 1.0, antialias: str = "default") -> cairocffi.ImageSurface:
    """The frame drawn on an ARGB32 image surface (`scale` times its nominal size)."""
    width, height = max(1, round(frame.width * scale)), max(1, round(frame.height * scale))
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, width, height)
    context = cairocffi.Context(surface)
    if antialias == "fast":
        context.set_antialias(cairocffi.ANTIALIAS_FAST)
    context.scale(scale, scale)
    draw_frame(context, frame)
    surface.flush()
    return surface


def png_bytes(frame: Frame, scale: float = 1.0, compression: int = 6) -> bytes:
    surface = raster(frame, scale)
    return encode_argb32(surface.get_data(), surface.get_width(), surface.get_height(),
                         surface.get_stride(), compression)


def _pdf_date() -> str:
    epoch = int(os.environ.get("SOURCE_DATE_EPOCH", "0"))
    return datetime.datetime.fromtimestamp(epoch, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def pdf_surface(target, width_pt: float, height_pt: float, title: str = "vecfx") -> cairocffi.PDFSurface:
    """A PDF surface with fixed metadata dates (SOURCE_DATE_EPOCH, else the epoch)."""
    surface = cairocffi.PDFSurface(target, width_pt, height_pt)
    date = _pdf_date()
    surface.set_metadata(cairocffi.PDF_METADATA_CREATE_DATE, date)
    surface.set_metadata(cairocffi.PDF_METADATA_MOD_DATE, date)
    surface.set_metadata(cairocffi.PDF_METADATA_CREATOR, "vecfx")
    surface.set_metadata(cairocffi.PDF_METADATA_TITLE, title)
    return surface


def pdf_bytes(frame: Frame, title: str | None = None) -> bytes:
    buffer = io.BytesIO()
    surface = pdf_surface(buffer, frame.width * PT_PER_PX, frame.height * PT_PER_PX,
                          title or f"vecfx frame {frame.index}")
    context = cairocffi.Context(surface)
    context.scale(PT_PER_PX, PT_PER_PX)
    draw_frame(context, frame)
    surface.finish()
    return buffer.getvalue()
