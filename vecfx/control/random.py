"""The seed tree (DESIGN.md §7) and addressable, vectorised random draws.

A `Seeds` node is a path in one `numpy.random.SeedSequence` tree: scene seed → layer →
part → element identity (→ frame where a model wants per-frame change). Keys may be
strings (hashed with BLAKE2, never Python's randomised `hash`) or integers.

Masses of elements (drops, flakes, foam) need one independent draw per element, keyed
by the element's identity, for thousands of elements a frame. Creating a Generator per
element would cost ~20 µs each, so `uniform(ids, stream)` instead hashes
(node key, element id, stream) with the SplitMix64 finaliser in one numpy pass:
counter-based randomness, so any element of any frame is computed alone.
"""

from __future__ import annotations

import hashlib

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 1.0 / float(1 << 53)
NOISE_MAX_SLOPE = 3.75


def _key_int(key) -> int:
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        return int(key) & 0xFFFFFFFF
    digest = hashlib.blake2b(str(key).encode("utf-8"), digest_size=4).digest()
    return int.from_bytes(digest, "little")


def _splitmix(x: np.ndarray) -> np.ndarray:
    x = x + _GOLDEN
    x = (x ^ (x >> np.uint64(30))) * _MIX1
    x = (x ^ (x >> np.uint64(27))) * _MIX2
    return x ^ (x >> np.uint64(31))


class Seeds:
    """A node of the seed tree."""

    __slots__ = ("entropy", "path", "_key")

    def __init__(self, entropy: int, path: tuple[int, ...] = ()):
        self.entropy = int(entropy)
        self.path = tuple(path)
        self._key = None

    def child(self, *keys) -> "Seeds":
        return Seeds(self.entropy, self.path + tuple(_key_int(k) for k in keys))

    def sequence(self) -> np.random.SeedSequence:
        return np.random.SeedSequence(self.entropy, spawn_key=self.path)

    def rng(self) -> np.random.Generator:
        """A Generator for a handful of draws belonging to this node alone."""
        return np.random.Generator(np.random.PCG64(self.sequence()))

    @property
    def key(self) -> np.uint64:
        if self._key is None:
            self._key = self.sequence().generate_state(1, np.uint64)[0]
        return self._key

    def bits(self, ids, stream: int = 0) -> np.ndarray:
        """64 random bits per element id (any integer array shape)."""
        ids = np.asarray(ids).astype(np.int64).view(np.uint64)
        with np.errstate(over="ignore"):
            x = _splitmix(np.asarray(self.key ^ np.uint64(_key_int(stream) * 0x2545F491 + 1), dtype=np.uint64))
            return _splitmix(x ^ _splitmix(ids))

    def uniform(self, ids, stream: int = 0, low: float = 0.0, high: float = 1.0) -> np.ndarray:
        """Uniform floats in [low, high), one per element id."""
        unit = (self.bits(ids, stream) >> np.uint64(11)).astype(np.float64) * _TO_UNIT
        return low + (high - low) * unit

    def rnd(self, ids, stream: int = 0) -> np.ndarray:
        """The source's rnd(): uniform in [-1, 1], one per element id."""
        return self.uniform(ids, stream, -1.0, 1.0)

    def noise(self, ids, t, stream: int = 0) -> np.ndarray:
        """Smooth value noise in [-1, 1] over continuous `t` (lattice spacing 1), per id.

        Its slope never exceeds NOISE_MAX_SLOPE (the smootherstep's maximum slope 1.875
        times the widest span 2 between lattice values); models use it to bound change.
        """
        ids = np.asarray(ids, dtype=np.int64)
        t = np.asarray(t, dtype=np.float64)
        base = np.floor(t)
        fraction = t - base
        lattice = base.astype(np.int64)
        a = self._lattice(ids, lattice, stream)
        b = self._lattice(ids, lattice + 1, stream)
        w = fraction * fraction * fraction * (fraction * (fraction * 6 - 15) + 10)
        return a + (b - a) * w

    def _lattice(self, ids, lattice, stream) -> np.ndarray:
        ids, lattice = np.broadcast_arrays(ids, lattice)
        with np.errstate(over="ignore"):
            combined = _splitmix(ids.astype(np.int64).view(np.uint64)) ^ lattice.astype(np.int64).view(np.uint64)
        return self.rnd(combined.view(np.int64), stream)

    def __repr__(self) -> str:
        return f"Seeds({self.entropy}, {self.path})"
