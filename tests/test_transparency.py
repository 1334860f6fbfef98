"""Frames without a background: `--transparent` on every command that builds a scene, and
`background = "none"` (or "transparent") in a scene file."""

import json

import numpy as np
import pytest

import vecfx
from vecfx.cli import build_parser, main
from vecfx.cli.common import scene_from_args

from helpers import png_pixels

# Every command that builds its scene from a SCENE file or --effect, with what it must be given.
SCENE_COMMANDS = {"render": [], "sheet": ["--out", "x.pdf"], "video": ["--out", "x.mp4"],
                  "flipbook": ["--out", "book"], "lottie": ["--out", "x.json"]}


def scene_file(tmp_path, background: str):
    path = tmp_path / "scene.toml"
    path.write_text(f'[scene]\nwidth = 64\nheight = 48\nbackground = "{background}"\n\n'
                    '[[layer]]\neffect = "river"\n', encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("command", sorted(SCENE_COMMANDS))
def test_transparent_flag_drops_the_background_on_every_scene_command(command):
    args = build_parser().parse_args([command, "--effect", "fire", "--transparent", *SCENE_COMMANDS[command]])
    scene = scene_from_args(args)
    assert scene.background is None and scene.frame(0).background is None
    opaque = scene_from_args(build_parser().parse_args([command, "--effect", "fire", *SCENE_COMMANDS[command]]))
    assert opaque.frame(0).background is not None


@pytest.mark.parametrize("word", ["none", "transparent", "None", " NONE "])
def test_scene_file_background_none_means_no_background(tmp_path, word):
    scene = vecfx.load(scene_file(tmp_path, word))
    assert scene.background is None
    assert scene.frame(3).background is None
    assert scene.background_at(3) is None


def test_a_python_scene_takes_none_for_no_background():
    assert vecfx.Scene(background=None).frame(0).background is None


def test_a_keyframed_background_takes_colours_only(tmp_path, capsys):
    path = tmp_path / "scene.toml"
    path.write_text('[scene]\nbackground = { keys = [[0, "#000000"], [10, "none"]] }\n[[layer]]\neffect = "river"\n')
    assert main(["validate", str(path)]) == 2
    assert "scene.background.keys[1][1]" in capsys.readouterr().err
    path.write_text('[scene]\nbackground = "none"\n[[layer]]\neffect = "river"\n')
    assert main(["validate", str(path)]) == 0


def test_transparent_flag_overrides_a_scene_files_background(tmp_path):
    args = build_parser().parse_args(["render", scene_file(tmp_path, "#102030"), "--transparent"])
    assert scene_from_args(args).frame(0).background is None


def test_transparent_render_writes_transparent_png_and_a_null_json_background(tmp_path):
    assert main(["render", "--effect", "fire", "--size", "96x96", "--frames", "4", "--format", "png,json",
                 "--transparent", "--quiet", "--out", str(tmp_path)]) == 0
    pixels = png_pixels((tmp_path / "frame_0004.png").read_bytes())
    assert pixels[0, 0, 3] == 0                          # a corner the fire does not reach
    assert (pixels[..., 3] == 255).any()                 # the flames themselves stay opaque
    assert json.loads((tmp_path / "frame_0004.json").read_text())["background"] is None


def test_a_transparent_scene_renders_like_its_opaque_one_over_its_background(tmp_path):
    """Nothing but the background changes: the transparent PNG laid over the opaque one's
    colour gives the opaque frame (within 8-bit rounding of straight alpha)."""
    opaque = vecfx.load(scene_file(tmp_path, "#102030"))
    clear = vecfx.load(scene_file(tmp_path, "none"))
    under = np.array([0x10, 0x20, 0x30], dtype=float)
    expected = png_pixels(vecfx.render.png_bytes(opaque.frame(5)))
    layer = png_pixels(vecfx.render.png_bytes(clear.frame(5)))
    alpha = layer[..., 3:] / 255
    composed = layer[..., :3] * alpha + under * (1 - alpha)
    assert (layer[..., 3] < 255).any()
    assert np.abs(composed - expected[..., :3]).max() <= 3


def test_the_scene_hash_tells_a_transparent_render_from_an_opaque_one(tmp_path):
    from vecfx.output.manifest import scene_hash

    assert scene_hash(vecfx.load(scene_file(tmp_path, "none"))) != scene_hash(vecfx.load(scene_file(tmp_path,
                                                                                                    "#000000")))

