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
from .base import Renderer

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
# Path data is formatted for a whole frame at once as a numpy character matrix (one row
# per vertex or circle), leading zeros masked out: ~20x faster than Python's float
# formatting. Each row is built from 4-byte words taken from tables (a number is three:
# sign and three high digits, four low digits, '.' two decimals and the separator after
# it), so a row costs a few table lookups rather than one numpy call per character.
_INT_DIGITS = 7
_LIMIT = 10 ** (_INT_DIGITS + 2)  # beyond ±9,999,999.99 px: Python formatting instead
_TENS = 10 ** np.arange(1, _INT_DIGITS, dtype=np.int64)
_HIDDEN_STYLE = 2 * _INT_DIGITS  # the mask row of a number that is not written


def _words(texts: list[str]) -> np.ndarray:
    """Four-character ASCII strings as native uint32 words (the byte order cancels out:
    rows are viewed back as bytes in the same order)."""
    return np.frombuffer("".join(texts).encode("ascii"), dtype=np.uint8).reshape(-1, 4).copy().view(np.uint32).ravel()


_HIGH_WORDS = _words([f"{sign}{n:03d}" for sign in "+-" for n in range(1000)])
_LOW_WORDS = _words([f"{n:04d}" for n in range(10000)])
_FRACTION_WORDS: dict[str, np.ndarray] = {}


def _fraction_words(separator: str) -> np.ndarray:
    if separator not in _FRACTION_WORDS:
        _FRACTION_WORDS[separator] = _words([f".{n:02d}{separator or ' '}" for n in range(100)])
    return _FRACTION_WORDS[separator]


def _number_masks(separator: bool) -> np.ndarray:
    """Which of a number's 12 bytes are shown, as three words of 0/1 bytes, by style =
    digits - 1 + 7 * negative; the last style hides all."""
    masks = np.zeros((_HIDDEN_STYLE + 1, 12), dtype=np.uint8)
    for negative in (0, 1):
        for digits in range(1, _INT_DIGITS + 1):
            row = masks[digits - 1 + _INT_DIGITS * negative]
            row[0] = negative
            row[1 + _INT_DIGITS - digits:11] = 1
            row[11] = separator
    return masks.view(np.uint32)


_NUMBER_MASKS = {False: _number_masks(False), True: _number_masks(True)}


def _number(values: np.ndarray, separator: str = "", keep: np.ndarray | None = None):
    """(words, shown) of `values` written like '%.2f' (no '-0.00'), then `separator`."""
    hundredths = np.rint(values * 100.0).astype(np.int64)
    negative = hundredths < 0
    whole, fraction = np.divmod(np.abs(hundredths), 100)
    high, low = np.divmod(whole, 10000)
    words = np.empty((len(values), 3), dtype=np.uint32)
    words[:, 0] = _HIGH_WORDS[high + 1000 * negative]
    words[:, 1] = _LOW_WORDS[low]
    words[:, 2] = _fraction_words(separator)[fraction]
    style = np.searchsorted(_TENS, whole, side="right") + _INT_DIGITS * negative
    if keep is not None:
        style[~keep] = _HIDDEN_STYLE
    return words, _NUMBER_MASKS[bool(separator)][style]


def _literal(text: str):
    """(words, shown) of a fixed text, padded to whole words."""
    padded = text + " " * (-len(text) % 4)
    return _words([padded]), (np.arange(len(padded)) < len(text)).astype(np.uint8).view(np.uint32)


def _rows(count: int, blocks) -> tuple[np.ndarray, np.ndarray]:
    """(chars, shown) of `count` rows made of (words, shown words) blocks, side by side."""
    words = np.concatenate([np.broadcast_to(block[0], (count, block[0].shape[-1])) for block in blocks], axis=1)
    shown = np.concatenate([np.broadcast_to(block[1], (count, block[1].shape[-1])) for block in blocks], axis=1)
    return words.view(np.uint8), shown.view(np.bool_)


def _row_lengths(shown: np.ndarray) -> np.ndarray:
    """Shown characters per row, summed four at a time: each uint32 word of the 0/1 mask
    bytes adds into four byte lanes that cannot carry (rows are far under 255 words)."""
    total = shown.view(np.uint32).sum(axis=1, dtype=np.uint32)
    return (total & 0xFF) + ((total >> 8) & 0xFF) + ((total >> 16) & 0xFF) + (total >> 24)


def _formattable(values: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(values)) and np.all(np.abs(values) * 100.0 < _LIMIT - 1))


_TEMPLATES = {MOVE: "M%.2f %.2f", LINE: "L%.2f %.2f", CLOSE: "Z"}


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


# Command letters by code (MOVE, LINE, CUBIC, CLOSE), then the space that continues a cubic segment.
_PREFIX_WORDS = _words(["M   ", "L   ", "C   ", "Z   ", "    "])
_PREFIX_SHOWN = _literal("M")[1]
_CONTINUED = len(_PREFIX_WORDS) - 1


def _path_rows(vertices: np.ndarray, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(chars, shown) of path data, one row per code: its command letter (a space where a
    cubic segment continues) and its point, if it has one."""
    prefix = codes.astype(np.intp)
    prefix[(codes == CUBIC) & ~segment_starts(codes)] = _CONTINUED
    has_point = codes != CLOSE
    return _rows(len(codes), [(_PREFIX_WORDS[prefix][:, None], _PREFIX_SHOWN),
                              _number(vertices[:, 0], " ", has_point), _number(vertices[:, 1], "", has_point)])


def path_d(vertices: np.ndarray, codes: np.ndarray) -> str:
    """SVG path data for vertices/codes, formatted in one pass."""
    return batched_path_d([(vertices, codes)])[0]


def batched_path_d(paths: list[tuple[np.ndarray, np.ndarray]]) -> list[str]:
    """Path data for many paths, formatted in one numpy pass over all their vertices and
    sliced per path: formatting each small path alone costs ~40 numpy calls, which made up
    most of a frame's SVG time for hundreds of brush pieces, puffs or flames."""
    return _batched([(vertices, np.asarray(codes)) for vertices, codes in paths], lambda v, c: v,
                    _path_rows, _path_d_python)


def _circles_python(centers: np.ndarray, radii: np.ndarray) -> str:
    x, y, r = centers[:, 0], centers[:, 1], radii
    values = np.stack([x + r, y, r, r, x - r, y, r, r, x + r, y], axis=-1)
    template = "M%.2f %.2fA%.2f %.2f 0 1 1 %.2f %.2fA%.2f %.2f 0 1 1 %.2f %.2fZ" * len(centers)
    return template % tuple(values.ravel().tolist())


def _circle_rows(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x, y, r = centers[:, 0], centers[:, 1], radii
    right, left = _number(x + r, " "), _number(x - r, " ")
    y_arc, y_end, radius = _number(y, "A"), _number(y, "Z"), _number(r, " ")
    arc = _literal("0 1 1 ")
    return _rows(len(centers), [_literal("M"), right, y_arc, radius, radius, arc, left, y_arc, radius, radius, arc,
                                right, y_end])


def circles_d(centers: np.ndarray, radii: np.ndarray) -> str:
    """Path data for many circles: two half-circle arcs each."""
    return batched_circles_d([(centers, radii)])[0]


def batched_circles_d(batches: list[tuple[np.ndarray, np.ndarray]]) -> list[str]:
    """Path data for many batches of circles (one per dot color), formatted in one pass."""
    return _batched(batches, lambda c, r: np.concatenate([c[:, 0] + r, c[:, 0] - r, c[:, 1], r]),
                    _circle_rows, _circles_python)


def _batched(items: list, numbers, rows, python) -> list[str]:
    """Format every item's rows (path codes, circles) in one numpy pass and slice the text
    per item; items with huge or non-finite numbers take Python's formatting alone."""
    results = [""] * len(items)
    chosen = [k for k, item in enumerate(items) if len(item[1])]
    if not chosen:
        return results
    formattable = _formattable(np.concatenate([numbers(*items[k]) for k in chosen]))
    if not formattable:
        fast = [k for k in chosen if _formattable(numbers(*items[k]))]
        for k in set(chosen) - set(fast):
            results[k] = python(*items[k])
        chosen = fast
        if not chosen:
            return results
    chars, shown = rows(*(np.concatenate([items[k][part] for k in chosen]) for part in (0, 1)))
    text = chars[shown].tobytes().decode("ascii")
    row_ends = np.cumsum(_row_lengths(shown))
    ends = row_ends[np.cumsum([len(items[k][1]) for k in chosen]) - 1].tolist()
    for k, begin, end in zip(chosen, [0] + ends[:-1], ends):
        results[k] = text[begin:end]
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

    def __init__(self, frame: Frame):
        self.frame = frame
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
        path_data = batched_path_d(self.paths + self.clips)
        self.clip_data = path_data[len(self.paths):]
        data = {_PATH_SLOT: iter(path_data[:len(self.paths)]), _CIRCLES_SLOT: iter(batched_circles_d(self.circles))}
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


def svg_text(frame: Frame) -> str:
    return '<?xml version="1.0" encoding="utf-8" ?>\n' + SvgRenderer(frame).document() + "\n"


def svg_bytes(frame: Frame) -> bytes:
    return svg_text(frame).encode("utf-8")
