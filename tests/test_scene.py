import textwrap

import pytest

import vecfx
from vecfx.control import Track
from vecfx.params import ParamError
from vecfx.render import json_bytes


def write(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_load_scene_file(tmp_path):
    path = write(tmp_path, """
        [scene]
        name = "shot"
        width = 320
        height = 200
        fps = 12
        duration = 2.0
        seed = 3
        background = "#102030"
        [[layer]]
        effect = "river"
        name = "stream"
        start = 2
        end = 20
        [layer.params]
        speed = { keys = [[0, 0.5], [20, 2.0]], easing = "smooth" }
        water = { keys = [[0, "#8cc4ea"], [20, "#ff8844"]] }
        """)
    scene = vecfx.load(path)
    assert (scene.width, scene.height, scene.frames, scene.seed) == (320, 200, 24, 3)
    assert isinstance(scene.layers[0].params["speed"], Track)
    assert [child.name for child in scene.frame(5).root.children] == ["stream"]
    assert scene.frame(0).root.children == ()
    params = vecfx.effects.get("river").instantiate(scene.layers[0].params, 10)
    assert params.speed == pytest.approx(1.25)
    assert 0.5 < params.water.r < 1.0


@pytest.mark.parametrize("snippet, key", [
    ("[scene]\nwidth = 'wide'", "scene.width"),
    ("[scene]\nfps = 0", "scene.fps"),
    ("[scene]\ncolour = 1", "scene.colour"),
    ("[[layer]]\neffect = 'nope'", "layer[0].effect"),
    ("[[layer]]\nname = 'x'", "layer[0].effect"),
    ("[[layer]]\neffect = 'river'\nmystery = 1", "layer[0].mystery"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\ncap_size = 3", "layer[0].params.cap_size"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\nspeed = 'fast'", "layer[0].params.speed"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\nspeed = { keys = [[5, 1.0], [2, 0.5]] }",
     "layer[0].params.speed.keys"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\nspeed = { keys = [[0, 99.0]] }",
     "layer[0].params.speed.keys[0][1]"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\nstyle = { keys = [[0, 'plain']] }", "layer[0].params.style"),
    ("[[layer]]\neffect = 'river'\n[layer.params]\nleft_bank = [[0, 0], [1, 'a']]",
     "layer[0].params.left_bank[1][1]"),
    ("[[layer]]\neffect = 'river'\n[[layer]]\neffect = 'river'", "layer[1].name"),
])
def test_errors_name_the_key_path(tmp_path, snippet, key):
    path = write(tmp_path, snippet)
    with pytest.raises(vecfx.SceneError) as caught:
        vecfx.load(path)
    keys = [problem[0] for problem in caught.value.problems]
    assert key in keys, caught.value.problems
    assert str(path) in str(caught.value)


def test_all_problems_are_reported_together(tmp_path):
    path = write(tmp_path, "[scene]\nwidth = 1\n[[layer]]\neffect = 'river'\n[layer.params]\nfoam = -1\n")
    with pytest.raises(vecfx.SceneError) as caught:
        vecfx.load(path)
    assert {"scene.width"} <= {key for key, _ in caught.value.problems}


def test_toml_syntax_error_is_a_scene_error(tmp_path):
    with pytest.raises(vecfx.SceneError):
        vecfx.load(write(tmp_path, "[scene\nwidth=3"))


def test_python_api_matches_design():
    scene = vecfx.Scene(width=200, height=160, fps=24, frames=10, seed=7)
    scene.add("river", name="stream", speed=1.0)
    frame = scene.frame(4)
    assert frame.index == 4 and frame.time == pytest.approx(4 / 24)
    with pytest.raises(ParamError) as caught:
        scene.add("river", name="other", speed="x")
    assert caught.value.key == "layer[1].params.speed"


def test_random_access_equals_sequence():
    scene = vecfx.Scene(width=200, height=160, frames=30, seed=5)
    scene.add("river")
    in_order = [json_bytes(scene.frame(t)) for t in range(12)]
    fresh = vecfx.Scene(width=200, height=160, frames=30, seed=5)
    fresh.add("river")
    assert json_bytes(fresh.frame(11)) == in_order[11]
    assert json_bytes(fresh.frame(3)) == in_order[3]


def test_layer_seeds_follow_names_not_order():
    first = vecfx.Scene(width=200, height=160, seed=5)
    first.add("river", name="a")
    second = vecfx.Scene(width=200, height=160, seed=5)
    second.add("river", name="b", foam=0, cap_size=0)
    second.add("river", name="a")
    from vecfx.render import frame_to_json

    assert frame_to_json(first.frame(3))["root"]["children"][0] == frame_to_json(second.frame(3))["root"]["children"][1]


def test_background_can_be_animated():
    scene = vecfx.Scene(width=64, height=64, background={"keys": [[0, "#000000"], [10, "#ffffff"]]})
    assert scene.frame(5).background.r == pytest.approx(0.5)


def test_checked_frames_cover_every_frame_where_a_track_can_change():
    from vecfx.scene import checked_frames

    assert checked_frames(0, 48, None) == [0]
    assert checked_frames(0, 48, (10.0, 14.0)) == [0, 10, 11, 12, 13, 14, 47]
    assert checked_frames(0, 48, (2.5, 3.5)) == [0, 2, 3, 4, 47]
    assert checked_frames(5, 8, (-100.0, 100.0)) == [5, 6, 7]
    assert checked_frames(30, 20, (0.0, 10.0)) == [30]         # a layer starting after the scene ends


def test_frame_pixel_budget():
    vecfx.Scene(width=8192, height=8192)
    vecfx.Scene(width=16384, height=4096)
    for width, height, key in ((8193, 8192, "scene.width"), (4097, 16384, "scene.height")):
        with pytest.raises(ParamError) as caught:
            vecfx.Scene(width=width, height=height)
        assert caught.value.key == key


def test_layer_keys_in_params_are_parameters(tmp_path):
    """`[layer.params] name = ...` is a parameter of the effect (unknown here), not the layer's name."""
    path = write(tmp_path, "[[layer]]\neffect = 'river'\n[layer.params]\nname = 'x'\nstart = 3\n")
    with pytest.raises(vecfx.SceneError) as caught:
        vecfx.load(path)
    assert {key for key, _ in caught.value.problems} == {"layer[0].params.name"}


def test_add_layer_takes_parameters_as_a_mapping():
    scene = vecfx.Scene(width=200, height=160)
    scene.add_layer("river", "stream", params={"speed": 1.5})
    assert scene.layers[0].params["speed"] == 1.5
    with pytest.raises(ParamError) as caught:
        scene.add_layer(["river"])
    assert caught.value.key == "layer[1].effect"


def test_table_validators_of_one_argument_still_work():
    """Plugins' validators written before the layer's reach was passed take the value only."""
    from vecfx.params import Reach, table, validate_value

    def double(value):
        if not isinstance(value, list):
            raise ValueError("must be a list")
        return tuple(2 * v for v in value)

    spec = table(None, "a plugin's table", double).metadata["vecfx"]
    assert validate_value(spec, "params.doubled", [1, 2], Reach()) == (2, 4)
    with pytest.raises(ParamError, match="params.doubled"):
        validate_value(spec, "params.doubled", "x", Reach())
