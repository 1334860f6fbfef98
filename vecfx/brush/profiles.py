"""Attributes along a stroke's driving parameter s in [0, 1] (docs/models.md, "The skeletal
spray brush").

A profile is a name (`constant`, `leaf`, `bamboo`), any callable f(s) -> values, or a
sampled curve (values at evenly spaced s, linearly interpolated). Profiles are shapes
in [0, 1]; the stroke's width or density scales them.

- constant: 1 everywhere (a flat brush pulled at even pressure).
- leaf: sin(pi s), rising from 0 to its maximum at the middle and back to 0.
- bamboo: the source gives no formula for "quick rise, long taper"; we use a quarter
  sine rising to the maximum by s = 0.15, then 1 - x^1.5 over the remaining length
  (x the fraction of the taper done): a rounded shoulder, nearly straight flanks and a
  pointed tip, with a continuous slope at the shoulder.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..params import MAX_ITEMS

PROFILES = ("constant", "leaf", "bamboo")
BAMBOO_PEAK = 0.15

Profile = str | Callable | tuple | list | np.ndarray


def constant(s):
    return np.ones_like(np.asarray(s, dtype=np.float64))


def leaf(s):
    return np.sin(np.pi * np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0))


def bamboo(s):
    s = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    rise = np.sin(0.5 * np.pi * np.minimum(s / BAMBOO_PEAK, 1.0))
    taper = np.maximum(s - BAMBOO_PEAK, 0.0) / (1.0 - BAMBOO_PEAK)
    return rise * (1.0 - taper ** 1.5)


_NAMED = {"constant": constant, "leaf": leaf, "bamboo": bamboo}


def check_profile(spec: Profile) -> Profile:
    """`spec` normalised (samples become a tuple), or ValueError saying what is allowed."""
    if isinstance(spec, str):
        if spec not in _NAMED:
            raise ValueError(f"must be one of {', '.join(PROFILES)} or a list of samples, got {spec!r}")
        return spec
    if callable(spec):
        return spec
    if isinstance(spec, (list, tuple, np.ndarray)):
        values = list(spec)
        if len(values) < 2:
            raise ValueError(f"a sampled profile needs at least 2 values, got {len(values)}")
        for index, value in enumerate(values):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                    or not math.isfinite(float(value)) or float(value) < 0:
                raise ValueError(f"[{index}] must be a finite number >= 0, got {value!r}")
        return tuple(float(v) for v in values)
    raise ValueError(f"must be one of {', '.join(PROFILES)}, a callable or a list of samples, got {spec!r}")


def sample_profile(spec: Profile, s) -> np.ndarray:
    """The profile's values at `s` (any shape), as floats >= 0."""
    s = np.asarray(s, dtype=np.float64)
    if isinstance(spec, str):
        check_profile(spec)
        return _NAMED[spec](s)
    if callable(spec):
        values = np.broadcast_to(np.asarray(spec(s), dtype=np.float64), s.shape)
        if not np.all(np.isfinite(values)) or np.any(values < 0):
            raise ValueError("a profile callable must return finite values >= 0")
        return np.array(values)
    samples = np.asarray(check_profile(spec), dtype=np.float64)
    return np.interp(s, np.linspace(0.0, 1.0, len(samples)), samples)



def checked_profile(value, reach=None) -> Profile:
    """A record key's profile validator: a name, or samples in [0, 1] (the stroke's width
    or density scales the shape). Errors inside the samples start with their index."""
    if isinstance(value, (list, tuple, np.ndarray)):
        if not 2 <= len(value) <= MAX_ITEMS:
            raise ValueError(f"must be a list of 2 to {MAX_ITEMS} profile samples, got {len(value)}")
        for index, sample in enumerate(value):
            if isinstance(sample, (int, float)) and not isinstance(sample, bool) and sample > 1:
                raise ValueError(f"[{index}]: a profile sample must lie in [0, 1], got {sample!r}")
    return check_profile(value)
