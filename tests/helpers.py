"""Shared test helpers: rendering in every format, cross-renderer comparison, goldens."""

from __future__ import annotations

import io
import os
from pathlib import Path as FilePath

import numpy as np

from vecfx import effects, render
from vecfx.display import Dots, Group, Path

GOLDEN_DIR = FilePath(__file__).parent / "golden"
REGENERATE = os.environ.get("VECFX_REGENERATE_GOLDEN") == "1"


def png_pixels(data: bytes) -> np.ndarray:
    """(H, W, 4) float array in [0, 255] from PNG bytes."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"), dtype=np.float64)


def resvg_pixels(frame) -> np.ndarray:
    import resvg_py

    data = bytes(resvg_py.svg_to_bytes(svg_string=render.svg_bytes(frame).decode("utf-8"), dpi=96))
    return png_pixels(data)


def agreement(a: np.ndarray, b: np.ndarray) -> dict:
    """DESIGN.md §10's gate: mean abs diff, share off by >16, worst 20x20 tile mismatch."""
    diff = np.abs(a - b).max(axis=-1)
    mean = float(np.abs(a - b).mean())
    far = float((diff > 16).mean())
    # A pixel is "matched within 1 px" if some neighbour in the other image is within 32.
    matched = np.zeros(diff.shape, dtype=bool)
    height, width = diff.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            shifted = np.roll(np.roll(b, dy, axis=0), dx, axis=1)
            matched |= np.abs(a - shifted).max(axis=-1) <= 32
    worst = 0.0
    for y in range(0, height - 19, 20):
        for x in range(0, width - 19, 20):
            worst = max(worst, float((~matched[y:y + 20, x:x + 20]).mean()))
    return {"mean": mean, "far": far, "worst_tile": worst}


def assert_renderers_agree(frame) -> dict:
    cairo = png_pixels(render.png_bytes(frame))
    other = resvg_pixels(frame)
    assert cairo.shape == other.shape
    scores = agreement(cairo, other)
    assert scores["mean"] < 1.5, scores
    assert scores["far"] < 0.02, scores
    assert scores["worst_tile"] < 0.10, scores
    return scores


def check_golden(name: str, frame, tolerance: float = 2.0) -> None:
    """Compare the Cairo PNG of `frame` with tests/golden/NAME.png.

    Regenerate after an intended visual change with VECFX_REGENERATE_GOLDEN=1 pytest.
    """
    GOLDEN_DIR.mkdir(exist_ok=True)
    target = GOLDEN_DIR / f"{name}.png"
    data = render.png_bytes(frame)
    if REGENERATE or not target.exists():
        target.write_bytes(data)
        if not REGENERATE:
            raise AssertionError(f"golden image {target} was missing and has been written; re-run")
        return
    expected, actual = png_pixels(target.read_bytes()), png_pixels(data)
    assert expected.shape == actual.shape, f"{name}: size changed"
    difference = float(np.abs(expected - actual).mean())
    assert difference <= tolerance, (
        f"{name}: mean difference {difference:.2f} from the golden image; if the change is intended, "
        f"regenerate with VECFX_REGENERATE_GOLDEN=1 pytest")


def nodes(group, kind=None):
    """Every node under `group` (optionally only Paths or Dots)."""
    return [n for n in group.walk() if kind is None or isinstance(n, kind)]


def node_count(group) -> int:
    return sum(1 for n in group.walk() if isinstance(n, (Path, Dots)) and
               (len(getattr(n, "codes", ())) or len(getattr(n, "centers", ()))))


__all__ = ["Group", "agreement", "assert_renderers_agree", "check_golden", "node_count", "nodes",
           "png_pixels", "resvg_pixels"]


def assert_deterministic(make_scene, frame: int, others=(0, 3, 11), seeds=(None, 8)) -> None:
    """Determinism, random access and seed sensitivity of `make_scene(**kw)` at `frame`:
    two fresh scenes give the same bytes in every format; a scene that drew `others` first
    gives the same frame as a fresh one; another seed gives a different frame."""
    fresh = make_scene() if seeds[0] is None else make_scene(seed=seeds[0])
    first = {fmt: render.to_bytes(fresh.frame(frame), fmt) for fmt in render.FORMATS}
    again = make_scene() if seeds[0] is None else make_scene(seed=seeds[0])
    assert all(render.to_bytes(again.frame(frame), fmt) == data for fmt, data in first.items())
    busy = make_scene() if seeds[0] is None else make_scene(seed=seeds[0])
    for t in others:
        busy.frame(t)
    assert render.to_bytes(busy.frame(frame), "json") == first["json"]
    assert render.to_bytes(make_scene(seed=seeds[1]).frame(frame), "json") != first["json"]


def layer_model(scene, index: int, layer: int = 0):
    """(params, ctx) that layer `layer`'s effect draws frame `index` from, for tests of a
    model below its drawing."""
    chosen = scene.layers[layer]
    params = effects.get(chosen.effect).instantiate(chosen.params, index, scene.environment_at(index))
    return params, scene.context(chosen, index)
