"""Display nodes for brush output: one Path per distinct colour, one Dots per batch.

A Path costs a fixed ~60 µs in the Cairo backend and ~20 µs in svgwrite whatever its
size, so items sharing a colour (quantised by `shading.vary`) go into one Path.
"""

from __future__ import annotations

import numpy as np

from ..display import Color, Dots, Path, color_keys, cubic_subpaths


def _order(colors, first, order: str) -> np.ndarray:
    if order == "value":
        return np.argsort(-colors[first, :3].sum(axis=1), kind="stable")
    return np.argsort(first, kind="stable")


def paths_by_color(name: str, beziers, colors, order: str = "first") -> list[Path]:
    """Closed outlines grouped by colour: beziers (N, S, K, 4, 2) are N items of S closed
    subpaths of K segments, colors (N, 4). Paths come in order of each colour's first item
    (order="first") or lightest first (order="value"); names are NAME-0, NAME-1, ..."""
    beziers = np.asarray(beziers, dtype=np.float64)
    if len(beziers) == 0:
        return []
    count, subpaths, segments = beziers.shape[:3]
    vertices, codes = cubic_subpaths(beziers.reshape((-1,) + beziers.shape[2:]), closed=True)
    size = subpaths * (3 * segments + 2)
    return grouped_paths(name, vertices, codes, np.arange(count + 1) * size, colors, order)


def grouped_paths(name: str, vertices, codes, offsets, colors, order: str = "first") -> list[Path]:
    """Items given as flat vertices/codes with item i at offsets[i]:offsets[i + 1], one
    Path per distinct colour (items keep their relative order inside a Path)."""
    colors = np.asarray(colors, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.int64)
    if len(colors) == 0:
        return []
    keys = color_keys(colors)
    unique, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    sizes = np.diff(offsets)
    # Items sorted by colour group (stable), gathered in one pass, then cut per group.
    items = np.argsort(inverse, kind="stable")
    lengths = sizes[items]
    ends = np.cumsum(lengths)
    gather = np.repeat(offsets[items] - ends + lengths, lengths) + np.arange(ends[-1] if len(ends) else 0)
    sorted_vertices, sorted_codes = vertices[gather], codes[gather]
    group_items = np.r_[0, np.cumsum(np.bincount(inverse, minlength=len(unique)))]
    cut = np.r_[0, ends][group_items]
    paints = np.clip(colors[first], 0.0, 1.0).tolist()
    paths = []
    for number, group in enumerate(_order(colors, first, order)):
        low, high = cut[group], cut[group + 1]
        paths.append(Path(f"{name}-{number}", sorted_vertices[low:high], sorted_codes[low:high],
                          fill=Color(*paints[group])))
    return paths


def dots(name: str, centers, radii, colors) -> Dots:
    """One Dots node; per-dot colours (N, 4)."""
    return Dots(name, np.asarray(centers).reshape(-1, 2), np.asarray(radii).reshape(-1),
                np.asarray(colors).reshape(-1, 4))
