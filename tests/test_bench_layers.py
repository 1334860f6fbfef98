"""`vecfx bench` layer by layer: a composed scene's frame split into its layers' model and
raster time, paths, dots, Cairo calls and SVG bytes, which add up to the frame's."""

from __future__ import annotations

import dataclasses
import json

import pytest

from vecfx import Scene, bench
from vecfx.cli import main
from vecfx.display import Group
from vecfx.render import to_bytes

CAMERA = {"position": [-3.0, 2.5, -9.0], "look_at": [0.5, 0.5, 6.0], "fov": 50.0}
SOLIDS = [{"shape": "box", "base": [-1.0, 0.0, 2.0], "size": [2.0, 2.0, 1.0], "color": "#8f8577"},
          {"shape": "box", "base": [2.0, 0.0, 5.0], "size": [1.5, 3.0, 1.5], "color": "#7d8a8f"}]
# Where each layer lands in the frame: world layers are composed props first.
DRAWING_ORDER = ["title", "houses", "rain"]


def street() -> Scene:
    """A small composed shot: a screen layer, rain held out behind props (given after it)."""
    scene = Scene(width=160, height=120, frames=4, seed=5, background="#39434f", camera=CAMERA)
    scene.add("light-rain", "title")
    scene.add("heavy-rain", "rain", space="world")
    scene.add("props", "houses", space="world", solids=SOLIDS)
    return scene


@pytest.fixture(scope="module")
def breakdown():
    scene = street()
    return scene, bench.bench_scene(scene, 1, floor=False, layers=True)


def test_layers_come_in_drawing_order_with_every_column(breakdown):
    _, row = breakdown
    assert [layer["layer"] for layer in row["layers"]] == DRAWING_ORDER
    for layer in row["layers"]:
        for key in ("effect", "space", "model_ms", "draw_ms", "occluders_ms", "compose_ms", "raster_ms", "paths",
                    "subpaths", "dots", "cairo_calls", "svg_bytes"):
            assert key in layer, key
        assert layer["model_ms"] == pytest.approx(layer["draw_ms"] + layer["occluders_ms"] + layer["compose_ms"])
        assert layer["draw_ms"] > 0 and layer["raster_ms"] > 0 and layer["svg_bytes"] > 0


def test_layer_counts_add_up_to_the_frames(breakdown):
    scene, row = breakdown
    frame = scene.frame(bench.timed_frames(scene, 1)[0])
    layers, own = row["layers"], row["frame_own"]
    whole = bench.drawn(frame.root)
    for key in ("paths", "subpaths", "dots"):
        assert sum(layer[key] for layer in layers) == whole[key], key
    assert whole["paths"] > 0 and whole["dots"] >= 0
    assert sum(layer["cairo_calls"] for layer in layers) + own["cairo_calls"] == bench.cairo_calls(frame) \
        == row["cairo_calls"]
    document = len(to_bytes(dataclasses.replace(frame, root=Group(frame.root.name, ())), "svg"))
    assert own["svg_bytes"] == document
    # Each layer written alone opens its own <defs> for its clip paths, so a few bytes a layer apart.
    assert abs(sum(layer["svg_bytes"] for layer in layers) + document - len(to_bytes(frame, "svg"))) <= 8 * len(layers)


def test_layer_model_times_add_up_to_the_frames(breakdown):
    _, row = breakdown
    layers = {layer["layer"]: layer for layer in row["layers"]}
    assert sum(layer["model_ms"] for layer in layers.values()) == pytest.approx(row["model_ms"], rel=1e-9)
    # Only props paint solids; holding the rain out behind them is where the composition costs.
    assert layers["houses"]["occluders_ms"] > 3 * layers["rain"]["occluders_ms"]
    assert layers["rain"]["compose_ms"] > 3 * layers["title"]["compose_ms"]


def test_the_callers_scene_is_left_as_it_was():
    scene = street()
    before = dict(scene.__dict__)
    bench.bench_scene(scene, 1, floor=False, layers=True)
    assert scene.__dict__ == before       # not wrapped, not even a drawing kept


def test_the_report_prints_and_writes_the_layers_under_a_scene(tmp_path, capsys):
    path = tmp_path / "street.toml"
    path.write_text(f"""
[scene]
name = "street"
width = 160
height = 120
frames = 4
background = "#39434f"

[camera]
position = {CAMERA['position']}
look_at = {CAMERA['look_at']}
fov = {CAMERA['fov']}

[[layer]]
effect = "heavy-rain"
name = "rain"
space = "world"

[[layer]]
effect = "props"
name = "houses"
space = "world"
[layer.params]
solids = [{{ shape = "box", base = [-1.0, 0.0, 2.0], size = [2.0, 2.0, 1.0] }}]
""")
    target = tmp_path / "bench.json"
    common = ["bench", "--scene", str(path), "--frames", "1", "--no-floor", "--no-cases", "--quiet"]
    assert main([*common, "--json", str(target)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    row = next(number for number, line in enumerate(lines) if line.startswith("street.toml"))
    assert "layer (drawing order)" in lines[row + 1]
    assert lines[row + 2].split()[:2] == ["houses", "props"] and lines[row + 3].split()[:2] == ["rain", "heavy-rain"]
    assert lines[row + 4].lstrip().startswith("(the frame itself)")
    (result,) = json.loads(target.read_text())["results"]
    assert [layer["layer"] for layer in result["layers"]] == ["houses", "rain"]
    assert set(result["frame_own"]) == {"raster_ms", "cairo_calls", "svg_bytes"}
    assert main([*common, "--no-layers", "--json", str(target)]) == 0
    assert "layer (drawing order)" not in capsys.readouterr().out
    assert "layers" not in json.loads(target.read_text())["results"][0]


def test_a_one_layer_scene_has_no_layer_table(tmp_path, capsys):
    path = tmp_path / "rain.toml"
    path.write_text('[scene]\nwidth = 96\nheight = 64\nframes = 3\n\n[[layer]]\neffect = "light-rain"\n')
    assert main(["bench", "--scene", str(path), "--frames", "1", "--no-floor", "--no-cases", "--quiet"]) == 0
    assert "layer (drawing order)" not in capsys.readouterr().out
