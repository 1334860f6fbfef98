"""Reflection rules (docs/models.md, section reflection) measured on the display list."""

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from vecfx.control import NOISE_MAX_SLOPE
from vecfx.display import Color
from vecfx.effects import ParamError
from vecfx.geometry import catmull_rom_beziers, sample_beziers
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


def free_ends(frame, lines=26):
    """The short lines' free ends (lines + 1, 2) of each light: the points the centre line runs through."""
    return frame.root.find("reflection/debug/free-ends").centers.reshape(-1, lines + 1, 2)


def flattened(path):
    """The band's closed outline as a polygon through its Bézier curves."""
    anchors = path.vertices[:-1]
    count = (len(anchors) - 1) // 3
    beziers = np.stack([anchors[0:3 * count:3], anchors[1:3 * count:3], anchors[2:3 * count:3],
                        anchors[3:3 * count + 1:3]], axis=1)
    return Polygon(sample_beziers(beziers, 8)).buffer(0)


def widths_across(path, ends):
    """(u, width) along the centre line (the spline through the free ends): the band's width
    along each point's normal to that line, and the share u of the way from start to end."""
    outline = flattened(path)
    centre = sample_beziers(catmull_rom_beziers(ends), 4)
    tangents = np.gradient(centre, axis=0)
    normals = np.stack([tangents[:, 1], -tangents[:, 0]], axis=1) / np.linalg.norm(tangents, axis=1)[:, None]
    widths = []
    for point, normal in zip(centre, normals):
        crossing = LineString([point - 300 * normal, point + 300 * normal]).intersection(outline)
        widths.append(sum(piece.length for piece in getattr(crossing, "geoms", [crossing])
                          if piece.distance(Point(point)) < 1e-6))
    base = ends[-1] - ends[0]
    return (centre - ends[0]) @ base / (base @ base), np.array(widths)


def centre_slopes(ends, direction):
    """Slope of the centre line between neighbouring free ends: across over along the base line."""
    steps = np.diff(ends, axis=0)
    across = np.array([direction[1], -direction[0]])
    return np.abs(steps @ across) / np.abs(steps @ direction)


def test_band_widens_from_start_to_end(effect_scene):
    frame = effect_scene("reflection", debug=True, **LAMP).frame(5)
    u, width = widths_across(bands(frame)[0], free_ends(frame)[0])
    near_start, near_end = width[(u > 0.05) & (u < 0.2)], width[(u > 0.8) & (u < 0.95)]
    assert np.median(near_end) > 3 * np.median(near_start)


def test_centre_line_zig_zags_no_steeper_than_max_slope(effect_scene):
    """Source lengths alone give a median slope over 1 here; every step stays under the bound."""
    slopes = np.concatenate([centre_slopes(ends, np.array([0.0, 1.0])) for t in (0, 11, 23, 40)
                             for ends in free_ends(effect_scene("reflection", debug=True, **LAMP).frame(t))])
    assert slopes.max() <= 0.7 + 1e-9 and np.median(slopes) > 0.3        # bounded, yet still rippled
    steep = effect_scene("reflection", debug=True, max_slope=2.0, **LAMP).frame(0)
    gentle = effect_scene("reflection", debug=True, max_slope=0.25, **LAMP).frame(0)
    assert centre_slopes(free_ends(gentle)[0], np.array([0.0, 1.0])).max() <= 0.25 + 1e-9
    assert np.median(centre_slopes(free_ends(steep)[0], np.array([0.0, 1.0]))) > 0.7


def test_slope_is_bounded_in_the_picture_in_world_space(effect_scene):
    """Perspective foreshortens the way along the water: the bound holds on screen."""
    frame = effect_scene("reflection", space="world", debug=True).frame(3)
    bases = frame.root.find("reflection/debug/base-lines").vertices.reshape(-1, 4, 2)
    for ends, base in zip(free_ends(frame), bases, strict=True):
        direction = (base[-1] - base[0]) / np.linalg.norm(base[-1] - base[0])
        assert centre_slopes(ends, direction).max() < 0.7 * 1.05


def test_band_keeps_its_width_across_the_centre_line(effect_scene):
    """On the centre line's flanks too, not only across the base line (the source's side
    curves moved across the base line leave a flank of slope s only 1 / sqrt(1 + s²) of it)."""
    start, end = 0.014 * 400, 0.085 * 400
    ratios = []
    for t in (0, 9, 30):
        frame = effect_scene("reflection", debug=True, **LAMP).frame(t)
        u, width = widths_across(bands(frame)[0], free_ends(frame)[0])
        inner = (u > 0.03) & (u < 0.97)
        ratios.append(width[inner] / (start + (end - start) * u[inner]))
    ratios = np.concatenate(ratios)
    assert np.percentile(ratios, 5) > 0.85 and 0.95 < np.median(ratios) < 1.08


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
    size = 400          # the layer's `width` is a share of the frame's shorter side
    assert end_widths(given) == pytest.approx([4, 40], abs=1e-6)
    assert end_widths(own) == pytest.approx([0.014 * size, 0.085 * size], abs=1e-6)


def end_widths(path):
    """The band's width across its centre line at its start and its end (the base line is vertical)."""
    left, right = sides(path)
    tangents = np.gradient((left + right) / 2, axis=0)[[0, -1]]
    return np.linalg.norm(left - right, axis=-1)[[0, -1]] * np.abs(tangents[:, 1]) / np.linalg.norm(tangents, axis=1)
