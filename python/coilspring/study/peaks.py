"""The first sufficiently prominent local maximum of a sampled curve.

Equal to ``scipy.signal.find_peaks(x, prominence=p)[0][0]`` (the same definitions: a plateau's
peak is its middle sample, rounded down; the prominence is the height above the higher of the
two lowest points between the peak and the nearest higher sample, or the border, on each side;
tests/test_study.py checks it against find_peaks). Written out because importing scipy.signal
(it imports scipy.stats) cost 0.9-1.0 s of CPU in every study worker, half of its start-up,
for one call per variant.
"""
from __future__ import annotations

from typing import Optional

import numpy as np


def local_maxima(x: np.ndarray):
    """Indices of the local maxima of x in order (a plateau counts once, at its middle)."""
    n = x.size
    i = 1
    while i < n - 1:
        if x[i - 1] < x[i]:
            ahead = i + 1
            while ahead < n - 1 and x[ahead] == x[i]:
                ahead += 1
            if x[ahead] < x[i]:
                yield (i + ahead - 1) // 2
                i = ahead
        i += 1


def prominence(x: np.ndarray, peak: int) -> float:
    """Height of x[peak] above the higher of its two bases (scipy.signal.peak_prominences)."""
    h = x[peak]
    left = x[:peak + 1][::-1]
    higher = np.flatnonzero(left > h)
    left_min = left[:higher[0] if higher.size else left.size].min()
    right = x[peak:]
    higher = np.flatnonzero(right > h)
    right_min = right[:higher[0] if higher.size else right.size].min()
    return float(h - max(left_min, right_min))


def first_prominent_peak(x, min_prominence: float) -> Optional[int]:
    """Index of the first local maximum of x whose prominence is >= min_prominence, or None."""
    x = np.asarray(x, dtype=float)
    for p in local_maxima(x):
        if prominence(x, p) >= min_prominence:
            return p
    return None
