"""`vecfx bench`: the performance report (the measurements are vecfx.bench's)."""

from __future__ import annotations

import os

from .. import effects as effect_registry
from .common import UsageError, parse_size, printing_above, progress_bar

COMMAND = "bench"
HELP = "time model building and rendering per effect"


def add_arguments(parser) -> None:
    parser.add_argument("--size", help="one frame size WIDTHxHEIGHT (default 500x400 and 1920x1080)")
    parser.add_argument("--frames", type=int, default=8, help="frames timed per measurement (median)")
    parser.add_argument("--effect", action="append", help="only this effect (repeat)")
    parser.add_argument("--scene", action="append", help="also time this scene file (repeat)")
    parser.add_argument("--samples", nargs="?", const="samples", help="also time every scene in this folder "
                        "(default ./samples); with scenes given, effects are timed only with --all-effects")
    parser.add_argument("--no-layers", action="store_true", help="skip the per-layer table under each scene of "
                        "several layers (model: draw, solids, share of the composition; raster; paths, dots, "
                        "Cairo calls, SVG bytes)")
    parser.add_argument("--all-effects", action="store_true", help="time every effect even when timing scenes")
    parser.add_argument("--no-cases", action="store_true", help="skip the named workloads (pavement, spray "
                        "sheet, 1,500-drop rain)")
    parser.add_argument("--throughput", action="store_true", help="also time 96-frame 1920x1080 renders with 1 "
                        "and 2 workers (about a minute)")
    parser.add_argument("--no-floor", action="store_true", help="skip the floor: the same display list replayed "
                        "call by call through cairocffi with Cairo's own PNG writer (png/fl = vecfx / floor)")
    parser.add_argument("--peer", action="store_true", help="also time drawsvg (SVG) and drawsvg + CairoSVG "
                        "(PNG) on the same frames; skipped with a note if they are not installed")
    parser.add_argument("--scaling", action="store_true", help="also time models against element count "
                        "(drops, flakes, flames, waves; ~10 to ~100k elements)")
    parser.add_argument("--plot", metavar="FILE", help="draw the scaling measurements to FILE (.png or .svg); "
                        "implies --scaling")
    parser.add_argument("--memory", action="store_true", help="also measure memory in a subprocess: peak RSS of "
                        "a 1,000-frame 1920x1080 render, and RSS growth of a long-lived process rendering 1,000 "
                        "frames round the scenes in the --samples folder (default ./samples; target: within 150 MB "
                        "of its level after the first round; ten minutes or more)")
    parser.add_argument("--full", action="store_true", help="everything: --peer --scaling --memory --throughput")
    parser.add_argument("--json", help="also write the results as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar (the report is printed all the same)")


def run(args) -> int:
    from ..bench import run_bench, sample_scenes  # heavy imports: only when the report is asked for

    sizes = [parse_size(args.size)] if args.size else None
    for name in args.effect or ():
        effect_registry.get(name)        # an unknown name is a usage error, not a skipped row
    if args.frames < 1:
        raise UsageError(f"--frames must be at least 1, got {args.frames}")
    scenes = list(args.scene or ())
    folder = args.samples or "samples"
    memory = args.memory or args.full
    if (args.samples or memory) and not os.path.isdir(folder):
        option = "--samples" if args.samples else "--memory"
        raise UsageError(f"{option}: {folder!r} is not a folder (the long-lived run goes round the sample scenes; "
                         "give a folder of scene .toml files with --samples DIR)")
    if args.samples:
        scenes += sample_scenes(folder)
    only = args.effect if args.effect else ([] if scenes and not args.all_effects else None)
    full = args.full
    with progress_bar(0, args.quiet, unit="workload") as progress, printing_above(progress):
        def advance(done: int, total: int) -> None:
            progress.total = total
            progress.update(done - progress.n)

        return run_bench(sizes=sizes, frames=args.frames, json_path=args.json, only=only, scenes=scenes,
                         cases=not args.effect and not args.no_cases, throughput=args.throughput or full,
                         floor=not args.no_floor, peer=args.peer or full, scale=args.scaling or full,
                         plot=args.plot, memory=memory, memory_samples=folder, layers=not args.no_layers,
                         on_workload=advance)
