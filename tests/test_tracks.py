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


@pytest.mark.parametrize("easing", ["linear", "smooth", "step", "spline"])
def test_values_at_equals_value_at_frame_by_frame(easing):
    track = Track(((2, 1.0), (10, 3.0), (11, 3.0), (30, -2.0)), easing)
    frames = np.arange(-3.0, 34.0, 0.5)
    np.testing.assert_allclose(track.values_at(frames), [track.value_at(f) for f in frames], rtol=0, atol=1e-12)
