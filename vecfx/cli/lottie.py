"""`vecfx lottie`: the frames baked into a Lottie animation (vecfx.output.lottie)."""

from __future__ import annotations

import os

from ..output.lottie import write_lottie
from .common import EXIT_OK, add_scene_source, check_out, progress_bar, scene_and_frames

COMMAND = "lottie"
HELP = "bake the frames into a Lottie animation (JSON)"


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", required=True, help="the Lottie JSON file to write")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def run(args) -> int:
    check_out(args.out, (".json",))
    scene, frames = scene_and_frames(args)
    with progress_bar(len(frames), args.quiet) as progress:
        written = write_lottie(scene, args.out, frames, lambda _: progress.update())
    if not args.quiet:
        print(f"wrote {len(frames)} frames ({written / 1e6:.1f} MB) to {os.path.abspath(args.out)}")
    return EXIT_OK
