"""World-space water (docs/models.md, camera and world space): skeletons built in 3D, projected, skinned in 2D."""

import json
import re
import warnings

import numpy as np
import pytest

import vecfx
from vecfx.camera import Camera
from vecfx.effects.reflection import ReflectionParams, _lights, world_base
from vecfx.geometry import spline_points
from vecfx.params import resolve_defaults
from vecfx.render import frame_to_json

from helpers import effect_scene

W, H = 200, 160
MOVING = {"position": {"keys": [[0, [-2, 2.5, -10]], [23, [2, 3.0, -9]]]}, "look_at": [0, 0.5, 6]}
TOP = {"position": [0, 20, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 60}


def world_scene(effect, camera=MOVING, **params):
    return effect_scene(effect, frame_size=(W, H), frames=24, seed=3, camera=camera, space="world", **params)


def test_world_spline_samples_are_evenly_spaced_in_3d():
    samples = spline_points(np.array([[0, 0, 0], [3, 0, 4], [6, 1, 8.0]]), 50)
    steps = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    assert samples.shape == (50, 3) and steps.std() / steps.mean() < 0.02
    np.testing.assert_allclose(samples[[0, -1]], [[0, 0, 0], [6, 1, 8]])


def test_projected_skeletons_hand_computed():
    # Camera at the origin looking down +z, fov 90: focal = H / 2, a point (x, y, z) lands at
    # (W/2 + f x / z, H/2 - f y / z).
    camera = {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 90}
    f = H / 2
    scene = world_scene("jet", camera, points=[[0, 0, 5], [2, 0, 5]], speed=0.0, drops=0, speed_lines=0,
                        debug=True, samples=32, wavelength=8)
    skeleton = scene.frame(0).root.find("jet/debug").children[1].centers
    np.testing.assert_allclose(skeleton[0], [W / 2, H / 2])
    np.testing.assert_allclose(skeleton[-1], [W / 2 + f * 2 / 5, H / 2], atol=1e-6)
    # Ripple rings on the plane y = -2 around (0, -2, 8) of radius r project to points
    # (W/2 + f r cos / (8 - r sin), H/2 + 2 f / (8 - r sin)).
    scene = world_scene("ripples", camera, center=[0, 5, 8], water_level=-2.0, draw_object=False, debug=True,
                        count=1, object_radius=0.5, max_radius=3.0, split_threshold=1.0)
    points = scene.frame(2).root.find("ripples/debug").children[0].centers
    depth = 2 * f / (points[:, 1] - H / 2)           # from screen y: the plane is 2 m below the eye
    x = (points[:, 0] - W / 2) * depth / f
    radius = np.hypot(x, depth - 8)
    assert np.ptp(radius) < 1e-6 and radius[0] == pytest.approx(0.5 + 2 * 2.5 / 5)


@pytest.mark.parametrize("effect, params", [
    ("river", {}), ("jet", {"heading": 30}), ("ripples", {}), ("ripples", {"shape": "embankment"}),
    ("shimmer", {"area": [-8, 2, 8, 20]}), ("reflection", {})])
def test_each_effect_renders_under_a_moving_camera(effect, params):
    scene = world_scene(effect, **params)
    for t in (0, 11, 23):
        text = json.dumps(frame_to_json(scene.frame(t)))
        assert "NaN" not in text and "Infinity" not in text
        assert re.search(r'"(?:vertices|centers)": \[-?\d', text), (effect, t)


def test_jet_aimed_at_the_camera_warns_and_renders():
    scene = world_scene("jet", {"position": [0, 2, -10], "look_at": [0, 2, 0]}, nozzle=[0, 2, 0], direction=0,
                        heading=-90, gravity=1e-6, flight=0.6)
    with pytest.warns(UserWarning, match="straight at the camera"):
        frame = scene.frame(5)
    text = json.dumps(frame_to_json(frame))
    assert "NaN" not in text and "Infinity" not in text and re.search(r'"vertices": \[-?\d', text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        world_scene("jet").frame(5)


def test_ripples_grow_a_fifth_of_their_spacing_per_frame_in_world_units():
    # Top-down camera 20 m above the plane: screen distance = focal * metres / 20, exactly.
    scene = world_scene("ripples", TOP, center=[0, 0, 0], object_radius=0.2, max_radius=6.2, count=6,
                        debug=True, draw_object=False, split_threshold=1.0)
    focal = Camera(**{k: tuple(v) if isinstance(v, list) else v for k, v in TOP.items()}).focal(H)
    def radii(t):
        return {d.name.split("-")[1]: float(np.linalg.norm(d.centers - [W / 2, H / 2], axis=1).mean()) * 20 / focal
                for d in scene.frame(t).root.find("ripples/debug").children}
    now, later = radii(7), radii(8)
    growth = [later[k] - now[k] for k in set(now) & set(later)]
    assert len(growth) >= 3 and np.allclose(growth, 1.0 / 5, atol=1e-6)


def test_embankment_ripples_are_parallel_lines_moving_away():
    scene = world_scene("ripples", TOP, shape="embankment", embankment=[[-4, 0, 3], [4, 0, 3]], max_radius=5.0,
                        count=5, debug=True, split_threshold=1.0)
    def lines(t):
        return {d.name.split("-")[1]: d.centers for d in scene.frame(t).root.find("ripples/debug").children}
    now, later = lines(6), lines(7)
    assert len(set(now) & set(later)) >= 3
    for key in set(now) & set(later):
        assert np.ptp(now[key][:, 1]) < 1e-6                      # parallel to the wall (screen horizontal)
        assert later[key][0, 1] > now[key][0, 1]                   # away from it, toward -z (screen down)


def test_reflection_is_the_light_mirrored_below_it():
    camera = {"position": [0, 2, -10], "look_at": [0, 0, 10]}
    scene = world_scene("reflection", camera, start_point=[1.0, 4.0, 12.0], period=0.0, debug=True)
    ctx = scene.context(scene.layers[0], 0)
    params = resolve_defaults(ReflectionParams(start_point=(1.0, 4.0, 12.0)), ctx)
    feet, ends, mirrors = world_base(params, ctx, _lights(params, ctx))
    np.testing.assert_allclose(mirrors[0], [1, -4, 12])
    np.testing.assert_allclose(feet[0], [1, 0, 12])
    foot, lamp, image = ctx.camera.project(np.array([feet[0], [1, 4, 12], mirrors[0]]), W, H)[0]
    assert abs(foot[0] - lamp[0]) < 0.5 and foot[1] > lamp[1]             # the band starts below the lamp
    base = scene.frame(0).root.find("reflection/debug").children[0].vertices
    start, end = base[0], base[-1]
    # The base line on screen passes through the lamp's mirror image, and runs toward the viewer.
    along = (image - start) @ (end - start) / np.sum((end - start) ** 2)
    assert 0 < along < 1 and end[1] > start[1]
    closest = start + along * (end - start)
    assert np.linalg.norm(image - closest) < 1.0


def test_river_cap_guard_holds_in_world_space_with_a_still_camera():
    scene = world_scene("river", {"position": [0, 6, -12], "look_at": [0, 0, 10]})
    from test_river import cap_front_moves

    against, total = cap_front_moves(scene, range(30), tolerance=1e-9)
    assert total > 200 and against == 0


def test_world_line_widths_fall_with_depth():
    scene = world_scene("river", {"position": [0, 6, -12], "look_at": [0, 0, 10]})
    lines = scene.frame(5).root.find("river/horizontal-waves").children
    far_to_near = sorted(lines, key=lambda p: p.vertices[:, 1].mean())
    assert far_to_near[0].stroke.width < far_to_near[-1].stroke.width


def test_world_points_must_be_three_dimensional():
    with pytest.raises(vecfx.effects.ParamError):
        world_scene("ripples", center=[1, 2])


def test_shimmer_crests_lie_across_the_wind():
    from vecfx.effects.base import registry
    from vecfx.environment import Environment

    follow = registry()["shimmer"].environment["heading"]
    assert follow(Environment(wind_vector=(5.0, 0.0, 0.0))) == pytest.approx(90.0)
    assert follow(Environment(wind_vector=(0.0, 0.0, 5.0))) == pytest.approx(-180.0)
    assert follow(Environment(wind=0.3)) == 0.0


def test_world_river_under_the_camera_stays_bounded():
    """Banks running behind the camera are cut at the near depth; caps keep a frame-relative size."""
    scene = vecfx.Scene(width=640, height=360, frames=30, seed=3,
                        camera={"position": [0.0, 1.7, -2.0], "look_at": [0.0, 0.8, 10.0], "fov": 50})
    scene.add("river", space="world", left_bank=[[-2, 0, 40], [-2.5, 0, 10], [-3, 0, -10]],
              right_bank=[[2, 0, 40], [2.5, 0, 10], [3, 0, -10]])
    caps_seen = 0
    for t in (0, 15, 29):
        river = scene.frame(t).root.find("river")
        caps_seen += len(river.find("caps").children)
        for node in river.walk():
            values = getattr(node, "vertices", getattr(node, "centers", None))
            if values is not None and len(values):
                assert np.all(np.isfinite(values))
                assert np.abs(values).max() < 200 * 640
        for cap in river.find("caps").children:
            extent = cap.vertices.max(axis=0) - cap.vertices.min(axis=0)
            assert extent[1] < 0.5 * 360
    assert caps_seen > 0


# --- one skin for both spaces: a projection that is an exact scale gives the screen drawing --

def assert_same_drawing(world, screen, atol=1e-5):
    """The two display trees hold the same nodes, paints and geometry (to 1e-5 px: float
    rounding, and the screen jet's 1e-6 px nudge of its control points)."""
    assert type(world) is type(screen) and world.name == screen.name
    if isinstance(world, vecfx.display.Group):
        assert [c.name for c in world.children] == [c.name for c in screen.children], world.name
        assert world.opacity == pytest.approx(screen.opacity)
        for a, b in zip(world.children, screen.children):
            assert_same_drawing(a, b, atol)
    elif isinstance(world, vecfx.display.Path):
        assert np.array_equal(world.codes, screen.codes), world.name
        np.testing.assert_allclose(world.vertices, screen.vertices, rtol=1e-9, atol=atol, err_msg=world.name)
        assert world.fill == screen.fill and (world.stroke is None) == (screen.stroke is None), world.name
        if world.stroke is not None:
            assert world.stroke.paint == screen.stroke.paint
            assert world.stroke.width == pytest.approx(screen.stroke.width, rel=1e-9), world.name
    else:
        np.testing.assert_allclose(world.centers, screen.centers, rtol=1e-9, atol=atol, err_msg=world.name)
        np.testing.assert_allclose(world.radii, screen.radii, rtol=1e-9, atol=atol, err_msg=world.name)


def screen_layer(effect, **params):
    return effect_scene(effect, frame_size=(W, H), frames=24, seed=3, **params)


FACING = {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 90}    # the plane z = 5 is seen at H / 2 / 5 px/m
BELOW = {"position": [0, -20, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60}   # water at 20 m: x, z → x, y


def _scale(camera, distance):
    return Camera(**{k: tuple(v) if isinstance(v, list) else v for k, v in camera.items()}).focal(H) / distance


def test_jet_world_skin_is_the_screen_skin_of_its_projection():
    k = _scale(FACING, 5.0)
    points = [[-3.0, -1.0, 5.0], [-1.0, 2.0, 5.0], [2.0, 1.5, 5.0], [3.0, -1.5, 5.0]]
    sizes = {"nozzle_width": 0.1, "end_width": 0.4, "drop_length": 0.15, "line_width": 0.02}
    world = world_scene("jet", FACING, points=points, **sizes)
    screen = screen_layer("jet", points=[[W / 2 + k * x, H / 2 - k * y] for x, y, _ in points],
                          **{key: value * k for key, value in sizes.items()})
    for t in (0, 9):
        assert_same_drawing(world.frame(t).root.find("jet"), screen.frame(t).root.find("jet"))


@pytest.mark.parametrize("shape", ["rings", "outline", "embankment"])
def test_ripples_world_skin_is_the_screen_skin_of_its_projection(shape):
    k = _scale(TOP, 20.0)           # TOP looks straight down: x, z → W / 2 + k x, H / 2 - k z
    def on_screen(x, z):
        return [W / 2 + k * x, H / 2 - k * z]
    world_params = {"object_radius": 0.3, "max_radius": 4.0, "width": 0.08, "pole_height": 0.0, "count": 5}
    screen_params = {key: value * k for key, value in world_params.items() if key != "count"}
    screen_params.update(count=5, perspective=1.0)
    if shape == "outline":
        ring = [[-1.0, 0.0, -0.5], [1.2, 0.0, -0.4], [1.0, 0.0, 0.8], [-0.8, 0.0, 0.6]]
        world_params["outline"], screen_params["outline"] = ring, [on_screen(x, z) for x, _, z in ring]
    elif shape == "embankment":
        wall = [[-4.0, 0.0, 3.0], [4.0, 0.0, 3.0]]
        world_params.update(shape="embankment", embankment=wall)
        screen_params.update(shape="embankment", embankment=[on_screen(x, z) for x, _, z in wall])
    else:
        world_params["center"], screen_params["center"] = [0.0, 0.0, 0.0], on_screen(0.0, 0.0)
    world, screen = world_scene("ripples", TOP, **world_params), screen_layer("ripples", **screen_params)
    for t in (3, 17):
        assert_same_drawing(world.frame(t).root.find("ripples"), screen.frame(t).root.find("ripples"))


@pytest.mark.parametrize("kind", ["stylish", "stylish-ripple", "realistic"])
def test_shimmer_world_skin_is_the_screen_skin_of_its_projection(kind):
    k = _scale(BELOW, 20.0)
    area = [-10.0, -8.0, 10.0, 8.0]
    density = 0.5                                    # marks per m²: 160 marks
    unit = (0.1 * min(W, H)) ** 2                    # screen density counts marks per (0.1 x shorter side)²
    world = world_scene("shimmer", BELOW, kind=kind, area=area, density=density, length=0.6, thickness=0.07)
    screen = screen_layer("shimmer", kind=kind, vertical="uniform", density=density * unit / k ** 2,
                          area=[W / 2 + k * area[0], H / 2 + k * area[1], W / 2 + k * area[2], H / 2 + k * area[3]],
                          length=0.6 * k, thickness=0.07 * k)
    for t in (0, 5):
        assert_same_drawing(world.frame(t).root.find("shimmer"), screen.frame(t).root.find("shimmer"))


def test_world_water_levels_default_to_the_environments_water():
    """Declared on the field: world layers take the environment's water; screen layers,
    which do not use it, keep the plain default."""
    from vecfx.effects.ripples import RipplesParams
    from vecfx.effects.river import RiverParams
    from vecfx.effects.shimmer import ShimmerParams

    scene = vecfx.Scene(width=W, height=H, frames=24, environment={"water": 0.75})
    world = scene.context(scene.add("ripples", space="world"), 0)
    screen = scene.context(scene.add("ripples", name="screen ripples"), 0)
    for params in (RipplesParams(), ShimmerParams(), ReflectionParams()):
        assert resolve_defaults(params, world).water_level == 0.75
        assert resolve_defaults(params, screen).water_level == 0.0
    assert resolve_defaults(RipplesParams(water_level=-1.0), world).water_level == -1.0
    river = resolve_defaults(RiverParams(), world)
    assert {y for _, y, _ in river.left_bank + river.right_bank} == {0.75}
    lamps = resolve_defaults(ReflectionParams(), world).lights
    feet, _, mirrors = world_base(resolve_defaults(ReflectionParams(), world), world, lamps)
    np.testing.assert_allclose(feet[:, 1], 0.75)
    np.testing.assert_allclose(mirrors[:, 1], 1.5 - np.array([lamp.position[1] for lamp in lamps]))


# --- the river in perspective stays on its water ----------------------------------------

def campfire_river():
    """The campfire-river sample's river layer alone (props would cut its marks into pieces)."""
    import tomllib
    from pathlib import Path as FilePath

    from vecfx.scene import scene_from_dict

    data = tomllib.loads((FilePath(__file__).parents[1] / "samples" / "campfire-river.toml").read_text())
    data["layer"] = [layer for layer in data["layer"] if layer["effect"] == "river"]
    return scene_from_dict(data)


def outline_points(path) -> np.ndarray:
    """Points along a Path's lines and Bézier segments, 8 per segment."""
    from vecfx.display import CUBIC, LINE, MOVE

    weights = np.linspace(0, 1, 9)[1:, None]
    points, index = [], 0
    while index < len(path.codes):
        code, vertex = path.codes[index], path.vertices[index]
        if code == MOVE:
            points.append(vertex[None])
        elif code == LINE:
            points.append(points[-1][-1] + weights * (vertex - points[-1][-1]))
        elif code == CUBIC:
            p0, (p1, p2, p3) = points[-1][-1], path.vertices[index:index + 3]
            points.append((1 - weights) ** 3 * p0 + 3 * (1 - weights) ** 2 * weights * p1
                          + 3 * (1 - weights) * weights ** 2 * p2 + weights ** 3 * p3)
            index += 2
        index += 1
    return np.concatenate(points)


def test_world_river_marks_stay_on_the_water_under_perspective():
    """Waves, vertical waves, caps and foam of the campfire river all lie on the water
    polygon, however perspective skews a chord near the banks."""
    import shapely

    scene = campfire_river()
    outside = measured = 0
    worst = 0.0
    for t in range(0, 96, 5):
        river = scene.frame(t).root.find("river")
        water = shapely.Polygon(outline_points(river.find("water").children[0]))
        marks = [outline_points(path) for name in ("horizontal-waves", "vertical-waves", "caps")
                 for path in river.find(name).children]
        marks.append(river.find("foam").children[0].centers)
        points = np.concatenate(marks)
        points = points[(points >= 0).all(axis=1) & (points <= [scene.width, scene.height]).all(axis=1)]
        distance = shapely.distance(water, shapely.points(points))
        outside += int(np.sum(distance > 0.5))
        measured += len(points)
        worst = max(worst, float(distance.max()))
    assert measured > 20000
    assert outside == 0, (outside, worst)


def on_water_plane(camera, screen, size, level=0.0) -> np.ndarray:
    """World points on the plane y = level seen at screen points (..., 2)."""
    right, up, forward = camera.basis()
    focal = camera.focal(size[1])
    rays = (forward + ((screen[..., 0] - 0.5 * size[0]) / focal)[..., None] * right
            + ((0.5 * size[1] - screen[..., 1]) / focal)[..., None] * up)
    eye = np.asarray(camera.position, dtype=np.float64)
    return eye + ((level - eye[1]) / rays[..., 1])[..., None] * rays


def test_world_river_cap_fronts_never_move_against_the_flow_on_the_water():
    """The cap strobing guard measured on the water itself: each cap-front anchor, seen on the
    water plane, moves downstream between frames (the flow: its wave's ends' motion)."""
    scene = campfire_river()
    size = (scene.width, scene.height)
    against = total = 0
    previous = None
    for t in range(40, 72):
        river = scene.frame(t).root.find("river")
        waves = {p.name: on_water_plane(scene.camera_at(t), p.vertices[[0, -1]], size)
                 for p in river.find("horizontal-waves").children}
        fronts = {}
        for cap in river.find("caps").children:
            anchors = cap.vertices[[0] + list(range(3, len(cap.vertices) - 1, 3))]
            fronts[cap.name] = on_water_plane(scene.camera_at(t), anchors[len(anchors) // 2:], size)
        if previous is not None:
            for name, front in fronts.items():
                wave = "wave-" + name.split("-")[1]
                if name in previous[1] and wave in waves and wave in previous[0]:
                    flow = (waves[wave] - previous[0][wave]).mean(axis=0)
                    moves = (front - previous[1][name]) @ flow / (flow @ flow)
                    against += int(np.sum(moves < 0))
                    total += len(moves)
        previous = waves, fronts
    assert total > 3000
    assert against == 0
