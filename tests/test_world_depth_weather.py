"""Camera depth on world-space weather (heavy rain, snow, smoke puffs, shimmer): every leaf
carries the depth of its marks' world anchors, so the scene can hide a mark behind a
nearer prop; screen-space leaves carry none.

The anchors are found again from the drawing with the test's own pinhole camera: a
splash's impact point, a puff's centre and a glint's place are screen points unprojected
onto their plane; drops and flakes are matched to the model's world points by identity."""

from pathlib import Path as FilePath

import numpy as np
import pytest

import vecfx
from vecfx.display import MOVE, Dots, Path
from vecfx.effects._tracks import LEVELS
from vecfx.effects.heavy_rain import world_drop_segments, world_drops, world_splash_states
from vecfx.effects.snow import world_flake_skeleton, world_flakes

from helpers import effect_scene, layer_model, nodes

SAMPLES = FilePath(__file__).parent.parent / "samples"
WEATHER = ("heavy-rain", "snow", "smoke-puffs", "shimmer")
SIZE = (320, 240)
# Looking down the street from above and aside, so marks lie at many depths.
CAMERA = {"position": [-3.0, 2.5, -9.0], "look_at": [0.5, 0.5, 6.0], "fov": 50.0}


# --- the test's own pinhole camera ----------------------------------------------------------

class Pinhole:
    """The scene camera's view at one frame, computed here from its position, look_at, up and
    fov: rays through screen points, and depth along the view axis."""

    def __init__(self, scene, index: int):
        camera = scene.camera_at(index)
        self.position = np.array(camera.position, dtype=np.float64)
        forward = np.subtract(camera.look_at, camera.position)
        self.forward = forward / np.linalg.norm(forward)
        right = np.cross(camera.up, self.forward)
        self.right = right / np.linalg.norm(right)
        self.up = np.cross(self.forward, self.right)
        self.focal = 0.5 * scene.height / np.tan(np.radians(camera.fov) / 2)
        self.centre = np.array([scene.width, scene.height]) / 2

    def depth(self, points) -> np.ndarray:
        return (np.asarray(points, dtype=np.float64) - self.position) @ self.forward

    def screen(self, points) -> np.ndarray:
        relative = np.asarray(points, dtype=np.float64) - self.position
        depth = relative @ self.forward
        return self.centre + self.focal * np.stack([relative @ self.right, -(relative @ self.up)], -1) / depth[:, None]

    def rays(self, screen) -> np.ndarray:
        """Directions through screen points, scaled to one unit of depth."""
        offset = (np.asarray(screen, dtype=np.float64) - self.centre) / self.focal
        return self.forward + offset[:, :1] * self.right - offset[:, 1:] * self.up

    def depth_on_plane(self, screen, axis: int, level: float) -> np.ndarray:
        """Depth at which rays through `screen` reach the plane world[axis] = level."""
        rays = self.rays(screen)
        return (level - self.position[axis]) / rays[:, axis]

    def on_plane(self, screen, axis: int, level: float) -> np.ndarray:
        """World points where rays through `screen` reach the plane world[axis] = level."""
        return self.position + self.rays(screen) * self.depth_on_plane(screen, axis, level)[:, None]

    def middle_depth_on_plane(self, first, second, axis: int, level: float) -> np.ndarray:
        """Depth of the middles of world segments seen from screen points `first` to `second`
        and lying in the plane world[axis] = level."""
        return self.depth((self.on_plane(first, axis, level) + self.on_plane(second, axis, level)) / 2)


# --- what the drawing holds -------------------------------------------------------------------

def marks(leaf) -> int:
    return int(np.count_nonzero(leaf.codes == MOVE)) if isinstance(leaf, Path) else len(leaf.centers)


def subpaths(path: Path) -> list[np.ndarray]:
    return np.split(path.vertices, np.flatnonzero(path.codes == MOVE)[1:])


def leaves(group):
    return nodes(group, Path) + nodes(group, Dots)


def assert_depth_per_mark(leaf) -> np.ndarray:
    """The leaf's depths, one per mark (a single depth for the whole leaf counts for each)."""
    assert leaf.depth is not None, f"{leaf.name}: no depth"
    depth = np.broadcast_to(leaf.depth, (marks(leaf),))
    assert np.ndim(leaf.depth) == 0 or np.shape(leaf.depth) == (marks(leaf),), leaf.name
    assert np.all(np.isfinite(depth)) and np.all(depth > 0), leaf.name
    return depth


def world_scene(effect: str, **params) -> vecfx.Scene:
    return effect_scene(effect, space="world", frame_size=SIZE, camera=CAMERA, **params)


def sample_layer(sample: str, name: str):
    scene = vecfx.load(SAMPLES / f"{sample}.toml")
    return scene, next(i for i, layer in enumerate(scene.layers) if layer.name == name)


def drawn(scene, layer: int, index: int):
    return scene.layer_group(scene.layers[layer], index)


def case_model(case):
    """(params, ctx, the test's camera, the drawn layer) of a (name, scene, layer, frame) case."""
    _, scene, layer, index = case
    params, ctx = layer_model(scene, index, layer)
    return params, ctx, Pinhole(scene, index), drawn(scene, layer, index)


def rows_by_identity(model_ids: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Where each of the `wanted` identities sits in the model's world arrays."""
    row = {ident: place for place, ident in enumerate(model_ids)}
    return np.array([row[ident] for ident in wanted], dtype=np.int64)


# --- every leaf, every effect -----------------------------------------------------------------

@pytest.mark.parametrize("effect", WEATHER)
def test_every_world_leaf_carries_a_positive_depth_per_mark(effect):
    scene = world_scene(effect, debug=True)
    counted = 0
    for index in (3, 30):
        for leaf in leaves(drawn(scene, 0, index)):
            counted += len(assert_depth_per_mark(leaf))
    assert counted > 20


@pytest.mark.parametrize("effect", WEATHER)
def test_screen_leaves_carry_no_depth(effect):
    scene = effect_scene(effect, frame_size=SIZE, debug=True)
    found = leaves(scene.frame(12).root)
    assert found and all(leaf.depth is None for leaf in found)


# --- heavy rain ---------------------------------------------------------------------------------

def rain_cases():
    yield "factory", world_scene("heavy-rain", splashes=60.0), 0, 9
    scene, layer = sample_layer("storm-3d", "street-splashes")
    yield "storm-3d", scene, layer, 100          # zoomed in, splashes behind the nearer house wall
    scene, layer = sample_layer("storm-3d", "rain")
    yield "storm-3d-rain", scene, layer, 40


@pytest.mark.parametrize("case", list(rain_cases()), ids=lambda case: case[0])
def test_rain_drop_depths_are_their_centres(case):
    params, ctx, camera, group = case_model(case)
    world = world_drop_segments(params, ctx)
    checked = 0
    for level, drops in world_drops(params, ctx).items():
        path = group.find(f"{level}/drops")
        rows = rows_by_identity(world.ids, drops.ids)
        heads, tails = world.heads[rows], world.tails[rows]
        drawn_heads = np.array([(quad[1] + quad[2]) / 2 for quad in subpaths(path)]).reshape(-1, 2)
        np.testing.assert_allclose(drawn_heads, camera.screen(heads).reshape(-1, 2), atol=1e-6)
        np.testing.assert_allclose(assert_depth_per_mark(path), camera.depth((heads + tails) / 2), rtol=1e-9)
        checked += len(rows)
    assert checked > 50


@pytest.mark.parametrize("case", list(rain_cases())[:2], ids=lambda case: case[0])
def test_splash_depths_are_their_impact_points_on_the_ground(case):
    params, ctx, camera, group = case_model(case)
    splashes = group.find("splashes")
    ground = ctx.environment.ground
    tails, crown = splashes.find("tails"), splashes.find("drops")
    impacts = np.array([(quad[1] + quad[2]) / 2 for quad in subpaths(tails)]).reshape(-1, 2)
    np.testing.assert_allclose(assert_depth_per_mark(tails), camera.depth_on_plane(impacts, 1, ground), rtol=1e-6)
    # A crown drop's tail tip is its base on the ground, within 0.9 splash sizes of the impact.
    bases = crown.vertices[crown.codes == MOVE]
    depth = assert_depth_per_mark(crown)
    assert len(depth) > 20 and len(impacts) > 3
    assert np.all(np.abs(depth - camera.depth_on_plane(bases, 1, ground)) <= 0.9 * params.splash_size + 1e-6)
    centres = camera.depth(world_splash_states(params, ctx).centres)
    assert np.all(np.min(np.abs(depth[:, None] - centres[None, :]), axis=1) < 1e-9)


def test_rain_outline_depths_are_its_segments_middles():
    scene = world_scene("heavy-rain", debug=True)
    camera, outline = Pinhole(scene, 5), drawn(scene, 0, 5).find("debug/ground")
    ends = outline.vertices.reshape(-1, 2, 2)
    np.testing.assert_allclose(assert_depth_per_mark(outline),
                               camera.middle_depth_on_plane(ends[:, 0], ends[:, 1], 1, 0.0), rtol=1e-6)


# --- snow ------------------------------------------------------------------------------------------

def snow_cases():
    yield "factory", world_scene("snow"), 0, 11
    scene, layer = sample_layer("winter-village", "snow")
    yield "winter-village", scene, layer, 50


@pytest.mark.parametrize("case", list(snow_cases()), ids=lambda case: case[0])
def test_flake_depths_are_their_centres(case):
    params, ctx, camera, group = case_model(case)
    skeleton = world_flake_skeleton(params, ctx)
    checked = 0
    for level, flakes in world_flakes(params, ctx).items():
        centres = skeleton.centres[rows_by_identity(skeleton.ids, flakes.ids)].reshape(-1, 3)
        for dots in group.find(level).children:
            np.testing.assert_allclose(dots.centers, camera.screen(centres).reshape(-1, 2), atol=1e-6)
            np.testing.assert_allclose(assert_depth_per_mark(dots), camera.depth(centres), rtol=1e-9)
        checked += len(centres)
    assert checked > 50 and [child.name for child in group.children] == list(LEVELS)


# --- smoke puffs -------------------------------------------------------------------------------------

def puff_cases():
    yield "factory", world_scene("smoke-puffs", source=[0.5, 0.5, 6.0]), 0, 40
    for chimney in ("chimney-1", "chimney-3"):
        scene, layer = sample_layer("winter-village", chimney)
        yield f"winter-village-{chimney}", scene, layer, 50


@pytest.mark.parametrize("case", list(puff_cases()), ids=lambda case: case[0])
def test_puff_depth_is_its_centre_in_the_column_plane(case):
    """A puff rises in the vertical plane through the chimney top across x: its centre (the
    base circle's) unprojected onto that plane gives its depth, shared by all its dots."""
    params, _, camera, group = case_model(case)
    puffs = group.find("puffs").children
    assert len(puffs) > 3
    for puff in puffs:
        depths = {float(assert_depth_per_mark(leaf)[0]) for leaf in puff.children}
        assert all(np.ndim(leaf.depth) == 0 for leaf in puff.children) and len(depths) == 1, puff.name
        centre = puff.find("base").centers
        assert depths.pop() == pytest.approx(float(camera.depth_on_plane(centre, 2, params.source[2])[0]), rel=1e-9)


# --- shimmer ------------------------------------------------------------------------------------------

def glint_places(scene, index: int, path: Path, water_level: float) -> np.ndarray:
    """Depths of the middle of each mark's two ends on the water plane: an open stroke's
    outline starts at its first skeleton point and its upper side ends at its last."""
    guides = 12
    ends = np.array([[outline[0], outline[3 * (guides - 1)]] for outline in subpaths(path)]).reshape(-1, 2, 2)
    return Pinhole(scene, index).middle_depth_on_plane(ends[:, 0], ends[:, 1], 1, water_level)


@pytest.mark.parametrize("kind", ["realistic", "stylish"])
def test_glint_depths_are_their_places_on_the_water(kind):
    """Realistic marks lie straight through their place; stylish ones wave off it by at
    most 0.06 of their length, which bounds the difference."""
    scene = world_scene("shimmer", kind=kind, area=[-4.0, 0.0, 5.0, 14.0], density=2.0)
    params, _ = layer_model(scene, 8)
    wave = 0.0 if kind == "realistic" else 0.06 * params.length * (1 + params.length_jitter)
    checked = 0
    for cel in drawn(scene, 0, 8).children:
        (path,) = cel.children
        places = glint_places(scene, 8, path, params.water_level)
        assert np.all(np.abs(assert_depth_per_mark(path) - places) <= wave + 1e-6 * places)
        checked += len(places)
    assert checked > 50


def test_harbour_moonlight_depths_are_their_places_on_the_water():
    scene, layer = sample_layer("harbour-night", "moonlight")
    params, _ = layer_model(scene, 60, layer)
    for cel in drawn(scene, layer, 60).children:
        (path,) = cel.children
        places = glint_places(scene, 60, path, params.water_level)
        assert len(places) > 50
        assert np.all(np.abs(assert_depth_per_mark(path) - places) <= 0.06 * params.length * (1 + params.length_jitter))
