"""`--size` on a scene file: the same shot at another size, scaled uniformly (Frame.view),
another aspect ratio only with `--fit letterbox|crop`; with `--effect` it stays the size
the effect is drawn at."""

import json

import numpy as np
import pytest

import vecfx
from vecfx.cli import build_parser, main
from vecfx.cli.common import scene_from_args
from vecfx.output.manifest import scene_hash
from vecfx.params import ParamError
from vecfx.scene import fitted_view

from helpers import png_pixels


def scene_file(tmp_path, width=500, height=400):
    path = tmp_path / "shot.toml"
    path.write_text(f'[scene]\nwidth = {width}\nheight = {height}\nbackground = "#6f9a48"\n\n'
                    '[[layer]]\neffect = "river"\n', encoding="utf-8")
    return str(path)


def scene_for(*arguments):
    return scene_from_args(build_parser().parse_args(["render", *arguments]))


def test_a_scene_at_its_own_size_has_no_view(tmp_path):
    frame = scene_for(scene_file(tmp_path)).frame(0)
    assert (frame.width, frame.height, frame.view) == (500, 400, None)


def test_size_of_the_same_ratio_scales_the_whole_shot(tmp_path):
    scene = scene_for(scene_file(tmp_path), "--size", "1000x800")
    frame = scene.frame(3)
    assert (scene.width, scene.height) == (500, 400)           # the drawing keeps its size
    assert (frame.width, frame.height, frame.view) == (1000, 800, (0, 0, 500, 400))
    # The drawing itself is the one at the scene's own size.
    assert vecfx.render.json_bytes(frame) != vecfx.render.json_bytes(vecfx.load(scene_file(tmp_path)).frame(3))
    same = json.loads(vecfx.render.json_bytes(frame))
    own = json.loads(vecfx.render.json_bytes(vecfx.load(scene_file(tmp_path)).frame(3)))
    assert same["root"] == own["root"]


def test_a_size_rounded_to_whole_pixels_keeps_the_ratio(tmp_path):
    frame = scene_for(scene_file(tmp_path, 1280, 720), "--size", "854x480").frame(0)
    x, y, width, height = frame.view
    assert (frame.width, frame.height) == (854, 480)
    assert width / height == pytest.approx(854 / 480) and height == 720 and abs(x) < 1 and y == 0


def test_another_ratio_is_refused_naming_both(tmp_path, capsys):
    assert main(["render", scene_file(tmp_path), "--size", "1920x1080", "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err
    assert "--size 1920x1080" in error and "16:9 (1.778)" in error and "5:4 (1.250)" in error
    assert "letterbox" in error and "crop" in error and "Traceback" not in error
    assert not (tmp_path / "out").exists()


def test_letterbox_grows_the_view_to_the_outputs_ratio_centred(tmp_path):
    wide = scene_for(scene_file(tmp_path), "--size", "1000x400", "--fit", "letterbox").frame(0)
    assert (wide.width, wide.height, wide.view) == (1000, 400, (-250.0, 0.0, 1000.0, 400.0))
    tall = scene_for(scene_file(tmp_path), "--size", "500x800", "--fit", "letterbox").frame(0)
    assert tall.view == (0.0, -200.0, 500.0, 800.0)


def test_crop_shrinks_the_view_to_the_outputs_ratio_centred(tmp_path):
    wide = scene_for(scene_file(tmp_path), "--size", "1000x400", "--fit", "crop").frame(0)
    assert (wide.width, wide.height, wide.view) == (1000, 400, (0.0, 100.0, 500.0, 200.0))
    tall = scene_for(scene_file(tmp_path), "--size", "400x800", "--fit", "crop").frame(0)
    assert tall.view == (150.0, 0.0, 200.0, 400.0)


@pytest.mark.parametrize("fit", [None, "letterbox", "crop"])
def test_every_view_has_the_outputs_aspect_ratio(fit):
    for output in ((1000, 800), (640, 480), (333, 777), (1920, 1080)):
        try:
            view = fitted_view((500, 400), output, fit)
        except ParamError:
            assert fit is None
            continue
        assert view[2] / view[3] == pytest.approx(output[0] / output[1])


def test_with_effect_size_is_still_the_size_drawn_at():
    scene = scene_for("--effect", "river", "--size", "320x240")
    frame = scene.frame(0)
    assert (scene.width, scene.height) == (320, 240)
    assert (frame.width, frame.height, frame.view) == (320, 240, None)


@pytest.mark.parametrize("arguments, needle", [
    (["--effect", "river", "--size", "320x240", "--fit", "crop"], "--fit goes with a SCENE file"),
    (["--effect", "river", "--fit", "letterbox"], "--fit letterbox goes with --size"),
    (["--effect", "river", "--fit", "stretch"], "--fit"),
])
def test_fit_without_a_scene_size_is_a_usage_error(tmp_path, capsys, arguments, needle):
    assert main(["render", *arguments, "--out", str(tmp_path / "out")]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_scene_hash_covers_the_output_size(tmp_path):
    own = vecfx.load(scene_file(tmp_path))
    larger = vecfx.load(scene_file(tmp_path))
    larger.set_output_size(1000, 800)
    boxed = vecfx.load(scene_file(tmp_path))
    boxed.set_output_size(1000, 400, "letterbox")
    assert len({scene_hash(own), scene_hash(larger), scene_hash(boxed)}) == 3


def test_the_library_refuses_an_unknown_fit():
    with pytest.raises(ParamError, match="letterbox, crop"):
        vecfx.Scene().set_output_size(1000, 800, "stretch")


def test_a_scene_rendered_at_twice_its_size_is_its_own_frame_scaled(tmp_path):
    assert main(["render", scene_file(tmp_path, 160, 128), "--frames", "2", "--format", "png", "--quiet",
                 "--out", str(tmp_path / "own")]) == 0
    assert main(["render", scene_file(tmp_path, 160, 128), "--frames", "2", "--format", "png", "--size", "320x256",
                 "--quiet", "--out", str(tmp_path / "double")]) == 0
    own = png_pixels((tmp_path / "own" / "frame_0002.png").read_bytes())
    double = png_pixels((tmp_path / "double" / "frame_0002.png").read_bytes())
    assert double.shape == (256, 320, 4)
    halved = double.reshape(128, 2, 160, 2, 4).mean(axis=(1, 3))
    assert np.abs(halved - own).mean() < 3.0
