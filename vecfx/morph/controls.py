"""Non-linear controls for skeleton chains (docs/models.md, "In-betweening").

A skeleton chain is a root point and K bones, each a length and an angle. Linear
in-betweening (PCLI) moves every angle and length at constant speed; these controls
make the progress non-linear instead:

- `keyed(keys)` — a value driven by an interpolating spline through (t, value) keys
  (scipy's not-a-knot cubic, or PCHIP with `monotone=True` so it never overshoots the
  keys — a swing that must not wobble past its extreme);
- `eased(name)` — one of vecfx.control's easings (`smooth` = slow in and out);
- `spring(amplitude, decay, bounces)` — the length factor of a weight on a spring,
  `l(t) / l0 = 1 + a(t) |sin(t n π)|` with `a(t) = amplitude · exp(-decay · t)`: n
  bounces over t in [0, 1], each smaller than the last, the length never below l0.

Each control is a plain function of t (vectorised), so it can drive anything: pass it
as `rotation=` or `scaling=` to `pcli` (composition with PCLI), or evaluate it for the
angles and lengths of `chain`. `overlap(control, delays)` gives each bone its own,
delayed copy of a control — the tip of a chain following through after its root.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from ..control import ease

Control = Callable[[np.ndarray], np.ndarray]


def keyed(keys: Sequence[tuple[float, float]], monotone: bool = False) -> Control:
    """An interpolating spline through (t, value) keys; the end values hold outside them."""
    keys = np.asarray(keys, dtype=np.float64)
    if keys.ndim != 2 or keys.shape[1] != 2 or len(keys) < 2:
        raise ValueError("keys must be at least two (t, value) pairs")
    if np.any(np.diff(keys[:, 0]) <= 0):
        raise ValueError("key times must increase strictly")
    spline = (PchipInterpolator if monotone else CubicSpline)(keys[:, 0], keys[:, 1])
    low, high = keys[0, 0], keys[-1, 0]

    def value(t):
        return spline(np.clip(np.asarray(t, dtype=np.float64), low, high))

    return value


def eased(name: str = "smooth") -> Control:
    """Progress through an easing of vecfx.control (linear, smooth, step)."""
    ease(name, 0.0)     # unknown names fail here, not at the first frame

    def value(t):
        return ease(name, t)

    return value


def spring(amplitude: float = 0.3, decay: float = 3.0, bounces: float = 4.0) -> Control:
    """Length factor 1 + a(t) |sin(t n π)|, a(t) = amplitude exp(-decay t) (n = bounces)."""
    if amplitude < 0 or decay < 0 or bounces <= 0:
        raise ValueError("spring needs amplitude >= 0, decay >= 0 and bounces > 0")

    def value(t):
        t = np.asarray(t, dtype=np.float64)
        return 1.0 + amplitude * np.exp(-decay * t) * np.abs(np.sin(t * bounces * np.pi))

    return value


def overlap(control: Control, delays: Sequence[float]) -> Control:
    """Per-bone copies of `control`, bone k delayed by delays[k] and stretched to still
    reach its end at t = 1: value shape S + (K,), as `pcli(rotation=...)` accepts."""
    delays = np.asarray(delays, dtype=np.float64)
    if np.any(delays < 0) or np.any(delays >= 1):
        raise ValueError("delays must lie in [0, 1)")

    def value(t):
        local = (np.asarray(t, dtype=np.float64)[..., None] - delays) / (1.0 - delays)
        return control(np.clip(local, 0.0, 1.0))

    return value


def chain(root, lengths, angles, relative: bool = True) -> np.ndarray:
    """Joint positions (..., K + 1, 2) of a skeleton chain.

    `lengths` and `angles` are (..., K); angles in radians, screen coordinates (0 = +x,
    + = clockwise on screen). `relative`: each angle is measured from the previous
    bone's direction (joint angles), else from +x. `root` is (2,) or (..., 2).
    """
    lengths = np.asarray(lengths, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64)
    lengths, angles = np.broadcast_arrays(lengths, angles)
    directions = np.cumsum(angles, axis=-1) if relative else angles
    steps = np.stack([lengths * np.cos(directions), lengths * np.sin(directions)], axis=-1)
    root = np.asarray(root, dtype=np.float64)
    start = np.broadcast_to(root, steps.shape[:-2] + (2,))[..., None, :]
    return np.concatenate([start, start + np.cumsum(steps, axis=-2)], axis=-2)
