"""`DIR/manifest.json`: which scene a folder of frames belongs to, and each file's sha256.

    {"vecfx_manifest": 1, "vecfx": "0.1.0",
     "scene": {"name": "river", "hash": "sha256:…", "width": 500, "height": 400, "fps": 24.0, "frames": 48},
     "start_number": 1001, "passes": ["street", "rain"],
     "frames": {"0": {"png": {"file": "frame_1001.png", "number": 1001, "sha256": "…", "bytes": 51234},
                      "rain/png": {"file": "rain/frame_1001.png", "number": 1001, …}, "svg": {…}}, …}}

Frames are keyed by the frame drawn; "number" is the number in the file's name (the
frame plus `start_number`), "file" its path inside the folder. A render with passes
writes each layer's files in the folder named by its layer id and keys them
"<layer id>/<format>"; "passes" lists those ids bottom to top, the order to lay them
over the background in.

The scene hash is the sha256 of a canonical JSON serialisation of everything a frame is
made from: size (and output size), fps, frame count, seed, background, camera, environment and the layers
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
    definition = {
        "width": scene.width, "height": scene.height, "fps": scene.fps, "frames": scene.frames,
        "seed": scene.seed, "background": canonical(scene.background),
        "camera": canonical(scene.camera), "environment": canonical(scene.environment),
        "layers": [{"effect": layer.effect, "name": layer.name, "start": layer.start, "end": layer.end,
                    "debug": layer.debug, "params": canonical(dict(layer.params))} for layer in scene.layers],
    }
    # Frames written at another size (Scene.set_output_size) are other pixels; the key is
    # left out otherwise, so the hash of a scene at its own size stays what it was.
    if scene.output != (scene.width, scene.height, None):
        definition["output"] = canonical(scene.output)
    return definition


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


def _pass_order(data: dict) -> list[str]:
    """The pass order a manifest read from disk records (none if of the wrong shape)."""
    order = data.get("passes")
    return list(order) if isinstance(order, list) and all(isinstance(layer, str) for layer in order) else []


def merged_order(order: list[str], frame: tuple[str, ...] | list[str]) -> list[str]:
    """`order` with the layers of one frame's order it lacks, each inserted after the layer
    it follows in that frame (the first before the next one known): layers absent from
    some frames (not active) still find their place."""
    merged = list(order)
    for position, layer in enumerate(frame):
        if layer in merged:
            continue
        if position:
            merged.insert(merged.index(frame[position - 1]) + 1, layer)
        else:
            known = [merged.index(later) for later in frame[1:] if later in merged]
            merged.insert(min(known) if known else len(merged), layer)
    return merged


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
        self.unsynced: list[tuple[str, str, str]] = []   # (index, output key, path) written since the last save
        self.dropped: set[tuple[str, str]] = set()        # entries whose file failed to reach the disk
        self.changed = False            # since the last save: nothing new, no write (a read-only folder)
        self.saved_at: float | None = None
        self.passes: list[str] = []     # layer ids of the passes, bottom to top

    def file_name(self, path: str) -> str:
        """A file's name in the manifest: its path inside the folder, '/' between parts."""
        return os.path.relpath(path, self.out).replace(os.sep, "/")

    @classmethod
    def open(cls, out: str, scene, resume: bool, shared: bool = False, start_number: int = 0) -> Manifest:
        header: dict[str, Any] = {"vecfx_manifest": 1, "vecfx": __version__,
                  "scene": {"name": scene.name, "hash": scene_hash(scene), "width": scene.width,
                            "height": scene.height, "fps": scene.fps, "frames": scene.frames},
                  "start_number": start_number}
        check_manifest_path(out)
        existing = _read(os.path.join(out, MANIFEST_NAME))
        if existing is not None and cls._same(existing, header):
            manifest = cls(out, header, existing["frames"], shared)
            manifest.passes = _pass_order(existing)
            return manifest
        if existing is not None and resume and existing.get("start_number", 0) != start_number:
            raise ManifestMismatch(
                f"--resume: {out} holds files numbered from --start-number {existing.get('start_number', 0)}, "
                f"not {start_number}; give the same --start-number, or render into a new --out")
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
            existing.get("scene", {}).get("hash") == header["scene"]["hash"] and \
            existing.get("start_number", 0) == header["start_number"]

    def matches(self, index: int, key: str, path: str) -> bool:
        """Whether the file of output `key` (a format, or "pass/format") of frame `index` is
        at `path` as listed."""
        entry = self.frames.get(str(index), {}).get(key)
        return isinstance(entry, dict) and entry.get("file") == self.file_name(path) and \
            file_matches(path, entry.get("sha256", ""), entry.get("bytes", -1))

    def record(self, result) -> None:
        paths = dict(zip(result.keys, result.paths))
        entries = {key: {"file": self.file_name(paths[key]), "number": result.number, "sha256": sha, "bytes": size}
                   for key, sha, size in result.files}
        self.frames.setdefault(str(result.index), {}).update(entries)
        self.recorded.setdefault(str(result.index), {}).update(entries)
        self.unsynced += [(str(result.index), key, paths[key]) for key in entries]
        self.passes = merged_order(self.passes, result.passes)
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
            self.passes = merged_order(_pass_order(disk), self.passes)
        for index, fmt in self.dropped:      # the disk may list the file's previous contents
            self.frames.get(index, {}).pop(fmt, None)
        frames = {key: dict(sorted(self.frames[key].items())) for key in sorted(self.frames, key=int)
                  if self.frames[key]}
        passes = {"passes": self.passes} if self.passes else {}
        text = json.dumps({**self.header, **passes, "frames": frames}, indent=1)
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
