"""A scene's frames layer by layer, so the heavy parts of a shot are named: what each
composed layer costs to build and to draw, and what it holds.

A layer's model time is its drawing (`Scene.layer_group`), its solids (`Scene.occluders`,
props only) and its share of the composition, timed inside the `Scene.frame` call that
builds the frame. The composition — holding world-space marks out behind nearer props,
all layers at once — is what that call spends beyond the drawings and solids; it is
shared out by the time each layer takes composed alone against the frame's solids, so
the layers' model times add up to the frame's (means over the timed frames: medians
of parts do not add up). Raster time is the layer drawn alone on
a transparent frame-sized surface, and the frame's own is its background on that
surface. Paths, dots, Cairo calls and SVG bytes are counted on the first timed frame
showing the layer; the frame's own Cairo calls (background, root group) and SVG bytes
(the document around the layers) complete the whole frame's.
"""

from __future__ import annotations

import copy
import dataclasses
from collections import defaultdict
from typing import Any

import numpy as np

from ..composition import compose
from ..display import MOVE, Dots, Frame, Group, Path
from ..render import Renderer, cairo_backend, to_bytes
from ..scene import Scene, frame_passes
from .floor import cairo_calls, drawing_calls
from .stopwatch import mean_ms, timed

# Per layer: times (ms, means over the timed frames showing the layer: a layer's model is
# its draw + solids + compose, and the layers' models add up to the frame's mean), then counts.
LAYER_TIMES = ("model", "draw", "occluders", "compose", "raster")


class LeafCounter(Renderer):
    """Counts what a node draws: Path leaves, their subpaths, and dots."""

    def __init__(self):
        self.paths = self.subpaths = self.dots = 0

    def begin_group(self, group: Group, state=None) -> None:
        pass

    def end_group(self, group: Group, state=None) -> None:
        pass

    def draw_path(self, path: Path, state=None) -> None:
        self.paths += 1
        self.subpaths += int(np.count_nonzero(path.codes == MOVE))

    def draw_dots(self, dots: Dots, state=None) -> None:
        self.dots += len(dots.centers)


def drawn(node) -> dict[str, int]:
    """Path leaves, subpaths and dots below `node`."""
    counter = LeafCounter()
    counter.draw(node)
    return {"paths": counter.paths, "subpaths": counter.subpaths, "dots": counter.dots}


def elements(frame: Frame) -> int:
    """Drawn elements: subpaths plus dots."""
    counts = drawn(frame.root)
    return counts["subpaths"] + counts["dots"]


def _emptied(frame: Frame, background: bool) -> Frame:
    """`frame` without its layers (and without its background unless `background`)."""
    return dataclasses.replace(frame, root=Group(frame.root.name, ()),
                               background=frame.background if background else None)


class LayerClock:
    """Builds a scene's frames with `Scene.frame` itself and times what each frame asks of
    every layer. The scene's own `layer_group` and `occluders` are wrapped on a copy of
    the scene (the caller's is left as it is, and the copy starts with no drawings of its
    own), so the frame is built exactly as a render builds it."""

    def __init__(self, scene: Scene):
        self.scene = copy.copy(scene)
        self.layers = {layer.name: layer for layer in scene.layers}
        self.built: dict[str, dict[str, tuple[float, Any]]] = {}     # the last frame's, by layer name
        for piece in ("layer_group", "occluders"):
            setattr(self.scene, piece, self._timing(getattr(self.scene, piece), piece))
        self.times: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
        self.counts: dict[str, dict[str, int]] = {}
        self.own_raster: list[float] = []
        self.frame_counts: dict[str, int] | None = None

    def _timing(self, method, piece: str):
        def timed_piece(layer, index):
            seconds, result = timed(method, layer, index)
            self.built.setdefault(layer.name, {})[piece] = (seconds, result)
            return result
        return timed_piece

    def frame(self, index: int) -> Frame:
        """Frame `index`, built as `Scene.frame` builds it, its layers' pieces timed."""
        self.built = {}
        return self.scene.frame(index)

    def measure(self, frame: Frame, model_seconds: float) -> None:
        """Take the layers of `frame`, the frame last built, whose model took `model_seconds`:
        each layer's drawing and solids as the frame built them, its share of the
        composition, its raster; the frame's own raster (its background on the surface);
        counts on the first frame showing each layer."""
        groups = frame.root.children
        pieces = [(self.built[group.name]["layer_group"][0], self.built[group.name]["occluders"][0])
                  for group in groups]
        # The composition is what the frame spent beyond its layers' drawings and solids,
        # shared out by the time each layer takes composed alone.
        composition = max(0.0, model_seconds - sum(draw + solids for draw, solids in pieces))
        alone_seconds = [self._composing(group.name, frame.index) for group in groups]
        weights = alone_seconds if sum(alone_seconds) > 0 else [1.0] * len(groups)
        for group, (_, alone), (draw, solids), weight in zip(groups, frame_passes(frame), pieces, weights):
            times = self.times[group.name]
            share = composition * weight / sum(weights)
            for column, seconds in zip(LAYER_TIMES, (draw + solids + share, draw, solids, share)):
                times[column].append(seconds)
            times["raster"].append(timed(cairo_backend.raster, alone)[0])
            if group.name not in self.counts:
                self.counts[group.name] = self._counted(group, alone)
        document = _emptied(frame, background=True)
        self.own_raster.append(timed(cairo_backend.raster, document)[0])
        if self.frame_counts is None:
            self.frame_counts = {"cairo_calls": cairo_calls(document), "svg_bytes": len(to_bytes(document, "svg"))}

    def _composing(self, name: str, index: int) -> float:
        """Seconds to compose layer `name` alone with the frame's solids (its drawing and
        every layer's solids as the frame built them)."""
        solid_layers = [other for other, pieces in self.built.items()
                        if other != name and pieces["occluders"][1] is not None]
        names = [name, *solid_layers]
        seconds, _ = timed(compose, [self.built[n]["layer_group"][1] for n in names],
                           [self.layers[n].space for n in names], [self.built[n]["occluders"][1] for n in names],
                           self.scene.camera_at(index), self.scene.width, self.scene.height)
        return seconds

    @staticmethod
    def _counted(group: Group, alone: Frame) -> dict[str, int]:
        """What `group`, drawn alone as the frame `alone`, holds; the SVG document around
        it (an empty one's bytes) is the frame's, not the layer's."""
        counts = drawn(group)
        counts["cairo_calls"] = drawing_calls(group, alone.width, alone.height)
        counts["svg_bytes"] = len(to_bytes(alone, "svg")) - len(to_bytes(_emptied(alone, background=False), "svg"))
        return counts

    def rows(self) -> tuple[list[dict], dict]:
        """(one row per layer in drawing order, the frame's own row)."""
        rows = []
        for name, times in self.times.items():
            layer = self.layers[name]
            row: dict[str, Any] = {"layer": name, "effect": layer.effect, "space": layer.space}
            row.update({f"{column}_ms": mean_ms(times[column]) for column in LAYER_TIMES})
            row.update(self.counts[name])
            rows.append(row)
        return rows, {"raster_ms": mean_ms(self.own_raster), **(self.frame_counts or {})}
