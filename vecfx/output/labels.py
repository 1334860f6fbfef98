"""Label text on Cairo pages (contact sheets, morph reports): one line at a time, in
DejaVu Sans through Cairo's toy text API, which PDF surfaces embed as vector glyphs.

Laying labels out belongs to the pages that carry them, not to the backends, which only
draw display lists.
"""

from __future__ import annotations

import cairocffi

from ..render.cairo_backend import printable

TEXT_FONT = "DejaVu Sans"
_ANCHOR = {"left": 0.0, "center": 0.5, "right": 1.0}   # share of the width left of x


def text_line(context: cairocffi.Context, x: float, y: float, text: str, size: float, bold: bool = False,
              align: str = "left") -> float:
    """One line of label text in the current source, baseline at y, anchored left,
    center or right at x (what Cairo cannot show becomes U+FFFD); returns its advance
    width."""
    context.select_font_face(TEXT_FONT, cairocffi.FONT_SLANT_NORMAL,
                             cairocffi.FONT_WEIGHT_BOLD if bold else cairocffi.FONT_WEIGHT_NORMAL)
    context.set_font_size(size)
    text = printable(text)
    width = context.text_extents(text)[4]
    context.move_to(x - _ANCHOR[align] * width, y)
    context.show_text(text)
    context.new_path()
    return width
