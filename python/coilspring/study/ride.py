"""Fatigue damage per km of each variant under ride settings ([ride] in STUDY.toml).

Each variant's spring is put into the vehicle of coilspring.vehicle (the ``coilspring ride``
bogie, as spring model ``model`` built with the vehicle's [primary.<model>] settings), driven
over the same synthetic track (spectrum, seed) at the given speed for ``duration`` seconds,
and the stress measure of the S-N set at every gauge point is rainflow counted with Goodman
from its static stress (coilspring.fatigue.rainflow_damage), after the start-up time
``ride.skip``, exactly as ``coilspring ride`` does. Columns:

- ``fatigue_damage_per_km.<gauge>`` and ``fatigue_life_km.<gauge>`` for every gauge point of
  every spring of the bogie (``spring1:element3`` for the chain, ``spring1:end_coil_inner``
  for the flexible model, ...): Miner damage per km of track and its inverse;
- ``fatigue_damage_per_km`` and ``fatigue_life_km``: the worst gauge (largest damage).

The settings are checked and resolved when the study is loaded (files read, defaults filled
in) into a plain dict, which is part of every variant's hash and what the workers receive.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path
from typing import Optional

from coilspring.errors import InvalidParameterError

COLUMN = "fatigue_damage_per_km"
LIFE_COLUMN = "fatigue_life_km"
#: Per-gauge columns: these prefixes and the gauge's name.
GAUGE_PREFIXES = (COLUMN + ".", LIFE_COLUMN + ".")
KEYS = ("model", "speed_kmh", "duration", "track", "seed", "sn", "measure", "vehicle", "method")
DEFAULTS = {"model": "chain", "speed_kmh": 160.0, "duration": 20.0, "method": "rainflow"}
#: Only the time-domain count: the record is simulated anyway, and the spectral estimates of
#: `coilspring ride` (Dirlik, Tovo-Benasciutti) are cross-checks of it there.
METHODS = ("rainflow",)


def _path(value, key, where: Optional[Path]) -> Path:
    if not isinstance(value, str) or not value:
        raise InvalidParameterError(f"ride.{key}: must be a file name, got {value!r}")
    p = Path(value)
    return p if p.is_absolute() or where is None else where / p


def _number(key, value, low, high, unit):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not low < value <= high:
        raise InvalidParameterError(f"ride.{key}: must be a number in ({low:g}, {high:g}] {unit}, got {value!r}")
    return float(value)


def normalise(ride, where: Optional[Path] = None) -> dict:
    """Checks a [ride] table and resolves it (files relative to ``where``) into the settings
    the workers get: model, speed_kmh, duration, method and ``config``, the complete ride
    configuration as coilspring.vehicle.config.config_from_dict reads it."""
    from coilspring.fatigue import MEASURES, load_sn, sn_from_dict
    from coilspring.vehicle.bogie import load_vehicle_file
    from coilspring.vehicle.config import config_from_dict
    from coilspring.vehicle.springs import MODEL_NAMES

    if not isinstance(ride, dict):
        raise InvalidParameterError(f"ride: must be a table, got {type(ride).__name__}")
    if "config" in ride:  # already resolved (a study.json read back, or a definition's settings)
        config_from_dict(ride["config"])
        return dict(ride)
    unknown = sorted(set(ride) - set(KEYS))
    if unknown:
        raise InvalidParameterError(f"ride.{unknown[0]}: unknown key; allowed: {', '.join(KEYS)}")
    out = {**DEFAULTS, **{k: ride[k] for k in DEFAULTS if k in ride}}
    if out["model"] not in MODEL_NAMES:
        raise InvalidParameterError(f"ride.model: unknown spring model {out['model']!r}; allowed: "
                                    f"{', '.join(MODEL_NAMES)}")
    if out["method"] not in METHODS:
        raise InvalidParameterError(f"ride.method: must be one of {', '.join(METHODS)}, got {out['method']!r}")
    out["speed_kmh"] = _number("speed_kmh", out["speed_kmh"], 0, 600, "km/h")
    out["duration"] = _number("duration", out["duration"], 0, 3600, "s")
    cfg = config_from_dict(load_vehicle_file(_path(ride["vehicle"], "vehicle", where))) if "vehicle" in ride \
        else config_from_dict({})
    track = cfg.track
    if "track" in ride:
        if not isinstance(ride["track"], str):
            raise InvalidParameterError(f"ride.track: a spectrum name, got {ride['track']!r}")
        track = dataclasses.replace(track, spectrum=ride["track"])
    if "seed" in ride:
        track = dataclasses.replace(track, seed=ride["seed"])
    cfg.track = track
    if "sn" in ride:
        cfg.sn = sn_from_dict(ride["sn"]) if isinstance(ride["sn"], dict) else load_sn(_path(ride["sn"], "sn", where))
    if "measure" in ride:
        if ride["measure"] not in MEASURES:
            raise InvalidParameterError(f"ride.measure: must be one of {', '.join(MEASURES)}, got {ride['measure']!r}")
        cfg.sn = dataclasses.replace(cfg.sn, measure=ride["measure"])
    out["config"] = cfg.to_dict()
    config_from_dict(out["config"])  # the resolved form reads back (it is what the workers get)
    return out


@functools.lru_cache(maxsize=4)
def _profile(track, speed: float, duration: float, half_wheelbase: float):
    """The synthetic profile of the ride: the same for every variant, made once per process."""
    from coilspring.vehicle.ride import ride_profile

    return ride_profile(track, speed, duration, half_wheelbase)


def damage_columns(spec, settings: dict) -> dict:
    """The fatigue columns of one variant (spec: a SpringSpec) under resolved ride settings."""
    from coilspring.fatigue import rainflow_damage
    from coilspring.vehicle.bogie import Bogie
    from coilspring.vehicle.config import config_from_dict, spring_blocks
    from coilspring.vehicle.ride import simulate_ride
    from coilspring.vehicle.study import gauge_measures

    cfg = config_from_dict(settings["config"])
    model, speed, duration = settings["model"], settings["speed_kmh"] / 3.6, settings["duration"]
    profile = _profile(cfg.track, speed, duration, cfg.vehicle.half_wheelbase)
    bogie = Bogie(cfg.vehicle, spring_blocks(model, spec, cfg))
    r, sn = cfg.ride, cfg.sn
    ride = simulate_ride(bogie, profile, speed, duration, sample_rate=r.sample_rate, rtol=r.rtol, model=model)
    measures, static = gauge_measures(bogie, ride.values, ride.static)
    keep = ride.t >= min(r.skip, 0.5 * ride.t[-1])
    dt = float(ride.t[1] - ride.t[0])
    out, worst = {}, None
    for gauge, m in measures.items():
        d = rainflow_damage(m[sn.measure][keep], dt, sn, static_stress=static[gauge][sn.measure], speed=speed)
        out[f"{COLUMN}.{gauge}"], out[f"{LIFE_COLUMN}.{gauge}"] = d.damage_per_km, d.life_km
        if worst is None or d.damage_per_km > worst.damage_per_km:
            worst = d
    out[COLUMN], out[LIFE_COLUMN] = worst.damage_per_km, worst.life_km
    return out


__all__ = ["COLUMN", "LIFE_COLUMN", "GAUGE_PREFIXES", "normalise", "damage_columns"]
