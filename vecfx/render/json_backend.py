"""The JSON display list (docs/architecture.md, "Public contracts"): the public interchange for design pipelines.

Written by a renderer on the backend contract whose state is the list a node's form is
appended to; `vecfx.display.frame_from_json` reads it back (this version and the first).

Version 2 writes the bulk of a frame, its points, as TopoJSON writes arcs: quantised to
a grid of `precision` pixels (the document's "precision") and delta-encoded, so that a
coordinate costs a few digits rather than seventeen. A path's `vertices` and a dots
node's `centers` are one flat list of whole numbers [dx0, dy0, dx1, dy1, ...], each
point's grid position less the one before it (the first's less (0, 0)): the points are
the running sums times the precision. `radii` are whole numbers of the grid too; a
path's `codes` are one string of digits ("0222223"). Everything else (paints, strokes,
transforms, depth) is written as in version 1. The numbers are formatted in one numpy
pass for the whole frame (number_text) and put in place of placeholders in the text
json.dumps writes.
"""

from __future__ import annotations

import json
import re
from typing import Any

import numpy as np

from ..display import JSON_VERSION, Color, Dots, Frame, Group, LinearGradient, Path, Stroke
from .base import Renderer, distinct_colors, key_hex, shown_background
from .number_text import (
    LIMIT,
    PRECISION,
    PRECISIONS,
    decimals_of,
    formattable,
    grid_units,
    item_texts,
    numbers,
    rows_text,
)


def _paint_to_json(paint):
    if paint is None:
        return None
    if isinstance(paint, Color):
        return paint.hex()
    stops = [[float(offset), color.hex()] for offset, color in paint.stops]
    if isinstance(paint, LinearGradient):
        return {"type": "linear", "start": list(map(float, paint.start)),
                "end": list(map(float, paint.end)), "stops": stops}
    return {"type": "radial", "center": list(map(float, paint.center)),
            "radius": float(paint.radius), "stops": stops}


def _stroke_to_json(stroke: Stroke | None):
    if stroke is None:
        return None
    return {"paint": _paint_to_json(stroke.paint), "width": float(stroke.width),
            "cap": stroke.cap, "join": stroke.join,
            "dash": None if stroke.dash is None else [float(d) for d in stroke.dash]}


def _hex_colors(rgba: np.ndarray) -> list[str]:
    """'#rrggbbaa' per row of an (N, 4) array, formatting each distinct color once."""
    keys, _, inverse = distinct_colors(rgba)
    names = np.array([key_hex(key) for key in keys.tolist()], dtype=object)
    return names[inverse].tolist()


def _depth_to_json(leaf, form: dict) -> dict:
    """`form` with the leaf's camera depth (a number, or one per mark) when it has one:
    screen-space leaves are written as before depth existed."""
    if leaf.depth is not None:
        form["depth"] = leaf.depth if isinstance(leaf.depth, float) else leaf.depth.tolist()
    return form


# A placeholder is the value of one of these keys; every quote inside a string json.dumps
# writes is escaped, so the pattern can only match a key of the form and its value.
_PLACEHOLDER = re.compile(r'"(vertices|centers|radii)":"@(\d+)"')


class JsonRenderer(Renderer):
    """Each node's JSON form appended to its parent's `children` list (the state), its
    numbers on the grid left as placeholders for one formatting pass (`numbers`).
    Optional fields (a group's clip, a leaf's depth, the frame's view) are written only
    when set."""

    def __init__(self, precision: float = PRECISION):
        self.decimals = decimals_of(precision)
        self.units: list[np.ndarray] = []

    def placeholder(self, values: np.ndarray, what: str, leaf) -> str:
        """A placeholder for `values` (pixels) written as whole numbers of the grid;
        ValueError for numbers JSON cannot hold (not finite, or beyond ±LIMIT)."""
        if not formattable(values):
            raise ValueError(f"{type(leaf).__name__} {leaf.name!r}: {what} must be finite and within "
                             f"±{LIMIT:g} px to be written as JSON")
        self.units.append(grid_units(values, self.decimals).ravel())
        return f"@{len(self.units) - 1}"

    def points(self, points: np.ndarray, what: str, leaf) -> str:
        """A placeholder for points as the differences of their grid positions."""
        placeholder = self.placeholder(points, what, leaf)
        positions = self.units[-1].reshape(-1, 2)
        self.units[-1] = np.diff(positions, axis=0, prepend=np.zeros((1, 2), dtype=np.int64)).ravel()
        return placeholder

    def path_form(self, path: Path) -> dict:
        codes = (path.codes + ord("0")).tobytes().decode("ascii")
        return _depth_to_json(path, {"type": "path", "name": path.name,
                                     "vertices": self.points(path.vertices, "vertices", path), "codes": codes,
                                     "fill": _paint_to_json(path.fill), "stroke": _stroke_to_json(path.stroke)})

    def begin_group(self, group: Group, siblings: list) -> list:
        children: list = []
        form = {"type": "group", "name": group.name, "opacity": float(group.opacity),
                "transform": None if group.transform is None else [float(v) for v in group.transform],
                "children": children}
        if group.clip is not None:
            form["clip"] = self.path_form(group.clip)
        siblings.append(form)
        return children

    def end_group(self, group: Group, children: list) -> None:
        pass

    def draw_path(self, path: Path, siblings: list) -> None:
        siblings.append(self.path_form(path))

    def draw_dots(self, dots: Dots, siblings: list) -> None:
        fill = _hex_colors(dots.fill) if isinstance(dots.fill, np.ndarray) else _paint_to_json(dots.fill)
        siblings.append(_depth_to_json(dots, {"type": "dots", "name": dots.name,
                                              "centers": self.points(dots.centers, "centers", dots),
                                              "radii": self.placeholder(np.asarray(dots.radii), "radii", dots),
                                              "fill": fill}))

    def numbers(self) -> list[str]:
        """The text of every placeholder's numbers, formatted in one pass."""
        counts = [len(units) for units in self.units]
        if not sum(counts):
            return [""] * len(counts)
        units = np.concatenate(self.units)
        prefix = np.full(len(units), ord(","), dtype=np.uint8)
        starts = np.cumsum([0] + counts[:-1])
        prefix[starts[starts < len(units)]] = 0
        text, lengths = rows_text(len(units), [numbers(units, 0, prefix, leading_zero=True)])
        return item_texts(text, lengths, counts)


def _form(frame: Frame, renderer: JsonRenderer) -> dict[str, Any]:
    top: list = []
    renderer.draw(frame.root, top)
    background = shown_background(frame)
    form: dict[str, Any] = {"vecfx": JSON_VERSION, "precision": PRECISIONS[renderer.decimals], "width": frame.width,
                            "height": frame.height, "frame": frame.index, "time": frame.time,
                            "background": None if background is None else background.hex()}
    if frame.view is not None:
        form["view"] = [float(v) for v in frame.view]
    form["root"] = top[0]
    return form


def json_text(frame: Frame, precision: float = PRECISION) -> str:
    """The frame's JSON document, points on a grid of `precision` pixels (one of
    number_text.PRECISIONS; ValueError otherwise)."""
    renderer = JsonRenderer(precision)
    text = json.dumps(_form(frame, renderer), separators=(",", ":"), allow_nan=False)
    values = renderer.numbers()
    return _PLACEHOLDER.sub(lambda match: f'"{match[1]}":[{values[int(match[2])]}]', text) + "\n"


def json_bytes(frame: Frame, precision: float = PRECISION) -> bytes:
    return json_text(frame, precision).encode("utf-8")


def frame_to_json(frame: Frame, precision: float = PRECISION) -> dict:
    """The frame's JSON form (plain lists and dicts), as json_bytes writes it."""
    return json.loads(json_text(frame, precision))
