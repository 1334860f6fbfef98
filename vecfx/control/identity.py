"""Element identities: an outer identity and an inner index combined into one int64.

Counter-based draws (`Seeds.uniform(ids, stream)`) key every element by an int64
identity, so a foam circle is identified by (cap, circle) and a slot by (track, slot).
Packing the pair as a mixed-radix number keeps an element's draws independent of how
many other elements exist; it is one-to-one only while the inner index stays below the
radix and the result fits in 64 bits, and `combine_ids` checks both instead of letting
two elements silently share their draws.
"""

from __future__ import annotations

import operator

import numpy as np

_INT64 = np.iinfo(np.int64)


def combine_ids(outer, inner, radix: int, *, signed: bool = False, wrap: bool = False) -> np.ndarray:
    """One int64 identity per element: `outer * radix + inner` (the two broadcast together).

    Bounds, each raising ValueError when broken:
    - `inner` lies in [0, radix); with `signed`, in [-(radix // 2), radix - radix // 2).
    - The identities fit in int64: `outer` may be any integer, negative too, as long as
      `outer * radix + inner` stays within [-2**63, 2**63) for its extreme values.
    Within these bounds distinct (outer, inner) pairs give distinct identities.

    `wrap` lifts the second bound: the result wraps modulo 2**64, as numpy's int64
    arithmetic does, so outer identities equal modulo 2**64 / radix share identities.
    It is for packings whose existing frames depend on the wrap; say so where it is used.
    """
    radix = operator.index(radix)
    if radix < 1:
        raise ValueError(f"radix must be at least 1, got {radix}")
    outer, inner = np.broadcast_arrays(np.asarray(outer, dtype=np.int64), np.asarray(inner, dtype=np.int64))
    _check_inner(inner, -(radix // 2) if signed else 0, radix)
    if wrap:
        with np.errstate(over="ignore"):   # numpy warns about overflow on 0-d values only
            return outer * np.int64(radix) + inner
    _check_fits(outer, inner, radix)
    return outer * np.int64(radix) + inner


def _check_inner(inner: np.ndarray, low: int, radix: int):
    if inner.size and (int(inner.min()) < low or int(inner.max()) >= low + radix):
        raise ValueError(f"inner index out of range: {int(inner.min())}..{int(inner.max())} is not inside "
                         f"[{low}, {low + radix}), the bound radix {radix} sets")


def _check_fits(outer: np.ndarray, inner: np.ndarray, radix: int):
    if outer.size == 0:
        return
    lowest = int(outer.min()) * radix + int(inner.min())
    highest = int(outer.max()) * radix + int(inner.max())
    if lowest < _INT64.min or highest > _INT64.max:
        raise ValueError(f"identities overflow int64: outer identities {int(outer.min())}..{int(outer.max())} "
                         f"times radix {radix} leave [-2**63, 2**63)")
