"""In-betweening through a cycle of key shapes with slow in and out (the candle).

A candle flame is three key shapes with slow in-betweens between them. `keyshape_cycle`
gives the shape at any time `t` measured in keys: t = k is key order[k], t = k + u is
the in-between from key order[k] to key order[k + 1] at eased progress u, and t wraps
modulo len(order), so any frame is computed alone. The easing (default `smooth`,
u² (3 - 2u)) puts the drawings close together at every key: the flame lingers on each
key shape and moves fastest between them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..control import ease
from .interpolate import METHODS, inbetween


def keyshape_cycle(keys: Sequence, t, *, method: str = "intrinsic", easing: str = "smooth",
                   closed: bool = True, order: Sequence[int] | None = None, anchor=0) -> np.ndarray:
    """The in-between shape(s) at key time t (number or array S): S + (N, 2).

    `keys`: K >= 2 corresponding shapes (N, 2). `order`: the key indices visited in one
    cycle (default 0, 1, ..., K-1; e.g. (0, 1, 2, 1) to swing back, or a longer seeded
    sequence so the cycle never visibly repeats). `method`: 'ccli', 'pcli' or
    'intrinsic'; `anchor`: the vertex that travels in a straight line (put the flame's
    base vertex first and it stays planted when the keys share it).
    """
    keys = np.asarray(keys, dtype=np.float64)
    if keys.ndim != 3 or keys.shape[0] < 2 or keys.shape[2] != 2:
        raise ValueError(f"keys must be K >= 2 shapes of N corresponding (x, y) vertices, got shape {keys.shape}")
    if method not in METHODS:
        raise ValueError(f"unknown in-betweening method {method!r}: use one of {', '.join(METHODS)}")
    order = np.arange(len(keys)) if order is None else np.asarray(order, dtype=np.int64)
    if order.ndim != 1 or len(order) < 2 or order.min() < 0 or order.max() >= len(keys):
        raise ValueError(f"order must list at least two key indices in [0, {len(keys) - 1}]")
    t = np.asarray(t, dtype=np.float64)
    position = np.mod(t, len(order))
    segment = np.minimum(np.floor(position).astype(np.int64), len(order) - 1)
    progress = ease(easing, position - segment)
    result = np.empty(t.shape + keys.shape[1:])
    for index in np.unique(segment):     # a handful of key pairs, each one batched call
        mask = segment == index
        start, end = keys[order[index]], keys[order[(index + 1) % len(order)]]
        result[mask] = inbetween(start, end, progress[mask], method, closed=closed, anchor=anchor)
    return result
