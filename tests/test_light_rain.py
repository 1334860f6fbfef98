"""Light rain's rules (docs/models.md, light-rain) measured on the model and the display list."""

import numpy as np
import pytest

from vecfx.display import Dots
from vecfx.effects import ParamError
from vecfx.effects.light_rain import rain_spray, rain_strokes

from helpers import layer_model, nodes

WIDTH, HEIGHT = 500, 400          # effect_scene's frame


def strokes_at(scene, index):
    return rain_strokes(*layer_model(scene, index))


def spray_at(scene, index):
    return scene.frame(index).root.find("light-rain/strokes/spray")


def test_one_batch_of_spray_dots(effect_scene):
    dots = nodes(effect_scene("light-rain").frame(3).root.find("light-rain/strokes"), Dots)
    assert len(dots) == 1 and len(dots[0].centers) > 500 and dots[0].fill.shape == (len(dots[0].centers), 4)
    assert np.all(dots[0].radii > 0)


def test_a_random_number_of_strokes_per_frame_around_density(effect_scene):
    scene = effect_scene("light-rain", density=40)
    counts = np.array([len(strokes_at(scene, t).lengths) for t in range(60)])
    length = 0.11 * HEIGHT
    grown = (WIDTH + length) * (HEIGHT + length) / (WIDTH * HEIGHT)
    assert counts.mean() == pytest.approx(40 * WIDTH / HEIGHT * grown, rel=0.1)
    assert len(np.unique(counts)) > 8


def test_frames_are_independent_random_cels(effect_scene):
    scene = effect_scene("light-rain")
    first, second = strokes_at(scene, 10), strokes_at(scene, 11)
    start = first.skeletons[:, 0]
    distances = np.linalg.norm(start[:, None] - second.skeletons[None, :, 0], axis=-1)
    assert distances.min() > 1e-6                      # no stroke carried over
    a, b = spray_at(scene, 10).centers, spray_at(scene, 11).centers
    assert len(np.intersect1d(a[:, 0], b[:, 0])) == 0


def test_angle_length_and_bend_stay_within_their_jitter(effect_scene):
    scene = effect_scene("light-rain", angle=0.3, angle_jitter=0.05, length=60, length_jitter=0.2, bend=0.05)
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


def test_leaf_width_profile_and_density_proportional_to_width(effect_scene):
    strokes = strokes_at(effect_scene("light-rain"), 4)
    s = np.linspace(0, 1, strokes.widths.shape[1])
    assert np.allclose(strokes.widths, 0.5 * 0.01 * HEIGHT * np.sin(np.pi * s))
    assert np.allclose(strokes.density, strokes.widths * (strokes.density.max() / strokes.widths.max()))
    # On the drawing: the spray is wide in the middle of a stroke and thin at its ends.
    scene = effect_scene("light-rain", density=80)
    params, ctx = layer_model(scene, 4)
    strokes = rain_strokes(params, ctx)
    spray = rain_spray(params, ctx, strokes)
    assert np.allclose(spray.centers, spray_at(scene, 4).centers)
    guides = strokes.skeletons.shape[1] - 1
    position = spray.s * guides
    low = np.minimum(np.floor(position).astype(int), guides - 1)
    weight = (position - low)[:, None]
    before, after = strokes.skeletons[spray.stroke, low], strokes.skeletons[spray.stroke, low + 1]
    on_skeleton = before * (1 - weight) + after * weight
    spread = np.linalg.norm(spray.centers - on_skeleton, axis=1)
    middle, ends = spread[np.abs(spray.s - 0.5) < 0.1], spread[np.abs(spray.s - 0.5) > 0.4]
    assert np.mean(middle) > 2 * np.mean(ends)
    counts = np.histogram(spray.s, bins=5, range=(0, 1))[0]
    assert counts[2] > 2 * counts[0] and counts[2] > 2 * counts[4]


@pytest.mark.parametrize("params", [
    {"angle": 2}, {"angle_jitter": -0.1}, {"length": 0}, {"length_jitter": 1}, {"density": -1},
    {"width": 0}, {"bend": 1}, {"dots": 0}, {"dot_size": -1}, {"color": "#zzz"}, {"variance": 2},
    {"mood": "miserable"},
])
def test_bad_parameters_raise_param_error(params, effect_scene):
    with pytest.raises(ParamError) as error:
        effect_scene("light-rain").add("light-rain", name="other", **params)
    assert error.value.key.startswith("layer[1].params")
