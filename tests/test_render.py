import io
import os
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
from pypdf import PdfReader

from vecfx import render
from vecfx.render.cairo_backend import raster

from helpers import assert_renderers_agree, effect_scene, png_pixels
from test_display import sample_frame


def test_png_pixels_equal_cairos_own_encoder():
    frame = sample_frame()
    buffer = io.BytesIO()
    raster(frame).write_to_png(buffer)
    np.testing.assert_array_equal(png_pixels(render.png_bytes(frame)), png_pixels(buffer.getvalue()))


def test_transparent_background_unpremultiplies_like_cairo():
    from vecfx.display import Frame

    frame = sample_frame()
    frame = Frame(frame.width, frame.height, frame.root, None)
    buffer = io.BytesIO()
    raster(frame).write_to_png(buffer)
    np.testing.assert_array_equal(png_pixels(render.png_bytes(frame)), png_pixels(buffer.getvalue()))


@pytest.mark.parametrize("fmt", render.FORMATS)
def test_same_frame_same_bytes(fmt):
    assert render.to_bytes(sample_frame(), fmt) == render.to_bytes(sample_frame(), fmt)


def test_pdf_dates_follow_source_date_epoch(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    data = render.pdf_bytes(sample_frame())
    assert b"(D:20231114221320Z)" in data
    reader = PdfReader(io.BytesIO(data))
    assert len(reader.pages) == 1
    box = reader.pages[0].mediabox
    assert (float(box.width), float(box.height)) == pytest.approx((64, 48))   # 1 pt per pixel
    monkeypatch.delenv("SOURCE_DATE_EPOCH")
    assert render.pdf_bytes(sample_frame()) == render.pdf_bytes(sample_frame())


def test_svg_keeps_layers_ids_and_opacity():
    text = render.svg_bytes(sample_frame()).decode()
    root = ElementTree.fromstring(text)
    namespace = {"svg": "http://www.w3.org/2000/svg"}
    inkscape = "{http://www.inkscape.org/namespaces/inkscape}"
    layer = root.find("svg:g", namespace)
    assert layer.get(f"{inkscape}groupmode") == "layer" and layer.get("id") == "layer"
    assert layer.get(f"{inkscape}label") == "layer" and layer.get("opacity") == "0.5"
    ids = [element.get("id") for element in root.iter() if element.get("id")]
    assert len(ids) == len(set(ids))
    assert "layer-curves" in ids
    curves = root.find(".//svg:path[@id='layer-curves']", namespace)
    assert curves.get("stroke") == "#123456" and curves.get("stroke-dasharray") == "4 2"
    assert "c" in curves.get("d") and root.get("viewBox") == "0,0,64,48"


@pytest.mark.slow
def test_bytes_do_not_depend_on_hash_seed(tmp_path):
    script = ("import sys, hashlib; sys.path.insert(0, 'tests'); from test_display import sample_frame; "
              "from vecfx import render; print(':'.join(hashlib.sha256(render.to_bytes(sample_frame(), f))"
              ".hexdigest() for f in render.FORMATS))")
    outputs = set()
    for seed in ("1", "2"):
        environment = {**os.environ, "PYTHONHASHSEED": seed}
        outputs.add(subprocess.run([sys.executable, "-c", script], env=environment, capture_output=True,
                                   text=True, check=True, cwd=os.path.dirname(os.path.dirname(__file__))).stdout)
    assert len(outputs) == 1


def test_svg_and_cairo_agree():
    assert_renderers_agree(sample_frame())


def test_write_atomic_leaves_no_temporary_files(tmp_path):
    target = tmp_path / "f.png"
    render.png(sample_frame(), target)
    assert target.read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


def test_render_imports_nothing_above_the_display_list():
    """render depends on display (and geometry below it) only, and writes no files:
    no module of it imports files, output, scene, effects or cli, even lazily."""
    import ast
    import pathlib

    for source in pathlib.Path(render.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(source.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                module = (node.module or "") if node.level < 2 else f"vecfx.{node.module or ''}"
                if node.level == 1 or not module.startswith("vecfx"):
                    continue
                assert module.split(".")[1] in ("display", "geometry"), (source.name, module)
            elif isinstance(node, ast.Import):
                assert not any(alias.name.startswith("vecfx") for alias in node.names), source.name


def test_one_path_cel_opacity_matches_a_composited_group():
    """A group of one solid path takes its opacity as the color's alpha (no pushed group):
    the pixels must equal the composited group's, overlapping subpaths included."""
    from vecfx.display import Color, Frame, Group, Path, Stroke, polyline

    square = polyline(np.array([[4.0, 4], [40, 4], [40, 40], [4, 40]]), closed=True)
    overlap = polyline(np.array([[20.0, 20], [60, 20], [60, 44], [20, 44]]), closed=True)
    vertices = np.concatenate([square[0], overlap[0]])
    codes = np.concatenate([square[1], overlap[1]])
    leaves = [Path("marks", vertices, codes, Color(1.0, 0.9, 0.5, 0.8)),
              Path("lines", vertices, codes, None, Stroke(Color(0.1, 0.2, 0.9), 5.0))]
    for leaf in leaves:
        folded = Frame(64, 48, Group("scene", (Group("cel", (leaf,), opacity=0.35),)), Color(0.1, 0.3, 0.5))
        # An empty sibling keeps the group from being folded: Cairo composites it.
        composited = Frame(64, 48, Group("scene", (Group("cel", (leaf, Group("empty", ())), opacity=0.35),)),
                           Color(0.1, 0.3, 0.5))
        difference = np.abs(png_pixels(render.png_bytes(folded)).astype(int)
                            - png_pixels(render.png_bytes(composited)).astype(int))
        assert difference.max() <= 1, leaf.name


def test_svg_text_writer_escapes_names_and_formats_every_path():
    """The layer tree is written as text: names with XML characters round-trip through a
    parser, a path with huge numbers takes Python's formatting beside batched ones, and
    a root with a transform wraps the layers."""
    from vecfx.display import Color, Frame, Group, Path, polyline

    vertices, codes = polyline(np.array([[0.0, 0], [10, 5], [3, 9]]), closed=True)
    name = 'a&b "<q>"'
    layer = Group(name, (Path("p<1>", vertices, codes, Color(1, 0, 0)),
                         Path("huge", vertices * 1e12, codes, Color(0, 0, 0)), Group("empty", ())))
    root = Group("root", (layer,), transform=(1, 0, 0, 1, 5, 5), opacity=0.5)
    text = render.svg_bytes(Frame(20, 20, root, Color(1, 1, 1))).decode()
    tree = ElementTree.fromstring(text)
    namespace = {"svg": "http://www.w3.org/2000/svg"}
    wrapper = tree.find("svg:g", namespace)
    assert wrapper.get("id") == "root" and wrapper.get("transform") == "matrix(1 0 0 1 5 5)"
    (group,) = wrapper.findall("svg:g", namespace)
    assert group.get("id") == "a-b-q-" and group.get("{http://www.inkscape.org/namespaces/inkscape}label") == name
    paths = {path.get("id"): path.get("d") for path in group.iter("{http://www.w3.org/2000/svg}path")}
    assert paths == {"a-b-q--p-1-": "M0 0l10 5-7 4z",
                     "a-b-q--huge": "M0.00 0.00L10000000000000.00 5000000000000.00L3000000000000.00 "
                                    "9000000000000.00Z"}


def test_svg_text_writer_gives_svgwrites_bytes():
    """Layer trees with awkward names (XML characters, newlines, tabs, empty), empty
    groups and dots, per-dot colors, gradients, strokes with dashes and a wrapped empty
    root: the same bytes as one svgwrite element per node."""
    from vecfx.display import Color, Dots, Frame, Group, LinearGradient, Path, Stroke, polyline

    from svg_reference import svg_bytes as reference_svg_bytes

    vertices, codes = polyline(np.array([[0.0, 0], [10, 5], [3, 9]]), closed=True)
    gradient = LinearGradient((0, 0), (10, 0), ((0.0, Color(1, 0, 0)), (1.0, Color(0, 0, 1, 0.5))))
    colors = np.array([[1, 0, 0, 1], [0, 1, 0, 0.5], [1, 0, 0, 1]])
    awkward = Group('a&b "<q>"\nline\ttab\r', (
        Path("", vertices, codes, gradient),
        Path("p", vertices, codes, None, Stroke(Color(0, 1, 0, 0.5), 2, dash=(3, 1))),
        Dots("d", np.array([[1.0, 2], [3, 4], [5, 6]]), np.array([1.0, 2, 0.5]), colors),
        Dots("none", np.zeros((0, 2)), np.zeros(0), np.zeros((0, 4))),
        Group("empty", ()), Group("vecfx-layers", (Path("x", vertices, codes, Color(0, 0, 0)),))))
    frames = [Frame(20, 20, Group("root", (awkward,)), Color(1, 1, 1)),
              Frame(20, 20, Group("root", (awkward,), transform=(1, 0, 0, 1, 5, 5), opacity=0.5), None),
              Frame(20, 20, Group("root", (), opacity=0.5), Color(1, 1, 1, 0.5))]
    frames += [effect_scene(name, frame_size=(160, 128), seed=1).frame(2)
               for name in ("fire", "painterly", "snow", "candle")]
    for frame in frames:
        assert render.svg_bytes(frame) == reference_svg_bytes(frame)


HOSTILE_NAMES = ["ctl\x01a", "vt\x0bb", "nonchar\ufffe", "nul\x00", 'quote"', "lt<gt>", "amp&amp;", "tab\tnl\n",
                 "lone\ud800", "ok"]


def hostile_frame():
    """Layers, groups and paths named with characters XML 1.0 cannot hold, and ones it
    must escape."""
    from vecfx.display import Color, Frame, Group, Path, polyline

    vertices, codes = polyline(np.array([[0.0, 0], [10, 5], [3, 9]]), closed=True)
    layers = tuple(Group(name, (Path(name, vertices, codes, Color(1, 0, 0)), Group(name + "-inner", ())))
                   for name in HOSTILE_NAMES)
    return Frame(20, 20, Group("root\x02", layers), Color(1, 1, 1))


def test_every_name_gives_svg_an_xml_parser_reads():
    from lxml import etree

    data = render.svg_bytes(hostile_frame())
    strict = etree.fromstring(data, etree.XMLParser(recover=False))
    assert ElementTree.fromstring(data) is not None
    label = "{http://www.inkscape.org/namespaces/inkscape}label"
    layers = [element for element in strict if element.get(label) is not None]
    assert [layer.get(label) for layer in layers] == [
        "ctl\ufffda", "vt\ufffdb", "nonchar\ufffd", "nul\ufffd", 'quote"', "lt<gt>", "amp&amp;", "tab\tnl\n",
        "lone\ufffd", "ok"]
    ids = [element.get("id") for element in strict.iter() if element.get("id")]
    assert len(ids) == len(set(ids))


def test_pdf_text_and_title_take_any_text():
    """Cairo reads C strings: NUL would cut the text short and a lone surrogate has no
    UTF-8; control characters have no glyph. All show as U+FFFD, PDF syntax is escaped."""
    import cairocffi

    from vecfx.output.labels import text_line
    from vecfx.render.cairo_backend import pdf_surface

    title = "a (b) \\c é\x00d\ud800\x07"
    buffer = io.BytesIO()
    surface = pdf_surface(buffer, 200, 100, title=title)
    context = cairocffi.Context(surface)
    text_line(context, 10, 50, title, 10)
    surface.finish()
    reader = PdfReader(io.BytesIO(buffer.getvalue()))
    assert reader.metadata.title == "a (b) \\c é\ufffdd\ufffd\ufffd"
    assert "a (b) \\c é\ufffdd\ufffd\ufffd" in reader.pages[0].extract_text()


@pytest.mark.parametrize("value", ["abc", "-1", "253402300800", "1e9", " 12", "１２", ""])
def test_source_date_epoch_must_be_whole_seconds(monkeypatch, value):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", value)
    with pytest.raises(ValueError, match="SOURCE_DATE_EPOCH must be whole seconds since 1970"):
        render.pdf_bytes(sample_frame())
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "253402300799")
    assert b"(D:99991231235959Z)" in render.pdf_bytes(sample_frame())


def test_json_dot_colors_and_dot_color_groups_quantise_as_color_does():
    """One quantisation for both: every row's '#rrggbbaa' and every group's paint are
    Color's own rounding of that row (values beyond [0, 1] clipped, halves to even)."""
    from vecfx.display import Color, Dots
    from vecfx.render.base import dot_color_groups
    from vecfx.render.json_backend import JsonRenderer

    rng = np.random.default_rng(11)
    fills = np.concatenate([rng.random((40, 4)), [[1.3, -0.2, 0.5, 1.0], [0.5 / 255, 1.5 / 255, 0.0, 1.0]]])
    fills = np.concatenate([fills, fills[::3]])
    dots = Dots("d", rng.random((len(fills), 2)), 1.0, fills)
    expected = [Color(*np.clip(row, 0.0, 1.0)).hex() for row in fills]
    written: list = []
    JsonRenderer().draw(dots, written)
    assert written[0]["fill"] == expected
    for paint, members in dot_color_groups(dots):
        assert {expected[k] for k in members} == {paint.hex()}
