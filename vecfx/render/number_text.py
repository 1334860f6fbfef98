"""Numbers written as text in bulk, for the SVG and JSON writers.

A frame's hundreds of thousands of coordinates are formatted in one numpy pass as a
character matrix (one row per number, or per vertex or circle: rows are made of blocks side
by side), hidden characters masked out, ~20x faster than Python's float formatting. Each
block is built from 4-byte words taken from tables, so a number costs a few table lookups
rather than one numpy call per character.

Numbers are written compactly at a precision of 10^-decimals: no trailing zeros in the
fraction and no '.' when there is none (`12.5`, `3`), no '-0', and for SVG no leading zero
(`.25`); a space separating a number from the one before is left out before a minus sign
(`1-2`), which SVG's grammar reads as two numbers.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

# Coordinates are written on a grid of 10^-decimals frame pixels: 1, 0.1, ... 0.000001 px.
PRECISION = 0.01
MAX_DECIMALS = 6
PRECISIONS = tuple(10.0 ** -decimals for decimals in range(MAX_DECIMALS + 1))
# Values within ±10^12 px are written: in units of 10^-6 px, differences of two of them
# still fit int64 (and their whole parts the words of up to 19 digits).
LIMIT = 1e12
_POWERS = 10 ** np.arange(1, 19, dtype=np.int64)
SPACE = ord(" ")


def precision_text(precision: float) -> str:
    return f"{precision:g}"


def decimals_of(precision, name: str = "precision") -> int:
    """The decimals a precision in pixels asks for; ValueError (naming the value `name`)
    unless it is one of PRECISIONS."""
    if isinstance(precision, (int, float)) and not isinstance(precision, bool):
        for decimals, allowed in enumerate(PRECISIONS):
            if abs(precision - allowed) <= allowed * 1e-9:
                return decimals
    allowed_text = ", ".join(precision_text(p) for p in PRECISIONS)
    raise ValueError(f"{name} must be one of {allowed_text} (pixels), got {precision!r}")


def formattable(values: np.ndarray) -> bool:
    """Whether every value is finite and within ±LIMIT (else: the caller's own formatting,
    or an error)."""
    return bool(np.all(np.isfinite(values)) and np.all(np.abs(values) < LIMIT))


def grid_units(values: np.ndarray, decimals: int) -> np.ndarray:
    """`values` as whole multiples of 10^-decimals (int64; values must be formattable)."""
    return np.rint(np.asarray(values, dtype=np.float64) * 10.0 ** decimals).astype(np.int64)


def _words(texts: list[str]) -> np.ndarray:
    """Four-character ASCII strings as native uint32 words (the byte order cancels out:
    rows are viewed back as bytes in the same order)."""
    return np.frombuffer("".join(texts).encode("ascii"), dtype=np.uint8).reshape(-1, 4).copy().view(np.uint32).ravel()


def _masks(rows: np.ndarray) -> np.ndarray:
    """(styles, bytes) of 0/1 as (styles, words) uint32."""
    return np.ascontiguousarray(rows, dtype=np.uint8).view(np.uint32)


_DIGIT_WORDS = _words([f"{n:04d}" for n in range(10000)])


@functools.cache
def _whole_masks(words: int) -> np.ndarray:
    """Shown bytes of a whole part `words` words wide, by its number of digits (leading zeros hidden)."""
    width = 4 * words
    return _masks(np.arange(width)[None, :] >= width - np.arange(width + 1)[:, None])


class _FractionTables(NamedTuple):
    head: np.ndarray         # '.' and the first (up to three) digits, by those digits
    tail: np.ndarray | None  # the further digits, by those digits
    digits: np.ndarray       # digits shown (trailing zeros dropped) by fraction
    masks: np.ndarray        # shown bytes by digits shown


@functools.cache
def _fraction_tables(decimals: int) -> _FractionTables:
    head, tail = min(decimals, 3), max(decimals - 3, 0)
    head_words = _words([f".{n:0{head}d}".ljust(4) for n in range(10 ** head)])
    tail_words = _words([f"{n:0{tail}d}".ljust(4) for n in range(10 ** tail)]) if tail else None
    fractions = np.arange(10 ** decimals)
    trailing = np.zeros(len(fractions), dtype=np.int64)
    for place in range(1, decimals + 1):
        trailing += fractions % 10 ** place == 0
    digits = np.where(fractions == 0, 0, decimals - trailing).astype(np.int8)
    width = 4 * (1 + (tail > 0))
    position = np.arange(width)
    shown = np.arange(decimals + 1)[:, None]
    # '.' at 0, head digits at 1..head, tail digits from byte 4 on.
    place = np.where(position < 4, position, position - 4 + head + 1)
    valid = (position < 4) & (position <= head) | (position >= 4) & (position - 4 < tail)
    masks = _masks(valid & (shown > 0) & (place <= shown))
    return _FractionTables(head_words, tail_words, digits, masks)


# The word before a number's digits: its prefix (by character code) and a minus sign.
_HEAD_WORDS = _words([f"{chr(code)}-\0\0" for code in range(128)])
_DIGIT_COUNTS = np.array([0] + [len(str(n)) for n in range(1, 10000)], dtype=np.int64)


@functools.cache
def _styles(width: int, decimals: int) -> tuple[np.ndarray, np.ndarray]:
    """(shown words, shown bytes) of a number `width` words of whole digits wide, by its
    style: ((whole digits * (decimals + 1) + fraction digits) * 2 + negative) * 2 + prefix
    shown."""
    whole = _whole_masks(width).view(np.uint8).reshape(4 * width + 1, 4 * width)
    fraction = _fraction_tables(decimals).masks.view(np.uint8).reshape(decimals + 1, -1) if decimals else \
        np.zeros((1, 0), dtype=np.uint8)
    rows = [np.concatenate([[prefix, negative, 0, 0], whole[digits], fraction[fraction_digits]])
            for digits in range(4 * width + 1) for fraction_digits in range(decimals + 1)
            for negative in (0, 1) for prefix in (0, 1)]
    masks = np.array(rows, dtype=np.uint8)
    return _masks(masks), masks.sum(axis=1, dtype=np.int64)


class Block(NamedTuple):
    """Words of a block of every row ((rows, n) or (n,) for all rows alike), which of
    their bytes are shown, and the shown bytes per row."""

    words: np.ndarray
    shown: np.ndarray
    lengths: np.ndarray | int


def numbers(units: np.ndarray, decimals: int, prefix, keep: np.ndarray | None = None,
            leading_zero: bool = False, tight: bool = True) -> Block:
    """`units` (int64 multiples of 10^-decimals) written compactly, each behind `prefix`
    (a character code per row, or one for all; 0 for none). Rows not in `keep` show their
    prefix alone. `leading_zero`: `0.5` (JSON) rather than `.5` (SVG). `tight`: a space
    prefix is left out before a minus sign (SVG's grammar reads `1-2` as two numbers;
    PDF's does not)."""
    units = np.asarray(units, dtype=np.int64)
    negative = units < 0
    magnitude = np.abs(units)
    whole = magnitude // 10 ** decimals      # // and - by a constant: far faster than divmod
    width = max(1, -(-len(str(int(whole.max(initial=0)))) // 4))
    groups, rest = [], whole                 # four digits each, the highest first
    for k in range(width - 1, 0, -1):
        groups.append(rest // 10 ** (4 * k))
        rest = rest - groups[-1] * 10 ** (4 * k)
    groups.append(rest)
    digits = _DIGIT_COUNTS[groups[-1]]       # no digit for a whole part of 0: see below
    for k in range(width - 2, -1, -1):      # the highest group that is not 0 counts
        digits = np.where(groups[k] > 0, _DIGIT_COUNTS[groups[k]] + 4 * (width - 1 - k), digits)
    fraction_words = []
    if decimals:
        tables = _fraction_tables(decimals)
        fraction = magnitude - whole * 10 ** decimals
        fraction_digits = tables.digits[fraction]
        digits = np.maximum(digits, (fraction_digits == 0) | leading_zero)
        head_digits = min(decimals, 3)
        first = fraction // 10 ** (decimals - head_digits)
        fraction_words.append(tables.head[first])
        if tables.tail is not None:
            fraction_words.append(tables.tail[fraction - first * 10 ** (decimals - head_digits)])
    else:
        fraction_digits = 0
        digits = np.maximum(digits, 1)
    if keep is not None:
        digits, fraction_digits, negative = digits * keep, fraction_digits * keep, negative & keep
    prefix = np.asarray(prefix, dtype=np.intp)
    shown_prefix = (prefix != 0) & ~((prefix == SPACE) & negative & tight)
    style = ((digits * (decimals + 1) + fraction_digits) * 2 + negative) * 2 + shown_prefix
    masks, lengths = _styles(width, decimals)
    columns = [_HEAD_WORDS[prefix]] + [_DIGIT_WORDS[group] for group in groups] + fraction_words
    words = np.empty((len(units), len(columns)), dtype=np.uint32)
    for column, values in enumerate(columns):
        words[:, column] = values
    return Block(words, masks[style], lengths[style])


def table(texts: list[str]) -> Block:
    """Short texts, one row each, padded to one number of words (pick rows with `picked`)."""
    width = 4 * max(-(-len(text) // 4) for text in texts)
    words = _words([text.ljust(width) for text in texts]).reshape(len(texts), -1)
    lengths = np.array([len(text) for text in texts], dtype=np.int64)
    return Block(words, _masks(np.arange(width)[None, :] < lengths[:, None]), lengths)


def picked(rows: Block, index: np.ndarray, shown: np.ndarray | None = None) -> Block:
    """Row `index[k]` of a table in row k, hidden where `shown` is False."""
    lengths = np.asarray(rows.lengths)[index]
    if shown is None:
        return Block(rows.words[index], rows.shown[index], lengths)
    return Block(rows.words[index], rows.shown[index] * shown[:, None], lengths * shown)


def literal(text: str) -> Block:
    """A fixed text in every row, padded to whole words."""
    padded = text + " " * (-len(text) % 4)
    return Block(_words([padded]), _masks(np.arange(len(padded)) < len(text)).ravel(), len(text))


def rows_text(count: int, blocks: list[Block]) -> tuple[str, np.ndarray]:
    """The text of `count` rows made of `blocks` side by side, and each row's length."""
    data, lengths = rows_bytes(count, blocks)
    return data.decode("ascii"), lengths


def rows_bytes(count: int, blocks: list[Block]) -> tuple[bytes, np.ndarray]:
    """`rows_text` as ASCII bytes."""
    if len(blocks) == 1:
        words, shown = blocks[0].words, blocks[0].shown
        lengths = np.broadcast_to(blocks[0].lengths, (count,))
    else:
        widths = np.cumsum([0] + [block.words.shape[-1] for block in blocks])
        words = np.empty((count, widths[-1]), dtype=np.uint32)
        shown = np.empty((count, widths[-1]), dtype=np.uint32)
        lengths = np.zeros(count, dtype=np.int64)
        for block, begin, end in zip(blocks, widths[:-1], widths[1:]):
            words[:, begin:end] = block.words
            shown[:, begin:end] = block.shown
            lengths += block.lengths
    return words.view(np.uint8)[shown.view(np.bool_)].tobytes(), lengths


def item_texts(text: str, lengths: np.ndarray, rows_per_item: list[int]) -> list[str]:
    """`text` of rows with `lengths` cut into items of `rows_per_item` consecutive rows."""
    row_ends = np.concatenate([[0], np.cumsum(lengths)])
    ends = row_ends[np.cumsum(rows_per_item)].tolist()
    return [text[begin:end] for begin, end in zip([0] + ends[:-1], ends)]
