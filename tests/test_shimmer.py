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
GUIDES = 12          # guiding points along every mark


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


def walk_from_zero(seeds, low, high, until):
    """Dissolve starts found the long way: every length summed from frame 0."""
    starts = [0]
    while starts[-1] <= until:
        starts.append(starts[-1] + int(mix_lengths(seeds, low, high, starts[-1])))
    return np.array(starts)


@pytest.mark.parametrize("low, high", [(2, 10), (3, 8), (9, 10), (1, 2), (4, 4)])
def test_cel_timing_is_random_access_and_matches_the_walk_from_frame_zero(low, high):
    seeds = Seeds(3).child("x")
    starts = walk_from_zero(seeds, low, high, 6000)
    for frame in (0, 1, 5, 47, 48, 49, 311, 1000, 4999, 5000, 5001, 5997):
        start, end, w = cel_at(seeds, low, high, frame)
        index = np.searchsorted(starts, frame, side="right") - 1
        assert (start, end) == (starts[index], starts[index + 1])
        assert w == pytest.approx((frame - start) / (starts[index + 1] - start))


def test_mix_lengths_are_independent_and_cover_the_range():
    """No hidden rhythm: any four dissolves in a row may last anything from 8 to 40 frames."""
    lengths = np.diff(walk_from_zero(Seeds(3).child("x"), 2, 10, 20000))
    counts = np.bincount(lengths, minlength=11)[2:]
    assert counts.min() > 0.8 * len(lengths) / 9                          # uniform over 2..10
    assert abs(np.corrcoef(lengths[:-1], lengths[1:])[0, 1]) < 0.05      # neighbours independent
    for offset in range(4):
        sums = lengths[offset:offset + 4 * 400].reshape(-1, 4).sum(axis=1)
        assert len(set(sums.tolist())) > 15 and np.std(sums) > 3


def test_dissolves_over_a_long_shot_have_no_fixed_block_sum():
    """Measured on the frames: when cel-b changes, a new dissolve has begun."""
    scene = scene_with(width=120, height=96, frames=700, density=0.3)
    changes, previous = [], None
    for t in range(700):
        name = cels(scene.frame(t))[1].children[0].name
        if name != previous:
            changes.append(t)
        previous = name
    durations = np.diff(changes)
    assert set(durations.tolist()) == set(range(2, 11))
    for offset in range(4):
        blocks = durations[offset:offset + 4 * (len(durations) // 4 - 1)].reshape(-1, 4).sum(axis=1)
        assert len(set(blocks.tolist())) > 5


def mark_widths(path):
    """(M, G) outline widths of a cel's marks at their guides: an open stroke's outline runs up
    its upper side (G anchors), round the end cap to the lower side, and back."""
    starts = np.flatnonzero(path.codes == MOVE)
    widths = []
    for begin, end in zip(starts, np.r_[starts[1:], len(path.codes)]):
        anchors = path.vertices[begin:end][:-1][::3]
        upper, lower = anchors[:GUIDES], anchors[GUIDES + 1:2 * GUIDES + 1][::-1]
        widths.append(np.linalg.norm(upper - lower, axis=1))
    return np.array(widths)


@pytest.mark.parametrize("kind", ["stylish", "stylish-ripple", "realistic"])
def test_every_mark_tapers_to_a_point_as_the_stylish_leaf_does(kind):
    """sin(pi s) at 12 guides: 0 at the tips, 0.28 of the widest one guide in, 0.55 two in."""
    widths = np.concatenate([mark_widths(cel.children[0]) for t in (0, 5, 9)
                             for cel in cels(scene_with(kind=kind).frame(t))])
    assert len(widths) > 500
    widest = widths.max(axis=1)
    assert np.all(widths[:, [0, -1]] < 1e-9 * widest[:, None] + 1e-9)
    assert np.all(np.maximum(widths[:, 1], widths[:, -2]) <= 0.29 * widest)
    assert np.all(np.maximum(widths[:, 2], widths[:, -3]) <= 0.56 * widest)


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
