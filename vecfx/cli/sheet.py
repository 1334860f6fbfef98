"""`vecfx sheet`: storyboard sheets (vecfx.output.sheet) written to a PDF."""

from __future__ import annotations

import math

from ..files import write_file
from ..output.sheet import PAPER_PT, sheet_bytes
from .common import EXIT_OK, UsageError, add_scene_source, check_out, progress_bar, scene_and_frames

COMMAND = "sheet"
HELP = "storyboard sheets: frames in a grid on PDF pages"


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", required=True, help="the PDF to write")
    parser.add_argument("--cols", type=int, help="panels across (default 3, landscape 4)")
    parser.add_argument("--rows", type=int, help="panels down (default 4, landscape 3)")
    parser.add_argument("--paper", default="a4", choices=sorted(PAPER_PT), help="paper size (default a4)")
    parser.add_argument("--landscape", action="store_true", help="turn the paper sideways")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def run(args) -> int:
    check_out(args.out, (".pdf",))
    cols = (4 if args.landscape else 3) if args.cols is None else args.cols
    rows = (3 if args.landscape else 4) if args.rows is None else args.rows
    for flag, value in (("--cols", cols), ("--rows", rows)):
        if not 1 <= value <= 12:
            raise UsageError(f"{flag} must lie in [1, 12], got {value}")
    scene, frames = scene_and_frames(args)
    with progress_bar(len(frames), args.quiet) as progress:
        data = sheet_bytes(scene, frames, cols, rows, args.paper, args.landscape, lambda _: progress.update())
    write_file(args.out, data)
    if not args.quiet:
        pages = math.ceil(len(frames) / (cols * rows))
        print(f"wrote {len(frames)} frames on {pages} page{'s' * (pages != 1)} to {args.out}")
    return EXIT_OK
