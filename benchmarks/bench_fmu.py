"""Force element / FMU benchmark (issue 14): the spring stepped by a caller's clock.

Steps each model through the C ABI (benchmarks/bench_fmu_capi.c, compiled here against the
built libcoilspring_c) at 1 kHz communication over a 20 s linear 1-200 Hz sweep, and runs the
same model's Python simulate() on the same sweep in the same run:
  - chain N = 20 without contact      (target >= 2000x real time)
  - chain N = 20 with coil contact    (target >= 500x), two cases:
      "installed": preload 0.6 of the travel to solid, amplitude 0.005 of it: the coils clash only
                   where the sweep passes the spring's surge resonances (a bogie spring in service);
      "to solid":  preload 0.8, amplitude 0.25 of the travel: the sweep drives the chain to solid
                   and rattles it at up to 200 Hz on every cycle (the extreme case);
  - flexible, default mesh (the solid model's "medium" = the workbench's "default"), 24 modes,
    3 stress points (target >= 500x)
and the FMU driven by fmpy's Python loop (simulate_fmu; bounded by fmpy, reported only).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_fmu.py [--quick]

--quick: the coarse solid mesh and 5 s of sweep (a smoke run, not the figures).
Real-time factors are simulated time / CPU time of one thread (wall time in brackets). The
contact cases are cold runs, each in a fresh driver process, so that each pays for building its
contact states; the installed case takes the best of 3 such runs (this shared machine's noise only
ever adds time), the to-solid case (minutes) one.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import coilspring as cs  # noqa: E402
from coilspring.excitation import LinearSweep  # noqa: E402
from coilspring.io.fmu import export_fmu  # noqa: E402
from coilspring.io.reduced_model import ReducedModelFile  # noqa: E402
from coilspring.models.flexible import StressPoint  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FS = 1000.0


def capi_library():
    for d in sorted(ROOT.glob("build/*")):
        lib = d / "libcoilspring_c.so"
        if lib.exists():
            return lib
    raise SystemExit("libcoilspring_c.so not built: run scripts/test.sh (build/cpp) first")


def compile_driver(tmp):
    lib = capi_library()
    exe = Path(tmp) / "bench_capi"
    subprocess.run(["cc", "-O2", "-o", str(exe), str(ROOT / "benchmarks/bench_fmu_capi.c"), f"-I{ROOT / 'cpp/include'}",
                    f"-L{lib.parent}", "-lcoilspring_c", f"-Wl,-rpath,{lib.parent}", "-lm"], check=True)
    return exe


def capi_run(exe, path, duration, amplitude, preload, repeat=3, processes=1):
    """Best CPU and wall time of `repeat` runs in one driver process, best over `processes`
    processes (a fresh process per run keeps each run cold: it builds its contact states)."""
    best = (np.inf, np.inf, 0)
    for _ in range(processes):
        out = subprocess.run([str(exe), str(path), str(FS), str(duration), repr(amplitude), repr(preload), str(repeat)],
                             check=True, capture_output=True, text=True).stdout.split()
        best = min(best, (float(out[0]), float(out[1]), int(out[4])))
    return best


def python_run(simulate, repeat=2):
    best = (np.inf, np.inf)
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        simulate()
        best = min(best, (time.process_time() - c0, time.perf_counter() - w0))
    return best


def fmpy_run(fmu_path, duration, amplitude):
    from fmpy import simulate_fmu

    t = np.arange(int(duration * FS) + 1) / FS
    sweep = LinearSweep(amplitude, 1.0, 200.0, duration, fade_in=0.1)
    s, v, _ = sweep.evaluate(t)
    sig = np.array(list(zip(t, s, v)), dtype=[("time", float), ("top.uz", float), ("top.vz", float)])
    w0, c0 = time.perf_counter(), time.process_time()
    simulate_fmu(str(fmu_path), stop_time=duration, step_size=1 / FS, output_interval=1 / FS, input=sig,
                 output=["top.Fz"])
    return time.process_time() - c0, time.perf_counter() - w0


def line(label, duration, cpu, wall, target=None):
    ratio = duration / cpu
    mark = "" if target is None else f"  target {target}x: {'met' if ratio >= target else 'NOT met'}"
    print(f"  {label:<44} {ratio:9.1f}x real time per CPU s ({duration / wall:8.1f}x wall)  "
          f"cpu {cpu * 1e3:8.1f} ms{mark}")
    return ratio


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--skip-to-solid", action="store_true",
                    help="leave out the chain driven to solid (minutes of CPU: 1.75 M contact events)")
    args = ap.parse_args()
    duration = 5.0 if args.quick else 20.0
    spec = cs.presets.paper()
    travel = cs.classical_figures(spec).travel_to_solid
    with tempfile.TemporaryDirectory() as tmp:
        exe = compile_driver(tmp)
        cases = []
        plain = cs.ChainModel(spec, n_masses=20, contact=False)
        cases.append(("chain N=20 without contact", plain, ReducedModelFile.from_chain(plain), 0.0, 1e-3, 2000, True, 1))
        chain = cs.ChainModel(spec, n_masses=20, contact=True)
        rm = ReducedModelFile.from_chain(chain)
        cases.append(("chain N=20 with contact, installed (0.6 + 0.005 travel)", chain, rm, 0.6 * travel,
                      0.005 * travel, 500, False, 3))
        if not args.skip_to_solid:
            cases.append(("chain N=20 with contact, to solid (0.8 + 0.25 travel)", chain, rm, 0.8 * travel,
                          0.25 * travel, 500, False, 1))
        mesh = "coarse" if args.quick else "default"
        solid = cs.SolidModel(spec, mesh=mesh)
        points = [StressPoint(1.2, 0.0, "end_coil_inner"), StressPoint(0.5 * spec.total_coils, 0.0, "mid_inner"),
                  StressPoint(0.5 * spec.total_coils, np.pi, "mid_outer")]
        flex = cs.FlexibleModel(solid, fmax=0.0, mode_count=24, points=points)
        cases.append((f"flexible {mesh} mesh, 24 modes, 3 points", flex, ReducedModelFile.from_flexible(flex), 0.0,
                      1e-3, 500, True, 1))
        print(f"Force element through the C ABI at {FS:g} Hz communication, {duration:g} s sweep 1-200 Hz "
              "(one thread); the same model's Python simulate() in the same run")
        for label, model, rm, preload, amp, target, through_fmpy, processes in cases:
            path = rm.write(Path(tmp) / "model.csrm")
            # The contact cases run cold: one run per process (the best of `processes`), so that
            # each pays its contact states' builds; the others the best of 3 in one process.
            slow = bool(rm.contacts)
            cpu, wall, events = capi_run(exe, path, duration, amp, preload, repeat=1 if slow else 3, processes=processes)
            runs = f", best of {processes} cold runs" if processes > 1 else ""
            print(f"{label}:" + (f" {events} contact events{runs}" if rm.contacts else ""))
            r_capi = line("C ABI stepping", duration, cpu, wall, target)
            sweep = LinearSweep(amp, 1.0, 200.0, duration, preload=-preload, fade_in=0.1)
            pc, pw = python_run(lambda: model.simulate(sweep, sample_rate=FS), repeat=1 if slow else 2)
            r_py = line("Python simulate() (exact, rtol 1e-6)", duration, pc, pw)
            print(f"  {'ratio C ABI / simulate()':<44} {r_capi / r_py:9.2f}")
            if not through_fmpy:
                continue
            fmu = export_fmu(rm, Path(tmp) / "spring.fmu", fmi_version=2, dofs="axial")
            fc, fw = fmpy_run(fmu, duration, amp)
            line("FMU through fmpy.simulate_fmu (Python loop)", duration, fc, fw)


if __name__ == "__main__":
    main()
