"""Batched plane geometry: interpolating splines as Béziers, resampling, offsets, shapes."""

from .shapes import (KAPPA, ellipse_beziers, ellipse_points, polygon_area, polyline_length,
                     teardrop_beziers, teardrop_points)
from .spline import (Spline, bezier_tangents, catmull_rom_beziers, left_normals, offset_polyline,
                     polyline_lengths, resample_polyline, sample_beziers, spline_points)

__all__ = [
    "KAPPA", "Spline", "bezier_tangents", "catmull_rom_beziers", "ellipse_beziers",
    "ellipse_points", "left_normals", "offset_polyline", "polygon_area", "polyline_length",
    "polyline_lengths", "resample_polyline", "sample_beziers", "spline_points",
    "teardrop_beziers", "teardrop_points",
]
