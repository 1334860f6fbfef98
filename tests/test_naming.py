"""File names as compositing tools write them: ####, %04d and {frame:04d} patterns, and a
start number that offsets the numbers without changing which frames are drawn."""

import json
import os

import pytest

from vecfx.cli import main
from vecfx.output.frames import PatternError, format_pattern

SMALL = ["render", "--effect", "river", "--size", "64x48", "--format", "png,json", "--quiet"]


def files(folder):
    return {name: (folder / name).read_bytes() for name in sorted(os.listdir(folder)) if name != "manifest.json"}


def manifest(folder):
    return json.loads((folder / "manifest.json").read_text())


@pytest.mark.parametrize("given, expected", [
    ("shot010_####", "shot010_{frame:04d}"),
    ("shot010_#", "shot010_{frame:01d}"),
    ("a##b###", "a{frame:02d}b{frame:03d}"),
    ("shot010_%04d", "shot010_{frame:04d}"),
    ("shot010_%d", "shot010_{frame:d}"),
    ("shot010_%5d", "shot010_{frame:5d}"),
    ("100%%_%03d", "100%_{frame:03d}"),
    ("take#2_%04d", "take#2_{frame:04d}"),          # with a %d field, a # is literal
    ("shot010_{frame:04d}#", "shot010_{frame:04d}#"),  # with braces, # and % are literal as before
])
def test_patterns_of_compositing_tools_become_format_fields(given, expected):
    assert format_pattern(given) == expected
    assert format_pattern(expected) == expected


@pytest.mark.parametrize("pattern", ["shot_%s", "shot_%", "shot_%4.2f", "shot_%-4d", "%x", "still", "50%_####"])
def test_malformed_patterns_exit_2_naming_the_flag_and_write_nothing(tmp_path, capsys, pattern):
    out = tmp_path / "out"
    assert main([*SMALL, "--frames", "0:2", "--name", pattern, "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert f"--name {pattern!r}" in error and "####" in error and "Traceback" not in error
    assert not out.exists()


def test_malformed_percent_is_a_pattern_error():
    with pytest.raises(PatternError, match="%d, %04d or %%"):
        format_pattern("shot_%q")


def test_hashes_percent_and_braces_name_the_same_files(tmp_path):
    for pattern in ("shot010_####", "shot010_%04d", "shot010_{frame:04d}"):
        assert main([*SMALL, "--frames", "8:10", "--name", pattern, "--out", str(tmp_path / pattern)]) == 0
    named = [files(tmp_path / pattern) for pattern in ("shot010_####", "shot010_%04d", "shot010_{frame:04d}")]
    assert sorted(named[0]) == ["shot010_0008.json", "shot010_0008.png", "shot010_0009.json", "shot010_0009.png"]
    assert named[0] == named[1] == named[2]


def test_start_number_offsets_the_names_not_the_frames(tmp_path):
    assert main([*SMALL, "--frames", "3:5", "--out", str(tmp_path / "plain")]) == 0
    assert main([*SMALL, "--frames", "3:5", "--name", "shot010_####", "--start-number", "1001",
                 "--out", str(tmp_path / "film")]) == 0
    plain, film = files(tmp_path / "plain"), files(tmp_path / "film")
    assert sorted(film) == ["shot010_1004.json", "shot010_1004.png", "shot010_1005.json", "shot010_1005.png"]
    assert film["shot010_1004.png"] == plain["frame_0003.png"]
    assert film["shot010_1005.png"] == plain["frame_0004.png"]
    # The JSON frame says which frame it draws: frame 3, whatever its file is called.
    assert json.loads(film["shot010_1004.json"])["frame"] == 3


def test_the_manifest_records_the_frame_drawn_and_the_file_number(tmp_path):
    assert main([*SMALL, "--frames", "3:5", "--name", "shot010_%04d", "--start-number", "1001",
                 "--out", str(tmp_path)]) == 0
    recorded = manifest(tmp_path)
    assert recorded["start_number"] == 1001
    assert sorted(recorded["frames"], key=int) == ["3", "4"]
    for index, entries in recorded["frames"].items():
        for fmt, entry in entries.items():
            assert entry["number"] == int(index) + 1001
            assert entry["file"] == f"shot010_{int(index) + 1001:04d}.{fmt}"


def test_resume_with_a_start_number_skips_complete_frames(tmp_path, capsys):
    arguments = [*SMALL[:-1], "--frames", "0:3", "--name", "shot_####", "--start-number", "1001",
                 "--out", str(tmp_path)]
    assert main(arguments) == 0
    (tmp_path / "shot_1002.png").unlink()
    stamp = (tmp_path / "shot_1001.png").stat().st_mtime_ns
    capsys.readouterr()
    assert main([*arguments, "--resume"]) == 0
    assert "2 already complete" in capsys.readouterr().out
    assert (tmp_path / "shot_1002.png").exists() and (tmp_path / "shot_1001.png").stat().st_mtime_ns == stamp


def test_resume_with_another_start_number_is_refused(tmp_path, capsys):
    assert main([*SMALL[:-1], "--frames", "0:2", "--start-number", "1001", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main([*SMALL[:-1], "--frames", "0:2", "--start-number", "2001", "--resume", "--out", str(tmp_path)]) == 2
    assert "--start-number 1001" in capsys.readouterr().err
    assert not (tmp_path / "frame_2001.png").exists()


def test_shards_with_a_start_number_together_are_the_full_render(tmp_path):
    common = [*SMALL, "--frames", "0:5", "--name", "shot_%04d", "--start-number", "101"]
    assert main([*common, "--out", str(tmp_path / "whole")]) == 0
    for shard in ("1/2", "2/2"):
        assert main([*common, "--shard", shard, "--out", str(tmp_path / "shared")]) == 0
    assert files(tmp_path / "shared") == files(tmp_path / "whole")
    assert manifest(tmp_path / "shared")["frames"] == manifest(tmp_path / "whole")["frames"]


@pytest.mark.parametrize("number", ["-1", "x"])
def test_a_bad_start_number_exits_2(tmp_path, capsys, number):
    assert main([*SMALL, "--start-number", number, "--out", str(tmp_path / "out")]) == 2
    assert "--start-number" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_longest_name_is_checked_at_the_offset_numbers(tmp_path, capsys):
    from vecfx.output.frames import STEM_BYTES

    pattern = "x" * (STEM_BYTES - 4) + "####"      # fits for 4 digits, not for 5
    assert main([*SMALL, "--frames", "0:2", "--name", pattern, "--start-number", "9999",
                 "--out", str(tmp_path / "out")]) == 2
    assert "file number 10000's name is longer" in capsys.readouterr().err
