"""Shape in-betweening (docs/models.md, "In-betweening"): CCLI, PCLI and the intrinsic polar variant.

Shapes are numpy arrays (N, 2) of corresponding vertices: vertex i of key `a` becomes
vertex i of key `b`. A closed polygon lists each vertex once (no repeated first point).
Every method takes `t` as a number or an array of any shape S and returns S + (N, 2),
so a whole in-between sequence is one call.

- **CCLI** (corresponding-point linear interpolation) moves each vertex on a straight
  line. Cheap; a rotation shrinks the shape (a square turned 90° loses half its area
  halfway).
- **PCLI** (polar-coordinate linear interpolation) writes the polyline as its first
  point plus N-1 segment vectors (length r, angle θ), interpolates r and θ linearly and
  chains the vectors again from the linearly interpolated first point. Segments keep
  their lengths and swing on arcs (a hand about an elbow). The angle difference δ is
  taken in (-π, π] — the shorter turn; a turn of more than half a revolution needs an
  extra key. A difference within `PI_SNAP` of ±π (a half turn up to rounding noise)
  counts as exactly +π, so nearly identical inputs never turn opposite ways. For a
  closed polygon the closing edge is implied (last vertex back to the first), so PCLI
  needs no flag for it.
- **Intrinsic** (Sederberg-style intrinsic shape blending): the first edge's angle
  (shorter turn), each vertex's turning angle and each edge's length are interpolated
  linearly; for a closed polygon the lengths are then corrected by the smallest weighted
  change that makes the edge vectors sum to zero, so the polygon closes with all its
  interpolated angles intact. Weights follow Sederberg et al. (1993): an edge whose
  length differs more between the keys absorbs more of the correction, an edge of equal
  length in both keys is bent least (`floor` keeps the weights positive).

Anchoring: PCLI and intrinsic rebuild the shape from one point that travels linearly.
`anchor` is a vertex index (default 0, the source's "first point") or "centroid" (the
vertex mean travels linearly): anchor a flame at its base vertex, a limb at its root.

Non-linear controls (docs/models.md, "In-betweening"):
`pcli(..., rotation=f, scaling=g)` replaces the linear progress of the angles by f(t)
and multiplies the lengths by g(t) (see vecfx.morph.controls for springs and splines).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

METHODS = ("ccli", "pcli", "intrinsic")
# A turn within this of a half revolution is taken as exactly +π (deterministic tie-break).
PI_SNAP = 1e-9
# Edges shorter than this (relative to the shape's size) have no direction of their own.
_DEGENERATE = 1e-12


def _shapes(a, b) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or a.shape != b.shape:
        raise ValueError(f"key shapes must both be (N, 2) arrays of corresponding vertices, "
                         f"got {a.shape} and {b.shape}")
    if len(a) < 2:
        raise ValueError("a key shape needs at least two vertices")
    return a, b


def wrap_angle(angle) -> np.ndarray:
    """Angles mapped into (-π, π]; values within PI_SNAP of ±π become +π."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(angle, dtype=np.float64), 2 * np.pi)
    return np.where(np.abs(wrapped) > np.pi - PI_SNAP, np.pi, wrapped)


def segments(points, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Edge lengths and directions (radians, screen coordinates) of a polyline or polygon.

    A closed polygon of N vertices has N edges (the last returns to the first). A
    zero-length edge takes the direction of the edge before it (or after, at the start),
    so every edge has a defined angle.
    """
    points = np.asarray(points, dtype=np.float64)
    edges = (np.roll(points, -1, axis=-2) - points) if closed else np.diff(points, axis=-2)
    lengths = np.linalg.norm(edges, axis=-1)
    angles = np.arctan2(edges[..., 1], edges[..., 0])
    scale = max(float(np.abs(points).max(initial=0.0)), 1.0)
    valid = lengths > _DEGENERATE * scale
    if not valid.all():
        index = np.where(valid, np.arange(lengths.shape[-1]), -1)
        previous = np.maximum.accumulate(index, axis=-1)
        first_valid = np.argmax(valid, axis=-1)[..., None]
        source = np.where(previous >= 0, previous, first_valid)
        angles = np.take_along_axis(angles, source, axis=-1)
    return lengths, angles


def turning_angles(points, closed: bool = True) -> np.ndarray:
    """Turning angle at each vertex in (-π, π] (0 = straight on; + = clockwise on screen).

    Closed: one per vertex (vertex i turns from edge i-1 to edge i). Open: one per
    interior vertex. The interior angle of a clockwise polygon is π minus the turning.
    """
    _, angles = segments(points, closed)
    if closed:
        return wrap_angle(angles - np.roll(angles, 1, axis=-1))
    return wrap_angle(np.diff(angles, axis=-1))


def _progress(t) -> np.ndarray:
    return np.asarray(t, dtype=np.float64)[..., None]


def _lerp(a: np.ndarray, b: np.ndarray, t) -> np.ndarray:
    """a + (b - a) t for point arrays (N, 2) and any t of shape S: S + (N, 2)."""
    return a + (b - a) * np.asarray(t, dtype=np.float64)[..., None, None]


def ccli(a, b, t) -> np.ndarray:
    """Corresponding vertices on straight lines: (1 - t) a + t b, shape S + (N, 2)."""
    a, b = _shapes(a, b)
    return _lerp(a, b, t)


def _paired_polar(a, b, closed: bool):
    """Lengths and angles of both keys; a degenerate edge borrows the other key's angle."""
    length_a, angle_a = segments(a, closed)
    length_b, angle_b = segments(b, closed)
    scale = max(float(np.abs(np.concatenate([a, b])).max()), 1.0)
    angle_a = np.where(length_a > _DEGENERATE * scale, angle_a, angle_b)
    angle_b = np.where(length_b > _DEGENERATE * scale, angle_b, angle_a)
    return length_a, angle_a, length_b, angle_b


def _per_segment(control, t: np.ndarray, count: int) -> np.ndarray:
    """A control's value at t as S + (count,): it gives S (all segments) or S + (count,)."""
    value = np.asarray(control(t) if callable(control) else control, dtype=np.float64)
    if value.ndim <= t.ndim:
        value = value[..., None]
    return np.broadcast_to(value, t.shape + (count,))


def _place(chain: np.ndarray, a: np.ndarray, b: np.ndarray, t: np.ndarray, anchor) -> np.ndarray:
    """Translate chained shapes (S, N, 2) so the anchor travels linearly from a to b."""
    if anchor == "centroid":
        target = _lerp(a.mean(axis=0, keepdims=True), b.mean(axis=0, keepdims=True), t)[..., 0, :]
        current = chain.mean(axis=-2)
    else:
        if isinstance(anchor, bool) or not isinstance(anchor, (int, np.integer)) or not -len(a) <= anchor < len(a):
            raise ValueError(f"anchor must be a vertex index in [0, {len(a) - 1}] or 'centroid', got {anchor!r}")
        target = _lerp(a[[int(anchor)]], b[[int(anchor)]], t)[..., 0, :]
        current = chain[..., anchor, :]
    return chain + (target - current)[..., None, :]


def _chain(lengths: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Points (S, K + 1, 2) from the origin along K polar segment vectors (S, K)."""
    steps = np.stack([lengths * np.cos(angles), lengths * np.sin(angles)], axis=-1)
    start = np.zeros(steps.shape[:-2] + (1, 2))
    return np.concatenate([start, np.cumsum(steps, axis=-2)], axis=-2)


def pcli(a, b, t, *, anchor=0, rotation: Callable | None = None,
         scaling: Callable | None = None) -> np.ndarray:
    """Polar interpolation of the N-1 segment vectors, chained from the anchor.

    `rotation(t)` (default t) gives the progress of every turn, shape S or S + (N-1,)
    for a per-segment timing (overlapping action: the hand lags the forearm);
    `scaling(t)` multiplies the interpolated lengths, same shapes (a spring's bounce).
    Either may also be a plain number.
    """
    a, b = _shapes(a, b)
    t = np.asarray(t, dtype=np.float64)
    length_a, angle_a, length_b, angle_b = _paired_polar(a, b, closed=False)
    turn = wrap_angle(angle_b - angle_a)
    count = len(turn)
    progress = _progress(t) if rotation is None else _per_segment(rotation, t, count)
    angles = angle_a + turn * progress
    lengths = length_a + (length_b - length_a) * _progress(t)
    if scaling is not None:
        lengths = lengths * _per_segment(scaling, t, count)
    return _place(_chain(lengths, angles), a, b, t, anchor)


def _closure_weights(length_a: np.ndarray, length_b: np.ndarray, floor: float) -> np.ndarray:
    mean = 0.5 * float(np.mean(length_a + length_b))
    return np.maximum(np.abs(length_b - length_a), floor * max(mean, _DEGENERATE)) ** 2


def intrinsic(a, b, t, *, closed: bool = True, anchor=0, floor: float = 0.05) -> np.ndarray:
    """Interpolate first-edge angle, turning angles and edge lengths; close closed polygons.

    The length correction ΔL minimises Σ ΔL_i² / w_i subject to Σ (L_i + ΔL_i) u_i = 0
    (u_i the interpolated unit edge directions): ΔL_i = -w_i u_i · M⁻¹ g with
    M = Σ w_i u_i u_iᵀ and g the closing gap. Solved for all t in one batched 2x2 step.
    """
    a, b = _shapes(a, b)
    if closed and len(a) < 3:
        raise ValueError("a closed polygon needs at least three vertices")
    t = np.asarray(t, dtype=np.float64)
    length_a, angle_a, length_b, angle_b = _paired_polar(a, b, closed)
    turning_a = wrap_angle(np.diff(angle_a))
    turning_b = wrap_angle(np.diff(angle_b))
    first = angle_a[0] + wrap_angle(angle_b[0] - angle_a[0]) * t
    turning = turning_a + (turning_b - turning_a) * _progress(t)
    angles = first[..., None] + np.concatenate([np.zeros(t.shape + (1,)), np.cumsum(turning, axis=-1)], axis=-1)
    lengths = length_a + (length_b - length_a) * _progress(t)
    if closed:
        lengths = lengths + _closure_correction(lengths, angles, _closure_weights(length_a, length_b, floor))
        # The last edge is implied by closure: chain the first N-1 edges only.
        lengths, angles = lengths[..., :-1], angles[..., :-1]
    return _place(_chain(lengths, angles), a, b, t, anchor)


def _closure_correction(lengths: np.ndarray, angles: np.ndarray, weights: np.ndarray) -> np.ndarray:
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=-1)          # (S, E, 2)
    gap = np.sum(lengths[..., None] * directions, axis=-2)                     # (S, 2)
    moment = np.einsum("e,...ei,...ej->...ij", weights, directions, directions)
    multiplier = np.einsum("...ij,...j->...i", np.linalg.pinv(moment), gap)
    return -weights * np.einsum("...ei,...i->...e", directions, multiplier)


def inbetween(a, b, t, method: str = "pcli", *, closed: bool = True, anchor=0) -> np.ndarray:
    """In-betweens of a and b by name: 'ccli', 'pcli' or 'intrinsic'."""
    if method == "ccli":
        return ccli(a, b, t)
    if method == "pcli":
        return pcli(a, b, t, anchor=anchor)
    if method == "intrinsic":
        return intrinsic(a, b, t, closed=closed, anchor=anchor)
    raise ValueError(f"unknown in-betweening method {method!r}: use one of {', '.join(METHODS)}")
