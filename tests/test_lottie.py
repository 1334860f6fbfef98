"""Lottie: frames baked as one shape layer each, checked with an independent Lottie reader.

The `lottie` package from PyPI (python-lottie) parses the file; its SVG exporter draws a
frame and resvg rasterises that, which must match the Cairo PNG of the same frame — an
independent path from our JSON to pixels.
"""

import io
import json

import numpy as np
import pytest

import vecfx
from vecfx.cli import main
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
)
from vecfx.render import png_bytes
from vecfx.render.lottie import bezier_shapes, frames_document

FRAMES = 6


@pytest.fixture(scope="module")
def document(tmp_path_factory):
    out = tmp_path_factory.mktemp("lottie") / "river.json"
    assert main(["lottie", "--effect", "river", "--size", "160x128", "--fps", "12", "--frames", f"2:{2 + FRAMES}",
                 "--out", str(out), "--quiet"]) == 0
    return json.loads(out.read_text())


def river():
    scene = vecfx.Scene(width=160, height=128, fps=12, frames=48, background="#6f9a48", name="river")
    scene.add("river")
    return scene


def test_structure_one_layer_per_frame(document):
    assert (document["fr"], document["ip"], document["op"], document["w"], document["h"]) == (12, 0, FRAMES, 160, 128)
    layers = sorted(document["layers"], key=lambda layer: layer["ip"])
    assert [(layer["ip"], layer["op"], layer["ty"]) for layer in layers] == [(k, k + 1, 4) for k in range(FRAMES)]
    assert [layer["nm"] for layer in layers] == [f"frame {2 + k}" for k in range(FRAMES)]
    kinds = set()

    def walk(items):
        for item in items:
            kinds.add(item["ty"])
            if item["ty"] == "gr":
                walk(item["it"])
    walk(layers[0]["shapes"])
    assert {"gr", "sh", "fl", "st", "tr", "rc"} <= kinds


def test_bezier_conversion_keeps_curves():
    vertices = np.array([[0, 0], [10, 0], [10, 5], [15, 10], [20, 10], [0, 0]], dtype=float)
    codes = np.array([MOVE, LINE, CUBIC, CUBIC, CUBIC, CLOSE], dtype=np.uint8)
    (shape,) = bezier_shapes(vertices, codes)
    assert shape["c"] is True
    assert shape["v"] == [[0, 0], [10, 0], [20, 10]]
    assert shape["o"] == [[0, 0], [0, 5], [0, 0]]            # control 1 relative to its start
    assert shape["i"] == [[0, 0], [0, 0], [-5, 0]]           # control 2 relative to its end


def test_bezier_conversion_closes_back_to_the_start_once():
    """A closing line back to the start is one more knot; a repeated CLOSE adds nothing."""
    vertices = np.array([[0, 0], [10, 0], [10, 5], [0, 0], [0, 0]], dtype=float)
    once = bezier_shapes(vertices[:4], np.array([MOVE, LINE, LINE, CLOSE], dtype=np.uint8))
    twice = bezier_shapes(vertices, np.array([MOVE, LINE, LINE, CLOSE, CLOSE], dtype=np.uint8))
    assert once == twice and once[0]["v"] == [[0, 0], [10, 0], [10, 5]] and once[0]["c"] is True


lottie = pytest.importorskip  # alias, keeps the skip reason next to each use


def independent_pixels(data: dict, frame: int) -> np.ndarray:
    """Frame `frame` of a Lottie document, read and drawn by python-lottie, rasterised by resvg."""
    objects = lottie("lottie.objects", reason="python-lottie not installed (pip install lottie)")
    import resvg_py
    from lottie.exporters.svg import export_svg
    from PIL import Image

    animation = objects.Animation.load(data)
    svg = io.StringIO()
    export_svg(animation, svg, frame)
    png = bytes(resvg_py.svg_to_bytes(svg_string=svg.getvalue(), dpi=96))
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def cairo_pixels(frame) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png_bytes(frame))).convert("RGB"), dtype=float)


def test_an_independent_reader_parses_it(document):
    objects = lottie("lottie.objects", reason="python-lottie not installed (pip install lottie)")
    animation = objects.Animation.load(document)
    assert animation.frame_rate == 12 and (animation.in_point, animation.out_point) == (0, FRAMES)
    assert (animation.width, animation.height) == (160, 128) and len(animation.layers) == FRAMES


def test_an_independent_renderer_draws_the_same_frames(document):
    scene = river()
    drawn = independent_pixels(document, 3)                   # document frame 3 = scene frame 5
    error = np.abs(drawn - cairo_pixels(scene.frame(5))).mean()
    assert error < 1.5
    assert error < np.abs(drawn - cairo_pixels(scene.frame(2))).mean()   # and it is that frame


def test_transforms_opacity_dots_gradients_and_dashes():
    paint = LinearGradient((0, 0), (80, 0), ((0.0, Color.parse("#ff0000")), (1.0, Color.parse("#0000ff"))))
    square = Path("square", np.array([[10, 10], [50, 10], [50, 50], [10, 50], [10, 10]], float),
                  np.array([MOVE, LINE, LINE, LINE, CLOSE], np.uint8), fill=paint,
                  stroke=Stroke(Color.parse("#000000"), 3, cap="butt", join="miter"))
    dashed = Path("dashed", np.array([[10, 90], [110, 90]], float), np.array([MOVE, LINE], np.uint8),
                  stroke=Stroke(Color.parse("#000000"), 2, cap="butt", dash=(6.0, 4.0)))
    colors = np.array([[1, 1, 0, 1], [0, 1, 0, 1], [1, 1, 0, 1]], float)
    dots = Dots("dots", np.array([[20, 70], [40, 70], [60, 70]], float), np.array([5, 6, 7], float), colors)
    glow = RadialGradient((95, 30), 20, ((0.0, Color.parse("#ffee88")), (1.0, Color.parse("#ff660000"))))
    disc = Path("disc", np.array([[115, 30], [115, 41.05], [106.05, 50], [95, 50], [83.95, 50], [75, 41.05],
                                  [75, 30], [75, 18.95], [83.95, 10], [95, 10], [106.05, 10], [115, 18.95],
                                  [115, 30], [115, 30]], float),
                np.array([MOVE] + [CUBIC] * 12 + [CLOSE], np.uint8), fill=glow)
    root = Group("scene", (disc, Group("moved", (square, dots), transform=(0.8, 0.3, -0.3, 0.8, 30, 0)),
                           Group("faint", (dots, dashed), opacity=0.5)))
    frame = Frame(120, 100, root, Color.parse("#ffffff"))
    drawn = independent_pixels(frames_document([frame], 24), 0)
    difference = np.abs(drawn - cairo_pixels(frame)).max(axis=-1)
    assert difference.mean() < 1.5 and (difference > 16).mean() < 0.02
