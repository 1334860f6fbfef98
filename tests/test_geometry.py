import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vecfx.geometry import (
    catmull_rom_beziers,
    ellipse_beziers,
    left_normals,
    offset_polyline,
    polygon_area,
    polyline_length,
    resample_polyline,
    sample_beziers,
    spline_points,
    teardrop_beziers,
)


def test_spline_interpolates_control_points_exactly():
    points = np.array([[0, 0], [10, 5], [20, -3], [35, 8], [50, 0]], dtype=float)
    beziers = catmull_rom_beziers(points)
    assert beziers.shape == (4, 4, 2)
    np.testing.assert_allclose(beziers[:, 0], points[:-1])
    np.testing.assert_allclose(beziers[:, 3], points[1:])
    # Segments chain with C1 continuity (tangent directions agree at the joins).
    out_tangent = beziers[:-1, 3] - beziers[:-1, 2]
    in_tangent = beziers[1:, 1] - beziers[1:, 0]
    cross = out_tangent[:, 0] * in_tangent[:, 1] - out_tangent[:, 1] * in_tangent[:, 0]
    np.testing.assert_allclose(cross, 0, atol=1e-9)
    assert np.all(np.sum(out_tangent * in_tangent, axis=1) > 0)


def test_bezier_segments_equal_the_catmull_rom_polynomial():
    """The conversion is exact: compare with the Barry-Goldman pyramid evaluated directly."""
    p = np.array([[0.0, 0.0], [3.0, 4.0], [7.0, 4.5], [9.0, 0.0]])
    t = np.array([0.0] + [np.linalg.norm(p[i + 1] - p[i]) ** 0.5 for i in range(3)]).cumsum()
    beziers = catmull_rom_beziers(p)
    middle = beziers[1]
    for u in np.linspace(0, 1, 7):
        s = t[1] + u * (t[2] - t[1])
        a1 = (t[1] - s) / (t[1] - t[0]) * p[0] + (s - t[0]) / (t[1] - t[0]) * p[1]
        a2 = (t[2] - s) / (t[2] - t[1]) * p[1] + (s - t[1]) / (t[2] - t[1]) * p[2]
        a3 = (t[3] - s) / (t[3] - t[2]) * p[2] + (s - t[2]) / (t[3] - t[2]) * p[3]
        b1 = (t[2] - s) / (t[2] - t[0]) * a1 + (s - t[0]) / (t[2] - t[0]) * a2
        b2 = (t[3] - s) / (t[3] - t[1]) * a2 + (s - t[1]) / (t[3] - t[1]) * a3
        expected = (t[2] - s) / (t[2] - t[1]) * b1 + (s - t[1]) / (t[2] - t[1]) * b2
        bernstein = np.array([(1 - u) ** 3, 3 * (1 - u) ** 2 * u, 3 * (1 - u) * u ** 2, u ** 3])
        np.testing.assert_allclose(bernstein @ middle, expected, atol=1e-9)


def test_batched_equals_one_by_one():
    rng = np.random.default_rng(3)
    batch = rng.uniform(0, 100, (20, 6, 2))
    together = catmull_rom_beziers(batch)
    for index in range(len(batch)):
        np.testing.assert_allclose(together[index], catmull_rom_beziers(batch[index]))
    np.testing.assert_allclose(sample_beziers(together)[3], sample_beziers(together[3]))


def test_closed_spline_wraps():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    beziers = catmull_rom_beziers(square, closed=True)
    assert beziers.shape == (4, 4, 2)
    np.testing.assert_allclose(beziers[-1, 3], square[0])


def test_arc_length_resampling_is_even():
    line = np.array([[0, 0], [1, 0], [1.5, 0], [10, 0]], dtype=float)
    resampled = resample_polyline(line, 11)
    np.testing.assert_allclose(resampled[:, 0], np.linspace(0, 10, 11))
    curve = spline_points(np.array([[0, 0], [40, 30], [80, -10], [120, 20]]), 50)
    steps = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    assert steps.std() / steps.mean() < 0.01


def test_batched_resampling_rows_are_independent():
    rows = np.array([[[0, 0], [10, 0], [20, 0]], [[0, 0], [0, 1], [0, 2]]], dtype=float)
    result = resample_polyline(rows, 5)
    np.testing.assert_allclose(result[0, :, 0], [0, 5, 10, 15, 20])
    np.testing.assert_allclose(result[1, :, 1], [0, 0.5, 1, 1.5, 2])


def test_normals_and_offsets():
    line = np.array([[0, 0], [10, 0], [20, 0]], dtype=float)
    np.testing.assert_allclose(left_normals(line), [[0, -1]] * 3)
    np.testing.assert_allclose(offset_polyline(line, 2.0)[:, 1], -2.0)


def test_area_and_length():
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    assert polygon_area(square) == pytest.approx(100.0)
    assert polygon_area(square[::-1]) == pytest.approx(-100.0)
    assert polyline_length(square) == pytest.approx(30.0)


def test_ellipse_is_close_to_exact():
    beziers = ellipse_beziers([[5.0, -3.0]], 40.0, 10.0, rotation=0.3)[0]
    points = sample_beziers(beziers, 64) - np.array([5.0, -3.0])
    c, s = np.cos(-0.3), np.sin(-0.3)
    local = points @ np.array([[c, s], [-s, c]])
    radius = (local[:, 0] / 40.0) ** 2 + (local[:, 1] / 10.0) ** 2
    np.testing.assert_allclose(radius, 1.0, atol=2e-3)


def test_teardrop_width_is_a_tenth_of_its_length():
    drop = teardrop_beziers([[0.0, 0.0]], 50.0, 0.0)[0]
    points = sample_beziers(drop, 64)
    assert points[:, 0].min() == pytest.approx(-50.0, abs=0.5)
    width = points[:, 1].max() - points[:, 1].min()
    assert 0.08 * 50 < width < 0.13 * 50


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=2, max_size=12))
def test_spline_never_produces_nan(points):
    beziers = catmull_rom_beziers(np.array(points))
    assert np.all(np.isfinite(beziers))
    assert np.all(np.isfinite(spline_points(np.array(points), 9)))


def test_splines_work_in_three_dimensions():
    points = np.array([[0, 0, 0], [10, 5, 2], [20, 0, 8], [30, -4, 8]], dtype=float)
    beziers = catmull_rom_beziers(points)
    assert beziers.shape == (3, 4, 3)
    samples = spline_points(points, 40)
    assert samples.shape == (40, 3)
    steps = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    assert steps.std() / steps.mean() < 0.01
    np.testing.assert_allclose(samples[[0, -1]], points[[0, -1]], atol=1e-9)
