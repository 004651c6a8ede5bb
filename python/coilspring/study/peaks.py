"""The first sufficiently prominent local maximum of a sampled curve, and its refinement.

Equal to ``scipy.signal.find_peaks(x, prominence=p)[0][0]`` (the same definitions: a plateau's
peak is its middle sample, rounded down; the prominence is the height above the higher of the
two lowest points between the peak and the nearest higher sample, or the border, on each side;
tests/test_study.py checks it against find_peaks). Written out because importing scipy.signal
(it imports scipy.stats) cost 0.9-1.0 s of CPU in every study worker, half of its start-up,
for one call per variant. The refinement between the grid neighbours is a golden-section
search (maximise_bracketed) rather than scipy.optimize's bounded Brent for the same reason
(0.35 s of CPU to import scipy.optimize; the ten or so extra evaluations of |K_t| cost about a
millisecond).
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Tuple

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


#: (sqrt 5 - 1) / 2: the fraction of the bracket kept at each step of a golden-section search.
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def maximise_bracketed(fun: Callable[[float], float], lo: float, hi: float, xatol: float) -> Tuple[float, float]:
    """Golden-section search for the maximum of ``fun`` on [lo, hi]: for a unimodal function
    the maximum stays inside the bracket, which shrinks by GOLDEN per evaluation until it is at
    most ``xatol`` wide. Returns (x, fun(x)) of the better of the two last interior points."""
    if not (hi > lo and xatol > 0):
        raise ValueError(f"maximise_bracketed: need lo < hi and xatol > 0, got {lo}, {hi}, {xatol}")
    a, b = lo, hi
    c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    fc, fd = fun(c), fun(d)
    while b - a > xatol:
        if fc >= fd:  # the maximum is in [a, d]
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = fun(c)
        else:  # in [c, b]
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = fun(d)
    return (c, fc) if fc >= fd else (d, fd)
