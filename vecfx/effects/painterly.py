"""Painterly: polygons and lines from the scene as watercolour (EFFECTS.md §1.2, §1.3).

Each polygon is a painterly surface in its colour: a wobbly base wash with a pooled
darker rim, translucent patches from its subdivision, granulation particles, bleeding
particles along its edge, and darker broken boundary lines (`outline = false` skips
them, for skies and grounds painted behind other shapes). A polygon with a `normal`
is lit: N·L against `light` (screen x right, y up, z toward the viewer) shifts its
colour toward `light_color` or `shadow_color`, exaggerated by `lighting`, with a face
toward the viewer showing its own colour; `depth` in [0, 1] mixes in `depth_color`.
Each line is a painterly line in its colour (default `line_color`), lit the same way
when it has a `normal`: a polyline, a closed one, or (`curve = true`) the interpolating
spline through its points.

Polygons paint as regions next to each other (a paint-by-numbers layout): all washes
first, in list order, then particles, then boundaries, then the lines. Seeds are fixed
per polygon and line, so a still scene is still unless `boil` asks.

Without `polygons` and `lines` the layer paints a small landscape (sky, hills, a lit
house, a tree and a path) laid out relative to the frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..brush import (BOIL_DOC, LineStyle, SurfaceStyle, painterly_curves, painterly_lines, painterly_surface,
                     still_until_boil, validate_boil)
from ..brush import colour
from ..brush.boil import Boil
from ..brush.tables import Field, Item, describe, item_list
from ..display import Color, Group, Path, Stroke, join_subpaths, polyline
from ..geometry import catmull_rom_beziers, polygon_area
from .base import FrameContext, check_direction, number, point, register, table
from .base import color as colour_param

REFERENCE_SIZE = 400.0

POLYGON_FIELDS = {
    "points": Field("points", "corners [[x, y], ...]", required=True, min_items=3),
    "color": Field("color", "the base colour", required=True),
    "normal": Field("vector", dimension=3),
    "depth": Field("number", low=0.0, high=1.0, default=0.0),
    "outline": Field("flag", default=True),
}
LINE_FIELDS = {
    "points": Field("points", "points [[x, y], ...]", required=True, min_items=2),
    "color": Field("color"),
    "width": Field("number", low=0.0, low_open=True, high=100.0),
    "closed": Field("flag", default=False),
    "curve": Field("flag", default=False),
    "normal": Field("vector", dimension=3),
    "depth": Field("number", low=0.0, high=1.0, default=0.0),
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


@dataclass(frozen=True)
class PainterlyParams:
    """Polygons and lines painted as watercolour surfaces and painterly lines."""

    polygons: tuple | None = table(None, describe("polygon", POLYGON_FIELDS), validate_polygons)
    lines: tuple | None = table(None, describe("line", LINE_FIELDS), validate_lines)
    light: tuple = point((-0.5, 0.6, 0.62), "direction toward the light (screen x right, y up, z to the viewer)",
                         optional=False, dimension=3, units="")
    lighting: float = number(1.2, "exaggeration of N·L into value and hue shifts", 0.0, 12.0)
    light_color: Color = colour_param("#fff3d6", "colour lit faces move toward")
    shadow_color: Color = colour_param("#3d4166", "colour shaded faces move toward")
    depth_color: Color = colour_param("#cfd8e3", "aerial-perspective colour (polygons' depth 1)")
    depth_amount: float = number(0.5, "mix toward depth_color at depth 1", 0.0, 1.0)
    piece: float = number(26.0, "subdivision piece size at the reference size (shorter side 400 px)", 4.0, 400.0,
                          units="px")
    particles: float = number(7.0, "interior particles per piece (source: PrtlN0)", 0.0, 200.0)
    particle_jitter: float = number(3.0, "particle count variance per piece (source: V)", 0.0, 100.0)
    bleed: float = number(3.0, "diffusion band width at the reference size (source: DPrtlW)", 0.0, 40.0, units="px")
    line_color: Color = colour_param("#3a2f2a", "colour of lines that give none")
    line_width: float = number(1.6, "line width at the reference size", 0.1, 40.0, units="px")
    line_jitter: float = number(0.8, "line jitter at the reference size (source: V(LineP))", 0.0, 20.0, units="px")
    step: float = number(5.0, "line resampling increment at the reference size (source: du)", 0.5, 100.0, units="px")
    breaks: float = number(0.25, "chance a line sub-segment breaks away", 0.0, 1.0)
    color_jitter: float = number(0.06, "line colour jitter per sub-segment (source: V(LineC))", 0.0, 1.0)
    boil: Boil | None = table(None, BOIL_DOC, validate_boil)

    def __post_init__(self):
        check_direction("light", self.light)


@register("painterly", PainterlyParams, parts=("wash", "particles", "boundaries", "lines"),
          frame_key=still_until_boil,
          background="#f3ede1")
def draw(params: PainterlyParams, ctx: FrameContext) -> list[Group]:
    """Watercolour polygons and painterly lines given in the scene."""
    unit = ctx.size / REFERENCE_SIZE
    polygons, lines = params.polygons, params.lines
    if polygons is None and lines is None:
        polygons, lines = _landscape(ctx.width, ctx.height)
    line_style = LineStyle(step=params.step, width=params.line_width, jitter=params.line_jitter,
                           breaks=params.breaks, color_jitter=params.color_jitter)
    groups = _surfaces(polygons or (), params, ctx, unit, line_style)
    groups.append(Group("lines", tuple(_lines(lines or (), params, ctx, unit, line_style))))
    if ctx.debug:
        groups.append(_debug(polygons or (), lines or (), unit))
    return groups


def _lit(items, base: np.ndarray, params: PainterlyParams) -> np.ndarray:
    """Base colours lit by each item's normal (if it has one) and hazed by its depth."""
    light = np.asarray(params.light, dtype=np.float64) / np.linalg.norm(params.light)
    lit = np.array([item.normal is not None for item in items])
    if lit.any():
        normals = np.array([item.normal if item.normal is not None else (0.0, 0.0, 1.0) for item in items])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        shaded = colour.light(base, normals @ light, pivot=float(light[2]), contrast=params.lighting,
                              light_color=params.light_color, shadow_color=params.shadow_color)
        base = np.where(lit[:, None], shaded, base)
    depth = np.array([item.depth for item in items])
    return colour.light(base, np.zeros(len(base)), pivot=0.0, contrast=0.0, light_color=params.light_color,
                        shadow_color=params.shadow_color, depth=depth, depth_color=params.depth_color,
                        depth_amount=params.depth_amount)


def _surfaces(polygons, params: PainterlyParams, ctx: FrameContext, unit: float, line_style) -> list[Group]:
    if not polygons:
        return [Group("wash"), Group("particles"), Group("boundaries")]
    base = _lit(polygons, np.stack([colour.rgba(item.color) for item in polygons]), params)
    style = SurfaceStyle(piece=params.piece, particles=params.particles, particle_jitter=params.particle_jitter,
                         bleed=params.bleed, boundary=line_style)
    surface = painterly_surface([np.asarray(item.points) for item in polygons], base, ctx.seeds.child("polygons"),
                                style=style, scale=unit, outline=[item.outline for item in polygons],
                                boil=params.boil, frame=ctx.index)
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
                      np.stack([colour.rgba(lines[i].color or params.line_color) for i in members]), params)
        scale = np.array([(lines[i].width or params.line_width) / params.line_width for i in members]) * unit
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


def _item(fields: dict, **values) -> Item:
    """A built-in landscape item with the schema's defaults, like a validated one."""
    return Item({**{name: spec.default for name, spec in fields.items()}, **values})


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


def _debug(polygons, lines, unit: float) -> Group:
    shapes = [polyline(np.asarray(item.points), closed=True) for item in polygons]
    shapes += [polyline(np.asarray(item.points), closed=item.closed) for item in lines]
    vertices, codes = join_subpaths(shapes)
    return Group("debug", (Path("outlines", vertices, codes, stroke=Stroke(Color(1, 0, 0, 0.7), 0.8 * unit)),))
