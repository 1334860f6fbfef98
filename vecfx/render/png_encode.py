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
    """(H, W, 4) uint8 straight RGBA from Cairo's premultiplied native-endian ARGB32."""
    pixels = np.frombuffer(data, dtype=np.uint8).reshape(height, stride)[:, :width * 4]
    words = pixels.view("<u4").reshape(height, width)
    alpha = (words >> 24).astype(np.uint32)
    rgb = np.stack([(words >> 16) & 0xFF, (words >> 8) & 0xFF, words & 0xFF], axis=-1).astype(np.uint32)
    if np.all(alpha == 255):
        straight = rgb
    else:
        safe = np.maximum(alpha, 1)[..., None]
        straight = np.where(alpha[..., None] == 0, 0, (rgb * 255 + safe // 2) // safe)
    return np.concatenate([straight, alpha[..., None]], axis=-1).astype(np.uint8)


def encode_rgba(rgba: np.ndarray, compression: int = 6) -> bytes:
    """PNG bytes for an (H, W, 4) uint8 array (RGB if every pixel is opaque)."""
    height, width = rgba.shape[:2]
    opaque = bool(np.all(rgba[..., 3] == 255))
    channels = rgba[..., :3] if opaque else rgba
    bpp = channels.shape[2]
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
