"""Backends: they walk a Frame and never know effects.

`to_bytes(frame, fmt)` gives a file's bytes; `png`, `svg`, `pdf`, `json` write one file
atomically (a temporary name in the same folder, then a rename).
"""

from __future__ import annotations

import os

from ..display import Frame
from ..files import write_file
from .cairo_backend import pdf_bytes, png_bytes
from .json_backend import json_bytes
from .svg_backend import svg_bytes

FORMATS = ("png", "svg", "pdf", "json")
_ENCODERS = {"png": png_bytes, "svg": svg_bytes, "pdf": pdf_bytes, "json": json_bytes}


# zlib level for PNG files. With the RLE strategy the levels 1-9 give identical files at
# the same speed (`vecfx bench`); 0 stores uncompressed (10-20x larger, barely faster).
PNG_COMPRESSION = 6


def to_bytes(frame: Frame, fmt: str, png_compression: int = PNG_COMPRESSION) -> bytes:
    if fmt not in _ENCODERS:
        raise ValueError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    if fmt == "png":
        return png_bytes(frame, compression=png_compression)
    return _ENCODERS[fmt](frame)


def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write `data` so that `path` is either absent, the old file, or complete (fsynced);
    OSError names `path`."""
    write_file(os.fspath(path), data)


def png(frame: Frame, path, compression: int = PNG_COMPRESSION) -> None:
    write_atomic(path, png_bytes(frame, compression=compression))


def svg(frame: Frame, path) -> None:
    write_atomic(path, svg_bytes(frame))


def pdf(frame: Frame, path) -> None:
    write_atomic(path, pdf_bytes(frame))


def json(frame: Frame, path) -> None:
    write_atomic(path, json_bytes(frame))


__all__ = ["FORMATS", "PNG_COMPRESSION", "json", "json_bytes", "pdf", "pdf_bytes", "png", "png_bytes", "svg",
           "svg_bytes", "to_bytes", "write_atomic"]
