"""The floor: the frame's display list replayed by a minimal direct Cairo loop, call by
call through cairocffi with the path data precomputed, and Cairo's own PNG writer; and
the number of Cairo calls vecfx's own renderer makes for the same frame."""

from __future__ import annotations

import io

import cairocffi
import numpy as np

from ..display import CLOSE, CUBIC, LINE, MOVE, Color, Frame, Group, Path, Stroke
from ..render import Renderer, cairo_backend


class FloorRecorder(Renderer):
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
    recorder = FloorRecorder()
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


# The background goes through cairocffi's Context (source, rectangle, fill), which the
# counter on the cffi library does not see.
_BACKGROUND_CALLS = 3


class _CountingLibrary:
    """Cairo's cffi library, counting the functions looked up on it (one per call)."""

    def __init__(self, library):
        self.library, self.calls = library, 0

    def __getattr__(self, name):
        self.calls += 1
        return getattr(self.library, name)


def drawing_calls(node, width: int, height: int) -> int:
    """Cairo functions vecfx's renderer calls to draw `node` on a `width` x `height` surface."""
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, width, height)
    counter = _CountingLibrary(cairocffi.cairo)
    cairo_backend.CairoRenderer(cairocffi.Context(surface), counter).draw(node)
    return counter.calls


def cairo_calls(frame: Frame) -> int:
    """Cairo functions vecfx's renderer calls to draw `frame` (surface set-up excluded)."""
    return drawing_calls(frame.root, frame.width, frame.height) + (_BACKGROUND_CALLS if frame.background is not None
                                                                   else 0)
