"""vecfx: stylised procedural effects animation, every frame written as vector art.

    import vecfx
    scene = vecfx.Scene(width=500, height=400, fps=24, frames=48, seed=7)
    scene.add("river")
    frame = scene.frame(12)                 # display-list Frame: pure data
    vecfx.render.png(frame, "f.png")
"""

from . import render
from .display import Color, Dots, Frame, Group, LinearGradient, Path, RadialGradient, Stroke
from .output import still as _still
from .scene import Layer, Scene, SceneError, load

# `render` returns bytes and writes no files; the documented one-liners that write one
# (vecfx.render.png(frame, "f.png"), svg, pdf, json) live above it, in output.still, and
# are attached to it here, where both are importable.
for _format in render.FORMATS:
    setattr(render, _format, getattr(_still, _format))
del _format

__version__ = "0.1.0"

__all__ = ["Color", "Dots", "Frame", "Group", "Layer", "LinearGradient", "Path", "RadialGradient",
           "Scene", "SceneError", "Stroke", "__version__", "load", "render"]
