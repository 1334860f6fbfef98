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
import fcntl
import multiprocessing
import os
import re
import signal
import socket
import tempfile
import threading
import time
from dataclasses import dataclass

from ..render import FORMATS, PNG_COMPRESSION, to_bytes
from .manifest import Manifest, digest

DEFAULT_PATTERN = "frame_{frame:04d}"
_STALE_SECONDS = 3600.0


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


# --- writing files -----------------------------------------------------------------------

_TEMP_PREFIX, _TEMP_SUFFIX = ".vecfx-", ".part"
# Temporary names carry their writer, PID@HOST~, so a dead local writer's leftover can be
# told from a live writer's (shards on other machines share folders; their PIDs mean
# nothing here).
_HOST = re.sub(r"[^A-Za-z0-9.-]", "_", socket.gethostname()) or "host"


def _lock(handle: int, wait: bool) -> bool:
    """An exclusive advisory lock on an open file; False if another process holds it.
    Filesystems without locks (old NFS) count as locked: only age then marks a file stale."""
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        return True
    except OSError:
        return False


def write_file(path: str, data: bytes, durable: bool = True) -> None:
    """Write `data` so that `path` is absent, the old file, or complete; OSError names `path`.

    The temporary file is locked (flock) from before its first byte until it has been
    renamed, so a later render can tell a dead writer's leftover (unlocked, not empty)
    from a file being written now: the kernel drops a lock when its process dies.
    `durable`: fsync before the rename. Frame files skip it (`sync_files` flushes them in
    a batch before the manifest lists them): one fsync per file cost renders up to 40%.
    """
    folder = os.path.dirname(os.path.abspath(path))
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=f"{_TEMP_PREFIX}{os.getpid()}@{_HOST}~", suffix=_TEMP_SUFFIX,
                                             dir=folder)
        with os.fdopen(handle, "wb") as stream:
            _lock(stream.fileno(), wait=True)
            stream.write(data)
            stream.flush()
            if durable:
                os.fsync(stream.fileno())
            os.chmod(temporary, 0o644)
            os.replace(temporary, path)
            temporary = None
    except OSError as error:
        # Say which output failed, not which temporary name.
        raise OSError(error.errno, error.strerror or str(error), path) from None
    finally:
        if temporary is not None and os.path.exists(temporary):
            os.unlink(temporary)


def sync_files(paths) -> None:
    """Flush files written without fsync to the disk, then their folders' entries (the
    renames); OSError names the file or folder."""
    for path in paths:
        _fsync_path(path)
    for folder in sorted({os.path.dirname(os.path.abspath(path)) for path in paths}):
        _fsync_path(folder)


def _fsync_path(path: str) -> None:
    try:
        handle = os.open(path, os.O_RDONLY)
        try:
            os.fsync(handle)
        finally:
            os.close(handle)
    except OSError as error:
        raise OSError(error.errno, error.strerror or str(error), path) from None


def _writer_alive(name: str) -> bool:
    """Whether the process that created temporary file `name` (.vecfx-PID@HOST~....part)
    may still run: False only for a process of this machine that is gone."""
    writer, marked, _ = name[len(_TEMP_PREFIX):].partition("~")
    pid, _, host = writer.partition("@")
    if not marked or host != _HOST or not pid.isdigit():
        return True
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True                   # alive, another user's
    return True


def clean_stale_parts(out: str) -> int:
    """Delete temporary files whose writer is gone; the number deleted.

    Stale: nobody holds its lock and it has data (a writer locks before writing), or its
    writer process (named in the file name) is gone (a kill between creating the file and
    locking it leaves it empty), or it is older than an hour (a filesystem without locks)."""
    removed = 0
    for name in os.listdir(out):
        if not (name.startswith(_TEMP_PREFIX) and name.endswith(_TEMP_SUFFIX)):
            continue
        path = os.path.join(out, name)
        try:
            with open(path, "rb") as stream:
                info = os.fstat(stream.fileno())
                unlocked = _lock(stream.fileno(), wait=False)
                if ((unlocked and (info.st_size > 0 or not _writer_alive(name)))
                        or time.time() - info.st_mtime > _STALE_SECONDS):
                    os.unlink(path)
                    removed += 1
        except FileNotFoundError:
            pass      # its writer finished or another cleaner got there first
    return removed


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
