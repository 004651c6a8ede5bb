"""Comparing two simulated sine sweeps of the same drive window by window, away from the
resonances (where small differences of damping or period dominate): used by the fitted
element's benchmark and tests and by the Exudyn export's test (docs/multibody.md)."""
from __future__ import annotations

from typing import List

import numpy as np

from coilspring.errors import InvalidParameterError


def off_resonance_windows(frequency, modes, window: int, start: int = 0, margin_ratio: float = 0.03,
                          margin_hz: float = 2.0) -> List[slice]:
    """Slices of ``window`` samples, from sample ``start`` on, whose instantaneous drive
    frequencies [Hz] stay at least max(margin_ratio f_mode, margin_hz) from every mode [Hz]."""
    f = np.asarray(frequency, dtype=float)
    modes = np.asarray(modes, dtype=float).ravel()
    if int(window) < 1 or int(start) < 0:
        raise InvalidParameterError(f"window, start: need window >= 1 and start >= 0, got {window}, {start}")
    margin = np.maximum(margin_ratio * modes, margin_hz)
    out = []
    for i in range(int(start), len(f) - int(window), int(window)):
        sl = slice(i, i + int(window))
        lo, hi = f[sl].min(), f[sl].max()
        if not np.any((modes + margin > lo) & (modes - margin < hi)):
            out.append(sl)
    return out


def windowed_rms_difference(reference, other, windows) -> np.ndarray:
    """rms(other - reference) / rms(reference) in each window (slices of the two signals)."""
    a, b = np.asarray(reference, dtype=float), np.asarray(other, dtype=float)
    if a.shape != b.shape:
        raise InvalidParameterError(f"other: must have the reference's shape {a.shape}, got {b.shape}")
    return np.array([np.sqrt(np.mean((b[sl] - a[sl]) ** 2) / np.mean(a[sl] ** 2)) for sl in windows])


__all__ = ["off_resonance_windows", "windowed_rms_difference"]
