"""Assessment of in-betweens (docs/models.md, "Assessment"): area/length error, local validity, timing.

- **Area error.** The ideal in-between area S_t varies linearly from the first key's
  area S_a to the second's S_b; `Error(t) = (S_achieved - S_t) / S_t`; an in-between
  sequence is acceptable where |Error| < 10% for every t. Open polylines use length
  instead of area. Areas are measured with the keys' own winding: an in-between that
  turns inside out gets a negative area and so an error below -100%, never a pass.
- **Local validity.** A figure of several parts can keep its total area while one limb
  collapses, so `assess_figure` applies the criterion to each part and, separately, to
  the whole (the sum of the closed parts' areas, or of the lengths if all are open).
- **Timing.** `spacing` gives the distances between successive positions of a
  trajectory; `timing` names the spacing pattern in the animator's terms:
  `ease-in` (slow in: spacing shrinks toward the end, the motion settles into its last
  key — a cannonball reaching the top), `ease-out` (slow out: spacing grows, the motion
  leaves its first key slowly and speeds up), `ease-in-out` (both; small spacing at both
  ends), `slow-middle` (tightest spacing mid-way: fast at both keys, like a walk's hip
  at mid-stance), `uniform` (even spacing — a balloon rising steadily), `still` (no
  motion), `irregular` otherwise.
  Note CSS uses "ease-in" for the opposite (a slow *start*); these names follow the
  animator's "slow in / slow out" to the key.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry import polygon_area, polyline_length
from .interpolate import METHODS, inbetween, segments, wrap_angle

TOLERANCE = 0.10
TIMING_KINDS = ("uniform", "ease-in", "ease-out", "ease-in-out", "slow-middle", "irregular", "still")


def area(polygon) -> np.ndarray:
    """Enclosed area (shoelace formula, unsigned) of polygons (..., N, 2)."""
    return np.abs(polygon_area(polygon))


def length(polyline, closed: bool = False) -> np.ndarray:
    """Length of polylines (..., N, 2); `closed` adds the edge back to the first point."""
    points = np.asarray(polyline, dtype=np.float64)
    if closed:
        points = np.concatenate([points, points[..., :1, :]], axis=-2)
    return polyline_length(points)


def _measure(shape, closed: bool, winding: float = 1.0) -> np.ndarray:
    return winding * polygon_area(shape) if closed else polyline_length(shape)


def area_error(a, b, inbetween_shapes, t, closed: bool = True) -> np.ndarray:
    """(S_achieved - S_t) / S_t for in-betweens (S + (N, 2)) at t (shape S).

    S_t = (1 - t) S_a + t S_b with S the area (closed) or the length (open).
    ValueError if the keys wind in opposite directions (a mirrored key: vertex i of a
    cannot travel to vertex i of b without turning the shape inside out) or the ideal
    measure is zero.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    winding = _winding(a, b, closed)
    measure_a, measure_b = _measure(a, closed, winding), _measure(b, closed, winding)
    return _relative_error(_measure(inbetween_shapes, closed, winding), measure_a, measure_b, t, closed)


def _winding(a, b, closed: bool) -> float:
    """+1 or -1: the sign that makes both keys' areas positive (1 for open polylines)."""
    if not closed:
        return 1.0
    signed_a, signed_b = float(polygon_area(a)), float(polygon_area(b))
    if signed_a * signed_b < 0:
        raise ValueError("the keys wind in opposite directions (one is mirrored): "
                         "list both keys' vertices in the same turning order")
    return 1.0 if signed_a + signed_b >= 0 else -1.0


def _relative_error(achieved, measure_a: float | np.ndarray, measure_b: float | np.ndarray, t,
                    closed: bool) -> np.ndarray:
    scale = max(measure_a, measure_b)
    if scale <= 0:
        raise ValueError(f"both keys have zero {'area' if closed else 'length'}: nothing to compare with")
    ideal = measure_a + (measure_b - measure_a) * t
    with np.errstate(divide="ignore", invalid="ignore"):
        error = (achieved - ideal) / ideal
    # A key of zero measure: at that key itself the error is 0 if the shape is also flat.
    flat = np.abs(ideal) <= 1e-12 * scale
    return np.where(flat, np.where(np.abs(achieved) <= 1e-9 * scale, 0.0, np.inf), error)


def acceptable(error, tol: float = TOLERANCE) -> bool:
    """True when every |error| < tol (a NaN never passes)."""
    error = np.asarray(error, dtype=np.float64)
    return bool(np.all(np.abs(error) < tol))


def worst(error) -> float:
    """The error of largest magnitude, with its sign."""
    error = np.asarray(error, dtype=np.float64).ravel()
    return float(error[np.argmax(np.abs(error))]) if error.size else 0.0


@dataclass(frozen=True, eq=False)
class PartResult:
    """One part (or the whole figure) under one method: in-betweens and errors at t."""

    name: str
    method: str
    closed: bool
    t: np.ndarray
    error: np.ndarray
    shapes: np.ndarray      # (T, N, 2); the whole-figure row: its measured parts' vertices side by side
    tolerance: float = TOLERANCE

    @property
    def measure(self) -> str:
        return "area" if self.closed else "length"

    @property
    def worst(self) -> float:
        return worst(self.error)

    @property
    def passed(self) -> bool:
        return acceptable(self.error, self.tolerance)

    def failing(self) -> np.ndarray:
        """Boolean mask over t: where this part breaks the criterion."""
        return ~(np.abs(self.error) < self.tolerance)


@dataclass(frozen=True, eq=False)
class FigureResult:
    method: str
    parts: dict[str, PartResult]
    whole: PartResult | None

    @property
    def passed(self) -> bool:
        return all(part.passed for part in self.parts.values()) and (self.whole is None or self.whole.passed)


def _closed_flags(names: Sequence[str], closed) -> dict[str, bool]:
    if isinstance(closed, Mapping):
        return {name: bool(closed.get(name, True)) for name in names}
    return {name: bool(closed) for name in names}


def assess_figure(a: Mapping[str, np.ndarray], b: Mapping[str, np.ndarray], t, method: str = "pcli",
                  closed: bool | Mapping[str, bool] = True, tolerance: float = TOLERANCE) -> FigureResult:
    """In-between every part of a figure by `method` at t (T,) and measure each part.

    `a` and `b` map part names to corresponding (N, 2) shapes. The whole-figure row
    (only for two or more parts) sums the closed parts' areas — or, if every part is
    open, their lengths — so its verdict can be compared with the per-part ones.
    """
    if method not in METHODS:
        raise ValueError(f"unknown in-betweening method {method!r}: use one of {', '.join(METHODS)}")
    if set(a) != set(b):
        raise ValueError(f"the keys have different parts: {sorted(set(a) ^ set(b))}")
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    flags = _closed_flags(list(a), closed)
    parts = {}
    for name in a:
        shapes = inbetween(a[name], b[name], t, method, closed=flags[name])
        error = area_error(a[name], b[name], shapes, t, flags[name])
        parts[name] = PartResult(name, method, flags[name], t, error, shapes, tolerance)
    return FigureResult(method, parts, _whole(a, b, parts, flags, t, method, tolerance))


def _whole(a, b, parts, flags, t, method, tolerance) -> PartResult | None:
    if len(parts) < 2:
        return None
    use_closed = any(flags.values())
    names = [name for name in parts if flags[name] == use_closed]
    windings = {name: _winding(a[name], b[name], use_closed) for name in names}
    total_a = sum(float(_measure(a[n], use_closed, windings[n])) for n in names)
    total_b = sum(float(_measure(b[n], use_closed, windings[n])) for n in names)
    achieved = sum(_measure(parts[n].shapes, use_closed, windings[n]) for n in names)
    error = _relative_error(achieved, total_a, total_b, t, use_closed)
    shapes = np.concatenate([parts[n].shapes for n in names], axis=1)
    return PartResult("figure", method, use_closed, t, error, shapes, tolerance)


def turn_conflicts(a, b) -> np.ndarray:
    """Segments (0-based) that PCLI turns the short way round against the shape's bending.

    PCLI turns every segment by its own shorter angle. Following the shape instead —
    the first segment's shorter turn plus, vertex by vertex, the change of the bend
    between the keys — gives each segment's turn as the shape bends; where the two
    differ by a whole revolution, PCLI turns that segment the other way and the
    in-between folds (a whip curling more than half a turn). The area or length can
    still pass; the cure is an extra key, or the intrinsic method.
    """
    _, angle_a = segments(a)
    _, angle_b = segments(b)
    short = wrap_angle(angle_b - angle_a)
    bend_change = wrap_angle(np.diff(angle_b)) - wrap_angle(np.diff(angle_a))
    along_shape = short[0] + np.concatenate([[0.0], np.cumsum(bend_change)])
    return np.nonzero(np.abs(short - along_shape) > np.pi)[0]


def spacing(trajectory) -> np.ndarray:
    """Distances (T-1,) between successive positions of a trajectory (T, 2)."""
    trajectory = np.asarray(trajectory, dtype=np.float64)
    if trajectory.ndim != 2 or trajectory.shape[1] != 2 or len(trajectory) < 2:
        raise ValueError("a trajectory is an array (T, 2) of at least two positions")
    return np.linalg.norm(np.diff(trajectory, axis=0), axis=1)


def timing(trajectory, tolerance: float = 0.1) -> str:
    """Classify a trajectory's spacing: one of TIMING_KINDS (see the module notes).

    The spacings are averaged over the first, middle and last third of the motion;
    `uniform` when those three agree within `tolerance` of the mean spacing.
    """
    steps = spacing(trajectory)
    mean = float(steps.mean())
    if mean <= 1e-12:
        return "still"
    third = max(1, len(steps) // 3)
    start, end = steps[:third].mean() / mean, steps[-third:].mean() / mean
    middle = steps[third:len(steps) - third].mean() / mean if len(steps) > 2 * third else 0.5 * (start + end)
    if max(start, middle, end) - min(start, middle, end) <= tolerance:
        return "uniform"
    if middle > max(start, end) + tolerance:
        return "ease-in-out"
    if middle < min(start, end) - tolerance:
        return "slow-middle"
    if end > start + tolerance and middle >= start - tolerance:
        return "ease-out"
    if start > end + tolerance and middle >= end - tolerance:
        return "ease-in"
    return "irregular"


def angle_deviation(angles, reference) -> np.ndarray:
    """Largest |angle - reference| per joint over a motion (radians, wrapped): angles and
    reference (T, J) — joint angles over a step against a reference motion's constraints."""
    difference = np.asarray(angles, dtype=np.float64) - np.asarray(reference, dtype=np.float64)
    return np.abs(np.angle(np.exp(1j * difference))).max(axis=0)
