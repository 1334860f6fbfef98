"""What a scene reuses between frames: a still layer's drawing and occluders while the
camera and everything else they depend on stay put. Reuse never changes a byte: a frame
made alone, after others, or in another process is the same."""

import dataclasses
import hashlib
import subprocess
import sys

import pytest

from vecfx import effects as effect_registry
from vecfx.render import svg_bytes
from vecfx.scene import scene_from_dict

# A street of two houses in the rain: the camera stands still until frame 3, then moves.
STREET = {
    "scene": {"name": "street", "width": 160, "height": 90, "frames": 8, "seed": 5},
    "camera": {"position": {"keys": [[0, [0.0, 1.5, -6.0]], [3, [0.0, 1.5, -6.0]], [7, [1.5, 1.8, -5.0]]]},
               "look_at": [0.0, 1.0, 4.0]},
    "environment": {"wind": {"keys": [[0, 0.0], [7, 0.3]]}},          # changes every frame
    "layer": [
        {"effect": "props", "name": "houses", "space": "world",
         "params": {"solids": [{"shape": "box", "base": [-1.5, 0.0, 3.0], "size": [1.5, 1.5, 1.5]},
                               {"shape": "roof", "base": [1.5, 0.0, 5.0], "size": [1.5, 1.2, 1.5]}]}},
        {"effect": "heavy-rain", "name": "rain", "space": "world", "params": {"drops": 0.5}},
    ],
}


def _street(**changes):
    return scene_from_dict({**STREET, **changes})


@pytest.fixture
def counted(monkeypatch):
    """Calls to the props model's draw and occluders, by name."""
    calls = {"draw": 0, "occluders": 0}
    model = effect_registry.get("props")

    def counting(name, function):
        def counted_call(params, ctx):
            calls[name] += 1
            return function(params, ctx)
        return counted_call

    monkeypatch.setitem(effect_registry.registry(), "props", dataclasses.replace(
        model, draw=counting("draw", model.draw), occluders=counting("occluders", model.occluders)))
    return calls


def test_a_still_camera_reuses_a_still_layers_drawing_and_occluders(counted):
    """The wind changes every frame but reaches props only through their parameters
    (it does not): frames 0-3 build the houses once; each moving frame builds them anew."""
    scene = _street()
    first = [scene.frame(index) for index in range(4)]
    assert counted == {"draw": 1, "occluders": 1}
    assert all(frame.root.children[0] is first[0].root.children[0] for frame in first)
    scene.frame(4)
    scene.frame(5)
    assert counted == {"draw": 3, "occluders": 3}


def test_a_layer_keyed_by_the_frame_is_rebuilt(counted):
    """A layer whose values are keyframed gets new parameters each frame: nothing reused."""
    layers = [dict(STREET["layer"][0], params={**STREET["layer"][0]["params"],
                                               "haze": {"keys": [[0, 20.0], [7, 40.0]]}}), STREET["layer"][1]]
    scene = _street(layer=layers)
    for index in range(3):
        scene.frame(index)
    assert counted == {"draw": 3, "occluders": 3}


def _svg(scene, index: int) -> bytes:
    return svg_bytes(scene.frame(index))


def test_a_frame_made_alone_equals_it_made_in_any_order():
    in_order = _street()
    seen = {index: _svg(in_order, index) for index in (0, 1, 2, 3, 4, 5, 2, 6, 0)}
    for index, data in seen.items():
        assert _svg(_street(), index) == data, index


_OTHER_PROCESS = """
import hashlib, json, sys
from vecfx.render import svg_bytes
from vecfx.scene import scene_from_dict
scene = scene_from_dict(json.loads(sys.argv[1]))
print(" ".join(hashlib.sha256(svg_bytes(scene.frame(int(i)))).hexdigest() for i in sys.argv[2:]))
"""


def test_frames_are_the_same_in_another_process():
    import json

    scene = _street()
    frames = (2, 5)
    here = [hashlib.sha256(_svg(scene, index)).hexdigest() for index in (0, 1, *frames)][2:]
    there = subprocess.run([sys.executable, "-c", _OTHER_PROCESS, json.dumps(STREET), *map(str, frames)],
                           capture_output=True, text=True, check=True).stdout.split()
    assert there == here


def test_reused_values_are_one_per_layer_and_kind():
    """However many frames are made, the scene keeps at most the last drawing and the
    last occluders of each still layer."""
    scene = _street()
    for index in range(STREET["scene"]["frames"]):
        scene.frame(index)
    assert set(scene._drawings) == {("houses", "drawing"), ("houses", "occluders")}


def test_ground_cells_are_built_once_per_area_and_seed_node():
    """Rain's and snow's world tracks start from cells that depend only on the area, the
    places per cell and the layer's seed node: one build serves every frame, read-only."""
    import numpy as np

    from vecfx.control import Seeds
    from vecfx.effects._tracks import world_cells

    area = (-4.0, 1.0, 6.0, 9.0)
    ids, xz = world_cells(area, 3, Seeds(7).child("rain"))
    again = world_cells(list(area), 3, Seeds(7).child("rain"))       # equal values, other objects
    assert again[0] is ids and again[1] is xz and not xz.flags.writeable
    other_ids, other_xz = world_cells(area, 3, Seeds(7).child("snow"))
    assert np.array_equal(other_ids, ids) and not np.array_equal(other_xz, xz)
    assert not np.array_equal(world_cells(area, 4, Seeds(7).child("rain"))[0], ids)
