"""The peer: the same frame built with drawsvg, saved as SVG, and as PNG through CairoSVG
(both optional: `pip install 'vecfx[bench]'`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..display import CUBIC, LINE, MOVE, Color, Frame, Group, LinearGradient, Path
from ..render import Renderer


def peer_available() -> bool:
    try:
        import cairosvg  # noqa: F401
        import drawsvg  # noqa: F401
    except ImportError:
        return False
    return True


class PeerBuilder(Renderer):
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
        extra = {} if group.transform is None else {"transform": f"matrix({' '.join(map(str, group.transform))})"}
        element = self.dw.Group(id=group.name, opacity=group.opacity, **extra)
        parent.append(element)
        return element

    def end_group(self, group: Group, element) -> None:
        pass

    def draw_path(self, node: Path, parent) -> None:
        style: dict[str, Any] = {"fill": "none"}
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

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, parent) -> None:
        color, opacity = self.paint(paint)
        for (x, y), r in zip(centers.tolist(), radii.tolist()):
            parent.append(self.dw.Circle(x, y, r, fill=color, fill_opacity=opacity))


def peer_drawing(frame: Frame):
    """The frame built with drawsvg (see PeerBuilder)."""
    import drawsvg as dw

    drawing = dw.Drawing(frame.width, frame.height)
    if frame.background is not None:
        drawing.append(dw.Rectangle(0, 0, frame.width, frame.height, fill=frame.background.hex_rgb()))
    PeerBuilder(dw).draw(frame.root, drawing)
    return drawing


def peer_svg(frame: Frame) -> bytes:
    return peer_drawing(frame).as_svg().encode("utf-8")


def peer_png(frame: Frame) -> bytes:
    import cairosvg

    return cairosvg.svg2png(bytestring=peer_drawing(frame).as_svg().encode("utf-8"))
