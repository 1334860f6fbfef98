"""Water jet: a hose, a fountain, a fireman's sweep.

As an animator draws it: the trajectory (a skeleton: a spline through control points or
a projectile's parabola), the jet's two boundaries widening from the nozzle, travelling
waves across it each carrying a few drops, short speed lines by the nozzle and loose drops
inside and outside it (groups `body`, `waves`, `speed-lines`, `drops`). `jet_skeleton`
builds the skeleton (in world space a 3D trajectory projected by the camera, with the px
per metre and the camera depth at each sample) and `skin` puts the same skin on either.
The model, its rules and the source's names: docs/models.md, section jet.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds, combine_ids
from ..display import Color, Dots, Group, Path, Stroke, cubic_subpaths
from ..geometry import catmull_rom_beziers, sample_rows, spline_points, teardrop_beziers
from ..params import color, derived, frame, integer, number, point, points as point_list
from . import _cost
from .base import FrameContext, check_travel, register

_WAVE_POINTS = 7          # control points across the jet per wave
_WAVE_DROPS = 2           # drop candidates carried by each wave
_PIECE_POINTS = 24        # boundary points per body piece (resampled, so pieces batch)
_EPSILON = 1e-9
_FACING_WARNING = 0.97    # |cos| of the angle to the view axis beyond which the jet collapses on screen


class _WaveStream(IntEnum):
    """Draws on the waves node: per wave, then per drop a wave carries."""

    GAP = 1           # whether the body has a gap behind the wave
    GAP_LENGTH = 2
    AMPLITUDE = 3     # the wave's bulge
    PHASE = 4         # and its phase
    DROP_SHOWN = 5    # whether a carried drop is drawn
    DROP_ALONG = 6    # where along the wave it rides
    DROP_LENGTH = 7
    DROP_OPEN = 8     # open or closed teardrop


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
    gaps: float = number(0.35, "share of waves followed by a partial gap in the body", 0, 1)
    gap_size: float = number(0.35, "largest gap length, share of the wavelength", 0, 0.9)
    speed_lines: int = integer(6, "speed lines by the nozzle", 0, 60, animatable=False)
    drops: int = integer(70, "mean number of loose drops", 0, 2000, animatable=False)
    inside: float = number(0.35, "share of loose drops inside the jet", 0, 1)
    spread: float = number(1.4, "how far outside drops fly from the jet, share of its local width", 0, 10)
    drop_length: float = number(frame(0.05), "mean drop length (world space: metres)", 0, 1e4, low_open=True,
                                units="px", world=0.14)
    drop_width: float = number(0.1, "drop width, share of its length (source ~0.1)", 0.02, 1)
    open_drops: float = number(0.3, "share of drops drawn open (a stroke, not a filled teardrop)", 0, 1)
    line_width: float = number(frame(0.005), "outline width (world space: metres)", 0, 200, low_open=True,
                               units="px", world=0.02)
    water: Color = color("#eaf6ff", "body and drop fill")
    line: Color = color("#2b6cb0", "outlines, waves, speed lines")

    def __post_init__(self):
        check_travel(self.speed, self.wavelength, self.samples)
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
    s = np.linspace(0.0, 1.0, len(skeleton))
    # The far end is rounded off over its last 4% so the jet does not end in a square cut.
    end_round = np.sqrt(np.clip((1.0 - s) / 0.04, 0.0, 1.0))
    widths = (near + (far - near) * s) * np.maximum(end_round, 0.15)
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


def _gap_spans(params: JetParams, jet: _Skin, ids, positions, seeds: Seeds) -> np.ndarray:
    """(G, 2) sample ranges cut out of the body, behind the waves that carry a gap."""
    last = len(jet.skeleton) - 1
    has_gap = seeds.uniform(ids, _WaveStream.GAP) < params.gaps
    s = positions / last
    opening = np.clip((s - 0.3) / 0.4, 0.0, 1.0)
    length = params.gap_size * params.wavelength * opening * seeds.uniform(ids, _WaveStream.GAP_LENGTH, 0.5, 1.0)
    centre = positions - np.sign(params.speed or 1.0) * 0.5 * params.wavelength
    keep = has_gap & (length > 0.05)
    return np.stack([centre - 0.5 * length, centre + 0.5 * length], axis=-1)[keep]


def _pieces(count: int, gaps: np.ndarray) -> np.ndarray:
    """(P, 2) sample ranges of the body left between the gaps."""
    last = count - 1.0
    gaps = gaps[(gaps[:, 1] > 0) & (gaps[:, 0] < last)]
    gaps = gaps[np.argsort(gaps[:, 0])]
    starts = np.concatenate([[0.0], np.clip(gaps[:, 1], 0, last)])
    ends = np.concatenate([np.clip(gaps[:, 0], 0, last), [last]])
    pieces = np.stack([starts, ends], axis=-1)
    return pieces[pieces[:, 1] - pieces[:, 0] > 0.5]


def _body_group(params, jet: _Skin, gaps: np.ndarray) -> Group:
    pieces = _pieces(len(jet.skeleton), gaps)
    u = np.linspace(0.0, 1.0, _PIECE_POINTS)
    positions = pieces[:, :1] + u[None, :] * (pieces[:, 1:] - pieces[:, :1])
    centre, normal = sample_rows(jet.skeleton, positions), sample_rows(jet.normals, positions)
    half = 0.5 * sample_rows(jet.widths, positions)[..., None]
    left, right = centre + normal * half, centre - normal * half
    outline = np.concatenate([left, right[:, ::-1]], axis=1)
    fill_vertices, fill_codes = cubic_subpaths(catmull_rom_beziers(outline, closed=True), closed=True)
    sides = np.concatenate([left, right])
    line_vertices, line_codes = cubic_subpaths(catmull_rom_beziers(sides))
    width = _line_width(params, jet)
    # A piece of the body, and its two sides, at the depth of its middle.
    middle = jet.depth_at(pieces.mean(axis=1))
    return Group("body", (
        Path("body-fill", fill_vertices, fill_codes, params.water, depth=middle),
        Path("body-outline", line_vertices, line_codes, None, Stroke(params.line, width),
             None if middle is None else np.tile(middle, 2)),
    ))


@dataclass(frozen=True)
class _Waves:
    ids: np.ndarray
    positions: np.ndarray
    curves: np.ndarray       # (W, _WAVE_POINTS, 2)
    alpha: np.ndarray        # (W,) envelope


def _waves(params: JetParams, jet: _Skin, ids, positions, seeds: Seeds) -> _Waves:
    last = len(jet.skeleton) - 1
    entering = np.clip(positions / params.wavelength, 0.0, 1.0)
    leaving = np.clip((last - positions) / params.wavelength, 0.0, 1.0)
    if params.speed < 0:
        entering, leaving = leaving, entering
    alpha = entering * leaving
    u = np.linspace(0.0, 1.0, _WAVE_POINTS)[None, :]
    centre, normal, tangent = (sample_rows(a, positions) for a in (jet.skeleton, jet.normals, jet.tangents))
    half = 0.5 * sample_rows(jet.widths, positions)
    amplitude = (params.amplitude * params.wavelength * jet.spacing
                 * seeds.uniform(ids, _WaveStream.AMPLITUDE, 0.3, 1.0) * entering)
    phase = seeds.uniform(ids, _WaveStream.PHASE, 0, 2 * np.pi)
    bulge = amplitude[:, None] * np.sin(2 * np.pi * u + phase[:, None]) * np.sin(np.pi * u)
    across = (1 - 2 * u) * half[:, None]
    curves = centre[:, None] + normal[:, None] * across[..., None] + tangent[:, None] * bulge[..., None]
    visible = alpha > 0
    return _Waves(ids[visible], positions[visible], curves[visible], alpha[visible])


def _waves_group(params, jet: _Skin, waves: _Waves, seeds: Seeds) -> Group:
    if len(waves.ids) == 0:
        return Group("waves")
    width = 0.8 * _line_width(params, jet)
    beziers = catmull_rom_beziers(waves.curves)
    children = []
    # Waves share a stroke except while they grow in or fade out (a handful at a time).
    levels = np.round(waves.alpha * 8) / 8
    depths = jet.depth_at(waves.positions)
    for level in np.unique(levels):
        vertices, codes = cubic_subpaths(beziers[levels == level])
        children.append(Path(f"wave-lines-{int(level * 8)}", vertices, codes, None,
                             Stroke(params.line.with_alpha(params.line.a * float(level)), width),
                             None if depths is None else depths[levels == level]))
    # A few drops ride each wave, on its line, pointing downstream.
    identity = combine_ids(waves.ids[:, None], np.arange(_WAVE_DROPS), _WAVE_DROPS)
    shown = seeds.uniform(identity, _WaveStream.DROP_SHOWN) < 0.6
    along = seeds.uniform(identity, _WaveStream.DROP_ALONG, 0.15, 0.85) * (_WAVE_POINTS - 1)
    rows = np.broadcast_to(np.arange(len(waves.ids))[:, None], along.shape)
    low = np.floor(along).astype(np.int64)
    weight = (along - low)[..., None]
    heads = waves.curves[rows, low] * (1 - weight) + waves.curves[rows, low + 1] * weight
    tangent = (sample_rows(jet.tangents, np.broadcast_to(waves.positions[:, None], along.shape))
               * np.sign(params.speed or 1))
    length = (np.reshape(_drop_length(params, jet, waves.positions), (-1, 1))
              * seeds.uniform(identity, _WaveStream.DROP_LENGTH, 0.4, 0.8) * waves.alpha[:, None])
    drops = _drop_paths(params, jet, "wave-drops", heads[shown], length[shown],
                        np.arctan2(tangent[..., 1], tangent[..., 0])[shown],
                        seeds.uniform(identity, _WaveStream.DROP_OPEN)[shown],
                        None if depths is None else np.broadcast_to(depths[:, None], shown.shape)[shown])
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
        vertices, codes = cubic_subpaths(teardrop_beziers(heads[~closed], lengths[~closed], angles[~closed],
                                                          params.drop_width, open_tail=True))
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
    """Elements of a frame: body pieces between the waves' gaps, waves with their drops,
    speed lines and loose drops (teardrops of 4 Béziers)."""
    waves = params.samples / params.wavelength + 3
    per_wave = (3 * 2 * _PIECE_POINTS + 2) + (3 * (_WAVE_POINTS - 1) + 1) + _WAVE_DROPS * 14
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
    ids, positions = _travelling(params.wavelength, len(jet.skeleton), ctx.index * params.speed)
    wave_seeds = seeds.child("waves")
    gaps = _gap_spans(params, jet, ids, positions, wave_seeds)
    parts = [
        _body_group(params, jet, gaps),
        _waves_group(params, jet, _waves(params, jet, ids, positions, wave_seeds), wave_seeds),
        _speed_lines_group(params, ctx, jet, seeds.child("speed-lines")),
        _drops_group(params, ctx, jet, seeds.child("drops")),
    ]
    if ctx.debug:
        parts.append(_debug_group(jet))
    return parts
