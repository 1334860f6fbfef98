"""`vecfx validate`: load and check a scene file, and summarise it."""

from __future__ import annotations

from ..scene import load
from .common import EXIT_OK

COMMAND = "validate"
HELP = "check a scene file"


def add_arguments(parser) -> None:
    parser.add_argument("scene")


def run(args) -> int:
    scene = load(args.scene)
    print(f"{args.scene}: ok — {scene.width}x{scene.height}, {scene.fps:g} fps, {scene.frames} frames, "
          f"{len(scene.layers)} layers ({', '.join(layer.name for layer in scene.layers)})")
    return EXIT_OK
