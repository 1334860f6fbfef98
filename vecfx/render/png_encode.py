"""A fast PNG writer for Cairo's ARGB32 pixels: numpy Sub filter + zlib's RLE strategy.

Cairo's own encoder costs about three times the rasterising at 1920x1080; this one is
3–4× faster and gives the same pixels (un-premultiplied exactly as Cairo does it).
Fully opaque frames are written as RGB, others as RGBA.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import struct
import threading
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
        # Three plain channel copies: a reversed-stride view copies ~3.5x slower.
        rgb = np.empty((height, width, 3), dtype=np.uint8)
        rgb[..., 0], rgb[..., 1], rgb[..., 2] = pixels[..., 2], pixels[..., 1], pixels[..., 0]
        return rgb
    rgb = pixels[..., 2::-1].astype(np.uint32)
    safe = np.maximum(alpha, 1).astype(np.uint32)[..., None]
    straight = np.where(alpha[..., None] == 0, 0, (rgb * 255 + safe // 2) // safe).astype(np.uint8)
    return np.concatenate([straight, alpha[..., None]], axis=-1)


# Images above this many bytes are deflated in two row bands (zlib releases the GIL, so
# the bands can run on two threads): raw deflate streams ended by a sync flush, joined
# under one zlib header and the Adler-32 of the whole, so the file is one valid stream.
# The banded layout is used for every large image, so the bytes never depend on where
# the encoding ran; only the threading is skipped inside worker processes, where the
# other cores are busy with other frames (the extra thread cost 2-worker throughput ~20%).
PARALLEL_BYTES = 1 << 20
_BANDS = 2


_THREADS = {"allowed": True}


def _parallel_allowed() -> bool:
    return _THREADS["allowed"] and multiprocessing.parent_process() is None


@contextlib.contextmanager
def one_thread():
    """Deflate on the calling thread alone, as in a worker process (the same bytes): lets
    `vecfx bench` tell process scaling from the single process's second deflate thread."""
    before = _THREADS["allowed"]
    _THREADS["allowed"] = False
    try:
        yield
    finally:
        _THREADS["allowed"] = before


def _deflate(data, compression: int, last: bool) -> bytes:
    compressor = zlib.compressobj(compression, zlib.DEFLATED, -15, 9, zlib.Z_RLE)
    return compressor.compress(data) + compressor.flush(zlib.Z_FINISH if last else zlib.Z_SYNC_FLUSH)


def _zlib_stream(filtered: np.ndarray, compression: int) -> bytes:
    """A zlib stream of `filtered` (rows × bytes), deflated in bands in parallel if large."""
    if filtered.nbytes < PARALLEL_BYTES or compression == 0 or len(filtered) < _BANDS:
        compressor = zlib.compressobj(compression, zlib.DEFLATED, 15, 9, zlib.Z_RLE)
        return compressor.compress(filtered.data) + compressor.flush()
    bands = np.array_split(filtered, _BANDS)
    results = [b""] * _BANDS

    def work(index: int) -> None:
        results[index] = _deflate(bands[index], compression, index == _BANDS - 1)

    if _parallel_allowed():
        helper = threading.Thread(target=work, args=(0,))
        helper.start()
        for index in range(1, _BANDS):
            work(index)
        helper.join()
    else:
        for index in range(_BANDS):
            work(index)
    level = 0 if compression < 2 else 1 if compression < 6 else 2 if compression == 6 else 3
    header = bytes([0x78, level << 6])
    header = header[:1] + bytes([header[1] + (31 - (0x7800 + header[1]) % 31) % 31])
    return header + b"".join(results) + struct.pack(">I", zlib.adler32(filtered.data))


def encode_rgba(channels: np.ndarray, compression: int = 6) -> bytes:
    """PNG bytes for an (H, W, 3) RGB or (H, W, 4) RGBA uint8 array; `compression` is
    zlib's level 0–9 (0 stores; with the RLE strategy 1–9 differ little)."""
    if not 0 <= compression <= 9:
        raise ValueError(f"PNG compression must be 0-9, got {compression}")
    height, width, bpp = channels.shape
    opaque = bpp == 3
    rows = np.ascontiguousarray(channels).reshape(height, width * bpp)
    filtered = np.empty((height, width * bpp + 1), dtype=np.uint8)
    filtered[:, 0] = 1  # filter type Sub
    filtered[:, 1:bpp + 1] = rows[:, :bpp]
    np.subtract(rows[:, bpp:], rows[:, :-bpp], out=filtered[:, bpp + 1:])
    payload = _zlib_stream(filtered, compression)
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if opaque else 6, 0, 0, 0)
    return _SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", payload) + _chunk(b"IEND", b"")


def encode_argb32(data, width: int, height: int, stride: int, compression: int = 6) -> bytes:
    return encode_rgba(argb32_to_rgba(data, width, height, stride), compression)
