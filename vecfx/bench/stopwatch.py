"""Wall-clock timing shared by the bench's measurements."""

from __future__ import annotations

import statistics
import time


def median_ms(samples: list[float]) -> float:
    """The median of `samples` (seconds) in milliseconds; NaN for none."""
    return 1000.0 * statistics.median(samples) if samples else float("nan")


def mean_ms(samples: list[float]) -> float:
    """The mean of `samples` (seconds) in milliseconds; NaN for none. Means of parts add
    up to the mean of their whole, as medians do not."""
    return 1000.0 * statistics.fmean(samples) if samples else float("nan")


def timed(function, *arguments):
    """(wall-clock seconds, result) of one call."""
    began = time.perf_counter()
    result = function(*arguments)
    return time.perf_counter() - began, result
