"""The seed tree's counter-based draws against a plain per-element reference."""

from __future__ import annotations

import hashlib

import numpy as np

from vecfx.control.random import Seeds

MASK = (1 << 64) - 1


def _mix(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & MASK
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK
    return x ^ (x >> 31)


def _key(key) -> int:
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        return int(key) & 0xFFFFFFFF
    return int.from_bytes(hashlib.blake2b(str(key).encode("utf-8"), digest_size=4).digest(), "little")


def reference_bits(entropy: int, path: tuple, identity: int, stream) -> int:
    node = int(np.random.SeedSequence(entropy, spawn_key=path).generate_state(1, np.uint64)[0])
    salt = _mix(node ^ (_key(stream) * 0x2545F491 + 1))
    return _mix(_mix(identity & MASK) ^ salt)


def reference_uniform(entropy, path, identity, stream) -> float:
    return (reference_bits(entropy, path, identity, stream) >> 11) * (1.0 / (1 << 53))


def test_draws_match_the_per_element_reference():
    rng = np.random.default_rng(5)
    for trial in range(60):
        entropy = int(rng.integers(0, 2 ** 40))
        path = tuple(int(k) for k in rng.integers(0, 2 ** 32, int(rng.integers(0, 4))))
        seeds = Seeds(entropy, path)
        ids = rng.integers(-2 ** 62, 2 ** 62, 7)
        stream = [0, 3, "wave", 2 ** 33, True][trial % 5]
        expected = [reference_bits(entropy, path, int(i), stream) for i in ids]
        assert seeds.bits(ids, stream).tolist() == expected
        assert seeds.bits(ids.reshape(7, 1), stream).reshape(-1).tolist() == expected
        uniform = [reference_uniform(entropy, path, int(i), stream) for i in ids]
        assert seeds.uniform(ids, stream).tolist() == uniform


def test_noise_blends_its_two_lattice_draws():
    seeds = Seeds(11, (2, 7))
    ids, t = np.array([3, 3, 40]), np.array([0.25, 5.75, -1.5])

    def lattice(identity, knot):
        combined = (_mix(identity & MASK) ^ (knot & MASK))
        combined = combined - (1 << 64) if combined >= 1 << 63 else combined
        return 2.0 * reference_uniform(11, (2, 7), combined, 4) - 1.0

    expected = []
    for identity, time in zip(ids.tolist(), t.tolist()):
        base = int(np.floor(time))
        w = (time - base) ** 3 * ((time - base) * ((time - base) * 6 - 15) + 10)
        a, b = lattice(identity, base), lattice(identity, base + 1)
        expected.append(a + (b - a) * w)
    np.testing.assert_allclose(seeds.noise(ids, t, 4), expected, rtol=0, atol=1e-15)


def test_streams_that_compare_equal_in_python_stay_distinct():
    """True == 1 as a dict key, but True is hashed as a name: the cached salts must not mix them."""
    ids = np.arange(5)
    one, true = Seeds(3, (1,)).uniform(ids, 1), Seeds(3, (1,)).uniform(ids, True)
    assert not np.array_equal(one, true)
    assert np.array_equal(Seeds(3, (1,)).uniform(ids, True), true)
    assert np.array_equal(Seeds(3, (1,)).uniform(ids, 1), one)
