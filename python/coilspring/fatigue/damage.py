"""Fatigue damage of a stress history or a stress PSD (Palmgren-Miner).

Time domain: rainflow cycles (fatpack, ASTM E1049 four-point counting with the residue
counted as half cycles), Goodman equivalent amplitudes, the S-N curve, Miner's sum.
Frequency domain: the cycle-amplitude densities of FLife (Dirlik; Tovo-Benasciutti, its
"method 2") and the Rayleigh narrow-band density, integrated against the same S-N curve with
the same Goodman factor (mean = the static preload stress). docs/fatigue.md.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from scipy import special

from coilspring.errors import InvalidParameterError
from coilspring.fatigue.material import SNCurve

SPECTRAL_METHODS = ("dirlik", "tovo_benasciutti", "narrowband")


@dataclass
class DamageResult:
    """Miner damage of one record and what it means per km (where a distance is known)."""

    method: str
    damage: float              # Miner sum over the record
    duration: float            # record length [s]
    distance: Optional[float]  # record length [m] (None: unknown)
    cycles: float              # counted (or expected) cycles in the record
    mean_stress: float         # the mean used by Goodman [Pa]

    @property
    def damage_per_second(self) -> float:
        return self.damage / self.duration

    @property
    def damage_per_km(self) -> Optional[float]:
        return None if not self.distance else self.damage / (self.distance / 1000.0)

    @property
    def life_km(self) -> Optional[float]:
        d = self.damage_per_km
        return None if d is None else (np.inf if d == 0 else 1.0 / d)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.update(damage_per_second=self.damage_per_second, damage_per_km=self.damage_per_km, life_km=self.life_km)
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}


def _check_history(stress, dt):
    x = np.asarray(stress, dtype=float).ravel()
    if x.size < 3:
        raise InvalidParameterError(f"stress: need at least 3 samples, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise InvalidParameterError("stress: contains non-finite values")
    if not (np.isfinite(dt) and dt > 0):
        raise InvalidParameterError(f"dt: must be > 0 s, got {dt}")
    return x


def rainflow_cycles(stress):
    """(ranges, means, counts) of the rainflow cycles; the residue's half cycles count 0.5."""
    import fatpack

    x = np.asarray(stress, dtype=float)
    if np.ptp(x) == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    reversals, _ = fatpack.find_reversals(x)
    cycles, residue = fatpack.find_rainflow_cycles(reversals)
    cycles = np.asarray(cycles, dtype=float).reshape(-1, 2)
    half = np.column_stack((residue[:-1], residue[1:])) if len(residue) > 1 else np.zeros((0, 2))
    both = np.vstack((cycles, half))
    ranges = np.abs(both[:, 1] - both[:, 0])
    means = 0.5 * (both[:, 0] + both[:, 1])
    counts = np.concatenate((np.ones(len(cycles)), np.full(len(half), 0.5)))
    return ranges, means, counts


def rainflow_damage(stress, dt: float, sn: SNCurve, *, mean: str = "static", static_stress: Optional[float] = None,
                    speed: Optional[float] = None) -> DamageResult:
    """Miner damage of a stress history (one stress measure, Pa, step dt).

    mean: "static" (Goodman with one mean for every cycle: static_stress, default the record's
    mean, i.e. the preload stress) or "cycle" (each rainflow cycle's own mean).
    speed: vehicle speed [m/s] to express the damage per km.
    """
    x = _check_history(stress, dt)
    if mean not in ("static", "cycle"):
        raise InvalidParameterError(f"mean: must be 'static' or 'cycle', got {mean!r}")
    ranges, means, counts = rainflow_cycles(x)
    s_m = float(np.mean(x)) if static_stress is None else float(static_stress)
    factor = sn.goodman_factor(means if mean == "cycle" else s_m)
    n = sn.cycles_to_failure(0.5 * ranges * factor)
    damage = float(np.sum(counts / n))
    T = dt * (x.size - 1)
    return DamageResult("rainflow", damage, T, None if speed is None else speed * T, float(counts.sum()), s_m)


def _spectral_data(f, psd):
    from FLife import SpectralData

    f = np.asarray(f, dtype=float).ravel()
    p = np.asarray(psd, dtype=float).ravel()
    if f.shape != p.shape or f.size < 4:
        raise InvalidParameterError("psd: frequency and PSD arrays must have the same length (>= 4)")
    if np.any(np.diff(f) <= 0) or np.any(p < 0) or not np.all(np.isfinite(p)):
        raise InvalidParameterError("psd: frequencies must increase and the PSD be finite and >= 0")
    if not np.any(p > 0):
        raise InvalidParameterError("psd: is zero everywhere")
    return SpectralData(input={"PSD": p, "f": f})


def amplitude_density(f, psd, method: str):
    """(pdf(s), peak rate [1/s]) of the cycle amplitudes of a Gaussian process with this
    one-sided PSD [Pa^2/Hz]: FLife's Dirlik or Tovo-Benasciutti density, or Rayleigh."""
    from FLife import Dirlik, TovoBenasciutti

    if method not in SPECTRAL_METHODS:
        raise InvalidParameterError(f"method: must be one of {', '.join(SPECTRAL_METHODS)}, got {method!r}")
    sd = _spectral_data(f, psd)
    m0 = sd.moments[0]
    if method == "dirlik":
        return Dirlik(sd).get_PDF, float(sd.m_p), float(m0)
    if method == "tovo_benasciutti":
        tb = TovoBenasciutti(sd)
        return (lambda s: tb.get_PDF(s, method="method 2")), float(sd.nu), float(m0)
    return (lambda s: s / m0 * np.exp(-s ** 2 / (2 * m0))), float(sd.nu), float(m0)


def spectral_damage(f, psd, duration: float, sn: SNCurve, *, method: str = "dirlik", static_stress: float = 0.0,
                    speed: Optional[float] = None) -> DamageResult:
    """Expected Miner damage over `duration` of a stationary Gaussian stress process with the
    one-sided PSD `psd` [Pa^2/Hz] at `f` [Hz] on top of the static stress (Goodman mean)."""
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidParameterError(f"duration: must be > 0 s, got {duration}")
    pdf, rate, m0 = amplitude_density(f, psd, method)
    g = float(sn.goodman_factor(static_stress))
    sigma = np.sqrt(m0)
    # D/s = rate * integral pdf(s) / N(g s) ds over s > S_D / g; the densities decay like
    # exp(-s^2/2 m0) (Dirlik's exponential term: exp(-s/(Q sigma))), so 60 sigma is the end.
    lower = sn.fatigue_limit / g
    upper = max(lower, 0.0) + 60.0 * sigma
    k, C = sn.slope, sn.basquin_constant()
    if lower >= upper:
        return DamageResult(method, 0.0, float(duration), None if speed is None else speed * duration,
                            rate * duration, float(static_stress))
    # Gauss-Legendre (32 nodes) on 40 sub-intervals refined towards the lower end, vectorised:
    # the integrand is smooth there (no kink: the fatigue limit is the lower bound).
    edges = lower + (upper - lower) * np.linspace(0, 1, 41) ** 2
    x, w = np.polynomial.legendre.leggauss(32)
    half, mid = 0.5 * np.diff(edges), 0.5 * (edges[1:] + edges[:-1])
    s = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    weights = (half[:, None] * w[None, :]).ravel()
    value = float(np.sum(weights * pdf(s) * (g * s) ** k) / C)
    return DamageResult(method, float(rate * value * duration), float(duration),
                        None if speed is None else speed * duration, rate * duration, float(static_stress))


def narrowband_damage_closed_form(m0: float, m2: float, duration: float, slope: float, constant: float) -> float:
    """Rayleigh (narrow-band) damage for N = C S^-k without a fatigue limit:
    D = nu0 T (sqrt(2 m0))^k Gamma(1 + k/2) / C, nu0 = sqrt(m2/m0) / 2 pi (m_i in (rad/s)^i)."""
    nu0 = np.sqrt(m2 / m0) / (2 * np.pi)
    return float(nu0 * duration * np.sqrt(2 * m0) ** slope * special.gamma(1 + slope / 2) / constant)


__all__ = ["DamageResult", "SPECTRAL_METHODS", "rainflow_cycles", "rainflow_damage", "amplitude_density",
           "spectral_damage", "narrowband_damage_closed_form"]
