"""Measured against modelled dynamic stiffness: error figures like a paper's comparison table.

Per model: static stiffness error, resonance (peak of |K|) frequency error and peak height
error, and the RMS relative error of |K| over the measured band. Errors are (model - measured)
/ measured.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np

from coilspring.errors import InvalidParameterError


@dataclass
class Peak:
    frequency: float  # Hz
    magnitude: float  # |K| at the peak, N/m


@dataclass
class StiffnessComparison:
    model: str
    static_stiffness: float
    static_error: float
    peak_frequency: Optional[float]
    peak_frequency_error: Optional[float]
    peak_magnitude: Optional[float]
    peak_magnitude_error: Optional[float]
    rms_magnitude_error: float
    #: False when the measured frequency spacing cannot resolve the peak (then the peak errors
    #: are None and ``note`` says why: issue 20).
    peak_resolved: bool = True
    note: str = ""

    def as_dict(self):
        return asdict(self)


def find_peak(frequencies, values) -> Optional[Peak]:
    """The highest interior maximum of |values|, refined by a parabola through the three
    samples around it (in frequency and |K|); None when |K| peaks at a band edge."""
    f = np.asarray(frequencies, dtype=float)
    m = np.abs(np.asarray(values))
    if f.size < 3:
        return None
    i = int(np.argmax(m))
    if i == 0 or i == f.size - 1:
        return None
    x, y = f[i - 1:i + 2], m[i - 1:i + 2]
    a, b, c = np.polyfit(x - x[1], y, 2)
    if a >= 0:
        return Peak(float(f[i]), float(m[i]))
    dx = float(np.clip(-b / (2 * a), x[0] - x[1], x[2] - x[1]))
    return Peak(float(x[1] + dx), float(c + b * dx + a * dx * dx))


#: Fewest frequency resolutions (1 / record length, 1 / Welch segment) across the peak's
#: half-power band for its height and frequency to mean anything: with fewer, the estimate
#: smears the peak over a bin or two (a 5 s record of a 0.4 Hz wide peak has 2 and gave a
#: +262 % "peak error" against the model itself). The frequencies the estimate is evaluated
#: at must also be at most half the band apart (three points for the parabola).
MIN_POINTS_PER_PEAK = 4


def half_power_width(frequencies, values, peak: Peak) -> Optional[float]:
    """Width [Hz] of the band around ``peak`` where |values| >= peak / sqrt(2) (linear
    interpolation between samples); None if the curve does not fall that far on both sides."""
    f = np.asarray(frequencies, dtype=float)
    m = np.abs(np.asarray(values))
    level = peak.magnitude / np.sqrt(2.0)
    i = int(np.argmin(np.abs(f - peak.frequency)))
    lo = i
    while lo > 0 and m[lo] >= level:
        lo -= 1
    hi = i
    while hi < f.size - 1 and m[hi] >= level:
        hi += 1
    if m[lo] >= level or m[hi] >= level:
        return None
    f_lo = np.interp(level, [m[lo], m[lo + 1]], [f[lo], f[lo + 1]])
    f_hi = np.interp(level, [m[hi], m[hi - 1]], [f[hi], f[hi - 1]])
    return float(f_hi - f_lo)


def _relative(model, measured):
    return None if model is None or measured is None else (model - measured) / measured


def compare_stiffness(measured_frequencies, measured_stiffness, measured_static: float,
                      model_name: str, model_static: float, model_frequencies, model_stiffness,
                      resolution: Optional[float] = None) -> StiffnessComparison:
    """Error figures of one model against a measurement; the model's K(f) is interpolated
    onto the measured frequencies (linear in real and imaginary parts).

    resolution: the measurement's frequency resolution in Hz (1 / record length for the
    spectral ratio, 1 / segment length for Welch; None: unknown, only the spacing of the
    measured frequencies is checked). A peak narrower than MIN_POINTS_PER_PEAK resolutions, or
    than twice the spacing, gets no peak errors (``peak_resolved`` False, ``note`` says why)."""
    fm = np.asarray(measured_frequencies, dtype=float)
    km = np.asarray(measured_stiffness)
    fk = np.asarray(model_frequencies, dtype=float)
    kk = np.asarray(model_stiffness)
    if not (np.isfinite(measured_static) and measured_static > 0):
        raise InvalidParameterError(f"measured static stiffness: must be finite and > 0 N/m, got {measured_static!r}")
    if fk.size < 2 or fm.min() < fk.min() * (1 - 1e-9) or fm.max() > fk.max() * (1 + 1e-9):
        raise InvalidParameterError(
            f"{model_name}: model frequencies must cover the measured band {fm.min():g}-{fm.max():g} Hz")
    on_measured = np.interp(fm, fk, kk.real) + 1j * np.interp(fm, fk, kk.imag)
    rms = float(np.sqrt(np.mean((np.abs(on_measured) / np.abs(km) - 1) ** 2)))
    pm, pk = find_peak(fm, km), find_peak(fk[(fk >= fm.min()) & (fk <= fm.max())],
                                          kk[(fk >= fm.min()) & (fk <= fm.max())])
    resolved, note = True, ""
    if pk is not None and pm is not None:
        band = (fk >= fm.min()) & (fk <= fm.max())
        width = half_power_width(fk[band], kk[band], pk)
        spacing = float(np.median(np.diff(np.sort(fm)))) if fm.size > 1 else np.inf
        if width is not None and resolution is not None and width < MIN_POINTS_PER_PEAK * float(resolution):
            resolved = False
            note = (f"peak not resolved: the measurement resolves {float(resolution):.3g} Hz (1 / record or "
                    f"segment length), but the {model_name} peak at {pk.frequency:.2f} Hz is {width:.3g} Hz wide "
                    f"(half power); {MIN_POINTS_PER_PEAK} resolutions across it need a record (or Welch segment) "
                    f"of at least {MIN_POINTS_PER_PEAK / width:.3g} s. Peak errors are not reported.")
        elif width is not None and width < 2.0 * spacing:
            resolved = False
            note = (f"peak not resolved: the measured frequencies are {spacing:.3g} Hz apart, but the "
                    f"{model_name} peak at {pk.frequency:.2f} Hz is {width:.3g} Hz wide (half power); the peak "
                    f"needs frequencies at most {width / 2:.3g} Hz apart. Peak errors are not reported.")
        if not resolved:
            pm = None
    return StiffnessComparison(
        peak_resolved=resolved, note=note,
        model=model_name, static_stiffness=float(model_static),
        static_error=float(_relative(model_static, measured_static)),
        peak_frequency=None if pk is None else pk.frequency,
        peak_frequency_error=None if pk is None or pm is None else _relative(pk.frequency, pm.frequency),
        peak_magnitude=None if pk is None else pk.magnitude,
        peak_magnitude_error=None if pk is None or pm is None else _relative(pk.magnitude, pm.magnitude),
        rms_magnitude_error=rms)


def measured_static_stiffness(frequencies, stiffness, below_hz: float = None) -> float:
    """The measurement's quasi-static stiffness: |K| extrapolated to 0 Hz by a polynomial in
    f^2 (a spring's K_p and K_t are even in f below the first resonance: k (1 + a f^2 + b f^4)) over
    the points below ``below_hz`` (default: 40 % of the first peak's frequency, or the lowest
    20 % of the band when there is no peak)."""
    f = np.asarray(frequencies, dtype=float)
    k = np.abs(np.asarray(stiffness))
    if below_hz is None:
        peak = find_peak(f, k)
        below_hz = 0.4 * peak.frequency if peak is not None else f.min() + 0.2 * (f.max() - f.min())
    sel = f <= below_hz
    if sel.sum() < 3:
        return float(np.mean(k[np.argsort(f)[:3]]))
    coeffs = np.polyfit(f[sel] ** 2, k[sel], 2 if sel.sum() >= 6 else 1)
    return float(coeffs[-1])
