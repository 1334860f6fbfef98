"""Snow's rules (docs/models.md, snow) measured on the model and the display list."""

import os
import warnings

import numpy as np
import pytest

import vecfx
from vecfx.control import Seeds
from vecfx.display import Dots
from vecfx.effects import FrameContext, ParamError
from vecfx.effects._tracks import LEVELS, pattern_score, repeat_score
from vecfx.effects.snow import SnowParams, flake_positions, wind_angles
from vecfx.params import resolve_defaults

from helpers import assert_deterministic, layer_model, nodes

WIDTH, HEIGHT, FPS = 500, 400, 24
SAMPLES = os.path.join(os.path.dirname(__file__), "..", "samples")
# Documented in _tracks; random placement scores ~1.5 and ~0 (see test_heavy_rain's control).
PATTERN_BOUND = 3.0
REPEAT_BOUND = 0.1


def snow_scene(seed=7, width=WIDTH, height=HEIGHT, frames=96, **params):
    scene = vecfx.Scene(width=width, height=height, fps=FPS, frames=frames, seed=seed, background="#34425a")
    scene.add("snow", **params)
    return scene


def flakes_at(scene, index):
    return flake_positions(*layer_model(scene, index))


def histories(scene, frames, level):
    """Flake identity → (frames, centres, radii) over `frames`."""
    result = {}
    for t in frames:
        flakes = flakes_at(scene, t)[level]
        for identity, centre, radius, fizzling in zip(flakes.ids, flakes.centres, flakes.radii, flakes.fizzling):
            entry = result.setdefault(int(identity), ([], [], [], bool(fizzling)))
            entry[0].append(t)
            entry[1].append(centre)
            entry[2].append(radius)
    return {k: (np.array(a), np.array(b), np.array(c), d) for k, (a, b, c, d) in result.items()}


def test_groups_are_levels_of_dots_batches():
    frame = snow_scene().frame(5)
    parts = frame.root.find("snow").children
    for group in parts:
        dots = nodes(group, Dots)
        assert [d.name for d in dots] == ["halo-0", "halo-1", "flakes"] and len(dots[-1].centers) > 10


def test_front_flakes_are_larger_and_faster_than_middle_and_back():
    scene = snow_scene()
    sizes, speeds = {}, {}
    for level in LEVELS:
        now, later = flakes_at(scene, 30)[level], flakes_at(scene, 31)[level]
        _, a, b = np.intersect1d(now.ids, later.ids, return_indices=True)
        steady = ~now.fizzling[a]
        speeds[level] = np.median(np.linalg.norm(later.centres[b] - now.centres[a], axis=1)[steady])
        drawn = scene.frame(30).root.find(f"snow/{level}/flakes")
        sizes[level] = np.median(drawn.radii)
        assert np.allclose(drawn.radii, now.radii) and np.allclose(drawn.centers, now.centres)
    assert sizes["front"] > sizes["middle"] > sizes["back"]
    assert speeds["front"] > speeds["middle"] > speeds["back"]


@pytest.mark.parametrize("crossing", [2.0, 1.0])
def test_front_flakes_cross_the_frame_in_crossing_seconds(crossing):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # at 1 s the default density is thinned (next test)
        scene = snow_scene(crossing=crossing, angle=0.0, frames=200)
        lives = histories(scene, range(0, int(4 * crossing * FPS)), "front").values()
    times = []
    for frames, centres, _, _ in lives:
        y = centres[:, 1]
        if frames[0] > 0 and frames[-1] < 4 * crossing * FPS - 1 and len(y) > 3:
            # Frames between its first and last drawing, plus the fractions of a frame it
            # took to reach the top edge and, at the end, the bottom edge.
            times.append(frames[-1] - frames[0] + y[0] / (y[1] - y[0]) + (HEIGHT - y[-1]) / (y[-1] - y[-2]))
    assert len(times) > 10
    assert np.median(times) / FPS == pytest.approx(crossing, rel=0.08)


def test_a_level_too_dense_for_its_speed_is_thinned_with_a_warning():
    """At 1 s a level of speed share v steps v / 24 frame heights per frame: the eye follows
    at most (0.16 × 24 / v)² flakes per square of frame height, 120, 41 and 15 here."""
    with pytest.warns(UserWarning, match=r"density: at crossing 1 s .* drawing 120.4, 40.96, 14.75 per level"):
        scene = snow_scene(width=800, height=400, crossing=1.0, fizzle=0.0, angle=0.0)
        counts = np.mean([[len(flakes_at(scene, t)[level].ids) for level in LEVELS] for t in range(0, 200, 20)],
                         axis=0)
    assert np.allclose(counts / 2, [120.4, 40.96, 14.75], rtol=0.25)


def followed_shares(scene, frames):
    """Per level, the share of flakes whose nearest flake in the next frame is themselves:
    what the eye needs to follow a flake instead of seeing the snowfall sparkle."""
    counts = {level: [0, 0] for level in LEVELS}
    for t in frames:
        now, later = flakes_at(scene, t), flakes_at(scene, t + 1)
        for level in LEVELS:
            both, a, _ = np.intersect1d(now[level].ids, later[level].ids, return_indices=True)
            distances = np.linalg.norm(now[level].centres[a][:, None] - later[level].centres[None], axis=-1)
            nearest = later[level].ids[np.argmin(distances, axis=1)]
            counts[level][0] += int(np.sum(nearest == both))
            counts[level][1] += len(both)
    assert all(total > 100 for _, total in counts.values())
    return {level: followed / total for level, (followed, total) in counts.items()}


def test_a_blizzard_drifts_instead_of_sparkling():
    """The blizzard sample's old figures: 33 to 44% of flakes found another flake nearest."""
    with pytest.warns(UserWarning, match="density"):
        scene = snow_scene(angle=0.6, gust=[0.4, 1.5], crossing=1.1, density=[900, 380, 80], sway=0.03, fizzle=0.5)
        assert min(followed_shares(scene, range(10, 90, 8)).values()) >= 0.9


def test_the_blizzard_sample_is_followable_as_it_stands():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = vecfx.load(os.path.join(SAMPLES, "blizzard.toml"))
        shares = followed_shares(scene, range(10, 90, 16))
    assert min(shares.values()) >= 0.9


def test_tracks_are_wavy_flakes_sway_from_side_to_side():
    scene = snow_scene(angle=0.0)
    swings = []
    for frames, centres, _, _fizzling in histories(scene, range(0, 60), "front").values():
        if len(frames) > 40:
            sideways = np.diff(centres[:, 0])
            swings.append(np.count_nonzero(np.diff(np.sign(sideways[np.abs(sideways) > 1e-6])) != 0))
    assert len(swings) > 10 and np.median(swings) >= 2


def median_swing(scene, level):
    """Median sideways range (px) of the level's flakes over their fall, straight down tracks."""
    swings = [np.ptp(centres[:, 0]) for frames, centres, _, _ in histories(scene, range(0, 60), level).values()
              if len(frames) > 20]
    assert len(swings) > 10
    return float(np.median(swings))


def test_each_level_takes_its_own_sway_and_the_rest_follow_sway():
    default, given = snow_scene(angle=0.0), snow_scene(angle=0.0, back_sway=0.0, front_sway=0.09)
    assert median_swing(given, "back") < 1e-6 < median_swing(default, "back")
    # Offsets are the sway times the track length, which grows by 1 + 2 x sway.
    assert median_swing(given, "front") == pytest.approx(2 * 1.18 / 1.09 * median_swing(default, "front"), rel=0.05)
    assert median_swing(given, "middle") == pytest.approx(median_swing(default, "middle"))
    same = snow_scene(angle=0.0, front_sway=0.045, middle_sway=0.045 * 0.6, back_sway=0.045 * 0.35)
    for level in LEVELS:
        a, b = flakes_at(default, 17)[level], flakes_at(same, 17)[level]
        assert np.array_equal(a.ids, b.ids) and np.allclose(a.centres, b.centres, rtol=0, atol=1e-9)


def test_distant_flakes_fizzle_out_inside_the_frame():
    scene = snow_scene(fizzle=1.0)
    ended = 0
    for frames, centres, radii, fizzling in histories(scene, range(0, 96), "back").values():
        leaves_sideways = not 10 < centres[-1, 0] < WIDTH - 10
        if fizzling and frames[-1] < 95 and len(frames) > 3 and not leaves_sideways:
            # Its last drawing is inside the frame, shrinking; then it is gone.
            assert 0 <= centres[-1, 1] <= HEIGHT
            assert radii[-1] < radii[-2] < radii.max()
            ended += 1
    assert ended > 30
    front = snow_scene(fizzle=1.0)
    assert not any(f.fizzling.any() for f in [flakes_at(front, 10)["front"]])


def test_gusts_turn_the_tracks_over_time():
    calm, gusty = snow_scene(angle=0.3), snow_scene(angle=0.3, gust=[0.5, 1.0])
    angles = wind_angles(*layer_model(gusty, 200), np.arange(0, 200))
    assert np.ptp(angles) > 0.5 and np.all(np.abs(angles - 0.3) <= 0.5 + 1e-9)
    assert np.max(np.abs(np.diff(angles))) < 0.2                       # smoothly

    def directions(scene):
        """Mean motion direction of all flakes (their waves average out) at several times."""
        result = []
        for t in range(10, 90, 8):
            steps = []
            for level in LEVELS:
                now, later = flakes_at(scene, t)[level], flakes_at(scene, t + 1)[level]
                _, a, b = np.intersect1d(now.ids, later.ids, return_indices=True)
                steps.append(later.centres[b] - now.centres[a])
            step = np.concatenate(steps).mean(axis=0)
            result.append(np.arctan2(step[0], step[1]))
        return np.array(result)

    assert np.ptp(directions(calm)) < 0.1 and np.ptp(directions(gusty)) > 0.3


def test_aliasing_measures_stay_below_their_bounds():
    for params in ({}, {"angle": 0.6, "gust": [0.4, 1.5], "crossing": 1.5, "speeds": [0.22, 0.42, 1.0],
                        "density": [640, 180, 32]}):
        scene = snow_scene(**params)
        far = [flakes_at(scene, t) for t in range(0, 30 * 997, 997)]
        near = [flakes_at(scene, t) for t in range(80)]
        params, _ = layer_model(scene, 0)
        for index, level in enumerate(LEVELS):
            assert pattern_score([f[level].centres for f in far], WIDTH, HEIGHT) < PATTERN_BOUND, (params, level)
            speed = 0.5 * HEIGHT / (params.crossing * FPS) * params.speeds[index]
            assert repeat_score([f[level].centres for f in near], WIDTH, HEIGHT, speed) < REPEAT_BOUND, level


def test_density_counts_flakes():
    scene = snow_scene(width=800, height=400, density=[200, 100, 40], fizzle=0.0, angle=0.0)
    counts = np.mean([[len(flakes_at(scene, t)[level].ids) for level in LEVELS] for t in range(0, 400, 40)], axis=0)
    assert np.allclose(counts / 2, [200, 100, 40], rtol=0.25)


def test_determinism_random_access_and_seeds():
    assert_deterministic(lambda **seed: snow_scene(gust=[0.3, 2.0], **seed), 9, others=(0, 4, 30))


@pytest.mark.parametrize("params", [
    {"speeds": [1.0, 0.6, 0.35]}, {"speeds": [0.3, 0.6]}, {"speeds": [0.3, 0.6, 2.0]},
    {"sizes": [4, 3, 2]}, {"sizes": [0, 1, 2]}, {"sizes": [1, 2]}, {"density": [1, 2]}, {"density": [1, -2, 3]},
    {"gust": [0.5]}, {"gust": [0.5, 0]}, {"gust": [0.9, 1], "angle": 0.9}, {"angle": 1.2}, {"crossing": 0.1},
    {"sway": 0.5}, {"fizzle": 1.5}, {"color": "snowy"}, {"front_sway": 0.3}, {"back_sway": -0.1},
    {"crossing": {"keys": [[0, 2], [9, 3]]}}, {"wind": 1},
])
def test_bad_parameters_raise_param_error(params):
    with pytest.raises(ParamError) as error:
        snow_scene().add("snow", name="other", **params)
    assert error.value.key.startswith("layer[1].params")


def test_flake_sizes_default_to_shares_of_the_shorter_side():
    for width, height in ((WIDTH, HEIGHT), (300, 640)):
        ctx = FrameContext(index=0, fps=FPS, width=width, height=height, seeds=Seeds(1))
        size = min(width, height)
        assert resolve_defaults(SnowParams(), ctx).sizes == (0.0025 * size, 0.005 * size, 0.0095 * size)
        assert resolve_defaults(SnowParams(sizes=(1.0, 2.0, 3.0)), ctx).sizes == (1.0, 2.0, 3.0)
