"""Batched plane geometry: interpolating splines as Béziers, resampling, offsets, shapes."""

from .shapes import KAPPA, ellipse_beziers, polygon_area, polyline_length, teardrop_beziers, teardrop_points
from .spline import (
                     catmull_rom_beziers,
                     left_normals,
                     offset_polyline,
                     polyline_lengths,
                     resample_polyline,
                     sample_beziers,
                     sample_rows,
                     spline_points,
)

__all__ = [
    "KAPPA", "catmull_rom_beziers", "ellipse_beziers",
    "left_normals", "offset_polyline", "polygon_area", "polyline_length",
    "polyline_lengths", "resample_polyline", "sample_beziers", "sample_rows", "spline_points",
    "teardrop_beziers", "teardrop_points",
]
