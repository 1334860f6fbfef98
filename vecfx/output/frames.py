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
import errno
import multiprocessing
import os
import signal
import threading
import time
from dataclasses import dataclass

from ..files import clean_stale_parts, sync_files, write_file
from ..render import FORMATS, PNG_COMPRESSION, to_bytes
from .manifest import Manifest, digest

DEFAULT_PATTERN = "frame_{frame:04d}"


class MissingExtra(ImportError):
    """An optional extra (Dask, video) is not installed; the message says how to install it."""


@dataclass(frozen=True)
class FrameResult:
    index: int
    paths: tuple[str, ...]
    skipped: bool = False
    seconds: float = 0.0
    # (format, sha256 hex, size in bytes) for each file this frame has on disk.
    files: tuple[tuple[str, str, int], ...] = ()


def check_pattern(pattern: str) -> str:
    """The name pattern, or ValueError: it must name the frame and nothing else."""
    try:
        first, second = pattern.format(frame=1), pattern.format(frame=2)
    except (KeyError, IndexError, ValueError) as error:
        raise ValueError(f"--name {pattern!r} must use only {{frame}} (e.g. shot010_{{frame:04d}}): {error}") from None
    if first == second or "/" in first or first in ("", ".", ".."):
        raise ValueError(f"--name {pattern!r} must contain {{frame}} and no '/'")
    return pattern


def frame_paths(out: str, pattern: str, index: int, formats) -> tuple[str, ...]:
    stem = pattern.format(frame=index)
    return tuple(os.path.join(out, f"{stem}.{fmt}") for fmt in formats)


def shard_frames(frames: range, shard: tuple[int, int] | None) -> range:
    """Shard I of N (1-based) of `frames`: every N-th frame from the I-th, so N shards
    cover the range exactly once and each gets a similar mix of early and late frames."""
    if shard is None:
        return frames
    number, count = shard
    if not (isinstance(count, int) and isinstance(number, int) and 1 <= number <= count):
        raise ValueError(f"shard must be I/N with 1 <= I <= N, got {number}/{count}")
    return frames[number - 1::count]


def _render_one(scene, out: str, pattern: str, formats: tuple[str, ...], index: int,
                write: tuple[str, ...], png_compression: int = PNG_COMPRESSION, durable: bool = False) -> FrameResult:
    """Build frame `index` and write the formats in `write`; hash every file it writes.
    Not `durable`: the driving process syncs the files before its manifest lists them,
    which works on this machine's disks (pool workers), not for another machine's writes."""
    paths = frame_paths(out, pattern, index, formats)
    began = time.perf_counter()
    frame = scene.frame(index)
    files = []
    for fmt, path in zip(formats, paths):
        if fmt in write:
            data = to_bytes(frame, fmt, png_compression)
            write_file(path, data, durable=durable)
            files.append((fmt, digest(data), len(data)))
    return FrameResult(index, paths, seconds=time.perf_counter() - began, files=tuple(files))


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


def _pool_results(scene, jobs, workers: int):
    """Results of `jobs` in order, with a bounded number in flight; cancels the rest on exit."""
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=_worker_init,
                                                  initargs=(scene, os.getpid()))
    pending = collections.deque()
    jobs = iter(jobs)
    try:
        for job in jobs:
            pending.append(pool.submit(_worker_render, job))
            if len(pending) >= workers * 4:
                break
        while pending:
            result = pending.popleft().result()
            for job in jobs:
                pending.append(pool.submit(_worker_render, job))
                break
            yield result
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask_render(scene, arguments) -> FrameResult:
    # A worker on another machine must make its own files durable: the driver's fsync of a
    # shared filesystem's file does not flush another client's writes.
    return _render_one(scene, *arguments, durable=True)


def _dask_results(scene, jobs, scheduler: str):
    """Results of `jobs` in order from the Dask cluster at `scheduler` (extra `dask`)."""
    try:
        from distributed import Client
    except ImportError:
        raise MissingExtra("--scheduler needs Dask distributed: pip install 'vecfx[dask]'") from None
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

def render_frames(scene, out, formats=("png", "svg"), frames: range | None = None, workers: int = 1,
                  resume: bool = False, pattern: str = DEFAULT_PATTERN, shard: tuple[int, int] | None = None,
                  scheduler: str | None = None, png_compression: int = PNG_COMPRESSION):
    """Render `frames` (default all; with `shard` only its share) of `scene` into folder `out`,
    yielding FrameResults in frame order, keeping `out/manifest.json` up to date.

    `resume`: frames whose files match the manifest are skipped (skipped=True). A folder
    holding another scene's render (different scene hash or vecfx version) raises
    ManifestMismatch rather than mixing two renders. `scheduler`: a Dask scheduler
    address; the folder must be on a filesystem the Dask workers share.
    `png_compression`: zlib level 0-9 for PNG files.
    """
    formats = tuple(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    check_pattern(pattern)
    frames = shard_frames(range(scene.frames) if frames is None else frames, shard)
    out = os.path.abspath(os.fspath(out))
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as error:
        raise OSError(error.errno, error.strerror, out) from None
    clean_stale_parts(out)
    manifest = Manifest.open(out, scene, resume, shared=shard is not None)
    todo = []
    for index in frames:
        paths = frame_paths(out, pattern, index, formats)
        write = formats
        if resume:
            write = tuple(fmt for fmt, path in zip(formats, paths) if not manifest.matches(index, fmt, path))
        todo.append((index, paths, write))
    jobs = [(out, pattern, formats, index, write, png_compression) for index, _, write in todo if write]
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
                yield FrameResult(index, paths, skipped=True)
                continue
            result = next(results)
            manifest.record(result)
            yield result
        completed = True
    finally:
        results.close()
        manifest.save(strict=completed)


__all__ = ["DEFAULT_PATTERN", "FrameResult", "MissingExtra", "check_pattern", "clean_stale_parts",
           "frame_paths", "render_frames", "shard_frames", "sync_files", "write_file"]
