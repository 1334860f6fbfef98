"""The seed tree and addressable, vectorised random draws (docs/models.md, "The seed tree
and per-element randomness").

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

_GOLDEN = 0x9E3779B97F4A7C15
_MIX1 = 0xBF58476D1CE4E5B9
_MIX2 = 0x94D049BB133111EB
_MASK = (1 << 64) - 1
_TO_UNIT = 1.0 / float(1 << 53)
NOISE_MAX_SLOPE = 3.75
_U64 = {value: np.uint64(value) for value in (_GOLDEN, _MIX1, _MIX2, 11, 27, 30, 31)}


def _key_int(key) -> int:
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        return int(key) & 0xFFFFFFFF
    digest = hashlib.blake2b(str(key).encode("utf-8"), digest_size=4).digest()
    return int.from_bytes(digest, "little")


def _splitmix(x: np.ndarray) -> np.ndarray:
    """The SplitMix64 finaliser over a uint64 array (wrapping arithmetic; a new array).

    In-place steps on arrays only: numpy never checks array integer overflow, so no
    errstate context (~3 µs a draw, most of a small draw's cost) is needed."""
    x = x + _U64[_GOLDEN]
    x ^= x >> _U64[30]
    x *= _U64[_MIX1]
    x ^= x >> _U64[27]
    x *= _U64[_MIX2]
    x ^= x >> _U64[31]
    return x


def _splitmix_int(x: int) -> int:
    """The same finaliser on one Python integer."""
    x = (x + _GOLDEN) & _MASK
    x = ((x ^ (x >> 30)) * _MIX1) & _MASK
    x = ((x ^ (x >> 27)) * _MIX2) & _MASK
    return x ^ (x >> 31)


# Node keys by (entropy, path) and stream salts by (entropy, path, stream): models build
# the same nodes every frame, and a key from SeedSequence costs ~25 µs (a frame of snow
# asks for ~20). Bounded: cleared when full.
_KEYS: dict[tuple, np.uint64] = {}
_SALTS: dict[tuple, np.uint64] = {}
_KEYS_LIMIT = 1 << 16


def _node_key(entropy: int, path: tuple[int, ...]) -> np.uint64:
    key = _KEYS.get((entropy, path))
    if key is None:
        if len(_KEYS) >= _KEYS_LIMIT:
            _KEYS.clear()
        key = _KEYS[(entropy, path)] = np.random.SeedSequence(entropy, spawn_key=path).generate_state(1, np.uint64)[0]
    return key


class Seeds:
    """A node of the seed tree."""

    __slots__ = ("entropy", "path", "_key")

    def __init__(self, entropy: int, path: tuple[int, ...] = ()):
        self.entropy = int(entropy)
        self.path = tuple(path)
        self._key: np.uint64 | None = None

    def child(self, *keys) -> Seeds:
        return Seeds(self.entropy, self.path + tuple(_key_int(k) for k in keys))

    def sequence(self) -> np.random.SeedSequence:
        return np.random.SeedSequence(self.entropy, spawn_key=self.path)

    def rng(self) -> np.random.Generator:
        """A Generator for a handful of draws belonging to this node alone."""
        return np.random.Generator(np.random.PCG64(self.sequence()))

    @property
    def key(self) -> np.uint64:
        if self._key is None:
            self._key = _node_key(self.entropy, self.path)
        return self._key

    def _salt(self, stream) -> np.uint64:
        """The mixed (node key, stream) word every id of this stream is combined with."""
        stream_key = _key_int(stream)    # not `stream`: True == 1 as dict keys, but not as streams
        salt = _SALTS.get((self.entropy, self.path, stream_key))
        if salt is None:
            if len(_SALTS) >= _KEYS_LIMIT:
                _SALTS.clear()
            salt = np.uint64(_splitmix_int(int(self.key) ^ (stream_key * 0x2545F491 + 1)))
            _SALTS[(self.entropy, self.path, stream_key)] = salt
        return salt

    def bits(self, ids, stream: int = 0) -> np.ndarray:
        """64 random bits per element id (any integer array shape)."""
        ids = np.asarray(ids)
        flat = ids.astype(np.int64).reshape(-1).view(np.uint64)
        mixed = _splitmix(flat)
        mixed ^= self._salt(stream)
        return _splitmix(mixed).reshape(ids.shape)

    def uniform(self, ids, stream: int = 0, low: float = 0.0, high: float = 1.0) -> np.ndarray:
        """Uniform floats in [low, high), one per element id."""
        unit = (self.bits(ids, stream) >> _U64[11]).astype(np.float64) * _TO_UNIT
        return low + (high - low) * unit

    def rnd(self, ids, stream: int = 0) -> np.ndarray:
        """The source's rnd(): uniform in [-1, 1], one per element id."""
        return self.uniform(ids, stream, -1.0, 1.0)

    def noise(self, ids, t, stream: int = 0) -> np.ndarray:
        """Smooth value noise in [-1, 1] over continuous `t` (lattice spacing 1), per id.

        Its slope never exceeds NOISE_MAX_SLOPE (the smootherstep's maximum slope 1.875
        times the widest span 2 between lattice values); models use it to bound change.
        """
        t = np.asarray(t, dtype=np.float64)
        base = np.floor(t)
        fraction = t - base
        ids, lattice = np.broadcast_arrays(np.asarray(ids, dtype=np.int64), base.astype(np.int64))
        # Both lattice values around t in one draw: (id, lattice) and (id, lattice + 1).
        combined = _splitmix(np.concatenate([ids.reshape(-1), ids.reshape(-1)]).view(np.uint64))
        combined ^= np.concatenate([lattice.reshape(-1), lattice.reshape(-1) + 1]).view(np.uint64)
        a, b = self.rnd(combined.view(np.int64), stream).reshape((2,) + ids.shape)
        w = fraction * fraction * fraction * (fraction * (fraction * 6 - 15) + 10)
        return a + (b - a) * w

    def __repr__(self) -> str:
        return f"Seeds({self.entropy}, {self.path})"
