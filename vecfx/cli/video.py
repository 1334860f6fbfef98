"""`vecfx video`: the frames as an MP4, an animated GIF, or with alpha as a ProRes 4444 .mov
or a VP9 .webm (vecfx.output.video), with a progress bar."""

from __future__ import annotations

from ..output.video import FORMATS, check_video, write_video
from .common import EXIT_OK, UsageError, add_scene_source, check_out, progress_bar, scene_and_frames

COMMAND = "video"
HELP = "the frames as an MP4 (H.264), an animated GIF, or with alpha a ProRes 4444 .mov or a VP9 .webm"

# Lossless H.264 (crf 0) is encoded in the High 4:4:4 Predictive profile, which browsers,
# QuickTime and hardware decoders do not play: refused rather than quietly made lossy.
_LOSSLESS_MP4 = ("--crf 0 makes lossless H.264 (High 4:4:4 Predictive profile), which browsers, QuickTime and "
                 "most players cannot decode; use --crf 1-51 (the default 18 looks lossless), .mov for a ProRes "
                 "4444 master, or `vecfx render --format png` for lossless frames")


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", required=True,
                        help="FILE.mp4 or FILE.gif; FILE.mov (ProRes 4444) or FILE.webm (VP9) keep alpha")
    parser.add_argument("--crf", type=int, default=18,
                        help="MP4 and WebM quality, 1 (best) to 51 (default 18; WebM also takes 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def check_crf(crf: int, out: str) -> None:
    if not 0 <= crf <= 51:
        raise UsageError(f"--crf must lie in [0, 51], got {crf}")
    if crf == 0 and out.lower().endswith(".mp4"):
        raise UsageError(_LOSSLESS_MP4)


def run(args) -> int:
    check_out(args.out, FORMATS)
    check_crf(args.crf, args.out)
    scene, frames = scene_and_frames(args)
    check_video(scene, args.out, frames)        # a refusal prints only its error, no bar
    with progress_bar(len(frames), args.quiet) as progress:
        write_video(scene, args.out, frames, args.crf, on_frame=progress.update)
    if not args.quiet:
        print(f"wrote {len(frames)} frames to {args.out}")
    return EXIT_OK
