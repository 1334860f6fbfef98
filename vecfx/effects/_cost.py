"""Estimating what one frame of an effect will draw, before drawing it.

Every built-in effect registers `cost(params, ctx)`: the elements its frame is expected
to hold, in one unit that tracks what Cairo spends rasterising them (the PNG backend is
the slowest and the hungriest; measured at 1920x1080 on the project's 2-core machines):

- a path vertex is one element (~2-6 µs, ~0.2-1.3 KB while Cairo fills or strokes it);
- a dot is DOT elements: Cairo draws it as a closed four-arc path (~10 µs, ~1.9 KB when
  hundreds of thousands share one fill);
- painted area counts too, one element per AREA_PER_ELEMENT px² (1-3 ns a pixel, the
  most where large translucent shapes overlap): a few huge shapes cost more than many
  small ones;
- every display node (a Path or Dots, often with its own group) is NODE elements: its
  fixed cost (~250 µs in the PNG backend, ~100 µs of model and SVG work) is what makes
  ten thousand small puffs slower than a million dots in one batch.

The scene sums the layers' estimates and refuses frames past
`vecfx.params.ELEMENTS_PER_FRAME` (docs/limits.md). Estimates follow the models' own counts;
they aim at the right size (within a small factor), not at an exact count.
"""

from __future__ import annotations

import math

import numpy as np

DOT = 2.0
AREA_PER_ELEMENT = 2000.0
NODE = 100.0


def painted(count: float, area: float, ctx) -> float:
    """Elements for `count` shapes of `area` px² each (each covers at most the frame)."""
    return count * min(max(area, 0.0), ctx.width * ctx.height) / AREA_PER_ELEMENT


def dots(count: float, radius: float, ctx) -> float:
    """Elements for `count` dots of `radius` px."""
    return count * DOT + painted(count, math.pi * radius * radius, ctx)


def outlines(count: float, vertices: float, area: float, ctx) -> float:
    """Elements for `count` filled or stroked outlines of `vertices` each, covering `area` px²."""
    return count * vertices + painted(count, area, ctx)


def polyline_length(points) -> float:
    """Length of the polyline through `points` (control points: about the curve's length)."""
    points = np.asarray(points, dtype=np.float64)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=-1).sum()) if len(points) > 1 else 0.0


def depth_scale(ctx, point) -> float:
    """Px per world unit at a world point (the frame's size if it is behind the camera)."""
    _, depth, _ = ctx.camera.project(np.asarray(point, dtype=np.float64), ctx.width, ctx.height)
    return float(ctx.camera.scale_at(max(float(depth), 1e-3), ctx.height))


_COLOR_BATCHES = 2000   # distinct quantised colours a painterly surface's Paths come in, at most (measured)


def _perimeters_and_areas(polygons) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(perimeter, |area|, vertex count) of each polygon (N_i, 2)."""
    perimeters, areas, counts = [], [], []
    for polygon in polygons:
        points = np.asarray(polygon, dtype=np.float64)
        following = np.roll(points, -1, axis=0)
        perimeters.append(float(np.linalg.norm(following - points, axis=1).sum()))
        areas.append(abs(float(np.sum(points[:, 0] * following[:, 1] - following[:, 0] * points[:, 1]))) / 2)
        counts.append(len(points))
    return np.array(perimeters), np.array(areas), np.array(counts)


def line_dabs(lengths, scale, style) -> np.ndarray:
    """Sub-segments of painterly lines `lengths` px long: one per `run` increments of `step`."""
    return np.maximum(1.0, np.asarray(lengths) / (style.step * style.run * np.asarray(scale)))


def dab_vertices(style) -> float:
    """Vertices of one painterly-line sub-segment's outline (2 run + 4 Béziers)."""
    return 3 * (2 * style.run + 4) + 2


def surface(polygons, style, scale, outline, ctx) -> float:
    """Elements of painterly surfaces (brush.painterly_surface) over screen polygons:
    the wash outline, the pieces (a patch and its particles each), the bleed dots and
    the boundary lines, and the wash and pieces painted over each polygon. `outline`
    says which polygons have boundary lines: a flag per polygon, or one for all."""
    if not len(polygons):
        return 0.0
    perimeter, area, corners = _perimeters_and_areas(polygons)
    scale = np.broadcast_to(np.asarray(scale, dtype=np.float64), perimeter.shape)
    wash = 3 * (perimeter / (style.edge_step * scale) + corners) + 2
    groups, patches = np.ones_like(area), 0.0
    if style.piece is not None:      # no piece size: no subdivision
        piece = np.maximum(style.piece * scale, np.sqrt(2.0 * area / style.max_pieces))
        groups = corners - 2 + 3.0 * area / (0.5 * piece * piece)     # bisection overshoots its target
        patches = 20 * groups
    particles = groups * (style.particles + style.particle_jitter)
    bleed = style.bleed_density * perimeter / scale if style.bleed > 0 else 0.0 * perimeter
    lines = 0.0
    if style.boundary is not None:
        drawn = np.broadcast_to(np.asarray(outline, dtype=bool), perimeter.shape)
        lines = drawn * (line_dabs(perimeter, scale, style.boundary) + corners) * dab_vertices(style.boundary)
    counted = float(np.sum(wash + patches + DOT * (particles + bleed) + lines))
    # Nodes: one Path per distinct (quantised) colour of wash, pieces and lines.
    nodes = min(3 * len(polygons), _COLOR_BATCHES)
    return counted + NODE * nodes + sum(painted(2, a, ctx) for a in area)
