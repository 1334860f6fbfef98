"""Smoke skein: a cigarette's thread of smoke, steam from a cup.

Drawing steps: a wavy skeleton rising from the source (vecfx.effects._smoke) → break the
line where it crosses its own vertical axis above `break_height` (SmkRH) → open a gap at
each break, wider the higher it is → give each piece a width that tapers up the column
and swells in the middle of the piece → shade from the background colour at the source
to light grey at the top. Group `skein`, children `piece-K`, each one closed outline. The
model, its rules and the source's names: docs/models.md, section "smoke-skein".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import Color, Dots, Group, LinearGradient, Path, Stroke, cubic_subpaths, polyline
from ..geometry import catmull_rom_beziers
from ..params import color, derived, frame, interval, number, point
from . import _cost
from ._smoke import SmokeSkeleton, smoke_skeleton, validate_frequency
from .base import FrameContext, register

_SAMPLES = 12          # outline samples per side of a piece


@dataclass(frozen=True)
class SmokeSkeinParams:
    """A cigarette's skein of smoke or steam from a cup: a wavy thread breaking into pieces."""

    source: tuple = point((frame(0.5, "width"), frame(0.86, "height")), "where the smoke leaves the cigarette or cup")
    height: float = number(frame(0.72, "height"), "column height H", 0, 1e6, low_open=True, units="px")
    width: float = number(derived(lambda params, _: 0.08 * params.height, "0.08 x height"),
                          "skein width at the source, SmkW(0)", 0, 1e6, low_open=True, units="px")
    amplitude: tuple = interval((0.012, 0.13), "wave amplitude SmkAM at the source and at the top, share "
                                "of H (grows with height)", 0, 1)
    frequency: tuple = interval((1.0, 2.8), "waves per column height at the source and at the top (grows "
                                "with height)", 0, 50)
    speed: float = number(derived(lambda params, _: params.height / 90.0, "height / 90"),
                          "crest rise speed at the source, per frame", 0, 1e6, low_open=True, units="px/frame")
    break_height: float = number(0.3, "SmkRH: breaks only above this share of H", 0, 1)
    gap: float = number(1.4, "C_w: gap growth, GapS = C_w SmkAM(u) (u - SmkRH) / H", 0, 20)
    variation: float = number(0.3, "slow noise on the amplitude, so no wave period repeats", 0, 0.9)
    wind: float = number(0.0, "wind bend Δθ, radians; + bends the column toward +x with height (fire's "
                         "formula; follows the environment's wind)", -0.6, 0.6, units="rad")
    color: Color = color("#d6d6d6", "smoke colour at the top (light grey)")

    def __post_init__(self):
        validate_frequency(self.frequency)


@dataclass(frozen=True)
class Piece:
    ident: int
    low: float       # u range of the piece
    high: float


def _column(params: SmokeSkeinParams, ctx: FrameContext) -> SmokeSkeleton:
    return smoke_skeleton(params.source, params.height, params.amplitude, params.frequency, params.speed,
                          params.variation, ctx.seeds.child("smoke-skein", "skeleton"), params.wind)


def gap_lengths(params: SmokeSkeinParams, column: SmokeSkeleton, u: np.ndarray, t: float) -> np.ndarray:
    """GapS_i at break heights u (see the module doc)."""
    rest = params.break_height * column.height
    return params.gap * column.amplitude_at(u, t) * np.maximum(u - rest, 0.0) / column.height


def pieces(params: SmokeSkeinParams, column: SmokeSkeleton, t: float) -> list[Piece]:
    """The skein's pieces from the source to the top, split by gaps at the break points."""
    rest = params.break_height * column.height
    numbers, heights = column.crossings(t, rest, column.height)
    gaps = gap_lengths(params, column, heights, t)
    starts = np.r_[0.0, heights + gaps / 2]
    ends = np.r_[heights - gaps / 2, column.height]
    # The lowest piece is named after the crossing below it, like the others: n_first - 1.
    crossing = np.r_[int(np.floor(column.phase(rest, t) / np.pi)), numbers]
    # Crossing numbers fall as new ones enter at the bottom; K counts up from the top piece at frame 0.
    first = int(np.ceil(column.phase(column.height, 0.0) / np.pi))
    return [Piece(int(first - n), float(a), float(b)) for n, a, b in zip(crossing, starts, ends) if b - a > 1e-6]


def skein_width(params: SmokeSkeinParams, column: SmokeSkeleton, u) -> np.ndarray:
    """SmkW(u): linear, decreasing to 0 at the top."""
    return params.width * np.clip(1 - np.asarray(u) / column.height, 0, 1)


def piece_outlines(params: SmokeSkeinParams, column: SmokeSkeleton, parts: list[Piece], t: float):
    """(P, 2 S + 2, 2) closed outlines of the pieces: bottom tip, left side, top tip, right side."""
    s = (np.arange(_SAMPLES) + 0.5) / _SAMPLES
    low = np.array([p.low for p in parts])[:, None]
    high = np.array([p.high for p in parts])[:, None]
    u = low + (high - low) * s
    centre = column.points(u, t)
    step = 1e-3 * column.height
    slope = (column.lateral(u + step, t) - column.lateral(u - step, t)) / (2 * step)
    # Screen tangent of the rising line is (slope, -1); its left normal is (-1, -slope) normalised.
    normal = np.stack([np.ones_like(slope), slope], -1) / np.sqrt(1 + slope ** 2)[..., None]
    widths = skein_width(params, column, u) * np.sin(np.pi * s) ** 0.6
    left = centre - normal * (widths / 2)[..., None]
    right = centre + normal * (widths / 2)[..., None]
    bottom = column.points(low, t)
    top = column.points(high, t)
    return np.concatenate([bottom, left, top, right[:, ::-1]], axis=1)


def _gradient(params: SmokeSkeinParams, column: SmokeSkeleton, background: Color | None) -> LinearGradient:
    # Without a scene background the smoke fades in from transparent.
    bottom = params.color.with_alpha(0.0) if background is None else background
    return LinearGradient((column.x0, column.y0), (column.x0, column.y0 - column.height),
                          ((0.0, bottom), (0.45, bottom.mix(params.color, 0.7)), (1.0, params.color)))


def _debug(column: SmokeSkeleton, params: SmokeSkeinParams, t: float, size: float) -> Group:
    u = np.linspace(0, column.height, 96)
    axis = polyline([[column.x0, column.y0], [column.x0, column.y0 - column.height]])
    rest = params.break_height * column.height
    _, breaks = column.crossings(t, rest, column.height)
    width = max(0.7, 0.0025 * size)
    return Group("debug", (
        Path("axis", *axis, None, Stroke(Color(0.3, 0.9, 1.0, 0.8), width, dash=(4 * width, 3 * width))),
        Path("skeleton", *polyline(column.points(u, t)), None, Stroke(Color(1, 0.4, 0.3, 0.9), width)),
        Path("break-height", *polyline([[column.x0 - 0.2 * column.height, column.y0 - rest],
                                        [column.x0 + 0.2 * column.height, column.y0 - rest]]), None,
             Stroke(Color(0.3, 0.9, 1.0, 0.8), width)),
        Dots("break-points", column.points(breaks, t), 3 * width, Color(1, 1, 0.3, 1)),
    ))


def cost(params: SmokeSkeinParams, ctx: FrameContext) -> float:
    """Elements of a frame: a piece per axis crossing above the break height, each a closed
    outline of 2 _SAMPLES + 2 points."""
    pieces = sum(params.frequency) + 3
    return pieces * (6 * _SAMPLES + 8 + _cost.NODE) + _cost.painted(1, params.width * params.height, ctx)


@register("smoke-skein", SmokeSkeinParams, parts=("skein",), background="#1d2230",
          environment={"wind": lambda env: env.wind}, cost=cost, cost_drivers=("frequency", "width", "height"))
def draw(params: SmokeSkeinParams, ctx: FrameContext) -> list[Group]:
    """A cigarette's skein of smoke or steam from a cup: a wavy thread breaking into pieces."""
    column = _column(params, ctx)
    t = float(ctx.index)
    parts = pieces(params, column, t)
    paint = _gradient(params, column, ctx.background)
    children = []
    if parts:
        outlines = piece_outlines(params, column, parts, t)
        vertices, codes = cubic_subpaths(catmull_rom_beziers(outlines, closed=True), closed=True)
        per_piece = len(codes) // len(parts)
        children = [Path(f"piece-{piece.ident}", vertices[i * per_piece:(i + 1) * per_piece],
                         codes[i * per_piece:(i + 1) * per_piece], paint) for i, piece in enumerate(parts)]
    groups = [Group("skein", tuple(children))]
    if ctx.debug:
        groups.append(_debug(column, params, t, ctx.size))
    return groups
