"""The SVG of record: svgwrite documents that keep the display list's group tree.

Top-level groups (the scene's layers) become Inkscape layers; every group gets a stable
id made of its ancestors' names joined by '-' (`campfire-body-flame-3`) and an
`inkscape:label` with its own name. Path data is formatted for a whole node at once
with one %-template; a batch node is one `<path>` element, dots one `<path>` per colour.
Colours are written as #rrggbb plus fill-opacity / stroke-opacity.
"""

from __future__ import annotations

import numpy as np
import svgwrite

from ..display import (CLOSE, CUBIC, LINE, MOVE, Color, Dots, Frame, Group, LinearGradient, Path, RadialGradient,
                       segment_starts)
from .colour_groups import dot_colour_groups

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
# Path data is formatted as numbers with two decimals, built for a whole node at once as
# a numpy character matrix (one row per vertex or circle, one column per character),
# leading zeros masked out: ~10x faster than Python's float formatting per number.
_INT_DIGITS = 7
_POWERS = 10 ** np.arange(_INT_DIGITS - 1, -1, -1, dtype=np.int64)
_LIMIT = 10 ** (_INT_DIGITS + 2)  # beyond ±9,999,999.99 px: Python formatting instead
# ASCII digits of 0000..9999, one row per number.
_DIGITS4 = np.array([list(f"{n:04d}".encode("ascii")) for n in range(10000)], dtype=np.uint8)


def _number(values: np.ndarray, keep: np.ndarray | None = None):
    """(chars, keep) blocks for `values` written like '%.2f' (no '-0.00')."""
    hundredths = np.rint(values * 100.0).astype(np.int64)
    negative = hundredths < 0
    magnitude = np.abs(hundredths)
    whole, fraction = np.divmod(magnitude, 100)
    high, low = np.divmod(whole, 10000)
    chars = np.empty((len(values), _INT_DIGITS + 4), dtype=np.uint8)
    chars[:, 0] = ord("-")
    chars[:, 1:4] = _DIGITS4[high, 1:]
    chars[:, 4:8] = _DIGITS4[low]
    chars[:, 8] = ord(".")
    chars[:, 9:11] = _DIGITS4[fraction, 2:]
    shown = np.ones(chars.shape, dtype=bool)
    shown[:, 0] = negative
    shown[:, 1:_INT_DIGITS + 1] = (whole[:, None] >= _POWERS) | (_POWERS == 1)
    if keep is not None:
        shown &= keep[:, None]
    return chars, shown


def _literal(text: str, rows: int, keep: np.ndarray | None = None):
    chars = np.broadcast_to(np.frombuffer(text.encode("ascii"), dtype=np.uint8), (rows, len(text)))
    shown = np.ones(chars.shape, dtype=bool) if keep is None else np.repeat(keep[:, None], len(text), axis=1)
    return chars, shown


def _join(blocks) -> str:
    chars = np.concatenate([block[0] for block in blocks], axis=1)
    shown = np.concatenate([block[1] for block in blocks], axis=1)
    return chars[shown].tobytes().decode("ascii")


def _formattable(values: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(values)) and np.all(np.abs(values) * 100.0 < _LIMIT - 1))


_TEMPLATES = {MOVE: "M%.2f %.2f", LINE: "L%.2f %.2f", CLOSE: "Z"}
_PREFIX = np.array([ord("M"), ord("L"), ord("C"), ord("Z")], dtype=np.uint8)


def _path_d_python(vertices: np.ndarray, codes: np.ndarray) -> str:
    is_cubic = codes == CUBIC
    cubic_first = segment_starts(codes)
    pieces = np.empty(len(codes), dtype=object)
    pieces[:] = ""
    for code in (MOVE, LINE, CLOSE):
        pieces[codes == code] = _TEMPLATES[code]
    pieces[cubic_first] = "C%.2f %.2f"
    pieces[is_cubic & ~cubic_first] = " %.2f %.2f"
    values = vertices[codes != CLOSE].ravel()
    return "".join(pieces.tolist()) % tuple(values.tolist())


def path_d(vertices: np.ndarray, codes: np.ndarray) -> str:
    """SVG path data for vertices/codes, formatted in one pass."""
    if len(codes) == 0:
        return ""
    codes = np.asarray(codes)
    if not _formattable(vertices):
        return _path_d_python(vertices, codes)
    prefix = _PREFIX[codes].copy()
    prefix[(codes == CUBIC) & ~segment_starts(codes)] = ord(" ")
    has_point = codes != CLOSE
    count = len(codes)
    return _join([(prefix[:, None], np.ones((count, 1), dtype=bool)), _number(vertices[:, 0], has_point),
                  _literal(" ", count, has_point), _number(vertices[:, 1], has_point)])


def circles_d(centers: np.ndarray, radii: np.ndarray) -> str:
    """Path data for many circles: two half-circle arcs each."""
    if len(centers) == 0:
        return ""
    x, y, r = centers[:, 0], centers[:, 1], radii
    count = len(centers)
    if not _formattable(np.concatenate([x + r, x - r, y, r])):
        values = np.stack([x + r, y, r, r, x - r, y, r, r, x + r, y], axis=-1)
        template = "M%.2f %.2fA%.2f %.2f 0 1 1 %.2f %.2fA%.2f %.2f 0 1 1 %.2f %.2fZ" * count
        return template % tuple(values.ravel().tolist())
    right, left, y_text, r_text = _number(x + r), _number(x - r), _number(y), _number(r)
    space = _literal(" ", count)
    arc = _literal(" 0 1 1 ", count)
    return _join([_literal("M", count), right, space, y_text, _literal("A", count), r_text, space, r_text, arc,
                  left, space, y_text, _literal("A", count), r_text, space, r_text, arc, right, space, y_text,
                  _literal("Z", count)])


class _Writer:
    def __init__(self, frame: Frame):
        self.frame = frame
        self.drawing = svgwrite.Drawing(size=(frame.width, frame.height), profile="full", debug=False)
        self.drawing.viewbox(0, 0, frame.width, frame.height)
        self.drawing.attribs["xmlns:inkscape"] = INKSCAPE_NS
        self.used_ids: set[str] = set()
        self.gradient_count = 0

    def unique_id(self, wanted: str) -> str:
        candidate, suffix = wanted, 2
        while candidate in self.used_ids:
            candidate, suffix = f"{wanted}-{suffix}", suffix + 1
        self.used_ids.add(candidate)
        return candidate

    def paint(self, paint) -> tuple[str, float]:
        """(fill/stroke value, opacity) for a Paint; gradients go to <defs>."""
        if isinstance(paint, Color):
            return paint.hex_rgb(), paint.a
        self.gradient_count += 1
        gradient_id = self.unique_id(f"gradient-{self.gradient_count}")
        if isinstance(paint, LinearGradient):
            gradient = self.drawing.linearGradient(id=gradient_id, start=paint.start, end=paint.end,
                                                   gradientUnits="userSpaceOnUse")
        elif isinstance(paint, RadialGradient):
            gradient = self.drawing.radialGradient(id=gradient_id, center=paint.center, r=paint.radius,
                                                   gradientUnits="userSpaceOnUse")
        else:
            raise TypeError(f"not a paint: {paint!r}")
        for offset, color in paint.stops:
            gradient.add_stop_color(offset=float(offset), color=color.hex_rgb(), opacity=color.a)
        self.drawing.defs.add(gradient)
        return f"url(#{gradient_id})", 1.0

    def path(self, node: Path, parent_id: str):
        attributes = {"id": self.unique_id(f"{parent_id}-{node.name}"), "d": path_d(node.vertices, node.codes)}
        if node.fill is None:
            attributes["fill"] = "none"
        else:
            attributes["fill"], opacity = self.paint(node.fill)
            if opacity < 1.0:
                attributes["fill_opacity"] = f"{opacity:.4g}"
        if node.stroke is not None:
            stroke = node.stroke
            attributes["stroke"], opacity = self.paint(stroke.paint)
            if opacity < 1.0:
                attributes["stroke_opacity"] = f"{opacity:.4g}"
            attributes["stroke_width"] = f"{stroke.width:.4g}"
            attributes["stroke_linecap"] = stroke.cap
            attributes["stroke_linejoin"] = stroke.join
            if stroke.dash:
                attributes["stroke_dasharray"] = " ".join(f"{d:.4g}" for d in stroke.dash)
        return self.drawing.path(**attributes)

    def dots(self, node: Dots, parent_id: str):
        elements = []
        for paint, mask in dot_colour_groups(node):
            fill, opacity = self.paint(paint)
            attributes = {"id": self.unique_id(f"{parent_id}-{node.name}"),
                          "d": circles_d(node.centers[mask], node.radii[mask]), "fill": fill}
            if opacity < 1.0:
                attributes["fill_opacity"] = f"{opacity:.4g}"
            elements.append(self.drawing.path(**attributes))
        return elements

    def group(self, node: Group, element_id: str, layer: bool):
        attributes = {"id": element_id}
        if node.opacity < 1.0:
            attributes["opacity"] = f"{node.opacity:.4g}"
        if node.transform is not None:
            attributes["transform"] = "matrix(%s)" % " ".join(f"{v:.6g}" for v in node.transform)
        element = self.drawing.g(**attributes)
        element.attribs["inkscape:label"] = node.name
        if layer:
            element.attribs["inkscape:groupmode"] = "layer"
        for child in node.children:
            self.add(element, child, element_id)
        return element

    def add(self, parent, node, parent_id: str):
        if isinstance(node, Group):
            parent.add(self.group(node, self.unique_id(f"{parent_id}-{node.name}"), layer=False))
        elif isinstance(node, Path):
            if len(node.codes):
                parent.add(self.path(node, parent_id))
        elif isinstance(node, Dots):
            for element in self.dots(node, parent_id):
                parent.add(element)
        else:
            raise TypeError(f"not a display-list node: {node!r}")

    def document(self) -> str:
        frame = self.frame
        if frame.background is not None:
            fill, opacity = self.paint(frame.background)
            background = self.drawing.rect(insert=(0, 0), size=(frame.width, frame.height), fill=fill,
                                           id=self.unique_id("background"))
            if opacity < 1.0:
                background["fill_opacity"] = f"{opacity:.4g}"
            self.drawing.add(background)
        root = frame.root
        container = self.drawing
        if root.transform is not None or root.opacity < 1.0:
            container = self.group(Group(root.name, (), root.transform, root.opacity),
                                   self.unique_id(root.name), layer=False)
            self.drawing.add(container)
        for child in root.children:
            if isinstance(child, Group):
                container.add(self.group(child, self.unique_id(child.name), layer=True))
            else:
                self.add(container, child, root.name)
        return self.drawing.tostring()


def svg_text(frame: Frame) -> str:
    return '<?xml version="1.0" encoding="utf-8" ?>\n' + _Writer(frame).document() + "\n"


def svg_bytes(frame: Frame) -> bytes:
    return svg_text(frame).encode("utf-8")
