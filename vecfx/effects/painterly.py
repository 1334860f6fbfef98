"""Painterly: polygons and lines from the scene as watercolour — each polygon a painterly
surface, lit by its normal and hazed by its depth, each line a painterly line; without
either, a small landscape. Groups: `wash`, `particles`, `boundaries`, `lines`. The
model, its rules and the source's names: docs/models.md, section painterly.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..brush import (
    BOIL_DOC,
    LineStyle,
    SurfaceStyle,
    painterly_curves,
    painterly_lines,
    painterly_surface,
    shading,
    still_until_boil,
)
from ..brush.boil import Boil, boil_table
from ..display import Color, Group, Path, Stroke, join_subpaths, polyline
from ..geometry import catmull_rom_beziers, polygon_area
from ..params import Item, color as color_param, derived, describe, item_list, number, point, record_field, table
from . import _cost
from .base import FrameContext, check_direction, register

REFERENCE_SIZE = 400.0

POLYGON_FIELDS = {
    "points": record_field("points", "corners [[x, y], ...]", required=True, min_items=3),
    "color": record_field("color", "the base colour", required=True),
    "normal": record_field("point", dimension=3),
    "depth": record_field("number", low=0.0, high=1.0, default=0.0),
    "outline": record_field("flag", default=True),
}
LINE_FIELDS = {
    "points": record_field("points", "points [[x, y], ...]", required=True, min_items=2),
    "color": record_field("color"),
    "width": record_field("number", low=0.0, low_open=True, high=100.0),
    "closed": record_field("flag", default=False),
    "curve": record_field("flag", default=False),
    "normal": record_field("point", dimension=3),
    "depth": record_field("number", low=0.0, high=1.0, default=0.0),
}


def _check_polygon(item, where: str) -> None:
    if abs(polygon_area(item.points)) < 1e-6:
        raise ValueError(f"{where}.points: the polygon has no area")
    check_direction(f"{where}.normal", item.normal)


def _check_line(item, where: str) -> None:
    check_direction(f"{where}.normal", item.normal)
    if item.closed and len(item.points) < 3:
        raise ValueError(f"{where}.points: a closed line needs at least 3 points, got {len(item.points)}")


validate_polygons = item_list("polygons", POLYGON_FIELDS, _check_polygon)
validate_lines = item_list("lines", LINE_FIELDS, _check_line)


def _item(fields: dict, **values) -> Item:
    """A built-in landscape item with the schema's defaults, like a validated one."""
    return Item({**{name: spec.default for name, spec in fields.items()}, **values})


@functools.lru_cache(maxsize=8)
def _landscape(width: int, height: int):
    """Sky, two hills, a house with lit walls and roof, a tree, a path and the sun."""
    def at(*points):
        return tuple((x * width, y * height) for x, y in points)

    def area(color, *points, **values):
        return _item(POLYGON_FIELDS, points=at(*points), color=color, **values)

    def line(color, width, *points, **values):
        return _item(LINE_FIELDS, points=at(*points), color=color, width=width, **values)

    polygons = (
        area("#a9c6df", (-0.02, -0.02), (1.02, -0.02), (1.02, 0.62), (-0.02, 0.62), outline=False),
        area("#8aa37a", (-0.02, 0.62), (0.2, 0.5), (0.45, 0.56), (0.7, 0.46), (1.02, 0.55), (1.02, 0.7),
             (-0.02, 0.7), depth=0.6, outline=False),
        area("#9cb06a", (-0.02, 0.68), (0.35, 0.63), (0.7, 0.66), (1.02, 0.62), (1.02, 1.02), (-0.02, 1.02),
             outline=False),
        area("#e3cfa4", (0.36, 0.5), (0.58, 0.5), (0.58, 0.78), (0.36, 0.78), normal=(0.0, 0.0, 1.0)),
        area("#e3cfa4", (0.58, 0.5), (0.7, 0.44), (0.7, 0.7), (0.58, 0.78), normal=(0.9, 0.0, 0.45)),
        area("#b5523b", (0.33, 0.51), (0.45, 0.33), (0.6, 0.33), (0.58, 0.51), normal=(-0.2, 0.8, 0.55)),
        area("#b5523b", (0.58, 0.51), (0.6, 0.33), (0.72, 0.29), (0.71, 0.45), normal=(0.7, 0.5, 0.3)),
        area("#6b4a33", (0.44, 0.62), (0.5, 0.62), (0.5, 0.78), (0.44, 0.78)),
        area("#4c6a8a", (0.39, 0.55), (0.42, 0.55), (0.42, 0.6), (0.39, 0.6)),
        area("#4c6a8a", (0.52, 0.55), (0.555, 0.55), (0.555, 0.6), (0.52, 0.6)),
        area("#4f7a45", (0.12, 0.38), (0.2, 0.3), (0.27, 0.38), (0.28, 0.5), (0.2, 0.56), (0.11, 0.5),
             normal=(-0.3, 0.3, 0.9)),
    )
    lines = (
        line("#5a3d2b", 3.2, (0.195, 0.54), (0.2, 0.66)),
        line("#7d6a52", 2.4, (0.47, 0.79), (0.44, 0.86), (0.36, 0.93), (0.3, 1.01), curve=True),
        line("#d98a3a", 2.0, (0.82, 0.12), (0.86, 0.1), (0.88, 0.15), (0.84, 0.18), (0.8, 0.16), closed=True,
             curve=True),
    )
    return polygons, lines


@dataclass(frozen=True)
class PainterlyParams:
    """Polygons and lines painted as watercolour surfaces and painterly lines."""

    # The built-in landscape is drawn whole or not at all: the polygons default to its
    # polygons when no lines are given either (lines are still unresolved here), and the
    # lines to its lines when the polygons are its polygons.
    polygons: tuple = table(derived(lambda p, ctx: _landscape(ctx.width, ctx.height)[0] if p.lines is None else (),
                                    "none; with no lines either, a small landscape laid out on the frame"),
                            describe("polygon", POLYGON_FIELDS), validate_polygons)
    lines: tuple = table(derived(lambda p, ctx: _landscape(ctx.width, ctx.height)[1]
                                 if p.polygons is _landscape(ctx.width, ctx.height)[0] else (),
                                 "none; with the landscape's polygons, its lines"),
                         describe("line", LINE_FIELDS), validate_lines)
    light: tuple = point((-0.5, 0.6, 0.62), "direction toward the light (screen x right, y up, z to the viewer)",
                         optional=False, dimension=3, units="")
    lighting: float = number(1.2, "exaggeration of N·L into value and hue shifts", 0.0, 12.0)
    light_color: Color = color_param("#fff3d6", "colour lit faces move toward")
    shadow_color: Color = color_param("#3d4166", "colour shaded faces move toward")
    depth_color: Color = color_param("#cfd8e3", "aerial-perspective colour (polygons' depth 1)")
    depth_amount: float = number(0.5, "mix toward depth_color at depth 1", 0.0, 1.0)
    piece: float = number(26.0, "subdivision piece size at the reference size (shorter side 400 px)", 4.0, 400.0,
                          units="px")
    particles: float = number(7.0, "interior particles per piece (source: PrtlN0)", 0.0, 200.0)
    particle_jitter: float = number(3.0, "particle count variance per piece (source: V)", 0.0, 100.0)
    bleed: float = number(3.0, "diffusion band width at the reference size (source: DPrtlW)", 0.0, 40.0, units="px")
    line_color: Color = color_param("#3a2f2a", "colour of lines that give none")
    line_width: float = number(1.6, "line width at the reference size", 0.1, 40.0, units="px")
    line_jitter: float = number(0.8, "line jitter at the reference size (source: V(LineP))", 0.0, 20.0, units="px")
    step: float = number(5.0, "line resampling increment at the reference size (source: du)", 0.5, 100.0, units="px")
    breaks: float = number(0.25, "chance a line sub-segment breaks away", 0.0, 1.0)
    color_jitter: float = number(0.06, "line colour jitter per sub-segment (source: V(LineC))", 0.0, 1.0)
    boil: Boil | None = table(None, BOIL_DOC, boil_table)

    def __post_init__(self):
        check_direction("light", self.light)


def _line_style(params: PainterlyParams) -> LineStyle:
    return LineStyle(step=params.step, width=params.line_width, jitter=params.line_jitter, breaks=params.breaks,
                     color_jitter=params.color_jitter)


def _surface_style(params: PainterlyParams, line_style: LineStyle) -> SurfaceStyle:
    return SurfaceStyle(piece=params.piece, particles=params.particles, particle_jitter=params.particle_jitter,
                        bleed=params.bleed, boundary=line_style)


def cost(params: PainterlyParams, ctx: FrameContext) -> float:
    """Elements of a frame: the painterly surfaces of the polygons and the painterly lines."""
    unit = ctx.size / REFERENCE_SIZE
    line_style = _line_style(params)
    total = _cost.surface([item.points for item in params.polygons], _surface_style(params, line_style), unit,
                          [item.outline for item in params.polygons], ctx)
    for item in params.lines:
        scale = item.get("width", params.line_width) / params.line_width * unit
        length = _cost.polyline_length(item.points + (item.points[:1] if item.closed else ()))
        total += float(_cost.line_dabs(length, scale, line_style) + len(item.points)) * _cost.dab_vertices(line_style)
    return total


@register("painterly", PainterlyParams, parts=("wash", "particles", "boundaries", "lines"),
          frame_key=still_until_boil, cost=cost,
          cost_drivers=("polygons", "lines", "particles", "piece", "step", "bleed"),
          background="#f3ede1")
def draw(params: PainterlyParams, ctx: FrameContext) -> list[Group]:
    """Watercolour polygons and painterly lines given in the scene."""
    unit = ctx.size / REFERENCE_SIZE
    line_style = _line_style(params)
    groups = _surfaces(params.polygons, params, ctx, unit, line_style)
    groups.append(Group("lines", tuple(_lines(params.lines, params, ctx, unit, line_style))))
    if ctx.debug:
        groups.append(_debug(params.polygons, params.lines, unit))
    return groups


def _lit(items, base: np.ndarray, params: PainterlyParams) -> np.ndarray:
    """Base colours lit by each item's normal (if it has one) and hazed by its depth."""
    light = np.asarray(params.light, dtype=np.float64) / np.linalg.norm(params.light)
    lit = np.array([item.normal is not None for item in items])
    if lit.any():
        normals = np.array([item.get("normal", (0.0, 0.0, 1.0)) for item in items])     # unlit rows: unused
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        shaded = shading.light(base, normals @ light, pivot=float(light[2]), contrast=params.lighting,
                              light_color=params.light_color, shadow_color=params.shadow_color)
        base = np.where(lit[:, None], shaded, base)
    depth = np.array([item.depth for item in items])
    return shading.light(base, np.zeros(len(base)), pivot=0.0, contrast=0.0, light_color=params.light_color,
                        shadow_color=params.shadow_color, depth=depth, depth_color=params.depth_color,
                        depth_amount=params.depth_amount)


def _surfaces(polygons, params: PainterlyParams, ctx: FrameContext, unit: float, line_style) -> list[Group]:
    if not polygons:
        return [Group("wash"), Group("particles"), Group("boundaries")]
    base = _lit(polygons, np.stack([shading.rgba(item.color) for item in polygons]), params)
    surface = painterly_surface([np.asarray(item.points) for item in polygons], base, ctx.seeds.child("polygons"),
                                style=_surface_style(params, line_style), scale=unit,
                                outline=[item.outline for item in polygons], boil=params.boil, frame=ctx.index)
    return surface.groups()


def _lines(lines, params: PainterlyParams, ctx: FrameContext, unit: float, line_style) -> list[Path]:
    """Straight polylines and spline curves, each batch in one call; widths by scale."""
    paths: list[Path] = []
    seeds = ctx.seeds.child("lines")
    for curve in (False, True):
        members = [i for i, item in enumerate(lines) if item.curve == curve]
        if not members:
            continue
        colors = _lit([lines[i] for i in members],
                      np.stack([shading.rgba(lines[i].get("color", params.line_color)) for i in members]), params)
        scale = np.array([lines[i].get("width", params.line_width) / params.line_width for i in members]) * unit
        if curve:
            curves = [catmull_rom_beziers(np.asarray(lines[i].points), lines[i].closed) for i in members]
            paths += painterly_curves(curves, colors, seeds, ids=np.array(members), style=line_style, scale=scale,
                                      boil=params.boil, frame=ctx.index, name="curve")
        else:
            paths += painterly_lines([np.asarray(lines[i].points) for i in members], colors, seeds,
                                     ids=np.array(members), style=line_style, scale=scale,
                                     closed=[lines[i].closed for i in members], boil=params.boil,
                                     frame=ctx.index, name="line")
    return paths


def _debug(polygons, lines, unit: float) -> Group:
    shapes = [polyline(np.asarray(item.points), closed=True) for item in polygons]
    shapes += [polyline(np.asarray(item.points), closed=item.closed) for item in lines]
    vertices, codes = join_subpaths(shapes)
    return Group("debug", (Path("outlines", vertices, codes, stroke=Stroke(Color(1, 0, 0, 0.7), 0.8 * unit)),))
