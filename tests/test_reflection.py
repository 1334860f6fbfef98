"""Reflection rules (docs/models.md, section reflection) measured on the display list."""

import numpy as np
import pytest

from vecfx.control import NOISE_MAX_SLOPE
from vecfx.display import Color
from vecfx.effects import ParamError
from vecfx.render import to_bytes

from helpers import assert_finite

LAMP = dict(start_point=[250, 120], end_point=[250, 380])


def bands(frame):
    return frame.root.find("reflection/reflection").children


def sides(path):
    """Left and right side anchors (N, 2) each, start to end."""
    anchors = path.vertices[:-1][::3][:-1]
    count = len(anchors) // 2
    return anchors[:count], anchors[count:][::-1]


def test_one_band_per_light(effect_scene):
    assert [p.name for p in bands(effect_scene("reflection").frame(0))] == ["light-0", "light-1", "light-2"]


def test_band_widens_from_start_to_end(effect_scene):
    left, right = sides(bands(effect_scene("reflection", **LAMP).frame(5))[0])
    width = np.linalg.norm(left - right, axis=-1)
    assert np.all(np.diff(width) > 0)
    assert width[-1] > 4 * width[0]


def side_changes(effect_scene, lines):
    changes = []
    for t in (0, 9, 17):
        left, right = sides(bands(effect_scene("reflection", lines=lines, **LAMP).frame(t))[0])
        offset = ((left + right) / 2)[:, 0] - 250.0
        changes.append(int(np.sum(np.diff(np.sign(offset)) != 0)))
    return np.mean(changes)


def test_more_lines_give_more_side_changes(effect_scene):
    few, many = side_changes(effect_scene, 10), side_changes(effect_scene, 60)
    assert many > 3 * few > 0
    assert many > 0.6 * 60      # mostly alternating


def test_light_color_at_the_start_by_default_and_source_formula_on_request(effect_scene):
    light, water = Color.parse("#ffe7a3"), Color.parse("#14233b")
    stops = bands(effect_scene("reflection", **LAMP).frame(0))[0].fill.stops
    assert stops[0][1].hex() == light.hex() and stops[-1][1].hex() == water.hex()
    stops = bands(effect_scene("reflection", fade="start", **LAMP).frame(0))[0].fill.stops
    assert stops[0][1].hex() == water.hex() and stops[-1][1].hex() == light.hex()
    # The cosine profile: at u = 1/3 the light share is cos(pi/6) for fade = "end".
    u, color = bands(effect_scene("reflection", **LAMP).frame(0))[0].fill.stops[2]
    assert color.r == pytest.approx(water.r + np.cos(u * np.pi / 2) * (light.r - water.r))


def test_moving_light_and_table_of_lights(effect_scene):
    moving = effect_scene("reflection", start_point={"keys": [[0, [100, 150]], [20, [400, 150]]]},
                        end_point={"keys": [[0, [100, 380]], [20, [400, 380]]]})
    x0 = sides(bands(moving.frame(0))[0])[0][:, 0].mean()
    x1 = sides(bands(moving.frame(20))[0])[0][:, 0].mean()
    assert x1 - x0 == pytest.approx(300, abs=10)
    lights = [{"start": [100, 100], "end": [100, 300], "light": "#ff0000ff"},
              {"start": [300, 100], "end": [320, 390], "width": [2, 40]}]
    paths = bands(effect_scene("reflection", lights=lights).frame(3))
    assert len(paths) == 2 and paths[0].fill.stops[0][1].hex() == "#ff0000ff"


def test_still_water_with_period_zero_is_frozen(effect_scene):
    scene = effect_scene("reflection", period=0.0, **LAMP)
    assert to_bytes(scene.frame(0), "json").split(b'"root"')[1] == to_bytes(scene.frame(30), "json").split(b'"root"')[1]


def test_motion_is_gentle(effect_scene):
    """Free ends move at most NOISE_MAX_SLOPE / period times their jitter per frame."""
    jitter, lines, period = 14.0, 26, 10.0
    scene = effect_scene("reflection", length_jitter=jitter, lines=lines, period=period, **LAMP)
    bound = NOISE_MAX_SLOPE / period * (jitter + 0.35 * 260 / lines) + 1e-6
    for t in range(0, 30):
        a, b = (np.concatenate(sides(bands(scene.frame(u))[0])) for u in (t, t + 1))
        assert np.linalg.norm(a - b, axis=-1).max() <= bound


@pytest.mark.parametrize("bad, where", [
    (dict(lights=[{"start": [0, 0]}]), "lights[0].end"),
    (dict(lights=[{"start": [0, 0], "end": [1, 1]}, {"start": "a", "end": [1, 1]}]), "lights[1].start"),
    (dict(lights=[{"start": [0, 0], "end": [1, 1], "light": "nope"}]), "lights[0].light"),
    (dict(lights=[{"start": [0, 0], "end": [1, 1], "size": 3}]), "lights[0].size"),
    (dict(lights=[]), "lights"), (dict(lines=1), "lines"), (dict(start_point=[1, 1]), "start_point"),
    (dict(lights=[{"start": [0, 0], "end": [1, 1]}], start_point=[1, 1], end_point=[2, 2]), "start_point"),
    (dict(fade="middle"), "fade")])
def test_invalid_parameters_are_rejected_naming_the_item(bad, where, effect_scene):
    with pytest.raises(ParamError) as error:
        effect_scene("reflection", **bad)
    assert where in str(error.value)


def test_a_light_whose_band_has_no_length_gives_a_finite_frame(effect_scene):
    """test_contract draws any parameters but leaves points at their defaults."""
    frame = effect_scene("reflection", start_point=[250, 120], end_point=[250, 120]).frame(7)
    assert len(bands(frame)) == 1
    assert_finite(frame.root)


@pytest.mark.parametrize("space, light, where", [
    ("screen", {"start": [0, 0], "end": [40000, 10]}, "lights[0].end[0]"),           # past 64 x the frame's side
    ("world", {"position": [0, 3, 2e6]}, "lights[0].position[2]"),                    # past the world reach
    ("world", {"position": [0, 3, 15], "end": [0, -2e6, 2]}, "lights[0].end[1]"),
    ("world", {"position": [0, 3, 15], "width": [0.1, 2e6]}, "lights[0].width[1]"),
    ("screen", {"start": [0, 0], "end": [1, 1], "width": [-1, 2]}, "lights[0].width[0]"),
    ("screen", {"start": [0, 0], "end": [1, 1], "width": [1, 2, 3]}, "lights[0].width"),
    ("world", {"position": [0, 3]}, "lights[0].position"),
    ("screen", {"position": [0, 3, 15]}, "lights[0].position"),
    ("world", {"start": [0, 3], "end": [1, 1]}, "lights[0].start")])
def test_lights_are_checked_by_the_parameter_validator_in_their_space(space, light, where, effect_scene):
    with pytest.raises(ParamError) as error:
        effect_scene("reflection", space=space, lights=[{"position": [1, 2, 3]} if space == "world" else
                                                         {"start": [1, 2], "end": [3, 4]}, light])
    assert error.value.key == "layer[0].params." + where.replace("lights[0]", "lights[1]")


def test_a_light_takes_the_layer_colors_and_widths_it_does_not_give(effect_scene):
    lights = [{"start": [100, 100], "end": [100, 300]},
              {"start": [300, 100], "end": [300, 300], "light": "#ff0000", "water": "#0000ff", "width": [4, 40]}]
    own, given = bands(effect_scene("reflection", lights=lights, period=0.0).frame(0))
    assert (own.fill.stops[0][1].hex(), own.fill.stops[-1][1].hex()) == ("#ffe7a3ff", "#14233bff")
    assert (given.fill.stops[0][1].hex(), given.fill.stops[-1][1].hex()) == ("#ff0000ff", "#0000ffff")
    left, right = sides(given)
    size = 400          # the layer's `width` is a share of the frame's shorter side
    assert np.linalg.norm(left - right, axis=-1)[[0, -1]] == pytest.approx([4, 40], abs=1e-6)
    left, right = sides(own)
    assert np.linalg.norm(left - right, axis=-1)[[0, -1]] == pytest.approx([0.014 * size, 0.085 * size], abs=1e-6)
