"""Video: MP4 (H.264, yuv420p) through imageio-ffmpeg and GIF through Pillow."""

import os
import sys

import numpy as np
import pytest

import vecfx
from vecfx.cli import main
from vecfx.output.video import rgb

SMALL = ["--effect", "river", "--frames", "0:12", "--quiet"]


@pytest.mark.slow
def test_mp4_is_h264_yuv420p_with_the_scene_size_fps_and_frames(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="extra vecfx[video] not installed")
    out = tmp_path / "river.mp4"
    assert main(["video", *SMALL, "--size", "160x128", "--out", str(out)]) == 0
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    decoded = [np.frombuffer(data, np.uint8).reshape(128, 160, 3) for data in reader]
    assert meta["codec"].startswith("h264") and meta["pix_fmt"].startswith("yuv420p")
    assert meta["size"] == (160, 128) and meta["fps"] == 24
    assert len(decoded) == 12
    scene = vecfx.Scene(width=160, height=128, frames=48, background="#6f9a48", name="river")
    scene.add("river")
    expected = rgb(scene.frame(5)).astype(float)
    assert np.abs(decoded[5] - expected).mean() < 8        # lossy, but the same picture
    assert not [name for name in os.listdir(tmp_path) if name.endswith(".part")]


@pytest.mark.slow
def test_odd_sizes_are_padded_to_even(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="extra vecfx[video] not installed")
    out = tmp_path / "odd.mp4"
    assert main(["video", "--effect", "river", "--frames", "0:2", "--size", "161x121", "--quiet",
                 "--out", str(out)]) == 0
    assert next(imageio_ffmpeg.read_frames(str(out)))["size"] == (162, 122)


def test_gif_frames_delay_and_loop(tmp_path):
    from PIL import Image

    out = tmp_path / "river.gif"
    assert main(["video", *SMALL, "--size", "160x128", "--fps", "12.5", "--out", str(out)]) == 0
    with Image.open(out) as image:
        assert image.size == (160, 128) and image.n_frames == 12
        assert image.info["duration"] == 80 and image.info["loop"] == 0


def test_missing_extra_gives_an_install_hint(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    out = tmp_path / "river.mp4"
    assert main(["video", *SMALL, "--size", "160x128", "--out", str(out)]) == 2   # as render without Dask
    err = capsys.readouterr().err
    assert "pip install 'vecfx[video]'" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == []


def test_out_must_be_mp4_or_gif(tmp_path, capsys):
    assert main(["video", *SMALL, "--out", str(tmp_path / "river.avi")]) == 2
    assert ".mp4 or .gif" in capsys.readouterr().err
