"""The JSON display list (docs/architecture.md, "Public contracts"): the public interchange for design pipelines.

Written by a renderer on the backend contract whose state is the list a node's form is
appended to; `vecfx.display.frame_from_json` reads it back.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..display import JSON_VERSION, Color, Dots, Frame, Group, LinearGradient, Path, Stroke
from .base import Renderer, distinct_colors, key_hex, shown_background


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


def _path_to_json(path: Path) -> dict:
    return _depth_to_json(path, {"type": "path", "name": path.name, "vertices": path.vertices.tolist(),
                                 "codes": path.codes.tolist(), "fill": _paint_to_json(path.fill),
                                 "stroke": _stroke_to_json(path.stroke)})


class JsonRenderer(Renderer):
    """Each node's JSON form appended to its parent's `children` list (the state).
    Fields added to the form after version 1 (a group's clip, a leaf's depth, the
    frame's view) are written only when set, so frames without them keep their bytes."""

    def begin_group(self, group: Group, siblings: list) -> list:
        children: list = []
        form = {"type": "group", "name": group.name, "opacity": float(group.opacity),
                "transform": None if group.transform is None else [float(v) for v in group.transform],
                "children": children}
        if group.clip is not None:
            form["clip"] = _path_to_json(group.clip)
        siblings.append(form)
        return children

    def end_group(self, group: Group, children: list) -> None:
        pass

    def draw_path(self, path: Path, siblings: list) -> None:
        siblings.append(_path_to_json(path))

    def draw_dots(self, dots: Dots, siblings: list) -> None:
        fill = _hex_colors(dots.fill) if isinstance(dots.fill, np.ndarray) else _paint_to_json(dots.fill)
        siblings.append(_depth_to_json(dots, {"type": "dots", "name": dots.name, "centers": dots.centers.tolist(),
                                              "radii": np.asarray(dots.radii).tolist(), "fill": fill}))


def frame_to_json(frame: Frame) -> dict:
    """The frame's JSON form (plain lists and dicts, ready for json.dumps)."""
    top: list = []
    JsonRenderer().draw(frame.root, top)
    background = shown_background(frame)
    form: dict[str, Any] = {"vecfx": JSON_VERSION, "width": frame.width, "height": frame.height,
                            "frame": frame.index, "time": frame.time,
                            "background": None if background is None else background.hex()}
    if frame.view is not None:
        form["view"] = [float(v) for v in frame.view]
    form["root"] = top[0]
    return form


def json_bytes(frame: Frame) -> bytes:
    return (json.dumps(frame_to_json(frame), separators=(",", ":"), allow_nan=False) + "\n").encode("utf-8")
