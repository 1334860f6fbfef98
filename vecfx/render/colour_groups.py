"""Per-dot colours grouped into one batch per colour, shared by every backend."""

from __future__ import annotations

import numpy as np

from ..display import Color, Dots, colour_keys


def dot_colour_groups(dots: Dots):
    """(paint, members) pairs: one per distinct colour (8-bit quantised), in order of first
    appearance; `members` indexes the dots (a slice, or an index array in dot order).
    No dots, no pairs (so no backend writes an empty element).

    One np.unique with return_inverse and one stable argsort, then a split: O(N log N)
    whatever the number of colours (comparing every dot against every colour was O(N·K)).
    """
    if len(dots.centers) == 0:
        return
    if not isinstance(dots.fill, np.ndarray):
        yield dots.fill, slice(None)
        return
    keys = colour_keys(dots.fill)
    quantised = np.round(np.clip(dots.fill, 0.0, 1.0) * 255).astype(np.int64)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    if len(first) == 1:
        yield Color(*(quantised[0] / 255.0)), slice(None)
        return
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    group = rank[inverse.ravel()]
    order = np.argsort(group, kind="stable")
    bounds = np.flatnonzero(np.diff(group[order])) + 1
    for members in np.split(order, bounds):
        yield Color(*(quantised[members[0]] / 255.0)), members
