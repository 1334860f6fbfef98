"""Per-dot colours grouped into one batch per colour, shared by every backend."""

from __future__ import annotations

import numpy as np

from ..display import Color, Dots


def dot_colour_groups(dots: Dots):
    """(paint, mask) pairs: one per distinct colour, in order of first appearance."""
    if not isinstance(dots.fill, np.ndarray):
        yield dots.fill, slice(None)
        return
    quantised = np.round(dots.fill * 255).astype(np.int64)
    keys = ((quantised[:, 0] * 256 + quantised[:, 1]) * 256 + quantised[:, 2]) * 256 + quantised[:, 3]
    unique, first = np.unique(keys, return_index=True)
    for key in unique[np.argsort(first)]:
        rgba = quantised[np.argmax(keys == key)] / 255.0
        yield Color(*rgba), keys == key
