"""Easing and keyframe tracks: any numeric parameter (or colour, or point array) over time."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

EASINGS = ("linear", "smooth", "step")
# A track may also run one cubic through all of its keys: "spline" has no single-segment
# form, so morph controls (one segment) do not offer it.
TRACK_EASINGS = (*EASINGS, "spline")


def ease(name: str, u):
    """Map u in [0, 1] through an easing: linear, smooth (ease in and out), step (hold)."""
    u = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
    if name == "linear":
        return u
    if name == "smooth":
        return u * u * (3.0 - 2.0 * u)
    if name == "step":
        return np.where(u >= 1.0, 1.0, 0.0)
    raise ValueError(f"unknown easing {name!r}: use one of {', '.join(EASINGS)}")


@dataclass(frozen=True)
class Track:
    """Keys (frame, value) sorted by frame; values are numbers or equal-shape arrays.

    Before the first key the first value holds; after the last, the last holds.

    Easings: linear, smooth and step shape each segment on its own ("smooth" eases in
    and out of every key, so a path of many keys stops at each). "spline" runs one
    cubic through every key with continuous speed: it eases in at the first key and out
    at the last, stands still where two neighbouring keys are equal (a hold), and never
    overshoots between numeric keys (monotone cubic, Fritsch–Carlson), so keyed ranges
    hold. Points and colours take the parabola through each key and its neighbours
    (Catmull-Rom on uneven spacing), each coordinate's slope bounded as Fritsch–Carlson
    bounds it, so a path stays near its keys — a camera path keyed every few frames
    moves without a hitch at the keys.
    """

    keys: tuple[tuple[float, Any], ...]     # a number, a point or a Color: what the parameter holds
    easing: str = "linear"

    def value_at(self, frame: float):
        frames = [k[0] for k in self.keys]
        if frame <= frames[0]:
            return self.keys[0][1]
        if frame >= frames[-1]:
            return self.keys[-1][1]
        index = int(np.searchsorted(frames, frame, side="right"))
        if self.easing == "spline":
            return self._spline(index, frame)
        (f0, v0), (f1, v1) = self.keys[index - 1], self.keys[index]
        weight = float(ease(self.easing, (frame - f0) / (f1 - f0)))
        if isinstance(v0, (int, float)) and isinstance(v1, (int, float)):
            return v0 + (v1 - v0) * weight
        a, b = np.asarray(v0, dtype=np.float64), np.asarray(v1, dtype=np.float64)
        return a + (b - a) * weight

    def values_at(self, frames) -> np.ndarray:
        """`value_at` of a number track at many frames at once: (N,) floats. Models that
        integrate a keyed speed over every frame so far call this rather than a loop."""
        frames = np.asarray(frames, dtype=np.float64)
        times = np.array([key[0] for key in self.keys], dtype=np.float64)
        values = np.array([key[1] for key in self.keys], dtype=np.float64)
        if len(times) == 1:
            return np.full(frames.shape, values[0])
        upper = np.clip(np.searchsorted(times, frames, side="right"), 1, len(times) - 1)
        start, span = times[upper - 1], times[upper] - times[upper - 1]
        u = np.clip((frames - start) / span, 0.0, 1.0)
        low, high = values[upper - 1], values[upper]
        if self.easing != "spline":
            return low + (high - low) * ease(self.easing, u)
        slopes = np.array([self._tangent(index) for index in range(len(times))], dtype=np.float64)
        return (low + (3 * u ** 2 - 2 * u ** 3) * (high - low)
                + span * ((u ** 3 - 2 * u ** 2 + u) * slopes[upper - 1] + (u ** 3 - u ** 2) * slopes[upper]))

    def _spline(self, index: int, frame: float):
        """Cubic Hermite between keys index-1 and index with `_tangent` slopes."""
        (f0, v0), (f1, v1) = self.keys[index - 1], self.keys[index]
        span = f1 - f0
        u = (frame - f0) / span
        start_slope, end_slope = self._tangent(index - 1), self._tangent(index)
        start = np.asarray(v0, dtype=np.float64)
        # Written from the start value so a hold (equal keys, zero slopes) is exact.
        value = (start + (3 * u ** 2 - 2 * u ** 3) * (np.asarray(v1, dtype=np.float64) - start)
                 + span * ((u ** 3 - 2 * u ** 2 + u) * start_slope + (u ** 3 - u ** 2) * end_slope))
        return float(value) if np.ndim(value) == 0 else value

    def _tangent(self, index: int):
        """Slope (per frame) of the spline at key `index`: zero at the ends and at holds."""
        if index == 0 or index == len(self.keys) - 1:
            return 0.0
        (f0, v0), (f1, v1), (f2, v2) = self.keys[index - 1:index + 2]
        before, after = f1 - f0, f2 - f1
        slope_in = (np.asarray(v1, dtype=np.float64) - np.asarray(v0, dtype=np.float64)) / before
        slope_out = (np.asarray(v2, dtype=np.float64) - np.asarray(v1, dtype=np.float64)) / after
        if not np.any(slope_in) or not np.any(slope_out):
            return 0.0
        if np.ndim(slope_in) == 0:
            if slope_in * slope_out <= 0:      # a peak or a trough: no overshoot past it
                return 0.0
            # The weighted harmonic mean of the two secants (Fritsch–Carlson, as scipy's
            # PchipInterpolator): the cubic stays between its keys.
            return 3 * (before + after) / ((2 * after + before) / slope_in + (after + 2 * before) / slope_out)
        # The parabola through the key and its neighbours, each coordinate's slope held
        # within three times the smaller of its two secants (the Fritsch–Carlson bound): on
        # unevenly spaced keys the parabola alone carries far past them (keys 1 and 9 frames
        # apart swung a path 120% past its next key).
        bound = 3.0 * np.minimum(np.abs(slope_in), np.abs(slope_out))
        return np.clip((after * slope_in + before * slope_out) / (before + after), -bound, bound)
