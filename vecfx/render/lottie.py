"""Frames baked into a Lottie animation (JSON, bodymovin 5.x schema), as bytes.

Each frame becomes one shape layer shown for exactly that frame (`ip` = k, `op` = k + 1),
so any player shows the render frame by frame. The display list maps directly:
- a Path's subpaths become Lottie Bézier shapes (`sh`): a cubic segment's control points
  become the out-tangent of its start and the in-tangent of its end (relative to the
  vertex), straight segments have zero tangents, a CLOSE closes the shape; one fill
  (`fl`, nonzero rule) and/or stroke (`st`, caps, joins, dashes) styles all of them;
  gradients become `gf`/`gs`;
- Dots become ellipses (`el`) with one fill per color;
- Groups become Lottie groups (`gr`) with their opacity. Transforms are baked into the
  coordinates (an affine map takes Béziers to Béziers exactly; stroke widths and dot
  radii scale by the square root of the determinant), as Lottie has no matrix transform;
- the background is a rectangle at the bottom of each frame layer (none if transparent);
  a frame's view scales and moves the drawing into the w x h of the document;
- a group's clip (a holdout) is dropped, with one warning per export: Lottie clips only
  whole layers, through masks that lottie-web's renderers do not combine alike
  (docs/limits.md, "Lottie").
Colors are RGBA floats; opacity is 0–100. Lottie lists shapes top first, so drawing order
is reversed on the way out. Group opacity in Lottie multiplies into each child rather than
compositing the group first: overlapping children of a translucent group look slightly
different than in SVG or PDF.

The document is written a frame layer at a time (`document_chunks`), so a long
animation costs the memory of one frame, not of all of them.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Iterator

import numpy as np
from numpy.typing import ArrayLike

from ..display import CLOSE, LINE, MOVE, Color, Frame, Group, LinearGradient, Path, segment_starts
from .base import Renderer, circle_subpaths, shown_background, view_matrix

IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
_CAPS = {"butt": 1, "round": 2, "square": 3}
_JOINS = {"miter": 1, "round": 2, "bevel": 3}
_DIGITS = 3


def _static(value):
    return {"a": 0, "k": value}


def _round(values) -> list:
    return np.round(np.asarray(values, dtype=np.float64), _DIGITS).tolist()


def _compose(outer, inner):
    a, b, c, d, e, f = outer
    a2, b2, c2, d2, e2, f2 = inner
    return (a * a2 + c * b2, b * a2 + d * b2, a * c2 + c * d2, b * c2 + d * d2,
            a * e2 + c * f2 + e, b * e2 + d * f2 + f)


def _apply(matrix, points: ArrayLike) -> np.ndarray:
    a, b, c, d, e, f = matrix
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.stack([a * points[:, 0] + c * points[:, 1] + e, b * points[:, 0] + d * points[:, 1] + f], axis=-1)


def _linear_scale(matrix) -> float:
    a, b, c, d, _, _ = matrix
    return math.sqrt(abs(a * d - b * c))


def _group_transform(opacity: float = 1.0) -> dict:
    return {"ty": "tr", "a": _static([0, 0]), "p": _static([0, 0]), "s": _static([100, 100]),
            "r": _static(0), "o": _static(round(100 * opacity, _DIGITS)), "sk": _static(0), "sa": _static(0)}


def _gradient(paint, matrix) -> dict:
    stops = paint.stops
    colors = [v for offset, color in stops for v in (offset, *color.rgba[:3])]
    alphas = [v for offset, color in stops for v in (offset, color.rgba[3])]
    if isinstance(paint, LinearGradient):
        start, end = _apply(matrix, [paint.start, paint.end])
        kind = 1
    else:
        center = np.asarray(paint.center, dtype=np.float64)
        start, end = _apply(matrix, [center, center + (paint.radius, 0.0)])
        kind = 2
    return {"t": kind, "s": _static(_round(start)), "e": _static(_round(end)),
            "g": {"p": len(stops), "k": _static(_round(colors + alphas))}}


def _fill(paint, matrix) -> dict:
    if isinstance(paint, Color):
        return {"ty": "fl", "c": _static(_round([*paint.rgba[:3], 1.0])), "o": _static(round(100 * paint.rgba[3], 2)),
                "r": 1}
    return {"ty": "gf", **_gradient(paint, matrix), "o": _static(100), "r": 1}


def _stroke(stroke, matrix) -> dict:
    style = {"w": _static(round(stroke.width * _linear_scale(matrix), _DIGITS)), "lc": _CAPS[stroke.cap],
             "lj": _JOINS[stroke.join], "ml": 4}
    if stroke.dash:
        scale = _linear_scale(matrix)
        style["d"] = [{"n": "d" if k % 2 == 0 else "g", "nm": "dash" if k % 2 == 0 else "gap",
                       "v": _static(round(length * scale, _DIGITS))} for k, length in enumerate(stroke.dash)]
    if isinstance(stroke.paint, Color):
        color = stroke.paint.rgba
        return {"ty": "st", "c": _static(_round([*color[:3], 1.0])), "o": _static(round(100 * color[3], 2)), **style}
    return {"ty": "gs", **_gradient(stroke.paint, matrix), "o": _static(100), **style}


def _same_point(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise numpy.allclose(a, b)."""
    return np.all(np.abs(a - b) <= 1e-8 + 1e-5 * np.abs(b), axis=-1)


def bezier_shapes(vertices: np.ndarray, codes: np.ndarray) -> list[dict]:
    """Lottie shape data ({"c", "v", "i", "o"}) for each subpath of a display-list path
    (which starts with MOVE): knots with in- and out-tangents relative to them.

    Built for all subpaths at once: knots are the MOVE and LINE points, the end point of
    each cubic segment and, on CLOSE, the start point if the path is not back there yet.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    codes = np.asarray(codes)
    if len(codes) == 0:
        return []
    subpath = np.cumsum(codes == MOVE) - 1
    cubic_end = np.zeros(len(codes), dtype=bool)
    cubic_end[np.flatnonzero(segment_starts(codes)) + 2] = True
    plain = (codes == MOVE) | (codes == LINE) | cubic_end
    # A CLOSE adds a knot where it does not end on the last knot before it (for a CLOSE
    # right after another, that is where the first one ended).
    last_knot = np.maximum.accumulate(np.where(plain, np.arange(len(codes)), 0))
    closing = codes == CLOSE
    after_close = np.flatnonzero(closing[1:] & closing[:-1]) + 1
    last_knot[after_close] = after_close - 1
    closing[closing] = ~_same_point(vertices[closing], vertices[last_knot[closing]])
    rows = np.flatnonzero(plain | closing)
    knots = vertices[rows]
    ins = np.where(cubic_end[rows][:, None], vertices[rows - 1] - knots, 0.0)
    outs = np.zeros_like(knots)
    # The out-tangent of a knot followed by a cubic segment points to that segment's first control.
    followed = np.flatnonzero(cubic_end[rows[1:]])
    outs[followed] = vertices[rows[followed + 1] - 2] - knots[followed]
    owner = subpath[rows]
    closed = np.zeros(subpath[-1] + 1, dtype=bool)
    closed[subpath[codes == CLOSE]] = True
    starts = np.searchsorted(owner, np.arange(len(closed)))
    ends = np.append(starts[1:], len(rows))
    # A closed subpath whose last knot is its first: one knot, taking the last in-tangent.
    merge = closed & (ends - starts > 1)
    merge[merge] = _same_point(knots[ends[merge] - 1], knots[starts[merge]])
    ins[starts[merge]] = ins[ends[merge] - 1]
    keep = np.ones(len(rows), dtype=bool)
    keep[ends[merge] - 1] = False
    kept_before = np.concatenate([[0], np.cumsum(keep)])
    starts, ends = kept_before[starts], kept_before[ends]
    v, i, o = (_round(values[keep]) for values in (knots, ins, outs))
    return [{"c": bool(closed[k]), "v": v[start:end], "i": i[start:end], "o": o[start:end]}
            for k, (start, end) in enumerate(zip(starts.tolist(), ends.tolist())) if end > start]


def _path_items(path: Path, matrix) -> list[dict]:
    if len(path.codes) == 0 or (path.fill is None and path.stroke is None):
        return []
    vertices = _apply(matrix, path.vertices)
    items = [{"ty": "sh", "nm": path.name, "ks": _static(shape)} for shape in bezier_shapes(vertices, path.codes)]
    if path.stroke is not None:
        items.append(_stroke(path.stroke, matrix))     # listed first: drawn above the fill
    if path.fill is not None:
        items.append(_fill(path.fill, matrix))
    return [{"ty": "gr", "nm": path.name, "it": items + [_group_transform()]}]


class HoldoutsDropped(UserWarning):
    """A Lottie export drew clipped groups unclipped."""


class LottieRenderer(Renderer):
    """Lottie shape items; the state is (transform so far, the item list to append to).
    Transforms are baked into coordinates; a group's items are reversed when it closes,
    since Lottie lists shapes top first. A group's clip is left out (counted in
    `dropped_clips`): Lottie shape groups cannot be clipped."""

    skips_invisible_groups = True

    def __init__(self):
        self.dropped_clips = 0

    def begin_group(self, group: Group, state) -> tuple:
        matrix, items = state
        self.dropped_clips += group.clip is not None
        children: list = []
        items.append({"ty": "gr", "nm": group.name, "it": children})
        return (matrix if group.transform is None else _compose(matrix, tuple(group.transform))), children

    def end_group(self, group: Group, state) -> None:
        _, children = state
        children.reverse()
        children.append(_group_transform(group.opacity))

    def draw_path(self, path: Path, state) -> None:
        matrix, items = state
        items.extend(_path_items(path, matrix))

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, state) -> None:
        """Ellipse shapes (`el`) where the transform keeps circles round; otherwise the
        four-Bézier circles of all dots converted in one pass. One group and fill."""
        matrix, items = state
        a, b, c, d, _, _ = matrix
        if abs(b) < 1e-12 and abs(c) < 1e-12 and abs(a - d) < 1e-12:
            placed, sizes = _round(_apply(matrix, centers)), _round(2 * radii * abs(a))
            shapes = [{"ty": "el", "p": _static(p), "s": _static([s, s])} for p, s in zip(placed, sizes)]
        else:
            vertices, codes = circle_subpaths(centers, radii)
            shapes = [{"ty": "sh", "ks": _static(shape)} for shape in bezier_shapes(_apply(matrix, vertices), codes)]
        items.append({"ty": "gr", "nm": name, "it": shapes + [_fill(paint, matrix), _group_transform()]})


def node_items(node, matrix=IDENTITY, renderer: LottieRenderer | None = None) -> list[dict]:
    """Lottie shape items for a display-list node (top first)."""
    items: list[dict] = []
    (renderer or LottieRenderer()).draw(node, (matrix, items))
    items.reverse()
    return items


def _frame_layer(frame, position: int, renderer: LottieRenderer) -> dict:
    shapes = node_items(frame.root, view_matrix(frame), renderer)
    background = shown_background(frame)
    if background is not None:
        shapes.append({"ty": "gr", "nm": "background", "it": [
            {"ty": "rc", "p": _static([frame.width / 2, frame.height / 2]), "s": _static([frame.width, frame.height]),
             "r": _static(0)}, _fill(background, IDENTITY), _group_transform()]})
    return {"ddd": 0, "ind": position + 1, "ty": 4, "nm": f"frame {frame.index}", "sr": 1, "ao": 0, "bm": 0,
            "ip": position, "op": position + 1, "st": 0,
            "ks": {"a": _static([0, 0, 0]), "p": _static([0, 0, 0]), "s": _static([100, 100, 100]),
                   "r": _static(0), "o": _static(100)},
            "shapes": shapes}


def _dumps(data) -> str:
    return json.dumps(data, separators=(",", ":"), allow_nan=False)


def _document(width: int, height: int, count: int, fps: float, name: str, layers: list, first_index: int) -> dict:
    return {"v": "5.7.0", "nm": name, "fr": fps, "ip": 0, "op": count, "w": width, "h": height, "ddd": 0,
            "assets": [], "markers": [], "layers": layers, "meta": {"g": "vecfx", "first_frame": first_index}}


# Where the layers go in a document dumped without any (names are escaped: no string
# holds this text with bare quotes).
_NO_LAYERS = '"layers":[]'


def _around_layers(width: int, height: int, count: int, fps: float, name: str, first_index: int) -> tuple[str, str]:
    """The document's text before and after its layers (without the brackets' insides)."""
    before, _, after = _dumps(_document(width, height, count, fps, name, [], first_index)).partition(_NO_LAYERS)
    return before + '"layers":[', "]" + after


def document_chunks(frame_at: Callable[[int], Frame], count: int, fps: float, name: str = "vecfx") -> Iterator[bytes]:
    """A Lottie animation showing frames `frame_at(0)`, ..., `frame_at(count - 1)` (count
    at least 1) one per frame, as UTF-8 JSON text in pieces: each frame is drawn once,
    when its layer is written, and dropped.

    Lottie lists layers top first, so the last frame comes first; the size comes from it
    (a scene's frames share one), the first frame's index from the last layer drawn.
    """
    frame = frame_at(count - 1)
    renderer = LottieRenderer()
    yield _around_layers(frame.width, frame.height, count, fps, name, 0)[0].encode("utf-8")
    for position in range(count - 1, -1, -1):
        if position < count - 1:
            frame = frame_at(position)
        warned = renderer.dropped_clips > 0
        yield (("," if position < count - 1 else "") + _dumps(_frame_layer(frame, position, renderer))).encode("utf-8")
        if renderer.dropped_clips and not warned:
            _warn_holdouts_dropped(frame.index)
    yield _around_layers(frame.width, frame.height, count, fps, name, frame.index)[1].encode("utf-8")


def _warn_holdouts_dropped(index: int) -> None:
    warnings.warn(HoldoutsDropped(
        f"frame {index} has clipped groups (holdouts): Lottie can clip only whole layers, so this export "
        f"draws them unclipped and what nearer props hide shows through (docs/limits.md, \"Lottie\"); "
        f"use SVG, PDF or PNG frames for holdouts"), stacklevel=3)


def frames_document(frames: list[Frame], fps: float, name: str = "vecfx") -> dict:
    """The Lottie animation of display-list `frames` (a non-empty list), parsed."""
    return json.loads(b"".join(document_chunks(frames.__getitem__, len(frames), fps, name)))
