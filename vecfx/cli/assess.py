"""`vecfx assess`: in-between two key drawings and say, per part, which method keeps the shape.

    vecfx assess KEYS [--method ccli|pcli|intrinsic|LIST|all] [--steps N] [--tolerance 0.10]
                      [--easing linear|smooth] [--out REPORT.pdf] [--frames DIR] [--format png,svg]
    vecfx assess --walk [TYPES] [--out WALK.pdf] [--frames DIR] [--format png,svg]

KEYS is a JSON or SVG file with key shapes a and b (format: vecfx.morph.keys). The
command prints a table of the error per part per in-between with pass/fail and, with
--out, writes a one-page vector PDF report. --method defaults to the file's "method",
else all three methods, so one run compares them. --frames DIR writes the in-between
sequence (key a, the in-betweens, key b) as frame files DIR/frame_NNNN.EXT through the
normal backends; with several methods, one folder per method (DIR/pcli/frame_0000.svg).

--walk [TYPES] (comma list of stroll, brisk, bouncy, or all — the default) prints the
walk types' timing table and, with --out, writes the walk storyboard sheet; --frames
writes two walk cycles per type (DIR/TYPE/frame_NNNN.EXT, or DIR/ for one type).

Exit codes: 0 done; 2 bad usage or unusable key file (message on stderr, nothing
written). The assessment verdict does not change the exit code.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import sys
from collections.abc import Callable

import numpy as np

from ..display import Frame
from ..errors import InputError
from ..files import write_file
from ..morph.interpolate import METHODS
from ..morph.keys import KeyPair, load_keys
from ..morph.study import format_table, inbetween_frames, make_study
from ..params import MAX_SIDE
from ..render import FORMATS, to_bytes
from .common import EXIT_FAILURE, EXIT_OK, EXIT_USAGE, UsageError

COMMAND = "assess"
HELP = "in-between two key drawings and assess which method keeps each part's shape"
STEPS, TOLERANCE, EASING = 7, 0.10, "linear"
MAX_STEPS = 24


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `vecfx assess`; gives the parser this module's text as its
    description unless it already has one."""
    if parser.description is None:
        parser.description = __doc__
        parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("keys", nargs="?", metavar="KEYS",
                        help="JSON or SVG file with the two key shapes a and b (optionally several parts each)")
    parser.add_argument("--method", metavar="METHOD",
                        help="ccli, pcli, intrinsic, a comma list, or all "
                             "(default: the key file's \"method\", else all)")
    parser.add_argument("--steps", type=int, metavar="N",
                        help=f"in-betweens drawn between the keys, 1..{MAX_STEPS} (default {STEPS})")
    parser.add_argument("--tolerance", type=float, metavar="E",
                        help=f"acceptable |error| (default {TOLERANCE:g} = {100 * TOLERANCE:g}%%)")
    parser.add_argument("--easing", metavar="NAME",
                        help=f"spacing of the drawn in-betweens: linear or smooth (default {EASING})")
    parser.add_argument("--out", metavar="REPORT.pdf", help="write the one-page PDF report (or walk sheet) here")
    parser.add_argument("--frames", metavar="DIR", help="write the in-between (or walk) frames into DIR")
    parser.add_argument("--format", default="png,svg", metavar="LIST",
                        help=f"frame formats for --frames: {','.join(FORMATS)} (default png,svg)")
    parser.add_argument("--walk", nargs="?", const="all", metavar="TYPES",
                        help="the walk model instead of key files: stroll, brisk, bouncy, a comma list or all")


Output = tuple[str, Callable[[], bytes], bool]     # a file, how to make its bytes, is it a frame


def run(args: argparse.Namespace) -> int:
    try:
        outputs = _walk(args) if args.walk is not None else _assess(args)
    except (UsageError, InputError) as error:       # a key file's KeysError among them
        print(f"vecfx assess: {error}", file=sys.stderr)
        return EXIT_USAGE
    try:
        _write(outputs)
    except OSError as error:
        print(f"vecfx assess: cannot write {error.filename or ''}: {error.strerror or error}", file=sys.stderr)
        return EXIT_FAILURE
    return EXIT_OK


# --- option checks (before anything is computed or written) -------------------------------

def _names(value: str, known, what: str) -> tuple[str, ...]:
    names = tuple(dict.fromkeys(v.strip() for v in value.split(",") if v.strip()))
    if value.strip() == "all":
        return tuple(known)
    unknown = [n for n in names if n not in known]
    if not names or unknown:
        raise UsageError(f"{what}: unknown {', '.join(map(repr, unknown)) or 'empty value'} "
                         f"(use {', '.join(known)}, a comma list, or all)")
    return names


def _formats(args) -> tuple[str, ...]:
    return _names(args.format, FORMATS, "--format") if args.frames else ()


def _check_outputs(args) -> None:
    if args.out is not None:
        if not args.out.lower().endswith(".pdf"):
            raise UsageError(f"--out {args.out!r}: the report is a PDF, give a file name ending in .pdf")
        if os.path.isdir(args.out):
            raise UsageError(f"--out {args.out!r} is a folder: give a file name ending in .pdf")
    if args.frames is not None and os.path.exists(args.frames) and not os.path.isdir(args.frames):
        raise UsageError(f"--frames {args.frames!r} exists and is not a folder")


# --- the assessment ------------------------------------------------------------------------

def _assess(args) -> list[Output]:
    if args.keys is None:
        raise UsageError("give a KEYS file (JSON or SVG with key shapes a and b), or --walk for the walk model")
    steps = STEPS if args.steps is None else args.steps
    tolerance = TOLERANCE if args.tolerance is None else args.tolerance
    easing = EASING if args.easing is None else args.easing
    if not 1 <= steps <= MAX_STEPS:
        raise UsageError(f"--steps must be an integer in [1, {MAX_STEPS}], got {steps}")
    if not (math.isfinite(tolerance) and 0 < tolerance < 1):
        raise UsageError(f"--tolerance must be a number in (0, 1), got {tolerance}")
    if easing not in ("linear", "smooth"):
        raise UsageError(f"--easing must be linear or smooth, got {easing!r}")
    formats = _formats(args)
    _check_outputs(args)
    keys = _load(args.keys)
    if args.method is not None:
        methods = _names(args.method, METHODS, "--method")
    else:
        methods = keys.methods or METHODS
    try:
        study = make_study(keys, methods, steps, tolerance, easing)
    except ValueError as error:        # a geometric problem the loader cannot see
        raise UsageError(f"{keys.source}: {error}") from None
    print(format_table(study))
    outputs = []
    if args.out is not None:
        from ..output.assessment import assessment_pdf

        outputs.append((args.out, lambda: assessment_pdf(study), False))
    if args.frames is not None:
        for method in methods:
            folder = args.frames if len(methods) == 1 else os.path.join(args.frames, method)
            outputs += _inbetween_frames(keys, study.drawn[method], folder, formats)
    return outputs


def _load(path: str) -> KeyPair:
    """The key file, or UsageError naming it. Huge SVG transforms overflow to inf quietly:
    the loader refuses coordinates past MAX_COORDINATE. Key shapes need a few levels of
    nesting; a file nested far deeper would overflow the readers' recursion."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            return load_keys(path)
    except RecursionError:
        raise UsageError(f"{path}: nested too deeply to read: a key file needs a few levels of JSON arrays "
                         f"and objects or of SVG groups, this one has hundreds") from None


def _inbetween_frames(keys: KeyPair, figure, folder: str, formats) -> list[Output]:
    """The frame files of one method's in-betweens: key a, the in-betweens, key b."""
    frames = inbetween_frames(keys, figure)
    width, height = frames[0].width, frames[0].height
    if max(width, height) > MAX_SIDE:
        raise UsageError(f"{keys.source}: --frames would be {width}x{height} pixels, at most {MAX_SIDE} "
                         f"a side: give the key file a smaller \"canvas\" (or smaller shapes)")
    outputs = []
    for index, frame in enumerate(frames):
        outputs += _frame_files(folder, index, formats, _built(frame))
    return outputs


def _built(frame: Frame) -> Callable[[], Frame]:
    """`_frame_files`' make_frame for a frame already drawn."""
    return lambda: frame


def _frame_files(folder: str, index: int, formats, make_frame: Callable[[], Frame]) -> list[Output]:
    """One output per format; the frame is built once, on the first format's write."""
    cache: list[Frame] = []

    def frame() -> Frame:
        if not cache:
            cache.append(make_frame())
        return cache[0]

    def frame_bytes(fmt: str) -> bytes:
        return to_bytes(frame(), fmt)

    return [(os.path.join(folder, f"frame_{index:04d}.{fmt}"), functools.partial(frame_bytes, fmt), True)
            for fmt in formats]


# --- the walk model ------------------------------------------------------------------------

def _walk(args) -> list[Output]:
    from ..morph.walk import WALK_TYPES, walk_frame

    if args.keys is not None:
        raise UsageError("--walk draws the walk model: give either a KEYS file or --walk, not both")
    for option in ("method", "steps", "tolerance", "easing"):
        if getattr(args, option) is not None:
            raise UsageError(f"--{option} applies to assessing KEYS, not to --walk")
    names = _names(args.walk, list(WALK_TYPES), "--walk")
    formats = _formats(args)
    _check_outputs(args)
    walks = [WALK_TYPES[name] for name in names]
    from ..output.assessment import walk_pdf, walk_summary

    print(walk_summary(walks))
    outputs = []
    if args.out is not None:
        outputs.append((args.out, lambda: walk_pdf(walks), False))
    if args.frames is not None:
        for walk in walks:
            folder = args.frames if len(walks) == 1 else os.path.join(args.frames, walk.name)
            for index in range(4 * walk.frames_per_step):      # two cycles
                outputs += _frame_files(folder, index, formats, functools.partial(walk_frame, walk, index))
    return outputs


def _write(outputs: list[Output]) -> None:
    frames: dict[str, int] = {}
    for path, make, is_frame in outputs:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        write_file(path, make())
        if is_frame:
            frames[os.path.dirname(path)] = frames.get(os.path.dirname(path), 0) + 1
        else:
            print(f"wrote {path}", file=sys.stderr)
    for folder, count in frames.items():
        print(f"wrote {count} frame files to {folder or '.'}", file=sys.stderr)
