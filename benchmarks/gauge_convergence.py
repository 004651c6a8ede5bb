"""Mesh convergence of the static stress per mm at the paper's gauges (issue 18, part 4).

For each mesh (section divisions / segments per coil, with the refined outer ring) the static
axial case (bottom seat fixed, top seat moved 1 mm, guided) is solved and the von Mises stress
per mm is read at the three gauges (inner side; 1.2 coils from each end, mid height), at the
exact surface point: interpolated from the averaged nodal stress of the element that holds it
(the model's gauges), from that element alone (D B u), and, for comparison, at the nearest
surface node. Prints a Markdown table (docs/validation.md).

    .venv/bin/python benchmarks/gauge_convergence.py [--meshes 12/16,12/24,...]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import coilspring as cs
from coilspring.models.gauges import gauge_positions
from coilspring.models.solid import MeshOptions, SolidModel


def measure(divisions: int, segments: int):
    spec = cs.presets.paper()
    t0 = time.perf_counter()
    model = SolidModel(spec, mesh=MeshOptions(divisions, segments))
    u = np.asarray(model.static_cases()["axial_case"]["displacement"]) * 1e-3  # 1 mm
    nodal = model.stress(u)
    row = {"dofs": model.mesh.statistics["dofs"], "k": model.static_stiffness()}
    for coils, angle, name in gauge_positions(spec):
        th = 2 * np.pi * coils
        row[name] = (float(model.von_mises(model.surface_stress(th, angle, u))[0]),
                     float(model.von_mises(model.surface_stress_in_element(th, angle, u))[0]),
                     float(model.von_mises(nodal[model.mesh.nearest_surface_node(th, angle)])[0]))
    row["seconds"] = time.perf_counter() - t0
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", default="12/16,12/24,12/32,12/48,18/36,18/48,24/64")
    args = ap.parse_args()
    names = [p[2] for p in gauge_positions(cs.presets.paper())]
    print("| mesh | DOFs | k [N/mm] | " + " | ".join(f"{n}: interpolated / element / nearest node [MPa/mm]"
                                                  for n in names) + " | s |")
    print("|---" * (4 + len(names)) + "|")
    for m in args.meshes.split(","):
        d, s = (int(x) for x in m.split("/"))
        r = measure(d, s)
        cells = [" / ".join(f"{v * 1e-6:.3f}" for v in r[n]) for n in names]
        print(f"| {m} | {r['dofs']} | {r['k'] * 1e-3:.2f} | " + " | ".join(cells) + f" | {r['seconds']:.0f} |",
              flush=True)


if __name__ == "__main__":
    main()
