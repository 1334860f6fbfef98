"""Frame sequences: file naming, atomic writes, a manifest, resume, shards, processes and Dask.

Frames are pure functions of (scene, t), so workers receive the scene once and frame
indices after that; results come back in frame order whatever the worker count, and the
bytes are the same as a serial render.

Safety rules (what a killed, interrupted or failing render leaves behind):
- every frame file is written under a temporary name `.vecfx-*.part` in the same folder,
  locked while written and renamed, so a frame file is either absent or complete, however
  the render is stopped; frame files are fsynced in a batch (with their folder) just
  before each manifest update that lists them, so after a power cut every frame the
  manifest lists is on disk as listed, except one a later render was overwriting, which
  `--resume` finds changed (it checks every file's sha256) and redoes with the others
  (Dask workers, on other machines, fsync their own files);
- temporary files of writers that are gone (unlocked and not empty, a process of this
  machine that has ended, or over an hour old) are deleted when the next render into the
  folder starts; pool workers die with their parent, so a SIGKILLed render leaves no
  process writing behind it;
- `DIR/manifest.json` (see manifest.py) is written only by the process that drives the
  render, atomically, as results arrive; `--resume` trusts a frame only if every format's
  file exists with the size and sha256 the manifest records for this scene.
"""

from __future__ import annotations

import collections
import concurrent.futures
import ctypes
import dataclasses
import errno
import multiprocessing
import os
import re
import signal
import string
import threading
import time
import unicodedata
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from ..display import Group, element_id
from ..errors import InputError, MissingExtra
from ..files import clean_stale_parts, sync_files, write_file
from ..render import FORMATS, PNG_COMPRESSION, PRECISION, decimals_of, to_bytes
from ..scene import frame_passes
from .manifest import MANIFEST_NAME, Manifest, digest

DEFAULT_PATTERN = "frame_{frame:04d}"


class SchedulerAddressError(InputError):
    """A Dask scheduler address that names no reachable kind of scheduler."""


@dataclass(frozen=True)
class FrameResult:
    index: int                      # the frame drawn
    paths: tuple[str, ...]          # one per output key (see output_keys), in that order
    skipped: bool = False
    seconds: float = 0.0
    # (output key, sha256 hex, size in bytes) for each file this frame wrote.
    files: tuple[tuple[str, str, int], ...] = ()
    keys: tuple[str, ...] = ()      # the output key of each path
    number: int | None = None       # the number in the file names (index + start number)
    passes: tuple[str, ...] = ()    # layer ids of the frame's passes, bottom to top


# A file name is at most 255 bytes on the filesystems vecfx writes to (NAME_MAX on Linux
# and macOS, NTFS); the stem leaves room for the longest extension, ".json".
STEM_BYTES = 255 - len(".json")
# The format spec a {frame} field may have: fill and align, sign, zero padding, width,
# grouping and the decimal type, nothing else. Decimal only: every field then writes at
# least one digit, so no frame's stem can be empty, "..", or a name the folder already
# uses (hexadecimal letters can spell "manifest").
_FRAME_SPEC = re.compile(r"(?:(?P<fill>.)?[<>=^])?[-+ ]?0?(?P<width>[0-9]*)[,_]?d?", re.DOTALL)


class PatternError(InputError):
    """A --name pattern that cannot name every frame's files inside the output folder."""


def _refuse(pattern: str, reason: str) -> PatternError:
    return PatternError(f"--name {pattern!r}: {reason}; use literal text and the frame number as {{frame:04d}}, "
                        f"%04d or ####, e.g. shot010_####")


_PRINTF_FIELD = re.compile(r"%(?:%|(0?[1-9][0-9]*)?d)")
_HASHES = re.compile(r"#+")


def format_pattern(pattern: str) -> str:
    """The pattern as a str.format pattern with {frame} fields. The conventions of
    compositing tools are read too: with no braces, printf's %d, %04d (and %% for a
    percent sign); with neither braces nor %, each run of # is a field as wide as the run
    (shot010_#### → shot010_{frame:04d}). PatternError for a % that is no integer field."""
    if "{" in pattern or "}" in pattern:
        return pattern
    if "%" in pattern:
        if "%" in _PRINTF_FIELD.sub("", pattern):
            raise _refuse(pattern, "a % must start %d, %04d or %% (a percent sign)")
        return _PRINTF_FIELD.sub(lambda field: "%" if field.group() == "%%" else f"{{frame:{field.group(1) or ''}d}}",
                                 pattern)
    return _HASHES.sub(lambda run: "{frame:0" + str(len(run.group())) + "d}", pattern)


def _check_name_text(pattern: str, text: str) -> None:
    """Literal text and fill characters of a pattern: no folder separators, NUL or other
    control characters, and encodable as a file name."""
    for separator in {"/", os.sep, os.altsep or "/"}:
        if separator in text:
            raise _refuse(pattern, f"{separator!r} would put frames in another folder")
    control = next((c for c in text if unicodedata.category(c) == "Cc"), None)
    if control is not None:
        raise _refuse(pattern, f"control character {control!r} in a file name")
    try:
        os.fsencode(text)
    except UnicodeEncodeError:
        raise _refuse(pattern, f"{text!r} cannot be written as a file name") from None


def check_pattern(pattern: str, frames: range | None = None) -> str:
    """The name pattern as a str.format pattern (format_pattern), or PatternError (a
    ValueError): literal text and at least one {frame} field with an integer format, whose
    stem fits a file name for every file number of `frames` (default 0 alone)."""
    given, pattern = pattern, format_pattern(pattern)
    try:
        pieces = list(string.Formatter().parse(pattern))
    except ValueError as error:
        raise _refuse(given, str(error)) from None
    fields = 0
    for literal, field, spec, conversion in pieces:
        _check_name_text(given, literal)
        if field is None:
            continue
        if field != "frame" or conversion is not None:
            raise _refuse(given, f"{{{field}{'!' + conversion if conversion else ''}}} is not {{frame}}")
        shape = _FRAME_SPEC.fullmatch(spec or "")
        if shape is None:
            raise _refuse(given, f"{{frame:{spec}}} is not an integer format (fill, align, sign, 0, width, d)")
        _check_name_text(given, shape["fill"] or "")
        if int(shape["width"] or 0) > STEM_BYTES:
            raise _refuse(given, f"width {shape['width']} makes names longer than {STEM_BYTES} bytes")
        fields += 1
    if not fields:
        raise _refuse(given, "it must contain {frame}, or every frame would get the same name")
    frames = range(1) if frames is None else frames
    # A decimal field only grows with the number's magnitude: the longest stem is at one
    # end of the range.
    for index in sorted({frames[0], frames[-1]}) if frames else ():
        if len(os.fsencode(pattern.format(frame=index))) > STEM_BYTES:
            raise _refuse(given, f"file number {index}'s name is longer than {STEM_BYTES} bytes")
    return pattern


def output_keys(formats, passes=()) -> tuple[str, ...]:
    """What a frame writes, one key per file: each format of the composite ("png"), then
    each pass's formats ("rain/png": the file is in the pass's folder)."""
    return tuple(formats) + tuple(f"{layer}/{fmt}" for layer in passes for fmt in formats)


def frame_paths(out: str, pattern: str, number: int, keys) -> tuple[str, ...]:
    """The files of file number `number`, one per output key (a format, or "pass/format")."""
    stem = pattern.format(frame=number)
    return tuple(os.path.join(out, key.rpartition("/")[0], f"{stem}.{key.rpartition('/')[2]}") for key in keys)


def shard_frames(frames: range, shard: tuple[int, int] | None) -> range:
    """Shard I of N (1-based) of `frames`: every N-th frame from the I-th, so N shards
    cover the range exactly once and each gets a similar mix of early and late frames."""
    if shard is None:
        return frames
    number, count = shard
    if not (isinstance(count, int) and isinstance(number, int) and 1 <= number <= count):
        raise InputError(f"shard must be I/N with 1 <= I <= N, got {number}/{count}")
    return frames[number - 1::count]


def _pass_frames(frame, drawn: list, layers: tuple[str, ...]) -> dict[str, object]:
    """The frame's passes (`drawn`, from frame_passes) by layer id for each of `layers`; a
    layer not drawn in this frame (not active) gets an empty one, so every pass is a
    complete sequence."""
    empty = dataclasses.replace(frame, root=Group(frame.root.name, ()), background=None)
    by_layer = dict(drawn)
    return {layer: by_layer.get(layer, empty) for layer in layers}


def _render_one(scene, out: str, pattern: str, keys: tuple[str, ...], index: int, write: tuple[str, ...],
                png_compression: int = PNG_COMPRESSION, number: int | None = None, passes: tuple[str, ...] = (),
                dpi: float | None = None, precision: float = PRECISION, durable: bool = False) -> FrameResult:
    """Build frame `index` and write the output keys in `write` (file number `number`,
    default the index); hash every file it writes. Not `durable`: the driving process
    syncs the files before its manifest lists them, which works on this machine's disks
    (pool workers), not for another machine's writes."""
    number = index if number is None else number
    paths = frame_paths(out, pattern, number, keys)
    began = time.perf_counter()
    frame = scene.frame(index)
    drawn = frame_passes(frame) if passes else []
    frames = {"": frame, **_pass_frames(frame, drawn, passes)}
    files = []
    for key, path in zip(keys, paths):
        if key in write:
            layer, _, fmt = key.rpartition("/")
            data = to_bytes(frames[layer], fmt, png_compression, dpi, precision)
            write_file(path, data, durable=durable)
            files.append((key, digest(data), len(data)))
    return FrameResult(index, paths, seconds=time.perf_counter() - began, files=tuple(files), keys=keys,
                       number=number, passes=tuple(layer for layer, _ in drawn))


# --- process pool ------------------------------------------------------------------------

_WORKER_SCENE = None


def _exit_with_parent(parent: int) -> None:
    """A worker whose parent was killed (SIGKILL gives it no chance to stop the pool) would
    wait forever; it goes too. On Linux the kernel kills it with the parent
    (PR_SET_PDEATHSIG); elsewhere, or if the parent died first, a watcher thread notices.
    Frame files are renamed into place whole, so dying in mid-write only strands a
    temporary file, which the next render deletes."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)        # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass

    def watch():
        while os.getppid() == parent:
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _worker_init(scene, parent: int) -> None:
    global _WORKER_SCENE
    _WORKER_SCENE = scene
    # Ctrl-C reaches the whole process group: only the parent handles it (it stops
    # handing out frames; a worker finishes the frame it is writing).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent(parent)


def _worker_render(arguments) -> FrameResult:
    return _render_one(_WORKER_SCENE, *arguments)


class WorkerDied(RuntimeError):
    """A pool worker process ended without a result (killed, or out of memory)."""


def _worker_died(index: int) -> WorkerDied:
    return WorkerDied(f"a worker process died (it was killed, or ran out of memory) before frame {index} was "
                      f"finished; the frames finished before it are kept: --resume continues")


def _pool_results(scene, jobs, workers: int):
    """Results of `jobs` in order, with a bounded number in flight; cancels the rest on exit.
    WorkerDied if a worker process dies: the pool cannot go on without it."""
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    # A forking pool starts all its processes at once: no more than there are frames.
    pool = concurrent.futures.ProcessPoolExecutor(min(workers, len(jobs)), mp_context=context,
                                                  initializer=_worker_init, initargs=(scene, os.getpid()))
    pending: collections.deque[tuple[int, concurrent.futures.Future]] = collections.deque()
    jobs = iter(jobs)

    def submit_next() -> bool:
        """Hand the pool the next job, if any. A pool broken by a dead worker refuses new
        jobs too (it may break between two results): that is the same death."""
        for job in jobs:
            try:
                pending.append((job[3], pool.submit(_worker_render, job)))
            except BrokenProcessPool:
                raise _worker_died(pending[0][0] if pending else job[3]) from None
            return True
        return False

    try:
        while len(pending) < workers * 4 and submit_next():
            pass
        while pending:
            index, future = pending.popleft()
            try:
                result = future.result()
            except BrokenProcessPool:
                raise _worker_died(index) from None
            submit_next()
            yield result
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


# (out, pattern, keys, index, write, png_compression, number, passes, dpi, precision): `_render_one`'s
# arguments after the scene
_Job = tuple[str, str, tuple[str, ...], int, tuple[str, ...], int, int, tuple[str, ...], float | None, float]


def _dask_render(scene, arguments: _Job) -> FrameResult:
    # A worker on another machine must make its own files durable: the driver's fsync of a
    # shared filesystem's file does not flush another client's writes.
    return _render_one(scene, *arguments, durable=True)


def _check_scheduler(scheduler: str) -> None:
    """MissingExtra without Dask distributed, SchedulerAddressError for an address that
    names no scheduler (a Client would wait out its timeout on it)."""
    try:
        from distributed import comm
    except ImportError:
        raise MissingExtra("--scheduler needs Dask distributed: pip install 'vecfx[dask]'") from None
    try:
        comm.get_address_host_port(scheduler)
    except ValueError as error:
        raise SchedulerAddressError(f"--scheduler {scheduler!r}: {error} (e.g. tcp://10.0.0.5:8786)") from None


def _dask_results(scene, jobs, scheduler: str):
    """Results of `jobs` in order from the Dask cluster at `scheduler` (extra `dask`;
    checked by _check_scheduler)."""
    from distributed import Client

    try:
        client = Client(scheduler, timeout="10s", set_as_default=False)
    except (OSError, TimeoutError) as error:
        raise OSError(errno.ECONNREFUSED, f"cannot reach the Dask scheduler ({error})", scheduler) from None
    futures = []
    try:
        shared = client.scatter(scene, broadcast=True)
        futures = [client.submit(_dask_render, shared, job, pure=False) for job in jobs]
        for future in futures:
            yield future.result()
    finally:
        for future in futures:
            future.cancel()
        client.close()


# --- the render loop -------------------------------------------------------------------

@dataclass(frozen=True)
class FramePlan:
    """A checked render: the frames to write (the shard's share, in order), their formats,
    the file name pattern (str.format), the shard, the Dask scheduler address, the number
    the file names give frame 0, and the layer ids written as passes (none: no passes)."""
    frames: range
    formats: tuple[str, ...]
    pattern: str = DEFAULT_PATTERN
    shard: tuple[int, int] | None = None
    scheduler: str | None = None
    start_number: int = 0
    passes: tuple[str, ...] = ()

    @property
    def keys(self) -> tuple[str, ...]:
        return output_keys(self.formats, self.passes)


_FOLDER_BYTES = 255            # a file name's longest on ext4, APFS and NTFS


def _check_pass_folders(scene) -> tuple[str, ...]:
    """The layer ids, which name the pass folders: none may be a name the composite uses."""
    layers = tuple(element_id(layer.name) for layer in scene.layers)
    for name, layer in zip(layers, scene.layers):
        if name == MANIFEST_NAME or name.lower().endswith(tuple(f".{fmt}" for fmt in FORMATS)):
            raise InputError(f"--passes: layer {layer.name!r} would write its pass into the folder {name!r}, "
                             f"which looks like a file of the render; rename the layer")
        if len(os.fsencode(name)) > _FOLDER_BYTES:
            raise InputError(f"--passes: layer {layer.name!r} gives a folder name of {len(os.fsencode(name))} "
                             f"bytes (file systems take {_FOLDER_BYTES}); shorten the layer's name")
    return layers


def plan_frames(scene, formats=("png", "svg"), frames: range | None = None, pattern: str = DEFAULT_PATTERN,
                shard: tuple[int, int] | None = None, scheduler: str | None = None, start_number: int = 0,
                passes: bool = False) -> FramePlan:
    """The FramePlan of rendering `frames` (default all; with `shard` only its share) of
    `scene`, the file of frame i numbered i + `start_number`; `passes`: also every layer
    as a transparent sequence in a folder named by its id. Raises an InputError
    (PatternError, SchedulerAddressError, MissingExtra, ...) before anything is written."""
    formats = tuple(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise InputError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    if isinstance(start_number, bool) or not isinstance(start_number, int) or start_number < 0:
        raise InputError(f"--start-number must be a whole number >= 0, got {start_number!r}")
    frames = shard_frames(range(scene.frames) if frames is None else frames, shard)
    pattern = check_pattern(pattern, range(frames.start + start_number, frames.stop + start_number, frames.step))
    if scheduler:
        _check_scheduler(scheduler)
    layers = _check_pass_folders(scene) if passes else ()
    return FramePlan(frames, formats, pattern, shard, scheduler, start_number, layers)


def render_frames(scene, out, formats=("png", "svg"), frames: range | None = None, workers: int = 1,
                  resume: bool = False, pattern: str = DEFAULT_PATTERN, shard: tuple[int, int] | None = None,
                  scheduler: str | None = None, png_compression: int = PNG_COMPRESSION, start_number: int = 0,
                  passes: bool = False, dpi: float | None = None, precision: float = PRECISION):
    """Render `frames` (default all; with `shard` only its share) of `scene` into folder `out`,
    yielding FrameResults in frame order, keeping `out/manifest.json` up to date.

    `resume`: frames whose files match the manifest are skipped (skipped=True). A folder
    holding another scene's render (different scene hash or vecfx version) raises
    ManifestMismatch rather than mixing two renders. `scheduler`: a Dask scheduler
    address; the folder must be on a filesystem the Dask workers share.
    `png_compression`: zlib level 0-9 for PNG files; `dpi`: PDF pages' pixels per inch;
    `precision`: the grid in pixels of SVG path data and JSON points (one of
    vecfx.render.PRECISIONS). `pattern`, `start_number` and `passes` as in plan_frames.
    """
    plan = plan_frames(scene, formats, frames, pattern, shard, scheduler, start_number, passes)
    yield from write_frames(scene, out, plan, workers, resume, png_compression, dpi, precision)


def write_frames(scene, out, plan: FramePlan, workers: int = 1, resume: bool = False,
                 png_compression: int = PNG_COMPRESSION, dpi: float | None = None, precision: float = PRECISION):
    """Render the frames of `plan` (from plan_frames) into folder `out`, as render_frames."""
    try:
        decimals_of(precision)              # refused before anything is written
    except ValueError as error:
        raise InputError(str(error)) from None
    keys, pattern, shard, scheduler = plan.keys, plan.pattern, plan.shard, plan.scheduler
    out = os.path.abspath(os.fspath(out))
    for folder in (out, *(os.path.join(out, layer) for layer in plan.passes)):
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as error:
            raise OSError(error.errno, error.strerror, folder) from None
        clean_stale_parts(folder)
    if plan.passes:      # the new folders' entries reach the disk before any file in them is listed
        sync_files([os.path.join(out, layer) for layer in plan.passes])
    manifest = Manifest.open(out, scene, resume, shared=shard is not None, start_number=plan.start_number)
    todo = []
    for index in plan.frames:
        paths = frame_paths(out, pattern, index + plan.start_number, keys)
        write = keys
        if resume:
            write = tuple(key for key, path in zip(keys, paths) if not manifest.matches(index, key, path))
        todo.append((index, paths, write))
    jobs = [(out, pattern, keys, index, write, png_compression, index + plan.start_number, plan.passes, dpi,
             precision) for index, _, write in todo if write]
    if scheduler:
        results = _dask_results(scene, jobs, scheduler)
    elif workers > 1 and len(jobs) > 1:
        results = _pool_results(scene, jobs, workers)
    else:
        results = (_render_one(scene, *job) for job in jobs)
    completed = False
    try:
        for index, paths, write in todo:
            if not write:
                yield FrameResult(index, paths, skipped=True, keys=keys, number=index + plan.start_number)
                continue
            result = next(results)
            manifest.record(result)
            yield result
        completed = True
    finally:
        results.close()
        manifest.save(strict=completed)


__all__ = ["DEFAULT_PATTERN", "FramePlan", "FrameResult", "MissingExtra", "PatternError", "STEM_BYTES",
           "SchedulerAddressError", "WorkerDied", "check_pattern", "clean_stale_parts", "format_pattern", "frame_paths",
           "output_keys", "plan_frames", "render_frames", "shard_frames", "sync_files", "write_file", "write_frames"]
