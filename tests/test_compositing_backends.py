"""Compositing in the Cairo, JSON and Lottie backends: group clips (holdouts), transparent
backgrounds, the frame's view, and PDF page units."""

from __future__ import annotations

import io
import json
import warnings

import numpy as np
import pytest
from PIL import Image
from pypdf import PdfReader

from vecfx.display import CUBIC, Color, Dots, Frame, Group, Path, Stroke, frame_from_json, join_subpaths, polyline
from vecfx.render import json_bytes, lottie as lottie_backend, pdf_bytes, png_bytes
from vecfx.render.cairo_backend import CairoRenderer
from vecfx.render.lottie import frames_document, node_items

from helpers import assert_renderers_agree, png_pixels
from test_backend_contract import cairo_pixels, defaults_only
from test_pdf_units import mediabox, poppler_pixels, river_frame

WHITE, RED, BLUE = Color(1, 1, 1), Color.parse("#e61a1a"), Color.parse("#1a33e6")   # 8-bit exact, as JSON writes them
WIDTH, HEIGHT = 96, 72


def rectangle(x0: float, y0: float, x1: float, y1: float):
    return polyline([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], closed=True)


def disc(cx: float, cy: float, r: float):
    """A circle of four cubic segments (vertices, codes)."""
    k = 0.5523 * r
    vertices = [[cx + r, cy], [cx + r, cy + k], [cx + k, cy + r], [cx, cy + r], [cx - k, cy + r], [cx - r, cy + k],
                [cx - r, cy], [cx - r, cy - k], [cx - k, cy - r], [cx, cy - r], [cx + k, cy - r], [cx + r, cy - k],
                [cx + r, cy]]
    return np.array(vertices, float), np.array([0] + [CUBIC] * 12, np.uint8)


def holdout(*holes) -> Path:
    """A frame-sized clip with `holes` (vertices, codes) cut out, as the scene builds them."""
    return Path("holdout", *join_subpaths([rectangle(-10, -10, WIDTH + 10, HEIGHT + 10), *holes]))


def covering(name: str, paint: Color, opacity: float = 1.0) -> Group:
    """Two overlapping translucent-looking bars: what a group's opacity composites."""
    bars = Path(name, *join_subpaths([rectangle(4, 8, 80, 40), rectangle(30, 20, 92, 66)]), fill=paint)
    return Group(name, (bars,), opacity=opacity)


HOLE_SQUARE = rectangle(20.5, 12.25, 44.5, 30.75)
HOLE_DISC = disc(66.3, 44.7, 11.2)


def clipped_frames() -> list[tuple[str, Frame, Frame]]:
    """(label, a frame with clipped groups, the same drawing without clips where every hole
    is painted over in the background colour afterwards). The clipped groups are drawn
    last, so painting their holes hides what the clip hides and nothing else. The same
    frames serve any backend that clips (compare each backend's render to Cairo's)."""
    background = Color.parse("#203040")
    hole_paint = [Path("hole", *hole, fill=background) for hole in (HOLE_SQUARE, HOLE_DISC)]
    cases = []
    # One holdout with a straight and a curved hole.
    clipped = Group("fx", (covering("bars", RED),), clip=holdout(HOLE_SQUARE, HOLE_DISC))
    cases.append(("holes", (clipped,), (covering("bars", RED), *hole_paint)))
    # A translucent clipped group: the clip cuts the composited group, not each child.
    clipped = Group("fx", (covering("bars", RED, 1.0),), opacity=0.55, clip=holdout(HOLE_SQUARE))
    cases.append(("opacity", (clipped,), (Group("fx", (covering("bars", RED),), opacity=0.55), hole_paint[0])))
    # A translucent group of two paths inside a clipping group: composited, then clipped.
    pair = Group("pair", (covering("bars", RED), Path("bar", *rectangle(10.5, 30.5, 60.5, 50.5), fill=BLUE)),
                 opacity=0.5)
    cases.append(("translucent-inside", (Group("fx", (pair,), clip=holdout(HOLE_SQUARE, HOLE_DISC)),),
                  (pair, *hole_paint)))
    # A faded cel of one path (the renderer's fast path) inside a clip.
    cel = Path("cel", *rectangle(2, 2, 90, 70), fill=BLUE)
    clipped = Group("cel", (cel,), opacity=0.4, clip=holdout(HOLE_DISC))
    cases.append(("faded-cel", (clipped,), (Group("cel", (cel,), opacity=0.4), hole_paint[1])))
    # Nested clips intersect; a clip is given after its group's transform; what follows
    # a clipped group inside another is clipped by the outer clip alone.
    blue = Group("inner", (covering("bars", BLUE, 0.7),), transform=(0.5, 0, 0, 0.5, 33.15, 22.35))
    inner = Group("inner", blue.children, blue.transform, clip=Path("holdout", *join_subpaths(
        [rectangle(-80, -80, 300, 300), disc(66.3, 44.7, 22.4)])))
    green = Path("after", *rectangle(2.5, 2.5, 30.5, 20.5), fill=Color.parse("#33cc33"))
    outer = Group("outer", (inner, green), opacity=0.8, clip=holdout(HOLE_SQUARE))
    cases.append(("nested", (outer,), (Group("outer", (blue, green), opacity=0.8), *hole_paint)))
    return [(label, Frame(WIDTH, HEIGHT, Group("scene", clipped), background),
             Frame(WIDTH, HEIGHT, Group("scene", painted), background)) for label, clipped, painted in cases]


CLIPPED = clipped_frames()
CLIPPED_BY_LABEL = {label: (clipped, painted) for label, clipped, painted in CLIPPED}


def pixels(frame: Frame) -> np.ndarray:
    return png_pixels(png_bytes(frame))


# --- clip in Cairo ------------------------------------------------------------------------

@pytest.mark.parametrize("label, clipped, painted", CLIPPED, ids=[case[0] for case in CLIPPED])
def test_cairo_clips_a_group_as_painting_its_holes_over_does(label, clipped, painted):
    """A backend-contract check of the clip: the clipped render against the same drawing
    with the holes painted in background colour (anti-aliased hole edges apart)."""
    ours, reference = pixels(clipped), pixels(painted)
    difference = np.abs(ours - reference).max(axis=-1)
    # A clip and an overpaint give a hole's edge the same coverage, but where a path's edge
    # shares a pixel with it the overpaint lets the path show through (conflation), and
    # Cairo anti-aliases a fill through a clip a few levels apart from one without.
    assert (difference > 6).mean() < 0.002, label
    assert np.median(difference) == 0, label
    unclipped = pixels(Frame(WIDTH, HEIGHT, Group("scene", painted.root.children[:1]), clipped.background))
    assert (np.abs(ours - unclipped).max(axis=-1) > 16).mean() > 0.05, label    # the holes did show


@pytest.mark.parametrize("label, clipped, painted", CLIPPED, ids=[case[0] for case in CLIPPED])
def test_cairo_batch_methods_keep_the_clip(label, clipped, painted):
    """A faded cel drawn through the clip against one drawn into a group painted through
    it: where a path's edge and the clip's edge share a pixel, Cairo intersects the two
    exactly in the first and multiplies their coverages in the second."""
    fast, _ = cairo_pixels(CairoRenderer, clipped, scale=1.0)
    plain, _ = cairo_pixels(defaults_only(CairoRenderer), clipped, scale=1.0)
    difference = np.abs(fast - plain)
    assert (difference > 2).mean() < 0.005 and difference.max() <= 32, label


def test_the_clip_is_even_odd_and_lifted_after_its_group():
    # Two overlapping squares as one clip: even-odd leaves their overlap out.
    clip = Path("clip", *join_subpaths([rectangle(0, 0, 60, 60), rectangle(30, 30, 90, 70)]))
    # Inside, a path of two overlapping squares is still filled by the nonzero rule.
    inside = Path("inside", *join_subpaths([rectangle(0, 0, 60, 60), rectangle(30, 30, 90, 70)]), fill=RED)
    after = Path("after", *rectangle(0, 0, 96, 72), fill=BLUE.with_alpha(0.5))
    frame = Frame(WIDTH, HEIGHT, Group("scene", (Group("clipped", (inside,), clip=clip), after)), WHITE)
    drawn = pixels(frame)
    red_under_blue, white_under_blue = drawn[10, 10], drawn[45, 45]
    assert red_under_blue[0] > 100 and white_under_blue[0] > 100 and white_under_blue[1] > 100
    assert abs(drawn[45, 45] - drawn[5, 92]).max() <= 1      # the overlap shows the background
    assert red_under_blue[1] < 80 and drawn[65, 80][1] < 80 and drawn[40, 20][1] < 80    # nonzero inside
    over_white = 255 * (np.array(BLUE.rgba[:3]) + 1) / 2
    assert abs(drawn[70, 5, :3] - over_white).max() <= 1    # the later sibling is not clipped


def test_an_empty_clip_hides_the_whole_group():
    frame = Frame(WIDTH, HEIGHT, Group("scene", (Group("gone", (covering("bars", RED),),
                                                       clip=Path("clip", np.zeros((0, 2)), [])),)), WHITE)
    assert (pixels(frame) == 255).all()


def page_content(data: bytes) -> bytes:
    return PdfReader(io.BytesIO(data)).pages[0].get_contents().get_data()


def test_pdf_clips_with_the_even_odd_rule_as_vector():
    clipped, painted = CLIPPED_BY_LABEL["holes"]
    content = page_content(pdf_bytes(clipped))
    assert b"W* n" in content and b"W* n" not in page_content(pdf_bytes(painted))
    assert b"/Image" not in pdf_bytes(clipped)


@pytest.mark.system_tools
@pytest.mark.parametrize("label, clipped, painted", CLIPPED, ids=[case[0] for case in CLIPPED])
def test_poppler_draws_the_pdf_clip_as_cairo_draws_the_png(tmp_path, pdftoppm, label, clipped, painted):
    assert np.abs(poppler_pixels(tmp_path, pdftoppm, pdf_bytes(clipped), 72) - pixels(clipped)).mean() < 1.5


# --- JSON: clip, depth and view written and read back ---------------------------------------

def test_json_round_trips_clips_depths_and_views():
    clipped, _ = CLIPPED_BY_LABEL["nested"]
    ripples = Path("ripples", *join_subpaths([rectangle(1, 1, 5, 5), rectangle(7, 7, 9, 9)]),
                   stroke=Stroke(BLUE, 1.5), depth=[4.5, 12.25])
    pole = Path("pole", *rectangle(40, 10, 44, 60), fill=RED, depth=7.0)
    drops = Dots("drops", [[10, 10], [20, 30], [50, 40]], [1.0, 2.0, 1.5], WHITE, depth=[3.0, 3.5, 9.0])
    root = Group("scene", (*clipped.root.children, ripples, pole, drops))
    frame = Frame(WIDTH * 2, HEIGHT * 2, root, None, 3, 0.125, view=(0.0, 0.0, WIDTH, HEIGHT))
    data = json_bytes(frame)
    form = json.loads(data)
    assert form["view"] == [0, 0, WIDTH, HEIGHT] and form["background"] is None
    outer = form["root"]["children"][0]
    assert outer["clip"]["type"] == "path" and outer["children"][0]["clip"]["codes"][0] == "0"
    assert [child.get("depth") for child in form["root"]["children"][1:]] == [[4.5, 12.25], 7.0, [3.0, 3.5, 9.0]]
    again = frame_from_json(data.decode())
    assert again.view == frame.view and again.root.find("pole").depth == 7.0
    np.testing.assert_array_equal(again.root.find("drops").depth, [3.0, 3.5, 9.0])
    assert json_bytes(again) == data
    # Points come back on the 0.01 px grid: edge pixels may change by a level or two
    # (premultiplied: the colour of a nearly transparent pixel means little).
    premultiplied = [image[..., :3] * image[..., 3:] / 255 for image in (pixels(again), pixels(frame))]
    assert np.abs(premultiplied[0] - premultiplied[1]).max() <= 3


def test_json_writes_no_new_fields_for_frames_without_them():
    text = json_bytes(CLIPPED_BY_LABEL["holes"][1]).decode()
    assert '"clip"' not in text and '"depth"' not in text and '"view"' not in text


# --- transparency ---------------------------------------------------------------------------

TRANSPARENT = Color.parse("transparent")


def translucent_frame(background) -> Frame:
    return Frame(WIDTH, HEIGHT, Group("scene", (Path("veil", *rectangle(10, 10, 50, 50), fill=RED.with_alpha(0.5)),)),
                 background)


def test_png_keeps_straight_alpha_without_a_background():
    drawn = pixels(translucent_frame(None))
    assert abs(drawn[30, 30] - [230, 26, 26, 128]).max() <= 1      # the colour itself, not darkened by alpha
    assert drawn[5, 5, 3] == 0
    assert png_bytes(translucent_frame(TRANSPARENT)) == png_bytes(translucent_frame(None))


def test_pdf_and_json_draw_no_background_when_it_is_transparent():
    nothing = Frame(WIDTH, HEIGHT, Group("scene", ()), TRANSPARENT)
    assert pdf_bytes(nothing) == pdf_bytes(Frame(WIDTH, HEIGHT, Group("scene", ()), None))
    assert b" re" not in page_content(pdf_bytes(nothing)) and b" re" in page_content(
        pdf_bytes(Frame(WIDTH, HEIGHT, Group("scene", ()), WHITE)))
    assert json.loads(json_bytes(nothing))["background"] is None
    assert json.loads(json_bytes(translucent_frame(WHITE)))["background"] == "#ffffffff"


# --- the frame's view -----------------------------------------------------------------------

def shown_at(frame: Frame, width: int, height: int, view) -> Frame:
    return Frame(width, height, frame.root, frame.background, frame.index, frame.time, view)


def test_a_view_scales_the_drawing_to_fill_the_output():
    small = river_frame()
    large = png_pixels(png_bytes(shown_at(small, 1000, 800, (0, 0, 500, 400))))
    upscaled = Image.open(io.BytesIO(png_bytes(small))).convert("RGBA").resize((1000, 800), Image.BILINEAR)
    difference = np.abs(large - np.asarray(upscaled, dtype=float))
    assert large.shape == (800, 1000, 4)
    assert difference.mean() < 3.0 and (difference.max(axis=-1) > 48).mean() < 0.02
    assert np.abs(large[400:, 500:] - large[:400, :500]).mean() > 5      # not a corner copy: the drawing spans it


def test_a_view_moves_and_zooms_as_a_transform_of_the_root_does():
    frame = river_frame()
    zoomed = shown_at(frame, 500, 400, (100.0, 50.0, 250.0, 200.0))
    moved = Frame(500, 400, Group("zoom", (frame.root,), transform=(2, 0, 0, 2, -200, -100)), frame.background)
    np.testing.assert_array_equal(pixels(zoomed), pixels(moved))


def test_the_background_covers_the_output_whatever_the_view():
    frame = Frame(200, 100, Group("scene", (Path("mark", *rectangle(0, 0, 10, 10), fill=RED),)), BLUE,
                  view=(0.0, 0.0, 10.0, 10.0))         # a square view in a wide output: centred, bars at the sides
    drawn = pixels(frame)
    assert abs(drawn[50, 100] - [230, 26, 26, 255]).max() <= 1 and abs(drawn[50, 20] - [26, 51, 230, 255]).max() <= 1
    assert abs(drawn[50, 40] - [26, 51, 230, 255]).max() <= 1 and abs(drawn[50, 60] - [230, 26, 26, 255]).max() <= 1


@pytest.mark.system_tools
def test_poppler_draws_a_viewed_pdf_as_cairo_draws_the_png(tmp_path, pdftoppm):
    frame = shown_at(river_frame(), 750, 600, (0, 0, 500, 400))
    assert mediabox(pdf_bytes(frame)) == (750, 600)
    assert np.abs(poppler_pixels(tmp_path, pdftoppm, pdf_bytes(frame), 72) - pixels(frame)).mean() < 1.5


def test_lottie_scales_a_viewed_frame_to_its_size():
    frame = Frame(40, 30, Group("scene", (Path("mark", *rectangle(2, 3, 10, 12), fill=RED),)), WHITE)
    document = frames_document([shown_at(frame, 80, 60, (0.0, 0.0, 40.0, 30.0))], 24)
    assert (document["w"], document["h"]) == (80, 60)
    (mark,) = [item for item in document["layers"][0]["shapes"] if item["nm"] == "scene"][0]["it"][:1]
    assert mark["it"][0]["ks"]["k"]["v"] == [[4, 6], [20, 6], [20, 24], [4, 24]]
    background = [item for item in document["layers"][0]["shapes"] if item["nm"] == "background"][0]
    assert background["it"][0]["s"]["k"] == [80, 60]


# --- Lottie: holdouts are dropped, with one warning --------------------------------------------

def test_lottie_draws_clipped_groups_unclipped_and_warns_once():
    clipped, painted = CLIPPED_BY_LABEL["nested"]
    unclipped = Frame(WIDTH, HEIGHT, Group("scene", painted.root.children[:1]), clipped.background)
    assert node_items(clipped.root) == node_items(unclipped.root)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        frames_document([clipped, clipped, unclipped, clipped], 24)
        frames_document([unclipped, unclipped], 24)
    assert [warning.category for warning in caught] == [lottie_backend.HoldoutsDropped]
    assert "Lottie can clip only whole layers" in str(caught[0].message)


def test_lottie_leaves_out_a_transparent_background():
    names = [item["nm"] for item in frames_document([translucent_frame(TRANSPARENT)], 24)["layers"][0]["shapes"]]
    assert names == ["scene"]


@pytest.mark.parametrize("label, clipped, painted", CLIPPED, ids=[c[0] for c in CLIPPED])
def test_resvg_draws_the_clips_as_cairo_does(label, clipped, painted):
    assert_renderers_agree(clipped)


def test_resvg_draws_a_view_as_cairo_does():
    assert_renderers_agree(shown_at(river_frame(), 1000, 800, (0, 0, 500, 400)))
