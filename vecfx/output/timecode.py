"""Frame timecodes for the labels of sheets and flipbooks."""

from __future__ import annotations


def timecode(index: int, fps: float) -> str:
    """HH:MM:SS:FF, non-drop-frame, counting round(fps) frames to the second."""
    base = max(1, round(fps))
    seconds, frame = divmod(index, base)
    minutes, seconds = divmod(seconds, 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours:02d}:{minutes:02d}:{seconds:02d}:{frame:02d}"
