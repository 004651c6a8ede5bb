"""`coilspring ride` (a bogie on a rough track, the springs' forces, stresses and fatigue) and
`coilspring fatigue` (damage and life of any stress history). docs/ride.md, docs/fatigue.md."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from coilspring.cli.progressbar import step
from coilspring.errors import InvalidParameterError
from coilspring.spec import atomic_write_bytes

SPRING_MODELS = ("linear", "chain", "beam", "flexible")


def add_parsers(sub, spec_help: str):
    p = sub.add_parser("ride", help="a bogie on a rough track: spring forces, seat motions, stresses, fatigue",
                       description="Simulates one bogie under its car body share (Manchester benchmark by default) "
                                   "on a track spectrum or a measured profile, with each primary spring model, and "
                                   "writes an HTML report with the CSV/JSON behind it (docs/ride.md).")
    p.add_argument("spec", nargs="?", default=None, help=spec_help)
    p.add_argument("--vehicle", default=None, help="TOML file with [vehicle], [primary.<model>], [track], [ride], "
                                                   "[sn] tables (default: built-in defaults; examples/ride.toml)")
    p.add_argument("--track", default=None, help="spectrum (german-low, german-high, fra-1..fra-6, none) or a "
                                                 "profile CSV with columns x,z in m (default: the file's or german-low)")
    p.add_argument("--seed", type=int, default=None, help="seed of the synthetic profile (default: the file's or 1)")
    p.add_argument("--speed", type=float, default=160.0, help="speed in km/h (default: 160)")
    p.add_argument("--duration", type=float, default=60.0, help="simulated time in s (default: 60)")
    p.add_argument("--models", default="linear,chain,flexible",
                   help=f"comma list of spring models: {', '.join(SPRING_MODELS)} (default: linear,chain,flexible)")
    p.add_argument("--sn", default=None, help="TOML file with an [sn] table (default: the vehicle file's or the "
                                              "ILLUSTRATIVE set)")
    p.add_argument("--out", default="ride", help="output folder (default: ride)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=ride)

    p = sub.add_parser("fatigue", help="rainflow and spectral (Dirlik, Tovo-Benasciutti) damage of a stress history",
                       description="Reads a CSV stress history (simulated, or measured through the rosette tools) and "
                                   "prints Miner damage and life: rainflow with Goodman from the static (mean) "
                                   "stress, and Dirlik / Tovo-Benasciutti from its Welch PSD (docs/fatigue.md).")
    p.add_argument("stress", help="CSV file with a header: a time column and one or more stress columns")
    p.add_argument("--sn", default=None, help="TOML file with an [sn] table (default: the ILLUSTRATIVE set)")
    p.add_argument("--time-column", default="t", help="time column name or 0-based index (default: t)")
    p.add_argument("--columns", default=None, help="comma list of stress columns (default: every other column)")
    p.add_argument("--stress-unit", default="Pa", choices=("Pa", "kPa", "MPa"), help="unit of the stress columns")
    p.add_argument("--speed", type=float, default=None, help="vehicle speed in km/h, for damage per km and life in km")
    p.add_argument("--mean", default="static", choices=("static", "cycle"),
                   help="Goodman mean: the record's mean (static preload, default) or each cycle's mean")
    p.add_argument("--static-stress", type=float, default=None,
                   help="static stress for Goodman, in --stress-unit (default: the record's mean)")
    p.add_argument("--segment", type=float, default=2.0, help="Welch segment for the spectral methods in s (default: 2)")
    p.add_argument("--out", default=None, help="write the results to this JSON file")
    p.set_defaults(func=fatigue)


def _load_config(args):
    from coilspring.vehicle.bogie import load_vehicle_file
    from coilspring.vehicle.config import RideConfig, config_from_dict

    cfg = config_from_dict(load_vehicle_file(args.vehicle)) if args.vehicle else RideConfig()
    if args.sn:
        from coilspring.fatigue import load_sn

        cfg.sn = load_sn(args.sn)
    return cfg


def ride(args) -> int:
    import dataclasses

    from coilspring.cli.commands import resolve_spec
    from coilspring.report.ride import write_ride_report
    from coilspring.vehicle.ride import ride_profile
    from coilspring.vehicle.study import run_model
    from coilspring.vehicle.track import load_profile_csv

    spec = resolve_spec(args.spec)
    cfg = _load_config(args)
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    bad = [m for m in models if m not in SPRING_MODELS]
    if bad or not models:
        raise InvalidParameterError(f"--models: unknown spring model {bad[0] if bad else args.models!r}; allowed: "
                                    f"{', '.join(SPRING_MODELS)}")
    if not (np.isfinite(args.speed) and 0 < args.speed <= 600):
        raise InvalidParameterError(f"--speed: must be in (0, 600] km/h, got {args.speed}")
    if not (np.isfinite(args.duration) and 0 < args.duration <= 3600):
        raise InvalidParameterError(f"--duration: must be in (0, 3600] s, got {args.duration}")
    speed = args.speed / 3.6
    track = cfg.track
    if args.track is not None and not args.track.lower().endswith(".csv"):
        track = dataclasses.replace(track, spectrum=args.track)
    if args.seed is not None:
        track = dataclasses.replace(track, seed=args.seed)
    cfg.track = track
    if args.track is not None and args.track.lower().endswith(".csv"):
        profile = load_profile_csv(args.track)
    else:
        profile = ride_profile(track, speed, args.duration, cfg.vehicle.half_wheelbase)
    rides = []
    for model in models:
        with step(model, enabled=not args.quiet) as bar:
            rides.append(run_model(model, spec, cfg, profile, speed, args.duration, progress=bar, build_progress=bar))
    files = write_ride_report(args.out, spec, cfg, rides, profile, speed, args.duration)
    print(f"coilspring ride: {len(rides)} model(s), {args.duration:g} s at {args.speed:g} km/h on {profile.source}")
    for mr in rides:
        worst = min((row["rainflow"]["life_km"] if row["rainflow"]["life_km"] is not None else np.inf)
                    for row in mr.fatigue) if mr.fatigue else np.inf
        print(f"  {mr.model:9s} {mr.bogie.free_count:5d} DOFs  {mr.ride.wall_seconds:7.2f} s "
              f"({args.duration / max(mr.ride.wall_seconds, 1e-9):6.1f} x real time)  events {len(mr.ride.events):6d}  "
              f"shortest rainflow life {worst:.4g} km" + ("  [ILLUSTRATIVE S-N]" if "ILLUSTRATIVE" in cfg.sn.label else ""))
    print(f"  report: {Path(args.out) / 'index.html'} ({len(files)} files)")
    return 0


def _column(data, names, c, option):
    if c.isdigit():
        i = int(c)
        if not 0 <= i < len(names):
            raise InvalidParameterError(f"{option}: column index {i} out of range (0..{len(names) - 1})")
        return names[i]
    if c not in names:
        raise InvalidParameterError(f"{option}: no column {c!r}; columns: {', '.join(names)}")
    return c


def fatigue(args) -> int:
    from coilspring.fatigue import ILLUSTRATIVE_SN, load_sn, rainflow_damage, spectral_damage
    from scipy import signal

    path = Path(args.stress)
    if not path.is_file():
        raise InvalidParameterError(f"stress: no such file {str(path)!r}")
    sn = load_sn(args.sn) if args.sn else ILLUSTRATIVE_SN
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except ValueError as err:
        raise InvalidParameterError(f"stress: {path.name} is not a numeric CSV with a header: {err}") from None
    names = list(data.dtype.names or ())
    if len(names) < 2:
        raise InvalidParameterError(f"stress: {path.name} needs a time column and at least one stress column")
    tcol = _column(data, names, args.time_column, "--time-column")
    cols = [c for c in names if c != tcol] if args.columns is None else \
        [_column(data, names, c.strip(), "--columns") for c in args.columns.split(",") if c.strip()]
    t = np.asarray(data[tcol], dtype=float)
    dt = np.diff(t)
    if t.size < 16 or np.any(dt <= 0) or np.ptp(dt) > 1e-6 * np.mean(dt):
        raise InvalidParameterError("--time-column: needs >= 16 samples at a constant, increasing time step")
    dt = float(np.mean(dt))
    scale = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6}[args.stress_unit]
    speed = None if args.speed is None else args.speed / 3.6
    if speed is not None and not speed > 0:
        raise InvalidParameterError(f"--speed: must be > 0 km/h, got {args.speed}")
    results = {"sn": sn.to_dict(), "columns": {}}
    print(f"coilspring fatigue: {path.name}, {t.size} samples over {t[-1] - t[0]:.4g} s; S-N "
          f"{sn.label or 'from ' + str(args.sn)} ({sn.measure})")
    for c in cols:
        x = np.asarray(data[c], dtype=float) * scale
        if not np.all(np.isfinite(x)):
            raise InvalidParameterError(f"--columns: column {c!r} has non-finite values")
        static = float(np.mean(x)) if args.static_stress is None else args.static_stress * scale
        rf = rainflow_damage(x, dt, sn, mean=args.mean, static_stress=static, speed=speed)
        nper = min(int(round(args.segment / dt)), x.size)
        f, S = signal.welch(x, fs=1.0 / dt, window="hann", nperseg=nper, noverlap=nper // 2, detrend="constant")
        out = {"rainflow": rf.to_dict()}
        for method in ("dirlik", "tovo_benasciutti"):
            out[method] = spectral_damage(f, S, rf.duration, sn, method=method, static_stress=static,
                                          speed=speed).to_dict() if np.any(S > 0) else None
        results["columns"][c] = out
        def life(d):
            if d is None:
                return "-"
            if speed is None:
                return f"D = {d['damage']:.3e}"
            return "infinite" if d["life_km"] is None else f"{d['life_km']:.4g} km"

        print(f"  {c}: static {static / 1e6:.1f} MPa, {rf.cycles:.0f} cycles; rainflow {life(out['rainflow'])}, "
              f"Dirlik {life(out['dirlik'])}, Tovo-Benasciutti {life(out['tovo_benasciutti'])}")
    if args.out:
        atomic_write_bytes(args.out, (json.dumps(results, indent=2, default=float) + "\n").encode())
        print(f"  written: {args.out}")
    return 0


__all__ = ["add_parsers", "ride", "fatigue"]
