"""Dynamic stiffness K(f) = F(f) / x(f) from sampled time signals: the ONE estimator used for
simulated sweeps and for measured test-bench sweeps alike.

Three methods:

- :func:`demodulated_stiffness` (lock-in): amplitude and phase of displacement and force at the
  instantaneous sweep frequency, over a Hann window of ``cycles`` periods of the sweep's own
  phase centred on the moment each requested frequency is passed. Best for sine sweeps, whose
  energy sits at one frequency at a time; works for linear, log and stepped sweeps.
- :func:`welch_stiffness` (H1): averaged cross and auto spectra over windowed, overlapping
  segments, H1 = P_xF / P_xx, with the ordinary coherence |P_xF|^2 / (P_xx P_FF). Needs
  uniform sampling; suits broadband and noisy (measured) excitation.
- :func:`spectral_ratio_stiffness`: the ratio of the whole record's spectra (Welch with one
  Tukey-tapered segment). Exact for a linear system at any sweep rate when the record starts
  from rest; the choice for fast simulated sweeps of lightly damped springs.

Sweep-rate bias of the demodulation: the response lags a sweep by its group delay, so the
lock-in sees a slightly earlier frequency. Measured on a single-DOF system (tests/test_frf.py)
the peak error is about 0.15 r / (zeta f_n)^2 for a sweep rate r [Hz/s]: 1 % needs
r < 0.07 (zeta f_n)^2, i.e. about 0.007 Hz/s at the paper spring's 65 Hz with loss factor
0.01. Use the spectral ratio when the sweep is faster than that.

Both reject NaNs, non-monotonic time, mismatched lengths and too few samples with
:class:`coilspring.InvalidParameterError` naming the parameter. See docs/workbench.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Union

import numpy as np

from coilspring.errors import InvalidParameterError

#: Fewest samples any estimate accepts.
MIN_SAMPLES = 16
#: Fewest sweep cycles a demodulation window may shrink to near the ends of a record.
MIN_CYCLES = 2


@dataclass
class FrfEstimate:
    """An estimated complex stiffness K(f) [N/m] at ``frequencies`` [Hz].

    coherence: ordinary coherence per frequency (Welch) or None (demodulation).
    method: "demodulation" or "welch-h1". averages: number of Welch segments averaged
    (None for demodulation). cycles: demodulation window length actually used per
    frequency in sweep cycles (None for Welch).
    """

    frequencies: np.ndarray
    stiffness: np.ndarray
    coherence: Optional[np.ndarray]
    method: str
    averages: Optional[int] = None
    cycles: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.stiffness)

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.angle(self.stiffness))


# --------------------------------------------------------------------------- input checks

def _as_signal(name: str, values) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name}: must be a 1-D array of numbers") from None
    if a.ndim != 1:
        raise InvalidParameterError(f"{name}: must be a 1-D array, got shape {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise InvalidParameterError(
            f"{name}: holds {bad.size} non-finite value(s) (NaN or inf), first at sample {bad[0]}")
    return a


def check_signals(t, displacement, force, min_samples: int = MIN_SAMPLES):
    """Validated float arrays (t, x, F): finite, same length, time strictly increasing."""
    t = _as_signal("t", t)
    x = _as_signal("displacement", displacement)
    f = _as_signal("force", force)
    if not (len(t) == len(x) == len(f)):
        raise InvalidParameterError(
            f"displacement, force: must have one sample per time sample; got t {len(t)}, "
            f"displacement {len(x)}, force {len(f)}")
    if len(t) < min_samples:
        raise InvalidParameterError(f"t: too few samples ({len(t)}); at least {min_samples} are needed")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = bad[0] + 1
        raise InvalidParameterError(
            f"t: time must increase strictly; sample {i} (t = {t[i]:.9g} s) is not after "
            f"sample {i - 1} (t = {t[i - 1]:.9g} s)")
    return t, x, f


def _instantaneous_frequency(inst_frequency, t: np.ndarray) -> np.ndarray:
    if callable(inst_frequency):
        fi = np.broadcast_to(np.asarray(inst_frequency(t), dtype=float), t.shape).copy()
    else:
        fi = _as_signal("inst_frequency", inst_frequency)
        if fi.shape != t.shape:
            raise InvalidParameterError(
                f"inst_frequency: must be a callable f(t) or one value per time sample; "
                f"got {fi.size} values for {t.size} samples")
    if not np.all(np.isfinite(fi)) or np.any(fi <= 0):
        raise InvalidParameterError("inst_frequency: must be finite and > 0 Hz at every sample")
    d = np.diff(fi)
    if np.any(d < 0) and np.any(d > 0):
        raise InvalidParameterError("inst_frequency: must be monotonic (a sweep up or down, or stepped)")
    return fi


def _requested(frequencies, lo: float, hi: float, name: str = "frequencies") -> np.ndarray:
    freqs = _as_signal(name, np.atleast_1d(frequencies))
    if freqs.size == 0:
        raise InvalidParameterError(f"{name}: give at least one frequency")
    out = freqs[(freqs < lo * (1 - 1e-9)) | (freqs > hi * (1 + 1e-9))]
    if out.size:
        raise InvalidParameterError(
            f"{name}: {out[0]:g} Hz is outside the range the signal covers, {lo:g} to {hi:g} Hz")
    return freqs


# --------------------------------------------------------------------------- demodulation

def _trapezoid_weights(t: np.ndarray) -> np.ndarray:
    w = np.empty_like(t)
    w[1:-1] = 0.5 * (t[2:] - t[:-2])
    w[0] = 0.5 * (t[1] - t[0])
    w[-1] = 0.5 * (t[-1] - t[-2])
    return w


def _crossing_time(t: np.ndarray, fi: np.ndarray, f: float) -> float:
    """When the sweep passes f; the middle of a plateau at f for stepped sines."""
    if fi[-1] < fi[0]:  # sweep down: mirror it
        fi = fi[::-1]
        t = t[::-1]
    lo = np.searchsorted(fi, f, side="left")
    hi = np.searchsorted(fi, f, side="right") - 1
    if lo <= hi:  # samples exactly at f: centre of that stretch
        return 0.5 * (t[lo] + t[hi])
    lo = min(max(lo, 1), len(fi) - 1)
    frac = (f - fi[lo - 1]) / (fi[lo] - fi[lo - 1])
    return t[lo - 1] + frac * (t[lo] - t[lo - 1])


def demodulated_stiffness(t, displacement, force, inst_frequency: Union[Callable, np.ndarray],
                          frequencies, cycles: int = 8) -> FrfEstimate:
    """K(f) of a sine sweep by lock-in demodulation at the instantaneous sweep frequency.

    inst_frequency: the sweep's frequency in Hz, a callable f(t) or one value per sample
    (monotonic, > 0). The reference phase is its integral, so the lock-in follows the sweep
    inside each window. For each requested frequency the window spans ``cycles`` (whole) sweep
    periods centred on the moment that frequency is passed; near the record ends it shrinks
    symmetrically to no fewer than 2 whole cycles, and then slides inwards. The local mean (a
    preload, a static force) is removed before demodulating. The estimate assumes a
    quasi-stationary response: the sweep must be slow against the resonances' bandwidth.
    """
    t, x, F = check_signals(t, displacement, force)
    fi = _instantaneous_frequency(inst_frequency, t)
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < MIN_CYCLES:
        raise InvalidParameterError(f"cycles: must be a whole number >= {MIN_CYCLES}, got {cycles!r}")
    freqs = _requested(frequencies, float(fi.min()), float(fi.max()))

    # Sweep phase in cycles (up to a constant, which cancels in F / x).
    phase = np.concatenate(([0.0], np.cumsum(0.5 * (fi[1:] + fi[:-1]) * np.diff(t))))
    if phase[-1] < MIN_CYCLES:
        raise InvalidParameterError(
            f"t: the record holds only {phase[-1]:.3g} sweep cycles; at least {MIN_CYCLES} are needed")
    # Integrate over phase, not time: then Hann x integer cycles cancels the mean and the
    # 2f image exactly even while the frequency changes inside the window.
    dt_weights = _trapezoid_weights(phase)
    ref = np.exp(-2j * np.pi * phase)

    stiffness = np.empty(freqs.size, dtype=complex)
    used = np.empty(freqs.size)
    for k, f in enumerate(freqs):
        centre = np.interp(_crossing_time(t, fi, f), t, phase)
        # Whole cycles only: Hann over n >= 2 whole cycles rejects the mean and the 2f image.
        n = np.floor(min(cycles, 2 * (centre - phase[0]), 2 * (phase[-1] - centre)) + 1e-9)
        if n < MIN_CYCLES:  # too close to an end: keep 2 cycles, slide inwards
            n = MIN_CYCLES
            centre = min(max(centre, phase[0] + 1.0), phase[-1] - 1.0)
        half = 0.5 * n
        i0, i1 = np.searchsorted(phase, [centre - half, centre + half])
        if i1 - i0 < MIN_SAMPLES:
            raise InvalidParameterError(
                f"t: sampling too coarse to demodulate at {f:g} Hz ({i1 - i0} samples in "
                f"{2 * half:.3g} cycles; at least {MIN_SAMPLES} are needed)")
        sl = slice(i0, i1)
        w = dt_weights[sl] * 0.5 * (1.0 + np.cos(np.pi * (phase[sl] - centre) / half))
        xs = x[sl] - np.sum(w * x[sl]) / np.sum(w)
        Fs = F[sl] - np.sum(w * F[sl]) / np.sum(w)
        X = np.sum(w * xs * ref[sl])
        if abs(X) == 0.0:
            raise InvalidParameterError(f"displacement: no motion at {f:g} Hz; cannot form F / x")
        stiffness[k] = np.sum(w * Fs * ref[sl]) / X
        used[k] = 2 * half
    return FrfEstimate(frequencies=freqs, stiffness=stiffness, coherence=None,
                       method="demodulation", cycles=used)


# --------------------------------------------------------------------------- Welch H1

def uniform_sample_rate(t: np.ndarray, tolerance: float = 1e-3) -> float:
    """The sample rate of a uniformly sampled time vector; InvalidParameterError otherwise."""
    steps = np.diff(t)
    dt = float(np.median(steps))
    worst = float(np.max(np.abs(steps - dt)))
    if worst > tolerance * dt:
        raise InvalidParameterError(
            f"t: Welch estimation needs uniform sampling; time steps vary by {worst / dt:.2%} "
            f"(allowed {tolerance:.2%}); resample the record first")
    return 1.0 / dt


def welch_stiffness(t, displacement, force, segment_duration: float, overlap: float = 0.5,
                    window="hann", frequencies=None) -> FrfEstimate:
    """K(f) = P_xF / P_xx (H1) with coherence, by Welch's averaged, windowed periodograms.

    segment_duration [s] sets the resolution (1 / segment_duration Hz); overlap in [0, 1);
    window any scipy.signal window name (or a (name, parameter) tuple). The mean of each segment is removed. With
    ``frequencies`` the estimate (real and imaginary parts, and coherence) is interpolated
    linearly onto them; otherwise it is returned on the FFT bins above 0 Hz.
    """
    from scipy import signal

    t, x, F = check_signals(t, displacement, force)
    fs = uniform_sample_rate(t)
    try:
        segment_duration = float(segment_duration)
        overlap = float(overlap)
    except (TypeError, ValueError):
        raise InvalidParameterError("segment_duration, overlap: must be numbers") from None
    duration = len(t) / fs
    if not np.isfinite(segment_duration) or segment_duration <= 0 or segment_duration > duration * (1 + 1e-9):
        raise InvalidParameterError(
            f"segment_duration: must be > 0 and at most the record length {duration:.6g} s, got {segment_duration!r}")
    nperseg = min(int(round(segment_duration * fs)), len(t))
    if nperseg < MIN_SAMPLES:
        raise InvalidParameterError(
            f"segment_duration: {segment_duration:g} s holds only {nperseg} samples; at least {MIN_SAMPLES} are needed")
    if not np.isfinite(overlap) or not 0.0 <= overlap < 1.0:
        raise InvalidParameterError(f"overlap: must be in [0, 1), got {overlap!r}")
    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    try:
        win = signal.get_window(window, nperseg)
    except (ValueError, TypeError) as err:
        raise InvalidParameterError(f"window: unknown window {window!r} ({err})") from None

    kw = dict(fs=fs, window=win, nperseg=nperseg, noverlap=noverlap, detrend="constant")
    f_bins, Pxx = signal.welch(x, **kw)
    _, PFF = signal.welch(F, **kw)
    _, PxF = signal.csd(x, F, **kw)  # scipy: conj(X) F, so P_xF / P_xx = F / x
    averages = 1 + (len(t) - nperseg) // (nperseg - noverlap)
    keep = f_bins > 0
    f_bins, Pxx, PFF, PxF = f_bins[keep], Pxx[keep], PFF[keep], PxF[keep]
    if np.max(Pxx) == 0.0:
        raise InvalidParameterError("displacement: the signal is constant; cannot form F / x")
    with np.errstate(divide="ignore", invalid="ignore"):
        H = np.where(Pxx > 0, PxF / Pxx, np.nan)
        coh = np.where((Pxx > 0) & (PFF > 0), np.abs(PxF) ** 2 / (Pxx * PFF), 0.0)
    if frequencies is not None:
        freqs = _requested(frequencies, float(f_bins[0]), float(f_bins[-1]))
        H = np.interp(freqs, f_bins, H.real) + 1j * np.interp(freqs, f_bins, H.imag)
        coh = np.interp(freqs, f_bins, coh)
        f_bins = freqs
    return FrfEstimate(frequencies=f_bins, stiffness=H, coherence=coh, method="welch-h1", averages=averages)


def spectral_ratio_stiffness(t, displacement, force, frequencies=None, taper: float = 0.1) -> FrfEstimate:
    """K(f) = F(f) / x(f) over the whole record, Tukey-tapered (``taper`` = tapered fraction).

    For a linear system started from rest this is exact at any sweep rate, up to the taper's
    effect at the record's ends (keep the requested frequencies inside the swept band). One
    segment: no averaging, so the coherence is 1 by construction and is not reported.
    """
    t, x, F = check_signals(t, displacement, force)
    try:
        taper = float(taper)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"taper: must be a number in [0, 1], got {taper!r}") from None
    if not np.isfinite(taper) or not 0.0 <= taper <= 1.0:
        raise InvalidParameterError(f"taper: must be a number in [0, 1], got {taper!r}")
    duration = len(t) / uniform_sample_rate(t)
    est = welch_stiffness(t, x, F, duration, overlap=0.0, window=("tukey", taper), frequencies=frequencies)
    return FrfEstimate(frequencies=est.frequencies, stiffness=est.stiffness, coherence=None,
                       method="spectral-ratio", averages=1)
