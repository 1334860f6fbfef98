"""The `vecfx` command line: the only place where flags, files and the library meet.

One module per command (COMMAND, HELP, add_arguments(parser) and run(args) -> exit code),
the helpers they share in `common`. Commands are thin: they parse flags, call library
functions and leave errors to `main`, which maps them to exit codes: 0 success; 2 bad usage
or an invalid scene/parameter/value (the message names the key and what is allowed;
nothing is written); 1 anything else. No traceback for user errors (set VECFX_TRACEBACK=1
to see one for internal errors). Nothing outside this package imports it.
"""

from __future__ import annotations

import importlib
import os
import select
import sys
import warnings

from .. import __version__
from ..errors import InputError
from ..output.frames import WorkerDied
from ..scene import SceneError
from .common import EXIT_FAILURE, EXIT_OK, EXIT_USAGE, Parser, UsageError

# In the order `vecfx --help` lists them. Imported when the parser is built, after the
# environment is checked: some import SciPy, which a malformed SOURCE_DATE_EPOCH breaks.
COMMANDS: tuple[str, ...] = ("demo", "render", "effects", "sheet", "flipbook", "video", "lottie", "assess",
                             "validate", "bench")


def build_parser() -> Parser:
    parser = Parser(prog="vecfx", description="Stylised procedural effects, written as vector art.")
    parser.add_argument("--version", action="version", version=f"vecfx {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=Parser, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"{__name__}.{name}")
        command = commands.add_parser(module.COMMAND, help=module.HELP)
        module.add_arguments(command)
        command.set_defaults(run=module.run)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    sys.stderr.write(f"vecfx: warning: {message}\n")


def _check_environment() -> None:
    """Environment variables vecfx reads, checked before anything is imported or written
    (a malformed SOURCE_DATE_EPOCH also breaks SciPy's import)."""
    from ..render.cairo_backend import source_date_epoch

    try:
        source_date_epoch()
    except ValueError as error:
        raise UsageError(str(error)) from None


def _stdout_is_closed() -> bool:
    """Whether stdout's reader has gone: a BrokenPipeError from elsewhere (a worker's
    pipe) is a failure to report, not a listing cut short."""
    try:
        sys.stdout.flush()
        descriptor = sys.stdout.fileno()
    except BrokenPipeError:
        return True
    except (OSError, ValueError):       # no descriptor (captured): not a pipe that closed
        return False
    if not hasattr(select, "poll"):     # no way to ask (Windows): as the listing found it
        return True
    poll = select.poll()
    poll.register(descriptor, select.POLLOUT)
    return any(events & (select.POLLERR | select.POLLHUP) for _, events in poll.poll(0))


def _stdout_closed() -> int:
    """The reader of stdout has gone (`vecfx effects | head -1`): end quietly, as a
    listing cut short is what the reader asked for. Python's documented way: point stdout
    at devnull so the flush at exit does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return EXIT_OK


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
        code = args.run(args)
        sys.stdout.flush()      # a closed pipe is found here, inside the handler, not at exit
        return code
    except BrokenPipeError as error:
        if not _stdout_is_closed():     # another pipe broke: an error like any OSError
            print(f"vecfx: error: {error.strerror or error}", file=sys.stderr)
            return EXIT_FAILURE
        return _stdout_closed()
    except SceneError as error:
        for line in str(error).splitlines():
            print(f"vecfx: error: {line}", file=sys.stderr)
        return EXIT_USAGE
    except (UsageError, InputError) as error:     # a ParamError is an InputError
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


__all__ = ["COMMANDS", "UsageError", "build_parser", "main"]
