"""Measured test-bench sweeps: CSV import (columns and units configurable) and K(f) from them
with the same estimator as the simulated sweeps (coilspring.workbench.frf).

A measured sweep file is a CSV of time, displacement of the top seat and force (and optionally
stress or rosette strain columns). The first non-comment line may be a header; columns are
named by header or by 0-based index. See docs/workbench.md for the format.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Sequence, Union

import numpy as np

from coilspring.workbench import frf
from coilspring.errors import InvalidParameterError

#: Unit name -> factor to SI, per quantity.
UNITS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "displacement": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "force": {"N": 1.0, "kN": 1e3},
    "stress": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6},
    "strain": {"1": 1.0, "ue": 1e-6},
}
#: Fewest samples a measured record may have.
MIN_SAMPLES = 64
#: Estimation methods for measured records (see estimate_stiffness).
METHODS = ("welch", "spectral-ratio", "demodulation")

Column = Union[str, int]


@dataclass
class MeasuredSweep:
    """A measured record in SI units: t [s], displacement [m], force [N], and named extra
    signals (stress [Pa]) sampled at the same times."""

    t: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    stress: Dict[str, np.ndarray] = field(default_factory=dict)
    source: str = ""

    @property
    def frequency_range(self):
        """(lowest, highest) frequency the record resolves: 1 / duration, Nyquist."""
        duration = self.t[-1] - self.t[0]
        return 1.0 / duration, 0.5 * (len(self.t) - 1) / duration


def unit_factor(quantity: str, unit: str) -> float:
    table = UNITS[quantity]
    if unit not in table:
        raise InvalidParameterError(f"{quantity}_unit: unknown unit {unit!r}; allowed: {', '.join(table)}")
    return table[unit]


def _read_table(path: Path, delimiter: str):
    try:
        text = path.read_text()
    except OSError as err:
        raise InvalidParameterError(f"file: cannot read {path}: {err.strerror}") from None
    lines = [(n + 1, line) for n, line in enumerate(text.splitlines())
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InvalidParameterError(f"file: {path} holds no data")
    rows = list(csv.reader([line for _, line in lines], delimiter=delimiter))
    header = None
    try:
        [float(v) for v in rows[0] if v.strip()]
    except ValueError:
        header = [h.strip() for h in rows[0]]
        rows, lines = rows[1:], lines[1:]
    return header, rows, [n for n, _ in lines]


def _column_index(name: str, column: Column, header, width: int) -> int:
    if isinstance(column, int) or (isinstance(column, str) and column.isdigit()):
        i = int(column)
        if not 0 <= i < width:
            raise InvalidParameterError(f"{name}_column: index {i} is outside the file's {width} columns")
        return i
    if header is None:
        raise InvalidParameterError(f"{name}_column: the file has no header; give a column index (0-based)")
    if column not in header:
        raise InvalidParameterError(f"{name}_column: no column {column!r}; the header has {', '.join(header)}")
    return header.index(column)


def _column(path, name, index, rows, line_numbers) -> np.ndarray:
    values = np.empty(len(rows))
    for k, row in enumerate(rows):
        try:
            values[k] = float(row[index]) if index < len(row) and row[index].strip() else np.nan
        except ValueError:
            raise InvalidParameterError(
                f"{name}: line {line_numbers[k]} of {path.name}: {row[index]!r} is not a number") from None
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InvalidParameterError(
            f"{name}: {bad.size} missing or non-finite value(s) (NaN) in {path.name}, first on line {line_numbers[bad[0]]}")
    return values


def load_sweep_csv(path, time_column: Column = "time", displacement_column: Column = "displacement",
                   force_column: Column = "force", time_unit: str = "s", displacement_unit: str = "m",
                   force_unit: str = "N", stress_columns: Sequence[Column] = (), stress_unit: str = "MPa",
                   delimiter: str = ",", min_samples: int = MIN_SAMPLES) -> MeasuredSweep:
    """Reads a measured sweep; rejects NaNs, non-monotonic time and too few samples, naming
    the column and the line."""
    path = Path(path)
    scales = (unit_factor("time", time_unit), unit_factor("displacement", displacement_unit),
              unit_factor("force", force_unit), unit_factor("stress", stress_unit))
    header, rows, line_numbers = _read_table(path, delimiter)
    if len(rows) < min_samples:
        raise InvalidParameterError(
            f"file: {path.name} holds {len(rows)} samples; at least {min_samples} are needed")
    width = max(len(r) for r in rows)
    signals = {}
    for name, column, scale in (("time", time_column, scales[0]),
                                ("displacement", displacement_column, scales[1]),
                                ("force", force_column, scales[2])):
        signals[name] = scale * _column(path, name, _column_index(name, column, header, width), rows, line_numbers)
    stress = {}
    for column in stress_columns:
        i = _column_index("stress", column, header, width)
        label = header[i] if header else f"column {i}"
        stress[label] = scales[3] * _column(path, f"stress {label}", i, rows, line_numbers)
    t = signals["time"]
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        raise InvalidParameterError(
            f"time: must increase strictly; line {line_numbers[bad[0] + 1]} of {path.name} "
            f"(t = {t[bad[0] + 1]:.9g} s) is not after the line before (t = {t[bad[0]]:.9g} s)")
    return MeasuredSweep(t=t, displacement=signals["displacement"], force=signals["force"],
                         stress=stress, source=str(path))


def save_sweep_csv(path, sweep: MeasuredSweep, displacement_unit: str = "m", force_unit: str = "N"):
    """Writes a sweep in the format load_sweep_csv reads by default (header time,displacement,force)."""
    sx, sf = unit_factor("displacement", displacement_unit), unit_factor("force", force_unit)
    data = np.column_stack([sweep.t, sweep.displacement / sx, sweep.force / sf]
                           + [v / 1e6 for v in sweep.stress.values()])
    header = ",".join(["time", "displacement", "force", *sweep.stress])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")


def sweep_frequency_from_signal(t: np.ndarray, x: np.ndarray, degree: int = 7) -> np.ndarray:
    """Instantaneous frequency of a measured sine sweep from its own phase (Hilbert transform,
    unwrapped, smoothed by a least-squares polynomial): what the lock-in needs when the
    bench's sweep law is not known."""
    from scipy.signal import hilbert

    phase = np.unwrap(np.angle(hilbert(x - np.mean(x))))
    poly = np.polynomial.Polynomial.fit(t, phase, degree)
    fi = poly.deriv()(t) / (2 * np.pi)
    if np.any(fi <= 0):
        raise InvalidParameterError(
            "method: the displacement is not a recognisable sine sweep (its phase does not advance "
            "steadily); use method 'welch' or 'spectral-ratio'")
    return fi


def excited_band(t, x, threshold: float = 0.1):
    """(f_lo, f_hi): the band where the displacement's power spectral density is at least
    ``threshold`` of its peak; outside it F / x is noise (or leakage) over nothing."""
    from scipy.signal import welch

    t = np.asarray(t, dtype=float)
    fs = frf.uniform_sample_rate(t)
    f, p = welch(np.asarray(x, dtype=float), fs=fs, nperseg=max(16, len(t) // 8))
    strong = f[(p >= threshold * p.max()) & (f > 0)]
    if strong.size == 0:
        raise InvalidParameterError("displacement: no excited band found (the signal is constant)")
    return float(strong.min()), float(strong.max())


def estimate_stiffness(t, displacement, signal, frequencies=None, method: str = "spectral-ratio",
                       segment_duration: Optional[float] = None, overlap: float = 0.75,
                       window="hann", cycles: int = 8) -> frf.FrfEstimate:
    """K(f) (or any signal per unit displacement) of a measured record.

    spectral-ratio (default): the whole record's spectra ratio (exact for a linear spring at
    any sweep rate), with the ordinary coherence of Welch segments (a quarter of the record,
    75 % overlap) as its quality measure. welch: H1 averaged over segments of a quarter of
    the record by default, Hann, 75 % overlap: for random or repeated excitation; on a sine
    sweep through a lightly damped resonance it is biased by leakage (8.8 % at the chain's
    first mode with damping ratio 0.005, 5 s segments of a 20 s sweep; 0.14 % for the ratio;
    docs/workbench.md). demodulation: lock-in at the sweep frequency read from the
    displacement's own phase (slow sweeps only: see coilspring.workbench.frf).
    """
    if method not in METHODS:
        raise InvalidParameterError(f"method: unknown method {method!r}; allowed: {', '.join(METHODS)}")
    t, x, s = frf.check_signals(t, displacement, signal, min_samples=MIN_SAMPLES)
    if method == "welch":
        if segment_duration is None:
            segment_duration = 0.25 * len(t) * float(np.median(np.diff(t)))
        return frf.welch_stiffness(t, x, s, segment_duration, overlap=overlap, window=window,
                                   frequencies=frequencies)
    if method == "spectral-ratio":
        est = frf.spectral_ratio_stiffness(t, x, s, frequencies)
        # The ratio has no averages of its own; the coherence of Welch segments (a quarter of
        # the record, 75 % overlap) tells where the record is linear and above the noise.
        seg = 0.25 * len(t) * float(np.median(np.diff(t)))
        welch = frf.welch_stiffness(t, x, s, seg, overlap=0.75, window=window)
        est.coherence = np.interp(est.frequencies, welch.frequencies, welch.coherence)
        return est
    fi = sweep_frequency_from_signal(t, x)
    if frequencies is None:
        frequencies = np.linspace(fi.min(), fi.max(), 200)
    return frf.demodulated_stiffness(t, x, s, fi, frequencies, cycles=cycles)


def measured_stiffness(sweep: MeasuredSweep, frequencies=None, **options) -> frf.FrfEstimate:
    """K(f) = F / x of a measured sweep; options as estimate_stiffness."""
    return estimate_stiffness(sweep.t, sweep.displacement, sweep.force, frequencies, **options)


def measured_stress_amplitude(sweep: MeasuredSweep, frequencies=None, **options) -> Dict[str, frf.FrfEstimate]:
    """Stress per unit displacement [Pa/m], one estimate per stress column."""
    return {name: estimate_stiffness(sweep.t, sweep.displacement, values, frequencies, **options)
            for name, values in sweep.stress.items()}
