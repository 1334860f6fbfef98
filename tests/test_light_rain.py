"""Light rain's rules (EFFECTS.md §4.1) measured on the model and the display list."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import vecfx
from vecfx.display import Dots
from vecfx.effects import ParamError
from vecfx.effects.light_rain import rain_spray, rain_strokes

from helpers import assert_deterministic, assert_renderers_agree, check_golden, layer_model, nodes

WIDTH, HEIGHT = 500, 400


def rain_scene(seed=7, width=WIDTH, height=HEIGHT, frames=48, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#27313f")
    scene.add("light-rain", **params)
    return scene


def strokes_at(scene, index):
    return rain_strokes(*layer_model(scene, index))


def spray_at(scene, index):
    return scene.frame(index).root.find("light-rain/strokes/spray")


def test_one_group_of_spray_dots():
    frame = rain_scene().frame(3)
    assert [g.name for g in frame.root.find("light-rain").children] == ["strokes"]
    dots = nodes(frame.root.find("light-rain/strokes"), Dots)
    assert len(dots) == 1 and len(dots[0].centers) > 500 and dots[0].fill.shape == (len(dots[0].centers), 4)
    debug = vecfx.Scene(width=WIDTH, height=HEIGHT, seed=1)
    debug.add("light-rain", debug=True)
    assert debug.frame(0).root.find("light-rain").children[-1].name == "debug"


def test_a_random_number_of_strokes_per_frame_around_density():
    scene = rain_scene(density=40)
    counts = np.array([len(strokes_at(scene, t).lengths) for t in range(60)])
    length = 0.11 * HEIGHT
    grown = (WIDTH + length) * (HEIGHT + length) / (WIDTH * HEIGHT)
    assert counts.mean() == pytest.approx(40 * WIDTH / HEIGHT * grown, rel=0.1)
    assert len(np.unique(counts)) > 8


def test_frames_are_independent_random_cels():
    scene = rain_scene()
    first, second = strokes_at(scene, 10), strokes_at(scene, 11)
    start = first.skeletons[:, 0]
    distances = np.linalg.norm(start[:, None] - second.skeletons[None, :, 0], axis=-1)
    assert distances.min() > 1e-6                      # no stroke carried over
    a, b = spray_at(scene, 10).centers, spray_at(scene, 11).centers
    assert len(np.intersect1d(a[:, 0], b[:, 0])) == 0


def test_angle_length_and_bend_stay_within_their_jitter():
    scene = rain_scene(angle=0.3, angle_jitter=0.05, length=60, length_jitter=0.2, bend=0.05)
    strokes = strokes_at(scene, 5)
    assert np.all(np.abs(strokes.angles - 0.3) <= 0.05) and np.ptp(strokes.angles) > 0.05
    assert np.all(np.abs(strokes.lengths - 60) <= 12) and np.ptp(strokes.lengths) > 12
    chord = strokes.skeletons[:, -1] - strokes.skeletons[:, 0]
    assert np.allclose(np.arctan2(chord[:, 0], chord[:, 1]), strokes.angles)
    assert np.allclose(np.linalg.norm(chord, axis=1), strokes.lengths)
    # Slightly bent: the middle guide leaves the chord by at most bend * length.
    middle = strokes.skeletons[:, strokes.skeletons.shape[1] // 2] - strokes.skeletons[:, 0]
    off = np.abs(chord[:, 0] * middle[:, 1] - chord[:, 1] * middle[:, 0]) / np.linalg.norm(chord, axis=1)
    assert np.all(off <= 0.05 * strokes.lengths + 1e-6) and off.max() > 0.5


def test_leaf_width_profile_and_density_proportional_to_width():
    strokes = strokes_at(rain_scene(), 4)
    s = np.linspace(0, 1, strokes.widths.shape[1])
    assert np.allclose(strokes.widths, 0.5 * 0.01 * HEIGHT * np.sin(np.pi * s))
    assert np.allclose(strokes.density, strokes.widths * (strokes.density.max() / strokes.widths.max()))
    # On the drawing: the spray is wide in the middle of a stroke and thin at its ends.
    scene = rain_scene(density=80)
    params, ctx = layer_model(scene, 4)
    strokes = rain_strokes(params, ctx)
    spray = rain_spray(params, ctx, strokes)
    assert np.allclose(spray.centers, spray_at(scene, 4).centers)
    guides = strokes.skeletons.shape[1] - 1
    position = spray.s * guides
    low = np.minimum(np.floor(position).astype(int), guides - 1)
    weight = (position - low)[:, None]
    on_skeleton = strokes.skeletons[spray.stroke, low] * (1 - weight) + strokes.skeletons[spray.stroke, low + 1] * weight
    spread = np.linalg.norm(spray.centers - on_skeleton, axis=1)
    middle, ends = spread[np.abs(spray.s - 0.5) < 0.1], spread[np.abs(spray.s - 0.5) > 0.4]
    assert np.mean(middle) > 2 * np.mean(ends)
    counts = np.histogram(spray.s, bins=5, range=(0, 1))[0]
    assert counts[2] > 2 * counts[0] and counts[2] > 2 * counts[4]


def test_determinism_random_access_and_seeds():
    assert_deterministic(rain_scene, 7, others=(0, 3, 11))


def test_renderers_agree_and_golden():
    assert_renderers_agree(rain_scene(width=320, height=240).frame(14))
    check_golden("rain_light", rain_scene(width=160, height=128, seed=3).frame(10))


def test_default_shot_at_any_size():
    for width, height in ((500, 400), (1920, 1080), (3840, 2160)):
        spray = spray_at(rain_scene(width=width, height=height, seed=1), 12)
        assert len(spray.centers) > 500 and np.all(np.isfinite(spray.centers))


@settings(max_examples=15)
@given(angle=st.floats(-1.2, 1.2), jitter=st.floats(0, 0.6), bend=st.floats(0, 0.4),
       density=st.floats(0, 200), frame=st.integers(0, 10000))
def test_any_valid_parameters_give_finite_spray(angle, jitter, bend, density, frame):
    spray = spray_at(rain_scene(angle=angle, angle_jitter=jitter, bend=bend, density=density, frames=1), frame)
    assert np.all(np.isfinite(spray.centers)) and np.all(spray.radii > 0)


@pytest.mark.parametrize("params", [
    {"angle": 2}, {"angle_jitter": -0.1}, {"length": 0}, {"length_jitter": 1}, {"density": -1},
    {"width": 0}, {"bend": 1}, {"dots": 0}, {"dot_size": -1}, {"color": "#zzz"}, {"variance": 2},
    {"mood": "miserable"},
])
def test_bad_parameters_raise_param_error(params):
    with pytest.raises(ParamError) as error:
        rain_scene().add("light-rain", name="other", **params)
    assert error.value.key.startswith("layer[1].params")
