"""Shape in-betweening and its assessment (docs/models.md, "In-betweening").

    from vecfx.morph import ccli, pcli, intrinsic, area_error, acceptable
    shapes = pcli(key_a, key_b, np.linspace(0, 1, 9))      # (9, N, 2), one call
    errors = area_error(key_a, key_b, shapes, np.linspace(0, 1, 9))
    acceptable(errors)                                      # |error| < 10% for every t

Modules: `interpolate` (CCLI, PCLI, intrinsic), `controls` (non-linear rotation and
scaling of skeleton chains), `criteria` (area/length error, per-part validity, timing),
`keyshapes` (cycles of key shapes with slow in/out, for the candle), `walk` (the walk
model), `keys` (key files) and `study` (one assessment of a key pair: its table and its
in-betweens as frames). The assessment's PDF report and the walk sheet are drawn by
vecfx.output.assessment; the `vecfx assess` command that drives them is vecfx.cli.assess.
This package imports geometry, control, params and display only.
"""

from .controls import chain, eased, keyed, overlap, spring
from .criteria import (
                       TIMING_KINDS,
                       TOLERANCE,
                       FigureResult,
                       PartResult,
                       acceptable,
                       angle_deviation,
                       area,
                       area_error,
                       assess_figure,
                       length,
                       spacing,
                       timing,
                       turn_conflicts,
                       worst,
)
from .interpolate import METHODS, ccli, inbetween, intrinsic, pcli, segments, turning_angles, wrap_angle
from .keyshapes import keyshape_cycle

__all__ = [
    "METHODS", "TIMING_KINDS", "TOLERANCE", "FigureResult", "PartResult", "acceptable", "angle_deviation",
    "area", "area_error", "assess_figure", "ccli", "chain", "eased", "inbetween", "intrinsic", "keyed",
    "keyshape_cycle", "length", "overlap", "pcli", "segments", "spacing", "spring", "timing",
    "turn_conflicts", "turning_angles", "worst", "wrap_angle",
]
