"""Interpolating splines as exact cubic Bézier segments, batched over many curves.

The interpolating spline is the centripetal Catmull-Rom spline (alpha = 0.5, Barry and
Goldman's pyramidal form). It passes through every control point, never forms cusps or
self-intersections inside a segment, and each segment *is* a cubic polynomial, so the
conversion to a cubic Bézier is exact: with tangents m1, m2 at the segment's ends
(already scaled to the segment's own parameter interval), the Bézier controls are
P1 + m1/3 and P2 - m2/3. Open curves get phantom end points mirrored through the first
and last point, so the end tangents point along the first and last chords.

Every function takes arrays of shape (..., N, D): the leading axes are a batch of curves
with the same number of points, evaluated in one numpy call; D is 2 (screen) or 3 (world)
except for the normals, which are planar.
"""

from __future__ import annotations

import numpy as np

_EPSILON = 1e-9


def catmull_rom_beziers(points, closed: bool = False, alpha: float = 0.5) -> np.ndarray:
    """Bézier segments (..., K, 4, 2) of the interpolating spline through `points` (..., N, 2).

    K = N - 1 for an open curve and N for a closed one. N = 2 gives a straight segment.
    """
    points = np.asarray(points, dtype=np.float64)
    if points.shape[-2] < 2:
        raise ValueError("a spline needs at least two control points")
    if closed:
        extended = np.concatenate([points[..., -1:, :], points, points[..., :2, :]], axis=-2)
    else:
        first = 2 * points[..., :1, :] - points[..., 1:2, :]
        last = 2 * points[..., -1:, :] - points[..., -2:-1, :]
        extended = np.concatenate([first, points, last], axis=-2)
    # Chords between consecutive points and their lengths to the power alpha, once for
    # all three knot intervals a segment needs (p0-p1, p1-p2, p2-p3).
    chords = np.diff(extended, axis=-2)
    spans = np.maximum(np.einsum("...i,...i->...", chords, chords) ** (0.5 * alpha), _EPSILON)[..., None]
    c01, c12, c23 = chords[..., :-2, :], chords[..., 1:-1, :], chords[..., 2:, :]
    d01, d12, d23 = spans[..., :-2, :], spans[..., 1:-1, :], spans[..., 2:, :]
    m1 = d12 * (c01 / d01 - (c01 + c12) / (d01 + d12) + c12 / d12)
    m2 = d12 * (c12 / d12 - (c12 + c23) / (d12 + d23) + c23 / d23)
    p1, p2 = extended[..., 1:-2, :], extended[..., 2:-1, :]
    return np.stack([p1, p1 + m1 / 3.0, p2 - m2 / 3.0, p2], axis=-2)


def _bernstein(samples: int) -> np.ndarray:
    u = np.linspace(0.0, 1.0, samples, endpoint=False)
    v = 1.0 - u
    return np.stack([v ** 3, 3 * v * v * u, 3 * v * u * u, u ** 3], axis=-1)


def sample_beziers(beziers, per_segment: int = 16) -> np.ndarray:
    """Points along chained segments (..., K, 4, 2) → (..., K * per_segment + 1, 2).

    One precomputed basis-matrix product serves every curve of the batch.
    """
    beziers = np.asarray(beziers, dtype=np.float64)
    basis = _bernstein(per_segment)
    inner = np.einsum("sc,...kcd->...ksd", basis, beziers)
    inner = inner.reshape(beziers.shape[:-3] + (beziers.shape[-3] * per_segment, beziers.shape[-1]))
    return np.concatenate([inner, beziers[..., -1:, 3, :]], axis=-2)


def spline_points(points, count: int, closed: bool = False) -> np.ndarray:
    """`count` points spaced evenly by arc length along the interpolating spline."""
    beziers = catmull_rom_beziers(points, closed)
    dense = sample_beziers(beziers, per_segment=max(8, 4 * count // max(1, beziers.shape[-3])))
    return resample_polyline(dense, count)


def polyline_lengths(points) -> np.ndarray:
    """Cumulative arc length (..., N), starting at 0."""
    points = np.asarray(points, dtype=np.float64)
    steps = np.linalg.norm(np.diff(points, axis=-2), axis=-1)
    return np.concatenate([np.zeros(steps.shape[:-1] + (1,)), np.cumsum(steps, axis=-1)], axis=-1)


def resample_polyline(points, count: int) -> np.ndarray:
    """`count` points evenly spaced by arc length along each polyline of a batch."""
    points = np.asarray(points, dtype=np.float64)
    dimension = points.shape[-1]
    lengths = polyline_lengths(points)
    flat_points = points.reshape(-1, points.shape[-2], dimension)
    flat_lengths = lengths.reshape(-1, lengths.shape[-1])
    total = flat_lengths[:, -1:]
    targets = np.linspace(0.0, 1.0, count)[None, :] * total
    n = flat_points.shape[1]
    # Vectorised searchsorted over the batch: offset each row into its own range.
    offsets = np.arange(len(flat_lengths))[:, None] * (total.max() + 1.0 if total.size else 1.0)
    index = np.searchsorted((flat_lengths + offsets).ravel(), (targets + offsets).ravel(), side="right")
    index = index.reshape(targets.shape) - np.arange(len(flat_lengths))[:, None] * n
    index = np.clip(index, 1, n - 1)
    rows = np.arange(len(flat_lengths))[:, None]
    left, right = flat_lengths[rows, index - 1], flat_lengths[rows, index]
    weight = np.where(right - left > _EPSILON, (targets - left) / np.maximum(right - left, _EPSILON), 0.0)
    before = flat_points[rows, index - 1]
    result = before + weight[..., None] * (flat_points[rows, index] - before)
    return result.reshape(points.shape[:-2] + (count, dimension))


def left_normals(points) -> np.ndarray:
    """Unit normals (..., N, 2) to the left of the direction of travel, on screen (y down).

    Tangents are central differences (one-sided at the ends).
    """
    points = np.asarray(points, dtype=np.float64)
    tangents = np.gradient(points, axis=-2)
    norm = np.maximum(np.linalg.norm(tangents, axis=-1, keepdims=True), _EPSILON)
    tangents = tangents / norm
    return np.stack([tangents[..., 1], -tangents[..., 0]], axis=-1)


def offset_polyline(points, distances) -> np.ndarray:
    """Points moved along their left normals by `distances` (scalar or (..., N))."""
    points = np.asarray(points, dtype=np.float64)
    return points + left_normals(points) * np.asarray(distances, dtype=np.float64)[..., None]


def sample_rows(values: np.ndarray, position) -> np.ndarray:
    """Rows of `values` (N, ...) at fractional row positions (any shape), linear between
    rows and clamped to the first and last."""
    index = np.clip(position, 0.0, len(values) - 1.000001)
    low = np.floor(index).astype(np.int64)
    weight = (index - low).reshape(np.shape(index) + (1,) * (values.ndim - 1))
    return values[low] * (1 - weight) + values[low + 1] * weight
