"""Props: simple 3D solids (boxes, roofs, planes, cylinders, cones, ellipsoids) in world
space, painted as watercolour with the painter's algorithm, lit by the scene light and
with their brushwork fixed on the solids; without `solids`, a small winter yard. One
group, `props`, holds a `solid-K` group per drawn solid. The model, its rules and the
source's names: docs/models.md, section props.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from ..brush import (
    BOIL_DOC,
    LineStyle,
    SurfaceStyle,
    painterly_curves,
    painterly_surface,
    shading,
    still_until_boil,
)
from ..brush.boil import Boil, boil_key, boil_seeds, boil_table
from ..brush.detail import in_view
from ..brush.keys import combine
from ..brush.nodes import dots, paths_by_color
from ..brush.painterly import SurfaceStream, kept_particles, particle_dots, patch_draws, patch_outlines
from ..brush.polygons import ranks, sample_triangles, triangle_areas
from ..camera import Camera
from ..control import Seeds
from ..display import Color, Dots, Group, Path, Stroke, join_subpaths, polyline
from ..geometry import catmull_rom_beziers
from ..params import (
    Item,
    Reach,
    color as color_param,
    derived,
    describe,
    flag,
    item_list,
    number,
    point,
    record_field,
    table,
)
from . import _cost
from .base import FrameContext, Occluder, check_direction, register

SHAPES = ("box", "roof", "plane", "cylinder", "cone", "ellipsoid")
ROUND_FACETS = 18          # side facets of cylinders and cones
SPHERE_SAMPLES = 18        # points per traced circle on an ellipsoid (outlines are splined)
PIVOT = 0.25               # N·L at which a face shows its own colour
LIT_LEVEL, HIGHLIGHT_LEVEL = 0.0, 0.55      # value bands of round solids (N·L thresholds)
BALL_HIGHLIGHT_LEVEL = 0.75                 # a ball's highlight is a spot, not a band
SHADOW_TONE, LIT_TONE, HIGHLIGHT_TONE = -0.15, 0.35, 0.8   # N·L each band is painted with
NEAR = 0.1                 # metres: solids reaching closer to the camera plane are left out
MIN_EXTENT = 1e-4          # metres: smaller sizes and radii make faces with no direction
BRUSH_RANGE = (0.3, 2.5)
PIN_STEP = 15.0            # brush px: world length of the pieces face edges are cut into
MAX_EDGE_PIECES = 6
MAX_PIECES = 40            # subdivision pieces per face at most (a large wash, large strokes)
EDGE_JITTER = 0.9          # brush px: wash edge wobble
SCREEN_MARGIN = 0.25       # faces are clipped to the frame grown by this share of its size
DOT_DETAIL = 0.5           # px: particles of smaller radius are thinned to it
SPECK = 1.0                # px: particles of smaller radius are specks (brush.painterly.particle_dots)
DOT_STYLE = SurfaceStyle(smallest_dot=DOT_DETAIL, speck=SPECK)   # the surface's particles, thinned
_SHAPE_COLORS = {shape: Color.parse(hex_color) for shape, hex_color in (
    ("box", "#d9c3a0"), ("roof", "#a8503c"), ("plane", "#b9b49a"), ("cylinder", "#8a6a4c"), ("cone", "#4f7a4a"),
    ("ellipsoid", "#eef0f4"))}

SOLID_FIELDS = {
    "shape": record_field("choice", "box, roof, plane, cylinder, cone or ellipsoid", required=True, choices=SHAPES),
    "center": record_field("point", "centre [x, y, z]", dimension=3),
    "base": record_field("point", "centre of the bottom [x, y, z]", dimension=3),
    "size": record_field("point", "extents [x, y, z] (box, roof, plane, ellipsoid)", dimension=3),
    "radius": record_field("number", low=MIN_EXTENT, high=1e5, units="units"),
    "height": record_field("number", low=MIN_EXTENT, high=1e5, units="units"),
    "rotation": record_field("number", "yaw, degrees", low=-36000.0, high=36000.0, default=0.0),
    "color": record_field("color", default=derived(lambda item, _: _SHAPE_COLORS[item.shape],
                                                   "by shape: sand box, brick roof, grey-green plane, brown cylinder, "
                                                   "green cone, white ellipsoid")),
    "outline": record_field("flag", default=True),
}


def _check_solid(item: Item, where: str) -> None:
    if (item.center is None) == (item.base is None):
        raise ValueError(f"{where}.center: give exactly one of center or base")
    shape = item.shape
    if shape in ("box", "roof", "plane"):
        if item.size is None:
            raise ValueError(f"{where}.size: missing (a {shape} needs size [x, y, z])")
        if item.radius is not None or item.height is not None:
            raise ValueError(f"{where}.{'height' if item.radius is None else 'radius'}: "
                             f"not used by a {shape} (give size)")
    if shape in ("cylinder", "cone"):
        for name in ("radius", "height"):
            if getattr(item, name) is None:
                raise ValueError(f"{where}.{name}: missing (a {shape} needs radius and height)")
        if item.size is not None:
            raise ValueError(f"{where}.size: not used by a {shape} (give radius and height)")
    if shape == "ellipsoid":
        if (item.size is None) == (item.radius is None):
            raise ValueError(f"{where}.size: give exactly one of size or radius for an ellipsoid")
        if item.height is not None:
            raise ValueError(f"{where}.height: not used by an ellipsoid (give size or radius)")
    if item.size is not None:
        flat_ok = shape == "plane"
        for axis, extent in zip("xyz", item.size):
            if extent < MIN_EXTENT and not (flat_ok and axis == "y" and extent == 0):
                raise ValueError(f"{where}.size: every extent must be at least {MIN_EXTENT:g} (a plane's y may "
                                 f"be 0), got {list(item.size)}")


validate_solids = item_list("solids", SOLID_FIELDS, _check_solid)


@functools.cache
def default_solids() -> tuple[Item, ...]:
    """A small winter yard in front of the default camera."""
    return validate_solids([
        {"shape": "plane", "center": [0.0, 0.0, 6.0], "size": [40.0, 0.0, 32.0], "color": "#dfe5ee",
         "outline": False},
        {"shape": "box", "base": [-2.6, 0.0, 3.0], "size": [3.2, 1.7, 2.6], "rotation": -25.0, "color": "#d8b98e"},
        {"shape": "roof", "base": [-2.6, 1.7, 3.0], "size": [3.7, 1.3, 3.2], "rotation": -25.0, "color": "#9b4a3a"},
        {"shape": "cylinder", "base": [2.9, 0.0, 4.5], "radius": 0.14, "height": 0.7, "color": "#6e4f37"},
        {"shape": "cone", "base": [2.9, 0.7, 4.5], "radius": 0.95, "height": 2.6, "color": "#3f6e4a"},
        {"shape": "cylinder", "base": [4.6, 0.0, 7.0], "radius": 0.12, "height": 0.5, "color": "#6e4f37"},
        {"shape": "cone", "base": [4.6, 0.5, 7.0], "radius": 0.8, "height": 2.1, "color": "#47774f"},
        {"shape": "ellipsoid", "base": [0.9, 0.0, 0.6], "radius": 0.55, "color": "#f3f5f8"},
        {"shape": "ellipsoid", "base": [0.9, 0.95, 0.6], "radius": 0.4, "color": "#f3f5f8"},
        {"shape": "ellipsoid", "base": [0.9, 1.67, 0.6], "radius": 0.28, "color": "#f3f5f8"},
        {"shape": "ellipsoid", "center": [0.9, 1.93, 0.22], "size": [0.09, 0.09, 0.4], "color": "#e07a2e"},
        {"shape": "cylinder", "base": [0.9, 2.1, 0.6], "radius": 0.2, "height": 0.32, "color": "#2d2b33"},
        {"shape": "cylinder", "base": [-0.4, 0.0, 6.0], "radius": 0.07, "height": 3.2, "color": "#5b4636"},
    ], Reach())


@dataclass(frozen=True)
class PropsParams:
    """Painterly 3D props: boxes, roofs, planes, cylinders, cones and balls, lit and depth-ordered."""

    solids: tuple = table(derived(lambda p, ctx: default_solids(),
                                  "a small winter yard (house, trees, a snowman, a pole) before the default camera"),
                          describe("solid", SOLID_FIELDS), validate_solids)
    light: tuple = point((-0.45, 0.8, -0.4), "direction toward the light, world (follows the scene's light)",
                         optional=False, dimension=3, units="", follows_space=False)
    lighting: float = number(1.3, "exaggeration of N·L into value and hue shifts", 0.0, 12.0)
    light_color: Color = color_param("#fff1d0", "colour lit faces move toward")
    shadow_color: Color = color_param("#3a4068", "colour shaded faces move toward")
    depth_color: Color = color_param("#c9d3df", "aerial-perspective colour")
    haze: float = number(80.0, "distance at which depth_amount of depth_color is mixed in", 1.0, 1e5,
                         low_open=False, units="m")
    depth_amount: float = number(0.45, "mix toward depth_color at the haze distance", 0.0, 1.0)
    brush: float = number(0.012, "metres one brush pixel covers (style lengths × px per metre × brush)",
                          0.0005, 1.0, units="m")
    piece: float = number(26.0, "subdivision piece size, brush px (pieces on the solid are piece × brush metres)",
                          4.0, 400.0)
    particles: float = number(4.0, "interior particles per piece (source: PrtlN0; ± 40%)", 0.0, 200.0)
    bleed: float = number(2.0, "diffusion band width in brush pixels (source: DPrtlW)", 0.0, 40.0)
    line_width: float = number(1.6, "edge line width in brush pixels", 0.1, 40.0)
    line_jitter: float = number(0.8, "edge jitter in brush pixels (source: V(LineP))", 0.0, 20.0)
    boil: Boil | None = table(None, BOIL_DOC, boil_table)
    waterline: float | None = number(None, "world height of the water (follows the scene's water when it sets "
                                     "one): what is below it is under water and not drawn", -1e6, 1e6, units="m",
                                     optional=True)
    submerged: bool = flag(False, "draw the parts of solids below the water line too")

    def __post_init__(self):
        check_direction("light", self.light)


# --- geometry: solids in world space -------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Flat:
    """A solid of planar faces: corners per face (world) and outward normals."""

    center: np.ndarray
    faces: tuple[np.ndarray, ...]
    normals: np.ndarray
    two_sided: bool = False


@dataclass(frozen=True, eq=False)
class _Round:
    """A cylinder or cone: bottom rim (F, 3), top rim (F, 3) or apex (1, 3), side facet
    normals (F, 3) (facet i spans rim points i and i + 1), caps (points, normal)."""

    center: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    normals: np.ndarray
    caps: tuple[tuple[np.ndarray, np.ndarray], ...]


@dataclass(frozen=True, eq=False)
class _Ball:
    """An ellipsoid: world point = center + rotation @ (semi * n) for unit n."""

    center: np.ndarray
    rotation: np.ndarray
    semi: np.ndarray


def _yaw(degrees: float) -> np.ndarray:
    """Rotation about +y turning +x toward +z."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _extent(item: Item) -> np.ndarray:
    if item.shape in ("cylinder", "cone"):
        return np.array([2 * item.radius, item.height, 2 * item.radius])
    if item.shape == "ellipsoid" and item.size is None:
        return np.full(3, 2 * item.radius)
    return np.asarray(item.size, dtype=np.float64)


def solid_center(item: Item) -> np.ndarray:
    """World centre of a validated solid (its `center`, or `base` raised by half its height)."""
    if item.center is not None:
        return np.asarray(item.center, dtype=np.float64)
    return np.asarray(item.base, dtype=np.float64) + np.array([0.0, 0.5 * _extent(item)[1], 0.0])


def build(item: Item):
    """World geometry of one validated solid."""
    center, rotation, half = solid_center(item), _yaw(item.rotation), 0.5 * _extent(item)
    if item.shape in ("box", "roof", "plane"):
        local_faces, local_normals = _flat_faces(item.shape, half)
        faces = tuple(center + face @ rotation.T for face in local_faces)
        return _Flat(center, faces, local_normals @ rotation.T, two_sided=item.shape == "plane")
    if item.shape == "ellipsoid":
        return _Ball(center, rotation, half)
    return _round(item.shape, center, rotation, half)


def above_water(item: Item, waterline: float):
    """World geometry of the part of a solid above the water line (a pole standing in
    the water ends at its surface), or None when all of it is under water. Faces are cut
    by the plane; cylinders and cones (always upright: rotation is a yaw) are shortened
    from below; an ellipsoid is drawn whole unless it is wholly under water."""
    solid = build(item)
    if isinstance(solid, _Flat):
        return _flat_above(solid, waterline)
    if isinstance(solid, _Ball):
        return solid if solid.center[1] + solid.semi[1] > waterline else None
    bottom, top = float(solid.bottom[0, 1]), float(solid.top[0, 1])
    if bottom >= waterline:
        return solid
    if top <= waterline:
        return None
    half = 0.5 * _extent(item)
    kept = top - waterline
    radius = half[0] * (kept / (top - bottom) if item.shape == "cone" else 1.0)
    center = np.array([solid.center[0], waterline + 0.5 * kept, solid.center[2]])
    return _round(item.shape, center, _yaw(item.rotation), np.array([radius, 0.5 * kept, radius]))


def _flat_above(solid: _Flat, waterline: float):
    if all(face[:, 1].min() >= waterline for face in solid.faces):
        return solid
    cut = [(clip_polygon(face, (0.0, 1.0, 0.0), waterline), normal) for face, normal in zip(solid.faces, solid.normals)]
    kept = [(face, normal) for face, normal in cut if len(face) >= 3]
    if not kept:
        return None
    return _Flat(solid.center, tuple(face for face, _ in kept), np.array([normal for _, normal in kept]),
                 solid.two_sided)


def _flat_faces(shape: str, half: np.ndarray):
    x, y, z = half
    if shape == "plane":
        return [np.array([[-x, 0, -z], [x, 0, -z], [x, 0, z], [-x, 0, z]])], np.array([[0.0, 1.0, 0.0]])
    if shape == "box":
        corners = np.array([[sx * x, sy * y, sz * z] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        normals = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], dtype=np.float64)
        return [corners[list(q)] for q in quads], normals
    # Roof: a triangular prism, eaves at the bottom (z = ±half z), ridge along x on top.
    a, b = np.array([[-x, -y, -z], [x, -y, -z], [x, -y, z], [-x, -y, z]]), np.array([[-x, y, 0], [x, y, 0]])
    faces = [np.array([a[0], a[1], b[1], b[0]]), np.array([a[2], a[3], b[0], b[1]]),
             np.array([a[0], b[0], a[3]]), np.array([a[1], a[2], b[1]]), a[::-1].copy()]
    slope = np.hypot(2 * y, z)
    normals = np.array([[0, z / slope, -2 * y / slope], [0, z / slope, 2 * y / slope], [-1, 0, 0], [1, 0, 0],
                        [0, -1, 0]], dtype=np.float64)
    return faces, normals


def _round(shape: str, center, rotation, half) -> _Round:
    radius, height = half[0], 2 * half[1]
    angle = np.linspace(0.0, 2 * np.pi, ROUND_FACETS, endpoint=False)
    middle = angle + np.pi / ROUND_FACETS
    ring = np.stack([np.cos(angle), np.zeros_like(angle), np.sin(angle)], axis=-1) * radius
    bottom = center + (ring - [0.0, half[1], 0.0]) @ rotation.T
    down = (np.array([0.0, -1.0, 0.0]), bottom[::-1].copy())
    if shape == "cylinder":
        top = center + (ring + [0.0, half[1], 0.0]) @ rotation.T
        normals = np.stack([np.cos(middle), np.zeros_like(middle), np.sin(middle)], axis=-1)
        caps = ((top.copy(), np.array([0.0, 1.0, 0.0])), (down[1], down[0]))
    else:
        top = (center + np.array([0.0, half[1], 0.0]))[None, :]
        slant = np.hypot(height, radius)
        normals = np.stack([np.cos(middle) * height, np.full_like(middle, radius), np.sin(middle) * height],
                           axis=-1) / slant
        caps = ((down[1], down[0]),)
    return _Round(center, bottom, top, normals @ rotation.T, caps)


def _points(solid) -> np.ndarray:
    """Sample points bounding the solid (for visibility, hull and brush scale)."""
    if isinstance(solid, _Flat):
        return np.concatenate(solid.faces)
    if isinstance(solid, _Round):
        return np.concatenate([solid.bottom, solid.top])
    return _ball_world(solid, _sphere_grid())


def _sphere_grid(longitudes: int = 12, latitudes: int = 7) -> np.ndarray:
    theta, phi = np.meshgrid(np.linspace(0, np.pi, latitudes), np.linspace(0, 2 * np.pi, longitudes, endpoint=False))
    return np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)], -1).reshape(-1, 3)


# A ball's painted outline is a spline through its silhouette; its occluder is traced
# finer than _points so the holdout's edge stays within a pixel of that outline.
_OCCLUDER_SPHERE = _sphere_grid(24, 13)


def _ball_world(ball: _Ball, unit_points) -> np.ndarray:
    return ball.center + (unit_points * ball.semi) @ ball.rotation.T


def front_faces(solid: _Flat, eye) -> list[int]:
    """Indices of the faces turned toward the camera at `eye`, far first (two-sided
    planes are always front)."""
    eye = np.asarray(eye, dtype=np.float64)
    centers = np.array([face.mean(axis=0) for face in solid.faces])
    facing = np.einsum("ij,ij->i", solid.normals, centers - eye) < 0
    keep = np.flatnonzero(facing | solid.two_sided)
    distance = np.linalg.norm(centers[keep] - eye, axis=-1)
    return [int(i) for i in keep[np.argsort(-distance, kind="stable")]]


# --- painting ------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Paint:
    """What one frame needs to paint: lighting, camera, frame size, style."""

    params: PropsParams
    light: np.ndarray
    camera: Camera
    width: int
    height: int

    def project(self, points) -> np.ndarray:
        return self.camera.project(points, self.width, self.height)[0]

    def clipped(self, face) -> np.ndarray | None:
        """A flat face cut at the camera's near plane, projected and cut to the frame grown
        by SCREEN_MARGIN (straight edges stay straight, so 2D clipping is exact); None
        when nothing is left."""
        local = self.camera.to_camera(_densified(face, PIN_STEP * self.params.brush))
        kept = clip_polygon(local, [0.0, 0.0, 1.0], NEAR)
        if len(kept) < 3:
            return None
        right, up, forward = self.camera.basis()
        world = np.asarray(self.camera.position) + kept[:, :1] * right + kept[:, 1:2] * up + kept[:, 2:3] * forward
        screen = self.project(world)
        margin = SCREEN_MARGIN * max(self.width, self.height)
        for normal, offset in (((1, 0), -margin), ((-1, 0), -self.width - margin), ((0, 1), -margin),
                               ((0, -1), -self.height - margin)):
            screen = clip_polygon(screen, normal, offset)
            if len(screen) < 3:
                return None
        return screen

    @property
    def piece_length(self) -> float:
        """Metres: the longest edge of a subdivision piece."""
        return self.params.piece * self.params.brush

    def tone(self, base, ndotl, distance: float) -> np.ndarray:
        p = self.params
        return shading.light(base, ndotl, pivot=PIVOT, contrast=p.lighting, light_color=p.light_color,
                            shadow_color=p.shadow_color, depth=distance / p.haze, depth_color=p.depth_color,
                            depth_amount=p.depth_amount, levels=8)

    def style(self, polygons, scale: float) -> SurfaceStyle:
        """The painterly style with every resampling count pinned to the given vertices:
        the steps are set to twice the longest projected edge, so each edge of the
        (3D-densified) polygons is one wash interval and one line dab whatever the camera
        does; the wash wobble, damped by edge length / step in painterly_surface, is
        doubled back, so it is EDGE_JITTER brush px on the longest edge and shrinks with
        perspective on the others."""
        p = self.params
        longest = max(float(np.linalg.norm(np.diff(np.vstack([q, q[:1]]), axis=0), axis=1).max()) for q in polygons)
        step = 2.0 * max(longest, 1e-6) / scale
        line = LineStyle(step=step / 3.0, run=3, width=p.line_width, jitter=p.line_jitter, overshoot=0.6)
        return SurfaceStyle(piece=None, particles=0.0, particle_jitter=0.0, bleed=p.bleed, smallest_dot=DOT_DETAIL,
                            speck=SPECK, edge_step=step, edge_jitter=2.0 * EDGE_JITTER, boundary=line)


_DAB_VERTICES = 3 * (2 * 3 + 4) + 2   # a boundary dab's outline: 2 run + 4 Béziers (run = 3)
_SAMPLED_PIECES = 128                 # pieces projected per face the frame's edge cuts (cost estimate)
_SOLID_NODES = 25                     # display nodes a drawn solid holds (its parts, one per colour)


def cost(params: PropsParams, ctx: FrameContext) -> float:
    """Elements of a frame, solid by solid as `draw` culls them: the pieces laid on its
    front faces that reach the frame (a patch and its particles each), its faces' washes
    and boundary dabs (one per densified edge), and the bleed dots along its outline."""
    solids = params.solids
    plan = _plan(solids, params.piece * params.brush, PIN_STEP * params.brush)
    camera = ctx.camera
    width, height = ctx.width, ctx.height
    margin = SCREEN_MARGIN * max(width, height)
    low, high = np.array([-margin, -margin]), np.array([width + margin, height + margin])
    screen, depth, _ = camera.project(plan.points, width, height)
    ahead = depth > NEAR
    starts = plan.point_starts
    # Per solid, as _solid_group decides: drawn, its nearest depth, its outline on screen.
    near = np.minimum.reduceat(np.where(ahead, depth, np.inf), starts)
    lowest, farthest = np.minimum.reduceat(depth, starts), np.maximum.reduceat(depth, starts)
    seen_low = np.minimum.reduceat(np.where(ahead[:, None], screen, np.inf), starts)
    seen_high = np.maximum.reduceat(np.where(ahead[:, None], screen, -np.inf), starts)
    touches = np.all(seen_high > 0, axis=1) & (seen_low[:, 0] < width) & (seen_low[:, 1] < height)
    drawn = np.where(plan.flat, farthest >= NEAR, lowest >= NEAR) & touches
    nearest = np.maximum(near, np.where(plan.flat, 1.0, NEAR))
    scale = np.clip(camera.scale_at(nearest, height) * params.brush, *BRUSH_RANGE)
    outline = 2.0 * np.sum(np.clip(seen_high, low, high) - np.clip(seen_low, low, high), axis=1)
    # Per face: turned toward the camera, and how many of its pieces reach the frame.
    eye = np.asarray(camera.position, dtype=np.float64)
    front = plan.two_sided | (np.einsum("ij,ij->i", plan.normals, plan.centres - eye) < 0)
    front &= drawn[plan.face_owner]
    pieces = _pieces_in_frame(plan, front, camera, width, height, low, high)
    faces = np.bincount(plan.face_owner, weights=front, minlength=len(solids))
    dabs = np.bincount(plan.face_owner, weights=front * plan.dabs, minlength=len(solids))
    dabs = np.where(plan.outlined_faces, dabs, 3 * MAX_EDGE_PIECES * drawn)
    elements = (pieces * (20 + _cost.DOT * params.particles) + dabs * (_DAB_VERTICES + 3)
                + drawn * (_cost.DOT * 0.4 * outline / scale + _SOLID_NODES * _cost.NODE))
    covered = np.minimum((outline / 4) ** 2, width * height) * 3 * np.maximum(faces, 3) * drawn
    return float(elements.sum() + covered.sum() / _cost.AREA_PER_ELEMENT)


@dataclass(frozen=True, eq=False)
class _Plan:
    """What a list of solids paints, fixed on the solids (so computed once): every solid's
    bounding points; every face's corners, centre, normal, world triangles (the pieces)
    and boundary dabs. Which faces show, and where, depends on the camera."""

    points: np.ndarray           # (P, 3), solid k's from point_starts[k]
    point_starts: np.ndarray
    flat: np.ndarray             # (S,) planar faces (else round: culled when any point is behind)
    outlined_faces: np.ndarray   # (S,) outlined by its faces' edges (an ellipsoid: by its silhouette)
    corners: np.ndarray          # (C, 3), face f's from corner_starts[f]
    corner_starts: np.ndarray
    face_owner: np.ndarray       # (F,) solid of each face
    centres: np.ndarray          # (F, 3)
    normals: np.ndarray          # (F, 3) outward
    two_sided: np.ndarray        # (F,) a plane's face: always front
    triangles: tuple             # (T_f, 3, 3) per face
    dabs: np.ndarray             # (F,) densified edges


# A storm-sized plan is ~3.6 MB: eight of them bound what a pipeline going through many
# sets of solids keeps (64 could hold ~230 MB).
@functools.lru_cache(maxsize=8)
def _plan(solids: tuple[Item, ...], piece: float, pin: float) -> _Plan:
    points, flat, outlined, owners, two_sided, net = [], [], [], [], [], []
    faces: list[np.ndarray] = []
    normals: list[np.ndarray] = []
    for index, item in enumerate(solids):
        solid = build(item)
        points.append(_points(solid))
        flat.append(isinstance(solid, _Flat))
        outlined.append(not isinstance(solid, _Ball))
        if isinstance(solid, _Ball):     # the fixed net, a face per triangle
            world, net_normals = _ball_net_all(solid)
            mine, mine_normals = list(world), list(net_normals)
        elif isinstance(solid, _Flat):
            mine, mine_normals = list(solid.faces), list(solid.normals)
        else:
            mine, mine_normals, _ = _chunk_faces(solid)
            mine, mine_normals = mine + [rim for rim, _ in solid.caps], mine_normals + [n for _, n in solid.caps]
        faces += mine
        normals += mine_normals
        owners += [index] * len(mine)
        two_sided += [isinstance(solid, _Flat) and solid.two_sided] * len(mine)
        net += [isinstance(solid, _Ball)] * len(mine)
    triangles = tuple(face[None] if whole else _plane_triangles([face], np.asarray(normal)[None], [0], piece)[0]
                      for face, normal, whole in zip(faces, normals, net))
    return _Plan(np.concatenate(points), np.r_[0, np.cumsum([len(p) for p in points])[:-1]], np.array(flat),
                 np.array(outlined), np.concatenate(faces), np.r_[0, np.cumsum([len(f) for f in faces])[:-1]],
                 np.array(owners), np.array([face.mean(axis=0) for face in faces]), np.array(normals),
                 np.array(two_sided), triangles, np.array([len(_densified(face, pin)) for face in faces]))


def _pieces_in_frame(plan: _Plan, front: np.ndarray, camera: Camera, width: int, height: int, low, high) -> np.ndarray:
    """Per solid, how many world triangles of its `front` faces `_world_pieces` keeps: in
    front of the near plane, their screen bounds reaching the frame grown by the margin
    (low, high). A face's corners answer for all its triangles when it lies wholly inside
    that or wholly beyond one of its edges; of the others, up to _SAMPLED_PIECES evenly
    spread triangles are projected and the share kept scaled to all of them."""
    screen, depth, _ = camera.project(plan.corners, width, height)
    starts = plan.corner_starts
    ahead = np.minimum.reduceat(depth, starts) > NEAR
    inside = np.logical_and.reduceat(np.all((screen > low) & (screen < high), axis=1), starts)
    beyond = np.any(np.stack([np.logical_and.reduceat(screen[:, axis] <= low[axis], starts) for axis in (0, 1)]
                             + [np.logical_and.reduceat(screen[:, axis] >= high[axis], starts) for axis in (0, 1)]),
                    axis=0)
    counts = np.array([len(t) for t in plan.triangles])
    kept = np.where(front & ahead & inside, counts, 0)
    for face in np.flatnonzero(front & ~(ahead & (inside | beyond))):
        sample = plan.triangles[face][::-(-counts[face] // _SAMPLED_PIECES)]
        points, near, _ = camera.project(sample, width, height)
        bottom, top = points.min(axis=1), points.max(axis=1)
        shown = np.count_nonzero((near.min(axis=1) > NEAR) & np.all(top > low, axis=1) & np.all(bottom < high, axis=1))
        kept[face] = round(shown * counts[face] / len(sample))
    return np.bincount(plan.face_owner, weights=kept, minlength=len(plan.point_starts))


def occluders(params: PropsParams, ctx: FrameContext) -> tuple[Occluder, ...]:
    """The drawn solids as convex occluders, named as their groups (`solid-K`): what the
    scene hides effect marks behind. Planes are ground, not occluders; solids `draw`
    leaves out (round ones reaching past the near plane) hide nothing either."""
    found = []
    for index, (item, solid) in enumerate(zip(params.solids, _solids(params))):
        if solid is None or item.shape == "plane":
            continue
        points = _ball_world(solid, _OCCLUDER_SPHERE) if isinstance(solid, _Ball) else _points(solid)
        depth = ctx.camera.to_camera(points)[:, 2]
        if depth.max() < NEAR or (not isinstance(solid, _Flat) and depth.min() < NEAR):
            continue
        found.append(Occluder(f"solid-{index}", points))
    return tuple(found)


def _solids(params: PropsParams) -> list:
    """Each solid's world geometry as drawn: above the water line unless `submerged`."""
    if params.submerged or params.waterline is None:
        return [build(item) for item in params.solids]
    return [above_water(item, params.waterline) for item in params.solids]


@register("props", PropsParams, parts=("props",), background="#dfe6ec", spaces=("world",),
          environment={"light": lambda env: env.light,
                       "waterline": lambda env: env.water if env.has_water else None},
          frame_key=still_until_boil, cost=cost, occluders=occluders,
          cost_drivers=("solids", "particles", "piece", "brush"))
def draw(params: PropsParams, ctx: FrameContext) -> list[Group]:
    """Painterly 3D props (boxes, roofs, planes, cylinders, cones, balls) lit by the scene light."""
    camera = ctx.camera
    light = np.asarray(params.light, dtype=np.float64)
    paint = _Paint(params, light / np.linalg.norm(light), camera, ctx.width, ctx.height)
    items = params.solids
    solids = _solids(params)
    eye = np.asarray(camera.position, dtype=np.float64)
    distance = np.array([np.inf if solid is None else np.linalg.norm(solid.center - eye) for solid in solids])
    grounds = np.array([item.shape == "plane" for item in items])
    children = []
    for index in np.lexsort((-distance, ~grounds)):
        if solids[index] is None:
            continue
        group = _solid_group(int(index), items[index], solids[index], float(distance[index]), paint, ctx)
        if group is not None:
            children.append(group)
    groups = [Group("props", tuple(children))]
    if ctx.debug:
        groups.append(_debug([solid for solid in solids if solid is not None], paint))
    return groups


def _solid_group(index: int, item: Item, solid, distance: float, paint: _Paint, ctx: FrameContext):
    points = _points(solid)
    screen, depth, _ = paint.camera.project(points, paint.width, paint.height)
    flat = isinstance(solid, _Flat)
    if (depth.max() < NEAR if flat else depth.min() < NEAR) or not _on_screen(screen[depth > NEAR], paint.width,
                                                                                 paint.height):
        return None
    nearest = max(float(depth[depth > NEAR].min()), 1.0 if flat else NEAR)
    scale = float(np.clip(paint.camera.scale_at(nearest, paint.height) * paint.params.brush, *BRUSH_RANGE))
    base = shading.rgba(item.color)
    seeds = ctx.seeds.child("solid", index)
    if flat:
        layers, pieces = _flat_layer(solid, item, base, distance, paint)
        layers = [layers]
    else:
        layers, pieces = _round_layers(solid, item, base, distance, paint, screen)
    parts, boundaries, bleeds = [], [], []
    for layer_index, (polygons, colors, outline) in enumerate(layers):
        if not polygons:
            continue
        style = paint.style(polygons, scale)
        surface = painterly_surface(polygons, np.array(colors), seeds.child("layer", layer_index), style=style,
                                    scale=scale, outline=[flag is True for flag in outline],
                                    boil=paint.params.boil, frame=ctx.index, view=(paint.width, paint.height))
        curves = [n for n, flag in enumerate(outline) if flag == "curve"]
        # A ball's outline is the spline through its silhouette, not a polygon.
        if curves and style.boundary is not None:
            beziers = [catmull_rom_beziers(polygons[n], closed=True) for n in curves]
            line_colors = shading.darker(np.array([colors[n] for n in curves]), style.boundary_darken)
            boundaries += painterly_curves(beziers, line_colors, seeds.child("layer", layer_index, "curve"),
                                           style=style.boundary, scale=scale, boil=paint.params.boil,
                                           frame=ctx.index, name="outline", view=(paint.width, paint.height))
        if layer_index == 0 and len(layers) > 1:     # a round solid's shadow wash goes under its lit layer
            parts += [Group("shadow-wash", surface.wash), Group("shadow-particles", (surface.bleed,))]
        else:
            parts.append(Group("wash", surface.wash))
            bleeds.append(surface.bleed)
        boundaries += surface.boundaries
    if not parts:
        return None
    triangles, owner, tones = pieces
    patches, particles = _world_pieces(triangles, owner, tones, paint, seeds.child("pieces"), scale,
                                       ctx.index)
    if parts[-1].name != "wash":
        parts.append(Group("wash"))
    parts[-1] = Group("wash", parts[-1].children + tuple(patches))
    parts.append(Group("particles", (_joined("particles", (particles, *bleeds)),)))
    return Group(f"solid-{index}", (*parts, Group("boundaries", tuple(boundaries))))


# --- pieces and particles fixed on the solid ------------------------------------------

def _world_pieces(triangles, owner, tones, paint: _Paint, seeds: Seeds, scale: float, frame: int):
    """The painterly surface's subdivision strokes and interior particles (its steps 2
    and 3, docs/models.md, the painterly surface), laid on the solid in world space: world triangles (T, 3, 3) of
    the visible surface with their piece identities, painted with painterly_surface's own
    piece brush after projection; particles sampled in the world triangles. No camera
    move changes which pieces and particles there are, only where they land (so their
    draws are made once, `_marks`); the frame shows the particles that reach it, the
    sub-pixel ones thinned to pixel size (detail.thin: the same coverage from fewer
    marks)."""
    style, p = SurfaceStyle(), paint.params
    if len(triangles) == 0:
        return [], dots("particles", np.zeros((0, 2)), np.zeros(0), np.zeros((0, 4)))
    marks = _marks(triangles, owner, seeds, p.particles, p.boil, boil_key(p.boil, frame))
    view = (paint.width, paint.height)
    screen, depth, _ = paint.camera.project(triangles, paint.width, paint.height)
    size = np.sqrt(2.0 * np.maximum(triangle_areas(screen), 1e-6))
    # Pieces reaching the frame grown as the faces are clipped (their patches drawn
    # whole), particles only where they reach the frame itself.
    margin = SCREEN_MARGIN * max(paint.width, paint.height)
    keep = (depth.min(axis=1) > NEAR) & in_view(screen.min(axis=1) + margin, screen.max(axis=1) + margin,
                                                 (paint.width + 2 * margin, paint.height + 2 * margin))
    pieces = np.flatnonzero(keep)
    patches = patch_outlines(screen[pieces], marks.jitter[pieces], None if marks.moved is None else marks.moved[pieces],
                             style, size[pieces])
    tone = tones[owner]
    patch_colors = shading.vary(tone[pieces], -marks.piece_value[pieces], marks.piece_warmth[pieces],
                                style.piece_variance, value_levels=3)
    patch_colors[:, 3] = style.piece_alpha * tone[pieces, 3]
    members = np.flatnonzero(keep[marks.member])
    radii = style.particle_size * scale * marks.particle_size[members]
    kept = kept_particles(radii, 1.0, lambda: marks.particle_chance[members], DOT_STYLE)
    members, radii = members[kept], radii[kept]
    return (paths_by_color("piece", patches, shading.snap(patch_colors, 1.0 / 16.0)),
            particle_dots("particles", paint.project(marks.where[members]), radii, tone[marks.member[members]], 1.0,
                          (marks.particle_value[members], marks.particle_warmth[members]), DOT_STYLE, view))


@dataclass(frozen=True, eq=False)
class _Marks:
    """The draws fixing a solid's pieces (T,) and particles (N,) on it, whatever the camera."""

    piece_value: np.ndarray       # a piece's glaze value shift draw
    piece_warmth: np.ndarray
    jitter: np.ndarray            # (T, 6, 2) patch_draws
    moved: np.ndarray | None
    member: np.ndarray            # (N,) the piece each particle lies in
    where: np.ndarray             # (N, 3) world
    particle_value: np.ndarray
    particle_warmth: np.ndarray
    particle_size: np.ndarray     # radius factor
    particle_chance: np.ndarray


def _marks(triangles, owner, seeds: Seeds, particles: float, boil, epoch) -> _Marks:
    """`_cached_marks` keyed by the values the draws depend on (the arrays by their bytes)."""
    return _cached_marks(triangles.tobytes(), owner.tobytes(), seeds.entropy, seeds.path, particles, boil, epoch)


# A solid's draws by (its world triangles and their faces, seeds, particle count, boil and
# its epoch): the camera moves and they stay (they were most of a moving shot's props
# time). Bounded: a few composed shots' solids, tens of MB at most.
@functools.lru_cache(maxsize=256)
def _cached_marks(triangle_bytes: bytes, owner_bytes: bytes, entropy: int, path: tuple, particles: float, boil,
                  epoch) -> _Marks:
    triangles = np.frombuffer(triangle_bytes).reshape(-1, 3, 3)
    owner = np.frombuffer(owner_bytes, dtype=np.int64)
    seeds = Seeds(entropy, path)
    frame = 0 if boil is None else epoch * boil.on
    ids = combine(owner, ranks(owner))
    speckle = boil_seeds(seeds, boil, frame)
    wanted = particles + speckle.rnd(ids, SurfaceStream.PARTICLES) * 0.4 * particles
    counts = np.maximum(0, np.round(wanted)).astype(np.int64)
    member = np.repeat(np.arange(len(ids)), counts)
    particle_ids = combine(ids[member], ranks(member))
    where = sample_triangles(triangles[member], speckle.uniform(particle_ids, SurfaceStream.PARTICLE_U),
                             speckle.uniform(particle_ids, SurfaceStream.PARTICLE_V))
    value, warmth = shading.variation_draws(speckle, particle_ids, SurfaceStream.PARTICLE_VARIATION)
    marks = _Marks(seeds.uniform(ids, SurfaceStream.PIECE_VALUE), seeds.rnd(ids, SurfaceStream.PIECE_WARMTH),
                   *patch_draws(seeds, ids, boil, frame), member,
                   where, value, warmth, 1.0 + 0.4 * speckle.rnd(particle_ids, SurfaceStream.PARTICLE_SIZE),
                   speckle.uniform(particle_ids, SurfaceStream.PARTICLE_DETAIL))
    for draws in vars(marks).values():       # shared by every frame: nobody may change them
        if isinstance(draws, np.ndarray):
            draws.setflags(write=False)
    return marks


def _joined(name: str, nodes) -> Dots:
    """Dots nodes drawn one after the other as one node: a backend draws a node's dots
    colour by colour anyway, and a solid's thinned interior and bleed particles share
    their few colours."""
    return Dots(name, np.concatenate([node.centers for node in nodes]), np.concatenate([node.radii for node in nodes]),
                np.concatenate([node.fill for node in nodes]))


def _plane_triangles(faces, normals, owners, piece: float):
    """World triangles (T, 3, 3) covering convex planar faces, split by longest-edge bisection in
    each face's plane until no edge is longer than `piece` metres (longer in faces that
    would need over MAX_PIECES), and the owner of each."""
    pieces = [_face_triangles(np.asarray(face, dtype=np.float64), np.asarray(normal, dtype=np.float64), piece)
              for face, normal in zip(faces, normals)]
    if not pieces:
        return np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64)
    return np.concatenate(pieces), np.repeat(np.asarray(owners), [len(triangles) for triangles in pieces])


# World triangles by (face, normal, piece length): a solid's faces stay where they are
# while the camera moves, and their bisection was a seventh of a moving shot's props
# time. Bounded; read-only arrays.
_FACE_TRIANGLES: dict[tuple, np.ndarray] = {}
_FACE_TRIANGLES_LIMIT = 4096


def _face_triangles(face: np.ndarray, normal: np.ndarray, piece: float) -> np.ndarray:
    key = (face.tobytes(), face.shape, normal.tobytes(), piece)
    world = _FACE_TRIANGLES.get(key)
    if world is None:
        origin = face[0]
        # Normalised as a (1, 3) row, as the batch of faces once was: bisection breaks ties
        # between equal edges by their last bit, and the pieces' identities follow it.
        u = (face[1:2] - face[:1]) / np.linalg.norm(face[1:2] - face[:1], axis=1, keepdims=True)
        u = u[0]
        v = np.cross(normal, u)
        flat = np.stack([(face - origin) @ u, (face - origin) @ v], axis=-1)
        # Every face of a prop is convex: a fan from its first corner covers it.
        triangles = np.stack([np.broadcast_to(flat[0], (len(flat) - 2, 2)), flat[1:-1], flat[2:]], 1)
        owner = np.zeros(len(triangles), dtype=np.int64)
        area = np.bincount(owner, weights=triangle_areas(triangles), minlength=1)
        limit = np.maximum(piece, np.sqrt(2.0 * area / MAX_PIECES))
        triangles, _ = _bisect(triangles, owner, limit)
        world = origin + triangles[..., :1] * u + triangles[..., 1:] * v
        world.setflags(write=False)
        if len(_FACE_TRIANGLES) >= _FACE_TRIANGLES_LIMIT:
            _FACE_TRIANGLES.pop(next(iter(_FACE_TRIANGLES)))
        _FACE_TRIANGLES[key] = world
    return world


def _bisect(triangles, owner, limit, rounds: int = 12):
    """Longest-edge bisection until each triangle's longest edge is within limit[owner];
    triangles stay grouped by owner in a fixed order (their rank is their identity)."""
    for _ in range(rounds):
        edges = np.stack([np.linalg.norm(np.roll(triangles, -1, axis=1)[:, k] - triangles[:, k], axis=-1)
                          for k in range(3)], axis=-1)
        long = edges.max(axis=1) > limit[owner]
        if not long.any():
            break
        big, start = triangles[long], np.argmax(edges[long], axis=1)
        a, b, c = (big[np.arange(len(big)), (start + k) % 3] for k in range(3))
        middle = 0.5 * (a + b)
        halves = np.stack([np.stack([a, middle, c], 1), np.stack([middle, b, c], 1)], axis=1)
        triangles = np.concatenate([triangles[~long], halves.reshape(-1, 3, triangles.shape[-1])])
        owner = np.concatenate([owner[~long], np.repeat(owner[long], 2)])
        order = np.argsort(owner, kind="stable")
        triangles, owner = triangles[order], owner[order]
    return triangles, owner


def _on_screen(screen, width: int, height: int) -> bool:
    low, high = screen.min(axis=0), screen.max(axis=0)
    return bool(high[0] > 0 and low[0] < width and high[1] > 0 and low[1] < height)


def _flat_layer(solid: _Flat, item: Item, base, distance: float, paint: _Paint):
    eye = np.asarray(paint.camera.position, dtype=np.float64)
    faces = front_faces(solid, eye)
    normals = solid.normals[faces]
    if solid.two_sided:      # the side of a plane seen from below is lit as that side
        toward = np.array([solid.faces[i].mean(axis=0) for i in faces]) - eye
        normals = np.where((np.einsum("ij,ij->i", normals, toward) > 0)[:, None], -normals, normals)
    colors = paint.tone(np.broadcast_to(base, (len(faces), 4)), normals @ paint.light, distance)
    polygons = [paint.clipped(solid.faces[i]) for i in faces]
    keep = [n for n, polygon in enumerate(polygons) if polygon is not None]
    layer = ([polygons[n] for n in keep], [colors[n] for n in keep], [item.outline] * len(keep))
    if not faces:
        return layer, (np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64), np.zeros((0, 4)))
    triangles, owner = _plane_triangles([solid.faces[i] for i in faces], solid.normals[faces], faces,
                                        paint.piece_length)
    tones = np.zeros((len(solid.faces), 4))
    tones[faces] = colors
    return layer, (triangles, owner, tones)


def _densified(face: np.ndarray, step: float) -> np.ndarray:
    """The face's corners with each edge cut into round(length / step) pieces (1 to
    MAX_EDGE_PIECES) in world space: a count that no camera move changes."""
    following = np.roll(face, -1, axis=0)
    counts = np.clip(np.round(np.linalg.norm(following - face, axis=1) / step), 1, MAX_EDGE_PIECES).astype(int)
    edge = np.repeat(np.arange(len(face)), counts)
    t = (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)) / counts[edge]
    return face[edge] + (following[edge] - face[edge]) * t[:, None]


def clip_polygon(points: np.ndarray, normal, offset: float) -> np.ndarray:
    """The part of a convex polygon (N, D) where points · normal >= offset: Sutherland and
    Hodgman's clip against one plane, in one numpy pass (each vertex, if kept, then the
    crossing point of the edge leaving it, if the edge crosses the plane)."""
    inside = points @ np.asarray(normal, dtype=np.float64) - offset
    following, inside_next = np.roll(points, -1, axis=0), np.roll(inside, -1)
    kept = inside >= 0
    crossing = kept != (inside_next >= 0)
    t = np.where(crossing, inside / np.where(crossing, inside - inside_next, 1.0), 0.0)
    slots = np.stack([points, points + t[:, None] * (following - points)], axis=1)
    return slots[np.stack([kept, crossing], axis=1)].reshape(-1, points.shape[1])


def face_colors(item: Item, camera: Camera, light, params: PropsParams | None = None) -> dict[int, np.ndarray]:
    """Face index → lit RGBA of the front faces of a flat solid (for tests and tools)."""
    params = params or PropsParams()
    solid = build(item)
    light = np.asarray(light, dtype=np.float64) / np.linalg.norm(light)
    paint = _Paint(params, light, camera, 500, 400)
    base = shading.rgba(item.color)
    distance = float(np.linalg.norm(solid.center - np.asarray(camera.position)))
    faces = front_faces(solid, camera.position)
    (_, colors, _), _ = _flat_layer(solid, item, base, distance, paint)
    return dict(zip(faces, colors))


def _round_layers(solid, item: Item, base, distance: float, paint: _Paint, screen):
    """[silhouette in the shadow tone, outlined], [lit bands, highlight and caps], and the
    world triangles of the visible surface (in their band tones) for the pieces."""
    shadow = paint.tone(base, SHADOW_TONE, distance)
    if isinstance(solid, _Ball):
        return _ball_layers(solid, item, base, shadow, distance, paint)
    corners = ConvexHull(screen).vertices
    hull = screen[np.roll(corners, -int(np.argmin(corners)))]    # start at a fixed rim point: stable seeds
    polygons, colors, outline = _bands(solid, base, distance, paint)
    eye = np.asarray(paint.camera.position, dtype=np.float64)
    faces, normals, tones = _chunks(solid, base, distance, paint)
    for rim, normal in solid.caps:
        if normal @ (rim.mean(axis=0) - eye) < 0:
            tone = paint.tone(base, normal @ paint.light, distance)
            polygons.append(paint.project(rim))
            colors.append(tone)
            outline.append(item.outline)
            faces.append(rim)
            normals.append(normal)
            tones.append(tone)
    visible = [n for n, (face, normal) in enumerate(zip(faces, normals)) if normal @ (face.mean(axis=0) - eye) < 0]
    return ([([hull], [shadow], [item.outline]), (polygons, colors, outline)],
            _surface_pieces([faces[n] for n in visible], [normals[n] for n in visible],
                            [tones[n] for n in visible], paint))


def _surface_pieces(faces, normals, tones, paint: _Paint):
    if not faces:
        return np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64), np.zeros((0, 4))
    triangles, owner = _plane_triangles(faces, np.array(normals), np.arange(len(faces)), paint.piece_length)
    return triangles, owner, np.array(tones)


def _level_tones(base, ndotl, distance: float, paint: _Paint, highlight: float = HIGHLIGHT_LEVEL) -> np.ndarray:
    """The painted tones (N, 4) of a round solid's bands holding N·L values `ndotl` (N,)."""
    ndotl = np.asarray(ndotl, dtype=np.float64)
    level = (ndotl > LIT_LEVEL).astype(int) + (ndotl > highlight)
    tones = np.array([SHADOW_TONE, LIT_TONE, HIGHLIGHT_TONE])[level]
    return paint.tone(np.broadcast_to(base, (len(ndotl), 4)), tones, distance)


def _chunks(solid: _Round, base, distance: float, paint: _Paint):
    """The side cut into six planar chunks of neighbouring facets (rectangles on a
    cylinder, triangles on a cone), with their mean normals and band tones."""
    faces, normals, means = _chunk_faces(solid)
    return faces, normals, list(_level_tones(base, np.array(means) @ paint.light, distance, paint))


def _chunk_faces(solid: _Round):
    """(faces, plane normals, mean facet normals) of the side's six planar chunks."""
    count, step = len(solid.bottom), max(1, len(solid.bottom) // 6)
    faces, normals, means = [], [], []
    for start in range(0, count, step):
        low, high = start, (start + step) % count
        if len(solid.top) == count:
            face = np.array([solid.bottom[low], solid.bottom[high], solid.top[high], solid.top[low]])
        else:
            face = np.array([solid.bottom[low], solid.bottom[high], solid.top[0]])
        mean = solid.normals[start:start + step].mean(axis=0)
        mean /= np.linalg.norm(mean)
        plane = np.cross(face[1] - face[0], face[2] - face[0])
        plane /= np.linalg.norm(plane)
        faces.append(face)
        normals.append(plane if plane @ mean > 0 else -plane)
        means.append(mean)
    return faces, normals, means


def _bands(solid: _Round, base, distance: float, paint: _Paint):
    """Runs of neighbouring visible side facets in the same value band, one strip each."""
    eye = np.asarray(paint.camera.position, dtype=np.float64)
    count = len(solid.bottom)
    following = np.roll(solid.bottom, -1, axis=0)
    top = solid.top if len(solid.top) == count else np.repeat(solid.top, count, axis=0)
    middles = (solid.bottom + following + top + np.roll(top, -1, axis=0)) / 4.0
    visible = np.einsum("ij,ij->i", solid.normals, middles - eye) < 0
    ndotl = solid.normals @ paint.light
    level = np.where(visible, (ndotl > LIT_LEVEL).astype(int) + (ndotl > HIGHLIGHT_LEVEL), 0)
    polygons, colors = [], []
    for start, length, value in _runs(level):
        if value == 0:
            continue
        rim = (start + np.arange(length + 1)) % count
        if len(solid.top) == count:
            strip = np.concatenate([solid.bottom[rim], solid.top[rim[::-1]]])
        else:
            strip = np.concatenate([solid.bottom[rim], solid.top])
        polygons.append(paint.project(strip))
        colors.append(paint.tone(base, LIT_TONE if value == 1 else HIGHLIGHT_TONE, distance))
    return polygons, colors, [False] * len(polygons)


def _runs(values: np.ndarray):
    """(start, length, value) of the cyclic runs of equal values."""
    change = np.flatnonzero(values != np.roll(values, 1))
    if len(change) == 0:
        return [(0, len(values), int(values[0]))]
    ends = np.r_[change[1:], change[0] + len(values)]
    return [(int(s), int(e - s), int(values[s])) for s, e in zip(change, ends)]


# --- ellipsoids: value regions traced on the unit sphere ------------------------------

def _circle(axis, level: float, samples: int = SPHERE_SAMPLES) -> np.ndarray:
    """Points of {n on the unit sphere: n · axis = level} (axis unit)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    angle = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    radius = math.sqrt(max(0.0, 1.0 - level * level))
    return level * axis + radius * (np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v)


def _crossings(axis, level: float, eye, view: float):
    """The two points where the circles n·axis = level and n·eye = view meet on the unit
    sphere, or None when they do not."""
    c = float(axis @ eye)
    if abs(c) > 1.0 - 1e-9:
        return None
    alpha, beta = np.linalg.solve([[1.0, c], [c, 1.0]], [level, view])
    middle = alpha * axis + beta * eye
    normal = np.cross(axis, eye)
    square = (1.0 - middle @ middle) / (normal @ normal)
    if square <= 1e-12:
        return None
    gamma = math.sqrt(square)
    return middle + gamma * normal, middle - gamma * normal


def _arc(axis, level: float, start, end, inside, samples: int) -> np.ndarray:
    """`samples` points on the circle n·axis = level from `start` to `end`, going the
    way on which `inside` (a function of a point) holds."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    centre = level * axis
    first = math.atan2((start - centre) @ v, (start - centre) @ u)
    last = math.atan2((end - centre) @ v, (end - centre) @ u)
    last = last if last > first else last + 2 * math.pi
    radius = math.sqrt(max(0.0, 1.0 - level * level))

    def at(angle):
        return centre + radius * (np.cos(angle)[..., None] * u + np.sin(angle)[..., None] * v)
    if not inside(at(np.array(0.5 * (first + last)))):
        last -= 2 * math.pi
    return at(np.linspace(first, last, samples))


def cap_region(axis, level: float, eye, view: float, samples: int = SPHERE_SAMPLES) -> np.ndarray | None:
    """Boundary (M, 3), in order, of {n·axis > level} ∩ {n·eye > view} on the unit sphere
    (the visible part of a value region), with a fixed number of points that move
    smoothly as the region changes; None when it is empty."""
    crossing = _crossings(axis, level, eye, view)
    if crossing is None:
        lit_circle, silhouette = _circle(axis, level, samples), _circle(eye, view, samples)
        if lit_circle[0] @ eye > view:       # the region lies wholly inside the visible cap
            return lit_circle
        if silhouette[0] @ axis > level:     # the whole visible cap is in the region
            return silhouette
        return None
    start, end = crossing
    half = samples // 2 + 1
    lit = _arc(axis, level, start, end, lambda n: n @ eye > view, half)
    rim = _arc(eye, view, end, start, lambda n: n @ axis > level, half)
    return np.concatenate([lit[:-1], rim[:-1]])


def _ball_layers(ball: _Ball, item: Item, base, shadow, distance: float, paint: _Paint):
    eye = np.asarray(paint.camera.position, dtype=np.float64)
    local_eye = (ball.rotation.T @ (eye - ball.center)) / ball.semi
    reach = float(np.linalg.norm(local_eye))
    if reach <= 1.0 + 1e-6:
        return [], _surface_pieces([], [], [], paint)
    eye_axis, view = local_eye / reach, 1.0 / reach
    # Ellipsoid normals are (semi⁻¹ n) rotated, so N·L has the sign of n · (semi⁻¹ Rᵀ L).
    light_axis = (ball.rotation.T @ paint.light) / ball.semi
    light_axis /= np.linalg.norm(light_axis)
    outline = paint.project(_ball_world(ball, _circle(eye_axis, view)))
    lit = []
    for level, value in ((LIT_LEVEL, LIT_TONE), (BALL_HIGHLIGHT_LEVEL, HIGHLIGHT_TONE)):
        region = cap_region(light_axis, level, eye_axis, view)
        if region is not None and len(region) >= 3:
            lit.append((paint.project(_ball_world(ball, region)), paint.tone(base, value, distance)))
    layers = [([outline], [shadow], ["curve" if item.outline else False]),
              ([p for p, _ in lit], [c for _, c in lit], [False] * len(lit))]
    return layers, _ball_pieces(ball, base, distance, paint)


def _ball_pieces(ball: _Ball, base, distance: float, paint: _Paint):
    """The visible triangles of a fixed latitude-longitude net on the ellipsoid, in the
    tones of their bands."""
    world, normals = _ball_net(ball, np.asarray(paint.camera.position, dtype=np.float64))
    faces = list(world)
    plane = np.cross(world[:, 1] - world[:, 0], world[:, 2] - world[:, 0])
    plane /= np.linalg.norm(plane, axis=1, keepdims=True)
    tones = _level_tones(base, normals @ paint.light, distance, paint, BALL_HIGHLIGHT_LEVEL)
    return _surface_pieces(faces, list(plane), list(tones), paint)


def _ball_net(ball: _Ball, eye) -> tuple[np.ndarray, np.ndarray]:
    """(world triangles (T, 3, 3), their normals (T, 3)) of the net facing `eye`."""
    world, normals = _ball_net_all(ball)
    visible = np.einsum("ij,ij->i", normals, world.mean(axis=1) - eye) < 0
    return world[visible], normals[visible]


def _ball_net_all(ball: _Ball) -> tuple[np.ndarray, np.ndarray]:
    """(world triangles (T, 3, 3), their outward normals (T, 3)) of the whole net."""
    unit = _sphere_grid(10, 6).reshape(10, 6, 3)
    ring = np.roll(unit, -1, axis=0)
    quads = np.stack([unit[:, :-1], ring[:, :-1], ring[:, 1:], unit[:, 1:]], axis=2).reshape(-1, 4, 3)
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    triangles = triangles[np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                                  triangles[:, 2] - triangles[:, 0]), axis=1) > 1e-9]
    middle = triangles.mean(axis=1)
    normals = (middle / ball.semi) @ ball.rotation.T
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return _ball_world(ball, triangles), normals


# --- the debug view ---------------------------------------------

def _debug(solids, paint: _Paint) -> Group:
    shapes = []
    for solid in solids:
        points = _points(solid)
        if paint.camera.to_camera(points)[..., 2].min() < NEAR:
            continue
        if isinstance(solid, _Flat):
            shapes += [polyline(paint.project(face), closed=True) for face in solid.faces]
        else:
            shapes.append(polyline(paint.project(points), closed=False))
    vertices, codes = join_subpaths(shapes)
    return Group("debug", (Path("wireframe", vertices, codes, stroke=Stroke(Color(1, 0, 0, 0.7), 0.8)),))
