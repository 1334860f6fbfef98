"""Video: MP4 (H.264, yuv420p, BT.709), ProRes 4444 .mov and VP9 .webm with alpha through
imageio-ffmpeg, and GIF through Pillow. Files are checked by what the bundled ffmpeg reads
back from them: its stream description (tags), its packet timing (frame rate) and its
decoded pixels."""

import io
import os
import re
import subprocess
import sys
import types
from fractions import Fraction

import numpy as np
import pytest

import vecfx
from vecfx.cli import main
from vecfx.output.video import frame_rate, gif_delays, has_encoder, rgb, rgba, write_video

SMALL = ["--effect", "river", "--frames", "0:12", "--quiet"]


def ffmpeg() -> str:
    return pytest.importorskip("imageio_ffmpeg", reason="extra vecfx[video] not installed").get_ffmpeg_exe()


def video_stream(path) -> str:
    """ffmpeg's one-line description of the file's video stream (codec, pixels, tags, rate)."""
    listing = subprocess.run([ffmpeg(), "-hide_banner", "-i", str(path)], capture_output=True, text=True).stderr
    return next(line for line in listing.splitlines() if "Video:" in line)


def stored_frame_rate(path) -> Fraction:
    """Frames per second as the file's timestamps give it: one over the packets' duration."""
    packets = subprocess.run([ffmpeg(), "-v", "error", "-i", str(path), "-c", "copy", "-f", "framecrc", "-"],
                             capture_output=True, text=True, check=True).stdout
    numerator, denominator = re.search(r"#tb 0: (\d+)/(\d+)", packets).groups()
    durations = {int(line.split(",")[3]) for line in packets.splitlines() if line and not line.startswith("#")}
    assert len(durations) == 1, durations
    return 1 / (durations.pop() * Fraction(int(numerator), int(denominator)))


def decoded(path, width, height, pixel_format="rgb24", decoder=(), matrix=None) -> np.ndarray:
    """(frames, height, width, channels) uint8 decoded by the bundled ffmpeg; `matrix`
    converts Y'CbCr to RGB with that matrix (limited range) whatever the file's tags say."""
    convert = ["-vf", f"scale=in_color_matrix={matrix}:in_range=tv:flags=accurate_rnd+full_chroma_int"] \
        if matrix else []
    raw = subprocess.run([ffmpeg(), "-v", "error", *decoder, "-i", str(path), *convert, "-f", "rawvideo",
                          "-pix_fmt", pixel_format, "-"], capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(-1, height, width, 4 if pixel_format == "rgba" else 3)


def river_scene(width=160, height=128, background="#6f9a48", fps=24):
    scene = vecfx.Scene(width=width, height=height, frames=48, fps=fps, background=background, name="river")
    scene.add("river")
    return scene


def need_encoder(codec: str) -> None:
    ffmpeg()
    if not has_encoder(codec):
        pytest.skip(f"this ffmpeg has no {codec} encoder")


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
    delays = [delay for delay, _ in zip(gif_delays(scene.fps), frames)]
    pictures[0].save(out, format="GIF", save_all=True, append_images=pictures[1:], loop=0, optimize=False,
                     disposal=1, duration=delays if len(delays) > 1 else delays[0])
    return out.getvalue()


@pytest.mark.parametrize("shot", ["moving", "held", "still", "one frame"])
def test_gif_is_written_frame_by_frame_with_pillows_bytes(shot, tmp_path):
    river = vecfx.Scene(width=96, height=72, frames=48, fps=12.5, background="#6f9a48", name="river")
    river.add("river")
    frames = range(3, 4) if shot == "one frame" else range(10)
    # Held frames lengthen the frame before; a still is one frame shown for the whole time.
    pick = {"held": lambda index: index // 3, "still": lambda index: 0}.get(shot, lambda index: index)
    scene = types.SimpleNamespace(fps=river.fps, frames=river.frames, frame=lambda index: river.frame(pick(index)),
                                  background_at=river.background_at)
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


def test_out_must_be_a_video_format(tmp_path, capsys):
    assert main(["video", *SMALL, "--out", str(tmp_path / "river.avi")]) == 2
    err = capsys.readouterr().err
    assert all(suffix in err for suffix in (".mp4", ".gif", ".mov", ".webm")), err


# --- colour --------------------------------------------------------------------------

@pytest.mark.slow
def test_mp4_is_bt709_tagged_and_decodes_to_the_png_colours(tmp_path):
    out = tmp_path / "river.mp4"
    assert main(["video", *SMALL, "--size", "320x240", "--out", str(out)]) == 0
    # One name for all three when primaries, transfer and matrix agree; "tv" is the range.
    assert "yuv420p(tv, bt709, progressive)" in video_stream(out)
    scene = river_scene(320, 240)
    expected = np.array([rgb(scene.frame(index)) for index in range(12)], dtype=float)

    def error(matrix):
        return np.abs(decoded(out, 320, 240, matrix=matrix) - expected).mean()

    # The BT.709 matrix gives the frame back (what is left is 4:2:0 chroma and x264's loss);
    # a player's BT.601 guess, which the file would get untagged, is far off.
    assert error("bt709") < 2.0 < 4.0 < error("bt601"), (error("bt709"), error("bt601"))


# --- frame rate ----------------------------------------------------------------------

@pytest.mark.parametrize(("fps", "rational"), [
    (23.976, Fraction(24000, 1001)), (24000 / 1001, Fraction(24000, 1001)), (23.9765, Fraction(24000, 1001)),
    (29.97, Fraction(30000, 1001)), (59.94, Fraction(60000, 1001)), (24, Fraction(24)), (25, Fraction(25)),
    (12.5, Fraction(25, 2)), (23.97, Fraction(2397, 100)), (1, Fraction(1)), (1 / 3, Fraction(1, 3))])
def test_frame_rates_are_stored_as_exact_rationals(fps, rational):
    assert frame_rate(fps) == rational


@pytest.mark.slow
@pytest.mark.parametrize(("fps", "rational"), [("23.976", Fraction(24000, 1001)), ("29.97", Fraction(30000, 1001)),
                                               ("12.5", Fraction(25, 2))])
def test_mp4_keeps_the_exact_frame_rate(fps, rational, tmp_path):
    out = tmp_path / "river.mp4"
    assert main(["video", *SMALL, "--size", "96x72", "--fps", fps, "--out", str(out)]) == 0
    assert stored_frame_rate(out) == rational


def gif_durations(path) -> list[int]:
    from PIL import Image, ImageSequence

    with Image.open(path) as image:
        return [frame.info["duration"] for frame in ImageSequence.Iterator(image)]


@pytest.mark.parametrize(("fps", "frames", "total_ms"), [("24", 24, 1000), ("30", 30, 1000), ("23.976", 48, 2000),
                                                         ("12", 36, 3000), ("29.97", 60, 2000)])
def test_gif_delays_add_up_to_the_shot_length(fps, frames, total_ms, tmp_path):
    out = tmp_path / "river.gif"
    assert main(["video", "--effect", "river", "--size", "96x72", "--fps", fps, "--frames", f"0:{frames}",
                 "--quiet", "--out", str(out)]) == 0
    durations = gif_durations(out)
    assert len(durations) == frames and sum(durations) == total_ms
    # Each delay is one of the two whole centiseconds around the frame's length.
    length = 1000 / float(fps)
    assert all(10 * (length // 10) <= duration <= 10 * (length // 10 + 1) for duration in durations), durations


def test_gif_delays_never_go_under_two_centiseconds():
    delays = [delay for delay, _ in zip(gif_delays(60), range(60))]
    assert min(delays) == 20 and sum(delays) == 1200      # plays at 50 fps, as fast as GIF players go


# --- crf ----------------------------------------------------------------------------

def test_lossless_mp4_is_refused_with_a_hint(tmp_path, capsys):
    assert main(["video", *SMALL, "--crf", "0", "--out", str(tmp_path / "river.mp4")]) == 2
    err = capsys.readouterr().err
    assert "--crf 0" in err and "1-51" in err and ".mov" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == []


# --- alpha --------------------------------------------------------------------------

# suffix, encoder, the codec ffmpeg names when reading, the decoder that keeps the alpha
ALPHA_FILES = [(".mov", "prores_ks", "prores (4444)", ()), (".webm", "libvpx-vp9", "vp9", ("-c:v", "libvpx-vp9"))]


@pytest.mark.slow
@pytest.mark.parametrize(("suffix", "encoder", "codec", "decoder"), ALPHA_FILES)
def test_transparent_frames_keep_their_alpha(suffix, encoder, codec, decoder, tmp_path):
    need_encoder(encoder)
    out = tmp_path / f"river{suffix}"
    # Odd sizes: ProRes keeps them, VP9's 4:2:0 is padded with transparent pixels.
    assert main(["video", *SMALL, "--size", "161x121", "--set", "scene.background=\"transparent\"",
                 "--out", str(out)]) == 0
    stream = video_stream(out)
    assert f"Video: {codec}" in stream and "(tv, bt709, progressive)" in stream
    width = 161 if suffix == ".mov" else 162
    pictures = decoded(out, width, 122 if suffix == ".webm" else 121, "rgba", decoder)[:, :121, :161]
    scene = river_scene(161, 121, "transparent")
    for index in (0, 7):
        expected = rgba(scene.frame(index))
        alpha, empty = pictures[index][..., 3], expected[..., 3] == 0
        assert 0.2 < empty.mean() < 0.9                      # the shot has both
        if suffix == ".mov":           # lossless 10-bit alpha: within the rounding of 8 bits to 10
            assert np.abs(alpha.astype(int) - expected[..., 3]).max() <= 1 and alpha[empty].max() == 0
        else:                          # VP9 codes alpha lossily, like colour: noise near edges
            assert (alpha[empty] == 0).mean() > 0.95 and alpha[empty].mean() < 0.2 and alpha[empty].max() < 32
        opaque = expected[..., 3] == 255
        assert alpha[opaque].min() > 224
        assert np.abs(pictures[index][..., :3][opaque].astype(float) - expected[..., :3][opaque]).mean() < 6


def test_an_ffmpeg_without_the_encoder_is_named(tmp_path, capsys, monkeypatch):
    ffmpeg()
    monkeypatch.setattr("vecfx.output.video.has_encoder", lambda codec: codec != "prores_ks")
    assert main(["video", *SMALL, "--out", str(tmp_path / "river.mov")]) == 2
    err = capsys.readouterr().err
    assert "prores_ks encoder" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
@pytest.mark.parametrize(("suffix", "codec"), [(".mov", "prores_ks"), (".webm", "libvpx-vp9")])
def test_opaque_frames_in_an_alpha_format_carry_no_alpha(suffix, codec, tmp_path):
    need_encoder(codec)
    out = tmp_path / f"river{suffix}"
    assert main(["video", *SMALL, "--size", "96x72", "--out", str(out)]) == 0
    stream = video_stream(out)
    assert "yuva" not in stream and "(tv, bt709, progressive)" in stream


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
@pytest.mark.parametrize("background", ["transparent", "#6f9a4880"])
def test_transparent_frames_are_refused_where_alpha_would_be_lost(suffix, background, tmp_path, capsys):
    out = tmp_path / f"river{suffix}"
    assert main(["video", "--effect", "river", "--frames", "0:2", "--set", f"scene.background=\"{background}\"",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1                         # the error alone, before any progress
    assert "scene.background" in err and ".mov (ProRes 4444)" in err and ".webm (VP9 with alpha)" in err
    assert "Traceback" not in err and os.listdir(tmp_path) == []


def test_frames_without_a_background_are_transparent(tmp_path):
    scene = river_scene(96, 72)
    scene.background = None                     # no background at all, what "none" gives
    with pytest.raises(ValueError, match="transparent"):
        write_video(scene, str(tmp_path / "river.gif"), range(2))
    assert os.listdir(tmp_path) == []


def test_a_background_fading_out_makes_only_the_later_frames_transparent(tmp_path):
    fading = {"keys": [[0, "#6f9a48"], [10, "#6f9a48"], [20, "#6f9a4800"]]}
    scene = river_scene(96, 72, fading)
    write_video(scene, str(tmp_path / "opaque.gif"), range(0, 4))
    with pytest.raises(ValueError, match="transparent"):
        write_video(scene, str(tmp_path / "fading.gif"), range(8, 12))
    assert os.listdir(tmp_path) == ["opaque.gif"]


# --- progress -----------------------------------------------------------------------

PROGRESS_COMMANDS = [["video", "--out", "{tmp}/river.gif"], ["flipbook", "--out", "{tmp}/book"]]


@pytest.mark.parametrize("command", PROGRESS_COMMANDS, ids=lambda command: command[0])
def test_quiet_prints_nothing(command, tmp_path, capsys):
    arguments = [part.format(tmp=tmp_path) for part in command]
    assert main([*arguments, "--effect", "river", "--size", "96x72", "--frames", "0:4", "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


@pytest.mark.parametrize("command", PROGRESS_COMMANDS, ids=lambda command: command[0])
def test_progress_off_a_terminal_is_plain_lines(command, tmp_path, capsys):
    arguments = [part.format(tmp=tmp_path) for part in command]
    assert main([*arguments, "--effect", "river", "--size", "96x72", "--frames", "0:4"]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err and "\x1b" not in err
    lines = err.splitlines()
    assert lines[0].startswith("  0%") and lines[-1].startswith("100%") and "4/4" in lines[-1], err


@pytest.mark.parametrize("command", PROGRESS_COMMANDS, ids=lambda command: command[0])
def test_progress_on_a_terminal_is_one_redrawn_bar(command, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    arguments = [part.format(tmp=tmp_path) for part in command]
    assert main([*arguments, "--effect", "river", "--size", "96x72", "--frames", "0:4"]) == 0
    err = capsys.readouterr().err
    assert "\r" in err and "4/4" in err.split("\r")[-1]
