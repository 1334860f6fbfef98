"""The `vecfx` command line: the only place where flags, files and the library meet.

Exit codes: 0 success; 2 bad usage or an invalid scene/parameter (the message names the
key and what is allowed; nothing is written); 1 anything else. No traceback for user
errors (set VECFX_TRACEBACK=1 to see one for internal errors).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import tomllib
import warnings

from tqdm import tqdm

from . import __version__
from . import effects as effect_registry
from .display import Color
from .effects.base import ParamError, specs
from .output.frames import WorkerDied
from .render import FORMATS
from .scene import Scene, SceneError, demo_scene, load, scene_from_dict

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2
# Subcommands that live beside the code they drive: each module has COMMAND, HELP,
# add_arguments(parser) and run(args) -> exit code (raising UsageError/ParamError for user errors).
COMMAND_MODULES: tuple[str, ...] = ("vecfx.output.sheet", "vecfx.output.flipbook", "vecfx.output.video",
                                     "vecfx.output.lottie", "vecfx.morph.assess")


class UsageError(Exception):
    """Bad command-line usage: exit 2 with the message."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


# --- argument helpers ------------------------------------------------------------------

def parse_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size must be WIDTHxHEIGHT (e.g. 1920x1080), got {text!r}") from None
    if not (16 <= width <= 16384 and 16 <= height <= 16384):
        raise UsageError(f"--size: width and height must lie in [16, 16384], got {text!r}")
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


# --- scene assembly --------------------------------------------------------------------

def _scene_overrides(args) -> dict:
    overrides = {}
    if getattr(args, "size", None):
        overrides["width"], overrides["height"] = parse_size(args.size)
    if getattr(args, "fps", None) is not None:
        overrides["fps"] = args.fps
    if getattr(args, "seed", None) is not None:
        overrides["seed"] = args.seed
    return overrides


def scene_from_args(args) -> Scene:
    """The scene named by a SCENE file or --effect/--param, with --size/--fps/--seed and
    --set applied (all validated together, like the file)."""
    overrides = _scene_overrides(args)
    settings = [parse_setting(text) for text in getattr(args, "set", None) or ()]
    if getattr(args, "effect", None):
        if args.scene:
            raise UsageError("give a SCENE file or --effect NAME, not both")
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
    return load(args.scene, overrides, settings)


def parse_setting(text: str) -> tuple[str, object]:
    """--set KEY.PATH=VALUE, the value read as TOML (a bare word as a string)."""
    if "=" not in text:
        raise UsageError(f"--set must be KEY.PATH=VALUE (e.g. environment.wind=0.3), got {text!r}")
    return parse_param(text, flag="--set")


# --- progress --------------------------------------------------------------------------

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


def progress_bar(total: int, quiet: bool) -> tqdm:
    """Frames done on stderr: a bar redrawn in place on a terminal, a line every
    LOG_PROGRESS_SECONDS otherwise (and one at the start and the end); nothing if quiet."""
    terminal = sys.stderr.isatty()
    return _Bar(total=total, unit="frame", disable=quiet, file=sys.stderr if terminal else _LogLines(sys.stderr),
                mininterval=0.1 if terminal else LOG_PROGRESS_SECONDS, ascii=not terminal, dynamic_ncols=terminal)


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


def _render(scene: Scene, out: str, formats, frames: range | None, workers: int, resume: bool,
            pattern: str, quiet: bool, shard: tuple[int, int] | None = None, scheduler: str | None = None,
            png_compression: int = 6) -> int:
    from .output.frames import (MissingExtra, PatternError, SchedulerAddressError, check_pattern, render_frames,
                                shard_frames)
    from .output.manifest import ManifestMismatch

    frames = frames if frames is not None else range(scene.frames)
    share = shard_frames(frames, shard)
    try:
        check_pattern(pattern, share)
    except PatternError as error:
        raise UsageError(str(error)) from None
    written = skipped = 0
    with progress_bar(len(share), quiet) as progress:
        try:
            for result in render_frames(scene, out, formats=formats, frames=frames, workers=workers,
                                        resume=resume, pattern=pattern, shard=shard, scheduler=scheduler,
                                        png_compression=png_compression):
                skipped += result.skipped
                written += not result.skipped
                if skipped:
                    progress.set_postfix_str(f"{skipped} already complete", refresh=False)
                progress.update()
        except (ManifestMismatch, MissingExtra, SchedulerAddressError) as error:
            raise UsageError(str(error)) from None
    if not quiet:
        note = f" ({skipped} already complete)" if skipped else ""
        print(f"wrote {written} frames{note} as {', '.join(formats)} to {os.path.abspath(out)}")
    return EXIT_OK


# --- commands --------------------------------------------------------------------------

MAX_WORKERS = 256


def _check_workers(workers: int) -> int:
    # Each worker is a process holding a scene and a frame: thousands would exhaust the machine.
    if not 1 <= workers <= MAX_WORKERS:
        raise UsageError(f"--workers must lie in [1, {MAX_WORKERS}], got {workers}")
    return workers


def cmd_render(args) -> int:
    _check_workers(args.workers)
    if args.scheduler and args.workers > 1:
        raise UsageError("--scheduler sends frames to a Dask cluster; --workers is for local processes: give one")
    if not 0 <= args.png_compression <= 9:
        raise UsageError(f"--png-compression must be 0-9, got {args.png_compression}")
    shard = parse_shard(args.shard)
    scene = scene_from_args(args)
    frames = parse_frames(args.frames, scene.frames)
    return _render(scene, args.out, parse_formats(args.format), frames, args.workers, args.resume,
                   args.name, args.quiet, shard, args.scheduler, args.png_compression)


def cmd_demo(args) -> int:
    _check_workers(args.workers)
    scene = demo_scene()
    if not args.quiet:
        print(f"rendering the demo river ({scene.frames} frames, {scene.width}x{scene.height}) ...")
    return _render(scene, args.out, ("png", "svg", "pdf"), None, args.workers, False,
                   "frame_{frame:04d}", args.quiet)


def _default_text(value) -> str:
    if value is None:
        return "(automatic: see above)"
    if isinstance(value, Color):
        return value.hex()
    if isinstance(value, tuple):
        return "[" + ", ".join(_default_text(v) if isinstance(v, tuple) else f"{v:g}"
                               if isinstance(v, float) else str(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


def cmd_effects(args) -> int:
    if args.name:
        model = effect_registry.get(args.name)
        print(f"{model.name}: {model.doc}")
        if model.parts:
            print(f"groups: {', '.join(model.parts)}")
        print()
        instance = model.params()
        for key, spec in specs(model.params).items():
            default = _default_text(getattr(instance, key))
            units = f" [{spec.units}]" if spec.units else ""
            animated = " (animatable)" if spec.animatable else ""
            print(f"  {key}{units}: {spec.doc}")
            print(f"      default {default}; {spec.allowed()}{animated}")
        return EXIT_OK
    for name in effect_registry.names():
        print(f"{name:14s} {effect_registry.get(name).doc}")
    for name, error in effect_registry.plugin_errors().items():
        print(f"{name:14s} (plugin failed to load: {error})")
    return EXIT_OK


def cmd_validate(args) -> int:
    scene = load(args.scene)
    print(f"{args.scene}: ok — {scene.width}x{scene.height}, {scene.fps:g} fps, {scene.frames} frames, "
          f"{len(scene.layers)} layers ({', '.join(layer.name for layer in scene.layers)})")
    return EXIT_OK


def cmd_bench(args) -> int:
    from .bench import run_bench

    sizes = [parse_size(args.size)] if args.size else None
    if args.frames < 1:
        raise UsageError(f"--frames must be at least 1, got {args.frames}")
    scenes = list(args.scene or ())
    if args.samples:
        folder = args.samples if os.path.isdir(args.samples) else "samples"
        scenes += sorted(os.path.join(folder, name) for name in os.listdir(folder) if name.endswith(".toml"))
    only = args.effect if args.effect else ([] if scenes and not args.all_effects else None)
    full = args.full
    return run_bench(sizes=sizes, frames=args.frames, json_path=args.json, only=only, scenes=scenes,
                     cases=not args.effect and not args.no_cases, throughput=args.throughput or full,
                     floor=not args.no_floor, peer=args.peer or full, scale=args.scaling or full,
                     plot=args.plot, memory=args.memory or full)


# --- parser ----------------------------------------------------------------------------

def _add_scene_source(parser) -> None:
    parser.add_argument("scene", nargs="?", help="scene file (TOML)")
    parser.add_argument("--effect", help="render one effect without a scene file")
    parser.add_argument("--param", action="append", metavar="K=V", help="effect parameter (TOML value); repeat")
    parser.add_argument("--size", help="frame size WIDTHxHEIGHT")
    parser.add_argument("--fps", type=float, help="frames per second")
    parser.add_argument("--seed", type=int, help="random seed")
    parser.add_argument("--frames", help="frame range A:B (half-open), default all")
    parser.add_argument("--debug", action="store_true", help="with --effect: draw skeletons and guides")
    parser.add_argument("--set", action="append", metavar="KEY.PATH=V",
                        help="override a scene value, e.g. environment.wind=0.3 or layer.NAME.params.K=V; repeat")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="vecfx", description="Stylised procedural effects, written as vector art.")
    parser.add_argument("--version", action="version", version=f"vecfx {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    demo = commands.add_parser("demo", help="render the built-in river scene")
    demo.add_argument("--out", default="vecfx-demo", help="output folder (default ./vecfx-demo)")
    demo.add_argument("--workers", type=int, default=1, help="worker processes")
    demo.add_argument("--quiet", action="store_true")
    demo.set_defaults(run=cmd_demo)

    render = commands.add_parser("render", help="render a scene file or one effect")
    _add_scene_source(render)
    render.add_argument("--out", default="vecfx-out", help="output folder (default ./vecfx-out)")
    render.add_argument("--format", default="png,svg", help=f"comma list of {', '.join(FORMATS)}")
    render.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    render.add_argument("--scheduler", help="Dask distributed scheduler address (extra: vecfx[dask])")
    render.add_argument("--shard", metavar="I/N", help="render only shard I of N (1-based; every N-th frame)")
    render.add_argument("--resume", action="store_true", help="skip frames already complete")
    render.add_argument("--name", default="frame_{frame:04d}", help="file stem pattern, e.g. shot010_{frame:04d}")
    render.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    render.add_argument("--png-compression", type=int, default=6, metavar="0-9",
                        help="zlib level for PNG (default 6; with the RLE strategy 1-9 give the same "
                        "files at the same speed, 0 stores uncompressed: larger, barely faster)")
    render.set_defaults(run=cmd_render)

    listing = commands.add_parser("effects", help="list effects, or one effect's parameters")
    listing.add_argument("name", nargs="?")
    listing.set_defaults(run=cmd_effects)

    for module_name in COMMAND_MODULES:
        module = importlib.import_module(module_name)
        command = commands.add_parser(module.COMMAND, help=module.HELP)
        module.add_arguments(command)
        command.set_defaults(run=module.run)

    validate = commands.add_parser("validate", help="check a scene file")
    validate.add_argument("scene")
    validate.set_defaults(run=cmd_validate)

    bench = commands.add_parser("bench", help="time model building and rendering per effect")
    bench.add_argument("--size", help="one frame size WIDTHxHEIGHT (default 500x400 and 1920x1080)")
    bench.add_argument("--frames", type=int, default=8, help="frames timed per measurement (median)")
    bench.add_argument("--effect", action="append", help="only this effect (repeat)")
    bench.add_argument("--scene", action="append", help="also time this scene file (repeat)")
    bench.add_argument("--samples", nargs="?", const="samples", help="also time every scene in this folder "
                       "(default ./samples); with scenes given, effects are timed only with --all-effects")
    bench.add_argument("--all-effects", action="store_true", help="time every effect even when timing scenes")
    bench.add_argument("--no-cases", action="store_true", help="skip the named workloads (pavement, spray "
                       "sheet, 1,500-drop rain)")
    bench.add_argument("--throughput", action="store_true", help="also time 96-frame 1920x1080 renders with 1 "
                       "and 2 workers (about a minute)")
    bench.add_argument("--no-floor", action="store_true", help="skip the floor: the same display list replayed "
                       "call by call through cairocffi with Cairo's own PNG writer (png/fl = vecfx / floor)")
    bench.add_argument("--peer", action="store_true", help="also time drawsvg (SVG) and drawsvg + CairoSVG "
                       "(PNG) on the same frames; skipped with a note if they are not installed")
    bench.add_argument("--scaling", action="store_true", help="also time models against element count "
                       "(drops, flakes, flames, waves; ~10 to ~100k elements)")
    bench.add_argument("--plot", metavar="FILE", help="draw the scaling measurements to FILE (.png or .svg); "
                       "implies --scaling")
    bench.add_argument("--memory", action="store_true", help="also measure peak RSS of a 1,000-frame 1920x1080 "
                       "render in a subprocess (several minutes)")
    bench.add_argument("--full", action="store_true", help="everything: --peer --scaling --memory --throughput")
    bench.add_argument("--json", help="also write the results as JSON")
    bench.set_defaults(run=cmd_bench)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    sys.stderr.write(f"vecfx: warning: {message}\n")


def _check_environment() -> None:
    """Environment variables vecfx reads, checked before anything is imported or written
    (a malformed SOURCE_DATE_EPOCH also breaks SciPy's import)."""
    from .render.cairo_backend import source_date_epoch

    try:
        source_date_epoch()
    except ValueError as error:
        raise UsageError(str(error)) from None


def main(argv: list[str] | None = None) -> int:
    warnings.showwarning = _show_warning
    # Paths from the command line may hold bytes that are not UTF-8 (decoded as lone
    # surrogates): print them as the bytes they were, as stderr already does in its way.
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(errors="surrogateescape")
    try:
        _check_environment()
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "run", None):
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        return args.run(args)
    except SceneError as error:
        for line in str(error).splitlines():
            print(f"vecfx: error: {line}", file=sys.stderr)
        return EXIT_USAGE
    except (UsageError, ParamError) as error:
        print(f"vecfx: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("vecfx: interrupted; complete frames are kept (use --resume to continue)", file=sys.stderr)
        return 130
    except WorkerDied as error:
        print(f"vecfx: error: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as error:
        print(f"vecfx: error: {error.strerror or error}: {error.filename or ''}".rstrip(": "), file=sys.stderr)
        return EXIT_FAILURE
    except Exception as error:  # anything else is our bug: say so briefly
        if os.environ.get("VECFX_TRACEBACK"):
            raise
        print(f"vecfx: internal error: {type(error).__name__}: {error} (VECFX_TRACEBACK=1 shows details)",
              file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
