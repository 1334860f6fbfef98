"""Hostile command lines, environments and output folders: each is refused with exit 2 and
the flag or variable named, or has the behaviour its row states — never a traceback, an
internal error, a hang, a file outside --out or a partial file inside it."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

import pytest

from vecfx.cli import main

RIVER = ["render", "--effect", "river", "--size", "64x48", "--quiet"]
DEEP = 100_000                        # levels of nesting, far past Python's recursion limit


@dataclass(frozen=True)
class Case:
    argv: list[str]
    code: int | tuple[int, ...] = 2   # the exit code, or the codes allowed
    needle: str = ""                  # in stderr: the flag, variable or file named
    env: dict[str, str] = field(default_factory=dict)
    prepare: Callable | None = None   # prepare(work): plant files; returns paths that must stay as they are
    check: Callable | None = None     # check(work): asserts, or is true, on what the folders hold afterwards
    subprocess: bool = False          # run as a process (a hang must time out, not stop the tests)


def manifest(frames) -> Callable:
    """A render of frames 0:2 whose manifest.json then gets frame entries of the wrong shape."""
    def plant(work):
        assert main([*RIVER, "--frames", "0:2", "--out", str(work / "out")]) == 0
        path = work / "out" / "manifest.json"
        document = json.loads(path.read_text())
        document["frames"].update(frames)
        path.write_text(json.dumps(document))
        return []
    return plant


def raw_manifest(text: str) -> Callable:
    def plant(work):
        (work / "out").mkdir()
        (work / "out" / "manifest.json").write_text(text)
        return []
    return plant


def linked_manifest(work):
    """manifest.json a symbolic link to a file outside --out."""
    (work / "out").mkdir()
    (work / "precious.json").write_text('{"keep": true}')
    (work / "out" / "manifest.json").symlink_to(work / "precious.json")
    return [work / "precious.json"]


def fifo_manifest(work):
    (work / "out").mkdir()
    os.mkfifo(work / "out" / "manifest.json")
    return []


def plant(name: str, text: str) -> Callable:
    def write(work):
        (work / name).write_text(text, encoding="utf-8")
        return []
    return write


def all_svg_parse(folder) -> None:
    from lxml import etree

    svgs = [os.path.join(root, name) for root, _, names in os.walk(folder) for name in names if name.endswith(".svg")]
    assert svgs
    for path in svgs:
        etree.parse(path, etree.XMLParser(recover=False))


# Names XML 1.0 cannot hold (\u0001, \u000b, \ufffe) beside ones it must escape. The scene
# may refuse them (exit 2, the key named); if it renders, every file must hold them safely.
ODD_SCENE = """[scene]
name = "odd \\u0001 (name) \\\\ <&>"
width = 64
height = 48

[[layer]]
effect = "river"
name = "water \\u000b \\ufffe \\"q\\" <&>"
"""


def full_render(frames: int = 2) -> Callable:
    """A fresh, complete, true manifest listing every frame of the river."""
    def check(work):
        names = sorted(os.listdir(work / "out"))
        frame_files = [f"frame_{i:04d}.{e}" for i in range(frames) for e in ("png", "svg")]
        assert names == sorted(["manifest.json"] + frame_files)
        listed = json.loads((work / "out" / "manifest.json").read_text())["frames"]
        assert sorted(listed, key=int) == [str(i) for i in range(frames)]
        for entries in listed.values():
            for entry in entries.values():
                data = (work / "out" / entry["file"]).read_bytes()
                assert (hashlib.sha256(data).hexdigest(), len(data)) == (entry["sha256"], entry["bytes"])
    return check


CASES = {
    # --name: only literal text and integer {frame} fields, checked for every frame.
    "name-traversal-c-type": Case([*RIVER, "--frames", "47", "--name", "..{frame:c}escaped_{frame}"],
                                  needle="--name"),
    "name-absolute-c-type": Case([*RIVER, "--frames", "47", "--name", "{frame:c}tmp{frame:c}t{frame:c}abs_{frame}"],
                                 needle="--name"),
    "name-nested-width": Case([*RIVER, "--frames", "0:3", "--name", "{frame:>{frame}}"], needle="--name"),
    "name-too-long": Case([*RIVER, "--name", "{frame:>300}"], needle="--name"),
    "name-too-long-at-last-frame": Case([*RIVER, "--frames", "0:1000", "--name", "x" * 248 + "{frame}"],
                                        needle="file number 999"),
    "name-null-by-c-type": Case([*RIVER, "--name", "{frame:c}"], needle="--name"),
    "name-hex-spells-manifest": Case([*RIVER, "--format", "json", "--frames", "14", "--name", "manif{frame:x}st"],
                                     needle="--name"),
    "name-slash": Case([*RIVER, "--name", "sub/{frame}"], needle="'/'"),
    "name-slash-fill": Case([*RIVER, "--name", "{frame:/>6}"], needle="'/'"),
    "name-nul": Case([*RIVER, "--name", "a\x00{frame}"], needle="control character"),
    "name-newline": Case([*RIVER, "--name", "a\n{frame}"], needle="control character"),
    "name-positional-field": Case([*RIVER, "--name", "{}_{frame}"], needle="--name"),
    "name-attribute": Case([*RIVER, "--name", "{frame.real}"], needle="--name"),
    "name-conversion": Case([*RIVER, "--name", "{frame!r}"], needle="--name"),
    "name-float-format": Case([*RIVER, "--name", "{frame:.2f}"], needle="--name"),
    "name-unbalanced": Case([*RIVER, "--name", "{frame"], needle="--name"),
    "name-no-frame": Case([*RIVER, "--name", "still"], needle="--name"),
    # SOURCE_DATE_EPOCH: checked before anything is imported or written.
    "epoch-not-a-number": Case([*RIVER, "--format", "png,pdf"], env={"SOURCE_DATE_EPOCH": "abc"},
                               needle="SOURCE_DATE_EPOCH"),
    "epoch-past-year-9999": Case([*RIVER, "--format", "pdf"], env={"SOURCE_DATE_EPOCH": "253402300800"},
                                 needle="SOURCE_DATE_EPOCH"),
    "epoch-negative": Case([*RIVER, "--format", "pdf"], env={"SOURCE_DATE_EPOCH": "-1"}, needle="SOURCE_DATE_EPOCH"),
    "epoch-not-ascii-digits": Case([*RIVER, "--format", "pdf"], env={"SOURCE_DATE_EPOCH": "１２"},
                                   needle="SOURCE_DATE_EPOCH"),
    "epoch-sheet": Case(["sheet", "--effect", "river", "--out", "out/s.pdf"], env={"SOURCE_DATE_EPOCH": "1e9"},
                        needle="SOURCE_DATE_EPOCH"),
    # Other flags.
    "workers-thousands": Case([*RIVER, "--workers", "100000"], needle="--workers"),
    "workers-demo": Case(["demo", "--out", "out", "--workers", "0"], needle="--workers"),
    "scheduler-no-port": Case([*RIVER, "--scheduler", "not an address"], needle="--scheduler"),
    "scheduler-unknown-scheme": Case([*RIVER, "--scheduler", "foo://host:1"], needle="--scheduler"),
    # A manifest.json that parses but has the wrong shape: rendered over, like a truncated one.
    "manifest-frame-is-list": Case([*RIVER, "--frames", "0:2"], 0, prepare=manifest({"0": []}), check=full_render()),
    "manifest-frame-is-null": Case([*RIVER, "--frames", "0:2", "--resume"], 0, prepare=manifest({"0": None}),
                                   check=full_render()),
    "manifest-key-not-a-number": Case([*RIVER, "--frames", "0:2"], 0,
                                      prepare=manifest({"zero": {"png": {"file": "f", "sha256": "", "bytes": 1}}}),
                                      check=full_render()),
    "manifest-entry-wrong-types": Case([*RIVER, "--frames", "0:2", "--resume"], 0,
                                       prepare=manifest({"0": {"png": {"file": 1, "sha256": [], "bytes": "9"}}}),
                                       check=full_render()),
    "manifest-header-wrong-types": Case([*RIVER, "--frames", "0:2", "--resume"], 0,
                                        prepare=raw_manifest('{"vecfx": 1, "scene": "river", "frames": []}'),
                                        check=full_render()),
    "manifest-null": Case([*RIVER, "--frames", "0:2", "--resume"], 0, prepare=raw_manifest("null"),
                          check=full_render()),
    "manifest-nested-deep": Case([*RIVER, "--frames", "0:2", "--resume"], 0,
                                 prepare=raw_manifest("[" * DEEP + "]" * DEEP), check=full_render()),
    # A manifest.json that is not a regular file: refused before a frame is written.
    "manifest-symlink-shard": Case([*RIVER, "--frames", "0:2", "--shard", "1/2"], 1, "not a regular file",
                                   prepare=linked_manifest),
    "manifest-symlink": Case([*RIVER, "--frames", "0:2"], 1, "not a regular file", prepare=linked_manifest),
    "manifest-fifo": Case([*RIVER, "--frames", "0:2", "--resume"], 1, "not a regular file", prepare=fifo_manifest,
                          subprocess=True),
    # Output paths that are not UTF-8, printed to a strict UTF-8 stdout.
    "out-not-utf8": Case([*RIVER[:-1], "--frames", "0:1", "--out", os.fsdecode(b"out/\xff")], 0,
                         env={"PYTHONIOENCODING": "utf-8:strict"}, subprocess=True,
                         check=lambda work: os.listdir(work / "out") == [os.fsdecode(b"\xff")]),
    # assess: key files nested past the readers' recursion.
    "assess-json-nested-deep": Case(["assess", "deep.json", "--out", "out/r.pdf"], needle="deep.json",
                                    prepare=plant("deep.json", '{"a": ' + "[" * 1000 + "]" * 1000 + ', "b": []}')),
    "assess-coordinates-past-1e6": Case(["assess", "huge.json", "--out", "out/r.pdf"], needle="huge.json",
                                        prepare=plant("huge.json", json.dumps(
                                            {"a": [[0, 0], [1e308, 0], [0, 1e308]], "b": [[0, 0], [1, 0], [0, 1]]}))),
    "assess-svg-transform-overflows": Case(["assess", "scaled.svg", "--out", "out/r.pdf"], needle="scaled.svg",
                                           prepare=plant("scaled.svg", '<svg xmlns="http://www.w3.org/2000/svg">'
                                                         '<g transform="scale(1e200)"><g transform="scale(1e200)">'
                                                         '<polygon id="a" points="0,0 1,0 1,1"/><polygon id="b" '
                                                         'points="0,0 1,0 0,1"/></g></g></svg>')),
    "assess-canvas-past-16384": Case(["assess", "canvas.json", "--frames", "out"], needle="canvas.json",
                                     prepare=plant("canvas.json", json.dumps(
                                         {"a": [[0, 0], [1, 0], [0, 1]], "b": [[0, 0], [1, 0], [1, 1]],
                                          "canvas": [1e9, 1e9]}))),
    "assess-odd-title-and-part": Case(["assess", "odd.json", "--steps", "1", "--out", "out/r.pdf", "--frames",
                                       "out/f", "--format", "svg"], 0,
                                      prepare=plant("odd.json", json.dumps(
                                          {"title": "\x00\ud800(", "a": {"parts": {"p\x01": [[0, 0], [1, 0], [0, 1]]}},
                                           "b": {"parts": {"p\x01": [[0, 0], [1, 0], [1, 1]]}}})),
                                      check=lambda work: all_svg_parse(work / "out")),
    # User text that lands in files: names XML cannot hold, file names that are not UTF-8.
    # Names are refused at load (a control character in a name is a typo, not a wish).
    "scene-names-xml-cannot-hold": Case(["render", "odd.toml", "--format", "svg,pdf,json", "--frames", "0:1",
                                         "--quiet"], 2, "scene.name: must not contain control characters",
                                        prepare=plant("odd.toml", ODD_SCENE)),
    "name-not-utf8": Case([*RIVER, "--frames", "0:1", "--name", os.fsdecode(b"\xff{frame}")], 0,
                          check=lambda work: set(os.listdir(os.fsencode(work / "out"))) == {
                              b"\xff0.png", b"\xff0.svg", b"manifest.json"}),
    "assess-svg-nested-deep": Case(["assess", "deep.svg", "--out", "out/r.pdf"], needle="deep.svg",
                                   prepare=plant("deep.svg", '<svg xmlns="http://www.w3.org/2000/svg">'
                                                     + "<g>" * 1000 + "</g>" * 1000 + "</svg>")),
}


def tree(root) -> dict:
    """Relative path -> bytes (or the link target) of everything under `root`."""
    found = {}
    for folder, folders, files in os.walk(root):
        for name in folders + files:
            path = os.path.join(folder, name)
            if os.path.islink(path):
                found[os.path.relpath(path, root)] = "link:" + os.readlink(path)
            elif os.path.isfile(path):
                with open(path, "rb") as stream:
                    found[os.path.relpath(path, root)] = stream.read()
            else:
                found[os.path.relpath(path, root)] = "folder" if os.path.isdir(path) else "special"
    return found


def run(case: Case, work, monkeypatch, capfd) -> tuple[int, str]:
    argv = [*case.argv, "--out", "out"] if case.argv[0] == "render" and "--out" not in case.argv else case.argv
    if case.subprocess:
        result = subprocess.run([sys.executable, "-m", "vecfx.cli", *argv], cwd=work, capture_output=True,
                                encoding="utf-8", errors="surrogateescape", timeout=120, env={**os.environ, **case.env})
        return result.returncode, result.stderr
    for name, value in case.env.items():
        monkeypatch.setenv(name, value)
    monkeypatch.chdir(work)
    code = main(argv)
    return code, capfd.readouterr().err


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input(name, tmp_path, monkeypatch, capfd):
    case = CASES[name]
    work = tmp_path / "work"
    work.mkdir()
    kept = case.prepare(work) if case.prepare else []
    before = tree(tmp_path)
    kept_bytes = {path: path.read_bytes() for path in kept}
    code, stderr = run(case, work, monkeypatch, capfd)
    assert code in (case.code if isinstance(case.code, tuple) else (case.code,)), stderr
    assert case.needle in stderr or code == 0
    assert "Traceback" not in stderr and "internal error" not in stderr
    after = tree(tmp_path)
    outside = {path for path in set(before) | set(after)
               if not path.startswith(os.path.join("work", "out")) and before.get(path) != after.get(path)}
    assert not outside, f"written outside --out: {sorted(outside)}"
    assert not os.path.exists("/tmp/t/abs_47.png")
    assert {path: path.read_bytes() for path in kept} == kept_bytes
    if code != 0:
        assert after == before, "a refused command wrote something"
    assert not [path for path in after if path.endswith(".part")]
    if case.check and code == 0:
        assert case.check(work) in (None, True)
