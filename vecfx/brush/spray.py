"""Skeletal spray brush (docs/models.md, "The skeletal spray brush"), batched over many strokes.

A stroke is a skeleton — the interpolating spline through a few control points, sampled
at GdN guiding points evenly spaced by arc length, so the driving parameter s of guide i
is i / (GdN - 1) — plus attributes along s: half-widths left and right of the skeleton,
density (spray points per footprint) and colour. Every function takes a batch
(B, G, 2) of skeletons with the same number of guides and works in one numpy pass.

Solid look: `stroke_outline` — the footprints' envelope as one closed outline per
stroke: the left and right offset points P ± n w are joined by interpolating splines
(exact Bézier segments, resolution independent) and closed by caps matching the
footprint, round for a circle (two quarter-ellipse arcs reaching (wl + wr) / 2 beyond
the end), flat for a rectangle. A closed skeleton (a ring) gives two subpaths, outer
and inner offset running opposite ways, so the nonzero fill paints the ring.

Dry look: `spray_dots` — BD(s_i) dots in the footprint at every guide (stochastic
rounding of fractional densities), all strokes' dots in one array. Choices the source
leaves open, made here:
- a circle footprint of a stroke with half-widths wl, wr is the disc of radius
  (wl + wr) / 2 centred (wl - wr) / 2 left of the skeleton, stretched along the skeleton
  to at least half the guide spacing so that footprints overlap and leave no gaps; a
  rectangle footprint spans [-wr, wl] across and exactly one guide spacing along, so
  rectangles tile the band and the stroke ends square;
- a dot's along-offset moves it along the skeleton (interpolated between guides, and
  past the ends along the end tangents for circles), so dots follow a bend instead of
  flying off on the tangent; its across-offset uses the half-widths *there*, so the
  spray envelope follows BW(s) between guides;
- "gradient" spray is denser at the centre with density ∝ 1 - r² (the Epanechnikov
  profile; inverse-CDF sampled, radially for circles and across for rectangles);
- colour along s (BC(s)): palettes and weights may be given per guide; a dot picks from
  the palette and weights interpolated at its own s (clamped to the stroke's ends).

Colour along s on a solid outline: `band_beziers` cuts the outline into bands between
guides (side segments of the outline, closed by straight lines across the stroke), so a
stroke can be painted as bands of the colours along it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds
from ..display import cubic_subpaths
from ..geometry import KAPPA, catmull_rom_beziers, spline_points
from . import shading
from .boil import Boil, boil_seeds
from .keys import combine

FOOTPRINTS = ("circle", "rect")
SPRAYS = ("uniform", "gradient")
MODES = ("solid", "spray", "wet")
_EPSILON = 1e-9


class _DotStream(IntEnum):
    """Spray draws on the spray node: per footprint (stroke, guide), then per dot. A
    *_VARIATION member is a `shading.vary_seeded` variation, not a stream."""

    COUNT = 1            # stochastic rounding of the footprint's dot count
    ALONG = 2            # where in the footprint
    ACROSS = 3
    SIZE = 4
    PICK = 5             # which palette colour
    COLOR_VARIATION = 0


@dataclass(frozen=True)
class Brush:
    """How a stroke is painted, besides its width, density and colours."""

    footprint: str = "circle"     # circle | rect
    spray: str = "uniform"        # uniform | gradient: spray distribution in the footprint
    dot: float = 0.8              # spray dot radius, px
    dot_jitter: float = 0.35      # relative dot radius variance
    variance: float = 0.06        # colour variance of each dot (value shift, quantised)

    def __post_init__(self):
        if self.footprint not in FOOTPRINTS:
            raise ValueError(f"footprint: must be one of {', '.join(FOOTPRINTS)}, got {self.footprint!r}")
        if self.spray not in SPRAYS:
            raise ValueError(f"spray: must be one of {', '.join(SPRAYS)}, got {self.spray!r}")
        if not self.dot > 0:
            raise ValueError(f"dot: must be > 0 px, got {self.dot!r}")
        if not 0 <= self.dot_jitter < 1:
            raise ValueError(f"dot_jitter: must be in [0, 1), got {self.dot_jitter!r}")
        if not 0 <= self.variance <= 1:
            raise ValueError(f"variance: must be in [0, 1], got {self.variance!r}")


@dataclass(frozen=True, eq=False)
class Spray:
    """Spray dots of a batch of strokes: per dot its centre, radius, RGBA colour, the index
    of its stroke in the batch and its s along that stroke."""

    centers: np.ndarray
    radii: np.ndarray
    colors: np.ndarray
    stroke: np.ndarray
    s: np.ndarray


def skeletons(control_points, guides: int, closed: bool = False) -> np.ndarray:
    """Skeletons (B, G, 2): G guiding points evenly spaced by arc length along the spline
    through each stroke's control points. `control_points` is a (B, N, 2) array or a list
    of (N_i, 2) arrays (grouped by N internally, one spline call per group)."""
    if guides < 2:
        raise ValueError(f"guides: need at least 2 guiding points, got {guides}")
    if isinstance(control_points, np.ndarray) and control_points.ndim == 3:
        return _skeleton_batch(control_points, guides, closed)
    strokes = [np.asarray(points, dtype=np.float64) for points in control_points]
    result = np.zeros((len(strokes), guides, 2))
    for count in sorted({len(points) for points in strokes}):
        members = [i for i, points in enumerate(strokes) if len(points) == count]
        result[members] = _skeleton_batch(np.stack([strokes[i] for i in members]), guides, closed)
    return result


def _skeleton_batch(points: np.ndarray, guides: int, closed: bool) -> np.ndarray:
    if closed:
        return spline_points(points, guides + 1, closed=True)[..., :-1, :]
    return spline_points(points, guides, closed=False)


def frames(skeleton, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents and left normals (on screen, y down) at every guide, (B, G, 2) each.

    Central differences inside (periodic for closed skeletons), one-sided at open ends.
    """
    skeleton = np.asarray(skeleton, dtype=np.float64)
    if closed:
        tangents = np.roll(skeleton, -1, axis=-2) - np.roll(skeleton, 1, axis=-2)
    else:
        tangents = np.gradient(skeleton, axis=-2)
    tangents = tangents / np.maximum(np.linalg.norm(tangents, axis=-1, keepdims=True), _EPSILON)
    normals = np.stack([tangents[..., 1], -tangents[..., 0]], axis=-1)
    return tangents, normals


def _line_beziers(start, end) -> np.ndarray:
    """Straight cubic segments (..., 4, 2)."""
    return np.stack([start, start + (end - start) / 3.0, start + 2.0 * (end - start) / 3.0, end], axis=-2)


def _cap(point, direction, normal, left, right, round_cap: bool) -> np.ndarray:
    """Two segments (B, 2, 4, 2) from the left offset around `direction` to the right one."""
    left, right = left[:, None], right[:, None]
    start, end = point + normal * left, point - normal * right
    if not round_cap:
        return np.stack([_line_beziers(start, point), _line_beziers(point, end)], axis=1)
    reach = 0.5 * (left + right)
    tip = point + direction * reach
    first = np.stack([start, start + direction * KAPPA * reach, tip + normal * KAPPA * left, tip], axis=1)
    second = np.stack([tip, tip - normal * KAPPA * right, end + direction * KAPPA * reach, end], axis=1)
    return np.stack([first, second], axis=1)


def outline_beziers(skeleton, widths_left, widths_right, cap: str = "round",
                    closed: bool = False) -> np.ndarray:
    """Outline Bézier segments (B, S, K, 4, 2): S = 1 closed outline per open stroke (K =
    2 (G - 1) + 4), S = 2 rings (outer, inner; K = G) per closed stroke."""
    skeleton = np.asarray(skeleton, dtype=np.float64)
    left = np.broadcast_to(np.asarray(widths_left, dtype=np.float64), skeleton.shape[:-1])
    right = np.broadcast_to(np.asarray(widths_right, dtype=np.float64), skeleton.shape[:-1])
    tangents, normals = frames(skeleton, closed)
    left_side = skeleton + normals * left[..., None]
    right_side = skeleton - normals * right[..., None]
    # Both sides of every stroke in one spline batch: left, then right run backwards.
    sides = catmull_rom_beziers(np.concatenate([left_side, right_side[:, ::-1]]), closed=closed)
    outer, inner = sides[:len(skeleton)], sides[len(skeleton):]
    if closed:
        return np.stack([outer, inner], axis=1)
    round_cap = cap == "round"
    end_cap = _cap(skeleton[:, -1], tangents[:, -1], normals[:, -1], left[:, -1], right[:, -1], round_cap)
    start_cap = _cap(skeleton[:, 0], -tangents[:, 0], -normals[:, 0], right[:, 0], left[:, 0], round_cap)
    return np.concatenate([outer, end_cap, inner, start_cap], axis=1)[:, None]


def stroke_outline(skeleton, widths_left, widths_right, cap: str = "round",
                   closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, codes) of the filled outlines of a batch of strokes, one subpath each
    (two for a closed skeleton): ready for one `Path`."""
    beziers = outline_beziers(skeleton, widths_left, widths_right, cap, closed)
    return cubic_subpaths(beziers.reshape((-1,) + beziers.shape[2:]), closed=True)


def _counts(density, seeds: Seeds, ids) -> np.ndarray:
    """Dots per footprint: BD(s_i) with stochastic rounding keyed by (stroke, guide)."""
    guides = np.arange(density.shape[1])
    draws = seeds.uniform(combine(ids[:, None], guides[None, :]), stream=_DotStream.COUNT)
    return np.floor(np.maximum(density, 0.0) + draws).astype(np.int64)


def _interpolate(values, stroke, position, closed: bool) -> np.ndarray:
    """Values (B, G, C) of each dot's stroke (N,) at fractional guide positions (N,):
    linear between guides, extrapolated past the ends along the end segments (open) or
    wrapped around (closed)."""
    guides = values.shape[1]
    if closed:
        base = np.floor(position).astype(np.int64)
        low, high = base % guides, (base + 1) % guides
    else:
        base = np.clip(np.floor(position).astype(np.int64), 0, guides - 2)
        low, high = base, base + 1
    weight = (position - base)[:, None]
    return (1 - weight) * values[stroke, low] + weight * values[stroke, high]


def _footprint_offsets(brush: Brush, u1, u2) -> tuple[np.ndarray, np.ndarray]:
    """Unit footprint coordinates (along, across) in [-1, 1]² for each dot."""
    if brush.footprint == "circle":
        radius = np.sqrt(u1) if brush.spray == "uniform" else np.sqrt(1.0 - np.sqrt(1.0 - u1))
        angle = 2.0 * np.pi * u2
        return radius * np.cos(angle), radius * np.sin(angle)
    across = 2.0 * u2 - 1.0 if brush.spray == "uniform" else 2.0 * np.sin(np.arcsin(2.0 * u2 - 1.0) / 3.0)
    return 2.0 * u1 - 1.0, across


def spray_dots(skeleton, widths_left, widths_right, density, seeds: Seeds, *, colors, weights=None,
               ids=None, brush: Brush = Brush(), closed: bool = False, boil: Boil | None = None,
               frame: int = 0, dot=None, variance=None) -> Spray:
    """The spray of a batch of strokes (dry brush), all dots in one array.

    skeleton (B, G, 2); widths_left/right and density (B, G) (or broadcastable);
    colors: a colour, (K, 4) shared, (B, K, 4) per-stroke or (B, G, K, 4) per-guide
    palettes, with weights (K,), (B, K) or (B, G, K) (default equal); ids (B,) stroke
    identities for the seeds (default 0..B-1);
    dot, variance: per-stroke (B,) dot radius and colour variance instead of the brush's.
    With boil, the spray is re-scattered every boil.on frames.
    """
    skeleton = np.asarray(skeleton, dtype=np.float64)
    count, guides = skeleton.shape[:2]
    shape = (count, guides)
    left = np.broadcast_to(np.asarray(widths_left, dtype=np.float64), shape)
    right = np.broadcast_to(np.asarray(widths_right, dtype=np.float64), shape)
    ids = np.arange(count) if ids is None else np.asarray(ids, dtype=np.int64)
    seeds = boil_seeds(seeds, boil, frame)
    per_footprint = _counts(np.broadcast_to(np.asarray(density, dtype=np.float64), shape), seeds, ids)
    stroke = np.repeat(np.repeat(np.arange(count), guides), per_footprint.ravel())
    guide = np.repeat(np.tile(np.arange(guides), count), per_footprint.ravel())
    first = np.cumsum(per_footprint.ravel()) - per_footprint.ravel()
    rank = np.arange(len(stroke)) - np.repeat(first, per_footprint.ravel())
    dot_ids = combine(ids[stroke], guide, rank)

    along, across = _footprint_offsets(brush, seeds.uniform(dot_ids, _DotStream.ALONG),
                                       seeds.uniform(dot_ids, _DotStream.ACROSS))
    spacing = np.linalg.norm(np.diff(skeleton, axis=1), axis=-1).mean(axis=1) if guides > 1 else np.ones(count)
    spacing = np.maximum(spacing, _EPSILON)
    half = 0.5 * (left + right)
    if brush.footprint == "circle":
        reach = np.maximum(half[stroke, guide], 0.5 * spacing[stroke])
    else:
        reach = 0.5 * spacing[stroke]
    position = guide + along * reach / spacing[stroke]
    if not closed and brush.footprint == "rect":
        position = np.clip(position, 0.0, guides - 1.0)
    _, normals = frames(skeleton, closed)
    at = _interpolate(np.concatenate([skeleton, normals, left[..., None], right[..., None]], axis=-1),
                      stroke, position, closed)
    point, normal = at[:, :2], at[:, 2:4]
    wl, wr = np.maximum(at[:, 4], 0.0), np.maximum(at[:, 5], 0.0)
    normal = normal / np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), _EPSILON)
    centers = point + normal * (0.5 * (wl - wr) + across * 0.5 * (wl + wr))[:, None]
    dot = np.broadcast_to(np.asarray(brush.dot if dot is None else dot, dtype=np.float64), (count,))
    radii = dot[stroke] * (1.0 + brush.dot_jitter * seeds.rnd(dot_ids, _DotStream.SIZE))
    palettes, palette_weights = _palettes(colors, weights, count)
    if palettes.ndim == 4:
        dot_palettes, dot_weights = _palettes_at(palettes, palette_weights, stroke, position, closed)
    else:
        dot_palettes, dot_weights = palettes[stroke], palette_weights[stroke]
    chosen = shading.choose(dot_palettes, dot_weights, seeds.uniform(dot_ids, _DotStream.PICK))
    variance = np.broadcast_to(np.asarray(brush.variance if variance is None else variance, dtype=np.float64),
                               (count,))
    chosen = shading.vary_seeded(chosen, seeds, dot_ids, variance[stroke], stream=_DotStream.COLOR_VARIATION)
    s = np.clip(position / max(guides - 1, 1), 0.0, 1.0) if not closed else (position / guides) % 1.0
    return Spray(centers, radii, chosen, stroke, s)


def _palettes(colors, weights, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-stroke palettes (B, K, 4) and weights (B, K), or per guide (B, G, K, 4) and
    (B, G, K), from the accepted forms."""
    palettes = shading.rgba(colors) if not isinstance(colors, (list, tuple)) else np.stack(
        [shading.rgba(c) for c in colors])
    if palettes.ndim == 1:
        palettes = palettes[None]
    if palettes.ndim == 2:
        palettes = np.broadcast_to(palettes[None], (count,) + palettes.shape)
    k = palettes.shape[-2]
    weights = np.ones(k) if weights is None else np.asarray(weights, dtype=np.float64)
    weights = np.broadcast_to(weights, palettes.shape[:-1])
    if np.any(weights < 0) or np.any(weights.sum(axis=-1) <= 0):
        raise ValueError("colour weights must be >= 0 with a positive sum")
    return palettes, weights


def _palettes_at(palettes, weights, stroke, position, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Each dot's palette (N, K, 4) and weights (N, K) from per-guide ones (B, G, K, 4),
    (B, G, K), interpolated at its fractional guide position (held past the ends)."""
    count, guides, k = weights.shape
    if not closed:
        position = np.clip(position, 0.0, guides - 1.0)
    values = np.concatenate([palettes.reshape(count, guides, 4 * k), weights], axis=-1)
    at = _interpolate(values, stroke, position, closed)
    return at[:, :4 * k].reshape(-1, k, 4), at[:, 4 * k:]


def band_beziers(beziers, low: int, high: int, closed: bool = False) -> np.ndarray:
    """The part of one stroke's outline between guides `low` < `high` as one closed chain of
    segments (K', 4, 2): its left side, the end cap (or a straight line across at `high`),
    its right side back, the start cap (or a line across at `low`). `beziers` is the
    stroke's row of `outline_beziers`, (S, K, 4, 2); on a ring `high` may reach G (guide 0)."""
    if closed:
        outer, inner = beziers[0], beziers[1]
        guides = len(outer)
        left = outer[np.arange(low, high) % guides]
        right = inner[np.arange(guides - 1 - high, guides - 1 - low) % guides]
        at_end, at_start = None, None
    else:
        segments = beziers[0]
        guides = (len(segments) - 4) // 2 + 1
        left = segments[low:high]
        inner = segments[guides + 1:2 * guides]
        right = inner[guides - 1 - high:guides - 1 - low]
        at_end = segments[guides - 1:guides + 1] if high == guides - 1 else None
        at_start = segments[2 * guides:2 * guides + 2] if low == 0 else None
    across_end = at_end if at_end is not None else _line_beziers(left[-1, 3], right[0, 0])[None]
    across_start = at_start if at_start is not None else _line_beziers(right[-1, 3], left[0, 0])[None]
    return np.concatenate([left, across_end, right, across_start])
