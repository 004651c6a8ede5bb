"""Vertical track irregularity: named spectra, short-wave rail roughness, synthesis, CSV profiles.

Spectra are one-sided PSDs S(Omega) [m^2/(rad/m)] of the vertical profile over the spatial
circular frequency Omega = 2 pi / lambda [rad/m] (docs/ride.md cites each formula):

- German high-speed track, low and high interference (ORE B176 origin; constants as in Guo,
  Xia, De Roeck, Liu, Comput. Struct. 112-113 (2012) 205-216):
  S_v = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2)), valid lambda >= 1 m.
- FRA classes 1-6 (FRA, "Statistical Representations of Track Geometry", 1980):
  S_v = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)), k = 0.25, A_v in cm^2 rad/m,
  valid 1.524 m <= lambda <= 304.8 m.
- Short-wave rail roughness below the long-wave spectra's range, Sato's form
  S_r = A_r / Omega^3 (A_r = 4.15e-8 m^2 (rad/m)^2 by default, an input), so that wavelengths
  down to ~0.05 m (the spring's internal modes at speed) are excited.

A profile is synthesised as z(x) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k x + phi_k) with
phases from a seeded generator (reproducible), on the FFT grid Omega_k = 2 pi k / L.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from coilspring.errors import InvalidParameterError

# German spectra: Omega_c, Omega_r [rad/m]; A_v [m rad] (low, high interference).
GERMAN = {"omega_c": 0.8246, "omega_r": 0.0206, "A_v": {"german-low": 4.032e-7, "german-high": 1.080e-6},
          "wavelength_min": 1.0}
# FRA classes: Omega_c [rad/m], k, A_v [cm^2 rad/m] per class 1..6.
FRA = {"omega_c": 0.8245, "k": 0.25, "A_v": (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339),
       "wavelength_min": 1.524, "wavelength_max": 304.8}
SPECTRUM_NAMES = ("german-low", "german-high", *(f"fra-{c}" for c in range(1, 7)), "none")


@dataclass(frozen=True)
class Roughness:
    """Short-wave rail roughness S_r = amplitude / Omega^3 [m^2/(rad/m)] for
    wavelength_min <= lambda <= wavelength_max (amplitude 0 switches it off)."""

    amplitude: float = 4.15e-8
    wavelength_min: float = 0.05
    wavelength_max: float = 1.0

    def __post_init__(self):
        if not (np.isfinite(self.amplitude) and self.amplitude >= 0):
            raise InvalidParameterError(f"track.roughness.amplitude: must be >= 0, got {self.amplitude}")
        if not (0 < self.wavelength_min < self.wavelength_max):
            raise InvalidParameterError("track.roughness: need 0 < wavelength_min < wavelength_max, got "
                                        f"{self.wavelength_min}, {self.wavelength_max}")


@dataclass(frozen=True)
class TrackSpec:
    """A synthetic track: long-wave spectrum by name (SPECTRUM_NAMES) over
    [long_wavelength_min, wavelength_max], plus the roughness; generated from `seed`."""

    spectrum: str = "german-low"
    roughness: Roughness = field(default_factory=Roughness)
    wavelength_max: float = 100.0
    long_wavelength_min: Optional[float] = None   # None: the spectrum's own lower validity limit
    seed: int = 1

    def __post_init__(self):
        if self.spectrum not in SPECTRUM_NAMES:
            raise InvalidParameterError(f"--track: unknown spectrum {self.spectrum!r}; allowed: "
                                        f"{', '.join(SPECTRUM_NAMES)} or a profile .csv")
        if not self.wavelength_max > 0:
            raise InvalidParameterError(f"track.wavelength_max: must be > 0 m, got {self.wavelength_max}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InvalidParameterError(f"--seed: must be an integer >= 0, got {self.seed!r}")

    @property
    def long_min(self) -> float:
        if self.long_wavelength_min is not None:
            return float(self.long_wavelength_min)
        return FRA["wavelength_min"] if self.spectrum.startswith("fra") else GERMAN["wavelength_min"]

    @property
    def wavelength_min(self) -> float:
        return self.roughness.wavelength_min if self.roughness.amplitude > 0 else self.long_min

    def psd(self, omega) -> np.ndarray:
        """One-sided S(Omega) [m^2/(rad/m)]: long-wave spectrum + roughness, each in its band."""
        w = np.asarray(omega, dtype=float)
        out = np.zeros_like(w)
        lam = np.divide(2 * np.pi, w, out=np.full_like(w, np.inf), where=w > 0)
        band = (lam >= self.long_min) & (lam <= self.wavelength_max)
        out[band] += long_wave_psd(self.spectrum, w[band])
        r = self.roughness
        rb = (lam >= r.wavelength_min) & (lam <= min(r.wavelength_max, self.wavelength_max)) & (lam < self.long_min)
        out[rb] += r.amplitude / w[rb] ** 3
        return out

    def time_psd(self, f, speed: float) -> np.ndarray:
        """One-sided PSD of z(t) = z(v t) [m^2/Hz]: S_t(f) = S(2 pi f / v) 2 pi / v."""
        f = np.asarray(f, dtype=float)
        return self.psd(2 * np.pi * f / speed) * 2 * np.pi / speed


def long_wave_psd(name: str, omega) -> np.ndarray:
    w = np.asarray(omega, dtype=float)
    if name == "none":
        return np.zeros_like(w)
    if name.startswith("german"):
        c, r, A = GERMAN["omega_c"], GERMAN["omega_r"], GERMAN["A_v"][name]
        return A * c ** 2 / ((w ** 2 + r ** 2) * (w ** 2 + c ** 2))
    cls = int(name.split("-")[1])
    c, k, A = FRA["omega_c"], FRA["k"], FRA["A_v"][cls - 1] * 1e-4  # cm^2 -> m^2
    return k * A * c ** 2 / (w ** 2 * (w ** 2 + c ** 2))


@dataclass
class TrackProfile:
    """A vertical profile z(x) on a uniform grid (x from 0, step dx) [m], and where it came from."""

    x: np.ndarray
    z: np.ndarray
    source: str
    spec: Optional[TrackSpec] = None
    omega: Optional[np.ndarray] = None       # synthesis lines [rad/m] (synthetic profiles)
    line_power: Optional[np.ndarray] = None  # variance of each line, S(Omega_k) dOmega [m^2]

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def length(self) -> float:
        return float(self.x[-1])

    def at(self, position) -> np.ndarray:
        """z at positions [m] (linear interpolation on the fine grid)."""
        p = np.asarray(position, dtype=float)
        if np.any(p < self.x[0]) or np.any(p > self.x[-1]):
            raise InvalidParameterError(f"track: the ride needs the profile from {p.min():.3f} to {p.max():.3f} m; "
                                        f"it covers {self.x[0]:.3f} to {self.x[-1]:.3f} m")
        return np.interp(p, self.x, self.z)


def synthesize(spec: TrackSpec, length: float, dx: Optional[float] = None) -> TrackProfile:
    """A profile of `length` metres from the spectrum, phases from spec.seed (reproducible).
    dx: grid step (default: an eighth of the shortest wavelength)."""
    if not (np.isfinite(length) and length > 0):
        raise InvalidParameterError(f"track length: must be > 0 m, got {length}")
    dx = spec.wavelength_min / 8.0 if dx is None else float(dx)
    if not (dx > 0 and dx <= spec.wavelength_min / 2):
        raise InvalidParameterError(f"dx: must be in (0, {spec.wavelength_min / 2}] m (two points per shortest "
                                    f"wavelength), got {dx}")
    n = int(np.ceil(length / dx)) + 1
    n += n % 2
    L = n * dx   # period of the synthesis
    omega = 2 * np.pi * np.fft.rfftfreq(n, dx)
    d_omega = 2 * np.pi / L
    power = spec.psd(omega) * d_omega
    phase = np.random.default_rng(spec.seed).random(omega.size) * 2 * np.pi
    # z_j = sum_k sqrt(2 P_k) cos(Omega_k x_j + phi_k) = irfft of n/2 sqrt(2 P_k) e^{i phi_k}
    Z = 0.5 * n * np.sqrt(2 * power) * np.exp(1j * phase)
    z = np.fft.irfft(Z, n)
    x = np.arange(n) * dx
    return TrackProfile(x=x, z=z, source=f"synthetic {spec.spectrum}, seed {spec.seed}", spec=spec, omega=omega,
                        line_power=power)


def load_profile_csv(path, x_column="x", z_column="z", unit: str = "m") -> TrackProfile:
    """A measured profile: CSV with a header, position and vertical irregularity columns
    (names or 0-based indices); positions increasing; resampled to a uniform grid."""
    path = Path(path)
    if not path.is_file():
        raise InvalidParameterError(f"--track: no such file {str(path)!r}")
    scale = {"m": 1.0, "mm": 1e-3, "um": 1e-6}.get(unit)
    if scale is None:
        raise InvalidParameterError(f"unit: must be m, mm or um, got {unit!r}")
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except ValueError as err:
        raise InvalidParameterError(f"--track: {path.name} is not a numeric CSV with a header: {err}") from None
    names = data.dtype.names or ()

    def column(c):
        if isinstance(c, int) or (isinstance(c, str) and c.isdigit()):
            i = int(c)
            if not 0 <= i < len(names):
                raise InvalidParameterError(f"--track: column index {i} out of range (0..{len(names) - 1})")
            return np.asarray(data[names[i]], dtype=float)
        if c not in names:
            raise InvalidParameterError(f"--track: no column {c!r} in {path.name}; columns: {', '.join(names)}")
        return np.asarray(data[c], dtype=float)

    x, z = column(x_column), column(z_column) * scale
    ok = np.isfinite(x) & np.isfinite(z)
    x, z = x[ok], z[ok]
    if x.size < 4 or np.any(np.diff(x) <= 0):
        raise InvalidParameterError(f"--track: {path.name} needs >= 4 rows with increasing positions")
    dx = float(np.median(np.diff(x)))
    grid = x[0] + np.arange(int(np.floor((x[-1] - x[0]) / dx)) + 1) * dx
    return TrackProfile(x=grid - x[0], z=np.interp(grid, x, z), source=f"measured {path.name}")


__all__ = ["TrackSpec", "Roughness", "TrackProfile", "SPECTRUM_NAMES", "long_wave_psd", "synthesize",
           "load_profile_csv", "GERMAN", "FRA"]
