"""Passes: each composed layer of a frame as its own transparent Frame (Scene.passes) and
sequence (`vecfx render --passes`), which laid over the background in the manifest's
order give the composite."""

import json
import os
from pathlib import Path as FilePath

import numpy as np
import pytest

import vecfx
from vecfx.cli import main
from vecfx.display import element_id

from helpers import agreement, png_pixels

SAMPLES = FilePath(__file__).parent.parent / "samples"


def two_layers(**first):
    scene = vecfx.Scene(width=96, height=64, frames=12, seed=2, background="#203040")
    scene.add("river", name="shot 010/water", **first)
    scene.add("fire", name="1st flames", base=(48, 60), width=40)
    return scene


def over(under_rgb: np.ndarray, under_alpha: np.ndarray, layer: np.ndarray):
    """Straight-alpha "over" of an RGBA layer (0-1) on straight RGB and alpha."""
    alpha = layer[..., 3]
    out_alpha = alpha + under_alpha * (1 - alpha)
    weight = (under_alpha * (1 - alpha))[..., None]
    rgb = (layer[..., :3] * alpha[..., None] + under_rgb * weight) / np.where(out_alpha > 0, out_alpha, 1)[..., None]
    return rgb, out_alpha


def composite(folder: FilePath, index: str, background) -> np.ndarray:
    """The passes of frame `index` laid over `background` in the manifest's order, 0-255."""
    recorded = json.loads((folder / "manifest.json").read_text())
    entries = recorded["frames"][index]
    first = png_pixels((folder / entries["png"]["file"]).read_bytes())
    rgb = np.broadcast_to(np.array(background.rgba[:3]), first.shape[:2] + (3,))
    alpha = np.full(first.shape[:2], background.a)
    for layer in recorded["passes"]:
        rgb, alpha = over(rgb, alpha, png_pixels((folder / entries[f"{layer}/png"]["file"]).read_bytes()) / 255)
    return np.concatenate([rgb, alpha[..., None]], axis=-1) * 255


def test_passes_are_the_composed_layers_alone_without_background():
    scene = two_layers()
    frame = scene.frame(4)
    passes = scene.passes(4)
    assert [layer for layer, _ in passes] == ["shot-010-water", "_1st-flames"]
    assert [layer for layer, _ in passes] == [element_id(group.name) for group in frame.root.children]
    for (_, alone), group in zip(passes, frame.root.children):
        assert alone.background is None
        assert (alone.width, alone.height, alone.view, alone.index, alone.time) == \
            (frame.width, frame.height, frame.view, frame.index, frame.time)
        assert [child.name for child in alone.root.children] == [group.name]
        assert vecfx.render.json_bytes(alone) != vecfx.render.json_bytes(frame)


def test_passes_keep_the_frames_size_and_view():
    scene = two_layers()
    scene.set_output_size(192, 128)
    assert {(alone.width, alone.height, alone.view) for _, alone in scene.passes(0)} == {(192, 128, (0, 0, 96, 64))}


def test_two_layers_with_one_id_are_refused_naming_both(tmp_path, capsys):
    path = tmp_path / "clash.toml"
    path.write_text('[[layer]]\neffect = "river"\nname = "shot 010/rain"\n\n'
                    '[[layer]]\neffect = "fire"\nname = "shot-010-rain"\n', encoding="utf-8")
    assert main(["render", str(path), "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err
    assert "layer[1].name" in error and "'shot-010-rain'" in error and "'shot 010/rain'" in error
    assert "'shot-010-rain'" in error.split("both give the id", 1)[1]
    assert not (tmp_path / "out").exists()


def test_render_passes_writes_a_transparent_sequence_per_layer(tmp_path):
    scene = two_layers()
    results = list(scene.render(tmp_path, formats=("png", "svg"), frames=range(2, 4), passes=True,
                                pattern="shot_####", start_number=1001))
    assert [result.index for result in results] == [2, 3]
    names = sorted(os.listdir(tmp_path))
    assert names == ["_1st-flames", "manifest.json", "shot-010-water", "shot_1003.png", "shot_1003.svg",
                     "shot_1004.png", "shot_1004.svg"]
    for layer in ("_1st-flames", "shot-010-water"):
        assert sorted(os.listdir(tmp_path / layer)) == ["shot_1003.png", "shot_1003.svg", "shot_1004.png",
                                                        "shot_1004.svg"]
        assert png_pixels((tmp_path / layer / "shot_1003.png").read_bytes())[0, 0, 3] == 0
    recorded = json.loads((tmp_path / "manifest.json").read_text())
    assert recorded["passes"] == ["shot-010-water", "_1st-flames"]
    entry = recorded["frames"]["2"]["_1st-flames/svg"]
    assert entry["file"] == "_1st-flames/shot_1003.svg" and entry["number"] == 1003
    assert entry["bytes"] == (tmp_path / "_1st-flames" / "shot_1003.svg").stat().st_size


def test_a_layer_not_drawn_in_a_frame_gets_an_empty_pass(tmp_path):
    scene = two_layers(start=3)
    list(scene.render(tmp_path, formats=("png",), frames=range(2, 4), passes=True))
    assert not png_pixels((tmp_path / "shot-010-water" / "frame_0002.png").read_bytes())[..., 3].any()
    assert png_pixels((tmp_path / "shot-010-water" / "frame_0003.png").read_bytes())[..., 3].any()
    # Frame 2 lacks the water, frame 3 puts it in its place: below the flames.
    assert json.loads((tmp_path / "manifest.json").read_text())["passes"] == ["shot-010-water", "_1st-flames"]


def test_resume_redoes_only_a_missing_pass_file(tmp_path, capsys):
    arguments = ["render", "--effect", "river", "--size", "64x48", "--frames", "0:3", "--format", "png",
                 "--passes", "--out", str(tmp_path)]
    assert main(arguments) == 0
    (tmp_path / "river" / "frame_0001.png").unlink()
    kept = (tmp_path / "frame_0001.png").stat().st_mtime_ns
    capsys.readouterr()
    assert main([*arguments, "--resume"]) == 0
    assert "2 already complete" in capsys.readouterr().out
    assert (tmp_path / "river" / "frame_0001.png").exists()
    assert (tmp_path / "frame_0001.png").stat().st_mtime_ns == kept


def test_a_layer_id_that_would_look_like_a_frame_file_is_refused(tmp_path, capsys):
    path = tmp_path / "odd.toml"
    path.write_text('[[layer]]\neffect = "river"\nname = "manifest.json"\n', encoding="utf-8")
    assert main(["render", str(path), "--passes", "--out", str(tmp_path / "out")]) == 2
    assert "rename the layer" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_layer_id_too_long_for_a_folder_is_refused(tmp_path, capsys):
    path = tmp_path / "long.toml"
    path.write_text(f'[[layer]]\neffect = "river"\nname = "{"雨" * 60}"\n', encoding="utf-8")
    assert main(["render", str(path), "--passes", "--out", str(tmp_path / "out")]) == 2
    assert "shorten the layer's name" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_ids_differing_only_in_case_are_refused():
    """They would share a pass folder on a disk that ignores case (macOS, Windows)."""
    scene = vecfx.Scene(width=96, height=64, frames=1)
    scene.add("river", name="Rain")
    with pytest.raises(vecfx.errors.InputError, match="both give the id"):
        scene.add("fire", name="rain")


@pytest.mark.parametrize("sample, frame", [("storm-3d", 100), ("harbour-night", 60)])
def test_passes_over_the_background_reproduce_the_composite(tmp_path, sample, frame):
    scene = vecfx.load(SAMPLES / f"{sample}.toml")
    assert main(["render", str(SAMPLES / f"{sample}.toml"), "--frames", str(frame), "--format", "png",
                 "--passes", "--quiet", "--out", str(tmp_path)]) == 0
    recorded = json.loads((tmp_path / "manifest.json").read_text())
    assert recorded["passes"] == [element_id(group.name) for group in scene.frame(frame).root.children]
    expected = png_pixels((tmp_path / f"frame_{frame:04d}.png").read_bytes())
    scores = agreement(expected, composite(tmp_path, str(frame), scene.background_at(frame)))
    assert scores["mean"] < 1.5 and scores["far"] < 0.02 and scores["worst_tile"] < 0.10, scores
