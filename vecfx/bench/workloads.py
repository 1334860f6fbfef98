"""What the bench measures: the frame sizes, the named workloads, the scaling series, and
the one-layer scene every effect is timed in."""

from __future__ import annotations

from typing import Any

from .. import effects as effect_registry
from ..scene import Scene

DEFAULT_SIZES = ((500, 400), (1920, 1080))
# Named workloads the issues set targets for: (label, effect, size, parameters).
CASES: tuple[tuple[str, str, tuple[int, int], dict[str, Any]], ...] = (
    ("pavement 1280x720", "pavement", (1280, 720), {}),
    ("spray sheet 2000", "strokes", (1280, 720), {"count": 2000, "mode": "spray"}),
    ("heavy rain 1500 drops", "heavy-rain", (1920, 1080), {}),
)
# Model cost against element count: (effect, parameter, values giving ~10 to ~100k elements).
SCALING: tuple[tuple[str, str, list[Any]], ...] = (
    ("heavy-rain", "density", [[v, v, v] for v in (3, 30, 300, 1500, 5000)]),
    ("snow", "density", [[v, v, v] for v in (3, 30, 300, 3000, 20000)]),
    ("light-rain", "density", [2, 20, 200, 2000, 5000]),
    ("fire", "flames", [3, 7, 11, 15]),
    ("river", "wavelength", [64, 16, 4, 2]),
)


def effect_scene(name: str, width: int, height: int, frames: int, **params) -> Scene:
    """One layer of effect `name` (seed 1) on its own background, in screen space where it
    has one, with at least `frames` + 2 frames (a warm-up frame and the timed ones)."""
    model = effect_registry.get(name)
    scene = Scene(width=width, height=height, fps=24, frames=max(48, frames + 2), seed=1,
                  background=model.background, name=name)
    scene.add(name, space="screen" if "screen" in model.spaces else model.spaces[0], **params)
    return scene
