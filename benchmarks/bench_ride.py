"""Speed of a ride (issue 17, section 6); prints its figures.

Targets: a 60 s ride at 160 km/h, German low-interference track with rail roughness to 0.05 m,
8 primary springs each its own model assembled into one engine system, output at 2 kHz:
flexible springs (Craig-Bampton, coarse mesh, modes below 1 kHz) >= 20 x faster than real
time, chain springs (20 masses, coil contact) >= 200 x. Peer measured in the same run: the
same ride with massless linear springs. Set-up (model build, assembly) is timed apart from
the integration (the engine's simulate call, its eigen decompositions included).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_ride.py [--duration 60] [--models chain,flexible] [--step-by-step]

Each ride is timed in wall-clock and in CPU time of the process (the figure to read on a shared,
loaded machine); the ratio to real time uses the engine call's wall time as the target asks, the
CPU ratio is printed beside it, and so is the whole simulate_ride call (the rail splines and the
outputs' dictionary included). --step-by-step also times the exact integrator stepping one step at a time
(block_steps=False: the same steps, the path before the block propagation) as a peer.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import coilspring as cs  # noqa: E402
from coilspring.vehicle import Bogie  # noqa: E402
from coilspring.vehicle.config import RideConfig, spring_blocks  # noqa: E402
from coilspring.vehicle.ride import ride_profile, simulate_ride  # noqa: E402

TARGETS = {"flexible": 20.0, "chain": 200.0, "linear": None}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--models", default="linear,chain,flexible")
    ap.add_argument("--step-by-step", action="store_true", help="also time the step-by-step path")
    args = ap.parse_args()
    spec = cs.presets.paper()
    cfg = RideConfig()
    speed = 160 / 3.6
    t0 = time.perf_counter()
    profile = ride_profile(cfg.track, speed, args.duration, cfg.vehicle.half_wheelbase)
    print(f"track: {profile.source}, {profile.x.size} points, {time.perf_counter() - t0:.2f} s")
    for model in args.models.split(","):
        t0 = time.perf_counter()
        bogie = Bogie(cfg.vehicle, spring_blocks(model, spec, cfg))
        setup = time.perf_counter() - t0
        for block in (True, False) if args.step_by_step else (True,):
            cpu0, wall0 = time.process_time(), time.perf_counter()
            ride = simulate_ride(bogie, profile, speed, args.duration, sample_rate=cfg.ride.sample_rate,
                                 rtol=cfg.ride.rtol, block_steps=block)
            cpu, whole = time.process_time() - cpu0, time.perf_counter() - wall0
            ratio = args.duration / ride.wall_seconds
            target = TARGETS.get(model) if block else None
            verdict = "" if target is None else (f"target >= {target:g} x: " + ("met" if ratio >= target else "NOT met"))
            label = model if block else f"{model}/step"
            print(f"{label:13s} free DOFs {bogie.free_count:4d}, contacts {len(bogie.contacts):4d}, outputs "
                  f"{len(bogie.probes):4d}; set-up {setup:6.2f} s; {args.duration:g} s ride in {ride.wall_seconds:7.2f} s "
                  f"wall = {ratio:7.1f} x real time, {cpu:7.2f} s CPU = {args.duration / max(cpu, 1e-9):7.1f} x, "
                  f"whole simulate_ride call {whole:5.2f} s = {args.duration / whole:6.1f} x "
                  f"({ride.stats['steps']} steps, {ride.stats['contact_states']} contact states, "
                  f"{len(ride.events)} contact events) {verdict}", flush=True)


if __name__ == "__main__":
    main()
