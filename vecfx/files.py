"""Atomic file writes shared by every writer of vecfx (frames, manifests, sheets, single
frames): a file is absent, the old file, or complete, however the writing process stops.

Files are written under a temporary name `.vecfx-PID@HOST~....part` in the target's
folder, locked (flock) from before the first byte until the rename, so a later render
can tell a dead writer's leftover from a file being written now (the kernel drops a
lock when its process dies; the name tells a dead process of this machine). Renders
skip the fsync per frame file and flush them in batches (`sync_files`) before their
manifest lists them.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import socket
import tempfile
import time

_STALE_SECONDS = 3600.0

_TEMP_PREFIX, _TEMP_SUFFIX = ".vecfx-", ".part"
# Temporary names carry their writer, PID@HOST~, so a dead local writer's leftover can be
# told from a live writer's (shards on other machines share folders; their PIDs mean
# nothing here).
_HOST = re.sub(r"[^A-Za-z0-9.-]", "_", socket.gethostname()) or "host"


def _temporary_prefix() -> str:
    """The start of this process's temporary file names (the random part and
    _TEMP_SUFFIX follow)."""
    return f"{_TEMP_PREFIX}{os.getpid()}@{_HOST}~"


def _lock(handle: int, wait: bool) -> bool:
    """An exclusive advisory lock on an open file; False if another process holds it.
    Filesystems without locks (old NFS) count as locked: only age then marks a file stale."""
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        return True
    except OSError:
        return False


@contextlib.contextmanager
def atomic_path(path: str, durable: bool = True):
    """A temporary file beside `path`, (name, open binary stream), renamed over `path`
    when the block ends without an error and deleted otherwise; OSError names `path`.

    The file is locked (flock) from before its first byte until it has been renamed, so
    a later render can tell a dead writer's leftover (unlocked, not empty) from a file
    being written now: the kernel drops a lock when its process dies. `durable`: fsync
    before the rename. Frame files skip it (`sync_files` flushes them in a batch before
    the manifest lists them): one fsync per file cost renders up to 40%.
    """
    folder = os.path.dirname(os.path.abspath(path))
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=_temporary_prefix(), suffix=_TEMP_SUFFIX, dir=folder)
        with os.fdopen(handle, "wb") as stream:
            _lock(stream.fileno(), wait=True)
            yield temporary, stream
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


def write_file(path: str, data: bytes, durable: bool = True) -> None:
    """Write `data` so that `path` is absent, the old file, or complete (see atomic_path)."""
    with atomic_path(path, durable) as (_, stream):
        stream.write(data)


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
