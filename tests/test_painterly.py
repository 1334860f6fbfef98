"""The brush-based layers `painterly`, `pavement` and `strokes`: structure, temporal
coherence (still frames, boil), samples, bad input."""

from functools import partial
from pathlib import Path as FilePath

import numpy as np
import pytest

import vecfx
from vecfx.brush import Boil
from vecfx.display import Color, Dots, Path
from vecfx.effects import ParamError
from vecfx.render import frame_to_json, to_bytes

from helpers import nodes

SAMPLES = FilePath(__file__).parent.parent / "samples"
EFFECTS = ("painterly", "pavement", "strokes")
STROKES = [
    {"points": [[30, 60], [90, 30], [150, 70]], "width": 14, "profile": "leaf", "mode": "solid"},
    {"points": [[30, 120], [90, 90], [150, 130]], "width": 14, "profile": "bamboo", "mode": "spray"},
    {"points": [[30, 180], [90, 150], [150, 190]], "width": 14, "profile": [0.2, 1, 0.3], "mode": "wet",
     "colors": ["#aa3355", "#ffffff"], "weights": [3, 1], "footprint": "rect"},
]
POLYGONS = [
    {"points": [[20, 20], [120, 20], [120, 100], [20, 100]], "color": "#b59572", "normal": [0.2, 0.1, 1.0]},
    {"points": [[130, 30], [190, 40], [170, 120]], "color": "#6f8fb0", "outline": False},
]


@pytest.fixture(scope="module")
def brush_scene(effect_scene):
    """Brush layers are dense: a small shot keeps these tests quick."""
    return partial(effect_scene, frame_size=(200, 160), seed=3, frames=8)


def json_of(frame):
    return frame_to_json(frame)["root"]


@pytest.mark.parametrize("effect", EFFECTS)
def test_still_scene_gives_identical_frames(effect, brush_scene):
    still = brush_scene(effect)
    first = to_bytes(still.frame(0), "svg")
    assert all(to_bytes(still.frame(t), "svg") == first for t in (1, 5))
    assert to_bytes(still.frame(0), "png") == to_bytes(still.frame(7), "png")


@pytest.mark.parametrize("effect", EFFECTS)
@pytest.mark.parametrize("boil", [2, Boil(on=2, amplitude=1.5)])
def test_boil_redraws_every_on_frames(effect, boil, brush_scene):
    boiling = brush_scene(effect, boil=boil)
    frames = [json_of(boiling.frame(t)) for t in range(4)]
    assert frames[0] == frames[1] and frames[2] == frames[3]
    assert frames[1] != frames[2]


def test_boil_as_a_toml_table(brush_scene):
    boiling = brush_scene("pavement", boil={"on": 2, "amplitude": 1.0})
    assert json_of(boiling.frame(0)) == json_of(boiling.frame(1)) != json_of(boiling.frame(2))


def test_stroke_modes_and_order(brush_scene):
    layer = brush_scene("strokes", strokes=STROKES).frame(0).root.find("strokes/strokes")
    kinds = [(type(node).__name__, node.name.split("-")[0]) for node in layer.children]
    assert kinds == [("Path", "solid"), ("Dots", "spray"), ("Path", "wet"), ("Dots", "wet")]
    wet_outline, wet_dots = layer.children[2], layer.children[3]
    assert wet_outline.fill.a < 1.0 and len(wet_dots.centers) > 20
    solid = layer.children[0]
    assert set(np.unique(solid.codes)) == {0, 2, 3}          # Béziers only: resolution independent


def test_closed_strokes_paint_rings(brush_scene):
    ring = [[100 + 50 * np.cos(a), 80 + 30 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 7)[:-1]]
    layer = brush_scene("strokes", strokes=[{"points": ring, "closed": True, "width": 8, "mode": "wet",
                                       "profile": "constant"}]).frame(0).root.find("strokes/strokes")
    outline, particles = layer.children
    assert (outline.codes == 0).sum() == 2 and len(particles.centers) > 50
    radius = np.hypot((particles.centers[:, 0] - 100) / 50, (particles.centers[:, 1] - 80) / 30)
    assert np.all((radius > 0.8) & (radius < 1.2))


def test_spray_sheet_is_one_batch(brush_scene):
    sheet = brush_scene("strokes", frame_size=(400, 300), count=300, mode="spray")
    batch = sheet.frame(0).root.find("strokes/strokes").children
    assert len(batch) == 1 and isinstance(batch[0], Dots) and len(batch[0].centers) > 300 * 20


def test_pavement_blocks_are_lit_and_jittered_and_cover_the_frame(brush_scene):
    frame = brush_scene("pavement", frame_size=(320, 240)).frame(0)
    washes = [p for p in frame.root.find("pavement/wash").children if p.name.startswith("wash")]
    colors = {p.fill.rgba for p in washes}
    assert len(colors) >= 6
    flat = brush_scene("pavement", frame_size=(320, 240), lighting=0.0, color_jitter=0.0, tilt=0.0, depth=0.0).frame(0)
    flat_colors = {p.fill.rgba for p in flat.root.find("pavement/wash").children if p.name.startswith("wash")}
    assert len(flat_colors) == 1
    boundaries = frame.root.find("pavement/boundaries").children
    darkest_wash = min(sum(c[:3]) for c in colors)
    assert np.median([sum(p.fill.rgba[:3]) for p in boundaries]) < darkest_wash
    blocks = np.concatenate([p.vertices for p in washes])
    assert blocks[:, 0].min() < 0 and blocks[:, 0].max() > 320 and blocks[:, 1].min() < 0 and blocks[:, 1].max() > 240


def test_painterly_polygons_and_lines(brush_scene):
    lines = [{"points": [[10, 140], [190, 150]], "width": 3}, {"points": [[40, 130], [100, 110], [160, 135]],
                                                               "curve": True, "color": "#203040"}]
    frame = brush_scene("painterly", polygons=POLYGONS, lines=lines).frame(0)
    group = frame.root.find("painterly")
    assert len(group.find("lines").children) >= 2
    boundary_points = np.concatenate([p.vertices for p in group.find("boundaries").children])
    # Only the first polygon has an outline.
    assert boundary_points[:, 0].max() < 130


@pytest.mark.parametrize("effect,size", [(effect, size) for effect in EFFECTS
                                         for size in ((500, 400), (3840, 2160))])
def test_defaults_fill_the_frame_at_any_size(effect, size, brush_scene):
    """That the drawing stays on screen is test_contract's; that it spans the frame is the brushes'."""
    width, _ = size
    frame = brush_scene(effect, frame_size=size).frame(0)
    points = np.concatenate([n.vertices for n in nodes(frame.root, Path)]
                            + [n.centers for n in nodes(frame.root, Dots)])
    assert points[:, 0].min() < 0.2 * width and points[:, 0].max() > 0.8 * width


@pytest.mark.parametrize("sample", ["pavement.toml", "brushes.toml"])
def test_samples_render_in_every_format(sample):
    loaded = vecfx.load(SAMPLES / sample)
    assert (loaded.width, loaded.height) == (1280, 720)
    frame = loaded.frame(0)
    assert to_bytes(frame, "svg") == to_bytes(loaded.frame(loaded.frames - 1), "svg")
    svg = to_bytes(frame, "svg").decode()
    for layer in loaded.layers:
        assert f'inkscape:label="{layer.name}"' in svg
    assert to_bytes(frame, "pdf").startswith(b"%PDF") and to_bytes(frame, "png").startswith(b"\x89PNG")


def test_weights_without_colors_weigh_the_layers_two_colors(brush_scene):
    """A stroke without colors is painted in the layer's color and second_color: its
    weights are one per colour of those two."""
    stroke = {**STROKES[1], "weights": [0, 1], "variance": 0.0}
    spray = brush_scene("strokes", strokes=[stroke]).frame(0).root.find("strokes/strokes").children[0]
    second = np.array(Color.parse("#5a82bd").rgba)
    colors = spray.fill if isinstance(spray.fill, np.ndarray) else np.array([spray.fill.rgba])
    assert np.abs(colors - second).max() < 1 / 32      # every dot in the second colour
    with pytest.raises(ParamError, match="one weight per colour"):
        brush_scene("strokes", strokes=[{**STROKES[1], "weights": [1]}])


# The landscape's eleven polygons paint ten washes: its two window panes share one colour.
@pytest.mark.parametrize("given, polygons, lines", [({}, 10, True), ({"polygons": POLYGONS}, 2, False),
                                                    ({"lines": [{"points": [[0, 0], [50, 40]]}]}, 0, True)])
def test_the_landscape_is_drawn_whole_or_not_at_all(given, polygons, lines, brush_scene):
    frame = brush_scene("painterly", **given).frame(0)
    washes = [p for p in frame.root.find("painterly/wash").children if p.name.startswith("wash")]
    assert len(washes) == polygons
    assert bool(frame.root.find("painterly/lines").children) == lines


def test_brushes_sample_uses_every_mode_profile_and_footprint():
    loaded = vecfx.load(SAMPLES / "brushes.toml")
    strokes = [item for layer in loaded.layers for item in layer.params["strokes"]]
    assert {s.mode for s in strokes} == {"solid", "spray", "wet"}
    assert {"constant", "leaf", "bamboo"} <= {s.profile for s in strokes if isinstance(s.profile, str)}
    assert any(isinstance(s.profile, tuple) for s in strokes)
    assert {s.footprint for s in strokes} >= {"rect"}


@pytest.mark.parametrize("effect,params,key", [
    ("strokes", {"strokes": STROKES[:2] + [{**STROKES[2], "width": -1}]}, "strokes[2].width"),
    ("strokes", {"strokes": [{"width": 4}]}, "strokes[0].points"),
    ("strokes", {"strokes": [{"points": [[0, 0]]}]}, "strokes[0].points"),
    ("strokes", {"strokes": [{**STROKES[0], "profile": "oak"}]}, "strokes[0].profile"),
    ("strokes", {"strokes": [{**STROKES[0], "profile": [1, -1]}]}, "strokes[0].profile[1]"),
    ("strokes", {"strokes": [{**STROKES[0], "colors": ["#12"]}]}, "strokes[0].colors[0]"),
    ("strokes", {"strokes": [{**STROKES[0], "colors": ["#123", "#456"], "weights": [1]}]}, "strokes[0].weights"),
    ("strokes", {"strokes": [{**STROKES[0], "mode": "dry"}]}, "strokes[0].mode"),
    ("strokes", {"strokes": [{**STROKES[0], "brush": 3}]}, "strokes[0].brush"),
    ("strokes", {"strokes": [{**STROKES[0], "closed": True, "points": [[0, 0], [5, 5]]}]}, "strokes[0].points"),
    ("strokes", {"boil": 0}, "boil.on"),
    ("strokes", {"boil": "yes"}, "boil"),
    ("painterly", {"polygons": [POLYGONS[0], {"points": [[0, 0], [1, 1]], "color": "#fff"}]}, "polygons[1].points"),
    ("painterly", {"polygons": [{**POLYGONS[0], "color": "teal-ish"}]}, "polygons[0].color"),
    ("painterly", {"polygons": [{**POLYGONS[0], "normal": [0, 0, 0]}]}, "polygons[0].normal"),
    ("painterly", {"lines": [{"points": [[0, 0], [3, "x"]]}]}, "lines[0].points[1][1]"),
    ("painterly", {"light": [0, 0, 0]}, "light"),
    ("pavement", {"perspective": 0.95}, "perspective"),
    ("pavement", {"columns": 0}, "columns"),
])
def test_invalid_parameters_name_the_item(effect, params, key, brush_scene):
    with pytest.raises(ParamError) as error:
        brush_scene(effect, **params)
    assert key in str(error.value)


def test_still_drawings_are_reused_and_equal_a_fresh_build(brush_scene):
    still = brush_scene("pavement", seed=4)
    first = still.frame(0)
    again = still.frame(7)
    assert again.root.children[0] is first.root.children[0]           # reused, not rebuilt
    assert json_of(brush_scene("pavement", seed=4).frame(7)) == json_of(again)
    boiling = brush_scene("pavement", seed=4, boil=2)
    assert boiling.frame(2).root.children[0] is not boiling.frame(0).root.children[0]
    assert json_of(boiling.frame(3)) == json_of(brush_scene("pavement", seed=4, boil=2).frame(3))


def test_reused_drawings_are_not_sent_to_workers(brush_scene):
    import pickle

    still = brush_scene("strokes", seed=1)
    still.frame(0)
    assert "_drawing_cache" not in pickle.loads(pickle.dumps(still)).__dict__
