"""`vecfx video`: the frames as an MP4 or an animated GIF (vecfx.output.video)."""

from __future__ import annotations

from ..output.video import write_video
from .common import EXIT_OK, UsageError, add_scene_source, check_out, scene_and_frames

COMMAND = "video"
HELP = "the frames as an MP4 (H.264) or an animated GIF"


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", required=True, help="FILE.mp4 or FILE.gif")
    parser.add_argument("--crf", type=int, default=18, help="MP4 quality, 0 (lossless) to 51 (default 18)")
    parser.add_argument("--quiet", action="store_true")


def run(args) -> int:
    check_out(args.out, (".mp4", ".gif"))
    if not 0 <= args.crf <= 51:
        raise UsageError(f"--crf must lie in [0, 51], got {args.crf}")
    scene, frames = scene_and_frames(args)
    write_video(scene, args.out, frames, args.crf)
    if not args.quiet:
        print(f"wrote {len(frames)} frames to {args.out}")
    return EXIT_OK
