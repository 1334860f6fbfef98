"""Painterly lines and painterly surfaces, batched (docs/models.md, "The painterly line",
"The painterly surface").

Painterly line. Each segment P1→P2 of a polyline is resampled with increment du
(`step`, adjusted per segment so it divides into whole sub-segments) and every point is
jittered perpendicular to the segment by rnd() V(LineP). Points are grouped into
sub-segments of `run` increments (the source draws each increment alone, run = 1; a
run of 2–4 reads more like a brush), and each sub-segment is one small filled brush
stroke: the interpolating spline through its points, slightly tapered, with its own
width jitter and its own colour = base colour jittered by V(LineC). A sub-segment
breaks away from the one before with probability `breaks` (its start pulled forward by
`gap` of an increment, leaving a small gap); each segment's ends overshoot the corner by
up to `overshoot` px, as a hand-drawn corner does. A free-form curve is resampled at du
along its length and treated as one segment that follows the curve. Every draw is
keyed by (line, segment, point) identity: the same wobble in every frame.

Painterly surface (watercolour look), per polygon:
1. base wash: the polygon's outline resampled every `edge_step` px, wobbled by
   `edge_jitter`, as a closed interpolating spline filled with the base colour
   (`fill_alpha`), so the edge is hand-painted, not ruled; the same outline is stroked
   `rim` px wide in a darker, translucent tone — the pigment that pools at the edge of
   a drying wash (not in the source; it is what makes a wash read as watercolour);
2. subdivision: the polygon is triangulated and split by longest-edge bisection into
   pieces of about `piece` px (larger in polygons that would need over `max_pieces`);
   each piece is painted as a stroke of its own — a soft blob through its edge
   midpoints and pulled-in corners, jittered, grown by `spread` so neighbours overlap
   like wet strokes, in the base colour darkened by up to `piece_variance`
   (transparent glazes only darken) with a warm/cool shift, at `piece_alpha` (the
   source fills each small polygon; painting them translucent over the wash keeps the
   polygon covered where jittered patches leave gaps);
3. interior particles: PrtlN = PrtlN0 + rnd() V per piece (`particles`,
   `particle_jitter`), uniform inside the (unjittered) piece, so they never leave the
   polygon; colour = base jittered by `particle_variance`;
4. diffusion: `bleed_density` particles per px of boundary in a band of width DPrtlW
   (`bleed`) straddling the boundary — a quarter just inside, the rest bleeding out,
   denser near the edge;
5. boundary lines: painterly lines along the polygon's edges in a darker base colour.
Seeds are fixed per polygon (and piece, edge, particle). `scale` (per polygon or line)
multiplies every length of the style, so far polygons under perspective get finer
brushwork.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from ..control import Seeds
from ..display import Dots, Group, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers, left_normals, resample_polyline, sample_beziers
from . import shading
from .boil import Boil, boil_seeds, wobble
from .detail import in_view, thin
from .keys import combine
from .nodes import dots, grouped_paths, paths_by_color
from .polygons import flat_edges, ranks, sample_boundary_band, sample_triangles, subdivide, triangle_areas, triangulate
from .spray import outline_beziers

_EPSILON = 1e-9
BLEED_ALPHA = 0.8       # diffusion particles' alpha, a share of the interior particles'
# A speck's tint: its value and warm/cool shifts each one of two signs, of the spread
# (standard deviation, in units of the variance) of shading.vary's usual levels: 5 value
# levels (±1, ±0.5, 0) and 3 warmth levels of half the variance. Four tints per tone.
_SPECK_VALUE = float(np.sqrt(0.375))
_SPECK_WARMTH = float(np.sqrt(0.5)) * shading.WARMTH_SHARE


class LineStream(IntEnum):
    """Painterly line draws on the line's node: per resampled point, then per sub-segment.
    A *_VARIATION member is a `shading.vary_seeded` variation, not a stream."""

    POINT = 1            # a point's jitter across the segment
    HEAD = 2             # a segment's overshoot past its start corner
    TAIL = 3             # and past its end corner
    BREAK = 4            # whether a sub-segment breaks away
    WIDTH = 5
    DAB_VARIATION = 0    # a sub-segment's colour


class SurfaceStream(IntEnum):
    """Painterly surface draws on the surface's node (particles on its boil child while
    boiling). A *_VARIATION member is a `shading.vary_seeded` variation, not a stream."""

    OUTLINE = 11         # a wash outline point's wobble
    RING_X = 21          # a piece's blob points' jitter
    RING_Y = 22
    PIECE_VALUE = 23     # a piece's glaze: value shift
    PIECE_WARMTH = 24    # and warm/cool shift
    PARTICLES = 31       # interior particles per piece (or polygon)
    PARTICLE_TRIANGLE = 32
    PARTICLE_U = 33      # where in its triangle
    PARTICLE_V = 34
    PARTICLE_SIZE = 35
    PARTICLE_DETAIL = 36  # whether a sub-pixel particle is drawn (detail.thin)
    BLEED_ALONG = 41     # where along the boundary
    BLEED_ACROSS = 42    # how far in or out of it
    BLEED_SIZE = 43
    BLEED_DETAIL = 44
    PARTICLE_VARIATION = 4
    BLEED_VARIATION = 5


def _check(condition: bool, message: str):
    if not condition:
        raise ValueError(message)


@dataclass(frozen=True)
class LineStyle:
    """How a painterly line is drawn (lengths in px at scale 1)."""

    step: float = 5.0            # du: resampling increment
    jitter: float = 0.8          # V(LineP): perpendicular jitter of each point
    run: int = 3                 # increments per sub-segment (source: 1)
    breaks: float = 0.25         # chance a sub-segment breaks from the one before
    gap: float = 0.7             # gap at a break, as a share of one increment (< 1)
    overshoot: float = 1.5       # each segment's ends reach past the corner by up to this
    width: float = 1.6           # line width
    width_jitter: float = 0.3    # relative width variance per sub-segment
    taper: float = 0.45          # thinning of a sub-segment toward its ends (0 = none)
    color_jitter: float = 0.06   # V(LineC)

    def __post_init__(self):
        _check(self.step > 0, f"step: must be > 0 px, got {self.step!r}")
        _check(self.jitter >= 0, f"jitter: must be >= 0 px, got {self.jitter!r}")
        _check(isinstance(self.run, int) and 1 <= self.run <= 16,
               f"run: must be an integer in [1, 16], got {self.run!r}")
        _check(0 <= self.breaks <= 1, f"breaks: must be in [0, 1], got {self.breaks!r}")
        _check(0 <= self.gap < 1, f"gap: must be in [0, 1), got {self.gap!r}")
        _check(self.overshoot >= 0, f"overshoot: must be >= 0 px, got {self.overshoot!r}")
        _check(self.width > 0, f"width: must be > 0 px, got {self.width!r}")
        _check(0 <= self.width_jitter < 1, f"width_jitter: must be in [0, 1), got {self.width_jitter!r}")
        _check(0 <= self.taper < 1, f"taper: must be in [0, 1), got {self.taper!r}")
        _check(0 <= self.color_jitter <= 1, f"color_jitter: must be in [0, 1], got {self.color_jitter!r}")


@dataclass(frozen=True)
class SurfaceStyle:
    """How a painterly surface is painted (lengths in px at scale 1)."""

    piece: float | None = 26.0       # subdivision piece size; None = no subdivision
    max_pieces: int = 40             # larger polygons get proportionally larger pieces
    vertex_jitter: float = 0.15      # piece corner jitter, share of the piece size
    spread: float = 1.05             # pieces grown about their centre
    piece_variance: float = 0.07
    piece_alpha: float = 0.3
    fill_alpha: float = 0.9
    rim: float = 1.2                 # width of the darker pooled edge of the wash (0 = none)
    rim_alpha: float = 0.35
    edge_step: float = 9.0
    edge_jitter: float = 0.9
    particles: float = 8.0           # PrtlN0 per piece
    particle_jitter: float = 4.0     # V
    particle_size: float = 0.7       # radius
    particle_variance: float = 0.12
    particle_alpha: float = 0.7
    bleed: float = 3.0               # DPrtlW: diffusion band width
    bleed_density: float = 0.4       # diffusion particles per px of boundary
    smallest_dot: float | None = None  # particles of smaller radius are thinned (detail.thin); None: all drawn
    speck: float = 0.0               # particles of smaller radius are specks (see particle_dots); 0: none
    boundary: LineStyle | None = field(default_factory=LineStyle)
    boundary_darken: float = 0.35

    def __post_init__(self):
        _check(self.piece is None or self.piece > 0, f"piece: must be > 0 px or none, got {self.piece!r}")
        _check(isinstance(self.max_pieces, int) and self.max_pieces >= 1,
               f"max_pieces: must be an integer >= 1, got {self.max_pieces!r}")
        _check(0 <= self.vertex_jitter <= 0.5, f"vertex_jitter: must be in [0, 0.5], got {self.vertex_jitter!r}")
        _check(1 <= self.spread <= 2, f"spread: must be in [1, 2], got {self.spread!r}")
        for name in ("piece_variance", "piece_alpha", "fill_alpha", "rim_alpha", "particle_variance",
                     "particle_alpha", "boundary_darken"):
            value = getattr(self, name)
            _check(0 <= value <= 1, f"{name}: must be in [0, 1], got {value!r}")
        for name in ("rim", "edge_jitter", "particles", "particle_jitter", "bleed", "bleed_density"):
            value = getattr(self, name)
            _check(value >= 0, f"{name}: must be >= 0, got {value!r}")
        _check(self.edge_step > 0, f"edge_step: must be > 0 px, got {self.edge_step!r}")
        _check(self.particle_size > 0, f"particle_size: must be > 0 px, got {self.particle_size!r}")
        _check(self.smallest_dot is None or self.smallest_dot > 0,
               f"smallest_dot: must be > 0 px or none, got {self.smallest_dot!r}")
        _check(self.speck >= 0, f"speck: must be >= 0 px, got {self.speck!r}")


@dataclass(frozen=True, eq=False)
class Surface:
    """Display nodes of a batch of painterly polygons, by part."""

    wash: tuple[Path, ...]
    particles: Dots
    bleed: Dots
    boundaries: tuple[Path, ...]

    def groups(self) -> list[Group]:
        """Part groups in drawing order: `wash`, `particles`, `boundaries`."""
        return [Group("wash", self.wash), Group("particles", (self.particles, self.bleed)),
                Group("boundaries", self.boundaries)]


# --- painterly lines ------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Tracks:
    """Sub-points at increment spacing of many tracks (a polyline segment or a whole
    curve each), flat: track t owns points first[t] : first[t] + intervals[t] + 1."""

    points: np.ndarray       # (M, 2) before jitter
    normals: np.ndarray      # (M, 2)
    first: np.ndarray        # (T,)
    intervals: np.ndarray    # (T,) multiples of run
    line: np.ndarray         # (T,) owning line (index into the batch)
    index: np.ndarray        # (T,) track number within its line
    scale: np.ndarray        # (T,)


def _as_list(polylines) -> list[np.ndarray]:
    if isinstance(polylines, np.ndarray) and polylines.ndim == 3:
        return list(polylines)
    return [np.asarray(p, dtype=np.float64) for p in polylines]


def _per_item(value, count: int, default: float) -> np.ndarray:
    return np.broadcast_to(np.asarray(default if value is None else value, dtype=np.float64), (count,)).copy()


def _segment_tracks(polylines, closed, scale, style: LineStyle, view=None, boil: Boil | None = None) -> _Tracks:
    """Tracks of the polylines' segments; with `view`, only of those that may paint in it
    (once `boil` has moved their dabs)."""
    lines = _as_list(polylines)
    closed = np.broadcast_to(np.asarray(closed, dtype=bool), (len(lines),))
    starts, ends, owner, index = [], [], [], []
    for number, (points, ring) in enumerate(zip(lines, closed)):
        following = np.roll(points, -1, axis=0) if ring else points[1:]
        starts.append(points[:len(following)])
        ends.append(following)
        owner.append(np.full(len(following), number))
        index.append(np.arange(len(following)))
    start, end = np.concatenate(starts), np.concatenate(ends)
    owner, index = np.concatenate(owner), np.concatenate(index)
    if view is not None:
        # A segment's dabs stay within jitter, overshoot and width of it (twice that, for
        # the outline splines' bulge), and the boil's wobble of it (px, unscaled).
        wobble_reach = 0.0 if boil is None else boil.amplitude
        reach = (2.0 * (style.jitter + style.overshoot + style.width) * scale[owner] + 1.0 + wobble_reach)[:, None]
        near = in_view(np.minimum(start, end) - reach, np.maximum(start, end) + reach, view)
        start, end, owner, index = start[near], end[near], owner[near], index[near]
    vector = end - start
    length = np.linalg.norm(vector, axis=-1)
    track_scale = scale[owner]
    dabs = np.maximum(1, np.round(length / (style.step * style.run * track_scale))).astype(np.int64)
    intervals = dabs * style.run
    sizes = intervals + 1
    first = np.cumsum(sizes) - sizes
    track = np.repeat(np.arange(len(start)), sizes)
    q = np.arange(sizes.sum()) - first[track]
    t = q / intervals[track]
    points = start[track] + vector[track] * t[:, None]
    direction = vector / np.maximum(length, _EPSILON)[:, None]
    normals = np.stack([direction[:, 1], -direction[:, 0]], axis=-1)[track]
    return _Tracks(points, normals, first, intervals, owner, index, track_scale)


def _curve_tracks(curves, scale, style: LineStyle) -> _Tracks:
    """Curves given as Bézier segments (K, 4, 2) each, resampled along their length."""
    pieces, normals, sizes = [], [], []
    for number, beziers in enumerate(curves):
        dense = sample_beziers(np.asarray(beziers, dtype=np.float64), per_segment=24)
        length = float(np.linalg.norm(np.diff(dense, axis=0), axis=-1).sum())
        intervals = max(1, round(length / (style.step * style.run * scale[number]))) * style.run
        points = resample_polyline(dense, intervals + 1)
        pieces.append(points)
        normals.append(left_normals(points))
        sizes.append(intervals + 1)
    sizes = np.array(sizes, dtype=np.int64)
    count = len(sizes)
    return _Tracks(np.concatenate(pieces), np.concatenate(normals), np.cumsum(sizes) - sizes, sizes - 1,
                   np.arange(count), np.zeros(count, dtype=np.int64), scale.copy())


def _dabs(tracks: _Tracks, colors, seeds: Seeds, ids, style: LineStyle, boil, frame):
    """Outline Béziers (D, 1, K, 4, 2) and colours (D, 4) of every sub-segment."""
    run = style.run
    track_of_point = np.repeat(np.arange(len(tracks.first)), tracks.intervals + 1)
    q = np.arange(len(tracks.points)) - tracks.first[track_of_point]
    point_ids = combine(ids[tracks.line[track_of_point]], tracks.index[track_of_point], q)
    offsets = seeds.rnd(point_ids, LineStream.POINT) * style.jitter * tracks.scale[track_of_point]
    jittered = tracks.points + tracks.normals * offsets[:, None]
    jittered = wobble(jittered, seeds, point_ids, boil, frame)

    per_track = tracks.intervals // run
    dab_track = np.repeat(np.arange(len(per_track)), per_track)
    j = ranks(dab_track)
    gather = tracks.first[dab_track][:, None] + j[:, None] * run + np.arange(run + 1)[None, :]
    points = jittered[gather].copy()
    dab_ids = combine(ids[tracks.line[dab_track]], tracks.index[dab_track], j)
    scale = tracks.scale[dab_track]

    # Corners: a segment's first and last sub-segments overshoot along their own direction.
    head, tail = j == 0, j == per_track[dab_track] - 1
    reach = style.overshoot * scale
    out_start = points[:, 0] - points[:, 1]
    out_end = points[:, -1] - points[:, -2]
    points[:, 0] += np.where(head, seeds.uniform(dab_ids, LineStream.HEAD) * reach, 0.0)[:, None] * _unit(out_start)
    points[:, -1] += np.where(tail, seeds.uniform(dab_ids, LineStream.TAIL) * reach, 0.0)[:, None] * _unit(out_end)
    # Breaks: the sub-segment starts a little further on, leaving a gap after the last one.
    broken = (~head) & (seeds.uniform(dab_ids, LineStream.BREAK) < style.breaks)
    points[:, 0] += np.where(broken, style.gap, 0.0)[:, None] * (points[:, 1] - points[:, 0])

    s = np.linspace(0.0, 1.0, run + 1)
    taper = 1.0 - style.taper * (1.0 - np.sin(np.pi * s))
    half = 0.5 * style.width * scale * (1.0 + style.width_jitter * seeds.rnd(dab_ids, LineStream.WIDTH))
    widths = half[:, None] * taper[None, :]
    beziers = outline_beziers(points, widths, widths, cap="round")
    base = shading.rgba(colors)
    base = base[tracks.line[dab_track]] if base.ndim == 2 else np.broadcast_to(base, (len(dab_ids), 4))
    dab_colors = shading.snap(shading.vary_seeded(base, seeds, dab_ids, style.color_jitter,
                                                stream=LineStream.DAB_VARIATION), 1.0 / 16.0)
    return beziers, dab_colors


def _unit(vectors):
    return vectors / np.maximum(np.linalg.norm(vectors, axis=-1, keepdims=True), _EPSILON)


def painterly_lines(polylines, colors, seeds: Seeds, *, ids=None, style: LineStyle = LineStyle(),
                    closed=False, scale=None, boil: Boil | None = None, frame: int = 0,
                    name: str = "line", view: tuple[float, float] | None = None) -> list[Path]:
    """Painterly lines along polylines (a list of (N_i, 2) or a (B, N, 2) array), every
    segment drawn as jittered, breaking, colour-jittered sub-segments. colors: one colour
    or (B, 4); closed, scale: per line or for all. One Path per distinct colour. With
    `view` (width, height), sub-segments wholly outside that frame are left out."""
    lines = _as_list(polylines)
    if not lines:
        return []
    ids = np.arange(len(lines)) if ids is None else np.asarray(ids, dtype=np.int64)
    tracks = _segment_tracks(lines, closed, _per_item(scale, len(lines), 1.0), style, view, boil)
    beziers, dab_colors = _dabs(tracks, colors, seeds, ids, style, boil, frame)
    return _dab_paths(name, beziers, dab_colors, view)


def painterly_curves(curves, colors, seeds: Seeds, *, ids=None, style: LineStyle = LineStyle(),
                     scale=None, boil: Boil | None = None, frame: int = 0, name: str = "curve",
                     view: tuple[float, float] | None = None) -> list[Path]:
    """Painterly lines along Bézier paths: `curves` is a list of (K, 4, 2) segment arrays
    (e.g. from catmull_rom_beziers), each resampled at du along its whole length."""
    curves = list(curves)
    if not curves:
        return []
    ids = np.arange(len(curves)) if ids is None else np.asarray(ids, dtype=np.int64)
    tracks = _curve_tracks(curves, _per_item(scale, len(curves), 1.0), style)
    beziers, dab_colors = _dabs(tracks, colors, seeds, ids, style, boil, frame)
    return _dab_paths(name, beziers, dab_colors, view)


def _dab_paths(name: str, beziers, colors, view) -> list[Path]:
    """Sub-segment outlines (D, 1, K, 4, 2) as one Path per colour, those wholly outside
    `view` (when given) left out: a Bézier lies within its control points' box."""
    if view is not None:
        shown = in_view(beziers.min(axis=(1, 2, 3)), beziers.max(axis=(1, 2, 3)), view)
        beziers, colors = beziers[shown], colors[shown]
    return paths_by_color(name, beziers, colors)


# --- painterly surfaces ---------------------------------------------------------------

def _wash_outlines(polygons, seeds: Seeds, ids, style: SurfaceStyle, scale, boil, frame):
    """Closed splines through each polygon's wobbled, resampled outline: flat vertices,
    codes and per-polygon offsets (polygons keep their order)."""
    edges = flat_edges(polygons)
    vector = edges["end"] - edges["start"]
    length = np.linalg.norm(vector, axis=-1)
    step = style.edge_step * scale[edges["owner"]]
    counts = np.maximum(1, np.round(length / step)).astype(np.int64)
    edge_of = np.repeat(np.arange(len(length)), counts)
    q = ranks(edge_of)
    t = q / counts[edge_of]
    points = edges["start"][edge_of] + vector[edge_of] * t[:, None]
    direction = vector / np.maximum(length, _EPSILON)[:, None]
    normal = np.stack([direction[:, 1], -direction[:, 0]], axis=-1)[edge_of]
    owner = edges["owner"][edge_of]
    point_ids = combine(ids[owner], edges["index"][edge_of], q)
    # Damp the wobble where short edges pack points closer than edge_step.
    amount = style.edge_jitter * scale[owner] * np.minimum(1.0, (length / counts)[edge_of] / step[edge_of])
    points = points + normal * (seeds.rnd(point_ids, SurfaceStream.OUTLINE) * amount)[:, None]
    points = wobble(points, seeds, point_ids, boil, frame)
    sizes = np.bincount(owner, minlength=len(polygons))
    first = np.cumsum(sizes) - sizes
    lengths = 3 * sizes + 2                      # move, three per cubic, close
    offsets = np.r_[0, np.cumsum(lengths)]
    vertices = np.zeros((offsets[-1], 2))
    codes = np.zeros(offsets[-1], dtype=np.uint8)
    for size in np.unique(sizes):
        members = np.flatnonzero(sizes == size)
        beziers = catmull_rom_beziers(points[first[members][:, None] + np.arange(size)[None, :]], closed=True)
        rows = (offsets[members][:, None] + np.arange(3 * size + 2)[None, :]).reshape(-1)
        vertices[rows], codes[rows] = cubic_subpaths(beziers, closed=True)
    return vertices, codes, offsets


def piece_patches(triangles, seeds: Seeds, piece_ids, style: SurfaceStyle, piece_size, boil, frame):
    """Soft patches (Q, 1, 6, 4, 2), one press of a round brush per piece: the closed
    interpolating spline through the piece's edge midpoints and its corners pulled a
    third of the way to the centre (a rounded, convex blob inside the piece), jittered,
    then grown about the centre by `spread`."""
    return patch_outlines(triangles, *patch_draws(seeds, piece_ids, boil, frame), style, piece_size)


def patch_draws(seeds: Seeds, piece_ids, boil, frame) -> tuple[np.ndarray, np.ndarray | None]:
    """What fixes each piece's patch apart from where the piece lies: its blob points'
    jitter (Q, 6, 2) in [-1, 1] and their boil wobble (Q, 6, 2) px (None without boil)."""
    ring_ids = combine(piece_ids[:, None], np.arange(6)[None, :])
    jitter = np.stack([seeds.rnd(ring_ids, SurfaceStream.RING_X), seeds.rnd(ring_ids, SurfaceStream.RING_Y)], axis=-1)
    moved = None if boil is None else wobble(np.zeros(jitter.shape), seeds, ring_ids, boil, frame)
    return jitter, moved


def patch_outlines(triangles, jitter, moved, style: SurfaceStyle, piece_size):
    """`piece_patches` from the pieces' triangles (Q, 3, 2) and their `patch_draws`."""
    centre = triangles.mean(axis=1, keepdims=True)
    corners = centre + (triangles - centre) * 0.65
    middles = 0.5 * (triangles + np.roll(triangles, -1, axis=1))
    ring = np.stack([corners[:, 0], middles[:, 0], corners[:, 1], middles[:, 1], corners[:, 2], middles[:, 2]], axis=1)
    ring = ring + jitter * (style.vertex_jitter * piece_size[:, None, None])
    ring = centre + (ring - centre) * style.spread
    if moved is not None:
        ring = ring + moved
    return catmull_rom_beziers(ring, closed=True)[:, None]


def painterly_surface(polygons, colors, seeds: Seeds, *, ids=None, style: SurfaceStyle = SurfaceStyle(),
                      scale=None, outline=None, boil: Boil | None = None, frame: int = 0,
                      view: tuple[float, float] | None = None) -> Surface:
    """Watercolour surfaces for a list of simple polygons ((N_i, 2) each, N_i >= 3).

    colors (P, 4) or one colour: the base colour of each polygon (light it first with
    `shading.light` for a lit look); ids (P,) identities for the seeds; scale (P,) brush
    scale; outline (P,) bools: draw boundary lines (default all); view (width, height):
    particles and boundary sub-segments wholly outside that frame are left out (a wash
    is drawn whole).
    """
    polygons = [np.asarray(p, dtype=np.float64) for p in polygons]
    count = len(polygons)
    ids = np.arange(count) if ids is None else np.asarray(ids, dtype=np.int64)
    scale = _per_item(scale, count, 1.0)
    base = shading.rgba(colors)
    base = np.broadcast_to(base, (count, 4)).copy() if base.ndim == 1 else np.asarray(base, dtype=np.float64)
    speckle_seeds = boil_seeds(seeds, boil, frame)

    vertices, codes, offsets = _wash_outlines(polygons, seeds, ids, style, scale, boil, frame)
    wash_colors = shading.snap(base * np.array([1, 1, 1, style.fill_alpha]), 1.0 / 64.0)
    wash = grouped_paths("wash", vertices, codes, offsets, wash_colors)
    if style.rim > 0:
        wash = [_with_rim(path, style, float(np.mean(scale))) for path in wash]

    # Pieces and interior particles lie in the polygons' triangles; with neither (props'
    # solids: no pieces, no particles) the triangulation is skipped.
    particles = dots("particles", np.zeros((0, 2)), np.zeros(0), np.zeros((0, 4)))
    if style.piece is not None or style.particles + style.particle_jitter >= 0.5:
        triangles, owner = triangulate(polygons)
        groups, group_owner = owner, np.arange(count)
        if style.piece is not None:
            # Pieces of `piece` px, but no more than max_pieces per polygon: a painter lays a
            # large wash in large strokes.
            area = np.bincount(owner, weights=triangle_areas(triangles), minlength=count)
            piece_size = np.maximum(style.piece * scale, np.sqrt(2.0 * area / style.max_pieces))
            triangles, owner = subdivide(triangles, owner, 0.5 * piece_size ** 2)
            piece_ids = combine(ids[owner], ranks(owner))
            patch = piece_patches(triangles, seeds, piece_ids, style, piece_size[owner], boil, frame)
            # Transparent glazes only darken: value shifts in [-variance, 0], warm/cool either way.
            patch_colors = shading.vary(base[owner], -seeds.uniform(piece_ids, SurfaceStream.PIECE_VALUE),
                                       seeds.rnd(piece_ids, SurfaceStream.PIECE_WARMTH), style.piece_variance,
                                       value_levels=3)
            patch_colors[:, 3] = style.piece_alpha * base[owner, 3]
            wash = wash + paths_by_color("piece", patch, shading.snap(patch_colors, 1.0 / 16.0))
            groups, group_owner = np.arange(len(owner)), owner
        particles = _interior_particles(triangles, groups, group_owner, speckle_seeds, ids, base, style, scale, view)
    bleed = _bleed_particles(polygons, speckle_seeds, ids, base, style, scale, view)
    return Surface(tuple(wash), particles, bleed,
                   tuple(_boundaries(polygons, base, seeds, ids, style, scale, outline, boil, frame, view)))


def _boundaries(polygons, base, seeds: Seeds, ids, style: SurfaceStyle, scale, outline, boil, frame,
                view) -> list[Path]:
    """Darker painterly lines along the outlines of the polygons chosen by `outline`."""
    if style.boundary is None:
        return []
    keep = np.ones(len(polygons), dtype=bool) if outline is None else np.asarray(outline, dtype=bool)
    if not keep.any():
        return []
    members = np.flatnonzero(keep)
    line_colors = shading.darker(base[members], style.boundary_darken)
    return painterly_lines([polygons[i] for i in members], line_colors, seeds.child("boundary"),
                           ids=ids[members], style=style.boundary, closed=True,
                           scale=scale[members], boil=boil, frame=frame, name="boundary", view=view)


def _with_rim(path: Path, style: SurfaceStyle, scale: float) -> Path:
    rim = shading.to_color(shading.darker(path.fill, 0.5) * np.array([1, 1, 1, style.rim_alpha]))
    return Path(path.name, path.vertices, path.codes, fill=path.fill,
                stroke=Stroke(rim, style.rim * scale, cap="round", join="round"))


def _interior_particles(triangles, groups, group_owner, seeds: Seeds, ids, base, style: SurfaceStyle, scale, view):
    """PrtlN0 + rnd() V particles per group (a piece, or a whole polygon without
    subdivision), each in a triangle of its group chosen by area."""
    group_count = int(groups.max(initial=-1)) + 1
    group_ids = combine(ids[group_owner], ranks(group_owner))
    wanted = style.particles + seeds.rnd(group_ids, SurfaceStream.PARTICLES) * style.particle_jitter
    counts = np.maximum(0, np.round(wanted)).astype(np.int64)
    member = np.repeat(np.arange(group_count), counts)
    particle_ids = combine(group_ids[member], ranks(member))
    polygon = group_owner[member]
    radii = style.particle_size * scale[polygon] * (1.0 + 0.4 * seeds.rnd(particle_ids, SurfaceStream.PARTICLE_SIZE))
    kept = kept_particles(radii, 1.0, lambda: seeds.uniform(particle_ids, SurfaceStream.PARTICLE_DETAIL), style)
    member, particle_ids, polygon, radii = member[kept], particle_ids[kept], polygon[kept], radii[kept]
    areas = triangle_areas(triangles)
    cumulative = np.cumsum(areas)
    group_start = np.searchsorted(groups, np.arange(group_count))
    group_end = np.searchsorted(groups, np.arange(group_count), side="right")
    low = np.where(group_start > 0, cumulative[np.maximum(group_start - 1, 0)], 0.0)
    high = cumulative[np.maximum(group_end - 1, 0)]
    target = low[member] + seeds.uniform(particle_ids, SurfaceStream.PARTICLE_TRIANGLE) * (high - low)[member]
    triangle = np.clip(np.searchsorted(cumulative, target, side="right"), group_start[member], group_end[member] - 1)
    centers = sample_triangles(triangles[triangle], seeds.uniform(particle_ids, SurfaceStream.PARTICLE_U),
                               seeds.uniform(particle_ids, SurfaceStream.PARTICLE_V))
    return particle_dots("particles", centers, radii, base[polygon], 1.0,
                         shading.variation_draws(seeds, particle_ids, SurfaceStream.PARTICLE_VARIATION), style, view)


def _bleed_particles(polygons, seeds: Seeds, ids, base, style: SurfaceStyle, scale, view):
    """Diffusion particles in a band of width `bleed` along each polygon's boundary."""
    edges = flat_edges(polygons)
    length = np.linalg.norm(edges["end"] - edges["start"], axis=-1)
    perimeter = np.bincount(edges["owner"], weights=length, minlength=len(polygons))
    counts = np.round(style.bleed_density * perimeter / scale).astype(np.int64) if style.bleed > 0 \
        else np.zeros(len(polygons), dtype=np.int64)
    member = np.repeat(np.arange(len(polygons)), counts)
    particle_ids = combine(ids[member], ranks(member))
    radii = 0.85 * style.particle_size * scale[member] * (1.0 + 0.4 * seeds.rnd(particle_ids, SurfaceStream.BLEED_SIZE))
    # Thinned before they are placed: most of a far surface's bleed is thinned away.
    kept = kept_particles(radii, BLEED_ALPHA, lambda: seeds.uniform(particle_ids, SurfaceStream.BLEED_DETAIL), style)
    member, particle_ids, radii = member[kept], particle_ids[kept], radii[kept]
    along = seeds.uniform(particle_ids, SurfaceStream.BLEED_ALONG)
    across = seeds.uniform(particle_ids, SurfaceStream.BLEED_ACROSS)
    centers, owner, _ = sample_boundary_band(polygons, np.bincount(member, minlength=len(polygons)), along, across,
                                             style.bleed * scale, 0.33)
    return particle_dots("bleed", centers, radii, base[owner], BLEED_ALPHA,
                         shading.variation_draws(seeds, particle_ids, SurfaceStream.BLEED_VARIATION), style, view)


def _specks(radii, speck: float, smallest_dot: float) -> np.ndarray:
    """Which particles are specks: below `speck` px radius (or `smallest_dot`, if larger)."""
    return radii < max(speck, smallest_dot)


def kept_particles(radii, alpha: float, chances, style: SurfaceStyle):
    """Which particles of `radii` (N,) px a frame draws: all (a slice) unless
    style.smallest_dot is set; then those below it are thinned (detail.thin, by the
    draws `chances()` gives, with odds scaled by `alpha`: see particle_dots)."""
    if style.smallest_dot is None:
        return slice(None)
    speck = _specks(radii, style.speck, style.smallest_dot)
    sizes = np.minimum(radii, style.smallest_dot) * np.sqrt(np.where(speck, alpha, 1.0))
    return np.flatnonzero(thin(sizes, chances(), style.smallest_dot)[0])


def particle_dots(name: str, centers, radii, tones, alpha: float, variation, style: SurfaceStyle, view) -> Dots:
    """One Dots node of particles (as `kept_particles` keeps them): in their `tones`
    (N, 4) varied by the (value, warmth) `variation` draws, at `alpha` ×
    style.particle_alpha, none below style.smallest_dot px radius (when set); those
    wholly outside `view` (when given) left out.

    Particles below style.speck px radius are specks, a pixel or two across, whose
    fine shades the eye cannot tell apart: painted at the full particle alpha (kept with
    odds `alpha`, so coverage × alpha stays) with a value and a warm/cool shift of one
    of two signs each, at the spread of the usual variation. So the specks of a surface,
    interior and bleed alike, share four colours per tone (a backend's cost is per
    colour, ~100 µs in Cairo, as much as 30 dots)."""
    value, warmth = variation
    colors = shading.vary(tones, value, warmth, style.particle_variance)
    colors[:, 3] = alpha * style.particle_alpha * tones[:, 3]
    if style.smallest_dot is not None:
        speck = _specks(radii, style.speck, style.smallest_dot)
        tint = shading.shifted(tones, np.sign(value) * (_SPECK_VALUE * style.particle_variance),
                               np.sign(warmth) * (_SPECK_WARMTH * style.particle_variance))
        tint[:, 3] = style.particle_alpha * tones[:, 3]
        colors = np.where(speck[:, None], tint, colors)
        radii = np.maximum(radii, style.smallest_dot)
    if view is not None:
        shown = in_view(centers - radii[:, None], centers + radii[:, None], view)
        centers, radii, colors = centers[shown], radii[shown], colors[shown]
    return dots(name, centers, radii, shading.snap(colors, 1.0 / 12.0))
