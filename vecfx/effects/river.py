"""Flowing water between two banks: a river, a waterfall, a tap or a sea surface.

As an animator draws it: two banks, then horizontal waves spanning them, short vertical
waves hanging from each, white caps on the waves and foam around the caps; the banks stay
and everything else flows along them (groups `banks`, `water`, `horizontal-waves`,
`vertical-waves`, `caps`, `foam`). In world space the banks are splined in 3D and the
same 2D model runs on the river straightened at its projected size; each point it makes is
put on the world water at its bank sample and share across, then projected, so nothing
spills over a bank. Waves travel the sum of each frame's speed; |speed| above a quarter of
the wavelength warns and above a third is refused (READABLE_TRAVEL, LOST_TRAVEL). `flow`
is a gate at the source whose water travels downstream at the flow speed. The model, its
rules and the source's names: docs/models.md, section river.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import NOISE_MAX_SLOPE, Seeds, Track, combine_ids
from ..display import CLOSE, CUBIC, LINE, MOVE, Color, Dots, Group, LinearGradient, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers, sample_rows, spline_points
from ..params import choice, color, derived, frame, integer, interval, number, points
from . import _cost
from .base import FrameContext, check_travel, register

_DEFAULT_WORLD_LEFT = ((-5.0, 50.0), (-1.5, 30.0), (-4.5, 16.0), (-2.5, 7.0), (-4.5, 0.0), (-5.5, -6.0))
_DEFAULT_WORLD_RIGHT = ((2.0, 50.0), (5.0, 30.0), (2.5, 16.0), (4.0, 7.0), (2.5, 0.0), (3.5, -6.0))
# Line widths follow the camera's px per metre, held within this factor of the median (a
# drawn line never becomes a slab right in front of the lens).
_WORLD_LINE_RANGE = (0.25, 2.5)
_WORLD_OUTLINE_POINTS = 40   # projected bank samples splined into the bank lines and the water fill

_DEFAULT_LEFT = ((0.40, -0.06), (0.47, 0.18), (0.36, 0.42), (0.22, 0.66), (0.12, 0.86), (-0.03, 1.07))
_DEFAULT_RIGHT = ((0.57, -0.06), (0.65, 0.18), (0.61, 0.42), (0.57, 0.66), (0.67, 0.86), (0.86, 1.07))
_INNER_FRACTIONS = (1.0 / 3.0, 2.0 / 3.0)
_CAP_CANDIDATES = 3
# Share of the wave's own per-frame travel that shape drift (wobble, cap fronts) may use.
_DRIFT_BUDGET = 0.8
_JITTER_OF_GAP = 0.45
_WORLD_NEAR = 0.3          # metres: no river drawn nearer to the camera than this...
_WORLD_NEAR_SHARE = 0.02   # ...or than this share of the banks' median depth
_WORLD_CAP_GAP = 0.12      # world space: caps measure at most this share of the frame's size
# Wave travel per frame as a share of the wave spacing. Measured on the drawn lines (each
# wave's mean distance to itself a frame earlier, against its distance to the nearest other
# wave): up to a quarter, every wave is nearer its own past than any other wave's; beyond,
# the jittered shapes start to pair with a neighbour (2% of waves at 0.3, 5% at a third,
# 43% at a half), which reads as motion backwards.
READABLE_TRAVEL = 0.25
LOST_TRAVEL = 1.0 / 3.0


class _WaveStream(IntEnum):
    """Per-wave draws on the waves node; inner control point m draws on the stream plus m."""

    ALONG = 10       # the point's jitter along the flow
    BREATHE = 20     # its slow wobble along the flow
    SLIDE = 30       # its jitter across the river
    SLUICE = 60      # the gate opening below which the wave was not let through


class _VerticalStream(IntEnum):
    """Vertical wave draws on the vertical node: per wave sample, or per wave."""

    LENGTH = 1       # share of the gap to the next wave
    BEND = 2         # how far the arc bows
    BEND_SIDE = 3    # which way a wave's arcs bow (per wave)
    SHOWN = 4        # whether a sample has one


class _CapStream(IntEnum):
    """Per-cap draws on the caps node: per candidate cap, then per front point."""

    PRESENT = 39     # whether the candidate cap is drawn
    START = 40       # where on its wave the cap starts
    FRONT = 41       # a front point's reach toward the next wave


class _FoamStream(IntEnum):
    """Per foam circle draws, on the foam node."""

    ALONG = 50       # where on its cap's outline
    OUTWARD = 51     # how far out from the cap's centre
    JITTER_X = 52
    JITTER_Y = 53
    WANDER_X = 54    # slow drift
    WANDER_Y = 55
    SIZE = 56


def environment_water(params, ctx: FrameContext) -> float:
    """The scene environment's water plane height (world y): what a layer's water level
    and the default world river default to."""
    return float(ctx.environment.water)


def water_level_field():
    """The `water_level` parameter of the effects drawn on the water plane in world space."""
    return number(0.0, "world space: water plane height (screen layers do not use it)", -1e6, 1e6, units="m",
                  world=derived(environment_water, "the environment's water"))


def _frame_bank(shares, ctx: FrameContext) -> tuple:
    """Control points given as shares of the frame's width and height."""
    return tuple((x * ctx.width, y * ctx.height) for x, y in shares)


def _water_bank(bank, ctx: FrameContext) -> tuple:
    """World control points (x, z) put on the environment's water plane."""
    level = float(ctx.environment.water)
    return tuple((x, level, z) for x, z in bank)


def _median_width(params) -> float:
    """The median distance between the banks' samples."""
    return _median_distance(tuple(map(tuple, params.left_bank)), tuple(map(tuple, params.right_bank)), params.samples)


@functools.lru_cache(maxsize=64)   # banks stay put in most shots, and defaults are resolved every frame
def _median_distance(left_bank: tuple, right_bank: tuple, samples: int) -> float:
    both = spline_points(np.array([left_bank, right_bank], dtype=np.float64), samples)
    return float(np.median(np.linalg.norm(both[0] - both[1], axis=-1)))


_BANKS_WORDS = "a river winding down the frame, from above its top to below its bottom"
_WORLD_BANKS_WORDS = "a river on the environment's water plane, from 50 m away to just below the default camera"


@dataclass(frozen=True)
class RiverParams:
    """Flowing water between two banks: travelling waves, vertical waves, caps and foam."""

    left_bank: tuple = points(derived(lambda p, ctx: _frame_bank(_DEFAULT_LEFT, ctx), _BANKS_WORDS),
                              "left bank control points, upstream first",
                              world=derived(lambda p, ctx: _water_bank(_DEFAULT_WORLD_LEFT, ctx), _WORLD_BANKS_WORDS))
    right_bank: tuple = points(derived(lambda p, ctx: _frame_bank(_DEFAULT_RIGHT, ctx), _BANKS_WORDS),
                               "right bank control points, upstream first",
                               world=derived(lambda p, ctx: _water_bank(_DEFAULT_WORLD_RIGHT, ctx), _WORLD_BANKS_WORDS))
    samples: int = integer(240, "bank samples (source BdN); more = finer per-frame motion", 16, 5000, animatable=False)
    wavelength: int = integer(12, "bank samples between horizontal waves (source WLG); HrzN = samples / "
                              "wavelength", 2, 1000, units="samples", animatable=False)
    speed: float = number(0.8, "wave travel, bank samples per frame (source Spd); negative flows upstream; "
                          "warns above wavelength / 4, at most wavelength / 3", -50, 50, units="samples/frame")
    wave_samples: int = integer(10, "samples along each horizontal wave (source HrzM)", 4, 64, animatable=False)
    jitter: float = number(0.12, "inner wave point jitter as a share of river width (source V(InP))", 0, 0.4)
    wobble: float = number(0.35, "slow shape breathing of travelling waves, share of the jitter", 0, 1)
    vertical_length: tuple = interval((0.75, 0.90), "vertical wave end, fraction of the gap to the next "
                                      "wave (source p)", 0, 1)
    vertical_density: float = number(0.55, "share of wave samples that carry a vertical wave (1 = every "
                                     "sample, as the source)", 0, 1)
    arc: tuple = interval((0.10, 0.13), "vertical wave bend, share of its gap (source beta)", 0, 0.5)
    cap_front: tuple = interval((0.25, 0.55), "cap front, fraction of the gap to the next wave; keeps "
                                "fronts from strobing", 0, 1)
    cap_size: float = number(0.45, "violence: share of each wave covered by white caps", 0, 1)
    foam: int = integer(9, "foam circles around each cap", 0, 200, animatable=False)
    flow: float = number(1.0, "sluice gate at the source: 0 = shut, 1 = open; water let through travels "
                         "downstream at the flow speed, with waves in proportion to the opening", 0, 1)
    style: str = choice("plain", ("plain", "gradient"), "plain: light water, dark wave lines; gradient: "
                        "bands shaded light to dark, no vertical waves")
    line_width: float = number(frame(0.0062), "horizontal wave line width (world space: metres)", 0, 200,
                               low_open=True, units="px",
                               world=derived(lambda p, ctx: 0.03 * _median_width(p), "3% of the median river width"))
    water: Color = color("#8cc4ea", "water fill (plain style)")
    wave: Color = color("#1d4f8c", "horizontal and vertical wave lines")
    cap: Color = color("#ffffff", "white caps")
    foam_color: Color = color("#ffffff", "foam circles")
    light: Color = color("#a9dcf5", "band colour at each wave (gradient style)")
    dark: Color = color("#2f74b5", "band colour toward the next wave (gradient style)")
    bank: Color = color("#3b2f1e", "bank lines")

    def __post_init__(self):
        check_speed(self.speed, self.wavelength)
        check_travel(self.speed, self.wavelength, self.samples)
        if (self.left_bank is None) != (self.right_bank is None):
            raise ValueError("left_bank, right_bank: give both banks or neither")
        if self.left_bank is not None and len(self.left_bank) != len(self.right_bank):
            raise ValueError("right_bank: must have as many control points as left_bank "
                             f"({len(self.left_bank)}), got {len(self.right_bank)}")


def check_speed(speed: float, wavelength: int) -> None:
    """Hard limit (ValueError) where waves lose their direction of motion, and a warning
    past the travel that reads as one direction (READABLE_TRAVEL of the wave spacing)."""
    share = abs(speed) / wavelength
    if share > LOST_TRAVEL:
        raise ValueError(f"speed: |speed| must be at most wavelength / 3 = {wavelength / 3:g} samples per frame "
                         f"(faster, the waves' direction of motion is lost), got {speed:g}")
    if share > READABLE_TRAVEL:
        warnings.warn(f"speed: |speed| above wavelength / 4 = {wavelength / 4:g} samples per frame lets some waves "
                      f"read as moving backwards (hard limit wavelength / 3 = {wavelength / 3:g})", stacklevel=3)


@dataclass(frozen=True)
class _Banks:
    left_points: np.ndarray      # control points
    right_points: np.ndarray
    left: np.ndarray             # (samples + 2 * margin, 2) arc-length samples, extended
    right: np.ndarray
    margin: int
    spacing: float               # mean px per bank sample
    local: np.ndarray | None = None   # world space: (samples + 2 margin, 1) px per sample there
    scale: np.ndarray | None = None   # world space: (samples + 2 margin, 1) px per metre there
    depth: np.ndarray | None = None   # world space: (samples + 2 margin, 1) nearer bank's depth
    near: float = 0.0                 # world space: depth below which the river is not drawn
    sides: np.ndarray | None = None   # world space: (samples + 2 margin, 2) left and right bank's depth
    far: float | None = None          # world space: depth of the farthest drawn bank sample
    surface: np.ndarray | None = None  # world space: (samples + 2 margin, 4) the water's plane there (_planes)
    world: np.ndarray | None = None    # world space: (2, samples + 2 margin, 3) left and right bank samples
    drawn: tuple[int, int] = (0, 0)    # first and last bank sample the water is drawn between


def _extend(samples: np.ndarray, margin: int) -> np.ndarray:
    """Bank samples continued straight past both ends by `margin` samples (waves enter and leave there)."""
    steps = np.arange(1, margin + 1)[:, None]
    head = samples[0] + (samples[0] - samples[1]) * steps[::-1]
    tail = samples[-1] + (samples[-1] - samples[-2]) * steps
    return np.concatenate([head, samples, tail])


def _world_banks(params: RiverParams, ctx: FrameContext) -> _Banks:
    """Banks sampled in world space. The 2D model runs on the river's own chart (_chart),
    and every point it makes is put on the water between the world banks and projected
    (_on_screen): nothing can spill over a bank however perspective skews it."""
    both = spline_points(np.array([params.left_bank, params.right_bank], dtype=np.float64), params.samples)
    margin = params.wavelength + 2
    world = np.stack([_extend(samples, margin) for samples in both])
    screen, depth, _ = ctx.camera.project(world, ctx.width, ctx.height)
    nearer = depth.min(axis=0)
    # Bank stretches behind or right at the camera project to huge or clamped points: the
    # river is drawn only where both banks are farther than `near`, and waves fade there.
    ahead = nearer[nearer > 0]
    near = max(_WORLD_NEAR, _WORLD_NEAR_SHARE * float(np.median(ahead))) if len(ahead) else _WORLD_NEAR
    scale = ctx.camera.scale_at(depth.mean(axis=0), ctx.height)[:, None]
    left, right = _chart(screen)
    steps = np.diff(left[:, 1])
    local = np.concatenate([steps, steps[-1:]])[:, None]
    real = screen[:, margin:margin + params.samples]
    shown = _longest_run(nearer[margin:margin + params.samples] > near)
    pick = np.unique(np.linspace(shown.start, shown.stop - 1, min(_WORLD_OUTLINE_POINTS, len(shown))).astype(int))
    # The banks, the water and its bands lie on the water: a prop standing on it hides just
    # the stretch behind it, so the surface as a whole takes its farthest drawn depth (the
    # waves, caps and foam on it are all nearer, so it stays beneath them in depth order).
    far = float(depth[:, margin + shown.start:margin + shown.stop].max())
    spacing = float(steps[margin:margin + params.samples - 1].mean())
    return _Banks(real[0, pick], real[1, pick], left, right, margin, spacing, local, scale,
                  nearer[:, None], near, depth.T, far, _planes(ctx.camera, world), world,
                  (shown.start, shown.stop - 1))


def _chart(screen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The river straightened, at its size on screen: y is the distance along the river (the
    mean of both projected banks' steps), the banks lie at x = -/+ half its projected width
    there. Wave chords run across it as across the river, at the same bank samples, and
    the 2D model's pixel sizes keep their meaning."""
    left, right = screen
    steps = 0.5 * (np.linalg.norm(np.diff(left, axis=0), axis=-1) + np.linalg.norm(np.diff(right, axis=0), axis=-1))
    along = np.concatenate([[0.0], np.cumsum(steps)])
    half = 0.5 * np.linalg.norm(right - left, axis=-1)
    return np.column_stack([-half, along]), np.column_stack([half, along])


def _on_screen(ctx: FrameContext, banks: _Banks, points) -> np.ndarray:
    """Screen points (..., 2) of points the 2D model made (..., 2). On screen they are the
    points themselves; in world space chart points go to the bank sample at their distance
    along the river and to their share of the way across it (held within the banks), on
    the world water between the banks there, then through the camera."""
    points = np.asarray(points, dtype=np.float64)
    if banks.world is None:
        return points
    along = banks.left[:, 1]
    position = np.interp(points[..., 1], along, np.arange(len(along), dtype=np.float64))
    half = sample_rows(banks.right[:, 0], position)
    across = np.clip(0.5 + 0.5 * points[..., 0] / np.maximum(half, 1e-12), 0.0, 1.0)[..., None]
    left, right = sample_rows(banks.world[0], position), sample_rows(banks.world[1], position)
    return ctx.camera.project(left + across * (right - left), ctx.width, ctx.height)[0]


def _planes(camera, world: np.ndarray) -> np.ndarray:
    """Per bank sample, the water's plane through both banks and along the left one, in
    the camera's terms: its normal's components along the camera's right, up and forward
    axes, and the normal · (left bank - eye). Planes at neighbouring samples interpolate
    to the same plane where the river is flat (normal and offset scale together)."""
    left, right = world
    normal = np.cross(right - left, np.gradient(left, axis=0))
    axes = np.stack(camera.basis())
    eye = np.asarray(camera.position, dtype=np.float64)
    return np.column_stack([normal @ axes.T, np.sum(normal * (left - eye), axis=-1)])


def _longest_run(mask: np.ndarray) -> range:
    """The first longest run of True in `mask`, or range(0, 2) if none is longer than two
    samples (an outline needs at least two)."""
    edges = np.diff(np.r_[0, np.asarray(mask, dtype=np.int8), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if len(starts) == 0 or (ends - starts).max() <= 2:
        return range(0, 2)
    longest = int(np.argmax(ends - starts))
    return range(int(starts[longest]), int(ends[longest]))


def _chord_depth(banks: _Banks, positions) -> np.ndarray | None:
    """Camera depth of the midpoint between the banks at bank sample positions (None in
    screen space): depth is linear in world position, so it is the mean of the banks'."""
    if banks.sides is None:
        return None
    return _at(banks.sides, banks.margin, np.asarray(positions, dtype=np.float64)).mean(axis=-1)


def _surface_depth(ctx: FrameContext, banks: _Banks, screen, positions) -> np.ndarray | None:
    """Camera depth of the water drawn at screen points (..., 2) near bank sample positions
    (...), None in screen space. The 2D model moves marks on screen (jitter, cap fronts,
    foam), so each depth is read back where it is drawn: where the ray through the point
    meets the water's plane there. A ray that misses takes the banks' midpoint; none lies
    beyond the river's far end."""
    if banks.surface is None or banks.far is None:
        return None
    plane = _at(banks.surface, banks.margin, positions)
    focal = ctx.camera.focal(ctx.height)
    screen = np.asarray(screen, dtype=np.float64)
    # The ray through a point, scaled to unit depth, is forward + a right + b up: the
    # distance along it to the plane is the camera depth there.
    a = (screen[..., 0] - 0.5 * ctx.width) / focal
    b = (0.5 * ctx.height - screen[..., 1]) / focal
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = plane[..., 3] / (plane[..., 2] + a * plane[..., 0] + b * plane[..., 1])
    hit = np.isfinite(depth) & (depth > 0)
    if not hit.all():
        depth = np.where(hit, depth, _chord_depth(banks, positions))
    return np.minimum(depth, banks.far)


def _spacing_at(banks: _Banks, positions: np.ndarray):
    """Px per bank sample at fractional positions (the mean in screen space)."""
    if banks.local is None:
        return banks.spacing
    return _at(banks.local, banks.margin, positions)[:, 0]


def _banks(params: RiverParams, ctx: FrameContext) -> _Banks:
    if ctx.space == "world":
        return _world_banks(params, ctx)
    return _screen_banks(np.array(params.left_bank), np.array(params.right_bank), params.samples,
                         params.wavelength + 2)


# Screen banks by (control points, samples, margin): banks stay put in most shots, and
# their arc-length sampling is a fifth of a frame's model time. Bounded; read-only arrays.
_BANKS: dict[tuple, _Banks] = {}
_BANKS_LIMIT = 64


def _screen_banks(left_points: np.ndarray, right_points: np.ndarray, samples: int, margin: int) -> _Banks:
    key = (left_points.tobytes(), right_points.tobytes(), left_points.shape, right_points.shape, samples, margin)
    banks = _BANKS.get(key)
    if banks is None:
        both = spline_points(np.stack([left_points, right_points]), samples)
        extended = [_extend(points, margin) for points in both]
        lengths = np.linalg.norm(np.diff(both, axis=1), axis=-1).sum(axis=1)
        spacing = float(lengths.mean() / (samples - 1))
        for array in (left_points, right_points, *extended):
            array.setflags(write=False)
        if len(_BANKS) >= _BANKS_LIMIT:
            _BANKS.pop(next(iter(_BANKS)))
        banks = _BANKS[key] = _Banks(left_points, right_points, extended[0], extended[1], margin, spacing,
                                     drawn=(0, samples - 1))
    return banks


def _at(bank: np.ndarray, margin: int, position: np.ndarray) -> np.ndarray:
    """Bank points at fractional sample positions (0 = first real sample)."""
    return sample_rows(bank, position + margin)


@dataclass(frozen=True)
class _Waves:
    ids: np.ndarray          # (W,) identities; the last one is the virtual wave past the visible ones
    numbers: np.ndarray      # (W,) display numbers (part names), increasing with birth
    positions: np.ndarray    # (W,) bank sample positions
    control: np.ndarray      # (W, 4, 2) bank, inner, inner, bank
    samples: np.ndarray      # (W, M, 2) arc-length samples along each wave
    entering: np.ndarray     # (W,) 0..1 growth where waves are born (shapes grow forward)
    leaving: np.ndarray      # (W,) 0..1 fading where waves die (shapes shrink from behind)
    envelope: np.ndarray     # (W,) entering * leaving: line opacity
    widths: np.ndarray       # (W,) river width at each wave
    time: float              # frame index (noise time axis)
    scale: np.ndarray | None = None   # world space: (W,) px per metre at each wave
    depth: np.ndarray | None = None   # world space: (W,) camera depth of each wave's chord midpoint


def _waves(params: RiverParams, ctx: FrameContext, banks: _Banks, seeds: Seeds, sluice: _Sluice) -> _Waves:
    travel = sluice.travel
    last = params.samples - 1
    first_id = int(np.floor(-travel / params.wavelength)) - 1
    last_id = int(np.ceil((last - travel) / params.wavelength)) + 1
    ids = np.arange(first_id, last_id + 1)
    positions = ids * params.wavelength + travel
    left, right = _at(banks.left, banks.margin, positions), _at(banks.right, banks.margin, positions)
    chord = right - left
    widths = np.linalg.norm(chord, axis=-1)
    across = chord / np.maximum(widths, 1e-9)[:, None]
    downstream = np.stack([across[:, 1], -across[:, 0]], axis=-1)
    flow_sign = np.sign(np.sum(downstream * (_at(banks.left, banks.margin, positions + 1) - left), axis=-1))
    downstream *= np.where(flow_sign == 0, 1.0, flow_sign)[:, None] * np.sign(params.speed or 1.0)
    # Wobble period long enough that its drift stays within the budget shared with cap fronts.
    spacing = _spacing_at(banks, positions)
    # Jitter is a share of the river width, but never more than a share of the gap to the
    # next wave: on a wide river (or near a world camera) waves would otherwise cross.
    reach = np.minimum(params.jitter * widths, _JITTER_OF_GAP * params.wavelength * spacing)
    amplitude = reach * params.wobble
    speed_px = abs(params.speed) * spacing
    period = np.maximum(24.0, NOISE_MAX_SLOPE * amplitude / np.maximum(0.5 * _DRIFT_BUDGET * speed_px, 1e-9))
    inner = []
    for m, fraction in enumerate(_INNER_FRACTIONS):
        along = reach * seeds.rnd(ids, _WaveStream.ALONG + m)
        breathe = amplitude * seeds.noise(ids, ctx.index / period, _WaveStream.BREATHE + m) if params.speed else 0.0
        slide = 0.5 * params.jitter * widths * seeds.rnd(ids, _WaveStream.SLIDE + m)
        inner.append(left + fraction * chord + downstream * (along + breathe)[:, None] + across * slide[:, None])
    control = np.stack([left, inner[0], inner[1], right], axis=1)
    samples = spline_points(control, params.wave_samples)
    entering, leaving = _envelopes(params, positions)
    if not sluice.always_open:
        # A wave is let through while the gate is open, with a probability of its opening then.
        opening = sluice.opening_at(_from_gate(params, positions))
        entering = entering * (seeds.uniform(ids, _WaveStream.SLUICE) < opening)
    if banks.depth is not None:
        entering, leaving = _near_fade(banks, positions, entering, leaving)
    # Display numbers grow as waves are born, whichever way the river flows.
    numbers = (last // params.wavelength + 2) + (ids if params.speed < 0 else -ids)
    scale = None if banks.scale is None else _at(banks.scale, banks.margin, positions)[:, 0]
    return _Waves(ids, numbers, positions, control, samples, entering, leaving, entering * leaving, widths,
                  float(ctx.index), scale, _chord_depth(banks, positions))


def _near_fade(banks: _Banks, positions, entering, leaving):
    """Waves fade out over the depth range [near, 2 near]: shrinking from behind where the
    flow runs toward the camera, growing forward where it runs away (no backward motion)."""
    assert banks.depth is not None, "world-space banks carry their depth"
    depth = _at(banks.depth, banks.margin, positions)[:, 0]
    fade = np.clip((depth - banks.near) / banks.near, 0.0, 1.0)
    toward = _at(banks.depth, banks.margin, positions + 1)[:, 0] < depth
    return np.where(toward, entering, entering * fade), np.where(toward, leaving * fade, leaving)


def _envelopes(params: RiverParams, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(entering, leaving) ramps in [0, 1]: growth over the first wavelength of bank, and
    fading over the last one."""
    last, wavelength = params.samples - 1, params.wavelength
    upstream = np.clip(positions / wavelength, 0.0, 1.0)
    downstream = np.clip((last - positions) / wavelength, 0.0, 1.0)
    return (upstream, downstream) if params.speed >= 0 else (downstream, upstream)


@dataclass(frozen=True)
class _Sluice:
    """The gate at the source end and the water it let through. Water let through at frame
    u travels at the speed of each frame since: by now it is `reached[u]` samples from the
    gate, and it carries the gate's opening then, `openings[u]`. Before frame 0 the gate and
    the speed held their frame-0 values; a shut gate lets nothing through, so the last water
    travels away at the flow speed and the source end dries first."""

    travel: float              # signed wave travel since frame 0 (the sum of each frame's speed)
    reached: np.ndarray        # (F + 1,) for u = 0..F (F = this frame), decreasing to 0
    openings: np.ndarray       # (F + 1,)
    always_open: bool          # the gate has been fully open all along

    def opening_at(self, distance) -> np.ndarray:
        """The opening of the gate when the water now `distance` samples from it went
        through (water not through yet: the opening now)."""
        count = np.searchsorted(-self.reached, -np.asarray(distance, dtype=np.float64), side="right")
        return self.openings[np.maximum(count - 1, 0)]

    def wet(self, length: float) -> list[tuple[float, float]]:
        """(near, far) distances from the gate, within [0, length], of the water let through."""
        runs, open_frames = [], np.flatnonzero(self.openings > 0)
        for run in np.split(open_frames, np.flatnonzero(np.diff(open_frames) > 1) + 1) if len(open_frames) else ():
            first, last = int(run[0]), int(run[-1])
            near = self.reached[last + 1] if last + 1 < len(self.reached) else 0.0
            far = self.reached[first] if first > 0 else math.inf
            if near < length and far > 0:
                runs.append((max(float(near), 0.0), min(float(far), length)))
        return runs


def _sluice(params: RiverParams, ctx: FrameContext) -> _Sluice:
    frames = np.arange(ctx.index + 1, dtype=np.float64)
    speeds = _values(ctx.keyframes.get("speed"), frames, params.speed)
    openings = _values(ctx.keyframes.get("flow"), frames, params.flow)
    # A constant speed moves waves index x speed (the sum would differ in its last bits).
    travel = float(speeds[:-1].sum()) if "speed" in ctx.keyframes else ctx.index * params.speed
    distance = np.concatenate([[0.0], np.cumsum(np.abs(speeds[:-1]))])
    return _Sluice(travel, distance[-1] - distance, openings, bool(np.all(openings >= 1.0)))


def _values(track: Track | None, frames: np.ndarray, constant: float) -> np.ndarray:
    """A keyed number's values at `frames`, or the constant's."""
    return np.full(len(frames), float(constant)) if track is None else track.values_at(frames)


def _from_gate(params: RiverParams, positions) -> np.ndarray:
    """Bank sample positions as distances from the gate (upstream end of the flow)."""
    return positions if params.speed >= 0 else params.samples - 1 - positions


def _stroke_width(params: RiverParams, waves: _Waves, reference: float, banks: _Banks,
                  rows=slice(None)) -> np.ndarray:
    if waves.scale is not None:   # world space: metres times the camera's px per metre at each wave
        assert banks.scale is not None, "world-space banks carry their scale"
        median = float(np.median(banks.scale))
        return params.line_width * np.clip(waves.scale[rows], _WORLD_LINE_RANGE[0] * median,
                                           _WORLD_LINE_RANGE[1] * median)
    return params.line_width * np.clip(waves.widths[rows] / reference, 0.45, 1.6)


def _band(upper: np.ndarray, lower: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, codes) of the region between two chains of Béziers (K, 4, 2) running the
    same way: along `upper`, across, back along `lower` reversed, closed."""
    back = lower[::-1, ::-1]
    vertices = np.concatenate([upper[:1, 0], upper[:, 1:].reshape(-1, 2), back[:1, 0],
                               back[:, 1:].reshape(-1, 2), upper[:1, 0]])
    codes = np.concatenate([[MOVE], np.full(3 * len(upper), CUBIC), [LINE], np.full(3 * len(back), CUBIC),
                            [CLOSE]]).astype(np.uint8)
    return vertices, codes


def _water_paths(params: RiverParams, ctx: FrameContext, banks: _Banks, sluice: _Sluice, fill) -> tuple:
    """The water between the banks where the sluice has let it through (none: no path)."""
    if sluice.always_open:
        vertices, codes = _band(catmull_rom_beziers(banks.left_points), catmull_rom_beziers(banks.right_points))
        return (Path("water", vertices, codes, fill, depth=banks.far),)
    low, high = banks.drawn
    outlines = []
    for near, far in sluice.wet(params.samples - 1):
        ends = sorted(_from_gate(params, np.array([near, far])))   # _from_gate is its own inverse
        start, stop = max(ends[0], low), min(ends[1], high)
        if stop - start > 1e-6:
            outlines.append(_on_screen(ctx, banks, _water_outline(params, banks, start, stop)))
    if not outlines:
        return ()
    pieces = [cubic_subpaths(catmull_rom_beziers(outline, closed=True), closed=True) for outline in outlines]
    vertices, codes = (np.concatenate(parts) for parts in zip(*pieces))
    return (Path("water", vertices, codes, fill, depth=banks.far),)


_WATER_END_POINTS = 9     # points across a rounded end of the water


def _water_outline(params: RiverParams, banks: _Banks, start: float, stop: float) -> np.ndarray:
    """Closed outline (model coordinates) of the water between bank positions start and stop:
    down the left bank, across, up the right bank, across. An end inside the drawn banks
    (where a shut gate's last water ends, or an opened gate's first water) is rounded,
    reaching half a wavelength further at mid-river, as water's edge does."""
    positions = np.linspace(start, stop, int(np.clip(np.ceil(stop - start), 2, _WORLD_OUTLINE_POINTS)))
    across = np.linspace(0.0, 1.0, _WATER_END_POINTS)[1:-1]
    bulge = 0.5 * params.wavelength * np.sin(np.pi * across)
    low, high = banks.drawn
    tail = start - bulge * (start > low)
    front = stop + bulge * (stop < high)

    def water_at(position, share):
        left, right = _at(banks.left, banks.margin, position), _at(banks.right, banks.margin, position)
        return left + share[:, None] * (right - left)

    return np.concatenate([_at(banks.left, banks.margin, positions), water_at(front, across),
                           _at(banks.right, banks.margin, positions[::-1]), water_at(tail, across[::-1])])


def _banks_group(params: RiverParams, ctx: FrameContext, banks: _Banks) -> Group:
    beziers = catmull_rom_beziers(np.stack([banks.left_points, banks.right_points]))
    vertices, codes = cubic_subpaths(beziers)
    width = 0.009 * ctx.size
    if banks.scale is not None:
        width = 1.5 * params.line_width * float(np.median(banks.scale))
    stroke = Stroke(params.bank, width)
    return Group("banks", (Path("bank-lines", vertices, codes, None, stroke, banks.far),))


def _wave_beziers(ctx: FrameContext, banks: _Banks, waves: _Waves) -> np.ndarray:
    """(W, K, 4, 2) screen Béziers of every wave: the spline through its control points; in
    world space the spline through its finely sampled points put on screen (the projection
    of a curve is not the spline of its projected control points)."""
    if banks.world is None:
        return catmull_rom_beziers(waves.control)
    fine = spline_points(waves.control, _FINE * (waves.samples.shape[1] - 1) + 1)
    return catmull_rom_beziers(_on_screen(ctx, banks, fine))


def _horizontal_group(params, ctx, waves: _Waves, reference: float, banks: _Banks) -> Group:
    widths = _stroke_width(params, waves, reference, banks)
    beziers = _wave_beziers(ctx, banks, waves)
    children = []
    for index in np.flatnonzero(waves.envelope[:-1] > 0):
        vertices, codes = cubic_subpaths(beziers[index])
        paint = params.wave.with_alpha(params.wave.a * float(waves.envelope[index]))
        children.append(Path(f"wave-{waves.numbers[index]}", vertices, codes, None,
                             Stroke(paint, float(widths[index])), _item(waves.depth, index)))
    return Group("horizontal-waves", tuple(children))


def _item(depths: np.ndarray | None, index) -> float | None:
    """One mark's depth (None in screen space)."""
    return None if depths is None else float(depths[index])


def _gaps(waves: _Waves) -> np.ndarray:
    """(W-1, M, 2) vectors from each wave's samples to the next wave's."""
    return waves.samples[1:] - waves.samples[:-1]


def _vertical_group(params, ctx, waves: _Waves, seeds: Seeds, reference: float, banks: _Banks) -> Group:
    visible = np.flatnonzero(waves.envelope[:-1] > 0)
    if params.style == "gradient" or len(visible) == 0:
        return Group("vertical-waves")
    inner = np.arange(1, params.wave_samples - 1)
    starts = waves.samples[visible][:, inner]
    gaps = _gaps(waves)[visible][:, inner]
    if waves.scale is not None:
        gaps = _limit_world_gaps(gaps, ctx.size)
    grid_ids = combine_ids(waves.ids[visible][:, None], inner[None, :], 1024)
    shown = seeds.uniform(grid_ids, _VerticalStream.SHOWN) < params.vertical_density
    if not shown.any():
        return Group("vertical-waves")
    low, high = params.vertical_length
    fraction = seeds.uniform(grid_ids, _VerticalStream.LENGTH, low, high) * waves.entering[visible][:, None]
    side = np.where(seeds.uniform(waves.ids[visible], _VerticalStream.BEND_SIDE) < 0.5, -1, 1)
    bend = seeds.uniform(grid_ids, _VerticalStream.BEND, *params.arc) * side[:, None]
    lengths = np.linalg.norm(gaps, axis=-1, keepdims=True)
    sideways = np.stack([-gaps[..., 1], gaps[..., 0]], axis=-1) / np.maximum(lengths, 1e-9)
    ends = starts + fraction[..., None] * gaps
    starts = starts + ((1 - waves.leaving[visible])[:, None] * fraction)[..., None] * gaps
    middle = 0.5 * (starts + ends) + sideways * (bend * waves.envelope[visible][:, None])[..., None] * lengths
    arcs = _on_screen(ctx, banks, np.stack([starts, middle, ends], axis=2)[shown])
    vertices, codes = cubic_subpaths(catmull_rom_beziers(arcs))
    width = 0.6 * float(np.median(_stroke_width(params, waves, reference, banks, visible)))
    # Each arc at the depth of the water where it hangs from its wave.
    hanging = _surface_depth(ctx, banks, arcs[:, 0], np.broadcast_to(waves.positions[visible][:, None],
                                                                      shown.shape)[shown])
    return Group("vertical-waves", (Path("vertical-wave-lines", vertices, codes, None,
                                         Stroke(params.wave, width), hanging),))


@dataclass(frozen=True)
class _Caps:
    names: list[str]
    outlines: np.ndarray     # (N, 2S, 2) closed outline points: the wave's stretch, then the front back
    fronts: np.ndarray       # (N, S, 2) front points, from one end of the stretch to the other
    identities: np.ndarray   # (N,) stable integer per cap (foam identities derive from it)
    sizes: np.ndarray        # (N,) gap length at each cap, scaled by the wave's envelope
    positions: np.ndarray    # (N,) bank sample position of each cap's wave
    depths: np.ndarray | None  # world space: (N,) camera depth of the water at the middle of each cap's back


_FINE = 3  # cap outlines use waves sampled this many times finer than `wave_samples`


def _limit_world_gaps(gaps: np.ndarray, frame_size: float) -> np.ndarray:
    """Right in front of a world camera the gaps between waves grow huge on screen (the next
    wave may even be behind it): vertical waves, caps and foam keep a frame-relative size."""
    lengths = np.linalg.norm(gaps, axis=-1, keepdims=True)
    return gaps * np.minimum(1.0, _WORLD_CAP_GAP * frame_size / np.maximum(lengths, 1e-9))


def _caps(params: RiverParams, ctx: FrameContext, waves: _Waves, banks: _Banks, seeds: Seeds) -> _Caps | None:
    visible = np.flatnonzero(waves.envelope[:-1] > 0)
    fine_count = _FINE * (params.wave_samples - 1) + 1
    interior = fine_count - 2
    # Each wave has up to _CAP_CANDIDATES caps at random places (identity-seeded); each is
    # present with a probability that makes the expected covered share equal cap_size.
    stretch_share = 0.15 + 0.3 * params.cap_size
    stretch = int(round(stretch_share * interior)) + 1
    if params.cap_size == 0 or stretch < 3 or len(visible) == 0:
        return None
    identity = combine_ids(waves.ids[visible][:, None], np.arange(_CAP_CANDIDATES)[None, :], 8)
    present = seeds.uniform(identity, _CapStream.PRESENT) < params.cap_size / (_CAP_CANDIDATES * stretch_share)
    if not present.any():
        return None
    fine = spline_points(waves.control[np.r_[visible, visible + 1]], fine_count)
    back_waves, next_waves = fine[:len(visible)], fine[len(visible):]
    first = 1 + np.floor(seeds.uniform(identity, _CapStream.START) * (interior - stretch + 1)).astype(np.int64)
    columns = np.clip(first[..., None] + np.arange(stretch), 1, fine_count - 2)
    rows = np.arange(len(visible))[:, None, None]
    back = back_waves[rows, columns]
    gap = next_waves[rows, columns] - back
    if waves.scale is not None:
        gap = _limit_world_gaps(gap, ctx.size)
    gap_length = np.linalg.norm(gap, axis=-1).max(axis=-1)
    low, high = params.cap_front
    entering, leaving = waves.entering[visible][:, None], waves.leaving[visible][:, None]
    front_ids = combine_ids(identity[..., None], np.arange(stretch), 256)
    if params.speed:
        # Front drift slope ≤ NOISE_MAX_SLOPE·(high-low)/2·gap/period: keep it inside the budget.
        spacing = np.reshape(_spacing_at(banks, waves.positions[visible]), (-1, 1))
        widest = gap_length
        if waves.scale is not None:
            # In perspective a wave's gap and spacing on screen change as it travels, and a
            # period changing with them would sweep the drift's phase: the period takes the
            # widest gap the jitter allows (1 + 2 x 45% of a wavelength) instead.
            widest = (1 + 2 * _JITTER_OF_GAP) * params.wavelength * spacing
        budget = np.maximum(0.5 * _DRIFT_BUDGET * abs(params.speed) * spacing, 1e-9)
        period = np.maximum(12.0, NOISE_MAX_SLOPE * 0.5 * (high - low) * widest / budget)
        drift = seeds.noise(front_ids, waves.time / period[..., None], _CapStream.FRONT)
    else:
        drift = seeds.rnd(front_ids, _CapStream.FRONT)
    fraction = low + (high - low) * (0.5 + 0.5 * drift)
    taper = np.sin(np.pi * (np.arange(stretch) + 0.5) / stretch)
    front = back + (fraction * taper * entering[..., None])[..., None] * gap
    back = back + (1 - leaving[..., None, None]) * (front - back)
    outlines = np.concatenate([back, front[..., ::-1, :]], axis=-2)
    names = [f"cap-{waves.numbers[visible][wave]}-{cap}" for wave, cap in zip(*np.nonzero(present))]
    sizes = gap_length * entering * leaving
    positions = np.broadcast_to(waves.positions[visible][:, None], present.shape)[present]
    depths = _surface_depth(ctx, banks, _on_screen(ctx, banks, back[present][:, stretch // 2]), positions)
    return _Caps(names, outlines[present], front[present], identity[present], sizes[present], positions, depths)


def _caps_group(params: RiverParams, ctx: FrameContext, banks: _Banks, caps: _Caps | None) -> Group:
    if caps is None:
        return Group("caps")
    outlines = _on_screen(ctx, banks, caps.outlines)
    vertices, codes = cubic_subpaths(catmull_rom_beziers(outlines, closed=True), closed=True)
    per_cap = len(codes) // len(caps.names)
    return Group("caps", tuple(
        Path(name, vertices[i * per_cap:(i + 1) * per_cap], codes[i * per_cap:(i + 1) * per_cap], params.cap,
             depth=_item(caps.depths, i))
        for i, name in enumerate(caps.names)))


def _foam_group(params: RiverParams, ctx: FrameContext, banks: _Banks, caps: _Caps | None, seeds: Seeds) -> Group:
    if params.foam == 0 or caps is None:
        return Group("foam")
    identity = combine_ids(caps.identities[:, None], np.arange(params.foam)[None, :], 256)
    outline = caps.outlines
    count = outline.shape[1]
    along = seeds.uniform(identity, _FoamStream.ALONG) * count
    low = np.floor(along).astype(np.int64) % count
    weight = (along - np.floor(along))[..., None]
    rows = np.arange(len(outline))[:, None]
    base = outline[rows, low] * (1 - weight) + outline[rows, (low + 1) % count] * weight
    centroid = outline.mean(axis=1, keepdims=True)
    scatter = (0.12 * caps.sizes)[:, None, None]
    outward = (base - centroid) * seeds.uniform(identity, _FoamStream.OUTWARD, 0.05, 0.35)[..., None]
    jitter = np.stack([seeds.rnd(identity, _FoamStream.JITTER_X), seeds.rnd(identity, _FoamStream.JITTER_Y)], -1)
    wander = np.stack([seeds.noise(identity, ctx.index / 9.0, _FoamStream.WANDER_X),
                       seeds.noise(identity, ctx.index / 9.0, _FoamStream.WANDER_Y)], -1)
    centers = _on_screen(ctx, banks, base + outward + (jitter + 0.3 * wander) * scatter)
    radii = caps.sizes[:, None] * seeds.uniform(identity, _FoamStream.SIZE, 0.02, 0.065)
    depths = _surface_depth(ctx, banks, centers, caps.positions[:, None])
    return Group("foam", (Dots("foam-circles", centers.reshape(-1, 2), radii.reshape(-1), params.foam_color,
                               None if depths is None else depths.reshape(-1)),))


def _gradient_water(params: RiverParams, ctx: FrameContext, waves: _Waves, banks: _Banks, sluice: _Sluice) -> Group:
    """Bands between adjacent waves, each shaded light (at the wave) to dark (toward the next)."""
    children = list(_water_paths(params, ctx, banks, sluice, params.dark))
    beziers = _wave_beziers(ctx, banks, waves)
    middles = _on_screen(ctx, banks, waves.samples.mean(axis=1))
    for index in range(len(waves.ids) - 1):
        if waves.envelope[index] <= 0 and waves.envelope[index + 1] <= 0:
            continue
        vertices, codes = _band(beziers[index], beziers[index + 1])
        start, end = middles[index], middles[index + 1]
        strength = float(max(waves.envelope[index], 0.0))
        paint = LinearGradient(tuple(start), tuple(end),
                               ((0.0, params.dark.mix(params.light, strength)), (1.0, params.dark)))
        # At the farther of its two waves' depths (beneath both wave lines in depth order),
        # never beyond the water it lies on.
        depth = (None if waves.depth is None or banks.far is None
                 else min(float(waves.depth[index:index + 2].max()), banks.far))
        children.append(Path(f"band-{waves.numbers[index]}", vertices, codes, paint, depth=depth))
    return Group("water", tuple(children))


def _debug_group(ctx: FrameContext, banks: _Banks, waves: _Waves) -> Group:
    samples = None if banks.sides is None else banks.sides.T.reshape(-1)
    points = _on_screen(ctx, banks, waves.control)
    control = _surface_depth(ctx, banks, points, waves.positions[:, None])
    return Group("debug", (
        Dots("bank-samples", _on_screen(ctx, banks, np.concatenate([banks.left, banks.right])), 1.2,
             Color(1, 0, 0, 0.8), samples),
        Dots("wave-control-points", points.reshape(-1, 2), 2.5, Color(1, 0.5, 0, 1),
             None if control is None else control.reshape(-1)),
    ))


def cost(params: RiverParams, ctx: FrameContext) -> float:
    """Elements of a frame: per wave its line, vertical waves, caps and their foam; the banks."""
    waves = params.samples / params.wavelength + 4
    banks = _WORLD_OUTLINE_POINTS if ctx.space == "world" else len(params.left_bank)
    fine = _FINE * (params.wave_samples - 1) + 1
    stretch_share = 0.15 + 0.3 * params.cap_size
    stretch = int(round(stretch_share * (fine - 2))) + 1
    caps = _CAP_CANDIDATES * min(1.0, params.cap_size / (_CAP_CANDIDATES * stretch_share))
    per_wave = 10 + _cost.NODE + caps * (6 * stretch + 2 + _cost.NODE + _cost.DOT * params.foam)
    if params.style == "plain":
        per_wave += 7 * (params.wave_samples - 2) * params.vertical_density
    else:
        per_wave += 21
    width = params.line_width if ctx.space == "screen" else 2.5 * params.line_width * ctx.size
    line_area = (ctx.width + ctx.height) * width
    return waves * per_wave + 12 * banks + _cost.painted(waves, line_area, ctx) + _cost.painted(1, math.inf, ctx)


@register("river", RiverParams, parts=("banks", "water", "horizontal-waves", "vertical-waves", "caps", "foam"),
          background="#6f9a48", spaces=("screen", "world"), cost=cost,
          cost_drivers=("samples", "wavelength", "wave_samples", "foam", "cap_size", "left_bank"))
def draw(params: RiverParams, ctx: FrameContext) -> list[Group]:
    """Flowing water between two banks: travelling waves, vertical waves, caps and foam."""
    seeds = ctx.seeds.child("river")
    banks = _banks(params, ctx)
    sluice = _sluice(params, ctx)
    waves = _waves(params, ctx, banks, seeds.child("waves"), sluice)
    reference = float(np.median(waves.widths))
    caps = _caps(params, ctx, waves, banks, seeds.child("caps"))
    water = (Group("water", _water_paths(params, ctx, banks, sluice, params.water)) if params.style == "plain"
             else _gradient_water(params, ctx, waves, banks, sluice))
    parts = [
        _banks_group(params, ctx, banks),
        water,
        _horizontal_group(params, ctx, waves, reference, banks),
        _vertical_group(params, ctx, waves, seeds.child("vertical"), reference, banks),
        _caps_group(params, ctx, banks, caps),
        _foam_group(params, ctx, banks, caps, seeds.child("foam")),
    ]
    if ctx.debug:
        parts.append(_debug_group(ctx, banks, waves))
    return parts
