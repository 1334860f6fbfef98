"""Water jet: a hose, a fountain, a fireman's sweep.

As an animator draws it: the trajectory (a skeleton: a spline through control points or
a projectile's parabola), the jet's two boundaries widening from the nozzle, travelling
waves across it each carrying a few drops, short speed lines by the nozzle and loose drops
inside and outside it (groups `body`, `waves`, `speed-lines`, `drops`). `jet_skeleton`
builds the skeleton (in world space a 3D trajectory projected by the camera, with the px
per metre and the camera depth at each sample) and `skin` puts the same skin on either.

The body is whole by the nozzle and gradually splits into drops: from `breakup_start` on,
break sites (one per wavelength, travelling with the water) bite into it, mostly from one
side, and tear through; each torn piece has a round head (a quarter circle as long as the
body is thick) and a tail twice as long, and gaps open to `gap_size` behind the tear. Over
the breakup the body thins to 35% of the jet's width and wanders sideways by up to 35% of
its half width, and the waves' lines give way to their drops (three candidates a wave,
40% shown by the nozzle, all once torn), which fall back half a wavelength into the gaps.
By `breakup_end` all is pieces the size of drops; none reaches the skeleton's end with any
width (the body vanishes over the last 4%). Drops are teardrops 0.4 as wide as long (the
source's 0.1 reads as needles); open ones, strokes, half that.

The model, its rules and the source's names: docs/models.md, section jet.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids, ease
from ..display import Color, Dots, Group, Path, Stroke, cubic_subpaths, join_subpaths
from ..geometry import catmull_rom_beziers, sample_rows, spline_points, teardrop_beziers
from ..params import color, derived, frame, integer, number, point, points as point_list
from . import _cost
from .base import FrameContext, check_travel, register

_WAVE_POINTS = 7          # control points across the jet per wave
_WAVE_DROPS = 3           # drop candidates carried by each wave
_SITE_POINTS = 19         # body points drawing the walls of a break site
_EPSILON = 1e-9
_FACING_WARNING = 0.97    # |cos| of the angle to the view axis beyond which the jet collapses on screen


class _WaveStream(IntEnum):
    """Draws on the waves node: per wave, then per drop a wave carries."""

    AMPLITUDE = 3     # the wave's bulge
    PHASE = 4         # and its phase
    DROP_SHOWN = 5    # whether a carried drop is drawn
    DROP_ALONG = 6    # where along the wave it rides
    DROP_LENGTH = 7
    DROP_OPEN = 8     # open or closed teardrop


class _BreakStream(IntEnum):
    """Per break site draws, on the body node; MEANDER is the body's slow sideways noise."""

    SHIFT = 1         # the site's jitter along the jet
    EARLY = 2         # whether it opens early, as a long-lived partial gap (share `gaps`)
    ONSET = 3         # where along the jet it starts to open
    SIDE = 4          # which side it bites in from
    COUNTER = 5       # share of its depth bitten from the other side
    WIDTH = 6         # its width, up to `gap_size`
    MEANDER = 7       # the body's wandering sideways as it tears


class _SpeedLineStream(IntEnum):
    """Per speed line draws, on the speed lines node."""

    START = 1
    LENGTH = 2        # slow noise
    OFFSET = 3        # distance from the body
    FAN = 4           # the far end's spread, slow noise


class _DropStream(IntEnum):
    """Per drop slot draws, on the drops node."""

    SHIFT = 1         # the slot's jitter along the jet
    APPEAR = 2        # where along the jet it appears
    INSIDE = 3        # inside the body or out beside it
    SIDE = 4          # which side, outside
    INNER = 5         # where across, inside
    OUTER = 6         # how far out, outside
    LENGTH = 7
    ANGLE = 8
    OPEN = 9          # open or closed teardrop


@dataclass(frozen=True)
class JetParams:
    """A water jet on a parabolic or spline skeleton: body, travelling waves, speed lines, drops."""

    points: tuple | None = point_list(None, "skeleton control points from the nozzle on (unset: the parabola "
                                      "model)")
    skeleton_end: tuple | None = point_list(None, "second set of control points; the skeleton blends toward it "
                                            "by `sweep`")
    sweep: float = number(derived(lambda p, ctx: min(1.0, ctx.index / max(1, (ctx.frames or 1) - 1)),
                                  "0 → 1 over the shot: frame / (frames - 1)"),
                          "blend from `points` to `skeleton_end`", 0, 1)
    nozzle: tuple = point((frame(0.1, "width"), frame(0.78, "height")), "parabola model: nozzle position",
                          world=(-4.0, 0.6, 3.0))
    direction: float = number(50.0, "exit direction, degrees above the +x axis (world: elevation above the "
                              "horizontal)", -180, 180, units="deg")
    heading: float = number(0.0, "world space: exit azimuth in the horizontal plane, degrees (0 = +x, 90 = +z, "
                            "away from the default camera)", -360, 360, units="deg")
    exit_speed: float = number(frame(1.5), "exit speed (world space: m/s)", 0, 1e6, low_open=True, units="px/s",
                               world=9.0)
    gravity: float = number(frame(2.0), "gravity, pulling toward +y (world space: m/s² toward -y)", -1e6, 1e6,
                            units="px/s²", world=9.81)
    flight: float = number(1.1, "flight time shown by the parabola model", 0.05, 30, units="s")
    samples: int = integer(160, "skeleton samples (source JN); more = finer per-frame motion", 16, 4000,
                           animatable=False)
    nozzle_width: float = number(frame(0.035), "jet width at the nozzle (source JW1; world space: metres)", 0, 1e5,
                                 units="px", world=0.08)
    end_width: float = number(frame(0.11), "jet width at the far end (source JW2; world space: metres)", 0, 1e5,
                              units="px", world=0.5)
    wavelength: int = integer(14, "skeleton samples between waves", 2, 1000, units="samples", animatable=False)
    speed: float = number(2.0, "wave and drop travel, skeleton samples per frame (source JSpd)", -500, 500,
                          units="samples/frame")
    amplitude: float = number(0.35, "largest wave amplitude, share of the wavelength", 0, 1)
    breakup_start: float = number(0.3, "where the body starts to tear, share of the skeleton from the nozzle "
                                  "(1: it never does)", 0, 1)
    breakup_end: float = number(0.8, "where the last of the body has torn into drops, share of the skeleton",
                                0, 1)
    gaps: float = number(0.35, "share of break sites that open early, as partial gaps that travel a long way "
                         "before they tear through", 0, 1)
    gap_size: float = number(0.35, "largest break width, share of the wavelength", 0, 0.9)
    speed_lines: int = integer(6, "speed lines by the nozzle", 0, 60, animatable=False)
    drops: int = integer(70, "mean number of loose drops", 0, 2000, animatable=False)
    inside: float = number(0.35, "share of loose drops inside the jet", 0, 1)
    spread: float = number(1.4, "how far outside drops fly from the jet, share of its local width", 0, 10)
    drop_length: float = number(frame(0.05), "mean drop length (world space: metres)", 0, 1e4, low_open=True,
                                units="px", world=0.14)
    drop_width: float = number(0.4, "drop width, share of its length (the source's ~0.1 reads as needles)",
                               0.02, 1)
    open_drops: float = number(0.3, "share of drops drawn open (a stroke, not a filled teardrop)", 0, 1)
    line_width: float = number(frame(0.005), "outline width (world space: metres)", 0, 200, low_open=True,
                               units="px", world=0.02)
    water: Color = color("#eaf6ff", "body and drop fill")
    line: Color = color("#2b6cb0", "outlines, waves, speed lines")

    def __post_init__(self):
        check_travel(self.speed, self.wavelength, self.samples)
        if self.breakup_end < self.breakup_start:
            raise ValueError(f"breakup_end: must be at least breakup_start ({self.breakup_start:g}), "
                             f"got {self.breakup_end:g}")
        if self.skeleton_end is None:
            return
        if self.points is None:
            raise ValueError("skeleton_end: needs `points` to blend from")
        if len(self.skeleton_end) != len(self.points):
            raise ValueError(f"skeleton_end: must have as many points as `points` ({len(self.points)}), "
                             f"got {len(self.skeleton_end)}")


# --- skeleton: 2D points, or a world trajectory projected by the camera -----------------

def _control_points(params: JetParams) -> np.ndarray | None:
    """The user's control points (blended toward `skeleton_end`), or None for the parabola."""
    if params.points is None:
        return None
    control = np.array(params.points, dtype=np.float64)
    if params.skeleton_end is not None:
        control = control + min(1.0, max(0.0, params.sweep)) * (np.array(params.skeleton_end) - control)
    return control


def jet_skeleton(params: JetParams, ctx: FrameContext) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(JN, 2) skeleton samples evenly spaced by arc length, nozzle first, and the px per
    metre and camera depth at each (None on screen). A world trajectory is sampled evenly
    by world arc length, then projected; it warns when the jet points (almost) at the camera."""
    control = _control_points(params)
    if control is None:
        control = _parabola(params, ctx)
    if ctx.space != "world":
        # Coincident control points (a zero-length jet) give a degenerate spline: nudge them apart.
        control = control + np.arange(len(control))[:, None] * np.array([_EPSILON * 1e3, 0.0])
        return spline_points(control, params.samples), None, None
    facing = ctx.camera.facing(control[1] - control[0])
    if facing > _FACING_WARNING:
        warnings.warn(f"jet: aimed almost straight at the camera (|cos| = {facing:.3f}); its projection collapses "
                      "toward a point", stacklevel=3)
    screen, depth, _ = ctx.camera.project(spline_points(control, params.samples), ctx.width, ctx.height)
    return screen, ctx.camera.scale_at(depth, ctx.height), depth


def _parabola(params: JetParams, ctx: FrameContext) -> np.ndarray:
    """Nine points of the projectile's flight: on screen `direction` above +x, gravity
    toward +y; in world space `direction` the elevation, `heading` the azimuth, gravity
    toward -y (the world defaults: a garden-hose arc in front of the default camera)."""
    nozzle, speed, gravity = np.array(params.nozzle), params.exit_speed, params.gravity
    time = np.linspace(0.0, params.flight, 9)[:, None]
    if ctx.space == "world":
        pitch, yaw = np.radians(params.direction), np.radians(params.heading)
        velocity = speed * np.array([np.cos(pitch) * np.cos(yaw), np.sin(pitch), np.cos(pitch) * np.sin(yaw)])
        return nozzle + velocity * time - 0.5 * np.array([0.0, gravity, 0.0]) * time ** 2
    angle = np.radians(params.direction)
    velocity = speed * np.array([np.cos(angle), -np.sin(angle)])
    return nozzle + velocity * time + 0.5 * np.array([0.0, gravity]) * time ** 2


# --- skinning ---------------------------------------------------------------------------

@dataclass(frozen=True)
class _Skin:
    skeleton: np.ndarray     # (JN, 2)
    tangents: np.ndarray     # (JN, 2) unit, toward the far end
    normals: np.ndarray      # (JN, 2) unit, left of the tangent
    widths: np.ndarray       # (JN,) full jet width
    spacing: float           # px per skeleton sample
    scale: np.ndarray | None = None   # world space: (JN,) px per metre at each sample
    depth: np.ndarray | None = None   # world space: (JN,) camera depth of each sample

    def depth_at(self, positions) -> np.ndarray | None:
        """Camera depth of the skeleton at fractional sample positions (None on screen): the
        anchor of every mark across the jet there (its width has no depth on screen)."""
        return None if self.depth is None else sample_rows(self.depth, positions)


def skin(params: JetParams, skeleton: np.ndarray, scale: np.ndarray | None = None,
         depth: np.ndarray | None = None) -> _Skin:
    tangents = np.gradient(skeleton, axis=0)
    length = np.linalg.norm(tangents, axis=-1, keepdims=True)
    tangents = np.where(length > _EPSILON, tangents / np.maximum(length, _EPSILON), np.array([1.0, 0.0]))
    normals = np.stack([tangents[:, 1], -tangents[:, 0]], axis=-1)
    # Sizes are in the skeleton's units: px, or metres where the skeleton brings px per metre.
    near, far = params.nozzle_width, params.end_width
    if scale is not None:
        near, far = near * scale, far * scale
    widths = near + (far - near) * np.linspace(0.0, 1.0, len(skeleton))
    spacing = float(np.linalg.norm(np.diff(skeleton, axis=0), axis=-1).mean())
    return _Skin(skeleton, tangents, normals, widths, spacing, scale, depth)


def _travelling(spacing: float, count: int, travel: float, margin: float = 1.0):
    """Identities and positions of lattice elements k * spacing + travel covering the skeleton."""
    first = int(np.floor(-travel / spacing - margin))
    last = int(np.ceil((count - 1 - travel) / spacing + margin))
    ids = np.arange(first, last + 1)
    return ids, ids * spacing + travel


def _line_width(params: JetParams, jet: _Skin) -> float:
    """Outline width in px; in world space metres times the median px per metre."""
    return params.line_width if jet.scale is None else params.line_width * float(np.median(jet.scale))


# --- the body: whole by the nozzle, torn into pieces and then drops toward the end ---------

def _downstream(params: JetParams, positions, last: int):
    """Share of the way from the source end along the flow (the nozzle, unless `speed` < 0)."""
    s = np.clip(np.asarray(positions, dtype=np.float64) / last, 0.0, 1.0)
    return 1.0 - s if params.speed < 0 else s


def _tearing(params: JetParams, s):
    """0 → 1 from `breakup_start` to `breakup_end`: how far the body has torn at s."""
    span = max(params.breakup_end - params.breakup_start, _EPSILON)
    return ease("smooth", (s - params.breakup_start) / span)


def _thinning(params: JetParams, s):
    """The body's width as a share of the jet's: 35% once torn, and nothing at the very end
    (over the last 4%, as a quarter circle: an unbroken jet's rounded end)."""
    return (1.0 - 0.65 * _tearing(params, s)) * np.sqrt(np.clip((1.0 - s) / 0.04, 0.0, 1.0))


@dataclass(frozen=True)
class _Breaks:
    """The break sites open now. A site bites into the body, mostly from one side, deeper
    as `depth` runs 0 → 1; from 1 on it has torn through and a gap of `gap` samples opens.
    The bite's upstream wall is the round head of the piece before it, over `head`
    samples; its downstream wall the tapering tail of the piece after it, over `tail`."""

    positions: np.ndarray
    depth: np.ndarray
    gap: np.ndarray
    head: np.ndarray
    tail: np.ndarray
    left: np.ndarray       # share of the bite taken from the left side (the rest from the right)


def _break_sites(params: JetParams, jet: _Skin, travel: float, seeds: Seeds) -> _Breaks:
    """Sites a wavelength apart (jittered by up to a fifth of it) travelling with the water,
    halfway between the waves. Each starts to bite at its own place: a share `gaps` early,
    in the first 30% of the breakup, tearing through over 60% of it (partial gaps that travel
    a long way); the rest anywhere in its first 85%, tearing through 0.12 of the jet later.
    So the pieces grow more numerous and smaller along the jet."""
    last = len(jet.skeleton) - 1
    spacing = params.wavelength
    ids, positions = _travelling(spacing, len(jet.skeleton), travel + 0.5 * spacing, margin=2)
    positions = positions + 0.2 * spacing * seeds.rnd(ids, _BreakStream.SHIFT)
    early = seeds.uniform(ids, _BreakStream.EARLY) < params.gaps
    start, span = params.breakup_start, params.breakup_end - params.breakup_start
    onset = start + span * seeds.uniform(ids, _BreakStream.ONSET) * np.where(early, 0.3, 0.85)
    rate = np.where(early, 1.0 / max(0.6 * span, 0.12), 1.0 / 0.12)
    s = _downstream(params, positions, last)
    progress = np.maximum(s - onset, 0.0) * rate
    # A torn gap widens to its full size over as long again as the bite took.
    gap = (params.gap_size * params.wavelength * seeds.uniform(ids, _BreakStream.WIDTH, 0.55, 1.0)
           * np.clip(progress - 1.0, 0.0, 1.0))
    # The head is about as long as the body is thick there (round), the tail twice that.
    thickness = 0.5 * sample_rows(jet.widths, positions) * _thinning(params, s) / max(jet.spacing, _EPSILON)
    head = np.clip(thickness, 0.5, 0.4 * spacing)
    tail = np.clip(2.0 * thickness, 1.0, 0.5 * spacing)
    counter = seeds.uniform(ids, _BreakStream.COUNTER, 0.0, 0.35)
    left = np.where(seeds.uniform(ids, _BreakStream.SIDE) < 0.5, 1.0 - counter, counter)
    keep = (progress > 0) & (positions > -spacing) & (positions < last + spacing)
    return _Breaks(positions[keep], np.minimum(progress, 1.0)[keep], gap[keep], head[keep], tail[keep], left[keep])


def _bites(params: JetParams, breaks: _Breaks, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) shares of the width bitten away at each position. Beyond a bite's gap
    the water comes back as a quarter circle over the head, u (2 - u) over the tail."""
    downstream = (positions[:, None] - breaks.positions[None, :]) * (1.0 if params.speed >= 0 else -1.0)
    beyond = np.abs(downstream) - 0.5 * breaks.gap
    u = np.clip(beyond / np.where(downstream < 0, breaks.head, breaks.tail), 0.0, 1.0)
    water = np.where(downstream < 0, np.sqrt(u * (2.0 - u)), u * (2.0 - u))
    bitten = breaks.depth * (1.0 - water)
    return bitten @ breaks.left, bitten @ (1.0 - breaks.left)


def _site_grid(params: JetParams, breaks: _Breaks) -> np.ndarray:
    """Skeleton positions that draw the bites: denser toward each wall's foot."""
    foot = np.linspace(0.0, 1.0, (_SITE_POINTS - 1) // 2) ** 2
    sign = 1.0 if params.speed >= 0 else -1.0
    walls = [breaks.positions[:, None] - sign * (0.5 * breaks.gap[:, None] + foot * breaks.head[:, None]),
             breaks.positions[:, None] + sign * (0.5 * breaks.gap[:, None] + foot * breaks.tail[:, None])]
    return np.concatenate([wall.reshape(-1) for wall in walls] + [breaks.positions])


@dataclass(frozen=True)
class _Body:
    """The body across the jet at skeleton positions: its centre line, the two sides at
    `left` and `right` times the half width from it (left > right where there is water)."""

    centre: np.ndarray
    normal: np.ndarray
    half: np.ndarray
    left: np.ndarray
    right: np.ndarray

    def side(self, offsets) -> np.ndarray:
        return self.centre + self.normal * (self.half * offsets)[..., None]


def _body_at(params: JetParams, jet: _Skin, breaks: _Breaks, travel: float, seeds: Seeds, positions,
             bites: tuple[np.ndarray, np.ndarray] | None = None) -> _Body:
    """Where the body lies: it thins (`_thinning`) and, as it tears, its centre line wanders
    sideways by up to 35% of the jet's half width, so the pieces spread across the jet.
    `bites`: the (left, right) shares bitten away at `positions` (`_bites`) when known."""
    positions = np.asarray(positions, dtype=np.float64)
    s = _downstream(params, positions, len(jet.skeleton) - 1)
    tearing = _tearing(params, s)
    half = 0.5 * sample_rows(jet.widths, positions) * _thinning(params, s)
    # The wandering moves with the water: noise in the water's own coordinate.
    wander = 0.35 * tearing * seeds.noise(0, (positions - travel) / (1.5 * params.wavelength), _BreakStream.MEANDER)
    normal = sample_rows(jet.normals, positions)
    shift = wander * 0.5 * sample_rows(jet.widths, positions)
    centre = sample_rows(jet.skeleton, positions) + normal * shift[..., None]
    left_bite, right_bite = _bites(params, breaks, positions) if bites is None else bites
    return _Body(centre, normal, half, 1.0 - 2.0 * left_bite, -1.0 + 2.0 * right_bite)


def _piece_spans(params: JetParams, jet: _Skin, breaks: _Breaks, travel: float, seeds: Seeds) -> list[np.ndarray]:
    """Skeleton positions of each piece of the body, in order: a grid fine enough around
    the open sites to draw their bites, ending where the two sides meet."""
    last = len(jet.skeleton) - 1
    grid = np.concatenate([np.linspace(0.0, last, int(np.ceil(last / 1.5)) + 1), _site_grid(params, breaks)])
    grid = np.unique(np.clip(grid, 0.0, last))
    body = _body_at(params, jet, breaks, travel, seeds, grid)
    thickness = (body.left - body.right) * (body.half > _EPSILON)
    water = thickness > 0
    edges = np.flatnonzero(np.diff(water.astype(np.int8)))
    starts = np.r_[0, edges + 1][water[np.r_[0, edges + 1]]]
    spans = []
    for first in starts:
        stop = first + int(np.argmin(water[first:])) if not water[first:].all() else len(grid)
        inner = grid[first:stop]
        ends = []
        for outer, inside in ((first - 1, first), (stop, stop - 1)):
            if 0 <= outer < len(grid):
                share = thickness[inside] / (thickness[inside] - thickness[outer])
                ends.append(grid[inside] + share * (grid[outer] - grid[inside]))
            else:
                ends.append(None)
        spans.append(np.array([v for v in (ends[0], *inner, ends[1]) if v is not None]))
    return [span for span in spans if len(span) >= 3]


def _bodies_at(params: JetParams, jet: _Skin, breaks: _Breaks, travel: float, seeds: Seeds,
               spans: list[np.ndarray]) -> list[_Body]:
    """The body at each span's positions (`_body_at`), evaluated once for them all."""
    if not spans:
        return []
    # The bites are summed by a matrix product, whose last bits depend on a row's place
    # in the call: each piece's are taken on their own, as drawn before.
    bites = [_bites(params, breaks, span) for span in spans]
    body = _body_at(params, jet, breaks, travel, seeds, np.concatenate(spans),
                    (np.concatenate([left for left, _ in bites]), np.concatenate([right for _, right in bites])))
    stops = np.cumsum([len(span) for span in spans])
    return [_Body(*(values[stop - len(span):stop] for values in (body.centre, body.normal, body.half, body.left,
                                                                 body.right)))
            for span, stop in zip(spans, stops)]


def _piece_outline(body: _Body) -> tuple[np.ndarray, list[int]]:
    """A piece's closed outline (left side out, right side back) and the segments that are
    cuts rather than water's edge: across a piece's end that stops at the end of the skeleton
    while still wide (the nozzle)."""
    left, right = body.side(body.left), body.side(body.right)
    open_start = body.left[0] - body.right[0] > _EPSILON and body.half[0] > _EPSILON
    open_end = body.left[-1] - body.right[-1] > _EPSILON and body.half[-1] > _EPSILON
    points = [left] + ([right[-1:]] if open_end else []) + [right[-2:0:-1]] + ([right[:1]] if open_start else [])
    outline = np.concatenate(points)
    cuts = []
    if open_end:
        cuts.append(len(left) - 1)
    if open_start:
        cuts.append(len(outline) - 1)
    return outline, cuts


def _chains(beziers: np.ndarray, cuts: list[int]) -> list[np.ndarray]:
    """The closed chain of segments without its cut segments, as open chains."""
    if not cuts:
        return [beziers]
    rolled = np.roll(beziers, -(cuts[-1] + 1), axis=0)
    cut_at = sorted((c - cuts[-1] - 1) % len(beziers) for c in cuts)
    chains, first = [], 0
    for cut in cut_at:
        if cut > first:
            chains.append(rolled[first:cut])
        first = cut + 1
    return chains


def _body_group(params, jet: _Skin, breaks: _Breaks, travel: float, seeds: Seeds) -> Group:
    fills: list = []
    lines: list = []
    middles: list[float] = []
    line_middles: list[float] = []
    spans = _piece_spans(params, jet, breaks, travel, seeds)
    for span, body in zip(spans, _bodies_at(params, jet, breaks, travel, seeds, spans)):
        outline, cuts = _piece_outline(body)
        beziers = catmull_rom_beziers(outline, closed=True)
        fills.append(cubic_subpaths(beziers, closed=True))
        chains = _chains(beziers, cuts)
        lines.extend(cubic_subpaths(chain) for chain in chains)
        # A piece of the body, and its outline, at the depth of its middle.
        middles.append(0.5 * (span[0] + span[-1]))
        line_middles.extend([middles[-1]] * len(chains))
    fill_vertices, fill_codes = join_subpaths(fills)
    line_vertices, line_codes = join_subpaths(lines)
    return Group("body", (
        Path("body-fill", fill_vertices, fill_codes, params.water, depth=jet.depth_at(np.array(middles))),
        Path("body-outline", line_vertices, line_codes, None, Stroke(params.line, _line_width(params, jet)),
             jet.depth_at(np.array(line_middles))),
    ))


@dataclass(frozen=True)
class _Waves:
    ids: np.ndarray
    positions: np.ndarray
    curves: np.ndarray       # (W, _WAVE_POINTS, 2) the lines, across the body
    carriers: np.ndarray     # (W, _WAVE_POINTS, 2) the same across the whole jet: where their drops ride
    carried_at: np.ndarray   # (W,) the carriers' skeleton positions
    alpha: np.ndarray        # (W,) envelope
    tearing: np.ndarray      # (W,) how far the body has torn where each wave is


def _waves(params: JetParams, jet: _Skin, ids, positions, body: _Body, seeds: Seeds) -> _Waves:
    """Sinusoids across the body (shrinking with it where it tears: a wave in a gap has no
    line), and the same across the whole jet for the drops the waves carry. Where the body
    tears the carriers fall back by up to half a wavelength, into the gaps between the
    pieces: the drops lag the torn water a little, as drag slows them."""
    last = len(jet.skeleton) - 1
    entering = np.clip(positions / params.wavelength, 0.0, 1.0)
    leaving = np.clip((last - positions) / params.wavelength, 0.0, 1.0)
    if params.speed < 0:
        entering, leaving = leaving, entering
    alpha = entering * leaving
    u = np.linspace(0.0, 1.0, _WAVE_POINTS)[None, :]
    tearing = _tearing(params, _downstream(params, positions, last))
    carried_at = positions - np.sign(params.speed or 1.0) * 0.5 * params.wavelength * tearing
    tangent = sample_rows(jet.tangents, positions)
    thickness = np.maximum(body.left - body.right, 0.0)
    amplitude = (params.amplitude * params.wavelength * jet.spacing
                 * seeds.uniform(ids, _WaveStream.AMPLITUDE, 0.3, 1.0) * entering)
    phase = seeds.uniform(ids, _WaveStream.PHASE, 0, 2 * np.pi)
    bulge = amplitude[:, None] * np.sin(2 * np.pi * u + phase[:, None]) * np.sin(np.pi * u)
    def across(centre, normal, left, right, share):
        offsets = left[:, None] + (right - left)[:, None] * u
        return (centre[:, None] + normal[:, None] * offsets[..., None]
                + tangent[:, None] * (share[:, None] * bulge)[..., None])
    curves = across(body.centre, body.normal, body.half * body.left, body.half * body.right,
                    np.minimum(thickness / 2.0, 1.0))
    full = 0.5 * sample_rows(jet.widths, carried_at)
    carriers = across(sample_rows(jet.skeleton, carried_at), sample_rows(jet.normals, carried_at), full, -full,
                      np.ones_like(thickness))
    visible = alpha > 0
    return _Waves(ids[visible], positions[visible], curves[visible], carriers[visible], carried_at[visible],
                  alpha[visible], tearing[visible])


def _waves_group(params, jet: _Skin, waves: _Waves, seeds: Seeds) -> Group:
    if len(waves.ids) == 0:
        return Group("waves")
    width = 0.8 * _line_width(params, jet)
    lines = np.linalg.norm(np.diff(waves.curves, axis=1), axis=-1).sum(axis=1) > 0.5
    beziers = catmull_rom_beziers(waves.curves[lines])
    children = []
    # Waves share a stroke except while they grow in or fade out (a handful at a time).
    # Where the body tears a wave's line gives way to its drops.
    levels = np.round(waves.alpha[lines] * (1.0 - waves.tearing[lines]) * 8) / 8
    depths = jet.depth_at(waves.positions)
    for level in np.unique(levels[levels > 0]):
        vertices, codes = cubic_subpaths(beziers[levels == level])
        children.append(Path(f"wave-lines-{int(level * 8)}", vertices, codes, None,
                             Stroke(params.line.with_alpha(params.line.a * float(level)), width),
                             None if depths is None else depths[lines][levels == level]))
    # Drops ride each wave across the jet, pointing downstream; where the body tears the
    # wave turns into its drops: more of them show, each growing in as it does.
    identity = combine_ids(waves.ids[:, None], np.arange(_WAVE_DROPS), _WAVE_DROPS)
    showing = np.clip((0.4 + 0.6 * waves.tearing[:, None] - seeds.uniform(identity, _WaveStream.DROP_SHOWN)) / 0.1,
                      0.0, 1.0)
    shown = showing > 0
    along = seeds.uniform(identity, _WaveStream.DROP_ALONG, 0.15, 0.85) * (_WAVE_POINTS - 1)
    rows = np.broadcast_to(np.arange(len(waves.ids))[:, None], along.shape)
    low = np.floor(along).astype(np.int64)
    weight = (along - low)[..., None]
    heads = waves.carriers[rows, low] * (1 - weight) + waves.carriers[rows, low + 1] * weight
    tangent = (sample_rows(jet.tangents, np.broadcast_to(waves.carried_at[:, None], along.shape))
               * np.sign(params.speed or 1))
    length = (np.reshape(_drop_length(params, jet, waves.carried_at), (-1, 1))
              * seeds.uniform(identity, _WaveStream.DROP_LENGTH, 0.4, 0.8) * waves.alpha[:, None] * showing)
    drops = _drop_paths(params, jet, "wave-drops", heads[shown], length[shown],
                        np.arctan2(tangent[..., 1], tangent[..., 0])[shown],
                        seeds.uniform(identity, _WaveStream.DROP_OPEN)[shown],
                        None if jet.depth is None
                        else np.broadcast_to(sample_rows(jet.depth, waves.carried_at)[:, None], shown.shape)[shown])
    return Group("waves", tuple(children) + drops)


def _drop_length(params: JetParams, jet: _Skin, positions: np.ndarray):
    """Mean drop length in px: a scalar, or per position in world space (metres times px per metre there)."""
    return params.drop_length if jet.scale is None else params.drop_length * sample_rows(jet.scale, positions)


def _drop_paths(params, jet: _Skin, name: str, heads, lengths, angles, open_draws,
                depths: np.ndarray | None) -> tuple[Path, ...]:
    """Teardrops, closed ones filled and open ones stroked, a depth per drop (None on screen)."""
    keep = lengths > 0.5
    heads, lengths, angles, open_draws = heads[keep], lengths[keep], angles[keep], open_draws[keep]
    if depths is not None:
        depths = depths[keep]
    width = 0.6 * _line_width(params, jet)
    paths = []
    closed = open_draws >= params.open_drops
    if closed.any():
        vertices, codes = cubic_subpaths(teardrop_beziers(heads[closed], lengths[closed], angles[closed],
                                                          params.drop_width), closed=True)
        paths.append(Path(name, vertices, codes, params.water, Stroke(params.line, width),
                          None if depths is None else depths[closed]))
    if (~closed).any():
        # An open drop is a flick of the pen: at the full width its open tail reads as a hook.
        vertices, codes = cubic_subpaths(teardrop_beziers(heads[~closed], lengths[~closed], angles[~closed],
                                                          0.5 * params.drop_width, open_tail=True))
        paths.append(Path(f"{name}-open", vertices, codes, None, Stroke(params.line, width),
                          None if depths is None else depths[~closed]))
    return tuple(paths)


def _speed_lines_group(params, ctx, jet: _Skin, seeds: Seeds) -> Group:
    if params.speed_lines == 0:
        return Group("speed-lines")
    ids = np.arange(params.speed_lines)
    last = len(jet.skeleton) - 1
    side = np.where(ids % 2 == 0, 1.0, -1.0)
    start = seeds.uniform(ids, _SpeedLineStream.START, 0.01, 0.1) * last
    time = ctx.index / 6.0
    length = (0.04 + 0.06 * (0.5 + 0.5 * seeds.noise(ids, time, _SpeedLineStream.LENGTH))) * last
    position = np.stack([start, start + length], axis=-1)
    centre, normal = sample_rows(jet.skeleton, position), sample_rows(jet.normals, position)
    half = 0.5 * sample_rows(jet.widths, position)
    offset = half * (1.3 + seeds.uniform(ids, _SpeedLineStream.OFFSET, 0.0, 1.0)[:, None] * 0.9)
    # The far end fans out a little, and breathes: lines spread from the nozzle.
    fan = 0.25 + 0.15 * seeds.noise(ids, time, _SpeedLineStream.FAN)
    offset = offset + np.array([0.0, 1.0]) * fan[:, None] * half[:, :1]
    lines = centre + normal * (side[:, None] * offset)[..., None]
    vertices, codes = cubic_subpaths(catmull_rom_beziers(lines))
    return Group("speed-lines", (Path("speed-line-strokes", vertices, codes, None,
                                      Stroke(params.line, 0.7 * _line_width(params, jet)),
                                      jet.depth_at(position.mean(axis=1))),))


def _drops_group(params, ctx, jet: _Skin, seeds: Seeds) -> Group:
    if params.drops == 0:
        return Group("drops")
    last = len(jet.skeleton) - 1
    # Slots every `step` samples, travelling with the jet; presence ∝ s^1.5 (mean 0.4),
    # so the expected count is `drops` and the far half holds ~82% of them.
    step = last / (2.5 * params.drops)
    ids, positions = _travelling(step, len(jet.skeleton), ctx.index * params.speed, margin=2)
    positions = positions + step * seeds.uniform(ids, _DropStream.SHIFT, -0.45, 0.45)
    s = np.clip(positions / last, 0.0, 1.0)
    if params.speed < 0:
        s = 1.0 - s
    # A drop appears where s^1.5 passes its draw and grows in over the next stretch, so none pops.
    appear = np.clip((s ** 1.5 - seeds.uniform(ids, _DropStream.APPEAR)) / 0.08, 0.0, 1.0)
    keep = (positions >= 0) & (positions <= last) & (appear > 0)
    ids, positions, s, appear = ids[keep], positions[keep], s[keep], appear[keep]
    centre, normal, tangent = (sample_rows(a, positions) for a in (jet.skeleton, jet.normals, jet.tangents))
    half = 0.5 * sample_rows(jet.widths, positions)
    inside = seeds.uniform(ids, _DropStream.INSIDE) < params.inside
    side = np.where(seeds.uniform(ids, _DropStream.SIDE) < 0.5, -1.0, 1.0)
    inner = seeds.rnd(ids, _DropStream.INNER) * 0.75
    outer = side * (1.0 + 0.15 + params.spread * seeds.uniform(ids, _DropStream.OUTER) * (0.3 + 0.7 * s))
    across = np.where(inside, inner, outer) * half
    heads = centre + normal * across[:, None]
    grow = appear * np.clip((1.0 - s) / 0.05, 0.0, 1.0)
    lengths = _drop_length(params, jet, positions) * seeds.uniform(ids, _DropStream.LENGTH, 0.5, 1.3) * grow
    direction = tangent * np.sign(params.speed or 1.0)
    angles = (np.arctan2(direction[:, 1], direction[:, 0]) + 0.15 * seeds.rnd(ids, _DropStream.ANGLE)
              + 0.1 * across / np.maximum(half, _EPSILON) * s)
    return Group("drops", _drop_paths(params, jet, "drop-shapes", heads, lengths, angles,
                                        seeds.uniform(ids, _DropStream.OPEN), jet.depth_at(positions)))


def _debug_group(jet: _Skin) -> Group:
    vertices, codes = cubic_subpaths(catmull_rom_beziers(jet.skeleton[np.r_[0:len(jet.skeleton) - 1:8, -1]][None]))
    middle = jet.depth_at(0.5 * (len(jet.skeleton) - 1))
    return Group("debug", (
        Path("skeleton", vertices, codes, None, Stroke(Color(1, 0, 0, 0.9), 1.0),
             None if middle is None else float(middle)),
        Dots("skeleton-samples", jet.skeleton, 1.0, Color(1, 0.5, 0, 0.9), jet.depth),
    ))


def cost(params: JetParams, ctx: FrameContext) -> float:
    """Elements of a frame: the body's two sides (a point every 1.5 samples, and the walls
    of a break site per wave), waves with their drops, speed lines and loose drops
    (teardrops of 4 Béziers)."""
    waves = params.samples / params.wavelength + 3
    sides = 3 * 2 * (params.wavelength / 1.5 + _SITE_POINTS)
    per_wave = sides + (3 * (_WAVE_POINTS - 1) + 1) + _WAVE_DROPS * 14
    diagonal = float(np.hypot(ctx.width, ctx.height))
    if ctx.space == "world":
        width = 0.5 * ctx.size      # widths follow the camera: taken as a share of the frame
        length, drop = diagonal, 0.05 * ctx.size
    else:
        width, drop = max(params.nozzle_width, params.end_width), params.drop_length
        length = diagonal if params.points is None else _cost.polyline_length(params.points)
    return (waves * per_wave + 10 * params.speed_lines + 14 * params.drops
            + _cost.painted(waves, width * length / waves, ctx)
            + _cost.painted(params.drops + _WAVE_DROPS * waves, params.drop_width * drop * drop, ctx))


@register("jet", JetParams, parts=("body", "waves", "speed-lines", "drops"), background="#8fbfe0",
          spaces=("screen", "world"), cost=cost,
          cost_drivers=("samples", "wavelength", "drops", "nozzle_width", "end_width", "drop_length"))
def draw(params: JetParams, ctx: FrameContext) -> list[Group]:
    """A water jet on a parabolic or spline skeleton: body, travelling waves, speed lines, drops."""
    seeds = ctx.seeds.child("jet")
    jet = skin(params, *jet_skeleton(params, ctx))
    travel = ctx.index * params.speed
    body_seeds = seeds.child("body")
    breaks = _break_sites(params, jet, travel, body_seeds)
    ids, positions = _travelling(params.wavelength, len(jet.skeleton), travel)
    wave_seeds = seeds.child("waves")
    waves = _waves(params, jet, ids, positions, _body_at(params, jet, breaks, travel, body_seeds, positions),
                   wave_seeds)
    parts = [
        _body_group(params, jet, breaks, travel, body_seeds),
        _waves_group(params, jet, waves, wave_seeds),
        _speed_lines_group(params, ctx, jet, seeds.child("speed-lines")),
        _drops_group(params, ctx, jet, seeds.child("drops")),
    ]
    if ctx.debug:
        parts.append(_debug_group(jet))
    return parts
