"""An independent reader of SVG path data for tests: the commands vecfx writes (M, L, C,
Z, A and their relative forms, repeated commands implicit), read by SVG 1.1's grammar, and
the points they reach in absolute coordinates."""

from __future__ import annotations

import re

import numpy as np

# SVG 1.1's number: sign, digits with an optional fraction or a fraction alone, exponent.
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TOKEN = re.compile(rf"\s*,?\s*(?:([MmLlCcZzAa])|({NUMBER}))")
_ARGUMENTS = {"m": 2, "l": 2, "c": 6, "a": 7, "z": 0}
# The whole of a path data attribute as SVG 1.1's BNF allows it (commands, comma-wsp).
_WSP = r"[ \t\r\n]"
_COMMA_WSP = rf"(?:{_WSP}+,?{_WSP}*|,{_WSP}*)"
_ARGUMENT_LIST = rf"{NUMBER}(?:{_COMMA_WSP}?{NUMBER})*"
_COMMAND = rf"(?:[Zz]|[MmLlCcAa]{_WSP}*{_ARGUMENT_LIST})"
GRAMMAR = re.compile(rf"{_WSP}*(?:[Mm]{_WSP}*{_ARGUMENT_LIST}(?:{_WSP}*{_COMMAND})*)?{_WSP}*")


def tokens(d: str) -> list:
    position, found = 0, []
    while position < len(d.rstrip()):
        match = _TOKEN.match(d, position)
        if match is None:
            raise ValueError(f"path data {d[position:position + 20]!r} at {position}: not SVG")
        found.append(match.group(1) or float(match.group(2)))
        position = match.end()
    return found


def commands(d: str) -> list[tuple[str, list[float]]]:
    """(letter, numbers) per command, implicit repetitions spelled out (a moveto's extra
    pairs are linetos)."""
    found, items, k = [], tokens(d), 0
    letter = None
    while k < len(items):
        if isinstance(items[k], str):
            letter = items[k]
            k += 1
        count = _ARGUMENTS[letter.lower()]
        found.append((letter, [float(v) for v in items[k:k + count]]))
        k += count
        if letter in "Mm":
            letter = "l" if letter == "m" else "L"
        if count == 0 and k < len(items) and not isinstance(items[k], str):
            raise ValueError("numbers after Z")
    return found


def absolute_points(d: str) -> tuple[np.ndarray, list[str]]:
    """Every point the path data names (controls and arc ends too) in absolute coordinates,
    with each one's command letter (upper case), Z giving the subpath's start."""
    current = start = np.zeros(2)
    points, letters = [], []
    for letter, values in commands(d):
        upper = letter.upper()
        base = np.zeros(2) if letter == upper else current
        if upper == "Z":
            points.append(start)
            letters.append("Z")
            current = start
        elif upper == "A":
            end = base + values[5:7]
            points.append(end)
            letters.append("A")
            current = end
        else:
            pairs = np.array(values).reshape(-1, 2) + base
            points.extend(pairs)
            letters.extend([upper] * len(pairs))
            current = pairs[-1]
            if upper == "M":
                start = current
    return np.array(points).reshape(-1, 2), letters


def circles(d: str) -> np.ndarray:
    """(x, y, r) of each circle written as two half-circle arcs (relative or absolute)."""
    points, letters = absolute_points(d)
    radii = [values[0] for letter, values in commands(d) if letter in "Aa"][::2]
    assert "".join(letters) == "MAAZ" * len(radii), letters
    start, middle = points[0::4], points[1::4]
    return np.concatenate([(start + middle) / 2, np.array(radii).reshape(-1, 1)], axis=1)
