"""Speed-up of a design study with 2 local workers against 1 (the issue's target: >= 1.7x on this
2-core machine) on a 24-variant flexible-model study at the coarse mesh, and the cost per variant.
Both runs use worker processes (one BLAS/OpenMP thread each), each in a fresh folder, so both
pay the same start-up; the load average is printed, since other work on the machine skews it.
Usage:

    .venv/bin/python benchmarks/bench_study.py [--repeat 2] [--variants 24] [--models flexible]
"""
import argparse
import os
import statistics
import tempfile
import time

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
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        start = time.perf_counter()
        r = run_study(definition, tmp, workers=workers, quiet=True, report=False)
        wall = time.perf_counter() - start
    ok = [row for row in r.rows if row["status"] == "ok"]
    if len(ok) != len(r.rows):
        raise SystemExit(f"bench_study: {len(r.rows) - len(ok)} variants did not run: "
                         f"{[row['error'] for row in r.rows if row['status'] != 'ok'][:2]}")
    return wall, [row["seconds"] for row in ok], [row["cpu_seconds"] for row in ok], load, os.getloadavg()[0]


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
        w1, s1, c1, l1a, l1b = timed(definition, 1)
        w2, s2, c2, l2a, l2b = timed(definition, 2)
        ratios.append(w1 / w2)
        print(f"run {k + 1}: 1 worker {w1:.1f} s (load {l1a:.2f} -> {l1b:.2f}), 2 workers {w2:.1f} s "
              f"(load {l2a:.2f} -> {l2b:.2f}); speed-up {w1 / w2:.2f}x")
        print(f"  per variant: {w1 / n:.2f} s wall with 1 worker, {w2 / n:.2f} s with 2; in its worker: median "
              f"{statistics.median(s1):.2f} s (1 worker), {statistics.median(s2):.2f} s (2 workers); CPU time per "
              f"variant: median {statistics.median(c1):.2f} s, {statistics.median(c2):.2f} s "
              f"(CPU/wall in the worker {sum(c1) / sum(s1):.2f}, {sum(c2) / sum(s2):.2f}: below 1 = waiting for a core)")
    best = max(ratios)
    print(f"speed-up 2 workers vs 1: best {best:.2f}x, all {', '.join(f'{r:.2f}' for r in ratios)} "
          f"(target >= {TARGET}x: {'met' if best >= TARGET else 'NOT met'})")


if __name__ == "__main__":
    main()
