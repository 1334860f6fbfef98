"""Ripples around a partly submerged object (a pole, a rock, a boat) or along an embankment.

As an animator draws them: the object, then concentric skeletons around it (ellipses, or
its waterline offset outward; lines parallel to an embankment), then a brush stroke of
sinusoid widths along each; ripples grow outward a fifth of their spacing per frame and
split into pieces beyond a threshold (groups `object`, `ripples` with one `ripple-K` per
ripple). In world space the skeletons lie on the water plane and are projected by the
camera. The model, its rules and the source's names: docs/models.md, section ripples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..brush import stroke_outline
from ..control import Seeds, combine_ids
from ..display import Color, Dots, Group, Path, cubic_subpaths
from ..geometry import catmull_rom_beziers, ellipse_beziers, spline_points
from ..params import choice, color, derived, flag, frame, integer, number, point, points as point_list
from . import _cost
from .base import FrameContext, register
from .river import water_level_field

_RING_GUIDES = 120       # guiding points of a closed ripple
_PIECE_GUIDES = 14       # guiding points of each piece of a split ripple
_UNITS = (6, 15)         # sinusoid width units per ripple side: [low, high)
_CELLS = (5, 10)         # split cells per ripple: [low, high)
_FRAMES_PER_SPACING = 5  # RplD = RD / 5
_SHAPE_FADE = 0.3        # W(s) fades in over this share of the split range
_LINE_TAPER = 0.08       # embankment lines taper over this share of their length at each end


class _UnitStream(IntEnum):
    """`sinusoid_units`' draws, on the stream it is given plus these: three in a row."""

    COUNT = 0        # how many units (per row)
    LENGTH = 1       # a unit's length
    AMPLITUDE = 2    # its height


class _RippleStream(IntEnum):
    """Per-ripple draws on the ripples node."""

    PHASE = 1         # where on the outline its skeleton starts
    INNER_WIDTH = 10  # inner side's sinusoid units (three streams: `_UnitStream`)
    OUTER_WIDTH = 20  # outer side's
    CELLS = 30        # a split ripple's count of cells
    CELL_LENGTH = 31
    PIECE_LENGTH = 32  # share of its cell a piece covers
    PIECE_SHIFT = 33   # where in its cell the piece sits


@dataclass(frozen=True)
class RipplesParams:
    """Concentric brush-stroke ripples around a pole, a rock or a boat."""

    shape: str = choice("object", ("object", "embankment"), "object: rings around `center` or `outline`; "
                        "embankment: lines parallel to `embankment`, moving away from it")
    center: tuple = point((frame(0.5, "width"), frame(0.5, "height")), "object centre on the water (world "
                          "space: its y is the water plane's)", world=(0.0, 0.0, 6.0))
    embankment: tuple = point_list(((frame(0.05, "width"), frame(0.3, "height")),
                                    (frame(0.95, "width"), frame(0.3, "height"))),
                                   "embankment shape: the wall's two end points; water on the right of first → "
                                   "second (world space: on the water plane)",
                                   world=((-8.0, 0.0, 8.0), (8.0, 0.0, 8.0)))
    water_level: float = water_level_field()
    outline: tuple | None = point_list(None, "closed waterline control points of an object of any shape (a "
                                       "ship); ripples follow it offset outward", min_items=3)
    object_radius: float = number(derived(lambda p, ctx: 0.035 * ctx.size if p.outline is None else 0.0,
                                          "0.035 x frame size (0 with an outline)"),
                                  "object radius R0 (world space: metres)", 0, 1e5, units="px",
                                  world=derived(lambda p, ctx: 0.15 if p.outline is None else 0.0,
                                                "0.15 (0 with an outline)"))
    max_radius: float = number(derived(lambda p, ctx: 0.55 * ctx.size if p.shape == "embankment"
                                       else p.object_radius + 0.55 * ctx.size,
                                       "object_radius + 0.55 x frame size (embankment: 0.55 x frame size)"),
                               "reach of the outermost ripple (source RplRmax; world space: metres)", 0, 1e5,
                               low_open=True, units="px",
                               world=derived(lambda p, ctx: 5.0 if p.shape == "embankment" else p.object_radius + 3.0,
                                             "object_radius + 3 (embankment: 5)"))
    count: int = integer(6, "ripples within the reach (source RplN)", 1, 60, animatable=False)
    perspective: float = number(0.35, "minor / major axis ratio (source beta; 1 = seen from above)", 0.02, 1)
    velocity: tuple = point((0.0, 0.0), "object velocity; the ripples travel with it", optional=False,
                            units="px/frame")
    width: float = number(frame(0.011), "largest ripple width, each side (world space: metres)", 0, 1e4,
                          low_open=True, units="px", world=0.07)
    split_threshold: float = number(0.5, "ripples wider than this share of max_radius split into pieces "
                                    "(source RplT / RplRmax)", 0, 1)
    pole_height: float = number(derived(lambda p, ctx: 4.0 * p.object_radius if p.outline is None else 0.0,
                                        "4 x object_radius (0 with an outline)"),
                                "height of the pole drawn above a round object; 0 = none (world space: metres)", 0,
                                1e5, units="px",
                                world=derived(lambda p, ctx: 12.0 * p.object_radius if p.outline is None else 0.0,
                                              "12 x object_radius (0 with an outline)"))
    draw_object: bool = flag(True, "draw the object (false: leave it to another layer)")
    ripple: Color = color("#d8ecf5", "ripple strokes")
    object_color: Color = color("#3b2b20", "object (pole, hull)")

    def __post_init__(self):
        if self.embankment is not None and len(self.embankment) != 2:
            raise ValueError(f"embankment: must be two end points, got {len(self.embankment)}")


@dataclass(frozen=True)
class _Layout:
    center: np.ndarray       # (2,) object centre now ((3,) in world space)
    radius: float            # R0
    reach: float             # max_radius
    spacing: float           # RD
    outline: np.ndarray | None   # (G, 2) waterline samples now, or None ((G, 3) in world space)
    width: float
    wall: np.ndarray | None = None     # embankment: (2, D) end points
    away: np.ndarray | None = None     # embankment: (D,) unit direction the ripples travel
    world: bool = False


def _wall(params: RipplesParams, level: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Embankment end points and the unit direction away from the wall, into the water."""
    wall = np.array(params.embankment, dtype=np.float64)
    d = wall[1] - wall[0]
    if level is None:   # screen (y down): the right of the wall's direction
        away = np.array([-d[1], d[0]])
    else:
        wall[:, 1] = level
        away = np.array([d[2], 0.0, -d[0]])
    return wall, away / max(float(np.linalg.norm(away)), 1e-9)


def _shift(params: RipplesParams, ctx: FrameContext, world: bool) -> np.ndarray:
    """How far the object has moved by this frame (its skeletons travel with it); in world
    space along the water plane."""
    velocity = np.array(params.velocity, dtype=np.float64)
    if world:
        velocity = np.array([velocity[0], 0.0, velocity[1]]) if velocity.size == 2 else velocity * [1, 0, 1]
    return velocity * ctx.index


def _waterline(params: RipplesParams, level: float | None) -> np.ndarray:
    """_RING_GUIDES points along the closed spline through `outline`; in world space on the
    water plane (splined and spaced in its x, z)."""
    control = np.array(params.outline, dtype=np.float64)
    if level is None:
        return spline_points(control, _RING_GUIDES + 1, closed=True)[:-1]
    flat = spline_points(control[:, ::2], _RING_GUIDES + 1, closed=True)[:-1]
    return np.stack([flat[:, 0], np.full(len(flat), level), flat[:, 1]], axis=-1)


def _center(params: RipplesParams, level: float | None) -> np.ndarray:
    if level is None:
        return np.array(params.center)
    center = np.array(params.center, dtype=np.float64)
    center[1] = level
    return center


def _layout(params: RipplesParams, ctx: FrameContext) -> _Layout:
    """The skeletons' frame: px on screen, metres on the water plane in world space."""
    world = ctx.space == "world"
    level = params.water_level if world else None
    shift = _shift(params, ctx, world)
    if params.shape == "embankment":
        wall, away = _wall(params, level)
        return _Layout(wall.mean(axis=0) + shift, 0.0, params.max_radius, params.max_radius / params.count, None,
                       params.width, wall + shift, away, world)
    outline = None
    if params.outline is None:
        center = _center(params, level) + shift
    else:
        outline = _waterline(params, level) + shift
        center = outline.mean(axis=0)
    radius = params.object_radius
    reach = max(params.max_radius, radius + 1e-6)
    return _Layout(center, radius, reach, (reach - radius) / params.count, outline, params.width, world=world)


@dataclass(frozen=True)
class _Ripples:
    ids: np.ndarray          # (R,) identities (birth order)
    radii: np.ndarray        # (R,) major semi-axis
    scale: np.ndarray        # (R,) RplW times the birth/death ramps
    split: np.ndarray        # (R,) 0 below the threshold, rising to 1 at max_radius


def _ripples(params: RipplesParams, ctx: FrameContext, layout: _Layout) -> _Ripples:
    """The ripples alive at this frame: R_n = R0 + t RD / 5 - n RD."""
    grown = ctx.index * layout.spacing / _FRAMES_PER_SPACING
    newest = int(np.floor(grown / layout.spacing))
    ids = np.arange(newest - params.count, newest + 1)
    radii = layout.radius + grown - ids * layout.spacing
    keep = (radii > layout.radius) & (radii < layout.reach)
    ids, radii = ids[keep], radii[keep]
    distance = (radii - layout.radius) / (layout.reach - layout.radius)
    ramps = (np.clip((radii - layout.radius) / layout.spacing, 0, 1)
             * np.clip((layout.reach - radii) / layout.spacing, 0, 1))
    scale = (1.0 - 0.75 * distance) * ramps
    threshold = params.split_threshold * layout.reach
    split = np.clip((radii - threshold) / max(layout.reach - threshold, 1e-9), 0.0, 1.0) * (radii > threshold)
    return _Ripples(ids, radii, scale, split)


def skeleton_points(params: RipplesParams, layout: _Layout, radii: np.ndarray, s: np.ndarray,
                    phases: np.ndarray) -> np.ndarray:
    """Points (R, S, 2) on each ripple's skeleton at driving parameters s (R, S) in [0, 1)
    ((R, S, 3) on the water plane in world space, before projection)."""
    if layout.wall is not None:   # lines parallel to the embankment, `radii` away from it
        return layout.wall[0] + s[..., None] * (layout.wall[1] - layout.wall[0]) + radii[:, None, None] * layout.away
    angle = 2 * np.pi * ((s + phases[:, None]) % 1.0)
    if layout.outline is None:
        r = radii[:, None]
        if layout.world:   # counter-clockwise seen from above = clockwise on screen seen from the front
            return layout.center + np.stack([r * np.cos(angle), np.zeros_like(angle), -r * np.sin(angle)], axis=-1)
        return layout.center + np.stack([r * np.cos(angle), params.perspective * r * np.sin(angle)], axis=-1)
    # Around an outline: the waterline, offset outward by R - R0 (perspective-squashed in y).
    count = len(layout.outline)
    position = angle / (2 * np.pi) * count
    low = np.floor(position).astype(np.int64) % count
    weight = (position - np.floor(position))[..., None]
    base = layout.outline[low] * (1 - weight) + layout.outline[(low + 1) % count] * weight
    normals = _outward_normals(layout.outline)
    normal = normals[low] * (1 - weight) + normals[(low + 1) % count] * weight
    normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-9)
    squash = np.array([1.0, 0.0, 1.0]) if layout.world else np.array([1.0, params.perspective])
    return base + (radii - layout.radius)[:, None, None] * normal * squash


def _outward_normals(outline: np.ndarray) -> np.ndarray:
    tangents = np.roll(outline, -1, axis=0) - np.roll(outline, 1, axis=0)
    if outline.shape[-1] == 3:   # world: in the water plane (x, z)
        normals = np.stack([tangents[:, 2], np.zeros(len(tangents)), -tangents[:, 0]], axis=-1)
    else:
        normals = np.stack([tangents[:, 1], -tangents[:, 0]], axis=-1)
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-9)
    # Pointing away from the centroid (either winding of the outline).
    outward = np.sign(np.sum((outline - outline.mean(axis=0)) * normals))
    return normals * (outward or 1.0)


def sinusoid_units(seeds: Seeds, ids: np.ndarray, s: np.ndarray, stream: int) -> np.ndarray:
    """InW or OutW (R, S): concatenated sinusoid units of random length and amplitude."""
    units = _UNITS[1] - 1
    identity = combine_ids(ids[:, None], np.arange(units), 64)
    count = np.floor(seeds.uniform(ids, stream + _UnitStream.COUNT, *_UNITS)).astype(np.int64)
    lengths = seeds.uniform(identity, stream + _UnitStream.LENGTH, 0.5, 1.5) * (np.arange(units) < count[:, None])
    edges = np.concatenate([np.zeros((len(ids), 1)), np.cumsum(lengths, axis=1)], axis=1)
    edges /= edges[:, -1:]
    amplitude = seeds.uniform(identity, stream + _UnitStream.AMPLITUDE, 0.35, 1.0)
    unit = np.clip((edges[:, None, 1:] <= s[..., None]).sum(axis=-1), 0, units - 1)
    rows = np.arange(len(ids))[:, None]
    start, end = edges[rows, unit], edges[rows, unit + 1]
    x = (s - start) / np.maximum(end - start, 1e-9)
    return 0.3 + 0.7 * amplitude[rows, unit] * np.sin(np.pi * np.clip(x, 0, 1))


def _pieces(seeds: Seeds, ripples: _Ripples, rows: np.ndarray):
    """Split ripples' visible pieces: (row, s_start, s_end) per piece, and its W fade-in."""
    cells = _CELLS[1] - 1
    ids = ripples.ids[rows]
    identity = combine_ids(ids[:, None], np.arange(cells), 64)
    count = np.floor(seeds.uniform(ids, _RippleStream.CELLS, *_CELLS)).astype(np.int64)
    present = np.arange(cells) < count[:, None]
    lengths = seeds.uniform(identity, _RippleStream.CELL_LENGTH, 0.6, 1.4) * present
    edges = np.concatenate([np.zeros((len(ids), 1)), np.cumsum(lengths, axis=1)], axis=1)
    edges /= edges[:, -1:]
    split = ripples.split[rows][:, None]
    on = np.clip(1.0 - split * seeds.uniform(identity, _RippleStream.PIECE_LENGTH, 0.45, 1.0), 0.1, 1.0)
    cell = edges[:, 1:] - edges[:, :-1]
    centre = edges[:, :-1] + cell * (0.5 + 0.5 * (1 - on) * seeds.rnd(identity, _RippleStream.PIECE_SHIFT))
    starts, ends = centre - 0.5 * on * cell, centre + 0.5 * on * cell
    which = np.nonzero(present)
    return rows[which[0]], starts[which], ends[which]


def _stroke_widths(layout, ripples, seeds, rows, s, mask):
    inner = sinusoid_units(seeds, ripples.ids[rows], s, _RippleStream.INNER_WIDTH)
    outer = sinusoid_units(seeds, ripples.ids[rows], s, _RippleStream.OUTER_WIDTH)
    scale = (layout.width * ripples.scale[rows])[:, None] * mask
    return inner * scale, outer * scale


def _project(ctx: FrameContext, layout: _Layout, points: np.ndarray):
    """Screen points, a width factor and the camera depths: 1 and None in screen space, the
    camera's px per metre and the points' depths in world space."""
    if not layout.world:
        return points, 1.0, None
    screen, depth, _ = ctx.camera.project(points, ctx.width, ctx.height)
    return screen, ctx.camera.scale_at(depth, ctx.height), depth


def _occlusion(ctx: FrameContext, layout: _Layout, points: np.ndarray, world_points,
               pole: float) -> np.ndarray:
    """1 where a ripple is visible, 0 on the far half behind the pole (smooth edges)."""
    if pole <= 0 or layout.outline is not None or layout.wall is not None:
        return np.ones(points.shape[:-1])
    if layout.world:
        foot, _, _, radius = _world_pole(ctx, layout, pole)
        behind = ctx.camera.to_camera(world_points)[..., 2] > ctx.camera.to_camera(layout.center)[2]
    else:
        foot, radius = layout.center, layout.radius
        behind = points[..., 1] < layout.center[1]
    dx = np.abs(points[..., 0] - foot[0]) / max(radius, 1e-9)
    return np.where(behind, np.clip((dx - 0.9) / 0.35, 0.0, 1.0), 1.0)


def _pole_height(params: RipplesParams, layout: _Layout) -> float:
    return params.pole_height if layout.wall is None else 0.0


def _world_pole(ctx: FrameContext, layout: _Layout, height: float):
    """The pole on screen: (foot (2,), top (2,), waterline minor/major ratio, radius px)."""
    ends = np.stack([layout.center, layout.center + np.array([0.0, height, 0.0])])
    screen, depth, _ = ctx.camera.project(ends, ctx.width, ctx.height)
    ray = layout.center - np.asarray(ctx.camera.position, dtype=np.float64)
    ratio = float(np.clip(abs(ray[1]) / max(np.linalg.norm(ray), 1e-9), 0.02, 1.0))
    return screen[0], screen[1], ratio, float(layout.radius * ctx.camera.scale_at(depth[0], ctx.height))


def _line_taper(s: np.ndarray) -> np.ndarray:
    return np.clip(np.minimum(s, 1.0 - s) / _LINE_TAPER, 0.0, 1.0)


def _add(outlines: dict, rows, vertices, codes, depths):
    """File each row's outline (and its mark's depth, None in screen space) under the row."""
    per = len(codes) // len(rows)
    for k, row in enumerate(rows):
        depth = None if depths is None else float(depths[k])
        outlines.setdefault(row, []).append((vertices[k * per:(k + 1) * per], codes[k * per:(k + 1) * per], depth))


def _anchors(ctx, params, layout: _Layout, radii, s, phases) -> np.ndarray | None:
    """Camera depth of each ripple's anchor: a ring's centre (`s` None), or the middle of a
    line along an embankment or of a split ripple's piece (`s` (R,) its driving parameter there)."""
    if not layout.world:
        return None
    if s is None:
        anchors = np.broadcast_to(layout.center, (len(radii), 3))
    else:
        anchors = skeleton_points(params, layout, radii, s[:, None], phases)[:, 0]
    return ctx.camera.to_camera(anchors)[..., 2]


def _ripples_group(params, ctx, layout: _Layout, ripples: _Ripples, seeds: Seeds) -> tuple[Group, list]:
    phases = seeds.uniform(ripples.ids, _RippleStream.PHASE)
    pole = _pole_height(params, layout)
    outlines: dict[int, list] = {}
    skeletons: list[tuple[int, np.ndarray]] = []
    lines = layout.wall is not None
    closed = np.flatnonzero(ripples.split <= 0)
    if len(closed):
        guides = _RING_GUIDES + lines
        s = np.broadcast_to(np.arange(guides) / (guides - lines), (len(closed), guides))
        world_points = skeleton_points(params, layout, ripples.radii[closed], s, phases[closed])
        points, scale, depths = _project(ctx, layout, world_points)
        mask = _occlusion(ctx, layout, points, world_points, pole) * (_line_taper(s) if lines else 1.0)
        inner, outer = _stroke_widths(layout, ripples, seeds, closed, s, mask * scale)
        # Left of travel is outward for these skeletons (they run clockwise on screen).
        vertices, codes = stroke_outline(points, outer, inner, closed=not lines)
        middle = np.full(len(closed), 0.5) if lines else None
        _add(outlines, closed, vertices, codes,
             _anchors(ctx, params, layout, ripples.radii[closed], middle, phases[closed]))
        skeletons.extend(_skeletons(closed, points, depths))
    split = np.flatnonzero(ripples.split > 0)
    if len(split):
        rows, starts, ends = _pieces(seeds, ripples, split)
        u = np.linspace(0.0, 1.0, _PIECE_GUIDES)
        s = starts[:, None] + u * (ends - starts)[:, None]
        fade = np.clip(ripples.split[rows] / _SHAPE_FADE, 0.0, 1.0)[:, None]
        shape = (1 - fade) + fade * np.sin(np.pi * u)[None, :]
        s = s if lines else s % 1.0
        world_points = skeleton_points(params, layout, ripples.radii[rows], s, phases[rows])
        points, scale, depths = _project(ctx, layout, world_points)
        mask = shape * _occlusion(ctx, layout, points, world_points, pole) * scale
        if lines:
            mask = mask * _line_taper(s)
        inner, outer = _stroke_widths(layout, ripples, seeds, rows, s, mask)
        vertices, codes = stroke_outline(points, outer, inner)
        middle = 0.5 * (starts + ends)
        _add(outlines, rows, vertices, codes,
             _anchors(ctx, params, layout, ripples.radii[rows], middle if lines else middle % 1.0, phases[rows]))
        skeletons.extend(_skeletons(rows, points, depths))
    children = []
    for row in sorted(outlines):
        vertices = np.concatenate([v for v, _, _ in outlines[row]])
        codes = np.concatenate([c for _, c, _ in outlines[row]])
        # A whole ripple is one mark; a split one has a depth per piece (one subpath each).
        depths = [d for _, _, d in outlines[row]]
        depth = depths[0] if ripples.split[row] <= 0 or depths[0] is None else np.array(depths)
        children.append(Group(f"ripple-{ripples.ids[row] + params.count}",
                              (Path("stroke", vertices, codes, params.ripple, depth=depth),)))
    return Group("ripples", tuple(children)), skeletons


def _skeletons(rows, points, depths) -> list[tuple]:
    """(row, skeleton points, their depths or None) per ripple drawn, for the debug group."""
    return [(row, points[k], None if depths is None else depths[k]) for k, row in enumerate(rows)]


def _object_group(params: RipplesParams, ctx: FrameContext, layout: _Layout) -> Group:
    # The object's parts are anchored at its centre on the water (the pole's top at the top).
    depth = float(ctx.camera.to_camera(layout.center)[2]) if layout.world else None
    if layout.outline is not None:
        hull = layout.outline if not layout.world else _project(ctx, layout, layout.outline)[0]
        vertices, codes = cubic_subpaths(catmull_rom_beziers(hull[::4], closed=True), closed=True)
        return Group("object", (Path("hull", vertices, codes, params.object_color, depth=depth),))
    height = _pole_height(params, layout)
    if layout.world:   # the pole on screen, drawn as in 2D from its projected foot and top
        center, top, ratio, r = _world_pole(ctx, layout, height)
        top_depth = float(ctx.camera.to_camera(layout.center + np.array([0.0, height, 0.0]))[2])
    else:
        center, r, ratio = layout.center, layout.radius, params.perspective
        top = layout.center - np.array([0.0, height])
        top_depth = None
    waterline = ellipse_beziers(center, r, ratio * r)
    vertices, codes = cubic_subpaths(waterline, closed=True)
    children = [Path("waterline", vertices, codes, params.object_color, depth=depth)]
    if height > 0:
        cap = ellipse_beziers(top, r, ratio * r)[0]
        # The pole: the waterline's near half, up both sides, and the top cap's far half.
        near, far = waterline[0][:2], cap[2:]
        body = np.concatenate([near, _straight(near[-1, 3], far[0, 0]), far, _straight(far[-1, 3], near[0, 0])])
        vertices, codes = cubic_subpaths(body[None], closed=True)
        shade = params.object_color.mix(Color(1, 1, 1, params.object_color.a), 0.18)
        children.append(Path("pole", vertices, codes, params.object_color, depth=depth))
        top_vertices, top_codes = cubic_subpaths(cap[None], closed=True)
        children.append(Path("pole-top", top_vertices, top_codes, shade, depth=top_depth))
    return Group("object", tuple(children))


def _straight(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack([a, a + (b - a) / 3, a + 2 * (b - a) / 3, b])[None]


def _debug_group(params: RipplesParams, ripples: _Ripples, skeletons: list) -> Group:
    return Group("debug", tuple(Dots(f"skeleton-{ripples.ids[row] + params.count}-{k}", points, 1.0,
                                     Color(1, 0, 0, 0.8), depths)
                                for k, (row, points, depths) in enumerate(skeletons)))


def cost(params: RipplesParams, ctx: FrameContext) -> float:
    """Elements of a frame: `count` ripples alive (and one being born), each a closed ring
    outline or up to _CELLS pieces, and the object."""
    ring = 2 * (3 * (_RING_GUIDES + 1) + 2)
    pieces = _CELLS[1] * (3 * (2 * _PIECE_GUIDES + 2) + 2)
    ripples = params.count + 2
    outline = len(params.outline or ())
    if ctx.space == "world":     # sizes in metres: their screen size follows the camera
        reach, width = ctx.size, 0.05 * ctx.size
    else:
        reach, width = params.max_radius, params.width
    return (ripples * (max(ring, pieces) + _cost.NODE) + 3 * outline + 200
            + _cost.painted(ripples, 4 * math.pi * reach * width, ctx) + _cost.painted(3, reach * reach, ctx))


@register("ripples", RipplesParams, parts=("object", "ripples"), background="#3f6f8e", spaces=("screen", "world"),
          cost=cost, cost_drivers=("count", "max_radius", "width", "outline"))
def draw(params: RipplesParams, ctx: FrameContext) -> list[Group]:
    """Concentric brush-stroke ripples around a pole, a rock or a boat."""
    layout = _layout(params, ctx)
    ripples = _ripples(params, ctx, layout)
    group, skeletons = _ripples_group(params, ctx, layout, ripples, ctx.seeds.child("ripples"))
    parts = ([_object_group(params, ctx, layout)] if params.draw_object and layout.wall is None else []) + [group]
    if ctx.debug:
        parts.append(_debug_group(params, ripples, skeletons))
    return parts
