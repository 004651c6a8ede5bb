"""Chain benchmark (issue 3): N = 20, linear sweep 1-200 Hz over 20 s, rtol 1e-6.

Prints the real-time factor (simulated time / CPU time) of the engine without and with coil
contact, for the default exact integrator and for CVODE (BDF, Adams), the integrator counters
that explain it, and the same system integrated by scipy.integrate.solve_ivp (BDF, analytic
Jacobian) in the same run, with the ratio.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_chain.py [--quick]

Targets: >= 500x real time without contact (issue 3), >= 200x with contact active on a machine
without AVX-512 (issue 15; issue 3 asked 100x), one core.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")  # Eigen in the C++ core links OpenMP: one core

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import coilspring as cs  # noqa: E402
from coilspring.excitation import LinearSweep  # noqa: E402

SAMPLE_RATE = 2000.0
RTOL = 1e-6
PRELOAD = 0.5  # fraction of the travel to solid in the contact case


def engine_run(chain, sweep, repeat=3, **options):
    """Best of `repeat` runs (the machine is shared): result, wall and CPU time of the call.

    CPU time (this process, one thread) is the figure to trust on a loaded machine: the wall
    time then includes the time other processes hold the core."""
    best, result = (np.inf, np.inf), None
    for _ in range(repeat):
        wall0, cpu0 = time.perf_counter(), time.process_time()
        r = chain.simulate(sweep, sample_rate=SAMPLE_RATE, rtol=RTOL, **options)
        timing = (time.process_time() - cpu0, time.perf_counter() - wall0)
        if timing < best:
            best, result = timing, r
    return result, best


def report(label, r, timing, sweep):
    cpu, wall = timing
    s = r.stats
    duration = r.t[-1]
    cycles = sweep.to_core().phase(duration)
    print(f"  {label:<36} {duration / cpu:7.1f}x real time per CPU s ({duration / wall:6.1f}x wall)  "
          f"cpu {cpu * 1e3:7.0f} ms  steps {s['steps']:7d} ({s['steps'] / cycles:5.1f}/cycle)  "
          f"evals {s['rhs_evaluations']:7d}  setups {s['linear_setups']:6d}  err-fails {s['error_test_failures']:5d}  "
          f"{cpu / s['steps'] * 1e6:5.2f} us/step  events {len(r.events)}  [{s['jacobian']}]")


class ScipyChain:
    """The same partitioned system as first-order ODE y = [q, v] for solve_ivp (numpy RHS)."""

    def __init__(self, chain, sweep, contact):
        s = chain.system
        M, C, K = np.asarray(s.M_ff), np.asarray(s.C_ff), np.asarray(s.K_ff)
        Minv = np.linalg.inv(M)
        self.n = n = K.shape[0]
        self.A, self.B = Minv @ K, Minv @ C
        top = 1
        self.kt, self.ct, self.mt = (Minv @ np.asarray(s.K_fp)[:, top], Minv @ np.asarray(s.C_fp)[:, top],
                                     Minv @ np.asarray(s.M_fp)[:, top])
        self.motion = sweep.to_core()
        self.contacts = chain.contacts if contact else []
        self.af = np.array([c.a_free for c in self.contacts]).reshape(len(self.contacts), n)
        self.ap = np.array([c.a_prescribed[top] for c in self.contacts])
        self.g0 = np.array([c.gap0 for c in self.contacts])
        self.kn = np.array([c.stiffness for c in self.contacts])
        self.w = (Minv @ self.af.T) if self.contacts else np.zeros((n, 0))
        J = np.zeros((2 * n, 2 * n))
        J[:n, n:] = np.eye(n)
        J[n:, :n], J[n:, n:] = -self.A, -self.B
        self.J0 = J

    def rhs(self, t, y):
        q, v = y[: self.n], y[self.n:]
        (s,), (ds,), (dds,) = self.motion.evaluate(np.array([t]))
        acc = -self.A @ q - self.B @ v - self.kt * s - self.ct * ds - self.mt * dds
        if self.contacts:
            g = self.g0 + self.af @ q + self.ap * s
            acc += self.w @ (self.kn * np.maximum(0.0, -g))  # penalty while closed
        return np.concatenate([v, acc])

    def jac(self, t, y):
        if not self.contacts:
            return self.J0
        q = y[: self.n]
        (s,), _, _ = self.motion.evaluate(np.array([t]))
        closed = (self.g0 + self.af @ q + self.ap * s) < 0
        J = self.J0.copy()
        J[self.n:, : self.n] -= (self.w[:, closed] * self.kn[closed]) @ self.af[closed]
        return J


def scipy_run(chain, sweep, engine_result, contact):
    """solve_ivp BDF on the same system, same tolerances, from the same start state."""
    model = ScipyChain(chain, sweep, contact)
    n = model.n
    # Same start state and tolerances as the engine: the quasi-static state and its automatic atol.
    r0 = chain.simulate(sweep, sample_rate=SAMPLE_RATE, rtol=RTOL, store_states=True, duration=1.0 / SAMPLE_RATE)
    y0 = np.concatenate([r0.states[0], r0.velocities[0]])
    x_scale = abs(sweep.amplitude) + abs(sweep.preload)
    atol_q = RTOL * x_scale
    atol = np.concatenate([np.full(n, atol_q), np.full(n, atol_q * 2 * np.pi * max(sweep.f_start, sweep.f_end))])
    t_eval = engine_result.t
    start = time.process_time()
    sol = solve_ivp(model.rhs, (0.0, t_eval[-1]), y0, method="BDF", rtol=RTOL, atol=atol, jac=model.jac,
                    t_eval=t_eval)
    cpu = time.process_time() - start
    if not sol.success:
        raise RuntimeError(sol.message)
    # Agreement: the top-seat force from scipy's states against the engine's.
    s_top = chain.system
    K_fp, C_fp = np.asarray(s_top.K_fp)[:, 1], np.asarray(s_top.C_fp)[:, 1]
    x, dx, _ = sweep.evaluate(t_eval)
    q, v = sol.y[:n], sol.y[n:]
    force = K_fp @ q + C_fp @ v + np.asarray(s_top.K_pp)[1, 1] * x + np.asarray(s_top.C_pp)[1, 1] * dx
    if contact:
        g = model.g0[:, None] + model.af @ q + model.ap[:, None] * x
        force -= (model.kn[:, None] * np.maximum(0.0, -g) * model.ap[:, None]).sum(axis=0)
    # the top mass's own inertia (M_pp) is in the engine's force too
    force += np.asarray(s_top.M_pp)[1, 1] * sweep.evaluate(t_eval)[2]
    diff = np.max(np.abs(force - engine_result.force_top)) / np.max(np.abs(engine_result.force_top))
    first_contact = None
    if contact:
        g = model.g0[:, None] + model.af @ q + model.ap[:, None] * x
        closed = np.nonzero(np.any(g < 0, axis=0))[0]
        first_contact = t_eval[closed[0]] if len(closed) else None
    return cpu, sol.nfev, diff, first_contact


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 s sweeps instead of 20 s (smoke test)")
    parser.add_argument("--no-scipy", action="store_true")
    args = parser.parse_args()
    duration = 2.0 if args.quick else 20.0
    paper = cs.presets.paper()
    travel = cs.classical_figures(paper).travel_to_solid
    print(f"coilspring chain benchmark: N = 20, paper spring, linear sweep 1-200 Hz over {duration:g} s, "
          f"amplitude 1 mm, rtol {RTOL:g}, output {SAMPLE_RATE:g} Hz; load average {os.getloadavg()[0]:.2f} "
          f"on {os.cpu_count()} cores")

    sweep = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=duration)
    chain = cs.ChainModel(paper, n_masses=20)
    print("without contact (modal damping 0.005):")
    results = {}
    for label, options in [("exact (default, method='auto')", {}), ("CVODE BDF, reduced Newton", {"method": "bdf"}),
                           ("CVODE BDF, dense 2n LU", {"method": "bdf", "jacobian": "dense"}),
                           ("CVODE Adams, reduced Newton", {"method": "adams"})]:
        r, timing = engine_run(chain, sweep, **options)
        results[label] = (r, timing)
        report(label, r, timing, sweep)
    element = cs.ChainModel(paper, n_masses=20, damping="element")
    r, timing = engine_run(element, sweep)
    report("exact, element dampers (banded C)", r, timing, sweep)
    exact, bdf = results["exact (default, method='auto')"][0], results["CVODE BDF, reduced Newton"][0]
    reference = chain.simulate(sweep, sample_rate=SAMPLE_RATE, rtol=1e-10, method="bdf")
    peak = np.max(np.abs(reference.force_top))
    print(f"    top force against CVODE BDF at rtol 1e-10: exact (rtol {RTOL:g}) differs by "
          f"{np.max(np.abs(exact.force_top - reference.force_top)) / peak:.1e} of its peak, CVODE BDF (rtol {RTOL:g}) "
          f"by {np.max(np.abs(bdf.force_top - reference.force_top)) / peak:.1e}")
    factor = duration / results["exact (default, method='auto')"][1][0]
    print(f"  target >= 500x real time: {factor:.0f}x -> {'met' if factor >= 500 else 'MISSED'}")

    # Contact: preloaded to half the travel to solid; passing the first mode (66 Hz) the coils
    # clash (1 mm amplitude, undamped penalty contact: they chatter).
    contact_chain = cs.ChainModel(paper, n_masses=20, contact=True)
    contact_sweep = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=duration, preload=-PRELOAD * travel)
    print(f"with contact (preload {PRELOAD * travel * 1e3:.1f} mm = {PRELOAD:.0%} of the travel to solid, amplitude 1 mm):")
    contact_results = {}
    for label, options, repeat in [("exact (default, method='auto')", {}, 3), ("CVODE BDF, reduced Newton", {"method": "bdf"}, 1)]:
        rc, timing_c = engine_run(contact_chain, contact_sweep, repeat=repeat, **options)
        contact_results[label] = (rc, timing_c)
        report(label, rc, timing_c, contact_sweep)
        closing = sum(e.kind == "closing" for e in rc.events)
        print(f"    {closing} closings / {len(rc.events) - closing} openings over {len(set(e.element for e in rc.events))} "
              f"elements, {rc.stats['restarts']} contact-state changes, {rc.stats['linear_setups']} "
              f"{'contact states diagonalised' if 'exact' in rc.stats['jacobian'] else 'Newton matrix factorisations'}")
    factor = duration / contact_results["exact (default, method='auto')"][1][0]
    print(f"  target >= 200x real time with contact (issue 15; 100x, issue 3): {factor:.0f}x -> "
          f"{'met' if factor >= 200 else 'MISSED' + (' (100x met)' if factor >= 100 else '')}")

    if not args.no_scipy:
        print("scipy.integrate.solve_ivp (BDF, analytic Jacobian, same tolerances and start state):")
        r, (cpu, _) = results["exact (default, method='auto')"]
        cpu_bdf = results["CVODE BDF, reduced Newton"][1][0]
        s_cpu, nfev, diff, _ = scipy_run(chain, sweep, r, contact=False)
        print(f"  without contact: {duration / s_cpu:8.2f}x real time per CPU s ({s_cpu:7.2f} s, {nfev} rhs)  -> "
              f"coilspring is {s_cpu / cpu:6.0f}x faster (exact), {s_cpu / cpu_bdf:5.1f}x (CVODE BDF); top force "
              f"differs from the exact run by {diff:.1e} of its peak")
        # Contact through scipy: the same penalty contact as max(0, -g) (no event restarts), over the
        # part of the sweep where the coils clash (55-80 Hz at the same sweep rate).
        rate = 199.0 / duration
        part = LinearSweep(amplitude=1e-3, f_start=55.0, f_end=80.0, duration=25.0 / rate, preload=-PRELOAD * travel)
        rp, (cpu_p, _) = engine_run(contact_chain, part, repeat=3)
        s_cpu, nfev, diff, first = scipy_run(contact_chain, part, rp, contact=True)
        print(f"  with contact, 55-80 Hz part ({part.duration:.2f} s, {len(rp.events)} events): coilspring "
              f"{part.duration / cpu_p:.1f}x, scipy {part.duration / s_cpu:.2f}x real time per CPU s -> ratio "
              f"{s_cpu / cpu_p:.1f}")
        print(f"    first contact at {rp.events[0].time:.5f} s (coilspring event) / {first:.5f} s (scipy, first "
              f"sample closed); afterwards the chattering contact is chaotic (the engine's own runs at rtol "
              f"1e-6 and 1e-8 differ as much), top force differs by {diff:.1e} of its peak")


if __name__ == "__main__":
    main()
