"""The river's rules (docs/models.md, section river) measured on the display list."""

import warnings

import numpy as np
import pytest

from vecfx.display import CUBIC, MOVE
from vecfx.effects import ParamError
from vecfx.geometry import resample_polyline, sample_beziers
from vecfx.render import frame_to_json

from helpers import assert_renderers_agree

WIDTH, HEIGHT = 500, 400          # effect_scene's frame


def part(frame, name, layer="river"):
    return frame.root.find(f"{layer}/{name}")


def beziers_of(path):
    """(K, 4, 2) segments of a single-subpath Bézier Path."""
    v = path.vertices
    assert path.codes[0] == MOVE and np.all(path.codes[1:len(v) - (path.codes[-1] == 3)] == CUBIC)
    count = (len(v) - 1 - (path.codes[-1] == 3)) // 3
    return np.stack([np.stack([v[3 * k], v[3 * k + 1], v[3 * k + 2], v[3 * k + 3]]) for k in range(count)])


def arc_samples(path, count):
    return resample_polyline(sample_beziers(beziers_of(path), 64), count)


def waves(frame, layer="river"):
    return {p.name: p for p in part(frame, "horizontal-waves", layer).children}


def bank_arc_position(point, bank_path_vertices):
    segments = [bank_path_vertices[3 * k:3 * k + 4] for k in range(len(bank_path_vertices) // 3)]
    dense = sample_beziers(np.stack(segments), 200)
    lengths = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    nearest = np.argmin(np.linalg.norm(dense - point, axis=1))
    return lengths[nearest], lengths[-1]


def test_banks_are_identical_in_every_frame(effect_scene):
    scene = effect_scene("river")
    reference = frame_to_json(scene.frame(0))["root"]["children"][0]["children"][:2]
    for t in (1, 7, 33, 59):
        assert frame_to_json(scene.frame(t))["root"]["children"][0]["children"][:2] == reference


@pytest.mark.parametrize("speed", [0.5, 0.8, 2.0])
def test_waves_advance_speed_samples_per_frame(speed, effect_scene):
    samples = 240
    scene = effect_scene("river", speed=speed, samples=samples)
    bank = part(scene.frame(0), "banks").children[0]
    left_vertices = bank.vertices[:np.flatnonzero(bank.codes == MOVE)[1]]
    measured = []
    for t in (5, 20):
        now, later = waves(scene.frame(t)), waves(scene.frame(t + 1))
        for name in set(now) & set(later):
            s0, total = bank_arc_position(now[name].vertices[0], left_vertices)
            s1, _ = bank_arc_position(later[name].vertices[0], left_vertices)
            measured.append((s1 - s0) / (total / (samples - 1)))
    assert np.median(measured) == pytest.approx(speed, rel=0.03)
    assert np.all(np.array(measured) > 0)


def test_waves_keep_their_shape_while_they_travel(effect_scene):
    scene = effect_scene("river", wobble=0.0)
    now, later = waves(scene.frame(10)), waves(scene.frame(11))
    name = sorted(set(now) & set(later), key=lambda n: int(n.split("-")[1]))[5]
    def inner_offsets(path):
        controls = path.vertices[[0, 3, 6, 9]]
        chord = controls[3] - controls[0]
        normal = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord) ** 2
        return (controls[1:3] - controls[0]) @ normal
    np.testing.assert_allclose(inner_offsets(now[name]), inner_offsets(later[name]), atol=0.01)


def _front_anchors(cap):
    anchors = cap.vertices[[0] + list(range(3, len(cap.vertices) - 1, 3))]
    return anchors[len(anchors) // 2:]


def cap_front_moves(scene, frames, layer="river", tolerance=0.0):
    """(points moving against the flow, points measured) for every cap-front anchor of every
    cap seen in two consecutive frames; the flow is the cap's own wave's displacement."""
    against = total = 0
    previous = scene.frame(frames[0])
    for t in frames[1:]:
        current = scene.frame(t)
        before, after = waves(previous, layer), waves(current, layer)
        caps_before = {c.name: c for c in part(previous, "caps", layer).children}
        for cap in part(current, "caps", layer).children:
            wave = "wave-" + cap.name.split("-")[1]
            if cap.name not in caps_before or wave not in before or wave not in after:
                continue
            flow = (after[wave].vertices[[0, -1]] - before[wave].vertices[[0, -1]]).mean(axis=0)
            flow /= np.linalg.norm(flow)
            moves = (_front_anchors(cap) - _front_anchors(caps_before[cap.name])) @ flow
            against += int(np.sum(moves < -tolerance))
            total += len(moves)
        previous = current
    return against, total


@pytest.mark.parametrize("seed, speed, cap_front", [(7, 0.8, (0.25, 0.55)), (3, 0.3, (0.25, 0.55)),
                                                    (11, 2.5, (0.1, 0.9))])
def test_cap_fronts_never_move_against_the_flow(seed, speed, cap_front, effect_scene):
    scene = effect_scene("river", seed=seed, speed=speed, cap_front=cap_front, frames=80)
    against, total = cap_front_moves(scene, range(60))
    assert total > 500
    assert against / total == 0


def test_vertical_wave_ends_lie_within_vertical_length_of_the_gap(effect_scene):
    low, high = 0.75, 0.90
    scene = effect_scene("river", vertical_length=(low, high), wave_samples=10, vertical_density=1.0, wobble=0.0)
    frame = scene.frame(12)
    lines = part(frame, "vertical-waves").children[0]
    starts_at = np.flatnonzero(lines.codes == MOVE)
    starts = lines.vertices[starts_at]
    ends = lines.vertices[np.r_[starts_at[1:], len(lines.vertices)] - 1]
    ordered = sorted(waves(frame).values(), key=lambda p: -int(p.name.split("-")[1]))  # upstream first
    full = [p for p in ordered if p.stroke.paint.a >= 0.999]
    samples = {p.name: arc_samples(p, 10) for p in ordered}
    ratios = []
    for wave, following in zip(ordered[:-1], ordered[1:]):
        if wave not in full or following not in full:
            continue
        these, nexts = samples[wave.name], samples[following.name]
        for j in range(1, 9):
            distance = np.linalg.norm(starts - these[j], axis=1)
            k = int(np.argmin(distance))
            if distance[k] > 0.5:
                continue
            ratios.append(np.linalg.norm(ends[k] - starts[k]) / np.linalg.norm(nexts[j] - these[j]))
    assert len(ratios) > 60
    assert low - 0.01 <= min(ratios) and max(ratios) <= high + 0.01


def test_waves_enter_and_leave_without_popping(effect_scene):
    speed, wavelength = 0.8, 12
    river = dict(speed=speed, wavelength=wavelength, left_bank=[[100, 100], [200, 150], [300, 300]],
                 right_bank=[[200, 80], [300, 140], [420, 260]])
    scene = effect_scene("river", **river)
    step = speed / wavelength + 1e-6

    def alphas(t):
        return {name: path.stroke.paint.a for name, path in waves(scene.frame(t)).items()}

    previous = alphas(0)
    for t in range(1, 40):
        current = alphas(t)
        for name, alpha in current.items():
            assert abs(alpha - previous.get(name, 0.0)) <= step, (t, name)
        for name in set(previous) - set(current):
            assert previous[name] <= step
        previous = current


def left_bank_vertices(frame):
    bank = part(frame, "banks").children[0]
    return bank.vertices[:np.flatnonzero(bank.codes == MOVE)[1]]


def test_a_shut_sluice_dries_the_river_from_the_source_down(effect_scene):
    """The gate shuts at frame 10: the water's upstream edge then travels downstream at the
    flow speed, no wave is upstream of it, and the last water leaves the frame."""
    samples, speed = 240, 2.0
    scene = effect_scene("river", samples=samples, speed=speed, flow={"keys": [[0, 1.0], [10, 0.0]]}, frames=150)
    bank = left_bank_vertices(scene.frame(0))
    edges = []
    for t in range(20, 30):
        frame = scene.frame(t)
        edge, total = bank_arc_position(part(frame, "water").children[0].vertices[0], bank)
        spacing = total / (samples - 1)
        edges.append(edge / spacing)
        for wave in waves(frame).values():
            assert bank_arc_position(wave.vertices[0], bank)[0] / spacing > edges[-1] - 0.5, (t, wave.name)
    assert np.all(np.diff(edges) > 0.5 * speed)
    assert (edges[-1] - edges[0]) / (len(edges) - 1) == pytest.approx(speed, rel=0.03)
    assert edges[0] == pytest.approx(speed * (20 - 10), abs=1.0)
    gone = scene.frame(10 + int(samples / speed) + 12)
    assert part(gone, "water").children == () and waves(gone) == {}


def test_an_opening_sluice_sends_its_first_water_downstream_at_the_flow_speed(effect_scene):
    samples, speed = 240, 2.0
    scene = effect_scene("river", samples=samples, speed=speed, flow={"keys": [[0, 0.0], [10, 1.0]], "easing": "step"})
    bank = left_bank_vertices(scene.frame(0))
    assert part(scene.frame(9), "water").children == ()
    dense = sample_beziers(np.stack([bank[3 * k:3 * k + 4] for k in range(len(bank) // 3)]), 200)
    along = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    fronts = []
    for t in range(20, 26):
        anchors = part(scene.frame(t), "water").children[0].vertices[::3]
        distance = np.linalg.norm(anchors[:, None] - dense[None], axis=-1)
        on_bank = distance.min(axis=1) < 0.5
        fronts.append(along[distance[on_bank].argmin(axis=1)].max())   # the water's farthest reach down the bank
    fronts = np.array(fronts) / (along[-1] / (samples - 1))
    assert np.all(np.diff(fronts) > 0.5 * speed)
    assert (fronts[-1] - fronts[0]) / (len(fronts) - 1) == pytest.approx(speed, rel=0.05)
    assert fronts[0] == pytest.approx(speed * (20 - 10), abs=1.0)


def test_a_keyed_speed_moves_waves_by_each_frames_speed(effect_scene):
    """Travel is the sum of each frame's speed: a river slowing down never runs backwards."""
    samples, keys = 240, [[0, 3.0], [30, 0.2]]
    scene = effect_scene("river", samples=samples, speed={"keys": keys})
    bank = left_bank_vertices(scene.frame(0))
    dense = sample_beziers(np.stack([bank[3 * k:3 * k + 4] for k in range(len(bank) // 3)]), 4000)
    along = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    spacing = along[-1] / (samples - 1)

    def position(point):
        return along[np.argmin(np.linalg.norm(dense - point, axis=1))] / spacing

    for t in (5, 15, 25, 29):
        now, later = waves(scene.frame(t)), waves(scene.frame(t + 1))
        moves = [position(later[n].vertices[0]) - position(now[n].vertices[0]) for n in set(now) & set(later)]
        expected = 3.0 + (0.2 - 3.0) * t / 30
        assert np.median(moves) == pytest.approx(expected, rel=0.05, abs=0.02), t
        assert min(moves) > 0


def own_against_rival(scene, frames):
    """Per wave seen in two consecutive frames: the mean distance of its line to its own line
    a frame earlier, over that to the nearest other wave's line then (>= 1: the eye pairs it
    with another wave, and the motion reads backwards)."""
    from scipy.spatial import cKDTree

    ratios = []
    for t in frames:
        before, after = waves(scene.frame(t)), waves(scene.frame(t + 1))
        trees = {n: cKDTree(arc_samples(p, 48)) for n, p in before.items() if p.stroke.paint.a > 0.999}
        for name, path in after.items():
            if name in trees and path.stroke.paint.a > 0.999:
                points = arc_samples(path, 48)
                rival = min(tree.query(points)[0].mean() for other, tree in trees.items() if other != name)
                ratios.append(trees[name].query(points)[0].mean() / rival)
    return np.array(ratios)


def test_the_readable_travel_is_where_no_wave_pairs_with_another(effect_scene):
    from vecfx.effects.river import READABLE_TRAVEL

    wide = dict(jitter=0.3, wobble=1.0, left_bank=[[100, -20], [60, 200], [120, 420]],
                right_bank=[[420, -20], [380, 200], [460, 420]])
    worst = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for share in (READABLE_TRAVEL, 0.3):
            worst[share] = max(own_against_rival(effect_scene("river", seed=seed, speed=share * 12, **options),
                                                 range(5, 26, 4)).max()
                               for seed in (1, 2) for options in ({}, wide))
    assert worst[READABLE_TRAVEL] < 0.95
    assert worst[0.3] > 1.0


def test_speed_warns_past_a_quarter_of_the_wavelength_and_stops_at_a_third(effect_scene):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        effect_scene("river", wavelength=12, speed=-3.0)
    with pytest.warns(UserWarning, match="backwards"):
        effect_scene("river", wavelength=12, speed=3.5)
    with pytest.warns(UserWarning, match="backwards"):
        effect_scene("river", wavelength=12, speed={"keys": [[0, 4.0], [10, 1.0]]})
    for speed in (4.1, -4.5, {"keys": [[0, 1.0], [10, 5.0]]}):
        with pytest.raises(ParamError, match="wavelength / 3"):
            effect_scene("river", wavelength=12, speed=speed)


def test_gradient_style_shades_bands_and_omits_vertical_waves(effect_scene):
    frame = effect_scene("river", style="gradient").frame(4)
    assert part(frame, "vertical-waves").children == ()
    bands = [p for p in part(frame, "water").children if p.name.startswith("band-")]
    assert len(bands) > 10 and all(type(b.fill).__name__ == "LinearGradient" for b in bands)


def test_defaults_scale_with_the_frame(effect_scene):
    small, large = effect_scene("river").frame(10), effect_scene("river", frame_size=(1920, 1080)).frame(10)
    assert len(waves(small)) == len(waves(large))
    small_width = part(small, "horizontal-waves").children[3].stroke.width
    large_width = part(large, "horizontal-waves").children[3].stroke.width
    assert large_width / small_width == pytest.approx(1080 / 400, rel=0.05)


def test_gradient_style_agrees_across_renderers_and_keeps_its_look(effect_scene, golden):
    """The default (plain) style is checked by test_contract; the gradient bands are not."""
    assert_renderers_agree(effect_scene("river", style="gradient").frame(10))
    golden("river_gradient", effect_scene("river", frame_size=(160, 128), style="gradient").frame(10))


@pytest.mark.slow
def test_two_processes_with_different_hash_seeds_write_identical_files(tmp_path):
    import os
    import subprocess
    import sys

    folders = []
    for seed in ("0", "12345"):
        out = tmp_path / seed
        environment = {**os.environ, "PYTHONHASHSEED": seed}
        subprocess.run([sys.executable, "-m", "vecfx.cli", "render", "--effect", "river", "--frames", "7:9",
                        "--format", "png,svg,pdf,json", "--out", str(out), "--quiet"], env=environment, check=True)
        folders.append(out)
    names = sorted(os.listdir(folders[0]))
    assert len(names) == 9 and "manifest.json" in names
    for name in names:
        assert (folders[0] / name).read_bytes() == (folders[1] / name).read_bytes(), name
