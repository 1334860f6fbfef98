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

Keyframes along s (the source's BC(s): colours and their weights varying along the
stroke) are lists [[s, value, ...], ...] with s rising in [0, 1] and the same number of
values in every key; between keys the values are interpolated linearly, before the first
and after the last they hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..display import Color, ColorError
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


def _keyframes(value, parse, what: str) -> tuple:
    """((s, (parsed value, ...)), ...) from [[s, value, ...], ...]; errors start with the
    index of the key at fault."""
    if not isinstance(value, (list, tuple)) or not 2 <= len(value) <= MAX_ITEMS:
        raise ValueError(f"must be a list of 2 to {MAX_ITEMS} keys [s, {what}, ...], got {value!r}")
    keys: list[tuple] = []
    width = None
    for index, key in enumerate(value):
        if not isinstance(key, (list, tuple)) or len(key) < 2:
            raise ValueError(f"[{index}]: a key is [s, {what}, ...], got {key!r}")
        s = key[0]
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not 0.0 <= float(s) <= 1.0:
            raise ValueError(f"[{index}]: s (first entry) must be a number in [0, 1], got {s!r}")
        if keys and float(s) <= keys[-1][0]:
            raise ValueError(f"[{index}]: s (first entry) must rise from key to key, got {s!r} after {keys[-1][0]!r}")
        if width is not None and len(key) - 1 != width:
            raise ValueError(f"[{index}]: every key gives the same number of values ({width}), got {len(key) - 1}")
        width = len(key) - 1
        values = []
        for place, entry in enumerate(key[1:], start=1):
            try:
                values.append(parse(entry))
            except ValueError as error:
                raise ValueError(f"[{index}]: entry {place}: {error}") from None
        keys.append((float(s), tuple(values)))
    return tuple(keys)


def _color(value) -> Color:
    try:
        return Color.parse(value)
    except ColorError as error:
        raise ValueError(str(error)) from None


def _weight(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise ValueError(f"a weight must be a finite number >= 0, got {value!r}")
    return float(value)


def checked_color_keys(value, reach=None) -> tuple:
    """A record key's validator for colours along s: [[s, colour, ...], ...]."""
    return _keyframes(value, _color, "colour")


def checked_weight_keys(value, reach=None) -> tuple:
    """A record key's validator for colour weights along s: [[s, weight, ...], ...], each
    key's weights with a positive sum."""
    keys = _keyframes(value, _weight, "weight")
    for index, (_, weights) in enumerate(keys):
        if sum(weights) <= 0:
            raise ValueError(f"[{index}]: the weights must have a positive sum, got {list(weights)}")
    return keys


def sample_keys(keys, s) -> np.ndarray:
    """Keyframed values at `s` (any shape): (s.shape + value shape), linear between keys.
    `keys` is ((s, values), ...) with values numbers or arrays of one shape."""
    s = np.asarray(s, dtype=np.float64)
    at = np.array([key for key, _ in keys])
    values = np.array([np.asarray(value, dtype=np.float64) for _, value in keys])
    flat = values.reshape(len(keys), -1)
    sampled = np.stack([np.interp(s.ravel(), at, column) for column in flat.T], axis=-1)
    return sampled.reshape(s.shape + values.shape[1:])
