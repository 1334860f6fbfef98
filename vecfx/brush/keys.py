"""Element identities for counter-based draws: several integer keys packed into one id.

`Seeds.uniform(ids, stream)` hashes an int64 id per element; a dot, a dab or a piece is
identified by a tuple (stroke, footprint, k) or (polygon, edge, point). Packing the tuple
as a mixed-radix number (21 bits per trailing key, wrapping in 64 bits) keeps every
element's draws independent of how many other elements exist, which is what makes a
stroke keep its look when others are added, removed or re-ordered.
"""

from __future__ import annotations

import numpy as np

_SHIFT = np.uint64(21)


def combine(*keys) -> np.ndarray:
    """One int64 id per element from integer key arrays (broadcast together)."""
    arrays = np.broadcast_arrays(*(np.asarray(k, dtype=np.int64) for k in keys))
    with np.errstate(over="ignore"):
        packed = arrays[0].astype(np.uint64)
        for key in arrays[1:]:
            packed = (packed << _SHIFT) ^ key.astype(np.uint64)
    return packed.view(np.int64)
