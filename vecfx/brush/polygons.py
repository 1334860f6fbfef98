"""Polygon work for painterly surfaces, batched: triangulation, subdivision, sampling.

- `triangulate`: ear clipping run on every polygon of a batch with the same vertex count
  at once (one ear per polygon per step, the best-shaped ear first, so slivers are
  avoided where the polygon allows).
- `subdivide`: longest-edge bisection of every triangle larger than its target area,
  repeated until none is; triangles keep bounded angles and the pieces tile the
  polygon exactly (particles sampled in the pieces are inside the polygon).
- `sample_triangles`, `sample_boundary_band`: uniform points in triangles and points in
  a band along polygon boundaries, all polygons in one numpy pass.
"""

from __future__ import annotations

import numpy as np

from ..geometry import polygon_area

_EPSILON = 1e-12


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _convex(polygons: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """(B,) whether each polygon turns one way at every vertex, collinear runs allowed
    (a relative tolerance: densified straight edges turn by rounding noise)."""
    before, after = np.roll(polygons, 1, axis=1), np.roll(polygons, -1, axis=1)
    turn = orientation * _cross(polygons - before, after - polygons)
    scale = np.sqrt(np.sum((polygons - before) ** 2, -1) * np.sum((after - polygons) ** 2, -1))
    return np.all(turn >= -1e-9 * scale, axis=1)


def _inside_ears(points, before, after, orientation) -> np.ndarray:
    """(B, N): whether any other remaining vertex lies inside the ear (prev, i, next)."""
    a, b, c = before[:, :, None], points[:, :, None], after[:, :, None]
    p = points[:, None, :]
    d1 = orientation[..., None] * _cross(b - a, p - a)
    d2 = orientation[..., None] * _cross(c - b, p - b)
    d3 = orientation[..., None] * _cross(a - c, p - c)
    return ((d1 > _EPSILON) & (d2 > _EPSILON) & (d3 > _EPSILON)).any(axis=2)


def triangulate_batch(polygons: np.ndarray) -> np.ndarray:
    """Vertex indices (B, N - 2, 3) of triangles covering each simple polygon (B, N, 2)."""
    polygons = np.asarray(polygons, dtype=np.float64)
    count, size = polygons.shape[:2]
    orientation = np.where(polygon_area(polygons) >= 0, 1.0, -1.0)[:, None]
    remaining = np.tile(np.arange(size), (count, 1))
    rows = np.arange(count)[:, None]
    # Every convex vertex of a convex polygon is an ear (and stays one as ears are cut),
    # so only the other polygons need the O(N²) test for vertices inside a candidate ear.
    concave = np.flatnonzero(~_convex(polygons, orientation))
    triangles = []
    for width in range(size, 3, -1):
        points = polygons[rows, remaining]
        before, after = np.roll(points, 1, axis=1), np.roll(points, -1, axis=1)
        convex = orientation * _cross(points - before, after - points) > _EPSILON
        ear = convex.copy()
        if len(concave):
            ear[concave] &= ~_inside_ears(points[concave], before[concave], after[concave], orientation[concave])
        edges = (np.sum((points - before) ** 2, -1) + np.sum((after - points) ** 2, -1)
                 + np.sum((after - before) ** 2, -1))
        quality = np.abs(_cross(points - before, after - points)) / np.maximum(edges, _EPSILON)
        chosen = np.argmax(np.where(ear, quality, -1.0 + quality * 1e-3), axis=1)
        index = np.arange(width)
        triangles.append(np.stack([remaining[rows[:, 0], (chosen - 1) % width], remaining[rows[:, 0], chosen],
                                   remaining[rows[:, 0], (chosen + 1) % width]], axis=-1))
        keep = index[None, :] != chosen[:, None]
        remaining = remaining[keep].reshape(count, width - 1)
    triangles.append(remaining)
    return np.stack(triangles, axis=1)


def triangulate(polygons) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (T, 3, 2) of a list of polygons and the polygon index (T,) of each, in
    polygon order (polygons with the same vertex count are clipped together)."""
    polygons = [np.asarray(p, dtype=np.float64) for p in polygons]
    pieces: list[tuple[int, np.ndarray]] = []
    for size in sorted({len(p) for p in polygons}):
        members = [i for i, p in enumerate(polygons) if len(p) == size]
        batch = np.stack([polygons[i] for i in members])
        corners = np.take_along_axis(batch[:, None, :, :], triangulate_batch(batch)[..., None], axis=2)
        pieces.extend(zip(members, corners))
    pieces.sort(key=lambda item: item[0])
    triangles = np.concatenate([corners for _, corners in pieces]) if pieces else np.zeros((0, 3, 2))
    owner = np.concatenate([np.full(len(corners), i) for i, corners in pieces]) if pieces else np.zeros(0, int)
    return triangles, owner


def triangle_areas(triangles) -> np.ndarray:
    triangles = np.asarray(triangles, dtype=np.float64)
    return 0.5 * np.abs(_cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]))


def subdivide(triangles, owner, target_area, max_rounds: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Triangles split by longest-edge bisection until each is at most its polygon's
    `target_area` (scalar or per polygon); output stays grouped in polygon order."""
    triangles = np.asarray(triangles, dtype=np.float64)
    owner = np.asarray(owner)
    target = np.broadcast_to(np.asarray(target_area, dtype=np.float64), (int(owner.max(initial=-1)) + 1,))
    for _ in range(max_rounds):
        large = triangle_areas(triangles) > target[owner]
        if not large.any():
            break
        big = triangles[large]
        edge = np.stack([np.sum((big[:, 1] - big[:, 0]) ** 2, -1), np.sum((big[:, 2] - big[:, 1]) ** 2, -1),
                         np.sum((big[:, 0] - big[:, 2]) ** 2, -1)], axis=-1)
        start = np.argmax(edge, axis=1)           # longest edge runs start → start + 1
        order = (start[:, None] + np.arange(3)[None, :]) % 3
        a, b, c = (np.take_along_axis(big, order[:, k, None, None].repeat(2, -1), axis=1)[:, 0] for k in range(3))
        middle = 0.5 * (a + b)
        halves = np.stack([np.stack([a, middle, c], 1), np.stack([middle, b, c], 1)], axis=1).reshape(-1, 3, 2)
        triangles = np.concatenate([triangles[~large], halves])
        owner = np.concatenate([owner[~large], np.repeat(owner[large], 2)])
        order = np.argsort(owner, kind="stable")
        triangles, owner = triangles[order], owner[order]
    return triangles, owner


def ranks(owner) -> np.ndarray:
    """Index of each element within its group (owner sorted ascending)."""
    owner = np.asarray(owner)
    if len(owner) == 0:
        return np.zeros(0, dtype=np.int64)
    starts = np.r_[0, np.flatnonzero(np.diff(owner)) + 1]
    lengths = np.diff(np.r_[starts, len(owner)])
    return np.arange(len(owner)) - np.repeat(starts, lengths)


def sample_triangles(triangles, u1, u2) -> np.ndarray:
    """Uniform points in triangles (N, 3, 2) from two uniform draws (N,) each."""
    root = np.sqrt(u1)[:, None]
    return ((1 - root) * triangles[:, 0] + root * (1 - u2)[:, None] * triangles[:, 1]
            + root * u2[:, None] * triangles[:, 2])


def flat_edges(polygons) -> dict:
    """Every edge of every closed polygon in one array: start, end, owner, index."""
    polygons = [np.asarray(p, dtype=np.float64) for p in polygons]
    sizes = np.array([len(p) for p in polygons], dtype=np.int64)
    start = np.concatenate(polygons) if polygons else np.zeros((0, 2))
    first = np.cumsum(sizes) - sizes
    owner = np.repeat(np.arange(len(polygons)), sizes)
    index = np.arange(len(start)) - np.repeat(first, sizes)
    following = np.where(index + 1 < sizes[owner], np.arange(len(start)) + 1, first[owner])
    return {"start": start, "end": start[following], "owner": owner, "index": index, "sizes": sizes}


def sample_boundary_band(polygons, counts, u_along, u_across, width, inner_share: float):
    """Points in a band along each polygon's boundary: counts (P,) points per polygon,
    positions uniform by arc length, offset along the outward normal by up to width
    (P,) outside and inner_share * width inside, denser near the boundary (the bleed of
    wet paint into the paper). Returns points (N, 2), owner (N,), signed offset (N,)."""
    edges = flat_edges(polygons)
    vector = edges["end"] - edges["start"]
    length = np.linalg.norm(vector, axis=-1)
    cumulative = np.cumsum(length)
    perimeter = np.bincount(edges["owner"], weights=length, minlength=len(counts))
    before = np.cumsum(perimeter) - perimeter
    owner = np.repeat(np.arange(len(counts)), counts)
    target = before[owner] + u_along * perimeter[owner]
    edge = np.minimum(np.searchsorted(cumulative, target, side="right"), len(length) - 1)
    along = (target - (cumulative[edge] - length[edge])) / np.maximum(length[edge], _EPSILON)
    base = edges["start"][edge] + vector[edge] * along[:, None]
    area = 0.5 * np.bincount(edges["owner"], weights=_cross(edges["start"], edges["end"]), minlength=len(counts))
    # Outward normal: for clockwise-on-screen (positive area) polygons it is the left normal
    # of the direction of travel, (dy, -dx) with y down.
    direction = vector[edge] / np.maximum(length[edge], _EPSILON)[:, None]
    outward = np.stack([direction[:, 1], -direction[:, 0]], axis=-1) * np.where(area[owner] >= 0, 1.0, -1.0)[:, None]
    # A share of the particles lies uniformly just inside; the rest bleeds outward, denser
    # near the boundary (offset = width * v^2 for uniform v).
    inner = inner_share / (1.0 + inner_share)
    outside = u_across >= inner
    v = np.where(outside, (u_across - inner) / (1.0 - inner), u_across / max(inner, _EPSILON))
    offset = np.where(outside, v * v, -inner_share * v) * width[owner]
    return base + outward * offset[:, None], owner, offset
