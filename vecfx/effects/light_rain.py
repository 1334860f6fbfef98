"""Light rain: random doping of cels with dry-brush strokes.

Drawing step, as an animator draws it: on each cel, a scatter of short, slightly bent
strokes with a dry brush (the spray brush of `vecfx.brush`, leaf width profile, one of
three tints each). Nothing travels: every frame is a new, independent random cel, and
the eye reads the flicker of strokes as drizzle. Group `strokes` (`spray`). The model,
its rules and the source's names: docs/models.md, section "light-rain".
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..brush import Brush, Spray, leaf, skeletons, spray_dots
from ..display import LINE, MOVE, Color, Dots, Group, Path, Stroke
from ..params import color as color_param, frame, number
from . import _cost
from .base import FrameContext, register

_GUIDES = 20
_TINTS = 3


class _StrokeStream(IntEnum):
    """Per-stroke draws on a cel's node."""

    X = 0            # where its centre lies
    Y = 1
    ANGLE = 2
    LENGTH = 3
    BEND = 4
    TINT = 5


@dataclass(frozen=True)
class LightRainParams:
    """Light rain: every frame a new cel of slightly bent dry-brush strokes."""

    angle: float = number(0.15, "mean tilt of the strokes from vertical, radians; + falls toward +x", -1.2, 1.2,
                          units="rad")
    angle_jitter: float = number(0.06, "tilt jitter: angle + rnd() * this", 0, 0.6, units="rad")
    length: float = number(frame(0.11, "height"), "mean stroke length", 0, 1e6, low_open=True, units="px")
    length_jitter: float = number(0.35, "length jitter, share of the length: length * (1 + rnd() * this)", 0, 0.9)
    density: float = number(40, "mean strokes per frame, per square of frame height (a 16:9 frame shows 1.78 "
                            "times as many); the count is drawn anew every frame", 0, 5000)
    width: float = number(frame(0.01, "height"), "stroke width where widest (leaf profile)", 0, 1e6, low_open=True,
                          units="px")
    bend: float = number(0.05, "sideways bow of the skeleton's middle, share of the length", 0, 0.4)
    dots: float = number(9, "spray dots per footprint where the stroke is widest (density follows the width)",
                         0.5, 60)
    dot_size: float = number(frame(0.0017, "height"), "spray dot radius", 0, 1e6, low_open=True, units="px")
    color: Color = color_param("#d3e0eee6", "nearest strokes")
    far_color: Color = color_param("#8da0b78c", "farthest strokes (each stroke takes one of three tints between)")
    variance: float = number(0.0, "colour variance of each spray dot (a value and warm/cool shift; each "
                             "distinct colour is one more batch to draw, up to 45)", 0, 0.5)


@dataclass(frozen=True)
class Strokes:
    """One cel's strokes: skeletons and the attributes along them."""

    skeletons: np.ndarray    # (B, G, 2) guiding points
    widths: np.ndarray       # (B, G) half-width on each side
    density: np.ndarray      # (B, G) spray dots per footprint
    tints: np.ndarray        # (B, 4) RGBA
    angles: np.ndarray       # (B,) tilt from vertical
    lengths: np.ndarray      # (B,)


def _mean_count(params: LightRainParams, ctx: FrameContext) -> float:
    """Mean strokes per cel: `density` per square of frame height over the grown frame."""
    grown = np.array([ctx.width, ctx.height]) + params.length
    return params.density * ctx.width / ctx.height * (grown[0] * grown[1]) / (ctx.width * ctx.height)


def rain_strokes(params: LightRainParams, ctx: FrameContext) -> Strokes:
    """The strokes of cel ctx.index (independent of every other frame)."""
    seeds = ctx.seeds.child("light-rain", "cel", ctx.index)
    mean_length = params.length
    grown = np.array([ctx.width, ctx.height]) + mean_length
    ids = np.arange(seeds.rng().poisson(_mean_count(params, ctx)))
    centres = (np.stack([seeds.uniform(ids, _StrokeStream.X), seeds.uniform(ids, _StrokeStream.Y)], axis=-1) * grown
               - mean_length / 2)
    angles = params.angle + params.angle_jitter * seeds.rnd(ids, _StrokeStream.ANGLE)
    lengths = mean_length * (1.0 + params.length_jitter * seeds.rnd(ids, _StrokeStream.LENGTH))
    down = np.stack([np.sin(angles), np.cos(angles)], axis=-1)
    across = np.stack([down[:, 1], -down[:, 0]], axis=-1)
    half = (0.5 * lengths)[:, None] * down
    middle = centres + (params.bend * lengths * seeds.rnd(ids, _StrokeStream.BEND))[:, None] * across
    control = np.stack([centres - half, middle, centres + half], axis=1)
    # An empty cel is valid (density 0, or a Poisson zero); the spline code needs strokes.
    skeleton = skeletons(control, _GUIDES) if len(ids) else np.zeros((0, _GUIDES, 2))
    profile = leaf(np.linspace(0.0, 1.0, _GUIDES))[None, :]
    width = params.width
    tint = np.floor(seeds.uniform(ids, _StrokeStream.TINT) * _TINTS) / (_TINTS - 1)
    far, near = np.array(params.far_color.rgba), np.array(params.color.rgba)
    tints = far + (near - far) * tint[:, None]
    return Strokes(skeleton, np.broadcast_to(0.5 * width * profile, skeleton.shape[:2]),
                   np.broadcast_to(params.dots * profile, skeleton.shape[:2]), tints, angles, lengths)


def rain_spray(params: LightRainParams, ctx: FrameContext, strokes: Strokes) -> Spray:
    """The strokes skinned with the dry spray brush: every dot of the cel in one batch."""
    dot = params.dot_size
    brush = Brush(footprint="circle", spray="gradient", dot=dot, dot_jitter=0.35, variance=params.variance)
    return spray_dots(strokes.skeletons, strokes.widths, strokes.widths, strokes.density,
                      ctx.seeds.child("light-rain", "spray", ctx.index), colors=strokes.tints[:, None, :],
                      brush=brush)


def _debug_group(strokes: Strokes) -> Group:
    count, guides = strokes.skeletons.shape[:2]
    vertices = strokes.skeletons.reshape(-1, 2)
    codes = np.tile(np.r_[MOVE, np.full(guides - 1, LINE)].astype(np.uint8), count)
    return Group("debug", (Path("skeletons", vertices, codes, None, Stroke(Color(1, 0.4, 0.1, 0.7), 0.6)),))


def cost(params: LightRainParams, ctx: FrameContext) -> float:
    """Elements of a cel: each stroke's spray dots follow `dots` along the leaf profile."""
    per_stroke = params.dots * float(leaf(np.linspace(0.0, 1.0, _GUIDES)).sum())
    return _cost.dots(_mean_count(params, ctx) * per_stroke, params.dot_size, ctx)


@register("light-rain", LightRainParams, parts=("strokes",), background="#27313f",
          environment={"angle": lambda env: env.wind}, cost=cost,
          cost_drivers=("density", "length", "dots", "dot_size"))
def draw(params: LightRainParams, ctx: FrameContext) -> list[Group]:
    """Light rain: every frame a new cel of slightly bent dry-brush strokes."""
    strokes = rain_strokes(params, ctx)
    spray = rain_spray(params, ctx, strokes)
    parts = [Group("strokes", (Dots("spray", spray.centers, spray.radii, spray.colors),))]
    if ctx.debug:
        parts.append(_debug_group(strokes))
    return parts
