
from dataclasses import dataclass

import pytest

import vecfx
from vecfx.cli import main
from vecfx.display import Group
from vecfx.effects.base import FrameContext, register
from vecfx.environment import EnvironmentTracks
from vecfx.params import ParamError, number, point


@dataclass(frozen=True)
class _ProbeParams:
    """Records what it was given (test-only effect)."""
    lean: float = number(0.4, "lean", -1, 1)      # not the calm wind's 0.0: a rule misapplied shows
    where: tuple | None = point(None, "a position")


_SEEN = {}


@register("test-probe", _ProbeParams, environment={"lean": lambda env: env.wind}, spaces=("screen", "world"))
def _draw(params, ctx: FrameContext):
    _SEEN["params"], _SEEN["ctx"] = params, ctx
    return [Group("probe")]


@register("test-flat-probe", _ProbeParams)
def _draw_flat(params, ctx: FrameContext):
    return [Group("probe")]


def test_wind_angle_and_vector_forms():
    assert EnvironmentTracks.from_table({"wind": 0.25}).at(0).wind == 0.25
    vector = EnvironmentTracks.from_table({"wind": [15.0, 0.0, 0.0]}).at(0)
    assert vector.wind == pytest.approx(0.6)          # atan(15 / 15) = 45°, clamped to the 0.6 rad limit
    animated = EnvironmentTracks.from_table({"wind": {"keys": [[0, 0.0], [10, 0.4]]}})
    assert animated.at(5).wind == pytest.approx(0.2)
    light = EnvironmentTracks.from_table({"light": [0, 2, 0]}).at(0).light
    assert light == pytest.approx((0, 1, 0))


@pytest.mark.parametrize("table, key", [({"wind": 2.0}, "environment.wind"), ({"fog": 1}, "environment.fog"),
                                        ({"light": [0, 0, 0]}, "environment.light"),
                                        ({"ground": "low"}, "environment.ground")])
def test_bad_environment(table, key):
    with pytest.raises(ParamError) as caught:
        EnvironmentTracks.from_table(table)
    assert caught.value.key == key


def test_environment_reaches_layers_and_a_layers_own_value_wins():
    scene = vecfx.Scene(width=64, height=64, environment={"wind": {"keys": [[0, 0.0], [10, 0.5]]}})
    scene.add("test-probe", name="follows")
    scene.add("test-probe", name="own", lean=-0.3)
    scene.layer_group(scene.layers[0], 4)
    assert _SEEN["params"].lean == pytest.approx(0.2) and _SEEN["ctx"].environment.wind == pytest.approx(0.2)
    scene.layer_group(scene.layers[1], 4)
    assert _SEEN["params"].lean == -0.3


def test_without_an_environment_effect_defaults_stay():
    scene = vecfx.Scene(width=64, height=64)
    scene.add("test-probe")
    scene.frame(0)
    assert _SEEN["params"].lean == 0.4


def test_world_space_points_are_three_dimensional():
    scene = vecfx.Scene(width=64, height=64, camera={"position": [0, 1, -5]})
    scene.add("test-probe", space="world", where=[1, 2, 3])
    scene.frame(0)
    assert _SEEN["ctx"].space == "world" and _SEEN["params"].where == (1, 2, 3)
    assert _SEEN["ctx"].camera.position == (0, 1, -5)
    with pytest.raises(ParamError) as caught:
        scene.add("test-probe", name="flat", space="world", where=[1, 2])
    assert caught.value.key == "layer[1].params.where"
    with pytest.raises(ParamError) as caught:
        scene.add("test-flat-probe", name="r", space="world")
    assert caught.value.key == "layer[1].space"


def test_set_overrides_are_validated_like_the_file(tmp_path, capsys):
    scene_file = tmp_path / "s.toml"
    scene_file.write_text("[scene]\nwidth = 100\nheight = 80\nframes = 4\n"
                          "[[layer]]\neffect = 'river'\nname = 'stream'\n")
    out = tmp_path / "out"
    assert main(["render", str(scene_file), "--set", "layer.stream.params.speed=1.5", "--set", "scene.frames=2",
                 "--set", "environment.wind=0.2", "--format", "json", "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".json" and p.name != "manifest.json") == [
        "frame_0000.json", "frame_0001.json"]
    for setting, needle in [("layer.stream.params.speed=99", "layer[0].params.speed"),
                            ("layer.brook.params.speed=1", "no layer named 'brook'"),
                            ("environment.fog=1", "environment.fog"), ("weather.rain=1", "--set weather.rain"),
                            ("scene.colour=1", "scene.colour")]:
        assert main(["render", str(scene_file), "--set", setting, "--out", str(tmp_path / "x")]) == 2, setting
        assert needle in capsys.readouterr().err, setting
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("table, key", [
    ({"wind": {"keys": [0.1, 0.2]}}, "environment.wind.keys[0]"),          # bare numbers, not [frame, value]
    ({"wind": {"keys": [[0, [1, 0, 0]], [5, 0.2]]}}, "environment.wind.keys[1][1]"),  # a vector, then an angle
    ({"wind": {"keys": "soon"}}, "environment.wind.keys"),
    ({"light": {"keys": [[0, [1, 0, 0]], [10, [-1, 0, 0]]]}}, "environment.light"),   # through [0, 0, 0] at 5
])
def test_wind_and_light_tracks_of_the_wrong_shape(table, key):
    with pytest.raises(ParamError) as caught:
        vecfx.Scene(width=64, height=64, frames=20, environment=table)
    assert caught.value.key == key


def test_a_light_track_is_checked_at_every_frame_of_the_scene():
    tracks = EnvironmentTracks.from_table({"light": {"keys": [[0, [1, 0, 0]], [10, [-1, 0, 0]]]}})
    tracks.check([4, 6])                            # directions on both sides of the zero
    with pytest.raises(ParamError) as caught:
        tracks.check(range(10))
    assert "at frame 5" in caught.value.reason
