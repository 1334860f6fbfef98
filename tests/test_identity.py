"""Element identities (`combine_ids`, `brush.keys.combine`) and the named random streams."""

from __future__ import annotations

import ast
import enum
import importlib
import pathlib
import pkgutil

import numpy as np
import pytest
from hypothesis import given, strategies as st

import vecfx.brush
import vecfx.effects
from vecfx.brush import keys, painterly
from vecfx.control import Seeds, combine_ids
from vecfx.effects import _tracks, heavy_rain, pavement, shimmer, snow

INT64_MAX = 2 ** 63 - 1


# --- bounds -----------------------------------------------------------------------------

def test_an_inner_index_reaching_the_radix_is_refused():
    combine_ids(np.arange(3), 255, 256)
    with pytest.raises(ValueError, match=r"\[0, 256\).*radix 256"):
        combine_ids(np.arange(3), 256, 256)
    with pytest.raises(ValueError, match=r"\[0, 256\)"):
        combine_ids(np.arange(3), -1, 256)


def test_signed_inner_indices_lie_in_a_window_of_the_radix():
    assert combine_ids(5, [-8, 7], 16, signed=True).tolist() == [72, 87]
    for outside in (-9, 8):
        with pytest.raises(ValueError, match=r"\[-8, 8\)"):
            combine_ids(5, outside, 16, signed=True)


def test_identities_beyond_int64_are_refused():
    largest = INT64_MAX // 1024
    assert int(combine_ids(largest, INT64_MAX - largest * 1024, 1024)) == INT64_MAX
    with pytest.raises(ValueError, match="overflow int64"):
        combine_ids(largest + 1, 0, 1024)
    with pytest.raises(ValueError, match="overflow int64"):
        combine_ids(-largest - 2, 0, 1024)


def test_wrapping_is_numpy_int64_arithmetic():
    outer = np.array([2 ** 44 + 5, -(2 ** 50), 3], dtype=np.int64)
    inner = np.array([-7, 11, 0])
    with np.errstate(over="ignore"):
        expected = outer * np.int64(1 << 32) + inner
    assert combine_ids(outer, inner, 1 << 32, signed=True, wrap=True).tolist() == expected.tolist()
    with pytest.raises(ValueError, match="overflow"):
        combine_ids(outer, inner, 1 << 32, signed=True)
    with pytest.raises(ValueError, match="radix"):
        combine_ids(outer, 1 << 32, 1 << 32, wrap=True)


def test_the_radix_is_a_positive_integer():
    with pytest.raises(ValueError, match="radix"):
        combine_ids(1, 0, 0)
    with pytest.raises(TypeError):
        combine_ids(1, 0, 8.0)


def test_empty_and_scalar_inputs():
    assert combine_ids(np.zeros((0, 3), np.int64), np.arange(3), 8).shape == (0, 3)
    assert combine_ids(np.arange(2)[:, None], np.arange(3)[None, :], 8).shape == (2, 3)
    assert int(combine_ids(3, 1, 2)) == 7


# --- no collisions within the bounds ------------------------------------------------------

@given(st.integers(1, 2 ** 20), st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_distinct_pairs_within_the_bounds_never_share_an_identity(radix, signed, seed):
    rng = np.random.default_rng(seed)
    low = -(radix // 2) if signed else 0
    reach = INT64_MAX // radix - 1
    outer = rng.integers(-reach, reach, 400)
    outer[:200] = rng.integers(-3, 3, 200)            # neighbours, where a too narrow radix collides
    inner = rng.integers(low, low + radix, 400)
    ids = combine_ids(outer, inner, radix, signed=signed)
    pairs = set(zip(outer.tolist(), inner.tolist(), strict=True))
    assert len(set(ids.tolist())) == len(pairs)
    # Identities decode back to their pairs: the packing is one-to-one.
    decoded_outer, decoded_inner = np.divmod(ids - low, radix)
    assert decoded_outer.tolist() == outer.tolist()
    assert (decoded_inner + low).tolist() == inner.tolist()


# --- the formulas the effects used before -------------------------------------------------

def test_equal_to_the_hand_packed_formulas():
    rng = np.random.default_rng(15)
    waves, inner = rng.integers(-3000, 3000, (50, 1)), rng.integers(0, 63, (1, 20))
    assert np.array_equal(combine_ids(waves, inner, 1024), waves * 1024 + inner)
    number, group, layer = rng.integers(0, 10 ** 6, 6), np.repeat(np.arange(3), 2), np.tile(np.arange(2), 3)
    assert np.array_equal(combine_ids(combine_ids(number, group, 3), layer, 2), (number * 3 + group) * 2 + layer)
    i, k = rng.integers(-(2 ** 20), 2 ** 20, (2, 300))
    cells = ((i + (1 << 20)) << 21) + (k + (1 << 20))
    assert np.array_equal(combine_ids(i + (1 << 20), k + (1 << 20), 1 << 21), cells)
    places = np.arange(8)
    assert np.array_equal(combine_ids(cells[:, None], places, 8), cells[:, None] * 8 + places)


def test_world_slot_identities_wrap_as_they_always_have():
    rng = np.random.default_rng(16)
    tracks = rng.integers(2 ** 41, 2 ** 45, (40, 1))
    slots = rng.integers(-(2 ** 20), 2 ** 20, (1, 30))
    with np.errstate(over="ignore"):
        before = tracks * (1 << 32) + slots
    assert np.array_equal(combine_ids(tracks, slots, 1 << 32, signed=True, wrap=True), before)


def _xor_packing(*keys):
    """brush.keys.combine before it was built on combine_ids."""
    arrays = np.broadcast_arrays(*(np.asarray(k, dtype=np.int64) for k in keys))
    with np.errstate(over="ignore"):
        packed = arrays[0].astype(np.uint64)
        for key in arrays[1:]:
            packed = (packed << np.uint64(21)) ^ key.astype(np.uint64)
    return packed.view(np.int64)


def test_brush_keys_equal_their_xor_packing_including_the_leading_key_wrap():
    rng = np.random.default_rng(17)
    strokes, guides, ranks = rng.integers(0, 20000, 500), rng.integers(0, 512, 500), rng.integers(0, 2 ** 21, 500)
    assert np.array_equal(keys.combine(strokes, guides, ranks), _xor_packing(strokes, guides, ranks))
    # Pavement's block keys, row * 2**21 + column, wrap in the three-key packing.
    blocks = rng.integers(0, 120, 500) * 2 ** 21 + rng.integers(0, 62, 500)
    assert np.array_equal(keys.combine(blocks, guides, ranks), _xor_packing(blocks, guides, ranks))
    assert np.array_equal(keys.combine(blocks, ranks), _xor_packing(blocks, ranks))
    assert np.array_equal(keys.combine(3, np.arange(4)), _xor_packing(3, np.arange(4)))


def test_brush_keys_refuse_a_trailing_key_beyond_21_bits():
    with pytest.raises(ValueError, match="radix 2097152"):
        keys.combine(1, 2 ** 21)


def test_dense_world_places_widen_the_radix_instead_of_colliding():
    """More than eight places a cell (world splashes above ~107) used to share ids with the
    next cell's places; up to eight they keep their ids."""
    area, seeds = (-3.0, -3.0, 3.0, 3.0), Seeds(1)
    few, _ = _tracks.world_cells(area, 8, seeds)
    assert len(set(few.tolist())) == len(few)
    dense, _ = _tracks.world_cells(area, 20, seeds)
    assert len(set(dense.tolist())) == len(dense)
    two, _ = _tracks.world_cells(area, 2, seeds)
    assert set(two.tolist()) <= set(few.tolist())


def test_crowded_shimmer_cels_widen_the_radix_instead_of_sharing_marks():
    assert np.array_equal(shimmer.mark_ids(7, 500), 7 * 1_000_003 + np.arange(500))
    crowded = 1_000_010
    assert not set(shimmer.mark_ids(7, crowded).tolist()) & set(shimmer.mark_ids(8, crowded).tolist())


# --- named streams --------------------------------------------------------------------------

def _modules():
    for package in (vecfx.effects, vecfx.brush):
        for info in pkgutil.iter_modules(package.__path__):
            yield importlib.import_module(f"{package.__name__}.{info.name}")


# The stream argument's position in each drawing call (`Seeds` draws and the helpers that
# draw on a stream they are given).
_STREAM_ARGUMENT = {"uniform": 1, "rnd": 1, "bits": 1, "noise": 2, "sinusoid_units": 3, "vary_seeded": 4}


def _draws(module):
    """(call, stream expression or None) of every drawing call in the module's source."""
    tree = ast.parse(pathlib.Path(module.__file__).read_text())
    for call in ast.walk(tree):
        if not isinstance(call, ast.Call):
            continue
        name = call.func.attr if isinstance(call.func, ast.Attribute) else getattr(call.func, "id", None)
        if name in _STREAM_ARGUMENT and not ast.unparse(call.func).startswith("np."):
            position = _STREAM_ARGUMENT[name]
            keyword = [k.value for k in call.keywords if k.arg == "stream"]
            yield call, (call.args[position] if len(call.args) > position else (keyword or [None])[0])


def _namespaces_named(stream) -> set[str]:
    return {node.value.id for node in ast.walk(stream) if isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name) and node.value.id.endswith("Stream")}


def _named(stream) -> bool:
    """A member of a stream namespace (plus an index or offset), or a `stream` passed on."""
    if stream is None or any(isinstance(node, ast.Constant) for node in ast.walk(stream)):
        return False
    return bool(_namespaces_named(stream)) or (isinstance(stream, ast.Name) and stream.id == "stream")


def test_every_seeded_draw_names_its_stream():
    unnamed = [f"{module.__name__}:{call.lineno}: {ast.unparse(call)}"
               for module in _modules() for call, stream in _draws(module) if not _named(stream)]
    assert not unnamed, "\n".join(unnamed)


def test_the_streams_of_a_namespace_are_distinct():
    """A namespace holds the streams of one seed node: two names of one number would be one draw."""
    used = {getattr(module, name) for module in _modules() for _, stream in _draws(module) if stream is not None
            for name in _namespaces_named(stream)}
    assert used and all(issubclass(space, enum.IntEnum) for space in used)
    for space in used:
        aliases = sorted(set(space.__members__) - {member.name for member in space})
        assert not aliases, f"{space.__module__}.{space.__qualname__}: {aliases} repeat a number"


@pytest.mark.parametrize("mine, shared", [
    (heavy_rain._TrackStream, _tracks.LatticeStream),     # screen tracks: lattice offsets on the tracks node
    (heavy_rain._TrackStream, _tracks.CellStream),        # world tracks: their places in the cells
    (snow._TrackStream, _tracks.LatticeStream),
    (snow._TrackStream, _tracks.CellStream),
    (heavy_rain._SplashStream, _tracks.CellStream),       # world splash sites' places
    (pavement._BlockStream, painterly.SurfaceStream),     # the blocks' node is their painterly surface's
])
def test_namespaces_drawn_on_one_node_keep_apart(mine, shared):
    assert not {int(member) for member in mine} & {int(member) for member in shared}
