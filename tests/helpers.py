"""Shared test helpers: the one-layer scene factory, rendering in every format, cross-renderer
comparison, finiteness, determinism, goldens."""

from __future__ import annotations

import io
from pathlib import Path as FilePath

import numpy as np
import shapely

import vecfx
from vecfx import effects, render
from vecfx.display import Dots, Group, LinearGradient, Path, RadialGradient
from vecfx.geometry import sample_beziers
from vecfx.params import resolve_defaults

GOLDEN_DIR = FilePath(__file__).parent / "golden"


def png_pixels(data: bytes) -> np.ndarray:
    """(H, W, 4) float array in [0, 255] from PNG bytes."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"), dtype=np.float64)


def resvg_pixels(frame) -> np.ndarray:
    import resvg_py

    data = bytes(resvg_py.svg_to_bytes(svg_string=render.svg_bytes(frame).decode("utf-8"), dpi=96))
    return png_pixels(data)


def agreement(a: np.ndarray, b: np.ndarray) -> dict:
    """The resvg-vs-Cairo agreement gate: mean abs diff, share off by >16, worst 20x20 tile mismatch."""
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


def check_golden(name: str, frame, *, regenerate: bool, tolerance: float = 2.0) -> None:
    """Compare the Cairo PNG of `frame` with tests/golden/NAME.png, or rewrite it when
    `regenerate` (the `golden` fixture passes `pytest --regenerate-golden`)."""
    GOLDEN_DIR.mkdir(exist_ok=True)
    target = GOLDEN_DIR / f"{name}.png"
    data = render.png_bytes(frame)
    if regenerate or not target.exists():
        target.write_bytes(data)
        if not regenerate:
            raise AssertionError(f"golden image {target} was missing and has been written; look at it and re-run")
        return
    expected, actual = png_pixels(target.read_bytes()), png_pixels(data)
    assert expected.shape == actual.shape, f"{name}: size changed"
    difference = float(np.abs(expected - actual).mean())
    assert difference <= tolerance, (
        f"{name}: mean difference {difference:.2f} from the golden image; if the change is intended, "
        f"regenerate with pytest --regenerate-golden")


def nodes(group, kind=None):
    """Every node under `group` (optionally only Paths or Dots)."""
    return [n for n in group.walk() if kind is None or isinstance(n, kind)]


def outline_polygon(path, per_segment: int = 12):
    """The region a closed Path of one subpath of cubic segments fills, as a shapely polygon."""
    vertices = path.vertices
    count = (len(vertices) - 2) // 3
    beziers = np.stack([vertices[0:3 * count:3], vertices[1::3][:count], vertices[2::3][:count],
                        vertices[3::3][:count]], axis=1)
    return shapely.Polygon(sample_beziers(beziers, per_segment)).buffer(0)


def node_count(group) -> int:
    return sum(1 for n in group.walk() if isinstance(n, (Path, Dots)) and
               (len(getattr(n, "codes", ())) or len(getattr(n, "centers", ()))))


def effect_scene(effect: str, *, frame_size=(500, 400), fps: float = 24, frames: int = 48, seed: int = 7,
                 background=None, camera=None, environment=None, space: str | None = None, **layer) -> vecfx.Scene:
    """A scene of one layer of `effect`, framed as `vecfx render --effect` frames it: on the
    effect's own background, in screen space when the effect has one. `layer` holds the
    layer's parameters (and debug, name, start, end); the frame's size is `frame_size`
    because `width` and `height` are parameters of several effects."""
    model = effects.get(effect)
    width, height = frame_size
    scene = vecfx.Scene(width=width, height=height, fps=fps, frames=frames, seed=seed,
                        background=model.background if background is None else background,
                        camera=camera, environment=environment)
    scene.add(effect, space=space or ("screen" if "screen" in model.spaces else model.spaces[0]), **layer)
    return scene


class SceneFactory:
    """`effect_scene` as a fixture value: the same call, and a repr without a memory
    address, so what hypothesis prints about a test's arguments reads the same in every
    run."""

    def __call__(self, effect: str, **options) -> vecfx.Scene:
        return effect_scene(effect, **options)

    def __repr__(self) -> str:
        return "effect_scene"


def assert_finite(group) -> None:
    """Every number a backend reads under `group` is finite: coordinates, radii, widths,
    opacities, transforms, gradient geometry and per-dot colors."""
    for node in group.walk():
        where = f"{type(node).__name__} {node.name!r}"
        if isinstance(node, Group):
            assert np.isfinite(node.opacity) and 0 <= node.opacity <= 1, where
            assert node.transform is None or np.all(np.isfinite(node.transform)), where
        elif isinstance(node, Path):
            assert np.all(np.isfinite(node.vertices)), where
            assert node.stroke is None or (np.isfinite(node.stroke.width) and node.stroke.width >= 0), where
            for paint in (node.fill, None if node.stroke is None else node.stroke.paint):
                _assert_finite_paint(paint, where)
        elif isinstance(node, Dots):
            assert np.all(np.isfinite(node.centers)) and np.all(np.isfinite(node.radii)), where
            assert np.all(node.radii >= 0), where
            if isinstance(node.fill, np.ndarray):
                assert np.all(np.isfinite(node.fill)), where
            else:
                _assert_finite_paint(node.fill, where)


def _assert_finite_paint(paint, where: str) -> None:
    if isinstance(paint, LinearGradient):
        assert np.all(np.isfinite([*paint.start, *paint.end])), where
    elif isinstance(paint, RadialGradient):
        assert np.all(np.isfinite([*paint.center, paint.radius])), where
    if isinstance(paint, (LinearGradient, RadialGradient)):
        assert np.all(np.isfinite([offset for offset, _ in paint.stops])), where


__all__ = ["Group", "SceneFactory", "agreement", "assert_finite", "assert_renderers_agree", "check_golden",
           "effect_scene", "node_count", "nodes", "png_pixels", "resvg_pixels"]


def assert_deterministic(make_scene, frame: int, others=(0, 3, 11), seeds=(None, 8)) -> None:
    """Determinism, random access and seed sensitivity of `make_scene(**kw)` at `frame`:
    a fresh scene and another that drew `others` first give the same bytes in every
    format; another seed gives a different frame."""
    chosen = {} if seeds[0] is None else {"seed": seeds[0]}
    fresh = make_scene(**chosen).frame(frame)
    busy = make_scene(**chosen)
    for t in others:
        busy.frame(t)
    after_others = busy.frame(frame)
    for fmt in render.FORMATS:
        assert render.to_bytes(after_others, fmt) == render.to_bytes(fresh, fmt), fmt
    assert render.to_bytes(make_scene(seed=seeds[1]).frame(frame), "json") != render.to_bytes(fresh, "json")


def layer_model(scene, index: int, layer: int = 0):
    """(params, ctx) that layer `layer`'s effect draws frame `index` from, every default
    resolved as the registry resolves it, for tests of a model below its drawing."""
    chosen = scene.layers[layer]
    params = effects.get(chosen.effect).instantiate(chosen.params, index, scene.environment_at(index))
    context = scene.context(chosen, index)
    return resolve_defaults(params, context), context
