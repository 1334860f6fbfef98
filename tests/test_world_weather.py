"""World-space weather (EFFECTS.md §0 "2D and 3D", §3.4, §4.2, §4.3) and the environment's wind."""

import numpy as np
import pytest

import vecfx
from vecfx.display import Dots, Path
from vecfx.effects import get
from vecfx.effects.candle import CandleParams
from vecfx.effects.heavy_rain import world_drops, world_splash_states, world_tracks
from vecfx.effects.light_rain import rain_strokes
from vecfx.effects.smoke_puffs import world_puffs
from vecfx.effects.snow import world_flakes

from helpers import layer_model, nodes

W, H = 160, 128
# Stand (0-8), orbit a quarter turn (8-16), zoom in (16-24).
MOVING = {"position": {"keys": [[0, [0, 2, -10]], [8, [0, 2, -10]], [12, [7.07, 2.5, -7.07]], [16, [10, 3, 0]]],
                       "easing": "linear"},
          "look_at": [0, 1, 0], "fov": {"keys": [[0, 40], [16, 40], [24, 22]], "easing": "smooth"}}


def world_scene(effect, camera=None, environment=None, **params):
    scene = vecfx.Scene(width=W, height=H, frames=24, seed=5, camera=camera or {}, environment=environment or {})
    scene.add(effect, space="world", **params)
    return scene




def test_world_rain_tracks_near_vertical_and_lean_with_the_wind():
    for wind in (0.0, 0.3):
        params, ctx = layer_model(world_scene("heavy-rain", environment={"wind": wind}), 0)
        tracks = world_tracks(params, ctx)
        down = tracks.directions
        assert np.allclose(np.linalg.norm(down, axis=-1), 1) and np.all(down[:, 1] < 0)
        lean = np.arctan2(down[:, 0], -down[:, 1])
        depth_lean = np.arctan2(down[:, 2], -down[:, 1])
        assert abs(np.mean(lean) - wind) < 0.01 and np.max(np.abs(lean - wind)) <= 0.031
        assert np.max(np.abs(depth_lean)) <= 0.031 and np.std(lean) > 0.005     # perturbed, not parallel


def test_world_rain_hits_lie_on_the_ground_and_drops_stay_above_it():
    params, ctx = layer_model(world_scene("heavy-rain", environment={"ground": 0.5}), 7)
    splashes = world_splash_states(params, ctx)
    assert len(splashes.ids) > 10 and np.all(splashes.centres[:, 1] == 0.5)
    drops = world_drops(params, ctx)
    assert np.all(drops.heads[:, 1] >= 0.5 - 1e-9) and np.all(drops.tails[:, 1] >= 0.5 - 1e-9)
    assert list(np.unique(drops.levels)) == [0, 1, 2] and np.all(np.diff(drops.depth) <= 1e-9)  # farthest first


def test_world_rain_culls_and_clips_behind_the_camera():
    # The camera stands in the middle of the rain: many tracks lie behind it.
    scene = world_scene("heavy-rain", camera={"position": [0, 1.5, 0], "look_at": [0, 1.5, 10]})
    params, ctx = layer_model(scene, 3)
    tracks = world_tracks(params, ctx)
    assert np.sum(ctx.camera.to_camera(tracks.starts)[:, 2] < 0) > 100
    drops = world_drops(params, ctx)
    for points in (drops.heads, drops.tails):
        assert np.all(ctx.camera.to_camera(points)[:, 2] >= 0.4 - 1e-9)
    assert np.all(np.isfinite(drops.screen_heads)) and np.all(np.isfinite(drops.screen_tails))


def test_world_sizes_follow_depth():
    params, ctx = layer_model(world_scene("snow"), 5)
    flakes = world_flakes(params, ctx)
    sized = (flakes.radii > 0.41) & (flakes.points[:, 1] > 0.05)    # not at the hairline floor, not settling
    world_radius = flakes.radii[sized] / ctx.camera.scale_at(flakes.depth[sized], H)
    assert sized.sum() > 20 and np.all((world_radius > 0.7 * 0.03 - 1e-9) & (world_radius < 1.3 * 0.03 + 1e-9))
    assert {0, 1, 2} <= set(flakes.levels.tolist())
    params, ctx = layer_model(world_scene("smoke-puffs", source=[0, 1, 0]), 40)
    near_items, _, near_depth = world_puffs(params, ctx, ctx.seeds.child("smoke-puffs"), 40.0)
    params, ctx = layer_model(world_scene("smoke-puffs", source=[0, 1, 10]), 40)
    far_items, _, far_depth = world_puffs(params, ctx, ctx.seeds.child("smoke-puffs"), 40.0)
    ratio = np.median(near_items.radii) / np.median(far_items.radii)
    assert ratio == pytest.approx(np.median(far_depth) / np.median(near_depth), rel=0.15)


# --- environment followers: one wind change moves every effect toward +x ------------------

def _vertices(scene, index, part):
    layer = scene.frame(index).root.find(scene.layers[0].name)
    group = layer.find(part) if part else layer
    return np.vstack([n.vertices for n in nodes(group, Path)] + [n.centers for n in nodes(group, Dots)])


def _fire(scene):
    return float(np.mean(_vertices(scene, 4, "body")[:, 0]))


def _candle(scene):
    return float(np.mean(_vertices(scene, 4, "flame")[:, 0]))


def _smoke(scene):
    points = _vertices(scene, 30, None)
    return float(np.mean(points[points[:, 1] < np.median(points[:, 1]), 0]))      # the upper half


def _light_rain(scene):
    params, ctx = layer_model(scene, 3)
    strokes = rain_strokes(params, ctx)
    return float(np.mean(strokes.skeletons[:, -1, 0] - strokes.skeletons[:, 0, 0]))


def _heavy_rain(scene):
    path = nodes(scene.frame(5).root.find(f"{scene.layers[0].name}/front"), Path)[0]
    segments = path.vertices.reshape(-1, 2, 2)
    return float(np.mean(segments[:, 1, 0] - segments[:, 0, 0]))


def _snow(scene):
    params, ctx = layer_model(scene, 0)
    return float(np.mean(np.concatenate([flakes.centres[:, 0] for flakes in
                                         _snow_flakes(params, ctx).values()])))


def _snow_flakes(params, ctx):
    from vecfx.effects.snow import flake_positions
    return flake_positions(params, ctx)


FOLLOWERS = {"fire": ("wind", _fire), "candle": ("wind", _candle), "smoke-skein": ("wind", _smoke),
             "smoke-puffs": ("lean", _smoke), "light-rain": ("angle", _light_rain),
             "heavy-rain": ("angle", _heavy_rain), "snow": ("angle", _snow)}


def screen_scene(effect, env_wind=None, **params):
    scene = vecfx.Scene(width=W, height=H, frames=48, seed=5,
                        environment=None if env_wind is None else {"wind": env_wind})
    scene.add(effect, **params)
    return scene


@pytest.mark.parametrize("effect", sorted(FOLLOWERS))
def test_one_wind_change_moves_every_follower_toward_plus_x(effect):
    key, measure = FOLLOWERS[effect]
    calm, windy = measure(screen_scene(effect, 0.0)), measure(screen_scene(effect, 0.3))
    assert windy > calm + 0.5, (effect, calm, windy)
    # A layer's own value wins over the environment.
    own = {"lean": 0.0}.get(key, 0.0)
    assert measure(screen_scene(effect, 0.3, **{key: own})) == pytest.approx(calm)


def test_without_an_environment_the_defaults_stay():
    for effect in FOLLOWERS:          # through the scene, which has no environment to give
        assert layer_model(screen_scene(effect), 0)[0] == get(effect).params()


def _world_snow_step(params, ctx):
    """Mean world x step of the same flakes from frame ctx.index to the next."""
    now = world_flakes(params, ctx)
    later = world_flakes(params, vecfx.effects.FrameContext(**{**ctx.__dict__, "index": ctx.index + 1}))
    _, a, b = np.intersect1d(now.ids, later.ids, return_indices=True)
    return float(np.mean(later.points[b, 0] - now.points[a, 0]))


def test_world_rain_and_snow_follow_the_wind():
    for effect, measure in (("heavy-rain", lambda p, c: np.mean((world_drops(p, c).heads - world_drops(p, c).tails)[:, 0])),
                            ("snow", _world_snow_step)):
        calm = measure(*layer_model(world_scene(effect, environment={"wind": 0.0}), 30))
        windy = measure(*layer_model(world_scene(effect, environment={"wind": 0.3}), 30))
        assert windy > calm, effect


def test_candle_follows_half_the_wind():
    assert CandleParams().wind == 0.0
    assert get("candle").environment["wind"](vecfx.environment.Environment(wind=0.3)) == pytest.approx(0.15)
