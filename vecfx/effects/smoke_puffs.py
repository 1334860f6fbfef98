"""Smoke puffs: chimney or steam-boat smoke, scalloped puffs rising along a wavy skeleton.

Drawing steps: the smoke skeleton (vecfx.effects._smoke) → puffs placed along it, crowded
near the source and spread out higher up → each puff a base circle ringed by arcs (a
scalloped "plum blossom"), each arc shaded from the palette → puffs rise, grow, then
shrink away at the top. In world space the skeleton rises from a chimney top in world
units and each puff is sized by the camera at its depth. Group `puffs`, children `puff-K`
(K the puff's emission number, counted from the first puff of the pre-roll). The model,
its rules and the source's names: docs/models.md, section "smoke-puffs".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..display import Color, Dots, Group, Path, Stroke, polyline
from ..params import choice, derived, flag, frame, integer, interval as interval_param, number, point
from . import _cost
from ._smoke import SmokeSkeleton, smoke_skeleton, validate_frequency
from ._tracks import on_screen, world_ground
from .base import FrameContext, register

PALETTES = {
    # darkest and lightest shade of the arcs, outline
    "grey": ("#8d9096", "#f2f2f0", "#4a4d55"),
    "brown": ("#6e5743", "#d9c4a6", "#3b2c22"),
}
_TRAVEL = 1.35         # u = H (age / life)^_TRAVEL
_MAX_ARCS = 9
_ARC_RADIX = 16        # arc k of puff p has identity p * 16 + k (at most _MAX_ARCS arcs)


class _TravelStream(IntEnum):
    """Per-puff draws on the travel node."""

    EMISSION = 1     # jitter of its emission time
    SIZE = 2         # slow noise on its radius


class _ShapeStream(IntEnum):
    """Per-puff, then per-arc draws on the shape node."""

    ARCS = 10        # how many arcs
    ANGLE = 11       # an arc's angle jitter
    RADIUS = 12
    DISTANCE = 13    # from the puff's centre
    SHADE = 14
    BASE_SHADE = 15  # the base circle's shade


@dataclass(frozen=True)
class SmokePuffsParams:
    """Chimney or steam-boat smoke: scalloped puffs rising along a wavy skeleton."""

    source: tuple = point((frame(0.4, "width"), frame(0.88, "height")), "chimney top; world space: [x, y, z]",
                          world=derived(lambda _, ctx: (ctx.camera.look_at[0], world_ground(ctx) + 1.0,
                                                        ctx.camera.look_at[2]),
                                        "1 unit above the ground at the camera's look_at"))
    height: float = number(frame(0.78, "height"), "column height H; world space: units", 0, 1e6, low_open=True,
                           units="px", world=5.0)
    size: float = number(derived(lambda params, _: 0.08 * params.height, "0.08 x height"),
                         "largest puff radius; world space: units", 0, 1e6, low_open=True, units="px")
    interval: float = number(12.0, "frames between puffs", 1, 1000, units="frames")
    life: float = number(90.0, "frames a puff takes to rise to the top", 4, 10000, units="frames")
    amplitude: tuple = interval_param((0.035, 0.15), "skeleton wave amplitude at the source and the top, share of "
                                      "H (at the top a few puff radii, so the wave reads through the puffs)", 0, 1)
    frequency: tuple = interval_param((1.0, 1.6), "skeleton waves per column height at the source and the top "
                                      "(over one wave, so the column bends as an S, not a slant)", 0, 50)
    lean: float = number(0.25, "sideways drift per unit of height (wind; follows the environment as "
                         "tan(wind)); negative leans left", -3, 3)
    merge: float = number(0.25, "0 = separate puffs, 1 = merged into a billowing column", 0, 1)
    palette: str = choice("grey", tuple(PALETTES), "arc shades: grey (chimney, steam) or brown (coal smoke)")
    outline: bool = flag(True, "dark cartoon contour around each puff")
    variation: float = number(0.3, "noise on puff sizes and the skeleton amplitude", 0, 0.9)
    arcs: int = integer(7, "mean number of arcs around a puff", 3, _MAX_ARCS)

    def __post_init__(self):
        validate_frequency(self.frequency)


def _column(params: SmokePuffsParams, ctx: FrameContext, seeds: Seeds) -> SmokeSkeleton:
    return smoke_skeleton(params.source, params.height, params.amplitude, params.frequency,
                          params.height / params.life, params.variation, seeds)


@dataclass(frozen=True)
class Puffs:
    ids: np.ndarray        # (P,) emission numbers, oldest (highest) first
    centres: np.ndarray    # (P, 2) screen
    heights: np.ndarray    # (P,) u
    radii: np.ndarray      # (P,)


def puffs(params: SmokePuffsParams, column: SmokeSkeleton, seeds: Seeds, t: float, size: float) -> Puffs:
    """Every puff alive at frame t: position along the skeleton and base radius."""
    newest = int(np.floor(t / params.interval)) + 1
    oldest = int(np.floor((t - params.life) / params.interval)) - 1
    ids = np.arange(newest, oldest - 1, -1)[::-1]
    emitted = (ids + 0.3 * seeds.rnd(ids, _TravelStream.EMISSION)) * params.interval
    age = t - emitted
    alive = (age >= 0) & (age < params.life)
    ids, age = ids[alive], age[alive]
    fraction = (age / params.life) ** _TRAVEL
    heights = fraction * column.height
    centres = column.points(heights, t)
    centres[:, 0] += params.lean * heights
    trend = np.sin(np.pi * (0.06 + 0.94 * fraction)) ** 0.75
    radii = size * trend * (1 + 0.15 * params.variation / 0.3 * seeds.noise(ids, age / 20.0, _TravelStream.SIZE))
    radii *= np.clip(age / 4.0, 0.15, 1.0) * (1 + 0.8 * params.merge)
    return Puffs(ids, centres, heights, np.maximum(radii, 0.0))


def _shades(palette: str, amount: np.ndarray) -> np.ndarray:
    dark, light, _ = (np.array(Color.parse(c).rgba) for c in PALETTES[palette])
    return dark + np.clip(amount, 0, 1)[..., None] * (light - dark)


def _puff_group(params: SmokePuffsParams, seeds: Seeds, ident: int, centre, radius: float, age_turn: float,
                line: float, preroll: int, depth: float | None) -> Group:
    """One puff's outline, arcs and base circle; in world space each carries the camera
    depth of the puff's centre (the puff is one thing)."""
    count = params.arcs + int(np.floor(seeds.uniform(ident, _ShapeStream.ARCS) * 3)) - 1
    count = int(np.clip(count, 3, _MAX_ARCS))
    k = np.arange(count)
    arc_ids = combine_ids(ident, k, _ARC_RADIX)
    angle = 2 * np.pi * (k + 0.35 * seeds.rnd(arc_ids, _ShapeStream.ANGLE)) / count + age_turn
    arc_radii = radius * seeds.uniform(arc_ids, _ShapeStream.RADIUS, 0.36, 0.62)
    distance = radius * seeds.uniform(arc_ids, _ShapeStream.DISTANCE, 0.72, 0.9)
    centres = np.asarray(centre) + np.stack([np.cos(angle), np.sin(angle)], -1) * distance[:, None]
    # Random shade per arc, lighter on top (screen y up is -sin).
    shade = 0.25 + 0.5 * seeds.uniform(arc_ids, _ShapeStream.SHADE) + 0.3 * (-np.sin(angle))
    colors = _shades(params.palette, shade)
    colors[:, 3] = 1.0
    base = _shades(params.palette, np.array([0.55 + 0.1 * seeds.rnd(ident, _ShapeStream.BASE_SHADE)]))
    children = []
    if params.outline:
        outline = Color.parse(PALETTES[params.palette][2])
        children.append(Dots("outline", np.vstack([centres, [centre]]), np.r_[arc_radii, 0.84 * radius] + line,
                             outline, depth))
    children.append(Dots("arcs", centres, arc_radii, colors, depth))
    children.append(Dots("base", np.asarray(centre)[None], 0.84 * radius, Color(*map(float, base[0])), depth))
    return Group(f"puff-{ident + preroll}", tuple(children))


def _debug(column: SmokeSkeleton, params: SmokePuffsParams, items: Puffs, t: float, size: float) -> Group:
    u = np.linspace(0, column.height, 96)
    points = column.points(u, t)
    points[:, 0] += params.lean * u
    width = max(0.7, 0.0025 * size)
    return Group("debug", (
        Path("skeleton", *polyline(points), None, Stroke(Color(1, 0.4, 0.3, 0.9), width)),
        Dots("puff-centres", items.centres, 3 * width, Color(1, 1, 0.3, 1)),
    ))


_WORLD_NEAR = 0.3


def world_puffs(params: SmokePuffsParams, ctx: FrameContext, seeds: Seeds, t: float):
    """(Puffs on screen, world centres (P, 3), depth (P,)): the skeleton rises along world +y
    from the chimney top, its wave and the wind's lean (`lean` per unit of height, +
    toward world +x) across world x; puffs are sized by camera.scale_at(depth)."""
    column = smoke_skeleton((0.0, 0.0), params.height, params.amplitude, params.frequency,
                            params.height / params.life, params.variation, seeds.child("skeleton"))
    local = puffs(params, column, seeds.child("travel"), t, params.size)
    offsets = np.stack([local.centres[:, 0], local.heights, np.zeros(len(local.ids))], -1)
    world = np.asarray(params.source, dtype=np.float64) + offsets
    centres, depth, _ = ctx.camera.project(world, ctx.width, ctx.height)
    radii = local.radii * ctx.camera.scale_at(depth, ctx.height)
    seen = (depth > _WORLD_NEAR) & on_screen(centres, ctx.width, ctx.height, 1.2 * radii)
    return Puffs(local.ids[seen], centres[seen], local.heights[seen], radii[seen]), world[seen], depth[seen]


def cost(params: SmokePuffsParams, ctx: FrameContext) -> float:
    """Elements of a frame: life / interval puffs alive, each a base circle and its arcs
    (with the outline, each twice), painted over a few times the puff's disc."""
    alive = params.life / params.interval + 3
    arcs = min(params.arcs + 1, _MAX_ARCS)
    size = params.size
    if ctx.space == "world":        # units → px at the chimney's depth
        size *= _cost.depth_scale(ctx, params.source)
    radius = 0.8 * size * (1 + 0.8 * params.merge)
    circles = (arcs + 1) * (2 if params.outline else 1)
    nodes = 3 if params.outline else 2
    return (alive * (circles * _cost.DOT + nodes * _cost.NODE)
            + _cost.painted(alive * circles, 0.5 * math.pi * radius * radius, ctx))


@register("smoke-puffs", SmokePuffsParams, parts=("puffs",), background="#9cc3e0",
          environment={"lean": lambda env: float(np.tan(env.wind))}, spaces=("screen", "world"), cost=cost,
          cost_drivers=("interval", "life", "size", "height"))
def draw(params: SmokePuffsParams, ctx: FrameContext) -> list[Group]:
    """Chimney or steam-boat smoke: scalloped puffs rising along a wavy skeleton."""
    seeds = ctx.seeds.child("smoke-puffs")
    t = float(ctx.index)
    if ctx.space == "world":
        items, _, depths = world_puffs(params, ctx, seeds, t)
        column = None
        lines = np.maximum(0.8, 0.05 * items.radii)
    else:
        column = _column(params, ctx, seeds.child("skeleton"))
        items = puffs(params, column, seeds.child("travel"), t, params.size)
        lines = np.full(len(items.ids), max(0.8, 0.05 * params.size))
        depths = [None] * len(items.ids)
    shapes = seeds.child("shape")
    children = []
    # Names count puffs from the first one of the pre-roll (puffs already in the air at frame 0).
    preroll = int(np.ceil(params.life / params.interval)) + 2
    for ident, centre, radius, line, depth in zip(items.ids, items.centres, items.radii, lines, depths):
        if radius <= 0:
            continue
        turn = 0.004 * (t - ident * params.interval) * (1 if ident % 2 else -1)
        # The rim thins with the puff, so a dissolving puff fades to nothing, not to a ring.
        rim = min(line, 0.12 * float(radius))
        children.append(_puff_group(params, shapes, int(ident), centre, float(radius), turn, rim, preroll, depth))
    groups = [Group("puffs", tuple(children))]
    if ctx.debug and column is not None:
        groups.append(_debug(column, params, items, t, ctx.size))
    return groups
