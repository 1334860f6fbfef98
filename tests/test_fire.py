"""The fire's rules (docs/models.md, "fire") measured on the display list and the model's functions."""

import warnings
from functools import partial

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vecfx.control import Seeds
from vecfx.display import CUBIC, LINE, Path
from vecfx.effects import ParamError, fire
from vecfx.effects.base import FrameContext
from vecfx.params import Reach, resolve_defaults
from vecfx.render import svg_bytes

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
                                         np.array([False]), np.array([0.0]), np.array([1]), np.array([False]),
                                         np.array([1.0]))).points[0]
    right = fire.flame_shapes(fire.Matrix(np.array([-1]), np.array([0.0]), np.array([0.0]), np.array([100.0]),
                                          np.array([30.0]), np.array([np.pi / 2]), np.array([0]),
                                          np.array([False]), np.array([0.0]), np.array([1]), np.array([False]),
                                         np.array([1.0]))).points[0]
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


# --- the look: top flames, inner tongues, the base, in-betweens, the source's rules ----------

def on_curve(path):
    """The on-curve points of a Path of MOVE / CUBIC / LINE segments (handles left out)."""
    keep = np.ones(len(path.codes), bool)
    cubic = np.flatnonzero(path.codes == CUBIC)
    keep[cubic[(np.arange(len(cubic)) % 3) != 2]] = False
    return path.vertices[keep]


def flattened(path, per_segment=24):
    """Dense points along a Path: its Béziers and straight runs sampled."""
    points, index, codes, vertices = [vertices[:1] for vertices in [path.vertices]], 1, path.codes, path.vertices
    t = np.linspace(0, 1, per_segment)[:, None]
    while index < len(codes):
        start = vertices[index - 1]
        if codes[index] == CUBIC:
            a, b, c = vertices[index:index + 3]
            points.append((1 - t) ** 3 * start + 3 * (1 - t) ** 2 * t * a + 3 * (1 - t) * t * t * b + t ** 3 * c)
            index += 3
        else:
            points.append(start + t * (vertices[index] - start))
            index += 1
    return np.concatenate(points)


def tips(frame, count, layer="fire"):
    """(N, 2) the topmost on-curve point of each body flame's outline."""
    group = frame.root.find(f"{layer}/body")
    outlines = [on_curve(group.find(f"flame-{j}/outline")) for j in range(count)]
    return np.array([points[np.argmin(points[:, 1])] for points in outlines])


def test_top_flames_are_tip_colored_separated_tongues(effect_scene):
    """Top flames wear the body's light-to-mid colours, never its deep red edge, and are small
    tongues: at most 0.3 of their reference flame, so under a sixth of H."""
    scene = effect_scene("fire")
    height = 0.66 * HEIGHT
    body_paint = flame_outline(scene.frame(0), 3).fill
    deepest = min(color.g for _, color in body_paint.stops)
    sizes = []
    for t in range(0, 96, 3):
        for path in scene.frame(t).root.find("fire/top-flames").children:
            assert all(color.g >= 0.4 and color.r > 0.9 for _, color in path.fill.stops), path.fill
            points = on_curve(path)
            sizes.append(max(np.ptp(points[:, 0]), np.ptp(points[:, 1])))
    assert deepest < 0.2                    # the body does reach deep red: the top flames do not
    assert len(sizes) > 50 and max(sizes) < height / 6, max(sizes)


def test_type_two_top_flames_exist_and_are_detached_hooks():
    params = fire.FireParams(hold=1)
    lay = layout(params)
    kinds = np.concatenate([fire.top_flames(params, lay, Seeds(5).child("fire"), t).kinds for t in range(0, 400, 4)])
    assert set(kinds) == {2, 4, 5}
    hook = fire._TOP_SHAPES[2][0]
    assert np.array_equal(hook[0], hook[-1])          # closed at its tip, no flat cut
    assert hook[np.argmax(hook[:, 0]), 1] > 0.4       # the tip flicks to one side


def test_top_flames_start_at_the_drawn_jittered_body():
    """A top flame's rise starts at the drawn tip of a flame of the body drawn when it is born
    (not at an unjittered skeleton the body only flickers around)."""
    params = fire.FireParams(hold=1, rise=20, variation=0.8)
    lay = layout(params)
    seeds = Seeds(3).child("fire")
    checked = 0
    for t in range(30, 70):
        tops = fire.top_flames(params, lay, seeds, t)
        for progress, centre in zip(tops.progress, tops.centres):
            if not 0.05 < progress < 0.9:
                continue
            start = (centre[1] - lay.height * progress) / (1 - progress)
            born = int(round(t - progress * params.rise))
            shapes = fire.flame_shapes(fire.frame_matrix(params, lay, seeds, born))
            drawn = shapes.points[..., 1].max(axis=1)
            assert np.min(np.abs(drawn - start)) < 1e-6, (t, start, drawn)
            checked += 1
    assert checked > 20


def test_inner_tongues_taper_to_points(effect_scene):
    """The pale inner tongues end in points at both ends: the outline starts and ends at its
    lowest point, and 5% of its height above it the tongue is under 15% of its width (a flat cut
    keeps more than half of it there)."""
    scene = effect_scene("fire")
    for t in (0, 7, 30):
        for flame in body(scene.frame(t)).children:
            if not flame.name.startswith("flame-"):
                continue
            core = flame.find("core")
            points = flattened(core)
            bottom = points[:, 1].max()
            assert core.vertices[0] == pytest.approx(core.vertices[-1])
            assert core.vertices[0][1] == pytest.approx(bottom)
            near = points[points[:, 1] >= bottom - 0.05 * np.ptp(points[:, 1])]
            assert np.ptp(near[:, 0]) < 0.15 * np.ptp(points[:, 0]), (t, flame.name)


def bottom_edge(frame, layer="fire"):
    """The body's bottom edge: the straight runs that close every flame and connection, sorted by x."""
    points = [path.vertices[np.flatnonzero(path.codes == LINE)] for path in frame.root.find(f"{layer}/body").walk()
              if isinstance(path, Path) and path.name != "core"]
    points = np.concatenate(points)
    points = points[points[:, 1] >= 0.9 * HEIGHT - 1e-9]      # not the runs down the columns
    return points[np.argsort(points[:, 0])]


def test_the_base_is_a_drawn_edge_that_stays_put(effect_scene):
    """The bottom edge bows below the base line by a few percent of W with an uneven swell,
    meets the base's end points, and is the same curve in every drawing."""
    width = min(0.95 * 0.66 * HEIGHT, 0.8 * WIDTH)
    base_x, base_y = WIDTH / 2, 0.9 * HEIGHT
    scene = effect_scene("fire", wind=0.2, sway=[0.1, 20])
    grid = np.linspace(base_x - 0.45 * width, base_x + 0.45 * width, 60)
    curves = []
    for t in range(0, 60, 5):
        edge = bottom_edge(scene.frame(t))
        assert edge[[0, -1], 0] == pytest.approx([base_x - width / 2, base_x + width / 2])
        curves.append(np.interp(grid, edge[:, 0], edge[:, 1]))
    curves = np.array(curves)
    assert np.ptp(curves, axis=0).max() < 0.5                       # it does not boil or slide
    depth = curves[0] - base_y
    assert 0.025 * width < depth.max() < 0.07 * width               # a bowl, not a ruler
    slopes = np.diff(depth) / np.diff(grid)
    assert np.sum(np.diff(np.sign(np.diff(slopes))) != 0) >= 2      # and not a compass arc either


def silhouette_valley(frame, left, right, layer="fire"):
    """Lowest point (screen y) of the top of the body's silhouette between x = left and right."""
    points = np.concatenate([flattened(path) for path in frame.root.find(f"{layer}/body").walk()
                             if isinstance(path, Path) and path.name != "core"])
    columns = np.linspace(left, right, max(2, int(right - left) + 1))
    tops = [points[np.abs(points[:, 0] - x) < 0.75, 1].min() for x in columns]
    return max(tops)


TORCH = dict(frame_size=(360, 480), base=[180, 360], width=120, height=240, flames=5, palette="classic", rise=14,
             wind=0.25, top_flames=False)


def test_no_gap_between_flames_reaches_the_base(effect_scene):
    """In a torch the side flames join the body: the valley between a side flame and its
    neighbour stays above the base line by at least 15% of the side flame's height."""
    scene = effect_scene("fire", **TORCH)
    base_y = 360
    for t in range(0, 48, 2):
        frame = scene.frame(t)
        points = tips(frame, 5)
        for outer, inner in ((0, 1), (4, 3)):
            left, right = sorted((points[outer][0], points[inner][0]))
            valley = silhouette_valley(frame, left, right)
            flank = base_y - points[outer][1]
            assert base_y - valley > 0.15 * flank, (t, outer, base_y - valley, flank)


@pytest.mark.parametrize("options", [{}, TORCH])
def test_type_changes_are_inbetweened(options, effect_scene):
    """With the boil turned off (variation 0), what is left between drawings is the positions'
    jitter and the change of type: in-betweened over its drawings, no tip jumps more than an
    eighth of H from one drawing to the next."""
    options = {**options, "variation": 0.0, "hold": 1, "top_flames": False}
    height = options.get("height", 0.66 * HEIGHT)
    scene = effect_scene("fire", **options)
    count = options.get("flames", 7)
    jumps = [np.linalg.norm(tips(scene.frame(t + 1), count) - tips(scene.frame(t), count), axis=1).max()
             for t in range(0, 120)]
    assert max(jumps) < height / 8, max(jumps)


def test_bottom_side_flames_stay_full_tongues():
    params = fire.FireParams(flames=9)
    lay = layout(params)
    seeds = Seeds(7).child("m")
    codes = np.array([fire.generated_matrix(params, lay, seeds, t).codes for t in range(0, 300, 2)])
    assert (codes[:, 0] == 1).all() and (codes[:, -1] == -1).all()
    sides = np.abs(codes[:, [1, -2]])
    assert not np.isin(sides // 10 % 10, [3]).any() and not np.isin(sides, [3]).any()


def eq_v3(first, last, wd, lft):
    """The source's connection type 1 (eq. V.3) led from `first`, x offsets slid along the chord."""
    def on_chord(x):
        return np.array([x, first[1] + (x - first[0]) / (last[0] - first[0]) * (last[1] - first[1])])
    p3 = on_chord(first[0] + lft * wd)
    p2 = (first + p3) / 2 + [0, 0.5 * wd]
    p4 = on_chord(p3[0] + 0.2 * (last[0] - p3[0]) + lft * 0.2 * wd)
    p5 = on_chord(p3[0] + 0.5 * (last[0] - p3[0]) - lft * 0.3 * wd)
    return np.array([first, p2, p3, p4, p5, last])


@pytest.mark.parametrize("connect, second_y", [(1, 0.0), (1, 30.0), (-1, 0.0), (-1, 30.0), (1, 80.0)])
def test_connection_type_1_follows_eq_v3(connect, second_y, effect_scene):
    """Hump 0.5 wd high over the first wd (from the leading end), P4 and P5 on the chord; the
    drawn connection passes through P1..P6 in order (wd: the mean half-width, 22 px here)."""
    rows = [[1, -80, 0, 120, 20, 90, 0], [-1, 40, second_y, 120, 24, 90, connect], [-1, 120, 0, 60, 20, 90, 5]]
    frame = effect_scene("fire", matrix=[rows], flames=3, top_flames=False, glow=0.0).frame(0)
    base = np.array([WIDTH / 2, 0.9 * HEIGHT])
    drawn = (on_curve(body(frame).find("connection-1"))[:6] - base) * [1, -1]
    p1, p6 = drawn[0], drawn[-1]
    assert p6[1] == pytest.approx(second_y) and p1[0] == pytest.approx(-60, abs=12)
    wd = min(22.0, 0.3 * (p6[0] - p1[0]))         # at most 0.3 of the gap, so P3..P6 run forward
    first, last = (p1, p6) if connect > 0 else (p6, p1)
    expected = eq_v3(first, last, wd, 1 if connect > 0 else -1)
    assert drawn == pytest.approx(expected if connect > 0 else expected[::-1], abs=1e-9)


def test_composite_connections_choose_their_two_parts(effect_scene):
    params = fire.FireParams(flames=9)
    lay = layout(params)
    seeds = Seeds(7).child("m")
    connect = np.concatenate([fire.generated_matrix(params, lay, seeds, t).connect for t in range(0, 600, 6)])
    composites = {abs(int(code)) for code in connect if fire.composite_parts(code) is not None}
    assert len(composites) >= 4 and all(900 < code < 1000 for code in composites)
    # An authored 9AB draws A to the dip and B from it; a plain 9 is a hump then a bridge.
    start, end = np.array([0.0, 40.0]), np.array([60.0, 40.0])
    hump_bridge, _ = fire.connection_points(9, start, end, 20.0)
    assert hump_bridge == pytest.approx(fire.connection_points(915, start, end, 20.0)[0])
    scallop_tongue, breaks = fire.connection_points(934, start, end, 20.0)
    assert breaks == (5, 7) and not np.allclose(scallop_tongue, hump_bridge)
    frame = effect_scene("fire", flames=3, matrix=[[_ROW, [1, 60, 0, 50, 20, 90, 935], [1, 160, 0, 50, 20, 90, -942]]]
                         ).frame(0)
    assert body(frame).find("connection-1") is not None
    with pytest.raises(ParamError, match="9AB"):
        effect_scene("fire", flames=3, matrix=[[_ROW, [1, 0, 0, 50, 20, 90, 96], _ROW]])


def test_kept_bodies_of_top_flames_equal_bodies_built_afresh(effect_scene):
    """Frames drawn with the bounded cache of drawn bodies warm equal frames drawn with it
    cold (every body rebuilt), and the cache stays bounded."""
    scene = effect_scene("fire")
    for index in range(30, 37):
        scene.frame(index)
    warm = [svg_bytes(scene.frame(index)) for index in (37, 38)]
    fire._cached_tips.cache_clear()
    assert [svg_bytes(scene.frame(index)) for index in (37, 38)] == warm
    assert fire._cached_tips.cache_info().maxsize == 256
