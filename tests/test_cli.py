import os
import subprocess
import sys

import pytest

from vecfx.cli import main


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "vecfx.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow
def test_demo_writes_png_svg_pdf(tmp_path):
    result = run("demo", "--out", str(tmp_path / "demo"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    files = sorted(f for f in os.listdir(tmp_path / "demo") if f != "manifest.json")
    assert len(files) == 48 * 3 and files[0] == "frame_0000.pdf"
    assert str(tmp_path / "demo") in result.stdout


def test_render_effect_with_params_and_formats(tmp_path, capsys):
    code = main(["render", "--effect", "river", "--param", "speed=1.5", "--param", "style=gradient",
                 "--frames", "2:4", "--format", "json,svg", "--size", "320x240", "--out", str(tmp_path), "--quiet"])
    assert code == 0
    assert sorted(os.listdir(tmp_path)) == ["frame_0002.json", "frame_0002.svg", "frame_0003.json", "frame_0003.svg",
                                            "manifest.json"]


def test_name_pattern(tmp_path):
    assert main(["render", "--effect", "river", "--frames", "0:1", "--name", "shot010_{frame:05d}",
                 "--out", str(tmp_path), "--quiet"]) == 0
    assert sorted(os.listdir(tmp_path)) == ["manifest.json", "shot010_00000.png", "shot010_00000.svg"]


@pytest.mark.parametrize("args, needle", [
    (["render", "--effect", "river", "--param", "speed=99"], "layer[0].params.speed"),
    (["render", "--effect", "river", "--param", "cap_front=[0.6, 0.2]"], "layer[0].params.cap_front"),
    (["render", "--effect", "river", "--param", "water=\"#12\""], "layer[0].params.water"),
    (["render", "--effect", "river", "--param", "nonsense"], "--param"),
    (["render", "--effect", "nothing"], "unknown effect"),
    (["render", "--effect", "river", "--size", "5x5"], "--size"),
    (["render", "--effect", "river", "--format", "gif"], "--format"),
    (["render", "--effect", "river", "--frames", "9:3"], "--frames"),
    (["render", "--effect", "river", "--name", "fixed"], "--name"),
    (["render", "missing.toml"], "no such file"),
    (["render"], "SCENE"),
    (["frobnicate"], "invalid choice"),
])
def test_user_errors_exit_2_and_write_nothing(tmp_path, capsys, args, needle):
    out = tmp_path / "out"
    code = main([*args, "--out", str(out)] if args[0] == "render" else args)
    captured = capsys.readouterr()
    assert code == 2
    assert needle in captured.err
    assert "Traceback" not in captured.err
    assert not out.exists()


def test_every_river_parameter_rejects_bad_values(capsys):
    from vecfx import effects
    from vecfx.params import specs

    bad_values = {"number": "'x'", "integer": "1.5", "choice": "'nope'", "color": "'#1'", "points": "[[0, 0]]",
                  "interval": "[0.9, 0.1]", "flag": "3"}
    for key, spec in specs(effects.get("river").params).items():
        code = main(["render", "--effect", "river", "--param", f"{key}={bad_values[spec.kind]}",
                     "--out", "/nonexistent/x"])
        assert code == 2, key
        assert f"params.{key}" in capsys.readouterr().err, key


def test_effects_listing_and_detail(capsys):
    assert main(["effects"]) == 0
    assert "river" in capsys.readouterr().out
    assert main(["effects", "river"]) == 0
    detail = capsys.readouterr().out
    assert "cap_front" in detail and "[0.25, 0.55]" in detail and "in [0, 1]" in detail
    assert "groups: banks, water, horizontal-waves, vertical-waves, caps, foam" in detail


def test_validate(tmp_path, capsys):
    samples = os.path.join(os.path.dirname(os.path.dirname(__file__)), "samples")
    assert main(["validate", os.path.join(samples, "river.toml")]) == 0
    bad = tmp_path / "bad.toml"
    bad.write_text("[[layer]]\neffect = 'river'\n[layer.params]\nwavelength = 0\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: layer[0].params.wavelength: must be an integer in [2, 1000]" in err


@pytest.mark.slow
def test_workers_give_identical_files(tmp_path):
    for workers in ("1", "2"):
        assert main(["render", "--effect", "river", "--frames", "0:4", "--workers", workers, "--format", "png,json",
                     "--out", str(tmp_path / workers), "--quiet"]) == 0
    for name in os.listdir(tmp_path / "1"):
        assert (tmp_path / "1" / name).read_bytes() == (tmp_path / "2" / name).read_bytes()


def test_resume_skips_complete_frames(tmp_path, capsys):
    arguments = ["render", "--effect", "river", "--frames", "0:3", "--format", "json", "--out", str(tmp_path)]
    assert main(arguments) == 0
    (tmp_path / "frame_0001.json").unlink()
    stamp = (tmp_path / "frame_0000.json").stat().st_mtime_ns
    capsys.readouterr()
    assert main([*arguments, "--resume"]) == 0
    assert "2 already complete" in capsys.readouterr().out
    assert (tmp_path / "frame_0001.json").exists()
    assert (tmp_path / "frame_0000.json").stat().st_mtime_ns == stamp



@pytest.mark.slow
def test_workers_give_identical_large_pngs(tmp_path):
    """Large frames are deflated in bands; the bytes must not depend on the process."""
    for workers in ("1", "2"):
        assert main(["render", "--effect", "river", "--frames", "0:2", "--size", "1280x720", "--workers", workers,
                     "--format", "png", "--out", str(tmp_path / workers), "--quiet"]) == 0
    for name in ("frame_0000.png", "frame_0001.png"):
        assert (tmp_path / "1" / name).read_bytes() == (tmp_path / "2" / name).read_bytes()


def test_progress_on_a_log_is_a_line_at_the_start_and_the_end(tmp_path, capsys, monkeypatch):
    """Not a terminal (capsys): whole lines, no carriage returns, at most one every
    LOG_PROGRESS_SECONDS between the first and the last (made long, so a slow machine
    cannot add a line in between)."""
    monkeypatch.setattr("vecfx.cli.common.LOG_PROGRESS_SECONDS", 3600)
    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:6", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert "\r" not in "".join(lines) and len(lines) == 2, lines
    assert "0/6" in lines[0] and "6/6" in lines[-1] and "frame/s" in lines[-1]


def test_progress_on_a_terminal_is_redrawn_in_place(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:3", "--format", "json",
                 "--out", str(tmp_path)]) == 0
    shown = capsys.readouterr().err
    assert shown.count("\r") >= 2 and "3/3" in shown.rsplit("\r", 1)[1]
    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:3", "--format", "json",
                 "--resume", "--out", str(tmp_path)]) == 0
    assert "3 already complete" in capsys.readouterr().err


def test_quiet_says_nothing(tmp_path, capsys):
    assert main(["render", "--effect", "river", "--size", "64x48", "--frames", "0:3", "--quiet",
                 "--out", str(tmp_path)]) == 0
    assert capsys.readouterr() == ("", "")


def test_a_size_past_the_pixel_limit_names_the_flag(tmp_path, capsys):
    assert main(["render", "--effect", "river", "--size", "16384x16384", "--out", str(tmp_path / "out")]) == 2
    assert "--size: width x height must be at most 67,108,864 pixels" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
