"""The display list: immutable, typed nodes that effects return and backends draw.

Geometry is numpy arrays (read-only once inside a node); y points down; units are the
frame's nominal pixels. Path codes follow matplotlib's idea, limited to what SVG, PDF
and Cairo all draw natively (docs/architecture.md, "The display list").
"""

from __future__ import annotations

import json
import re
import unicodedata
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

MOVE, LINE, CUBIC, CLOSE = 0, 1, 2, 3
JSON_VERSION = 2
JSON_VERSIONS = (1, 2)         # what frame_from_json reads


class ColorError(ValueError):
    """A colour string or tuple that is not one of the accepted forms."""


_NAMED_COLORS = {
    "black": "#000000", "white": "#ffffff", "red": "#ff0000", "green": "#008000",
    "blue": "#0000ff", "yellow": "#ffff00", "orange": "#ffa500", "grey": "#808080",
    "gray": "#808080", "lightblue": "#add8e6", "darkblue": "#00008b", "navy": "#000080",
    "skyblue": "#87ceeb", "brown": "#a52a2a", "transparent": "#00000000",
}
_HEX = re.compile(r"^#([0-9a-fA-F]{3}|[0-9a-fA-F]{6}|[0-9a-fA-F]{8})$")


@dataclass(frozen=True)
class Color:
    """RGBA colour, each channel a float in [0, 1]."""

    r: float
    g: float
    b: float
    a: float = 1.0

    def __post_init__(self):
        for channel in (self.r, self.g, self.b, self.a):
            if not (0.0 <= channel <= 1.0):
                raise ColorError(f"colour channels must lie in [0, 1], got {self.rgba}")

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        return (self.r, self.g, self.b, self.a)

    @staticmethod
    def parse(value: Any) -> Color:
        """A Color from '#rgb', '#rrggbb', '#rrggbbaa', a known name, an RGB(A) tuple or a Color."""
        if isinstance(value, Color):
            return value
        if isinstance(value, str):
            text = _NAMED_COLORS.get(value.strip().lower(), value.strip())
            match = _HEX.match(text)
            if not match:
                names = ", ".join(sorted(_NAMED_COLORS))
                raise ColorError(
                    f"{value!r} is not a colour: use #rgb, #rrggbb, #rrggbbaa or one of {names}")
            digits = match.group(1)
            if len(digits) == 3:
                digits = "".join(c * 2 for c in digits)
            channels = [int(digits[i:i + 2], 16) / 255.0 for i in range(0, len(digits), 2)]
            return Color(*channels)
        if isinstance(value, (tuple, list, np.ndarray)) and len(value) in (3, 4):
            try:
                return Color(*(float(c) for c in value))
            except (TypeError, ValueError) as error:
                raise ColorError(f"{value!r} is not an RGB(A) colour: {error}") from None
        raise ColorError(f"{value!r} is not a colour")

    def hex(self) -> str:
        """'#rrggbbaa'."""
        return "#" + "".join(f"{round(c * 255):02x}" for c in self.rgba)

    def hex_rgb(self) -> str:
        """'#rrggbb' (opacity written separately, as compositing tools expect)."""
        return "#" + "".join(f"{round(c * 255):02x}" for c in self.rgba[:3])

    def mix(self, other: Color, amount: float) -> Color:
        """Linear blend: amount 0 gives self, 1 gives other."""
        amount = min(1.0, max(0.0, float(amount)))
        return Color(*(min(1.0, max(0.0, a + (b - a) * amount)) for a, b in zip(self.rgba, other.rgba)))

    def with_alpha(self, alpha: float) -> Color:
        return Color(self.r, self.g, self.b, float(min(1.0, max(0.0, alpha))))


@dataclass(frozen=True)
class LinearGradient:
    start: tuple[float, float]
    end: tuple[float, float]
    stops: tuple[tuple[float, Color], ...]


@dataclass(frozen=True)
class RadialGradient:
    center: tuple[float, float]
    radius: float
    stops: tuple[tuple[float, Color], ...]


Paint = Color | LinearGradient | RadialGradient


@dataclass(frozen=True)
class Stroke:
    paint: Paint
    width: float = 1.0
    cap: str = "round"      # butt | round | square
    join: str = "round"     # miter | round | bevel
    dash: tuple[float, ...] | None = None


def _frozen_array(values, dtype, shape_tail: tuple[int, ...], what: str) -> np.ndarray:
    array = np.array(values, dtype=dtype, copy=True)
    if array.size == 0:
        array = array.reshape((0,) + shape_tail)
    if array.shape[1:] != shape_tail:
        raise ValueError(f"{what} must have shape (N, {', '.join(map(str, shape_tail))}), "
                         f"got {array.shape}")
    array.setflags(write=False)
    return array


class _Leaf:
    """What Path and Dots share as display-list leaves.

    `depth` is the camera depth of a world-space leaf (world units along the view axis):
    one number for the whole leaf, or one per mark (per subpath of a Path, per dot of
    Dots) where a leaf gathers many separate marks; None in screen space. The scene
    uses it to hide what is behind nearer props.
    """

    def walk(self) -> Iterator[Any]:
        """This leaf alone (as Group.walk yields every node below a group)."""
        yield self


@dataclass(frozen=True, eq=False)
class Path(_Leaf):
    """One or several subpaths; CUBIC codes come in threes (two controls and an end)."""

    name: str
    vertices: np.ndarray
    codes: np.ndarray
    fill: Paint | None = None
    stroke: Stroke | None = None
    depth: float | np.ndarray | None = None

    def __post_init__(self):
        vertices = _frozen_array(self.vertices, np.float64, (2,), "Path vertices")
        codes = np.array(self.codes, dtype=np.uint8)
        codes.setflags(write=False)
        if codes.shape != (len(vertices),):
            raise ValueError(f"Path {self.name!r}: {len(codes)} codes for {len(vertices)} vertices")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "codes", codes)
        _set_depth(self, int(np.count_nonzero(codes == MOVE)), "subpaths", len(codes) == 0 or codes[0] == MOVE)


@dataclass(frozen=True, eq=False)
class Dots(_Leaf):
    """Many filled circles as one node: `fill` is one Paint or an (N, 4) RGBA array."""

    name: str
    centers: np.ndarray
    radii: np.ndarray | float
    fill: Paint | np.ndarray = field(default_factory=lambda: Color(1, 1, 1, 1))
    depth: float | np.ndarray | None = None

    def __post_init__(self):
        centers = _frozen_array(self.centers, np.float64, (2,), "Dots centers")
        radii = np.broadcast_to(np.asarray(self.radii, dtype=np.float64), (len(centers),)).copy()
        radii.setflags(write=False)
        object.__setattr__(self, "centers", centers)
        object.__setattr__(self, "radii", radii)
        if not isinstance(self.fill, (Color, LinearGradient, RadialGradient)):
            colors = _frozen_array(self.fill, np.float64, (4,), "Dots colours")
            if len(colors) != len(centers):
                raise ValueError(f"Dots {self.name!r}: {len(colors)} colours for {len(centers)} dots")
            object.__setattr__(self, "fill", colors)
        _set_depth(self, len(centers), "dots")


def _set_depth(leaf, marks: int, what: str, starts_with_mark: bool = True) -> None:
    """Freeze a leaf's depth: None, one finite float, or one finite float per mark (a
    Path's marks are its subpaths, so it must begin with MOVE to have one per mark)."""
    if leaf.depth is None:
        return
    depth = np.array(leaf.depth, dtype=np.float64)
    if not np.all(np.isfinite(depth)):
        raise ValueError(f"{type(leaf).__name__} {leaf.name!r}: depths must be finite")
    if depth.ndim == 0:
        object.__setattr__(leaf, "depth", float(depth))
        return
    if depth.shape != (marks,):
        raise ValueError(f"{type(leaf).__name__} {leaf.name!r}: {depth.shape} depths for {marks} {what}")
    if not starts_with_mark:
        raise ValueError(f"{type(leaf).__name__} {leaf.name!r}: a depth per subpath needs codes starting with MOVE")
    depth.setflags(write=False)
    object.__setattr__(leaf, "depth", depth)


@dataclass(frozen=True, eq=False)
class Group:
    name: str
    children: tuple = ()
    transform: tuple[float, float, float, float, float, float] | None = None
    opacity: float = 1.0
    clip: Path | None = None
    """Children are drawn only inside this path's fill (even-odd rule, the group's own
    coordinates): a holdout is a frame-sized rectangle with the hiding shapes as holes."""

    def __post_init__(self):
        object.__setattr__(self, "children", tuple(self.children))

    def find(self, path: str):
        """The descendant at 'a/b/c' (names), or KeyError."""
        node = self
        for part in path.split("/"):
            for child in getattr(node, "children", ()):
                if child.name == part:
                    node = child
                    break
            else:
                raise KeyError(f"no node {part!r} under {node.name!r}")
        return node

    def walk(self) -> Iterator[Any]:
        """Every node below (depth first, drawing order), self included."""
        yield self
        for child in self.children:
            yield from child.walk()


Node = Group | Path | Dots

_NOT_IN_ID = re.compile(r"[^A-Za-z0-9_.-]+")


def element_id(text: str) -> str:
    """`text` as a valid XML 1.0 id (an NCName) and file-name part, the same every time:
    letters with accents lose them ("café" → "cafe"), other non-ASCII characters become
    their code point ("雨" → "u96e8", so names in any script stay apart), runs of anything
    else but ASCII letters, digits, '_', '.' and '-' become one '-', and an id that would
    not start with a letter or '_' gets a leading '_' ("1st layer" → "_1st-layer")."""
    folded = "".join(_ascii(character) for character in unicodedata.normalize("NFKC", text))
    cleaned = _NOT_IN_ID.sub("-", folded)
    return cleaned if cleaned[:1].isalpha() or cleaned[:1] == "_" else "_" + cleaned


def _ascii(character: str) -> str:
    if character.isascii():
        return character
    base = unicodedata.normalize("NFKD", character).encode("ascii", "ignore").decode("ascii")
    if base:
        return base
    return f"u{ord(character):x}" if character.isalnum() else " "


@dataclass(frozen=True, eq=False)
class Frame:
    """One frame: `width` x `height` output pixels showing the display list.

    `view` is the rectangle (x, y, width, height) of the display list's own units that
    fills the output, as an SVG viewBox does; None shows (0, 0, width, height). A shot
    drawn at 500x400 and written at 1000x800 keeps its drawing and gets a view of
    (0, 0, 500, 400). The view has the output's aspect ratio (scaling is uniform); the
    background covers the whole output.
    """

    width: int
    height: int
    root: Group
    background: Color | None = None
    index: int = 0
    time: float = 0.0
    view: tuple[float, float, float, float] | None = None


# --- path building -------------------------------------------------------------------

def polyline(points, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and codes of a straight-segment polyline."""
    points = np.asarray(points, dtype=np.float64)
    codes = np.full(len(points), LINE, dtype=np.uint8)
    codes[0] = MOVE
    if closed:
        return np.vstack([points, points[:1]]), np.append(codes, CLOSE).astype(np.uint8)
    return points, codes


def segment_starts(codes: np.ndarray) -> np.ndarray:
    """Which codes begin a cubic segment: cubic codes come in whole segments, so one starts
    exactly where the number of cubic codes before it is a multiple of 3."""
    is_cubic = codes == CUBIC
    return is_cubic & ((np.cumsum(is_cubic) - is_cubic) % 3 == 0)


def cubic_subpaths(beziers, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and codes for a batch of chained Bézier curves.

    `beziers` has shape (B, K, 4, 2): B subpaths of K chained cubic segments each
    (segment k ends where k+1 starts). One subpath per row, built in one numpy step.
    """
    beziers = np.asarray(beziers, dtype=np.float64)
    if beziers.ndim == 3:
        beziers = beziers[None]
    count, segments = beziers.shape[:2]
    body = beziers[:, :, 1:, :].reshape(count, segments * 3, 2)
    parts = [beziers[:, :1, 0, :], body]
    codes = [np.full((count, 1), MOVE), np.full((count, segments * 3), CUBIC)]
    if closed:
        parts.append(beziers[:, :1, 0, :])
        codes.append(np.full((count, 1), CLOSE))
    vertices = np.concatenate(parts, axis=1).reshape(-1, 2)
    return vertices, np.concatenate(codes, axis=1).astype(np.uint8).reshape(-1)


def join_subpaths(pieces) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate (vertices, codes) pairs into one multi-subpath pair."""
    pieces = [p for p in pieces if len(p[0])]
    if not pieces:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.uint8)
    return (np.concatenate([p[0] for p in pieces]),
            np.concatenate([p[1] for p in pieces]).astype(np.uint8))


# --- JSON form (versioned and public: docs/architecture.md, "Public contracts") ----
# Read here; written by the JSON backend (vecfx.render.json_backend.frame_to_json).

def _paint_from_json(data):
    if data is None:
        return None
    if isinstance(data, str):
        return Color.parse(data)
    stops = tuple((float(offset), Color.parse(color)) for offset, color in data["stops"])
    if data["type"] == "linear":
        return LinearGradient(tuple(data["start"]), tuple(data["end"]), stops)
    if data["type"] == "radial":
        return RadialGradient(tuple(data["center"]), float(data["radius"]), stops)
    raise ValueError(f"unknown paint type {data['type']!r}")


def color_keys(rgba) -> np.ndarray:
    """One integer per colour of an (N, 4) array, equal for colours that agree in 8-bit RGBA."""
    quantised = np.round(np.clip(np.asarray(rgba, dtype=np.float64), 0.0, 1.0) * 255).astype(np.int64)
    return ((quantised[:, 0] * 256 + quantised[:, 1]) * 256 + quantised[:, 2]) * 256 + quantised[:, 3]


class _Grid:
    """How a document of a version writes points and radii: version 1 as numbers of
    pixels ([[x, y], ...]), version 2 as whole numbers of the precision's grid, points
    delta-encoded in one flat list (vecfx.render.json_backend)."""

    def __init__(self, version: int, precision=None):
        self.version = version
        if version > 1 and not (isinstance(precision, (int, float)) and not isinstance(precision, bool)
                                and 0 < precision < float("inf")):
            raise ValueError(f"a vecfx {version} display list needs a positive 'precision', got {precision!r}")
        self.precision = precision
        # Steps per pixel, when whole: dividing by them gives the float nearest the decimal
        # (29 / 100 is 0.29, 29 * 0.01 is 0.29000000000000004).
        steps = round(1.0 / precision) if version > 1 else 0
        self.steps = steps if steps and abs(steps * precision - 1.0) < 1e-9 else 0

    def pixels(self, units: np.ndarray) -> np.ndarray:
        return units / self.steps if self.steps else units * float(self.precision)

    def points(self, values) -> np.ndarray:
        if self.version == 1:
            return np.array(values, dtype=np.float64).reshape(-1, 2)
        return self.pixels(np.cumsum(_steps(values).reshape(-1, 2), axis=0))

    def lengths(self, values) -> np.ndarray:
        if self.version == 1:
            return np.array(values, dtype=np.float64)
        return self.pixels(_steps(values))

    def codes(self, values) -> np.ndarray:
        if self.version == 1:
            return np.array(values, dtype=np.uint8)
        if not isinstance(values, str) or not values.isascii():
            raise ValueError(f"codes must be a string of the digits 0-3, got {str(values)[:40]!r}")
        codes = np.frombuffer(values.encode("ascii"), dtype=np.uint8) - ord("0")
        if np.any(codes > CLOSE):          # anything below '0' wraps round to a large code too
            raise ValueError(f"codes must be a string of the digits 0-3, got {values[:40]!r}")
        return codes


def _steps(values) -> np.ndarray:
    """Whole steps of a version-2 list: int64, refusing fractions and numbers past int64."""
    steps = np.array(values)
    if steps.size and steps.dtype.kind not in "iu":
        raise ValueError("coordinates must be whole numbers of steps of the precision (int64)")
    return steps.astype(np.int64)


def _node_from_json(data: dict, grid: _Grid):
    kind = data["type"]
    if kind == "group":
        transform, clip = data.get("transform"), data.get("clip")
        return Group(data["name"], tuple(_node_from_json(c, grid) for c in data["children"]),
                     None if transform is None else tuple(transform), data.get("opacity", 1.0),
                     None if clip is None else _node_from_json(clip, grid))
    if kind == "path":
        stroke = data.get("stroke")
        if stroke is not None:
            dash = stroke.get("dash")
            stroke = Stroke(_paint_from_json(stroke["paint"]), stroke["width"], stroke["cap"],
                            stroke["join"], None if dash is None else tuple(dash))
        return Path(data["name"], grid.points(data["vertices"]), grid.codes(data["codes"]),
                    _paint_from_json(data.get("fill")), stroke, data.get("depth"))
    if kind == "dots":
        fill = data["fill"]
        if isinstance(fill, list):
            fill = np.array([Color.parse(c).rgba for c in fill]).reshape(-1, 4)
        else:
            fill = _paint_from_json(fill)
        return Dots(data["name"], grid.points(data["centers"]), grid.lengths(data["radii"]), fill, data.get("depth"))
    raise ValueError(f"unknown node type {kind!r}")


def frame_from_json(data: dict | str) -> Frame:
    if isinstance(data, str):
        data = json.loads(data)
    version = data.get("vecfx")
    if version not in JSON_VERSIONS or isinstance(version, bool):
        raise ValueError(f"not a vecfx display list of version {' or '.join(map(str, JSON_VERSIONS))}")
    background, view = data.get("background"), data.get("view")
    grid = _Grid(version, data.get("precision"))
    return Frame(int(data["width"]), int(data["height"]), _node_from_json(data["root"], grid),
                 None if background is None else Color.parse(background),
                 int(data.get("frame", 0)), float(data.get("time", 0.0)),
                 None if view is None else (float(view[0]), float(view[1]), float(view[2]), float(view[3])))
