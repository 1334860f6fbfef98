"""What the commands share: the one UsageError, exit codes, the scene-source arguments and
the parsers of flag values, scene assembly, and the progress bar."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tomllib

from tqdm import tqdm

from .. import effects as effect_registry
from ..params import MAX_PIXELS, MAX_SIDE, ParamError
from ..render import FORMATS, PRECISION, PRECISIONS, decimals_of
from ..scene import FITS, Scene, load, scene_from_dict

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2
MAX_WORKERS = 256


class UsageError(Exception):
    """Bad command-line usage: exit 2 with the message."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


# --- flag values ---------------------------------------------------------------------

def parse_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size must be WIDTHxHEIGHT (e.g. 1920x1080), got {text!r}") from None
    if not (16 <= width <= MAX_SIDE and 16 <= height <= MAX_SIDE):
        raise UsageError(f"--size: width and height must lie in [16, {MAX_SIDE}], got {text!r}")
    if width * height > MAX_PIXELS:
        raise UsageError(f"--size: width x height must be at most {MAX_PIXELS:,} pixels (8192 x 8192), "
                         f"got {text!r}")
    return width, height


def parse_frames(text: str | None, total: int | None) -> range | None:
    """'A:B' (half-open), 'A:' or ':B' or a single 'N'."""
    if text is None:
        return None
    try:
        if ":" in text:
            start_text, end_text = text.split(":", 1)
            start = int(start_text) if start_text else 0
            end = int(end_text) if end_text else total
        else:
            start = int(text)
            end = start + 1
    except ValueError:
        raise UsageError(f"--frames must be A:B (half-open frame range), got {text!r}") from None
    if end is None or start < 0 or end <= start:
        raise UsageError(f"--frames {text!r}: need 0 <= A < B")
    if total is not None and end > total:
        raise UsageError(f"--frames {text!r}: the scene has {total} frames (0:{total})")
    return range(start, end)


def parse_formats(text: str) -> tuple[str, ...]:
    formats = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise UsageError(f"--format: {', '.join(unknown) or 'nothing given'} not known; use a comma list of "
                         f"{', '.join(FORMATS)}")
    return tuple(dict.fromkeys(formats))


def parse_param(text: str, flag: str = "--param") -> tuple[str, object]:
    """K=V with V read as a TOML value; a bare word that is not TOML is taken as a string."""
    if "=" not in text:
        raise UsageError(f"{flag} must be KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    key, value = key.strip(), value.strip()
    try:
        return key, tomllib.loads(f"value = {value}")["value"]
    except tomllib.TOMLDecodeError:
        if value and all(c.isalnum() or c in "-_." for c in value):
            return key, value
        raise UsageError(f"{flag} {key}: {value!r} is not a TOML value (quote strings, e.g. {key}=\"text\")") \
            from None


def parse_setting(text: str) -> tuple[str, object]:
    """--set KEY.PATH=VALUE, the value read as TOML (a bare word as a string)."""
    if "=" not in text:
        raise UsageError(f"--set must be KEY.PATH=VALUE (e.g. environment.wind=0.3), got {text!r}")
    return parse_param(text, flag="--set")


def parse_shard(text: str | None) -> tuple[int, int] | None:
    """'I/N' (1-based): this process renders shard I of N."""
    if text is None:
        return None
    try:
        number, count = (int(v) for v in text.split("/"))
    except ValueError:
        raise UsageError(f"--shard must be I/N (e.g. 2/3), got {text!r}") from None
    if not 1 <= number <= count:
        raise UsageError(f"--shard {text!r}: need 1 <= I <= N")
    return number, count


def check_workers(workers: int) -> None:
    # Each worker is a process holding a scene and a frame: thousands would exhaust the machine.
    if not 1 <= workers <= MAX_WORKERS:
        raise UsageError(f"--workers must lie in [1, {MAX_WORKERS}], got {workers}")


def add_precision(parser) -> None:
    """--precision, for the commands that write SVG or JSON frames."""
    parser.add_argument("--precision", type=float, default=PRECISION, metavar="PX",
                        help="grid in frame pixels that SVG path data and JSON points are written on: "
                        f"{', '.join(f'{p:g}' for p in PRECISIONS)} (default {PRECISION:g}: finer than the eye "
                        "tells apart; coarser gives smaller files)")


def check_precision(precision: float) -> float:
    try:
        decimals_of(precision, "--precision")
    except ValueError as error:
        raise UsageError(str(error)) from None
    return precision


def check_out(path: str, suffixes: tuple[str, ...]) -> str:
    """--out must end in one of `suffixes`, in a folder that exists; UsageError otherwise."""
    if not path.lower().endswith(suffixes):
        raise UsageError(f"--out {path!r}: must end in {' or '.join(suffixes)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"--out {path!r}: folder {folder} does not exist")
    return path


# --- the scene source ----------------------------------------------------------------

def add_scene_source(parser) -> None:
    """SCENE or --effect/--param, --size, --fit, --fps, --seed, --frames, --debug, --set, --transparent."""
    parser.add_argument("scene", nargs="?", help="scene file (TOML)")
    parser.add_argument("--effect", help="render one effect without a scene file")
    parser.add_argument("--param", action="append", metavar="K=V", help="effect parameter (TOML value); repeat")
    parser.add_argument("--size", help="frame size WIDTHxHEIGHT; a scene file's shot is scaled to it uniformly "
                        "(the same aspect ratio, or --fit); with --effect the size it is drawn at")
    parser.add_argument("--fit", choices=FITS, help="with --size of another aspect ratio than the scene's: "
                        "letterbox shows all of the shot centred (the background fills the bars), crop fills the "
                        "frame with its centre")
    parser.add_argument("--transparent", action="store_true",
                        help="no background: transparent frames (as background = \"none\" in the scene)")
    parser.add_argument("--fps", type=float, help="frames per second")
    parser.add_argument("--seed", type=int, help="random seed")
    parser.add_argument("--frames", help="frame range A:B (half-open), default all")
    parser.add_argument("--debug", action="store_true", help="with --effect: draw skeletons and guides")
    parser.add_argument("--set", action="append", metavar="KEY.PATH=V",
                        help="override a scene value, e.g. environment.wind=0.3 or layer.NAME.params.K=V; repeat")


def _scene_overrides(args) -> dict:
    overrides: dict[str, object] = {"background": "none"} if args.transparent else {}
    if getattr(args, "fps", None) is not None:
        overrides["fps"] = args.fps
    if getattr(args, "seed", None) is not None:
        overrides["seed"] = args.seed
    return overrides


def _output_size(scene: Scene, size: tuple[int, int], args) -> Scene:
    """The scene with --size (and --fit) as the size of its frames."""
    try:
        scene.set_output_size(*size, args.fit)
    except ParamError as error:
        raise UsageError(f"--size {args.size}: {error.reason} with --fit") from None
    return scene


def scene_from_args(args) -> Scene:
    """The scene named by a SCENE file or --effect/--param, with --size/--fit/--fps/--seed,
    --transparent and --set applied (all validated together, like the file)."""
    overrides = _scene_overrides(args)
    settings = [parse_setting(text) for text in getattr(args, "set", None) or ()]
    if args.fit and not args.size:
        raise UsageError(f"--fit {args.fit} goes with --size: how a size of another aspect ratio shows the shot")
    if getattr(args, "effect", None):
        if args.scene:
            raise UsageError("give a SCENE file or --effect NAME, not both")
        if args.fit:
            raise UsageError("--fit goes with a SCENE file: with --effect, --size is the size the effect is drawn at")
        if args.size:
            overrides["width"], overrides["height"] = parse_size(args.size)
        model = effect_registry.get(args.effect)
        requested = parse_frames(args.frames, None) if args.frames else None
        layer: dict[str, object] = {"effect": model.name, "params": dict(parse_param(p) for p in args.param or ())}
        if "screen" not in model.spaces:
            layer["space"] = model.spaces[0]
        if getattr(args, "debug", False):
            layer["debug"] = True
        document = {"scene": {"name": model.name, "width": 500, "height": 400, "fps": 24, "seed": 0,
                              "frames": max(48, requested.stop) if requested else 48,
                              "background": model.background},
                    "layer": [layer]}
        return scene_from_dict(document, None, overrides, settings)
    if not args.scene:
        raise UsageError("give a SCENE file or --effect NAME (see vecfx effects)")
    if args.param:
        raise UsageError("--param goes with --effect; edit the scene file's [layer.params] or use --set")
    size = parse_size(args.size) if args.size else None      # refused before the scene is read
    scene = load(args.scene, overrides, settings)
    return scene if size is None else _output_size(scene, size, args)


def scene_and_frames(args) -> tuple[Scene, range]:
    """The scene the arguments name and the frame range asked for (default all)."""
    scene = scene_from_args(args)
    frames = parse_frames(args.frames, scene.frames) or range(scene.frames)
    return scene, frames


# --- progress ------------------------------------------------------------------------

# Without a terminal (a log, CI) the progress line is written at most this often.
LOG_PROGRESS_SECONDS = 10.0


class _LogLines:
    """A stream that turns tqdm's redrawn status into one line per update, for stderr
    that is not a terminal: carriage returns would pile up in a log as one endless line."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text: str) -> None:
        line = text.strip("\r\n").rstrip()
        if line:
            self.stream.write(line + "\n")

    def flush(self) -> None:
        self.stream.flush()


class _Bar(tqdm):
    monitor_interval = 0        # no monitor thread: the render forks pool workers


def progress_bar(total: int, quiet: bool, unit: str = "frame") -> tqdm:
    """Frames (or other units) done on stderr: a bar redrawn in place on a terminal, a line
    every LOG_PROGRESS_SECONDS otherwise (and one at the start and the end); nothing if quiet."""
    terminal = sys.stderr.isatty()
    return _Bar(total=total, unit=unit, disable=quiet, file=sys.stderr if terminal else _LogLines(sys.stderr),
                mininterval=0.1 if terminal else LOG_PROGRESS_SECONDS, ascii=not terminal, dynamic_ncols=terminal)


class _AboveBar:
    """stdout for a command that prints lines while a progress bar is redrawn on the same
    terminal (stderr): the bar is lifted off for each whole line and drawn again below."""

    def __init__(self, stream, progress: tqdm):
        self.stream, self.progress = stream, progress
        self.pending = ""

    def write(self, text: str) -> int:
        lines = (self.pending + text).split("\n")
        self.pending = lines.pop()
        if lines:
            self.progress.clear()
            self.stream.write("".join(f"{line}\n" for line in lines))
            self.stream.flush()
            self.progress.refresh()
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


@contextlib.contextmanager
def printing_above(progress: tqdm):
    """Within: print() writes above `progress` rather than into its line (on a terminal;
    elsewhere the bar's lines and the printed ones do not share a line)."""
    if progress.disable or not sys.stderr.isatty():
        yield
        return
    above = _AboveBar(sys.stdout, progress)
    with contextlib.redirect_stdout(above):
        yield
    if above.pending:
        above.write("\n")
