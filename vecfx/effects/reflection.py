"""Reflections of lights on nearly still water: a rippled band widening toward the viewer.

As an animator draws it: a base line from the light's foot toward the viewer, short lines
across it on alternating sides, a spline through their free ends, two side curves
widening from start to end, and the band between them filled from light to water; slow
noise ripples it gently (group `reflection`, one `light-K` path per light). The centre line
never zig-zags steeper than `max_slope` (0.7) on screen, the short lines squeezed smoothly
below it, and the band keeps its width measured across the centre line, its sides followed
at 3 points per short line. In world space
a light is the lamp itself, mirrored in the water plane, and the band is built on the
plane and projected by the camera. The model, its rules and the source's names:
docs/models.md, section reflection.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..display import Color, Dots, Group, LinearGradient, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers, sample_beziers
from ..params import (
    Item,
    Reach,
    choice,
    color,
    derived,
    frame,
    integer,
    interval,
    item_list,
    number,
    point,
    record_field,
    table,
)
from . import _cost
from .base import FrameContext, register
from .river import water_level_field

_GRADIENT_STOPS = 7
_LINE_RADIX = 4096      # short line k of light i has identity i * 4096 + k (`lines` stops at 400)
_SIDE_SAMPLES = 3       # side points per short line: enough to follow the centre line's bends
_PROBE = 1e-3           # share of a base line's length used to measure how the picture scales it


class _LineStream(IntEnum):
    """Per short line draws on the reflection node (slow noise while `period` > 0)."""

    POSITION = 1     # jitter along the base line
    LENGTH = 2
    FLIP = 3         # whether its side repeats the last one's
    FIRST_SIDE = 4   # the side of a light's first line


# A light's foot and the end of its band, as shares of the frame's width and height.
_DEFAULT_LIGHTS = ((0.22, 0.30, 0.20, 0.92), (0.52, 0.27, 0.54, 0.95), (0.80, 0.31, 0.82, 0.90))
_DEFAULT_LAMPS = ((-6.0, 3.2, 16.0), (0.5, 3.6, 18.0), (6.5, 3.0, 15.0))
LIGHTS_DOC = ("a list of lights, each {start = [x, y], end = [x, y]} with optional light (colour), "
              "water (colour) and width ([start, end] px); world space: {position = [x, y, z], end = [x, y, z]?} "
              "with the same options, width in metres")


def _light_fields(world: bool) -> dict:
    """A light's keys: its foot and end on screen layers, the lamp itself on world-space ones."""
    if world:
        foot = {"position": record_field("point", "the lamp [x, y, z]", required=True, dimension=3)}
    else:
        foot = {"start": record_field("point", "the light's foot [x, y]", required=True)}
    return {
        **foot,
        "end": record_field("point", "where the band ends, toward the viewer", required=not world,
                            dimension=3 if world else 2),
        "light": record_field("color", "light colour (the layer's `light` if absent)"),
        "water": record_field("color", "water colour (the layer's `water` if absent)"),
        "width": record_field("numbers", "[start, end] band widths", low=0.0, min_items=2,
                              units="units" if world else "px"),
    }


def _check_light(item: Item, where: str) -> None:
    if item.width is not None and len(item.width) != 2:
        raise ValueError(f"{where}.width: must be [start, end] band widths, got {len(item.width)} numbers")


_SCREEN_LIGHTS = item_list("lights", _light_fields(world=False), _check_light)
_WORLD_LIGHTS = item_list("lights", _light_fields(world=True), _check_light)


def validate_lights(value, reach: Reach) -> tuple[Item, ...]:
    """The `lights` table: {start, end, light?, water?, width?} on screen layers,
    {position, end?, light?, water?, width?} on world-space layers (reach.space)."""
    return (_WORLD_LIGHTS if reach.space == "world" else _SCREEN_LIGHTS)(value, reach)


def _default_lights(params, ctx: FrameContext) -> tuple[Item, ...] | None:
    """Three lamps on a far bank, unless start_point gives the one light."""
    if params.start_point is not None:
        return None
    if ctx.space == "world":
        return validate_lights([{"position": lamp} for lamp in _DEFAULT_LAMPS], Reach(space="world"))
    size = np.array([ctx.width, ctx.height])
    return validate_lights([{"start": tuple(np.array(shares[:2]) * size), "end": tuple(np.array(shares[2:]) * size)}
                            for shares in _DEFAULT_LIGHTS], Reach())


@dataclass(frozen=True)
class ReflectionParams:
    """Lights reflected on nearly still water: a rippled band, widening and fading toward the viewer."""

    start_point: tuple | None = point(None, "single light: where the reflection starts (the light's foot; world "
                                      "space: the lamp); named so as not to clash with a layer's start frame")
    end_point: tuple | None = point(None, "single light: where it ends, toward the viewer")
    lights: tuple = table(derived(_default_lights, "three lights on a far bank (none with start_point)"),
                                 LIGHTS_DOC, validate_lights,
                                 world=derived(_default_lights, "three lamps on a far embankment (none with "
                                               "start_point)"))
    lines: int = integer(26, "short lines across the base line (source StN); more = rougher water", 2, 400,
                          animatable=False)
    min_length: float = number(frame(0.012), "short line length (source StLGM; world space: metres)", 0, 1e4,
                               units="px", world=0.06)
    length_jitter: float = number(frame(0.035), "short line length variation at the end (source V(StLG); world "
                                  "space: metres)", 0, 1e4, units="px", world=0.22)
    position_jitter: float = number(0.35, "short line position jitter, share of their spacing (source "
                                    "V(StLineP))", 0, 0.49)
    max_slope: float = number(0.7, "steepest slope of the centre line between neighbouring short lines' free ends, "
                              "seen in the picture (their offset across the base line over their distance along "
                              "it); longer short lines are squeezed smoothly below it (steeper than 2 swells the "
                              "band and reads as a corkscrew again)", 0.05, 2, units="")
    repeat: float = number(0.15, "chance a short line repeats the previous side instead of alternating", 0, 1)
    width: tuple = interval((0.014, 0.085), "band width at start and end, share of the frame's shorter "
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
                                "unset: across each base line)", units="")
    world_width: tuple = interval((0.2, 0.5), "world space: band width at the lamp's foot and at the end", 0,
                                  1e4, units="m")
    water_level: float = water_level_field()

    def __post_init__(self):
        if self.end_point is not None and self.start_point is None:
            raise ValueError("start_point, end_point: give both points or neither")
        if self.start_point is not None and self.end_point is None and len(self.start_point) != 3:
            raise ValueError("start_point, end_point: give both points or neither")
        if self.lights is not None and self.start_point is not None:
            raise ValueError("start_point: give either the `lights` table or start_point/end_point, not both")


def _lights(params: ReflectionParams, ctx: FrameContext) -> tuple[Item, ...]:
    """The lights drawn: the `lights` table, or start_point/end_point as a table of one."""
    if params.start_point is None:
        return params.lights
    foot = "position" if ctx.space == "world" else "start"
    return validate_lights([{foot: params.start_point, "end": params.end_point}], Reach(space=ctx.space))


@dataclass(frozen=True)
class _Bands:
    starts: np.ndarray      # (L, 2)
    ends: np.ndarray        # (L, 2)
    centres: np.ndarray     # (L, N, 2) central skeleton: the short lines' free ends
    normals: np.ndarray     # (L, 2) unit normal of each base line
    directions: np.ndarray  # (L, 2) unit direction of each base line, start to end
    widths: np.ndarray      # (L, 2) band width at the start and at the end


def world_base(params: ReflectionParams, ctx: FrameContext, lights: tuple[Item, ...]):
    """Per lamp: (feet (L, 3), ends (L, 3), mirror images (L, 3)) on/below the water plane."""
    level = params.water_level
    lamps = np.array([light.position for light in lights], dtype=np.float64)
    feet = lamps * [1, 0, 1] + [0, level, 0]
    mirrors = lamps * [1, -1, 1] + [0, 2 * level, 0]
    camera = np.asarray(ctx.camera.position, dtype=np.float64)
    drop = camera[1] - mirrors[:, 1]
    sees = (camera[1] > level + 1e-6) & (drop > 1e-6)
    t = np.where(sees, (camera[1] - level) / np.where(sees, drop, 1.0), 0.0)[:, None]
    ground = camera * [1, 0, 1] + [0, level, 0]
    specular = np.where(sees[:, None], camera + t * (mirrors - camera), feet + (ground - feet) / 3)
    # Never past 85% of the way to the camera's foot (the band would swamp the lens).
    limit = 0.85 * np.linalg.norm(ground - feet, axis=-1) / np.maximum(np.linalg.norm(specular - feet, axis=-1), 1e-9)
    ends = feet + np.minimum(params.reach, limit)[:, None] * (specular - feet)
    given = np.array([light.end is not None for light in lights])
    if given.any():
        ends[given] = np.array([light.end for light in lights if light.end is not None]) * [1, 0, 1] + [0, level, 0]
    return feet, ends, mirrors


def _bands(params: ReflectionParams, ctx: FrameContext, lights: tuple[Item, ...], seeds: Seeds) -> _Bands:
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
    lengths = params.min_length + u * np.abs(draw(_LineStream.LENGTH)) * params.length_jitter
    feet = starts[:, None] + along[..., None] * base[:, None]
    offsets = _slope_bounded(_sides(ids, params.repeat, seeds) * lengths, feet, normals, length,
                             params.max_slope, ctx)
    centres = feet + normals[:, None] * offsets[..., None]
    default = params.world_width if world else tuple(np.array(params.width) * ctx.size)
    widths = np.array([light.get("width", default) for light in lights], dtype=np.float64)
    return _Bands(starts, ends, centres, normals, direction, widths)


def _slope_bounded(offsets: np.ndarray, feet: np.ndarray, normals: np.ndarray, base_lengths: np.ndarray,
                   max_slope: float, ctx: FrameContext) -> np.ndarray:
    """The short lines' signed lengths (L, N), squeezed so the centre line never zig-zags steeper
    than `max_slope` in the picture.

    A line may reach `max_slope` times half the distance to its nearer neighbour along the
    base line, both measured on screen (perspective foreshortens the way along far more than
    the way across). A·tanh(x/A) keeps the source's short lengths as they are and their
    order, and bends the long ones smoothly below the reach, so slow noise stays slow.
    """
    screen = _screen(ctx, feet)
    gaps = np.linalg.norm(np.diff(screen, axis=1), axis=-1)
    nearer = np.minimum(np.concatenate([gaps[:, :1], gaps], axis=1), np.concatenate([gaps, gaps[:, -1:]], axis=1))
    probe = np.maximum(_PROBE * base_lengths, 1e-9)[:, :, None]
    across = np.linalg.norm(_screen(ctx, feet + normals[:, None] * probe) - screen, axis=-1) / probe[..., 0]
    reach = np.maximum(max_slope * nearer / 2 / np.maximum(across, 1e-12), 1e-12)
    return reach * np.tanh(offsets / reach)


def _band_sides(bands: _Bands) -> tuple[np.ndarray, np.ndarray]:
    """Left and right side curves (L, M, dim) of each band, start to end.

    They follow the spline through the free ends at `_SIDE_SAMPLES` points per short line,
    each moved across the base line (so a side never loops back) by half the band's width
    stretched by sqrt(1 + slope²): on a flank of the centre line the band keeps its width
    measured across it, not only across the base line.
    """
    centre = sample_beziers(catmull_rom_beziers(bands.centres), _SIDE_SAMPLES)
    tangents = np.gradient(centre, axis=1)
    along = np.einsum("lmd,ld->lm", tangents, bands.directions)
    across = np.einsum("lmd,ld->lm", tangents, bands.normals)
    slope = np.abs(across) / np.maximum(np.abs(along), 1e-12)
    u = np.linspace(0.0, 1.0, centre.shape[1])
    half = 0.5 * (bands.widths[:, :1] + (bands.widths[:, 1:] - bands.widths[:, :1]) * u[None, :])
    offset = bands.normals[:, None] * (half * np.sqrt(1.0 + slope ** 2))[..., None]
    return centre + offset, centre - offset


def _sides(ids: np.ndarray, repeat: float, seeds: Seeds) -> np.ndarray:
    """StOrt: ±1 per short line, alternating except where a draw says repeat."""
    flips = (seeds.uniform(ids, _LineStream.FLIP) >= repeat).astype(np.int64)
    flips[:, 0] = 0
    return np.where(np.cumsum(flips, axis=1) % 2 == 0, 1.0, -1.0) * np.where(
        seeds.uniform(ids[:, :1], _LineStream.FIRST_SIDE) < 0.5, 1.0, -1.0)


def _paint(params: ReflectionParams, light: Item, start, end) -> LinearGradient:
    lit, water = light.get("light", params.light), light.get("water", params.water)
    u = np.linspace(0.0, 1.0, _GRADIENT_STOPS)
    # Share of light colour: source cos(u pi/2) weights water at u=0; "end" mirrors it.
    weight = np.cos(u * np.pi / 2) if params.fade == "end" else 1.0 - np.cos(u * np.pi / 2)
    stops = tuple((float(s), water.mix(lit, float(w))) for s, w in zip(u, weight))
    return LinearGradient((float(start[0]), float(start[1])), (float(end[0]), float(end[1])), stops)


def _screen(ctx: FrameContext, points: np.ndarray) -> np.ndarray:
    """World points projected by the camera; screen points as they are."""
    return ctx.camera.project(points, ctx.width, ctx.height)[0] if ctx.space == "world" else points


def _depths(ctx: FrameContext, points: np.ndarray) -> np.ndarray | None:
    """Camera depth of world points (...,); None in screen space."""
    return ctx.camera.to_camera(points)[..., 2] if ctx.space == "world" else None


def _reflection_group(params: ReflectionParams, ctx: FrameContext, lights: tuple[Item, ...], bands: _Bands) -> Group:
    left, right = _band_sides(bands)
    outline = _screen(ctx, np.concatenate([left, right[:, ::-1]], axis=1))
    starts, ends = _screen(ctx, bands.starts), _screen(ctx, bands.ends)
    # A band lies on the water from under its lamp toward the viewer: it takes the depth of
    # its foot under the lamp, its far end, so that whatever stands on the water in front
    # of any of it counts as nearer (and the band stays beneath what floats on it).
    feet = _depths(ctx, bands.starts)
    beziers = catmull_rom_beziers(outline, closed=True)
    children = []
    for index, light in enumerate(lights):
        vertices, codes = cubic_subpaths(beziers[index], closed=True)
        children.append(Path(f"light-{index}", vertices, codes,
                             _paint(params, light, starts[index], ends[index]),
                             depth=None if feet is None else float(feet[index])))
    return Group("reflection", tuple(children))


def _debug_group(ctx: FrameContext, bands: _Bands) -> Group:
    base = _screen(ctx, np.stack([bands.starts, bands.ends], axis=1))
    vertices, codes = cubic_subpaths(catmull_rom_beziers(base))
    feet, free_ends = _depths(ctx, bands.starts), _depths(ctx, bands.centres)
    return Group("debug", (Path("base-lines", vertices, codes, None, Stroke(Color(1, 0, 0, 0.9), 1.0), feet),
                           Dots("free-ends", _screen(ctx, bands.centres).reshape(-1, 2), 1.5, Color(1, 0.5, 0, 1),
                                None if free_ends is None else free_ends.reshape(-1))))


def cost(params: ReflectionParams, ctx: FrameContext) -> float:
    """Elements of a frame: one closed band outline through 2 (_SIDE_SAMPLES x lines + 1) points per light."""
    lights = len(_lights(params, ctx))
    band = float(np.hypot(ctx.width, ctx.height)) * max(params.width[1] * ctx.size, params.min_length)
    return lights * (6 * (_SIDE_SAMPLES * params.lines + 1) + 2 + _cost.NODE) + _cost.painted(lights, band, ctx)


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
