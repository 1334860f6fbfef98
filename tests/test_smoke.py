"""Smoke skeleton, skein and puffs (docs/models.md, smoke-skein and smoke-puffs) measured on the display list."""

from pathlib import Path as FilePath

import numpy as np
import pytest
import shapely

import vecfx
from vecfx.control import Seeds
from vecfx.display import Color
from vecfx.effects import FrameContext, ParamError, smoke_puffs, smoke_skein
from vecfx.effects._smoke import smoke_skeleton
from vecfx.params import resolve_defaults

from helpers import layer_model, outline_polygon

WIDTH, HEIGHT = 500, 400          # effect_scene's frame
SAMPLES = FilePath(__file__).resolve().parent.parent / "samples"


def skein_pieces(frame):
    return list(frame.root.find("smoke-skein/skein").children)


def outline_points(path):
    """The 2 N + 2 on-curve outline points of a piece: bottom tip, left side, top tip, right side."""
    return path.vertices[:-2:3]


def top_tip(path):
    return outline_points(path)[len(outline_points(path)) // 2]


def piece_widths(path):
    points = outline_points(path)
    side = len(points) // 2 - 1
    left = points[1:side + 1]
    right = points[side + 2:][::-1]
    return np.linalg.norm(left - right, axis=-1), 0.5 * (left + right)


def thread_width(frame, point) -> float:
    """Length of the skein's fill along the horizontal line through `point` (the run of
    fill that holds the point; 0 where the point is in a gap)."""
    fill = shapely.union_all([outline_polygon(path) for path in skein_pieces(frame)])
    cut = fill.intersection(shapely.LineString([(point[0] - 80, point[1]), (point[0] + 80, point[1])]))
    runs = getattr(cut, "geoms", [cut])
    return sum(run.length for run in runs if not run.is_empty and run.distance(shapely.Point(point)) < 1e-6)


def puff_groups(frame, layer="smoke-puffs"):
    return list(frame.root.find(f"{layer}/puffs").children)


def puff_centre_radius(group):
    base = group.find("base")
    return base.centers[0], base.radii[0]


# --- skeleton -----------------------------------------------------------------------------

def test_crests_rise_with_time():
    column = smoke_skeleton((250, 380), 300, (0.02, 0.12), (1.0, 2.5), 3.0, 0.3, Seeds(1))
    u = np.linspace(0, 300, 6001)
    checked = 0
    for t in (0, 17, 230):
        now, later = column.offset(u, t), column.offset(u, t + 1)
        crests_now = u[1:-1][(now[1:-1] > now[:-2]) & (now[1:-1] > now[2:])]
        crests_later = u[1:-1][(later[1:-1] > later[:-2]) & (later[1:-1] > later[2:])]
        for crest in crests_now[(crests_now > 20) & (crests_now < 260)]:
            moved = crests_later[np.argmin(np.abs(crests_later - crest))] - crest
            assert 0 < moved < 6
            checked += 1
    assert checked >= 3


def test_amplitude_and_frequency_grow_with_height():
    column = smoke_skeleton((0, 0), 300, (0.02, 0.12), (1.0, 2.5), 3.0, 0.0, Seeds(1))
    assert column.amplitude_at(300, 0) > column.amplitude_at(0, 0)
    low, high = np.diff(column.phase([0, 10], 5))[0], np.diff(column.phase([290, 300], 5))[0]
    assert high > low > 0


def test_crossings_are_axis_crossings():
    column = smoke_skeleton((100, 300), 300, (0.02, 0.12), (1.0, 2.5), 3.0, 0.3, Seeds(1))
    numbers, heights = column.crossings(42.0, 50, 300)
    assert len(heights) >= 2 and np.all(np.diff(heights) > 0) and np.all(np.diff(numbers) == 1)
    assert column.offset(heights, 42.0) == pytest.approx(0, abs=1e-9)


def test_amplitude_never_cycles():
    column = smoke_skeleton((0, 0), 300, (0.02, 0.12), (1.0, 2.5), 3.0, 0.3, Seeds(4))
    period = 2 * np.pi / column.omega
    u = np.linspace(0, 300, 50)
    shapes = np.array([column.offset(u, t) for t in np.arange(20) * period])
    differences = np.linalg.norm(shapes[:, None] - shapes[None], axis=-1)[np.triu_indices(20, 1)]
    assert differences.min() > 1e-3 and np.median(differences) > 5.0


# --- skein --------------------------------------------------------------------------------

def test_skein_pieces_have_their_own_names(effect_scene):
    names = [p.name for p in skein_pieces(effect_scene("smoke-skein").frame(10))]
    assert len(names) >= 3 and all(name.startswith("piece-") for name in names)
    assert len(set(names)) == len(names)


def test_breaks_only_above_break_height_and_gaps_widen_with_height(effect_scene):
    params = smoke_skein.SmokeSkeinParams()
    result = effect_scene("smoke-skein")
    height, source_y = 0.72 * HEIGHT, 0.86 * HEIGHT
    for t in (0, 40, 313):
        pieces = skein_pieces(result.frame(t))
        spans = []
        for piece in pieces:
            points = outline_points(piece)
            spans.append((source_y - points[0, 1], source_y - top_tip(piece)[1]))
        spans.sort()
        assert spans[0][0] == pytest.approx(0, abs=1e-6)              # the skein starts at the source
        gaps = np.array([b[0] - a[1] for a, b in zip(spans[:-1], spans[1:])])
        centres = np.array([0.5 * (b[0] + a[1]) for a, b in zip(spans[:-1], spans[1:])])
        assert len(gaps) >= 2
        assert (centres > params.break_height * height).all()
        assert (np.diff(gaps) > 0).all()


def test_pieces_keep_their_identity_and_rise(effect_scene):
    result = effect_scene("smoke-skein")
    tops = {}
    for t in (20, 21, 22, 23):
        for piece in skein_pieces(result.frame(t)):
            tops.setdefault(piece.name, []).append(top_tip(piece)[1])
    risen = [np.diff(y) for y in tops.values() if len(y) == 4]
    assert len(risen) >= 3 and all((d < 0).all() for d in risen)


def test_skein_width_decreases_with_height_and_tapers_per_piece(effect_scene):
    pieces = skein_pieces(effect_scene("smoke-skein").frame(55))
    maxima = []
    for piece in pieces:
        widths, centre = piece_widths(piece)
        assert widths[0] < widths.max() and widths[-1] < widths.max()   # bump: tapers at both ends
        maxima.append((-centre[np.argmax(widths), 1], widths.max()))
    maxima.sort()
    assert (np.diff([w for _, w in maxima]) < 0).all()


def test_skein_fades_from_transparent_to_light_grey_whatever_the_background(effect_scene):
    frame = effect_scene("smoke-skein", background="#2a1f1a").frame(0)
    background = Color.parse("#2a1f1a")
    paints = {piece.fill for piece in skein_pieces(frame)}
    assert len(paints) == 1
    paint = paints.pop()
    colors = [color for _, color in paint.stops]
    # Over props a background-coloured bottom is an opaque ribbon: the smoke fades by opacity.
    assert all(color.rgba[:3] != background.rgba[:3] for color in colors)
    assert {color.rgba[:3] for color in colors} == {Color.parse("#d6d6d6").rgba[:3]}
    alphas = [color.a for color in colors]
    assert alphas[0] == 0 and alphas[-1] == 1 and np.all(np.diff(alphas) > 0)
    assert paint.start[1] > paint.end[1]          # from the bottom up


def test_a_new_break_pinches_the_thread_over_the_opening_frames(effect_scene):
    result = effect_scene("smoke-skein")
    params, ctx = layer_model(result, 0)
    column = smoke_skein._column(params, ctx)
    rest = params.break_height * params.height

    def lowest(t):
        numbers, heights = column.crossings(t, rest, params.height)
        return numbers[0], heights[0]

    born = next(t for t in range(1, 200) if lowest(t)[0] < lowest(t - 1)[0])
    number = lowest(born)[0]
    widths, full = [], []
    for t in range(born, born + int(params.opening) + 2):
        numbers, heights = column.crossings(t, rest, params.height)
        u = heights[numbers == number][0]
        widths.append(thread_width(result.frame(t), column.points(u, t)))
        full.append(float(smoke_skein.skein_width(params, column, u)))
    opening = int(params.opening)
    # Born nearly as wide as the thread, narrowing frame by frame, parted after `opening` frames.
    assert widths[0] > 0.6 * full[0]
    assert np.all(np.diff(widths[:opening]) < 0) and min(widths[:opening]) > 0
    assert widths[-1] == 0


# --- puffs --------------------------------------------------------------------------------

def test_puffs_are_named_groups_of_outline_arcs_and_base(effect_scene):
    groups = puff_groups(effect_scene("smoke-puffs").frame(50))
    assert len(groups) >= 5 and all(g.name.startswith("puff-") for g in groups)
    assert {c.name for c in groups[0].children} == {"outline", "arcs", "base"}


def test_puffs_denser_near_the_bottom(effect_scene):
    source_y, height = 0.88 * HEIGHT, 0.78 * HEIGHT
    result = effect_scene("smoke-puffs")
    for t in (100, 173, 400):
        heights = np.sort([source_y - puff_centre_radius(g)[0][1] for g in puff_groups(result.frame(t))])
        lower = np.sum(heights < height / 2)
        assert lower > len(heights) - lower
        spacing = np.diff(heights)
        assert spacing[-1] > spacing[0]


def test_puffs_rise_and_grow_then_shrink(effect_scene):
    result = effect_scene("smoke-puffs")
    track = [(c[1], r) for t in range(100, 240) for g in puff_groups(result.frame(t)) if g.name == "puff-20"
             for c, r in [puff_centre_radius(g)]]
    y, radius = np.array(track).T
    assert len(y) > 40 and (np.diff(y) < 0).all()
    peak = np.argmax(radius)
    assert 0 < peak < len(radius) - 1
    assert radius[peak] > 1.5 * radius[0] and radius[peak] > 2 * radius[-1]


def test_scalloped_arcs_with_random_shades(effect_scene):
    group = puff_groups(effect_scene("smoke-puffs").frame(60))[3]
    arcs = group.find("arcs")
    centre, radius = puff_centre_radius(group)
    assert 3 <= len(arcs.centers) <= smoke_puffs._MAX_ARCS
    reach = np.linalg.norm(arcs.centers - centre, axis=1) + arcs.radii
    assert (reach > radius).all()                                # each arc shows outside the base circle
    assert len({tuple(c) for c in arcs.fill}) == len(arcs.centers)


def column_wave(frame, layer) -> float:
    """How far the puffs' centre line snakes: half the peak-to-peak distance of the puff
    centres across the straight line fitted through them, in mean puff radii."""
    groups = puff_groups(frame, layer)
    centres = np.array([puff_centre_radius(g)[0] for g in groups])
    radius = np.mean([puff_centre_radius(g)[1] for g in groups])
    along = np.stack([centres[:, 1], np.ones(len(centres))], axis=1)
    fit, *_ = np.linalg.lstsq(along, centres[:, 0], rcond=None)
    across = centres[:, 0] - along @ fit
    return 0.5 * (across.max() - across.min()) / radius


@pytest.mark.parametrize("shot", ["chimney sample", "default"])
def test_the_column_snakes_rather_than_slants(shot, effect_scene):
    if shot == "default":
        scene, layer, frames = effect_scene("smoke-puffs"), "smoke-puffs", range(100, 300, 10)
    else:
        scene, layer = vecfx.load(SAMPLES / "chimney.toml"), "chimney-smoke"
        frames = range(24, scene.frames, 8)
    waves = np.array([column_wave(scene.frame(t), layer) for t in frames])
    assert np.median(waves) > 1.5 and waves.min() > 0.5


def test_palettes_and_merge(effect_scene):
    grey = puff_groups(effect_scene("smoke-puffs", palette="grey").frame(60))[2].find("arcs").fill
    brown = puff_groups(effect_scene("smoke-puffs", palette="brown").frame(60))[2].find("arcs").fill
    assert np.allclose(grey[:, 0], grey[:, 2], atol=0.05)        # grey scale
    assert (brown[:, 0] > brown[:, 2] + 0.05).all()               # brown scale
    apart = [puff_centre_radius(g)[1] for g in puff_groups(effect_scene("smoke-puffs", merge=0).frame(60))]
    merged = [puff_centre_radius(g)[1] for g in puff_groups(effect_scene("smoke-puffs", merge=1).frame(60))]
    assert np.sum(merged) > 1.5 * np.sum(apart)


# --- both ---------------------------------------------------------------------------------

@pytest.mark.parametrize("effect,params", [
    ("smoke-skein", {"height": 0}), ("smoke-skein", {"amplitude": [0.2, 0.1]}), ("smoke-skein", {"gap": -1}),
    ("smoke-skein", {"frequency": [0, 2]}), ("smoke-skein", {"break_height": 1.5}),
    ("smoke-skein", {"color": "smoky"}), ("smoke-skein", {"source": [1]}), ("smoke-skein", {"opening": -1}),
    ("smoke-puffs", {"palette": "blue"}), ("smoke-puffs", {"merge": 2}), ("smoke-puffs", {"interval": 0}),
    ("smoke-puffs", {"life": 1}), ("smoke-puffs", {"arcs": 20}), ("smoke-puffs", {"outline": "yes"}),
    ("smoke-puffs", {"size": -3}),
])
def test_bad_input_is_a_param_error(effect, params, effect_scene):
    with pytest.raises(ParamError):
        effect_scene(effect, **params)


def test_frame_defaults_and_sizes_that_follow_the_column_height():
    ctx = FrameContext(index=0, fps=24, width=WIDTH, height=HEIGHT, seeds=Seeds(1))
    skein = resolve_defaults(smoke_skein.SmokeSkeinParams(), ctx)
    assert (skein.source, skein.height) == ((0.5 * WIDTH, 0.86 * HEIGHT), 0.72 * HEIGHT)
    assert (skein.width, skein.speed) == (0.08 * 0.72 * HEIGHT, 0.72 * HEIGHT / 90)
    tall = resolve_defaults(smoke_skein.SmokeSkeinParams(height=180.0, speed=3.0), ctx)
    assert (tall.width, tall.speed) == (0.08 * 180.0, 3.0)
    puffs = resolve_defaults(smoke_puffs.SmokePuffsParams(), ctx)
    assert (puffs.source, puffs.height, puffs.size) == ((0.4 * WIDTH, 0.88 * HEIGHT), 0.78 * HEIGHT,
                                                        0.08 * 0.78 * HEIGHT)
    assert resolve_defaults(smoke_puffs.SmokePuffsParams(height=180.0), ctx).size == 0.08 * 180.0


def test_wide_gaps_never_fold_a_piece_back_while_its_break_opens(effect_scene, monkeypatch):
    """Gaps wider than the spans between breaks close those spans up (end below start);
    joined to a piece whose break is still opening, they would turn its outline back."""
    drawn = []
    build = smoke_skein.pieces

    def recorded(*args):
        made = build(*args)
        drawn.extend(made)
        return made

    monkeypatch.setattr(smoke_skein, "pieces", recorded)
    scene = effect_scene("smoke-skein", gap=20, frequency=[3, 6])
    for index in range(48):
        scene.frame(index)
    assert drawn and all(high > low for piece in drawn for low, high in piece.spans)
