"""Strokes: skeletal spray-brush strokes listed in the scene, each solid, dry spray or
wet, with its width, density and colours along the skeleton (what a stroke leaves out
comes from the layer); without `strokes`, a sheet of sample strokes. Strokes draw in
list order into one group, `strokes`. The model, its rules and the source's names:
docs/models.md, section strokes.

Colour along s (the source's BC(s)): `colors_along` keys the stroke's colours and
`weights_along` their weights along s. A solid or wet outline takes at every guide the
heaviest colour there; where that changes along the stroke the outline is drawn as bands
of one guide interval's colour each, every band reaching one interval into the next so
that no anti-aliased seam shows between them, all opaque inside a group of the stroke's
opacity (so the overlaps do not darken a wet stroke). The spray picks per dot from the
colours and weights at its own s.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..brush import (
    BOIL_DOC,
    FOOTPRINTS,
    MODES,
    PROFILES,
    SPRAYS,
    Brush,
    outline_beziers,
    sample_profile,
    shading,
    skeletons,
    spray_dots,
    still_until_boil,
    wobble,
)
from ..brush.boil import Boil, boil_table
from ..brush.keys import combine
from ..brush.nodes import dots
from ..brush.profiles import checked_color_keys, checked_profile, checked_weight_keys, sample_keys
from ..brush.spray import band_beziers
from ..display import Color, Group, Path, Stroke, color_keys, cubic_subpaths, join_subpaths
from ..geometry import catmull_rom_beziers
from ..params import (
    Item,
    choice,
    color as color_param,
    derived,
    describe,
    integer,
    item_list,
    number,
    record_field,
    table,
)
from . import _cost
from .base import FrameContext, register

REFERENCE_SIZE = 400.0
WET_DENSITY_SHARE = 0.5

STROKE_FIELDS = {
    "points": record_field("points", "the skeleton's control points [[x, y], ...]", required=True, min_items=2),
    "width": record_field("number", low=0.0, low_open=True, high=1e6, units="px"),
    "profile": record_field("table", validator=checked_profile),
    "width_left": record_field("number", low=0.0, high=1e6, units="px"),
    "width_right": record_field("number", low=0.0, high=1e6, units="px"),
    "profile_left": record_field("table", validator=checked_profile),
    "profile_right": record_field("table", validator=checked_profile),
    "density": record_field("number", low=0.0, high=10000.0),
    "density_profile": record_field("table", validator=checked_profile, default="constant"),
    "colors": record_field("colors"),
    "weights": record_field("numbers", low=0.0, high=1e6),
    "colors_along": record_field("table", "the colours keyed along s, [[s, colour, ...], ...] (instead of "
                                 "`colors`)", validator=checked_color_keys),
    "weights_along": record_field("table", "the colours' weights keyed along s, [[s, weight, ...], ...] "
                                  "(instead of `weights`)", validator=checked_weight_keys),
    "variance": record_field("number", low=0.0, high=1.0),
    "mode": record_field("choice", choices=MODES),
    "footprint": record_field("choice", choices=FOOTPRINTS),
    "spray": record_field("choice", choices=SPRAYS),
    "dot": record_field("number", low=0.0, low_open=True, high=100.0, units="px"),
    "guides": record_field("integer", low=4, high=512),
    "closed": record_field("flag", default=False),
}


_LAYER_COLORS = ("color", "second_color")     # what a stroke without colors is painted in


def _color_count(item) -> int:
    if item.colors_along is not None:
        return len(item.colors_along[0][1])
    return len(item.get("colors", _LAYER_COLORS))


def _check_stroke(item, where: str) -> None:
    for constant, along in (("colors", "colors_along"), ("weights", "weights_along")):
        if item.get(constant) is not None and item.get(along) is not None:
            raise ValueError(f"{where}.{along}: give {constant} or {along}, not both")
    count = _color_count(item)
    if item.weights is not None:
        if len(item.weights) != count:
            raise ValueError(f"{where}.weights: needs one weight per colour ({count}), got {len(item.weights)}")
        if sum(item.weights) <= 0:
            raise ValueError(f"{where}.weights: must have a positive sum, got {list(item.weights)}")
    if item.weights_along is not None and len(item.weights_along[0][1]) != count:
        raise ValueError(f"{where}.weights_along: needs one weight per colour ({count}) in every key, "
                         f"got {len(item.weights_along[0][1])}")
    if item.closed and len(item.points) < 3:
        raise ValueError(f"{where}.points: a closed stroke needs at least 3 points, got {len(item.points)}")


validate_strokes = item_list("strokes", STROKE_FIELDS, _check_stroke)


def _sheet_cells(count: int, ctx: FrameContext) -> tuple[int, int, float, float]:
    """(columns, rows, cell width, cell height) of the sample sheet's grid."""
    columns = 3 if count <= 9 else int(np.ceil(np.sqrt(count * ctx.width / ctx.height)))
    rows = int(np.ceil(count / columns))
    return columns, rows, ctx.width / columns, ctx.height / rows


def _default_width(params: StrokesParams, ctx: FrameContext) -> float:
    # Without listed strokes the layer paints the sheet, whose strokes must fit their cells.
    if params.strokes is None:
        return min(0.035 * ctx.size, 0.3 * _sheet_cells(params.count, ctx)[3])
    return 0.035 * ctx.size


def _default_dot(params: StrokesParams, ctx: FrameContext) -> float:
    # The two products round apart in the last bit; each is what its case always drew.
    if params.strokes is None:
        return min(0.8 * ctx.size / REFERENCE_SIZE, 0.12 * params.width)
    return 0.8 * (ctx.size / REFERENCE_SIZE)


@dataclass(frozen=True)
class StrokesParams:
    """Brush strokes from control points: solid, dry spray or wet, with width profiles."""

    strokes: tuple | None = table(None, describe("stroke", STROKE_FIELDS) +
                                  "; absent: a sheet of sample strokes", validate_strokes)
    count: int = integer(9, "strokes in the sample sheet (used without `strokes`)", 1, 20000)
    mode: str = choice("auto", ("auto",) + MODES,
                       "mode of strokes that give none (auto: solid; the sheet cycles all three)")
    width: float = number(derived(_default_width,
                                  "0.035 x frame size; in the sample sheet at most 0.3 x a cell's height"),
                          "full stroke width at the profile's peak", low=0.0, high=1e6, low_open=True, units="px")
    profile: str = choice("leaf", PROFILES, "width profile of strokes that give none")
    density: float = number(14.0, "spray points per footprint (source: BD)", 0.0, 10000.0)
    color: Color = color_param("#27426f", "main colour of strokes that give none")
    second_color: Color = color_param("#5a82bd", "second colour of strokes that give none (weight 1:3)")
    variance: float = number(0.06, "colour variance of strokes that give none", 0.0, 1.0)
    footprint: str = choice("circle", FOOTPRINTS, "footprint of strokes that give none")
    spray: str = choice("uniform", SPRAYS, "spray distribution of strokes that give none")
    dot: float = number(derived(_default_dot,
                                "0.8 px per 400 px of frame size; in the sample sheet at most 0.12 x width"),
                        "spray dot radius", low=0.0, high=100.0, low_open=True, units="px")
    guides: int = integer(32, "guiding points per skeleton (source: GdN)", 4, 512)
    wet_alpha: float = number(0.85, "opacity of a wet stroke's outline", 0.0, 1.0)
    boil: Boil | None = table(None, BOIL_DOC, boil_table)


def _sheet_guides(params: StrokesParams, cell_width: float) -> int:
    """Guides of a sheet stroke: footprints about half a width apart, so density (points
    per footprint) reads the same on a small sheet cell as on a large one."""
    return int(np.clip(round(0.8 * cell_width / (0.5 * params.width)), 6, params.guides))


@dataclass(frozen=True, eq=False)
class _Stroke:
    """One stroke with the layer's defaults filled in."""

    index: int
    points: np.ndarray
    left: float
    right: float
    profile_left: object
    profile_right: object
    density: float
    density_profile: object
    palette: np.ndarray          # (K, 4), or (J, K, 4) keyed at palette_keys
    weights: np.ndarray          # (K,), or (J, K) keyed at weight_keys
    palette_keys: np.ndarray | None
    weight_keys: np.ndarray | None
    variance: float
    mode: str
    footprint: str
    spray: str
    dot: float
    guides: int
    closed: bool

    def batch_key(self) -> tuple:
        return (self.mode, self.footprint, self.spray, self.guides, self.closed)

    @property
    def varies(self) -> bool:
        """Whether its colours or weights change along s."""
        return self.palette_keys is not None or self.weight_keys is not None

    def palette_at(self, s: np.ndarray) -> np.ndarray:
        """(G, K, 4) colours at s."""
        if self.palette_keys is None:
            return np.broadcast_to(self.palette, (len(s),) + self.palette.shape)
        return sample_keys(tuple(zip(self.palette_keys, self.palette)), s)

    def weights_at(self, s: np.ndarray) -> np.ndarray:
        """(G, K) colour weights at s."""
        if self.weight_keys is None:
            return np.broadcast_to(self.weights, (len(s),) + self.weights.shape)
        return sample_keys(tuple(zip(self.weight_keys, self.weights)), s)


def _stroke_cost(mode: str, guides: int, width: float, length: float, density: float, dot: float,
                 ctx: FrameContext, banded: bool = False) -> float:
    """Elements of one stroke: its outline (solid, wet) and its spray dots (spray, wet), a
    node each (consecutive strokes may share one: counted apart); an outline whose colour
    runs along s at most a band per guide interval, each over two intervals."""
    outline = _cost.NODE * (2 if mode == "wet" else 1)
    if mode in ("solid", "wet") and banded:
        bands = guides - 1
        outline += bands * _cost.NODE + _cost.outlines(bands, 3 * 8 + 2, 2 * width * length / bands, ctx)
    elif mode in ("solid", "wet"):
        outline += _cost.outlines(1, 3 * (2 * guides + 2) + 2, width * (length + width), ctx)
    share = {"solid": 0.0, "spray": 1.0, "wet": WET_DENSITY_SHARE}[mode]
    return outline + _cost.dots(share * guides * density, dot, ctx)


def cost(params: StrokesParams, ctx: FrameContext) -> float:
    """Elements of the sheet or of the listed strokes, stroke by stroke."""
    if params.strokes is None:
        return _sheet_cost(params, ctx)
    default_mode = "solid" if params.mode == "auto" else params.mode
    total = 0.0
    for item in params.strokes:
        width = item.get("width", params.width)
        width = item.get("width_left", 0.5 * width) + item.get("width_right", 0.5 * width)
        density = item.get("density", params.density)      # profiles peak at 1 at most
        total += _stroke_cost(item.get("mode", default_mode), item.get("guides", params.guides), width,
                              _cost.polyline_length(item.points), density, item.get("dot", params.dot), ctx,
                              banded=item.colors_along is not None or item.weights_along is not None)
    return total


def _sheet_cost(params: StrokesParams, ctx: FrameContext) -> float:
    """The sample sheet's elements, from the layout `_sheet` makes (without making it)."""
    count = params.count
    cell_width = _sheet_cells(count, ctx)[2]
    guides = _sheet_guides(params, cell_width)
    modes = MODES if params.mode == "auto" else (params.mode,)
    return sum(count / len(modes) * _stroke_cost(mode, guides, params.width, 0.76 * cell_width, params.density,
                                                 params.dot, ctx)
               for mode in modes)


@register("strokes", StrokesParams, parts=("strokes",), background="#f2ead9",
          frame_key=still_until_boil, cost=cost, cost_drivers=("count", "density", "guides", "width", "strokes"))
def draw(params: StrokesParams, ctx: FrameContext) -> list[Group]:
    """Brush strokes in solid, dry-spray or wet mode, drawn in list order."""
    unit = ctx.size / REFERENCE_SIZE
    strokes = _resolve(params, ctx, unit)
    seeds = ctx.seeds.child("strokes")
    children: list = []
    for run in _runs(strokes):
        children.extend(_draw_run(run, params, seeds, ctx.index))
    groups = [Group("strokes", tuple(children))]
    if ctx.debug:
        groups.append(_debug(strokes, unit))
    return groups


def _resolve(params: StrokesParams, ctx: FrameContext, unit: float) -> list[_Stroke]:
    items = _sheet(params, ctx) if params.strokes is None else params.strokes
    default_mode = "solid" if params.mode == "auto" else params.mode
    layer_palette = np.stack([shading.rgba(getattr(params, name)) for name in _LAYER_COLORS])
    palettes = {None: (layer_palette, np.array([3.0, 1.0]))}
    result = []
    for index, item in enumerate(items):
        if item.colors not in palettes:
            palettes[item.colors] = (np.stack([shading.rgba(c) for c in item.colors]), np.ones(len(item.colors)))
        palette, weights = palettes[item.colors]
        palette_keys = weight_keys = None
        if item.colors_along is not None:
            palette_keys = np.array([s for s, _ in item.colors_along])
            palette = np.array([[shading.rgba(c) for c in colors] for _, colors in item.colors_along])
            weights = np.ones(palette.shape[1])
        if item.weights_along is not None:
            weight_keys = np.array([s for s, _ in item.weights_along])
            weights = np.array([w for _, w in item.weights_along])
        stroke_width = item.get("width", params.width)
        result.append(_Stroke(
            index=index, points=np.asarray(item.points, dtype=np.float64),
            left=item.get("width_left", 0.5 * stroke_width), right=item.get("width_right", 0.5 * stroke_width),
            profile_left=item.get("profile_left", item.get("profile", params.profile)),
            profile_right=item.get("profile_right", item.get("profile", params.profile)),
            density=item.get("density", params.density), density_profile=item.density_profile,
            palette=palette, weights=np.asarray(item.get("weights", weights), dtype=np.float64),
            palette_keys=palette_keys, weight_keys=weight_keys, variance=item.get("variance", params.variance),
            mode=item.get("mode", default_mode),
            footprint=item.get("footprint", params.footprint), spray=item.get("spray", params.spray),
            dot=item.get("dot", params.dot), guides=item.get("guides", params.guides), closed=item.closed))
    return result


def _runs(strokes: list[_Stroke]) -> list[list[_Stroke]]:
    """Maximal runs of consecutive strokes that batch together."""
    runs: list[list[_Stroke]] = []
    for stroke in strokes:
        if runs and runs[-1][0].batch_key() == stroke.batch_key():
            runs[-1].append(stroke)
        else:
            runs.append([stroke])
    return runs


def _profiles(run: list[_Stroke], attribute: str, s: np.ndarray) -> np.ndarray:
    """(B, G) profile values, each distinct profile evaluated once."""
    values = np.zeros((len(run), len(s)))
    cache: dict = {}
    for row, stroke in enumerate(run):
        spec = getattr(stroke, attribute)
        key = spec if not callable(spec) else id(spec)
        if key not in cache:
            cache[key] = sample_profile(spec, s)
        values[row] = cache[key]
    return values


def _draw_run(run: list[_Stroke], params: StrokesParams, seeds, frame: int) -> list:
    first = run[0]
    ids = np.array([stroke.index for stroke in run], dtype=np.int64)
    control = [stroke.points for stroke in run]
    if params.boil is not None:
        control = [wobble(points, seeds, combine(stroke.index, np.arange(len(points))), params.boil, frame)
                   for stroke, points in zip(run, control)]
    skeleton = skeletons(control, first.guides, first.closed)
    s = np.linspace(0.0, 1.0, first.guides, endpoint=not first.closed)
    left = _profiles(run, "profile_left", s) * np.array([stroke.left for stroke in run])[:, None]
    right = _profiles(run, "profile_right", s) * np.array([stroke.right for stroke in run])[:, None]
    if first.mode in ("solid", "wet"):
        beziers = outline_beziers(skeleton, left, right, cap="round" if first.footprint == "circle" else "butt",
                                  closed=first.closed)
        alpha = 1.0 if first.mode == "solid" else params.wet_alpha
        fills = _stroke_colors(run, seeds, ids, s)
    if first.mode == "solid":
        return _ordered_outlines(run, beziers, fills, alpha)
    density = _profiles(run, "density_profile", s) * np.array([stroke.density for stroke in run])[:, None]
    if first.mode == "wet":
        density = density * WET_DENSITY_SHARE
    spray = _spray(run, skeleton, left, right, density, s, seeds, ids, params, frame)
    if first.mode == "spray":
        return [dots(f"spray-{first.index}", spray.centers, spray.radii, spray.colors)]
    nodes: list = []
    bounds = np.searchsorted(spray.stroke, np.arange(len(run) + 1))      # dots come grouped by stroke
    for row, stroke in enumerate(run):
        nodes.extend(_ordered_outlines([stroke], beziers[row:row + 1], fills[row:row + 1], alpha))
        mine = slice(bounds[row], bounds[row + 1])
        nodes.append(dots(f"wet-{stroke.index}", spray.centers[mine], spray.radii[mine], spray.colors[mine]))
    return nodes


def _run_palettes(run: list[_Stroke], s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The run's palettes and weights, padded to its largest palette: (B, K, 4) and (B, K),
    or per guide (B, G, K, 4) and (B, G, K) when some stroke's colours vary along s."""
    size = max(stroke.palette.shape[-2] for stroke in run)
    if not any(stroke.varies for stroke in run):
        palettes = np.zeros((len(run), size, 4))
        weights = np.zeros((len(run), size))
        for row, stroke in enumerate(run):
            palettes[row, :len(stroke.palette)] = stroke.palette
            weights[row, :len(stroke.weights)] = stroke.weights
        return palettes, weights
    palettes = np.zeros((len(run), len(s), size, 4))
    weights = np.zeros((len(run), len(s), size))
    for row, stroke in enumerate(run):
        colors = stroke.palette_at(s)
        palettes[row, :, :colors.shape[1]] = colors
        weights[row, :, :colors.shape[1]] = stroke.weights_at(s)
    return palettes, weights


def _spray(run, skeleton, left, right, density, s, seeds, ids, params: StrokesParams, frame: int):
    first = run[0]
    palettes, weights = _run_palettes(run, s)
    spray = spray_dots(skeleton, left, right, density, seeds.child("spray"), colors=palettes, weights=weights,
                       ids=ids, brush=Brush(footprint=first.footprint, spray=first.spray), closed=first.closed,
                       boil=params.boil, frame=frame, dot=[stroke.dot for stroke in run],
                       variance=[stroke.variance for stroke in run])
    return type(spray)(spray.centers, spray.radii, shading.snap(spray.colors, 1.0 / 32.0), spray.stroke, spray.s)


class _StrokeStream(IntEnum):
    """Per-stroke draws on the strokes node (the spray and the boil wobble draw on its
    children). FILL_VARIATION is a `shading.vary_seeded` variation."""

    FILL_VARIATION = 6


def _body_colors(stroke: _Stroke, s: np.ndarray) -> np.ndarray:
    """(G, 4) the heaviest colour at each guide (the body)."""
    if not stroke.varies:
        return np.broadcast_to(stroke.palette[int(np.argmax(stroke.weights))], (len(s), 4))
    heaviest = np.argmax(stroke.weights_at(s), axis=-1)
    return np.take_along_axis(stroke.palette_at(s), heaviest[:, None, None], axis=1)[:, 0]


def _stroke_colors(run: list[_Stroke], seeds, ids, s: np.ndarray) -> np.ndarray:
    """(B, G, 4) fills per stroke and guide: the body colour, jittered by the stroke's
    variance (one draw per stroke, so it keeps one tint along its length)."""
    colors = np.stack([_body_colors(stroke, s) for stroke in run])
    variance = np.array([stroke.variance for stroke in run])
    colors = shading.vary_seeded(colors, seeds, np.repeat(ids[:, None], len(s), axis=1), variance[:, None],
                                 stream=_StrokeStream.FILL_VARIATION)
    return shading.snap(colors, 1.0 / 64.0)


def _ordered_outlines(run: list[_Stroke], beziers: np.ndarray, fills: np.ndarray, alpha: float) -> list:
    """Outline nodes in stroke order at opacity `alpha`: consecutive strokes of one colour
    merged into one Path, a stroke whose colour changes along s as a group of bands."""
    graded = np.any(color_keys(fills.reshape(-1, 4)).reshape(fills.shape[:2]) != color_keys(fills[:, 0])[:, None],
                    axis=1)
    body = fills[:, 0].copy()
    body[:, 3] *= alpha
    keys = np.where(graded, -1 - np.arange(len(run)), color_keys(body))      # a graded stroke merges with none
    starts = np.r_[0, np.flatnonzero(np.diff(keys)) + 1, len(run)]
    nodes: list = []
    for low, high in zip(starts[:-1], starts[1:]):
        name = f"{run[low].mode}-{run[low].index}"
        if graded[low]:
            nodes.append(_banded_outline(name, beziers[low], fills[low], alpha, run[low].closed))
            continue
        piece = beziers[low:high]
        vertices, codes = cubic_subpaths(piece.reshape((-1,) + piece.shape[2:]), closed=True)
        nodes.append(Path(name, vertices, codes, fill=shading.to_color(body[low])))
    return nodes


def _banded_outline(name: str, beziers: np.ndarray, fills: np.ndarray, alpha: float, closed: bool) -> Group:
    """One stroke's outline as bands of its colours along s (see the module doc): a band
    per run of guides of one colour, from the run's first guide to one past the next run's.

    The overlap hides anti-aliasing seams but paints each overlap twice, so the bands are
    opaque and the colours' common opacity goes to the group. Colours whose opacity varies
    along s cannot be folded so: their bands meet edge to edge instead.
    """
    guides = len(fills)
    last = guides if closed else guides - 1          # a ring's last band closes at guide 0 (= G)
    keys = color_keys(fills[:last])                 # band k from guide k to k + 1 takes guide k's colour
    opacities = fills[:last, 3]
    folded = bool(np.all(opacities == opacities[0]))
    starts = np.r_[0, np.flatnonzero(np.diff(keys)) + 1]
    ends = np.minimum(np.r_[starts[1:], last] + (1 if folded else 0), last)
    bands = []
    for band, (low, high) in enumerate(zip(starts, ends)):
        color = fills[low].copy()
        if folded:
            color[3] = 1.0
        vertices, codes = cubic_subpaths(band_beziers(beziers, int(low), int(high), closed), closed=True)
        bands.append(Path(f"band-{band}", vertices, codes, fill=shading.to_color(color)))
    return Group(name, tuple(bands), opacity=alpha * (float(opacities[0]) if folded else 1.0))


class _SheetStream(IntEnum):
    """Per sample stroke draws on the sheet node."""

    BEND = 1             # how far the stroke bows
    BEND_SIDE = 2        # which way
    TILT = 3


def _sheet(params: StrokesParams, ctx: FrameContext) -> list:
    """`count` sample strokes in a grid: profiles across, modes down (auto mode)."""
    count = params.count
    columns, _, cell_w, cell_h = _sheet_cells(count, ctx)
    index = np.arange(count)
    column, row = index % columns, index // columns
    seeds = ctx.seeds.child("sheet")
    side = np.where(seeds.uniform(index, _SheetStream.BEND_SIDE) < 0.5, -1.0, 1.0)
    bend = seeds.uniform(index, _SheetStream.BEND, 0.15, 0.35) * cell_h * side
    tilt = seeds.rnd(index, _SheetStream.TILT) * 0.12 * cell_h
    x = column[:, None] * cell_w + cell_w * np.array([0.12, 0.38, 0.62, 0.88])[None, :]
    wave = (np.array([0.0, 1.0, -1.0, 0.0])[None, :] * bend[:, None]
            + np.array([-1.0, -0.3, 0.3, 1.0])[None, :] * tilt[:, None])
    y = (row[:, None] + 0.5) * cell_h + wave
    guides = _sheet_guides(params, cell_w)
    unset = {name: spec.default for name, spec in STROKE_FIELDS.items()}      # as a validated stroke has them
    items = []
    for i in range(count):
        item = {"points": tuple(map(tuple, np.stack([x[i], y[i]], -1))), "profile": PROFILES[i % 3],
                "width": params.width, "guides": guides, "dot": params.dot}
        if params.mode == "auto":
            item["mode"] = MODES[(i // 3) % 3]
        items.append(Item({**unset, **item}))
    return items


def _debug(strokes: list[_Stroke], unit: float) -> Group:
    pieces = [cubic_subpaths(catmull_rom_beziers(stroke.points, stroke.closed), closed=False) for stroke in strokes]
    vertices, codes = join_subpaths(pieces)
    skeleton = Path("skeletons", vertices, codes, stroke=Stroke(Color(1, 0, 0, 0.7), 0.8 * unit))
    points = np.concatenate([stroke.points for stroke in strokes])
    marks = dots("control-points", points, 1.6 * unit, np.tile([0.0, 0.4, 1.0, 0.9], (len(points), 1)))
    return Group("debug", (skeleton, marks))
