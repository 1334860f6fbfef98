"""`vecfx bench`, the performance report: its columns, the floor, the peer, the plot."""

from __future__ import annotations

import ast
import json
from pathlib import Path as FilePath

import numpy as np
import pytest

from vecfx import bench
from vecfx.cli import main
from vecfx.render import cairo_backend

from helpers import effect_scene, png_pixels
from svg_validation import assert_valid_svg


def test_bench_json_has_every_column_and_ratio(tmp_path, capsys):
    target = tmp_path / "bench.json"
    assert main(["bench", "--effect", "candle", "--size", "160x128", "--frames", "1", "--json", str(target)]) == 0
    report = json.loads(target.read_text())
    row = report["results"][0]
    for key in ("model_ms", "raster_ms", "encode_ms", "png_ms", "svg_ms", "pdf_ms", "json_ms", "floor_ms",
                "png_bytes", "svg_bytes", "pdf_bytes", "json_bytes", "cairo_calls", "floor_calls",
                "png_vs_floor", "svg_vs_raster", "pdf_vs_raster"):
        assert key in row, key
    # The PNG column is end to end: model + raster + encode of the same frame.
    assert row["png_ms"] == pytest.approx(row["model_ms"] + row["raster_ms"] + row["encode_ms"], rel=1e-6)
    assert 0 < row["cairo_calls"] <= row["floor_calls"]
    assert set(report["summary"]) == {"png_vs_floor", "svg_vs_raster", "pdf_vs_raster"}
    assert "png/fl" in capsys.readouterr().out


@pytest.mark.parametrize("effect", ["fire", "snow"])   # paths, and dots (circles replayed as curves)
def test_floor_replays_the_same_picture(effect):
    frame = effect_scene(effect, frame_size=(200, 160), seed=1).frame(2)
    floor = png_pixels(bench.floor_png(frame, bench.floor_ops(frame)))
    ours = png_pixels(cairo_backend.png_bytes(frame))
    assert np.abs(floor - ours).mean() < 0.05


def test_cairo_calls_counts_few_calls_per_path():
    frame = effect_scene("heavy-rain", frame_size=(200, 160), seed=1).frame(2)
    assert bench.cairo_calls(frame) < len(bench.floor_ops(frame)) / 5


@pytest.mark.skipif(not bench.peer_available(), reason="drawsvg/cairosvg not installed")
def test_peer_builds_the_same_frame():
    scene = effect_scene("smoke-skein", frame_size=(160, 128), seed=1)
    frame = scene.frame(1)
    assert b"<svg" in bench.peer_svg(frame)
    peer = png_pixels(bench.peer_png(frame))
    assert peer.shape == (128, 160, 4)
    assert np.abs(peer - png_pixels(cairo_backend.png_bytes(frame))).mean() < 3.0
    row = bench.bench_scene(scene, 1, peer=True)
    assert row["peer_svg_ms"] > 0 and row["peer_png_ms"] > 0


def test_scaling_plot_png_and_svg(tmp_path):
    rows = [{"effect": "a", "elements": n, "model_ms": n / 100} for n in (10, 100, 1000)]
    rows += [{"effect": "b", "elements": n, "model_ms": n / 50 + 1} for n in (10, 1000, 100000)]
    bench.scaling_plot(rows, str(tmp_path / "plot.png"))
    bench.scaling_plot(rows, str(tmp_path / "plot.svg"))
    assert png_pixels((tmp_path / "plot.png").read_bytes()).shape == (480, 720, 4)
    assert_valid_svg((tmp_path / "plot.svg").read_bytes())


BENCH = FilePath(bench.__file__).parent


def private(name: str) -> bool:
    return name.startswith("_") and not name.endswith("__")      # dunders are public


def private_uses(source: str) -> list[str]:
    """Private names `source` takes from outside: `from vecfx.x import _y` (but from bench
    itself) and `x._y` on anything but self."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and not (node.level == 1 and node.module):
            found += [f"from {'.' * node.level}{node.module} import {alias.name}" for alias in node.names
                      if private(alias.name)]
        elif isinstance(node, ast.ImportFrom):
            continue        # a sibling module of the bench package
        elif isinstance(node, ast.Attribute) and private(node.attr):
            if not (isinstance(node.value, ast.Name) and node.value.id == "self"):
                found.append(ast.unparse(node))
    return found


def test_bench_uses_only_public_names_of_other_modules():
    modules = sorted(BENCH.glob("*.py"))
    assert len(modules) > 1
    for module in modules:
        assert private_uses(module.read_text()) == [], module.name
    assert private_uses("from ..render.cairo_backend import _FFI\nx = cairo_backend._LAYOUTS") == [
        "from ..render.cairo_backend import _FFI", "cairo_backend._LAYOUTS"]


def test_tests_use_no_private_bench_names():
    tests = FilePath(__file__).parent
    for path in sorted(tests.glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("vecfx.bench"):
                assert not [alias.name for alias in node.names if private(alias.name)], path.name
            elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "bench":
                assert not private(node.attr), (path.name, node.attr)


@pytest.mark.slow
def test_throughput_times_warm_runs_of_each_worker_count(monkeypatch):
    from vecfx.output import throughput

    calls = []
    real = throughput.render_frames

    def recording(scene, out, formats, frames, workers):
        calls.append((frames, workers))
        return real(scene, out, formats, frames, workers=workers)

    monkeypatch.setattr(throughput, "render_frames", recording)
    measured = throughput.render_throughput(frames=6, workers=(1, 2), size=(96, 64), repeats=2)
    assert measured["frames"] == 6 and measured["size"] == "96x64" and measured["repeats"] == 2
    assert measured["fps"][1] > 0 and measured["fps"][2] > 0
    assert measured["scaling"] == pytest.approx(measured["fps"][2] / measured["fps"][1])
    assert measured["process_scaling"] == pytest.approx(measured["fps"][2] / measured["fps"]["1 one-thread"])
    # Each timed run follows an untimed warm-up of other frames, counts taken in turns.
    warm, timed = range(0, 4), range(4, 10)
    assert calls == [(warm, 1), (timed, 1), (warm, 2), (timed, 2), (warm, 1), (timed, 1)] * 2


def test_one_thread_deflate_gives_the_same_png():
    from vecfx.render import png_encode

    pixels = np.random.default_rng(4).integers(0, 255, (600, 800 * 4), dtype=np.uint8)
    threaded = png_encode._zlib_stream(pixels, 6)
    with png_encode.one_thread():
        assert not png_encode._parallel_allowed()
        assert png_encode._zlib_stream(pixels, 6) == threaded
    assert png_encode._parallel_allowed()


def test_an_unknown_effect_is_refused_not_skipped(capsys):
    assert main(["bench", "--effect", "nosuch", "--frames", "1", "--no-floor"]) == 2
    assert "unknown effect 'nosuch'" in capsys.readouterr().err


def test_a_missing_samples_folder_is_a_usage_error(tmp_path, capsys):
    assert main(["bench", "--samples", str(tmp_path / "nowhere"), "--frames", "1"]) == 2
    assert "--samples" in capsys.readouterr().err
