"""Camera depth on the water effects' world-space leaves (river, jet, ripples, reflection):
one number for a leaf that is one thing, one per mark where a leaf gathers many, at the
mark's world anchor; none in screen space. Anchors are checked against depths computed here
from the camera alone: screen points cast back onto the water plane (or the jet's plane)."""

from pathlib import Path as FilePath

import numpy as np
import pytest

import vecfx
from vecfx.camera import Camera
from vecfx.display import MOVE, Dots, Path

from helpers import effect_scene

SAMPLES = FilePath(__file__).parent.parent / "samples"
W, H = 320, 240
TILTED = {"position": [1.0, 3.0, -9.0], "look_at": [0.0, 0.0, 10.0], "fov": 50}
TILTED_CAMERA = Camera(position=(1.0, 3.0, -9.0), look_at=(0.0, 0.0, 10.0), fov=50)


def world_scene(effect, camera=TILTED, **params):
    return effect_scene(effect, frame_size=(W, H), frames=48, seed=5, camera=camera, space="world", **params)


def leaves(group) -> list:
    return [node for node in group.walk() if isinstance(node, (Path, Dots))]


def marks(leaf) -> int:
    """Subpaths of a Path, dots of Dots."""
    return int(np.count_nonzero(leaf.codes == MOVE)) if isinstance(leaf, Path) else len(leaf.centers)


def assert_depths(group) -> int:
    """Every leaf under `group` has a positive, finite depth: one number, or one per mark.
    Returns how many leaves there were."""
    found = leaves(group)
    for leaf in found:
        assert leaf.depth is not None, leaf.name
        if isinstance(leaf.depth, np.ndarray):
            assert leaf.depth.shape == (marks(leaf),), leaf.name
        assert np.all(np.isfinite(leaf.depth)) and np.all(np.asarray(leaf.depth) > 0), leaf.name
    return len(found)


def per_mark(leaf) -> np.ndarray:
    """The leaf's depth for each of its marks (a single number repeated)."""
    return np.broadcast_to(np.asarray(leaf.depth, dtype=np.float64), (marks(leaf),))


def subpaths(path: Path) -> list[np.ndarray]:
    """The vertices of each subpath of a Path."""
    return np.split(path.vertices, np.flatnonzero(path.codes == MOVE)[1:])


def cast_depth(camera: Camera, screen, normal, offset: float, size=(W, H)) -> np.ndarray:
    """Camera depth where the rays through screen points (..., 2) of a frame of `size` meet
    the plane normal · p = offset: the ray p = eye + t (forward + a right + b up) has depth t."""
    right, up, forward = camera.basis()
    width, height = size
    focal = camera.focal(height)
    screen = np.asarray(screen, dtype=np.float64)
    rays = (forward + ((screen[..., 0] - width / 2) / focal)[..., None] * right
            - ((screen[..., 1] - height / 2) / focal)[..., None] * up)
    normal = np.asarray(normal, dtype=np.float64)
    return (offset - normal @ np.asarray(camera.position, dtype=np.float64)) / (rays @ normal)


def water_depth(camera: Camera, screen, size=(W, H), level: float = 0.0) -> np.ndarray:
    return cast_depth(camera, screen, [0.0, 1.0, 0.0], level, size)


def camera_depth(camera: Camera, point) -> float:
    right, up, forward = camera.basis()
    return float((np.asarray(point, dtype=np.float64) - np.asarray(camera.position)) @ forward)


SAMPLE_SIZE = (1280, 720)   # campfire-river and harbour-night


def sample_layers(name: str, effect: str):
    scene = vecfx.scene.load(SAMPLES / f"{name}.toml")
    assert (scene.width, scene.height) == SAMPLE_SIZE
    return scene, [layer for layer in scene.layers if layer.effect == effect]


# --- every leaf, every effect, both spaces -------------------------------------------------

WORLD_CASES = [
    ("river", {"debug": True}),
    ("river", {"style": "gradient", "debug": True}),
    ("jet", {"heading": 30, "debug": True}),
    ("jet", {"points": [[-2, 0.5, 4], [0, 2, 8], [2, 0.5, 12]], "gaps": 1.0, "debug": True}),
    ("ripples", {"debug": True}),
    ("ripples", {"split_threshold": 0.1, "debug": True}),
    ("ripples", {"shape": "embankment", "split_threshold": 0.4, "debug": True}),
    ("ripples", {"outline": [[-1, 0, 5], [1, 0, 5], [1.2, 0, 7], [-1, 0, 7]], "debug": True}),
    ("reflection", {"debug": True}),
]


@pytest.mark.parametrize("effect, params", WORLD_CASES)
def test_every_world_leaf_has_a_depth_per_mark(effect, params):
    scene = world_scene(effect, **params)
    for index in (0, 13, 31):
        assert assert_depths(scene.frame(index).root) >= 3


@pytest.mark.parametrize("sample, effect", [("campfire-river", "river"), ("harbour-night", "ripples"),
                                            ("harbour-night", "reflection")])
def test_every_leaf_of_the_world_samples_has_a_depth(sample, effect):
    scene, layers = sample_layers(sample, effect)
    assert layers
    for layer in layers:
        for index in (0, 40, scene.frames - 1):
            assert assert_depths(scene.layer_group(layer, index)) > 0, (layer.name, index)


@pytest.mark.parametrize("effect, params", [("river", {}), ("river", {"style": "gradient"}), ("jet", {}),
                                            ("ripples", {"split_threshold": 0.1}),
                                            ("ripples", {"shape": "embankment"}), ("reflection", {})])
def test_screen_leaves_have_no_depth(effect, params):
    found = leaves(effect_scene(effect, frame_size=(W, H), debug=True, **params).frame(17).root)
    assert found and all(leaf.depth is None for leaf in found)
    assert assert_depths(world_scene(effect, debug=True, **params).frame(17).root) >= 3   # the same in 3D has


# --- anchors -------------------------------------------------------------------------------

def test_ripple_rings_lie_at_their_centre_and_pieces_on_their_ring():
    scene, layers = sample_layers("harbour-night", "ripples")
    rings = pieces = 0
    for layer in layers:
        x, _, z = layer.params["center"]
        for index in (10, 70):
            camera = scene.camera_at(index)
            centre = camera_depth(camera, [x, 0.0, z])
            for ripple in scene.layer_group(layer, index).find("ripples").children:
                stroke = ripple.find("stroke")
                if isinstance(stroke.depth, float):
                    assert stroke.depth == pytest.approx(centre, rel=1e-9)
                    rings += 1
                    continue
                # A split ripple: each piece at a depth its own outline on the water reaches.
                for outline, depth in zip(subpaths(stroke), per_mark(stroke), strict=True):
                    spans = water_depth(camera, outline, SAMPLE_SIZE)
                    assert spans.min() - 0.05 <= depth <= spans.max() + 0.05, (layer.name, ripple.name)
                    pieces += 1
    assert rings > 10 and pieces > 10


def test_ripple_pieces_follow_their_ring_around_the_centre():
    """Far pieces are deeper than the centre, near ones shallower: the depths go with their
    pieces, not in some other order."""
    camera = TILTED_CAMERA
    scene = world_scene("ripples", center=[0.0, 0.0, 6.0], split_threshold=0.05, draw_object=False)
    centre = camera_depth(camera, [0.0, 0.0, 6.0])
    checked = 0
    for ripple in scene.frame(20).root.find("ripples/ripples").children:
        stroke = ripple.find("stroke")
        if isinstance(stroke.depth, np.ndarray):
            for outline, depth in zip(subpaths(stroke), stroke.depth, strict=True):
                middle = water_depth(camera, outline).mean()
                assert np.sign(depth - centre) == np.sign(middle - centre) or abs(middle - centre) < 0.1
                assert depth == pytest.approx(middle, abs=0.15)
                checked += 1
    assert checked > 10


def test_ripple_object_parts_lie_at_the_centre_and_the_pole_top():
    camera = TILTED_CAMERA
    scene = world_scene("ripples", center=[1.0, 0.0, 7.0], object_radius=0.2, pole_height=2.0)
    parts = {leaf.name: leaf.depth for leaf in leaves(scene.frame(4).root.find("ripples/object"))}
    assert parts["waterline"] == parts["pole"] == pytest.approx(camera_depth(camera, [1.0, 0.0, 7.0]))
    assert parts["pole-top"] == pytest.approx(camera_depth(camera, [1.0, 2.0, 7.0]))


def test_embankment_lines_lie_at_their_middle():
    camera = TILTED_CAMERA
    scene = world_scene("ripples", shape="embankment", embankment=[[-6, 0, 12], [6, 0, 8]], split_threshold=1.0)
    lines = [ripple.find("stroke") for ripple in scene.frame(9).root.find("ripples/ripples").children]
    assert len(lines) >= 3
    for line in lines:
        outline = line.vertices
        # The line's middle: where its outline crosses the screen ray halfway along the wall.
        ends = water_depth(camera, outline[[0, len(outline) // 2]])
        assert isinstance(line.depth, float)
        assert line.depth == pytest.approx(ends.mean(), abs=0.2)


def test_reflection_bands_lie_at_the_foot_of_their_lamp():
    scene, [layer] = sample_layers("harbour-night", "reflection")
    for index in (0, 60, 119):
        camera = scene.camera_at(index)
        bands = scene.layer_group(layer, index).find("reflection").children
        assert len(bands) == len(layer.params["lights"])
        for band, light in zip(bands, layer.params["lights"], strict=True):
            x, _, z = light.position
            assert isinstance(band.depth, float)
            assert band.depth == pytest.approx(camera_depth(camera, [x, 0.0, z]), rel=1e-9)
            # The foot is the band's far end: its outline on the water reaches no deeper.
            assert water_depth(camera, band.vertices, SAMPLE_SIZE).max() < band.depth + 0.3


def river_frames():
    scene, [layer] = sample_layers("campfire-river", "river")
    for index in (0, 30, 95):
        yield scene.camera_at(index), scene.layer_group(layer, index)


def test_river_waves_lie_at_their_chord_midpoint():
    checked = 0
    for camera, river in river_frames():
        for wave in river.find("horizontal-waves").children:
            # A wave's ends lie on the banks: their depths on the water average to its midpoint's.
            ends = water_depth(camera, wave.vertices[[0, -1]], SAMPLE_SIZE)
            assert isinstance(wave.depth, float)
            assert wave.depth == pytest.approx(ends.mean(), rel=1e-6)
            checked += 1
    assert checked > 30


def test_river_caps_vertical_waves_and_foam_lie_where_they_are_drawn():
    """The sample's river lies on the water plane: a mark's depth is the water's where it is
    drawn (a cap's at the middle of its back, one of its outline's points; an arc's where
    it starts on its wave; a foam circle's at its centre), never beyond the river's far end."""
    checked = 0
    for camera, river in river_frames():
        far = river.find("water/water").depth
        for cap in river.find("caps").children:
            drawn = np.minimum(water_depth(camera, cap.vertices, SAMPLE_SIZE), far)
            assert np.abs(drawn - cap.depth).min() < 1e-6 * cap.depth, cap.name
            checked += 1
        [arcs] = river.find("vertical-waves").children
        starts = np.array([outline[0] for outline in subpaths(arcs)])
        np.testing.assert_allclose(arcs.depth, np.minimum(water_depth(camera, starts, SAMPLE_SIZE), far), rtol=1e-6)
        [foam] = river.find("foam").children
        np.testing.assert_allclose(foam.depth, np.minimum(water_depth(camera, foam.centers, SAMPLE_SIZE), far),
                                   rtol=1e-6)
        checked += len(starts) + len(foam.centers)
    assert checked > 1000


def test_river_surface_lies_at_its_far_end_beneath_its_marks():
    for camera, river in river_frames():
        water = river.find("water/water")
        assert river.find("banks/bank-lines").depth == water.depth
        assert water.depth == pytest.approx(water_depth(camera, water.vertices, SAMPLE_SIZE).max(), rel=0.02)
        on_it = [leaf for name in ("horizontal-waves", "vertical-waves", "caps", "foam")
                 for leaf in leaves(river.find(name))]
        assert on_it and all(np.all(leaf.depth <= water.depth) for leaf in on_it)


def test_river_bands_lie_beneath_both_their_waves():
    scene = world_scene("river", style="gradient")
    river = scene.frame(12).root.find("river")
    waves = {int(wave.name.split("-")[1]): wave.depth for wave in river.find("horizontal-waves").children}
    water, *bands = river.find("water").children
    assert len(bands) > 10
    for band in bands:
        number = int(band.name.split("-")[1])
        # Between wave N and wave N - 1 (downstream); a wave that has faded out is not drawn.
        pair = [waves[k] for k in (number, number - 1) if k in waves]
        assert pair and band.depth <= water.depth
        if len(pair) == 2:
            assert band.depth == pytest.approx(min(max(pair), water.depth))
        else:
            assert band.depth >= min(pair[0], water.depth) - 1e-9


JET_POINTS = [[-2.0, 0.5, 4.0], [0.0, 2.0, 8.0], [2.0, 0.5, 12.0]]   # all on the plane x - z / 2 = -4
JET_PLANE = ([1.0, 0.0, -0.5], -4.0)


def test_jet_marks_lie_on_the_skeleton_where_they_are_drawn():
    camera = TILTED_CAMERA
    scene = world_scene("jet", points=JET_POINTS, gaps=0.8, drops=120, nozzle_width=0.05, end_width=0.2,
                        spread=0.5)
    jet = scene.frame(11).root.find("jet")
    checked = 0
    for name in ("body", "waves", "speed-lines", "drops"):
        for leaf in leaves(jet.find(name)):
            for outline, depth in zip(subpaths(leaf), per_mark(leaf), strict=True):
                # Marks sit across the jet at their skeleton sample: within its width (and a
                # body piece's middle within the piece) of where they are drawn.
                spans = cast_depth(camera, outline, *JET_PLANE)
                assert spans.min() - 0.6 <= depth <= spans.max() + 0.6, leaf.name
                checked += 1
    depths = np.concatenate([per_mark(leaf) for leaf in leaves(jet.find("drops"))])
    assert checked > 50 and np.ptp(depths) > 4.0      # the jet runs from 4 m to 12 m away
