"""The frames as a video: MP4 (H.264) or an animated GIF, and for frames with alpha a
QuickTime ProRes 4444 (.mov) or a WebM VP9 (.webm) that keeps it.

Frames are rasterised by the Cairo backend at the scene's size. MP4, MOV and WebM go
through the ffmpeg that the `imageio-ffmpeg` wheel carries (extra `video`). Their colour
is BT.709, the HD standard: RGB is converted with the BT.709 matrix into limited range and
the stream is tagged so (primaries, transfer, matrix, range), since players guess the
matrix of an untagged stream, and ffmpeg's default (BT.601) shifts every colour in a
player that assumes BT.709. The frame rate is stored as an exact rational: 23.976 and
29.97 fps (and the other NTSC rates) as 24000/1001 and 30000/1001. The 4:2:0 formats (MP4,
WebM) need even dimensions, so an odd width or height is padded by one pixel (never
resampled).

Frames are transparent when the scene's background is none or not opaque in any of them.
Only .mov and .webm keep the alpha (straight, as the PNG frames): ProRes 4444 exactly, for
compositing; VP9 lossily like its colour, for the web. MP4 and GIF refuse transparent
frames rather than flatten them over black.

GIF is written with Pillow: each frame quantised to an adaptive 255-colour palette without
dithering (flat cartoon colours stay flat), looping; a frame at a time, so memory does not
grow with the number of frames. GIF delays are whole centiseconds: each frame ends on the
centisecond nearest its time at the frame rate, so the delays vary by one and the total
keeps time (24 frames at 24 fps last exactly 1 s; one rounded delay for all would play
them at 25 fps).
Every file is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import itertools
import os
import subprocess
from collections.abc import Callable
from fractions import Fraction
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import InputError, MissingExtra
from ..files import atomic_path
from ..render.cairo_backend import raster
from ..render.png_encode import argb32_to_rgba

if TYPE_CHECKING:
    import PIL.Image

INSTALL_HINT = "pip install 'vecfx[video]'"
FORMATS = (".mp4", ".gif", ".mov", ".webm")
ALPHA_FORMATS = {".mov": "ProRes 4444", ".webm": "VP9 with alpha"}

# The NTSC rates are these times 1000/1001 (23.976 = 24000/1001); a rate given within
# this much of one is taken to be it.
_NTSC_BASES = (24, 30, 48, 60, 120)
_NTSC_TOLERANCE = 5e-3      # 23.98, as ffprobe shows 24000/1001, is NTSC too
# GIF players show delays under 2 cs as 10 cs, so no delay is shorter (above 50 fps a GIF
# plays slower than asked).
_GIF_MIN_CENTISECONDS = 2


def frame_rate(fps: float) -> Fraction:
    """`fps` as the rational a video stores: an NTSC rate exactly (29.97 -> 30000/1001),
    any other as the nearest fraction with a denominator up to 1001 (12.5 -> 25/2)."""
    for base in _NTSC_BASES:
        ntsc = Fraction(base * 1000, 1001)
        if abs(fps - ntsc) <= _NTSC_TOLERANCE:
            return ntsc
    return Fraction(fps).limit_denominator(1001)


def gif_delays(fps: float):
    """The delay (ms, whole centiseconds) of each GIF frame in turn, without end: frame k
    ends on the centisecond nearest k / fps, so the total keeps the frame rate's time."""
    rate, shown = frame_rate(fps), 0
    for count in itertools.count(1):
        end = max(shown + _GIF_MIN_CENTISECONDS, round(100 * count / rate))
        yield 10 * (end - shown)
        shown = end


def is_transparent(scene, frames: range) -> bool:
    """Whether any of `frames` lets what is behind it show: no background, or one not opaque."""
    backgrounds = (scene.background_at(index) for index in frames)
    return any(background is None or background.a < 1 for background in backgrounds)


def rgb(frame) -> np.ndarray:
    """(H, W, 3) uint8 of the frame, over black where it is transparent."""
    surface = raster(frame)
    width, height, stride = surface.get_width(), surface.get_height(), surface.get_stride()
    pixels = np.frombuffer(surface.get_data(), np.uint8).reshape(height, stride)[:, :width * 4]
    # Cairo's ARGB32 is premultiplied B, G, R, A in memory: over black it is just B, G, R.
    return np.ascontiguousarray(pixels.reshape(height, width, 4)[:, :, 2::-1])


def rgba(frame) -> np.ndarray:
    """(H, W, 4) uint8 straight RGBA of the frame: the pixels of its PNG."""
    surface = raster(frame)
    pixels = argb32_to_rgba(surface.get_data(), surface.get_width(), surface.get_height(), surface.get_stride())
    if pixels.shape[2] == 4:
        return pixels
    return np.concatenate([pixels, np.full(pixels.shape[:2] + (1,), 255, np.uint8)], axis=-1)


class _Stream(NamedTuple):
    """How ffmpeg encodes one kind of file."""
    muxer: str
    codec: str
    pixel_format: str       # the encoded Y'CbCr layout
    options: list[str]
    subsampled: bool        # 4:2:0: needs even dimensions


# ProRes 4444 codes its 10-bit alpha losslessly; "apl0" as the vendor, as Apple's encoder
# writes, which some QuickTime-based tools check.
_PRORES = ["-profile:v", "4444", "-vendor", "apl0"]
# VP9 in constant-quality mode (-b:v 0 lifts the default bitrate cap); row threads, and
# cpu-used 4: half the default's encoding time for a file about 15% larger.
_VP9 = ["-b:v", "0", "-row-mt", "1", "-deadline", "good", "-cpu-used", "4"]
_BT709 = "color_primaries=bt709:color_trc=bt709:colorspace=bt709:range=tv"


def _stream(kind: str, alpha: bool, crf: int) -> _Stream:
    if kind == ".mp4":
        return _Stream("mp4", "libx264", "yuv420p", ["-crf", str(crf), "-movflags", "+faststart"], True)
    if kind == ".mov":
        return _Stream("mov", "prores_ks", "yuva444p10le" if alpha else "yuv444p10le",
                       [*_PRORES, "-movflags", "+faststart"], False)
    return _Stream("webm", "libvpx-vp9", "yuva420p" if alpha else "yuv420p", ["-crf", str(crf), *_VP9], True)


def _filters(stream: _Stream) -> str:
    """ffmpeg's filter chain: pad to even (with transparent pixels), convert with the
    BT.709 matrix and tag the frames so; the encoder takes its tags from the frames."""
    chain = ["pad=ceil(iw/2)*2:ceil(ih/2)*2:color=black@0"] if stream.subsampled else []
    chain += ["scale=out_color_matrix=bt709:out_range=tv:flags=accurate_rnd+full_chroma_int",
              f"format={stream.pixel_format}", f"setparams={_BT709}"]
    return ",".join(chain)


def _ffmpeg():
    try:
        import imageio_ffmpeg
    except ImportError:
        raise MissingExtra(f"video needs ffmpeg from imageio-ffmpeg: {INSTALL_HINT}") from None
    return imageio_ffmpeg


def has_encoder(codec: str) -> bool:
    """Whether imageio-ffmpeg's ffmpeg can encode `codec` (a build may leave one out)."""
    listing = subprocess.run([_ffmpeg().get_ffmpeg_exe(), "-hide_banner", "-encoders"], capture_output=True,
                             text=True, check=False).stdout
    return any(line.split()[1:2] == [codec] for line in listing.splitlines())


def _write_ffmpeg(scene, frames: range, path: str, kind: str, alpha: bool, crf: int, on_frame) -> None:
    imageio_ffmpeg = _ffmpeg()
    stream = _stream(kind, alpha, crf)
    if not has_encoder(stream.codec):
        raise MissingExtra(f"{kind} needs ffmpeg's {stream.codec} encoder, which {imageio_ffmpeg.get_ffmpeg_exe()} "
                           "lacks (the ffmpeg in the imageio-ffmpeg wheel has it; IMAGEIO_FFMPEG_EXE may name "
                           "another)")
    writer = imageio_ffmpeg.write_frames(
        path, scene.output_size, pix_fmt_in="rgba" if alpha else "rgb24",
        pix_fmt_out=stream.pixel_format, fps=frame_rate(scene.fps), codec=stream.codec, quality=None,
        macro_block_size=1, ffmpeg_log_level="error",
        output_params=["-vf", _filters(stream), *stream.options, "-map_metadata", "-1", "-fflags", "+bitexact",
                       "-flags:v", "+bitexact", "-f", stream.muxer])
    pixels = rgba if alpha else rgb
    writer.send(None)
    try:
        for index in frames:
            writer.send(pixels(scene.frame(index)))
            on_frame()
    finally:
        writer.close()


class _Run(NamedTuple):
    """A GIF frame: its picture, the box that changed since the frame before (None for the
    first frame) and how long it shows (ms)."""
    picture: PIL.Image.Image
    box: tuple | None
    duration: int


_GIF_OPTIONS = {"loop": 0, "optimize": False, "disposal": 1}


def _write_gif(scene, frames: range, path: str, on_frame) -> None:
    """Pillow's animated GIF, the same bytes as its `save_all`, but written frame by frame
    so memory stays flat however many frames there are (`save_all` holds them all)."""
    try:
        from PIL import GifImagePlugin, Image
    except ImportError:
        raise MissingExtra(f"GIF needs Pillow: {INSTALL_HINT}") from None

    def pictures():
        for index in frames:
            yield Image.fromarray(rgb(scene.frame(index))).quantize(255, dither=Image.Dither.NONE)
            on_frame()

    runs = _runs(pictures(), gif_delays(scene.fps))
    first, second = next(runs), next(runs, None)
    with open(path, "wb") as gif:
        if second is None:                    # one distinct picture: Pillow's single-frame file
            first.picture.save(gif, format="GIF", duration=first.duration, **_GIF_OPTIONS)
            return
        header, _ = GifImagePlugin.getheader(first.picture, info={**_GIF_OPTIONS, "duration": first.duration})
        gif.writelines(header)
        for run in itertools.chain([first, second], runs):
            gif.writelines(_gif_frame(run))
        gif.write(b";")                           # trailer


def _gif_frame(run: _Run) -> list[bytes]:
    """The first frame whole, under the global palette; each later one only the box that
    changed, under its own palette."""
    from PIL import GifImagePlugin

    disposal = _GIF_OPTIONS["disposal"]
    if run.box is None:
        return GifImagePlugin.getdata(run.picture, (0, 0), duration=run.duration, disposal=disposal)
    whole = run.box == (0, 0, *run.picture.size)
    part = run.picture if whole else run.picture.crop(run.box)
    return GifImagePlugin.getdata(part, run.box[:2], duration=run.duration, disposal=disposal,
                                  include_color_table=True)


def _runs(pictures, delays):
    """The pictures, each shown for its delay, as _Runs; a picture the same as the one
    before lengthens that one instead, as Pillow's writer does. Holds two pictures at a time."""
    from PIL import ImageChops

    pending = previous = None
    for picture, delay in zip(pictures, delays):
        if previous is None or pending is None:     # the first picture (they are set together)
            pending = _Run(picture, None, delay)
        else:
            before, after = previous, picture
            if before.getpalette() != after.getpalette():   # the same index, another colour
                before, after = before.convert("RGBA"), after.convert("RGBA")
            box = ImageChops.subtract_modulo(after, before).getbbox(alpha_only=False)
            if box is None:
                pending = pending._replace(duration=pending.duration + delay)
                continue
            yield pending
            pending = _Run(picture, box, delay)
        previous = picture
    if pending is not None:
        yield pending


def check_video(scene, path: str, frames: range) -> None:
    """InputError unless `frames` of `scene` can be written to `path`: a known kind of
    file, some frames, and alpha only where the format keeps it."""
    kind = os.path.splitext(path)[1].lower()
    if kind not in FORMATS:
        raise InputError(f"{path}: the video must be {', '.join(FORMATS[:-1])} or {FORMATS[-1]}")
    if not frames:
        raise InputError(f"{path}: no frames to write")
    if kind not in ALPHA_FORMATS and is_transparent(scene, frames):
        formats = " or ".join(f"{suffix} ({codec})" for suffix, codec in ALPHA_FORMATS.items())
        raise InputError(f"{path}: the frames are transparent (scene.background is none or not opaque) and "
                         f"{kind[1:].upper()} has no alpha; write {formats}, or drop --transparent / give "
                         f"scene.background an opaque colour")


def write_video(scene, path: str, frames: range | None = None, crf: int = 18,
                on_frame: Callable[[], object] = lambda: None) -> None:
    """Write `frames` (default all) of `scene` to `path` (.mp4, .gif, .mov or .webm),
    atomically; `on_frame()` is called after each frame is encoded. `crf` is the quality
    of .mp4 and .webm (lower is better)."""
    frames = range(scene.frames) if frames is None else frames
    check_video(scene, path, frames)
    kind = os.path.splitext(path)[1].lower()
    with atomic_path(path) as (temporary, _):      # the encoder writes the locked file by name
        if kind == ".gif":
            _write_gif(scene, frames, temporary, on_frame)
        else:
            _write_ffmpeg(scene, frames, temporary, kind, is_transparent(scene, frames), crf, on_frame)
