"""`vecfx video`: the frames as an MP4 (H.264, yuv420p) or an animated GIF.

Frames are rasterised by the Cairo backend at the scene's size. MP4 goes through the
ffmpeg that the `imageio-ffmpeg` wheel carries (extra `video`); yuv420p needs even
dimensions, so an odd width or height is padded by one pixel (never resampled). GIF is
written with Pillow: each frame quantised to an adaptive 255-colour palette without
dithering (flat cartoon colours stay flat), delays in GIF's centiseconds, looping.
Either file is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import os

import numpy as np

from ..render.cairo_backend import raster
from ._command import add_scene_arguments, check_out, scene_and_frames
from ..files import atomic_path
from .frames import MissingExtra

COMMAND = "video"
HELP = "the frames as an MP4 (H.264) or an animated GIF"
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


def _write_gif(scene, frames: range, path: str) -> None:
    try:
        from PIL import Image
    except ImportError:
        raise MissingExtra(f"GIF needs Pillow: {INSTALL_HINT}") from None
    images = [Image.fromarray(rgb(scene.frame(index))).quantize(255, dither=Image.Dither.NONE)
              for index in frames]
    delay = 10 * max(2, round(100 / scene.fps))       # ms, a whole number of centiseconds
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:], duration=delay, loop=0,
                   optimize=False, disposal=1)


def write_video(scene, path: str, frames: range | None = None, crf: int = 18) -> None:
    """Write `frames` (default all) of `scene` to `path` (.mp4 or .gif), atomically."""
    frames = range(scene.frames) if frames is None else frames
    kind = os.path.splitext(path)[1].lower()
    if kind not in (".mp4", ".gif"):
        raise ValueError(f"{path}: the video must be .mp4 or .gif")
    with atomic_path(path) as (temporary, _):      # the encoder writes the locked file by name
        if kind == ".mp4":
            _write_mp4(scene, frames, temporary, crf)
        else:
            _write_gif(scene, frames, temporary)


def add_arguments(parser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("--out", required=True, help="FILE.mp4 or FILE.gif")
    parser.add_argument("--crf", type=int, default=18, help="MP4 quality, 0 (lossless) to 51 (default 18)")
    parser.add_argument("--quiet", action="store_true")


def run(args) -> int:
    from ..cli import UsageError

    check_out(args.out, (".mp4", ".gif"))
    if not 0 <= args.crf <= 51:
        raise UsageError(f"--crf must lie in [0, 51], got {args.crf}")
    scene, frames = scene_and_frames(args)
    try:
        write_video(scene, args.out, frames, args.crf)
    except MissingExtra as error:           # as `render --scheduler` without Dask: exit 2
        raise UsageError(str(error)) from None
    if not args.quiet:
        print(f"wrote {len(frames)} frames to {args.out}")
    return 0
