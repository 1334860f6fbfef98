"""Smoke skein: a cigarette's thread of smoke, steam from a cup.

Drawing steps: a wavy skeleton rising from the source (vecfx.effects._smoke) → break the
line where it crosses its own vertical axis above `break_height` (SmkRH) → open a gap at
each break, wider the higher it is → give each piece a width that tapers up the column
and swells in the middle of the piece → fade from transparent at the source to light grey
at the top. Group `skein`, children `piece-K`, each one closed outline. The model, its
rules and the source's names: docs/models.md, section "smoke-skein".

- Transparency: the source paints the bottom in the background colour so that it looks
  transparent; over props that paints an opaque ribbon, so the gradient fades the smoke's
  own colour by opacity instead: alpha 0 at the source, 0.7 at 45% of H, 1 at the top.
- Opening a break: a crossing that has just risen past SmkRH does not cut the thread at
  once. For `opening` frames after it passes SmkRH (at most the π / ω frames between two
  such births, so one break opens at a time) its openness o grows linearly from 0 to 1,
  and the width along the thread is (1 - o) × the profile without that break + o × the
  profile with it: the neck at the break narrows from the full thread to nothing, then the
  two pieces part. Until o reaches 1 the pieces on both sides are one outline, named after
  the upper (older) piece.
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
    color: Color = color("#d6d6d6", "smoke colour at the top (light grey); it fades to transparent at the source")
    opening: float = number(8.0, "frames a new break takes to pinch the thread through before the pieces part "
                            "(at most the frames between two breaks)", 0, 1000, units="frames")

    def __post_init__(self):
        validate_frequency(self.frequency)


@dataclass(frozen=True)
class Piece:
    """One outline of the skein: spans of the thread (u ranges) between gaps, bottom to
    top. A piece of several spans holds a break that is still opening (`neck`, its
    openness o in [0, 1)); the pieces of open breaks have one span."""

    ident: int
    spans: tuple        # ((low, high), ...) in u
    neck: float = 1.0

    @property
    def low(self) -> float:
        return self.spans[0][0]

    @property
    def high(self) -> float:
        return self.spans[-1][1]


def _column(params: SmokeSkeinParams, ctx: FrameContext) -> SmokeSkeleton:
    return smoke_skeleton(params.source, params.height, params.amplitude, params.frequency, params.speed,
                          params.variation, ctx.seeds.child("smoke-skein", "skeleton"), params.wind)


def gap_lengths(params: SmokeSkeinParams, column: SmokeSkeleton, u: np.ndarray, t: float) -> np.ndarray:
    """GapS_i at break heights u (see the module doc)."""
    rest = params.break_height * column.height
    return params.gap * column.amplitude_at(u, t) * np.maximum(u - rest, 0.0) / column.height


def openness(params: SmokeSkeinParams, column: SmokeSkeleton, numbers: np.ndarray, t: float) -> np.ndarray:
    """How far the breaks of crossings `numbers` have opened, 0 to 1: crossing n passed
    SmkRH (phase n π there) (n π - phase(SmkRH, t)) / ω frames ago."""
    rest = params.break_height * column.height
    age = (numbers * np.pi - column.phase(rest, t)) / column.omega
    frames = min(params.opening, np.pi / column.omega)
    if frames <= 0:
        return np.ones(len(numbers))
    return np.clip(age / frames, 0.0, 1.0)


def pieces(params: SmokeSkeinParams, column: SmokeSkeleton, t: float) -> list[Piece]:
    """The skein's pieces from the source to the top, split by gaps at the break points."""
    rest = params.break_height * column.height
    numbers, heights = column.crossings(t, rest, column.height)
    gaps = gap_lengths(params, column, heights, t)
    opened = openness(params, column, numbers, t)
    starts = np.r_[0.0, heights + gaps / 2]
    ends = np.r_[heights - gaps / 2, column.height]
    # The lowest piece is named after the crossing below it, like the others: n_first - 1.
    crossing = np.r_[int(np.floor(column.phase(rest, t) / np.pi)), numbers]
    # Crossing numbers fall as new ones enter at the bottom; K counts up from the top piece at frame 0.
    first = int(np.ceil(column.phase(column.height, 0.0) / np.pi))
    result: list[Piece] = []
    for index, (n, a, b) in enumerate(zip(crossing, starts, ends)):
        if result and opened[index - 1] < 1.0:
            # The break below is still opening: this span joins the piece below, which takes its
            # name. A span that wide gaps have closed up (b <= a) would fold the outline back.
            below = result.pop()
            span = ((float(a), float(b)),) if b - a > 1e-6 else ()
            result.append(Piece(int(first - n), below.spans + span, float(opened[index - 1])))
        else:
            result.append(Piece(int(first - n), ((float(a), float(b)),)))
    return [piece for piece in result if piece.high - piece.low > 1e-6]


def skein_width(params: SmokeSkeinParams, column: SmokeSkeleton, u) -> np.ndarray:
    """SmkW(u): linear, decreasing to 0 at the top."""
    return params.width * np.clip(1 - np.asarray(u) / column.height, 0, 1)


def _bump(u: np.ndarray, low: float, high: float) -> np.ndarray:
    """A piece's swell sin(pi s)^0.6 over [low, high], 0 outside."""
    s = np.clip((u - low) / max(high - low, 1e-9), 0.0, 1.0)
    return np.sin(np.pi * s) ** 0.6


def _span_heights(piece: Piece) -> np.ndarray:
    """Sample heights of a piece: _SAMPLES per span, and one at the middle of each gap."""
    s = (np.arange(_SAMPLES) + 0.5) / _SAMPLES
    heights = [low + (high - low) * s for low, high in piece.spans]
    middles = [np.array([0.5 * (below[1] + above[0])]) for below, above in zip(piece.spans[:-1], piece.spans[1:])]
    joined = [heights[0]]
    for middle, span in zip(middles, heights[1:]):
        joined += [middle, span]
    return np.concatenate(joined)


def _profile(piece: Piece, u: np.ndarray) -> np.ndarray:
    """The swell along a piece: one bump per span once its break has opened, blended with one
    bump over the whole piece while the break opens."""
    parted = np.sum([_bump(u, low, high) for low, high in piece.spans], axis=0)
    if len(piece.spans) == 1:
        return parted
    return (1.0 - piece.neck) * _bump(u, piece.low, piece.high) + piece.neck * parted


def piece_outlines(params: SmokeSkeinParams, column: SmokeSkeleton, pieces: list[Piece], t: float) -> list[np.ndarray]:
    """Each piece's (2 N + 2, 2) closed outline sampled at N heights: bottom tip, left side,
    top tip, right side; the column is evaluated once at every piece's heights."""
    heights = [_span_heights(piece) for piece in pieces]
    tips = np.array([[piece.low, piece.high] for piece in pieces]).reshape(-1)
    u = np.concatenate(heights + [tips])
    centre = column.points(u, t)
    step = 1e-3 * column.height
    slope = (column.lateral(u + step, t) - column.lateral(u - step, t)) / (2 * step)
    # Screen tangent of the rising line is (slope, -1); its left normal is (-1, -slope) normalised.
    normal = np.stack([np.ones_like(slope), slope], -1) / np.sqrt(1 + slope ** 2)[..., None]
    half = skein_width(params, column, u) / 2
    outlines, start = [], 0
    for index, (piece, sampled) in enumerate(zip(pieces, heights)):
        at = slice(start, start + len(sampled))
        widths = (half[at] * _profile(piece, sampled))[..., None]
        left, right = centre[at] - normal[at] * widths, centre[at] + normal[at] * widths
        tip = len(u) - 2 * len(pieces) + 2 * index
        outlines.append(np.concatenate([centre[tip:tip + 1], left, centre[tip + 1:tip + 2], right[::-1]]))
        start += len(sampled)
    return outlines


def _gradient(params: SmokeSkeinParams, column: SmokeSkeleton) -> LinearGradient:
    bottom = params.color.with_alpha(0.0)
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
    paint = _gradient(params, column)
    outlines = piece_outlines(params, column, parts, t) if parts else []
    # Outlines of one length are splined in one call.
    beziers: dict[int, np.ndarray] = {}
    for length in {len(outline) for outline in outlines}:
        same = [index for index, outline in enumerate(outlines) if len(outline) == length]
        for index, segments in zip(same, catmull_rom_beziers(np.stack([outlines[i] for i in same]), closed=True)):
            beziers[index] = segments
    children = []
    for index, piece in enumerate(parts):
        vertices, codes = cubic_subpaths(beziers[index], closed=True)
        children.append(Path(f"piece-{piece.ident}", vertices, codes, paint))
    groups = [Group("skein", tuple(children))]
    if ctx.debug:
        groups.append(_debug(column, params, t, ctx.size))
    return groups
