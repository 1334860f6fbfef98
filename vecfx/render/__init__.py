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
from .number_text import PRECISION, PRECISIONS, decimals_of
from .pdf_writer import pdf_bytes
from .svg_backend import svg_bytes

FORMATS = ("png", "svg", "pdf", "json")


# zlib level for PNG files. With the RLE strategy the levels 1-9 give identical files at
# the same speed (`vecfx bench`); 0 stores uncompressed (10-20x larger, barely faster).
PNG_COMPRESSION = 6


def to_bytes(frame: Frame, fmt: str, png_compression: int = PNG_COMPRESSION, dpi: float | None = None,
             precision: float = PRECISION) -> bytes:
    """`dpi`: the PDF page's pixels per inch (default 1 pt per pixel). `precision`: the grid
    in frame pixels that SVG path data and JSON coordinates are written on, one of
    PRECISIONS (1, 0.1, ... 0.000001; ValueError otherwise)."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}: use {', '.join(FORMATS)}")
    decimals_of(precision)
    if fmt == "png":
        return png_bytes(frame, compression=png_compression)
    if fmt == "pdf":
        return pdf_bytes(frame, dpi=dpi)
    if fmt == "svg":
        return svg_bytes(frame, precision)
    return json_bytes(frame, precision)


__all__ = ["FORMATS", "PNG_COMPRESSION", "PRECISION", "PRECISIONS", "Renderer", "decimals_of", "frame_to_json",
           "json_bytes", "pdf_bytes", "png_bytes", "svg_bytes", "to_bytes"]
