"""A ride: the bogie driven by the track profile at constant speed, in the time domain on the
engine, and the same linear system in the frequency domain (|H|^2 x track PSD).

The leading wheelset meets the profile at x = v t + 2a, the trailing one at x = v t: the
profile and its delay 2a / v between the axles. docs/ride.md.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
from scipy import signal

from coilspring.dynamics import simulate_partitioned
from coilspring.errors import InvalidParameterError
from coilspring.excitation import FixedSine, SampledMotion
from coilspring.vehicle.bogie import Bogie
from coilspring.vehicle.track import TrackProfile


@dataclass
class RideResult:
    """Recorded outputs of one ride: values[name] = samples; static[name] = loaded static value."""

    t: np.ndarray
    values: Dict[str, np.ndarray]
    units: Dict[str, str]
    static: Dict[str, float]
    speed: float
    events: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    wall_seconds: float = 0.0
    model: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def distance(self) -> float:
        return self.speed * self.duration

    @property
    def sample_rate(self) -> float:
        return 1.0 / float(self.t[1] - self.t[0])

    def psd(self, name: str, segment: float = 4.0, start: float = 0.0):
        """Welch one-sided PSD (Hann, 50 % overlap, mean removed) of one output from `start` s."""
        x = self.values[name][self.t >= start]
        nper = int(round(segment * self.sample_rate))
        if nper < 16 or nper > x.size:
            raise InvalidParameterError(f"segment: must be between 16 samples and the record ({x.size / self.sample_rate:.3g} s)")
        return signal.welch(x, fs=self.sample_rate, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")


def rail_motions(profile: TrackProfile, speed: float, duration: float, half_wheelbase: float,
                 sample_rate: Optional[float] = None):
    """(leading, trailing) SampledMotion of the rail under each wheelset."""
    if not (np.isfinite(speed) and speed > 0):
        raise InvalidParameterError(f"--speed: must be > 0, got {speed}")
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidParameterError(f"--duration: must be > 0 s, got {duration}")
    dt = profile.dx / speed if sample_rate is None else 1.0 / sample_rate
    t = np.arange(int(np.ceil(duration / dt)) + 1) * dt
    shift = 2 * half_wheelbase / profile.dx
    if sample_rate is None and abs(shift - round(shift)) < 1e-9:
        # Both axles on profile points (no interpolation filter between them: the axle
        # spacing's interference notches stay exact). ride_profile() makes such profiles.
        need = t.size + int(round(shift))
        if need > profile.z.size:
            profile.at([speed * t[-1] + 2 * half_wheelbase])  # raises: the profile is too short
        trail = profile.z[:t.size]
        lead = profile.z[int(round(shift)):int(round(shift)) + t.size]
    else:
        lead = profile.at(speed * t + 2 * half_wheelbase)
        trail = profile.at(speed * t)
    return SampledMotion(t, lead), SampledMotion(t, trail)


def ride_profile(spec, speed: float, duration: float, half_wheelbase: float):
    """A synthetic profile long enough for the ride, on a grid dx <= lambda_min / 8 that
    divides the axle spacing 2a, so both axles see the profile at its own points."""
    from coilspring.vehicle.track import synthesize

    steps = int(np.ceil(2 * half_wheelbase / (spec.wavelength_min / 8.0)))
    dx = 2 * half_wheelbase / steps
    return synthesize(spec, speed * duration + 2 * half_wheelbase + 4 * dx, dx=dx)


def simulate_ride(bogie: Bogie, profile: TrackProfile, speed: float, duration: float, *, sample_rate: float = 2000.0,
                  rtol: float = 1e-5, method: str = "auto", progress=None, model: str = "", max_step: float = 0.0,
                  block_steps: bool = True, free_intervals: bool = True,
                  skip_unexcited_modes: bool = True) -> RideResult:
    """Time-domain ride on the engine (exact integration between contact events by default).
    `max_step` > 0 caps the engine's step; `block_steps=False` makes the exact integrator step
    one at a time (for checks); `free_intervals=False` makes it resolve the fastest mode in every
    interval, also where no contact can change side (for checks); `skip_unexcited_modes=False`
    makes it propagate every mode, also those of identical springs that the track cannot excite
    (for checks; docs/chain.md, "Modes at rest")."""
    if not (np.isfinite(sample_rate) and sample_rate > 0):
        raise InvalidParameterError(f"--sample-rate: must be > 0 Hz, got {sample_rate}")
    lead, trail = rail_motions(profile, speed, duration, bogie.params.half_wheelbase)
    m = bogie.prescribed_count
    shapes = []
    for j in (Bogie.RAIL1, Bogie.RAIL2, Bogie.GRAVITY_DOF):
        s = np.zeros(m)
        s[j] = 1.0
        shapes.append(s)
    gravity = FixedSine(amplitude=0.0, frequency=1.0, duration=duration, preload=1.0)
    from coilspring import _core
    from coilspring.dynamics import _options

    drives = [_core.Drive(shapes[0], lead.to_core()), _core.Drive(shapes[1], trail.to_core()),
              _core.Drive(shapes[2], gravity.to_core())]
    options = _options(rtol, None, None, sample_rate, duration, "auto", method, 0, max_step, 50_000_000, False, None, None)
    options.block_steps = bool(block_steps)
    options.free_intervals = bool(free_intervals)
    options.skip_unexcited_modes = bool(skip_unexcited_modes)
    options.store_prescribed = False  # the rails' motion is the profile's; only the probes are read
    start = time.perf_counter()
    out = _core.simulate(bogie.system, drives, list(bogie.contacts), options, progress)
    wall = time.perf_counter() - start
    R = np.asarray(out.reactions)[:, bogie.first_probe:]
    static = bogie.static_outputs()
    # Columns of the engine's (column-major) reactions: views, not copies (33 x 1 MB for a 60 s ride).
    values = {p.name: R[:, j] for j, p in enumerate(bogie.probes)}
    return RideResult(t=np.array(out.t), values=values, units={p.name: p.unit for p in bogie.probes},
                      static={p.name: float(static[j]) for j, p in enumerate(bogie.probes)}, speed=float(speed),
                      events=[(e.time, e.element, e.closing) for e in out.events],
                      stats={"steps": out.stats.steps, "restarts": out.stats.restarts,
                             "contact_states": out.stats.linear_setups, "wall_seconds": out.stats.wall_seconds,
                             "jacobian": out.stats.jacobian},
                      wall_seconds=wall, model=model)


def frequency_domain_psd(bogie: Bogie, track_spec, speed: float, frequencies, names: Optional[List[str]] = None):
    """S_y(f) = |H_1(f) + H_2(f) e^{-i w 2a/v}|^2 S_t(f) for each output (contacts open)."""
    f = np.asarray(frequencies, dtype=float)
    H = bogie.frequency_response(f)
    tau = 2 * bogie.params.half_wheelbase / speed
    # The leading wheelset sees the profile 2a ahead: z_1(t) = z(v t + 2a) = z_2(t + tau).
    Ht = H[:, :, 0] * np.exp(2j * np.pi * f * tau)[:, None] + H[:, :, 1]
    St = track_spec.time_psd(f, speed)
    out = {}
    for j, p in enumerate(bogie.probes):
        if names is None or p.name in names:
            out[p.name] = np.abs(Ht[:, j]) ** 2 * St
    return out


def _dirichlet(theta, n):
    """sum_{k<n} e^{-i theta k} = e^{-i theta (n-1)/2} sin(n theta / 2) / sin(theta / 2)."""
    half = 0.5 * theta
    sin_half = np.sin(half)
    small = np.abs(sin_half) < 1e-12
    ratio = np.where(small, n * np.cos(n * half) / np.where(small, np.cos(half), 1.0),
                     np.sin(n * half) / np.where(small, 1.0, sin_half))
    return np.exp(-1j * half * (n - 1)) * ratio


def welch_expectation(bogie: Bogie, profile: TrackProfile, speed: float, sample_rate: float, segment: float,
                      frequencies, names: List[str]):
    """The expected Welch estimate (Hann, nperseg = segment x fs) of each output for a profile
    synthesised from lines: sum_k P_k |H(f_k)|^2 |W(f - f_k)|^2 / (fs sum w^2), the
    frequency-domain PSD seen through the estimator's window, lines above the Nyquist
    frequency folded as sampling folds them (no time-domain data used)."""
    if profile.omega is None:
        raise InvalidParameterError("profile: the Welch expectation needs a synthesised profile (its lines)")
    f_lines = profile.omega * speed / (2 * np.pi)
    keep = profile.line_power > 0
    fl, P = f_lines[keep], profile.line_power[keep]
    # H on a grid fine against every resonance's bandwidth, interpolated (cubic) onto the lines.
    grid = np.arange(0.0, fl.max() + 0.1, min(0.05, 0.25 / segment))
    Hg = bogie.frequency_response(grid)
    tau = 2 * bogie.params.half_wheelbase / speed
    Hg = Hg[:, :, 0] * np.exp(2j * np.pi * grid * tau)[:, None] + Hg[:, :, 1]
    from scipy.interpolate import CubicSpline

    Ht = CubicSpline(grid, Hg, axis=0)(fl)
    # Sampling at sample_rate folds lines above the Nyquist frequency onto f_alias.
    fl = np.abs((fl + 0.5 * sample_rate) % sample_rate - 0.5 * sample_rate)
    order = np.argsort(fl)
    fl, P, Ht = fl[order], P[order], Ht[order]
    nper = int(round(segment * sample_rate))
    f = np.asarray(frequencies, dtype=float)
    out = {}
    idx = {p.name: j for j, p in enumerate(bogie.probes)}
    # Periodic Hann w_n = 1/2 - cos(2 pi n / N) / 2: W(theta) = D(theta)/2 - D(theta -+ 2 pi / N)/4
    # with the Dirichlet sum D(theta) = sum_n e^{-i theta n}; sum w^2 = 3 N / 8. Lines further
    # than `reach` bins away are left out: Hann's side lobes fall as bins^-3 (power -95 dB at 40).
    reach = 40.0 / segment
    step = 2 * np.pi / nper
    power = {name: P * np.abs(Ht[:, idx[name]]) ** 2 for name in names}
    for name in names:
        out[name] = np.empty(f.size)
    lo_hi = np.searchsorted(fl, np.column_stack((f - reach, f + reach)))
    for i, fi in enumerate(f):
        lo, hi = lo_hi[i]
        theta = 2 * np.pi * (fi - fl[lo:hi]) / sample_rate
        W = 0.5 * _dirichlet(theta, nper) - 0.25 * _dirichlet(theta - step, nper) - 0.25 * _dirichlet(theta + step, nper)
        kernel = np.abs(W) ** 2 / (sample_rate * 3.0 * nper / 8.0)  # one-sided density of a line of variance 1
        for name in names:
            out[name][i] = kernel @ power[name][lo:hi]
    return out


__all__ = ["RideResult", "simulate_ride", "rail_motions", "ride_profile", "frequency_domain_psd", "welch_expectation"]
