"""vecfx's own PDF writer (vecfx/render/pdf_writer.py): what its pages hold, read back with
pikepdf (geometry, groups, clips, strokes, gradients, dots, metadata, byte-identical
output), and that poppler draws them as Cairo draws the PNG, within the agreement gate,
for every effect's default shot and the composed samples."""

from __future__ import annotations

import hashlib
import io
import os
import subprocess
import sys
from decimal import Decimal

import numpy as np
import pikepdf
import pytest

import vecfx
from vecfx.display import (
    CLOSE,
    CUBIC,
    LINE,
    MOVE,
    Color,
    Dots,
    Frame,
    Group,
    LinearGradient,
    Path,
    RadialGradient,
    Stroke,
    cubic_subpaths,
    join_subpaths,
    polyline,
)
from vecfx.render import pdf_bytes, png_bytes
from vecfx.render.cairo_backend import pdf_pen_classes, pdf_pen_width

from helpers import agreement, effect_scene, png_pixels
from test_contract import BUILT_INS, SHOWN
from test_pdf_units import poppler_pixels

ROOT = os.path.dirname(os.path.dirname(__file__))
COMPOSED = ("storm-3d", "winter-village", "harbour-night", "campfire-river")
RED, BLUE = Color.parse("#e61a1a"), Color.parse("#1a33e6")


def document(data: bytes) -> pikepdf.Pdf:
    return pikepdf.open(io.BytesIO(data))


def operations(data: bytes) -> list[tuple[str, list]]:
    """The page's content stream as (operator, operands), numbers as floats."""
    with document(data) as pdf:
        return [(str(instruction.operator), [number(v) for v in instruction.operands])
                for instruction in pikepdf.parse_content_stream(pdf.pages[0])]


def number(value):
    return float(value) if isinstance(value, (int, float, Decimal)) and not isinstance(value, bool) else value


def operators(data: bytes) -> list[str]:
    return [operator for operator, _ in operations(data)]


def rectangle(x0, y0, x1, y1):
    return polyline([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], closed=True)


def bars(name: str, paint, opacity: float = 1.0) -> Group:
    """Two overlapping bars in one group: what a group's opacity composites."""
    return Group(name, (Path(f"{name}-a", *rectangle(4, 8, 60, 30), fill=paint),
                        Path(f"{name}-b", *rectangle(20, 16, 76, 50), fill=paint)), opacity=opacity)


# --- geometry --------------------------------------------------------------------------------

def written_paths(data: bytes) -> list[tuple[str, list[float]]]:
    """The path-construction operators after the page's first `cm`, in order."""
    return [(operator, operands) for operator, operands in operations(data)[1:] if operator in "mlch"]


@pytest.mark.parametrize("seed", range(4))
def test_paths_are_written_as_their_vertices(seed):
    """Every move, line, curve and close of the display list, to 0.005 px, in order: a
    path beginning with a line or a curve starts where Cairo starts it, far coordinates
    are clamped where Cairo's raster gives up, negative and whole ones keep their sign."""
    rng = np.random.default_rng(seed)
    pieces = [cubic_subpaths((rng.random((2, 3, 4, 2)) - 0.3) * 900.0, closed=True),
              polyline((rng.random((5, 2)) - 0.5) * 2e7), polyline(np.round(rng.random((3, 2)) * 40), closed=True)]
    vertices, codes = join_subpaths(pieces)
    leading_line = Path("line-first", [[3.25, -4.5], [10, 10]], [LINE, LINE], stroke=Stroke(RED, 1.0))
    leading_curve = Path("curve-first", [[1, 2], [3, 4], [5, 6]], [CUBIC] * 3, stroke=Stroke(RED, 1.0))
    frame = Frame(120, 90, Group("scene", (Path("mix", vertices, codes, fill=BLUE), leading_line, leading_curve)))
    expected = []
    for points, kinds in [(vertices, codes), (leading_line.vertices, leading_line.codes),
                          (np.concatenate([[[1, 2]], leading_curve.vertices]), [MOVE, CUBIC, CUBIC, CUBIC])]:
        clamped = np.clip(points, -9_999_999, 9_999_999)
        index = 0
        while index < len(kinds):
            code = kinds[index]
            if code == CUBIC:
                expected.append(("c", clamped[index:index + 3].ravel().tolist()))
                index += 3
                continue
            operator = "h" if code == CLOSE else "m" if code == MOVE or index == 0 else "l"
            expected.append((operator, [] if code == CLOSE else clamped[index].tolist()))
            index += 1
    written = written_paths(pdf_bytes(frame))
    assert [operator for operator, _ in written] == [operator for operator, _ in expected]
    for (_, ours), (_, theirs) in zip(written, expected):
        np.testing.assert_allclose(ours, theirs, atol=0.005 + 1e-9)


def test_the_page_flips_y_and_measures_points():
    """The first operator maps frame pixels (y down) to the page's points (y up)."""
    frame = Frame(200, 100, Group("scene", ()), None)
    assert operations(pdf_bytes(frame))[0] == ("cm", [1.0, 0.0, 0.0, -1.0, 0.0, 100.0])
    assert operations(pdf_bytes(frame, dpi=144))[0] == ("cm", [0.5, 0.0, 0.0, -0.5, 0.0, 50.0])
    printed = document(pdf_bytes(frame, dpi=144))
    assert [float(v) for v in printed.pages[0].MediaBox] == [0, 0, 100, 50]


# --- groups, clips, strokes, backgrounds -----------------------------------------------------

def alpha_of(pdf_page: pikepdf.Page, name: str) -> tuple[float, float]:
    state = pdf_page.Resources.ExtGState[name]
    return float(state.ca), float(state.CA)


def test_translucent_groups_are_transparency_groups_and_faded_cels_take_alpha():
    """A group at opacity below 1 is an isolated transparency group (a Form XObject with
    /Group) painted at its opacity, nested ones inside their parent's; a faded group of
    one path painted once is that path at its color's alpha times the opacity; a group
    at opacity 0 is left out."""
    cel = Group("cel", (Path("mark", *rectangle(2, 2, 30, 30), fill=RED.with_alpha(0.8)),), opacity=0.5)
    nested = Group("outer", (bars("inner", BLUE, 0.4), Path("plain", *rectangle(0, 0, 9, 9), fill=RED)), opacity=0.7)
    frame = Frame(96, 72, Group("scene", (bars("pair", RED, 0.6), cel, nested, Group("gone", (bars("x", RED),),
                                                                                      opacity=0.0))), Color(1, 1, 1))
    data = pdf_bytes(frame)
    pdf = document(data)
    pdf_page = pdf.pages[0]
    forms = pdf_page.Resources.XObject
    assert len(forms) == 3
    for name in forms:
        group = forms[name].Group
        assert (group.S, bool(group.I), forms[name].Subtype) == ("/Transparency", True, "/Form")
    painted = [operands[0] for operator, operands in operations(data) if operator == "Do"]
    assert len(painted) == 2       # the inner group is painted inside the outer group's stream
    states = [operands[0] for operator, operands in operations(data) if operator == "gs"]
    assert [alpha_of(pdf_page, name) for name in states] == [(1.0, 1.0), (0.6, 0.6), (0.4, 0.4), (0.7, 0.7)]
    assert b"Do" in forms[painted[1]].read_bytes()      # the outer group paints the inner one
    assert len([1 for operator in operators(data) if operator == "f"]) == 1 + 1      # background, cel


def test_clips_strokes_dashes_and_a_transparent_background():
    """A clip is its path then `W* n` (even-odd) inside `q ... Q`, after the group's
    transform; a stroke sets its width, cap, join and dash; a zero-width stroke paints
    nothing; a transparent background writes nothing, a translucent one its alpha."""
    hole = rectangle(20, 20, 40, 40)
    clip = Path("holdout", *join_subpaths([rectangle(-5, -5, 101, 77), hole]))
    dashed = Path("dashed", *polyline([[5, 60], [90, 60]]), stroke=Stroke(BLUE, 2.5, "square", "bevel", (4, 2)))
    hairline = Path("nothing", *polyline([[5, 5], [90, 5]]), stroke=Stroke(RED, 0.0))
    clipped = Group("fx", (bars("bars", RED), dashed), transform=(1, 0, 0, 1, 3, 4), clip=clip)
    frame = Frame(96, 72, Group("scene", (clipped, hairline)), None)
    written = operations(pdf_bytes(frame))
    names = [operator for operator, _ in written]
    assert names[1:4] == ["q", "cm", "m"] and written[2][1] == [1, 0, 0, 1, 3, 4]
    clip_end = names.index("W*")
    assert names[clip_end + 1] == "n" and names.count("Q") == 1
    assert ("w", [2.5]) in written and ("J", [2.0]) in written and ("j", [2.0]) in written
    dash = [operands for operator, operands in written if operator == "d"][0]
    assert [float(v) for v in dash[0]] == [4.0, 2.0] and dash[1] == 0
    assert "re" not in names and names.count("S") == 1
    translucent = operations(pdf_bytes(Frame(96, 72, Group("scene", ()), Color(0, 0, 1, 0.25))))
    assert [operator for operator, _ in translucent] == ["cm", "rg", "gs", "re", "f"]
    hidden = Group("hidden", (bars("b", RED),), clip=Path("none", np.zeros((0, 2)), []))
    empty = operations(pdf_bytes(Frame(96, 72, Group("scene", (hidden,)))))
    assert ("re", [0.0, 0.0, 0.0, 0.0]) in empty and "W*" in [operator for operator, _ in empty]


def test_gradients_are_shading_patterns_and_varying_alpha_a_soft_mask():
    """A linear gradient is an axial shading, a radial one a radial shading, padded at
    both ends; stops of one alpha set it as the paint's alpha, stops of several a soft
    mask of the gradient's alpha; a pattern in a transformed group is placed by it."""
    linear = LinearGradient((0, 0), (50, 0), ((0.0, RED.with_alpha(0.5)), (1.0, BLUE.with_alpha(0.5))))
    radial = RadialGradient((30, 30), 20.0, ((0.2, RED), (0.6, BLUE.with_alpha(0.3)), (1.0, BLUE.with_alpha(0.0))))
    frame = Frame(96, 72, Group("scene", (Path("even", *rectangle(0, 0, 50, 20), fill=linear),
                                          Group("moved", (Path("glow", *rectangle(10, 10, 50, 50), fill=radial),),
                                                transform=(2, 0, 0, 2, 5, 5)))), Color(1, 1, 1))
    data = pdf_bytes(frame)
    pdf = document(data)
    resources = pdf.pages[0].Resources
    patterns = [resources.Pattern[name] for name in sorted(resources.Pattern.keys())]
    assert [int(pattern.Shading.ShadingType) for pattern in patterns] == [2, 3]
    assert all(list(pattern.Shading.Extend) == [True, True] for pattern in patterns)
    assert [float(v) for v in patterns[1].Matrix] == [2, 0, 0, -2, 5, 67]     # the flip, then the group's transform
    radial_function = patterns[1].Shading.Function
    assert [float(v) for v in radial_function.Bounds] == [0.2, 0.6]           # padded before the first stop
    states = [resources.ExtGState[name] for name in resources.ExtGState.keys()]
    masked = [state for state in states if "/SMask" in state]
    assert len(masked) == 1 and masked[0].SMask.S == "/Luminosity"
    assert masked[0].SMask.G.Resources.Shading.s.ColorSpace == "/DeviceGray"
    assert any(float(state.ca) == 0.5 and "/SMask" not in state for state in states)


def test_dots_are_round_capped_strokes_per_color_and_pen_width():
    """Each color's dots, in order of first appearance, one zero-length round-capped
    stroke per pen-width class (cairo_backend's classes); zero pens are left out."""
    rng = np.random.default_rng(3)
    centers = rng.random((200, 2)) * 90
    radii = np.concatenate([rng.choice([0.3, 0.31, 1.2, 4.0], 199), [0.0]])
    colors = np.array([[1, 0, 0, 1], [0, 0, 1, 0.5]])[rng.integers(0, 2, 200)]
    data = pdf_bytes(Frame(96, 72, Group("scene", (Dots("spray", centers, radii, colors),)), None))
    written = operations(data)
    runs = {(tuple(color), int(k)) for color, k in zip(colors.tolist(), pdf_pen_classes(2 * radii)) if k > 0}
    assert [operator for operator, _ in written].count("S") == len(runs)
    assert ("J", [1.0]) in written
    widths = {round(operands[0], 6) for operator, operands in written if operator == "w"}
    assert widths == {round(pdf_pen_width(k), 6) for _, k in runs}
    first_color = [operands for operator, operands in written if operator == "RG"][0]
    assert first_color == [float(v) for v in colors[0, :3]]
    moves = [operands for operator, operands in written if operator == "m"]
    assert len(moves) == 199


# --- the document ----------------------------------------------------------------------------

def busy_frame() -> Frame:
    """Groups, clips, gradients, strokes and dots of many colors."""
    radial = RadialGradient((30, 30), 20.0, ((0.0, RED), (1.0, BLUE.with_alpha(0.0))))
    dots = Dots("spray", [[10, 10], [30, 12], [20, 30], [50, 50]], [3.0, 5.0, 0.4, 1.0],
                np.array([[1, 0, 0, 1], [0, 1, 0, 0.5], [1, 0, 0, 1], [0, 0, 1, 0.25]]))
    return Frame(96, 72, Group("scene", (
        bars("pair", RED, 0.6), Group("clipped", (dots,), clip=Path("c", *rectangle(0, 0, 40, 40))),
        Path("glow", *rectangle(10, 10, 50, 50), fill=radial, stroke=Stroke(BLUE, 1.5, dash=(3, 1))),
    )), Color.parse("#0b1a2b"), 7)


def test_the_document_has_its_title_fixed_dates_and_an_id_from_its_content(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    data = pdf_bytes(busy_frame())
    pdf = document(data)
    info = pdf.docinfo
    assert (str(info.Title), str(info.Creator), str(info.Producer)) == ("vecfx frame 7", "vecfx", "vecfx")
    assert str(info.CreationDate) == str(info.ModDate) == "D:20231114221320Z"
    assert pdf.pdf_version >= "1.4"          # transparency groups
    other = document(pdf_bytes(Frame(96, 72, busy_frame().root, Color(1, 1, 1), 7)))
    assert other.trailer.ID[0] != pdf.trailer.ID[0]
    assert pdf_bytes(busy_frame(), title="take 2 (final) é\x00") != data
    retitled = document(pdf_bytes(busy_frame(), title="take 2 é\x00"))
    assert str(retitled.docinfo.Title) == "take 2 é\ufffd"


def test_every_stream_is_compressed():
    pdf = document(pdf_bytes(busy_frame()))
    streams = [obj for obj in pdf.objects if isinstance(obj, pikepdf.Stream)]
    assert len(streams) >= 3 and all(obj.Filter == "/FlateDecode" for obj in streams)


@pytest.mark.slow
def test_the_same_frame_gives_the_same_bytes_in_other_processes():
    """Names and objects in drawing order, the /ID from the content: nothing depends on
    the process (hash seeds, object addresses)."""
    script = ("import sys, hashlib; sys.path.insert(0, 'tests'); from test_pdf_writer import busy_frame; "
              "from helpers import effect_scene; from vecfx.render import pdf_bytes; "
              "print(hashlib.sha256(pdf_bytes(busy_frame()) + pdf_bytes(effect_scene('fire').frame(10))).hexdigest())")
    digests = {subprocess.run([sys.executable, "-c", script], env={**os.environ, "PYTHONHASHSEED": seed},
                              capture_output=True, text=True, check=True, cwd=ROOT).stdout.strip()
               for seed in ("1", "2")}
    assert digests == {hashlib.sha256(pdf_bytes(busy_frame()) + pdf_bytes(effect_scene("fire").frame(10))).hexdigest()}


# --- poppler against Cairo -------------------------------------------------------------------

def over_white(pixels: np.ndarray) -> np.ndarray:
    """RGBA pixels as poppler shows a page: composited over white paper, opaque."""
    alpha = pixels[..., 3:] / 255.0
    return np.concatenate([pixels[..., :3] * alpha + 255.0 * (1 - alpha), np.full_like(alpha, 255.0)], axis=-1)


def assert_poppler_agrees(tmp_path, pdftoppm: str, frame: Frame) -> dict:
    """The resvg-vs-Cairo agreement gate (helpers.assert_renderers_agree), for poppler's
    raster of the PDF against Cairo's PNG."""
    scores = agreement(over_white(png_pixels(png_bytes(frame))), poppler_pixels(tmp_path, pdftoppm,
                                                                                 pdf_bytes(frame), 72))
    assert scores["mean"] < 1.5, scores
    assert scores["far"] < 0.02, scores
    assert scores["worst_tile"] < 0.10, scores
    return scores


@pytest.mark.parametrize("name", BUILT_INS)
def test_poppler_draws_each_default_shot_as_cairo_does(tmp_path, pdftoppm, name):
    assert_poppler_agrees(tmp_path, pdftoppm, effect_scene(name, frame_size=(500, 400)).frame(SHOWN))


@pytest.mark.parametrize("sample", COMPOSED)
def test_poppler_draws_the_composed_samples_as_cairo_does(tmp_path, pdftoppm, sample):
    scene = vecfx.load(os.path.join(ROOT, "samples", f"{sample}.toml"))
    assert_poppler_agrees(tmp_path, pdftoppm, scene.frame(scene.frames // 2))


def test_poppler_draws_gradients_clips_strokes_and_transparency_as_cairo_does(tmp_path, pdftoppm):
    """Scaled up so that edges, where rasterisers differ, are a small share of pixels."""
    small = busy_frame()
    for background in (small.background, None):
        frame = Frame(480, 360, Group("zoom", (small.root,), transform=(5, 0, 0, 5, 0, 0)), background)
        assert_poppler_agrees(tmp_path, pdftoppm, frame)


def test_a_gradient_whose_start_is_its_end_paints_cairos_average_color(tmp_path, pdftoppm):
    """Cairo paints a linear gradient with no length as its stops' average colour; PDF's
    axial shading would paint the first stop."""
    stops = ((0.0, Color(1, 0, 0, 1)), (0.3, Color(0, 1, 0, 1)), (1.0, Color(0, 0, 1, 1)))
    paint = LinearGradient((40.0, 30.0), (40.0, 30.0), stops)
    frame = Frame(80, 60, Group("scene", (Path("flat", *rectangle(0, 0, 80, 60), fill=paint),)), Color(1, 1, 1, 1))
    assert_poppler_agrees(tmp_path, pdftoppm, frame)
