"""The frames as an MP4 (H.264, yuv420p) or an animated GIF.

Frames are rasterised by the Cairo backend at the scene's size. MP4 goes through the
ffmpeg that the `imageio-ffmpeg` wheel carries (extra `video`); yuv420p needs even
dimensions, so an odd width or height is padded by one pixel (never resampled). GIF is
written with Pillow: each frame quantised to an adaptive 255-colour palette without
dithering (flat cartoon colours stay flat), delays in GIF's centiseconds, looping; a frame
at a time, so memory does not grow with the number of frames.
Either file is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import itertools
import os
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import InputError, MissingExtra
from ..files import atomic_path
from ..render.cairo_backend import raster

if TYPE_CHECKING:
    import PIL.Image

INSTALL_HINT = "pip install 'vecfx[video]'"


def rgb(frame) -> np.ndarray:
    """(H, W, 3) uint8 of the frame, over black where it is transparent."""
    surface = raster(frame)
    width, height, stride = surface.get_width(), surface.get_height(), surface.get_stride()
    pixels = np.frombuffer(surface.get_data(), np.uint8).reshape(height, stride)[:, :width * 4]
    # Cairo's ARGB32 is premultiplied B, G, R, A in memory: over black it is just B, G, R.
    return np.ascontiguousarray(pixels.reshape(height, width, 4)[:, :, 2::-1])


def _write_mp4(scene, frames: range, path: str, crf: int) -> None:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise MissingExtra(f"MP4 needs ffmpeg from imageio-ffmpeg: {INSTALL_HINT}") from None
    writer = imageio_ffmpeg.write_frames(
        path, (scene.width, scene.height), pix_fmt_in="rgb24", pix_fmt_out="yuv420p", fps=scene.fps,
        codec="libx264", quality=None, macro_block_size=1, ffmpeg_log_level="error",
        output_params=["-crf", str(crf), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-movflags", "+faststart",
                       "-map_metadata", "-1", "-fflags", "+bitexact", "-flags:v", "+bitexact", "-f", "mp4"])
    writer.send(None)
    try:
        for index in frames:
            writer.send(rgb(scene.frame(index)))
    finally:
        writer.close()


class _Run(NamedTuple):
    """A GIF frame: its picture, the box that changed since the frame before (None for the
    first frame) and how long it shows (ms)."""
    picture: PIL.Image.Image
    box: tuple | None
    duration: int


_GIF_OPTIONS = {"loop": 0, "optimize": False, "disposal": 1}


def _write_gif(scene, frames: range, path: str) -> None:
    """Pillow's animated GIF, the same bytes as its `save_all`, but written frame by frame
    so memory stays flat however many frames there are (`save_all` holds them all)."""
    try:
        from PIL import GifImagePlugin, Image
    except ImportError:
        raise MissingExtra(f"GIF needs Pillow: {INSTALL_HINT}") from None
    pictures = (Image.fromarray(rgb(scene.frame(index))).quantize(255, dither=Image.Dither.NONE)
                for index in frames)
    delay = 10 * max(2, round(100 / scene.fps))       # ms, a whole number of centiseconds
    runs = _runs(pictures, delay)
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


def _runs(pictures, delay: int):
    """The pictures as _Runs; a picture the same as the one before lengthens that one
    instead, as Pillow's writer does. Holds two pictures at a time."""
    from PIL import ImageChops

    pending = previous = None
    for picture in pictures:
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


def write_video(scene, path: str, frames: range | None = None, crf: int = 18) -> None:
    """Write `frames` (default all) of `scene` to `path` (.mp4 or .gif), atomically."""
    frames = range(scene.frames) if frames is None else frames
    kind = os.path.splitext(path)[1].lower()
    if kind not in (".mp4", ".gif"):
        raise InputError(f"{path}: the video must be .mp4 or .gif")
    if not frames:
        raise InputError(f"{path}: no frames to write")
    with atomic_path(path) as (temporary, _):      # the encoder writes the locked file by name
        if kind == ".mp4":
            _write_mp4(scene, frames, temporary, crf)
        else:
            _write_gif(scene, frames, temporary)
