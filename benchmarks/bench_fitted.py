"""Benchmark of the fitted state-space spring (issue 16) on the paper spring.

Prints, for one mesh level of the flexible model it is fitted to (default: "default"):
  - the fit (1-200 Hz at 0.25 Hz, 2 % tolerance, <= 30 states): time, states per channel,
    max |K_fit - K| / max(|K|, k) on and between the fitted frequencies (target <= 2 %);
  - the cost of one time step of each element doing the same job (advance the state over a
    communication step of a cubic seat motion and give the seat forces), both in C++ and in
    the same run, best of --repeat:
      (a) through the C ABI, one cs_element_do_step + cs_element_seat_forces per step, driven
          by the same C loop (benchmarks/bench_fmu_capi.c) at 1 kHz over a 2 s sweep: the
          Craig-Bampton element (the flexible model's reduced-model file, its 12 seat DOFs,
          no stress points) and the fitted element (kind "fitted"), CPU time of the process;
      (b) inside each model's simulate() of a 10 s sweep at 2000 Hz: the engine's exact
          integration of the Craig-Bampton model (its stats) and the fitted element's C++
          stepping loop (its stats), both wall time;
    target: the fitted step at least 5x cheaper (printed: met / NOT met);
  - the sweeps' agreement: windowed rms difference of F_bottom away from resonances.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_fitted.py [--mesh default] [--repeat 5]
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from coilspring import presets  # noqa: E402
from coilspring.excitation import LinearSweep  # noqa: E402
from coilspring.io.reduced_model import ReducedModelFile  # noqa: E402
from coilspring.models import registry  # noqa: E402
from coilspring.models.fitted import FittedSpring  # noqa: E402
from coilspring.workbench.sweep_windows import off_resonance_windows, windowed_rms_difference  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fmu import FS as CAPI_RATE, capi_run, compile_driver  # noqa: E402  (the C ABI driver)

TARGET = 5.0


def verdict(ratio):
    return f"target >= {TARGET:g}x: {'met' if ratio >= TARGET else 'NOT met'}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", default="default", choices=registry.MESH_LEVELS)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--duration", type=float, default=10.0)
    args = ap.parse_args()

    spec = presets.paper()
    t0 = time.perf_counter()
    flex = registry.build("flexible", spec, args.mesh).model
    print(f"flexible model ({args.mesh} mesh): {flex.size} reduced coordinates, "
          f"{len(flex.frequencies)} modes below {flex.fmax:g} Hz, built in {time.perf_counter() - t0:.1f} s")

    t0 = time.perf_counter()
    fitted = FittedSpring.from_model(flex)
    t_fit = time.perf_counter() - t0
    orders = {n: c.order for n, c in fitted.fit.channels.items()}
    print(f"fit: {t_fit:.2f} s, {fitted.order} states {orders}, passive {fitted.is_passive()}, "
          f"passivity enforced {fitted.fit.passivity_enforced}")
    k = flex.static_stiffness()
    print(f"  max error on the fitted grid: {fitted.fit.max_error():.4%} (target <= 2 %)")
    f = np.arange(1.0, 200.0, 0.25) + 0.125
    ref, h = flex.harmonic(f, viscous=True), fitted.harmonic(f)
    ep = np.abs(h.point - ref.point) / np.maximum(np.abs(ref.point), k)
    et = np.abs(h.transfer - ref.transfer) / np.maximum(np.abs(ref.transfer), k)
    print(f"  max error between the fitted frequencies: K_p {ep.max():.4%}, K_t {et.max():.4%}")

    # (a) one step through the C ABI, the same C loop for both elements
    # 2 s: over longer sweeps the CB element stops (at 4.0 s of a 5 s sweep, 12.19 s of a 20 s one: "more
    # than 2^24 steps per output interval", HermiteStepper; reported in issue 16 for issue 14)
    capi_duration, amplitude = 2.0, 1e-3
    with tempfile.TemporaryDirectory() as tmp:
        exe = compile_driver(tmp)
        full = ReducedModelFile.from_flexible(flex)  # without its stress points: the fitted element's job
        cb = ReducedModelFile(kind=full.kind, blocks=full.blocks, seat_dofs=full.seat_dofs, description=full.description)
        cb_path, fit_path = cb.write(Path(tmp) / "cb.csrm"), ReducedModelFile.from_fitted(fitted).write(Path(tmp) / "fit.csrm")
        cb_cpu, _, _ = capi_run(exe, cb_path, capi_duration, amplitude, 0.0, repeat=args.repeat)
        fit_cpu, _, _ = capi_run(exe, fit_path, capi_duration, amplitude, 0.0, repeat=args.repeat)
    n = int(round(capi_duration * CAPI_RATE))
    print(f"(a) one step through the C ABI ({CAPI_RATE:g} Hz, {capi_duration:g} s sweep, {n} steps; CPU time, "
          f"best of {args.repeat}):")
    print(f"  Craig-Bampton element ({cb.blocks['K_ff'].shape[0]} free coordinates, {len(cb.seat_dofs)} seat DOFs): "
          f"{1e6 * cb_cpu / n:.3f} us/step")
    print(f"  fitted element ({fitted.order} states, 2 seat DOFs): {1e6 * fit_cpu / n:.3f} us/step")
    print(f"  ratio CB/fitted: {cb_cpu / fit_cpu:.1f}x; {verdict(cb_cpu / fit_cpu)}")

    # (b) inside simulate(): engine integration against the fitted element's C++ loop
    ex = LinearSweep(amplitude=amplitude, f_start=1.0, f_end=200.0, duration=args.duration, fade_in=0.2)
    fitted.simulate(ex, sample_rate=2000.0)  # warm-up
    engine, engine_cpu, fit_loop, fit_call = [], [], [], []
    for _ in range(max(1, args.repeat)):
        c0 = time.process_time()
        a = flex.simulate(ex, sample_rate=2000.0)
        engine_cpu.append(time.process_time() - c0)
        engine.append(float(a.stats["wall_seconds"]))
        t0 = time.perf_counter()
        b = fitted.simulate(ex, sample_rate=2000.0)
        fit_call.append(time.perf_counter() - t0)
        fit_loop.append(float(b.stats["element_seconds"]))  # wall, as the engine's stats
    steps = len(a.t) - 1
    us = lambda v: 1e6 * float(np.min(v)) / steps
    print(f"(b) inside simulate(), {args.duration:g} s sweep at 2000 Hz ({steps} steps), best of {len(engine)}:")
    print(f"  Craig-Bampton model: engine integration {us(engine):.3f} us/step (wall, engine stats); "
          f"whole simulate {us(engine_cpu):.3f} us/step (CPU, with stress recovery)")
    print(f"  fitted element: C++ stepping {us(fit_loop):.3f} us/step (wall); whole simulate {us(fit_call):.3f} us/step "
          f"(wall, with the drive's evaluation in numpy)")
    r = np.min(engine) / np.min(fit_loop)
    print(f"  ratio engine/fitted stepping: {r:.1f}x; {verdict(r)}")

    windows = off_resonance_windows(a.frequency, flex.frequencies, 200, start=int(0.25 * 2000))
    diff = windowed_rms_difference(a.force_bottom, b.force_bottom, windows)
    print(f"  F_bottom, fitted vs flexible, away from resonances ({len(windows)} windows of 0.1 s): "
          f"worst rms difference {diff.max():.3%} (target <= 2 %)")


if __name__ == "__main__":
    main()
