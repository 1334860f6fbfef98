"""What every effect is made of: its parameters, a frame context and a registry.

An effect is a frozen parameter dataclass declared with `vecfx.params` (kind, default,
range or choices, units, one-line doc on each field) plus a pure draw function
`draw(params, ctx) -> sequence of part Groups`. The registry resolves every default
before it calls `draw` or `cost`, so those receive concrete values only.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ..camera import Camera
from ..control import Seeds, Track
from ..display import Color
from ..environment import Environment
from ..params import (
    ParamError,
    ParamSpec,
    Reach,
    resolve,
    resolve_defaults,
    specs,
    track_values_for_interpolation,
    validate_value,
)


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
    camera: Camera = dataclasses.field(default_factory=Camera)                # at this frame (world layers use it)
    environment: Environment = dataclasses.field(default_factory=Environment)  # at this frame
    background: Color | None = None
    space: str = "screen"           # "world": point parameters are world [x, y, z], project with camera
    # The layer's keyframed parameters by name: an effect whose elements travel at an
    # animated speed integrates it over the frames before this one.
    keyframes: Mapping[str, Track] = dataclasses.field(default_factory=dict)

    @property
    def time(self) -> float:
        return self.index / self.fps

    @property
    def size(self) -> float:
        """A frame-relative length unit: the shorter side of the frame."""
        return float(min(self.width, self.height))


@dataclass(frozen=True, eq=False)
class Occluder:
    """An opaque convex solid of a world-space layer: the convex hull of `points` (P, 3),
    world units; `name` is the group that draws it."""

    name: str
    points: np.ndarray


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
    # For effects whose drawing and occluders depend on the frame only through a small key
    # (a still painterly scene: its boil epoch), frame_key(params, ctx) returns that key and
    # the scene reuses the last drawing and occluders while the key, the parameters and the
    # context agree. Such an effect reads the environment only through the parameters
    # that follow it (`environment`), never from ctx.environment: the key leaves it out.
    frame_key: Callable[[Any, FrameContext], Any] | None = None
    # cost(params, ctx) estimates the elements one frame of the layer draws (the units are
    # in vecfx/effects/_cost.py); the scene refuses a layer whose frames would go past
    # ELEMENTS_PER_FRAME before anything is drawn, naming `cost_drivers`, the parameters
    # that drive the estimate. Effects without one (plugins) are not bounded.
    cost: Callable[[Any, FrameContext], float] | None = None
    cost_drivers: tuple[str, ...] = ()
    # occluders(params, ctx) gives the opaque solids a world-space layer paints, which
    # hide the marks of other world-space layers that lie behind them.
    occluders: Callable[[Any, FrameContext], Sequence[Occluder]] | None = None

    def spec(self, space: str = "screen") -> dict[str, ParamSpec]:
        known = specs(self.params)
        if space == "world":
            known = {k: dataclasses.replace(v, dimension=3) if v.kind in ("point", "points") and v.follows_space else v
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
                checked = track_values_for_interpolation(checked, known[key])
            result[key] = checked
        return result

    def instantiate(self, validated: Mapping[str, Any], frame: float, environment=None):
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


def _with_defaults(function: Callable[[Any, FrameContext], Any]) -> Callable[[Any, FrameContext], Any]:
    """`function(params, ctx)` called with every default resolved for the frame: the
    effect's code never asks whether a parameter was given."""

    @functools.wraps(function)
    def resolved(params, ctx: FrameContext):
        return function(resolve_defaults(params, ctx), ctx)

    return resolved


_REGISTRY: dict[str, Effect] = {}


def register(name: str, params: type, parts: Sequence[str] = (), origin: str = "vecfx",
             background: str = "#ffffff", environment: Mapping[str, Callable[[Any], Any]] | None = None,
             spaces: Sequence[str] = ("screen",), frame_key: Callable[[Any, FrameContext], Any] | None = None,
             cost: Callable[[Any, FrameContext], float] | None = None, cost_drivers: Sequence[str] = (),
             occluders: Callable[[Any, FrameContext], Sequence[Occluder]] | None = None):
    """Decorator for a draw function: `@register("river", RiverParams, parts=(...))`.

    `environment` maps parameter names to functions of the scene's Environment (e.g.
    `{"wind": lambda env: env.wind}`); `spaces` says whether layers may use "world";
    `cost(params, ctx)` estimates a frame's elements, driven by `cost_drivers`;
    `occluders(params, ctx)` names the opaque solids a world-space layer draws.
    """

    def decorate(draw):
        # typeshed's DataclassInstance leaves out __dataclass_params__, which every dataclass has.
        if not dataclasses.is_dataclass(params) or not cast(Any, params).__dataclass_params__.frozen:
            raise TypeError(f"{name}: parameters must be a frozen dataclass")
        for f in dataclasses.fields(params):
            if "vecfx" not in f.metadata:
                raise TypeError(f"{name}.{f.name}: declare fields with the vecfx.params helpers")
        doc = ((draw.__doc__ or params.__doc__ or "").strip().splitlines() or [""])[0]
        names = {f.name for f in dataclasses.fields(params)}
        for key in (*(environment or {}), *cost_drivers):
            if key not in names:
                raise TypeError(f"{name}: environment or cost_drivers name unknown parameter {key!r}")
        resolving_draw = _with_defaults(draw)
        _REGISTRY[name] = Effect(name, params, resolving_draw, doc, tuple(parts), origin, background,
                                 dict(environment or {}), tuple(spaces),
                                 None if frame_key is None else _with_defaults(frame_key),
                                 None if cost is None else _with_defaults(cost), tuple(cost_drivers),
                                 None if occluders is None else _with_defaults(occluders))
        return resolving_draw

    return decorate


def registry() -> dict[str, Effect]:
    return _REGISTRY
