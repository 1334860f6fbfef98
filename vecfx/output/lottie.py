"""`vecfx lottie`: a scene's frames baked into a Lottie animation (vecfx.render.lottie),
streamed to the file a frame at a time."""

from __future__ import annotations

import os

from ..files import atomic_path
from ..render.lottie import document_chunks
from ._command import add_scene_arguments, check_out, scene_and_frames

COMMAND = "lottie"
HELP = "bake the frames into a Lottie animation (JSON)"


def write_lottie(scene, path: str, frames: range | None = None) -> int:
    """Write the Lottie animation of `frames` of `scene` (default all) to `path`
    atomically; the number of bytes written."""
    frames = range(scene.frames) if frames is None else frames
    written = 0
    with atomic_path(path) as (_, stream):
        for chunk in document_chunks(lambda position: scene.frame(frames[position]), len(frames), scene.fps,
                                     scene.name):
            written += stream.write(chunk)
    return written


def add_arguments(parser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("--out", required=True, help="the Lottie JSON file to write")
    parser.add_argument("--quiet", action="store_true")


def run(args) -> int:
    check_out(args.out, (".json",))
    scene, frames = scene_and_frames(args)
    written = write_lottie(scene, args.out, frames)
    if not args.quiet:
        print(f"wrote {len(frames)} frames ({written / 1e6:.1f} MB) to {os.path.abspath(args.out)}")
    return 0
