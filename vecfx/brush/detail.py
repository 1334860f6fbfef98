"""Level of detail for painterly marks: what a frame can show of them.

Far surfaces under perspective get marks (particles, piece patches) far below a pixel,
thousands to a few pixels, each costing a backend its full per-mark price (a Cairo
circle ~3 µs whatever its size) while the eye sees only their summed coverage. `thin`
keeps that coverage with fewer, pixel-sized marks; `in_view` leaves out marks wholly
outside the frame.
"""

from __future__ import annotations

import numpy as np


def thin(sizes, chances, smallest: float) -> tuple[np.ndarray, np.ndarray]:
    """(kept (N,) bools, their sizes) for marks of linear `sizes` (N,) thinned below
    `smallest`: a mark of size s < smallest is kept when its own draw in `chances` (N,),
    uniform in [0, 1), falls below (s / smallest)², and is then drawn at `smallest`. So
    the expected painted area, and with it coverage × alpha per area of the surface, is
    that of all the marks, while their count falls by the same share. Larger marks are
    all kept as they are. A mark's draw is its own (keyed by its identity), so while the
    camera moves it keeps its decision, appearing or going only as its size crosses its
    own threshold."""
    sizes = np.asarray(sizes, dtype=np.float64)
    kept = np.asarray(chances) * (smallest * smallest) < sizes * sizes
    return kept, np.maximum(sizes[kept], smallest)


def in_view(low, high, view: tuple[float, float]) -> np.ndarray:
    """Whether boxes from `low` to `high` ((N, 2) each, bounds of what a mark paints)
    reach the frame [0, width] x [0, height] given as `view`."""
    low, high = np.asarray(low), np.asarray(high)
    width, height = view
    return (high[:, 0] > 0) & (high[:, 1] > 0) & (low[:, 0] < width) & (low[:, 1] < height)
