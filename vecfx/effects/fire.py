"""Fire: a bonfire or torch — a back-lit glow, a body of flames on a position skeleton
joined by connections, and top flames that break off and rise; the base stays planted
while everything above it flickers drawing after drawing and bends in the wind. Groups:
`glow`, `body`, `top-flames`. The model, its rules and the source's names:
docs/models.md, section fire.

The numbers it uses (W = `width`, H = `height`, lengths in px):

- Position skeleton: reference points spread across W less the outer half-widths, on a
  mound MOUND = 0.17 min(H, W) high in the middle (sin(pi s)^0.8 across); jitter along the
  guide lines 0.45 (0.35 + variation) of the mound, across them 0.22 (0.35 + variation) of
  the spacing, both times sin(pi s), so the outermost flames never move.
- Flames: half-widths 0.5 of the spacing share (x 0.85..1.15, middle widest, + 0.25
  variation rnd); lengths (0.27 + 0.38 sin(pi s)^1.5) min(H, 1.6 W), x (1 + 0.55 variation
  (0.65 slow noise + 0.35 rnd)); lean 0.22 of the guide's angle + variation (0.30 noise +
  0.12 rnd) rad; curl 0.25..0.6 half-widths + 1.3 variation noise.
- Types: the outermost two flames are full tongues ±1 for ever, the next two tongues or
  hooks fixed for ever; the interior redraws every TYPE_CHANGE = 3 drawings (full tongue
  45%, hook 40%, lobe 15% off-centre, an asymmetry digit 5..9 for 45%, open hooks 50%) and
  is in-betweened from the former type over those 3 drawings (1/3, 2/3, all the way), tip to
  tip; a lobe is 1.1 times longer.
- Connections: the outer four flames' fixed for ever (1, 5, 2 or 3), the interior's drawn
  uniformly from 1-5 and 9 with the type; a 9 draws its parts (1, 3 or 4
  to the dip, any of 1-5 from it; the dip 0.35 wd below both ends). Type 1 is the source's
  eq. V.3 with wd the neighbours' mean half-width, at most HUMP_REACH = 0.3 of the gap. The
  lower end of a connection climbs its flame's side to the other end's height (at most
  halfway up that flame).
- Base: columns run out SKIRT = 0.8 px per px of corner height toward the neighbours'
  reference points and down to a bottom edge bowed BASE_DEPTH = 0.045 min(W, H) below the
  base line in the middle, with a fixed uneven swell (±26%), 0 at the end points.
- Inner tongues: `core` (0.55) of each body flame, scaled toward (F_x, F_y / 2), tapering to
  a point CORE_TAPER = 1.4 half-widths below its corners.
- Top flames: 3 groups × 2 layers (half a rise apart), types 2 (detached hook), 4 (teardrop)
  and 5 (wisp), born at the drawn tip of their group's lowest flame, rising linearly to H over
  `rise` frames, length 0.65..1 × TOP_SIZE = 0.3 of that flame's, half-width 0.3-0.5 of the
  length, shrinking linearly (15% noise), growing in over the first tenth, drifting 0.08 W;
  coloured from yellow-orange at 0.35 H to orange-red at H.
- Wind: warns above LIGHT_WIND = 0.35 rad, refuses above HARD_WIND = 0.6 rad.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..display import (
    CLOSE,
    CUBIC,
    LINE,
    MOVE,
    Color,
    Dots,
    Group,
    LinearGradient,
    Path,
    RadialGradient,
    Stroke,
    cubic_subpaths,
    join_subpaths,
    polyline,
)
from ..geometry import catmull_rom_beziers, ellipse_beziers, resample_polyline
from ..params import (
    MAX_ITEMS,
    ParamError,
    choice,
    derived,
    flag,
    frame,
    integer,
    number,
    numbers,
    point,
    record_field,
    table,
    validate_constant,
)
from . import _cost
from .base import FrameContext, register

LIGHT_WIND = 0.35
HARD_WIND = 0.6
BODY_TYPES = (1, 2, 3)
TOP_TYPES = (4, 5)
TOP_FLAME_TYPES = (2, 4, 5)     # the top flames: detached hook, teardrop, wisp
TOP_SIZE = 0.3          # a top flame's length at birth, at most this share of its reference flame's
CONNECTION_TYPES = (1, 2, 3, 4, 5, 9)
MOUND = 0.17            # mound height of the position skeleton, share of min(H, W)
BASE_DEPTH = 0.045      # the bottom edge's bowl, share of min(W, H)
BASE_POINTS = 8         # points along the bottom edge under each flame and connection
SKIRT = 0.8             # a column's foot runs out this far per unit of its corner's height
CORE_TAPER = 1.4        # an inner tongue's bottom point lies this many half-widths below its corners
TYPE_CHANGE = 3         # drawings between an interior flame's type redraws, in-betweened over them
_FLAME_RADIX = 4096     # flame j of drawing d has identity d * 4096 + j


class _MatrixStream(IntEnum):
    """Per-flame draws of the generated matrix, on the matrix node: per drawing (flame
    identity), per shape epoch, or for ever (flame index)."""

    WIDTH = 20
    EPOCH = 30            # when the flame's shape epochs turn (per flame index)
    KIND = 31             # full tongue, hook or lobe
    ASYMMETRIC = 32       # whether the type gets an asymmetry digit
    ASYMMETRY = 33        # the digit
    SIDE = 34             # the centre flame's side (per flame index)
    CONNECTION = 35
    OUTER_CONNECTION = 36  # an outer flame's connection (per flame index)
    OPEN = 37             # a hook's open prong
    COMPOSITE_FIRST = 38  # a composite connection's two parts
    COMPOSITE_SECOND = 39
    STRETCH_NOISE = 40    # length: slow noise (per flame index) ...
    STRETCH = 41          # ... and per drawing
    LEAN_NOISE = 42       # theta: slow noise ...
    LEAN = 43             # ... and per drawing
    CURL = 44             # slow noise


class _PositionStream(IntEnum):
    """`fan` position draws per flame and drawing, on the positions node."""

    ALONG = 1             # along the flame's guide line
    ACROSS = 2            # across it


class _TextureStream(IntEnum):
    """`noise` positions: the noise textures, on the texture node."""

    FIELD = 7


class _TopStream(IntEnum):
    """Top flame draws, on the top node: per group, then per flame (group, layer, rise)."""

    CLOCK = 1             # the group's shift in the rise cycle
    KIND = 2              # teardrop or wisp
    SHRINK = 3            # noise on the shrinking
    LENGTH = 4
    SWAY = 5              # sideways drift ...
    SWAY_NOISE = 6        # ... and its noise
    LEAN = 7
    SIDE = 8              # which way it is mirrored


class _GlowStream(IntEnum):
    """The glow node's one draw."""

    FLICKER = 1

_MAX_FLAMES = 15

PALETTES = {
    # core (hottest), yellow, orange, red, deep red (coolest edge), glow
    "classic": ("#fff7c2", "#ffd83a", "#ff8c1a", "#e8381c", "#a8141a", "#ff7417"),
    "gold": ("#fffbe6", "#ffe066", "#ffaa2b", "#f26a1b", "#c2401a", "#ffa030"),
    "blue": ("#f0fbff", "#9fe3ff", "#3fa4ff", "#2b5bea", "#1c2a9e", "#3f8cff"),
    "green": ("#f5ffe0", "#c6ff5a", "#5fe03a", "#1f9c3a", "#0d5e2e", "#5ce04a"),
}


# The columns of a matrix row, in order; the number checks (and their error texts) are
# the parameter validator's.
MATRIX_COLUMNS = {
    "type": record_field("integer", "flame type ±1..±5, or ±11..±59 (second digit = asymmetry)", low=-59, high=59),
    "x": record_field("number", "px from the base centre", units="px"),
    "y": record_field("number", "px up from the base line", low=0.0, units="px"),
    "l": record_field("number", "tongue length", low=0.0, low_open=True, units="px"),
    "w": record_field("number", "half-width", low=0.0, low_open=True, units="px"),
    "theta": record_field("number", "degrees, 90 = up; below 180", low=0.0, low_open=True),
    "connect": record_field("integer", "connection type ±1..±5 or ±9, or ±9AB: a composite of A then B "
                            "(flame 0's is unused)"),
    "open": record_field("integer", "a hook's second prong: 0 or 1", low=0, high=1),
}
_MATRIX_ROW = f"[{', '.join(MATRIX_COLUMNS)}]"


def _matrix_row(row, where: str, first: bool, reach) -> tuple:
    """One flame row (7 numbers, or 8 with open), checked column by column."""
    if not isinstance(row, (list, tuple)) or len(row) not in (7, 8):
        raise ValueError(f"{where}: must be 7 or 8 numbers {_MATRIX_ROW}, got {row!r}")
    values = {}
    for (name, spec), value in zip(MATRIX_COLUMNS.items(), (*row, 0)[:8]):
        try:
            values[name] = validate_constant(spec, name, value, reach)
        except ParamError as error:
            raise ValueError(f"{where}: {error}") from None
    if values["theta"] >= 180:     # a spec's range is closed at the top; theta's is open at both ends
        raise ValueError(f"{where}: theta must lie in (0, 180) degrees, got {row[5]!r}")
    if decode(values["type"])[0] not in BODY_TYPES + TOP_TYPES:
        raise ValueError(f"{where}: type must be ±1..±5, or ±11..±59 (second digit = asymmetry), got {row[0]!r}")
    if not first and not is_connection(values["connect"]):
        raise ValueError(f"{where}: connect must be ±1..±5 or ±9, or ±9AB for a composite of A then B (each "
                         f"1..5) (flame 0's is unused), got {row[6]!r}")
    return tuple(values.values())


def _check_matrix(value, reach):
    """The authored parameter matrix: frames of flame rows; x, y, l and w within the
    layer's reach."""
    if not isinstance(value, (list, tuple)) or not 1 <= len(value) <= MAX_ITEMS:
        raise ValueError(f"must be a list of 1 to {MAX_ITEMS} frames, each a list of flame rows "
                         f"{_MATRIX_ROW} (x, y, l, w in px from the base centre, y up; theta in degrees, 90 = up; "
                         "the 8th column open = 0 or 1 may be left out)")
    frames = []
    for i, rows in enumerate(value):
        if not isinstance(rows, (list, tuple)) or not 2 <= len(rows) <= _MAX_FLAMES:
            raise ValueError(f"matrix[{i}]: must be a list of 2 to {_MAX_FLAMES} flame rows")
        if len(rows) != len(value[0]):
            raise ValueError(f"matrix[{i}]: has {len(rows)} flames, frame 0 has {len(value[0])}")
        frames.append(tuple(_matrix_row(row, f"matrix[{i}][{j}]", j == 0, reach) for j, row in enumerate(rows)))
    return tuple(frames)


def check_wind(wind: float, sway: tuple = (0.0, 48.0)) -> None:
    """Hard limit (ValueError) on the largest bend, and the light-wind warning above LIGHT_WIND."""
    if len(sway) != 2 or sway[1] < 2:
        raise ValueError(f"sway: must be [amplitude, period] with period >= 2 frames, got {list(sway)}")
    reach = abs(wind) + abs(sway[0])
    if reach > HARD_WIND:
        raise ValueError(f"sway: |wind| + sway amplitude must be at most {HARD_WIND} rad, got {reach:g}")
    if reach > LIGHT_WIND:
        warnings.warn(f"wind: bends above {LIGHT_WIND} rad (about 20 degrees) exceed the light-wind limit of the "
                      f"bend formula; shapes will shear (hard limit {HARD_WIND} rad)", stacklevel=3)


@dataclass(frozen=True)
class FireParams:
    """Bonfire or torch: flames on a fan skeleton, top flames rising, a glow; wind and sway."""

    base: tuple = point((frame(0.5, "width"), frame(0.9, "height")), "centre of the fire's base")
    # Before width: the width's default follows the height.
    height: float = number(frame(0.66, "height"), "ymax H: top flames rise to it", 0, 1e6, low_open=True,
                           units="px")
    width: float = number(derived(lambda p, ctx: min(0.95 * p.height, 0.8 * ctx.width),
                                  "0.95 x height, at most 0.8 x frame width"),
                          "base width W", 0, 1e6, low_open=True, units="px")
    flames: int = integer(7, "body flames (source FN); with a matrix, must equal its rows per frame", 3,
                          _MAX_FLAMES)
    variation: float = number(0.35, "how much flames change drawing to drawing (scales the source's rnd "
                              "jitter)", 0, 1)
    positions: str = choice("fan", ("fan", "noise"), "fan: the source's jittered guide lines; noise: "
                            "positions from blended noise textures, never cycling")
    texture_frames: float = number(36.0, "frames to blend from one noise texture to the next (positions = "
                                   "noise)", 2, 10000, units="frames")
    matrix: tuple | None = table(None, f"authored parameter matrix MP: frames of flame rows {_MATRIX_ROW} (open "
                                 "may be left out), px from the base centre, y up, theta in degrees; cycled; "
                                 "unset: generated", _check_matrix)
    hold: int = integer(2, "frames each drawing is held (2 = on twos)", 1, 12, units="frames")
    rise: int = integer(16, "frames a top flame takes to rise to the top", 4, 400, units="frames")
    top_flames: bool = flag(True, "draw the top flames (off for a body-only study)")
    wind: float = number(0.0, "wind bend Δθ, radians; + bends toward +x (warns above 0.35)", -HARD_WIND,
                         HARD_WIND, units="rad")
    sway: tuple = numbers((0.0, 48.0), "sway [amplitude rad, period frames]: a sinusoid added to the wind",
                          0, 1e6, min_items=2, max_items=2)
    palette: str = choice("classic", tuple(PALETTES), "flame colours, hot core to cool edge: classic "
                          "(yellow → red), gold, blue (gas), green")
    glow: float = number(0.7, "strength of the back-lit glow", 0, 1)
    core: float = number(0.55, "size of the pale inner tongues, share of each flame (0 = none)", 0, 0.9)

    def __post_init__(self):
        check_wind(self.wind, self.sway)
        if self.matrix is not None and len(self.matrix[0]) != self.flames:
            raise ValueError(f"flames: must equal the matrix's {len(self.matrix[0])} flames per frame, "
                             f"got {self.flames}")


# --- flame and connection shapes ---------------------------------------------------------

def _side(tip_a, tip_b, pushes, fractions=(0.75, 0.45, 0.20)):
    """Outer side points (a, b) from corner to tip along the edge tip → corner (0, 1), pushed out."""
    return [(0.0, 1.0)] + [(tip_a * (1 - f), (1 - f) * tip_b + f + p) for f, p in zip(fractions, pushes)] \
        + [(tip_a, tip_b)]


def _shape(outer, inner):
    """Nine (a, b) points: outer side corner → tip, then the inner side tip → corner (b negated)."""
    inner = [(a, -b) for a, b in inner]
    return np.array(outer + inner[::-1][1:], dtype=np.float64)


_TONGUE_OUTER = _side(1.0, 0.0, (0.37, 0.40, 0.25))
_HOOK_OUTER = [(0.0, 1.0), (0.30, 1.14), (0.60, 0.74), (0.80, 0.80), (0.92, 1.08)]
_HOOK_INNER = [(0.0, 1.0), (0.42, 1.02), (0.78, 0.30), (1.0, -0.45), (0.92, 1.08)]
_LOBE = [(0.0, 1.0), (0.20, 1.26), (0.44, 1.12), (0.58, 0.66), (0.64, 0.0)]
# Each type: outer side corner → tip, inner side corner → tip (b toward the inner side), spline breaks.
_TYPES = {
    1: (_TONGUE_OUTER, _TONGUE_OUTER, (4,)),
    2: (_HOOK_OUTER, _HOOK_INNER, (4,)),
    3: (_LOBE, _LOBE, ()),
}
# The open hook: the hook becomes a prong (index 2), a notch (4) and the main tip (6).
_OPEN_HOOK = np.array([(0.0, 1.0), (0.32, 1.08), (0.84, 0.98), (0.64, 0.55), (0.56, 0.30), (0.80, 0.12),
                       (1.04, -0.12), (0.62, -0.72), (0.0, -1.0)])
_OPEN_BREAKS = (2, 4, 6)


def _wisp() -> np.ndarray:
    a = np.array([1.0, 0.75, 0.5, 0.25, 0.0])
    centre = 0.3 * np.sin(2 * np.pi * a - 0.4)
    half = 0.24 * np.sin(np.pi * a) ** 0.8
    out = np.stack([a, centre + half], -1)
    back = np.stack([a, centre - half], -1)[::-1][1:]
    return np.concatenate([out, back])


# Top types run tip → one side → bottom (4) → other side → tip (closed); each with its spline
# breaks and, as a top flame, its half-width as a share of its length (slim: separated tongues).
_TOP_SHAPES = {
    # a detached hooked tongue: the tip flicks to one side over a concave underside
    2: (np.array([(1.0, 0.55), (0.78, 0.12), (0.52, 0.40), (0.22, 0.62), (0.0, 0.08), (0.14, -0.52),
                  (0.45, -0.42), (0.74, 0.02), (1.0, 0.55)]), (), 0.32),
    4: (np.array([(1.0, 0.12), (0.66, 0.42), (0.30, 0.72), (0.04, 0.48), (-0.06, 0.0), (0.04, -0.48),
                  (0.30, -0.72), (0.66, -0.42), (1.0, 0.12)]), (), 0.3),
    5: (_wisp(), (4,), 0.5),
}


def _type_points(kind: int, control: float, opened: bool) -> tuple[np.ndarray, tuple]:
    """(9, 2) oblique points and spline breaks for one flame type and its asymmetry control."""
    if kind in TOP_TYPES:
        points, breaks, _ = _TOP_SHAPES[kind]
        return points.copy(), breaks
    if kind == 2 and opened:
        points = _OPEN_HOOK.copy()
        _straighten(points, 7, control)
        return points, _OPEN_BREAKS
    outer, inner, breaks = _TYPES[kind]
    points = _shape(outer, inner)
    _straighten(points, 5, control)
    return points, breaks


def _straighten(points: np.ndarray, first: int, control: float) -> None:
    """Asymmetry: move the inner side's points (first..7) toward the straight edge tip → inner
    corner by (1 - control), and lower them, so that side is straighter and shorter."""
    tip, corner = points[first - 1], points[8]
    inner = points[first:8]
    along = np.clip(1 - inner[:, 0] / max(tip[0], 1e-9), 0, 1)[:, None]
    straight = tip + along * (corner - tip)
    points[first:8] = straight + control * (inner - straight)
    points[first:8, 0] *= 0.6 + 0.4 * control


def decode(code: int) -> tuple[int, float, int]:
    """(type, asymmetry control, side sign) from a flame code: 15 → (1, 0.5, +1); -3 → (3, 1.0, -1)."""
    magnitude = abs(int(code))
    kind, digit = (magnitude, 0) if magnitude < 10 else divmod(magnitude, 10)
    return kind, (digit / 10.0 if digit else 1.0), (1 if code > 0 else -1)


def _beziers(points: np.ndarray, breaks: tuple) -> np.ndarray:
    """Chained Béziers (B, n-1, 4, 2) through (B, n, 2), with sharp corners at `breaks`."""
    cuts = (0,) + tuple(breaks) + (points.shape[1] - 1,)
    return np.concatenate([catmull_rom_beziers(points[:, a:b + 1]) for a, b in zip(cuts[:-1], cuts[1:])], axis=1)


# Connection types 2-5 as (along the chord, across in units of wd) points; type 1 is the
# source's construction (eq. V.3, `_hump`), type 9 a composite of two of them.
_CONNECTIONS = {
    2: ((0.0, 0.0), (0.2, -0.18), (0.4, -0.3), (0.6, -0.3), (0.8, -0.18), (1.0, 0.0)),
    3: ((0.0, 0.0), (0.24, 0.34), (0.48, 0.04), (0.72, 0.34), (0.9, 0.12), (1.0, 0.0)),
    4: ((0.0, 0.0), (0.3, 0.16), (0.5, 0.85), (0.58, 0.36), (0.78, 0.12), (1.0, 0.0)),
    5: ((0.0, 0.0), (0.2, 0.05), (0.4, 0.08), (0.6, 0.08), (0.8, 0.05), (1.0, 0.0)),
}
_CONNECTION_BREAKS = {4: (2,)}
HUMP_REACH = 0.3        # type 1's wd is at most this share of the horizontal gap, so P3..P6 run forward
_COMPOSITE = (1, 5)     # a plain 9's two parts


def composite_parts(code: int) -> tuple[int, int] | None:
    """The two parts of a composite connection: 9 → (1, 5), 9AB → (A, B); None for the others."""
    magnitude = abs(int(code))
    if magnitude == 9:
        return _COMPOSITE
    first, second = divmod(magnitude - 900, 10)
    return (first, second) if 1 <= first <= 5 and 1 <= second <= 5 and magnitude < 1000 else None


def is_connection(code: int) -> bool:
    return abs(int(code)) in CONNECTION_TYPES or composite_parts(code) is not None


def _on_chord(start: np.ndarray, end: np.ndarray, x: float) -> np.ndarray:
    """The point of the chord start → end (its line) at abscissa x."""
    run = end[0] - start[0]
    share = (x - start[0]) / run if abs(run) > 1e-9 else 0.0
    return np.array([x, start[1] + share * (end[1] - start[1])])


def _hump(start: np.ndarray, end: np.ndarray, scale: float, lft: int) -> np.ndarray:
    """Connection type 1 by the source's construction (eq. V.3), led from the start (lft = +1) or
    the end (lft = -1): P3 = P1 + lft wd along x; P2 the midpoint of P1-P3 raised 0.5 wd;
    P4 = P3 + 0.2 (P6 - P3) + lft 0.2 wd and P5 = P3 + 0.5 (P6 - P3) - lft 0.3 wd along x, on the
    chord; wd the neighbours' mean half-width, at most HUMP_REACH of the gap (0 if they overlap)."""
    first, last = (start, end) if lft > 0 else (end, start)
    gap = lft * (last[0] - first[0])
    wd = min(scale, HUMP_REACH * max(gap, 0.0))
    p3 = _on_chord(first, last, first[0] + lft * wd)
    p2 = 0.5 * (first + p3) + np.array([0.0, 0.5 * wd])
    p4 = _on_chord(first, last, p3[0] + 0.2 * (last[0] - p3[0]) + lft * 0.2 * wd)
    p5 = _on_chord(first, last, p3[0] + 0.5 * (last[0] - p3[0]) - lft * 0.3 * wd)
    points = np.stack([first, p2, p3, p4, p5, last])
    return points if lft > 0 else points[::-1]


def connection_points(kind: int, start, end, scale: float = 0.0) -> tuple[np.ndarray, tuple]:
    """Control points (local, y up) of a connection from `start` (P1) to `end` (P6); kind signed.

    Type 1 is the source's hump (`_hump`). For the others heights are in units of
    wd = max(chord length, `scale`) (the neighbours' mean half-width), so a connection between
    nearly touching flames still shows its shape; they are lifted away from the base centre (up
    in the middle of the fire, outward on its steep flanks, where "up" would push into the body).
    A composite (9 or 9AB) dips below both ends and runs part A to the dip and part B from it
    (mirrored, B then A, for a negative code).
    """
    start, end = np.asarray(start, float), np.asarray(end, float)
    chord = end - start
    length = float(np.linalg.norm(chord))
    unit = max(length, scale, 1e-6)
    lft = 1 if kind > 0 else -1
    parts = composite_parts(kind)
    if parts is not None:
        dip = np.array([0.5 * (start[0] + end[0]), max(min(start[1], end[1]) - 0.35 * unit, 0.0)])
        first_kind, second_kind = parts if lft > 0 else parts[::-1]
        first, first_breaks = connection_points(lft * first_kind, start, dip, scale)
        second, second_breaks = connection_points(lft * second_kind, dip, end, scale)
        return (np.concatenate([first, second[1:]]),
                tuple(first_breaks) + (5,) + tuple(5 + b for b in second_breaks))
    if abs(kind) == 1:
        return _hump(start, end, scale, lft), ()
    local = np.array(_CONNECTIONS[abs(kind)])
    breaks = _CONNECTION_BREAKS.get(abs(kind), ())
    if kind < 0:
        local = np.stack([1 - local[::-1, 0], local[::-1, 1]], -1)
        breaks = tuple(5 - b for b in breaks)
    normal = np.array([-chord[1], chord[0]]) / max(length, 1e-9) if length > 1e-9 else np.array([0.0, 1.0])
    outward = 0.5 * (start + end) + np.array([0.0, 0.25 * unit])
    normal = normal if normal @ outward >= 0 else -normal
    points = start + local[:, :1] * chord + local[:, 1:] * unit * normal
    points[:, 1] = np.maximum(points[:, 1], 0.0)
    return points, breaks


# --- the parameter matrix -----------------------------------------------------------------

@dataclass(frozen=True)
class Layout:
    base: np.ndarray     # (2,) screen position of the base centre
    width: float
    height: float


def layout(params: FireParams, ctx: FrameContext) -> Layout:
    return Layout(np.array(params.base, float), float(params.width), float(params.height))


def _smootherstep(x):
    return x * x * x * (x * (x * 6 - 15) + 10)


def _spread(count: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, count)


def half_widths(count: int, width: float) -> np.ndarray:
    """Nominal flame half-widths: flames fill the base with room for connections."""
    share = 0.50    # of the spacing between reference points: the rest is room for connections
    middle = np.sin(np.pi * _spread(count))
    return share * width / (count - 1 + 2 * share) * (0.85 + 0.3 * middle)


def mound_height(lay: Layout) -> float:
    """The mound's height in the middle: a narrow fire (a torch) keeps it in proportion to its
    width, so its side flames are not left standing apart at the foot of a tall step."""
    return MOUND * min(lay.height, lay.width)


def _mound(count: int, lay: Layout, widths: np.ndarray) -> np.ndarray:
    """Undisturbed reference points (N, 2): u spread over the base, v on the mound."""
    s = _spread(count)
    u = (lay.width / 2 - widths) * (2 * s - 1)
    v = mound_height(lay) * np.sin(np.pi * s) ** 0.8
    return np.stack([u, v], -1)


def _nominal_lengths(count: int, lay: Layout) -> np.ndarray:
    """Tongue lengths before jitter: the middle flames are the tallest; a narrow fire (a torch)
    keeps them in proportion to its width."""
    scale = min(lay.height, 1.6 * lay.width)
    return (0.27 + 0.38 * np.sin(np.pi * _spread(count)) ** 1.5) * scale


def _lean(points: np.ndarray) -> np.ndarray:
    """Tongue angle from the fan guide: outer flames lean out a little."""
    return np.pi / 2 + 0.22 * (np.arctan2(points[:, 1], points[:, 0]) - np.pi / 2)


def position_skeleton(params: FireParams, lay: Layout, seeds: Seeds, frame: float,
                      widths: np.ndarray | None = None) -> np.ndarray:
    """(N, 2) reference points (u, v) of the body flames at `frame` (docs/models.md, fire)."""
    count = params.flames
    s = _spread(count)
    widths = half_widths(count, lay.width) if widths is None else widths
    u, v = _mound(count, lay, widths).T
    envelope = np.sin(np.pi * s)
    spacing = lay.width / (count - 1)
    if params.positions == "noise":
        along, across = _noise_field(seeds.child("texture"), s, frame / params.texture_frames)
    else:
        drawing = np.floor(frame / params.hold)
        ids = combine_ids(drawing.astype(np.int64), np.arange(count), _FLAME_RADIX)
        along, across = seeds.rnd(ids, _PositionStream.ALONG), seeds.rnd(ids, _PositionStream.ACROSS)
    amount = 0.35 + params.variation
    guide = np.arctan2(v, u)
    radial = envelope * along * amount * 0.45 * mound_height(lay)
    tangential = envelope * across * amount * 0.22 * spacing
    u = u + radial * np.cos(guide) - tangential * np.sin(guide)
    v = np.maximum(v + radial * np.sin(guide) + tangential * np.cos(guide), 0.0)
    return np.stack([u, v], -1)


def _noise_field(seeds: Seeds, s: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Two displacement components in [-1, 1] over the fan, blended between noise textures."""
    texture = int(np.floor(t))
    weight = _smootherstep(t - texture)
    norm = np.sqrt((1 - weight) ** 2 + weight ** 2)
    result = []
    for component in (0, 1):
        # Texture m: value noise over the fan position, 3 lattice cells across, drifting slowly.
        coordinate = 3.0 * s + 0.25 * t
        here = seeds.noise(np.full_like(s, combine_ids(texture, component, 2), dtype=np.int64), coordinate,
                           _TextureStream.FIELD)
        after = seeds.noise(np.full_like(s, combine_ids(texture + 1, component, 2), dtype=np.int64), coordinate,
                            _TextureStream.FIELD)
        result.append(np.clip(((1 - weight) * here + weight * after) / norm, -1, 1))
    return result[0], result[1]


@dataclass(frozen=True)
class Matrix:
    """One frame's row of MP: per flame (N,) arrays in local px, theta in radians."""

    codes: np.ndarray
    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    width: np.ndarray
    theta: np.ndarray
    connect: np.ndarray
    opened: np.ndarray
    curl: np.ndarray      # tip swing toward the outer side, in half-widths (not in the source's MP: 0 if authored)
    former: np.ndarray    # the type code being left, and its open flag (the codes themselves if authored) ...
    former_opened: np.ndarray
    change: np.ndarray    # ... and how far the in-between has come to `codes`: 1 = all the way


def authored_matrix(params: FireParams, index: int) -> Matrix:
    assert params.matrix is not None, "only for an authored matrix"
    rows = np.array(params.matrix[index % len(params.matrix)], dtype=np.float64)
    return Matrix(rows[:, 0].astype(np.int64), rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4],
                  np.radians(rows[:, 5]), rows[:, 6].astype(np.int64), rows[:, 7].astype(bool), np.zeros(len(rows)),
                  rows[:, 0].astype(np.int64), rows[:, 7].astype(bool), np.ones(len(rows)))


def _kinds(codes: np.ndarray) -> np.ndarray:
    """The type (1-5) of each flame code."""
    return np.array([decode(code)[0] for code in codes])


def _outer(count: int) -> np.ndarray:
    j = np.arange(count)
    return (j < 2) | (j >= count - 2)


def _shape_choice(seeds: Seeds, shape_ids: np.ndarray, left: np.ndarray, connect_side: np.ndarray):
    """Type codes, open flags and connection codes of the flames for one set of shape identities.

    The outermost two flames are full tongues (±1) for ever, their neighbours tongues or hooks;
    the interior draws full tongue 45%, hook 40%, short lobe 15% (lobes only off-centre)."""
    count = len(shape_ids)
    j = np.arange(count)
    s = _spread(count)
    outer = _outer(count)
    outermost = j % (count - 1) == 0
    pick = np.searchsorted(np.cumsum([0.45, 0.4, 0.15]), seeds.uniform(shape_ids, _MatrixStream.KIND), side="right")
    kinds = np.where(outermost, 1, np.array(BODY_TYPES)[np.minimum(pick, 2)])
    kinds = np.where((kinds == 3) & (np.abs(2 * s - 1) < 0.4), 1, kinds)      # lobes stay on the flanks
    kinds = np.where(outer & (kinds == 3), 2, kinds)
    digits = np.where(~outermost & (seeds.uniform(shape_ids, _MatrixStream.ASYMMETRIC) < 0.45),
                      (5 + 5 * seeds.uniform(shape_ids, _MatrixStream.ASYMMETRY)).astype(int), 0)
    centre = np.abs(2 * s - 1) < 1e-9
    # The centre flame's side is drawn once: an in-between from one mirror image to the other
    # would squeeze it through a needle.
    side = np.where(left, 1, np.where(centre & (seeds.uniform(j, _MatrixStream.SIDE) < 0.5), 1, -1))
    codes = side * np.where(digits > 0, 10 * kinds + digits, kinds)
    connect_draws = seeds.uniform(shape_ids, _MatrixStream.CONNECTION)
    connect_kind = np.array(CONNECTION_TYPES)[(connect_draws * len(CONNECTION_TYPES)).astype(int)]
    outer_kind = np.array([1, 5, 2, 3])[(seeds.uniform(j, _MatrixStream.OUTER_CONNECTION) * 4).astype(int)]
    connect_kind = np.where(outer, outer_kind, connect_kind)
    # A composite draws its two parts: a hump, scallop or small tongue down to the dip, then any
    # of the five up from it.
    first = np.array([1, 3, 4])[(seeds.uniform(shape_ids, _MatrixStream.COMPOSITE_FIRST) * 3).astype(int)]
    second = 1 + (seeds.uniform(shape_ids, _MatrixStream.COMPOSITE_SECOND) * 5).astype(int)
    connect_kind = np.where(connect_kind == 9, 900 + 10 * first + second, connect_kind)
    opened = (kinds == 2) & (seeds.uniform(shape_ids, _MatrixStream.OPEN) < 0.5)
    return codes.astype(np.int64), opened, (connect_kind * connect_side).astype(np.int64)


def generated_matrix(params: FireParams, lay: Layout, seeds: Seeds, index: int) -> Matrix:
    """The source's stochastic rules (docs/models.md, fire) for frame `index`."""
    count = params.flames
    j = np.arange(count)
    s = _spread(count)
    drawing = index // params.hold
    ids = combine_ids(drawing, j, _FLAME_RADIX)
    outer = _outer(count)
    widths = half_widths(count, lay.width) * (1 + 0.25 * params.variation * seeds.rnd(ids, _MatrixStream.WIDTH))
    points = position_skeleton(params, lay, seeds.child("positions"), index, widths)
    # Type, asymmetry, open flag and connection: outer flames from their identity, the others
    # redrawn every TYPE_CHANGE drawings; the shape is in-betweened from the former type to the
    # new one over those drawings, so a change never jumps.
    clock = (drawing + TYPE_CHANGE * seeds.uniform(j, _MatrixStream.EPOCH)) / TYPE_CHANGE
    epoch = np.floor(clock).astype(np.int64)
    change = (np.floor((clock - epoch) * TYPE_CHANGE) + 1) / TYPE_CHANGE
    # Sides from the flame's place in the fan, not its jittered position, so a flame near the
    # middle does not flip its mirror image from one drawing to the next.
    left, connect_side = 2 * s - 1 < -1e-9, np.where(s <= 0.5, 1, -1)
    codes, opened, connect = _shape_choice(seeds, np.where(outer, j, combine_ids(epoch + 1, j, _FLAME_RADIX)),
                                           left, connect_side)
    former, former_opened, _ = _shape_choice(seeds, np.where(outer, j, combine_ids(epoch, j, _FLAME_RADIX)),
                                             left, connect_side)
    change = np.where(outer, 1.0, change)
    # Sizes: l + rnd(l) per drawing plus slow noise; the middle flames are the tallest.
    drawing_time = drawing / 3.0
    middle = np.sin(np.pi * s)
    amount = params.variation
    stretch = (0.65 * seeds.noise(j, drawing_time, _MatrixStream.STRETCH_NOISE)
               + 0.35 * seeds.rnd(ids, _MatrixStream.STRETCH))
    length = _nominal_lengths(count, lay) * (1 + 0.55 * amount * stretch)
    lobe = (1 - change) * (_kinds(former) == 3) + change * (_kinds(codes) == 3)
    length = length * (1 + 0.1 * lobe)
    theta = _lean(points) + amount * (0.30 * seeds.noise(j, drawing_time, _MatrixStream.LEAN_NOISE)
                                      + 0.12 * seeds.rnd(ids, _MatrixStream.LEAN))
    # Curl: tongues bend like licks of flame, more on the flanks, changing slowly over drawings.
    curl = (0.25 + 0.35 * (1 - middle)) + amount * 1.3 * seeds.noise(j, drawing_time, _MatrixStream.CURL)
    return Matrix(codes, points[:, 0], points[:, 1], length, widths, theta, connect, opened, curl,
                  former, former_opened, change)


# --- geometry ------------------------------------------------------------------------------

def bend_offset(heights, delta: float, ymax: float) -> np.ndarray:
    """The source's wind displacement ymax tan(Δθ) (1 - cos(fa pi/2)), fa = height / ymax (zero at the base)."""
    fa = np.maximum(np.asarray(heights, dtype=np.float64), 0.0) / ymax
    return ymax * np.tan(delta) * (1 - np.cos(fa * np.pi / 2))


def bend(points, delta: float, ymax: float) -> np.ndarray:
    """Points (local, y up) bent by the wind: u' = u + bend_offset(v)."""
    points = np.array(points, dtype=np.float64)
    points[..., 0] += bend_offset(points[..., 1], delta, ymax)
    return points


def wind_at(params: FireParams, index: float) -> float:
    amplitude, period = params.sway
    return params.wind + amplitude * np.sin(2 * np.pi * index / period)


@dataclass(frozen=True)
class FlameShapes:
    points: np.ndarray          # (N, 9, 2) local control points (unbent)
    breaks: list                # per flame spline breaks
    body: np.ndarray            # (N,) True for body types 1-3 (closed down to the base line)
    tips: np.ndarray            # (N, 2) triangle tops
    references: np.ndarray      # (N, 2)
    width: np.ndarray           # (N,) half-widths


def _oblique(code: int, opened: bool, curl: float) -> tuple[np.ndarray, tuple]:
    """(9, 2) points of one flame in its triangle's frame, b in half-widths toward +x, and its
    spline breaks; the curl swings the tip toward the outer side."""
    kind, control, sign = decode(code)
    points, breaks = _type_points(kind, control, opened)
    points[:, 1] += curl * points[:, 0] ** 2
    points[:, 1] *= -sign
    return points, breaks


def _matched(*shapes: tuple) -> list[tuple[np.ndarray, tuple]]:
    """(points, breaks) of shapes given as (points, breaks, open hook?), with their tips on the
    same index: beside an open hook (main tip 6), a shape with its tip at 4 is resampled along its
    sides to put the tip at 6 too, so an in-between runs tip to tip, not tip to notch."""
    if len({opened for *_, opened in shapes}) == 1:
        return [(points, breaks) for points, breaks, _ in shapes]
    tip = 6
    result = []
    for points, breaks, opened in shapes:
        if not opened:
            points = np.concatenate([resample_polyline(points[:5], tip + 1),
                                     resample_polyline(points[4:], 9 - tip)[1:]])
            breaks = tuple(tip if b == 4 else b for b in breaks)
        result.append((points, breaks))
    return result


def flame_shapes(matrix: Matrix) -> FlameShapes:
    count = len(matrix.codes)
    references = np.stack([matrix.x, matrix.y], -1)
    tips = references + matrix.length[:, None] * np.stack([np.cos(matrix.theta), np.sin(matrix.theta)], -1)
    oblique = np.empty((count, 9, 2))
    breaks = []
    for j, code in enumerate(matrix.codes):
        oblique[j], flame_breaks = _oblique(code, bool(matrix.opened[j]), matrix.curl[j])
        if matrix.change[j] < 1:
            # An in-between from the former type: the control points move a share of the way in
            # the triangle's frame, tip to tip, and the corners of both types stay sharp.
            former, former_breaks = _oblique(matrix.former[j], bool(matrix.former_opened[j]), matrix.curl[j])
            (former, former_breaks), (current, flame_breaks) = _matched(
                (former, former_breaks, bool(matrix.former_opened[j]) and decode(matrix.former[j])[0] == 2),
                (oblique[j], flame_breaks, bool(matrix.opened[j]) and decode(code)[0] == 2))
            oblique[j] = former + matrix.change[j] * (current - former)
            flame_breaks = tuple(sorted(set(flame_breaks) | set(former_breaks)))
        breaks.append(flame_breaks)
    body = np.isin(_kinds(matrix.codes), BODY_TYPES)
    axis = tips - references
    points = (references[:, None, :] + oblique[..., :1] * axis[:, None, :]
              + (oblique[..., 1] * matrix.width[:, None])[..., None] * np.array([1.0, 0.0]))
    points[..., 1] = np.maximum(points[..., 1], 0.0)
    return FlameShapes(points, breaks, body, tips, references, matrix.width)


def _to_screen(points, lay: Layout) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    return np.stack([lay.base[0] + points[..., 0], lay.base[1] - points[..., 1]], -1)


def base_line(u, lay: Layout) -> np.ndarray:
    """Height v (<= 0) of the fire's bottom edge at u: a shallow bowl, BASE_DEPTH min(W, H) deep in
    the middle, with a slow irregular swell as a brush would leave it; 0 at the base's end points,
    and the same in every drawing, so the base never slides or boils."""
    x = np.clip(2 * np.asarray(u, dtype=np.float64) / lay.width, -1.0, 1.0)
    swell = 1 + 0.16 * np.sin(2.6 * np.pi * x + 0.7) + 0.1 * np.sin(5.3 * np.pi * x + 2.1)
    return -BASE_DEPTH * min(lay.width, lay.height) * np.sqrt(1 - x * x) * swell


def _along_base(left, right, lay: Layout) -> np.ndarray:
    """(B, BASE_POINTS, 2) local points along the bottom edge from u = `left` to `right`, per row."""
    u = np.linspace(np.asarray(left, dtype=np.float64), np.asarray(right, dtype=np.float64), BASE_POINTS, axis=-1)
    return np.stack([u, base_line(u, lay)], -1)


def skirts(shapes: FlameShapes, lay: Layout) -> np.ndarray:
    """(N, 2) u where each flame's column meets the bottom edge, under its corners 0 and 8.

    A flame high on the mound does not stand on a straight column: its sides run down and out
    (SKIRT u per unit of height) toward its neighbours' reference points, so the body below the
    tongues reads as one mass and no gap between flames reaches down to the base.
    """
    corners = shapes.points[:, [0, 8]]
    refs = shapes.references[:, 0]
    left_limit = np.r_[-lay.width / 2, refs[:-1]]
    right_limit = np.r_[refs[1:], lay.width / 2]
    leftward = corners[..., 0] <= refs[:, None]
    reach = np.where(leftward, corners[..., 0] - left_limit[:, None], right_limit[:, None] - corners[..., 0])
    spread = np.minimum(SKIRT * corners[..., 1], np.maximum(reach, 0.0))
    return corners[..., 0] + np.where(leftward, -spread, spread)


def _outline_paths(points: np.ndarray, breaks_list: list, feet: np.ndarray | None, delta: float,
                   lay: Layout) -> list[tuple[np.ndarray, np.ndarray]]:
    """(vertices, codes) per flame: splines through bent control points; with `feet` ((N, 2) u of
    corners 0 and 8 on the bottom edge, NaN for a flame left open) closed down along the edge."""
    bent = bend(points, delta, lay.height)
    groups: dict[tuple, list[int]] = {}
    for j, breaks in enumerate(breaks_list):
        groups.setdefault(tuple(breaks), []).append(j)
    beziers = np.empty((len(points), points.shape[1] - 1, 4, 2))
    for breaks, members in groups.items():
        beziers[members] = _beziers(_to_screen(bent[members], lay), breaks)
    count = len(points)
    segments = beziers[:, :, 1:].reshape(count, -1, 2)
    starts = beziers[:, :1, 0]
    cubics = np.full(segments.shape[1], CUBIC)
    opened = np.concatenate([starts, segments, starts], axis=1)
    open_codes = np.r_[MOVE, cubics, CLOSE].astype(np.uint8)
    if feet is None:
        return [(opened[j], open_codes) for j in range(count)]
    closing = _to_screen(_along_base(np.nan_to_num(feet[:, 1]), np.nan_to_num(feet[:, 0]), lay), lay)
    closed = np.concatenate([starts, segments, closing, starts], axis=1)
    closed_codes = np.r_[MOVE, cubics, np.full(BASE_POINTS, LINE), CLOSE].astype(np.uint8)
    return [(opened[j], open_codes) if np.isnan(feet[j, 0]) else (closed[j], closed_codes) for j in range(count)]


def _up_the_side(side: np.ndarray, height: float, inward: float) -> np.ndarray:
    """The point at `height` on a flame side's control polygon `side` (corner first, going up),
    moved `inward` toward the flame so that it lies under the spline drawn through them."""
    above = np.flatnonzero(side[:, 1] >= height)
    if len(above) == 0 or above[0] == 0:
        return side[0]
    low, high = side[above[0] - 1], side[above[0]]
    share = (height - low[1]) / max(high[1] - low[1], 1e-9)
    return np.array([low[0] + share * (high[0] - low[0]) + inward, height])


def _facing_side(points: np.ndarray, rightward: bool) -> np.ndarray:
    """A flame's right (or left) side as control points from its corner up to its tip."""
    return points[8:3:-1] if (points[8, 0] > points[0, 0]) == rightward else points[:5]


def _connection_ends(shapes: FlameShapes, j: int) -> tuple[np.ndarray, np.ndarray]:
    """P1 and P6 of connection j: flame j-1's right corner and flame j's left corner, the lower
    of them raised up its flame's side to the other's height (at most halfway up that flame),
    so the gap between a flame standing on the base and one on the mound is bridged above the
    base line instead of opening down to it."""
    corners = (shapes.references[j - 1] + [shapes.width[j - 1], 0.0], shapes.references[j] - [shapes.width[j], 0.0])
    if not (shapes.body[j - 1] and shapes.body[j]):        # a closed top-type flame has no sides to climb
        return corners
    sides = (_facing_side(shapes.points[j - 1], True), _facing_side(shapes.points[j], False))
    level = max(side[0, 1] for side in sides)
    ends = []
    for side, flame, inward in zip(sides, (j - 1, j), (-1.0, 1.0)):
        height = max(side[0, 1], min(level, 0.5 * side[:, 1].max()))
        nudge = inward * 0.25 * abs(side[0, 0] - shapes.references[flame, 0])
        ends.append(_up_the_side(side, height, nudge))
    return ends[0], ends[1]


def _connection_paths(shapes: FlameShapes, matrix: Matrix, delta: float, lay: Layout):
    """(name, vertices, codes, control points) per connection j (between flames j-1 and j)."""
    refs = shapes.references
    pieces = []
    for j in range(1, len(matrix.codes)):
        start, end = _connection_ends(shapes, j)
        scale = 0.5 * (matrix.width[j - 1] + matrix.width[j])
        control, breaks = connection_points(int(matrix.connect[j]), start, end, scale)
        # Under-lay: from P6 along flame j's base to its reference, down, back along the bottom edge
        # and up under flame j-1. (Only under body flames: a closed top-type flame has no column to
        # hide it.)
        right = refs[j][0] if shapes.body[j] else end[0]
        left = refs[j - 1][0] if shapes.body[j - 1] else start[0]
        floor = _along_base(right, left, lay)
        if not (shapes.body[j - 1] and shapes.body[j]):     # no column beside it reaches the bowl
            floor[:, 1] = 0.0
        under = np.concatenate([[[right, end[1]]], floor, [[left, start[1]]]])
        pieces.append((j, control, under, breaks))
    # Connections of one shape (point count and corners) are bent and splined together.
    groups: dict[tuple, list] = {}
    for piece in pieces:
        groups.setdefault((len(piece[1]), piece[3]), []).append(piece)
    result = {}
    for (size, breaks), members in groups.items():
        outline = np.stack([np.concatenate([control, under]) for _, control, under, _ in members])
        screen = _to_screen(bend(outline, delta, lay.height), lay)
        beziers = _beziers(screen[:, :size], breaks)
        segments = beziers[:, :, 1:].reshape(len(members), -1, 2)
        vertices = np.concatenate([screen[:, :1], segments, screen[:, size:], screen[:, :1]], axis=1)
        codes = np.r_[MOVE, np.full(segments.shape[1], CUBIC), np.full(BASE_POINTS + 2, LINE), CLOSE].astype(np.uint8)
        for row, (j, control, _, _) in enumerate(members):
            result[j] = (f"connection-{j}", vertices[row], codes, control)
    return [result[j] for j in sorted(result)]


def _paint(palette: str, lay: Layout, delta: float) -> tuple[RadialGradient, RadialGradient]:
    core, yellow, orange, red, deep, _ = (Color.parse(c) for c in PALETTES[palette])
    centre = _to_screen(bend([[0.0, 0.2 * lay.height]], delta, lay.height), lay)[0]
    radius = 0.95 * max(0.8 * min(lay.height, 1.6 * lay.width), 0.75 * lay.width)
    body = RadialGradient(tuple(centre), radius, ((0.0, yellow), (0.22, yellow.mix(orange, 0.35)), (0.42, orange),
                                                   (0.7, red), (1.0, red.mix(deep, 0.6))))
    inner = RadialGradient(tuple(centre), radius, ((0.0, core), (0.3, yellow), (0.6, yellow.mix(orange, 0.6)),
                                                    (1.0, orange)))
    return body, inner


def _core_points(shapes: FlameShapes, scale: float) -> np.ndarray:
    """Each flame's inner tongue: its control points scaled toward the middle of its base, the two
    corners drawn together into one point below them, so the tongue tapers at both ends (a lick
    of hotter flame, not a cut stick)."""
    anchor = shapes.references.copy()
    anchor[:, 1] *= 0.5
    points = anchor[:, None, :] + scale * (shapes.points - anchor[:, None, :])
    corners = points[:, [0, 8]]
    bottom = corners.mean(axis=1)
    bottom[:, 1] -= CORE_TAPER * 0.5 * np.linalg.norm(corners[:, 0] - corners[:, 1], axis=-1)
    points[:, 0] = points[:, 8] = bottom
    # A flame standing on the base line lifts its inner tongue so the point stays above it.
    points[..., 1] += np.maximum(-bottom[:, 1], 0.0)[:, None]
    return points


def _drawing_order(count: int) -> np.ndarray:
    """Outer flames first, the middle ones last (in front), as the fire's depth reads."""
    j = np.arange(count)
    return j[np.argsort(-np.abs(j - (count - 1) / 2), kind="stable")]


def _body_group(params: FireParams, matrix: Matrix, shapes: FlameShapes, delta: float, lay: Layout, paints):
    body_paint, inner_paint = paints
    feet = np.where(shapes.body[:, None], skirts(shapes, lay), np.nan)
    connections = [Path(name, vertices, codes, body_paint)
                   for name, vertices, codes, _ in _connection_paths(shapes, matrix, delta, lay)]
    outlines = _outline_paths(shapes.points, shapes.breaks, feet, delta, lay)
    cores = (_outline_paths(_core_points(shapes, params.core), shapes.breaks, None, delta, lay)
             if params.core > 0 else None)
    flames = []
    for j in _drawing_order(len(outlines)):
        children = [Path("outline", *outlines[int(j)], body_paint)]
        if cores is not None and shapes.body[j]:
            children.append(Path("core", *cores[int(j)], inner_paint))
        flames.append(Group(f"flame-{j}", tuple(children)))
    return Group("body", tuple(connections) + tuple(flames))


@dataclass(frozen=True)
class TopFlames:
    ids: np.ndarray             # (T,) identity (group, layer, rise number)
    points: np.ndarray          # (T, 9, 2) local control points
    kinds: np.ndarray           # (T,)
    progress: np.ndarray        # (T,) 0 at the start, 1 at the top
    centres: np.ndarray         # (T, 2) local reference point of each top flame


def _drawn_tips(params: FireParams, lay: Layout, seeds: Seeds, moment: int) -> tuple[np.ndarray, np.ndarray]:
    """(tips (F, 2), lengths (F,)) of the body flames as drawn at frame `moment`. A frame's
    six top flames were born at up to six moments, mostly the same as the last frame's:
    rebuilding each body made the fire three times slower, so bodies are kept (a bounded
    cache keyed by every value they depend on; parameters that cannot be hashed skip it)."""
    key = (params, tuple(lay.base), lay.width, lay.height, seeds.entropy, seeds.path, moment)
    try:
        hash(key)
    except TypeError:
        return _tips(params, lay, seeds, moment)
    return _cached_tips(*key)


@functools.lru_cache(maxsize=256)
def _cached_tips(params: FireParams, base: tuple, width: float, height: float, entropy: int, path: tuple,
                 moment: int) -> tuple[np.ndarray, np.ndarray]:
    tips, lengths = _tips(params, Layout(np.array(base), width, height), Seeds(entropy, path), moment)
    tips.setflags(write=False)
    lengths.setflags(write=False)
    return tips, lengths


def _tips(params: FireParams, lay: Layout, seeds: Seeds, moment: int) -> tuple[np.ndarray, np.ndarray]:
    matrix = frame_matrix(params, lay, seeds, moment)
    points = flame_shapes(matrix).points
    return points[np.arange(len(points)), np.argmax(points[..., 1], axis=1)], np.array(matrix.length, dtype=np.float64)


def top_flames(params: FireParams, lay: Layout, seeds: Seeds, index: int) -> TopFlames:
    """Three groups × two layers of detached flames rising linearly to H while shrinking.

    Each top flame takes its reference once, at the frame it is born in, from the body drawn
    then (authored, or generated with all its jitter): the drawn tip of its group's lowest
    flame, so it leaves a tongue the eye has just seen; from there its rise is linear whatever
    the body does later. It is a separated tongue tip, TOP_SIZE of that flame's length at most.
    `seeds` is the fire's node: the top flames draw on its `top` child.
    """
    top_seeds = seeds.child("top")
    drawing_time = (index // params.hold) * params.hold
    # The six flames (group, layer) drawn at once: each draw is keyed by identity, so the
    # batch draws exactly what one call per flame would.
    group, layer = np.repeat(np.arange(3), 2), np.tile(np.arange(2), 3)
    offset = 0.5 * layer + top_seeds.uniform(group, _TopStream.CLOCK)
    clock = drawing_time / params.rise + offset
    number = np.floor(clock).astype(np.int64)
    phase = clock - number
    born = np.maximum(0, np.round((number - offset) * params.rise).astype(np.int64))
    starts, reference_lengths = np.empty((6, 2)), np.empty(6)
    for moment in np.unique(born):
        tips, lengths = _drawn_tips(params, lay, seeds, int(moment))
        thirds = np.array_split(np.arange(len(tips)), 3)
        for k in np.flatnonzero(born == moment):
            members = thirds[group[k]]
            lowest = members[np.argmin(tips[members, 1])]
            starts[k] = tips[lowest]
            reference_lengths[k] = lengths[lowest]
    identity = combine_ids(combine_ids(number, group, 3), layer, 2)
    kinds = np.array(TOP_FLAME_TYPES)[(top_seeds.uniform(identity, _TopStream.KIND) * 3).astype(np.int64)]
    # Shrinks linearly (with noise) as it rises; grows in over the first tenth so it never pops.
    shrink = (np.minimum(1.0, phase / 0.1) * (1 - phase)
              * (1 + 0.15 * top_seeds.noise(identity, phase * 3, _TopStream.SHRINK)))
    length = shrink * reference_lengths * top_seeds.uniform(identity, _TopStream.LENGTH, 0.65 * TOP_SIZE, TOP_SIZE)
    half = length * np.array([_TOP_SHAPES[int(kind)][2] for kind in kinds])
    sway = lay.width * 0.08 * (top_seeds.rnd(identity, _TopStream.SWAY)
                               + 0.5 * top_seeds.noise(identity, phase * 2, _TopStream.SWAY_NOISE))
    centres = np.stack([starts[:, 0] + sway * phase, starts[:, 1] + (lay.height - starts[:, 1]) * phase], axis=-1)
    lean = np.pi / 2 + 0.35 * top_seeds.rnd(identity, _TopStream.LEAN)
    oblique = np.stack([_TOP_SHAPES[int(kind)][0] for kind in kinds])
    axis = length[:, None] * np.stack([np.cos(lean), np.sin(lean)], axis=-1)
    side = np.where(top_seeds.uniform(identity, _TopStream.SIDE) < 0.5, 1.0, -1.0)
    points = (centres[:, None, :] + oblique[..., :1] * axis[:, None, :]
              + (oblique[..., 1:] * half[:, None, None] * side[:, None, None]) * np.array([1.0, 0.0]))
    return TopFlames(identity, points, kinds, phase, centres)


def _top_paint(palette: str, lay: Layout) -> LinearGradient:
    """The top flames' colours: the body's light-to-mid ones, yellow-orange where they leave the
    tongues, cooling to orange-red (never the body's deep edge colour) as they near H."""
    _, yellow, orange, red, _, _ = (Color.parse(c) for c in PALETTES[palette])
    low, high = _to_screen([[0.0, 0.35 * lay.height], [0.0, lay.height]], lay)
    return LinearGradient(tuple(low), tuple(high), ((0.0, yellow.mix(orange, 0.35)), (0.5, orange),
                                                     (1.0, orange.mix(red, 0.4))))


def _top_group(tops: TopFlames, delta: float, lay: Layout, paint) -> Group:
    breaks = [_TOP_SHAPES[int(kind)][1] for kind in tops.kinds]
    outlines = _outline_paths(tops.points, breaks, None, delta, lay)
    visible = tops.progress < 0.999
    return Group("top-flames", tuple(Path(f"top-flame-{identity}", *outline, paint)
                                     for identity, outline, shown in zip(tops.ids, outlines, visible) if shown))


def _glow_group(params: FireParams, lay: Layout, seeds: Seeds, delta: float, index: int) -> Group:
    if params.glow <= 0:
        return Group("glow")
    color = Color.parse(PALETTES[params.palette][5])
    flicker = 1 + 0.12 * seeds.noise(0, index / 5.0, _GlowStream.FLICKER)
    strength = float(np.clip(params.glow * flicker, 0, 1))
    centre = _to_screen(bend([[0.0, 0.32 * lay.height]], delta, lay.height), lay)[0]
    radius = 0.85 * max(lay.height, lay.width)
    paint = RadialGradient(tuple(centre), radius, (
        (0.0, color.with_alpha(0.7 * strength)), (0.25, color.with_alpha(0.38 * strength)),
        (0.55, color.with_alpha(0.12 * strength)), (1.0, color.with_alpha(0.0))))
    vertices, codes = cubic_subpaths(ellipse_beziers(centre[None], radius, radius), closed=True)
    return Group("glow", (Path("glow", vertices, codes, paint),))


def _debug_group(shapes: FlameShapes, matrix: Matrix, delta: float, lay: Layout, size: float) -> Group:
    origin = _to_screen([[0.0, 0.0]], lay)[0]
    refs = _to_screen(bend(shapes.references, delta, lay.height), lay)
    guides = [polyline(np.stack([origin, ref])) for ref in refs]
    corners = np.stack([shapes.references - np.c_[matrix.width, 0 * matrix.width], shapes.tips,
                        shapes.references + np.c_[matrix.width, 0 * matrix.width]], 1)
    triangles = [polyline(tri, closed=True) for tri in _to_screen(bend(corners, delta, lay.height), lay)]
    width = max(0.7, 0.0025 * size)
    controls = _to_screen(bend(shapes.points, delta, lay.height), lay).reshape(-1, 2)
    return Group("debug", (
        Path("guide-lines", *join_subpaths(guides), None,
             Stroke(Color(0.3, 0.9, 1.0, 0.9), width, dash=(4 * width, 3 * width))),
        Path("flame-skeletons", *join_subpaths(triangles), None, Stroke(Color(1, 1, 1, 0.9), width)),
        Dots("reference-points", refs, 3 * width, Color(0.3, 0.9, 1.0, 1.0)),
        Dots("control-points", controls, 1.8 * width, Color(1.0, 1.0, 1.0, 1.0)),
        Path("base", *polyline(_to_screen([[-lay.width / 2, 0], [lay.width / 2, 0]], lay)), None,
             Stroke(Color(0.3, 0.9, 1.0, 0.9), 2 * width)),
    ))


def frame_matrix(params: FireParams, lay: Layout, seeds: Seeds, index: int) -> Matrix:
    if params.matrix is not None:
        return authored_matrix(params, index)
    return generated_matrix(params, lay, seeds.child("matrix"), index)


def cost(params: FireParams, ctx: FrameContext) -> float:
    """Elements of a frame: about 90 vertices per body flame with its connection and top
    flames; the body, its flames and the glow painted over the fire's extent."""
    lay = layout(params, ctx)
    extent = lay.width * lay.height
    return 100 + (90 + 3 * _cost.NODE) * params.flames + _cost.painted(4 * params.flames + 1, extent, ctx)


@register("fire", FireParams, parts=("glow", "body", "top-flames"), background="#17131f",
          environment={"wind": lambda env: env.wind}, cost=cost, cost_drivers=("width", "height", "flames"))
def draw(params: FireParams, ctx: FrameContext) -> list[Group]:
    """Bonfire or torch: a body of flames on a fan skeleton, top flames, glow; wind and sway."""
    seeds = ctx.seeds.child("fire")
    lay = layout(params, ctx)
    delta = wind_at(params, ctx.index)
    matrix = frame_matrix(params, lay, seeds, ctx.index)
    shapes = flame_shapes(matrix)
    paints = _paint(params.palette, lay, delta)
    tops = _top_group(top_flames(params, lay, seeds, ctx.index), delta, lay, _top_paint(params.palette, lay)) \
        if params.top_flames else Group("top-flames")
    parts = [
        _glow_group(params, lay, seeds.child("glow"), delta, ctx.index),
        _body_group(params, matrix, shapes, delta, lay, paints),
        tops,
    ]
    if ctx.debug:
        parts.append(_debug_group(shapes, matrix, delta, lay, ctx.size))
    return parts
