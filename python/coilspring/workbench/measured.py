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


def _data_lines(f, numbers: list):
    """The file's data lines (not blank, not '#' comments), streamed; ``numbers[0]`` is the
    1-based line number of the line last yielded."""
    for n, line in enumerate(f, start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            numbers[0] = n
            yield line


def _check_delimiter(delimiter) -> str:
    if not isinstance(delimiter, str) or len(delimiter) != 1 or delimiter in "\r\n\"" or delimiter.isalnum():
        raise InvalidParameterError(f"delimiter: must be one character other than a letter, digit, quote or "
                                    f"line break, got {delimiter!r}")
    return delimiter


def _open_text(path: Path):
    if path.is_dir():
        raise InvalidParameterError(f"file: {str(path)!r} is a directory, not a CSV file")
    try:
        return open(path, newline="", encoding="utf-8", errors="strict")
    except OSError as err:
        raise InvalidParameterError(f"file: cannot read {path}: {err.strerror}") from None


def _read_columns(path: Path, delimiter: str, wanted):
    """Streams the CSV and keeps only the columns asked for, as float64 (8 bytes a value, so a
    file of a few hundred MB needs about its own size in memory, not 17 times it: issue 20).

    wanted: [(label, column, option)]; column is a header name or a 0-based index, option names
    it in errors. Returns (header, {label: values}, {label: column index}). Non-numbers raise at once, naming the
    line; empty or non-finite values are NaN here and reported by the caller."""
    from array import array

    _check_delimiter(delimiter)
    numbers = [0]
    try:
        f = _open_text(path)
        with f:
            reader = csv.reader(_data_lines(f, numbers), delimiter=delimiter)
            first = next(reader, None)
            if first is None:
                raise InvalidParameterError(f"file: {path} holds no data")
            header = None
            try:
                [float(v) for v in first if v.strip()]
            except ValueError:
                header = [h.strip() for h in first]
            width = len(first)
            indices = [(label, _column_index(option, column, header, width)) for label, column, option in wanted]
            _require_memory(path, len(indices), width)
            values = {label: array("d") for label, _ in indices}
            rows = [first] if header is None else []
            for row in _chain(rows, reader):
                for label, i in indices:
                    text = row[i] if i < len(row) else ""
                    if not text.strip():
                        values[label].append(np.nan)
                        continue
                    try:
                        values[label].append(float(text))
                    except ValueError:
                        raise InvalidParameterError(
                            f"{label}: line {numbers[0]} of {path.name}: {text!r} is not a number") from None
    except UnicodeDecodeError as err:
        raise InvalidParameterError(f"file: {path.name} is not UTF-8 text (line {numbers[0] + 1}: {err.reason})") from None
    except csv.Error as err:
        raise InvalidParameterError(f"file: line {numbers[0]} of {path.name} is not valid CSV ({err})") from None
    return header, {label: np.frombuffer(v, dtype=float) if len(v) else np.empty(0) for label, v in values.items()}, \
        dict(indices)


def _chain(first_rows, reader):
    yield from first_rows
    yield from reader


def _require_memory(path: Path, kept: int, width: int) -> None:
    """Refuses a file whose kept columns would not fit in memory (estimate: at least 2 bytes of
    text per value, 8 bytes of float each, twice for the unit scaling)."""
    from coilspring import _core

    size = path.stat().st_size
    _core.require_memory("measured", 16.0 * size / 2.0 * kept / max(width, 1),
                         f"reading {path.name} ({size / 2**20:.0f} MiB)",
                         "split the record or resample it to a lower rate")


def _line_of_row(path: Path, row: int, has_header: bool) -> int:
    """The 1-based line number of data row ``row`` (0-based, after the header): found again by
    re-reading, so that the reader need not keep a line number per sample."""
    numbers = [0]
    with open(path, newline="", encoding="utf-8") as f:
        for k, _ in enumerate(_data_lines(f, numbers)):
            if k == row + (1 if has_header else 0):
                return numbers[0]
    return numbers[0]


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


def _check_finite(path, name, values, has_header) -> np.ndarray:
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InvalidParameterError(
            f"{name}: {bad.size} missing or non-finite value(s) (NaN) in {path.name}, "
            f"first on line {_line_of_row(path, int(bad[0]), has_header)}")
    return values


def read_csv_columns(path, wanted, delimiter: str = ",", min_samples: int = 1):
    """Float columns of a CSV file, streamed; NaN, empty and non-numeric values are rejected
    naming the line. wanted: [(label, column, option name for errors)]. Returns
    ({label: values}, header or None, {label: column index}). Used for measured sweeps and
    rosette strain files."""
    path = Path(path)
    header, values, indices = _read_columns(path, delimiter, wanted)
    count = len(next(iter(values.values()))) if values else 0
    if count < min_samples:
        raise InvalidParameterError(f"file: {path.name} holds {count} samples; at least {min_samples} are needed")
    return {name: _check_finite(path, name, v, header is not None) for name, v in values.items()}, header, indices


def load_sweep_csv(path, time_column: Column = "time", displacement_column: Column = "displacement",
                   force_column: Column = "force", time_unit: str = "s", displacement_unit: str = "m",
                   force_unit: str = "N", stress_columns: Sequence[Column] = (), stress_unit: str = "MPa",
                   delimiter: str = ",", min_samples: int = MIN_SAMPLES) -> MeasuredSweep:
    """Reads a measured sweep; rejects NaNs, non-monotonic time and too few samples, naming
    the column and the line."""
    path = Path(path)
    scales = (unit_factor("time", time_unit), unit_factor("displacement", displacement_unit),
              unit_factor("force", force_unit), unit_factor("stress", stress_unit))
    stress_columns = list(stress_columns)
    wanted = [("time", time_column, "time"), ("displacement", displacement_column, "displacement"),
              ("force", force_column, "force")] + [(f"stress {k}", c, "stress") for k, c in enumerate(stress_columns)]
    values, header, indices = read_csv_columns(path, wanted, delimiter, min_samples)
    signals = {name: scale * values[name] for name, scale in zip(("time", "displacement", "force"), scales[:3])}
    stress = {}
    for k in range(len(stress_columns)):
        i = indices[f"stress {k}"]
        stress[header[i] if header else f"column {i}"] = scales[3] * values[f"stress {k}"]
    t = signals["time"]
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        raise InvalidParameterError(
            f"time: must increase strictly; line {_line_of_row(path, int(bad[0]) + 1, header is not None)} of {path.name} "
            f"(t = {t[bad[0] + 1]:.9g} s) is not after the line before (t = {t[bad[0]]:.9g} s)")
    return MeasuredSweep(t=t, displacement=signals["displacement"], force=signals["force"],
                         stress=stress, source=str(path))


def save_sweep_csv(path, sweep: MeasuredSweep, displacement_unit: str = "m", force_unit: str = "N"):
    """Writes a sweep in the format load_sweep_csv reads by default (header time,displacement,force)."""
    sx, sf = unit_factor("displacement", displacement_unit), unit_factor("force", force_unit)
    data = np.column_stack([sweep.t, sweep.displacement / sx, sweep.force / sf]
                           + [v / 1e6 for v in sweep.stress.values()])
    header = ",".join(["time", "displacement", "force", *sweep.stress])
    from coilspring.spec import atomic_path

    with atomic_path(path) as tmp:  # temp + rename (issue 20)
        np.savetxt(tmp, data, delimiter=",", header=header, comments="", fmt="%.10g")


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
