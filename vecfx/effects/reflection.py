"""Reflections of lights on nearly still water (EFFECTS.md §2.5).

Drawing steps: the undistorted reflection, a base line from the light's foot (`start`)
toward the viewer (`end`) → StN short lines across it, alternating sides → a spline
through their free ends (the central skeleton) → two side curves whose distance from it
grows from start to end → the band between them, coloured from light to water.

- Short line i: base point `start + u (end - start)` with u = i / StN, moved along the
  base line by `position_jitter` (a share of the line spacing, so the order never
  changes) and of length `StLG_i = min_length + u * rnd() * length_jitter` (irregularity
  grows along the line), on side StOrt_i: alternating, repeating the previous side with
  probability `repeat` (identity-seeded, so a reflection keeps its character).
- Still water still moves a little: the rnd() draws of length and position are slow
  value noise over time (`period` frames per noise cell), so the band ripples gently and
  no line ever jumps; `period = 0` freezes it.
- Colour: the source's cosine blend `Lt + cos(u pi/2) (Wt - Lt)` puts the water colour
  at the start. For a light on the far bank the reflection is brightest by the light, so
  the default `fade = "end"` runs the same cosine the other way (light at the start,
  fading to water toward the viewer); `fade = "start"` is the source's formula. The band
  is one Path per light filled with a linear gradient sampling that cosine.
- Several lights: the `lights` table (each item start, end and optionally light, water,
  width); without it, the top-level `start_point`/`end_point` (animatable: a car's
  light moving along a beach; not `start`/`end`, which name a layer's frame range) make
  one light, and with neither a row of three lamps on a far
  bank is shown.

World space (`space = "world"`): a light is the lamp itself, world [x, y, z]: table
items `{position = [x, y, z], ...}` (or `start_point` = the lamp; default: three lamps
on a far embankment). Its image is the lamp mirrored in the water plane y = `water_level`
(default: the environment's `water`): M = (x, 2 water - y, z). The base skeleton runs on
the water from the lamp's foot F = (x, water, z) toward the viewer, through the point S
where the camera sees M (the ray camera → M crossing the plane, so the band passes
through the mirrored lamp on screen), to E = F + `reach` (S - F), at most 85% of the way to
the camera's foot (or `end_point` / item `end`, put on the plane). Short lines lie along `shore` (a world direction, the
embankment face meets the water along it; default: horizontal, perpendicular to the
base line), i.e. parallel to the embankment face and the water surface. Lengths
(`min_length`, `length_jitter`, defaults 0.06 and 0.22 m) and band widths
(`world_width`, [at F, at E] m; item `width`) are in metres; all is built on the
plane and projected, so the band narrows with distance by perspective. A camera at or
below the water sees no image: the base then runs a third of the way toward the camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..display import Color, ColorError, Dots, Group, LinearGradient, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers
from . import _cost
from .base import FrameContext, register
from ..params import MAX_ITEMS, choice, color, integer, interval, number, point, table
from .river import water_height

_GRADIENT_STOPS = 7
_LINE_RADIX = 4096      # short line k of light i has identity i * 4096 + k (`lines` stops at 400)


class _LineStream(IntEnum):
    """Per short line draws on the reflection node (slow noise while `period` > 0)."""

    POSITION = 1     # jitter along the base line
    LENGTH = 2
    FLIP = 3         # whether its side repeats the last one's
    FIRST_SIDE = 4   # the side of a light's first line
_DEFAULT_LIGHTS = ((0.22, 0.30, 0.20, 0.92), (0.52, 0.27, 0.54, 0.95), (0.80, 0.31, 0.82, 0.90))
LIGHTS_DOC = ("a list of lights, each {start = [x, y], end = [x, y]} with optional light (colour), "
              "water (colour) and width ([start, end] px); world space: {position = [x, y, z], end = [x, y, z]?}")


@dataclass(frozen=True)
class Light:
    start: tuple             # screen: the light's foot; world: the lamp [x, y, z]
    end: tuple | None
    light: Color | None = None
    water: Color | None = None
    width: tuple | None = None


def _point(item: int, key: str, value, reach, dimension: int = 2) -> tuple:
    bound, words = reach.bound("px" if dimension == 2 else "units")
    if not isinstance(value, (list, tuple)) or len(value) != dimension or not all(
            isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in value):
        raise ValueError(f"lights[{item}].{key}: must be a point [{', '.join('xyz'[:dimension])}], got {value!r}")
    if max(abs(c) for c in value) > bound:
        raise ValueError(f"lights[{item}].{key}: coordinates must be {words}, got {value!r}")
    return tuple(float(c) for c in value)


def _colour(item: int, key: str, value) -> Color | None:
    if value is None:
        return None
    try:
        return Color.parse(value)
    except ColorError as error:
        raise ValueError(f"lights[{item}].{key}: {error}") from None


def validate_lights(value, reach):
    """The `lights` table: a list of {start, end, light?, water?, width?} on screen layers,
    of {position, end?, light?, water?, width?} on world-space layers (reach.space)."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple)) or not 1 <= len(value) <= MAX_ITEMS:
        raise ValueError(f"must be {LIGHTS_DOC} (1 to {MAX_ITEMS} lights), got {value!r}")
    world = reach.space == "world"
    lights = []
    for item, entry in enumerate(value):
        if isinstance(entry, Light):
            if len(entry.start) != (3 if world else 2):
                raise ValueError(f"lights[{item}]: a {'world-space' if world else 'screen'} light needs "
                                 f"{'a position [x, y, z]' if world else 'start and end [x, y]'}")
            lights.append(entry)
            continue
        if not isinstance(entry, dict):
            raise ValueError(f"lights[{item}]: must be a table {{start = [x, y], end = [x, y], ...}}, got {entry!r}")
        unknown = set(entry) - {"start", "end", "position", "light", "water", "width"}
        if unknown:
            raise ValueError(f"lights[{item}].{sorted(unknown)[0]}: unknown key (known: start, end, position, light, "
                             "water, width)")
        wrong = "start" if world else "position"
        if wrong in entry:
            raise ValueError(f"lights[{item}].{wrong}: " + ("world-space layers give each light a position "
                             "[x, y, z] (and optionally an end)" if world else "screen layers give each light a "
                             "start and an end [x, y]; position is for world-space layers"))
        for key in (("position",) if world else ("start", "end")):
            if key not in entry:
                raise ValueError(f"lights[{item}].{key}: missing")
        width = entry.get("width")
        if width is not None:
            bound, words = reach.bound("units" if world else "px")
            if not isinstance(width, (list, tuple)) or len(width) != 2 or not all(
                    isinstance(w, (int, float)) and not isinstance(w, bool) and math.isfinite(w) and 0 <= w <= bound
                    for w in width):
                raise ValueError(f"lights[{item}].width: must be [start, end] widths >= 0, {words}, got {width!r}")
            width = (float(width[0]), float(width[1]))
        if world:
            end = None if entry.get("end") is None else _point(item, "end", entry["end"], reach, 3)
            start = _point(item, "position", entry["position"], reach, 3)
        else:
            start, end = _point(item, "start", entry["start"], reach), _point(item, "end", entry["end"], reach)
        lights.append(Light(start, end,
                            _colour(item, "light", entry.get("light")), _colour(item, "water", entry.get("water")),
                            width))
    return tuple(lights)


@dataclass(frozen=True)
class ReflectionParams:
    """Lights reflected on nearly still water: a rippled band, widening and fading toward the viewer."""

    lights: tuple | None = table(None, LIGHTS_DOC, validate_lights)
    start_point: tuple | None = point(None, "single light: where the reflection starts (the light's foot); "
                                      "named so as not to clash with a layer's start frame")
    end_point: tuple | None = point(None, "single light: where it ends, toward the viewer")
    lines: int = integer(26, "short lines across the base line (source StN); more = rougher water", 2, 400,
                          animatable=False)
    min_length: float | None = number(None, "short line length (source StLGM; default: relative to the frame)",
                                      0, 1e4, units="px", optional=True)
    length_jitter: float | None = number(None, "short line length variation at the end (source V(StLG))", 0, 1e4,
                                         units="px", optional=True)
    position_jitter: float = number(0.35, "short line position jitter, share of their spacing (source "
                                    "V(StLineP))", 0, 0.49)
    repeat: float = number(0.15, "chance a short line repeats the previous side instead of alternating", 0, 1)
    width: tuple | None = interval((0.014, 0.085), "band width at start and end, share of the frame's shorter "
                                   "side (per-light `width` in the table is in px)", 0, 1)
    period: float = number(10.0, "frames per cell of the slow noise that ripples the band; 0 freezes it", 0, 1000,
                           units="frames")
    light: Color = color("#ffe7a3", "light colour")
    water: Color = color("#14233b", "water colour the band fades into")
    fade: str = choice("end", ("end", "start"), "end: brightest at the start (a light on the far bank); start: "
                       "the source's formula, water colour at the start")
    reach: float = number(1.4, "world space: base line length, multiples of the way from the lamp's foot to its "
                          "mirror image", 0.1, 20)
    shore: tuple | None = point(None, "direction of the short lines (world: along the embankment face at the water; "
                                "default: across the base line)", units="")
    world_width: tuple = interval((0.2, 0.5), "world space: band width at the lamp's foot and at the end", 0,
                                  1e4, units="m")
    water_level: float | None = number(None, "world space: water plane height (default: the environment's "
                                       "water)", -1e6, 1e6, units="m", optional=True)

    def __post_init__(self):
        if self.end_point is not None and self.start_point is None:
            raise ValueError("start_point, end_point: give both points or neither")
        if self.start_point is not None and self.end_point is None and len(self.start_point) != 3:
            raise ValueError("start_point, end_point: give both points or neither")
        if self.lights is not None and self.start_point is not None:
            raise ValueError("start_point: give either the `lights` table or start_point/end_point, not both")


_DEFAULT_LAMPS = ((-6.0, 3.2, 16.0), (0.5, 3.6, 18.0), (6.5, 3.0, 15.0))


def _lights(params: ReflectionParams, ctx: FrameContext) -> list[Light]:
    if ctx.space == "world":
        if params.lights is not None:
            return list(params.lights)
        if params.start_point is not None:
            return [Light(params.start_point, params.end_point)]
        return [Light(lamp, None) for lamp in _DEFAULT_LAMPS]
    if params.lights is not None:
        return list(params.lights)
    if params.start_point is not None:
        return [Light(params.start_point, params.end_point)]
    size = np.array([ctx.width, ctx.height])
    return [Light(tuple(np.array(light[:2]) * size), tuple(np.array(light[2:]) * size)) for light in _DEFAULT_LIGHTS]


@dataclass(frozen=True)
class _Bands:
    starts: np.ndarray      # (L, 2)
    ends: np.ndarray        # (L, 2)
    centres: np.ndarray     # (L, N, 2) central skeleton: the short lines' free ends
    normals: np.ndarray     # (L, 2) unit normal of each base line
    half: np.ndarray        # (L, N) half band width


def world_base(params: ReflectionParams, ctx: FrameContext, lights: list[Light]):
    """Per lamp: (feet (L, 3), ends (L, 3), mirror images (L, 3)) on/below the water plane."""
    level = water_height(ctx, params.water_level)
    lamps = np.array([light.start for light in lights], dtype=np.float64)
    feet = lamps * [1, 0, 1] + [0, level, 0]
    mirrors = lamps * [1, -1, 1] + [0, 2 * level, 0]
    camera = np.asarray(ctx.camera.position, dtype=np.float64)
    drop = camera[1] - mirrors[:, 1]
    sees = (camera[1] > level + 1e-6) & (drop > 1e-6)
    t = np.where(sees, (camera[1] - level) / np.where(sees, drop, 1.0), 0.0)[:, None]
    specular = np.where(sees[:, None], camera + t * (mirrors - camera),
                        feet + (camera * [1, 0, 1] + [0, level, 0] - feet) / 3)
    # Never past 85% of the way to the camera's foot (the band would swamp the lens).
    ground = camera * [1, 0, 1] + [0, level, 0]
    limit = 0.85 * np.linalg.norm(ground - feet, axis=-1) / np.maximum(np.linalg.norm(specular - feet, axis=-1), 1e-9)
    ends = feet + np.minimum(params.reach, limit)[:, None] * (specular - feet)
    given = np.array([light.end is not None for light in lights])
    if given.any():
        ends[given] = np.array([light.end for light in lights if light.end is not None]) * [1, 0, 1] + [0, level, 0]
    return feet, ends, mirrors


def _bands(params: ReflectionParams, ctx: FrameContext, lights: list[Light], seeds: Seeds) -> _Bands:
    world = ctx.space == "world"
    if world:
        starts, ends, _ = world_base(params, ctx, lights)
    else:
        starts = np.array([light.start for light in lights], dtype=np.float64)
        ends = np.array([light.end for light in lights], dtype=np.float64)
    base = ends - starts
    length = np.maximum(np.linalg.norm(base, axis=-1, keepdims=True), 1e-9)
    direction = base / length
    if params.shore is not None:
        shore = np.array(params.shore, dtype=np.float64) * ([1, 0, 1] if world else 1)
        normals = np.broadcast_to(shore / max(float(np.linalg.norm(shore)), 1e-9), direction.shape)
    elif world:   # horizontal, across the base line
        normals = np.stack([direction[:, 2], np.zeros(len(direction)), -direction[:, 0]], axis=-1)
        normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-9)
    else:
        normals = np.stack([direction[:, 1], -direction[:, 0]], axis=-1)
    count = params.lines + 1
    u = np.arange(count) / params.lines
    ids = combine_ids(np.arange(len(lights))[:, None], np.arange(count)[None, :], _LINE_RADIX)
    time = ctx.index / params.period if params.period > 0 else 0.0
    draw = ((lambda stream: seeds.noise(ids, time, stream)) if params.period > 0
            else (lambda stream: seeds.rnd(ids, stream)))
    along = u + params.position_jitter / params.lines * draw(_LineStream.POSITION) * (u > 0) * (u < 1)
    minimum = params.min_length if params.min_length is not None else (0.06 if world else 0.012 * ctx.size)
    jitter = params.length_jitter if params.length_jitter is not None else (0.22 if world else 0.035 * ctx.size)
    lengths = minimum + u * np.abs(draw(_LineStream.LENGTH)) * jitter
    sides = _sides(ids, params.repeat, seeds)
    centres = (starts[:, None] + along[..., None] * base[:, None]
               + normals[:, None] * (sides * lengths)[..., None])
    default = params.world_width if world else tuple(np.array(params.width) * ctx.size)
    widths = np.array([light.width if light.width is not None else default for light in lights], dtype=np.float64)
    half = 0.5 * (widths[:, :1] + (widths[:, 1:] - widths[:, :1]) * u[None, :])
    return _Bands(starts, ends, centres, normals, half)


def _sides(ids: np.ndarray, repeat: float, seeds: Seeds) -> np.ndarray:
    """StOrt: ±1 per short line, alternating except where a draw says repeat."""
    flips = (seeds.uniform(ids, _LineStream.FLIP) >= repeat).astype(np.int64)
    flips[:, 0] = 0
    return np.where(np.cumsum(flips, axis=1) % 2 == 0, 1.0, -1.0) * np.where(
        seeds.uniform(ids[:, :1], _LineStream.FIRST_SIDE) < 0.5, 1.0, -1.0)


def _paint(params: ReflectionParams, light: Light, start, end) -> LinearGradient:
    lit = light.light or params.light
    water = light.water or params.water
    u = np.linspace(0.0, 1.0, _GRADIENT_STOPS)
    # Share of light colour: source cos(u pi/2) weights water at u=0; "end" mirrors it.
    weight = np.cos(u * np.pi / 2) if params.fade == "end" else 1.0 - np.cos(u * np.pi / 2)
    stops = tuple((float(s), water.mix(lit, float(w))) for s, w in zip(u, weight))
    return LinearGradient((float(start[0]), float(start[1])), (float(end[0]), float(end[1])), stops)


def _screen(ctx: FrameContext, points: np.ndarray) -> np.ndarray:
    """World points projected by the camera; screen points as they are."""
    return ctx.camera.project(points, ctx.width, ctx.height)[0] if ctx.space == "world" else points


def _reflection_group(params: ReflectionParams, ctx: FrameContext, lights: list[Light], bands: _Bands) -> Group:
    left = bands.centres + bands.normals[:, None] * bands.half[..., None]
    right = bands.centres - bands.normals[:, None] * bands.half[..., None]
    outline = _screen(ctx, np.concatenate([left, right[:, ::-1]], axis=1))
    starts, ends = _screen(ctx, bands.starts), _screen(ctx, bands.ends)
    beziers = catmull_rom_beziers(outline, closed=True)
    children = []
    for index, light in enumerate(lights):
        vertices, codes = cubic_subpaths(beziers[index], closed=True)
        children.append(Path(f"light-{index}", vertices, codes,
                             _paint(params, light, starts[index], ends[index])))
    return Group("reflection", tuple(children))


def _debug_group(ctx: FrameContext, bands: _Bands) -> Group:
    base = _screen(ctx, np.stack([bands.starts, bands.ends], axis=1))
    vertices, codes = cubic_subpaths(catmull_rom_beziers(base))
    return Group("debug", (Path("base-lines", vertices, codes, None, Stroke(Color(1, 0, 0, 0.9), 1.0)),
                           Dots("free-ends", _screen(ctx, bands.centres).reshape(-1, 2), 1.5, Color(1, 0.5, 0, 1))))


def cost(params: ReflectionParams, ctx: FrameContext) -> float:
    """Elements of a frame: one closed band outline through 2 (lines + 1) points per light."""
    lights = len(params.lights) if params.lights is not None else len(_DEFAULT_LIGHTS)
    band = float(np.hypot(ctx.width, ctx.height)) * max(params.width[1] * ctx.size, params.min_length or 0.0)
    return lights * (6 * (params.lines + 1) + 2 + _cost.NODE) + _cost.painted(lights, band, ctx)


@register("reflection", ReflectionParams, parts=("reflection",), background="#14233b", spaces=("screen", "world"),
          cost=cost, cost_drivers=("lights", "lines"))
def draw(params: ReflectionParams, ctx: FrameContext) -> list[Group]:
    """Lights reflected on nearly still water: a rippled band, widening and fading toward the viewer."""
    lights = _lights(params, ctx)
    bands = _bands(params, ctx, lights, ctx.seeds.child("reflection"))
    parts = [_reflection_group(params, ctx, lights, bands)]
    if ctx.debug:
        parts.append(_debug_group(ctx, bands))
    return parts
