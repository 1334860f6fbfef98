"""The SVG of record as compositing tools read it: clip groups (holdouts), transparent
frames, ids that hold across frames and are valid from any name, and a frame's view.

Pixels are checked through resvg (and Chromium where it is installed), the renderers
users open the files with; ids are checked by walking the display list and the SVG tree
side by side, so that each SVG element is known by the display-list node it draws.
"""

from __future__ import annotations

import os
import re
import subprocess
from collections import Counter, defaultdict

import numpy as np
import pytest
from lxml import etree

import vecfx
from vecfx import render
from vecfx.display import Color, Dots, Frame, Group, LinearGradient, Path, element_id, polyline
from vecfx.render.base import dot_color_groups

from helpers import png_pixels, resvg_pixels
from svg_reference import svg_bytes as reference_svg_bytes
from svg_validation import assert_valid_svg

SVG = "{http://www.w3.org/2000/svg}"
LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"
# What element_id gives: an XML 1.0 NCName of ASCII letters, digits, '_', '.' and '-'.
XML_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_.-]*")
RED, WHITE = Color(1, 0, 0), Color(1, 1, 1)
SAMPLES = os.path.join(os.path.dirname(os.path.dirname(__file__)), "samples")


def rectangle(x0, y0, x1, y1):
    """A closed rectangle, clockwise on screen whatever its size, so that holes cut in a
    rectangle with rectangles wind the same way as it (holes only under even-odd)."""
    return polyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], closed=True)


def rectangles(*corners) -> tuple[np.ndarray, np.ndarray]:
    pieces = [rectangle(*corner) for corner in corners]
    return np.concatenate([p[0] for p in pieces]), np.concatenate([p[1] for p in pieces])


def svg_tree(frame: Frame):
    return etree.fromstring(render.svg_bytes(frame), etree.XMLParser(recover=False))


# --- Group.clip ------------------------------------------------------------------------

def holdout_frame(background=WHITE) -> Frame:
    """A red cover filling the frame in a holdout group, as the scene nests them in
    layers: the layer moves by (10, 6), the holdout scales by 2 and is clipped to a
    rectangle with two holes in its own coordinates. On the 200x160 output the rectangle
    is (10..200, 6..160), the holes (30..50, 26..46) and (110..150, 106..146)."""
    cover = Path("cover", *rectangle(-20, -20, 120, 100), fill=RED)
    clip = Path("silhouettes", *rectangles((0, 0, 95, 77), (10, 10, 20, 20), (50, 50, 70, 70)))
    holdout = Group("holdout", (cover,), transform=(2, 0, 0, 2, 0, 0), clip=clip)
    return Frame(200, 160, Group("scene", (Group("layer", (holdout,), transform=(1, 0, 0, 1, 10, 6)),)), background)


def test_a_clip_is_an_even_odd_clip_path_in_the_groups_own_coordinates():
    tree = svg_tree(holdout_frame())
    (clip,) = tree.iter(f"{SVG}clipPath")
    assert clip.get("id") == "layer-holdout-clip" and clip.get("clipPathUnits") == "userSpaceOnUse"
    assert clip.getparent().tag == f"{SVG}defs"
    (outline,) = clip
    assert outline.get("clip-rule") == "evenodd" and outline.get("d").count("M") == 3
    (holdout,) = [group for group in tree.iter(f"{SVG}g") if group.get("id") == "layer-holdout"]
    assert holdout.get("clip-path") == "url(#layer-holdout-clip)" and holdout.get("transform") == "matrix(2 0 0 2 0 0)"


def test_resvg_shows_the_background_inside_a_clips_holes():
    """Even-odd with holes wound as the outer rectangle (nonzero would fill them), and
    the clip moved with the group's own transform and its parent's (in the parent's
    coordinates the holes would be at 10..20 and 50..70, in the output's at 20..40 and
    100..140)."""
    pixels = resvg_pixels(holdout_frame())
    for x, y in [(40, 36), (130, 126)]:          # inside the holes: the white background
        np.testing.assert_allclose(pixels[y, x], [255, 255, 255, 255])
    for x, y in [(15, 15), (22, 22), (60, 60), (105, 105), (80, 40), (170, 120)]:    # elsewhere: the cover
        np.testing.assert_allclose(pixels[y, x], [255, 0, 0, 255])
    np.testing.assert_allclose(pixels[2, 2], [255, 255, 255, 255])    # outside the clip's rectangle


def test_an_empty_clip_hides_everything_and_a_clipped_root_is_written():
    cover = Path("cover", *rectangle(0, 0, 40, 30), fill=RED)
    empty = Path("nothing", np.zeros((0, 2)), np.zeros(0))
    hidden = Frame(40, 30, Group("scene", (Group("layer", (cover,), clip=empty),)), WHITE)
    assert (resvg_pixels(hidden) == 255).all()
    clipped_root = Frame(40, 30, Group("scene", (cover,), clip=Path("c", *rectangle(0, 0, 20, 30))), WHITE)
    pixels = resvg_pixels(clipped_root)
    np.testing.assert_allclose(pixels[15, 10], [255, 0, 0, 255])
    np.testing.assert_allclose(pixels[15, 30], [255, 255, 255, 255])


# --- transparency ----------------------------------------------------------------------

def background_rectangles(frame: Frame) -> list:
    return [element for element in svg_tree(frame) if element.tag == f"{SVG}rect"]


def test_a_transparent_frame_has_no_background_and_a_faint_one_a_valid_opacity():
    layer = Group("layer", (Path("cover", *rectangle(0, 0, 10, 10), fill=RED),))
    for background in (None, Color(0.2, 0.4, 0.6, 0.0)):
        assert background_rectangles(Frame(40, 30, Group("scene", (layer,)), background)) == []
    (rect,) = background_rectangles(Frame(40, 30, Group("scene", (layer,)), Color(0.2, 0.4, 0.6, 0.5)))
    assert dict(rect.attrib) == {"id": "background", "fill": "#336699", "fill-opacity": "0.5", "x": "0", "y": "0",
                                 "width": "40", "height": "30"}


def transparent_frames():
    """A drawn square on nothing, on a half-transparent blue, and a campfire scene on
    `transparent`: (frame, the alpha expected where nothing is drawn)."""
    square = Group("layer", (Path("square", *rectangle(10, 10, 30, 30), fill=RED),))
    campfire = vecfx.load(os.path.join(SAMPLES, "campfire.toml"), overrides={"background": "transparent"})
    return [(Frame(64, 48, Group("scene", (square,)), None), 0),
            (Frame(64, 48, Group("scene", (square,)), Color(0, 0, 1, 0.5)), 128),
            (campfire.frame(12), 0)]


def check_alpha(pixels: np.ndarray, frame: Frame, empty_alpha: int) -> None:
    """Where Cairo draws nothing the alpha is `empty_alpha`; where Cairo is opaque the
    SVG renderer draws too."""
    cairo_alpha = png_pixels(render.png_bytes(frame))[..., 3]
    assert pixels.shape[:2] == cairo_alpha.shape
    empty, drawn = np.abs(cairo_alpha - empty_alpha) <= 1, cairo_alpha == 255
    assert empty.mean() > 0.2 and drawn.any()
    assert np.abs(pixels[..., 3][empty] - empty_alpha).max() <= 1
    assert (pixels[..., 3][drawn] > empty_alpha).mean() > 0.99


def test_resvg_keeps_a_transparent_frame_transparent():
    for frame, empty_alpha in transparent_frames():
        check_alpha(resvg_pixels(frame), frame, empty_alpha)


def chromium_pixels(chromium: str, frame: Frame, folder) -> np.ndarray:
    """Chromium's screenshot of the SVG file on a transparent page."""
    source, shot = folder / "frame.svg", folder / "shot.png"
    source.write_bytes(render.svg_bytes(frame))
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--no-first-run", "--disable-background-networking", "--default-background-color=00000000",
                    f"--user-data-dir={folder / 'profile'}", f"--window-size={frame.width},{frame.height}",
                    f"--screenshot={shot}", source.as_uri()],
                   check=True, capture_output=True, timeout=120)
    return png_pixels(shot.read_bytes())


def test_chromium_keeps_a_transparent_frame_transparent(chromium, tmp_path):
    for number, (frame, empty_alpha) in enumerate(transparent_frames()):
        folder = tmp_path / str(number)
        folder.mkdir()
        check_alpha(chromium_pixels(chromium, frame, folder), frame, empty_alpha)


# --- ids -------------------------------------------------------------------------------

def node_keys(frame: Frame) -> list[tuple[tuple, str, str | None]]:
    """(key, tag, group name) for every element the layer tree has, in document order.
    A key is the node's path of (name, which of its same-named siblings it is), and for
    the dots of one color that color."""
    found = []

    def visit(node, key):
        if isinstance(node, Group):
            found.append((key, "g", node.name))
            seen = Counter()
            for child in node.children:
                seen[child.name] += 1
                visit(child, key + ((child.name, seen[child.name]),))
        elif isinstance(node, Path):
            if len(node.codes):
                found.append((key, "path", None))
        elif isinstance(node, Dots):
            found.extend((key + (("color", paint.hex()),), "path", None) for paint, _ in dot_color_groups(node))

    visit(frame.root, ())
    root = frame.root
    wrapped = root.transform is not None or root.opacity < 1.0 or root.clip is not None
    return found if wrapped else found[1:]


def layer_tree(tree) -> list:
    """The <g> and <path> elements of the layer tree in document order (not <defs>)."""
    return [element for element in tree.iter(f"{SVG}g", f"{SVG}path")
            if not any(ancestor.tag == f"{SVG}defs" for ancestor in element.iterancestors())]


def frame_ids(frame: Frame) -> dict[tuple, tuple[str, str | None, str | None]]:
    """{key: (id, fill gradient id, stroke gradient id)} of one frame's SVG, after
    checking that every id is a valid XML id, unique in the document, that groups keep
    their names as labels and that gradients are named after their elements."""
    tree = svg_tree(frame)
    all_ids = [element.get("id") for element in tree.iter() if element.get("id") is not None]
    assert len(all_ids) == len(set(all_ids)), [i for i, n in Counter(all_ids).items() if n > 1][:5]
    assert all(XML_ID.fullmatch(i) for i in all_ids), [i for i in all_ids if not XML_ID.fullmatch(i)][:5]
    gradients = {element.get("id") for element in tree.iter(f"{SVG}linearGradient", f"{SVG}radialGradient")}
    keys, elements = node_keys(frame), layer_tree(tree)
    assert [tag for _, tag, _ in keys] == [etree.QName(element).localname for element in elements]
    found = {}
    for (key, _, name), element in zip(keys, elements):
        if name is not None:
            assert element.get(LABEL) == name
        references = []
        for role in ("fill", "stroke"):
            value = element.get(role) or ""
            reference = value[5:-1] if value.startswith("url(#") else None
            if reference is not None:
                assert reference == f"{element.get('id')}-{role}" and reference in gradients
            references.append(reference)
        found[key] = (element.get("id"), *references)
    return found


# storm-3d's frames take ~2.5 s each (hundreds of thousands of texture dots): out of the quick loop.
@pytest.mark.parametrize("sample, frames", [("campfire", range(48)),
                                            pytest.param("storm-3d", range(60, 108), marks=pytest.mark.slow)])
def test_ids_hold_across_frames(sample, frames):
    """Every element that exists in several of 48 frames has the same id (and the same
    gradient ids) in each; campfire's gradients once were renumbered per frame (storm-3d,
    orbit and zoom, has repeated sibling names and dots of many colors)."""
    scene = vecfx.load(os.path.join(SAMPLES, f"{sample}.toml"))
    seen, frames_with_gradients = defaultdict(set), Counter()
    for index in frames:
        for key, ids in frame_ids(scene.frame(index)).items():
            seen[key].add(ids)
            frames_with_gradients[key] += ids[1] is not None
    moved = {key: sorted(ids) for key, ids in seen.items() if len(ids) > 1}
    assert not moved, list(moved.items())[:5]
    assert len(seen) > 50
    assert sample != "campfire" or sum(count >= 24 for count in frames_with_gradients.values()) >= 5


def test_ids_do_not_move_when_other_elements_come_and_go():
    """An element's id and its gradient's depend on its own place only: a layer, an
    element of the same name elsewhere and siblings of other names added before it leave
    both alone; siblings that share a name (or an id) are numbered among themselves."""
    gradient = LinearGradient((0, 0), (10, 0), ((0.0, RED), (1.0, WHITE)))
    square = rectangle(0, 0, 10, 10)

    def rain_paths(extra: bool) -> list[tuple[str, str]]:
        before = (Path("early", *square, fill=gradient), Path("drop", *square, fill=gradient)) if extra else ()
        parts = Group("parts", before + (Path("drop", *square, fill=gradient), Path("drop", *square, fill=RED),
                                         Path("a b", *square, fill=RED), Path("a/b", *square, fill=gradient)))
        other = (Group("other", (Group("parts", (Path("drop", *square, fill=gradient),)),)),) if extra else ()
        tree = svg_tree(Frame(20, 20, Group("scene", other + (Group("rain", (parts,)),)), WHITE))
        (rain,) = [layer for layer in tree if layer.get("id") == "rain"]
        return [(path.get("id"), path.get("fill")) for path in rain.iter(f"{SVG}path")]

    plain, busy = rain_paths(False), rain_paths(True)
    assert plain == [("rain-parts-drop", "url(#rain-parts-drop-fill)"), ("rain-parts-drop-2", "#ff0000"),
                     ("rain-parts-a-b", "#ff0000"), ("rain-parts-a-b-2", "url(#rain-parts-a-b-2-fill)")]
    # One more `drop` before them renumbers the drops after it, and nothing else.
    assert busy == [("rain-parts-early", "url(#rain-parts-early-fill)"), *plain[:1],
                    ("rain-parts-drop-2", "url(#rain-parts-drop-2-fill)"), ("rain-parts-drop-3", "#ff0000"),
                    *plain[2:]]


HOSTILE_LAYER_NAMES = ["shot 010/rain", "1st-layer", 'say "hi"', "<b>&amp;</b>", "Ünïcødé ☂", "a:b", "雨",
                       ".hidden", "-dash", " padded ", "background"]


def test_hostile_layer_names_give_valid_ids_and_keep_their_labels():
    scene = vecfx.Scene(width=160, height=120, fps=24, frames=4, seed=3, background="#102030")
    for number, name in enumerate(HOSTILE_LAYER_NAMES):
        scene.add(("candle", "light-rain")[number % 2], name=name, space="screen")
    data = render.svg_bytes(scene.frame(2))
    assert_valid_svg(data)
    tree = etree.fromstring(data, etree.XMLParser(recover=False))
    layers = [element for element in tree if element.get(LABEL) is not None]
    assert [layer.get(LABEL) for layer in layers] == HOSTILE_LAYER_NAMES
    assert [layer.get("id") for layer in layers] == [element_id(name) for name in HOSTILE_LAYER_NAMES]
    ids = [element.get("id") for element in tree.iter() if element.get("id") is not None]
    assert all(XML_ID.fullmatch(i) for i in ids) and len(ids) == len(set(ids))
    assert "background-2" in ids        # the layer named `background` keeps its id
    for layer in layers:
        assert all(element.get("id").startswith(layer.get("id") + "-") for element in layer.iter()
                   if element is not layer)


# --- Frame.view ------------------------------------------------------------------------

def test_a_view_scales_the_shot_to_the_output():
    """A 500x400 shot written at 1000x800 with its view rasterises as the 500x400 frame
    upscaled; the background covers the output."""
    scene = vecfx.load(os.path.join(SAMPLES, "river.toml"))
    small = scene.frame(5)
    large = Frame(1000, 800, small.root, small.background, small.index, small.time, view=(0, 0, 500, 400))
    root = svg_tree(large)
    view = [float(value) for value in re.split(r"[\s,]+", root.get("viewBox"))]
    assert (root.get("width"), root.get("height"), view) == ("1000", "800", [0, 0, 500, 400])
    upscaled = np.repeat(np.repeat(resvg_pixels(small), 2, axis=0), 2, axis=1)
    pixels = resvg_pixels(large)
    assert pixels.shape == upscaled.shape
    assert np.abs(pixels - upscaled).mean() < 2.0


def test_a_view_of_part_of_the_drawing_is_covered_by_the_background():
    cover = Group("layer", (Path("square", *rectangle(100, 50, 150, 100), fill=RED),))
    frame = Frame(200, 160, Group("scene", (cover,)), Color(0, 0, 1), view=(75, 37.5, 100, 80))
    (rect,) = background_rectangles(frame)
    assert [rect.get(name) for name in ("x", "y", "width", "height")] == ["75", "37.5", "100", "80"]
    pixels = resvg_pixels(frame)
    np.testing.assert_allclose(pixels[[0, 0, -1, -1], [0, -1, 0, -1]], [[0, 0, 255, 255]] * 4)
    np.testing.assert_allclose(pixels[30, 60], [255, 0, 0, 255])       # (105, 52.5) of the drawing
    np.testing.assert_allclose(pixels[20, 20], [0, 0, 255, 255])       # (85, 47.5): left of and above it


# --- the text writer against svgwrite's elements -----------------------------------------

def test_clips_views_and_backgrounds_give_svgwrites_bytes():
    """What this file checks in pixels, written by the text writer, is what one svgwrite
    element per node writes (the test reference), background keywords and all."""
    layered = holdout_frame().root
    clipped_root = Group("scene", layered.children, transform=(1, 0, 0, 1, 3, 4),
                         clip=Path("c", *rectangle(0, 0, 90, 70)))
    named = Group("scene", (Group("background", (Path("background", *rectangle(0, 0, 5, 5), fill=RED),)),))
    frames = [holdout_frame(), holdout_frame(None), holdout_frame(Color(0, 0, 1, 0.25)),
              holdout_frame(Color(0, 0, 1, 0)), Frame(200, 160, clipped_root, WHITE, view=(10, 8, 100, 80)),
              Frame(20, 20, named, WHITE)]
    frames += [frame for frame, _ in transparent_frames()]
    for frame in frames:
        assert render.svg_bytes(frame) == reference_svg_bytes(frame)
