"""`vecfx flipbook`: SVG frames and the index.html that plays them (vecfx.output.flipbook),
with a progress bar."""

from __future__ import annotations

import os

from ..output.flipbook import write_flipbook
from .common import (
    EXIT_OK,
    add_precision,
    add_scene_source,
    check_precision,
    check_workers,
    progress_bar,
    scene_and_frames,
)

COMMAND = "flipbook"
HELP = "SVG frames and an index.html that plays them"


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", required=True, help="folder for the SVG frames and index.html")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--resume", action="store_true", help="keep frames already complete")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    add_precision(parser)


def run(args) -> int:
    check_workers(args.workers)
    check_precision(args.precision)
    scene, frames = scene_and_frames(args)
    with progress_bar(len(frames), args.quiet) as progress:
        for _ in write_flipbook(scene, args.out, frames, args.workers, args.resume, args.precision):
            progress.update()
    if not args.quiet:
        print(f"wrote {len(frames)} frames and {os.path.join(os.path.abspath(args.out), 'index.html')}")
    return EXIT_OK
