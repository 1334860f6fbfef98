"""Ripple rules (docs/models.md, section ripples) measured on the display list."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import vecfx
from vecfx.display import MOVE
from vecfx.effects import ParamError
from vecfx.geometry import polygon_area, sample_beziers

from helpers import assert_deterministic

WIDTH, HEIGHT = 500, 400
TOP_VIEW = dict(center=[250, 200], object_radius=20.0, max_radius=260.0, count=6, perspective=1.0, pole_height=0.0)


def scene_with(seed=7, width=WIDTH, height=HEIGHT, frames=60, debug=False, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#3f6f8e")
    scene.add("ripples", debug=debug, **params)
    return scene


def ripples(frame):
    return {g.name: g.children[0] for g in frame.root.find("ripples/ripples").children}


def radii(frame):
    """Skeleton radius per ripple (top view: distance of skeleton points from the centre)."""
    result = {}
    for dots in frame.root.find("ripples/debug").children:
        name = "ripple-" + dots.name.split("-")[1]
        result[name] = float(np.median(np.linalg.norm(dots.centers - [250, 200], axis=-1)))
    return result


def subpaths(path):
    starts = np.flatnonzero(path.codes == MOVE)
    return [(path.vertices[a:b], path.codes[a:b]) for a, b in zip(starts, np.r_[starts[1:], len(path.codes)])]


def filled_area(path):
    """Nonzero-fill area of the outline subpaths (rings: outer minus inner)."""
    total = 0.0
    for vertices, codes in subpaths(path):
        body = vertices[1:-1] if codes[-1] == 3 else vertices[1:]
        segments = np.stack([np.concatenate([vertices[:1], body])[3 * k:3 * k + 4] for k in range(len(body) // 3)])
        total += polygon_area(sample_beziers(segments, 8))
    return abs(total)


def test_group_names():
    frame = scene_with().frame(7)
    assert all(g.name.startswith("ripple-") for g in frame.root.find("ripples/ripples").children)
    assert [g.name for g in scene_with(draw_object=False).frame(7).root.find("ripples").children] == ["ripples"]


def test_ripples_move_a_fifth_of_their_spacing_per_frame():
    scene = scene_with(debug=True, **TOP_VIEW)
    spacing = (260.0 - 20.0) / 6
    steps = []
    for t in (3, 11, 26):
        now, later = radii(scene.frame(t)), radii(scene.frame(t + 1))
        steps += [later[name] - now[name] for name in set(now) & set(later)]
    assert len(steps) >= 12
    np.testing.assert_allclose(steps, spacing / 5, rtol=1e-6)


def test_inner_ripples_closed_outer_ones_split():
    scene = scene_with(debug=True, **TOP_VIEW)
    inner = outer = 0
    for t in (2, 9, 14):
        frame = scene.frame(t)
        sizes = radii(frame)
        for name, path in ripples(frame).items():
            pieces = len(subpaths(path))
            if sizes[name] < 0.5 * 260:
                assert pieces == 2          # one ring: outer and inner outline
                inner += 1
            elif sizes[name] > 0.6 * 260:
                assert pieces >= 4
                outer += 1
    assert inner >= 3 and outer >= 3


def test_outer_ripples_are_thinner():
    scene = scene_with(debug=True, **TOP_VIEW)
    widths = []
    for t in range(0, 25, 4):
        frame = scene.frame(t)
        sizes = radii(frame)
        for name, path in ripples(frame).items():
            r = sizes[name]
            # Mean width across the full ring = area / circumference (pieces count as their share).
            widths.append((r, filled_area(path) / (2 * np.pi * r)))
    widths = np.array(sorted(widths))
    near = widths[(widths[:, 0] > 60) & (widths[:, 0] < 110), 1].mean()
    far = widths[(widths[:, 0] > 170) & (widths[:, 0] < 220), 1].mean()
    assert far < 0.6 * near


def test_moving_object_carries_its_skeletons():
    scene = scene_with(debug=True, velocity=[2.0, 0.0], **{k: v for k, v in TOP_VIEW.items() if k != "velocity"})
    for t in (0, 10):
        waterline = scene.frame(t).root.find("ripples/object/waterline")
        assert waterline.vertices[:, 0].min() + 20.0 == pytest.approx(250 + 2.0 * t, abs=1e-6)
        rings = [d for d in scene.frame(t).root.find("ripples/debug").children if len(d.centers) == 120]
        assert rings
        for dots in rings:
            assert dots.centers[:, 0].mean() == pytest.approx(250 + 2.0 * t, abs=1e-6)


def test_outline_object():
    hull = [[200, 200], [260, 190], [320, 200], [260, 212]]
    frame = scene_with(outline=hull).frame(12)
    assert frame.root.find("ripples/object/hull")
    assert len(ripples(frame)) >= 4


def test_deterministic_with_random_access_and_seeds_differ():
    assert_deterministic(lambda **seed: scene_with(velocity=[1.0, 0.2], **seed), 11, others=range(11), seeds=(4, 5))


@pytest.mark.parametrize("bad", [dict(count=0), dict(perspective=0.0), dict(split_threshold=1.5),
                                 dict(outline=[[0, 0], [1, 1]]), dict(velocity=None), dict(object_radius=-1.0),
                                 dict(draw_object=1)])
def test_invalid_parameters_are_rejected(bad):
    with pytest.raises(ParamError):
        scene_with(**bad)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(count=st.integers(1, 60), perspective=st.floats(0.02, 1), split=st.floats(0, 1), radius=st.floats(0.1, 200),
       reach=st.floats(0.1, 600), t=st.integers(0, 400), vx=st.floats(-5, 5))
def test_any_parameters_give_a_finite_frame(count, perspective, split, radius, reach, t, vx):
    frame = scene_with(count=count, perspective=perspective, split_threshold=split, object_radius=radius,
                       max_radius=reach, velocity=[vx, 0.0], frames=500, width=200, height=160).frame(t)
    for node in frame.root.walk():
        if hasattr(node, "vertices"):
            assert np.all(np.isfinite(node.vertices))
