"""Brush colour: palettes with weights, quantised colour variance, painterly lighting.

Colours here are (..., 4) RGBA float arrays. Variance is applied as a value shift (all
channels together) plus a smaller warm/cool shift (red up and blue down, or the reverse),
each quantised to a few levels: a painter mixes a handful of tints, not a continuum, and
a handful of distinct colours keeps the display list compact (backends draw one batch
per distinct dot colour, and paths sharing a colour merge into one node).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from ..control import Seeds
from ..display import Color

VALUE_LEVELS = 5
WARMTH_LEVELS = 3
WARMTH_SHARE = 0.5      # warm/cool shift as a share of the value variance


class _VariationStream(IntEnum):
    """`vary_seeded`'s draws: variation v draws on VALUE + 2 v and WARMTH + 2 v."""

    VALUE = 101
    WARMTH = 102


# Frozen at 2, not len(_VariationStream): a new member must not move every variation's streams.
_STREAMS_PER_VARIATION = 2


def rgba(color) -> np.ndarray:
    """(4,) or (N, 4) RGBA floats from a Color, a colour string or an array."""
    if isinstance(color, (Color, str)):
        return np.array(Color.parse(color).rgba, dtype=np.float64)
    array = np.asarray(color, dtype=np.float64)
    if array.shape[-1] == 3:
        array = np.concatenate([array, np.ones(array.shape[:-1] + (1,))], axis=-1)
    return array


def quantise(draws, levels: int) -> np.ndarray:
    """Draws in [-1, 1] snapped to `levels` evenly spaced values (levels >= 2)."""
    half = (levels - 1) / 2.0
    return np.round(np.asarray(draws) * half) / half


def vary(colors, value_draws, warmth_draws, variance: float | np.ndarray, value_levels: int = VALUE_LEVELS,
         warmth_levels: int = WARMTH_LEVELS) -> np.ndarray:
    """Colours jittered by `variance`: value + warm/cool shifts from draws in [-1, 1]
    (warmth_levels = 1: no warm/cool shift)."""
    value = quantise(value_draws, value_levels) * variance
    warmth = (quantise(warmth_draws, warmth_levels) if warmth_levels > 1 else 0.0) * variance * WARMTH_SHARE
    return shifted(colors, value, warmth)


def shifted(colors, value, warmth) -> np.ndarray:
    """Colours moved by value shifts (all channels) and warm/cool shifts (red up, blue
    down), clipped."""
    colors = np.array(rgba(colors), dtype=np.float64, copy=True)
    colors[..., :3] += value[..., None]
    colors[..., 0] += warmth
    colors[..., 2] -= warmth
    colors[..., :3] = np.clip(colors[..., :3], 0.0, 1.0)
    return colors


def vary_seeded(colors, seeds: Seeds, ids, variance: float | np.ndarray, stream: int = 0,
                value_levels: int = VALUE_LEVELS, warmth_levels: int = WARMTH_LEVELS) -> np.ndarray:
    """`vary` with draws keyed by element ids (one colour per id); `stream` numbers the
    variation, so that one node can hold several (each takes two streams)."""
    return vary(colors, *variation_draws(seeds, ids, stream), variance, value_levels, warmth_levels)


def variation_draws(seeds: Seeds, ids, stream: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The (value, warmth) draws `vary_seeded` gives `vary` (to keep them where the
    colours they vary change from frame to frame)."""
    ids = np.asarray(ids, dtype=np.int64)
    offset = _STREAMS_PER_VARIATION * stream
    return seeds.rnd(ids, _VariationStream.VALUE + offset), seeds.rnd(ids, _VariationStream.WARMTH + offset)


def choose(palettes, weights, draws) -> np.ndarray:
    """One colour per draw from per-element palettes: palettes (N, K, 4), weights (N, K),
    draws (N,) uniform in [0, 1). Weights need not sum to 1."""
    palettes = np.asarray(palettes, dtype=np.float64)
    weights = np.asarray(weights, dtype=np.float64)
    cumulative = np.cumsum(weights, axis=-1)
    target = np.asarray(draws)[..., None] * cumulative[..., -1:]
    index = np.minimum((cumulative <= target).sum(axis=-1), palettes.shape[-2] - 1)
    return np.take_along_axis(palettes, index[..., None, None], axis=-2)[..., 0, :]


def darker(colors, amount: float) -> np.ndarray:
    """Colours pushed toward a deeper, slightly cooler tone of themselves (boundary lines)."""
    colors = np.array(rgba(colors), dtype=np.float64, copy=True)
    rgb = colors[..., :3]
    deep = rgb * rgb * np.array([0.92, 0.95, 1.08])      # squaring deepens saturation too
    colors[..., :3] = np.clip(rgb + (deep - rgb) * amount * 1.6 - 0.04 * amount, 0.0, 1.0)
    return colors


def light(colors, ndotl, *, pivot: float, contrast: float, light_color, shadow_color,
          depth=0.0, depth_color=None, depth_amount: float = 0.0, levels: int | None = None) -> np.ndarray:
    """Painterly lighting (docs/models.md, "Painterly colour and lighting"): colour from N·L
    with exaggerated shifts.

    The source's colour = k_cb (N·L) + jitter + depth colour is painterly, not physical.
    shift = contrast * (N·L - pivot), clipped to [-1, 1], where `pivot` is the N·L at
    which the base colour shows unchanged. A lit face (shift > 0) moves toward its
    light tone — the base brightened two thirds of the way toward the warm
    `light_color`; a shaded face (shift < 0) toward its shadow tone — the base at half
    value, half mixed with the cool `shadow_color` — so value *and* hue shift, as
    painters exaggerate both, while the local colour still reads. `depth` in [0, 1]
    (0 = near) then mixes in `depth_color` by depth * depth_amount (aerial
    perspective). `levels` quantises the shift to that many steps per unit (a painter's
    few mixed tones; fewer distinct colours to draw).
    """
    colors = np.array(rgba(colors), dtype=np.float64, copy=True)
    rgb = colors[..., :3]
    shift = np.clip(contrast * (np.asarray(ndotl, dtype=np.float64) - pivot), -1.0, 1.0)[..., None]
    if levels:
        shift = np.round(shift * levels) / levels
    lit_tone = rgb + (rgba(light_color)[:3] - rgb) * (2.0 / 3.0)
    shadow_tone = 0.5 * (0.5 * rgb) + 0.5 * rgba(shadow_color)[:3]
    rgb = rgb + (np.where(shift > 0, lit_tone, shadow_tone) - rgb) * np.abs(shift)
    if depth_color is not None and depth_amount > 0:
        mix = np.clip(np.asarray(depth, dtype=np.float64) * depth_amount, 0.0, 1.0)[..., None]
        rgb = rgb + (rgba(depth_color)[:3] - rgb) * mix
    colors[..., :3] = np.clip(rgb, 0.0, 1.0)
    return colors


def to_color(rgba_row) -> Color:
    return Color(*np.clip(np.asarray(rgba_row, dtype=np.float64), 0.0, 1.0).tolist())


def snap(colors, step: float = 1.0 / 48.0) -> np.ndarray:
    """RGB rounded to multiples of `step` (alpha kept): colours closer than the eye can tell
    become equal, so backends draw one batch for them."""
    colors = np.array(rgba(colors), dtype=np.float64, copy=True)
    colors[..., :3] = np.clip(np.round(colors[..., :3] / step) * step, 0.0, 1.0)
    return colors
