"""`vecfx bench --memory`: a long-lived library process going round many scenes, its
resident set after the first round against the later ones."""

from __future__ import annotations

import pytest

from vecfx import bench
from vecfx.bench import memory

SCENE = '[scene]\nwidth = {width}\nheight = 64\nframes = {frames}\n\n[[layer]]\neffect = "{effect}"\n'


def scene_files(folder) -> list[str]:
    paths = []
    for name, width, frames, effect in (("a-rain", 96, 6, "light-rain"), ("b-candle", 80, 3, "candle")):
        path = folder / f"{name}.toml"
        path.write_text(SCENE.format(width=width, frames=frames, effect=effect))
        paths.append(str(path))
    (folder / "notes.txt").write_text("not a scene")
    return paths


def test_sample_scenes_are_the_folders_scene_files_in_order(tmp_path):
    assert bench.sample_scenes(str(tmp_path)) == []
    written = scene_files(tmp_path)
    assert bench.sample_scenes(str(tmp_path)) == written


def test_a_long_run_goes_round_the_scenes_frame_after_frame(tmp_path, monkeypatch):
    drawn = []

    def recording(frame, fmt):
        drawn.append((frame.width, frame.index, fmt))
        return b""

    monkeypatch.setattr(memory, "to_bytes", recording)
    run = bench.long_run(scene_files(tmp_path), frames=5, formats=("png", "svg"))
    # One frame of each scene a round, each at its own size, every shot's frames spread
    # over the three rounds, until the count is reached in the last round.
    shown = [(width, index) for width, index, fmt in drawn if fmt == "png"]
    assert shown == [(96, 0), (80, 0), (96, 2), (80, 1), (96, 4)]
    assert [fmt for *_, fmt in drawn] == ["png", "svg"] * 5
    assert run["frames"] == 5 and run["scenes"] == 2 and len(run["rss_mb"]) == 3
    assert run["first_round_mb"] == run["rss_mb"][0] > 0
    assert run["growth_mb"] == pytest.approx(max(run["rss_mb"]) - run["rss_mb"][0])
    assert run["peak_rss_mb"] >= max(run["rss_mb"]) and run["seconds"] > 0


@pytest.mark.slow
def test_the_long_run_is_measured_in_a_fresh_process(tmp_path):
    run = bench.long_run_memory(scene_files(tmp_path), frames=4)
    assert run["frames"] == 4 and run["scenes"] == 2 and run["formats"] == ["png", "svg"]
    assert len(run["rss_mb"]) == 2 and 0 <= run["growth_mb"] < 100
