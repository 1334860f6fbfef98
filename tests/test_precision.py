"""How SVG path data and JSON points are written: on a grid of `precision` pixels, compactly
(relative SVG commands, delta-encoded JSON), within half a step of the display list, the
same bytes in any process, and agreeing with Cairo; `--precision` and the library's
`precision` refuse values outside PRECISIONS."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path as FilePath

import numpy as np
import path_data
import pytest

from vecfx import load, render
from vecfx.cli import main
from vecfx.display import Dots, Path, frame_from_json
from vecfx.errors import InputError
from vecfx.output.frames import render_frames
from vecfx.render import PRECISIONS, json_bytes, svg_bytes, to_bytes

from helpers import agreement, effect_scene, png_pixels

SAMPLES = FilePath(__file__).parent.parent / "samples"
SVG_NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def composed():
    """A composed sample's frame: props' painterly pieces and dots, rain, splashes."""
    return load(str(SAMPLES / "storm-3d.toml")).frame(30)


@pytest.fixture(scope="module")
def painterly():
    return effect_scene("props").frame(3)


def path_elements(svg: bytes) -> list[str]:
    return [element.get("d") for element in ElementTree.fromstring(svg).iter(f"{SVG_NS}path")]


def leaves(frame):
    return [node for node in frame.root.walk() if isinstance(node, (Path, Dots))]


def test_json_is_no_larger_than_the_svg_and_both_far_below_seventeen_digits(composed):
    svg, data = svg_bytes(composed), json_bytes(composed)
    assert len(data) <= len(svg)
    points = sum(len(node.vertices if isinstance(node, Path) else node.centers) for node in leaves(composed))
    assert len(svg) < 25 * points and len(data) < 16 * points      # bytes per point; 17 digits would be ~36


def test_coarser_precision_writes_smaller_files(painterly):
    for fmt in ("svg", "json"):
        sizes = [len(to_bytes(painterly, fmt, precision=precision)) for precision in PRECISIONS]
        assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes), (fmt, sizes)


def test_svg_numbers_are_written_compactly(composed):
    """No trailing zeros, no '0.' before a fraction, no '-0', no space before a minus;
    every subpath starts with an absolute M, the rest is relative."""
    text = svg_bytes(composed).decode()
    data = " ".join(path_elements(text.encode()))
    for wasteful in (r"\.\d*0(?![\d.])", r"(?<![\d.])0\.\d", r"-0(?![\d.])", r" -", r"[LCA]"):
        assert not re.search(wasteful, data), wasteful
    paths = [node for node in leaves(composed) if isinstance(node, Path)]
    paths += [node.clip for node in composed.root.walk() if getattr(node, "clip", None) is not None]
    subpaths = sum(int(np.count_nonzero(node.codes == 0)) for node in paths)
    circles = sum(len(node.centers) for node in leaves(composed) if isinstance(node, Dots))
    assert data.count("M") == subpaths + circles


@pytest.mark.parametrize("precision", PRECISIONS)
def test_svg_path_data_is_valid_and_within_half_a_step(precision, painterly):
    svg = svg_bytes(painterly, precision)
    elements = path_elements(svg)
    for d in elements:
        assert path_data.GRAMMAR.fullmatch(d), d[:80]
    paths = [node for node in leaves(painterly) if isinstance(node, Path) and len(node.codes)]
    drawn = [d for d in elements if "a" not in d]
    assert len(drawn) == len(paths)
    for node, d in zip(paths, drawn):
        points, _ = path_data.absolute_points(d)
        assert np.abs(points - node.vertices).max() <= precision / 2 * (1 + 1e-6) + 1e-9, node.name
    dots = [d for d in elements if "a" in d]
    assert dots
    for d in dots:
        circles = path_data.circles(d)
        assert np.all(circles[:, 2] >= 0)


@pytest.mark.parametrize("precision", PRECISIONS)
def test_json_round_trip_is_within_half_a_step(precision, painterly):
    data = json_bytes(painterly, precision)
    form = json.loads(data)
    assert form["vecfx"] == 2 and form["precision"] == precision
    again = frame_from_json(data.decode())
    assert json_bytes(again, precision) == data           # points on the grid come back exactly
    tolerance = precision / 2 * (1 + 1e-6) + 1e-9
    for before, after in zip(leaves(painterly), leaves(again), strict=True):
        assert type(before) is type(after) and before.name == after.name
        if isinstance(before, Path):
            np.testing.assert_array_equal(before.codes, after.codes)
            assert np.abs(before.vertices - after.vertices).max(initial=0) <= tolerance
        else:
            assert np.abs(before.centers - after.centers).max(initial=0) <= tolerance
            assert np.abs(before.radii - after.radii).max(initial=0) <= tolerance


def test_version_1_documents_are_still_read():
    document = {"vecfx": 1, "width": 50, "height": 40, "frame": 2, "time": 0.25, "background": "#0b1a2bff",
                "root": {"type": "group", "name": "scene", "opacity": 1.0, "transform": None, "children": [
                    {"type": "path", "name": "bank", "vertices": [[1.125, 2.0], [30.0625, 4.5], [1.125, 2.0]],
                     "codes": [0, 1, 3], "fill": "#88bbeeff", "stroke": None},
                    {"type": "dots", "name": "foam", "centers": [[10.0, 10.5]], "radii": [0.333],
                     "fill": "#ffffffff"}]}}
    frame = frame_from_json(json.dumps(document))
    np.testing.assert_array_equal(frame.root.find("bank").vertices, [[1.125, 2.0], [30.0625, 4.5], [1.125, 2.0]])
    assert frame.root.find("foam").radii.tolist() == [0.333]
    assert json.loads(json_bytes(frame, 1e-4))["root"]["children"][0]["vertices"] == [11250, 20000, 289375, 25000,
                                                                                        -289375, -25000]
    with pytest.raises(ValueError, match="version 1 or 2"):
        frame_from_json(json.dumps({**document, "vecfx": 3}))
    with pytest.raises(ValueError, match="precision"):
        frame_from_json(json.dumps({**document, "vecfx": 2}))


@pytest.mark.parametrize("precision", [0.3, 0.0, -0.01, 1e-7, 10, float("nan"), "0.01", True])
def test_library_refuses_a_precision_it_cannot_write(precision, painterly, tmp_path):
    for fmt in ("svg", "json", "png"):
        with pytest.raises(ValueError, match=r"precision must be one of 1, 0\.1, 0\.01, .*1e-06"):
            to_bytes(painterly, fmt, precision=precision)
    with pytest.raises(ValueError, match="precision"):
        svg_bytes(painterly, precision)
    with pytest.raises(ValueError, match="precision"):
        json_bytes(painterly, precision)
    with pytest.raises(InputError, match="precision"):        # the command line's user error: exit 2
        next(render_frames(effect_scene("river"), str(tmp_path / "out"), ("svg",), range(1), precision=precision))
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", [["render", "--format", "svg,json"], ["flipbook"]])
@pytest.mark.parametrize("value", ["0.3", "0", "-1", "nan", "fine"])
def test_cli_refuses_a_precision_naming_the_flag_and_writes_nothing(command, value, tmp_path, capsys):
    out = tmp_path / "out"
    code = main([command[0], "--effect", "river", "--frames", "0:1", *command[1:], "--precision", value,
                 "--out", str(out), "--quiet"])
    assert code == 2
    error = capsys.readouterr().err
    assert "--precision" in error and "Traceback" not in error
    if value not in ("fine",):
        assert "1, 0.1, 0.01, 0.001, 0.0001, 1e-05, 1e-06" in error
    assert not out.exists()


def longest_fraction(svg: bytes) -> int:
    """The most decimals any number in the path data has."""
    return max((len(fraction) for d in path_elements(svg) for fraction in re.findall(r"\.(\d+)", d)), default=0)


def test_cli_precision_reaches_svg_and_json_but_not_png(tmp_path):
    sizes = {}
    for precision in ("0.1", "0.001"):
        out = tmp_path / precision
        assert main(["render", "--effect", "river", "--frames", "2:3", "--format", "png,svg,json",
                     "--precision", precision, "--out", str(out), "--quiet"]) == 0
        sizes[precision] = {fmt: (out / f"frame_0002.{fmt}").read_bytes() for fmt in ("png", "svg", "json")}
        assert json.loads(sizes[precision]["json"])["precision"] == float(precision)
    assert sizes["0.1"]["png"] == sizes["0.001"]["png"]
    assert len(sizes["0.1"]["svg"]) < len(sizes["0.001"]["svg"])
    assert len(sizes["0.1"]["json"]) < len(sizes["0.001"]["json"])
    assert longest_fraction(sizes["0.1"]["svg"]) == 1 and longest_fraction(sizes["0.001"]["svg"]) == 3


def test_flipbook_and_one_frame_writers_take_the_precision(tmp_path, painterly):
    out = tmp_path / "book"
    assert main(["flipbook", "--effect", "river", "--frames", "0:1", "--precision", "1", "--out", str(out),
                 "--quiet"]) == 0
    assert longest_fraction((out / "frame_0000.svg").read_bytes()) == 0
    render.svg(painterly, tmp_path / "one.svg", precision=0.1)
    render.json(painterly, tmp_path / "one.json", precision=0.1)
    assert (tmp_path / "one.svg").read_bytes() == svg_bytes(painterly, 0.1)
    assert (tmp_path / "one.json").read_bytes() == json_bytes(painterly, 0.1)


_DIGESTS = """
import hashlib, sys
from vecfx import load
from vecfx.render import to_bytes
frame = load(sys.argv[1]).frame(30)
for fmt in ("svg", "json"):
    for precision in (0.01, 0.001):
        print(fmt, precision, hashlib.sha256(to_bytes(frame, fmt, precision=precision)).hexdigest())
"""


def test_the_same_bytes_in_every_process():
    runs = [subprocess.run([sys.executable, "-c", _DIGESTS, str(SAMPLES / "winter-village.toml")],
                           capture_output=True, text=True, check=True, env={**os.environ, "PYTHONHASHSEED": seed})
            for seed in ("1", "2")]
    assert runs[0].stdout == runs[1].stdout and len(runs[0].stdout.splitlines()) == 4


def test_json_refuses_numbers_it_cannot_hold(painterly):
    broken = Path("broken", [[0.0, 0.0], [float("nan"), 1.0]], [0, 1])
    frame = type(painterly)(10, 10, type(painterly.root)("scene", (broken,)))
    with pytest.raises(ValueError, match="'broken'.*finite"):
        json_bytes(frame)


@pytest.mark.parametrize("precision", [0.01, 0.1])
def test_svg_at_precision_agrees_with_cairo(precision, painterly):
    """The agreement gate (tests/helpers.py) holds for sub-pixel painterly dots at the
    default precision and at ten times it."""
    import resvg_py

    svg = svg_bytes(painterly, precision).decode()
    other = png_pixels(bytes(resvg_py.svg_to_bytes(svg_string=svg, dpi=96)))
    scores = agreement(png_pixels(render.png_bytes(painterly)), other)
    assert scores["mean"] < 1.5 and scores["far"] < 0.02 and scores["worst_tile"] < 0.10, scores


def test_a_path_not_begun_by_a_move_starts_where_cairo_starts_it():
    """Cairo begins a path at a leading LINE's point and a leading curve's first control
    point; the SVG says so with an absolute M, never relative to another path's end."""
    from vecfx.display import CUBIC, LINE, MOVE
    from vecfx.render.svg_backend import batched_path_d
    before = (np.array([[5.0, 5.0], [10.0, 10.0]]), np.array([MOVE, LINE], dtype=np.uint8))
    curve = (np.array([[190.0, 10.0], [200.0, 20.0], [190.0, 150.0]]), np.array([CUBIC] * 3, dtype=np.uint8))
    line = (np.array([[10.0, 10.0], [190.0, 10.0], [190.0, 190.0]]), np.array([LINE] * 3, dtype=np.uint8))
    _, curve_d, line_d = batched_path_d([before, curve, line])
    points, letters = path_data.absolute_points(curve_d)
    assert letters == ["M", "C", "C", "C"] and np.allclose(points, [[190, 10], [190, 10], [200, 20], [190, 150]])
    points, letters = path_data.absolute_points(line_d)
    assert letters == ["M", "L", "L"] and np.allclose(points, line[0])


@pytest.mark.parametrize("field, value", [("codes", "0x"), ("codes", "09"), ("codes", [0, 1]),
                                          ("vertices", [100.7]), ("vertices", [10 ** 30])])
def test_a_version_2_reader_refuses_what_json_bytes_never_writes(field, value):
    document = json.loads(to_bytes(load(str(SAMPLES / "river.toml")).frame(3), "json"))

    def first_path(node):
        if node["type"] == "path":
            return node
        return next(found for child in node.get("children", []) if (found := first_path(child)) is not None)

    path = first_path(document["root"])
    written = path[field]
    path[field] = value if isinstance(value, list) and isinstance(written, str) else value + written[len(value):]
    with pytest.raises(ValueError, match="codes must be|whole numbers"):
        frame_from_json(document)
