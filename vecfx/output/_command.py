"""What the output subcommands share: the scene source arguments and loading.

The CLI owns argument parsing and scene assembly; these subcommands reuse it, importing
it only when the parser is being built or a command runs (vecfx.cli imports them then).
"""

from __future__ import annotations

import os


def add_scene_arguments(parser) -> None:
    """SCENE or --effect/--param, --size, --fps, --seed, --frames, --debug (as `vecfx render`)."""
    from ..cli import _add_scene_source

    _add_scene_source(parser)


def scene_and_frames(args):
    """The scene the arguments name and the frame range asked for (default all)."""
    from ..cli import parse_frames, scene_from_args

    scene = scene_from_args(args)
    frames = parse_frames(args.frames, scene.frames) or range(scene.frames)
    return scene, frames


def check_out(path: str, suffixes: tuple[str, ...]) -> str:
    """--out must end in one of `suffixes`; UsageError otherwise."""
    from ..cli import UsageError

    if not path.lower().endswith(suffixes):
        raise UsageError(f"--out {path!r}: must end in {' or '.join(suffixes)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"--out {path!r}: folder {folder} does not exist")
    return path


def timecode(index: int, fps: float) -> str:
    """HH:MM:SS:FF, non-drop-frame, counting round(fps) frames to the second."""
    base = max(1, round(fps))
    seconds, frame = divmod(index, base)
    minutes, seconds = divmod(seconds, 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours:02d}:{minutes:02d}:{seconds:02d}:{frame:02d}"
