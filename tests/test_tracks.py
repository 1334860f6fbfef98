"""Keyframe tracks: every easing, one value or many at once."""

import numpy as np
import pytest

from vecfx.control import Track


def test_spline_track_holds_repeated_keys_and_never_overshoots_numbers():
    steps = Track(((0, 0.0), (10, 1.0), (20, 1.0), (21, 5.0), (40, 4.0)), "spline")
    values = np.array([steps.value_at(f) for f in np.arange(0, 40.01, 0.1)])
    assert values.min() >= 0.0 and values.max() <= 5.0                       # keyed range kept
    assert all(steps.value_at(f) == pytest.approx(1.0) for f in np.arange(10, 20.01, 0.5))   # a hold stands
    assert np.all(np.diff(values[:100]) >= 0)                                  # monotone keys, monotone values
    assert steps.value_at(10.0) == 1.0 and steps.value_at(21.0) == 5.0        # passes through its keys


def test_spline_on_uneven_keys_stays_between_them_and_matches_pchip():
    from scipy.interpolate import PchipInterpolator
    keys = ((0, 0.0), (1, 1.0), (30, 1.2), (31, 5.0), (33, 5.1))
    frames = np.arange(0.0, 33.01, 0.25)
    values = Track(keys, "spline").values_at(frames)
    assert np.all(np.diff(values) >= 0) and values.max() <= 5.1
    # Between interior keys the slopes are scipy's monotone ones (at the ends the spline
    # comes to rest instead).
    interior = (frames >= 1) & (frames <= 31)
    np.testing.assert_allclose(values[interior], PchipInterpolator(*zip(*keys))(frames[interior]), atol=1e-9)


def test_a_spline_path_stays_near_its_keys_on_uneven_spacing():
    path = Track(((0, np.array([0.0, 0.0])), (1, np.array([100.0, 0.0])), (10, np.array([100.0, 100.0]))), "spline")
    points = np.array([path.value_at(f) for f in np.arange(0.0, 10.01, 0.1)])
    assert points[:, 0].max() <= 100.0 + 1e-9 and points[:, 1].min() >= -1e-9


@pytest.mark.parametrize("easing", ["linear", "smooth", "step", "spline"])
@pytest.mark.parametrize("keys", [((2, 1.0), (10, 3.0), (11, 3.0), (30, -2.0)),
                                  ((0, 0.0), (1, 1.0), (30, 1.2), (31, 5.0), (33, 5.1))])
def test_values_at_equals_value_at_frame_by_frame(easing, keys):
    track = Track(keys, easing)
    frames = np.arange(-3.0, 34.0, 0.5)
    np.testing.assert_allclose(track.values_at(frames), [track.value_at(f) for f in frames], rtol=0, atol=1e-12)
