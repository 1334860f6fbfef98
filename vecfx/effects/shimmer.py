"""Shimmering light on a moving water surface: sunlight or moonlight glittering.

No mark moves: as a hand animator does, the model paints cels of random light marks
(short brush strokes, of three kinds) spread over an area and cross-dissolves each cel
into the next, every dissolve a random whole number of frames found by random access
(groups `cel-a`, outgoing, and `cel-b`, incoming, whose opacities sum to 1). Each dissolve
lasts a whole number of frames drawn uniformly in `mix` (2 to 10), independent of all the
others; the ripple-profile and realistic marks keep under the stylish marks' leaf taper
sin(pi s), so every mark comes to a point at both ends. In world
space the marks lie on the water plane and are projected by the camera. The model, its
rules and the source's names: docs/models.md, section shimmer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..brush import stroke_outline
from ..control import Seeds, combine_ids
from ..display import Color, Group, Path
from ..params import choice, color, frame, interval, number, numbers
from . import _cost
from ._tracks import on_screen
from .base import FrameContext, register
from .ripples import sinusoid_units
from .river import water_level_field

_GUIDES = 12
_LOOK_BACK = 8       # a timing search first starts this many longest dissolves back (walks merge within a few)
_MARK_RADIX = 1_000_003


class _TimingStream(IntEnum):
    """Per-dissolve draws on the timing node, keyed by the dissolve's start frame."""

    LENGTH = 1


class _MarkStream(IntEnum):
    """Per-mark draws on the marks node."""

    ROW = 1          # where down the area
    X = 2            # where across it
    LENGTH = 3
    CYCLES = 4       # stylish: waves along the mark
    PHASE = 5        # stylish: their phase
    UP_WIDTH = 10    # the sinusoid units of the upper side (three streams: `ripples.sinusoid_units`)
    DOWN_WIDTH = 20  # and of the lower side


@dataclass(frozen=True)
class ShimmerParams:
    """Shimmering light on water: random cels of light marks, cross-dissolved."""

    kind: str = choice("stylish", ("stylish", "stylish-ripple", "realistic"), "mark type: sinusoid lines, "
                       "ripple-profile strokes, or realistic up/down-width strokes")
    area: tuple = numbers((0.0, frame(0.45, "height"), frame(1.0, "width"), frame(1.0, "height")),
                          "[x0, y0, x1, y1] where marks go (world space: [x0, z0, x1, z1] on the water plane, "
                          "metres)", -1e6, 1e6, min_items=4, max_items=4, units="px",
                          world=(-15.0, 2.0, 15.0, 40.0))
    density: float = number(0.9, "marks per (0.1 × frame's shorter side)² at full size", 0, 100)
    length: float = number(frame(0.07), "mean mark length at full size (world space: metres)",
                           0, 1e4, low_open=True, units="px",
                           world=0.6)
    length_jitter: float = number(0.45, "mark length variation, share of the mean", 0, 0.95)
    thickness: float = number(frame(0.009), "largest mark width at full size (world space: metres)",
                              0, 1e3, low_open=True, units="px",
                              world=0.07)
    vertical: str = choice("perspective", ("uniform", "perspective"), "vertical distribution: uniform, or "
                           "perspective (size and spacing grow toward the viewer)")
    far_scale: float = number(0.3, "perspective: mark size at the top of the area, share of the size at the "
                              "bottom", 0.02, 1)
    mix: tuple = interval((2, 10), "dissolve length range, frames (source 2 to 10)", 1, 1000, units="frames")
    light: Color = color("#fff6d8", "mark colour")
    heading: float = number(0.0, "world space: mark direction in the water plane, degrees (0 = +x)", -360, 360,
                            units="deg")
    water_level: float = water_level_field()

    def __post_init__(self):
        if self.area is not None:
            if len(self.area) != 4:
                raise ValueError(f"area: must be [x0, y0, x1, y1], got {len(self.area)} numbers")
            if not (self.area[2] > self.area[0] and self.area[3] > self.area[1]):
                raise ValueError(f"area: needs x1 > x0 and y1 > y0, got {list(self.area)}")
        if math.ceil(self.mix[0]) > math.floor(self.mix[1]):
            raise ValueError(f"mix: must contain a whole number of frames, got {list(self.mix)}")


# --- cel timing ------------------------------------------------------------------------

def mix_lengths(seeds: Seeds, low: int, high: int, starts) -> np.ndarray:
    """m(s) for dissolves starting at frames s: a whole number uniform in [low, high], drawn
    from the start frame's own stream, so every dissolve is independent of the others."""
    draws = seeds.uniform(np.asarray(starts, dtype=np.int64), _TimingStream.LENGTH)
    return low + np.floor(draws * (high - low + 1)).astype(np.int64)


def _last_starts(seeds: Seeds, low: int, high: int, origins: np.ndarray, frame: float) -> np.ndarray:
    """Walking dissolve by dissolve from each origin: the last start at or before `frame`."""
    here = origins
    while True:
        after = here + mix_lengths(seeds, low, high, here)
        moving = after <= frame
        if not moving.any():
            return here
        here = np.where(moving, after, here)


def cel_at(seeds: Seeds, low: int, high: int, frame: float) -> tuple[int, int, float]:
    """(s, e, w): frame lies in the dissolve that starts at frame s and ends at e = s + m(s),
    from the cel drawn for s into the cel drawn for e, w in [0, 1) of the way.

    Dissolves run back to back from frame 0. Finding the one that holds `frame` needs no sum
    of every length before it: walks started at different frames merge for good once they
    land on the same frame (from there they draw the same lengths), and the walk from 0
    passes through one of any `high` consecutive frames. So when walks from each frame of a
    window before `frame` agree on its dissolve, the walk from 0 agrees too. The window
    starts _LOOK_BACK dissolves back and doubles until they agree (at frame 0 at worst).
    """
    if low == high:
        start = int(frame // low) * low
        return start, start + low, float((frame - start) / low)
    back = _LOOK_BACK * high
    while True:
        first = int(math.floor(frame)) - back
        origins = np.zeros(1, dtype=np.int64) if first <= 0 else first + np.arange(high, dtype=np.int64)
        starts = _last_starts(seeds, low, high, origins, frame)
        if first <= 0 or np.all(starts == starts[0]):
            start = int(starts[0])
            length = int(mix_lengths(seeds, low, high, start))
            return start, start + length, float((frame - start) / length)
        back *= 2


# --- marks -------------------------------------------------------------------------------

def _rows(params: ShimmerParams, draws: np.ndarray, world: bool) -> tuple[np.ndarray, np.ndarray]:
    """(v in [0, 1] top to bottom, size scale k) by the inverse CDF of density ∝ 1 / k²
    (uniform in world space, where perspective comes from the camera)."""
    if world or params.vertical == "uniform":
        return draws, np.ones_like(draws)
    a = params.far_scale
    if a >= 1.0:
        return draws, np.ones_like(draws)
    k = 1.0 / (1.0 / a - draws * (1.0 / a - 1.0))
    return (k - a) / (1.0 - a), k


def _count(params: ShimmerParams, ctx: FrameContext) -> int:
    area = params.area
    if ctx.space == "world":   # marks per square metre
        return int(round(params.density * (area[2] - area[0]) * (area[3] - area[1])))
    unit = (0.1 * ctx.size) ** 2
    extent = (area[2] - area[0]) * (area[3] - area[1])
    if params.vertical == "perspective" and params.far_scale < 1:
        # Mean of 1 / k² over the area's height, k linear from far_scale to 1.
        extent *= 1.0 / params.far_scale
    return int(round(params.density * extent / unit))


def mark_ids(cel: int, count: int) -> np.ndarray:
    """Identities of cel `cel`'s marks: c * 1_000_003 + i. A cel of more marks widens the
    radix to its count instead of sharing marks with the next cel (re-dealing those only)."""
    return combine_ids(cel, np.arange(count), max(_MARK_RADIX, count))


def cel_marks(params: ShimmerParams, ctx: FrameContext, seeds: Seeds, cel: int):
    """Skeletons (M, G, 2), up/down widths (M, G) and depths of cel `cel`'s marks, in px
    (world space: laid on the water plane in metres, then projected, each with the camera
    depth (M,) of its place on the plane; screen space: depths None)."""
    world = ctx.space == "world"
    area = np.array(params.area, dtype=np.float64)
    count = _count(params, ctx)
    if count == 0:
        return None
    ids = mark_ids(cel, count)
    v, k = _rows(params, seeds.uniform(ids, _MarkStream.ROW), world)
    x = area[0] + seeds.uniform(ids, _MarkStream.X) * (area[2] - area[0])
    y = area[1] + v * (area[3] - area[1])
    length = params.length * k * (1.0 + params.length_jitter * seeds.rnd(ids, _MarkStream.LENGTH))
    thick = params.thickness * k
    s = np.linspace(0.0, 1.0, _GUIDES)
    along = (s[None, :] - 0.5) * length[:, None]
    leaf = np.sin(np.pi * s)[None, :]
    lift = np.zeros_like(along)
    if params.kind == "stylish":
        cycles = 1 + np.floor(seeds.uniform(ids, _MarkStream.CYCLES) * 2)
        phase = seeds.uniform(ids, _MarkStream.PHASE, 0, 2 * np.pi)
        lift = 0.06 * length[:, None] * np.sin(2 * np.pi * cycles[:, None] * s + phase[:, None])
        up = down = 0.5 * thick[:, None] * leaf
    else:
        grid = np.broadcast_to(s, (count, _GUIDES))
        up = thick[:, None] * leaf * sinusoid_units(seeds, ids, grid, _MarkStream.UP_WIDTH)
        if params.kind == "stylish-ripple":
            down = 0.15 * thick[:, None] * leaf
        else:
            down = 0.7 * thick[:, None] * leaf * sinusoid_units(seeds, ids, grid, _MarkStream.DOWN_WIDTH)
        up, down = _pointed(up, down, leaf)
    if world:
        return _project_marks(params, ctx, x, y, along, lift, up, down)
    return np.stack([x[:, None] + along, y[:, None] + lift], axis=-1), up, down, None


def _pointed(up: np.ndarray, down: np.ndarray, leaf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Up and down widths (M, G) held under the stylish marks' leaf taper, scaled to the
    mark's width at the leaf's widest guides: where the sinusoid units swell near an end, the
    end would read as a blunt bar instead of coming to a point as the stylish marks do."""
    total = up + down
    widest = leaf[0] >= leaf.max() - 1e-12
    allowed = leaf / leaf.max() * total[:, widest].max(axis=1, keepdims=True)
    scale = np.minimum(1.0, allowed / np.maximum(total, 1e-12))
    return up * scale, down * scale


def _project_marks(params: ShimmerParams, ctx: FrameContext, x, z, along, lift, up, down):
    """World marks at (x, z) on the water plane → screen skeletons, depth-scaled widths and
    the camera depth of each mark's place."""
    heading = np.radians(params.heading)
    direction, across = np.array([np.cos(heading), np.sin(heading)]), np.array([-np.sin(heading), np.cos(heading)])
    plane = np.stack([x, z], axis=-1)[:, None, :] + along[..., None] * direction + lift[..., None] * across
    level = np.full(plane.shape[:-1], params.water_level)
    screen, depth, visible = ctx.camera.project(np.stack([plane[..., 0], level, plane[..., 1]], axis=-1),
                                                ctx.width, ctx.height)
    margin = 0.1 * ctx.size
    inside = (on_screen(screen, ctx.width, ctx.height, margin) & visible).all(axis=1)
    if not inside.any():
        return None
    scale = ctx.camera.scale_at(depth, ctx.height)[inside]
    places = np.stack([x, np.full_like(x, params.water_level), z], axis=-1)[inside]
    return screen[inside], up[inside] * scale, down[inside] * scale, ctx.camera.to_camera(places)[:, 2]


def _cel_group(params, ctx, seeds: Seeds, name: str, cel: int, opacity: float) -> Group:
    marks = cel_marks(params, ctx, seeds, cel)
    if marks is None:
        return Group(name, (), opacity=opacity)
    skeleton, up, down, depths = marks
    vertices, codes = stroke_outline(skeleton, up, down, cap="butt")
    return Group(name, (Path(f"marks-{cel}", vertices, codes, params.light, depth=depths),), opacity=opacity)


def _crest_heading(environment) -> float:
    """Marks are wave crests, which lie across the wind: the wind's horizontal direction
    turned by 90 degrees (0, the default, while the wind is a lean angle without direction)."""
    x, _, z = environment.wind_vector
    if abs(x) + abs(z) < 1e-12:
        return 0.0
    return float((np.degrees(np.arctan2(z, x)) + 90.0 + 180.0) % 360.0 - 180.0)


def cost(params: ShimmerParams, ctx: FrameContext) -> float:
    """Elements of a frame: two cels of marks, each an outline of 2 (_GUIDES - 1) + 4 Béziers."""
    count = _count(params, ctx)
    vertices = 3 * (2 * (_GUIDES - 1) + 4) + 2
    if ctx.space == "world":
        length, thickness = 0.05 * ctx.size, 0.01 * ctx.size      # metres on screen: follows the camera
    else:
        length, thickness = params.length, params.thickness
    return _cost.outlines(2 * count, vertices, length * thickness, ctx)


@register("shimmer", ShimmerParams, parts=("cel-a", "cel-b"), background="#2d6a93", spaces=("screen", "world"),
          environment={"heading": _crest_heading}, cost=cost, cost_drivers=("density", "area", "far_scale"))
def draw(params: ShimmerParams, ctx: FrameContext) -> list[Group]:
    """Shimmering light on water: random cels of light marks, cross-dissolved."""
    seeds = ctx.seeds.child("shimmer")
    low, high = math.ceil(params.mix[0]), math.floor(params.mix[1])
    outgoing, incoming, w = cel_at(seeds.child("timing"), low, high, ctx.index)
    marks = seeds.child("marks")
    return [_cel_group(params, ctx, marks, "cel-a", outgoing, 1.0 - w),
            _cel_group(params, ctx, marks, "cel-b", incoming, w)]
