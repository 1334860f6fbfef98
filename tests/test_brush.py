"""The brush library (docs/models.md, "Shared machinery"): spray brush, profiles, painterly lines and surfaces,
boil — rules measured on the arrays and display nodes it returns."""

import colorsys
from pathlib import Path as FilePath

import numpy as np
import pytest
import shapely
from hypothesis import given, settings, strategies as st

import vecfx
from vecfx.brush import (
    Boil,
    Brush,
    LineStyle,
    SurfaceStyle,
    bamboo,
    boil_key,
    constant,
    leaf,
    outline_beziers,
    painterly_lines,
    painterly_surface,
    sample_profile,
    shading,
    skeletons,
    spray_dots,
    stroke_outline,
    validate_boil,
    wobble,
)
from vecfx.brush.polygons import subdivide, triangle_areas, triangulate
from vecfx.brush.profiles import check_profile
from vecfx.brush.spray import frames
from vecfx.control import Seeds
from vecfx.display import CUBIC, LINE, MOVE, Group
from vecfx.effects import ParamError
from vecfx.geometry import sample_beziers
from vecfx.params import item_list, record_field

from helpers import outline_polygon

GUIDES = 33
S = np.linspace(0.0, 1.0, GUIDES)


def arc_skeleton(count=1, radius=400.0, sweep=0.9):
    """Gentle arcs (curvature radius >> width) so offsets measure cleanly."""
    angles = np.linspace(-sweep / 2, sweep / 2, 5)
    control = np.stack([radius * np.sin(angles) + 300, radius * (1 - np.cos(angles)) + 100], -1)
    return skeletons(np.repeat(control[None], count, axis=0), GUIDES)


def side_curves(beziers):
    """Left side (guides 0→G-1) and right side (G-1→0) sampled densely from an open outline."""
    segments = beziers[0]
    left = segments[:GUIDES - 1]
    right = segments[GUIDES - 1 + 2:2 * (GUIDES - 1) + 2]
    return sample_beziers(left, 32), sample_beziers(right, 32)


def distance_to_curve(points, curve):
    return np.min(np.linalg.norm(points[:, None, :] - curve[None, :, :], axis=-1), axis=1)


@pytest.mark.parametrize("left_profile,right_profile", [("constant", "constant"), ("leaf", "leaf"),
                                                        ("bamboo", "leaf"), ((0.2, 1.0, 0.4), "bamboo")])
def test_outline_width_equals_bw_on_both_sides(left_profile, right_profile):
    skeleton = arc_skeleton()
    wl = 9.0 * sample_profile(left_profile, S)[None]
    wr = 5.0 * sample_profile(right_profile, S)[None]
    left_curve, right_curve = side_curves(outline_beziers(skeleton, wl, wr)[:, 0])
    # Measured from the skeleton at every guide and halfway between guides.
    fine = np.linspace(0, 1, 4 * (GUIDES - 1) + 1)
    along = np.stack([np.interp(fine, S, skeleton[0, :, 0]), np.interp(fine, S, skeleton[0, :, 1])], -1)
    dense = skeletons(along[None], len(fine))[0]
    inner = slice(2, -2)
    expected_left = 9.0 * sample_profile(left_profile, fine)
    expected_right = 5.0 * sample_profile(right_profile, fine)
    assert np.allclose(distance_to_curve(dense, left_curve)[inner], expected_left[inner], atol=0.15 + 0.02 * 9.0)
    assert np.allclose(distance_to_curve(dense, right_curve)[inner], expected_right[inner], atol=0.15 + 0.02 * 5.0)
    # The left side is really on the left (screen, y down).
    _, normals = frames(skeleton)
    mid = GUIDES // 2
    assert np.dot(left_curve[len(left_curve) // 2] - skeleton[0, mid], normals[0, mid]) > 0


def test_outline_is_bezier_and_batched():
    skeleton = np.concatenate([arc_skeleton(), arc_skeleton(radius=250.0) + 40])
    wl = np.stack([6.0 * leaf(S), 4.0 * constant(S)])
    vertices, codes = stroke_outline(skeleton, wl, wl)
    assert set(np.unique(codes)) == {MOVE, CUBIC, 3}
    assert (codes == MOVE).sum() == 2 and LINE not in codes
    one, _ = stroke_outline(skeleton[:1], wl[:1], wl[:1])
    assert np.allclose(vertices[:len(one)], one)


def test_rect_footprint_has_flat_ends_and_closed_skeleton_makes_a_ring():
    skeleton = arc_skeleton()
    beziers = outline_beziers(skeleton, np.full((1, GUIDES), 5.0), np.full((1, GUIDES), 5.0), cap="butt")[0, 0]
    end_cap = beziers[GUIDES - 1:GUIDES + 1]
    tangent = skeleton[0, -1] - skeleton[0, -2]
    # Flat: every point of the end cap lies on the normal line through the last guide.
    offsets = (end_cap.reshape(-1, 2) - skeleton[0, -1]) @ (tangent / np.linalg.norm(tangent))
    assert np.all(np.abs(offsets) < 1e-6)
    angles = np.linspace(0, 2 * np.pi, 9)[:-1]
    ring = skeletons(np.stack([200 + 80 * np.cos(angles), 150 + 50 * np.sin(angles)], -1)[None], 48, closed=True)
    rings = outline_beziers(ring, np.full((1, 48), 4.0), np.full((1, 48), 4.0), closed=True)[0]
    outer, inner = (sample_beziers(r, 8) for r in rings)

    def area(p):
        return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])

    assert np.sign(area(outer)) == -np.sign(area(inner)) and abs(area(outer)) > abs(area(inner))


def test_spray_counts_follow_density():
    count = 60
    control = np.stack([np.linspace(20, 620, 4), np.full(4, 100.0)], -1)
    skeleton = skeletons(np.repeat(control[None], count, axis=0), GUIDES)
    density = 4.0 + 30.0 * S ** 2
    spray = spray_dots(skeleton, 2.0, 2.0, density[None].repeat(count, 0), Seeds(3), colors="#223344",
                       brush=Brush(footprint="rect"))
    # Rectangular footprints tile the band: a dot belongs to the guide nearest its s.
    footprint = np.round(spray.s * (GUIDES - 1)).astype(int)
    per_guide = np.bincount(footprint, minlength=GUIDES) / count
    inner = slice(1, -1)        # end footprints are half-width (clipped at the ends)
    assert np.allclose(per_guide[inner], density[inner], rtol=0.12, atol=0.6)
    totals = np.bincount(spray.stroke, minlength=count)
    assert np.all(np.abs(totals - density.sum()) <= GUIDES)


@pytest.mark.parametrize("footprint,spray", [("circle", "uniform"), ("circle", "gradient"), ("rect", "uniform"),
                                             ("rect", "gradient")])
def test_spray_stays_in_the_footprints_envelope(footprint, spray):
    skeleton = arc_skeleton(count=4)
    wl, wr = 8.0 * bamboo(S)[None].repeat(4, 0), 5.0 * leaf(S)[None].repeat(4, 0)
    dots = spray_dots(skeleton, wl, wr, 20.0, Seeds(1), colors=["#102030", "#405060"], weights=[1, 3],
                      brush=Brush(footprint=footprint, spray=spray))
    assert len(dots.centers) > 1000
    distance = distance_to_curve(dots.centers, skeleton[0])
    step = np.linalg.norm(np.diff(skeleton[0], axis=0), axis=1).max()
    assert np.all(distance <= 8.0 + step)
    if spray == "gradient":
        uniform = spray_dots(skeleton, wl, wr, 20.0, Seeds(1), colors="#102030",
                             brush=Brush(footprint=footprint, spray="uniform"))
        assert np.median(distance) < np.median(distance_to_curve(uniform.centers, skeleton[0]))


def test_spray_colors_follow_weights_and_ids_keep_a_strokes_look():
    skeleton = arc_skeleton(count=3)
    a = spray_dots(skeleton, 4.0, 4.0, 40.0, Seeds(5), colors=["#ff0000", "#0000ff"], weights=[3, 1],
                   brush=Brush(variance=0.0), ids=[10, 11, 12])
    red = np.mean(a.colors[:, 0] > 0.5)
    assert 0.68 < red < 0.82
    b = spray_dots(skeleton[1:], 4.0, 4.0, 40.0, Seeds(5), colors=["#ff0000", "#0000ff"], weights=[3, 1],
                   brush=Brush(variance=0.0), ids=[11, 12])
    assert np.array_equal(a.centers[a.stroke == 1], b.centers[b.stroke == 0])


def test_profiles():
    assert leaf(0.0) == pytest.approx(0) and leaf(1.0) == pytest.approx(0) and leaf(0.5) == pytest.approx(1)
    s = np.linspace(0, 1, 201)
    values = bamboo(s)
    assert s[np.argmax(values)] == pytest.approx(0.15, abs=0.01) and values.max() == pytest.approx(1)
    assert values[-1] == pytest.approx(0) and np.all(np.diff(values[s > 0.15]) <= 1e-12)
    assert np.allclose(sample_profile((0.0, 1.0, 0.0), [0.25, 0.5]), [0.5, 1.0])
    assert np.allclose(sample_profile(lambda x: 1 - x, s), 1 - s)
    for bad in ("oak", (1.0,), (1.0, -2.0), (1.0, float("nan")), 3):
        with pytest.raises(ValueError):
            check_profile(bad)


def test_boil_key_and_validation():
    assert boil_key(None, 7) is None
    assert [boil_key(Boil(on=2), t) for t in range(5)] == [0, 0, 1, 1, 2]
    assert validate_boil(3) == Boil(on=3)
    assert validate_boil({"on": 2, "amplitude": 0.5}) == Boil(2, 0.5)
    for bad, message in [({"on": 0}, "boil.on"), ({"on": 2, "amplitude": -1}, "boil.amplitude"),
                         ({"on": 2, "speed": 1}, "boil.speed"), ({"amplitude": 1}, "boil.on"), ("x", "on = N")]:
        with pytest.raises(ValueError, match=message.replace(".", r"\.")):
            validate_boil(bad)
    points = np.zeros((4, 2))
    still = wobble(points, Seeds(1), np.arange(4), None, 5)
    assert np.array_equal(still, points)
    moved = [wobble(points, Seeds(1), np.arange(4), Boil(2, 1.5), t) for t in range(3)]
    assert np.array_equal(moved[0], moved[1]) and not np.array_equal(moved[1], moved[2])
    assert np.abs(moved[2]).max() <= 1.5


def test_painterly_lines_keep_their_wobble_per_segment():
    lines = [np.array([[10.0, 10.0], [200.0, 30.0], [220.0, 160.0]]), np.array([[30.0, 200.0], [300.0, 190.0]])]
    style = LineStyle(step=4.0, jitter=1.5)
    both = painterly_lines(lines, "#334455", Seeds(2), ids=[0, 1], style=style)
    alone = painterly_lines(lines[1:], "#334455", Seeds(2), ids=[1], style=style)

    def vertices(paths):
        return np.concatenate([p.vertices for p in paths])

    again = painterly_lines(lines, "#334455", Seeds(2), ids=[0, 1], style=style)
    assert np.array_equal(vertices(both), vertices(again))
    second = vertices(alone)
    # Line 1's sub-segments are the same whether or not line 0 is drawn.
    found = vertices(both)
    assert all(np.any(np.all(np.isclose(found, point), axis=1)) for point in second[::7])
    # Jitter stays within V(LineP) plus the sub-segment's width and overshoot.
    along = found[(found[:, 1] > 185) & (found[:, 0] > 40) & (found[:, 0] < 290)]
    line_y = 200.0 - 10.0 * (along[:, 0] - 30.0) / 270.0
    assert np.all(np.abs(along[:, 1] - line_y) <= 1.5 + style.width)


@settings(max_examples=15, deadline=None)
@given(st.integers(min_value=3, max_value=11), st.integers(min_value=0, max_value=10_000))
def test_triangulation_and_subdivision_cover_the_polygon(corners, seed):
    rng = np.random.default_rng(seed)
    # Star-shaped about the centre with angular gaps under pi: simple, often concave.
    angles = (np.arange(corners) + rng.uniform(0.1, 0.9, corners)) * 2 * np.pi / corners
    radii = rng.uniform(30, 100, corners)
    polygon = np.stack([200 + radii * np.cos(angles), 200 + radii * np.sin(angles)], -1)
    area = shapely.Polygon(polygon).area
    triangles, owner = triangulate([polygon])
    assert triangle_areas(triangles).sum() == pytest.approx(area, rel=1e-9)
    pieces, owner = subdivide(triangles, owner, 150.0)
    assert triangle_areas(pieces).sum() == pytest.approx(area, rel=1e-9)
    assert triangle_areas(pieces).max() <= 150.0


def test_surface_particles_stay_inside_except_the_diffusion_band():
    polygons = [np.array([[20.0, 20.0], [180.0, 20.0], [180.0, 80.0], [80.0, 80.0], [80.0, 170.0], [20.0, 170.0]]),
                np.array([[220.0, 40.0], [300.0, 30.0], [330.0, 150.0], [240.0, 170.0]])]
    style = SurfaceStyle(piece=18.0, particles=12.0, particle_jitter=4.0, bleed=5.0, bleed_density=1.0)
    surface = painterly_surface(polygons, np.array([shading.rgba("#aa8866"), shading.rgba("#6688aa")]), Seeds(4),
                                style=style)
    shapes = [shapely.Polygon(p) for p in polygons]
    union = shapely.union_all(shapes)
    inside = shapely.contains_xy(union.buffer(1e-6), surface.particles.centers[:, 0], surface.particles.centers[:, 1])
    assert len(surface.particles.centers) > 200 and inside.all()
    boundary = shapely.union_all([s.boundary for s in shapes])
    bleed = surface.bleed.centers
    distance = shapely.distance(boundary, shapely.points(bleed))
    assert len(bleed) > 300 and np.all(distance <= 5.0 + 1e-6)
    outside = ~shapely.contains_xy(union, bleed[:, 0], bleed[:, 1])
    assert 0.5 < outside.mean() < 0.95           # most bleed outward, some lies just inside
    assert [g.name for g in surface.groups()] == ["wash", "particles", "boundaries"]


def test_item_list_errors_name_the_item():
    validate = item_list("strokes", {"points": record_field("points", required=True),
                                     "width": record_field("number", low=0.0, low_open=True)})
    good = validate([{"points": [[0, 0], [1, 1]], "width": 2}])
    assert good[0].width == 2.0 and good[0].points == ((0.0, 0.0), (1.0, 1.0))
    cases = [([{"points": [[0, 0], [1, 1]]}, {"points": [[0, 0], [1, 1]], "width": -1}], r"strokes\[1\]\.width"),
             ([{"width": 3}], r"strokes\[0\]\.points: missing"),
             ([{"points": [[0, 0], [1, "a"]]}], r"strokes\[0\]\.points\[1\]\[1\]"),
             ([{"points": [[0, 0], [1, 1]], "size": 3}], r"strokes\[0\]\.size: unknown key"),
             ("nope", r"strokes: must be a list")]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            validate(value)


def test_lighting_shifts_value_and_hue():
    base = shading.rgba("#a08060")
    lit = shading.light(base, 0.9, pivot=0.5, contrast=2.0, light_color="#fff0c0", shadow_color="#303060")
    shaded = shading.light(base, 0.1, pivot=0.5, contrast=2.0, light_color="#fff0c0", shadow_color="#303060")
    assert lit[:3].sum() > base[:3].sum() > shaded[:3].sum()

    def hue(c):
        return colorsys.rgb_to_hsv(*c[:3])[0]

    assert hue(base) < hue(lit) < hue(shading.rgba("#fff0c0"))           # toward the light's (yellower) hue
    assert shaded[2] / shaded[:3].sum() > base[2] / base[:3].sum()      # cooler shadow
    assert np.array_equal(shading.light(base, 0.5, pivot=0.5, contrast=2.0, light_color="#fff", shadow_color="#000"),
                          base)


# --- colour along s ---------------------------------------------------------------------------

RED_TO_BLUE = [[0.0, "#ff0000"], [1.0, "#0000ff"]]
ALONG_POINTS = [[40.0, 200.0], [180.0, 170.0], [320.0, 220.0], [460.0, 190.0]]


def stroke_node(effect_scene, **stroke):
    frame = effect_scene("strokes", strokes=[{"points": ALONG_POINTS, "width": 40, "variance": 0, **stroke}],
                         background="#ffffff").frame(0)
    return frame.root.find("strokes/strokes").children


@pytest.mark.parametrize("mode", ["solid", "wet"])
def test_an_outline_runs_through_its_colours_along_s_without_seams(mode, effect_scene):
    banded = stroke_node(effect_scene, mode=mode, colors_along=RED_TO_BLUE, profile="constant")[0]
    plain = stroke_node(effect_scene, mode=mode, colors=["#ff0000"], profile="constant")[0]
    assert banded.opacity == pytest.approx(1.0 if mode == "solid" else 0.85)
    bands = banded.children
    fills = np.array([band.fill.rgba for band in bands])
    assert len(bands) >= 16 and np.all(fills[:, 3] == 1)                   # opaque inside the stroke's opacity
    assert fills[0, 0] > 0.95 and fills[-1, 2] > 0.95
    assert np.all(np.diff(fills[:, 0]) < 0) and np.all(np.diff(fills[:, 2]) > 0)
    # Bands follow the skeleton from s = 0 to 1, together cover exactly the one-colour
    # outline, and each overlaps the next (no anti-aliased gap between abutting edges).
    polygons = [outline_polygon(band) for band in bands]
    starts = np.array([p.centroid.x for p in polygons])
    assert np.all(np.diff(starts) > 0)
    union = shapely.union_all(polygons)
    outline = outline_polygon(plain)
    assert union.symmetric_difference(outline).area < 1e-3 * outline.area
    assert all(a.intersection(b).area > 1.0 for a, b in zip(polygons[:-1], polygons[1:]))


def test_translucent_colours_along_s_are_not_painted_twice_where_bands_overlap(effect_scene):
    """A common opacity goes to the group over opaque bands; an opacity that varies along s
    gives bands that meet edge to edge (each point covered once)."""
    even = stroke_node(effect_scene, mode="solid", profile="constant",
                       colors_along=[[0.0, "#ff000080"], [1.0, "#0000ff80"]])[0]
    assert even.opacity == pytest.approx(128 / 255) and all(band.fill.rgba[3] == 1 for band in even.children)
    fading = stroke_node(effect_scene, mode="solid", profile="constant",
                         colors_along=[[0.0, "#ff0000ff"], [1.0, "#0000ff40"]])[0]
    polygons = [outline_polygon(band) for band in fading.children]
    assert fading.opacity == 1.0 and len(polygons) >= 8
    assert all(a.intersection(b).area < 1e-6 * a.area for a, b in zip(polygons[:-1], polygons[1:]))


def test_a_ring_runs_through_its_colours_around_and_its_bands_cover_it(effect_scene):
    angles = np.linspace(0, 2 * np.pi, 9)[:-1]
    ring = np.stack([250 + 80 * np.cos(angles), 200 + 50 * np.sin(angles)], -1).tolist()
    stroke = {"points": ring, "closed": True, "width": 12, "variance": 0, "mode": "solid", "profile": "constant",
              "colors_along": RED_TO_BLUE}
    frame = effect_scene("strokes", strokes=[stroke]).frame(0)
    bands = frame.root.find("strokes/strokes").children[0].children
    guides = 32
    assert len(bands) == guides                   # the layer's default guides, one band per interval
    union = shapely.union_all([outline_polygon(band) for band in bands])
    skeleton = skeletons(np.array(ring)[None], guides, closed=True)[0]
    # The ring's band, 6 px either side of its skeleton, is covered all the way round (a
    # tolerance for the spline sides against the guides' chords); its hole stays open.
    band = shapely.Polygon(skeleton).buffer(5).difference(shapely.Polygon(skeleton).buffer(-5))
    assert band.difference(union).area < 1e-9 * band.area and union.area < 1.1 * band.area * 6 / 5
    assert not union.contains(shapely.Point(250, 200))


def test_spray_picks_from_the_colours_and_weights_at_each_dots_s():
    skeleton = arc_skeleton(count=2)
    palettes = np.broadcast_to(np.stack([shading.rgba("#ff0000"), shading.rgba("#0000ff")]), (2, GUIDES, 2, 4))
    weights = np.stack([1 - S, S], axis=-1)[None].repeat(2, axis=0)      # all red at s = 0, all blue at s = 1
    dots = spray_dots(skeleton, 4.0, 4.0, 60.0, Seeds(2), colors=palettes, weights=weights,
                      brush=Brush(variance=0.0, footprint="rect"))
    red = dots.colors[:, 0] > 0.5
    for low in np.linspace(0, 0.8, 5):
        inside = (dots.s >= low) & (dots.s < low + 0.2)
        assert np.mean(red[inside]) == pytest.approx(1 - (low + 0.1), abs=0.08)


def test_weights_along_s_move_the_outline_to_the_heaviest_colour_there(effect_scene):
    node = stroke_node(effect_scene, mode="solid", colors=["#ff0000", "#0000ff"],
                       weights_along=[[0.0, 3, 1], [0.4, 3, 1], [0.6, 1, 3], [1.0, 1, 3]])[0]
    fills = {band.fill.hex_rgb() for band in node.children}
    assert fills == {"#ff0000", "#0000ff"} and node.children[0].fill.hex_rgb() == "#ff0000"


@pytest.mark.parametrize("stroke,message", [
    ({"colors": ["#ff0000"], "colors_along": RED_TO_BLUE}, r"strokes\[0\]\.colors_along: give colors or"),
    ({"colors_along": [[0.0, "#ff0000"], [0.0, "#0000ff"]]}, r"colors_along\[1\]: s \(first entry\) must rise"),
    ({"colors_along": [[0.0, "#ff0000"], [1.0, "bluish"]]}, r"colors_along\[1\]: entry 1: 'bluish' is not"),
    ({"colors_along": [[0.0, "#ff0000"], [1.2, "#0000ff"]]}, r"colors_along\[1\]: s \(first entry\) must be"),
    ({"colors_along": [[0.0, "#ff0000", "#00ff00"], [1.0, "#0000ff"]]}, r"strokes\[0\]\.colors_along\[1\]: every"),
    ({"colors_along": [[0.5, "#ff0000"]]}, r"strokes\[0\]\.colors_along: must be a list of 2"),
    ({"colors_along": RED_TO_BLUE, "weights_along": [[0.0, 1, 2], [1.0, 2, 1]]},
     r"strokes\[0\]\.weights_along: needs one weight per colour \(1\)"),
    ({"weights_along": [[0.0, 1, 2], [1.0, -2, 1]]}, r"strokes\[0\]\.weights_along\[1\]: entry 1: a weight must be"),
    ({"weights_along": [[0.0, 0, 0], [1.0, 2, 1]]}, r"strokes\[0\]\.weights_along\[0\]: the weights must have"),
])
def test_bad_colour_keys_name_the_key(stroke, message, effect_scene):
    with pytest.raises(ParamError, match=message):
        effect_scene("strokes", strokes=[{"points": ALONG_POINTS, **stroke}])


def test_the_lotus_petals_run_from_white_at_the_heart_to_pink_at_the_tips():
    scene = vecfx.load(FilePath(__file__).resolve().parent.parent / "samples" / "brushes.toml")
    petals = [node for node in scene.frame(0).root.find("lotus/strokes").children
              if node.name.startswith("wet-") and isinstance(node, Group)]
    assert len(petals) == 15
    for petal in petals:
        heart, tip = (np.array(band.fill.rgba[:3]) for band in (petal.children[0], petal.children[-1]))
        assert heart.min() > 0.8 and heart[0] - heart[1] < 0.12     # nearly white
        assert tip[0] - tip[1] > 0.2 and tip.mean() < heart.mean() - 0.1      # pink
