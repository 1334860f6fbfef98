"""One frame, one file: `png(frame, path)`, `svg`, `pdf`, `json`.

The backends return bytes; these write them atomically (a locked temporary name in the
same folder, then a rename: see vecfx.files). vecfx/__init__.py also makes them
`vecfx.render.png` and so on, the documented one-liners.
"""

from __future__ import annotations

import os

from ..display import Frame
from ..files import write_file
from ..render import PNG_COMPRESSION, PRECISION, to_bytes


def png(frame: Frame, path: str | os.PathLike, compression: int = PNG_COMPRESSION) -> None:
    write_file(os.fspath(path), to_bytes(frame, "png", compression))


def svg(frame: Frame, path: str | os.PathLike, precision: float = PRECISION) -> None:
    """`precision`: the grid in pixels that path data is written on (vecfx.render.PRECISIONS)."""
    write_file(os.fspath(path), to_bytes(frame, "svg", precision=precision))


def pdf(frame: Frame, path: str | os.PathLike) -> None:
    write_file(os.fspath(path), to_bytes(frame, "pdf"))


def json(frame: Frame, path: str | os.PathLike, precision: float = PRECISION) -> None:
    """`precision`: the grid in pixels that points are written on (vecfx.render.PRECISIONS)."""
    write_file(os.fspath(path), to_bytes(frame, "json", precision=precision))
