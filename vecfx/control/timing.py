"""Easing and keyframe tracks: any numeric parameter (or colour, or point array) over time."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

EASINGS = ("linear", "smooth", "step")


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
        (f0, v0), (f1, v1) = self.keys[index - 1], self.keys[index]
        weight = float(ease(self.easing, (frame - f0) / (f1 - f0)))
        if isinstance(v0, (int, float)) and isinstance(v1, (int, float)):
            return v0 + (v1 - v0) * weight
        a, b = np.asarray(v0, dtype=np.float64), np.asarray(v1, dtype=np.float64)
        return a + (b - a) * weight
