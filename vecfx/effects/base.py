"""What every effect is made of: described parameters, a frame context and a registry.

An effect is a frozen parameter dataclass whose fields carry their own description
(kind, default, range or choices, units, one-line doc) plus a pure draw function
`draw(params, ctx) -> sequence of part Groups`. Validation, `vecfx effects NAME` and the
scene validator all read the same field metadata.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..control import EASINGS, Seeds, Track
from ..display import Color, ColorError

KINDS = ("number", "integer", "flag", "choice", "color", "point", "points", "interval",
         "numbers", "text", "table")
ANIMATABLE_KINDS = ("number", "integer", "color", "point", "points", "interval", "numbers")


class ParamError(ValueError):
    """An invalid parameter value; `key` is its key path (e.g. layer[0].params.wind)."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key = key
        self.reason = message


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
    dimension: int = 2              # coordinates per point (3 for world-space points)
    world: bool = True              # point kinds: [x, y, z] when the layer has space = "world"
    validator: Callable[[Any], Any] | None = None

    def allowed(self) -> str:
        """The allowed values in words, as error messages and `vecfx effects` print them."""
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "flag":
            return "true or false"
        if self.kind == "color":
            return "a colour: #rgb, #rrggbb, #rrggbbaa or a name"
        coordinates = "[x, y]" if self.dimension == 2 else "[x, y, z]"
        if self.kind == "point":
            return f"{coordinates}{' in frame pixels' if self.dimension == 2 else ' in world units'}"
        if self.kind == "points":
            return f"a list of at least {max(self.min_items, 1)} {coordinates} points"
        if self.kind == "text":
            return "a string"
        if self.kind == "table":
            return self.doc
        bounds = self.bounds_text()
        what = {"integer": "an integer", "number": "a number", "interval": "[low, high] with low <= high",
                "numbers": "a list of numbers"}[self.kind]
        return f"{what}{' in ' + bounds if bounds else ''}"

    def bounds_text(self) -> str:
        if self.low is not None and self.high is not None:
            return f"{'(' if self.low_open else '['}{_fmt(self.low)}, {_fmt(self.high)}]"
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {_fmt(self.low)}"
        if self.high is not None:
            return f"<= {_fmt(self.high)}"
        return ""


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


def points(default, doc, *, optional=True, min_items=2, dimension=2, units="px", world=True):
    return _param(None if default is None else tuple(map(tuple, default)),
                  ParamSpec("points", doc, optional=optional, min_items=min_items,
                            dimension=dimension, units=units, world=world))


def interval(default, doc, low=None, high=None, *, units=""):
    return _param(tuple(default), ParamSpec("interval", doc, low, high, units=units))


def numbers(default, doc, low=None, high=None, *, optional=False, min_items=1, units=""):
    return _param(None if default is None else tuple(default),
                  ParamSpec("numbers", doc, low, high, units=units, optional=optional,
                            min_items=min_items))


def text(default: str, doc):
    return _param(default, ParamSpec("text", doc, animatable=False))


def table(default, doc, validator: Callable[[Any], Any], *, optional=True):
    """A structured value (a matrix, a list of lights...) checked by `validator`, which
    returns the normalised value or raises ValueError with the reason."""
    return _param(default, ParamSpec("table", doc, optional=optional, animatable=False,
                                     validator=validator))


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

def _check_bounds(spec: ParamSpec, key: str, value: float):
    too_low = spec.low is not None and (value <= spec.low if spec.low_open else value < spec.low)
    too_high = spec.high is not None and value > spec.high
    if too_low or too_high or not math.isfinite(value):
        raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")


def _as_number(spec: ParamSpec, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
    return float(value)


def _validate_point(spec: ParamSpec, key: str, value) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != spec.dimension:
        raise ParamError(key, f"must be a point [{', '.join('xyz'[:spec.dimension])}], got {value!r}")
    coords = []
    for index, coordinate in enumerate(value):
        if isinstance(coordinate, bool) or not isinstance(coordinate, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(coordinate)):
            raise ParamError(f"{key}[{index}]", f"must be a finite number, got {coordinate!r}")
        coords.append(float(coordinate))
    return tuple(coords)


def validate_constant(spec: ParamSpec, key: str, value):
    """The normalised value, or ParamError naming `key` and what is allowed."""
    if value is None:
        if spec.optional:
            return None
        raise ParamError(key, f"must be {spec.allowed()}, got nothing")
    kind = spec.kind
    if kind == "number":
        number_value = _as_number(spec, key, value)
        _check_bounds(spec, key, number_value)
        return number_value
    if kind == "integer":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) and not (
                isinstance(value, float) and value.is_integer()):
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        _check_bounds(spec, key, int(value))
        return int(value)
    if kind == "flag":
        if not isinstance(value, bool):
            raise ParamError(key, f"must be true or false, got {value!r}")
        return value
    if kind == "choice":
        if value not in spec.choices:
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        return value
    if kind == "text":
        if not isinstance(value, str):
            raise ParamError(key, f"must be a string, got {value!r}")
        return value
    if kind == "color":
        try:
            return Color.parse(value)
        except ColorError as error:
            raise ParamError(key, str(error)) from None
    if kind == "point":
        return _validate_point(spec, key, value)
    if kind == "points":
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) < max(spec.min_items, 1):
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        return tuple(_validate_point(spec, f"{key}[{i}]", p) for i, p in enumerate(value))
    if kind == "interval":
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 2:
            raise ParamError(key, f"must be {spec.allowed()}, got {value!r}")
        low, high = (_as_number(spec, key, v) for v in value)
        _check_bounds(spec, key, low)
        _check_bounds(spec, key, high)
        if low > high:
            raise ParamError(key, f"must be {spec.allowed()}, got {list(value)!r}")
        return (low, high)
    if kind == "numbers":
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) < spec.min_items:
            raise ParamError(key, f"must be {spec.allowed()} (at least {spec.min_items}), got {value!r}")
        result = []
        for index, item in enumerate(value):
            number_value = _as_number(spec, f"{key}[{index}]", item)
            _check_bounds(spec, f"{key}[{index}]", number_value)
            result.append(number_value)
        return tuple(result)
    if kind == "table":
        assert spec.validator is not None, "table() always sets the validator"
        try:
            return spec.validator(value)
        except (ValueError, TypeError) as error:
            raise ParamError(key, str(error)) from None
    raise AssertionError(f"unknown parameter kind {kind}")


def validate_value(spec: ParamSpec, key: str, value):
    """A constant, or a keyframe table `{keys = [[frame, value], ...], easing = "..."}` → Track."""
    if isinstance(value, Track):
        return value
    if not isinstance(value, dict) or spec.kind == "table":
        return validate_constant(spec, key, value)
    if not spec.animatable:
        raise ParamError(key, f"cannot be animated; must be {spec.allowed()}")
    unknown = set(value) - {"keys", "easing"}
    if unknown:
        raise ParamError(f"{key}.{sorted(unknown)[0]}", "unknown key in a keyframe track (use keys, easing)")
    easing = value.get("easing", "linear")
    if easing not in EASINGS:
        raise ParamError(f"{key}.easing", f"must be one of {', '.join(EASINGS)}, got {easing!r}")
    keys = value.get("keys")
    if not isinstance(keys, list) or not keys:
        raise ParamError(f"{key}.keys", "must be a non-empty list of [frame, value] pairs")
    validated = []
    for index, pair in enumerate(keys):
        if not isinstance(pair, (list, tuple)) or len(pair) != 2 or isinstance(pair[0], bool) \
                or not isinstance(pair[0], (int, float)):
            raise ParamError(f"{key}.keys[{index}]", f"must be [frame, value], got {pair!r}")
        validated.append((float(pair[0]), validate_constant(spec, f"{key}.keys[{index}][1]", pair[1])))
    frames = [frame for frame, _ in validated]
    if frames != sorted(frames) or len(set(frames)) != len(frames):
        raise ParamError(f"{key}.keys", f"frames must increase strictly, got {frames}")
    if spec.kind == "points" and len({len(v) for _, v in validated}) > 1:
        raise ParamError(f"{key}.keys", "every key must have the same number of points")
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

    def spec(self, space: str = "screen") -> dict[str, ParamSpec]:
        known = specs(self.params)
        if space == "world":
            known = {k: dataclasses.replace(v, dimension=3) if v.kind in ("point", "points") and v.world else v
                     for k, v in known.items()}
        return known

    def validate(self, values: dict, prefix: str = "params", space: str = "screen") -> dict:
        """Check user values (constants or keyframe tables); unknown keys are errors."""
        known = self.spec(space)
        result = {}
        for key, value in values.items():
            if key not in known:
                close = ", ".join(sorted(known))
                raise ParamError(f"{prefix}.{key}", f"unknown parameter of {self.name} (known: {close})")
            checked = validate_value(known[key], f"{prefix}.{key}", value)
            if isinstance(checked, Track):
                checked = _track_values_for_interpolation(checked, known[key])
            result[key] = checked
        return result

    def instantiate(self, validated: Mapping, frame: float, environment=None):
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
             spaces: Sequence[str] = ("screen",), frame_key: Callable[[Any, FrameContext], Any] | None = None):
    """Decorator for a draw function: `@register("river", RiverParams, parts=(...))`.

    `environment` maps parameter names to functions of the scene's Environment (e.g.
    `{"wind": lambda env: env.wind}`); `spaces` says whether layers may use "world".
    """

    def decorate(draw):
        # typeshed's DataclassInstance declares no __dataclass_params__, which every dataclass has.
        if not dataclasses.is_dataclass(params) or not params.__dataclass_params__.frozen:  # type: ignore[attr-defined]
            raise TypeError(f"{name}: parameters must be a frozen dataclass")
        for f in dataclasses.fields(params):
            if "vecfx" not in f.metadata:
                raise TypeError(f"{name}.{f.name}: declare fields with vecfx.effects.base helpers")
        doc = ((draw.__doc__ or params.__doc__ or "").strip().splitlines() or [""])[0]
        for key in environment or {}:
            if key not in {f.name for f in dataclasses.fields(params)}:
                raise TypeError(f"{name}: environment names unknown parameter {key!r}")
        _REGISTRY[name] = Effect(name, params, draw, doc, tuple(parts), origin, background,
                                 dict(environment or {}), tuple(spaces), frame_key)
        return draw

    return decorate


def registry() -> dict[str, Effect]:
    return _REGISTRY
