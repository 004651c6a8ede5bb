"""Benchmark of the flexible spring (issue 5) on the paper spring.

Prints, for one mesh (default: the solid model's default mesh; --mesh coarse/default/fine or
--element-size):
  - Craig-Bampton reduction with every fixed-interface mode below 1000 Hz, and the stress modes
    at every node (target: under 30 s together);
  - the reduced harmonic analysis 1-200 Hz at 0.5 Hz (target: well under a second);
  - a 20 s linear sweep 1-200 Hz of the reduced model through the dynamics engine (target:
    at least 10 times faster than real time), and the sweep estimate vs the harmonic result;
  - in the same run, Exudyn's Craig-Bampton path (exudyn.FEM.FEMinterface.
    ComputeHurtyCraigBamptonModes, RBE2 interfaces = our rigid seat ties, scipy sparse LU +
    ARPACK) on our full K and M with the same two seat node sets and the same mode count, and
    our reduction time as a ratio to it.

Exudyn comes from PyPI: `.venv/bin/pip install exudyn` (the script says so when it is missing;
scripts/setup.sh does not install it, since only this benchmark needs it).

    OPENBLAS_NUM_THREADS=2 .venv/bin/python benchmarks/bench_flexible.py [--mesh default] [--no-exudyn]
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "2")

import numpy as np  # noqa: E402

from coilspring import presets  # noqa: E402
from coilspring.excitation import LinearSweep  # noqa: E402
from coilspring.models.flexible import FlexibleModel  # noqa: E402
from coilspring.workbench.frf import spectral_ratio_stiffness  # noqa: E402

def build_solid(args, spec):
    from coilspring.models.solid import MeshOptions, SolidModel

    mesh = MeshOptions(element_size=args.element_size) if args.element_size else args.mesh
    t0 = time.perf_counter()
    solid = SolidModel(spec, mesh=mesh)
    return solid, time.perf_counter() - t0


def exudyn_craig_bampton(solid, mode_count):
    try:
        import exudyn.FEM as FEM
    except ImportError:
        print("exudyn: not installed (.venv/bin/pip install exudyn); skipped")
        return None
    fem = FEM.FEMinterface()
    fem.nodes = {"Position": np.asarray(solid.mesh.nodes)}
    fem.stiffnessMatrix = solid.stiffness_matrix().tocsr()
    fem.massMatrix = solid.mass_matrix().tocsr()
    t0, c0 = time.perf_counter(), time.process_time()
    fem.ComputeHurtyCraigBamptonModes(boundaryNodesList=[list(solid.mesh.node_sets["bottom_seat"]),
                                                         list(solid.mesh.node_sets["top_seat"])],
                                      nEigenModes=mode_count, useSparseSolver=True,
                                      computationMode=FEM.HCBstaticModeSelection.RBE2,
                                      excludeRigidBodyMotion=False, verboseMode=False, timerTreshold=10**9)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    freqs = np.sqrt(np.abs(np.sort(fem.eigenValues)[:mode_count])) / (2 * np.pi)
    return seconds, cpu, freqs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", choices=["coarse", "medium", "fine"], default="medium",
                    help="solid model mesh (coilspring.models.solid.MESHES; medium = converged, the solid default)")
    ap.add_argument("--element-size", type=float, default=0.0, help="target element size [m] (overrides --mesh)")
    ap.add_argument("--fmax", type=float, default=1000.0)
    ap.add_argument("--sweep-seconds", type=float, default=20.0)
    ap.add_argument("--no-exudyn", action="store_true")
    args = ap.parse_args()
    spec = presets.paper()
    print(f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, load average {os.getloadavg()[0]:.2f}")

    solid, t_solid = build_solid(args, spec)
    st = solid.mesh.statistics
    print(f"solid model ({args.mesh}): {st['nodes']} nodes, {st['elements']} TET10, {st['dofs']} DOFs, "
          f"built in {t_solid:.1f} s")

    t0, c0 = time.perf_counter(), time.process_time()
    flex = FlexibleModel(solid, fmax=args.fmax)
    t_total, c_total = time.perf_counter() - t0, time.process_time() - c0
    nq = len(flex.frequencies)
    print(f"reduction: {nq} fixed-interface modes below {args.fmax:g} Hz + 12 interface DOFs; "
          f"CB {flex.timings['reduction']:.2f} s, stress modes ({len(flex.mesh_nodes)} nodes x 6) "
          f"{flex.timings['stress_modes']:.2f} s, total with set-up {t_total:.2f} s wall, {c_total:.2f} s CPU "
          f"[target < 30 s]")
    print("  first modes [Hz]: " + ", ".join(f"{f:.1f} ({l[0]})" for f, l in zip(flex.frequencies[:8], flex.mode_labels)))

    f = np.arange(1.0, 200.0 + 1e-9, 0.5)
    t0 = time.perf_counter()
    h = flex.harmonic(f)
    t_h = time.perf_counter() - t0
    print(f"harmonic: {len(f)} frequencies 1-200 Hz with stresses at {len(flex.point_names)} points in "
          f"{t_h * 1e3:.1f} ms  [target well under 1 s]; K_p(1 Hz) = {h.point[0].real / 1e3:.1f} kN/m")

    T = args.sweep_seconds
    sweep = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=T)
    t0, c0 = time.perf_counter(), time.process_time()
    sim = flex.simulate(sweep, sample_rate=2000.0, rtol=1e-6)
    t_sim, c_sim = time.perf_counter() - t0, time.process_time() - c0
    print(f"sweep: {T:g} s 1-200 Hz simulated in {t_sim:.2f} s wall (engine {sim.stats['wall_seconds']:.2f} s, "
          f"{sim.stats['steps']} steps, {c_sim:.2f} s CPU): {T / t_sim:.1f}x real time (wall), {T / c_sim:.1f}x (CPU)  "
          f"[target >= 10x]")
    fe = np.arange(5.0, 195.0, 5.0)
    est = spectral_ratio_stiffness(sim.t, sim.displacement, sim.force_top, frequencies=fe)
    hv = flex.harmonic(fe, viscous=True)
    err = np.abs(est.stiffness / hv.point - 1)
    reso = np.min(np.abs(fe[:, None] - flex.frequencies[None, :]), axis=1) < 5.0
    print(f"  sweep K_p vs harmonic: max deviation {100 * err[~reso].max():.2f} % away from resonances "
          f"(> 5 Hz from a mode), {100 * err[reso].max() if reso.any() else 0:.1f} % near them")

    if not args.no_exudyn:
        r = exudyn_craig_bampton(solid, nq)
        if r is not None:
            t_ex, c_ex, f_ex = r
            dev = np.max(np.abs(f_ex / flex.frequencies - 1))
            print(f"exudyn ComputeHurtyCraigBamptonModes (RBE2, {nq} modes): {t_ex:.2f} s wall, {c_ex:.2f} s CPU; "
                  f"frequencies agree with ours to {dev:.1e}")
            print(f"ratio: our reduction {flex.timings['reduction']:.2f} s / exudyn {t_ex:.2f} s = "
                  f"{flex.timings['reduction'] / t_ex:.3f} (with stress modes: "
                  f"{(flex.timings['reduction'] + flex.timings['stress_modes']) / t_ex:.3f}); CPU: ours (all) "
                  f"{c_total:.2f} s / exudyn {c_ex:.2f} s = {c_total / c_ex:.3f}")
    print(f"load average at the end {os.getloadavg()[0]:.2f} (2 cores)")


if __name__ == "__main__":
    main()
