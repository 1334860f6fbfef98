"""Pavement: the source's reference scene for painterly surfaces — paving blocks in
watercolour on a ground plane in perspective, each block lit by its tilted normal, with
darker broken joints. Groups: `mortar`, `wash`, `particles`, `boundaries`. The model,
its rules and the source's names: docs/models.md, section pavement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..brush import BOIL_DOC, LineStyle, SurfaceStyle, painterly_surface, shading, still_until_boil
from ..brush.boil import Boil, boil_table
from ..brush.keys import combine
from ..display import Color, Group, Path, Stroke, polyline
from ..geometry import polygon_area
from ..params import choice, color as color_param, derived, integer, number, point, table
from . import _cost
from .base import FrameContext, check_direction, register

REFERENCE_SIZE = 400.0


class _BlockStream(IntEnum):
    """Per-block draws on the blocks node, which is also the blocks' painterly surface
    node (`SurfaceStream`). COLOR_VARIATION is a `shading.vary_seeded` variation."""

    TILT_X = 71          # the block's normal
    TILT_Y = 72
    COLOR_VARIATION = 7


@dataclass(frozen=True)
class PavementParams:
    """Watercolour pavement: lit paving blocks with darker painterly joints."""

    columns: int = integer(8, "blocks across the far edge of the pavement", 1, 60)
    pattern: str = choice("running", ("running", "grid"), "running bond (rows offset half a block) or grid")
    perspective: float = number(0.45, "the far edge is this share narrower than the near edge (0 = from above)",
                                0.0, 0.9)
    # After columns and perspective: the rows' default is worked out from them.
    rows: int = integer(derived(lambda p, ctx: _default_rows(_ground_quad(ctx, p.perspective), p.columns,
                                                             p.perspective),
                                "the count making the nearest blocks about 0.6 as deep as wide (0.8 from above)"),
                        "rows of blocks", 1, 120)
    gap: float = number(0.08, "joint width, as a share of a block's smaller side", 0.0, 0.45)
    color: Color = color_param("#b89c7c", "base block colour")
    color_jitter: float = number(0.06, "block colour variance (value and warm/cool shifts)", 0.0, 0.4)
    mortar: Color = color_param("#857a6c", "joint (ground) colour")
    tilt: float = number(0.12, "random tilt of each block's normal", 0.0, 0.6, units="rad")
    light: tuple = point((-0.5, 0.35, 0.8), "direction toward the light (ground x right, y away, z up)",
                         optional=False, dimension=3, units="")
    lighting: float = number(2.6, "exaggeration of N·L into value and hue shifts (0 = flat)", 0.0, 12.0)
    light_color: Color = color_param("#fff0cc", "colour lit blocks move toward")
    shadow_color: Color = color_param("#4c5070", "colour shaded blocks move toward")
    depth_color: Color = color_param("#d5dbe2", "aerial-perspective colour at the far edge")
    depth: float = number(0.35, "mix toward depth_color at the far edge", 0.0, 1.0)
    piece: float = number(70.0, "subdivision piece size at the reference size (shorter side 400 px)", 4.0, 400.0,
                          units="px")
    particles: float = number(4.0, "interior particles per piece (source: PrtlN0)", 0.0, 200.0)
    particle_jitter: float = number(2.0, "particle count variance per piece (source: V)", 0.0, 100.0)
    bleed: float = number(2.5, "diffusion band width at the reference size (source: DPrtlW)", 0.0, 40.0, units="px")
    line_width: float = number(1.4, "boundary line width at the reference size", 0.1, 20.0, units="px")
    line_jitter: float = number(0.7, "boundary line jitter at the reference size (source: V(LineP))", 0.0, 10.0,
                                units="px")
    breaks: float = number(0.3, "chance a boundary sub-segment breaks away", 0.0, 1.0)
    boil: Boil | None = table(None, BOIL_DOC, boil_table)

    def __post_init__(self):
        check_direction("light", self.light)


def _visible_blocks(params: PavementParams, ctx: FrameContext):
    """(ground quad, screen corners (n, 4, 2), centres, identities, brush scale) of the
    blocks that reach the frame."""
    unit = ctx.size / REFERENCE_SIZE
    quad = _ground_quad(ctx, params.perspective)
    blocks, centers, keys = _blocks(params)
    screen = _project(quad, blocks)
    visible = _on_screen(screen, ctx.width, ctx.height, 4.0 * unit)
    screen, centers, keys = screen[visible], centers[visible], keys[visible]
    area = np.abs(polygon_area(screen))
    scale = np.clip(np.sqrt(area / area.max()), 0.3, 1.0) * unit
    return quad, screen, centers, keys, scale


def cost(params: PavementParams, ctx: FrameContext) -> float:
    """Elements of a frame: every visible block's painterly surface, and the mortar wash."""
    _, screen, _, _, scale = _visible_blocks(params, ctx)
    return _cost.surface(list(screen), _block_style(params), scale, True, ctx) + 100 + _cost.painted(1, math.inf, ctx)


@register("pavement", PavementParams, parts=("mortar", "wash", "particles", "boundaries"), background="#f3ede1",
          frame_key=still_until_boil, cost=cost, cost_drivers=("columns", "rows", "particles", "piece"))
def draw(params: PavementParams, ctx: FrameContext) -> list[Group]:
    """A pavement of paving blocks in watercolour, lit, with darker joints."""
    unit = ctx.size / REFERENCE_SIZE
    quad, screen, centers, keys, scale = _visible_blocks(params, ctx)
    seeds = ctx.seeds.child("blocks")
    base = _block_colors(params, seeds, keys, centers)
    surface = painterly_surface(list(screen), base, seeds, ids=keys, scale=scale, boil=params.boil,
                                frame=ctx.index, style=_block_style(params))
    groups = [_mortar(params, ctx, quad, unit)] + surface.groups()
    if ctx.debug:
        groups.append(_debug(quad, screen))
    return groups


def _block_style(params: PavementParams) -> SurfaceStyle:
    return SurfaceStyle(piece=params.piece, particles=params.particles, particle_jitter=params.particle_jitter,
                        bleed=params.bleed, bleed_density=0.1, particle_size=0.8, particle_variance=0.2,
                        particle_alpha=0.8,
                        boundary=LineStyle(step=6.0, run=5, width=params.line_width, jitter=params.line_jitter,
                                           breaks=params.breaks))


def _mortar(params: PavementParams, ctx: FrameContext, quad, unit: float) -> Group:
    """The joints: one opaque wash over the whole ground, no outline; the blocks' bleed
    particles speckle it."""
    margin = 8.0 * unit
    ground = np.array([[-margin, -margin], [ctx.width + margin, -margin], [ctx.width + margin, ctx.height + margin],
                       [-margin, ctx.height + margin]])
    style = SurfaceStyle(piece=None, particles=0.0, particle_jitter=0.0, bleed=0.0, boundary=None,
                         fill_alpha=1.0, rim=0.0)
    surface = painterly_surface([ground], shading.rgba(params.mortar), ctx.seeds.child("mortar"),
                                style=style, scale=unit, boil=params.boil, frame=ctx.index)
    return Group("mortar", surface.wash)


def _ground_quad(ctx: FrameContext, perspective: float) -> np.ndarray:
    """Corners (near-left, near-right, far-right, far-left) of the pavement on screen."""
    width, height = ctx.width, ctx.height
    margin = 12.0 * (ctx.size / REFERENCE_SIZE)
    half_far = 0.5 * width + margin
    half_near = half_far / (1.0 - perspective)
    middle = 0.5 * width
    near, far = height + margin, -margin
    return np.array([[middle - half_near, near], [middle + half_near, near], [middle + half_far, far],
                     [middle - half_far, far]])


def _homography(quad: np.ndarray) -> np.ndarray:
    """3x3 projective map of the unit square (u right, v up the pavement) onto `quad`."""
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = quad
    dx1, dx2, dx3 = x1 - x2, x3 - x2, x0 - x1 + x2 - x3
    dy1, dy2, dy3 = y1 - y2, y3 - y2, y0 - y1 + y2 - y3
    if abs(dx3) < 1e-12 and abs(dy3) < 1e-12:
        g = h = 0.0
    else:
        det = dx1 * dy2 - dx2 * dy1
        g = (dx3 * dy2 - dx2 * dy3) / det
        h = (dx1 * dy3 - dx3 * dy1) / det
    # Heckbert's square-to-quad with corners (0,0)→q0, (1,0)→q1, (1,1)→q2, (0,1)→q3.
    return np.array([[x1 - x0 + g * x1, x3 - x0 + h * x3, x0],
                     [y1 - y0 + g * y1, y3 - y0 + h * y3, y0],
                     [g, h, 1.0]])


def _project(quad: np.ndarray, points) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    matrix = _homography(quad)
    flat = points.reshape(-1, 2)
    mapped = np.c_[flat, np.ones(len(flat))] @ matrix.T
    return (mapped[:, :2] / mapped[:, 2:]).reshape(points.shape)


def _default_rows(quad: np.ndarray, columns: int, perspective: float) -> int:
    """Rows making the nearest blocks about 0.6 (0.8 from above) as deep as wide."""
    near_width = (quad[1, 0] - quad[0, 0]) / columns
    ratio = 0.8 if perspective == 0 else 0.6
    candidates = np.arange(1, 121)
    heights = quad[0, 1] - _project(quad, np.stack([np.full(len(candidates), 0.5), 1.0 / candidates], -1))[:, 1]
    return int(candidates[np.argmin(np.abs(heights - ratio * near_width))])


def _blocks(params: PavementParams):
    """Block corners in the unit square (n, 4, 2), their centres and identities."""
    columns, rows = params.columns, params.rows
    row = np.repeat(np.arange(rows), columns + 1)
    column = np.tile(np.arange(-1, columns), rows)
    shift = 0.5 * (row % 2) if params.pattern == "running" else np.zeros(len(row))
    u0, u1 = (column + shift) / columns, (column + shift + 1) / columns
    v0, v1 = row / rows, (row + 1) / rows
    joint = 0.5 * params.gap * min(1.0 / columns, 1.0 / rows)
    keep = (u1 > 0) & (u0 < 1)
    u0, u1, v0, v1 = u0[keep] + joint, u1[keep] - joint, v0[keep] + joint, v1[keep] - joint
    # Corners clockwise on screen (v runs up the screen): near-left, far-left, far-right, near-right.
    corners = np.stack([np.stack([u0, v0], -1), np.stack([u0, v1], -1), np.stack([u1, v1], -1),
                        np.stack([u1, v0], -1)], axis=1)
    centers = corners.mean(axis=1)
    return corners, centers, combine(row[keep], column[keep] + 1)


def _on_screen(polygons: np.ndarray, width: int, height: int, margin: float) -> np.ndarray:
    low, high = polygons.min(axis=1), polygons.max(axis=1)
    return ((high[:, 0] > -margin) & (low[:, 0] < width + margin)
            & (high[:, 1] > -margin) & (low[:, 1] < height + margin))


def _block_colors(params: PavementParams, seeds, keys, centers) -> np.ndarray:
    """Base jittered per block, then lit by its tilted normal and hazed with depth."""
    count = len(keys)
    base = shading.vary_seeded(np.broadcast_to(shading.rgba(params.color), (count, 4)), seeds, keys,
                              params.color_jitter, stream=_BlockStream.COLOR_VARIATION)
    tilt_x, tilt_y = seeds.rnd(keys, _BlockStream.TILT_X), seeds.rnd(keys, _BlockStream.TILT_Y)
    normals = np.stack([params.tilt * tilt_x, params.tilt * tilt_y, np.ones(count)], -1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    light = np.asarray(params.light, dtype=np.float64) / np.linalg.norm(params.light)
    return shading.light(base, normals @ light, pivot=float(light[2]), contrast=params.lighting,
                        light_color=params.light_color, shadow_color=params.shadow_color, depth=centers[:, 1],
                        depth_color=params.depth_color, depth_amount=params.depth, levels=6)


def _debug(quad, screen) -> Group:
    outline = Path("ground", *polyline(quad, closed=True), stroke=Stroke(Color(1, 0, 0, 0.8), 1.5))
    vertices, codes = zip(*(polyline(block, closed=True) for block in screen))
    blocks = Path("blocks", np.concatenate(vertices), np.concatenate(codes), stroke=Stroke(Color(0, 0.4, 1, 0.6), 0.8))
    return Group("debug", (outline, blocks))
