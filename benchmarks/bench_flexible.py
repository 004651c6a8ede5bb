"""Benchmark of the flexible spring (issues 5 and 15) on the paper spring, as a new user runs it.

For each mesh, in a fresh process: ``SolidModel(spec, mesh)``, ``FlexibleModel(solid, fmax=1000)``
with stress at 3 points, then a 4000-point harmonic curve (1-200 Hz) with the stresses at those
points; the time of each phase, the whole job and the peak memory (ru_maxrss) of the process.
Meshes: "a" = 12/28 without the outer ring (~47k DOFs), "medium" (~73k), "fine" (~198k).

Peers in the same run (each in its own process, on the same K and M):
  - scipy: ``splu`` of K_ii (one factorization), ``eigsh`` shift-invert at sigma = 0 on it for the
    same number of fixed-interface modes, constraint modes Psi = -K_ii^-1 K_ib on the same factor
    and M_hat = Phi^T M Phi: the reduction, against ours (``--scipy`` meshes; default fine);
  - numpy: the 4000-point harmonic of the same reduced model as a loop of dense complex solves
    (``np.linalg.solve`` per frequency) and as one batched solve, K_p only (no stresses).

Targets (issue 15): whole job < 3 s (a), < 6 s (medium), < 20 s (fine); peak memory < 2 GB at
fine; our reduction >= 3x faster than the scipy reduction at fine; stress modes <= 20 % of the
reduction; harmonic with stress at 3 points < 50 ms.

    OPENBLAS_NUM_THREADS=2 .venv/bin/python benchmarks/bench_flexible.py [--mesh a medium fine]
        [--repeat 3] [--scipy fine] [--sweep]

``--repeat`` runs each mesh's job that many times (fresh processes) and prints each run and the
median. ``--sweep`` adds the 20 s time-domain sweep of issue 5 (target >= 10x real time).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "2")

import numpy as np  # noqa: E402

MESHES = {
    "a": dict(section_divisions=12, segments_per_coil=28, outer_ring_layers=0),
    "medium": "medium",
    "fine": "fine",
}
TARGET_JOB = {"a": 3.0, "medium": 6.0, "fine": 20.0}
FREQUENCIES = np.linspace(1.0, 200.0, 4000)
FMAX = 1000.0


def _peak_mb():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _points(spec):
    from coilspring.models.flexible import StressPoint, default_points

    return default_points(spec) + [StressPoint(1.2, np.pi, "end_coil_outer")]


def _solid(label):
    import coilspring as cs
    from coilspring.models.solid import MeshOptions, SolidModel

    mesh = MESHES[label]
    return SolidModel(cs.presets.paper(), mesh=MeshOptions(**mesh) if isinstance(mesh, dict) else mesh)


def worker_job(label, sweep):
    import coilspring as cs
    from coilspring.models.flexible import FlexibleModel

    t_start, c_start = time.perf_counter(), time.process_time()
    solid = _solid(label)
    t_build, c_build = time.perf_counter() - t_start, time.process_time() - c_start
    t0, c0 = time.perf_counter(), time.process_time()
    flex = FlexibleModel(solid, fmax=FMAX, points=_points(cs.presets.paper()))
    t_flex, c_flex = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    h = flex.harmonic(FREQUENCIES)
    t_harm, c_harm = time.perf_counter() - t0, time.process_time() - c0
    t_job, c_job = time.perf_counter() - t_start, time.process_time() - c_start
    out = {"dofs": int(solid.mesh.statistics["dofs"]), "build": t_build, "flexible": t_flex,
           "reduction": flex.timings["reduction"], "stress_modes": flex.timings["stress_modes"], "harmonic": t_harm,
           "job": t_job, "peak_mb": _peak_mb(), "modes": len(flex.frequencies), "size": flex.size,
           "frequencies": flex.frequencies.tolist(), "kp1": float(h.point[0].real),
           "vm_peak": float(np.max(h.stress["von_mises"])),
           "cpu": {"build": c_build, "flexible": c_flex, "harmonic": c_harm, "job": c_job}}
    # The harmonic again in the warm process (the first call pays imports and page faults).
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        flex.harmonic(FREQUENCIES)
        times.append(time.perf_counter() - t0)
    out["harmonic_warm"] = float(np.median(times))
    out["harmonic_peer"] = numpy_harmonic(flex)
    if sweep:
        from coilspring.excitation import LinearSweep

        t0 = time.perf_counter()
        sim = flex.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=20.0), sample_rate=2000.0)
        out["sweep"] = time.perf_counter() - t0
        out["sweep_steps"] = int(sim.stats["steps"])
    return out


def numpy_harmonic(flex):
    """The same reduced harmonic problem (bottom fixed, top uz driven, loss factor) in numpy:
    a loop of dense complex solves, and one batched solve; K_p only."""
    p, top, _ = flex._prescribed()
    f = [c for c in range(flex.size) if c not in p]
    K, M, eta = flex.stiffness, flex.mass, flex.loss_factor
    Kff, Mff = K[np.ix_(f, f)], M[np.ix_(f, f)]
    kfd, mfd = K[f, top], M[f, top]
    w = 2 * np.pi * FREQUENCIES
    ks = 1.0 + 1j * eta
    t0, c0 = time.perf_counter(), time.process_time()
    kp_loop = np.empty(len(w), complex)
    for i, wi in enumerate(w):
        s = np.linalg.solve(ks * Kff - wi * wi * Mff, -(ks * kfd - wi * wi * mfd))
        kp_loop[i] = ks * (K[top, top] + K[top, f] @ s) - wi * wi * (M[top, top] + M[top, f] @ s)
    t_loop, c_loop = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    D = ks * Kff[None] - (w * w)[:, None, None] * Mff[None]
    rhs = -(ks * kfd[None] - (w * w)[:, None] * mfd[None])
    s = np.linalg.solve(D, rhs[..., None])[..., 0]
    kp_batch = ks * (K[top, top] + s @ K[top, f]) - w * w * (M[top, top] + s @ M[top, f])
    t_batch, c_batch = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    ours = flex.harmonic(FREQUENCIES).point
    t_ours, c_ours = time.perf_counter() - t0, time.process_time() - c0
    return {"loop": t_loop, "batched": t_batch, "ours": t_ours, "cpu_loop": c_loop, "cpu_batched": c_batch, "cpu_ours": c_ours, "kp_deviation": float(np.max(np.abs(kp_loop / ours - 1))),
            "batch_deviation": float(np.max(np.abs(kp_batch / ours - 1)))}


def worker_scipy(label, nq):
    """The reduction with scipy on our K and M (the tied model; interface = the 12 masters)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    solid = _solid(label)
    Kr, Mr = solid.reduced_matrices()
    nf = solid._core.free_dof_count
    Kr, Mr = sp.csc_matrix(Kr), sp.csc_matrix(Mr)
    Kii, Mii = Kr[:nf, :nf].tocsc(), Mr[:nf, :nf].tocsc()
    Kib, Mib, Mbb = Kr[:nf, nf:].toarray(), Mr[:nf, nf:].toarray(), Mr[nf:, nf:].toarray()
    c_start = time.process_time()
    t0 = time.perf_counter()
    lu = sla.splu(Kii)
    t_factor = time.perf_counter() - t0
    t0 = time.perf_counter()
    op = sla.LinearOperator(Kii.shape, matvec=lu.solve, dtype=float)
    w2, X = sla.eigsh(Kii, k=nq, M=Mii, sigma=0.0, which="LM", OPinv=op)
    t_eig = time.perf_counter() - t0
    t0 = time.perf_counter()
    Psi = -lu.solve(Kib)
    MPsi = Mii @ Psi + Mib
    Mhat_bb = Mbb + Mib.T @ Psi + Psi.T @ MPsi
    Mhat_bq = MPsi.T @ X
    t_red = time.perf_counter() - t0
    return {"cpu": time.process_time() - c_start, "factor": t_factor, "eigsh": t_eig, "constraint_and_mass": t_red, "total": t_factor + t_eig + t_red,
            "frequencies": (np.sqrt(np.sort(w2)) / (2 * np.pi)).tolist(), "peak_mb": _peak_mb(),
            "checksum": float(np.abs(Mhat_bb).sum() + np.abs(Mhat_bq).sum())}


def run_worker(*args):
    env = dict(os.environ)
    r = subprocess.run([sys.executable, __file__, "--worker", *args], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"worker {args} failed:\n{r.stdout}\n{r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", nargs="+", choices=list(MESHES), default=list(MESHES))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scipy", nargs="*", choices=list(MESHES), default=["fine"],
                    help="meshes on which the scipy reduction runs as a peer (none: --scipy)")
    ap.add_argument("--sweep", action="store_true", help="also the 20 s sweep through the dynamics engine")
    ap.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        kind, label = args.worker[0], args.worker[1]
        if kind == "job":
            print(json.dumps(worker_job(label, args.worker[2] == "1")))
        else:
            print(json.dumps(worker_scipy(label, int(args.worker[2]))))
        return

    print(f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}; 4000-point harmonic 1-200 Hz, fmax {FMAX:g} Hz, stress at 3 points")
    for label in args.mesh:
        runs = [run_worker("job", label, "1" if args.sweep else "0") for _ in range(args.repeat)]
        med = {k: float(np.median([r[k] for r in runs])) for k in
               ("build", "reduction", "stress_modes", "flexible", "harmonic", "harmonic_warm", "job", "peak_mb")}
        r0 = runs[0]
        print(f"\nmesh {label}: {r0['dofs']} DOFs, {r0['modes']} fixed-interface modes below {FMAX:g} Hz, "
              f"reduced size {r0['size']}")
        for i, r in enumerate(runs):
            if "cpu" in r:
                c = r["cpu"]
                print(f"  run {i + 1} CPU time (all threads): build {c['build']:.2f} s, FlexibleModel {c['flexible']:.2f} s, "
                      f"harmonic {c['harmonic'] * 1e3:.1f} ms, whole job {c['job']:.2f} s")
            print(f"  run {i + 1}: build {r['build']:.2f} s, CB reduction {r['reduction']:.2f} s, stress modes "
                  f"{r['stress_modes'] * 1e3:.1f} ms, FlexibleModel {r['flexible']:.2f} s, harmonic {r['harmonic'] * 1e3:.1f} ms "
                  f"(warm {r['harmonic_warm'] * 1e3:.1f} ms), whole job {r['job']:.2f} s, peak {r['peak_mb']:.0f} MB")
        print(f"  median: build {med['build']:.2f} s, reduction {med['reduction']:.2f} s, stress modes "
              f"{med['stress_modes'] * 1e3:.1f} ms ({100 * med['stress_modes'] / med['reduction']:.2f} % of the reduction, "
              f"target <= 20 %), harmonic {med['harmonic'] * 1e3:.1f} ms / warm {med['harmonic_warm'] * 1e3:.1f} ms "
              f"[target < 50 ms], whole job {med['job']:.2f} s [target < {TARGET_JOB[label]:g} s: "
              f"{'met' if med['job'] < TARGET_JOB[label] else 'MISSED'}], peak memory {med['peak_mb']:.0f} MB"
              + (f" [target < 2048 MB: {'met' if med['peak_mb'] < 2048 else 'MISSED'}]" if label == "fine" else ""))
        hp = r0["harmonic_peer"]
        print(f"  numpy peer, same reduced model, K_p only: loop of solves {hp['loop'] * 1e3:.1f} ms, batched "
              f"{hp['batched'] * 1e3:.1f} ms (K_p agrees with ours to {hp['kp_deviation']:.1e} / "
              f"{hp['batch_deviation']:.1e}); ours with stresses (warm) / loop = "
              f"{med['harmonic_warm'] / hp['loop']:.3f}")
        if "cpu_loop" in hp:
            print(f"    same run, CPU time: numpy loop {hp['cpu_loop'] * 1e3:.1f} ms, batched {hp['cpu_batched'] * 1e3:.1f} ms, "
                  f"ours with stresses {hp['cpu_ours'] * 1e3:.1f} ms (wall {hp['ours'] * 1e3:.1f} ms)")
        if args.sweep:
            print(f"  sweep 20 s: {np.median([r['sweep'] for r in runs]):.2f} s -> "
                  f"{20.0 / np.median([r['sweep'] for r in runs]):.1f}x real time [target >= 10x]")
        if label in (args.scipy or []):
            s = run_worker("scipy", label, str(r0["modes"]))
            dev = np.max(np.abs(np.array(s["frequencies"]) / np.array(r0["frequencies"]) - 1))
            print(f"  scipy reduction (splu + eigsh on it + constraint modes + M_hat): factor {s['factor']:.2f} s, "
                  f"eigsh {s['eigsh']:.2f} s, rest {s['constraint_and_mass']:.2f} s, total {s['total']:.2f} s, "
                  f"peak {s['peak_mb']:.0f} MB; frequencies agree to {dev:.1e}")
            ratio = s["total"] / med["reduction"]
            print(f"  ratio scipy / ours (reduction, our median): {ratio:.2f}x [target >= 3x: "
                  f"{'met' if ratio >= 3 else 'MISSED'}]")
            if "cpu" in r0:
                c_ours = float(np.median([r["cpu"]["flexible"] for r in runs]))
                print(f"    CPU time: scipy reduction {s['cpu']:.2f} s, our whole FlexibleModel (reduction, stress "
                      f"modes, labels) {c_ours:.2f} s: {s['cpu'] / c_ours:.2f}x")
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
