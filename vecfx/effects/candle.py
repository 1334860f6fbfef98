"""Candle: a candle flame in slow in-betweens between three key shapes, with a quick
flicker, a draught and a warm glow. Groups: `glow`, `flame`. The model, its rules and
the source's names: docs/models.md, section candle.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, ease
from ..display import Color, Dots, Group, Path, RadialGradient, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers, ellipse_beziers
from ..morph import pcli
from ..params import color as color_param, derived, frame, number, point
from . import _cost
from .base import FrameContext, register
from .fire import HARD_WIND, bend, check_wind

_SIDE = 10                                   # points per side between tip and bottom
# (height, belly height, belly half-width, tip lean), all in units of the flame's height
KEYS = {
    "calm": (1.0, 0.24, 0.21, 0.0),
    "breath": (0.84, 0.26, 0.25, -0.02),
    "stretch": (1.12, 0.22, 0.18, 0.1),
}
_KEY_NAMES = tuple(KEYS)


class _KeyStream(IntEnum):
    """Per segment draws on the keys node."""

    STEP = 1         # the next key: one or two keys on


class _FlameStream(IntEnum):
    """The flame's flicker, on the candle node (slow noise)."""

    STRETCH = 2
    FLICK = 3        # sideways flick of the tip


class _GlowStream(IntEnum):
    """The glow node's one draw."""

    FLICKER = 2


def key_outline(height: float, belly: float, half_width: float, lean: float) -> np.ndarray:
    """(2 _SIDE + 1, 2) local outline (y up, bottom at the origin): tip, right side down, bottom, left side up."""
    s = np.linspace(0.0, 1.0, _SIDE + 1)[1:-1]
    heights = height * (1 + np.cos(np.pi * s)) / 2          # denser near the tip and the bottom
    taper = np.clip((height - heights) / (height - belly), 0, 1)
    above = half_width * np.sin(0.5 * np.pi * taper) ** 1.4   # concave taper to the tip
    below = half_width * np.sqrt(1 - (1 - np.clip(heights / belly, 0, 1)) ** 2)   # round bottom
    widths = np.where(heights >= belly, above, below)
    shift = lean * np.clip((heights - belly) / (height - belly), 0, 1) ** 2
    right = np.stack([shift + widths, heights], -1)
    left = np.stack([shift - widths, heights], -1)[::-1]
    tip = np.array([[lean, height]])
    return np.concatenate([tip, right, [[0.0, 0.0]], left, tip])


@functools.cache
def key_shapes() -> tuple[np.ndarray, ...]:
    """The key outlines (read-only): the same in every frame, so built once."""
    shapes = tuple(key_outline(*KEYS[name]) for name in _KEY_NAMES)
    for shape in shapes:
        shape.setflags(write=False)
    return shapes


@dataclass(frozen=True)
class CandleParams:
    """Candle flame: three key shapes in slow in-betweens, flicker, a draught, a glow."""

    # Before base: the base's default centres a flame of this height.
    size: float = number(frame(0.3, "height"), "flame height", 0, 1e6, low_open=True, units="px")
    base: tuple = point(derived(lambda p, ctx: (0.5 * ctx.width, 0.5 * ctx.height + 0.5 * p.size),
                                "[0.5 x frame width, 0.5 x frame height + 0.5 x size]: the flame centred"),
                        "bottom of the flame, on the wick")
    period: float = number(18.0, "frames of each in-between from one key shape to the next", 2, 10000,
                           units="frames")
    flicker: float = number(0.25, "quick flicker on top of the slow in-betweens", 0, 1)
    wind: float = number(0.0, "draught bend Δθ, radians; + leans toward +x (warns above 0.35)", -HARD_WIND,
                         HARD_WIND, units="rad")
    glow: float = number(0.8, "strength of the glow", 0, 1)
    flame: Color = color_param("#ffb43c", "outer flame colour")
    core: Color = color_param("#fff8dc", "inner core colour")
    glow_color: Color = color_param("#ffb347", "glow colour")

    def __post_init__(self):
        check_wind(self.wind)


def key_sequence(seeds: Seeds, segment: int) -> tuple[int, int]:
    """(key from, key to) of in-between segment `segment` (never the same key twice running)."""
    steps = 1 + (seeds.uniform(np.arange(segment + 2), _KeyStream.STEP) < 0.5)
    keys = np.cumsum(steps) % len(_KEY_NAMES)
    return int(keys[segment]), int(keys[segment + 1])


def outline_at(params: CandleParams, seeds: Seeds, index: float) -> np.ndarray:
    """The flame's local outline (unit height) at frame `index`: in-between plus flicker."""
    segment = int(np.floor(index / params.period))
    progress = float(ease("smooth", index / params.period - segment))
    keys = key_shapes()
    first, second = key_sequence(seeds.child("keys"), segment)
    shape = pcli(keys[first], keys[second], progress, anchor=_SIDE)
    shape[-1] = shape[0]
    stretch = 1 + 0.14 * params.flicker * seeds.noise(0, index / 2.5, _FlameStream.STRETCH)
    flick = 0.07 * params.flicker * seeds.noise(0, index / 2.5, _FlameStream.FLICK)
    shape = shape * np.array([1.0, stretch])
    rise = np.clip(shape[:, 1] / max(shape[:, 1].max(), 1e-9), 0, 1)
    shape[:, 0] += flick * rise ** 2
    return shape


def _place(local: np.ndarray, base: np.ndarray, size: float, wind: float) -> np.ndarray:
    bent = bend(local * size, wind, size)
    return np.stack([base[0] + bent[..., 0], base[1] - bent[..., 1]], -1)


def _closed_path(name: str, points: np.ndarray, paint) -> Path:
    vertices, codes = cubic_subpaths(catmull_rom_beziers(points), closed=True)
    return Path(name, vertices, codes, paint)


def _flame_group(params: CandleParams, local: np.ndarray, base, size: float) -> Group:
    outer = _place(local, base, size, params.wind)
    centre = _place(np.array([[0.0, 0.3]]), base, size, params.wind)[0]
    outer_paint = RadialGradient(tuple(centre), 0.85 * size, (
        (0.0, params.core), (0.35, params.core.mix(params.flame, 0.6)), (0.7, params.flame),
        (1.0, params.flame.mix(Color(0.85, 0.25, 0.05), 0.6))))
    # The core: the same outline shrunk toward a point low in the flame.
    anchor = np.array([0.0, 0.12])
    inner = _place(anchor + (local - anchor) * np.array([0.5, 0.55]), base, size, params.wind)
    blue = Color(0.25, 0.45, 0.95, 0.85)
    base_points = _place(anchor + (local - anchor) * np.array([0.55, 0.2]) - np.array([0.0, 0.02]), base, size,
                         params.wind)
    wick = _place(np.array([[0.0, -0.08], [0.01, 0.05], [0.035, 0.14]]), base, size, params.wind)
    wick_beziers = catmull_rom_beziers(wick)
    vertices, codes = cubic_subpaths(wick_beziers[None])
    return Group("flame", (
        _closed_path("outer", outer, outer_paint),
        _closed_path("blue-base", base_points, blue),
        _closed_path("core", inner, params.core.with_alpha(0.95)),
        Path("wick", vertices, codes, None, Stroke(Color(0.12, 0.08, 0.06), max(1.0, 0.035 * size), cap="round")),
    ))


def _glow_group(params: CandleParams, seeds: Seeds, base, size: float, index: float) -> Group:
    if params.glow <= 0:
        return Group("glow")
    noise = seeds.noise(0, index / 2.5, _GlowStream.FLICKER)
    strength = float(np.clip(params.glow * (1 + 0.25 * params.flicker * noise), 0, 1))
    centre = _place(np.array([[0.0, 0.45]]), base, size, 0.5 * params.wind)[0]
    color = params.glow_color
    # One gradient circle: a bright aura near the flame fading into a wide warm halo
    # (two overlapping gradients would cost twice the raster time for the same look).
    radius = 2.4 * size
    paint = RadialGradient(tuple(centre), radius, (
        (0.0, color.mix(params.core, 0.5).with_alpha(0.62 * strength)), (0.16, color.with_alpha(0.36 * strength)),
        (0.4, color.with_alpha(0.14 * strength)), (1.0, color.with_alpha(0.0))))
    vertices, codes = cubic_subpaths(ellipse_beziers(centre[None], radius, radius), closed=True)
    return Group("glow", (Path("halo", vertices, codes, paint),))


def _debug(local: np.ndarray, base, size: float, wind: float, ctx: FrameContext) -> Group:
    points = _place(local, base, size, wind)
    width = max(0.7, 0.0025 * ctx.size)
    return Group("debug", (Dots("outline-points", points, 2 * width, Color(1, 1, 1, 1)),
                           Dots("anchor", points[[_SIDE]], 4 * width, Color(0.3, 0.9, 1.0, 1.0))))


def cost(params: CandleParams, ctx: FrameContext) -> float:
    """Elements of a frame: four fixed outlines and the glow, a circle 2.4 flame heights wide."""
    size = params.size
    return 220 + _cost.painted(1, (4.8 * size) ** 2, ctx) + _cost.painted(3, 0.2 * size * size, ctx)


@register("candle", CandleParams, parts=("glow", "flame"), background="#14121c",
          environment={"wind": lambda env: 0.5 * env.wind}, cost=cost, cost_drivers=("size",))
def draw(params: CandleParams, ctx: FrameContext) -> list[Group]:
    """Candle flame: three key shapes in slow in-betweens, flicker, a draught, a glow."""
    seeds = ctx.seeds.child("candle")
    base, size = np.array(params.base, float), float(params.size)
    local = outline_at(params, seeds, float(ctx.index))
    groups = [_glow_group(params, seeds.child("glow"), base, size, float(ctx.index)),
              _flame_group(params, local, base, size)]
    if ctx.debug:
        groups.append(_debug(local, base, size, params.wind, ctx))
    return groups
