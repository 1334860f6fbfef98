"""Feedback: a progress bar on sheet, lottie and bench as on render (redrawn on a terminal,
silenced by --quiet), and a listing whose reader closes the pipe ends quietly with exit 0."""

import subprocess
import sys

import pytest

from vecfx.cli import main

SMALL = ["--effect", "river", "--size", "64x48", "--frames", "0:3"]


def on_a_terminal(monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)


@pytest.mark.parametrize("command, out", [("sheet", "s.pdf"), ("lottie", "l.json")])
def test_sheet_and_lottie_show_progress_on_a_terminal_unless_quiet(tmp_path, capsys, monkeypatch, command, out):
    on_a_terminal(monkeypatch)
    assert main([command, *SMALL, "--out", str(tmp_path / out)]) == 0
    shown = capsys.readouterr().err
    assert shown.count("\r") >= 2 and "3/3" in shown.rsplit("\r", 1)[1] and "frame/s" in shown
    assert main([command, *SMALL, "--quiet", "--out", str(tmp_path / out)]) == 0
    assert capsys.readouterr() == ("", "")


def test_bench_shows_progress_by_workload_with_its_table_above(capsys, monkeypatch):
    on_a_terminal(monkeypatch)
    arguments = ["bench", "--effect", "river", "--effect", "candle", "--size", "64x48", "--frames", "1", "--no-floor"]
    assert main(arguments) == 0
    captured = capsys.readouterr()
    assert "2/2" in captured.err.rsplit("\r", 1)[1] and "workload/s" in captured.err
    rows = [line.split()[0] for line in captured.out.splitlines() if line.endswith(tuple("0123456789"))]
    assert rows[:2] == ["river", "candle"]
    assert main([*arguments, "--quiet"]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and "river" in quiet.out


def test_bench_without_a_terminal_writes_plain_lines(capsys):
    assert main(["bench", "--effect", "river", "--size", "64x48", "--frames", "1", "--no-floor"]) == 0
    captured = capsys.readouterr()
    assert "\r" not in captured.err and "1/1" in captured.err.splitlines()[-1]


@pytest.mark.slow
@pytest.mark.parametrize("listing", [["effects"], ["effects", "river"]])
def test_a_listing_into_a_closed_pipe_ends_quietly(listing):
    process = subprocess.Popen([sys.executable, "-m", "vecfx.cli", *listing], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
    process.stdout.close()              # the reader is gone before anything is written, as `| head -0`
    error = process.stderr.read()
    assert process.wait() == 0, error
    assert error == b""



def test_a_broken_pipe_elsewhere_is_an_error_not_a_closed_listing(tmp_path, monkeypatch, capsys):
    def broken(*arguments, **keywords):
        raise BrokenPipeError(32, "Broken pipe")
    monkeypatch.setattr("vecfx.cli.render.render_sequence", broken)
    assert main(["render", *SMALL, "--out", str(tmp_path)]) == 1
    assert "Broken pipe" in capsys.readouterr().err
