"""`vecfx render`: a scene file or one effect as frame files, with a progress bar."""

from __future__ import annotations

import os

from ..output.frames import plan_frames, write_frames
from ..render import FORMATS, PRECISION
from ..render.cairo_backend import DPI_RANGE
from ..scene import Scene
from .common import (
    EXIT_OK,
    UsageError,
    add_precision,
    add_scene_source,
    check_precision,
    check_workers,
    parse_formats,
    parse_frames,
    parse_shard,
    progress_bar,
    scene_from_args,
)

COMMAND = "render"
HELP = "render a scene file or one effect"


def add_arguments(parser) -> None:
    add_scene_source(parser)
    parser.add_argument("--out", default="vecfx-out", help="output folder (default ./vecfx-out)")
    parser.add_argument("--format", default="png,svg", help=f"comma list of {', '.join(FORMATS)}")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--scheduler", help="Dask distributed scheduler address (extra: vecfx[dask])")
    parser.add_argument("--shard", metavar="I/N", help="render only shard I of N (1-based; every N-th frame)")
    parser.add_argument("--resume", action="store_true", help="skip frames already complete")
    parser.add_argument("--name", default="frame_{frame:04d}", help="file name pattern: the number as {frame:04d}, "
                        "%%04d or #### (as wide as the hashes), e.g. shot010_####")
    parser.add_argument("--start-number", type=int, default=0, metavar="N",
                        help="number in the file names of frame 0 (e.g. 1001): files are numbered frame + N; "
                        "--frames still counts from 0")
    parser.add_argument("--passes", action="store_true",
                        help="also write each layer as its own transparent sequence OUT/<layer-id>/NAME.FORMAT "
                        "(what nearer layers hide cut out); the composite is written to OUT as usual, for reference. "
                        "Lay the passes over the background in the order manifest.json lists them ('passes'), "
                        "alpha over (straight alpha in PNG), and they give the composite")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    parser.add_argument("--png-compression", type=int, default=6, metavar="0-9",
                        help="zlib level for PNG (default 6; with the RLE strategy 1-9 give the same "
                        "files at the same speed, 0 stores uncompressed: larger, barely faster)")
    parser.add_argument("--dpi", type=float, help="PDF pages at this many pixels per inch, a physical size "
                        f"(from {DPI_RANGE[0]:g} to {DPI_RANGE[1]:g}; default 1 pt per pixel)")
    add_precision(parser)


def run(args) -> int:
    check_workers(args.workers)
    if args.scheduler and args.workers > 1:
        raise UsageError("--scheduler sends frames to a Dask cluster; --workers is for local processes: give one")
    if not 0 <= args.png_compression <= 9:
        raise UsageError(f"--png-compression must be 0-9, got {args.png_compression}")
    if args.dpi is not None and not DPI_RANGE[0] <= args.dpi <= DPI_RANGE[1]:     # NaN fails too
        raise UsageError(f"--dpi must lie in [{DPI_RANGE[0]:g}, {DPI_RANGE[1]:g}] pixels per inch, got {args.dpi:g}")
    check_precision(args.precision)
    shard = parse_shard(args.shard)
    scene = scene_from_args(args)
    frames = parse_frames(args.frames, scene.frames)
    return render_sequence(scene, args.out, parse_formats(args.format), frames, args.workers, args.resume,
                           args.name, args.quiet, shard, args.scheduler, args.png_compression, args.start_number,
                           args.passes, args.dpi, args.precision)


def render_sequence(scene: Scene, out: str, formats, frames: range | None, workers: int, resume: bool,
                    pattern: str, quiet: bool, shard: tuple[int, int] | None = None, scheduler: str | None = None,
                    png_compression: int = 6, start_number: int = 0, passes: bool = False,
                    dpi: float | None = None, precision: float = PRECISION) -> int:
    """Render the frames with a progress bar and a summary line (unless quiet). The plan is
    checked before the bar starts, so a refused name or scheduler prints only its error."""
    plan = plan_frames(scene, formats, frames, pattern, shard, scheduler, start_number, passes)
    written = skipped = 0
    with progress_bar(len(plan.frames), quiet) as progress:
        for result in write_frames(scene, out, plan, workers, resume, png_compression, dpi, precision):
            skipped += result.skipped
            written += not result.skipped
            if skipped:
                progress.set_postfix_str(f"{skipped} already complete", refresh=False)
            progress.update()
    if not quiet:
        note = f" ({skipped} already complete)" if skipped else ""
        layers = f" with {len(plan.passes)} passes" if plan.passes else ""
        print(f"wrote {written} frames{note} as {', '.join(formats)}{layers} to {os.path.abspath(out)}")
    return EXIT_OK
