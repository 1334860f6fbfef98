"""Heavy rain: three depth levels of straight drops on tracks, and splashes on the ground.

Drawing steps, as an animator draws them: the back level of short, faint, slow drops →
the middle level → the long, bright, fast front drops → the splashes. Each level is a set
of near-parallel straight tracks, a positional controller sliding down each
(`_tracks.slide`); each level may take its own tilt and crossing (the source's FrtAng /
MidAng / BckAng, FrtSPD / MidSPD / BckSPD), by default `angle` everywhere and FrtSPD =
2 MidSPD = 4 BckSPD. A keyframed crossing is integrated over the frames before, so drops
speed up without jumping. Splashes are sawtooth life controllers at sites on the ground,
seven frames each: the bare hitting drop, then six frames of crown. In world space the
tracks run from a plane above the ground down to it, and the projected drops are skinned
by the same functions; drops nearer than the rain's near plane (where one would be drawn
0.008 of the frame height wide) are left out, thinning out from 1.5 times its distance.
Groups `back`, `middle`, `front` (`drops`), `splashes` (`tails`, `drops`). The model, its
rules and the source's names: docs/models.md, section "heavy-rain".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..camera import clip_segments
from ..control import Seeds, Track, combine_ids
from ..display import CLOSE, LINE, MOVE, Color, Group, Path, Stroke, cubic_subpaths
from ..geometry import teardrop_beziers
from ..params import choice, color as color_param, derived, frame, number, numbers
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

_MOODS = {"miserable": (0.04, 12.0), "normal": (0.18, 6.0), "violent": (0.55, 4.0)}
_LENGTH_SHARE = {"back": 0.35, "middle": 0.55, "front": 1.0}   # of FrtLG (source)
_SPEED_SHARE = {"back": 0.25, "middle": 0.5, "front": 1.0}     # of FrtSPD (source)
_WIDTH_SHARE = {"back": 0.42, "middle": 0.65, "front": 1.0}
_FRONT_MIX = {"back": 0.0, "middle": 0.5, "front": 1.0}        # far_color → color
_TRACK_SPACING = 1.0 / 320.0     # mean track spacing, share of the frame height
_ANGLE_JITTER = 0.02             # per-track tilt jitter, radians
_SLOT_JITTER = 0.15              # per-slot head jitter, share of the track's period
_PERIOD_SPREAD = 1.7             # track periods are 1 to 1.7 times the minimum
_STROBE_FRAMES = 2.2             # minimum head spacing on a track, frames of travel
_GAP_LENGTHS = 1.4               # minimum head spacing on a track, drop lengths
_SPLASH_CROWN = 6                # frames of crown after the frame of the hitting drop
_SPLASH_LIFE = 1 + _SPLASH_CROWN
_SPLASH_CYCLE = (12, 24)         # whole frames, inclusive
_SPLASH_DROPS = 6
_LIFT = 0.6                      # upward part of a splash vector, share of its outward part
_LEAN = 0.6                      # downwind part, times sin(angle)
_TAPER = 0.35                    # world drop tail width, share of its head width
_HAIRLINE = 0.6                  # px: thinner world drops keep this width
# World space:
_WORLD_SPEED = 2.25        # units per frame times `crossing`: 9 units/s at 24 fps for the source's 6 frames
_WORLD_TILT_JITTER = 0.03  # per-track tilt jitter (x and z), radians: near-vertical, not parallel
_WORLD_NEAR = 0.4          # near clipping plane, units in front of the camera
_WORLD_FADE = 45.0         # drops farther than this (units) are left out: lost in the rain's haze
_WIDEST_DROP = 0.008       # share of the frame height: no world drop is drawn wider (the rain's near plane)
_NEAR_FADE = 1.5           # drops thin out from the rain's near plane to this many times its distance


class _TrackStream(IntEnum):
    """Per-track draws on a level's (or world space's) tracks node, beside the lattice
    offsets or cell places `_tracks` draws there."""

    TILT = 1         # screen: the track's tilt; world: its tilt in x
    PERIOD = 2       # slot period
    PHASE = 3        # slot phase
    TILT_Z = 4       # world: tilt in z


class _DropStream(IntEnum):
    """Per-drop draws on world space's near node."""

    NEAR_FADE = 0    # where between the rain's near plane and 1.5 times its distance the drop fades out


class _SplashStream(IntEnum):
    """Splash draws on the splashes node: per site, then per splash (site and cycle);
    world space draws the sites' cell places there too (`_tracks.CellStream`)."""

    CYCLE = 0        # a site's cycle length
    CLOCK = 1        # its shift in the cycle
    START = 2        # the splash's moment in its cycle
    X = 3            # where it lands: screen x across the frame, world x in its cell
    DEPTH = 4        # screen: depth in the ground band; world: z in its cell
    PRESENCE = 5     # world: whether a site exists


class _SplashDropStream(IntEnum):
    """Per splash drop draws, on the splash drops node."""

    ANGLE = 1
    LENGTH = 2


def _optional_band(value):
    if value is not None and (len(value) != 2 or not value[0] < value[1]):
        raise ValueError(f"ground: must be [top, bottom] with top < bottom, got {list(value)}")


@dataclass(frozen=True)
class HeavyRainParams:
    """Heavy rain: three depth levels of straight drops on tracks, and splashes on the ground."""

    mood: str = choice("normal", tuple(_MOODS), "sets angle and crossing: miserable = near vertical and slow "
                       "(12 frames to cross), normal = slight tilt (6), violent = strong tilt, fast (4)")
    angle: float = number(derived(lambda params, _: _MOODS[params.mood][0],
                                  "the mood's: miserable 0.04, normal 0.18, violent 0.55"),
                          "tilt of the tracks from vertical, radians; + falls toward +x", -1.2, 1.2, units="rad")
    crossing: float = number(derived(lambda params, _: _MOODS[params.mood][1],
                                     "the mood's: miserable 12, normal 6, violent 4"),
                             "frames a front drop takes to travel one frame height along its track (source: 6); "
                             "middle drops are 2x, back 4x slower; animated, drops travel the integral of the speed",
                             2, 96, units="frames")
    front_angle: float | None = number(None, "tilt of the front tracks (source FrtAng), radians; unset: `angle` "
                                       "(screen only)", -1.2, 1.2, units="rad", optional=True)
    middle_angle: float | None = number(None, "tilt of the middle tracks (source MidAng), radians; unset: `angle` "
                                        "(screen only)", -1.2, 1.2, units="rad", optional=True)
    back_angle: float | None = number(None, "tilt of the back tracks (source BckAng), radians; unset: `angle` "
                                      "(screen only)", -1.2, 1.2, units="rad", optional=True)
    front_crossing: float | None = number(None, "frames a front drop takes to travel one frame height (source "
                                          "FrtSPD); unset: `crossing` (screen only)", 2, 384, units="frames",
                                          optional=True)
    middle_crossing: float | None = number(None, "frames a middle drop takes to travel one frame height (source "
                                           "MidSPD); unset: 2 x `crossing` (screen only)", 2, 384, units="frames",
                                           optional=True)
    back_crossing: float | None = number(None, "frames a back drop takes to travel one frame height (source "
                                         "BckSPD); unset: 4 x `crossing` (screen only)", 2, 384, units="frames",
                                         optional=True)
    density: tuple = numbers((230, 110, 36), "mean drops in view per level (back, middle, front), per "
                             "square of frame height (a 16:9 frame shows 1.78 times as many); capped where "
                             "every slot is filled", 0, 5000, min_items=3, max_items=3)
    length: float = number(derived(lambda _, ctx: 1.1 * ctx.height / 6.0, "1.1 x frame height / 6"),
                           "front drop length FrtLG; middle 0.55, back 0.35 of it; world space: every drop's "
                           "length in world units", 0, 1e6, low_open=True, units="px",
                           world=derived(lambda params, _: 1.1 * _world_step(params),
                                         "1.1 x the fall per frame (2.25 / crossing units)"))
    width: float = number(frame(0.003, "height"), "front drop line width; middle 0.65, back 0.42 of it; world "
                          "space: drop width in world units", 0, 1e6, low_open=True, units="px", world=0.012)
    splashes: float = number(18, "mean splashes alive at once, per frame height of frame width; world "
                             "space: per 40 square units of the area", 0, 1000)
    ground: tuple = numbers((frame(0.8, "height"), frame(0.98, "height")), "[top, bottom] y of the ground band "
                            "splashes land on (screen only)", -1e6, 1e6, min_items=2, max_items=2, units="px")
    splash_size: float = number(frame(0.035, "height"), "splash vector length L0 at the bottom (near edge) of the "
                                "ground band, half at its top; world space: world units", 0, 1e6, low_open=True,
                                units="px", world=0.1)
    perspective: float = number(0.3, "splash ellipse axis ratio, height / width (how flat the ground is seen; "
                                "world space: the projection gives it)",
                                0.05, 1.0)
    color: Color = color_param("#d6e6f7e6", "front drops and splashes")
    far_color: Color = color_param("#8096b180", "back drops (middle drops are halfway to `color`)")
    area: tuple | None = numbers(None, "world space: [x_min, z_min, x_max, z_max] world rectangle the rain falls "
                                 "on", -1e6, 1e6, optional=True, min_items=4, max_items=4, units="units",
                                 world=AREA_AROUND_CAMERA)
    top: float | None = number(None, "world space: height (world y) of the plane the drops start from", -1e6, 1e6,
                               units="units", optional=True,
                               world=derived(lambda _, ctx: world_ground(ctx) + 12.0, "ground + 12"))
    drops: float = number(3.0, "world space: mean drops in the air per square unit of the area", 0, 200)

    def __post_init__(self):
        if len(self.density) != 3:
            raise ValueError(f"density: give three values (back, middle, front), got {list(self.density)}")
        _optional_band(self.ground)
        check_ground_area(self.area)


def _stream(ctx: FrameContext, *names: str) -> Seeds:
    return ctx.seeds.child("heavy-rain", *names)


def _world_step(params: HeavyRainParams) -> float:
    """Fall per frame along a track, world units."""
    return _WORLD_SPEED / params.crossing


def level_angle(params: HeavyRainParams, level: str) -> float:
    """The level's track tilt: its own, or the shared `angle`."""
    own = getattr(params, f"{level}_angle")
    return params.angle if own is None else own


def level_crossing(params: HeavyRainParams, level: str) -> float:
    """Frames a drop of `level` takes to travel one frame height: its own, or `crossing`
    over the source's speed share (FrtSPD = 2 MidSPD = 4 BckSPD)."""
    own = getattr(params, f"{level}_crossing")
    return params.crossing / _SPEED_SHARE[level] if own is None else own


def _crossing_keyframes(params: HeavyRainParams, ctx: FrameContext, level: str | None) -> Track | None:
    """The keyframed crossing that times `level` (None: world space's one set), in that
    level's frames: its own track, or the shared one over the level's speed share; None
    while its crossing is constant."""
    if level is not None:
        own = ctx.keyframes.get(f"{level}_crossing")
        if own is not None or getattr(params, f"{level}_crossing") is not None:
            return own
    shared = ctx.keyframes.get("crossing")
    if shared is None:
        return None
    share = 1.0 if level is None else _SPEED_SHARE[level]
    return Track(tuple((frame, value / share) for frame, value in shared.keys), shared.easing)


def _timing(crossing: float, keyframes: Track | None, distance: float, index: int) -> tuple[float, float]:
    """(fastest travel per frame, travel along the track by frame `index`) of drops that
    cover `distance` in `crossing` frames. A keyframed crossing is integrated frame by
    frame (trapezoids), so a changing speed never makes a drop jump; the strobing guard
    takes the fastest speed its keys reach (easing never overshoots a key)."""
    if keyframes is None:
        speed = distance / crossing
        return speed, speed * index
    fastest = distance / min(value for _, value in keyframes.keys)
    frames = np.arange(min(index, 0), max(index, 0) + 1)
    speeds = distance / keyframes.values_at(frames)
    return fastest, float(np.sign(index) * np.sum(0.5 * (speeds[1:] + speeds[:-1])))


def _rain_direction(params: HeavyRainParams, ctx: FrameContext) -> np.ndarray:
    """Unit direction the rain falls in (screen +y is down, world +y up)."""
    angle = params.angle
    if ctx.space == "world":
        return np.array([np.sin(angle), -np.cos(angle), 0.0])
    return np.array([np.sin(angle), np.cos(angle)])


# --- skeleton: straight tracks, across the frame or from the top plane to the ground ------

@dataclass(frozen=True)
class RainTracks:
    """Straight tracks: one level's across the frame (px), or all of world space's (units)."""

    ids: np.ndarray          # (T,) stable track identities
    anchors: np.ndarray      # (T, D) where a track crosses the frame's centre line; world: its start on the top plane
    directions: np.ndarray   # (T, D) unit vectors, downward along the rain
    low: np.ndarray          # (T,) head positions along the track in which a drop is drawn
    high: np.ndarray
    period: np.ndarray       # (T,) slot period of the positional controller, along the track
    phase: np.ndarray        # (T,) its phase
    length: float            # drop length along the track
    speed: float             # fastest travel per frame along the track (the strobing guard's)
    travel: float            # travel along the track by this frame
    presence: float          # share of slots holding a drop
    ground: np.ndarray | None = None   # world space: (T,) distance to the ground, where drops sink in


def _line_in_box(anchors: np.ndarray, directions: np.ndarray, width: float, height: float):
    """Parameter range [enter, leave] of each line anchor + s * direction inside the frame."""
    size = np.array([width, height])
    safe = np.where(np.abs(directions) > 1e-12, directions, 1e-12)
    first, second = (0.0 - anchors) / safe, (size - anchors) / safe
    return np.minimum(first, second).max(axis=-1), np.maximum(first, second).min(axis=-1)


def _slot_period(speed: float, length: float, ids: np.ndarray, seeds: Seeds):
    """(period (T,), phase (T,), mean period) of the tracks' positional controllers: the
    strobing guard keeps heads 2.2 frames of travel and 1.4 drop lengths apart."""
    shortest = max(_STROBE_FRAMES * speed, _GAP_LENGTHS * length) / (1.0 - 2.0 * _SLOT_JITTER)
    period = shortest * seeds.uniform(ids, _TrackStream.PERIOD, 1.0, _PERIOD_SPREAD)
    # Mean of 1/period over the spread, so densities count drops, not slots.
    return (period, seeds.uniform(ids, _TrackStream.PHASE) * period,
            mean_period(shortest, shortest * _PERIOD_SPREAD))


def rain_tracks(params: HeavyRainParams, ctx: FrameContext, level: str) -> RainTracks:
    """The level's tracks: a jittered lattice of near-parallel lines across the frame."""
    angle = level_angle(params, level)
    seeds = _stream(ctx, level)
    length = params.length * _LENGTH_SHARE[level]
    speed, travel = _timing(level_crossing(params, level), _crossing_keyframes(params, ctx, level), ctx.height,
                            ctx.index)
    across = np.array([np.cos(angle), -np.sin(angle)])
    center = np.array([ctx.width, ctx.height]) / 2.0
    reach = 0.5 * (ctx.width * abs(np.cos(angle)) + ctx.height * abs(np.sin(angle))) \
        + 0.05 * np.hypot(ctx.width, ctx.height)
    spacing = _TRACK_SPACING * ctx.height
    ids, offsets = lattice(-reach, reach, spacing, seeds)
    tilt = angle + _ANGLE_JITTER * seeds.rnd(ids, _TrackStream.TILT)
    directions = np.stack([np.sin(tilt), np.cos(tilt)], axis=-1)
    anchors = center + offsets[:, None] * across
    enter, leave = _line_in_box(anchors, directions, ctx.width, ctx.height)
    seen = enter < leave
    ids, anchors, directions, enter, leave = ids[seen], anchors[seen], directions[seen], enter[seen], leave[seen]
    period, phase, effective_period = _slot_period(speed, length, ids, seeds)
    presence = params.density[LEVELS.index(level)] * spacing * effective_period / ctx.height ** 2
    return RainTracks(ids, anchors, directions, enter, leave + length, period, phase, length, speed, travel,
                      float(min(presence, 1.0)))


def world_tracks(params: HeavyRainParams, ctx: FrameContext) -> RainTracks:
    """Near-vertical tracks over the area: tilted downwind by `angle` (+ toward world +x),
    each perturbed by ±0.03 rad in x and z; starts keyed by ground cell (`_tracks`)."""
    seeds = _stream(ctx, "world")
    area, top = world_box(params)
    ids, xz = world_cells(area, WORLD_TRACKS, seeds)
    ground = world_ground(ctx)
    tilt_x = params.angle + _WORLD_TILT_JITTER * seeds.rnd(ids, _TrackStream.TILT)
    tilt_z = _WORLD_TILT_JITTER * seeds.rnd(ids, _TrackStream.TILT_Z)
    directions = np.stack([np.tan(tilt_x), -np.ones(len(ids)), np.tan(tilt_z)], axis=-1)
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    # Tracks end on the ground; they start upwind so that they land inside the area.
    fall = max(top - ground, 1e-6)
    reach = fall / -directions[:, 1]
    starts = np.stack([xz[:, 0], np.full(len(ids), top), xz[:, 1]], axis=-1) - (reach[:, None] * directions
                                                                                 * np.array([1.0, 0.0, 1.0]))
    step, travel = _timing(params.crossing, _crossing_keyframes(params, ctx, None), _WORLD_SPEED, ctx.index)
    length = params.length
    period, phase, effective_period = _slot_period(step, length, ids, seeds)
    return RainTracks(ids, starts, directions, np.zeros(len(ids)), reach + length, period, phase, length, step,
                      travel, world_presence(params.drops, effective_period, fall), reach)


# --- the drops of one frame: slots sliding down the tracks ---------------------------------

@dataclass(frozen=True)
class Drops:
    """The drops of one level in one frame: straight segments, tail to head."""

    level: str
    track_ids: np.ndarray    # (N,)
    ids: np.ndarray          # (N,) drop identity (stable while the drop falls)
    heads: np.ndarray        # (N, 2) px (world units, (N, 3), before projection)
    tails: np.ndarray        # (N, 2)
    widths: np.ndarray | float         # line width, px (world: in units before projection, (N,) after)
    depths: np.ndarray | None = None   # world, after projection: (N,) camera depth of each drop's centre


def _slots(ctx: FrameContext, tracks: RainTracks, seeds: Seeds) -> Slots:
    return slide(tracks.ids, tracks.period, tracks.phase, tracks.travel, tracks.low, tracks.high,
                 tracks.presence, _SLOT_JITTER, seeds)


def drop_segments(params: HeavyRainParams, ctx: FrameContext) -> dict[str, Drops]:
    """Every level's drops in frame ctx.index (the model that `draw` skins)."""
    result = {}
    for level in LEVELS:
        tracks = rain_tracks(params, ctx, level)
        slots = _slots(ctx, tracks, _stream(ctx, level, "slots"))
        directions = tracks.directions[slots.track]
        heads = tracks.anchors[slots.track] + slots.along[:, None] * directions
        result[level] = Drops(level, tracks.ids[slots.track], slots.ids, heads, heads - tracks.length * directions,
                              params.width * _WIDTH_SHARE[level])
    return result


def world_drop_segments(params: HeavyRainParams, ctx: FrameContext) -> Drops:
    """The world drops of frame ctx.index in world units (level "world"): sunk into the
    ground where they reach it, clipped to the camera's near plane."""
    tracks = world_tracks(params, ctx)
    slots = _slots(ctx, tracks, _stream(ctx, "world", "slots"))
    assert tracks.ground is not None, "world tracks carry their distance to the ground"
    ground = tracks.ground[slots.track]
    directions, starts = tracks.directions[slots.track], tracks.anchors[slots.track]
    heads = starts + np.minimum(slots.along, ground)[:, None] * directions
    tails = starts + np.clip(slots.along - tracks.length, 0.0, ground)[:, None] * directions
    tails, heads, keep = clip_segments(tails, heads, ctx.camera, _WORLD_NEAR)
    keep &= np.linalg.norm(heads - tails, axis=-1) > 1e-9
    return Drops("world", tracks.ids[slots.track][keep], slots.ids[keep], heads[keep], tails[keep],
                 params.width)


def rain_near_plane(params: HeavyRainParams, ctx: FrameContext) -> float:
    """Camera depth (world units) at which a drop is drawn `_WIDEST_DROP` of the frame
    height wide: nearer drops would be blurred beams across the frame, so none is drawn
    nearer. It follows the lens: zooming in pushes it out."""
    return params.width * ctx.camera.focal(ctx.height) / (_WIDEST_DROP * ctx.height)


def _near_faded(params: HeavyRainParams, ctx: FrameContext, ids: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Which drops at head `depth` stay: beyond 1.5 times the rain's near plane all; between
    it and the plane a share falling to none, each drop leaving at its own depth (a draw
    keyed by its identity) so the rain thins out toward the camera instead of ending at a wall."""
    near = rain_near_plane(params, ctx)
    leave = near * (1.0 + (_NEAR_FADE - 1.0) * _stream(ctx, "world", "near").uniform(ids, _DropStream.NEAR_FADE))
    return depth > leave


def world_drops(params: HeavyRainParams, ctx: FrameContext) -> dict[str, Drops]:
    """The world drops projected: screen segments with the camera's width at each head and
    the camera depth of each drop's centre, sorted into the levels by depth band, farthest
    first in each; drops lost in the haze, nearer than the rain's near plane (fading out in
    front of it) or off screen are left out."""
    drops, camera = world_drop_segments(params, ctx), ctx.camera
    screen_tails, depth_tails, _ = camera.project(drops.tails, ctx.width, ctx.height)
    screen_heads, depth_heads, _ = camera.project(drops.heads, ctx.width, ctx.height)
    depth = 0.5 * (depth_tails + depth_heads)
    widths = drops.widths * camera.scale_at(np.maximum(depth_heads, _WORLD_NEAR), ctx.height)
    margin = widths + 1.0
    seen = (on_screen(screen_tails, ctx.width, ctx.height, margin) | on_screen(screen_heads, ctx.width, ctx.height,
                                                                                margin)) & (depth < _WORLD_FADE)
    seen &= _near_faded(params, ctx, drops.ids, depth_heads)
    return {level: Drops(level, drops.track_ids[mine], drops.ids[mine], screen_heads[mine], screen_tails[mine],
                         widths[mine], depth[mine]) for level, mine in depth_levels(seen, depth, camera).items()}


# --- splashes: sawtooth life controllers at sites on the ground ---------------------------

@dataclass(frozen=True)
class Splashes:
    """Splashes alive in one frame."""

    ids: np.ndarray          # (S,) identity of (site, cycle): one splash
    centres: np.ndarray      # (S, 2) impact points, px (world: (S, 3) on the ground, farthest first)
    life: np.ndarray         # (S,) life controller value 1..7: 1 the hitting drop, then crown phases 1..6
    scale: np.ndarray        # (S,) of L0: 0.5 at the band's far edge to 1 at its near edge (world: 1, the
    #                          projection makes far splashes small)
    depths: np.ndarray | None = None   # world: (S,) camera depth of each impact point


def _splash_lives(seeds: Seeds, sites: np.ndarray, index: int, cycle_bits: int):
    """Sawtooth life controllers: each site repeats a cycle of random length (_SPLASH_CYCLE
    frames, randomly shifted) holding one splash of _SPLASH_LIFE frames at a random moment.
    (which sites are alive at frame `index`, their splash ids, their life 1.._SPLASH_LIFE);
    a splash id is its site and cycle, the cycle in the low `cycle_bits` bits."""
    low, high = _SPLASH_CYCLE
    cycle_length = low + np.floor(seeds.uniform(sites, _SplashStream.CYCLE) * (high - low + 1)).astype(np.int64)
    clock = index + np.floor(seeds.uniform(sites, _SplashStream.CLOCK) * cycle_length).astype(np.int64)
    cycle, moment = clock // cycle_length, clock % cycle_length
    ids = combine_ids(sites, cycle % (1 << cycle_bits), 1 << cycle_bits)
    start = np.floor(seeds.uniform(ids, _SplashStream.START) * (cycle_length - _SPLASH_LIFE + 1)).astype(np.int64)
    life = moment - start + 1
    alive = (life >= 1) & (life <= _SPLASH_LIFE)
    return alive, ids[alive], life[alive]


def splash_states(params: HeavyRainParams, ctx: FrameContext) -> Splashes:
    """The splash sites alive at frame ctx.index, placed in the ground band."""
    seeds = _stream(ctx, "splashes")
    low, high = _SPLASH_CYCLE
    sites = np.arange(int(round(params.splashes * ctx.width / ctx.height * (low + high) / 2 / _SPLASH_LIFE)))
    _, ids, life = _splash_lives(seeds, sites, ctx.index, 32)
    top, bottom = params.ground
    depth = seeds.uniform(ids, _SplashStream.DEPTH)
    centres = np.stack([seeds.uniform(ids, _SplashStream.X) * ctx.width, top + depth * (bottom - top)], axis=-1)
    return Splashes(ids, centres, life, 0.5 + 0.5 * depth)


def world_splash_states(params: HeavyRainParams, ctx: FrameContext) -> Splashes:
    """Splash sites spread over the ground cells, each cycle at a new random place in its
    cell; those in view, farthest first."""
    seeds = _stream(ctx, "world-splashes")
    low, high = _SPLASH_CYCLE
    # Alive share of a site: seven frames (the hit, six of crown) of a mean cycle of (low + high) / 2.
    sites_per_cell = params.splashes / 40.0 * WORLD_CELL ** 2 * (low + high) / 2 / _SPLASH_LIFE
    per_cell = max(int(np.ceil(sites_per_cell)), 1)
    sites, corners = world_cells(params.area, per_cell, seeds)
    present = seeds.uniform(sites, _SplashStream.PRESENCE) < sites_per_cell / per_cell
    sites, corners = sites[present], np.floor(corners[present] / WORLD_CELL) * WORLD_CELL
    alive, ids, life = _splash_lives(seeds, sites, ctx.index, 12)
    corners = corners[alive]
    xz = corners + np.stack([seeds.uniform(ids, _SplashStream.X), seeds.uniform(ids, _SplashStream.DEPTH)],
                            axis=-1) * WORLD_CELL
    centres = np.stack([xz[:, 0], np.full(len(ids), world_ground(ctx)), xz[:, 1]], axis=-1)
    screen, depth, _ = ctx.camera.project(centres, ctx.width, ctx.height)
    size = params.splash_size * ctx.camera.scale_at(depth, ctx.height)
    seen = (depth > _WORLD_NEAR) & (depth < _WORLD_FADE) & on_screen(screen, ctx.width, ctx.height, 3 * size)
    order = np.flatnonzero(seen)[np.argsort(-depth[seen], kind="stable")]
    return Splashes(ids[order], centres[order], life[order], np.ones(len(order)), depth[order])


def _crown_ring(params: HeavyRainParams, ctx: FrameContext, theta: np.ndarray):
    """(ring, outward) of splash drops at angles theta: where they sit around the impact
    (screen: the perspective ellipse; world: a circle lying on the ground, whose projection
    is the ellipse) and their unit outward direction, lifted 0.6 up and leaning downwind."""
    angle = params.angle
    if ctx.space == "world":
        ring = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=-1)
        return ring, ring + np.array([_LEAN * np.sin(angle), _LIFT, 0.0])
    ring = np.stack([np.cos(theta), params.perspective * np.sin(theta)], axis=-1)
    return ring, ring / np.linalg.norm(ring, axis=-1, keepdims=True) + np.array([_LEAN * np.sin(angle), -_LIFT])


def crown_phases(splashes: Splashes) -> np.ndarray:
    """(S,) crown phase k of each splash: 0 while the drop is just hitting, then 1..6."""
    return splashes.life - 1


def splash_vectors(params: HeavyRainParams, ctx: FrameContext, splashes: Splashes):
    """(bases (S, 6, D), unit directions (S, 6, D), lengths (S, 6)) of the six splash drops.

    Length is L0 * sin((k - 1/2) pi / 6) at crown phase k = 1..6 times a factor fixed per
    drop, 0 at phase 0 (the hitting drop, no crown yet). The source's L0 sin(k pi / 6)
    reaches zero at its sixth phase, so a frame shows the sine law at the middle of its
    phase: all six crown frames show, rising, then shorter and thinner, then gone.
    """
    size = params.splash_size * splashes.scale
    drops = np.arange(_SPLASH_DROPS)
    drop_ids = combine_ids(splashes.ids[:, None], drops, 8)
    seeds = _stream(ctx, "world-splash-drops" if ctx.space == "world" else "splash-drops")
    theta = 2 * np.pi * drops / _SPLASH_DROPS + 0.2 * seeds.rnd(drop_ids, _SplashDropStream.ANGLE)
    ring, outward = _crown_ring(params, ctx, theta)
    phase = crown_phases(splashes)
    growth = 0.3 + 0.7 * np.maximum(phase - 1, 0) / (_SPLASH_CROWN - 1)
    bases = splashes.centres[:, None, :] + (0.9 * size * growth)[:, None, None] * ring
    directions = outward / np.linalg.norm(outward, axis=-1, keepdims=True)
    sine = np.where(phase >= 1, np.sin((phase - 0.5) * np.pi / _SPLASH_CROWN), 0.0)
    lengths = (size * sine)[:, None] * seeds.uniform(drop_ids, _SplashDropStream.LENGTH, 0.7, 1.15)
    return bases, directions, lengths


def _splash_marks(params: HeavyRainParams, ctx: FrameContext, splashes: Splashes):
    """What the splash skin draws, in px: the hitting drops' (tails, impacts, tail width,
    depths) and the shown crown drops' (heads, lengths, angles, depths). World space
    projects the model: lengths and angles are the projected vectors', tail widths the
    camera's at each impact, and every mark of a splash takes its impact point's camera
    depth (screen space: depths None)."""
    size = params.splash_size * splashes.scale
    hitting = crown_phases(splashes) == 0
    impacts = splashes.centres[hitting]
    tails = impacts - (1.6 * size[hitting])[:, None] * _rain_direction(params, ctx)
    bases, directions, lengths = splash_vectors(params, ctx, splashes)
    if ctx.space != "world":
        tail_width = params.width * float(np.mean(splashes.scale)) if len(splashes.ids) else 1.0
        shown = lengths > 0.02 * params.splash_size
        heads = bases[shown] + lengths[shown][:, None] * directions[shown]
        angles = np.arctan2(directions[shown][:, 1], directions[shown][:, 0])
        return (tails, impacts, tail_width, None), (heads, lengths[shown], angles, None)
    camera = ctx.camera
    screen_tails, _, _ = camera.project(tails, ctx.width, ctx.height)
    screen_impacts, depth, _ = camera.project(impacts, ctx.width, ctx.height)
    tail_widths = params.width * camera.scale_at(depth, ctx.height)
    screen_bases, _, _ = camera.project(bases, ctx.width, ctx.height)
    screen_heads, _, _ = camera.project(bases + lengths[..., None] * directions, ctx.width, ctx.height)
    vectors = screen_heads - screen_bases
    screen_lengths = np.linalg.norm(vectors, axis=-1)
    shown = screen_lengths > 0.5
    angles = np.arctan2(vectors[..., 1], vectors[..., 0])[shown]
    assert splashes.depths is not None, "world splashes carry their impact depths"
    drop_depths = np.broadcast_to(splashes.depths[:, None], shown.shape)[shown]
    return ((screen_tails, screen_impacts, tail_widths, depth),
            (screen_heads[shown], screen_lengths[shown], angles, drop_depths))


# --- skinning (shared by screen and world space) ------------------------------------------

def _segments(starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    vertices = np.stack([starts, ends], axis=1).reshape(-1, 2)
    return vertices, np.tile(np.array([MOVE, LINE], dtype=np.uint8), len(starts))


def _quads(tails: np.ndarray, heads: np.ndarray, widths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tapered streaks: thin at the tail, full width at the head (one subpath each)."""
    along = heads - tails
    size = np.maximum(np.linalg.norm(along, axis=-1, keepdims=True), 1e-9)
    side = np.stack([-along[:, 1], along[:, 0]], axis=-1) / size * (0.5 * widths)[:, None]
    corners = [tails + _TAPER * side, heads + side, heads - side, tails - _TAPER * side, tails + _TAPER * side]
    vertices = np.stack(corners, axis=1).reshape(-1, 2)
    codes = np.tile(np.array([MOVE, LINE, LINE, LINE, CLOSE], dtype=np.uint8), len(tails))
    return vertices, codes


def _streaks(name: str, tails: np.ndarray, heads: np.ndarray, width, paint: Color,
             depths: np.ndarray | None = None) -> Path:
    """Straight drops, tail to head, as one Path: round-capped lines of one `width`, or,
    with a width per drop (world space: the camera's at each), tapered streaks; sub-pixel
    ones keep a hairline (a thinner line reads fainter). `depths`: one camera depth per
    drop in world space."""
    if np.ndim(width) == 0:
        vertices, codes = _segments(tails, heads)
        return Path(name, vertices, codes, None, Stroke(paint, width, cap="round"), depth=depths)
    vertices, codes = _quads(tails, heads, np.maximum(width, _HAIRLINE))
    return Path(name, vertices, codes, paint, depth=depths)


def _level_group(params: HeavyRainParams, drops: Drops) -> Group:
    level = drops.level
    paint = params.far_color.mix(params.color, _FRONT_MIX[level])
    return Group(level, (_streaks("drops", drops.tails, drops.heads, drops.widths, paint, drops.depths),))


def _splash_group(params: HeavyRainParams, ctx: FrameContext, splashes: Splashes) -> Group:
    (tails, impacts, tail_width, tail_depths), (heads, lengths, angles, drop_depths) = \
        _splash_marks(params, ctx, splashes)
    vertices, codes = cubic_subpaths(teardrop_beziers(heads, lengths, angles, width_ratio=0.24), closed=True)
    return Group("splashes", (_streaks("tails", tails, impacts, tail_width, params.color, tail_depths),
                              Path("drops", vertices, codes, params.color, depth=drop_depths)))


_TRACK_PEN = Stroke(Color(1, 0.4, 0.1, 0.25), 0.5)
_GROUND_PEN = Stroke(Color(1, 0.8, 0, 0.8), 1.0)


def _debug_group(params: HeavyRainParams, ctx: FrameContext) -> Group:
    """The skeleton: each level's tracks and the ground band; in world space the area's
    outline on the ground and on the top plane."""
    if ctx.space == "world":
        return Group("debug", tuple(_world_outline(params, ctx)))
    children = []
    for level in LEVELS:
        tracks = rain_tracks(params, ctx, level)
        starts = tracks.anchors + (tracks.low - tracks.length)[:, None] * tracks.directions
        ends = tracks.anchors + (tracks.high - tracks.length)[:, None] * tracks.directions
        vertices, codes = _segments(starts, ends)
        children.append(Path(f"tracks-{level}", vertices, codes, None, _TRACK_PEN))
    top, bottom = params.ground
    band = np.array([[0, top], [ctx.width, top], [ctx.width, bottom], [0, bottom], [0, top]], dtype=np.float64)
    codes = np.array([MOVE, LINE, LINE, LINE, CLOSE], dtype=np.uint8)
    children.append(Path("ground", band, codes, None, _GROUND_PEN))
    return Group("debug", tuple(children))


def _world_outline(params: HeavyRainParams, ctx: FrameContext) -> list[Path]:
    (x_min, z_min, x_max, z_max), top = world_box(params)
    corners = np.array([[x_min, z_min], [x_max, z_min], [x_max, z_max], [x_min, z_max], [x_min, z_min]])
    paths = []
    for name, height in (("ground", world_ground(ctx)), ("top", top)):
        ring = np.stack([corners[:, 0], np.full(5, height), corners[:, 1]], axis=-1)
        a, b, keep = clip_segments(ring[:-1], ring[1:], ctx.camera, _WORLD_NEAR)
        screen_a, depth_a, _ = ctx.camera.project(a[keep], ctx.width, ctx.height)
        screen_b, depth_b, _ = ctx.camera.project(b[keep], ctx.width, ctx.height)
        vertices, codes = _segments(screen_a, screen_b)
        paths.append(Path(name, vertices, codes, None, _GROUND_PEN, depth=0.5 * (depth_a + depth_b)))
    return paths


def cost(params: HeavyRainParams, ctx: FrameContext) -> float:
    """Elements of a frame: the drops the track slots hold (a stroked segment each, a
    tapered quad in world space) and the splashes alive (a tail and six teardrops)."""
    low, high = _SPLASH_CYCLE
    splash = 5 + _SPLASH_DROPS * 14
    if ctx.space == "world":
        (x_min, z_min, x_max, z_max), top = world_box(params)
        area = (x_max - x_min + 2 * WORLD_CELL) * (z_max - z_min + 2 * WORLD_CELL)
        tracks = WORLD_TRACKS * area / WORLD_CELL ** 2
        fall = max(top - world_ground(ctx), 1e-6)
        step, length = _world_step(params), params.length
        shortest = max(_STROBE_FRAMES * step, _GAP_LENGTHS * length) / (1.0 - 2.0 * _SLOT_JITTER)
        slots = tracks * (fall / shortest + 2)
        half_view = math.atan(math.tan(math.radians(ctx.camera.fov) / 2) * ctx.width / ctx.height)
        seen = min(1.0, _WORLD_FADE ** 2 * math.tan(half_view) / area)
        presence = min(1.0, params.drops / (WORLD_TRACKS / WORLD_CELL ** 2) * shortest / fall)
        drops = slots * presence * seen
        # Splashes are kept while their vectors (3 splash sizes) reach into the frame.
        splashes = params.splashes / 40.0 * area * min(1.0, seen * (1 + 3 * params.splash_size) ** 2)
        width = params.width * ctx.size
        return (5 * drops + 0.1 * slots + 0.2 * tracks + splash * splashes
                + _cost.painted(drops, width * ctx.size, ctx))
    drops = slots = 0.0
    for level in LEVELS:
        tracks = rain_tracks(params, ctx, level)
        count = float(((tracks.high - tracks.low) / tracks.period).sum())
        slots += count
        drops += count * tracks.presence
    splashes = params.splashes * ctx.width / ctx.height
    return (2 * drops + 0.1 * slots + splash * splashes
            + _cost.painted(drops, params.length * params.width, ctx)
            + _cost.painted(splashes * _SPLASH_DROPS, params.splash_size ** 2, ctx))


@register("heavy-rain", HeavyRainParams, parts=("back", "middle", "front", "splashes"), background="#1b2430",
          environment={"angle": lambda env: env.wind}, spaces=("screen", "world"), cost=cost,
          cost_drivers=("density", "splashes", "length", "width", "area", "drops"))
def draw(params: HeavyRainParams, ctx: FrameContext) -> list[Group]:
    """Heavy rain: three depth levels of straight drops on tracks, and splashes on the ground."""
    world = ctx.space == "world"
    drops = world_drops(params, ctx) if world else drop_segments(params, ctx)
    parts = [_level_group(params, drops[level]) for level in LEVELS]
    splashes = world_splash_states(params, ctx) if world else splash_states(params, ctx)
    parts.append(_splash_group(params, ctx, splashes))
    if ctx.debug:
        parts.append(_debug_group(params, ctx))
    return parts
