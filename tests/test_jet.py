"""The water jet's rules (docs/models.md, section jet) measured on the display list."""

import numpy as np
import pytest

import vecfx
from vecfx.display import MOVE
from vecfx.effects import ParamError

from helpers import assert_deterministic

WIDTH, HEIGHT = 500, 400


def jet_scene(seed=7, width=WIDTH, height=HEIGHT, frames=60, debug=True, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#8fbfe0")
    scene.add("jet", debug=debug, **params)
    return scene


def part(frame, name):
    return frame.root.find(f"jet/{name}")


def skeleton(frame):
    return np.asarray(part(frame, "debug").find("skeleton-samples").centers)


def arc_position(points, line):
    """Arc-length position (in samples) of each point's projection onto the polyline."""
    a, b = line[:-1], line[1:]
    d = b - a
    u = np.clip(np.einsum("pkd,kd->pk", points[:, None] - a[None], d) / np.einsum("kd,kd->k", d, d), 0, 1)
    nearest = a[None] + u[..., None] * d[None]
    k = np.argmin(np.linalg.norm(nearest - points[:, None], axis=-1), axis=1)
    return k + u[np.arange(len(points)), k]


def subpath_ends(path):
    """(S, 2, 2) first and last vertex of each subpath."""
    starts = np.flatnonzero(path.codes == MOVE)
    ends = np.r_[starts[1:], len(path.codes)] - 1
    return np.stack([path.vertices[starts], path.vertices[ends]], axis=1)


def wave_ends(frame):
    return np.concatenate([subpath_ends(p) for p in part(frame, "waves").children if p.name.startswith("wave-lines")])


def drop_heads(frame):
    return np.concatenate([p.vertices[p.codes == MOVE] for p in part(frame, "drops").children])


def test_width_grows_from_nozzle_to_end():
    frame = jet_scene(gaps=0.0).frame(10)
    ends = wave_ends(frame)
    where = arc_position(ends.mean(axis=1), skeleton(frame))
    width = np.linalg.norm(ends[:, 0] - ends[:, 1], axis=-1)
    order = np.argsort(where)
    inner = order[(where[order] > 14) & (where[order] < 145)]
    assert len(inner) >= 8
    assert np.all(np.diff(width[inner]) > 0)
    assert width[inner[-1]] > 2 * width[inner[0]]


def test_more_drops_in_the_far_half():
    scene = jet_scene()
    near = far = 0
    for t in (0, 7, 19, 33):
        frame = scene.frame(t)
        line = skeleton(frame)
        where = arc_position(drop_heads(frame), line) / (len(line) - 1)
        near += int(np.sum(where < 0.5))
        far += int(np.sum(where >= 0.5))
    assert far > 2.5 * near > 0


@pytest.mark.parametrize("speed", [1.0, 2.0, 5.0])
def test_waves_advance_speed_per_frame(speed):
    scene = jet_scene(speed=speed)
    steps = []
    for t in (5, 21):
        before, after = scene.frame(t), scene.frame(t + 1)
        line = skeleton(before)
        p0 = np.sort(arc_position(wave_ends(before).mean(axis=1), line))
        p1 = np.sort(arc_position(wave_ends(after).mean(axis=1), line))
        for p in p0[(p0 > 3) & (p0 < len(line) - 20)]:
            steps.append(p1[np.argmin(np.abs(p1 - p - speed))] - p)
    assert len(steps) > 10
    np.testing.assert_allclose(steps, speed, atol=0.05)


def test_sweeping_points_blend_toward_skeleton_end():
    start = [[40, 330], [200, 120], [420, 200]]
    end = [[40, 330], [260, 80], [470, 120]]
    scene = jet_scene(points=start, skeleton_end=end, frames=11)
    first, last = skeleton(scene.frame(0)), skeleton(scene.frame(10))
    np.testing.assert_allclose(first[-1], start[-1], atol=1e-6)
    np.testing.assert_allclose(last[-1], end[-1], atol=1e-6)


def test_deterministic_with_random_access_and_seeds_differ():
    assert_deterministic(lambda **seed: jet_scene(direction={"keys": [[0, 30.0], [20, 60.0]]}, **seed), 11,
                         others=range(11), seeds=(4, 5))


@pytest.mark.parametrize("bad", [dict(speed=8.0), dict(wavelength=1), dict(drop_width=0.0),
                                 dict(skeleton_end=[[0, 0], [1, 1]]), dict(direction="up"),
                                 dict(points=[[0, 0], [1, 1]], skeleton_end=[[0, 0], [1, 1], [2, 2]])])
def test_invalid_parameters_are_rejected(bad):
    with pytest.raises(ParamError):
        jet_scene(**bad)

