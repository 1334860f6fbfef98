"""Snow: three depth levels of flakes drifting down wavy tracks; gusts turn the tracks.

Drawing steps, as an animator draws them: the back level of small, faint, slow flakes →
the middle level → the large, bright, fast front flakes. Each level is a set of wavy
tracks (a tilted base line and an interpolating spline through offsets to either side),
a positional controller sliding down each (`_tracks.slide`, as in heavy rain); the wind
carries every flake along the integral of the base direction over its past. In world
space the tracks run from a plane above the ground down to it and the projected flakes go
through the same skin. On screen no level's flakes step more than `max_step` (0.16) of
their spacing, frame height / sqrt(density), per frame: denser levels are thinned, so the
eye can follow each flake. Groups `back`, `middle`, `front` (`halo-0`, `halo-1`, `flakes`).
The model, its rules and the source's names: docs/models.md, section "snow".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import combine_ids
from ..display import Color, Dots, Group, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers
from ..params import color as color_param, derived, frame, number, numbers
from . import _cost
from ._tracks import (
    AREA_AROUND_CAMERA,
    LEVELS,
    WORLD_CELL,
    WORLD_TRACKS,
    Slots,
    depth_levels,
    lattice,
    mean_period,
    on_screen,
    slide,
    world_box,
    world_cells,
    world_ground,
    world_presence,
)
from .base import FrameContext, check_ground_area, register

_FRONT_MIX = {"back": 0.0, "middle": 0.5, "front": 1.0}    # far_color → color
_FIZZLE_SHARE = {"back": 1.0, "middle": 0.5, "front": 0.0}  # of `fizzle`
_TRACK_SPACING = 1.0 / 800.0               # mean anchor spacing, share of the frame height
_PERIOD = (0.45, 0.85)                     # track slot period range, frame heights
_SLOT_JITTER = 0.2
_WAVE_POINTS = (3, 5)
_POINT_JITTER = 0.2                        # of the spacing of the wave points
_BREATHE = 0.3                             # offset variation, share of the offset
_BREATHE_PERIOD = 4.0                      # seconds
_SIZE_SPREAD = (0.7, 1.3)
_FIZZLE_HEIGHTS = (0.15, 0.9)              # share of the frame height
_FIZZLE_FADE = 0.05                        # shrink distance, share of the frame height
_HALOS = ((1.65, 0.10), (1.3, 0.22))      # (radius, opacity) shares: a soft edge
_MAX_TILT = 1.3                            # |angle| + gust amplitude: tracks must still fall


class _GustStream(IntEnum):
    """The gust node's one draw."""

    ANGLE = 0        # the wind angle's slow noise


class _TrackStream(IntEnum):
    """Per-track draws on a level's (or world space's) tracks node, beside the lattice
    offsets or cell places `_tracks` draws there."""

    PERIOD = 2       # slot period
    PHASE = 3        # slot phase
    TURN = 5         # world: the wave plane's turn about the vertical


class _WaveStream(IntEnum):
    """Draws of a track's wave, on the waves node: per wave point, or per track."""

    ALONG = 0        # a point's jitter along the base line
    SIDE = 1         # which side the first point swings to (per track)
    BREATHE = 2      # a point's offset breathing
    ACROSS = 3       # a point's offset from the base line
    POINTS = 4       # how many points the wave has (per track)


class _FlakeStream(IntEnum):
    """Per-flake draws, on the flakes node."""

    SIZE = 0
    FIZZLE = 1       # whether it fizzles
    FIZZLE_HEIGHT = 2


def _increasing(name: str, values: tuple) -> None:
    if len(values) != 3:
        raise ValueError(f"{name}: give three values (back, middle, front), got {list(values)}")
    if not values[0] < values[1] < values[2]:
        raise ValueError(f"{name}: must increase from back to middle to front (nearer is "
                         f"{'larger' if name == 'sizes' else 'faster'}), got {list(values)}")


@dataclass(frozen=True)
class SnowParams:
    """Snow: three depth levels of flakes drifting down wavy tracks; gusts turn the tracks."""

    angle: float = number(0.2, "tilt of the tracks' base lines from vertical, radians; + drifts toward +x",
                          -1.0, 1.0, units="rad")
    crossing: float = number(2.0, "seconds a front flake takes to travel one frame height along its track "
                             "(source: about two)", 0.2, 60, units="s", animatable=False)
    speeds: tuple = numbers((0.35, 0.6, 1.0), "speed of each level (back, middle, front), share of the front "
                            "speed; must increase", 0.02, 1.0, min_items=3, max_items=3)
    density: tuple = numbers((260, 110, 30), "mean flakes in view per level (back, middle, front), per square "
                             "of frame height (a 16:9 frame shows 1.78 times as many)", 0, 20000, min_items=3,
                             max_items=3)
    sizes: tuple = numbers((frame(0.0025), frame(0.005), frame(0.0095)), "mean flake radius per level (back, "
                           "middle, front), px; must increase", 0, 1e6, min_items=3, max_items=3, units="px")
    sway: float = number(0.045, "wave of the front tracks: perpendicular offset of their 3 to 5 points, share "
                         "of the track length (deeper levels sway less)", 0, 0.25)
    front_sway: float | None = number(None, "wave of the front tracks (the source's per-level sway vectors), share "
                                      "of the track length; unset: `sway` (screen only)", 0, 0.25, optional=True)
    middle_sway: float | None = number(None, "wave of the middle tracks, share of the track length; unset: `sway` "
                                       "x the middle speed share (screen only)", 0, 0.25, optional=True)
    back_sway: float | None = number(None, "wave of the back tracks, share of the track length; unset: `sway` x "
                                     "the back speed share (screen only)", 0, 0.25, optional=True)
    max_step: float = number(0.16, "farthest a flake may move in one frame, share of its level's flake spacing "
                             "(frame height / sqrt(density)), so the eye can follow each flake; a level too "
                             "dense for its speed is thinned to it, with a warning", 0.02, 10)
    gust: tuple = numbers((0.0, 3.0), "gusts [amplitude, period]: the tracks turn by smooth noise of this "
                          "amplitude (rad), changing about once a period (s); e.g. [0.5, 1.5] for a blizzard",
                          0, 1e6, min_items=2, max_items=2)
    fizzle: float = number(0.75, "share of back flakes that melt away at random heights inside the frame "
                           "(half that share in the middle level)", 0, 1)
    color: Color = color_param("#ffffff", "front flakes")
    far_color: Color = color_param("#b7c5dab3", "back flakes (middle flakes are halfway to `color`)")
    area: tuple | None = numbers(None, "world space: [x_min, z_min, x_max, z_max] world rectangle the snow falls "
                                 "on", -1e6, 1e6, optional=True, min_items=4, max_items=4, units="units",
                                 world=AREA_AROUND_CAMERA)
    top: float | None = number(None, "world space: height (world y) of the plane the flakes start from", -1e6, 1e6,
                               units="units", optional=True,
                               world=derived(lambda _, ctx: world_ground(ctx) + 10.0, "ground + 10"))
    flakes: float = number(10.0, "world space: mean flakes in the air per square unit of the area", 0, 500)
    flake_size: float = number(0.03, "world space: mean flake radius, units (on screen it follows the depth)",
                               0, 1e3, low_open=True, units="units")

    def __post_init__(self):
        _increasing("speeds", self.speeds)
        if len(self.density) != 3:
            raise ValueError(f"density: give three values (back, middle, front), got {list(self.density)}")
        if self.sizes is not None:
            _increasing("sizes", self.sizes)
            if self.sizes[0] <= 0:
                raise ValueError(f"sizes: radii must be > 0, got {list(self.sizes)}")
        if len(self.gust) != 2 or self.gust[1] <= 0:
            raise ValueError(f"gust: must be [amplitude, period] with period > 0 seconds, got {list(self.gust)}")
        check_ground_area(self.area)
        if abs(self.angle) + self.gust[0] > _MAX_TILT:
            raise ValueError(f"gust: |angle| + amplitude must be at most {_MAX_TILT} rad so flakes keep falling, "
                             f"got {abs(self.angle) + self.gust[0]:g}")


@dataclass(frozen=True)
class _Level:
    """Per-level figures derived from the parameters and the frame."""

    name: str
    speed: float         # px per frame along the base line
    radius: float        # mean flake radius, px
    sway: float          # offset amplitude, px
    length: float        # track length U, px
    start: float         # y of the anchors (just above the frame)
    presence: float


def _level_sway(params: SnowParams, level: str) -> float:
    """The level's wave, share of its track length: its own, or `sway` times the level's
    speed share (far tracks wave less on screen: parallax)."""
    own = getattr(params, f"{level}_sway")
    return params.sway * params.speeds[LEVELS.index(level)] if own is None else own


def followable_density(params: SnowParams, fps: float) -> np.ndarray:
    """Flakes per square of frame height drawn per level (back, middle, front): `density`,
    or fewer where a level would step more than `max_step` of its flakes' spacing per frame.

    A level of density D has one flake per square of side H / sqrt(D) and steps
    speed × H / (crossing × fps) per frame. Beyond about a sixth of that side, the nearest
    flake in the next frame is too often another one (for scattered flakes 1 − exp(−π s²),
    s the step in sides) and the snowfall sparkles instead of drifting. Thinning, rather than
    slowing, keeps `crossing` and lets `density` animate: a speed that changed from frame to
    frame would move every flake at once.
    """
    steps = np.array(params.speeds) / (params.crossing * fps)      # per frame, in frame heights
    return np.minimum(np.maximum(params.density, 0.0), (params.max_step / steps) ** 2)


def _levels(params: SnowParams, ctx: FrameContext) -> list[_Level]:
    sizes = params.sizes
    tilt = min(abs(params.angle) + params.gust[0], _MAX_TILT)
    density = followable_density(params, ctx.fps)
    if np.any(density < np.array(params.density)):
        warnings.warn(f"density: at crossing {params.crossing:g} s flakes this dense step more than max_step = "
                      f"{params.max_step:g} of their spacing per frame and sparkle instead of drifting; drawing "
                      f"{', '.join(f'{value:.4g}' for value in density)} per level (raise crossing or max_step)",
                      stacklevel=2)
    front_speed = ctx.height / (params.crossing * ctx.fps)
    spacing = _TRACK_SPACING * ctx.height
    low, high = _PERIOD
    effective_period = mean_period(low, high) * ctx.height
    result = []
    for index, name in enumerate(LEVELS):
        radius = sizes[index]
        start = -(2.0 * _SIZE_SPREAD[1] * radius + 0.02 * ctx.height)
        sway = _level_sway(params, name)
        length = (ctx.height - start + 2.0 * _SIZE_SPREAD[1] * radius) / np.cos(tilt) * (1.0 + 2.0 * sway)
        presence = density[index] * spacing * np.cos(params.angle) * effective_period / ctx.height ** 2
        result.append(_Level(name, front_speed * params.speeds[index], radius, sway * length, length, start,
                             float(min(presence, 1.0))))
    return result


def wind_angles(params: SnowParams, ctx: FrameContext, ages: np.ndarray) -> np.ndarray:
    """Base-line direction angle at `ages` frames before ctx.index (gusts as slow noise)."""
    amplitude, period = params.gust
    if amplitude == 0:
        return np.full(np.shape(ages), params.angle)
    times = (ctx.index - np.asarray(ages, dtype=np.float64)) / (period * ctx.fps)
    return params.angle + amplitude * ctx.seeds.child("snow", "gust").noise(np.zeros(np.shape(ages), np.int64),
                                                                            times, _GustStream.ANGLE)


def _carried(params: SnowParams, ctx: FrameContext, speed: float, ages: np.ndarray) -> np.ndarray:
    """Displacement (N, 2) of flakes of `ages` frames since they left their anchors: the
    integral of speed times the base direction over each flake's past."""
    if params.gust[0] == 0:
        return ages[:, None] * speed * np.array([np.sin(params.angle), np.cos(params.angle)])
    steps = np.arange(int(np.ceil(ages.max(initial=0.0))) + 2, dtype=np.float64)
    angles = wind_angles(params, ctx, steps)
    directions = np.stack([np.sin(angles), np.cos(angles)], axis=-1)
    cumulative = np.concatenate([np.zeros((1, 2)), np.cumsum(0.5 * (directions[1:] + directions[:-1]), axis=0)])
    return speed * np.stack([np.interp(ages, steps, cumulative[:, 0]), np.interp(ages, steps, cumulative[:, 1])], -1)


@dataclass(frozen=True)
class SnowTracks:
    """The anchors and slot lattice of one level's tracks (the skeleton's fixed part)."""

    level: _Level
    ids: np.ndarray          # (T,)
    anchors: np.ndarray      # (T, 2) start of each base line
    period: np.ndarray       # (T,) slot period, px along the base line
    phase: np.ndarray        # (T,)


def snow_tracks(params: SnowParams, ctx: FrameContext, level: _Level) -> SnowTracks:
    """Anchors spread along a line above the frame, wide enough for any drift the wind allows."""
    seeds = ctx.seeds.child("snow", level.name)
    extreme = (params.angle - params.gust[0], params.angle + params.gust[0])
    left = -level.length * max(np.sin(extreme[1]), 0.0) - level.sway - level.radius * 3
    right = ctx.width - level.length * min(np.sin(extreme[0]), 0.0) + level.sway + level.radius * 3
    ids, offsets = lattice(left, right, _TRACK_SPACING * ctx.height, seeds)
    anchors = np.stack([offsets, np.full(len(ids), level.start)], axis=-1)
    period = seeds.uniform(ids, _TrackStream.PERIOD, *_PERIOD) * ctx.height
    return SnowTracks(level, ids, anchors, period, seeds.uniform(ids, _TrackStream.PHASE) * period)


def track_waves(ctx: FrameContext, tracks: SnowTracks, rows: np.ndarray, count: int):
    """Local control points (R, count + 2, 2) of the wavy tracks `rows`: (along, across)
    from the base line's start, through the offset tips, to its end."""
    seeds = ctx.seeds.child("snow", tracks.level.name, "waves")
    ids = tracks.ids[rows]
    points = np.arange(1, count + 1)
    point_ids = combine_ids(ids[:, None], points, 8)
    length = tracks.level.length
    along = length * (points + _POINT_JITTER * seeds.rnd(point_ids, _WaveStream.ALONG)) / (count + 1)
    side = np.where(seeds.uniform(ids, _WaveStream.SIDE) < 0.5, -1.0, 1.0)[:, None] * (-1.0) ** points
    breathe = 1.0 + _BREATHE * seeds.noise(point_ids, ctx.time / _BREATHE_PERIOD, _WaveStream.BREATHE)
    across = side * tracks.level.sway * seeds.uniform(point_ids, _WaveStream.ACROSS, 0.5, 1.0) * breathe
    ends = np.zeros((len(ids), 1))
    return np.stack([np.concatenate([ends, along, ends + length], axis=1),
                     np.concatenate([ends, across, ends], axis=1)], axis=-1)


def _wave_counts(ctx: FrameContext, tracks: SnowTracks, rows: np.ndarray) -> np.ndarray:
    low, high = _WAVE_POINTS
    draw = ctx.seeds.child("snow", tracks.level.name, "waves").uniform(tracks.ids[rows], _WaveStream.POINTS)
    return low + np.floor(draw * (high - low + 1)).astype(np.int64)


def _on_waves(ctx: FrameContext, tracks: SnowTracks, rows: np.ndarray,
              along: np.ndarray) -> np.ndarray:
    """Local (along, across) points (N, 2) of flakes at base positions `along` on tracks `rows`."""
    local = np.zeros((len(rows), 2))
    counts = _wave_counts(ctx, tracks, rows)
    for count in range(_WAVE_POINTS[0], _WAVE_POINTS[1] + 1):
        mine = np.flatnonzero(counts == count)
        if len(mine) == 0:
            continue
        # A track carries several flakes: its waves are built once (counter-based draws
        # give each track the same waves in any batch) and every flake picks its segment.
        track_rows, flake_track = np.unique(rows[mine], return_inverse=True)
        control = track_waves(ctx, tracks, track_rows, count)
        beziers = catmull_rom_beziers(control)                       # (tracks, count + 1, 4, 2)
        knots = control[flake_track, :, 0]
        u = along[mine]
        segment = np.clip((knots[:, 1:-1] <= u[:, None]).sum(axis=1), 0, count)
        start, end = knots[np.arange(len(mine)), segment], knots[np.arange(len(mine)), segment + 1]
        s = np.clip((u - start) / (end - start), 0.0, 1.0)[:, None]
        b = beziers[flake_track, segment]
        r = 1.0 - s
        local[mine] = r ** 3 * b[:, 0] + 3 * r * r * s * b[:, 1] + 3 * r * s * s * b[:, 2] + s ** 3 * b[:, 3]
    return local


@dataclass(frozen=True)
class Flakes:
    """The flakes of one level in one frame."""

    level: str
    track_ids: np.ndarray    # (N,)
    ids: np.ndarray          # (N,) flake identity (stable while it falls)
    centres: np.ndarray      # (N, 2) px (world units, (N, 3), before projection)
    radii: np.ndarray        # (N,) after fizzling (a fizzled flake is not listed), px (world units)
    fizzling: np.ndarray     # (N,) bool: this flake melts away at `ends`
    ends: np.ndarray         # (N,) y at which a fizzling flake is gone (inf for the others)
    depths: np.ndarray | None = None   # world, after projection: (N,) camera depth of each flake's centre


def flake_positions(params: SnowParams, ctx: FrameContext) -> dict[str, Flakes]:
    """Every level's visible flakes in frame ctx.index (the model that `draw` skins)."""
    result = {}
    angle_now = float(wind_angles(params, ctx, np.zeros(1))[0])
    along_now = np.array([np.sin(angle_now), np.cos(angle_now)])
    across_now = np.array([np.cos(angle_now), -np.sin(angle_now)])
    for level in _levels(params, ctx):
        tracks = snow_tracks(params, ctx, level)
        seeds = ctx.seeds.child("snow", level.name, "slots")
        slots = slide(tracks.ids, tracks.period, tracks.phase, level.speed * ctx.index, np.zeros(len(tracks.ids)),
                      np.full(len(tracks.ids), level.length), level.presence, _SLOT_JITTER, seeds)
        carried = tracks.anchors[slots.track] + _carried(params, ctx, level.speed, slots.along / level.speed)
        # The wave moves a flake at most (1 + breathing) * sway off its carried point.
        reach = (1.0 + _BREATHE) * level.sway + 2.0 * _SIZE_SPREAD[1] * level.radius
        near = on_screen(carried, ctx.width, ctx.height, reach)
        slots = Slots(slots.track[near], slots.ids[near], slots.along[near])
        carried = carried[near]
        local = _on_waves(ctx, tracks, slots.track, slots.along)
        centres = carried + (local[:, :1] - slots.along[:, None]) * along_now + local[:, 1:] * across_now
        flake_seeds = ctx.seeds.child("snow", level.name, "flakes")
        radii = level.radius * flake_seeds.uniform(slots.ids, _FlakeStream.SIZE, *_SIZE_SPREAD)
        fizzling = flake_seeds.uniform(slots.ids, _FlakeStream.FIZZLE) < params.fizzle * _FIZZLE_SHARE[level.name]
        ends = np.where(fizzling, ctx.height * flake_seeds.uniform(slots.ids, _FlakeStream.FIZZLE_HEIGHT,
                                                                   *_FIZZLE_HEIGHTS), np.inf)
        radii = radii * np.clip((ends - carried[:, 1]) / (_FIZZLE_FADE * ctx.height), 0.0, 1.0)
        inside = (radii > 0) & on_screen(centres, ctx.width, ctx.height, radii)
        result[level.name] = Flakes(level.name, tracks.ids[slots.track][inside], slots.ids[inside],
                                    centres[inside], radii[inside], fizzling[inside], ends[inside])
    return result


def _level_group(params: SnowParams, flakes: Flakes) -> Group:
    paint = params.far_color.mix(params.color, _FRONT_MIX[flakes.level])
    halos = tuple(Dots(f"halo-{index}", flakes.centres, flakes.radii * size, paint.with_alpha(paint.a * alpha),
                       flakes.depths) for index, (size, alpha) in enumerate(_HALOS))
    return Group(flakes.level, halos + (Dots("flakes", flakes.centres, flakes.radii, paint, flakes.depths),))


def _debug_group(params: SnowParams, ctx: FrameContext, flakes: dict[str, Flakes]) -> Group:
    """The current wavy tracks of the front flakes, drawn with today's wind direction."""
    angle = float(wind_angles(params, ctx, np.zeros(1))[0])
    rotation = np.array([[np.sin(angle), np.cos(angle)], [np.cos(angle), -np.sin(angle)]])
    level = _levels(params, ctx)[-1]
    tracks = snow_tracks(params, ctx, level)
    rows = np.flatnonzero(np.isin(tracks.ids, flakes["front"].track_ids))
    children = []
    counts = _wave_counts(ctx, tracks, rows)
    for count in np.unique(counts):
        mine = rows[counts == count]
        control = track_waves(ctx, tracks, mine, int(count)) @ rotation + tracks.anchors[mine][:, None]
        vertices, codes = cubic_subpaths(catmull_rom_beziers(control))
        children.append(Path(f"tracks-{count}", vertices, codes, None, Stroke(Color(1, 0.4, 0.1, 0.5), 0.8)))
    return Group("debug", tuple(children))


# --- world space: the skeleton in world units, projected ------------------------------------

_WORLD_FALL = 2.2          # units per second times `crossing`: 1.1 units/s for the source's two seconds
_WORLD_PERIOD = (1.0, 1.9) # track slot period range, units along the base line
_WORLD_NEAR = 1.2          # flakes nearer the camera than this are left out (no lens-sized blobs)
_WORLD_FADE = 40.0         # and those farther than this: lost in the snowfall
_WORLD_SETTLE = 0.05       # a flake shrinks away over this height above the ground (settling)
_SMALLEST = 0.4            # px: smaller flakes keep this radius


def _world_level(params: SnowParams, ctx: FrameContext, fall: float) -> _Level:
    tilt = min(abs(params.angle) + params.gust[0], _MAX_TILT)
    sway = params.sway * params.speeds[-1]
    length = fall / np.cos(tilt) * (1.0 + 2.0 * sway)
    low, high = _WORLD_PERIOD
    presence = world_presence(params.flakes, mean_period(low, high), fall / np.cos(params.angle))
    return _Level("world", _WORLD_FALL / params.crossing / ctx.fps, params.flake_size, sway * length, length, 0.0,
                  presence)


def world_flake_skeleton(params: SnowParams, ctx: FrameContext) -> Flakes:
    """The flakes of frame ctx.index in world units (level "world"): centres (N, 3) on wavy
    world tracks from the top plane down to the ground, radii in units.

    As on screen, a flake is carried by the wind (its track's base direction integrated
    over its past, + angle toward world +x) and swings off it on the wavy spline; the
    wave lies in a vertical plane turned at random about the vertical per track, so the
    snowfall swirls in depth as well as across the screen.
    """
    seeds = ctx.seeds.child("snow", "world")
    area, top = world_box(params)
    fall = max(top - world_ground(ctx), 1e-6)
    level = _world_level(params, ctx, fall)
    ids, xz = world_cells(area, WORLD_TRACKS, seeds)
    # Start upwind, so that the mean track lands inside the area.
    anchors = np.stack([xz[:, 0] - fall * np.tan(params.angle), np.full(len(ids), top), xz[:, 1]], axis=-1)
    period = seeds.uniform(ids, _TrackStream.PERIOD, *_WORLD_PERIOD)
    tracks = SnowTracks(level, ids, anchors, period, seeds.uniform(ids, _TrackStream.PHASE) * period)
    slots = slide(ids, period, tracks.phase, level.speed * ctx.index, np.zeros(len(ids)),
                  np.full(len(ids), level.length), level.presence, _SLOT_JITTER, seeds.child("slots"))
    carried_2d = _carried(params, ctx, level.speed, slots.along / level.speed)
    carried = anchors[slots.track] + np.stack([carried_2d[:, 0], -carried_2d[:, 1], np.zeros(len(slots.ids))], -1)
    local = _on_waves(ctx, tracks, slots.track, slots.along)
    angle_now = float(wind_angles(params, ctx, np.zeros(1))[0])
    along_now = np.array([np.sin(angle_now), -np.cos(angle_now), 0.0])
    turn = np.pi * seeds.uniform(ids[slots.track], _TrackStream.TURN)
    side = np.stack([np.cos(turn), np.zeros(len(turn)), np.sin(turn)], axis=-1)
    side -= (side @ along_now)[:, None] * along_now
    side /= np.maximum(np.linalg.norm(side, axis=-1, keepdims=True), 1e-12)
    centres = carried + (local[:, :1] - slots.along[:, None]) * along_now + local[:, 1:] * side
    radii = level.radius * seeds.child("flakes").uniform(slots.ids, _FlakeStream.SIZE, *_SIZE_SPREAD)
    count = len(slots.ids)
    return Flakes("world", ids[slots.track], slots.ids, centres, radii, np.zeros(count, bool), np.full(count, np.inf))


def world_flakes(params: SnowParams, ctx: FrameContext) -> dict[str, Flakes]:
    """The world flakes projected, with their camera depths: radii are the camera's px per
    unit at each flake times its radius (at least 0.4 px), shrinking away as it settles on
    the ground; sorted into the levels by depth band, farthest first in each; too near, too
    far and off screen left out."""
    flakes, camera = world_flake_skeleton(params, ctx), ctx.camera
    centres, depth, _ = camera.project(flakes.centres, ctx.width, ctx.height)
    settle = np.clip((flakes.centres[:, 1] - world_ground(ctx)) / _WORLD_SETTLE, 0.0, 1.0)
    radii = np.maximum(flakes.radii * camera.scale_at(depth, ctx.height), _SMALLEST) * settle
    seen = ((depth > _WORLD_NEAR) & (depth < _WORLD_FADE) & (radii > 0)
            & on_screen(centres, ctx.width, ctx.height, radii * _HALOS[0][0]))
    levels = depth_levels(seen, depth, camera)
    return {level: Flakes(level, flakes.track_ids[mine], flakes.ids[mine], centres[mine], radii[mine],
                          flakes.fizzling[mine], flakes.ends[mine], depth[mine]) for level, mine in levels.items()}


def cost(params: SnowParams, ctx: FrameContext) -> float:
    """Elements of a frame: the flakes in view (each three dots: two halos and the flake),
    a tenth of an element for every track slot the model walks, and the gust
    integration's steps over a flake's fall."""
    if ctx.space == "world":
        (x_min, z_min, x_max, z_max), top = world_box(params)
        fall = max(top - world_ground(ctx), 1e-6)
        level = _world_level(params, ctx, fall)
        area = (x_max - x_min + 2 * WORLD_CELL) * (z_max - z_min + 2 * WORLD_CELL)
        slots = WORLD_TRACKS * area / WORLD_CELL ** 2 * (level.length / mean_period(*_WORLD_PERIOD) + 2)
        # Flakes are drawn between _WORLD_NEAR and _WORLD_FADE in front of the camera only.
        half_view = math.atan(math.tan(math.radians(ctx.camera.fov) / 2) * ctx.width / ctx.height)
        seen = min(1.0, _WORLD_FADE ** 2 * math.tan(half_view) / area)
        levels = [(level, slots, slots * level.presence * seen, 2.0)]
    else:
        levels = []
        for level in _levels(params, ctx):
            drift = level.length * np.sin(min(abs(params.angle) + params.gust[0], _MAX_TILT))
            tracks = (ctx.width + drift + 2 * level.sway + 6 * level.radius) / (_TRACK_SPACING * ctx.height) + 4
            period = mean_period(*_PERIOD) * ctx.height
            in_view = level.presence * ctx.width / (_TRACK_SPACING * ctx.height) * (ctx.height + 2 * level.radius) \
                / (period * np.cos(params.angle))
            levels.append((level, tracks * (level.length / period + 2), in_view, level.radius))
    total = 0.0
    for level, slots, in_view, radius in levels:
        total += _cost.dots(3 * in_view, _HALOS[0][0] * radius, ctx) + 0.1 * slots
        if params.gust[0] > 0:
            total += 0.05 * level.length / level.speed
    return total


@register("snow", SnowParams, parts=LEVELS, background="#34425a", environment={"angle": lambda env: env.wind},
          spaces=("screen", "world"), cost=cost, cost_drivers=("density", "sizes", "area", "flakes", "top"))
def draw(params: SnowParams, ctx: FrameContext) -> list[Group]:
    """Snow: three depth levels of flakes drifting down wavy tracks; gusts turn the tracks."""
    flakes = world_flakes(params, ctx) if ctx.space == "world" else flake_positions(params, ctx)
    parts = [_level_group(params, flakes[level]) for level in LEVELS]
    # The track overlay is drawn in the frame's plane; world tracks turn in depth.
    if ctx.debug and ctx.space != "world":
        parts.append(_debug_group(params, ctx, flakes))
    return parts
