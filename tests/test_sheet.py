"""Storyboard sheets: pages, paper, vector only, embedded fonts, captions, determinism."""

import pytest
from pypdf import PdfReader

from vecfx.cli import main
from vecfx.output.timecode import timecode

SMALL = ["--effect", "river", "--size", "160x128", "--quiet"]


def sheet(tmp_path, *extra, name="s.pdf"):
    out = tmp_path / name
    assert main(["sheet", *SMALL, "--out", str(out), *extra]) == 0
    return out


def images(page) -> int:
    """Raster images a page draws, also inside form XObjects (transparency groups)."""
    def count(resources) -> int:
        found = 0
        for xobject in (resources or {}).get("/XObject", {}).values():
            xobject = xobject.get_object()
            if xobject.get("/Subtype") == "/Image":
                found += 1
            elif xobject.get("/Subtype") == "/Form":
                found += count(xobject.get("/Resources"))
        return found
    return count(page.get("/Resources"))


def test_a4_portrait_pages_vector_only_with_embedded_dejavu(tmp_path):
    out = sheet(tmp_path, "--frames", "0:14")
    reader = PdfReader(out)
    assert len(reader.pages) == 2                      # 3 x 4 panels a page
    for page in reader.pages:
        assert (round(float(page.mediabox.width)), round(float(page.mediabox.height))) == (595, 842)
        assert images(page) == 0
    fonts = [font.get_object() for font in reader.pages[0]["/Resources"]["/Font"].values()]
    assert fonts and all("DejaVuSans" in font["/BaseFont"] for font in fonts)
    assert all("/FontFile2" in font["/FontDescriptor"].get_object() for font in fonts)  # embedded
    first = reader.pages[0].extract_text()
    for needle in ("river", "frames 0–13 (14)", "frame 0", "00:00:00:00", "frame 11", "00:00:00:11",
                   "page 1 of 2"):
        assert needle in first, needle
    second = reader.pages[1].extract_text()
    assert "frame 13" in second and "page 2 of 2" in second and "frame 11" not in second


def test_letter_landscape_and_grid(tmp_path):
    reader = PdfReader(sheet(tmp_path, "--frames", "0:13", "--paper", "letter", "--landscape",
                             "--cols", "2", "--rows", "2"))
    assert len(reader.pages) == 4
    box = reader.pages[0].mediabox
    assert (round(float(box.width)), round(float(box.height))) == (792, 612)


def test_same_scene_same_bytes(tmp_path):
    assert sheet(tmp_path, "--frames", "0:3").read_bytes() == sheet(tmp_path, "--frames", "0:3",
                                                                    name="t.pdf").read_bytes()


def test_timecode():
    assert timecode(0, 24) == "00:00:00:00"
    assert timecode(24 * 3661 + 5, 24) == "01:01:01:05"
    assert timecode(30, 29.97) == "00:00:01:00"


@pytest.mark.parametrize("extra, needle", [(["--cols", "0"], "--cols"), (["--rows", "13"], "--rows"),
                                           (["--paper", "a3"], "--paper"), (["--frames", "5:2"], "--frames")])
def test_bad_arguments_exit_2(tmp_path, capsys, extra, needle):
    assert main(["sheet", *SMALL, "--out", str(tmp_path / "s.pdf"), *extra]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "s.pdf").exists()


def test_out_must_be_pdf(tmp_path, capsys):
    assert main(["sheet", *SMALL, "--out", str(tmp_path / "s.png")]) == 2
    assert ".pdf" in capsys.readouterr().err


def test_scene_names_with_odd_characters_are_set_as_text(tmp_path):
    """PDF string syntax, markup characters, other scripts and emoji: set as they are."""
    name = "odd (name) \\\\ <&> é ✓ 🌊 שלום"
    scene = tmp_path / "odd.toml"
    scene.write_text(f'[scene]\nname = "{name}"\nwidth = 160\nheight = 128\nframes = 2\n\n'
                     f'[[layer]]\neffect = "river"\n', encoding="utf-8")
    out = tmp_path / "odd.pdf"
    assert main(["sheet", str(scene), "--out", str(out), "--quiet"]) == 0
    reader = PdfReader(out)
    shown = name.replace("\\\\", "\\")
    assert reader.metadata.title == f"{shown} storyboard"
    assert reader.pages[0].extract_text().startswith("odd (name) \\ <&> é")
