"""The backend contract (vecfx/render/base.py): every optional batch method a backend
overrides draws what the contract's default draws through the required methods (as
matplotlib's check_figures_equal compares two ways of drawing one figure), and a renderer
with only the required methods draws every node of every sample."""

from __future__ import annotations

import collections
import glob
import json
import os
import tracemalloc
from xml.etree import ElementTree

import cairocffi
import numpy as np
import path_data
import pytest

import vecfx
from vecfx.cli import main
from vecfx.display import MOVE, Color, Dots, Frame, Group, Path, Stroke, polyline
from vecfx.render import Renderer, cairo_backend, svg_backend
from vecfx.render.base import dot_color_groups
from vecfx.render.lottie import LottieRenderer, node_items
from vecfx.render.pdf_writer import PdfWriter

from helpers import effect_scene
from test_display import sample_frame
from test_pdf_units import poppler_pixels

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(__file__)), "samples")
# Samples with dots of many colors, faded one-path cels (shimmer, harbour-night) and both.
CONTRACT_SAMPLES = ("shimmer.toml", "harbour-night.toml", "snow.toml", "brushes.toml", "winter-village.toml")
CONTRACT_EFFECTS = ("shimmer", "props", "smoke-puffs", "snow", "painterly")


def effect_frame(name: str, index: int = 17) -> Frame:
    return effect_scene(name, frame_size=(320, 240), seed=0).frame(index)


def transformed_frame() -> Frame:
    """Transforms that keep circles round and one that does not, faded cels of one path
    (solid fill, solid stroke, gradient, fill and stroke) and an invisible group."""
    square = polyline(np.array([[4.0, 4], [40, 4], [40, 40], [4, 40]]), closed=True)
    dots = Dots("spray", [[10, 10], [30, 12], [20, 30]], [3.0, 5.0, 0.4],
                np.array([[1, 0, 0, 1], [0, 1, 0, 0.5], [1, 0, 0, 1]]))
    cels = [Group(f"cel-{k}", (Path("mark", *square, fill, stroke),), opacity=0.4) for k, (fill, stroke) in enumerate([
        (Color(1, 0.9, 0.5, 0.8), None), (None, Stroke(Color(0.1, 0.2, 0.9), 5.0)),
        (sample_frame().root.find("layer/curves").fill, None), (Color(0, 0, 1), Stroke(Color(1, 1, 1), 2.0))])]
    return Frame(96, 80, Group("scene", (
        Group("scaled", (dots,), transform=(1.5, 0, 0, 1.5, 8, 4)),
        Group("sheared", (dots,), transform=(1.0, 0.3, -0.4, 0.8, 40, 20), opacity=0.7),
        Group("gone", (dots,), opacity=0.0),
        *cels,
        sample_frame().root,
    )), Color.parse("#0b1a2b"))


def contract_frames() -> list[tuple[str, Frame]]:
    frames = [("transformed", transformed_frame()), ("sample", sample_frame())]
    for name in CONTRACT_SAMPLES:
        scene = vecfx.load(os.path.join(SAMPLES, name))
        frames.append((name, scene.frame(scene.frames // 2)))
    return frames + [(name, effect_frame(name)) for name in CONTRACT_EFFECTS]


FRAMES = contract_frames()
FRAME_IDS = [label for label, _ in FRAMES]


def defaults_only(renderer_class: type) -> type:
    """`renderer_class` with every optional batch method back to the contract's default."""
    return type(f"Plain{renderer_class.__name__}", (renderer_class,),
                {"draw_faded_path": Renderer.draw_faded_path, "draw_circles": Renderer.draw_circles,
                 "draw_dots": Renderer.draw_dots})


# --- the required methods alone ----------------------------------------------------------

class Recorder(Renderer):
    """Only the required methods: records every node drawn and checks the state handed down."""

    def __init__(self):
        self.drawn: list = []
        self.depth = 0

    def begin_group(self, group, depth):
        assert depth == self.depth
        self.drawn.append(group)
        self.depth += 1
        return depth + 1

    def end_group(self, group, depth):
        assert depth == self.depth
        self.depth -= 1

    def draw_path(self, path, depth):
        assert depth == self.depth
        self.drawn.append(path)

    def draw_dots(self, dots, depth):
        assert depth == self.depth
        self.drawn.append(dots)


def every_sample_frame():
    for path in sorted(glob.glob(os.path.join(SAMPLES, "*.toml"))):
        scene = vecfx.load(path)
        yield os.path.basename(path), scene.frame(1)
    for name in vecfx.effects.names():
        yield name, effect_frame(name)


def test_a_renderer_with_only_the_required_methods_draws_every_node_of_every_sample():
    counted = collections.Counter()
    for label, frame in every_sample_frame():
        recorder = Recorder()
        recorder.draw(frame.root, 0)
        expected = list(frame.root.walk())
        assert [id(node) for node in recorder.drawn] == [id(node) for node in expected], label
        assert recorder.depth == 0, label
        counted.update(type(node).__name__ for node in recorder.drawn)
    assert counted["Group"] > 0 and counted["Path"] > 0 and counted["Dots"] > 0


def test_a_renderer_without_a_required_method_cannot_be_made():
    class NoPaths(Renderer):
        def begin_group(self, group, state):
            return state

        def end_group(self, group, state):
            pass

    with pytest.raises(TypeError, match="draw_path"):
        NoPaths()


class PathRecorder(Renderer):
    """The three required methods only: dots reach it through the default `draw_dots`."""

    def __init__(self):
        self.paths: list = []

    def begin_group(self, group, state):
        return state

    def end_group(self, group, state):
        pass

    def draw_path(self, path, state):
        self.paths.append(path)


def test_the_default_draw_dots_fills_each_color_as_one_path_of_circles():
    colors = np.array([[1, 0, 0, 1], [0, 0, 1, 0.5], [1, 0, 0, 1]])
    dots = Dots("spray", [[10, 10], [30, 12], [20, 30]], [3.0, 5.0, 0.4], colors)
    recorder = PathRecorder()
    recorder.draw(Group("root", (dots,)))
    assert [(path.name, path.fill.hex()) for path in recorder.paths] == [("spray-ff0000ff", "#ff0000ff"),
                                                                          ("spray-0000ff80", "#0000ff80")]
    assert [int(np.count_nonzero(path.codes == MOVE)) for path in recorder.paths] == [2, 1]   # one per circle


def test_the_walker_refuses_what_is_not_a_node():
    with pytest.raises(TypeError, match="not a display-list node"):
        Recorder().draw(Group("scene", ("not a node",)), 0)


# --- Cairo: the faded cel and the dots --------------------------------------------------

class CountingLibrary:
    def __init__(self):
        self.calls = collections.Counter()

    def __getattr__(self, name):
        self.calls[name] += 1
        return getattr(cairocffi.cairo, name)


def cairo_pixels(renderer_class: type, frame: Frame, scale: float = 0.5) -> tuple[np.ndarray, collections.Counter]:
    """The frame drawn on an image surface by `renderer_class` (pixels as int, Cairo calls)."""
    surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, round(frame.width * scale), round(frame.height * scale))
    context = cairocffi.Context(surface)
    context.scale(scale, scale)
    library = CountingLibrary()
    renderer_class(context, library).draw_frame(frame)
    surface.flush()
    pixels = np.frombuffer(bytes(surface.get_data()), dtype=np.uint8).reshape(surface.get_height(), -1)
    return pixels[:, :surface.get_width() * 4].astype(int), library.calls


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_cairo_batch_methods_draw_what_the_defaults_draw(label, frame):
    fast, fast_calls = cairo_pixels(cairo_backend.CairoRenderer, frame)
    plain, plain_calls = cairo_pixels(defaults_only(cairo_backend.CairoRenderer), frame)
    # A faded cel's color alpha against a composited group: 8-bit rounding apart.
    assert np.abs(fast - plain).max() <= 2, label
    if fast_calls["cairo_push_group"] < plain_calls["cairo_push_group"]:
        return      # the faded-cel path was taken; circles alone must match exactly
    np.testing.assert_array_equal(fast, plain)


def test_the_cairo_fast_paths_are_taken():
    frame = transformed_frame()
    _, fast = cairo_pixels(cairo_backend.CairoRenderer, frame)
    _, plain = cairo_pixels(defaults_only(cairo_backend.CairoRenderer), frame)
    assert plain["cairo_push_group"] - fast["cairo_push_group"] == 2   # the two single-paint cels


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_pdf_pen_width_dots_look_like_the_default_circles(label, frame):
    """PDF dots (round-capped zero-length strokes by pen-width class) drawn on an image
    surface, against the default four-Bézier circles: a dot's radius moves by at most
    1/128 px or 0.5%, and Cairo's stroker approximates the cap's circle."""
    strokes, stroke_calls = cairo_pixels(cairo_backend.PdfRenderer, frame, scale=1.0)
    circles, _ = cairo_pixels(defaults_only(cairo_backend.CairoRenderer), frame, scale=1.0)
    difference = np.abs(strokes - circles)
    assert difference.mean() < 0.1, label
    assert (difference > 16).mean() < 0.002, label
    if any(True for node in frame.root.walk() if type(node) is Dots and len(node.centers)):
        assert stroke_calls["cairo_stroke"] > 0


# --- PDF: dots in one batch per node, round-capped dots, faded cels ------------------------

def pdf_document(writer_class: type, frame: Frame) -> bytes:
    return writer_class(frame).document("contract")


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_pdf_dots_in_one_batch_write_what_a_batch_per_color_writes(label, frame):
    """The writer's draw_dots (all of a node's colors in one batch, formatted at once)
    against the contract's default (one draw_circles per color): the same bytes."""
    per_color = type("PerColorPdfWriter", (PdfWriter,), {"draw_dots": Renderer.draw_dots})
    assert pdf_document(PdfWriter, frame) == pdf_document(per_color, frame), label


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_pdf_batch_methods_look_like_the_defaults(tmp_path, pdftoppm, label, frame):
    """Poppler's raster of the writer's pages against the defaults' (four-Bézier circles
    filled per color, a faded cel as a transparency group): round-capped dots by pen-width
    class move a dot's radius by at most 1/128 px or 0.5%, and a faded cel's alpha against
    a composited group is 8-bit rounding apart. At 2 device pixels per frame pixel:
    poppler snaps stroke edges to device pixels (stroke adjustment, as Acrobat does)
    outside transparency groups, which at 1:1 moves a cel's edge by up to half a pixel."""
    fast = poppler_pixels(tmp_path, pdftoppm, pdf_document(PdfWriter, frame), 144)
    plain = poppler_pixels(tmp_path, pdftoppm, pdf_document(defaults_only(PdfWriter), frame), 144)
    difference = np.abs(fast - plain)
    assert difference.mean() < 0.1, label
    assert (difference > 16).mean() < 0.002, label


# --- SVG: whole-frame path data, and dots as arcs ------------------------------------------

def svg_text(renderer_class: type, frame: Frame) -> str:
    return renderer_class(frame).document()


def circles_of(d: str) -> np.ndarray:
    """(x, y, r) of each circle in path data written as two arcs or as four Béziers."""
    if "a" in d:     # M x-r y a r r 0 1 1 2r 0 r r 0 1 1 -2r 0 z
        return path_data.circles(d)
    points, _ = path_data.absolute_points(d)
    knots = points.reshape(-1, 14, 2)[:, [0, 3, 6, 9]]      # M, four C segments' end points (then Z)
    centers = knots.mean(axis=1)
    return np.concatenate([centers, np.abs(knots[:, 0, :1] - centers[:, :1])], axis=-1)


def svg_elements(text: str) -> list[tuple[str, dict]]:
    return [(element.tag, dict(element.attrib)) for element in ElementTree.fromstring(text).iter()]


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_svg_whole_frame_formatting_writes_what_per_element_formatting_writes(label, frame):
    """The path data of a frame's elements formatted in one pass equals each element's
    formatted alone."""
    drawn = svg_backend.SvgRenderer(frame)
    drawn.draw(frame.root)
    assert drawn.paths or drawn.circles, label
    assert svg_backend.batched_path_d(drawn.paths) == [
        svg_backend.path_d(vertices, codes) for vertices, codes in drawn.paths], label
    assert svg_backend.batched_circles_d(drawn.circles) == [
        svg_backend.circles_d(centers, radii) for centers, radii in drawn.circles], label


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_svg_arc_circles_are_the_default_bezier_circles(label, frame):
    """Dots as SVG arcs against the default's four-Bézier path: the same elements and
    attributes, the same circles to the written precision."""
    fast = svg_elements(svg_text(svg_backend.SvgRenderer, frame))
    plain = svg_elements(svg_text(defaults_only(svg_backend.SvgRenderer), frame))
    def tags_and_keys(elements):
        return [(tag, attributes.keys()) for tag, attributes in elements]
    assert tags_and_keys(fast) == tags_and_keys(plain)
    circles = 0
    for (_, ours), (_, theirs) in zip(fast, plain):
        if "a" in ours.get("d", ""):
            np.testing.assert_allclose(circles_of(ours.pop("d")), circles_of(theirs.pop("d")), atol=0.011,
                                       err_msg=label)
            circles += 1
        assert ours == theirs, label
    assert circles == sum(1 for _ in dot_batches(frame)), label


def dot_batches(frame: Frame):
    for node in frame.root.walk():
        if type(node) is Dots:
            yield from dot_color_groups(node)


# --- Lottie: ellipses and batched circles --------------------------------------------------

def lottie_geometry(items: list) -> list:
    """Items with circles as (x, y, r): an ellipse's position and half size, a four-Bézier
    circle's knots' mean and spread; shape names dropped (the default path names them)."""
    result = []
    for item in items:
        kind = item["ty"]
        if kind == "gr":
            result.append(("gr", item["nm"], lottie_geometry(item["it"])))
        elif kind == "el":
            result.append(("circle", [*item["p"]["k"], item["s"]["k"][0] / 2]))
        elif kind == "sh" and len(item["ks"]["k"]["v"]) == 4 and item["ks"]["k"]["c"]:
            knots = np.array(item["ks"]["k"]["v"])
            center = knots.mean(axis=0)
            result.append(("circle", [*center, float(np.abs(knots - center).max())]))
        else:
            result.append({key: value for key, value in item.items() if key != "nm"})
    return result


def assert_lottie_close(ours, theirs, label):
    assert type(ours) is type(theirs), label
    if isinstance(ours, (list, tuple)):
        assert len(ours) == len(theirs), label
        if ours and all(isinstance(value, float) for value in ours):
            np.testing.assert_allclose(ours, theirs, atol=2e-3, err_msg=label)
            return
        for mine, other in zip(ours, theirs):
            assert_lottie_close(mine, other, label)
    elif isinstance(ours, dict):
        assert ours.keys() == theirs.keys(), label
        for key in ours:
            assert_lottie_close(ours[key], theirs[key], label)
    else:
        assert ours == theirs, label


def plain_lottie_items(frame: Frame) -> list:
    items: list = []
    defaults_only(LottieRenderer)().draw(frame.root, ((1.0, 0.0, 0.0, 1.0, 0.0, 0.0), items))
    return items[::-1]


@pytest.mark.parametrize("label, frame", FRAMES, ids=FRAME_IDS)
def test_lottie_circles_are_the_default_bezier_circles(label, frame):
    ours, theirs = lottie_geometry(node_items(frame.root)), lottie_geometry(plain_lottie_items(frame))
    assert_lottie_close(ours, theirs, label)


def test_lottie_uses_ellipses_where_the_transform_keeps_circles_round():
    text = json.dumps(node_items(transformed_frame().root))
    assert '"ty": "el"' in text and text.count('"ty": "el"') == 3 + 3   # the root's and "scaled"'s dots


# --- Lottie: one frame in memory at a time ------------------------------------------------

def lottie_peak_bytes(tmp_path, frames: int) -> int:
    out = tmp_path / f"river-{frames}.json"
    arguments = ["lottie", "--effect", "river", "--size", "320x240", "--frames", f"0:{frames}", "--out", str(out),
                 "--quiet"]
    main(arguments[:6] + ["0:1"] + arguments[7:])      # warm caches (layouts, imports) outside the measure
    tracemalloc.start()
    try:
        assert main(arguments) == 0
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_lottie_export_memory_does_not_grow_with_the_frame_count(tmp_path):
    short, long = lottie_peak_bytes(tmp_path, 4), lottie_peak_bytes(tmp_path, 24)
    assert long < 1.25 * short, (short, long)
    document = json.loads((tmp_path / "river-24.json").read_text())
    assert len(document["layers"]) == 24 and document["meta"]["first_frame"] == 0
