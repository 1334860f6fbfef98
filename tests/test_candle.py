"""The candle (docs/models.md, "candle"): key shapes, slow in-betweens, flicker, draught, glow."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vecfx.control import Seeds, ease
from vecfx.display import Path
from vecfx.effects import ParamError, candle
from vecfx.morph import pcli

from helpers import assert_finite

HEIGHT = 400          # effect_scene's frame is 500x400; the candle scales with its shorter side


def outer(frame):
    return frame.root.find("candle/flame/outer")


def on_curve(path: Path) -> np.ndarray:
    return path.vertices[:-1:3]


def test_flame_shapes_are_named_in_drawing_order(effect_scene):
    flame = effect_scene("candle").frame(3).root.find("candle/flame")
    assert [p.name for p in flame.children] == ["outer", "blue-base", "core", "wick"]


def test_three_distinct_key_shapes():
    keys = candle.key_shapes()
    assert len(keys) == 3
    for a in range(3):
        assert keys[a][0] == pytest.approx(keys[a][-1])                   # closed outline
        assert keys[a][candle._SIDE] == pytest.approx([0, 0])             # bottom on the wick
        for b in range(a + 1, 3):
            assert np.abs(keys[a] - keys[b]).max() > 0.05


def test_in_betweens_are_pcli_between_consecutive_different_keys():
    params = candle.CandleParams(flicker=0.0, period=16)
    seeds = Seeds(9).child("candle")
    keys = candle.key_shapes()
    seen = []
    for segment in range(40):
        first, second = candle.key_sequence(seeds.child("keys"), segment)
        assert first != second
        if segment:
            assert first == seen[-1][1]
        seen.append((first, second))
        for offset in (0, 5, 11):
            index = segment * 16 + offset
            expected = pcli(keys[first], keys[second], float(ease("smooth", offset / 16)), anchor=candle._SIDE)
            expected[-1] = expected[0]
            assert candle.outline_at(params, seeds, index) == pytest.approx(expected)
    # The key sequence does not cycle with a short period.
    order = [f for f, _ in seen]
    assert all(order[p:] != order[:-p] for p in range(1, 8))


def test_slow_in_betweens_hold_the_keys(effect_scene):
    scene = effect_scene("candle", flicker=0.0, period=20)
    points = np.array([on_curve(outer(scene.frame(t))) for t in range(60)])
    steps = np.abs(np.diff(points, axis=0)).max(axis=(1, 2))
    size = 0.3 * HEIGHT
    assert steps.max() < 0.05 * size                                    # slow
    assert steps[[19, 20, 39, 40]].max() < 0.35 * steps.max()          # eases in and out of each key


def test_flicker_adds_quick_variation(effect_scene):
    calm = np.array([on_curve(outer(effect_scene("candle", flicker=0.0).frame(t))) for t in range(30)])
    lively = np.array([on_curve(outer(effect_scene("candle", flicker=1.0).frame(t))) for t in range(30)])
    assert np.abs(np.diff(lively, axis=0)).mean() > 1.5 * np.abs(np.diff(calm, axis=0)).mean()


def test_draught_leans_the_flame_and_keeps_its_bottom(effect_scene):
    still = outer(effect_scene("candle", wind=0.0).frame(12))
    leaning = outer(effect_scene("candle", wind=0.3).frame(12))
    a, b = on_curve(still), on_curve(leaning)
    size = 0.3 * HEIGHT
    base_y = 0.5 * HEIGHT + 0.5 * size
    assert b[candle._SIDE] == pytest.approx(a[candle._SIDE])            # the bottom stays on the wick
    fa = (base_y - a[:, 1]) / size
    assert b[:, 0] - a[:, 0] == pytest.approx(size * np.tan(0.3) * (1 - np.cos(fa * np.pi / 2)), abs=1e-9)
    assert b[0, 0] > a[0, 0] + 10                                       # the tip leans toward +x
    with pytest.warns(UserWarning, match="light-wind"):
        effect_scene("candle", wind=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        effect_scene("candle", wind=-0.3)


def test_glow_flickers_with_the_flame(effect_scene):
    scene = effect_scene("candle", flicker=1.0)
    alphas = [scene.frame(t).root.find("candle/glow/halo").fill.stops[0][1].a for t in range(20)]
    assert np.ptp(alphas) > 0.02
    assert effect_scene("candle", glow=0.0).frame(0).root.find("candle/glow").children == ()


@pytest.mark.parametrize("params", [
    {"wind": 0.7}, {"wind": "strong"}, {"flicker": -0.1}, {"flicker": 1.5}, {"period": 1}, {"size": 0},
    {"glow": 3}, {"flame": "flame"}, {"base": [1]}, {"unknown": 1},
])
def test_bad_input_is_a_param_error(params, effect_scene):
    with pytest.raises(ParamError):
        effect_scene("candle", **params)


@settings(max_examples=12, deadline=None)
@given(st.floats(0, 1), st.floats(-0.3, 0.3), st.floats(2, 60), st.integers(0, 5000))
def test_the_five_shapes_are_drawn_whatever_the_parameters(effect_scene, flicker, wind, period, t):
    frame = effect_scene("candle", frames=5001, flicker=flicker, wind=wind, period=period).frame(t)
    assert len([n for n in frame.root.walk() if isinstance(n, Path)]) == 5      # halo, outer, blue base, core, wick
    assert_finite(frame.root)
