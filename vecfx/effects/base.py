"""What every effect is made of: described parameters, a frame context and a registry.

An effect is a frozen parameter dataclass whose fields carry their own description
(kind, default, range or choices, units, one-line doc) plus a pure draw function
`draw(params, ctx) -> sequence of part Groups`. Validation, `vecfx effects NAME` and the
scene validator all read the same field metadata.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import unicodedata
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..brush.tables import MAX_ITEMS
from ..control import EASINGS, Seeds, Track
from ..display import Color, ColorError

KINDS = ("number", "integer", "flag", "choice", "color", "point", "points", "interval",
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
ELEMENTS_PER_FRAME = 1_000_000   # estimated elements (see Effect.cost) of all layers of one frame
PIXEL_UNITS = ("px", "px/frame")  # lengths (and speeds) in frame pixels: bounded by the frame's reach
WORLD_UNITS = ("units", "m")      # lengths in world units


class ParamError(ValueError):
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
    def of_frame(width: int, height: int, space: str = "screen") -> "Reach":
        return Reach(float(REACH * max(width, height)), WORLD_REACH, space)

    def bound(self, units: str) -> tuple[float, str] | None:
        """(magnitude bound, the bound in words) of values in `units`, or None."""
        if units in PIXEL_UNITS:
            return self.pixels, f"within ±{_fmt(self.pixels)} px ({REACH} x the frame's larger side)"
        if units in WORLD_UNITS:
            return self.world, f"within ±{_fmt(self.world)} world units"
        return None

    def limit(self, spec: "ParamSpec") -> tuple[float, str] | None:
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
    optional: bool = False          # None allowed: the effect picks a frame-relative value
    animatable: bool = True
    min_items: int = 0
    max_items: int = MAX_ITEMS
    dimension: int = 2              # coordinates per point (3 for world-space points)
    world: bool = True              # point kinds: [x, y, z] when the layer has space = "world"
    validator: Callable[[Any, "Reach"], Any] | None = None

    def allowed(self) -> str:
        """The allowed values in words, as error messages and `vecfx effects` print them."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "flag":
            return "true or false"
        if self.kind == "color":
            return "a colour: #rgb, #rrggbb, #rrggbbaa or a name"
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
            return self.doc
        bounds = self.bounds_text()
        what = {"integer": "an integer", "number": "a number", "interval": "[low, high] with low <= high",
                "numbers": f"a list of {self.min_items} to {self.max_items} numbers"}[self.kind]
        reach = f", at most {REACH} x the frame's larger side" if self.units in PIXEL_UNITS else ""
        return f"{what}{' in ' + bounds if bounds else ''}{reach}"

    def bounds_text(self) -> str:
        if self.low is None and self.high is None:
            return ""
        if self.high is None:
            return f"{'>' if self.low_open else '>='} {_fmt(self.low)}"
        if self.low is None:
            return f"<= {_fmt(self.high)}"
        return f"{'(' if self.low_open else '['}{_fmt(self.low)}, {_fmt(self.high)}]"


def _fmt(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _param(default, spec: ParamSpec):
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: default, metadata={"vecfx": spec})
    return field(default=default, metadata={"vecfx": spec})


def number(default, doc, low=None, high=None, *, low_open=False, units="", optional=False,
           animatable=True):
    return _param(default, ParamSpec("number", doc, low, high, low_open, units=units,
                                     optional=optional, animatable=animatable))


def integer(default, doc, low=None, high=None, *, units="", optional=False, animatable=True):
    return _param(default, ParamSpec("integer", doc, low, high, units=units, optional=optional,
                                     animatable=animatable))


def flag(default: bool, doc):
    return _param(default, ParamSpec("flag", doc, animatable=False))


def choice(default: str, options: Sequence[str], doc):
    return _param(default, ParamSpec("choice", doc, choices=tuple(options), animatable=False))


def color(default: str, doc, *, optional=False):
    return _param(Color.parse(default) if default is not None else None,
                  ParamSpec("color", doc, optional=optional))


def point(default, doc, *, optional=True, dimension=2, units="px", world=True):
    """A position; with `world` it becomes [x, y, z] on layers with space = "world"."""
    return _param(None if default is None else tuple(default),
                  ParamSpec("point", doc, optional=optional, dimension=dimension, units=units, world=world))


def points(default, doc, *, optional=True, min_items=2, max_items=MAX_ITEMS, dimension=2, units="px", world=True):
    return _param(None if default is None else tuple(map(tuple, default)),
                  ParamSpec("points", doc, optional=optional, min_items=min_items, max_items=max_items,
                            dimension=dimension, units=units, world=world))


def interval(default, doc, low=None, high=None, *, units=""):
    return _param(tuple(default), ParamSpec("interval", doc, low, high, units=units))


def numbers(default, doc, low=None, high=None, *, optional=False, min_items=1, max_items=MAX_ITEMS, units=""):
    return _param(None if default is None else tuple(default),
                  ParamSpec("numbers", doc, low, high, units=units, optional=optional,
                            min_items=min_items, max_items=max_items))


def text(default: str, doc):
    return _param(default, ParamSpec("text", doc, animatable=False))


def table(default, doc, validator: Callable[[Any, Reach], Any] | Callable[[Any], Any], *, optional=True):
    """A structured value (a matrix, a list of lights...) checked by `validator(value,
    reach)`, which returns the normalised value or raises ValueError with the reason
    (coordinates and lengths in it must stay within `reach`, see Reach). A validator that
    takes the value only is called without the reach."""
    return _param(default, ParamSpec("table", doc, optional=optional, animatable=False,
                                     validator=_with_reach(validator)))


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


def check_travel(speed: float, wavelength: int, samples: int) -> None:
    """Travelling waves (river, jet): moving more than half a wavelength a frame reads as
    backward motion, and a wave needs at least two wavelengths of track."""
    if abs(speed) > wavelength / 2:
        raise ValueError(f"speed: |speed| must be at most wavelength / 2 = {wavelength / 2:g} samples per frame "
                         f"(faster reads as backward motion), got {speed:g}")
    if wavelength * 2 > samples:
        raise ValueError(f"wavelength: must be at most samples / 2 = {samples // 2}, got {wavelength}")


def check_ground_area(value) -> None:
    """A world rectangle [x_min, z_min, x_max, z_max] on the ground (rain, snow), or None."""
    if value is not None and (len(value) != 4 or not (value[0] < value[2] and value[1] < value[3])):
        raise ValueError(f"area: must be [x_min, z_min, x_max, z_max] with x_min < x_max and z_min < z_max, "
                         f"got {list(value)}")


def check_direction(name: str, vector) -> None:
    """A direction (light, normal) must have a length to be normalised."""
    if vector is not None and not np.any(vector):
        raise ValueError(f"{name}: must not be the zero vector")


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
    bound, words = reach.limit(spec)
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
        try:
            return Color.parse(value)
        except ColorError as error:
            raise ParamError(key, str(error)) from None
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
        try:
            return spec.validator(value, reach)
        except (ValueError, TypeError) as error:
            raise _table_error(key, str(error)) from None
    raise AssertionError(f"unknown parameter kind {kind}")


def _table_error(key: str, message: str) -> ParamError:
    """A table validator's "strokes[2].width: reason" as an error on that key path."""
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
    if not isinstance(easing, str) or easing not in EASINGS:
        raise ParamError(f"{key}.easing", f"must be one of {', '.join(EASINGS)}, got {_short(easing)}")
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


def _track_values_for_interpolation(track: Track, spec: ParamSpec) -> Track:
    """Colours become RGBA arrays so the track can interpolate them."""
    if spec.kind != "color":
        return track
    return Track(tuple((f, np.array(v.rgba)) for f, v in track.keys), track.easing)


# --- frame context and registry -------------------------------------------------------

@dataclass(frozen=True)
class FrameContext:
    """What an effect may know about the frame it draws: no files, no renderer."""

    index: int
    fps: float
    width: int
    height: int
    seeds: Seeds
    frames: int | None = None
    debug: bool = False
    camera: Any = None              # vecfx.camera.Camera at this frame (space = "world" layers)
    environment: Any = None         # vecfx.environment.Environment at this frame, if the scene has one
    background: Color | None = None
    space: str = "screen"           # "world": point parameters are world [x, y, z], project with camera

    @property
    def time(self) -> float:
        return self.index / self.fps

    @property
    def size(self) -> float:
        """A frame-relative length unit: the shorter side of the frame."""
        return float(min(self.width, self.height))


@dataclass(frozen=True)
class Effect:
    name: str
    params: type
    draw: Callable[[Any, FrameContext], Sequence[Any]]
    doc: str
    parts: tuple[str, ...] = ()
    origin: str = "vecfx"
    background: str = "#ffffff"     # what `vecfx render --effect` shows it on by default
    # Parameter name → function(Environment) giving its value when the layer leaves it unset.
    environment: Mapping[str, Callable[[Any], Any]] = dataclasses.field(default_factory=dict)
    spaces: tuple[str, ...] = ("screen",)
    # For effects whose drawing depends on the frame only through a small key (a still
    # painterly scene: its boil epoch), frame_key(params, ctx) returns that key and the
    # scene reuses the last drawing while the key, the parameters and the context agree.
    frame_key: Callable[[Any, FrameContext], Any] | None = None
    # cost(params, ctx) estimates the elements one frame of the layer draws (the units are
    # in vecfx/effects/_cost.py); the scene refuses a layer whose frames would go past
    # ELEMENTS_PER_FRAME before anything is drawn, naming `cost_drivers`, the parameters
    # that drive the estimate. Effects without one (plugins) are not bounded.
    cost: Callable[[Any, FrameContext], float] | None = None
    cost_drivers: tuple[str, ...] = ()

    def spec(self, space: str = "screen") -> dict[str, ParamSpec]:
        known = specs(self.params)
        if space == "world":
            known = {k: dataclasses.replace(v, dimension=3) if v.kind in ("point", "points") and v.world else v
                     for k, v in known.items()}
        return known

    def validate(self, values: dict, prefix: str = "params", space: str = "screen", reach: Reach | None = None) -> dict:
        """Check user values (constants or keyframe tables); unknown keys are errors.
        Coordinates and lengths must stay within `reach` (default: the largest frame's)."""
        known = self.spec(space)
        reach = dataclasses.replace(reach or Reach(), space=space)
        result = {}
        for key, value in values.items():
            if key not in known:
                close = ", ".join(sorted(known))
                raise ParamError(f"{prefix}.{key}", f"unknown parameter of {self.name} (known: {close})")
            checked = validate_value(known[key], f"{prefix}.{key}", value, reach)
            if isinstance(checked, Track):
                checked = _track_values_for_interpolation(checked, known[key])
            result[key] = checked
        return result

    def instantiate(self, validated: dict, frame: float, environment=None):
        """The parameter dataclass at `frame`, tracks resolved; parameters the layer left
        unset that follow the environment take its value (clipped to their range)."""
        known = specs(self.params)
        values = {k: resolve(known[k], v, frame) for k, v in validated.items()}
        if environment is not None:
            for key, follow in self.environment.items():
                if key not in values:
                    values[key] = _clip_to_spec(known[key], follow(environment))
        return self.params(**values)


def _clip_to_spec(spec: ParamSpec, value):
    if spec.kind == "number" and isinstance(value, (int, float)):
        low = -math.inf if spec.low is None else spec.low
        high = math.inf if spec.high is None else spec.high
        return float(min(max(value, low), high))
    return value


_REGISTRY: dict[str, Effect] = {}


def register(name: str, params: type, parts: Sequence[str] = (), origin: str = "vecfx",
             background: str = "#ffffff", environment: Mapping[str, Callable[[Any], Any]] | None = None,
             spaces: Sequence[str] = ("screen",), frame_key: Callable[[Any, FrameContext], Any] | None = None,
             cost: Callable[[Any, FrameContext], float] | None = None, cost_drivers: Sequence[str] = ()):
    """Decorator for a draw function: `@register("river", RiverParams, parts=(...))`.

    `environment` maps parameter names to functions of the scene's Environment (e.g.
    `{"wind": lambda env: env.wind}`); `spaces` says whether layers may use "world";
    `cost(params, ctx)` estimates a frame's elements, driven by `cost_drivers`.
    """

    def decorate(draw):
        if not dataclasses.is_dataclass(params) or not params.__dataclass_params__.frozen:
            raise TypeError(f"{name}: parameters must be a frozen dataclass")
        for f in dataclasses.fields(params):
            if "vecfx" not in f.metadata:
                raise TypeError(f"{name}.{f.name}: declare fields with vecfx.effects.base helpers")
        doc = ((draw.__doc__ or params.__doc__ or "").strip().splitlines() or [""])[0]
        names = {f.name for f in dataclasses.fields(params)}
        for key in (*(environment or {}), *cost_drivers):
            if key not in names:
                raise TypeError(f"{name}: environment or cost_drivers name unknown parameter {key!r}")
        _REGISTRY[name] = Effect(name, params, draw, doc, tuple(parts), origin, background,
                                 dict(environment or {}), tuple(spaces), frame_key, cost, tuple(cost_drivers))
        return draw

    return decorate


def registry() -> dict[str, Effect]:
    return _REGISTRY
