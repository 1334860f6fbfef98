"""Shimmer rules (docs/models.md, section shimmer) measured on the display list."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import vecfx
from vecfx.control import Seeds
from vecfx.display import MOVE
from vecfx.effects import ParamError
from vecfx.effects.shimmer import cel_at, mix_lengths

WIDTH, HEIGHT = 500, 400


def scene_with(seed=7, width=WIDTH, height=HEIGHT, frames=200, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#2d6a93")
    scene.add("shimmer", **params)
    return scene


def cels(frame):
    return frame.root.find("shimmer/cel-a"), frame.root.find("shimmer/cel-b")


def test_opacities_sum_to_one_and_dissolves_last_within_mix():
    low, high = 3, 8
    scene = scene_with(mix=(low, high))
    marks, durations, previous, start = [], [], None, 0
    for t in range(120):
        a, b = cels(scene.frame(t))
        assert a.opacity + b.opacity == pytest.approx(1.0)
        name = b.children[0].name
        if previous is not None and name != previous:
            durations.append(t - start)
            start = t
            # The incoming cel becomes the outgoing one: no jump in what is shown.
            assert cels(scene.frame(t))[0].children[0].name == previous
            assert cels(scene.frame(t))[0].opacity == 1.0
        previous = name
        marks.append(b.opacity)
    durations = durations[1:]
    assert len(durations) > 12
    assert min(durations) >= low and max(durations) <= high
    assert len(set(durations)) > 2
    # Opacity rises linearly inside a dissolve.
    steps = np.diff(marks)
    assert np.all((steps > 0) | (np.array(marks[1:]) == 0))


def test_cel_timing_is_random_access_and_matches_the_cumulative_sum():
    seeds = Seeds(3).child("x")
    lengths = mix_lengths(seeds, 2, 10, np.arange(400))
    assert lengths.min() >= 2 and lengths.max() <= 10 and len(set(lengths.tolist())) == 9
    bounds = np.concatenate([[0], np.cumsum(lengths)])
    for frame in (0, 1, 5, 47, 48, 49, 311, 1000):
        cel, w = cel_at(seeds, 2, 10, frame)
        assert bounds[cel] <= frame < bounds[cel + 1]
        assert w == pytest.approx((frame - bounds[cel]) / lengths[cel])


def test_perspective_spacing_grows_toward_the_viewer():
    frame = scene_with(vertical="perspective", area=[0, 100, 500, 400], density=1.5).frame(4)
    path = cels(frame)[0].children[0]
    starts = np.flatnonzero(path.codes == MOVE)
    ends = np.r_[starts[1:], len(path.codes)]
    ys = np.array([path.vertices[a:b, 1].mean() for a, b in zip(starts, ends)])
    lengths = np.array([np.ptp(path.vertices[a:b, 0]) for a, b in zip(starts, ends)])
    far, near = ys < 175, ys > 325
    # Fewer marks per row band near the viewer (wider spacing), and larger ones.
    assert far.sum() > 3 * near.sum() > 0
    assert lengths[near].mean() > 2 * lengths[far].mean()
    uniform = scene_with(vertical="uniform", area=[0, 100, 500, 400], density=6.0).frame(4)
    path = cels(uniform)[0].children[0]
    ys = path.vertices[path.codes == MOVE, 1]
    assert 0.7 < (ys < 175).sum() / max(1, (ys > 325).sum()) < 1.4


@pytest.mark.parametrize("kind", ["stylish", "stylish-ripple", "realistic"])
def test_every_kind_draws_marks_inside_the_area(kind):
    frame = scene_with(kind=kind, area=[50, 200, 450, 380]).frame(7)
    for cel in cels(frame):
        v = cel.children[0].vertices
        assert len(v) > 100
        assert v[:, 1].min() > 150 and v[:, 1].max() < 400


@pytest.mark.parametrize("bad", [dict(kind="sparkle"), dict(area=[0, 0, 10]), dict(area=[10, 0, 0, 10]),
                                 dict(mix=(0, 4)), dict(mix=(2.2, 2.8)), dict(mix=(5, 3)), dict(vertical="log"),
                                 dict(far_scale=0.0)])
def test_invalid_parameters_are_rejected(bad):
    with pytest.raises(ParamError):
        scene_with(**bad)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(["stylish", "stylish-ripple", "realistic"]), density=st.floats(0, 5),
       jitter=st.floats(0, 0.95), far=st.floats(0.02, 1), low=st.integers(1, 20), span=st.integers(0, 20),
       t=st.integers(0, 2000))
def test_any_parameters_give_a_finite_frame(kind, density, jitter, far, low, span, t):
    frame = scene_with(kind=kind, density=density, length_jitter=jitter, far_scale=far, mix=(low, low + span),
                       width=200, height=160, frames=3000).frame(t)
    a, b = cels(frame)
    assert a.opacity + b.opacity == pytest.approx(1.0)
    for node in frame.root.walk():
        if hasattr(node, "vertices"):
            assert np.all(np.isfinite(node.vertices))
