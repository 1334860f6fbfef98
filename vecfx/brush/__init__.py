"""Brush and painterly rendering, the library brush-based effects call (docs/models.md,
"Shared machinery").

- `spray`: the skeletal spray brush — `skeletons` (control points → guiding points),
  `stroke_outline` / `outline_beziers` (solid look: filled outlines, Béziers), and
  `spray_dots` (dry look: one batch of dots), batched over many strokes.
- `profiles`: width/density profiles along s (`constant`, `leaf`, `bamboo`, callables,
  sampled curves).
- `painterly`: `painterly_lines`, `painterly_curves` and `painterly_surface`.
- `shading`: palettes with weights, quantised colour variance, painterly N·L lighting.
- `boil`: the shared `boil` parameter kind (`validate_boil`, `boil_table`, `BOIL_DOC`) and
  `boil_key`.
- `nodes`: display nodes, one Path per distinct colour.
- `polygons`: batched ear-clipping triangulation, longest-edge subdivision, sampling.
- `keys`: element identities (stroke, footprint, k) packed into one id for the seeds.

Costs that shaped the API (Cairo backend, 2 cores): a Path costs ~60–80 µs whatever its
size, a small filled shape ~10–20 µs, a spray dot ~2–3 µs. So colours are quantised
(`shading.vary`, `shading.snap`) and items of one colour share a Path, and every function
takes a whole batch of strokes or polygons.

Everything is keyed by element identity (stroke, segment, polygon), never by frame, so a
still painterly scene gives byte-identical frames unless `boil` asks otherwise.
"""

from .boil import BOIL_DOC, Boil, boil_key, boil_seeds, still_until_boil, validate_boil, wobble
from .painterly import (
                        LineStyle,
                        Surface,
                        SurfaceStyle,
                        painterly_curves,
                        painterly_lines,
                        painterly_surface,
                        piece_patches,
)
from .profiles import PROFILES, bamboo, constant, leaf, sample_profile
from .shading import light
from .spray import FOOTPRINTS, MODES, SPRAYS, Brush, Spray, outline_beziers, skeletons, spray_dots, stroke_outline

__all__ = [
    "BOIL_DOC", "Boil", "Brush", "FOOTPRINTS", "LineStyle", "MODES", "PROFILES", "SPRAYS", "Spray",
    "Surface", "SurfaceStyle", "bamboo", "boil_key", "boil_seeds", "still_until_boil", "constant", "leaf", "light",
    "outline_beziers", "painterly_curves", "painterly_lines", "painterly_surface", "piece_patches", "sample_profile",
    "skeletons", "spray_dots", "stroke_outline", "validate_boil", "wobble",
]
