"""The SVG of record: documents that keep the display list's group tree.

svgwrite builds the document (root, viewBox, <defs> with the gradients and clip paths,
background); the layer tree goes in as text, written in svgwrite's own form (attributes
in name order, empty elements self-closed), since one svgwrite element per node costs
~45 µs. Top-level groups (the scene's layers) become Inkscape layers, every group keeps
its name as `inkscape:label`. A batch node is one `<path>` element, dots one `<path>`
per color; the path data of the whole frame is formatted in one numpy pass. Colors are
written as #rrggbb plus fill-opacity / stroke-opacity. The output is `width` x `height`
pixels showing the frame's view (the viewBox); the background covers it, and a frame
without one (or with a fully transparent one) has no background element at all.

Ids, for compositing tools that address elements across frames. Every id is a valid
XML id (vecfx.display.element_id) that depends only on the element's own place in the
tree, never on a count over the frame:

- a layer's id is its name made an id (`shot 010/rain` -> `shot-010-rain`); any other
  node's is its parent's id, '-', and its name, made an id the same way
  (`campfire-body-flame-3`);
- siblings whose ids coincide (the same name, or names that differ only in what an id
  cannot hold) are numbered among themselves in drawing order: the first keeps the id,
  the next get `-2`, `-3`, ... (the dots of one node, one element per color, likewise).
  Only siblings wanting that very id count, so no other element coming or going
  anywhere in the frame moves it; elements that come and go should have names of their
  own (the effects name them by identity: `flame-3`, `puff-12`);
- what an element uses is named after it: its gradients `<element-id>-fill` and
  `<element-id>-stroke`, a group's clip path `<group-id>-clip`; the background
  rectangle is `background`;
- should an id still be taken, which only names joined ambiguously can cause (`a` >
  `b-c` beside `a-b` > `c`, a sibling named `x-fill` beside `x`'s gradient, a layer
  named `background`), the later one in drawing order (the background after every
  layer) gets the first free `-2`, `-3`, ...: ids stay unique within the frame.
"""

from __future__ import annotations

import re
from typing import NamedTuple
from xml.sax.saxutils import escape

import numpy as np
import svgwrite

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
    element_id,
    segment_starts,
)
from .base import Renderer, started
from .number_text import PRECISION, SPACE, decimals_of, formattable, grid_units, item_texts, literal, numbers, rows_text

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"


# --- path data --------------------------------------------------------------------------
# Written compactly at the frame's precision (number_text): each subpath starts with an
# absolute M (so readers that add up relative numbers in single precision start afresh),
# then relative l/c/z; a letter only where the command changes (repeated commands are
# implicit, as SVG allows). A cubic's three points are relative to the segment's start.
# Relative numbers are differences of points already rounded to the grid, so they add up
# to exactly the points written absolutely: rounding errors do not accumulate.

def _python_template(decimals: int) -> dict[int, str]:
    number = f"%.{decimals}f"
    return {MOVE: f"M{number} {number}", LINE: f"L{number} {number}", CLOSE: "Z", CUBIC: f"C{number} {number}",
            -1: f" {number} {number}"}


def _path_d_python(vertices: np.ndarray, codes: np.ndarray, decimals: int) -> str:
    """Absolute path data by Python's formatting, for the numbers the tables cannot hold
    (beyond ±10^12 px, or not finite)."""
    templates = _python_template(decimals)
    is_cubic = codes == CUBIC
    cubic_first = segment_starts(codes)
    pieces = np.empty(len(codes), dtype=object)
    for code in (MOVE, LINE, CLOSE):
        pieces[codes == code] = templates[code]
    pieces[cubic_first] = templates[CUBIC]
    pieces[is_cubic & ~cubic_first] = templates[-1]
    values = vertices[codes != CLOSE].ravel()
    return "".join(pieces.tolist()) % tuple(values.tolist())


_LETTERS = np.frombuffer(b"Mlcz", dtype=np.uint8)


def _path_rows(vertices: np.ndarray, codes: np.ndarray, item_starts: np.ndarray, decimals: int):
    """The rows of path data, one per code: its command letter where one is needed (or a
    space) and its point, relative to the current point (the segment's start for a cubic's
    points), absolute for M. `item_starts`: where each path begins."""
    units = grid_units(vertices, decimals)
    index = np.arange(len(codes))
    moving, closing, cubic = codes == MOVE, codes == CLOSE, codes == CUBIC
    starting = moving.copy()                # where a subpath or a path starts
    starting[item_starts] = True
    subpath_start = np.maximum.accumulate(np.where(starting, index, 0))
    current = units.copy()                  # the current point after each code
    current[closing] = units[subpath_start[closing]]
    # Cubic codes come in threes within each subpath: a cubic point's place in its segment.
    before = np.cumsum(cubic) - cubic
    place = np.where(cubic, (before - before[subpath_start]) % 3, 0)
    delta = units - current[np.maximum(index - 1 - place, 0)]
    delta[starting] = units[starting]
    letter = starting | closing | (codes != np.roll(codes, 1))
    prefix = np.where(letter, _LETTERS[np.minimum(codes, CLOSE)], SPACE)
    # One row per number: x behind the letter or a space, y behind a space; Z's show only the letter.
    separators = np.stack([prefix, np.where(closing, 0, SPACE)], axis=1).ravel()
    text, lengths = rows_text(2 * len(codes), [numbers(delta.ravel(), decimals, separators, np.repeat(~closing, 2))])
    return text, lengths.reshape(-1, 2).sum(axis=1)


def path_d(vertices: np.ndarray, codes: np.ndarray, precision: float = PRECISION) -> str:
    """SVG path data for vertices/codes at `precision` (pixels), formatted in one pass."""
    return batched_path_d([(vertices, codes)], precision)[0]


def batched_path_d(paths: list[tuple[np.ndarray, np.ndarray]], precision: float = PRECISION) -> list[str]:
    """Path data for many paths, formatted in one numpy pass over all their vertices and
    sliced per path: formatting each small path alone costs ~40 numpy calls, which made up
    most of a frame's SVG time for hundreds of brush pieces, puffs or flames."""
    paths = [started(vertices, np.asarray(codes)) for vertices, codes in paths]
    return _batched(paths, decimals_of(precision), lambda vertices, codes: vertices, _path_rows_of, _path_d_python)


def _path_rows_of(paths: list, decimals: int):
    starts = np.cumsum([0] + [len(codes) for _, codes in paths[:-1]])
    return _path_rows(np.concatenate([v for v, _ in paths]), np.concatenate([c for _, c in paths]), starts, decimals)


def _circles_python(centers: np.ndarray, radii: np.ndarray, decimals: int) -> str:
    x, y, r = centers[:, 0], centers[:, 1], radii
    values = np.stack([x + r, y, r, r, x - r, y, r, r, x + r, y], axis=-1)
    number = f"%.{decimals}f"
    template = (f"M{number} {number}A{number} {number} 0 1 1 {number} {number}"
                f"A{number} {number} 0 1 1 {number} {number}Z") * len(centers)
    return template % tuple(values.ravel().tolist())


_ARC_FLAGS, _ARC_END, _CIRCLE_END = literal(" 0 1 1"), literal(" 0"), literal(" 0z")


def _circle_rows(circles: list, decimals: int):
    """One row per circle: from its leftmost point, two relative half-circle arcs
    (`M x y a r r 0 1 1 2r 0 r r 0 1 1 -2r 0z`), the radius rounded to the grid once, so
    that the arcs end where they began."""
    centers = np.concatenate([c for c, _ in circles])
    radius = grid_units(np.concatenate([r for _, r in circles]), decimals)
    x, y = grid_units(centers[:, 0], decimals) - radius, grid_units(centers[:, 1], decimals)
    radius_block, diameter, back = (numbers(value, decimals, SPACE) for value in (radius, 2 * radius, -2 * radius))
    return rows_text(len(centers), [numbers(x, decimals, ord("M")), numbers(y, decimals, SPACE),
                                    numbers(radius, decimals, ord("a")), radius_block, _ARC_FLAGS, diameter, _ARC_END,
                                    radius_block, radius_block, _ARC_FLAGS, back, _CIRCLE_END])


def circles_d(centers: np.ndarray, radii: np.ndarray, precision: float = PRECISION) -> str:
    """Path data for many circles: two half-circle arcs each."""
    return batched_circles_d([(centers, radii)], precision)[0]


def batched_circles_d(batches: list[tuple[np.ndarray, np.ndarray]], precision: float = PRECISION) -> list[str]:
    """Path data for many batches of circles (one per dot color), formatted in one pass."""
    return _batched(batches, decimals_of(precision),
                    lambda centers, radii: np.concatenate([centers[:, 0] + radii, centers[:, 0] - radii, centers[:, 1],
                                                           radii]), _circle_rows, _circles_python)


def _batched(items: list, decimals: int, numbers_of, rows, python) -> list[str]:
    """Format every item's rows (path codes, circles) in one numpy pass and slice the text
    per item; items with huge or non-finite numbers take Python's formatting alone."""
    results = [""] * len(items)
    chosen = [k for k, item in enumerate(items) if len(item[1])]
    if not chosen:
        return results
    if not formattable(np.concatenate([numbers_of(*items[k]) for k in chosen])):
        fast = [k for k in chosen if formattable(numbers_of(*items[k]))]
        for k in set(chosen) - set(fast):
            results[k] = python(*items[k], decimals)
        chosen = fast
        if not chosen:
            return results
    text, lengths = rows([items[k] for k in chosen], decimals)
    for k, item_text in zip(chosen, item_texts(text, lengths, [len(items[k][1]) for k in chosen])):
        results[k] = item_text
    return results


# What ElementTree (svgwrite's writer) escapes in attribute values beyond &, < and >.
_QUOTE = {'"': "&quot;", "\n": "&#10;", "\t": "&#09;", "\r": "&#13;"}
# Characters XML 1.0 cannot hold at all, not even as a character reference (control
# characters but tab, newline and return; U+FFFE, U+FFFF), and lone surrogates, which
# UTF-8 cannot encode: a name holding one is written with U+FFFD in its place.
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text: str) -> str:
    """`text` with the characters XML cannot hold replaced by U+FFFD (all of them are
    unprintable, and the test for that is three times cheaper than the search)."""
    return text if text.isprintable() else _NOT_XML.sub("\ufffd", text)


def _attributes(attributes: dict[str, str]) -> str:
    """' name="value"' for each attribute, in name order and without empty values, as
    svgwrite writes them (what XML cannot hold replaced once for the element: escaping
    neither makes nor takes such characters)."""
    return xml_text("".join(f' {name}="{escape(value, _QUOTE)}"' for name, value in sorted(attributes.items())
                            if value))


def _opening_tag(node: Group, element_id: str, layer: bool, clip_id: str | None) -> str:
    attributes = {"id": element_id, "inkscape:label": node.name}
    if layer:
        attributes["inkscape:groupmode"] = "layer"
    if node.opacity < 1.0:
        attributes["opacity"] = f"{node.opacity:.4g}"
    if node.transform is not None:
        attributes["transform"] = f"matrix({' '.join(f'{v:.6g}' for v in node.transform)})"
    if clip_id is not None:
        attributes["clip-path"] = f"url(#{clip_id})"
    return "<g" + _attributes(attributes) + ">"


# Names already made of what an id may hold: joined to a valid id they stay as they are,
# which spares element_id's normalisation for nearly every name.
_ID_PART = re.compile(r"[A-Za-z0-9_.-]*")


def _child_id(parent_id: str, name: str) -> str:
    """The id of a node named `name` under a group whose id is `parent_id` (a valid id):
    element_id of the two joined by '-', which leaves the parent's id as it is."""
    joined = f"{parent_id}-{name}"
    return joined if _ID_PART.fullmatch(name) else element_id(joined)


def _plain(value: float) -> int | float:
    """A number as svgwrite writes it best: integers without '.0'."""
    value = float(value)
    return int(value) if value.is_integer() else value


# The layer tree's text takes the place of this empty group in svgwrite's document; each
# clip path's data takes the place of this token in its `d` ('@' is in no id, number or
# color svgwrite writes).
_PLACEHOLDER_ID = "vecfx-layers"
_CLIP_DATA = "@clip-data@"
_PATH_SLOT, _CIRCLES_SLOT = 0, 1


class _Parent(NamedTuple):
    """A group's state for its children: its element id, whether they are the top level
    (groups there are layers, with ids of their own names), where its opening tag is
    (None for a root written without an element) and how many of its children so far
    wanted each id (siblings that share one are numbered among themselves)."""

    id: str
    top_level: bool
    opening: int | None
    ranks: dict[str, int]


class SvgRenderer(Renderer):
    """Writes the layer tree as text into `self.parts`, leaving a slot for each element's
    path data; the slots are filled by one formatting pass per kind (`batched_path_d`,
    `batched_circles_d`) for the whole frame."""

    def __init__(self, frame: Frame, precision: float = PRECISION):
        self.frame = frame
        self.precision = precision
        self.drawing = svgwrite.Drawing(size=(frame.width, frame.height), profile="full", debug=False)
        self.drawing.viewbox(*self.view())
        self.drawing.attribs["xmlns:inkscape"] = INKSCAPE_NS
        self.used_ids: set[str] = set()   # the placeholder is gone before anyone reads the ids
        self.next_suffix: dict[str, int] = {}
        self.parts: list = []
        self.paths: list[tuple[np.ndarray, np.ndarray]] = []
        self.circles: list[tuple[np.ndarray, np.ndarray]] = []
        self.clips: list[tuple[np.ndarray, np.ndarray]] = []
        self.clip_data: list[str] = []

    def view(self) -> tuple:
        """The viewBox: the frame's view, or its own size."""
        view = self.frame.view or (0, 0, self.frame.width, self.frame.height)
        return tuple(_plain(value) for value in view)

    def unique_id(self, wanted: str) -> str:
        """`wanted`, or `wanted-2`, `wanted-3`, ... (the first unused in the frame): the
        last resort where names joined by '-' meet (see the module's notes on ids),
        remembering where each name's search stopped, so that it stays linear."""
        candidate, suffix = wanted, self.next_suffix.get(wanted, 2)
        if candidate in self.used_ids:
            candidate = f"{wanted}-{suffix}"
            while candidate in self.used_ids:
                suffix += 1
                candidate = f"{wanted}-{suffix}"
            self.next_suffix[wanted] = suffix + 1
        self.used_ids.add(candidate)
        return candidate

    def node_id(self, parent: _Parent, name: str, layer: bool = False) -> str:
        """The id of the child `name` of `parent`: a layer's own name, any other node's
        joined to its parent's id, made an XML id; numbered if a sibling has it already."""
        wanted = element_id(name) if layer else _child_id(parent.id, name)
        rank = parent.ranks.get(wanted, 0) + 1
        parent.ranks[wanted] = rank
        return self.unique_id(wanted if rank == 1 else f"{wanted}-{rank}")

    def paint(self, paint, owner_id: str, role: str) -> tuple[str, float]:
        """(fill/stroke value, opacity) for a Paint; a gradient goes to <defs> with the id
        of its element and its role (`river-water-fill`)."""
        if isinstance(paint, Color):
            return paint.hex_rgb(), paint.a
        gradient_id = self.unique_id(f"{owner_id}-{role}")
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

    def clip_path(self, clip: Path, owner_id: str, data: str = _CLIP_DATA) -> str:
        """A `<clipPath>` in <defs> for a group's clip (even-odd, in the user space of the
        group, its transform included); its id. `data` stands in for the path data until
        the frame's is formatted in one pass (`document`)."""
        clip_id = self.unique_id(f"{owner_id}-clip")
        element = self.drawing.clipPath(id=clip_id, clipPathUnits="userSpaceOnUse")
        element.add(self.drawing.path(d=data, clip_rule="evenodd"))
        self.drawing.defs.add(element)
        return clip_id

    def element(self, attributes: dict[str, str], slot) -> None:
        """One `<path>` with its data in `slot` (_PATH_SLOT or _CIRCLES_SLOT), `d` first."""
        self.parts.extend(('<path d="', slot, '"' + _attributes(attributes) + " />"))

    def path_attributes(self, node: Path, parent: _Parent) -> dict[str, str]:
        """A path's attributes but its data: id, fill and stroke (gradients go to <defs>)."""
        path_id = self.node_id(parent, node.name)
        attributes = {"id": path_id}
        if node.fill is None:
            attributes["fill"] = "none"
        else:
            attributes["fill"], opacity = self.paint(node.fill, path_id, "fill")
            if opacity < 1.0:
                attributes["fill-opacity"] = f"{opacity:.4g}"
        if node.stroke is not None:
            stroke = node.stroke
            attributes["stroke"], opacity = self.paint(stroke.paint, path_id, "stroke")
            if opacity < 1.0:
                attributes["stroke-opacity"] = f"{opacity:.4g}"
            attributes["stroke-width"] = f"{stroke.width:.4g}"
            attributes["stroke-linecap"] = stroke.cap
            attributes["stroke-linejoin"] = stroke.join
            if stroke.dash:
                attributes["stroke-dasharray"] = " ".join(f"{d:.4g}" for d in stroke.dash)
        return attributes

    def circles_attributes(self, name: str, paint, parent: _Parent) -> dict[str, str]:
        """The attributes of one color's dots but their data: id and fill."""
        dots_id = self.node_id(parent, name)
        fill, opacity = self.paint(paint, dots_id, "fill")
        attributes = {"id": dots_id, "fill": fill}
        if opacity < 1.0:
            attributes["fill-opacity"] = f"{opacity:.4g}"
        return attributes

    def draw_path(self, path: Path, parent: _Parent) -> None:
        if len(path.codes):
            attributes = self.path_attributes(path, parent)
            self.paths.append((path.vertices, path.codes))
            self.element(attributes, _PATH_SLOT)

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, parent: _Parent) -> None:
        """One `<path>` of two half-circle arcs per dot (SVG's own circles, shorter than
        four Béziers)."""
        attributes = self.circles_attributes(name, paint, parent)
        self.circles.append((centers, radii))
        self.element(attributes, _CIRCLES_SLOT)

    def begin_group(self, group: Group, parent: _Parent | None) -> _Parent:
        """A `<g>` with the group's opacity, transform and clip; the root (no parent) only
        if it has one of them, its children then being the top level."""
        if parent is None:
            root_id = element_id(group.name)
            wrapped = group.transform is not None or group.opacity < 1.0 or group.clip is not None
            opening = self._open(group, self.unique_id(root_id), layer=False) if wrapped else None
            return _Parent(root_id, True, opening, {})
        group_id = self.node_id(parent, group.name, layer=parent.top_level)
        return _Parent(group_id, False, self._open(group, group_id, layer=parent.top_level), {})

    def end_group(self, group: Group, state: _Parent) -> None:
        if state.opening is not None:
            self._close(state.opening)

    def _open(self, node: Group, group_id: str, layer: bool) -> int:
        clip_id = None
        if node.clip is not None:
            clip_id = self.clip_path(node.clip, group_id)
            self.clips.append((node.clip.vertices, node.clip.codes))
        self.parts.append(_opening_tag(node, group_id, layer, clip_id))
        return len(self.parts) - 1

    def _close(self, opening: int) -> None:
        if len(self.parts) == opening + 1:  # nothing drawn inside: an empty element, as svgwrite writes it
            self.parts[opening] = self.parts[opening][:-1] + " />"
        else:
            self.parts.append("</g>")

    def layers(self) -> str:
        """The layer tree's text: drawn with slots, then the path data of every path (and
        clip) and every dots element formatted in one numpy pass each for the whole frame."""
        self.draw(self.frame.root)
        path_data = batched_path_d(self.paths + self.clips, self.precision)
        self.clip_data = path_data[len(self.paths):]
        data = {_PATH_SLOT: iter(path_data[:len(self.paths)]),
                _CIRCLES_SLOT: iter(batched_circles_d(self.circles, self.precision))}
        return "".join(part if isinstance(part, str) else next(data[part]) for part in self.parts)

    def background(self):
        """The background rectangle over the whole view, or None for a transparent frame
        (none at all, or alpha 0: compositing tools expect no element). It comes after
        the layers in id order, so a layer named `background` keeps its name."""
        color = self.frame.background
        if color is None or color.a <= 0.0:
            return None
        x, y, width, height = self.view()
        attributes = {"fill": color.hex_rgb(), "id": self.unique_id("background")}
        if color.a < 1.0:
            attributes["fill_opacity"] = f"{color.a:.4g}"
        return self.drawing.rect(insert=(x, y), size=(width, height), **attributes)

    def document(self) -> str:
        layers = self.layers()
        background = self.background()
        if background is not None:
            self.drawing.add(background)
        self.drawing.add(self.drawing.g(id=_PLACEHOLDER_ID))
        shell = self.drawing.tostring().split(_CLIP_DATA)
        shell = "".join(piece + data for piece, data in zip(shell, self.clip_data + [""]))
        return shell.replace(f'<g id="{_PLACEHOLDER_ID}" />', layers, 1)


def svg_text(frame: Frame, precision: float = PRECISION) -> str:
    """The SVG document, coordinates written on a grid of `precision` pixels (one of
    number_text.PRECISIONS; ValueError otherwise)."""
    decimals_of(precision)
    return '<?xml version="1.0" encoding="utf-8" ?>\n' + SvgRenderer(frame, precision).document() + "\n"


def svg_bytes(frame: Frame, precision: float = PRECISION) -> bytes:
    return svg_text(frame, precision).encode("utf-8")
