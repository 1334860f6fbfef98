"""The backend contract: what a renderer implements, and the one walker that drives it.

Modelled on matplotlib's `RendererBase`. A renderer *must* implement three methods:

- `begin_group(group, state)` returns the state its children are drawn with; the group
  carries its opacity and transform, which the renderer applies (or bakes in);
- `end_group(group, state)` gets the state `begin_group` returned;
- `draw_path(path, state)` draws one path.

`state` is the renderer's own: what it needs to know about the parent while drawing a
child (Cairo needs nothing, SVG the parent's element id, Lottie the transform so far and
the list to append to). The walker (`Renderer.draw`) only hands it down.

`draw_dots(dots, state)` draws one Dots node; by default it fills the dots one color at
a time through `draw_circles` (what every backend does but the JSON writer, which keeps
a Dots node whole and overrides it).

A renderer *may* implement the batch methods below for speed; each one's default draws
through the required methods, so a new backend is complete with the three, and a test
(tests/test_backend_contract.py) proves every override draws what its default draws:

- `draw_faded_path(group, path, state)`: a group of one path at opacity below 1;
- `draw_circles(name, centers, radii, paint, state)`: the dots of one color, by default
  one path of four-Bézier circles.
"""

from __future__ import annotations

import abc
from collections.abc import Iterator
from typing import Any

import numpy as np

from ..display import CLOSE, CUBIC, MOVE, Color, Dots, Frame, Group, Path, color_keys
from ..geometry.shapes import UNIT_CIRCLE


class Renderer(abc.ABC):
    """One backend: the required drawing methods, optional batch methods, the walker."""

    # A group at opacity 0 and everything in it is left out (a raster shows nothing of
    # it) rather than written, as SVG and JSON do to keep the tree.
    skips_invisible_groups = False

    @abc.abstractmethod
    def begin_group(self, group: Group, state: Any) -> Any:
        """Open `group` (apply its transform and opacity); return its children's state."""

    @abc.abstractmethod
    def end_group(self, group: Group, state: Any) -> None:
        """Close `group`; `state` is what `begin_group` returned for it."""

    @abc.abstractmethod
    def draw_path(self, path: Path, state: Any) -> None:
        """Fill and/or stroke one path (which may have no codes, or neither paint)."""

    def draw_dots(self, dots: Dots, state: Any) -> None:
        """Fill one Dots node's circles (which may be none). Default: one `draw_circles`
        per color, in order of first appearance, named by its colour where the dots have
        several (`flakes-ffffffcc`: the same name whichever other colours a frame has)."""
        for paint, members in dot_color_groups(dots):
            self.draw_circles(dot_color_name(dots, paint), dots.centers[members], np.asarray(dots.radii)[members],
                              paint, state)

    def draw_faded_path(self, group: Group, path: Path, state: Any) -> None:
        """A group holding only `path`, at opacity below 1 (a cross-dissolving cel).
        Default: the group opened, the path drawn, the group closed."""
        inner = self.begin_group(group, state)
        self.draw_path(path, inner)
        self.end_group(group, inner)

    def draw_circles(self, name: str, centers: np.ndarray, radii: np.ndarray, paint, state: Any) -> None:
        """Filled circles of one paint (at least one). Default: one path of four-Bézier
        circles named `name`, through `draw_path`."""
        vertices, codes = circle_subpaths(centers, radii)
        self.draw_path(Path(name, vertices, codes, fill=paint), state)

    def draw(self, node, state: Any = None) -> None:
        """Draw a display-list node and everything below it: the walker, and the one
        place that tells node types apart."""
        if isinstance(node, Path):
            self.draw_path(node, state)
        elif isinstance(node, Dots):
            self.draw_dots(node, state)
        elif isinstance(node, Group):
            if node.opacity < 1.0:
                if node.opacity <= 0.0 and self.skips_invisible_groups:
                    return
                if len(node.children) == 1 and isinstance(node.children[0], Path):
                    self.draw_faded_path(node, node.children[0], state)
                    return
            inner = self.begin_group(node, state)
            for child in node.children:
                self.draw(child, inner)
            self.end_group(node, inner)
        else:
            raise TypeError(f"not a display-list node: {node!r}")


def shown_background(frame: Frame) -> Color | None:
    """The frame's background, or None where it has none or a fully transparent one:
    that paints nothing, so every backend leaves it out (no PDF object, `"background":
    null` in JSON)."""
    background = frame.background
    return background if background is not None and background.a > 0.0 else None


def view_matrix(frame: Frame) -> tuple[float, float, float, float, float, float]:
    """The affine map from the display list's units to output pixels that shows
    `frame.view` across the output as an SVG viewBox does by default (uniform scale,
    centred: preserveAspectRatio="xMidYMid meet")."""
    x, y, width, height = frame.view or (0.0, 0.0, frame.width, frame.height)
    scale = min(frame.width / width, frame.height / height)
    return (scale, 0.0, 0.0, scale, (frame.width - width * scale) / 2 - x * scale,
            (frame.height - height * scale) / 2 - y * scale)


# One circle as path codes: MOVE to (r, 0), four cubic quarter arcs, CLOSE.
_CIRCLE = np.vstack([UNIT_CIRCLE, UNIT_CIRCLE[:1]])
_CIRCLE_CODES = np.array([MOVE] + [CUBIC] * 12 + [CLOSE], dtype=np.uint8)


def circle_subpaths(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and codes of many circles, one closed four-Bézier subpath each."""
    vertices = centers[:, None, :] + radii[:, None, None] * _CIRCLE
    return vertices.reshape(-1, 2), np.tile(_CIRCLE_CODES, len(centers))


def started(vertices: np.ndarray, codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A path begun as Cairo begins one that does not start with MOVE: a leading LINE's
    point as a MOVE's, a leading curve after a MOVE to its first control point (so every
    backend draws what Cairo does, and relative path data never starts from another
    path's last point)."""
    if len(codes) == 0 or codes[0] == MOVE:
        return vertices, codes
    if codes[0] == CUBIC:
        return np.concatenate([vertices[:1], vertices]), np.concatenate([[MOVE], codes]).astype(np.uint8)
    codes = codes.copy()
    codes[0] = MOVE
    return vertices, codes


def distinct_colors(rgba: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(keys, first, inverse) for an (N, 4) array of colors: the distinct colors' keys
    (8-bit quantised RGBA packed as 0xRRGGBBAA, ascending), the row where each first
    appears, and each row's index into `keys`."""
    keys, first, inverse = np.unique(color_keys(rgba), return_index=True, return_inverse=True)
    return keys, first, inverse.reshape(-1)


def key_color(key) -> Color:
    """The Color of a key from `distinct_colors`."""
    return Color(*(((int(key) >> np.array([24, 16, 8, 0])) & 0xFF) / 255.0))


def key_hex(key) -> str:
    """'#rrggbbaa' of a key from `distinct_colors` (Color.hex's form)."""
    return f"#{int(key):08x}"


def dot_color_name(dots: Dots, paint) -> str:
    """The name of one colour's dots: the node's, with the colour where it has several."""
    return f"{dots.name}-{paint.hex()[1:]}" if isinstance(dots.fill, np.ndarray) else dots.name


def dot_color_groups(dots: Dots) -> Iterator[tuple[Any, Any]]:
    """(paint, members) pairs: one per distinct color (8-bit quantised), in order of first
    appearance; `members` indexes the dots (a slice, or an index array in dot order).
    No dots, no pairs (so no backend writes an empty element).

    One np.unique with return_inverse and one stable argsort, then a split: O(N log N)
    whatever the number of colors (comparing every dot against every color was O(N·K)).
    """
    if len(dots.centers) == 0:
        return
    if not isinstance(dots.fill, np.ndarray):
        yield dots.fill, slice(None)
        return
    keys, first, inverse = distinct_colors(dots.fill)
    if len(first) == 1:
        yield key_color(keys[0]), slice(None)
        return
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    group = rank[inverse]
    order = np.argsort(group, kind="stable")
    bounds = np.flatnonzero(np.diff(group[order])) + 1
    for members in np.split(order, bounds):
        yield key_color(keys[inverse[members[0]]]), members
