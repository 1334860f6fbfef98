"""Backends: they walk a Frame through one contract (base.py) and never know effects.

`to_bytes(frame, fmt)` gives a file's bytes; render writes no files, the caller does.
(`vecfx.render.png(frame, path)`, `svg`, `pdf` and `json`, the documented one-liners that
write a file, are vecfx.output.still's, attached to this package by vecfx/__init__.py.)
"""

from __future__ import annotations

from ..display import Frame
from .base import Renderer
from .cairo_backend import png_bytes
from .json_backend import frame_to_json, json_bytes
from .pdf_writer import pdf_bytes
from .svg_backend import svg_bytes

FORMATS = ("png", "svg", "pdf", "json")
_ENCODERS = {"png": png_bytes, "svg": svg_bytes, "pdf": pdf_bytes, "json": json_bytes}


# zlib level for PNG files. With the RLE strategy the levels 1-9 give identical files at
# the same speed (`vecfx bench`); 0 stores uncompressed (10-20x larger, barely faster).
PNG_COMPRESSION = 6


def to_bytes(frame: Frame, fmt: str, png_compression: int = PNG_COMPRESSION, dpi: float | None = None) -> bytes:
    """`dpi`: the PDF page's pixels per inch (default 1 pt per pixel)."""
    if fmt not in _ENCODERS:
        raise ValueError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    if fmt == "png":
        return png_bytes(frame, compression=png_compression)
    if fmt == "pdf":
        return pdf_bytes(frame, dpi=dpi)
    return _ENCODERS[fmt](frame)


__all__ = ["FORMATS", "PNG_COMPRESSION", "Renderer", "frame_to_json", "json_bytes", "pdf_bytes", "png_bytes",
           "svg_bytes", "to_bytes"]
