"""World-space weather (docs/models.md: camera and world space, smoke-puffs, heavy-rain, snow) and the
environment's wind."""

from pathlib import Path as FilePath

import numpy as np
import pytest

import vecfx
from vecfx.display import Dots, Path
from vecfx.effects import get
from vecfx.effects._tracks import LEVELS, on_screen
from vecfx.effects.candle import CandleParams
from vecfx.effects.heavy_rain import (
    rain_near_plane,
    world_drop_segments,
    world_drops,
    world_splash_states,
    world_tracks,
)
from vecfx.effects.light_rain import rain_strokes
from vecfx.effects.smoke_puffs import world_puffs
from vecfx.effects.snow import world_flake_skeleton, world_flakes
from vecfx.params import resolve_defaults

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
    drops = world_drop_segments(params, ctx)
    assert np.all(drops.heads[:, 1] >= 0.5 - 1e-9) and np.all(drops.tails[:, 1] >= 0.5 - 1e-9)
    depth = dict(zip(drops.ids, 0.5 * (ctx.camera.to_camera(drops.heads) + ctx.camera.to_camera(drops.tails))[:, 2]))
    nearest = np.inf
    for level, seen in world_drops(params, ctx).items():      # back to front, farthest first in each
        depths = np.array([depth[i] for i in seen.ids])
        assert len(depths) > 10 and np.all(np.diff(depths) <= 1e-9) and depths[0] <= nearest + 1e-9, level
        nearest = depths[-1]


def test_world_rain_culls_and_clips_behind_the_camera():
    # The camera stands in the middle of the rain: many tracks lie behind it.
    scene = world_scene("heavy-rain", camera={"position": [0, 1.5, 0], "look_at": [0, 1.5, 10]})
    params, ctx = layer_model(scene, 3)
    tracks = world_tracks(params, ctx)
    assert np.sum(ctx.camera.to_camera(tracks.anchors)[:, 2] < 0) > 100
    drops = world_drop_segments(params, ctx)
    for points in (drops.heads, drops.tails):
        assert np.all(ctx.camera.to_camera(points)[:, 2] >= 0.4 - 1e-9)
    for seen in world_drops(params, ctx).values():
        assert np.all(np.isfinite(seen.heads)) and np.all(np.isfinite(seen.tails))


def test_world_rain_keeps_its_guards_in_world_units():
    """Drops are `length` (1.1 x the fall per frame) long and fall 2.25 / crossing units a
    frame; on a track, heads stay 2.2 frames of travel and 1.4 lengths apart."""
    params, ctx = layer_model(world_scene("heavy-rain", drops=40.0), 9)
    step = 2.25 / params.crossing
    later_ctx = vecfx.effects.FrameContext(**{**ctx.__dict__, "index": ctx.index + 1})
    now, later = world_drop_segments(params, ctx), world_drop_segments(params, later_ctx)

    def whole(drops):     # neither sunk into the ground, nor cut by the top plane or the near plane
        depth = np.minimum(ctx.camera.to_camera(drops.heads)[:, 2], ctx.camera.to_camera(drops.tails)[:, 2])
        return (drops.heads[:, 1] > 1e-6) & (drops.tails[:, 1] < 12.0 - 1e-6) & (depth > 0.4 + 1e-6)

    keep = whole(now)
    assert keep.sum() > 1000
    assert np.allclose(np.linalg.norm(now.heads - now.tails, axis=1)[keep], 1.1 * step)
    going = whole(later)
    _, a, b = np.intersect1d(now.ids[keep], later.ids[going], return_indices=True)
    assert len(a) > 500 and np.allclose(np.linalg.norm(later.heads[going][b] - now.heads[keep][a], axis=1), step)
    tracks, heads = now.track_ids[keep], now.heads[keep]
    order = np.lexsort((heads[:, 1], tracks))
    same = np.diff(tracks[order]) == 0
    gaps = np.linalg.norm(np.diff(heads[order], axis=0), axis=1)[same]
    assert same.sum() > 100 and gaps.min() >= max(2.2 * step, 1.4 * 1.1 * step) - 1e-9


def test_world_rain_integrates_a_keyframed_crossing():
    """World drops move on by the mean of the falls per frame at the two frames, and the
    track guard takes the fastest fall the keys reach."""
    scene = world_scene("heavy-rain", drops=40.0, crossing={"keys": [[0, 12.0], [20, 4.0]], "easing": "smooth"})
    for index in (3, 10, 16):
        now, later = (world_drop_segments(*layer_model(scene, t)) for t in (index, index + 1))
        crossings = [layer_model(scene, t)[0].crossing for t in (index, index + 1)]
        above = now.heads[:, 1] > 1.0
        _, a, b = np.intersect1d(now.ids[above], later.ids, return_indices=True)
        fall = np.linalg.norm(later.heads[b] - now.heads[above][a], axis=1)
        assert len(a) > 500 and np.allclose(fall, 0.5 * (2.25 / crossings[0] + 2.25 / crossings[1]))
        camera = layer_model(scene, index)[1].camera
        whole = above & (now.tails[:, 1] < 12.0 - 1e-6) & (camera.to_camera(now.heads)[:, 2] > 0.4 + 1e-6) \
            & (camera.to_camera(now.tails)[:, 2] > 0.4 + 1e-6)
        heads, tracks = now.heads[whole], now.track_ids[whole]
        order = np.lexsort((heads[:, 1], tracks))
        same = np.diff(tracks[order]) == 0
        gaps = np.linalg.norm(np.diff(heads[order], axis=0), axis=1)[same]
        assert same.sum() > 100 and gaps.min() >= 2.2 * 2.25 / 4.0 - 1e-9


def _streaks(path):
    """(tails, heads, head widths) of drawn drops: round-capped lines of one width, or
    tapered streaks (tail 0.35 of the head's width)."""
    if path.stroke is not None:
        pairs = path.vertices.reshape(-1, 2, 2)
        return pairs[:, 0], pairs[:, 1], np.full(len(pairs), path.stroke.width)
    quads = path.vertices.reshape(-1, 5, 2)
    widths = np.linalg.norm(quads[:, 1] - quads[:, 2], axis=1)
    assert np.allclose(np.linalg.norm(quads[:, 0] - quads[:, 3], axis=1), 0.35 * widths)
    return (quads[:, 0] + quads[:, 3]) / 2, (quads[:, 1] + quads[:, 2]) / 2, widths


@pytest.mark.parametrize("space", ["screen", "world"])
def test_rain_skins_its_drops_the_same_way_in_both_spaces(space):
    """Screen drops and projected world drops are the same model, drawn by one skin: a
    streak from each tail to its head, of the level's width or the camera's at the head."""
    from vecfx.effects.heavy_rain import drop_segments

    scene = world_scene("heavy-rain") if space == "world" else screen_scene("heavy-rain")
    params, ctx = layer_model(scene, 7)
    model = world_drops(params, ctx) if space == "world" else drop_segments(params, ctx)
    frame = scene.frame(7)
    for level, share in zip(LEVELS, (0.42, 0.65, 1.0)):
        drops = model[level]
        tails, heads, widths = _streaks(frame.root.find(f"heavy-rain/{level}/drops"))
        assert len(drops.ids) > 10
        np.testing.assert_allclose(tails, drops.tails, atol=1e-9)
        np.testing.assert_allclose(heads, drops.heads, atol=1e-9)
        np.testing.assert_allclose(widths, np.maximum(drops.widths, 0.6) if space == "world" else 0.003 * H * share)


@pytest.mark.parametrize("space", ["screen", "world"])
def test_snow_skins_its_flakes_the_same_way_in_both_spaces(space):
    """Screen flakes and projected world flakes go through one skin: a flake over two
    faint halos of 1.65 and 1.3 times its radius at 10% and 22% of its opacity."""
    scene = world_scene("snow") if space == "world" else screen_scene("snow")
    params, ctx = layer_model(scene, 7)
    model = world_flakes(params, ctx) if space == "world" else _snow_flakes(params, ctx)
    frame = scene.frame(7)
    for level in LEVELS:
        flakes = model[level]
        outer, inner, core = frame.root.find(f"snow/{level}").children
        assert len(flakes.ids) > 10 and core.name == "flakes"
        for dots, (size, alpha) in ((outer, (1.65, 0.10)), (inner, (1.3, 0.22)), (core, (1.0, 1.0))):
            np.testing.assert_allclose(dots.centers, flakes.centres, atol=1e-9)
            np.testing.assert_allclose(dots.radii, size * flakes.radii, rtol=1e-12)
            assert dots.fill.a == pytest.approx(alpha * core.fill.a)


def test_world_sizes_follow_depth():
    params, ctx = layer_model(world_scene("snow"), 5)
    skeleton = world_flake_skeleton(params, ctx)
    points = dict(zip(skeleton.ids, skeleton.centres))
    for flakes in world_flakes(params, ctx).values():
        where = np.array([points[i] for i in flakes.ids])
        sized = (flakes.radii > 0.41) & (where[:, 1] > 0.05)    # not at the hairline floor, not settling
        world_radius = flakes.radii[sized] / ctx.camera.scale_at(ctx.camera.to_camera(where[sized])[:, 2], H)
        assert sized.sum() > 5 and np.all((world_radius > 0.7 * 0.03 - 1e-9) & (world_radius < 1.3 * 0.03 + 1e-9))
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
        params, ctx = layer_model(screen_scene(effect), 0)
        assert params == resolve_defaults(get(effect).params(), ctx)


def _world_snow_step(params, ctx):
    """Mean world x step of the same flakes from frame ctx.index to the next."""
    now = world_flake_skeleton(params, ctx)
    later = world_flake_skeleton(params, vecfx.effects.FrameContext(**{**ctx.__dict__, "index": ctx.index + 1}))
    _, a, b = np.intersect1d(now.ids, later.ids, return_indices=True)
    return float(np.mean(later.centres[b, 0] - now.centres[a, 0]))


def test_world_rain_and_snow_follow_the_wind():
    def rain_lean(params, ctx):
        drops = world_drop_segments(params, ctx)
        return np.mean((drops.heads - drops.tails)[:, 0])

    for effect, measure in (("heavy-rain", rain_lean),
                            ("snow", _world_snow_step)):
        calm = measure(*layer_model(world_scene(effect, environment={"wind": 0.0}), 30))
        windy = measure(*layer_model(world_scene(effect, environment={"wind": 0.3}), 30))
        assert windy > calm, effect


def test_candle_follows_half_the_wind():
    assert CandleParams().wind == 0.0
    assert get("candle").environment["wind"](vecfx.environment.Environment(wind=0.3)) == pytest.approx(0.15)


def test_world_defaults_follow_the_camera_and_the_ground():
    """Unset, the area is centred on the camera's look_at at every frame of a moving camera,
    the start planes stand on the environment's ground, the chimney below the look_at."""
    camera = {**MOVING, "look_at": [1, 1, 4]}
    for index in (0, 14):
        rain, ctx = layer_model(world_scene("heavy-rain", camera=camera, environment={"ground": 0.5}), index)
        snow, _ = layer_model(world_scene("snow", camera=camera, environment={"ground": 0.5}), index)
        x, _, z = np.subtract(ctx.camera.position, ctx.camera.look_at)
        reach = 1.3 * np.hypot(x, z) + 8
        assert rain.area == snow.area == pytest.approx((1 - reach, 4 - reach, 1 + reach, 4 + reach), abs=1e-12)
        assert (rain.top, snow.top) == (12.5, 10.5)
        assert (rain.length, rain.width, rain.splash_size) == (1.1 * 2.25 / 6, 0.012, 0.1)
    puffs, _ = layer_model(world_scene("smoke-puffs", camera=camera, environment={"ground": 0.5}), 0)
    assert (puffs.source, puffs.height, puffs.size) == ((1.0, 1.5, 4.0), 5.0, 0.08 * 5.0)
    given, _ = layer_model(world_scene("heavy-rain", area=[-2, -1, 3, 5], top=4, crossing=9), 0)
    assert (given.area, given.top, given.length) == ((-2.0, -1.0, 3.0, 5.0), 4.0, 1.1 * 2.25 / 9)


STORM = FilePath(__file__).parents[1] / "samples" / "storm-3d.toml"


def drawn_drop_widths(frame, layer):
    """Widths of a world rain layer's drawn drops (tapered quads: head corners 1 and 2)."""
    quads = [frame.root.find(f"{layer}/{level}/drops").vertices.reshape(-1, 5, 2) for level in LEVELS]
    return np.concatenate([np.linalg.norm(q[:, 1] - q[:, 2], axis=1) for q in quads])


def test_storm_3d_draws_no_drop_wider_than_its_bound():
    """Frames where near drops used to be beams up to 39.5 px wide across the frame (the
    camera standing, orbiting, zoomed in): none is wider than 0.008 of the frame height."""
    scene = vecfx.load(STORM)
    for index in (48, 94, 97):
        frame = scene.frame(index)
        for layer in ("rain", "street-splashes"):
            widths = drawn_drop_widths(frame, layer)
            assert len(widths) > 100 and widths.max() <= 0.008 * scene.height + 1e-9, (index, layer)


def test_world_drops_thin_out_toward_the_rain_near_plane_and_distant_ones_stay():
    """Drops farther than 1.5 times the rain's near plane are drawn as the camera projects
    them; nearer ones thin out, each at its own depth, and none is drawn in front of it."""
    scene = vecfx.load(STORM)
    kept = []
    for index in range(0, 108, 4):
        params, ctx = layer_model(scene, index, layer=1)
        near = rain_near_plane(params, ctx)
        model = world_drop_segments(params, ctx)
        heads, head_depths, _ = ctx.camera.project(model.heads, ctx.width, ctx.height)
        drawn = world_drops(params, ctx)
        drawn_heads = dict(zip(np.concatenate([d.ids for d in drawn.values()]),
                               np.concatenate([d.heads for d in drawn.values()])))
        inside = on_screen(heads, ctx.width, ctx.height, 0.0)
        distant = inside & (head_depths > 1.5 * near) & (head_depths < 40.0)
        assert np.count_nonzero(distant) > 1000
        assert all(np.array_equal(drawn_heads[i], head) for i, head in zip(model.ids[distant], heads[distant]))
        assert not any(i in drawn_heads for i in model.ids[head_depths <= near])
        fading = inside & (head_depths > near) & (head_depths <= 1.5 * near)
        kept += [i in drawn_heads for i in model.ids[fading]]
    assert len(kept) > 50 and 0.3 < np.mean(kept) < 0.7
