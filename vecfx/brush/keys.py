"""Element identities for counter-based draws: several integer keys packed into one id.

`Seeds.uniform(ids, stream)` hashes an int64 id per element; a dot, a dab or a piece is
identified by a tuple (stroke, footprint, k) or (polygon, edge, point). Packing the tuple
as a mixed-radix number (`vecfx.control.combine_ids`, 21 bits per trailing key) keeps
every element's draws independent of how many other elements exist, which is what makes
a stroke keep its look when others are added, removed or re-ordered.

Bounds: every trailing key lies in [0, 2**21) (checked: a negative or larger one raises). The leading key wraps, as the
packing always has: the id keeps its low 64 - 21 (n - 1) bits, so with three keys leading
keys equal modulo 2**22 share draws. Stroke, line and polygon indices stay far below that;
pavement's block keys (row * 2**21 + column) do not, so its blocks two rows apart share
their wash, piece and particle draws — changing that would change every pavement frame.
"""

from __future__ import annotations

import numpy as np

from ..control import combine_ids

_KEY_RADIX = 1 << 21


def combine(*keys) -> np.ndarray:
    """One int64 id per element from integer key arrays (broadcast together)."""
    packed = np.asarray(keys[0], dtype=np.int64)
    for key in keys[1:]:
        packed = combine_ids(packed, key, _KEY_RADIX, wrap=True)
    return packed
