"""Heavy rain's rules (docs/models.md, heavy-rain) measured on the model and the display list."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import vecfx
from vecfx.control import Seeds
from vecfx.display import LINE, MOVE, Path
from vecfx.effects import FrameContext, ParamError
from vecfx.effects._tracks import LEVELS, pattern_score, repeat_score, slide
from vecfx.effects.heavy_rain import HeavyRainParams, drop_segments, splash_states, splash_vectors
from vecfx.params import resolve_defaults

from helpers import layer_model, nodes

WIDTH, HEIGHT = 500, 400
# Aliasing bounds (documented in _tracks): random placement scores ~1.5 and ~0; a shared
# slot lattice scores 6 to 100 and 0.3. Dense rain (every slot filled) reaches 2.5 / 0.07.
PATTERN_BOUND = 3.0
REPEAT_BOUND = 0.1


def rain_scene(seed=7, width=WIDTH, height=HEIGHT, frames=48, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#1b2430")
    scene.add("heavy-rain", **params)
    return scene


def drops_at(scene, index):
    return drop_segments(*layer_model(scene, index))


def matched(scene, index, level):
    """Heads and tails of the drops of `level` present in frames index and index + 1."""
    now, later = drops_at(scene, index)[level], drops_at(scene, index + 1)[level]
    _, a, b = np.intersect1d(now.ids, later.ids, return_indices=True)
    return now.heads[a], now.tails[a], later.heads[b], later.tails[b]


def segments_of(path: Path):
    """(N, 2, 2) tail/head pairs of a Path of MOVE, LINE subpaths."""
    assert np.all(path.codes[0::2] == MOVE) and np.all(path.codes[1::2] == LINE)
    return path.vertices.reshape(-1, 2, 2)


def test_groups_in_drawing_order_and_batched():
    frame = rain_scene().frame(5)
    for level in LEVELS:
        paths = nodes(frame.root.find(f"heavy-rain/{level}"), Path)
        assert len(paths) == 1 and len(paths[0].codes) > 20     # one Path, many subpaths
    assert [p.name for p in nodes(frame.root.find("heavy-rain/splashes"), Path)] == ["tails", "drops"]


def test_drop_lengths_follow_the_source_ratios():
    scene = rain_scene()
    front = 1.1 * HEIGHT / 6
    frame = scene.frame(9)
    for level, share in zip(LEVELS, (0.35, 0.55, 1.0)):
        drops = drops_at(scene, 9)[level]
        assert np.allclose(np.linalg.norm(drops.heads - drops.tails, axis=1), share * front)
        drawn = segments_of(frame.root.find(f"heavy-rain/{level}").children[0])
        assert np.allclose(np.linalg.norm(drawn[:, 1] - drawn[:, 0], axis=1), share * front)
        assert np.allclose(drawn[:, 0], drops.tails) and np.allclose(drawn[:, 1], drops.heads)


def test_front_crosses_in_crossing_frames_with_ten_percent_overlap():
    for crossing in (6.0, 9.0):
        scene = rain_scene(crossing=crossing)
        head, tail, next_head, _ = matched(scene, 12, "front")
        assert len(head) > 10
        assert np.allclose(np.linalg.norm(next_head - head, axis=1), HEIGHT / crossing)
    # Source: six frames to cross, consecutive drawings of a drop overlap by about 10%.
    head, tail, next_head, next_tail = matched(rain_scene(), 12, "front")
    length = np.linalg.norm(head - tail, axis=1)
    overlap = np.sum((head - next_tail) * (head - tail), axis=1) / length ** 2
    assert np.allclose(overlap, 1 - 1 / 1.1) and 0.08 < overlap.mean() < 0.11


def test_speeds_are_four_to_two_to_one():
    scene = rain_scene()
    speeds = {}
    for level in LEVELS:
        head, _, next_head, _ = matched(scene, 20, level)
        step = np.linalg.norm(next_head - head, axis=1)
        assert np.ptp(step) < 1e-9
        speeds[level] = step.mean()
    assert speeds["front"] == pytest.approx(2 * speeds["middle"]) == pytest.approx(4 * speeds["back"])


def test_strobing_guard_drops_on_a_track_are_far_apart():
    """The nearest drawing in the next frame is the same drop moved on, never the one behind."""
    scene = rain_scene(density=[3000, 3000, 3000])
    params, ctx = layer_model(scene, 30)
    crossing = params.crossing
    for level, share, length_share in zip(LEVELS, (0.25, 0.5, 1.0), (0.35, 0.55, 1.0)):
        drops = drop_segments(params, ctx)[level]
        order = np.lexsort((drops.heads[:, 1], drops.track_ids))
        same = np.diff(drops.track_ids[order]) == 0
        gaps = np.linalg.norm(np.diff(drops.heads[order], axis=0), axis=1)[same]
        travel = HEIGHT / crossing * share
        assert gaps.min() >= max(2.2 * travel, 1.4 * length_share * 1.1 * HEIGHT / 6) - 1e-6


def test_moods_set_angle_and_speed_and_parameters_override():
    def measured(**params):
        head, tail, next_head, _ = matched(rain_scene(**params), 10, "front")
        direction = np.mean(head - tail, axis=0)
        return np.arctan2(direction[0], direction[1]), np.linalg.norm(next_head - head, axis=1).mean()

    miserable, normal, violent = (measured(mood=m) for m in ("miserable", "normal", "violent"))
    assert abs(miserable[0]) < 0.06 and miserable[1] == pytest.approx(HEIGHT / 12)
    assert normal[1] == pytest.approx(HEIGHT / 6)
    assert violent[0] > 0.45 and violent[1] > normal[1]
    angle, speed = measured(mood="violent", angle=-0.1, crossing=8)
    assert angle == pytest.approx(-0.1, abs=0.01) and speed == pytest.approx(HEIGHT / 8)


def level_motion(scene, index, level):
    """(mean tilt from vertical, travel per frame) of the drops of `level` between frames
    index and index + 1."""
    head, tail, next_head, _ = matched(scene, index, level)
    direction = np.mean(head - tail, axis=0)
    step = np.linalg.norm(next_head - head, axis=1)
    assert len(step) > 5 and np.ptp(step) < 1e-6
    return np.arctan2(direction[0], direction[1]), step.mean()


def test_each_level_takes_its_own_angle_and_crossing_and_the_rest_follow_the_shared_ones():
    scene = rain_scene(angle=0.1, crossing=8, front_angle=0.3, back_angle=-0.2, front_crossing=5,
                       middle_crossing=20)
    expected = {"front": (0.3, HEIGHT / 5), "middle": (0.1, HEIGHT / 20), "back": (-0.2, HEIGHT / 32)}
    for level, (angle, speed) in expected.items():
        measured_angle, measured_speed = level_motion(scene, 14, level)
        assert measured_angle == pytest.approx(angle, abs=0.01) and measured_speed == pytest.approx(speed), level


def test_per_level_values_equal_to_the_defaults_draw_the_same_frames():
    """Unset per-level controls keep the source's ratios: the same angle everywhere and
    FrtSPD = 2 MidSPD = 4 BckSPD."""
    given = rain_scene(front_angle=0.18, middle_angle=0.18, back_angle=0.18, front_crossing=6, middle_crossing=12,
                       back_crossing=24)
    for index in (0, 11, 30):
        for level in LEVELS:
            a, b = drops_at(rain_scene(), index)[level], drops_at(given, index)[level]
            assert np.array_equal(a.ids, b.ids) and np.array_equal(a.heads, b.heads)


KEYED_CROSSING = {"keys": [[0, 12.0], [10, 12.0], [30, 4.0]], "easing": "smooth"}


def test_a_keyframed_crossing_speeds_drops_up_without_a_jump():
    """Each drop moves on by the mean of the speeds at the two frames (the integral of the
    keyframed speed), every level in its 4:2:1 share; a drop never jumps."""
    scene = rain_scene(crossing=KEYED_CROSSING, frames=40)
    crossing = [layer_model(scene, t)[0].crossing for t in range(40)]
    for level, share in zip(LEVELS, (0.25, 0.5, 1.0)):
        steps = [level_motion(scene, t, level)[1] for t in range(0, 36)]
        expected = [share * HEIGHT * 0.5 * (1 / crossing[t] + 1 / crossing[t + 1]) for t in range(0, 36)]
        assert np.allclose(steps, expected), level
        # Smooth: from one frame to the next the step changes by at most 10%.
        assert np.max(np.abs(np.diff(steps)) / np.array(steps[:-1])) < 0.1
    assert level_motion(scene, 5, "front")[1] == pytest.approx(HEIGHT / 12)
    assert level_motion(scene, 33, "front")[1] == pytest.approx(HEIGHT / 4)


def test_a_keyframed_level_crossing_times_that_level_only():
    scene = rain_scene(crossing=6, back_crossing={"keys": [[0, 40.0], [20, 16.0]]}, frames=30)
    assert level_motion(scene, 25, "back")[1] == pytest.approx(HEIGHT / 16)
    assert level_motion(scene, 25, "middle")[1] == pytest.approx(HEIGHT / 12)
    assert level_motion(scene, 9, "back")[1] == pytest.approx(HEIGHT * 0.5 * (1 / 29.2 + 1 / 28.0))


def test_the_strobing_guard_holds_while_the_crossing_is_keyframed():
    """Slot periods follow the fastest crossing the keys reach, so heads on a track stay
    2.2 frames of the fastest travel apart at every frame."""
    scene = rain_scene(density=[3000, 3000, 3000], crossing=KEYED_CROSSING, frames=40)
    for index in (0, 20, 39):
        params, ctx = layer_model(scene, index)
        for level, share in zip(LEVELS, (0.25, 0.5, 1.0)):
            drops = drop_segments(params, ctx)[level]
            order = np.lexsort((drops.heads[:, 1], drops.track_ids))
            same = np.diff(drops.track_ids[order]) == 0
            gaps = np.linalg.norm(np.diff(drops.heads[order], axis=0), axis=1)[same]
            assert gaps.min() >= 2.2 * HEIGHT / 4 * share - 1e-6


def test_per_level_controls_are_declared_on_the_schema():
    spec = vecfx.effects.get("heavy-rain").spec()
    for level, source in zip(LEVELS, ("Bck", "Mid", "Frt")):
        angle, crossing = spec[f"{level}_angle"], spec[f"{level}_crossing"]
        assert (angle.kind, angle.units, angle.low, angle.high) == ("number", "rad", -1.2, 1.2)
        assert (crossing.kind, crossing.units, crossing.low) == ("number", "frames", 2)
        assert f"{source}Ang" in angle.doc and f"{source}SPD" in crossing.doc
        assert angle.optional and crossing.optional and angle.animatable and crossing.animatable
    assert spec["crossing"].animatable


def test_density_counts_drops_and_animating_it_only_adds_drops():
    scene = rain_scene(width=800, height=400, density=[200, 100, 40])
    counts = np.mean([[len(drops_at(scene, t)[level].ids) for level in LEVELS] for t in range(0, 40, 4)], axis=0)
    # Drops in view (partly visible ones included) per square of frame height, times 2:1.
    assert np.allclose(counts / 2, [200, 100, 40], rtol=0.2)
    light, heavy = rain_scene(density=[50, 30, 10]), rain_scene(density=[200, 100, 40])
    for level in LEVELS:
        few, many = drops_at(light, 17)[level], drops_at(heavy, 17)[level]
        common, a, b = np.intersect1d(few.ids, many.ids, return_indices=True)
        assert len(common) == len(few.ids) and len(many.ids) > 2 * len(few.ids)
        assert np.allclose(few.heads[a], many.heads[b])


def splash_lives(scene, frames):
    """Splash id → [(frame, life, impact point, L0 scale)] over `frames`."""
    history = {}
    for t in frames:
        splashes = splash_states(*layer_model(scene, t))
        for identity, life, centre, scale in zip(splashes.ids, splashes.life, splashes.centres, splashes.scale):
            history.setdefault(int(identity), []).append((t, int(life), centre, scale))
    return history


def test_splashes_live_seven_frames_then_die_a_random_time():
    scene = rain_scene(splashes=10)
    history = splash_lives(scene, range(120))
    assert {life for frames in history.values() for _, life, _, _ in frames} == set(range(1, 8))
    complete = [h for h in history.values() if h[0][0] > 0 and h[-1][0] < 119]
    assert len(complete) > 50
    for frames in complete:
        assert [life for _, life, _, _ in frames] == [1, 2, 3, 4, 5, 6, 7]
        assert [t for t, _, _, _ in frames] == list(range(frames[0][0], frames[0][0] + 7))
    starts = {}
    for identity, frames in history.items():
        starts.setdefault(identity >> 32, []).append(frames[0][0] - frames[0][1] + 1)
    dead = np.concatenate([np.diff(sorted(s)) - 7 for s in starts.values() if len(s) > 2])
    assert dead.min() >= 0 and len(np.unique(dead)) > 10


def subpaths(path: Path) -> list[np.ndarray]:
    """Each subpath's vertices."""
    starts = np.flatnonzero(path.codes == MOVE)
    return np.split(path.vertices, starts[1:]) if len(starts) else []


def splash_marks(frame, centre, reach):
    """(hitting tails ending at `centre`, crown teardrops lying within `reach` of it) drawn."""
    tails = subpaths(frame.root.find("heavy-rain/splashes/tails"))
    drops = subpaths(frame.root.find("heavy-rain/splashes/drops"))
    hits = sum(np.allclose(tail[-1], centre) for tail in tails)
    crown = sum(np.all(np.linalg.norm(drop - centre, axis=1) < reach) for drop in drops)
    return hits, crown


def test_a_splash_draws_the_bare_hitting_drop_then_six_frames_of_crown():
    """Frame by frame on the display list: the frame before a splash shows none of it, its
    first frame only the hitting drop's tail into the impact point, the next six frames the
    six crown drops (no tail), and the frame after nothing."""
    scene = rain_scene(splashes=4, frames=200)
    history = splash_lives(scene, range(200))
    size = layer_model(scene, 0)[0].splash_size
    reach = 2.5 * size
    centres = {identity: frames[0][2] for identity, frames in history.items()}
    checked = 0
    for identity, frames in history.items():
        first, last = frames[0][0], frames[-1][0]
        if first == 0 or last == 199:
            continue
        centre = frames[0][2]
        # Only splashes no other splash comes near while this one lives.
        neighbours = {other for t in range(first - 1, last + 2) for other in history if other != identity
                      and any(f == t for f, _, _, _ in history[other])}
        if any(np.linalg.norm(centres[other] - centre) < 2.5 * reach for other in neighbours):
            continue
        sequence = [splash_marks(scene.frame(t), centre, reach) for t in range(first - 1, last + 2)]
        assert sequence == [(0, 0), (1, 0)] + [(0, 6)] * 6 + [(0, 0)], identity
        checked += 1
        if checked == 4:
            break
    assert checked == 4


def test_splash_vectors_follow_the_sine_law_and_are_drawn():
    scene = rain_scene(splashes=10)
    lengths = {}
    for t in range(40, 60):
        params, ctx = layer_model(scene, t)
        splashes = splash_states(params, ctx)
        _, _, vector_lengths = splash_vectors(params, ctx, splashes)
        for identity, life, values in zip(splashes.ids, splashes.life, vector_lengths):
            lengths.setdefault(int(identity), {})[int(life)] = values
        frame = scene.frame(t)
        drawn = frame.root.find("heavy-rain/splashes/drops")
        assert np.count_nonzero(drawn.codes == MOVE) == 6 * np.count_nonzero(splashes.life > 1)
        tails = frame.root.find("heavy-rain/splashes/tails")
        assert np.count_nonzero(tails.codes == MOVE) == np.count_nonzero(splashes.life == 1)
    full = [v for v in lengths.values() if len(v) == 7]
    assert len(full) > 5
    for life in full:
        assert np.all(life[1] == 0)
        peak = life[4] / np.sin(3.5 * np.pi / 6)
        for k in range(1, 7):
            assert np.allclose(life[k + 1], peak * np.sin((k - 0.5) * np.pi / 6), atol=1e-9)
            assert np.all(life[k + 1] > 0.18 * layer_model(scene, 40)[0].splash_size * 0.5)


def test_aliasing_measures_stay_below_their_bounds():
    for params in ({}, {"density": [3000, 3000, 3000]}, {"mood": "miserable"}):
        scene = rain_scene(**params)
        far = [drops_at(scene, t) for t in range(0, 40 * 997, 997)]
        near = [drops_at(scene, t) for t in range(96)]
        crossing = layer_model(scene, 0)[0].crossing
        for level, share in zip(LEVELS, (0.25, 0.5, 1.0)):
            centres = [(d[level].heads + d[level].tails) / 2 for d in far]
            assert pattern_score(centres, WIDTH, HEIGHT) < PATTERN_BOUND, (params, level)
            speed = HEIGHT / crossing * share * np.cos(0.25)
            assert repeat_score([d[level].heads for d in near], WIDTH, HEIGHT, speed) < REPEAT_BOUND, (params, level)


def test_aliasing_measures_catch_a_shared_lattice():
    """Control: the same controller with one period for every track scores far above the bounds."""
    xs = np.arange(0, WIDTH, 4.0)
    ids = np.arange(len(xs))
    period = np.full(len(ids), 107.5)

    def lattice_frame(t, phase):
        slots = slide(ids, period, phase, 25.0 * t, np.zeros(len(ids)), np.full(len(ids), HEIGHT), 0.3, 0.0, Seeds(2))
        return np.stack([xs[slots.track], slots.along], axis=1)

    aligned = np.zeros(len(ids))
    assert pattern_score([lattice_frame(t, aligned) for t in range(0, 280, 7)], WIDTH, HEIGHT) > 20
    shifted = Seeds(1).uniform(ids) * period
    assert pattern_score([lattice_frame(t, shifted) for t in range(0, 280, 7)], WIDTH, HEIGHT) > PATTERN_BOUND
    assert repeat_score([lattice_frame(t, shifted) for t in range(96)], WIDTH, HEIGHT, 25.0) > 2 * REPEAT_BOUND


@settings(max_examples=15)
@given(angle=st.floats(-1.2, 1.2), crossing=st.floats(2, 96),
       density=st.lists(st.floats(0, 800), min_size=3, max_size=3), frame=st.integers(0, 5000))
def test_any_valid_parameters_give_finite_geometry(angle, crossing, density, frame):
    scene = rain_scene(angle=angle, crossing=crossing, density=density, frames=1)
    params, ctx = layer_model(scene, frame)
    segments = drop_segments(params, ctx)
    for level, share in zip(LEVELS, (0.35, 0.55, 1.0)):
        drops = segments[level]
        assert np.all(np.isfinite(drops.heads))
        assert np.allclose(np.linalg.norm(drops.heads - drops.tails, axis=1), share * 1.1 * HEIGHT / 6)
    assert all(np.all(np.isfinite(p.vertices)) for p in nodes(scene.frame(frame).root, Path))


@pytest.mark.parametrize("params", [
    {"density": [1, 2]}, {"density": [1, 2, -3]}, {"density": [1, 2, 3, 4]}, {"angle": 1.5},
    {"crossing": 1}, {"crossing": 0}, {"mood": "grim"}, {"ground": [300, 200]}, {"ground": [1, 2, 3]},
    {"splashes": -1}, {"length": 0}, {"width": -2}, {"splash_size": 0}, {"perspective": 0},
    {"color": "#12"}, {"far_color": "rain"}, {"angle": "steep"}, {"crossing": {"keys": [[0, 6], [9, 1]]}},
    {"wind": 0.2}, {"front_angle": 1.3}, {"back_crossing": 1}, {"middle_crossing": 400}, {"middle_angle": [0.1]},
    {"mood": {"keys": [[0, "normal"], [9, "violent"]]}},
])
def test_bad_parameters_raise_param_error(params):
    with pytest.raises(ParamError) as error:
        rain_scene().add("heavy-rain", name="other", **params)
    assert error.value.key.startswith("layer[1].params")


def test_the_mood_and_the_frame_give_the_declared_defaults_and_given_values_win():
    ctx = FrameContext(index=0, fps=24, width=WIDTH, height=HEIGHT, seeds=Seeds(1))
    for mood, expected in {"miserable": (0.04, 12.0), "normal": (0.18, 6.0), "violent": (0.55, 4.0)}.items():
        resolved = resolve_defaults(HeavyRainParams(mood=mood), ctx)
        assert (resolved.angle, resolved.crossing) == expected
    resolved = resolve_defaults(HeavyRainParams(mood="violent", crossing=8.0, ground=(100.0, 300.0)), ctx)
    assert (resolved.angle, resolved.crossing, resolved.ground) == (0.55, 8.0, (100.0, 300.0))
    assert (resolved.length, resolved.width, resolved.splash_size) == (1.1 * HEIGHT / 6, 0.003 * HEIGHT,
                                                                       0.035 * HEIGHT)
    assert resolved.area is None and resolved.top is None        # world space only
    assert resolve_defaults(HeavyRainParams(), ctx).ground == (0.8 * HEIGHT, 0.98 * HEIGHT)
