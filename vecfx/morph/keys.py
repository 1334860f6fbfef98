"""Key files for `vecfx assess`: two key drawings, `a` and `b`, in JSON or SVG.

A figure is one or more named parts; each part is a closed polygon or an open polyline.
Vertex i of a part in key a travels to vertex i of the same part in key b, so both keys
must give each part the same number of vertices, in the same order.

JSON (`.json`)::

    {
      "vecfx_keys": 1,                       optional format version (1)
      "title": "arm swing",                  optional, shown in the report
      "method": "pcli" | ["pcli", "ccli"],   optional: methods assessed when --method is absent
      "closed": true,                        optional default for every part (default true)
      "canvas": [width, height] | [x, y, width, height],   optional frame area for --frames
      "a": SHAPE,
      "b": SHAPE
    }
    SHAPE  = POINTS                                   one part, named "shape"
           | {"parts": {NAME: PART, ...}, "closed": bool}
    PART   = POINTS | {"points": POINTS, "closed": bool}
    POINTS = [[x, y], [x, y], ...]

`closed` is resolved part first, then shape, then file, then true; both keys must agree
for each part. Parts are listed in key a's order (the drawing order); key b may list
them in any order. A closed part whose last point repeats its first has the repeat
dropped. Unknown keys are errors, never ignored. Coordinates (after SVG transforms) must
lie within ±1e6 user units.

SVG (`.svg`, parsed with xml.etree): two elements whose `id` or `inkscape:label` is
`a` and `b` (case-insensitive) — a `<g>` each, whose shape descendants are the parts,
or one shape each. Shapes: `<polygon>` (closed), `<polyline>` and `<line>` (open),
`<rect>` (closed, its four corners) and `<path>` with straight segments only — M, L, H,
V, Z and their relative forms, one subpath; it is closed when it ends with Z. Curve
commands (C, S, Q, T, A) are rejected with a message saying how to flatten them
(Inkscape: Extensions → Modify Path → Flatten Beziers, or Path → Add Nodes then make
the segments lines); vecfx never flattens silently, because the flattening would decide
the vertex correspondence for you. The root's `<title>`, if any, titles the report.
`transform` attributes on the shapes and every enclosing group are applied. A part is
named by its `data-part`, else `inkscape:label`, else its `id` with an `a-`/`b-`
prefix (or `-a`/`-b` suffix) removed; parts are matched by name when both keys carry
the same names, else by document order. The canvas (frame area for --frames) is the
root `viewBox`, else its width and height.
"""

from __future__ import annotations

import json
import math
import os
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry import polygon_area, polyline_length
from .interpolate import METHODS

FORMAT_VERSION = 1
MAX_COORDINATE = 1e6     # user units: far past any drawing, far below where areas overflow
_SVG = "{http://www.w3.org/2000/svg}"
_INKSCAPE_LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"


class KeysError(InputError):
    """A key file that cannot be used; the message names the file, the place and the fix."""


@dataclass(frozen=True, eq=False)
class KeyPair:
    """Two key drawings: part name → (N, 2) vertices, in drawing order."""

    a: dict[str, np.ndarray]
    b: dict[str, np.ndarray]
    closed: dict[str, bool]
    methods: tuple[str, ...] | None = None
    canvas: tuple[float, float, float, float] | None = None    # x, y, width, height
    title: str | None = None
    source: str = "keys"

    @property
    def names(self) -> list[str]:
        return list(self.a)


def load_keys(path: str) -> KeyPair:
    """Read a JSON or SVG key file (chosen by extension); KeysError on any problem."""
    extension = os.path.splitext(path)[1].lower()
    if extension not in (".json", ".svg"):
        raise KeysError(f"{path}: key files must be .json or .svg, got {extension or 'no extension'!r}")
    try:
        with open(path, "rb") as stream:
            data = stream.read()
    except OSError as error:
        raise KeysError(f"{path}: cannot read the key file: {error.strerror or error}") from None
    name = os.path.basename(path)
    return keys_from_json(data, name) if extension == ".json" else keys_from_svg(data, name)


# --- JSON ------------------------------------------------------------------------------

def keys_from_json(data: bytes | str, source: str = "keys.json") -> KeyPair:
    try:
        document = json.loads(data)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise KeysError(f"{source}: not valid JSON: {error}") from None
    if not isinstance(document, dict):
        raise KeysError(f"{source}: the top level must be an object with keys \"a\" and \"b\"")
    _check_keys(source, "", document, {"vecfx_keys", "title", "method", "closed", "canvas", "a", "b"})
    if document.get("vecfx_keys", FORMAT_VERSION) != FORMAT_VERSION:
        raise KeysError(f"{source}: vecfx_keys: this vecfx reads version {FORMAT_VERSION}, "
                        f"got {document['vecfx_keys']!r}")
    for key in ("a", "b"):
        if key not in document:
            raise KeysError(f"{source}: missing \"{key}\": give both key shapes \"a\" and \"b\"")
    default_closed = _flag(source, "closed", document.get("closed", True))
    shapes, flags = {}, {}
    for key in ("a", "b"):
        shapes[key], flags[key] = _json_shape(source, key, document[key], default_closed)
    title = document.get("title")
    if title is not None and not isinstance(title, str):
        raise KeysError(f"{source}: title: must be a string")
    return _pair(source, shapes["a"], shapes["b"], flags["a"], flags["b"],
                 _methods(source, document.get("method")), _canvas(source, document.get("canvas")), title)


def _check_keys(source: str, where: str, value: dict, allowed: set[str]) -> None:
    unknown = sorted(set(value) - allowed)
    if unknown:
        place = f"{where}: " if where else ""
        raise KeysError(f"{source}: {place}unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")


def _flag(source: str, where: str, value) -> bool:
    if not isinstance(value, bool):
        raise KeysError(f"{source}: {where}: must be true or false, got {value!r}")
    return value


def _json_shape(source: str, key: str, value, default_closed: bool):
    if isinstance(value, list):
        return {"shape": _points(source, key, value)}, {"shape": default_closed}
    if not isinstance(value, dict):
        raise KeysError(f"{source}: {key}: must be a list of [x, y] points or an object with \"parts\"")
    _check_keys(source, key, value, {"parts", "closed"})
    parts = value.get("parts")
    if not isinstance(parts, dict) or not parts:
        raise KeysError(f"{source}: {key}.parts: must be an object mapping part names to points")
    shape_closed = _flag(source, f"{key}.closed", value.get("closed", default_closed))
    shapes, flags = {}, {}
    for name, part in parts.items():
        where = f"{key}.parts.{name}"
        if isinstance(part, dict):
            _check_keys(source, where, part, {"points", "closed"})
            if "points" not in part:
                raise KeysError(f"{source}: {where}: missing \"points\"")
            shapes[name] = _points(source, f"{where}.points", part["points"])
            flags[name] = _flag(source, f"{where}.closed", part.get("closed", shape_closed))
        else:
            shapes[name] = _points(source, where, part)
            flags[name] = shape_closed
    return shapes, flags


def _points(source: str, where: str, value) -> np.ndarray:
    if not isinstance(value, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(_is_number(c) for c in p) for p in value):
        raise KeysError(f"{source}: {where}: must be a list of [x, y] number pairs")
    points = np.array(value, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(points)):
        raise KeysError(f"{source}: {where}: coordinates must be finite numbers")
    return points


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _methods(source: str, value) -> tuple[str, ...] | None:
    if value is None:
        return None
    names = [value] if isinstance(value, str) else value
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise KeysError(f"{source}: method: must be a method name or a list of them ({', '.join(METHODS)})")
    for name in names:
        if name not in METHODS:
            raise KeysError(f"{source}: method: unknown method {name!r} (use {', '.join(METHODS)})")
    return tuple(dict.fromkeys(names))


def _canvas(source: str, value):
    if value is None:
        return None
    if not isinstance(value, list) or len(value) not in (2, 4) or not all(_is_number(v) for v in value):
        raise KeysError(f"{source}: canvas: must be [width, height] or [x, y, width, height]")
    box = [0.0, 0.0, *value] if len(value) == 2 else list(value)
    if not (box[2] > 0 and box[3] > 0) or not all(math.isfinite(v) for v in box):
        raise KeysError(f"{source}: canvas: width and height must be positive")
    return tuple(float(v) for v in box)


# --- shared validation -------------------------------------------------------------------

def _pair(source: str, a: dict, b: dict, closed_a: dict, closed_b: dict, methods=None, canvas=None,
          title=None) -> KeyPair:
    if set(a) != set(b):
        only_a, only_b = sorted(set(a) - set(b)), sorted(set(b) - set(a))
        detail = "; ".join(x for x in (f"only in a: {', '.join(only_a)}" if only_a else "",
                                       f"only in b: {', '.join(only_b)}" if only_b else "") if x)
        raise KeysError(f"{source}: the keys must have the same parts ({detail})")
    shapes_a, shapes_b, flags = {}, {}, {}
    for name in a:
        if closed_a[name] != closed_b[name]:
            raise KeysError(f"{source}: part {name!r} is closed in one key and open in the other")
        closed = closed_a[name]
        pa, pb = _drop_repeat(a[name], closed), _drop_repeat(b[name], closed)
        minimum = 3 if closed else 2
        for key, points in (("a", pa), ("b", pb)):
            if not np.all(np.abs(points) <= MAX_COORDINATE):      # NaN and inf too (SVG transforms)
                raise KeysError(f"{source}: {key}, part {name!r}: coordinates must lie within "
                                f"±{MAX_COORDINATE:g} (areas of larger ones overflow)")
            if len(points) < minimum:
                kind = "a closed part needs at least 3 vertices" if closed else "an open part needs at least 2"
                raise KeysError(f"{source}: {key}, part {name!r}: {len(points)} vertices — {kind}")
        if len(pa) != len(pb):
            raise KeysError(f"{source}: part {name!r} has {len(pa)} vertices in a but {len(pb)} in b — "
                            f"in-betweening moves vertex i of a to vertex i of b, so the counts must match")
        _check_measure(source, name, pa, pb, closed)
        shapes_a[name], shapes_b[name], flags[name] = pa, pb, closed
    return KeyPair(shapes_a, shapes_b, flags, methods, canvas, title, source)


def _drop_repeat(points: np.ndarray, closed: bool) -> np.ndarray:
    if closed and len(points) > 1 and np.allclose(points[0], points[-1]):
        return points[:-1]
    return points


def _check_measure(source: str, name: str, a: np.ndarray, b: np.ndarray, closed: bool) -> None:
    if closed:
        area_a, area_b = float(polygon_area(a)), float(polygon_area(b))
        if area_a * area_b < 0:
            raise KeysError(f"{source}: part {name!r} winds clockwise in one key and anticlockwise in the "
                            f"other: list its vertices in the same turning order in both keys")
        if area_a == 0 and area_b == 0:
            raise KeysError(f"{source}: part {name!r} encloses no area in either key: "
                            f"mark it open (\"closed\": false) to assess its length")
    elif float(polyline_length(a)) == 0 and float(polyline_length(b)) == 0:
        raise KeysError(f"{source}: part {name!r} has zero length in both keys")


# --- SVG -------------------------------------------------------------------------------

def keys_from_svg(data: bytes | str, source: str = "keys.svg") -> KeyPair:
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as error:
        raise KeysError(f"{source}: not valid SVG/XML: {error}") from None
    if _local(root.tag) != "svg":
        raise KeysError(f"{source}: the root element must be <svg>, got <{_local(root.tag)}>")
    containers = _find_keys(source, root)
    shapes, flags, named = {}, {}, {}
    for key in ("a", "b"):
        element, transform = containers[key]
        parts = _svg_parts(source, key, element, transform)
        if not parts:
            raise KeysError(f"{source}: key {key!r} has no <polygon>, <polyline>, <line>, <rect> or <path>")
        named[key] = parts
    a_parts, b_parts = named["a"], named["b"]
    names_a, names_b = [p[0] for p in a_parts], [p[0] for p in b_parts]
    if set(names_a) != set(names_b) or len(set(names_a)) != len(names_a):
        if len(a_parts) != len(b_parts):
            raise KeysError(f"{source}: key a has {len(a_parts)} parts ({', '.join(names_a)}) but key b has "
                            f"{len(b_parts)} ({', '.join(names_b)}): give both the same parts")
        # Names differ (e.g. editor ids): match by document order, named after key a.
        names = [name if names_a.count(name) == 1 else f"part-{i + 1}" for i, name in enumerate(names_a)]
        b_parts = [(names[i],) + tuple(part[1:]) for i, part in enumerate(b_parts)]
        a_parts = [(names[i],) + tuple(part[1:]) for i, part in enumerate(a_parts)]
    for key, parts in (("a", a_parts), ("b", b_parts)):
        shapes[key] = {name: points for name, points, _ in parts}
        flags[key] = {name: closed for name, _, closed in parts}
    title = root.find(f"{_SVG}title")
    title = title.text.strip() if title is not None and title.text and title.text.strip() else None
    return _pair(source, shapes["a"], shapes["b"], flags["a"], flags["b"], None, _svg_canvas(source, root), title)


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _key_name(element) -> str | None:
    for value in (element.get("id"), element.get(_INKSCAPE_LABEL)):
        if value is not None and value.strip().lower() in ("a", "b"):
            return value.strip().lower()
    return None


def _find_keys(source: str, root) -> dict:
    found: dict[str, tuple] = {}

    def visit(element, transform, inside):
        own = transform @ _transform(source, element.get("transform"))
        key = _key_name(element)
        if key is not None and element is not root:
            if inside is not None:
                raise KeysError(f"{source}: key {key!r} is inside key {inside!r}: keep the two keys apart")
            if key in found:
                raise KeysError(f"{source}: two elements are labelled {key!r}: label exactly one 'a' and one 'b'")
            found[key] = (element, transform)
            inside = key
        for child in element:
            visit(child, own, inside)

    visit(root, np.eye(3), None)
    missing = [k for k in ("a", "b") if k not in found]
    if missing:
        raise KeysError(f"{source}: no element with id or inkscape:label {' or '.join(repr(k) for k in missing)}: "
                        f"put key a and key b in two <g> groups (or two shapes) labelled 'a' and 'b'")
    return found


_SHAPES = ("polygon", "polyline", "line", "rect", "path")


def _svg_parts(source: str, key: str, element, transform) -> list[tuple[str, np.ndarray, bool]]:
    parts: list[tuple[str, np.ndarray, bool]] = []

    def visit(node, outer):
        matrix = outer @ _transform(source, node.get("transform"))
        tag = _local(node.tag)
        if tag in _SHAPES:
            label = "shape" if node is element else _part_name(node, key) or f"part-{len(parts) + 1}"
            points, closed = _shape_points(source, f"key {key!r}, <{tag}> {label!r}", node, tag)
            parts.append((label, _apply(matrix, points), closed))
        elif tag in ("g", "svg", "a", "switch") or node is element:
            for child in node:
                visit(child, matrix)

    visit(element, transform)
    return parts


def _part_name(node, key: str) -> str | None:
    for value in (node.get("data-part"), node.get(_INKSCAPE_LABEL)):
        if value:
            return value.strip()
    ident = node.get("id")
    if not ident:
        return None
    match = re.fullmatch(rf"(?:{key}[-_])?(.+?)(?:[-_]{key})?", ident, flags=re.IGNORECASE)
    return match.group(1) if match else ident


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _numbers(source: str, where: str, text: str | None) -> list[float]:
    text = text or ""
    values = re.findall(_NUMBER, text)
    rest = re.sub(_NUMBER, " ", text).replace(",", " ").strip()
    if rest:
        raise KeysError(f"{source}: {where}: cannot read {rest[:20]!r} as coordinates")
    return [float(v) for v in values]


def _shape_points(source: str, where: str, node, tag: str) -> tuple[np.ndarray, bool]:
    if tag in ("polygon", "polyline"):
        values = _numbers(source, where, node.get("points"))
        if len(values) % 2:
            raise KeysError(f"{source}: {where}: points must come in x,y pairs")
        return np.array(values).reshape(-1, 2), tag == "polygon"
    if tag == "line":
        coords = [_length(source, where, node.get(name, "0")) for name in ("x1", "y1", "x2", "y2")]
        return np.array(coords).reshape(2, 2), False
    if tag == "rect":
        x, y, w, h = (_length(source, where, node.get(name, "0")) for name in ("x", "y", "width", "height"))
        return np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]]), True
    return _path_points(source, where, node.get("d", ""))


def _length(source: str, where: str, text: str) -> float:
    match = re.fullmatch(rf"\s*({_NUMBER})\s*(px)?\s*", text)
    if not match:
        raise KeysError(f"{source}: {where}: cannot read {text!r} as a length in user units")
    return float(match.group(1))


_PATH_TOKEN = re.compile(rf"([MmLlHhVvZzCcSsQqTtAa])|({_NUMBER})|([,\s]+)|(.)")


def _path_points(source: str, where: str, d: str) -> tuple[np.ndarray, bool]:
    """Vertices of a straight-segment path (M, L, H, V, Z; relative forms too)."""
    tokens = []
    for command, number, _space, other in _PATH_TOKEN.findall(d):
        if other:
            raise KeysError(f"{source}: {where}: unexpected {other!r} in the path data")
        if command:
            if command in "CcSsQqTtAa":
                raise KeysError(f"{source}: {where}: uses the curve command {command!r}; key shapes must be "
                                f"straight segments (M, L, H, V, Z). Flatten the curves first (Inkscape: "
                                f"Extensions → Modify Path → Flatten Beziers) or draw a polygon")
            tokens.append(command)
        elif number:
            tokens.append(float(number))
    points: list[np.ndarray] = []
    closed, current, command, index = False, np.zeros(2), None, 0
    while index < len(tokens):
        token = tokens[index]
        if isinstance(token, str):
            command, index = token, index + 1
            if command in "Zz":
                if index < len(tokens):
                    raise KeysError(f"{source}: {where}: one subpath per part: nothing may follow Z "
                                    f"(split the shape into several parts)")
                closed = True
                continue
        elif command is None:
            raise KeysError(f"{source}: {where}: path data must start with M")
        if command in "Zz":
            raise KeysError(f"{source}: {where}: numbers after Z")
        arity = 1 if command in "HhVv" else 2
        values = tokens[index:index + arity]
        if len(values) < arity or not all(isinstance(v, float) for v in values):
            raise KeysError(f"{source}: {where}: command {command!r} needs {arity} number(s)")
        index += arity
        relative = command.islower()
        if command in "Mm" and points:
            raise KeysError(f"{source}: {where}: one subpath per part: a second M starts another shape "
                            f"(split it into several parts)")
        if command in "Hh":
            current = np.array([current[0] * relative + values[0], current[1]])
        elif command in "Vv":
            current = np.array([current[0], current[1] * relative + values[0]])
        else:
            current = current * relative + np.array(values)
        points.append(current)
        if command in "Mm":          # pairs after a moveto are implicit linetos
            command = "l" if relative else "L"
    if not points:
        raise KeysError(f"{source}: {where}: empty path data")
    return np.array(points), closed


_TRANSFORM = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)\s*,?")


def _transform(source: str, text: str | None) -> np.ndarray:
    matrix = np.eye(3)
    if not text:
        return matrix
    position = 0
    while position < len(text.strip()):
        match = _TRANSFORM.match(text, position)
        if not match:
            raise KeysError(f"{source}: cannot read transform {text!r}")
        name, values = match.group(1), _numbers(source, f"transform {text!r}", match.group(2))
        matrix = matrix @ _transform_matrix(source, name, values, text)
        position = match.end()
    return matrix


def _transform_matrix(source: str, name: str, v: list[float], text: str) -> np.ndarray:
    counts = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3), "skewX": (1,), "skewY": (1,)}
    if len(v) not in counts[name]:
        raise KeysError(f"{source}: transform {text!r}: {name} takes {' or '.join(map(str, counts[name]))} numbers")
    if name == "matrix":
        a, b, c, d, e, f = v
    elif name == "translate":
        a, b, c, d, e, f = 1, 0, 0, 1, v[0], v[1] if len(v) == 2 else 0.0
    elif name == "scale":
        a, b, c, d, e, f = v[0], 0, 0, v[1] if len(v) == 2 else v[0], 0, 0
    elif name == "rotate":
        angle = math.radians(v[0])
        cx, cy = (v[1], v[2]) if len(v) == 3 else (0.0, 0.0)
        cos, sin = math.cos(angle), math.sin(angle)
        a, b, c, d = cos, sin, -sin, cos
        e, f = cx - cos * cx + sin * cy, cy - sin * cx - cos * cy
    elif name == "skewX":
        a, b, c, d, e, f = 1, 0, math.tan(math.radians(v[0])), 1, 0, 0
    else:
        a, b, c, d, e, f = 1, math.tan(math.radians(v[0])), 0, 1, 0, 0
    return np.array([[a, c, e], [b, d, f], [0, 0, 1]], dtype=np.float64)


def _apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ matrix[:2, :2].T + matrix[:2, 2]


def _svg_canvas(source: str, root):
    view_box = root.get("viewBox")
    if view_box:
        values = _numbers(source, "viewBox", view_box)
        if len(values) != 4 or values[2] <= 0 or values[3] <= 0:
            raise KeysError(f"{source}: viewBox must be four numbers with positive width and height")
        return tuple(values)
    width, height = root.get("width"), root.get("height")
    if width and height:
        match_w = re.fullmatch(rf"\s*({_NUMBER})\s*(px)?\s*", width)
        match_h = re.fullmatch(rf"\s*({_NUMBER})\s*(px)?\s*", height)
        if match_w and match_h and float(match_w.group(1)) > 0 and float(match_h.group(1)) > 0:
            return (0.0, 0.0, float(match_w.group(1)), float(match_h.group(1)))
    return None
