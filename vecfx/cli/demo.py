"""`vecfx demo`: the built-in river scene as PNG, SVG and PDF frames."""

from __future__ import annotations

from ..scene import demo_scene
from .common import check_workers
from .render import render_sequence

COMMAND = "demo"
HELP = "render the built-in river scene"


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="vecfx-demo", help="output folder (default ./vecfx-demo)")
    parser.add_argument("--workers", type=int, default=1, help="worker processes")
    parser.add_argument("--quiet", action="store_true")


def run(args) -> int:
    check_workers(args.workers)
    scene = demo_scene()
    if not args.quiet:
        print(f"rendering the demo river ({scene.frames} frames, {scene.width}x{scene.height}) ...")
    return render_sequence(scene, args.out, ("png", "svg", "pdf"), None, args.workers, False,
                           "frame_{frame:04d}", args.quiet)
