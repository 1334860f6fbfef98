"""Frame sequences: file naming, atomic writes, resume and process-parallel rendering.

Frames are pure functions of (scene, t), so workers receive the scene once and frame
indices after that; results come back in frame order whatever the worker count, and the
bytes are the same as a serial render.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import time
from dataclasses import dataclass

from ..render import FORMATS, to_bytes, write_atomic

DEFAULT_PATTERN = "frame_{frame:04d}"


@dataclass(frozen=True)
class FrameResult:
    index: int
    paths: tuple[str, ...]
    skipped: bool = False
    seconds: float = 0.0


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


def _render_one(scene, out: str, pattern: str, formats: tuple[str, ...], index: int, resume: bool) -> FrameResult:
    paths = frame_paths(out, pattern, index, formats)
    if resume and all(os.path.exists(path) for path in paths):
        return FrameResult(index, paths, skipped=True)
    began = time.perf_counter()
    frame = scene.frame(index)
    for fmt, path in zip(formats, paths):
        if resume and os.path.exists(path):
            continue
        write_atomic(path, to_bytes(frame, fmt))
    return FrameResult(index, paths, seconds=time.perf_counter() - began)


_WORKER_SCENE = None


def _worker_init(scene) -> None:
    global _WORKER_SCENE
    _WORKER_SCENE = scene


def _worker_render(arguments) -> FrameResult:
    return _render_one(_WORKER_SCENE, *arguments)


def render_frames(scene, out, formats=("png", "svg"), frames: range | None = None, workers: int = 1,
                  resume: bool = False, pattern: str = DEFAULT_PATTERN):
    """Render `frames` (default all) of `scene` into folder `out`; yields FrameResults in order."""
    formats = tuple(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    check_pattern(pattern)
    frames = range(scene.frames) if frames is None else frames
    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    if workers <= 1 or len(frames) <= 1:
        for index in frames:
            yield _render_one(scene, out, pattern, formats, index, resume)
        return
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=_worker_init,
                                                initargs=(scene,)) as pool:
        jobs = [(out, pattern, formats, index, resume) for index in frames]
        yield from pool.map(_worker_render, jobs, chunksize=max(1, len(jobs) // (workers * 8)))
