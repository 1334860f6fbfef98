"""A fast PNG writer for Cairo's ARGB32 pixels: numpy Sub filter + zlib's RLE strategy.

Cairo's own encoder costs about three times the rasterising at 1920x1080; this one is
3–4× faster and gives the same pixels (un-premultiplied exactly as Cairo does it).
Fully opaque frames are written as RGB, others as RGBA.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, payload: bytes) -> bytes:
    return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))


def argb32_to_rgba(data, width: int, height: int, stride: int) -> np.ndarray:
    """(H, W, 3) RGB if every pixel is opaque, else (H, W, 4) straight RGBA, from Cairo's
    premultiplied native-endian (little-endian: B, G, R, A bytes) ARGB32."""
    pixels = np.frombuffer(data, dtype=np.uint8).reshape(height, stride)[:, :width * 4].reshape(height, width, 4)
    alpha = pixels[..., 3]
    if alpha.min() == 255:
        return pixels[..., 2::-1]
    rgb = pixels[..., 2::-1].astype(np.uint32)
    safe = np.maximum(alpha, 1).astype(np.uint32)[..., None]
    straight = np.where(alpha[..., None] == 0, 0, (rgb * 255 + safe // 2) // safe).astype(np.uint8)
    return np.concatenate([straight, alpha[..., None]], axis=-1)


def encode_rgba(channels: np.ndarray, compression: int = 6) -> bytes:
    """PNG bytes for an (H, W, 3) RGB or (H, W, 4) RGBA uint8 array."""
    height, width, bpp = channels.shape
    opaque = bpp == 3
    rows = np.ascontiguousarray(channels).reshape(height, width * bpp)
    filtered = np.empty((height, width * bpp + 1), dtype=np.uint8)
    filtered[:, 0] = 1  # filter type Sub
    filtered[:, 1:bpp + 1] = rows[:, :bpp]
    filtered[:, bpp + 1:] = rows[:, bpp:] - rows[:, :-bpp]
    compressor = zlib.compressobj(compression, zlib.DEFLATED, 15, 9, zlib.Z_RLE)
    payload = compressor.compress(filtered.tobytes()) + compressor.flush()
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if opaque else 6, 0, 0, 0)
    return _SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", payload) + _chunk(b"IEND", b"")


def encode_argb32(data, width: int, height: int, stride: int, compression: int = 6) -> bytes:
    return encode_rgba(argb32_to_rgba(data, width, height, stride), compression)
