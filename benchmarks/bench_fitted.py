"""Benchmark of the fitted state-space spring (issue 16) on the paper spring.

Prints, for one mesh level of the flexible model it is fitted to (default: "default"):
  - the fit (1-200 Hz at 0.25 Hz, 2 % tolerance, <= 30 states): time, states per channel,
    max |K_fit - K| / max(|K|, k) on and between the fitted frequencies (target <= 2 %);
  - a 10 s linear sweep 1-200 Hz (faded in over 0.2 s) at 2000 Hz through both elements, in
    the same run, medians of --repeat: the Craig-Bampton element in the dynamics engine
    (engine time from its stats, and its whole simulate call with stress recovery) and the
    fitted element (its whole simulate call), per output step, and their ratio (target: the
    fitted step at least 5x cheaper);
  - the sweeps' agreement: windowed rms difference of F_bottom away from resonances.

    .venv/bin/python benchmarks/bench_fitted.py [--mesh default] [--repeat 5]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from coilspring import presets
from coilspring.excitation import LinearSweep
from coilspring.models import registry
from coilspring.models.fitted import FittedSpring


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

    ex = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=args.duration, fade_in=0.2)
    fitted.simulate(ex, sample_rate=2000.0)  # warm-up (imports)
    engine, flex_call, fit_call = [], [], []
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        a = flex.simulate(ex, sample_rate=2000.0)
        flex_call.append(time.perf_counter() - t0)
        engine.append(float(a.stats["wall_seconds"]))
        t0 = time.perf_counter()
        b = fitted.simulate(ex, sample_rate=2000.0)
        fit_call.append(time.perf_counter() - t0)
    steps = len(a.t) - 1
    us = lambda v: 1e6 * float(np.median(v)) / steps
    print(f"sweep {args.duration:g} s at 2000 Hz ({steps} steps), medians of {len(engine)}:")
    print(f"  Craig-Bampton element: engine {us(engine):.2f} us/step, whole simulate {us(flex_call):.2f} us/step")
    print(f"  fitted element ({fitted.order} states, {b.stats['steps']} internal steps): "
          f"whole simulate {us(fit_call):.2f} us/step")
    print(f"  ratio CB/fitted: {np.median(engine) / np.median(fit_call):.2f}x (engine only), "
          f"{np.median(flex_call) / np.median(fit_call):.2f}x (whole calls); target >= 5x")

    window, worst, checked = 200, 0.0, 0
    modes = flex.frequencies
    for i in range(int(0.25 * 2000), len(a.t) - window, window):
        sl = slice(i, i + window)
        lo, hi = a.frequency[sl].min(), a.frequency[sl].max()
        margin = np.maximum(0.03 * modes, 2.0)
        if np.any((modes + margin > lo) & (modes - margin < hi)):
            continue
        rms = np.sqrt(np.mean(a.force_bottom[sl] ** 2))
        worst = max(worst, np.sqrt(np.mean((a.force_bottom[sl] - b.force_bottom[sl]) ** 2)) / rms)
        checked += 1
    print(f"  F_bottom, fitted vs flexible, away from resonances ({checked} windows of 0.1 s): "
          f"worst rms difference {worst:.3%} (target <= 2 %)")


if __name__ == "__main__":
    main()
