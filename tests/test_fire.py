"""The fire's rules (docs/models.md, "fire") measured on the display list and the model's functions."""

import warnings
from functools import partial

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vecfx.control import Seeds
from vecfx.display import CUBIC, Path
from vecfx.effects import ParamError, fire
from vecfx.effects.base import FrameContext
from vecfx.params import Reach, resolve_defaults

from helpers import assert_deterministic

WIDTH, HEIGHT = 500, 400          # effect_scene's frame


def body(frame):
    return frame.root.find("fire/body")


def flame_outline(frame, j) -> Path:
    return body(frame).find(f"flame-{j}/outline")


def context(index=0, seed=7):
    return FrameContext(index=index, fps=24, width=WIDTH, height=HEIGHT, seeds=Seeds(seed).child("layer", "fire"))


def layout(params, ctx=None):
    """The fire's layout for `params` with their defaults resolved on the test frame."""
    ctx = ctx or context()
    return fire.layout(resolve_defaults(params, ctx), ctx)


def segment_ends(path):
    """The on-curve points of a single-subpath Bézier Path (the bent control points)."""
    cubic = np.flatnonzero(path.codes == CUBIC)
    return np.concatenate([path.vertices[:1], path.vertices[cubic[2::3]]])


def test_flames_connections_and_top_flames_are_named(effect_scene):
    frame = effect_scene("fire").frame(5)
    names = {child.name for child in body(frame).children}
    assert names == {f"flame-{j}" for j in range(7)} | {f"connection-{j}" for j in range(1, 7)}
    top_flames = frame.root.find("fire/top-flames").children
    assert top_flames and all(child.name.startswith("top-flame-") for child in top_flames)


@pytest.mark.parametrize("params", [{}, {"positions": "noise"}, {"wind": 0.2, "sway": [0.1, 20]}])
def test_base_end_points_fixed_across_frames(params, effect_scene):
    scene = effect_scene("fire", **params)
    base_x, base_y = WIDTH / 2, 0.9 * HEIGHT
    width = min(0.95 * 0.66 * HEIGHT, 0.8 * WIDTH)
    for t in range(0, 120, 7):
        frame = scene.frame(t)
        left = flame_outline(frame, 0).vertices[0]
        right = flame_outline(frame, 6).vertices[0]
        assert left == pytest.approx([base_x - width / 2, base_y], abs=1e-6)
        assert right == pytest.approx([base_x + width / 2, base_y], abs=1e-6)


def test_outer_flames_keep_type_and_connection():
    params = fire.FireParams()
    lay = layout(params)
    seeds = Seeds(7).child("m")
    rows = [fire.generated_matrix(params, lay, seeds, t) for t in range(0, 400, 3)]
    codes = np.array([r.codes for r in rows])
    connect = np.array([r.connect for r in rows])
    outer = [0, 1, 5, 6]
    assert (codes[:, outer] == codes[0, outer]).all()
    assert (connect[:, outer] == connect[0, outer]).all()
    # Interior flames do change type over time, and sizes vary for all of them.
    assert len(np.unique(codes[:, 3])) > 1
    lengths = np.array([r.length for r in rows])
    assert (lengths.std(axis=0) > 0).all()


def test_top_flames_rise_linearly_and_shrink():
    params = fire.FireParams(hold=1, rise=20)
    ctx = context()
    lay = layout(params, ctx)
    seeds = Seeds(3).child("top")
    tracks = {}
    for t in range(60):
        tops = fire.top_flames(params, lay, seeds, t)
        for ident, points, progress, centre in zip(tops.ids, tops.points, tops.progress, tops.centres):
            size = np.ptp(points[:, 1]) + np.ptp(points[:, 0])
            tracks.setdefault(int(ident), []).append((t, progress, centre[1], size))
    full = [np.array(track) for track in tracks.values() if len(track) >= 15]
    assert len(full) >= 4
    for track in full:
        t, progress, height, size = track.T
        assert np.allclose(np.diff(progress), 1 / params.rise)          # linear in time
        assert (np.diff(height) > 0).all()                              # rising
        assert np.allclose(np.diff(np.diff(height)), 0, atol=1e-9)      # linearly
        late = progress > 0.15
        assert size[late][-1] < 0.5 * size[late][0]                     # shrinking
    assert max(track[:, 1].max() for track in full) > 0.9


def test_wind_bend_matches_the_closed_form_and_is_zero_at_the_base():
    ymax = 300.0
    points = np.array([[0.0, 0.0], [40.0, 0.0], [-20.0, 75.0], [10.0, 150.0], [0.0, 300.0], [5.0, 380.0]])
    for delta in (-0.3, 0.1, 0.5):
        bent = fire.bend(points, delta, ymax)
        fa = points[:, 1] / ymax
        expected = points[:, 0] + ymax * np.tan(delta) * (1 - np.cos(fa * np.pi / 2))
        assert bent[:, 0] == pytest.approx(expected)
        assert bent[:, 1] == pytest.approx(points[:, 1])
        assert bent[:2, 0] == pytest.approx(points[:2, 0])


def test_wind_moves_every_control_point_by_the_formula(effect_scene):
    matrix = [[[3, -90, 0, 80, 30, 100, 0], [1, 0, 30, 160, 35, 90, 2], [-2, 90, 0, 110, 30, 70, 4]]]
    still = effect_scene("fire", matrix=matrix, flames=3, top_flames=False).frame(0)
    windy = effect_scene("fire", matrix=matrix, flames=3, top_flames=False, wind=0.3).frame(0)
    height, base_y = 0.66 * HEIGHT, 0.9 * HEIGHT
    for j in range(3):
        a, b = segment_ends(flame_outline(still, j)), segment_ends(flame_outline(windy, j))
        fa = (base_y - a[:, 1]) / height
        assert b[:, 1] == pytest.approx(a[:, 1])
        assert b[:, 0] - a[:, 0] == pytest.approx(height * np.tan(0.3) * (1 - np.cos(fa * np.pi / 2)), abs=1e-9)
    assert (segment_ends(flame_outline(windy, 1))[:, 0] >= segment_ends(flame_outline(still, 1))[:, 0]).all()


def test_wind_limits(effect_scene):
    with pytest.warns(UserWarning, match="light-wind"):
        effect_scene("fire", wind=0.45)
    with pytest.warns(UserWarning, match="light-wind"):
        effect_scene("fire", wind=0.2, sway=[0.2, 30])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        effect_scene("fire", wind=0.3)
    for params in ({"wind": 0.7}, {"wind": -0.65}, {"wind": 0.4, "sway": [0.3, 30]}, {"sway": [0.1]},
                   {"sway": [0.1, 1]}):
        with pytest.raises(ParamError):
            effect_scene("fire", **params)


def test_wind_track_and_sway_animate_the_bend(effect_scene):
    scene = effect_scene("fire", wind={"keys": [[0, 0.0], [20, 0.25]], "easing": "smooth"}, sway=[0.05, 10])
    layer = scene.layers[0]
    from vecfx.effects import get
    model = get("fire")
    winds = [fire.wind_at(model.instantiate(layer.params, t), t) for t in (0, 10, 20, 22.5, 25)]
    assert winds[0] == pytest.approx(0.0)
    assert winds[2] == pytest.approx(0.25, abs=1e-9)
    assert winds[3] == pytest.approx(0.30)
    assert winds[4] == pytest.approx(0.25, abs=1e-9)


def test_noise_positions_never_repeat_and_keep_the_ends():
    params = fire.FireParams(positions="noise")
    lay = layout(params)
    seeds = Seeds(11).child("positions")
    skeletons = np.array([fire.position_skeleton(params, lay, seeds, t) for t in range(1000)])
    flat = skeletons.reshape(1000, -1)
    assert len(np.unique(flat, axis=0)) == 1000
    gaps = np.linalg.norm(np.diff(flat, axis=0), axis=1)
    assert gaps.min() > 0
    # Smooth: neighbouring frames move little compared with the spread over time.
    assert gaps.max() < 0.25 * flat.std(axis=0).max() * 4
    assert np.ptp(skeletons[:, 0], axis=0) == pytest.approx([0, 0], abs=1e-9)
    assert np.ptp(skeletons[:, -1], axis=0) == pytest.approx([0, 0], abs=1e-9)
    # No cycle: late frames do not come back to early ones.
    early, late = flat[:100], flat[500:]
    assert np.min(np.linalg.norm(early[:, None] - late[None], axis=-1)) > 1e-6


def test_fan_positions_change_per_drawing_and_hold(effect_scene):
    scene = effect_scene("fire", hold=2)
    a, b, c = (flame_outline(scene.frame(t), 3).vertices for t in (10, 11, 12))
    assert np.array_equal(a, b) and not np.array_equal(b, c)


def test_authored_matrix_is_cycled(effect_scene):
    matrix = [[[1, -60, 0, 90, 25, 95, 0], [2, 0, 20, 120, 25, 90, 3], [-1, 60, 0, 90, 25, 85, 1]],
              [[3, -60, 0, 70, 25, 95, 0], [-1, 0, 20, 140, 25, 90, 2], [-2, 60, 0, 120, 25, 80, 9]]]
    scene = effect_scene("fire", matrix=matrix, flames=3)
    assert np.array_equal(flame_outline(scene.frame(0), 0).vertices, flame_outline(scene.frame(2), 0).vertices)
    assert not np.array_equal(flame_outline(scene.frame(0), 0).vertices, flame_outline(scene.frame(1), 0).vertices)


def test_every_flame_and_connection_type_builds(effect_scene):
    rows = [[code, -300 + 100 * j, 10, 90, 30, 90, connect, opened]
            for j, (code, connect, opened) in enumerate([(1, 0, 0), (15, 1, 0), (2, 2, 0), (2, 3, 1), (-3, 4, 0),
                                                         (4, 5, 0), (-5, 9, 0)])]
    frame = effect_scene("fire", matrix=[rows], flames=7, frame_size=(800, 300)).frame(0)
    for child in body(frame).children:
        paths = [child] if isinstance(child, Path) else list(child.children)
        for path in paths:
            assert np.isfinite(path.vertices).all() and len(path.codes) > 4
    # Mirror symmetry: a negative code is the positive one reflected about its reference point.
    left = fire.flame_shapes(fire.Matrix(np.array([1]), np.array([0.0]), np.array([0.0]), np.array([100.0]),
                                         np.array([30.0]), np.array([np.pi / 2]), np.array([0]),
                                         np.array([False]), np.array([0.0]))).points[0]
    right = fire.flame_shapes(fire.Matrix(np.array([-1]), np.array([0.0]), np.array([0.0]), np.array([100.0]),
                                          np.array([30.0]), np.array([np.pi / 2]), np.array([0]),
                                          np.array([False]), np.array([0.0]))).points[0]
    assert right[:, 0] == pytest.approx(-left[:, 0])
    assert fire.decode(15) == (1, 0.5, 1) and fire.decode(-3) == (3, 1.0, -1)


def test_colors_run_from_yellow_core_to_red_sides(effect_scene):
    paint = flame_outline(effect_scene("fire").frame(0), 3).fill
    first, last = paint.stops[0][1], paint.stops[-1][1]
    assert first.g > 0.7 and first.r > 0.9          # yellow at the hot centre
    assert last.g < 0.3 and last.r > 0.6            # red at the cool sides
    glow = effect_scene("fire").frame(0).root.find("fire/glow").children[0]
    assert glow.fill.stops[-1][1].a == 0


def test_noise_positions_are_random_access(effect_scene):
    """The default fan positions are checked by test_contract; noise positions come from
    a texture blended over time, which must not depend on the frames drawn before."""
    assert_deterministic(partial(effect_scene, "fire", positions="noise"), 37, others=(3, 80, 36), seeds=(1, 2))


@pytest.mark.parametrize("params", [
    {"flames": 2}, {"flames": 16}, {"variation": 1.5}, {"palette": "purple"}, {"positions": "grid"},
    {"width": 0}, {"height": -5}, {"glow": 2}, {"hold": 0}, {"base": [1, 2, 3]},
    {"matrix": [[[1, 0, 0, 50, 20, 90, 0]]], "flames": 3},                      # one flame
    # no type 7
    {"matrix": [[[7, 0, 0, 50, 20, 90, 0], [1, -20, 0, 50, 20, 90, 1], [1, 10, 0, 50, 20, 90, 1]]], "flames": 3},
    # no connection 6
    {"matrix": [[[1, 0, 0, 50, 20, 90, 0], [1, -20, 0, 50, 20, 90, 1], [1, 10, 0, 50, 20, 90, 6]]], "flames": 3},
    # l <= 0
    {"matrix": [[[1, 0, 0, -5, 20, 90, 0], [1, -20, 0, 50, 20, 90, 1], [1, 10, 0, 50, 20, 90, 1]]], "flames": 3},
    {"matrix": [[[1, 0, 0, 50, 20, 90, 0], [1, -20, 0, 50, 20, 90, 1], [1, 10, 0, 50, 20, 90, 1]]]},  # flames 7 ≠ 3
    {"matrix": "flames"},
])
def test_bad_input_is_a_param_error(params, effect_scene):
    with pytest.raises(ParamError):
        effect_scene("fire", **params)


_ROW = [1, 0, 0, 50, 20, 90, 1]


@pytest.mark.parametrize("row, words", [
    ([1.5, 0, 0, 50, 20, 90, 1], "type: must be an integer in [-59, 59]"),
    ([7, 0, 0, 50, 20, 90, 1], "type must be ±1..±5"),
    ([1, 1e300, 0, 50, 20, 90, 1], "x: must be within ±"),
    ([1, 0, -5, 50, 20, 90, 1], "y: must be a number >= 0"),
    ([1, 0, 0, 50, 0, 90, 1], "w: must be a number > 0"),
    ([1, 0, 0, 50, 20, True, 1], "theta: must be a number > 0"),
    ([1, 0, 0, 50, 20, 180, 1], "theta must lie in (0, 180)"),
    ([1, 0, 0, 50, 20, 90, 6], "connect must be ±1..±5 or ±9"),
    ([1, 0, 0, 50, 20, 90, 1, 2], "open: must be an integer in [0, 1]"),
    ([1, 0, 0, 50, 20, 90], "must be 7 or 8 numbers [type, x, y, l, w, theta, connect, open]"),
])
def test_a_bad_matrix_row_is_refused_naming_the_row_and_the_column(row, words, effect_scene):
    """The matrix's number checks are the parameter validator's: the error names the row's
    key path and, in the parameter's words, the column and what it allows."""
    with pytest.raises(ParamError) as caught:
        effect_scene("fire", flames=3, matrix=[[_ROW, row, _ROW]])
    assert caught.value.key.endswith("params.matrix[0][1]"), caught.value.key
    assert words in caught.value.reason, caught.value.reason


def test_an_authored_matrix_row_is_normalised_column_by_column():
    rows = fire._check_matrix([[[3.0, -90, 0, 80, 30, 100, 0], [1, 0, 30, 160, 35, 90, 2.0, 1]]], Reach())
    assert rows == (((3, -90.0, 0.0, 80.0, 30.0, 100.0, 0, 0), (1, 0.0, 30.0, 160.0, 35.0, 90.0, 2, 1)),)
    assert [type(value) for value in rows[0][0]] == [int] + [float] * 5 + [int, int]


@settings(max_examples=12, deadline=None)
@given(st.integers(3, 15), st.floats(0, 1), st.floats(-0.3, 0.3), st.sampled_from(["fan", "noise"]),
       st.integers(0, 500))
def test_every_flame_is_drawn_whatever_the_parameters(effect_scene, flames, variation, wind, positions, t):
    frame = effect_scene("fire", flames=flames, variation=variation, wind=wind, positions=positions).frame(t)
    assert len([n for n in frame.root.walk() if isinstance(n, Path)]) >= 2 * flames
