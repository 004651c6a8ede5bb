"""One ride study: the same vehicle and track with each spring model, the stress measures at
the gauge points, their spectra (time and frequency domain) and the fatigue damage."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from coilspring.fatigue import pure_shear_measures, rainflow_damage, spectral_damage, stress_measures
from coilspring.vehicle.bogie import Bogie
from coilspring.vehicle.config import RideConfig, spring_blocks
from coilspring.vehicle.ride import RideResult, frequency_domain_psd, simulate_ride

MEASURE_NAMES = ("von_mises", "max_principal", "max_shear")


@dataclass
class ModelRide:
    model: str
    bogie: Bogie
    ride: RideResult
    measures: Dict[str, Dict[str, np.ndarray]]       # "spring1:point" -> measure -> history [Pa]
    static_measures: Dict[str, Dict[str, float]]
    psd: Dict[str, tuple] = field(default_factory=dict)            # name -> (f, Welch PSD)
    psd_frequency_domain: Dict[str, np.ndarray] = field(default_factory=dict)
    fatigue: List[dict] = field(default_factory=list)
    natural_frequencies: Optional[np.ndarray] = None


def gauge_measures(bogie: Bogie, values: Dict[str, np.ndarray], static: Dict[str, float]):
    """Stress measures of every spring's gauge points from the recorded outputs."""
    out, out_static = {}, {}
    for i, s in enumerate(bogie.springs):
        for point in s.stress_points:
            key = f"spring{i + 1}:{point}"
            if s.stress_kind == "components":
                names = [f"spring{i + 1}:{c}:{point}" for c in ("xx", "yy", "zz", "xy", "yz", "zx")]
                comp = np.stack([values[n] for n in names], axis=-1)
                out[key] = stress_measures(comp)
                out_static[key] = {k: float(v) for k, v in stress_measures(np.array([static[n] for n in names])).items()}
            else:
                name = f"spring{i + 1}:tau:{point}"
                out[key] = pure_shear_measures(values[name])
                out_static[key] = {k: float(v) for k, v in pure_shear_measures(static[name]).items()}
    return out, out_static


def run_model(model: str, spec, cfg: RideConfig, profile, speed: float, duration: float, progress=None,
              build_progress=None) -> ModelRide:
    blocks = spring_blocks(model, spec, cfg, progress=build_progress)
    bogie = Bogie(cfg.vehicle, blocks)
    r = cfg.ride
    ride = simulate_ride(bogie, profile, speed, duration, sample_rate=r.sample_rate, rtol=r.rtol, progress=progress,
                         model=model)
    measures, static = gauge_measures(bogie, ride.values, ride.static)
    mr = ModelRide(model, bogie, ride, measures, static, natural_frequencies=bogie.natural_frequencies())
    analyse(mr, cfg, profile)
    return mr


def _welch(t, x, segment, skip):
    from scipy import signal

    keep = t >= min(skip, 0.5 * t[-1])
    fs = 1.0 / (t[1] - t[0])
    nper = min(int(round(segment * fs)), int(keep.sum()))
    return signal.welch(x[keep], fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")


def analyse(mr: ModelRide, cfg: RideConfig, profile):
    ride, r = mr.ride, cfg.ride
    first = mr.bogie.springs[0]
    spectra = ["spring1:force_top", "spring1:force_bottom", "seat_bottom_ws1_acc", "seat_top_ws1_acc", "car_body_acc"]
    for name in spectra:
        mr.psd[name] = _welch(ride.t, ride.values[name], r.welch_segment, r.skip)
    for key, m in mr.measures.items():
        if key.startswith("spring1:"):
            for measure, x in m.items():
                mr.psd[f"{key}:{measure}"] = _welch(ride.t, x, r.welch_segment, r.skip)
    # Frequency domain through the linear coupled system (coil contacts open).
    f = mr.psd["spring1:force_top"][0]
    linear_names = spectra + ([f"spring1:tau:{first.stress_points[0]}"] if first.stress_kind == "shear" else [])
    if cfg.track is not None and profile.spec is not None:
        fd = frequency_domain_psd(mr.bogie, profile.spec, ride.speed, np.maximum(f[f <= 250.0], 1e-3), linear_names)
        mr.psd_frequency_domain = {k: np.concatenate([v, np.full(f.size - v.size, np.nan)]) for k, v in fd.items()}
        if first.stress_kind == "shear":
            name = f"spring1:tau:{first.stress_points[0]}"
            mr.psd[name] = _welch(ride.t, ride.values[name], r.welch_segment, r.skip)
    # Fatigue of every gauge point with the S-N curve's measure.
    sn = cfg.sn
    keep = ride.t >= min(r.skip, 0.5 * ride.t[-1])
    dt = float(ride.t[1] - ride.t[0])
    for key, m in mr.measures.items():
        x = m[sn.measure][keep]
        mean = mr.static_measures[key][sn.measure]
        row = {"gauge": key, "measure": sn.measure, "static_stress": mean, "min_stress": float(x.min()),
               "max_stress": float(x.max())}
        rf = rainflow_damage(x, dt, sn, static_stress=mean, speed=ride.speed)
        row["rainflow"] = rf.to_dict()
        f_w, S_w = _welch(ride.t, m[sn.measure], r.welch_segment, r.skip)
        for method in ("dirlik", "tovo_benasciutti"):
            if np.any(S_w > 0):
                row[method] = spectral_damage(f_w, S_w, rf.duration, sn, method=method, static_stress=mean,
                                              speed=ride.speed).to_dict()
        mr.fatigue.append(row)


__all__ = ["ModelRide", "run_model", "gauge_measures", "analyse", "MEASURE_NAMES"]
