"""Storyboard sheets (`vecfx sheet`): a vector PDF with frames in a grid, as many pages as needed.

Each panel is a frame drawn by the Cairo backend straight onto the PDF surface, scaled to
fit its cell (aspect kept), clipped to the frame and outlined, with the frame number and
timecode (HH:MM:SS:FF, non-drop-frame) beneath. A header names the scene and the frame
range, a footer gives the page number. Nothing is rasterised; text is set in DejaVu Sans
with Cairo's font API, which embeds a subset of the font. The PDF's dates are fixed
(SOURCE_DATE_EPOCH), so the same scene gives the same bytes.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from dataclasses import dataclass

import cairocffi

from ..errors import InputError
from ..render.cairo_backend import draw_frame, pdf_surface
from .labels import text_line
from .timecode import timecode

PAPER_PT = {"a4": (595.2756, 841.8898), "letter": (612.0, 792.0)}
MARGIN, GAP = 36.0, 12.0          # page margin and space between panels, points
HEADER, FOOTER, CAPTION = 28.0, 20.0, 13.0
INK, RULE = (0.12, 0.12, 0.12), (0.55, 0.55, 0.55)


@dataclass(frozen=True)
class Layout:
    page: tuple[float, float]
    cols: int
    rows: int

    @property
    def per_page(self) -> int:
        return self.cols * self.rows

    def cell(self) -> tuple[float, float]:
        width, height = self.page
        cell_w = (width - 2 * MARGIN - (self.cols - 1) * GAP) / self.cols
        cell_h = (height - 2 * MARGIN - HEADER - FOOTER - (self.rows - 1) * GAP) / self.rows
        return cell_w, cell_h

    def panel(self, slot: int, frame_size: tuple[int, int]) -> tuple[float, float, float]:
        """Top-left corner and scale of the frame in panel `slot` of a page."""
        cell_w, cell_h = self.cell()
        row, col = divmod(slot, self.cols)
        scale = min(cell_w / frame_size[0], (cell_h - CAPTION) / frame_size[1])
        x = MARGIN + col * (cell_w + GAP) + (cell_w - frame_size[0] * scale) / 2
        y = MARGIN + HEADER + row * (cell_h + GAP)
        return x, y, scale


def _header(context, layout: Layout, scene, frames: range, page: int, pages: int) -> None:
    width, height = layout.page
    context.set_source_rgb(*INK)
    text_line(context, MARGIN, MARGIN + 12, scene.name, 14, bold=True)
    width_px, height_px = scene.output_size
    span = f"frames {frames.start}–{frames.stop - 1} ({len(frames)}) · {width_px}×{height_px} · {scene.fps:g} fps"
    text_line(context, width - MARGIN, MARGIN + 12, span, 9, align="right")
    context.set_source_rgb(*RULE)
    context.set_line_width(0.5)
    context.move_to(MARGIN, MARGIN + 18)
    context.line_to(width - MARGIN, MARGIN + 18)
    context.stroke()
    context.set_source_rgb(*INK)
    text_line(context, width / 2, height - MARGIN + 4, f"page {page} of {pages}", 8, align="center")


def _panel(context, layout: Layout, slot: int, scene, index: int) -> None:
    x, y, scale = layout.panel(slot, scene.output_size)
    width, height = scene.output_size[0] * scale, scene.output_size[1] * scale
    context.save()
    context.translate(x, y)
    context.rectangle(0, 0, width, height)
    context.clip()
    context.scale(scale, scale)
    draw_frame(context, scene.frame(index))
    context.restore()
    context.set_source_rgb(*RULE)
    context.set_line_width(0.5)
    context.rectangle(x, y, width, height)
    context.stroke()
    context.set_source_rgb(*INK)
    text_line(context, x, y + height + 10, f"frame {index}", 8)
    text_line(context, x + width, y + height + 10, timecode(index, scene.fps), 8, align="right")


def sheet_bytes(scene, frames: range | None = None, cols: int = 3, rows: int = 4, paper: str = "a4",
                landscape: bool = False, on_frame: Callable[[int], object] | None = None) -> bytes:
    """The storyboard PDF of `frames` (default all) of `scene`; `on_frame(index)` is
    called after each panel is drawn (a progress bar)."""
    frames = range(scene.frames) if frames is None else frames
    width, height = PAPER_PT[paper]
    layout = Layout((height, width) if landscape else (width, height), cols, rows)
    if min(layout.cell()) - CAPTION <= 4:
        raise InputError(f"{cols}x{rows} panels do not fit on {paper} paper")
    pages = math.ceil(len(frames) / layout.per_page)
    buffer = io.BytesIO()
    surface = pdf_surface(buffer, *layout.page, title=f"{scene.name} storyboard")
    context = cairocffi.Context(surface)
    for page in range(pages):
        _header(context, layout, scene, frames, page + 1, pages)
        chunk = frames[page * layout.per_page:(page + 1) * layout.per_page]
        for slot, index in enumerate(chunk):
            _panel(context, layout, slot, scene, index)
            if on_frame is not None:
                on_frame(index)
        context.show_page()
    surface.finish()
    return buffer.getvalue()
