"""A scene's frames baked into a Lottie animation (vecfx.render.lottie),
streamed to the file a frame at a time."""

from __future__ import annotations

from collections.abc import Callable

from ..files import atomic_path
from ..render.lottie import document_chunks


def write_lottie(scene, path: str, frames: range | None = None,
                 on_frame: Callable[[int], object] | None = None) -> int:
    """Write the Lottie animation of `frames` of `scene` (default all) to `path`
    atomically; the number of bytes written. `on_frame(index)` is called as each frame
    is drawn (a progress bar)."""
    frames = range(scene.frames) if frames is None else frames

    def frame(position: int):
        drawn = scene.frame(frames[position])
        if on_frame is not None:
            on_frame(drawn.index)
        return drawn

    written = 0
    with atomic_path(path) as (_, stream):
        for chunk in document_chunks(frame, len(frames), scene.fps, scene.name):
            written += stream.write(chunk)
    return written
