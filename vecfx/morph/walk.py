"""Walk model (docs/models.md, "In-betweening"): leg angles from a table of constraints.

One walk cycle is two steps. `CONSTRAINTS` holds one leg's angles at the animator's key
poses of the cycle (contact, down, passing, up for its stance step, then the same poses
of its swing step); the other leg runs half a cycle behind. A periodic cubic spline
through the table gives the angles at any phase, so the same constraints serve any
number of frames per step: that is how the speed changes (a stroll spends more
frames on a step than a brisk walk). The source's table and figures are lost; the
table below is ours, drawn from the classic walk key poses.

Walk types scale the swing: the thigh and knee angles of frame n of a step of N frames
are multiplied by `1 + a sin(n π / N)`, a in [0, 0.3] — 1 at the contacts, so the
stride is unchanged, and 1 + a at the passing pose, so a larger a lifts the swinging
foot higher and bends the knees more (a bouncier, higher-stepping walk).

The body: the hip sits so that the lowest foot point touches the ground (the hip bobs
by itself, low at the down pose, high at passing), and it travels so that the lowest
foot point does not slide (integrated on a dense phase grid once per walk type).
Angles are measured from the downward vertical, + forward (the figure walks toward +x);
knee flex bends the shin back; the foot pitch is + toes up. Units: figure height 1,
y down, ground at y = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from ..display import Color, Frame, Group, Path, Stroke, cubic_subpaths, join_subpaths, polyline
from ..geometry import ellipse_beziers

# phase in the cycle, thigh, knee flex, foot pitch (degrees) for one leg.
CONSTRAINTS = np.array([
    [0.000, 24.0, 4.0, 18.0],     # contact: leg reaching forward, heel strikes, toes up
    [0.083, 17.0, 20.0, 0.0],     # down: the knee takes the weight, foot flat
    [0.250, 0.0, 6.0, 0.0],       # passing: the support leg under the hip
    [0.375, -13.0, 3.0, -6.0],    # up: pushing off, the heel rises
    [0.500, -22.0, 14.0, -32.0],  # contact (other foot): toe still on the ground
    [0.583, -14.0, 42.0, -46.0],  # down: the toe leaves, the knee folds
    [0.750, 19.0, 60.0, -14.0],   # passing: the swinging foot lifted under the hip
    [0.875, 29.0, 26.0, 6.0],     # up: the leg reaches forward again
])
JOINTS = ("hip", "knee_near", "ankle_near", "toe_near", "knee_far", "ankle_far", "toe_far",
          "shoulder", "head", "elbow_near", "hand_near", "elbow_far", "hand_far")
# Segment lengths in figure heights (standing height 1).
THIGH, SHIN, FOOT = 0.25, 0.24, 0.075
TORSO, NECK, HEAD_RADIUS = 0.29, 0.035, 0.075
UPPER_ARM, FOREARM = 0.16, 0.15


@dataclass(frozen=True)
class WalkType:
    """A walk: swing amplitude a in [0, 0.3], frames per step, arm swing, forward lean."""

    name: str
    amplitude: float
    frames_per_step: int
    arm_swing: float = 1.0      # arm angle per unit of the opposite thigh angle
    lean: float = 4.0           # torso lean forward, degrees

    def __post_init__(self):
        if not 0.0 <= self.amplitude <= 0.3:
            raise ValueError(f"walk {self.name!r}: amplitude must lie in [0, 0.3], got {self.amplitude}")
        if not 4 <= self.frames_per_step <= 64:
            raise ValueError(f"walk {self.name!r}: frames_per_step must lie in [4, 64], got {self.frames_per_step}")


WALK_TYPES = {
    "stroll": WalkType("stroll", 0.0, 16, arm_swing=0.6, lean=2.0),
    "brisk": WalkType("brisk", 0.15, 12, arm_swing=1.0, lean=5.0),
    "bouncy": WalkType("bouncy", 0.3, 10, arm_swing=1.4, lean=3.0),
}


@lru_cache(maxsize=1)
def _constraint_spline() -> CubicSpline:
    table = np.vstack([CONSTRAINTS, CONSTRAINTS[:1] + [1.0, 0.0, 0.0, 0.0]])
    return CubicSpline(table[:, 0], np.radians(table[:, 1:]), bc_type="periodic")


def amplitude_factor(phase, walk: WalkType) -> np.ndarray:
    """1 + a sin(n π / N): n / N is the fraction of the current step (two per cycle)."""
    step_fraction = np.mod(2.0 * np.asarray(phase, dtype=np.float64), 1.0)
    return 1.0 + walk.amplitude * np.sin(np.pi * step_fraction)


def leg_angles(phase, walk: WalkType) -> np.ndarray:
    """(thigh, knee, foot) in radians, shape S + (3,), for one leg at cycle phase S."""
    phase = np.asarray(phase, dtype=np.float64)
    angles = _constraint_spline()(np.mod(phase, 1.0))
    scale = np.stack([amplitude_factor(phase, walk)] * 2 + [np.ones_like(phase)], axis=-1)
    return angles * scale


def _leg(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knee, ankle and toe relative to the hip (y down) from (thigh, knee, foot) angles."""
    thigh, knee, foot = angles[..., 0], angles[..., 1], angles[..., 2]
    shin = thigh - knee
    knee_at = THIGH * np.stack([np.sin(thigh), np.cos(thigh)], axis=-1)
    ankle = knee_at + SHIN * np.stack([np.sin(shin), np.cos(shin)], axis=-1)
    toe = ankle + FOOT * np.stack([np.cos(foot), -np.sin(foot)], axis=-1)
    return knee_at, ankle, toe


def _legs(phase: np.ndarray, walk: WalkType):
    """Near leg (phase) and far leg (half a cycle later), relative to the hip."""
    near = _leg(leg_angles(phase, walk))
    far = _leg(leg_angles(phase + 0.5, walk))
    feet = np.stack([near[1], near[2], far[1], far[2]], axis=-2)      # S + (4, 2)
    return near, far, feet


_GRID = 2048


@lru_cache(maxsize=16)
def _travel(walk: WalkType) -> tuple[np.ndarray, float]:
    """Hip x over one cycle on a dense phase grid (lowest foot point kept still), and the
    distance covered per cycle."""
    phase = np.linspace(0.0, 1.0, _GRID + 1)
    _, _, feet = _legs(phase, walk)
    contact = np.argmax(feet[..., 1], axis=-1)[:-1]                    # lowest point now
    rows = np.arange(_GRID)
    slide = feet[rows + 1, contact, 0] - feet[rows, contact, 0]
    hip_x = np.concatenate([[0.0], np.cumsum(-slide)])
    return hip_x, float(hip_x[-1])


def poses(frames, walk: WalkType) -> dict[str, np.ndarray]:
    """Joint positions (T, 2) for frame indices (T,): frame n is cycle phase n / (2N)."""
    frames = np.atleast_1d(np.asarray(frames, dtype=np.float64))
    phase = frames / (2.0 * walk.frames_per_step)
    cycles, within = np.floor(phase), np.mod(phase, 1.0)
    hip_x_grid, per_cycle = _travel(walk)
    hip_x = cycles * per_cycle + np.interp(within, np.linspace(0.0, 1.0, _GRID + 1), hip_x_grid)
    near, far, feet = _legs(within, walk)
    hip = np.stack([hip_x, -feet[..., 1].max(axis=-1)], axis=-1)
    lean = np.radians(walk.lean)
    up = np.array([np.sin(lean), -np.cos(lean)])
    shoulder = hip + TORSO * up
    joints = {"hip": hip, "shoulder": shoulder, "head": shoulder + (NECK + HEAD_RADIUS) * up}
    for side, leg in (("near", near), ("far", far)):
        joints[f"knee_{side}"], joints[f"ankle_{side}"], joints[f"toe_{side}"] = (hip + p for p in leg)
    # Each arm swings against the leg on its own side.
    for side, offset in (("near", 0.0), ("far", 0.5)):
        arm = -walk.arm_swing * leg_angles(within + offset, walk)[..., 0]
        elbow = shoulder + UPPER_ARM * np.stack([np.sin(arm), np.cos(arm)], axis=-1)
        forearm = arm + np.radians(20.0) + 0.6 * np.maximum(arm, 0.0)
        joints[f"elbow_{side}"] = elbow
        joints[f"hand_{side}"] = elbow + FOREARM * np.stack([np.sin(forearm), np.cos(forearm)], axis=-1)
    return joints


def stride(walk: WalkType) -> float:
    """Distance covered per step, in figure heights."""
    return 0.5 * _travel(walk)[1]


_INK = Color.parse("#1f2a36")
_FAR = Color.parse("#8a96a3")


def figure(joints: dict[str, np.ndarray], index: int, *, name: str = "walker",
           line_width: float = 0.022) -> Group:
    """A stick figure (display list) from `poses(...)` joints at row `index`; far limbs
    grey and behind, near limbs dark in front; units as the joints (figure heights)."""
    at = {key: value[index] for key, value in joints.items()}

    def limb(label: str, names: tuple[str, ...], color: Color) -> Path:
        vertices, codes = polyline(np.stack([at[n] for n in names]))
        return Path(label, vertices, codes, None, Stroke(color, line_width, "round", "round"))

    head_vertices, head_codes = cubic_subpaths(ellipse_beziers(at["head"], HEAD_RADIUS, HEAD_RADIUS), closed=True)
    body_vertices, body_codes = join_subpaths([polyline(np.stack([at["hip"], at["shoulder"]])),
                                               polyline(np.stack([at["shoulder"], at["head"] - [0, HEAD_RADIUS]]))])
    return Group(name, (
        limb("leg-far", ("hip", "knee_far", "ankle_far", "toe_far"), _FAR),
        limb("arm-far", ("shoulder", "elbow_far", "hand_far"), _FAR),
        Path("body", body_vertices, body_codes, None, Stroke(_INK, line_width * 1.2, "round", "round")),
        Path("head", head_vertices, head_codes, Color.parse("#ffffff"), Stroke(_INK, line_width, "round", "round")),
        limb("leg-near", ("hip", "knee_near", "ankle_near", "toe_near"), _INK),
        limb("arm-near", ("shoulder", "elbow_near", "hand_near"), _INK),
    ))


def ground(x_from: float, x_to: float, spacing_units: float = 0.25, tick: float = 0.03,
           name: str = "ground") -> Path:
    """The ground line with ticks every `spacing_units` at fixed world positions, so a
    camera following the walker shows the travel by the ticks sliding back."""
    first = np.ceil(x_from / spacing_units) * spacing_units
    xs = np.arange(first, x_to + 1e-9, spacing_units)
    pieces = [polyline(np.array([[x_from, 0.0], [x_to, 0.0]]))]
    pieces += [polyline(np.array([[x, 0.0], [x - tick, tick]])) for x in xs]
    vertices, codes = join_subpaths(pieces)
    return Path(name, vertices, codes, None, Stroke(Color.parse("#6b7785"), 0.008, "round", "round"))


def walk_frame(walk: WalkType, index: int, width: int = 480, height: int = 400) -> Frame:
    """Frame `index` of the walk, the camera following the hip (the ground ticks slide)."""
    joints = poses([index], walk)
    scale = 0.72 * height
    center_x = float(joints["hip"][0, 0])
    ground_y = 0.88 * height
    half = 0.5 * width / scale
    transform = (scale, 0.0, 0.0, scale, 0.5 * width - scale * center_x, ground_y)
    root = Group("walk", (Group(walk.name, (ground(center_x - half, center_x + half),
                                            figure(joints, 0)), transform),))
    return Frame(width, height, root, Color.parse("#fbfaf6"), index, index / 24.0)
