"""A scene's frames baked into a Lottie animation (vecfx.render.lottie),
streamed to the file a frame at a time."""

from __future__ import annotations

from ..files import atomic_path
from ..render.lottie import document_chunks


def write_lottie(scene, path: str, frames: range | None = None) -> int:
    """Write the Lottie animation of `frames` of `scene` (default all) to `path`
    atomically; the number of bytes written."""
    frames = range(scene.frames) if frames is None else frames
    written = 0
    with atomic_path(path) as (_, stream):
        for chunk in document_chunks(lambda position: scene.frame(frames[position]), len(frames), scene.fps,
                                     scene.name):
            written += stream.write(chunk)
    return written
