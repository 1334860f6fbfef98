"""Deliberate line boil, shared by every brush-based effect.

Hand-painted frames are static where nothing moves: every random draw of the brush is
keyed by the identity of its stroke, segment or polygon, never by the frame, so a still
painterly scene gives byte-identical frames (docs/models.md, "The painterly line"). Some
shots want the opposite, the lively "boil" of a drawing traced anew every few frames.

The `boil` parameter kind is a table `{on = N, amplitude = A}` (or the integer N alone,
amplitude 1 px): the drawing is redrawn every N frames ("on twos" for N = 2), and each
redraw moves the strokes' points by up to A frame pixels and re-scatters spray and
particles (a redrawn dry-brush stroke never repeats its speckle). Colours stay: it is
the same paint. Absent (the default) means no boil.

`boil_key(boil, frame)` is the redraw epoch (frame // on), or None without boil; effects
fold it into the seeds of whatever they want to boil: `boil_seeds` for re-scattered
draws, `wobble` for points. The brush functions take `boil=..., frame=...` and do both.
An effect declares the parameter as

    boil: object = table(None, BOIL_DOC, validate_boil)

and passes `params.boil, ctx.index` to the brush calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds

BOIL_DOC = ("line boil: {on = N, amplitude = A} redraws every N >= 1 frames, moving points "
            "by up to A px (1 if not given) and re-scattering particles; or just N; absent = still")
DEFAULT_AMPLITUDE = 1.0


class _WobbleStream(IntEnum):
    """Per-point draws on a redraw epoch's wobble node."""

    X = 1
    Y = 2


@dataclass(frozen=True)
class Boil:
    on: int = 2
    amplitude: float = DEFAULT_AMPLITUDE

    def __post_init__(self):
        if isinstance(self.on, bool) or not isinstance(self.on, (int, np.integer)) or self.on < 1:
            raise ValueError(f"boil.on: must be an integer >= 1, got {self.on!r}")
        if isinstance(self.amplitude, bool) or not isinstance(self.amplitude, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(self.amplitude)) or self.amplitude < 0:
            raise ValueError(f"boil.amplitude: must be a number >= 0 (px), got {self.amplitude!r}")
        object.__setattr__(self, "on", int(self.on))
        object.__setattr__(self, "amplitude", float(self.amplitude))


def validate_boil(value) -> Boil | None:
    """The `table` validator: None, a Boil, an integer N, or {on = N, amplitude = A}."""
    if value is None or isinstance(value, Boil):
        return value
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return Boil(on=int(value))
    if isinstance(value, dict):
        unknown = sorted(set(value) - {"on", "amplitude"})
        if unknown:
            raise ValueError(f"boil.{unknown[0]}: unknown key (known: amplitude, on)")
        if "on" not in value:
            raise ValueError("boil.on: missing (redraw every N frames, N >= 1)")
        return Boil(on=value["on"], amplitude=value.get("amplitude", DEFAULT_AMPLITUDE))
    raise ValueError(f"must be {{on = N, amplitude = A}} or an integer N >= 1, got {value!r}")


def boil_key(boil: Boil | None, frame: int) -> int | None:
    """The redraw epoch of `frame` (frames [k*on, (k+1)*on) share epoch k); None = no boil."""
    if boil is None:
        return None
    return int(frame) // boil.on


def boil_seeds(seeds: Seeds, boil: Boil | None, frame: int) -> Seeds:
    """`seeds` itself without boil, else a child per redraw epoch (for re-scattered draws)."""
    epoch = boil_key(boil, frame)
    return seeds if epoch is None else seeds.child("boil", epoch)


def wobble(points, seeds: Seeds, ids, boil: Boil | None, frame: int) -> np.ndarray:
    """Points (..., 2) moved by up to boil.amplitude px per redraw epoch; unchanged without boil.

    `ids` (shape of points[..., 0]) name each point, so every point of every stroke
    wanders independently and returns to the same place only by chance.
    """
    points = np.asarray(points, dtype=np.float64)
    if boil is None or boil.amplitude == 0.0:
        return points
    epoch = boil_key(boil, frame)
    wobble_seeds = seeds.child("boil-wobble", epoch)
    ids = np.asarray(ids, dtype=np.int64)
    offset = np.stack([wobble_seeds.rnd(ids, _WobbleStream.X), wobble_seeds.rnd(ids, _WobbleStream.Y)], axis=-1)
    return points + boil.amplitude * offset


def still_until_boil(params, ctx) -> int | None:
    """Frame key for effects whose drawing changes only with the boil epoch (Effect.frame_key)."""
    return boil_key(params.boil, ctx.index)


def boil_table(value, reach):
    """The `boil` parameter's validator: `validate_boil`, its amplitude within the reach's pixels."""
    boil = validate_boil(value)
    bound, words = reach.bound("px")
    if boil is not None and boil.amplitude > bound:
        raise ValueError(f"boil.amplitude: must be {words}, got {boil.amplitude!r}")
    return boil
