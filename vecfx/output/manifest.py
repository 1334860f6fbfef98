"""`DIR/manifest.json`: which scene a folder of frames belongs to, and each file's sha256.

    {"vecfx_manifest": 1, "vecfx": "0.1.0",
     "scene": {"name": "river", "hash": "sha256:…", "width": 500, "height": 400, "fps": 24.0, "frames": 48},
     "frames": {"0": {"png": {"file": "frame_0000.png", "sha256": "…", "bytes": 51234}, "svg": {…}}, …}}

The scene hash is the sha256 of a canonical JSON serialisation of everything a frame is
made from: size, fps, frame count, seed, background, camera, environment and the layers
(effect, name, start, end, debug, validated parameters including keyframe tracks). Keys
are sorted, floats are written in Python's shortest round-trip form, tuples and arrays
become lists, dataclasses (colours, tracks) become their type name plus fields. The
scene name is left out: renaming a shot changes no pixel.

Policy: `--resume` into a folder whose manifest names another scene hash or another
vecfx version is refused (ManifestMismatch, exit 2) — mixing frames of two definitions
is never what a production wants, and re-rendering silently could destroy a finished
render. Without `--resume` the new render starts a new manifest.

The manifest is written only by the process driving the render (never by pool or Dask
workers), atomically (temporary file, fsync, rename) and merged with what is on disk,
after the frame files it newly lists have been flushed to the disk (`sync_files`);
a shard (`--shard I/N`) also takes an advisory lock on the manifest file itself around
that, so shards rendering into one shared folder at the same time keep each other's
entries, and no lock file is left beside the frames. Two renders without --shard into
one folder at once are not supported. It is saved after the first frame, then at most
once a second, and not at all when nothing changed (`--resume` of a complete render
writes nothing, so it can check a read-only folder). A manifest of the wrong shape
counts as missing; entries of the wrong shape count as frames not rendered.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import errno
import fcntl
import hashlib
import json
import os
import re
import stat
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..files import sync_files, write_file

MANIFEST_NAME = "manifest.json"
# After the first frame the manifest is saved at most this often: each save syncs the
# frame files written since the last one, which costs a render more when done per frame.
_SAVE_EVERY_SECONDS = 1.0


class ManifestMismatch(InputError):
    """The folder holds a render of a different scene or vecfx version."""


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_matches(path: str, sha256: str, size: int) -> bool:
    """True when `path` exists with exactly this size and sha256."""
    try:
        if os.path.getsize(path) != size:
            return False
        hasher = hashlib.sha256()
        with open(path, "rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                hasher.update(block)
        return hasher.hexdigest() == sha256
    except OSError:
        return False


def canonical(value):
    """A JSON-ready form of a scene value that is equal exactly when the values are."""
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value
    if isinstance(value, np.generic):
        return canonical(value.item())
    if isinstance(value, np.ndarray):
        return {"array": str(value.dtype), "data": canonical(value.tolist())}
    if isinstance(value, enum.Enum):
        return {"enum": type(value).__qualname__, "name": value.name}
    if isinstance(value, Mapping):
        return {str(key): canonical(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [canonical(item) for item in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return {"type": type(value).__qualname__, **fields}
    return {"repr": f"{type(value).__qualname__}:{value!r}"}


def scene_definition(scene) -> dict:
    return {
        "width": scene.width, "height": scene.height, "fps": scene.fps, "frames": scene.frames,
        "seed": scene.seed, "background": canonical(scene.background),
        "camera": canonical(scene.camera), "environment": canonical(scene.environment),
        "layers": [{"effect": layer.effect, "name": layer.name, "start": layer.start, "end": layer.end,
                    "debug": layer.debug, "params": canonical(dict(layer.params))} for layer in scene.layers],
    }


def scene_hash(scene) -> str:
    text = json.dumps(scene_definition(scene), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return "sha256:" + digest(text.encode("utf-8"))


def _read(path: str) -> dict | None:
    """The manifest at `path` as far as it can be trusted: None when it is missing,
    unreadable or its header has the wrong shape (a fresh render replaces it); frame
    entries of the wrong shape are left out, so `--resume` renders those frames again."""
    try:
        # Not through a link, and a planted pipe must not block the render.
        with open(os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK), "rb") as stream:
            if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                return None
            data = json.load(stream)
    except (OSError, ValueError, RecursionError):
        return None
    if not (isinstance(data, dict) and isinstance(data.get("vecfx"), str) and isinstance(data.get("scene"), dict)
            and isinstance(data["scene"].get("hash"), str) and isinstance(data.get("frames"), dict)):
        return None
    frames = {}
    for index, entries in data["frames"].items():
        trusted = {fmt: entry for fmt, entry in entries.items() if _is_entry(entry)} \
            if _FRAME_KEY.fullmatch(index) and isinstance(entries, dict) else {}
        if trusted:
            frames[index] = trusted
    return {**data, "frames": frames}


_FRAME_KEY = re.compile(r"0|[1-9][0-9]*")      # str(index), the only spelling looked up


def _is_entry(entry) -> bool:
    return isinstance(entry, dict) and isinstance(entry.get("file"), str) and \
        isinstance(entry.get("sha256"), str) and type(entry.get("bytes")) is int and entry["bytes"] >= 0


@contextlib.contextmanager
def _locked(path: str):
    """Hold an exclusive lock on the manifest file itself, for shards sharing a folder, so
    no lock file is left beside the frames. Every save renames a new file over the
    manifest, so a waiter can wake holding the lock of a file that is no longer the
    manifest: it checks and tries again. A symbolic link is refused, not followed."""
    while True:
        try:
            handle = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o644)
        except OSError as error:
            if error.errno == errno.ELOOP:
                raise _not_regular(path) from None
            raise
        try:
            if _lock_current(handle, path):
                yield
                return
        finally:
            os.close(handle)


def _not_regular(path: str) -> OSError:
    return OSError(errno.EEXIST, "not a regular file (a link, folder or pipe?): vecfx writes its manifest "
                   "only as a regular file; remove it", path)


def check_manifest_path(out: str) -> None:
    """OSError unless `out/manifest.json` is absent or a regular file: vecfx follows no
    planted link out of the folder."""
    try:
        mode = os.lstat(os.path.join(out, MANIFEST_NAME)).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        raise _not_regular(os.path.join(out, MANIFEST_NAME))


def _lock_current(handle: int, path: str) -> bool:
    """Lock `handle`; whether it is still the file at `path` (a network filesystem may
    report a replaced file as stale)."""
    try:
        fcntl.flock(handle, fcntl.LOCK_EX)
        held, current = os.fstat(handle), os.stat(path, follow_symlinks=False)
    except OSError as error:
        if error.errno in (errno.ENOENT, errno.ESTALE):
            return False
        raise
    return (held.st_dev, held.st_ino) == (current.st_dev, current.st_ino)


class Manifest:
    """The manifest of one render in progress (held by the driving process only)."""

    def __init__(self, out: str, header: dict, frames: dict, shared: bool = False):
        self.out = out
        self.shared = shared            # other processes (shards) may update it too
        self.path = os.path.join(out, MANIFEST_NAME)
        self.header = header
        self.frames = frames            # "index" -> {format: {"file", "sha256", "bytes"}}
        self.recorded: dict[str, dict] = {}
        self.unsynced: list[tuple[str, str, str]] = []   # (index, format, path) written since the last save
        self.dropped: set[tuple[str, str]] = set()        # entries whose file failed to reach the disk
        self.changed = False            # since the last save: nothing new, no write (a read-only folder)
        self.saved_at: float | None = None

    @classmethod
    def open(cls, out: str, scene, resume: bool, shared: bool = False) -> Manifest:
        header: dict[str, Any] = {"vecfx_manifest": 1, "vecfx": __version__,
                  "scene": {"name": scene.name, "hash": scene_hash(scene), "width": scene.width,
                            "height": scene.height, "fps": scene.fps, "frames": scene.frames}}
        check_manifest_path(out)
        existing = _read(os.path.join(out, MANIFEST_NAME))
        if existing is not None and cls._same(existing, header):
            return cls(out, header, existing["frames"], shared)
        if existing is not None and resume:
            theirs = existing["scene"]
            raise ManifestMismatch(
                f"--resume: {out} holds a render of another scene or version "
                f"({theirs.get('name')!r}, {theirs.get('hash')}, vecfx {existing.get('vecfx')}; this is "
                f"{scene.name!r}, {header['scene']['hash']}, vecfx {__version__}); render into a new --out, "
                f"or drop --resume to render this scene over it")
        return cls(out, header, {}, shared)

    @staticmethod
    def _same(existing: dict, header: dict) -> bool:
        return existing.get("vecfx") == header["vecfx"] and \
            existing.get("scene", {}).get("hash") == header["scene"]["hash"]

    def matches(self, index: int, fmt: str, path: str) -> bool:
        entry = self.frames.get(str(index), {}).get(fmt)
        return isinstance(entry, dict) and entry.get("file") == os.path.basename(path) and \
            file_matches(path, entry.get("sha256", ""), entry.get("bytes", -1))

    def record(self, result) -> None:
        names = {path.rsplit(".", 1)[1]: os.path.basename(path) for path in result.paths}
        entries = {fmt: {"file": names[fmt], "sha256": sha, "bytes": size} for fmt, sha, size in result.files}
        self.frames.setdefault(str(result.index), {}).update(entries)
        self.recorded.setdefault(str(result.index), {}).update(entries)
        self.unsynced += [(str(result.index), path.rsplit(".", 1)[1], path) for path in result.paths
                          if path.rsplit(".", 1)[1] in entries]
        self.changed = True
        # The first frame is saved at once: a render stopped early keeps what it finished.
        if self.saved_at is None or time.monotonic() - self.saved_at >= _SAVE_EVERY_SECONDS:
            self.save(strict=True)

    def _sync(self) -> None:
        """Flush the frame files recorded since the last save. If that fails, their entries
        are dropped for good (a retried fsync can report success for lost data)."""
        pending, self.unsynced = self.unsynced, []
        try:
            sync_files([path for _, _, path in pending])
        except OSError:
            for index, fmt, _ in pending:
                for table in (self.frames, self.recorded):
                    table.get(index, {}).pop(fmt, None)
                self.dropped.add((index, fmt))
            raise

    def _merge_and_write(self) -> None:
        disk = _read(self.path)
        if disk is not None and self._same(disk, self.header):
            for index, entries in disk["frames"].items():
                self.frames[index] = {**entries, **self.frames.get(index, {}), **self.recorded.get(index, {})}
        for index, fmt in self.dropped:      # the disk may list the file's previous contents
            self.frames.get(index, {}).pop(fmt, None)
        frames = {key: dict(sorted(self.frames[key].items())) for key in sorted(self.frames, key=int)
                  if self.frames[key]}
        text = json.dumps({**self.header, "frames": frames}, indent=1)
        write_file(self.path, (text + "\n").encode("utf-8"))

    def save(self, strict: bool) -> None:
        """Merge with the manifest on disk (other shards) and replace it atomically, if
        anything changed since the last save. Not strict (on the way out of a failure): a
        failing write is left unreported, as the old manifest stays intact and the
        original error matters more."""
        if not self.changed:
            return
        try:
            self._sync()                      # before the shards' lock: fsyncs take long
            if self.shared:
                with _locked(self.path):
                    self._merge_and_write()
            else:
                self._merge_and_write()
            self.changed = False
        except OSError:
            if strict:
                raise
        self.saved_at = time.monotonic()
