"""The parameter schema: declared defaults resolved before draw, records, words."""

from dataclasses import dataclass

import pytest

import vecfx
from vecfx import effects
from vecfx.control import Seeds
from vecfx.effects.base import FrameContext, register
from vecfx.params import (
    ParamError,
    derived,
    frame,
    item_list,
    number,
    point,
    record_field,
    resolve_defaults,
    specs,
)


@dataclass(frozen=True)
class _Bubbles:
    height: float = number(frame(0.7, "height"), "column height", 0, 1e6, units="px", world=2.5)
    radius: float = number(derived(lambda p, ctx: p.height / 60, "height / 60"), "bubble radius", 0, 1e6,
                           units="px")
    source: tuple = point((frame(0.5, "width"), frame(0.9, "height")), "where bubbles start")
    rise: float = number(48.0, "frames a bubble takes to rise", 2, 1e4)


def _context(space="screen", width=400, height=300):
    return FrameContext(index=0, fps=24, width=width, height=height, seeds=Seeds(1), space=space)


def test_defaults_are_resolved_from_the_frame_in_declaration_order():
    resolved = resolve_defaults(_Bubbles(), _context())
    assert resolved == _Bubbles(height=0.7 * 300, radius=0.7 * 300 / 60, source=(0.5 * 400, 0.9 * 300), rise=48.0)


def test_world_defaults_and_given_values_win():
    assert resolve_defaults(_Bubbles(), _context("world")).height == 2.5
    given = resolve_defaults(_Bubbles(height=30.0), _context())
    assert (given.height, given.radius) == (30.0, 0.5)


def test_resolved_parameters_resolve_to_themselves():
    once = resolve_defaults(_Bubbles(), _context())
    assert resolve_defaults(once, _context(width=999)) is once


def test_the_default_is_printed_from_the_declaration():
    known = specs(_Bubbles)
    assert known["height"].default_text(None) == "0.7 x frame height; world space: 2.5"
    assert known["radius"].default_text(None) == "height / 60"
    assert known["source"].default_text(None) == "[0.5 x frame width, 0.9 x frame height]"
    assert known["rise"].default_text(48.0) == "48"


def test_every_declared_default_resolves_in_every_space():
    """Each built-in effect's declared defaults give a value in each space it draws in."""
    for name in effects.names():
        model = effects.get(name)
        for space in model.spaces:
            resolved = resolve_defaults(model.params(), _context(space))
            unset = [key for key, spec in specs(model.params).items()
                     if spec.default_for(space) is not None and getattr(resolved, key) is None]
            assert not unset, (name, space, unset)


def test_a_frame_default_names_what_it_is_a_share_of():
    with pytest.raises(ValueError, match="size, width or height"):
        frame(0.5, "depth")


def test_records_use_the_parameter_validator():
    lights = item_list("lights", {"position": record_field("point", required=True, dimension=3),
                                  "width": record_field("number", low=0, low_open=True, units="units"),
                                  "colors": record_field("colors", default=())})
    good = lights([{"position": [0, 1, 2], "colors": "red"}])
    assert good[0].position == (0.0, 1.0, 2.0) and good[0].width is None and len(good[0].colors) == 1
    for value, message in [([{"position": [0, 1]}], r"lights\[0\]\.position: must be a point \[x, y, z\]"),
                           ([{"position": [0, 1, 2], "width": 0}], r"lights\[0\]\.width: must be a number > 0, got 0"),
                           ([{"position": [0, 1, 2], "colors": ["red", "nope"]}], r"lights\[0\]\.colors\[1\]"),
                           ([{"width": 1}], r"lights\[0\]\.position: missing")]:
        with pytest.raises(ValueError, match=message):
            lights(value)


def test_record_errors_reach_the_scene_with_the_layer_key():
    scene = vecfx.Scene(width=200, height=160, frames=2)
    with pytest.raises(ParamError, match=r"layer\[0\]\.params\.strokes\[0\]\.width"):
        scene.add("strokes", strokes=[{"points": [[0, 0], [50, 50]], "width": -1}])


def test_the_registry_hands_draw_cost_and_frame_key_concrete_values(monkeypatch):
    """A probe effect records what it is given: never an unset declared default."""
    seen = []

    def record(params, ctx):
        seen.append((params.height, params.radius, params.source))
        return 0.0

    @dataclass(frozen=True)
    class _Probe:
        height: float = number(frame(0.7, "height"), "column height", 0, 1e6, units="px")
        radius: float = number(derived(lambda p, ctx: p.height / 60, "height / 60"), "radius", 0, 1e6, units="px")
        source: tuple = point((frame(0.5, "width"), frame(0.9, "height")), "where bubbles start")

    def draw(params, ctx):
        record(params, ctx)
        return [vecfx.display.Group("probe")]

    monkeypatch.setitem(effects.base.registry(), "probe", None)
    register("probe", _Probe, parts=("probe",), cost=record, frame_key=record)(draw)
    scene = vecfx.Scene(width=400, height=300, frames=2)
    scene.add("probe")
    scene.frame(1)
    expected = (0.7 * 300, 0.7 * 300 / 60, (0.5 * 400, 0.9 * 300))
    assert seen and all(values == expected for values in seen)
    assert len(seen) >= 3      # the scene's cost check, the frame key and the drawing


def test_record_keys_may_derive_their_default_from_keys_before_them():
    shapes = item_list("solids", {"shape": record_field("choice", required=True, choices=("box", "ball")),
                                  "color": record_field("color", default=derived(
                                      lambda item, _: vecfx.Color.parse("#a52" if item.shape == "box" else "#fff"),
                                      "by shape"))})
    box, ball, red = shapes([{"shape": "box"}, {"shape": "ball"}, {"shape": "ball", "color": "red"}])
    assert (box.color, ball.color, red.color) == (vecfx.Color.parse("#a52"), vecfx.Color.parse("#fff"),
                                                  vecfx.Color.parse("red"))


def test_records_made_under_other_keys_are_checked_again():
    screen = item_list("lights", {"start": record_field("point", required=True)})
    world = item_list("lights", {"position": record_field("point", required=True, dimension=3)})
    made = screen([{"start": [1, 2]}])
    assert screen(made) is made
    with pytest.raises(ValueError, match="lights: must be a list of 1"):
        screen(())
    with pytest.raises(ValueError, match=r"lights\[0\]\.start: unknown key"):
        world(made)
