"""The shared scene factory fixture: the helper's scenes, under a repr that is the same in
every run (hypothesis prints a test's arguments, fixtures included, in its reports)."""

from __future__ import annotations

from vecfx import render

import helpers


def test_the_effect_scene_fixture_reads_the_same_in_every_run(effect_scene):
    assert repr(effect_scene) == "effect_scene"
    ours = effect_scene("snow", frame_size=(64, 48), seed=3).frame(2)
    theirs = helpers.effect_scene("snow", frame_size=(64, 48), seed=3).frame(2)
    assert render.json_bytes(ours) == render.json_bytes(theirs)
