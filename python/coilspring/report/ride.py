"""`coilspring ride`: the HTML page and the CSV/JSON behind it (docs/ride.md, "Report")."""
from __future__ import annotations

import json
from pathlib import Path
from typing import List

import numpy as np

from coilspring.report import plots, write_csv
from coilspring.report.html import Page
from coilspring.report.plots import STYLE, plt, png
from coilspring.spec import atomic_path, atomic_write_bytes


def _columns_csv(path: Path, columns: dict):
    names = list(columns)
    write_csv(path, names, zip(*[np.asarray(columns[n]) for n in names]))


def _time_chart(rides, name, ylabel, scale=1.0, window=1.0):
    fig, ax = plt.subplots(figsize=(8, 3.4))
    for mr in rides:
        t, x = mr.ride.t, mr.ride.values[name] if name in mr.ride.values else None
        if x is None:
            continue
        keep = (t >= t[-1] - window)
        ax.plot(t[keep], x[keep] * scale, lw=0.8, label=mr.model, **STYLE.get(mr.model, {}))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{name}: last {window:g} s")
    return png(fig)


def _measure_chart(rides, key, measure, window=1.0):
    fig, ax = plt.subplots(figsize=(8, 3.4))
    for mr in rides:
        if key not in mr.measures:
            continue
        t, x = mr.ride.t, mr.measures[key][measure]
        keep = t >= t[-1] - window
        ax.plot(t[keep], x[keep] * 1e-6, lw=0.8, label=f"{mr.model} ({key})", **STYLE.get(mr.model, {}))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{measure} [MPa]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return png(fig)


def _psd_chart(rides, name, ylabel, fmax=250.0):
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for mr in rides:
        key = name if name in mr.psd else next((k for k in mr.psd if k.startswith(name)), None)
        if key is None:
            continue
        f, P = mr.psd[key]
        keep = (f > 0) & (f <= fmax)
        ax.semilogy(f[keep], P[keep], lw=0.9, label=f"{mr.model}, Welch", **STYLE.get(mr.model, {}))
        fd = mr.psd_frequency_domain.get(key)
        if fd is not None:
            ax.semilogy(f[keep], fd[keep], ":", lw=1.2, color=STYLE.get(mr.model, {}).get("color", "k"),
                        label=f"{mr.model}, |H|^2 S (contacts open)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(name)
    return png(fig)


def write_ride_report(out_dir, spec, cfg, rides: List, profile, speed, duration, files=None) -> List[str]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = [] if files is None else files
    page = Page(f"coilspring ride: {spec.name}")
    page.h(1, f"Ride: spring '{spec.name}' in the bogie, {speed * 3.6:.0f} km/h, {duration:g} s")
    page.p(f"Track: {profile.source}; {cfg.vehicle.spring_count} primary springs "
           f"({cfg.vehicle.springs_per_axlebox} per axle box). Vehicle and settings: config.json.")
    page.p(f"S-N curve: {cfg.sn.label or 'user input'} (measure {cfg.sn.measure}). "
           + ("The default material set is ILLUSTRATIVE, not material data: the lives below only show "
              "how the models differ." if "ILLUSTRATIVE" in cfg.sn.label else ""), cls="problem")
    atomic_write_bytes(out / "config.json", (json.dumps(cfg.to_dict(), indent=2, default=float) + "\n").encode())
    files.append("config.json")
    # Speed and set-up
    rows = [[mr.model, mr.bogie.free_count, len(mr.bogie.contacts), len(mr.ride.events), f"{mr.ride.wall_seconds:.2f}",
             f"{duration / max(mr.ride.wall_seconds, 1e-9):.1f}"] for mr in rides]
    page.h(2, "Models and run time")
    page.table(["spring model", "free DOFs", "coil contacts", "contact events", "integration [s]", "x real time"],
               rows, "runs.csv")
    write_csv(out / "runs.csv", ["model", "free_dofs", "contacts", "events", "wall_seconds", "x_real_time"], rows)
    files.append("runs.csv")
    # Time histories
    page.h(2, "Time histories (last second)")
    for name, label, scale in (("spring1:force_top", "spring 1 top force [kN]", 1e-3),
                               ("seat_bottom_ws1_acc", "axle box 1 acceleration [m/s^2]", 1.0),
                               ("seat_top_ws1_acc", "frame above axle 1 [m/s^2]", 1.0)):
        page.image(_time_chart(rides, name, label, scale), name)
    gauge = [k for k in rides[0].measures if k.startswith("spring1:")]
    for mr in rides:
        for key in mr.measures:
            if key.startswith("spring1:"):
                page.image(_measure_chart([mr], key, cfg.sn.measure), f"{mr.model} {key}")
                break
    for mr in rides:
        cols = {"t": mr.ride.t}
        for name in ("spring1:force_top", "spring1:force_bottom", "seat_bottom_ws1_disp", "seat_bottom_ws1_acc",
                     "seat_top_ws1_disp", "seat_top_ws1_acc", "car_body_acc"):
            cols[name] = mr.ride.values[name]
        for key, m in mr.measures.items():
            if key.startswith("spring1:"):
                for measure, x in m.items():
                    cols[f"{key}:{measure}"] = x
        _columns_csv(out / f"time_{mr.model}.csv", cols)
        files.append(f"time_{mr.model}.csv")
        with atomic_path(out / f"outputs_{mr.model}.npz") as tmp:
            np.savez_compressed(tmp, t=mr.ride.t, **{k.replace(":", "__"): v for k, v in mr.ride.values.items()})
        files.append(f"outputs_{mr.model}.npz")
    page.p("data: time_<model>.csv (spring 1, seats, stress measures); outputs_<model>.npz (every output of every "
           "spring; ':' in names written as '__')", cls="note")
    # Spectra
    page.h(2, "Spectra: Welch (time domain) and |H(f)|^2 x track PSD (frequency domain)")
    page.p("The frequency-domain curves are the linear coupled system with the coil contacts open; where no contact "
           "closes in the ride they are the same system.", cls="note")
    for name, label in (("spring1:force_top", "N^2/Hz"), ("seat_bottom_ws1_acc", "(m/s^2)^2/Hz"),
                        ("seat_top_ws1_acc", "(m/s^2)^2/Hz"), (f"{gauge[0]}:{cfg.sn.measure}" if gauge else "", "Pa^2/Hz")):
        if name:
            page.image(_psd_chart(rides, name, label), name)
    for mr in rides:
        cols = {"frequency": mr.psd["spring1:force_top"][0]}
        for k, (f, P) in mr.psd.items():
            if len(P) == len(cols["frequency"]):
                cols[f"welch:{k}"] = P
        for k, P in mr.psd_frequency_domain.items():
            cols[f"frequency_domain:{k}"] = P
        _columns_csv(out / f"psd_{mr.model}.csv", cols)
        files.append(f"psd_{mr.model}.csv")
    # Fatigue
    page.h(2, f"Fatigue ({cfg.sn.measure}, Goodman from the static stress, Miner)")
    rows = []
    for mr in rides:
        for row in mr.fatigue:
            life = lambda d: "inf" if d is None or d.get("life_km") is None else f"{d['life_km']:.4g}"
            rows.append([mr.model, row["gauge"], f"{row['static_stress'] * 1e-6:.1f}",
                         f"{row['min_stress'] * 1e-6:.1f}", f"{row['max_stress'] * 1e-6:.1f}",
                         f"{row['rainflow']['damage_per_km']:.3e}", life(row["rainflow"]),
                         life(row.get("dirlik")), life(row.get("tovo_benasciutti"))])
    page.table(["model", "gauge", "static [MPa]", "min [MPa]", "max [MPa]", "rainflow D/km", "life km (rainflow)",
                "life km (Dirlik)", "life km (TB)"], rows, "fatigue.json")
    atomic_write_bytes(out / "fatigue.json",
                       (json.dumps({mr.model: mr.fatigue for mr in rides}, indent=2, default=float) + "\n").encode())
    files.append("fatigue.json")
    page.h(2, "Natural frequencies of the assembled vehicle (contacts open, undamped)")
    page.table(["model", "first 12 [Hz]"], [[mr.model, ", ".join(f"{v:.2f}" for v in mr.natural_frequencies[:12])]
                                           for mr in rides])
    atomic_write_bytes(out / "index.html", page.render().encode("utf-8"))  # last: its presence means complete
    files.append("index.html")
    return files


__all__ = ["write_ride_report"]
