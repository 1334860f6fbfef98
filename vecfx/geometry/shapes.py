"""Closed shapes as exact Bézier segments: ellipses, teardrops; and plane measures."""

from __future__ import annotations

import numpy as np

from .spline import catmull_rom_beziers

# Control-arm length of a cubic quarter circle (maximum radial error 0.027%).
KAPPA = 4.0 * (np.sqrt(2.0) - 1.0) / 3.0
# The unit circle as four chained quarter arcs: the start point, then three points per arc,
# from angle 0 toward +y (clockwise on screen) back to the start.
UNIT_CIRCLE = np.array([
    [1, 0], [1, KAPPA], [KAPPA, 1], [0, 1], [-KAPPA, 1], [-1, KAPPA], [-1, 0],
    [-1, -KAPPA], [-KAPPA, -1], [0, -1], [KAPPA, -1], [1, -KAPPA], [1, 0],
], dtype=np.float64)
_QUARTERS = UNIT_CIRCLE[3 * np.arange(4)[:, None] + np.arange(4)]


def ellipse_beziers(centers, rx, ry, rotation=0.0) -> np.ndarray:
    """Four-segment Bézier ellipses, batched: centers (B, 2), radii and rotation (B,) or scalar.

    Returns (B, 4, 4, 2). Segments start at angle 0 and run toward +y (clockwise on screen).
    """
    centers = np.atleast_2d(np.asarray(centers, dtype=np.float64))
    count = len(centers)
    rx = np.broadcast_to(np.asarray(rx, dtype=np.float64), (count,))
    ry = np.broadcast_to(np.asarray(ry, dtype=np.float64), (count,))
    rotation = np.broadcast_to(np.asarray(rotation, dtype=np.float64), (count,))
    scaled = _QUARTERS[None] * np.stack([rx, ry], axis=-1)[:, None, None, :]
    cos, sin = np.cos(rotation)[:, None, None], np.sin(rotation)[:, None, None]
    x, y = scaled[..., 0], scaled[..., 1]
    rotated = np.stack([x * cos - y * sin, x * sin + y * cos], axis=-1)
    return rotated + centers[:, None, None, :]


def teardrop_points(heads, lengths, angles, width_ratio=0.1) -> np.ndarray:
    """Control points (B, 5, 2) of teardrops: round head at `heads`, tail of `lengths` behind.

    `angles` is the direction of motion (radians, screen coordinates); the tail points
    the opposite way. The widest width is `width_ratio * length`, as the source's drops.
    """
    heads = np.atleast_2d(np.asarray(heads, dtype=np.float64))
    count = len(heads)
    lengths = np.broadcast_to(np.asarray(lengths, dtype=np.float64), (count,))
    angles = np.broadcast_to(np.asarray(angles, dtype=np.float64), (count,))
    half = 0.5 * np.broadcast_to(np.asarray(width_ratio, dtype=np.float64), (count,)) * lengths
    # In the drop's own frame: x forward (motion), y to the side.
    local = np.stack([
        np.stack([-lengths, np.zeros(count)], -1),        # tail tip
        np.stack([-0.25 * half, -half], -1),              # widest, one side
        np.stack([0.85 * half, -0.55 * half], -1),
        np.stack([0.85 * half, 0.55 * half], -1),         # round front
        np.stack([-0.25 * half, half], -1),               # widest, other side
    ], axis=1)
    cos, sin = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x, y = local[..., 0], local[..., 1]
    return np.stack([x * cos - y * sin, x * sin + y * cos], axis=-1) + heads[:, None, :]


def teardrop_beziers(heads, lengths, angles, width_ratio=0.1, open_tail: bool = False) -> np.ndarray:
    """Teardrop outlines as Bézier segments: closed (B, 5, 4, 2) or, open, without the
    segment that returns to the tail tip (B, 4, 4, 2), for a drop drawn as one stroke."""
    beziers = catmull_rom_beziers(teardrop_points(heads, lengths, angles, width_ratio), closed=True)
    return beziers[:, :4] if open_tail else beziers


def polygon_area(points) -> np.ndarray:
    """Signed shoelace area (..., ) of closed polygons (..., N, 2); positive = clockwise on screen."""
    points = np.asarray(points, dtype=np.float64)
    x, y = points[..., 0], points[..., 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y, axis=-1)


def polyline_length(points) -> np.ndarray:
    """Total length (...,) of polylines (..., N, 2)."""
    points = np.asarray(points, dtype=np.float64)
    return np.linalg.norm(np.diff(points, axis=-2), axis=-1).sum(axis=-1)
