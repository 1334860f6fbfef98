"""Video: MP4 (H.264, yuv420p) through imageio-ffmpeg and GIF through Pillow."""

import io
import os
import subprocess
import sys
import types

import numpy as np
import pytest

import vecfx
from vecfx.cli import main
from vecfx.output.video import rgb, write_video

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


def pillow_save_all_gif(scene, frames) -> bytes:
    """The GIF as Pillow's `save_all` writes it, every frame in memory: the reference."""
    from PIL import Image

    pictures = [Image.fromarray(rgb(scene.frame(index))).quantize(255, dither=Image.Dither.NONE) for index in frames]
    out = io.BytesIO()
    pictures[0].save(out, format="GIF", save_all=True, append_images=pictures[1:], loop=0, optimize=False,
                     disposal=1, duration=10 * max(2, round(100 / scene.fps)))
    return out.getvalue()


@pytest.mark.parametrize("shot", ["moving", "held", "still", "one frame"])
def test_gif_is_written_frame_by_frame_with_pillows_bytes(shot, tmp_path):
    river = vecfx.Scene(width=96, height=72, frames=48, fps=12.5, background="#6f9a48", name="river")
    river.add("river")
    frames = range(3, 4) if shot == "one frame" else range(10)
    # Held frames lengthen the frame before; a still is one frame shown for the whole time.
    pick = {"held": lambda index: index // 3, "still": lambda index: 0}.get(shot, lambda index: index)
    scene = types.SimpleNamespace(fps=river.fps, frames=river.frames, frame=lambda index: river.frame(pick(index)))
    write_video(scene, str(tmp_path / "shot.gif"), frames)
    assert (tmp_path / "shot.gif").read_bytes() == pillow_save_all_gif(scene, frames)


def test_a_video_needs_frames(tmp_path):
    with pytest.raises(ValueError, match="no frames"):
        write_video(vecfx.Scene(width=96, height=72, name="empty"), str(tmp_path / "none.gif"), range(0))
    assert os.listdir(tmp_path) == []


_GIF_PEAK = """
import sys
import vecfx
from vecfx.bench import peak_rss_mb
from vecfx.output.video import write_video

scene = vecfx.Scene(width=320, height=240, frames=int(sys.argv[1]), background="#202020", name="candle")
scene.add("candle")
write_video(scene, sys.argv[2])
print(peak_rss_mb())
"""


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads the peak memory from /proc")
def test_gif_memory_does_not_grow_with_the_frame_count(tmp_path):
    def peak(frames):
        return float(subprocess.run([sys.executable, "-c", _GIF_PEAK, str(frames), str(tmp_path / "a.gif")],
                                    check=True, capture_output=True, text=True).stdout)

    short, long = peak(20), peak(80)
    # Holding every frame costs about 150 kB a frame at 320x240: 60 more frames, 9 MB.
    assert long - short < 4, (short, long)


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
