"""PDF page units: 1 pt per frame pixel, or a physical size at a dpi (`vecfx render --dpi`)."""

from __future__ import annotations

import io
import subprocess

import numpy as np
import pytest
from pypdf import PdfReader

from vecfx.cli import main
from vecfx.display import Color, Frame, Group
from vecfx.render import pdf_bytes, png_bytes, to_bytes

from helpers import effect_scene, png_pixels


def river_frame() -> Frame:
    return effect_scene("river", frame_size=(500, 400), seed=3).frame(9)


def poppler_pixels(tmp_path, pdftoppm: str, data: bytes, dpi: float) -> np.ndarray:
    (tmp_path / "page.pdf").write_bytes(data)
    subprocess.run([pdftoppm, "-png", "-r", f"{dpi:g}", "-singlefile", str(tmp_path / "page.pdf"),
                    str(tmp_path / "page")], check=True)
    return png_pixels((tmp_path / "page.png").read_bytes())


def mediabox(data: bytes) -> tuple[float, float]:
    box = PdfReader(io.BytesIO(data)).pages[0].mediabox
    return float(box.width), float(box.height)


def test_pdf_pages_measure_one_point_per_pixel_or_the_size_at_a_dpi():
    frame = Frame(1280, 720, Group("scene", ()), Color(1, 1, 1))
    assert mediabox(pdf_bytes(frame)) == (1280, 720)
    assert mediabox(pdf_bytes(frame, dpi=96)) == pytest.approx((960, 540))
    assert mediabox(to_bytes(frame, "pdf", dpi=300)) == pytest.approx((307.2, 172.8))
    for absurd in (0.0, -72.0, float("nan"), 1e9):
        with pytest.raises(ValueError, match="dpi"):
            pdf_bytes(frame, dpi=absurd)


@pytest.mark.system_tools
def test_poppler_draws_a_pdf_at_its_dpi_as_cairo_draws_the_png(tmp_path, pdftoppm):
    frame = river_frame()
    drawn = poppler_pixels(tmp_path, pdftoppm, pdf_bytes(frame, dpi=144), 144)
    assert np.abs(drawn - png_pixels(png_bytes(frame))).mean() < 1.5


def test_render_dpi_sizes_the_pdf_pages(tmp_path):
    arguments = ["render", "--effect", "river", "--size", "320x240", "--frames", "0:1", "--format", "pdf", "--quiet"]
    assert main(arguments + ["--out", str(tmp_path / "default")]) == 0
    assert mediabox((tmp_path / "default" / "frame_0000.pdf").read_bytes()) == (320, 240)
    # Two worker processes: the dpi travels with each frame's job.
    assert main(arguments + ["--out", str(tmp_path / "print"), "--dpi", "300", "--frames", "0:2",
                             "--workers", "2"]) == 0
    for index in range(2):
        assert mediabox((tmp_path / "print" / f"frame_000{index}.pdf").read_bytes()) == pytest.approx((76.8, 57.6))


@pytest.mark.parametrize("dpi", ["0", "-96", "nan", "inf", "1e6", "ninety"])
def test_render_refuses_an_absurd_dpi_and_writes_nothing(tmp_path, capsys, dpi):
    out = tmp_path / "out"
    code = main(["render", "--effect", "river", "--frames", "0:1", "--format", "pdf", "--out", str(out),
                 "--dpi", dpi])
    assert code == 2
    error = capsys.readouterr().err
    assert "--dpi" in error and "Traceback" not in error
    if dpi != "ninety":
        assert "[1, 10000]" in error
    assert not out.exists()
