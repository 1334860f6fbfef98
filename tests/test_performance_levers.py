"""Issue 10's renderer levers keep their promises: same geometry and pixels, bounded
memory (every effect's SVG is checked for SVG 1.1 in test_contract)."""

from __future__ import annotations

import io
import subprocess

import numpy as np
import path_data
import pytest

from vecfx.bench import peak_memory
from vecfx.cli import main
from vecfx.display import CLOSE, CUBIC, Color, Dots, Frame, Group, cubic_subpaths, join_subpaths, polyline
from vecfx.render import cairo_backend, png_encode, svg_backend, to_bytes
from vecfx.render.base import dot_color_groups

from helpers import assert_renderers_agree, effect_scene, png_pixels


def _reference_path_data(vertices, codes):
    """The layout written out segment by segment (the obvious, slow way)."""
    rows = []
    index = 0
    while index < len(codes):
        code = int(codes[index])
        if code == CUBIC:
            rows.append(("h", CUBIC, 4))
            rows += [("p", *vertices[index + k]) for k in range(3)]
            index += 3
            continue
        rows.append(("h", code, 1 if code == CLOSE else 2))
        if code != CLOSE:
            rows.append(("p", *vertices[index]))
        index += 1
    data = np.zeros((len(rows), 2))
    headers = data.view(np.int32).reshape(-1, 4)
    for row, entry in enumerate(rows):
        if entry[0] == "h":
            headers[row, 0], headers[row, 1] = entry[1], entry[2]
        else:
            data[row] = entry[1:]
    return data


@pytest.mark.parametrize("seed", range(6))
def test_path_data_matches_the_segment_by_segment_layout(seed):
    rng = np.random.default_rng(seed)
    pieces = []
    for _ in range(rng.integers(1, 5)):
        if rng.random() < 0.5:
            controls = rng.random((rng.integers(1, 4), rng.integers(1, 5), 4, 2))
            pieces.append(cubic_subpaths(controls, rng.random() < 0.5))
        else:
            pieces.append(polyline(rng.random((rng.integers(2, 6), 2)), rng.random() < 0.5))
    vertices, codes = join_subpaths(pieces)
    for _ in range(2):  # second call comes from the layout cache
        assert cairo_backend.path_data(vertices, codes).tobytes() == _reference_path_data(vertices, codes).tobytes()
    moved = vertices + 1.0
    assert cairo_backend.path_data(moved, codes).tobytes() == _reference_path_data(moved, codes).tobytes()


def test_dot_color_groups_first_appearance_order_and_partition():
    rng = np.random.default_rng(3)
    palette = rng.random((7, 4))
    choice = rng.integers(0, 7, 500)
    dots = Dots("d", rng.random((500, 2)) * 100, 1.0, palette[choice])
    groups = list(dot_color_groups(dots))
    first_seen = list(dict.fromkeys(choice.tolist()))
    assert len(groups) == len(first_seen)
    covered = np.concatenate([members for _, members in groups])
    assert sorted(covered.tolist()) == list(range(500))
    for (paint, members), color in zip(groups, first_seen):
        assert np.all(choice[members] == color)
        assert np.all(np.diff(members) > 0)  # dot order kept inside a colour
        assert np.allclose(paint.rgba, np.round(palette[color] * 255) / 255)
    single = list(dot_color_groups(Dots("s", [[1, 1], [2, 2]], 1.0, [[1, 0, 0, 1], [1, 0, 0, 1]])))
    assert len(single) == 1


def _cairo_png_pixels(surface):
    buffer = io.BytesIO()
    surface.write_to_png(buffer)
    return png_pixels(buffer.getvalue())


@pytest.mark.parametrize("size,alpha", [((64, 48), 1.0), ((64, 48), 0.5), ((1100, 1000), 1.0), ((1100, 1000), 0.6)])
def test_png_encoder_gives_cairos_pixels(size, alpha):
    """Small and large (two-band parallel deflate) images, opaque and translucent."""
    rng = np.random.default_rng(1)
    frame = Frame(*size, Group("root", (Dots("d", rng.random((300, 2)) * size, rng.random(300) * 20 + 1,
                                                Color(0.9, 0.3, 0.1, 0.7)),)), Color(0.1, 0.2, 0.3, alpha))
    surface = cairo_backend.raster(frame)
    expected = _cairo_png_pixels(surface)
    for level in (0, 1, 6, 9):
        data = png_encode.encode_argb32(surface.get_data(), surface.get_width(), surface.get_height(),
                                        surface.get_stride(), level)
        assert np.array_equal(png_pixels(data), expected)
    with pytest.raises(ValueError):
        png_encode.encode_rgba(np.zeros((2, 2, 3), np.uint8), 10)


def test_png_compression_threads_through_to_bytes_and_cli(tmp_path):
    frame = effect_scene("river", frame_size=(160, 128), seed=1).frame(1)
    stored, packed = to_bytes(frame, "png", png_compression=0), to_bytes(frame, "png")
    assert len(stored) > len(packed)
    assert np.array_equal(png_pixels(stored), png_pixels(packed))
    assert to_bytes(frame, "png") == to_bytes(frame, "png", 6)
    assert main(["render", "--effect", "river", "--size", "160x128", "--frames", "0:1", "--format", "png",
                 "--png-compression", "0", "--out", str(tmp_path), "--quiet"]) == 0
    assert (tmp_path / "frame_0000.png").stat().st_size > len(packed)
    assert main(["render", "--effect", "river", "--png-compression", "12", "--out", str(tmp_path)]) == 2


def test_sprays_of_tiny_dots_agree_across_renderers():
    rng = np.random.default_rng(5)
    centers = rng.random((3000, 2)) * [320, 240]
    frame = Frame(320, 240, Group("root", (Dots("spray", centers, rng.uniform(0.3, 1.4, 3000),
                                                  Color(0.1, 0.1, 0.4, 0.8)),)), Color(1, 1, 1, 1))
    assert_renderers_agree(frame)


@pytest.mark.slow
def test_memory_stays_flat_over_a_long_render():
    """Cheap version of the 1,000-frame 1920x1080 check (`vecfx bench --memory`)."""
    result = peak_memory("river", frames=120, size=(500, 400))
    early, middle, late = result["peak_rss_mb"]
    assert late < 400
    assert late - middle < 15, result


@pytest.mark.slow
def test_peak_memory_is_the_renders_not_the_callers():
    """A caller holding 600 MB must not show in the render's peak (Linux carries
    ru_maxrss over from the parent through fork and exec)."""
    alone = peak_memory("candle", frames=2, size=(160, 128))["peak_rss_mb"][-1]
    held = np.ones(600 * 2**20 // 8)        # written, so resident
    beside = peak_memory("candle", frames=2, size=(160, 128))["peak_rss_mb"][-1]
    del held
    assert beside < 300 and abs(beside - alone) < 20, (alone, beside)


def test_pdf_dots_as_round_capped_strokes_look_like_the_png(tmp_path, pdftoppm):
    """PDF dots are zero-length round-capped strokes: poppler must paint them as Cairo's
    PNG circles (a zero radius paints nothing, not a hairline dot)."""
    rng = np.random.default_rng(2)
    colors = rng.random((400, 4)) * [1, 1, 1, 0.5] + [0, 0, 0, 0.5]
    radii = rng.uniform(0.3, 6.0, 400)
    radii[:20] = 0.0
    frame = Frame(200, 160, Group("root", (Dots("d", rng.random((400, 2)) * [200, 160], radii, colors),)),
                  Color(1, 1, 1, 1))
    (tmp_path / "f.pdf").write_bytes(to_bytes(frame, "pdf"))
    subprocess.run([pdftoppm, "-png", "-r", "72", "-singlefile", str(tmp_path / "f.pdf"), str(tmp_path / "f")],
                   check=True)
    poppler = png_pixels((tmp_path / "f.png").read_bytes())
    assert np.abs(poppler - png_pixels(to_bytes(frame, "png"))).mean() < 1.5
    empty = Frame(40, 40, Group("root", (Dots("d", [[20, 20]], 0.0, Color(0, 0, 0, 1)),)), Color(1, 1, 1, 1))
    (tmp_path / "e.pdf").write_bytes(to_bytes(empty, "pdf"))
    subprocess.run([pdftoppm, "-png", "-r", "72", "-singlefile", str(tmp_path / "e.pdf"), str(tmp_path / "e")],
                   check=True)
    assert png_pixels((tmp_path / "e.png").read_bytes()).min() == 255


def test_pdf_pen_width_classes_keep_every_dot_within_its_tolerance():
    """PDF dots share strokes by pen-width class: every dot's radius stays within 1/128 px
    or 0.5% of itself, and the classes are coarse enough to share (few per octave)."""
    widths = np.concatenate([np.linspace(0.0, 50.0, 100001), [1e-12, 1.5625, 1e4]])
    classes = cairo_backend.pdf_pen_classes(widths)
    drawn = np.array([cairo_backend.pdf_pen_width(int(k)) for k in classes])
    radius_error = np.abs(drawn - widths) / 2.0
    assert np.all(radius_error <= np.maximum(1.0 / 128.0, 0.005 * widths / 2.0) + 1e-12)
    assert np.all(np.diff(classes[:100001]) >= 0)
    assert len(np.unique(classes[(widths >= 4.0) & (widths < 8.0)])) < 80


@pytest.mark.parametrize("scale", [0.01, 1.0, 500.0, 20000.0, 3e7, 3e12])
def test_vectorised_path_data_matches_python_formatting(scale):
    """The character-matrix formatter's compact relative path data reaches the points
    '%.2f' writes absolutely (to the last digit, up to float rounding of ties), the same
    commands; past its range (±10^12 px) Python's formatting writes the path."""
    rng = np.random.default_rng(int(scale * 100) % 1000)
    vertices, codes = join_subpaths([cubic_subpaths((rng.random((4, 3, 4, 2)) - 0.5) * scale, True),
                                     polyline((rng.random((5, 2)) - 0.5) * scale)])
    fast, slow = svg_backend.path_d(vertices, codes), svg_backend._path_d_python(vertices, codes, 2)
    (fast_points, fast_letters), (slow_points, slow_letters) = map(path_data.absolute_points, (fast, slow))
    assert fast_letters == slow_letters
    assert np.abs(fast_points - slow_points).max() <= 0.01 * (1 + 1e-9) + abs(scale) * 1e-15
    assert (fast == slow) == (scale > 1e12)
    centers, radii = (rng.random((30, 2)) - 0.5) * scale, rng.random(30) * scale
    expected = np.concatenate([centers, radii[:, None]], axis=1)
    tolerance = 0.01 * (1 + 1e-9) + abs(scale) * 1e-15
    assert np.abs(path_data.circles(svg_backend.circles_d(centers, radii)) - expected).max() <= tolerance
