"""Hostile scenes and parameters: each is refused with its key path named, or, where legal
but extreme, renders a bounded frame (time, memory, finite geometry). Never another error.

The table's rows are TOML documents (or pieces of them); `REFUSED` rows name the key the
SceneError must report, `BOUNDED` rows must render. A hypothesis test then mutates the
samples' documents and asserts the same of every mutation.
"""

from __future__ import annotations

import glob
import math
import os
import subprocess
import sys
import time
import tomllib
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings, strategies as st

import vecfx
from vecfx import render
from vecfx.display import Dots, Path
from vecfx.params import ELEMENTS_PER_FRAME, ParamError
from vecfx.scene import MAX_LAYERS, SceneError, scene_from_dict

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples")
SMALL = {"width": 160, "height": 120}


def layer(effect: str, space: str | None = None, **params) -> dict:
    table = {"effect": effect, "params": params}
    if space:
        table["space"] = space
    return table


def document(*layers, scene=None, **tables) -> dict:
    return {"scene": {"frames": 24, **(scene or {})}, "layer": list(layers), **tables}


def parsed(text: str) -> dict:
    return tomllib.loads(text)


SPEED_UP = {"keys": [[0, 1.0], [10, 6.0]]}

# (case, document, key path the error names)
REFUSED = [
    # Finite but huge values would overflow into NaN geometry: coordinates and lengths stay
    # within 64 x the frame's larger side (world: 1e6 units).
    ("bank point at 1e308", document(layer("river", left_bank=[[0, 0], [1e308, 100]],
                                           right_bank=[[100, 0], [200, 100]])), "layer[0].params.left_bank[1][0]"),
    ("bank point past the reach", document(layer("river", left_bank=[[0, 0], [40000, 100]],
                                                 right_bank=[[100, 0], [200, 100]])),
     "layer[0].params.left_bank[1][0]"),
    ("world bank point at 1e7", document(layer("river", "world", left_bank=[[0, 0, 0], [1e7, 0, 5]],
                                               right_bank=[[3, 0, 0], [4, 0, 5]])), "layer[0].params.left_bank[1][0]"),
    ("light rain width 1e308", document(layer("light-rain", width=1e308)), "layer[0].params.width"),
    ("light rain length 2**63", document(layer("light-rain", length=9223372036854775808)), "layer[0].params.length"),
    ("light rain length 1e6, width 1e-9", document(layer("light-rain", length=1e6, width=1e-9)),
     "layer[0].params.length"),
    ("smoke puffs height 1e15", document(layer("smoke-puffs", height=1e15)), "layer[0].params.height"),
    ("smoke puffs size 1e12", document(layer("smoke-puffs", size=1e12)), "layer[0].params.size"),
    ("snow flake radii 1e300", document(layer("snow", sizes=[1e298, 1e299, 1e300])), "layer[0].params.sizes[0]"),
    ("shimmer area 1e300", document(layer("shimmer", area=[0, 0, 1e300, 10])), "layer[0].params.area[2]"),
    ("ripples velocity 1e300", document(layer("ripples", velocity=[1e300, 0])), "layer[0].params.velocity[0]"),
    ("stroke point at 1e300", document(layer("strokes", strokes=[{"points": [[0, 0], [1e300, 5]]}])),
     "layer[0].params.strokes[0].points[1][0]"),
    ("stroke width past the reach", document(layer("strokes", strokes=[{"points": [[0, 0], [9, 5]], "width": 1e7}])),
     "layer[0].params.strokes[0].width"),
    ("profile sample above 1", document(layer("strokes", strokes=[{"points": [[0, 0], [9, 5]],
                                                                   "profile": [0, 1e300, 0]}])),
     "layer[0].params.strokes[0].profile[1]"),
    ("fire matrix x at 1e300", document(layer("fire", flames=3, matrix=[[[3, 1e300, 0, 80, 30, 100, 0],
                                                                          [1, 0, 30, 160, 35, 90, 2],
                                                                          [-2, 90, 0, 110, 30, 70, 4]]])),
     "layer[0].params.matrix[0][0]"),
    ("boil amplitude 1e300", document(layer("pavement", boil={"on": 2, "amplitude": 1e300})),
     "layer[0].params.boil.amplitude"),
    ("prop far away", document(layer("props", "world", solids=[{"shape": "box", "center": [1e7, 0, 0],
                                                                "size": [1, 1, 1]}])),
     "layer[0].params.solids[0].center[0]"),
    ("camera at 1e300", document(layer("snow"), camera={"position": [0, 1e300, -10]}), "camera.position[1]"),
    ("wind vector 1e300", document(layer("snow"), environment={"wind": [1e300, 0, 0]}), "environment.wind[0]"),
    ("a million points", document(layer("jet", points=[[i % 300, 5] for i in range(10001)])), "layer[0].params.points"),
    # Keyframe times must be finite and within ±10,000,000 frames.
    ("NaN key time", document(layer("river", speed={"keys": [[0, 1], [math.nan, 2]]})),
     "layer[0].params.speed.keys[1][0]"),
    ("infinite key time in an area", document(layer("snow", "world", area={"keys": [[0, [0, 0, 1, 1]],
                                                                                    [math.inf, [0, 0, 2, 2]]]})),
     "layer[0].params.area.keys[1][0]"),
    ("key time 1e12", document(layer("candle", size={"keys": [[0, 50], [1e12, 60]]})),
     "layer[0].params.size.keys[1][0]"),
    ("key time -inf on the camera", document(layer("snow"), camera={"fov": {"keys": [[-math.inf, 30], [5, 40]]}}),
     "camera.fov.keys[0][0]"),
    ("key that is a number", document(layer("river", speed={"keys": [[0, 1], 2.0]})), "layer[0].params.speed.keys[1]"),
    ("easing that is a list", document(layer("river", speed={"keys": [[0, 1]], "easing": ["smooth"]})),
     "layer[0].params.speed.easing"),
    ("keys that are a table", document(layer("river", speed={"keys": {"a": 1}})), "layer[0].params.speed.keys"),
    ("banks changing point count", document(layer("river", left_bank={"keys": [[0, [[0, 0], [5, 5]]],
                                                                               [9, [[0, 0], [5, 5], [9, 9]]]]},
                                                  right_bank=[[9, 0], [19, 9]])), "layer[0].params.left_bank.keys"),
    # Wrong types reaching code.
    ("effect a list", document({"effect": ["snow"]}), "layer[0].effect"),
    ("effect a table", document({"effect": {"name": "snow"}}), "layer[0].effect"),
    ("wind keys of bare numbers", document(layer("snow"), environment={"wind": {"keys": [0.1, 0.2]}}),
     "environment.wind.keys[0]"),
    ("wind keys of tables", document(layer("snow"), environment={"wind": {"keys": [{"a": 1}]}}),
     "environment.wind.keys[0]"),
    ("light a string", document(layer("props", "world"), environment={"light": "up"}), "environment.light"),
    ("light keyed through zero", document(layer("props", "world"),
                                          environment={"light": {"keys": [[0, [1, 0, 0]], [10, [-1, 0, 0]]]}}),
     "environment.light"),
    ("camera fov a string key", document(layer("snow"), camera={"fov": {"keys": [[0, 40], [10, "wide"]]}}),
     "camera.fov.keys[1][1]"),
    ("camera looking at itself", document(layer("snow"), camera={"position": [0, 0, 0], "look_at": [0, 0, 0]}),
     "camera.look_at"),
    ("camera flying through its target", document(layer("snow"), camera={
        "position": {"keys": [[0, [0, 0, -10]], [20, [0, 0, 10]]]}, "look_at": [0, 0, 0]}), "camera.look_at"),
    ("layer name a list", document({"effect": "snow", "name": ["a"]}), "layer[0].name"),
    ("layer start a string", document({"effect": "snow", "start": "0"}), "layer[0].start"),
    ("layer space a list", document({"effect": "snow", "space": ["world"]}), "layer[0].space"),
    ("layer debug a number", document({"effect": "snow", "debug": 1}), "layer[0].debug"),
    ("layer params a number", document({"effect": "snow", "params": 3}), "layer[0].params"),
    ("a parameter named like a layer key", document(layer("snow", start=3)), "layer[0].params.start"),
    ("layer a table, not an array", {"scene": {}, "layer": {"effect": "snow"}}, "layer"),
    ("scene a number", {"scene": 5, "layer": [layer("snow")]}, "scene"),
    ("choice a list", document(layer("river", style=["plain"])), "layer[0].params.style"),
    ("flag a string", document(layer("props", "world", solids=[{"shape": "box", "center": [0, 0, 0],
                                                                "size": [1, 1, 1], "outline": "yes"}])),
     "layer[0].params.solids[0].outline"),
    ("stroke points a string", document(layer("strokes", strokes=[{"points": "abc"}])),
     "layer[0].params.strokes[0].points"),
    ("world light given a screen start", document(layer("reflection", "world", lights=[{"start": [1, 2],
                                                                                        "end": [3, 4]}])),
     "layer[0].params.lights[0].start"),
    ("screen light given a position", document(layer("reflection", lights=[{"position": [1, 2, 3]}])),
     "layer[0].params.lights[0].position"),
    ("integer beyond 64 bits", document(layer("river", samples=2 ** 70)), "layer[0].params.samples"),
    # Names that SVG ids, labels and JSON cannot carry.
    ("control character in a layer name", document({"effect": "snow", "name": "snow\x01fall"}), "layer[0].name"),
    ("NUL in the scene name", document(layer("snow"), scene={"name": "shot\x00"}), "scene.name"),
    ("escape character in the scene name", document(layer("snow"), scene={"name": "\x1b[31mred"}), "scene.name"),
    ("a name 300 characters long", document({"effect": "snow", "name": "x" * 300}), "layer[0].name"),
    # Work a frame may take: parameters in range whose product is not.
    ("strokes count 20000, density 10000", document(layer("strokes", count=20000, density=10000, mode="spray"),
                                                    scene=SMALL), "layer[0].params.count"),
    ("light rain length 10000", document(layer("light-rain", length=10000), scene=SMALL), "layer[0].params.length"),
    ("strokes count 20000", document(layer("strokes", count=20000), scene=SMALL), "layer[0].params.count"),
    ("light rain at its largest density", document(layer("light-rain", density=5000), scene=SMALL),
     "layer[0].params.density"),
    ("snow flakes the frame's size", document(layer("snow", sizes=[3000, 6000, 10000]), scene=SMALL),
     "layer[0].params.sizes"),
    ("shimmer density 100 at 1080p", document(layer("shimmer", density=100), scene={"width": 1920, "height": 1080}),
     "layer[0].params.density"),
    ("snow world over a huge area", document(layer("snow", "world", area=[-5e5, -5e5, 5e5, 5e5])),
     "layer[0].params.area"),
    ("world rain under a far camera", document(layer("heavy-rain", "world"), camera={"position": [0, 2, -9e5]}),
     "layer[0].params"),
    ("pavement of dense blocks", document(layer("pavement", columns=60, rows=120, particles=200)),
     "layer[0].params.columns"),
    ("layers that together go past the budget",
     document(*[dict(layer("shimmer", density=8), name=f"glitter-{i}") for i in range(8)],
              scene={"width": 1920, "height": 1080}), "layer[5].params.density"),
    ("frame of 16384 x 16384", document(layer("snow"), scene={"width": 16384, "height": 16384}), "scene.width"),
    ("frame taller than the budget", document(layer("snow"), scene={"width": 4100, "height": 16384}),
     "scene.height"),
    ("frame wider than 16384", document(layer("snow"), scene={"width": 100000, "height": 100}), "scene.width"),
    ("more layers than a scene holds", document(*[dict(layer("candle"), name=f"c{i}") for i in range(MAX_LAYERS + 1)]),
     "layer"),
    # Limits between parameters hold at every frame, not at the first only.
    ("river speed past wavelength / 3 at frame 7", document(layer("river", wavelength=12, speed=SPEED_UP)),
     "layer[0].params.speed"),
    ("torch sway past the wind limit later", document(layer("fire", wind=0.3, sway={"keys": [[0, [0.1, 24]],
                                                                                           [30, [0.5, 24]]]})),
     "layer[0].params.sway"),
    ("snow gust past the tilt limit later", document(layer("snow", angle={"keys": [[0, 0.2], [20, 1.0]]},
                                                           gust=[0.5, 2])), "layer[0].params.gust"),
    ("jet speed past wavelength / 2 later", document(layer("jet", wavelength=8, speed={"keys": [[0, 2], [12, 6]]})),
     "layer[0].params.speed"),
    ("wind from the environment past the limit later", document(
        layer("fire", sway=[0.4, 24]), environment={"wind": {"keys": [[0, 0.0], [16, 0.5]]}}), "layer[0].params.sway"),
]

# (case, document): legal but extreme, rendered at 160x120.
BOUNDED = [
    ("bank points at the reach", document(layer("river", left_bank=[[-10000, -9000], [10000, 9000]],
                                                right_bank=[[-9000, -10000], [10000, 9500]]), scene=SMALL)),
    ("reflection in world space", document(layer("reflection", "world"), scene=SMALL)),
    ("world reflection with lamps and ends", document(layer("reflection", "world", lights=[
        {"position": [0, 3, 15], "end": [0, 0, 2]}, {"position": [1e5, 3, 15]}]), scene=SMALL)),
    ("huge smoke puffs", document(layer("smoke-puffs", size=9000, height=9000), scene=SMALL)),
    ("strokes count 500", document(layer("strokes", count=500), scene=SMALL)),
    ("light rain at a tenth of its largest density", document(layer("light-rain", density=500), scene=SMALL)),
    ("heavy rain at every slot", document(layer("heavy-rain", density=[5000, 5000, 5000], length=10000,
                                                width=10000), scene=SMALL)),
    ("snow with large flakes and endless gusts", document(layer("snow", sizes=[30, 60, 100], gust=[0.3, 1e6]),
                                                          scene=SMALL)),
    ("jet at the reach", document(layer("jet", nozzle=[-10000, 10000], exit_speed=1e6, gravity=-1e6, flight=30),
                                  scene=SMALL)),
    ("camera far from world rain", document(layer("heavy-rain", "world", area=[0, 0, 10, 10]),
                                            camera={"position": [0, 9e5, -9e5]}, scene=SMALL)),
    ("props right at the lens", document(layer("props", "world", solids=[
        {"shape": "box", "center": [0, 2, -9.95], "size": [1e5, 1e5, 0.01]},
        {"shape": "ellipsoid", "center": [0, 2, -9.8], "radius": 0.1}]), scene=SMALL)),
    ("ripples from a far outline", document(layer("ripples", outline=[[-10000, 0], [0, 10000], [10000, 0]],
                                                  max_radius=10000, width=10000), scene=SMALL)),
    ("fire taller than the frame", document(layer("fire", width=10000, height=10000), scene=SMALL)),
    ("key times at the limits", document(layer("river", speed={"keys": [[-1e7, 0.1], [1e7, 0.2]]}), scene=SMALL)),
    ("layers up to the limit", document(*[dict(layer("candle"), name=f"c{i}") for i in range(MAX_LAYERS)],
                                        scene=SMALL)),
]


def refusal(data: dict) -> SceneError:
    with pytest.raises(SceneError) as caught:
        scene_from_dict(data, "hostile.toml")
    return caught.value


@pytest.mark.parametrize("case, data, key", REFUSED, ids=[row[0] for row in REFUSED])
def test_refused_with_the_key_named(case, data, key):
    error = refusal(data)
    assert key in [problem[0] for problem in error.problems], error.problems
    assert all(problem[0] and problem[1] for problem in error.problems)


def finite_geometry(frame) -> bool:
    """Every coordinate and radius of the display list is a finite number."""
    for node in frame.root.walk():
        arrays = (node.vertices,) if isinstance(node, Path) else (node.centers, node.radii) \
            if isinstance(node, Dots) else ()
        if not all(np.isfinite(array).all() for array in arrays):
            return False
    return True


def peak_rss_reset() -> bool:
    """Restart this process's peak resident size (Linux: /proc/self/clear_refs); False if unsupported."""
    try:
        with open("/proc/self/clear_refs", "w") as stream:
            stream.write("5")
        return True
    except OSError:
        return False


def peak_rss_mb() -> float:
    with open("/proc/self/status") as stream:
        line = next(line for line in stream if line.startswith("VmHWM:"))
    return int(line.split()[1]) / 1024


def assert_bounded(scene, frames=(0, 1), seconds: float = 20.0, megabytes: float = 1000.0) -> None:
    """Frames build and render (PNG, SVG, JSON) in bounded CPU time and peak memory, with
    finite geometry and without numpy overflow or invalid-value warnings."""
    measured = peak_rss_reset()
    began = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for index in frames:
            frame = scene.frame(index)
            assert finite_geometry(frame)
            for fmt in ("png", "svg", "json"):
                render.to_bytes(frame, fmt)
    assert time.process_time() - began < seconds
    if measured:
        assert peak_rss_mb() < megabytes


@pytest.mark.parametrize("case, data", BOUNDED, ids=[row[0] for row in BOUNDED])
def test_extreme_but_legal_renders_bounded(case, data):
    assert_bounded(scene_from_dict(data, "extreme.toml"))


def test_every_case_has_its_own_name():
    """The table's ids: one per case (89 tried: REFUSED rows refused, BOUNDED rows rendered)."""
    names = [row[0] for row in REFUSED + BOUNDED]
    assert len(names) == len(set(names)) and REFUSED and BOUNDED


# --- files ---------------------------------------------------------------------------

def test_scene_file_that_is_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('[scene]\nname = "caf\u00e9"\n'.encode("latin-1"))
    with pytest.raises(SceneError) as caught:
        vecfx.load(path)
    assert caught.value.problems[0][0] == "(file)" and str(path) in str(caught.value)


@pytest.mark.parametrize("depth", [40, 600, 5000])
def test_deep_nesting_is_refused_naming_the_file(tmp_path, depth):
    path = tmp_path / "deep.toml"
    path.write_text(f"[[layer]]\neffect = \"river\"\n[layer.params]\nspeed = {'[' * depth}1{']' * depth}\n")
    with pytest.raises(SceneError) as caught:
        vecfx.load(path)
    assert str(path) in str(caught.value)
    key = caught.value.problems[0][0]
    assert key == "(syntax)" or key.startswith("layer[0].params.speed[0][0]"), key


def test_scene_file_that_is_a_folder(tmp_path):
    with pytest.raises(SceneError) as caught:
        vecfx.load(tmp_path)
    assert caught.value.problems[0][0] == "(file)"


# --- the command line: exit 2, no traceback, nothing written --------------------------

CLI_ROWS = [row for row in REFUSED if row[0] in {
    "bank point at 1e308", "NaN key time", "effect a list", "wind keys of bare numbers", "light rain length 10000",
    "frame of 16384 x 16384", "control character in a layer name", "river speed past wavelength / 3 at frame 7"}]


def toml_text(data: dict) -> str:
    """A TOML document for the few value kinds the CLI rows use."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float) and not math.isfinite(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):     # a basic string, every character outside printable ASCII escaped
            return '"' + "".join(c if " " <= c <= "~" and c not in '"\\' else f"\\u{ord(c):04x}" for c in v) + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"

    lines = []
    for table in ("scene", "camera", "environment"):
        if isinstance(data.get(table), dict):
            lines.append(f"[{table}]")
            lines += [f"{k} = {value(v)}" for k, v in data[table].items()]
    for entry in data.get("layer", []):
        lines.append("[[layer]]")
        lines += [f"{k} = {value(v)}" for k, v in entry.items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("case, data, key", CLI_ROWS, ids=[row[0] for row in CLI_ROWS])
@pytest.mark.parametrize("command", ["validate", "render"])
def test_cli_exits_2_naming_the_key_and_writes_nothing(tmp_path, case, data, key, command):
    path = tmp_path / "hostile.toml"
    path.write_text(toml_text(data))
    out = tmp_path / "out"
    args = [sys.executable, "-m", "vecfx.cli", command, str(path)]
    if command == "render":
        args += ["--out", str(out), "--frames", "0:2", "--quiet"]
    result = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert key in result.stderr and "Traceback" not in result.stderr and "internal error" not in result.stderr
    assert not out.exists()


# --- every limit between parameters, at every frame -------------------------------------

def test_cross_field_limits_are_checked_over_the_whole_keyframed_range():
    scene = vecfx.Scene(width=200, height=160, frames=30)
    with pytest.raises(ParamError) as caught:
        scene.add("river", wavelength=12, speed=SPEED_UP)
    assert caught.value.key == "layer[0].params.speed" and "at frame 7" in caught.value.reason
    # The same track ending within the limit passes, and every frame then builds.
    scene.add("river", wavelength=12, speed={"keys": [[0, 1.0], [10, 4.0]]})
    for index in range(30):
        scene.frame(index)


def test_layers_outside_their_range_are_not_held_to_it():
    """A layer that ends before its track goes past a limit is valid: it never draws there."""
    scene = vecfx.Scene(width=200, height=160, frames=30)
    scene.add("river", wavelength=12, speed=SPEED_UP, end=7)
    assert scene.layers[0].end == 7


def test_the_element_budget_counts_what_the_frames_draw():
    """The estimate follows the display list: within a small factor of the elements drawn."""
    from vecfx.effects import _cost

    for effect, params in (("light-rain", {"density": 400}), ("strokes", {"count": 300, "mode": "spray"}),
                           ("shimmer", {"density": 3}), ("snow", {}), ("river", {"foam": 60})):
        scene = vecfx.Scene(width=500, height=400, frames=4)
        added = scene.add(effect, **params)
        frame = scene.frame(2)
        drawn = sum(_cost.DOT * len(node.centers) if isinstance(node, Dots) else len(node.vertices)
                    for node in frame.root.walk() if isinstance(node, (Dots, Path)))
        assert 0.5 * drawn < scene._elements[added.name] < 4 * drawn + 2000, (effect, drawn)
    assert ELEMENTS_PER_FRAME == 1_000_000


# --- hypothesis: mutated samples are refused or render bounded -------------------------

def _paths(value, path=()):
    """Every (path, value) of a document, tables and arrays included."""
    yield path, value
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _paths(item, path + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _paths(item, path + (index,))


def _replaced(data, path, new):
    if not path:
        return new
    head, rest = path[0], path[1:]
    if isinstance(data, dict):
        return {**data, head: _replaced(data[head], rest, new)}
    return [_replaced(item, rest, new) if index == head else item for index, item in enumerate(data)]


def _sample_documents() -> list[dict]:
    documents = []
    for path in sorted(glob.glob(os.path.join(SAMPLES, "*.toml"))):
        with open(path, "rb") as stream:
            data = tomllib.load(stream)
        # Small, short renders: the mutation decides the rest.
        data["scene"] = {**data.get("scene", {}), "width": 96, "height": 72}
        data["scene"].pop("duration", None)
        data["scene"]["frames"] = 4
        documents.append(data)
    return documents


DOCUMENTS = _sample_documents()
HOSTILE_VALUES = st.one_of(
    st.sampled_from([0, -1, 1e308, -1e308, 1e-308, 2 ** 63, -(2 ** 63), 2 ** 80, math.nan, math.inf, -math.inf,
                     1e6, 1e7, 0.5, "", "x\x01y", "\x00", "#zzz", True, [], {}, [[]], [1e308, 1e308],
                     [[0, 1], [math.nan, 2]], {"keys": [0.1, 0.2]}, {"keys": [[0, 1], [1e12, 2]]},
                     {"keys": []}, {"keys": [[5, 1], [2, 1]]}, {"easing": "smooth"}, {"keys": [[0, "a"]]},
                     ["snow"], {"effect": "snow"}]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2 ** 70), max_value=2 ** 70),
    st.text(max_size=8),
    st.lists(st.floats(min_value=-1e9, max_value=1e9), max_size=5),
    st.recursive(st.integers(0, 3), lambda inner: st.lists(inner, max_size=2), max_leaves=4),
)


@st.composite
def _mutation(draw, old):
    """A new value for `old`: mostly a number scaled far out of its usual size (the
    legal-but-extreme cases), else a hostile value of any type."""
    if isinstance(old, (int, float)) and not isinstance(old, bool) and draw(st.booleans()):
        factor = draw(st.sampled_from([0, -1, -1e3, 1e-9, 1e-3, 0.5, 3, 10, 100, 1e3, 1e5, 1e9, 1e300]))
        scaled = old * factor
        return int(scaled) if isinstance(old, int) and float(scaled).is_integer() and abs(scaled) < 2 ** 80 else scaled
    return draw(HOSTILE_VALUES)


@st.composite
def mutated_documents(draw):
    data = draw(st.sampled_from(DOCUMENTS))
    for _ in range(draw(st.integers(1, 3))):
        paths = [(path, value) for path, value in _paths(data) if path]
        leaves = [(path, value) for path, value in paths if not isinstance(value, (dict, list))]
        path, old = draw(st.sampled_from(leaves if leaves and draw(st.integers(0, 4)) else paths))
        data = _replaced(data, path, draw(_mutation(old)))
    return data


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_documents())
def test_mutated_samples_are_refused_or_render_bounded(data):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)     # overflow or NaN while validating is a bug too
            scene = scene_from_dict(data, "mutated.toml")
    except SceneError as error:
        assert error.problems and all(key and reason for key, reason in error.problems)
        event("refused")
        return
    event("rendered")
    assert_bounded(scene, frames=(0, scene.frames - 1), seconds=30.0)
