"""Tracks and positional controllers shared by heavy rain and snow.

A track is a skeleton path (a straight line for rain, a wavy spline for snow); a
positional controller slides a lattice of slots down it, slot k of track i holding its
head at k * period_i + phase_i + travel + jitter_ik * period_i, filled when a draw keyed
by (track, slot) falls below the presence; here too the aliasing measures the tests use
and the world-space cells tracks start from. The model, its rules and the source's
names: docs/models.md, section "Rain and snow".
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..params import derived

LEVELS = ("back", "middle", "front")

# Slot k of a track holds identity track_id * 2**32 + k; |k| stays far below 2**31. World
# track ids (cell identities, about 2**44) overflow that, and the packing wraps as it always
# has: world tracks 256 cells apart along x share their slots' draws.
_SLOT_RADIX = 1 << 32


class LatticeStream(IntEnum):
    """`lattice`'s draw, on the caller's node: the caller's own streams there keep clear."""

    OFFSET = 0       # a track's jitter about its lattice place


class CellStream(IntEnum):
    """`world_cells`' draws, on the caller's node: the caller's own streams there keep clear."""

    X = 10           # where in its cell a place lies, along x
    Z = 11           # and along z


class _SlotStream(IntEnum):
    """Per-slot draws of `slide`, on the slots node."""

    PRESENCE = 1
    JITTER = 2


def lattice(low: float, high: float, spacing: float, seeds: Seeds, jitter: float = 0.4):
    """Track identities and offsets covering [low, high] with mean `spacing`.

    Offsets are `(id + jitter * rnd(id)) * spacing`: keyed by the integer id, so a track
    keeps its place when the covered range changes (an animated angle, a resize).
    """
    first = int(np.floor(low / spacing)) - 1
    last = int(np.ceil(high / spacing)) + 1
    ids = np.arange(first, last + 1, dtype=np.int64)
    return ids, (ids + jitter * seeds.rnd(ids, LatticeStream.OFFSET)) * spacing


@dataclass(frozen=True)
class Slots:
    """Occupied slots of a level's tracks at one frame."""

    track: np.ndarray    # (N,) index into the level's track arrays
    ids: np.ndarray      # (N,) element identity: track id * 2**32 + slot index
    along: np.ndarray    # (N,) controller position (element head) along the track


def slide(track_ids: np.ndarray, period: np.ndarray, phase: np.ndarray, travel: float,
          low: np.ndarray, high: np.ndarray, presence, jitter: float, seeds: Seeds) -> Slots:
    """The present slots whose head lies in [low_i, high_i] on track i, after `travel`.

    `jitter` (share of the period, < 0.5) moves each slot's head; consecutive heads on a
    track stay at least (1 - 2 * jitter) * period apart.
    """
    offset = phase + travel
    first = np.floor((low - offset) / period - jitter).astype(np.int64)
    count = np.ceil((high - low) / period + 2 * jitter).astype(np.int64) + 1
    width = int(count.max()) if len(count) else 0
    k = first[:, None] + np.arange(width)[None, :]
    ids = combine_ids(track_ids[:, None], k, _SLOT_RADIX, signed=True, wrap=True)
    along = (k + jitter * seeds.rnd(ids, _SlotStream.JITTER)) * period[:, None] + offset[:, None]
    presence = np.broadcast_to(np.asarray(presence, dtype=np.float64), track_ids.shape)[:, None]
    keep = (along >= low[:, None]) & (along <= high[:, None]) & (seeds.uniform(ids, _SlotStream.PRESENCE) < presence)
    rows = np.broadcast_to(np.arange(len(track_ids))[:, None], k.shape)
    return Slots(rows[keep], ids[keep], along[keep])


# --- the aliasing measures (the tests measure the guard on the geometry) ---------------------

def pattern_score(point_sets, width: float, height: float, cells: int = 32) -> float:
    """Regular spatial patterns (rows, diagonal bands, moiré) in a level's elements.

    `point_sets`: element positions (N_f, 2) of several *independent* frames (frames far
    apart: random access makes them cheap). Each frame's density on a cells x cells grid,
    minus the mean over frames (which removes intended gradients such as fizzling), goes
    through a 2D FFT; the score is the peak of the frame-averaged power spectrum over its
    mean. Only patterns of two or more cycles across the frame count: whole-frame
    gradients (a gust compressing the snowfall) are not moiré. Random placement scores
    about 1.5 for 40 frames; all tracks sharing one slot lattice score 40 to 100.
    """
    grids = np.array([np.histogram2d(points[:, 1], points[:, 0], bins=cells, range=((0, height), (0, width)))[0]
                      for points in point_sets])
    power = (np.abs(np.fft.rfft2(grids - grids.mean(axis=0))) ** 2).mean(axis=0)
    rows = np.minimum(np.arange(cells), cells - np.arange(cells))[:, None]
    columns = np.arange(power.shape[1])[None, :]
    patterns = power[np.maximum(rows, columns) >= 2]
    return float(patterns.max() / patterns.mean())


def repeat_score(point_sets, width: float, height: float, speed: float, cell: float = 4.0,
                 longest_lag: int = 64) -> float:
    """Repetition in time: does the picture come back after some lag?

    `point_sets`: element heads (N_f, 2) of consecutive frames; `speed`: the level's
    slowest on-screen travel, px per frame. Heads are binned to `cell` px; the score is
    the largest mean correlation between the occupancy of frame t and frame t + lag, over
    lags from the first at which every element has moved two cells (so an element never
    matches itself) up to `longest_lag`. Random tracks score about 0; tracks sharing one
    slot period come back whenever the lag times the speed is a multiple of it and score
    the share of filled slots (0.3 in the tests' control).
    """
    columns, rows = int(np.ceil(width / cell)), int(np.ceil(height / cell))
    grids = np.zeros((len(point_sets), rows * columns))
    for index, points in enumerate(point_sets):
        inside = (points[:, 0] >= 0) & (points[:, 0] < width) & (points[:, 1] >= 0) & (points[:, 1] < height)
        cells = (points[inside] // cell).astype(np.int64)
        np.add.at(grids[index], cells[:, 1] * columns + cells[:, 0], 1.0)
    grids -= grids.mean(axis=1, keepdims=True)
    grids /= np.maximum(np.linalg.norm(grids, axis=1, keepdims=True), 1e-12)
    first = max(1, int(np.ceil(2.0 * cell / speed)))
    lags = range(first, min(longest_lag, len(point_sets) - 8) + 1)
    return float(max(np.mean(np.sum(grids[:-lag] * grids[lag:], axis=1)) for lag in lags))


# --- world space -------------------------------------------------------------------------
#
# In world space the tracks start on a plane above the ground inside a world rectangle
# `area` = [x_min, z_min, x_max, z_max]. Track starts are keyed by 1 x 1 unit ground cells
# (cell (i, k) holds a few tracks at random places inside it), so tracks keep their places
# when the area changes (an animated area, the default area following the camera): the
# area only decides which cells exist. The projected skeleton is skinned in 2D and the
# elements are sorted into the three levels by depth bands.

WORLD_CELL = 1.0                 # world units per cell side
WORLD_TRACKS = 2                 # tracks per cell
_CELL_OFFSET = 1 << 20           # cell (i, k) is numbered by i and k shifted by this
# Place p of a cell has identity cell * 8 + p. Denser places (world splashes above about
# 107 per 40 square units) widen the radix to their count instead of colliding with the
# next cell's, which re-deals the places of those densities only.
_PLACE_RADIX = 8
_BAND_SHARES = (0.6, 1.5)        # front / middle / back borders, shares of the camera's look distance


def area_around(camera) -> tuple[float, float, float, float]:
    """The default world rectangle [x_min, z_min, x_max, z_max]: centred on the camera's
    look_at, reaching well past the camera on every side (so rain falls around and behind it)."""
    look = np.asarray(camera.look_at, dtype=np.float64)
    reach = 1.3 * float(np.hypot(*(np.subtract(camera.position, camera.look_at)[::2]))) + 8.0
    return (look[0] - reach, look[2] - reach, look[0] + reach, look[2] + reach)


# The world layers' default `area`, for the frame's camera.
AREA_AROUND_CAMERA = derived(lambda params, ctx: area_around(ctx.camera),
                             "centred on the camera's look_at, reaching 1.3 x the camera's horizontal distance "
                             "to it + 8 units on every side")


def world_cells(area, per_cell: int, seeds: Seeds):
    """(ids (T,), xz (T, 2)): `per_cell` places in each cell of `area`, keyed by the cell
    (read-only: the same places serve every frame whose area is the same)."""
    return _world_cells(tuple(float(value) for value in area), per_cell, seeds.entropy, seeds.path)


# A layer's ground cells are the same in every frame its area is (a set area, a still
# camera's default one): built once per (area, places per cell, seed node). Bounded.
@functools.lru_cache(maxsize=64)
def _world_cells(area: tuple[float, ...], per_cell: int, entropy: int, path: tuple[int, ...]):
    seeds = Seeds(entropy, path)
    x_min, z_min, x_max, z_max = area
    columns = np.arange(int(np.floor(x_min / WORLD_CELL)), int(np.ceil(x_max / WORLD_CELL)), dtype=np.int64)
    rows = np.arange(int(np.floor(z_min / WORLD_CELL)), int(np.ceil(z_max / WORLD_CELL)), dtype=np.int64)
    i, k = (a.ravel() for a in np.meshgrid(columns, rows, indexing="ij"))
    # Cell (i, k) → a non-negative identity (|i|, |k| < 2**20), then one id per place.
    cells = combine_ids(i + _CELL_OFFSET, k + _CELL_OFFSET, 2 * _CELL_OFFSET)
    ids = combine_ids(cells[:, None], np.arange(per_cell), max(_PLACE_RADIX, per_cell)).ravel()
    corner = np.repeat(np.stack([i, k], axis=-1) * WORLD_CELL, per_cell, axis=0).astype(np.float64)
    xz = corner + np.stack([seeds.uniform(ids, CellStream.X), seeds.uniform(ids, CellStream.Z)], axis=-1) * WORLD_CELL
    inside = (xz[:, 0] >= x_min) & (xz[:, 0] <= x_max) & (xz[:, 1] >= z_min) & (xz[:, 1] <= z_max)
    ids, xz = ids[inside], xz[inside]
    ids.setflags(write=False)
    xz.setflags(write=False)
    return ids, xz


def world_presence(per_square_unit: float, effective_period, track_length: float) -> float:
    """Share of slots holding an element so that `per_square_unit` elements are in the air
    over each square unit: tracks per square unit * (track length / period) * presence."""
    presence = per_square_unit / (WORLD_TRACKS / WORLD_CELL ** 2) * effective_period / track_length
    return float(min(presence, 1.0))


def depth_levels(seen: np.ndarray, depth: np.ndarray, camera) -> dict[str, np.ndarray]:
    """Level → indices of the `seen` elements at camera `depth` in it, farthest first (the
    depth bands: front nearer than 0.6, back beyond 1.5 times the camera's look distance)."""
    pick = np.flatnonzero(seen)[np.argsort(-depth[seen], kind="stable")]
    distance = float(np.linalg.norm(np.subtract(camera.look_at, camera.position)))
    front, middle = (share * distance for share in _BAND_SHARES)
    levels = np.where(depth[pick] < front, 2, np.where(depth[pick] < middle, 1, 0))
    return {level: pick[levels == index] for index, level in enumerate(LEVELS)}


def on_screen(points: np.ndarray, width: float, height: float, margin) -> np.ndarray:
    """Which screen points (..., 2) lie inside the frame grown by `margin`."""
    margin = np.asarray(margin, dtype=np.float64)
    return ((points[..., 0] > -margin) & (points[..., 0] < width + margin)
            & (points[..., 1] > -margin) & (points[..., 1] < height + margin))


def world_box(params) -> tuple[tuple[float, ...], float]:
    """A world layer's (area [x_min, z_min, x_max, z_max], top): both declare world
    defaults, which the registry resolves before a world layer draws (screen layers,
    where they mean nothing, leave them None)."""
    assert params.area is not None and params.top is not None, "area and top resolve on world layers"
    return params.area, params.top


def world_ground(ctx) -> float:
    """The ground plane's world height: the scene environment's (0 without one)."""
    return float(ctx.environment.ground)


def mean_period(low, high):
    """Mean of periods drawn log-uniformly in [low, high]: (high - low) / ln(high / low)."""
    return (high - low) / np.log(high / low)
