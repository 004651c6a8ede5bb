"""Mesh convergence of the contact seats (issue 18, part 2): the paper spring compressed between
two rigid plates in sticking contact, for each mesh (section divisions / segments per coil): the
seat force at the installed deflection, the tangent axial stiffness there, the first 8 preloaded
constrained frequencies, which nodes each plate closed, and what the solve cost (active-set
passes, Newton iterations, step cut-backs, seconds). Prints a Markdown table (docs/solid.md).

    .venv/bin/python benchmarks/contact_seats_convergence.py [--meshes 6/16,12/24] [--ends closed_ground]
"""
from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import coilspring as cs
from coilspring.models.solid import MeshOptions, SolidModel


def measure(spec, divisions: int, segments: int, deflection: str, steps: int):
    t0 = time.perf_counter()
    model = SolidModel(spec, mesh=MeshOptions(divisions, segments), preload=deflection, preload_steps=steps,
                       seats="contact")
    p = model.preload
    seconds = time.perf_counter() - t0
    theta = model.mesh.theta / (2 * np.pi)  # turns from the lower tip
    return {"dofs": model.mesh.statistics["dofs"], "force": p["force"], "k": model.static_stiffness(),
            "f": model.modes(n=8).frequencies,
            "bottom": sorted(theta[p["bottom_contact"]]), "top": sorted(theta[p["top_contact"]]),
            "passes": p["active_set_iterations"], "newton": p["iterations"], "cutbacks": p["cutbacks"],
            "seconds": seconds}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--meshes", default="6/16,12/16,12/24")
    ap.add_argument("--ends", default="closed", choices=("closed", "closed_ground"))
    ap.add_argument("--ground-arc", type=float, default=0.25, help="turns (closed_ground only)")
    ap.add_argument("--preload", default="50mm")
    ap.add_argument("--steps", type=int, default=4)
    args = ap.parse_args()
    spec = cs.presets.paper()
    if args.ends == "closed_ground":
        spec = dataclasses.replace(spec, ends="closed_ground", ground_arc=args.ground_arc)
    rows = []
    for item in args.meshes.split(","):
        d, s = (int(v) for v in item.split("/"))
        row = measure(spec, d, s, args.preload, args.steps)
        rows.append((item, row))
        print(f"{item}: {row['seconds']:.1f} s, F = {row['force']:.1f} N", flush=True)
    print(f"\nPaper spring, ends {args.ends}, contact seats (sticking), preload {args.preload} in {args.steps} steps\n")
    print("| mesh | DOFs | seat force [N] | k_t [N/mm] | f1..f8 [Hz] | closed nodes at [turns] bottom / top "
          "| passes / Newton / cut-backs | s |")
    print("|---|---|---|---|---|---|---|---|")
    for item, r in rows:
        where = lambda t: " ".join(f"{x:.3f}" for x in t)
        print(f"| {item} | {r['dofs']} | {r['force']:.1f} | {r['k'] / 1e3:.1f} | "
              f"{' '.join(f'{x:.2f}' for x in r['f'])} | {where(r['bottom'])} / {where(r['top'])} | "
              f"{r['passes']} / {r['newton']} / {r['cutbacks']} | {r['seconds']:.0f} |")
    last = rows[-1][1]
    print(f"\nChange against the last mesh ({rows[-1][0]}):")
    for item, r in rows[:-1]:
        df = 100 * (np.asarray(r["f"]) / last["f"] - 1)
        print(f"- {item}: force {100 * (r['force'] / last['force'] - 1):+.2f} %, k_t {100 * (r['k'] / last['k'] - 1):+.2f} %, "
              f"f1..f8 {' '.join(f'{x:+.2f}' for x in df)} %")


if __name__ == "__main__":
    main()
