"""Speed-up of a design study with 2 local workers against 1 (the issue's target: >= 1.7x on this
2-core machine) on a 24-variant flexible-model study at the coarse mesh, and the cost per variant.
Both runs use worker processes (one BLAS/OpenMP thread each), each in a fresh folder, so both
pay the same start-up; the load average is printed, since other work on the machine skews it,
and the CPU times (the cost without the others' load): per variant, and of the worker processes
outside their variants (interpreter start and imports). Run it on an idle machine (`uptime`).
Usage:

    .venv/bin/python benchmarks/bench_study.py [--repeat 2] [--variants 24] [--models flexible]
"""
import argparse
import json
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

import coilspring as cs
from coilspring.study import make_definition, parse_vary, run_study

TARGET = 1.7


def study(models, n):
    """4 wire diameters x n/4 active-coil counts of the paper spring (all valid)."""
    per = n // 4
    return make_definition(cs.presets.paper().to_dict(),
                           [parse_vary("wire_diameter=0.038:0.042:4"), parse_vary(f"active_coils=3.5:3.75:{per}")],
                           models=models, mesh="coarse", name="bench")


def timed(definition, workers):
    """One study in a fresh folder: its wall time, each variant's wall and CPU time in its worker,
    the CPU time of the worker processes (start-up included) and of this process, and the load."""
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        children, me = resource.getrusage(resource.RUSAGE_CHILDREN), resource.getrusage(resource.RUSAGE_SELF)
        start = time.perf_counter()
        r = run_study(definition, tmp, workers=workers, quiet=True, report=False)
        wall = time.perf_counter() - start
        children2, me2 = resource.getrusage(resource.RUSAGE_CHILDREN), resource.getrusage(resource.RUSAGE_SELF)
        threads = {json.loads(p.read_text())["worker"].get("threads") for p in (Path(tmp) / "variants").glob("*.json")}
    ok = [row for row in r.rows if row["status"] == "ok"]
    if len(ok) != len(r.rows):
        raise SystemExit(f"bench_study: {len(r.rows) - len(ok)} variants did not run: "
                         f"{[row['error'] for row in r.rows if row['status'] != 'ok'][:2]}")
    cpu = lambda a, b: (b.ru_utime + b.ru_stime) - (a.ru_utime + a.ru_stime)
    return dict(wall=wall, seconds=[row["seconds"] for row in ok], cpu=[row["cpu_seconds"] for row in ok],
                workers_cpu=cpu(children, children2), parent_cpu=cpu(me, me2), load=(load, os.getloadavg()[0]),
                threads=threads)


def describe(name, m, workers, n):
    """Where the wall time went: the variants' own time per worker and the rest (start-up of the
    worker processes, the end of the study, waiting for a core)."""
    own = sum(m["seconds"]) / workers
    start_up = m["workers_cpu"] - sum(m["cpu"])
    print(f"  {name}: {m['wall']:.1f} s wall (load {m['load'][0]:.2f} -> {m['load'][1]:.2f}); per variant in its "
          f"worker: median {statistics.median(m['seconds']):.2f} s wall, {statistics.median(m['cpu']):.2f} s CPU "
          f"(CPU/wall {sum(m['cpu']) / sum(m['seconds']):.2f}: below 1 = waiting for a core); variants "
          f"{own:.1f} s per worker, the rest {m['wall'] - own:.1f} s; worker CPU outside variants (start-up) "
          f"{start_up:.1f} s in all, this process {m['parent_cpu']:.2f} s; worker threads {sorted(m['threads'], key=str)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="pairs of runs (1 worker, 2 workers)")
    parser.add_argument("--variants", type=int, default=24, help="a multiple of 4 (default 24)")
    parser.add_argument("--models", default="flexible")
    args = parser.parse_args()
    definition = study(tuple(args.models.split(",")), args.variants)
    n = len(definition.variables[0].levels()) * len(definition.variables[1].levels())
    print(f"coilspring study: {n} variants, models {args.models}, mesh coarse, {os.cpu_count()} CPUs")
    ratios = []
    for k in range(args.repeat):
        one = timed(definition, 1)
        two = timed(definition, 2)
        ratios.append(one["wall"] / two["wall"])
        print(f"run {k + 1}: 1 worker {one['wall']:.1f} s, 2 workers {two['wall']:.1f} s; speed-up {ratios[-1]:.2f}x; "
              f"per variant {one['wall'] / n:.2f} s wall with 1 worker, {two['wall'] / n:.2f} s with 2")
        describe("1 worker", one, 1, n)
        describe("2 workers", two, 2, n)
    best = max(ratios)
    print(f"speed-up 2 workers vs 1: best {best:.2f}x, all {', '.join(f'{r:.2f}' for r in ratios)} "
          f"(target >= {TARGET}x: {'met' if best >= TARGET else 'NOT met'})")


if __name__ == "__main__":
    main()
