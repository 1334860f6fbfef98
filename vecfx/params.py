"""Parameters, declared once: kinds, ranges, units, docs, defaults, keyframe tracks, records.

An effect's parameters are a frozen dataclass whose fields are declared with the helpers
here (`number`, `point`, `choice`, `table`, ...). Each field carries one ParamSpec: its
kind, range, units and one-line doc, and its default — a constant, a share of the frame
(`frame(0.011)` is 0.011 x the frame's shorter side), a different value in world space
(`world=0.07`), or one derived from the frame and the parameters declared before it
(`derived(...)`). `resolve_defaults` gives an effect's draw function concrete values
only; validation, `vecfx effects NAME` and the scene file checks read the same
declarations. Records (lists of tables: strokes, solids, lights) declare their keys with
`record_field` and are checked by the same validator as parameters. Camera, environment
and scene checks use this module too; it knows nothing of effects.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import re
import unicodedata
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .control import TRACK_EASINGS, Track
from .display import Color, ColorError
from .errors import InputError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

KINDS = ("number", "integer", "flag", "choice", "color", "colors", "point", "points", "interval",
         "numbers", "text", "table")
ANIMATABLE_KINDS = ("number", "integer", "color", "point", "points", "interval", "numbers")

# --- limits on what a scene may ask for (docs/limits.md gives the measurements) ---------
MAX_SIDE = 16384                 # frame width and height, px
MAX_PIXELS = 8192 * 8192         # width x height: a PNG frame needs about 10 MB per megapixel
REACH = 64                       # frame-pixel coordinates and lengths: within ±REACH x the larger side
WORLD_REACH = 1e6                # world coordinates and lengths: within ±this many units
KEY_FRAME_LIMIT = 10_000_000     # keyframe times: finite, within ±this many frames
MAX_KEYS = 10_000                # keys in one keyframe track
MAX_NAME = 256                   # characters in a scene or layer name
MAX_ITEMS = 10_000               # entries in any list a scene gives: records, points, numbers, colours
ELEMENTS_PER_FRAME = 1_000_000   # estimated elements (see Effect.cost) of all layers of one frame
PIXEL_UNITS = ("px", "px/frame")  # lengths (and speeds) in frame pixels: bounded by the frame's reach
WORLD_UNITS = ("units", "m")      # lengths in world units


class ParamError(InputError):
    """An invalid parameter value; `key` is its key path (e.g. layer[0].params.wind)."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key = key
        self.reason = message


@dataclass(frozen=True)
class Reach:
    """How far a layer's coordinates and lengths may reach, and in which space it lies.

    `pixels` bounds frame-pixel values (REACH x the frame's larger side: far enough for a
    bank or a prop well outside the frame, near enough that no product of coordinates
    overflows and Cairo's fixed-point range is never left); `world` bounds world units.
    Table validators receive it too, with the layer's `space`.
    """

    pixels: float = float(REACH * MAX_SIDE)
    world: float = WORLD_REACH
    space: str = "screen"

    @staticmethod
    def of_frame(width: int, height: int, space: str = "screen") -> Reach:
        return Reach(float(REACH * max(width, height)), WORLD_REACH, space)

    def bound(self, units: str) -> tuple[float, str] | None:
        """(magnitude bound, the bound in words) of values in `units`, or None."""
        if units in PIXEL_UNITS:
            return self.pixels, f"within ±{_fmt(self.pixels)} px ({REACH} x the frame's larger side)"
        if units in WORLD_UNITS:
            return self.world, f"within ±{_fmt(self.world)} world units"
        return None

    def limit(self, spec: ParamSpec) -> tuple[float, str] | None:
        """The bound of a spec's coordinates (points: by dimension) or lengths (by units)."""
        if spec.kind in ("point", "points"):
            return self.bound("units" if spec.dimension == 3 else "px")
        return self.bound(spec.units) if spec.kind in ("number", "numbers", "interval") else None


@dataclass(frozen=True)
class ParamSpec:
    kind: str
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False          # low itself excluded (e.g. "> 0")
    choices: tuple[str, ...] = ()
    units: str = ""
    optional: bool = False          # None allowed: a declared default fills it, or unset is a mode
    animatable: bool = True
    min_items: int = 0
    max_items: int = MAX_ITEMS
    dimension: int = 2              # coordinates per point (3 for world-space points)
    follows_space: bool = True      # point kinds: [x, y, z] when the layer has space = "world"
    validator: Callable[[Any, Reach], Any] | None = None
    default: Any = None             # the declared default when it needs the frame (see resolve_defaults)
    world_default: Any = None       # the same on world-space layers, when it differs
    required: bool = False          # record keys: the table must give it

    def default_for(self, space: str):
        """The declared default on a layer in `space`: a constant, Share, Derived or a
        tuple of those; None when the field's own default is all there is."""
        if space == "world" and self.world_default is not None:
            return self.world_default
        return self.default

    def default_text(self, constant) -> str:
        """The default in words, as `vecfx effects` prints it; `constant` is the field's own."""
        screen = _default_words(constant if self.default is None else self.default)
        if self.world_default is None:
            return screen
        return f"{screen}; world space: {_default_words(self.world_default)}"

    def allowed(self) -> str:
        """The allowed values in words, as error messages and `vecfx effects` print them."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "flag":
            return "true or false"
        if self.kind == "color":
            return "a colour: #rgb, #rrggbb, #rrggbbaa or a name"
        if self.kind == "colors":
            return f"a colour or a list of 1 to {self.max_items} colours"
        coordinates = "[x, y]" if self.dimension == 2 else "[x, y, z]"
        reach = f"within ±{REACH} x the frame's larger side" if self.dimension == 2 else \
            f"within ±{_fmt(WORLD_REACH)} world units"
        if self.kind == "point":
            return f"{coordinates}{' in frame pixels' if self.dimension == 2 else ' in world units'}, {reach}"
        if self.kind == "points":
            return f"a list of {max(self.min_items, 1)} to {self.max_items} {coordinates} points, {reach}"
        if self.kind == "text":
            return "a string"
        if self.kind == "table":
            return "a table as described above"
        bounds = self.bounds_text()
        what = {"integer": "an integer", "number": "a number", "interval": "[low, high] with low <= high",
                "numbers": f"a list of {self.min_items} to {self.max_items} numbers"}[self.kind]
        reach = f", at most {REACH} x the frame's larger side" if self.units in PIXEL_UNITS else ""
        # "in [0, 1]" for a range, "> 0" for a bound on one side.
        joined = f" in {bounds}" if bounds[:1] in "[(" and bounds else f" {bounds}" if bounds else ""
        return f"{what}{joined}{reach}"

    def bounds_text(self) -> str:
        if self.high is None:
            return "" if self.low is None else f"{'>' if self.low_open else '>='} {_fmt(self.low)}"
        if self.low is None:
            return f"<= {_fmt(self.high)}"
        return f"{'(' if self.low_open else '['}{_fmt(self.low)}, {_fmt(self.high)}]"


def _fmt(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else repr(float(value))


# --- defaults that need the frame -------------------------------------------------------

@dataclass(frozen=True)
class Share:
    """A default of `share` x the frame's `of`: "size" (its shorter side), "width" or "height"."""

    share: float
    of: str = "size"

    def value(self, params, ctx):
        return self.share * getattr(ctx, self.of)

    def __str__(self) -> str:
        return f"{_fmt(self.share)} x frame {self.of}"


def frame(share: float, of: str = "size") -> Share:
    """A frame-relative default: `number(frame(0.011), ...)` is 0.011 x the frame's shorter side."""
    if of not in ("size", "width", "height"):
        raise ValueError(f"frame default: of must be size, width or height, got {of!r}")
    return Share(share, of)


@dataclass(frozen=True)
class Derived:
    """A default computed by `compute(params, ctx)` from the frame context and the
    parameters declared before this one (already resolved); `doc` says it in words."""

    compute: Callable[[Any, Any], Any]
    doc: str

    def value(self, params, ctx):
        return self.compute(params, ctx)

    def __str__(self) -> str:
        return self.doc


def derived(compute: Callable[[Any, Any], Any], doc: str) -> Derived:
    return Derived(compute, doc)


def _needs_frame(default) -> bool:
    if isinstance(default, (Share, Derived)):
        return True
    return isinstance(default, tuple) and any(_needs_frame(part) for part in default)


def _default_words(default) -> str:
    if default is None:
        return "unset"
    if isinstance(default, tuple):
        return "[" + ", ".join(_default_words(part) for part in default) + "]"
    if isinstance(default, Color):
        return default.hex()
    if isinstance(default, bool):
        return "true" if default else "false"
    if isinstance(default, float):
        return f"{default:g}"
    return repr(default) if isinstance(default, str) else str(default)


def _default_value(default, params, ctx):
    if isinstance(default, (Share, Derived)):
        return default.value(params, ctx)
    if isinstance(default, tuple):
        return tuple(_default_value(part, params, ctx) for part in default)
    return default


class _Resolving:
    """The parameters while their defaults are resolved: a field reads its resolved
    value once it has one, so a derived default may use the fields declared before it."""

    def __init__(self, params, resolved: dict):
        self._params, self._resolved = params, resolved

    def __getattr__(self, name):
        return self._resolved[name] if name in self._resolved else getattr(self._params, name)


def resolve_defaults(params: DataclassInstance, ctx):
    """`params` with every unset field that declares a frame-dependent default given its
    value for `ctx` (its space, its size, the fields before it): the effect draws with
    concrete values only. Resolved parameters resolve to themselves."""
    resolved: dict[str, Any] = {}
    view = _Resolving(params, resolved)
    for name, spec in specs(type(params)).items():
        default = spec.default_for(ctx.space)
        if default is not None and getattr(params, name) is None:
            resolved[name] = _default_value(default, view, ctx)
    return dataclasses.replace(params, **resolved) if resolved else params


# --- declaring parameters ----------------------------------------------------------------

def _param(default, spec: ParamSpec, world=None):
    """A dataclass field carrying `spec`. A default that needs the frame (or differs in
    world space) is declared on the spec, and the field itself starts unset (None)."""
    if world is not None or _needs_frame(default):
        spec = dataclasses.replace(spec, optional=True, default=default, world_default=world)
        default = None
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: default, metadata={"vecfx": spec})
    return field(default=default, metadata={"vecfx": spec})


def _tuple(default):
    return default if default is None or isinstance(default, (Share, Derived)) else tuple(default)


def number(default, doc, low=None, high=None, *, low_open=False, units="", optional=False,
           animatable=True, world=None):
    return _param(default, ParamSpec("number", doc, low, high, low_open, units=units,
                                     optional=optional, animatable=animatable), world)


def integer(default, doc, low=None, high=None, *, units="", optional=False, animatable=True, world=None):
    return _param(default, ParamSpec("integer", doc, low, high, units=units, optional=optional,
                                     animatable=animatable), world)


def flag(default: bool, doc):
    return _param(default, ParamSpec("flag", doc, animatable=False))


def choice(default: str, options: Sequence[str], doc):
    return _param(default, ParamSpec("choice", doc, choices=tuple(options), animatable=False))


def color(default: str, doc, *, optional=False):
    return _param(Color.parse(default) if default is not None else None,
                  ParamSpec("color", doc, optional=optional))


def point(default, doc, *, optional=True, dimension=2, units="px", follows_space=True, world=None):
    """A position; with `follows_space` it becomes [x, y, z] on layers with space = "world"."""
    return _param(_tuple(default), ParamSpec("point", doc, optional=optional, dimension=dimension, units=units,
                                             follows_space=follows_space), _tuple(world))


def points(default, doc, *, optional=True, min_items=2, max_items=MAX_ITEMS, dimension=2, units="px",
           follows_space=True, world=None):
    as_given = default is None or isinstance(default, Derived)
    return _param(default if as_given else tuple(map(tuple, default)),
                  ParamSpec("points", doc, optional=optional, min_items=min_items, max_items=max_items,
                            dimension=dimension, units=units, follows_space=follows_space), world)


def interval(default, doc, low=None, high=None, *, units=""):
    return _param(tuple(default), ParamSpec("interval", doc, low, high, units=units))


def numbers(default, doc, low=None, high=None, *, optional=False, min_items=1, max_items=MAX_ITEMS, units="",
            world=None):
    return _param(_tuple(default), ParamSpec("numbers", doc, low, high, units=units, optional=optional,
                                             min_items=min_items, max_items=max_items), _tuple(world))


def text(default: str, doc):
    return _param(default, ParamSpec("text", doc, animatable=False))


def table(default, doc, validator: Callable[[Any, Reach], Any] | Callable[[Any], Any], *, optional=True,
          world=None):
    """A structured value (a matrix, a list of lights...) checked by `validator(value,
    reach)`, which returns the normalised value or raises ValueError with the reason
    (coordinates and lengths in it must stay within `reach`, see Reach). A validator that
    takes the value only is called without the reach."""
    return _param(default, ParamSpec("table", doc, optional=optional, animatable=False,
                                     validator=_with_reach(validator)), world)


def _with_reach(validator: Callable) -> Callable[[Any, Reach], Any]:
    """Plugins written before validators took the layer's reach pass one-argument ones;
    those keep working (their own bounds are then all that limits the value)."""
    try:
        inspect.signature(validator).bind(None, None)
    except TypeError:
        return lambda value, reach: validator(value)
    except ValueError:   # a built-in without a signature: assume the current protocol
        pass
    return validator


@functools.cache
def specs(params_class) -> dict[str, ParamSpec]:
    """Field name → ParamSpec, in declaration order (read-only: shared between calls)."""
    return {f.name: f.metadata["vecfx"] for f in dataclasses.fields(params_class)}


# --- validation ----------------------------------------------------------------------

def check_text(key: str, value, *, empty: bool = False) -> str:
    """A name or text value: a string of at most MAX_NAME characters that XML 1.0 can
    carry (SVG ids, labels and JSON show it), without control characters."""
    if not isinstance(value, str) or (not value and not empty):
        raise ParamError(key, f"must be a {'' if empty else 'non-empty '}string, got {value!r}")
    if len(value) > MAX_NAME:
        raise ParamError(key, f"must be at most {MAX_NAME} characters, got {len(value)}")
    for index, character in enumerate(value):
        if unicodedata.category(character) in ("Cc", "Cs") or character in "\ufffe\uffff":
            raise ParamError(key, f"must not contain control characters (U+{ord(character):04X} at "
                                  f"position {index}): SVG and PDF cannot carry them")
    return value


def _check_bounds(spec: ParamSpec, key: str, value: float, reach: Reach):
    too_low = spec.low is not None and (value <= spec.low if spec.low_open else value < spec.low)
    too_high = spec.high is not None and value > spec.high
    if too_low or too_high or not math.isfinite(value):
        raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
    limit = reach.limit(spec)
    if limit is not None and abs(value) > limit[0]:
        raise ParamError(key, f"must be {limit[1]}, got {value!r}")


def _as_number(spec: ParamSpec, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
    return float(value)


def _validate_point(spec: ParamSpec, key: str, value, reach: Reach) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != spec.dimension:
        raise ParamError(key, f"must be a point [{', '.join('xyz'[:spec.dimension])}], got {value!r}")
    limit = reach.limit(spec)
    assert limit is not None, "points are bounded in pixels or world units"
    bound, words = limit
    coords = []
    for index, coordinate in enumerate(value):
        if isinstance(coordinate, bool) or not isinstance(coordinate, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(coordinate)):
            raise ParamError(f"{key}[{index}]", f"must be a finite number, got {coordinate!r}")
        if abs(float(coordinate)) > bound:
            raise ParamError(f"{key}[{index}]", f"must be {words}, got {coordinate!r}")
        coords.append(float(coordinate))
    return tuple(coords)


def _as_list(spec: ParamSpec, key: str, value, low: int) -> list:
    """A list value of low..spec.max_items entries, or ParamError saying what is allowed."""
    if not isinstance(value, (list, tuple, np.ndarray)) or not low <= len(value) <= spec.max_items:
        raise ParamError(key, f"must be {spec.allowed()}, got {_short(value)}")
    return list(value)


def _short(value) -> str:
    """repr(value), cut short: a hostile value may be megabytes long."""
    text = repr(value)
    return text if len(text) <= 200 else text[:200] + "..."


def validate_constant(spec: ParamSpec, key: str, value, reach: Reach = Reach()):
    """The normalised value, or ParamError naming `key` and what is allowed.

    Coordinates and lengths must also stay within `reach` (the frame's, see Reach)."""
    if value is None:
        if spec.optional:
            return None
        raise ParamError(key, f"must be {spec.allowed()}, got nothing")
    kind = spec.kind
    if kind == "number":
        number_value = _as_number(spec, key, value)
        _check_bounds(spec, key, number_value, reach)
        return number_value
    if kind == "integer":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) and not (
                isinstance(value, float) and value.is_integer()):
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        if not -2**63 <= value < 2**63:
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        _check_bounds(spec, key, int(value), reach)
        return int(value)
    if kind == "flag":
        if not isinstance(value, bool):
            raise ParamError(key, f"must be true or false, got {_short(value)}")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in spec.choices:
            raise ParamError(key, f"must be {spec.allowed()}, got {_short(value)}")
        return value
    if kind == "text":
        return check_text(key, value, empty=True)
    if kind == "color":
        return _as_color(key, value)
    if kind == "colors":
        listed = isinstance(value, (list, tuple))
        values = _as_list(spec, key, value, 1) if listed else [value]
        return tuple(_as_color(f"{key}[{i}]" if listed else key, v) for i, v in enumerate(values))
    if kind == "point":
        return _validate_point(spec, key, value, reach)
    if kind == "points":
        items = _as_list(spec, key, value, max(spec.min_items, 1))
        return tuple(_validate_point(spec, f"{key}[{i}]", p, reach) for i, p in enumerate(items))
    if kind == "interval":
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 2:
            raise ParamError(key, f"must be {spec.allowed()}, got {_short(value)}")
        low, high = (_as_number(spec, key, v) for v in value)
        _check_bounds(spec, key, low, reach)
        _check_bounds(spec, key, high, reach)
        if low > high:
            raise ParamError(key, f"must be {spec.allowed()}, got {list(value)!r}")
        return (low, high)
    if kind == "numbers":
        items = _as_list(spec, key, value, spec.min_items)
        result = []
        for index, item in enumerate(items):
            number_value = _as_number(spec, f"{key}[{index}]", item)
            _check_bounds(spec, f"{key}[{index}]", number_value, reach)
            result.append(number_value)
        return tuple(result)
    if kind == "table":
        assert spec.validator is not None, "table() always gives a validator"
        try:
            return spec.validator(value, reach)
        except (ValueError, TypeError) as error:
            raise _table_error(key, str(error)) from None
    raise AssertionError(f"unknown parameter kind {kind}")


def _as_color(key: str, value) -> Color:
    try:
        return Color.parse(value)
    except ColorError as error:
        raise ParamError(key, str(error)) from None


def _table_error(key: str, message: str) -> ParamError:
    """A table validator's "strokes[2].width: reason" (or "[3]: reason" inside the value)
    as an error on that key path."""
    inside = re.match(r"(\[\d+\]):? (.*)", message, re.S)
    if inside:
        return ParamError(key + inside.group(1), inside.group(2))
    name = key.rsplit(".", 1)[-1]
    where, _, reason = message.partition(": ")
    if reason and (where == name or where.startswith((f"{name}[", f"{name}."))):
        return ParamError(key[:len(key) - len(name)] + where, reason)
    return ParamError(key, message)


def _key_frame(key: str, pair) -> float:
    """A key's frame: a finite number within ±KEY_FRAME_LIMIT."""
    if not isinstance(pair, (list, tuple)) or len(pair) != 2 or isinstance(pair[0], bool) \
            or not isinstance(pair[0], (int, float)):
        raise ParamError(key, f"must be [frame, value], got {_short(pair)}")
    if not (math.isfinite(pair[0]) and abs(pair[0]) <= KEY_FRAME_LIMIT):
        raise ParamError(f"{key}[0]", f"a key's frame must be a finite number within ±{KEY_FRAME_LIMIT:,}, "
                                      f"got {pair[0]!r}")
    return float(pair[0])


def validate_value(spec: ParamSpec, key: str, value, reach: Reach = Reach()):
    """A constant, or a keyframe table `{keys = [[frame, value], ...], easing = "..."}` → Track."""
    if isinstance(value, Track):
        return value
    if not isinstance(value, dict) or spec.kind == "table":
        return validate_constant(spec, key, value, reach)
    if not spec.animatable:
        raise ParamError(key, f"cannot be animated; must be {spec.allowed()}")
    unknown = set(value) - {"keys", "easing"}
    if unknown:
        raise ParamError(f"{key}.{sorted(unknown)[0]}", "unknown key in a keyframe track (use keys, easing)")
    easing = value.get("easing", "linear")
    if not isinstance(easing, str) or easing not in TRACK_EASINGS:
        raise ParamError(f"{key}.easing", f"must be one of {', '.join(TRACK_EASINGS)}, got {_short(easing)}")
    keys = value.get("keys")
    if not isinstance(keys, list) or not 1 <= len(keys) <= MAX_KEYS:
        raise ParamError(f"{key}.keys", f"must be a list of 1 to {MAX_KEYS} [frame, value] pairs, got {_short(keys)}")
    validated = []
    for index, pair in enumerate(keys):
        frame = _key_frame(f"{key}.keys[{index}]", pair)
        validated.append((frame, validate_constant(spec, f"{key}.keys[{index}][1]", pair[1], reach)))
    frames = [frame for frame, _ in validated]
    if any(b <= a for a, b in zip(frames, frames[1:])):
        raise ParamError(f"{key}.keys", f"frames must increase strictly, got {_short(frames)}")
    if spec.kind in ("points", "numbers") and len({len(v) for _, v in validated}) > 1:
        raise ParamError(f"{key}.keys", f"every key must have the same number of "
                                        f"{'points' if spec.kind == 'points' else 'numbers'}")
    return Track(tuple(validated), easing)


def resolve(spec: ParamSpec, value, frame: float):
    """The parameter's value at `frame` (tracks evaluated, in the kind's own form)."""
    if not isinstance(value, Track):
        return value
    current = value.value_at(frame)
    if spec.kind == "color":
        if isinstance(current, Color):
            return current
        return Color(*np.clip(current, 0.0, 1.0))
    if spec.kind == "integer":
        return int(round(float(current)))
    if spec.kind == "number":
        return float(current)
    if spec.kind in ("point", "interval", "numbers"):
        return tuple(float(c) for c in np.asarray(current).ravel())
    if spec.kind == "points":
        return tuple(map(tuple, np.asarray(current, dtype=np.float64)))
    return current


def track_values_for_interpolation(track: Track, spec: ParamSpec) -> Track:
    """Colours become RGBA arrays so the track can interpolate them."""
    if spec.kind != "color":
        return track
    return Track(tuple((f, np.array(v.rgba)) for f, v in track.keys), track.easing)


# --- records: lists of tables (strokes, polygons, solids, lights) -------------------------

def record_field(kind: str, doc: str = "", *, required: bool = False, default=None, low=None, high=None,
                 low_open: bool = False, choices: Sequence[str] = (), min_items: int = 1, dimension: int = 2,
                 units: str = "", validator: Callable[[Any, Reach], Any] | None = None) -> ParamSpec:
    """One key of a record: a parameter kind ("point" of `dimension` coordinates, "colors"
    for a colour or a list of them, "table" checked by `validator`), required, or with a
    default: a constant, or `derived(lambda item, _: ..., words)` from the keys declared
    before it. A key that falls back to a layer parameter reads `item.get(key, value)`."""
    return ParamSpec(kind, doc, low, high, low_open, tuple(choices), units, optional=not required,
                     animatable=False, min_items=min_items, dimension=dimension, follows_space=False,
                     validator=validator, default=default, required=required)


class Item:
    """A validated record: keys as attributes (absent optional keys hold their default)."""

    __slots__ = ("_values", "_hash")

    def __init__(self, values: dict):
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, name):
        if name.startswith("__") or name in ("_values", "_hash"):
            raise AttributeError(name)
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __reduce__(self):
        return (Item, (self._values,))

    def __setattr__(self, name, value):
        raise AttributeError("items are read-only")

    def get(self, name, default=None):
        value = self._values.get(name)
        return default if value is None else value

    def as_dict(self) -> dict:
        return dict(self._values)

    def __eq__(self, other):
        return isinstance(other, Item) and self._values == other._values

    def __hash__(self):
        # Records key caches looked up on every frame (a props layer's solids): the hash
        # is worked out once, on first use.
        try:
            return self._hash
        except AttributeError:
            object.__setattr__(self, "_hash", hash(tuple(sorted((k, repr(v)) for k, v in self._values.items()))))
            return self._hash

    def __repr__(self):
        return f"Item({self._values!r})"


def _record(label: str, index: int, entry, fields: Mapping[str, ParamSpec], reach: Reach) -> Item:
    where = f"{label}[{index}]"
    if isinstance(entry, Item):
        entry = entry.as_dict()
    if not isinstance(entry, dict):
        raise ValueError(f"{where}: must be a table with keys {', '.join(fields)}, got {_short(entry)}")
    unknown = sorted(set(entry) - set(fields))
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(sorted(fields))})")
    values = {}
    for name, spec in fields.items():
        if entry.get(name) is not None:
            values[name] = validate_constant(spec, f"{where}.{name}", entry[name], reach)
        elif spec.required:
            raise ValueError(f"{where}.{name}: missing{f' ({spec.doc})' if spec.doc else ''}")
        elif isinstance(spec.default, Derived):    # from the keys before it: compute(item so far, None)
            values[name] = spec.default.compute(Item(values), None)
        else:
            values[name] = spec.default
    return Item(values)


def item_list(label: str, fields: Mapping[str, ParamSpec], check: Callable[[Item, str], None] | None = None,
              min_items: int = 1) -> Callable[[Any, Reach], tuple[Item, ...]]:
    """A `table` validator for a list of records with the given keys (`record_field`s).
    `check(item, where)` may add cross-key rules (raise ValueError naming `where`)."""

    def validate(value, reach: Reach | None = None) -> tuple[Item, ...]:
        # Records this validator made come back as they are; anything else is checked.
        if isinstance(value, tuple) and min_items <= len(value) and all(
                isinstance(v, Item) and set(v.as_dict()) == set(fields) for v in value):
            return value
        if not isinstance(value, (list, tuple)) or not min_items <= len(value) <= MAX_ITEMS:
            raise ValueError(f"{label}: must be a list of {min_items} to {MAX_ITEMS} tables "
                             f"(keys: {', '.join(fields)}), got {_short(value)}")
        items = []
        for index, entry in enumerate(value):
            item = _record(label, index, entry, fields, reach or Reach())
            if check is not None:
                check(item, f"{label}[{index}]")
            items.append(item)
        return tuple(items)

    return validate


def describe(label: str, fields: Mapping[str, ParamSpec]) -> str:
    """One line listing a record's keys, for parameter docs."""
    keys = [f"{name}{'' if spec.required else '?'}" for name, spec in fields.items()]
    return f"list of {label} tables {{{', '.join(keys)}}}"
