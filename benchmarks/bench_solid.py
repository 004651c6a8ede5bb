#!/usr/bin/env python
"""Benchmark of the full-order solid model (issue 4) on the paper spring.

Two meshes: (a) the coarsest of our meshes whose first 8 constrained frequencies are within
0.2 % of the converged values (12/28), (b) a fine mesh of about 200k DOFs (for stress). For each:
mesh + assembly time, first 20 constrained modes, peak memory (each in its own process), and in
the same run scipy.sparse.linalg.eigsh (shift-invert, sigma = 0) on our matrices and CalculiX
(ccx, C3D10, *FREQUENCY) on the same mesh, with our time as a ratio to each.

    .venv/bin/python benchmarks/bench_solid.py [--threads 2] [--only a|a-ring|a24|b] [--repeat 3]
                                               [--skip-scipy] [--skip-ccx]

OPENBLAS_NUM_THREADS (and ccx's thread counts) are pinned to --threads (default 2). Ours and
scipy run --repeat times each, interleaved (ours, scipy, ours, ...), and their median modes times
are compared: single runs on this 2-core machine vary by 10-20 %. CalculiX runs once.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

# (a): 12/28 without the refined outer ring (47k DOFs) is the coarsest mesh within 0.2 % of the
# converged first 8 frequencies (0.18 %; 12/26 0.22 %, 12/24 0.29 %: docs/validation.md); the
# ring only serves surface stress, which is mesh (b)'s job. "a-ring" (12/28 with the ring, 84k
# DOFs, 0.16 %) and "a24" (12/24 with the ring, the first (a)) run only when asked (--only).
MESHES = {
    "a": dict(section_divisions=12, segments_per_coil=28, outer_ring_layers=0),
    "a-ring": dict(section_divisions=12, segments_per_coil=28),
    "a24": dict(section_divisions=12, segments_per_coil=24),
    "b": dict(section_divisions=18, segments_per_coil=36),
}
DEFAULT_RUN = ["a", "b"]
N_MODES = 20
TARGETS = {"a": {"build": 1.0, "modes": 3.0}, "a-ring": {"build": 1.0, "modes": 3.0}, "a24": {"build": 1.0, "modes": 3.0},
           "b": {"build": 5.0, "modes": 20.0, "memory_mb": 2048}}


def _model(label):
    import coilspring as cs
    from coilspring.models.solid import MeshOptions, SolidModel

    return SolidModel(cs.presets.paper(), mesh=MeshOptions(**MESHES[label]))


def _peak_mb():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def worker_ours(label):
    t0 = time.perf_counter()
    model = _model(label)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    modes = model.modes(N_MODES)
    t_modes = time.perf_counter() - t0
    return {"dofs": model.mesh.statistics["dofs"], "free_dofs": model._core.free_dof_count,
            "build": build, "timings": model.timings, "modes": t_modes,
            "frequencies": modes.frequencies.tolist(), "max_residual": float(modes.residuals.max()),
            "solver": modes.solver, "peak_mb": _peak_mb()}


def worker_scipy(label):
    import scipy.sparse.linalg as sla

    model = _model(label)
    Kr, Mr = model.reduced_matrices()
    nf = model._core.free_dof_count
    K, M = Kr[:nf, :nf].tocsc(), Mr[:nf, :nf].tocsc()
    t0 = time.perf_counter()
    w2 = sla.eigsh(K, k=N_MODES, M=M, sigma=0.0, which="LM", return_eigenvectors=False)
    t = time.perf_counter() - t0
    import numpy as np

    return {"modes": t, "frequencies": (np.sqrt(np.sort(w2)) / (2 * np.pi)).tolist(), "peak_mb": _peak_mb()}


def worker_ccx(label, threads):
    from coilspring.io import calculix

    model = _model(label)
    r = calculix.run_frequencies(model, N_MODES, threads=threads)
    return {"modes": r["seconds"], "frequencies": list(map(float, r["frequencies"]))}


def _median_run(runs):
    """The run with the median modes time (the lower middle one for an even count)."""
    return sorted(runs, key=lambda r: r["modes"])[(len(runs) - 1) // 2]


def _runs_note(runs):
    return "" if len(runs) < 2 else " (median of " + ", ".join(f"{r['modes']:.2f}" for r in runs) + ")"


def run_worker(kind, label, threads, timeout):
    cmd = [sys.executable, __file__, "--worker", kind, "--only", label, "--threads", str(threads)]
    t0 = time.perf_counter()
    # Own process group, so that a timeout also ends the worker's children (ccx).
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=os.environ.copy(), start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return {"timeout": timeout}
    if proc.returncode != 0:
        return {"error": stderr[-1500:], "wall": time.perf_counter() - t0}
    return json.loads(stdout.strip().splitlines()[-1])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--only", choices=sorted(MESHES))
    p.add_argument("--skip-scipy", action="store_true")
    p.add_argument("--skip-ccx", action="store_true")
    p.add_argument("--repeat", type=int, default=3, help="runs of ours and of scipy; their medians are compared")
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per peer run")
    p.add_argument("--worker", choices=["ours", "scipy", "ccx"], help=argparse.SUPPRESS)
    a = p.parse_args()
    os.environ["OPENBLAS_NUM_THREADS"] = str(a.threads)
    os.environ["OMP_NUM_THREADS"] = str(a.threads)
    if a.worker:
        r = {"ours": lambda: worker_ours(a.only), "scipy": lambda: worker_scipy(a.only),
             "ccx": lambda: worker_ccx(a.only, a.threads)}[a.worker]()
        print(json.dumps(r))
        return

    print(f"solid benchmark: paper spring, {N_MODES} constrained modes, OPENBLAS_NUM_THREADS={a.threads}, "
          f"load average {os.getloadavg()[0]:.1f} at start")
    if a.repeat < 1:
        p.error("--repeat must be >= 1")
    for label in ([a.only] if a.only else DEFAULT_RUN):
        our_runs, scipy_runs = [], []
        for _ in range(a.repeat):  # interleaved, so that both see the same machine
            our_runs.append(run_worker("ours", label, a.threads, a.timeout))
            if not a.skip_scipy:
                scipy_runs.append(run_worker("scipy", label, a.threads, a.timeout))
        failed = [r for r in our_runs if "dofs" not in r]
        if failed:
            print(f"mesh {label}: our run failed: {failed[0]}")
            continue
        ours = _median_run(our_runs)
        t = TARGETS[label]
        tm = ours["timings"]
        print(f"\nmesh ({label}) {MESHES[label]}: {ours['dofs']} DOFs ({ours['free_dofs']} free)")
        print(f"  ours  mesh+assembly {ours['build']:.2f} s (mesh {tm['mesh']:.2f}, assembly {tm['assembly']:.2f}, "
              f"seat ties {tm['reduction']:.2f}) [target < {t['build']} s]")
        print(f"  ours  first {N_MODES} modes {ours['modes']:.2f} s [target < {t['modes']} s]"
              + _runs_note(our_runs) + f", max residual {ours['max_residual']:.1e}, peak memory {ours['peak_mb']:.0f} MB"
              + (f" [target < {t['memory_mb']} MB]" if "memory_mb" in t else ""))
        print(f"  ours  solver: {ours['solver']} of K_ff (CHOLMOD supernodal; two domains on two threads when the "
              "separator is small; ordering AMD below 100k rows, METIS above)")
        print("  ours  frequencies [Hz]: " + " ".join(f"{f:.3f}" for f in ours["frequencies"][:8]) + " ...")
        peers = []
        if not a.skip_scipy:
            done = [r for r in scipy_runs if "modes" in r]
            scipy = dict(_median_run(done), note=_runs_note(done)) if len(done) == len(scipy_runs) else \
                next(r for r in scipy_runs if "modes" not in r)
            peers.append(("scipy eigsh (SuperLU shift-invert)", scipy))
        if not a.skip_ccx:
            peers.append(("CalculiX ccx C3D10", run_worker("ccx", label, a.threads, a.timeout)))
        for name, r in peers:
            if "timeout" in r:
                print(f"  {name}: did not finish in {r['timeout']:.0f} s -> ratio > {r['timeout'] / ours['modes']:.1f}x")
            elif "error" in r:
                print(f"  {name}: failed: {r['error']}")
            else:
                import numpy as np

                dev = np.max(np.abs(np.array(r["frequencies"][:8]) / np.array(ours["frequencies"][:8]) - 1))
                print(f"  {name}: {N_MODES} modes {r['modes']:.2f} s{r.get('note', '')} -> ours is "
                      f"{r['modes'] / ours['modes']:.2f}x faster (target >= 3x); first 8 frequencies differ by "
                      f"<= {100 * dev:.4f} %")
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
