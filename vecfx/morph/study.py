"""One assessment of a key pair: every method's in-betweens and errors, its table, and
the drawn in-betweens as frames.

`make_study` in-betweens each part of the figure by each method twice: at the drawn
in-betweens (t = k / (steps + 1), through an easing if asked) and on a dense grid
(`DENSE` samples) for the error curves and the verdict, so a method cannot pass by
luck between the drawn in-betweens. Keys are included in the drawn set (t = 0, 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control import ease
from ..display import Color, Frame, Group, Path, Stroke, polyline
from .criteria import FigureResult, assess_figure, timing, turn_conflicts
from .keys import KeyPair

DENSE = 201
FRAME_MARGIN = 0.08              # around the shapes, as a share of their extent, without a canvas
WHOLE = "whole figure"
METHOD_NOTES = {
    "ccli": "corresponding points, straight lines",
    "pcli": "polar segment vectors",
    "intrinsic": "vertex angles + edge lengths",
}


@dataclass(frozen=True, eq=False)
class Study:
    keys: KeyPair
    methods: tuple[str, ...]
    tolerance: float
    easing: str
    drawn: dict[str, FigureResult]      # t = 0, in-betweens, 1
    dense: dict[str, FigureResult]      # t on the dense grid plus the drawn t

    @property
    def steps_t(self) -> np.ndarray:
        """The in-betweens' t (keys excluded)."""
        return next(iter(self.drawn.values())).parts[self.keys.names[0]].t[1:-1]

    def row_names(self) -> list[str | None]:
        """Part names in drawing order, then None for the whole figure (two or more parts)."""
        return list(self.keys.names) + ([None] if len(self.keys.names) > 1 else [])

    def rows(self):
        """(part name or None for the whole figure, method, drawn PartResult, dense PartResult)."""
        for name in self.row_names():
            for method in self.methods:
                drawn, dense = self.drawn[method], self.dense[method]
                if name is None:
                    yield name, method, drawn.whole, dense.whole
                else:
                    yield name, method, drawn.parts[name], dense.parts[name]

    def passing(self, name: str | None) -> list[str]:
        """The methods that keep part `name` (None: the whole figure) within tolerance for every t."""
        return [method for row, method, _, dense in self.rows() if row == name and dense.passed]

    def label(self, name: str | None) -> str:
        return WHOLE if name is None else name

    def measure(self, name: str | None) -> str:
        if name is None:
            closed = any(self.keys.closed.values())
            return "total area" if closed else "total length"
        return "area" if self.keys.closed[name] else "length"

    def folds(self) -> dict[str, np.ndarray]:
        """PCLI only: part name → segments (0-based) turned the short way against the bending."""
        if "pcli" not in self.methods:
            return {}
        found = {name: turn_conflicts(self.keys.a[name], self.keys.b[name]) for name in self.keys.names}
        return {name: segments for name, segments in found.items() if len(segments)}

    def timing_of(self, method: str, name: str) -> str:
        """Spacing of the part's vertex centroid through key a, the in-betweens and key b."""
        shapes = self.drawn[method].parts[name].shapes
        return timing(shapes.mean(axis=1))


def make_study(keys: KeyPair, methods, steps: int = 7, tolerance: float = 0.10, easing: str = "linear") -> Study:
    drawn_t = np.concatenate([[0.0], ease(easing, np.arange(1, steps + 1) / (steps + 1)), [1.0]])
    dense_t = np.union1d(np.linspace(0.0, 1.0, DENSE), drawn_t)
    drawn, dense = {}, {}
    for method in methods:
        drawn[method] = assess_figure(keys.a, keys.b, drawn_t, method, keys.closed, tolerance)
        dense[method] = assess_figure(keys.a, keys.b, dense_t, method, keys.closed, tolerance)
    return Study(keys, tuple(methods), tolerance, easing, drawn, dense)


def _percent(value: float) -> str:
    if not np.isfinite(value):
        return "   inf" if value > 0 else "  -inf"
    percent = 100 * value
    return " 0.0%" if abs(percent) < 0.05 else f"{percent:+.1f}%"


def format_table(study: Study) -> str:
    """The per-part, per-t error table with pass/fail, and a verdict per part."""
    keys = study.keys
    steps_t = study.steps_t
    closed_kinds = sorted({"area" if c else "length" for c in keys.closed.values()})
    lines = [
        f"{keys.source}: {len(keys.names)} part{'s' * (len(keys.names) > 1)}, {len(steps_t)} in-betweens"
        f"{' (' + study.easing + ' spacing)' if study.easing != 'linear' else ''}, "
        f"tolerance ±{100 * study.tolerance:g}%",
        f"error = (achieved - ideal) / ideal of the {' / '.join(closed_kinds)}, the ideal varying linearly "
        f"between the keys; worst over {DENSE} values of t",
        "",
    ]
    name_width = max(len(WHOLE), *(len(n) for n in keys.names))
    header = f"{'part':<{name_width}}  {'method':<9}" + "".join(f"{'t=' + format(t, '.3f'):>9}" for t in steps_t)
    header += f"{'worst':>9}  {'timing':<12}result"
    lines += [header, "-" * len(header)]
    previous = ""
    for name, method, drawn, dense in study.rows():
        cells = [f"{_percent(error) + ('*' if bad else ' '):>9}"
                 for error, bad in zip(drawn.error[1:-1], drawn.failing()[1:-1])]
        kind = "-" if name is None else study.timing_of(method, name)
        label = study.label(name) if study.label(name) != previous else ""
        lines.append(f"{label:<{name_width}}  {method:<9}" + "".join(cells)
                     + f"{_percent(dense.worst):>9}  {kind:<12}{'pass' if dense.passed else 'FAIL'}")
        previous = study.label(name)
    lines += ["", "* outside the tolerance; timing: spacing of the part's centroid key a -> key b"]
    for name, segments in study.folds().items():
        lines.append(f"! pcli, {name}: {describe_segments(segments)} turn the short way round, against the "
                     f"shape's bending: the in-between folds there even where the {study.measure(name)} "
                     f"passes (add a key between, or use intrinsic)")
    lines += ["", "which method keeps the shape:"]
    labels = [f"{study.label(n)} ({study.measure(n)})" for n in study.row_names()]
    width = max(len(label) for label in labels)
    for name, label in zip(study.row_names(), labels):
        passing = [f"{m} (folds, see !)" if m == "pcli" and name in study.folds() else m
                   for m in study.passing(name)]
        lines.append(f"  {label:<{width}}  {', '.join(passing) if passing else 'none of them (add a key between)'}")
    return "\n".join(lines)


def describe_segments(segments) -> str:
    """'segment 3' or 'segments 7-8' or 'segments 2, 5' (1-based, as an animator counts)."""
    numbers = [int(s) + 1 for s in segments]
    if len(numbers) == 1:
        return f"segment {numbers[0]}"
    if numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"segments {numbers[0]}-{numbers[-1]}"
    return "segments " + ", ".join(map(str, numbers))


def _canvas(keys: KeyPair, shapes: list[np.ndarray]) -> tuple[float, float, float, float]:
    if keys.canvas is not None:
        return keys.canvas
    points = np.concatenate([s.reshape(-1, 2) for s in shapes])
    low, high = points.min(axis=0), points.max(axis=0)
    pad = FRAME_MARGIN * float(max(high - low)) + 1.0
    return (float(low[0] - pad), float(low[1] - pad), float(high[0] - low[0] + 2 * pad),
            float(high[1] - low[1] + 2 * pad))


_FILL = Color.parse("#dfe7f1")
_INK = Color.parse("#2b3a4a")


def inbetween_frames(keys: KeyPair, figure: FigureResult) -> list[Frame]:
    """Frames 0..steps+1 of a method's drawn in-betweens (`Study.drawn[method]`): key a,
    the in-betweens, key b; one group per part, on the key file's canvas (else the shapes'
    bounds with a margin), at least 16 pixels a side.

    `Frame.time` carries the in-between parameter t of the frame.
    """
    parts = figure.parts
    x, y, width, height = _canvas(keys, [p.shapes for p in parts.values()])
    size = (max(16, math.ceil(width)), max(16, math.ceil(height)))
    line = max(1.0, 0.004 * max(size))
    frames = []
    times = next(iter(parts.values())).t
    for index, t in enumerate(times):
        children = []
        for name, part in parts.items():
            vertices, codes = polyline(part.shapes[index], closed=part.closed)
            path = Path(name, vertices, codes, _FILL if part.closed else None, Stroke(_INK, line, "round", "round"))
            children.append(Group(name, (path,)))
        root = Group("inbetween", (Group(figure.method, tuple(children), (1.0, 0.0, 0.0, 1.0, -x, -y)),))
        frames.append(Frame(size[0], size[1], root, Color.parse("#ffffff"), index, float(t)))
    return frames
