"""Tracks and positional controllers shared by heavy rain and snow (EFFECTS.md §4.2, §4.3).

A *track* is a skeleton path (a straight line for rain, a wavy spline for snow); a
*positional controller* is a boolean function of time sliding down it: an element
(drop, flake) exists where the controller is 1. Here the controller is a lattice of
*slots* moving along the track with the level's speed:

    slot k of track i has its head at  k * period_i + phase_i + travel + jitter_ik * period_i

and holds an element when a draw keyed by the slot's identity (track i, slot k) falls
below the presence probability. This keeps every frame computable alone (slot k is
found by arithmetic, never by summing the gaps before it) and lets density be animated
without moving anything: raising the presence only adds elements.

The aliasing guard (EFFECTS.md §0): regular spacing bunches up into moiré bands and
beats in time. So no two tracks share a lattice: track offsets across the level are a
jittered lattice, each track has its own random period and phase, and each slot is
jittered and randomly filled. The tests measure the result (row-band spectrum and
frame-to-frame autocorrelation).

Skeleton construction (this module and the effects' `*_tracks` functions) is kept apart
from skinning (the effects' `_*_group` functions), so that a later 3D version can build
tracks in world space, project them and skin the projection unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control import Seeds

LEVELS = ("back", "middle", "front")

# Slot k of a track holds identity track_id * _SLOT_BASE + k; |k| stays far below 2**31.
_SLOT_BASE = 1 << 32
# Stream numbers of the per-slot draws.
_PRESENCE, _JITTER = 1, 2


def lattice(low: float, high: float, spacing: float, seeds: Seeds, jitter: float = 0.4):
    """Track identities and offsets covering [low, high] with mean `spacing`.

    Offsets are `(id + jitter * rnd(id)) * spacing`: keyed by the integer id, so a track
    keeps its place when the covered range changes (an animated angle, a resize).
    """
    first = int(np.floor(low / spacing)) - 1
    last = int(np.ceil(high / spacing)) + 1
    ids = np.arange(first, last + 1, dtype=np.int64)
    return ids, (ids + jitter * seeds.rnd(ids, 0)) * spacing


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
    ids = track_ids[:, None] * _SLOT_BASE + k
    along = (k + jitter * seeds.rnd(ids, _JITTER)) * period[:, None] + offset[:, None]
    presence = np.broadcast_to(np.asarray(presence, dtype=np.float64), track_ids.shape)[:, None]
    keep = (along >= low[:, None]) & (along <= high[:, None]) & (seeds.uniform(ids, _PRESENCE) < presence)
    rows = np.broadcast_to(np.arange(len(track_ids))[:, None], k.shape)
    return Slots(rows[keep], ids[keep], along[keep])
