"""Reference for the C ABI test (ctest capi_sweep): writes, for a chain with coil contact and a
flexible spring, the reduced-model file, a sampled sine sweep (knot values and the natural
spline's slopes, as the element is fed) and Python simulate()'s seat forces on the same sampled
input. Exits 77 (skipped) when coilspring cannot be imported."""
import sys
from pathlib import Path

try:
    import numpy as np

    import coilspring
    from coilspring.excitation import LinearSweep, SampledMotion
    from coilspring.io.reduced_model import ReducedModelFile
except ImportError as e:  # pragma: no cover - no Python build
    print(f"skipped: {e}")
    sys.exit(77)

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
fs = 2000.0


def case(name, rm, simulate, top, preload, amplitude, duration):
    t = np.arange(int(round(duration * fs)) + 1) / fs
    rel = LinearSweep(amplitude, 1.0, 200.0, duration, fade_in=0.05).evaluate(t)[0]
    absolute = SampledMotion(t, rel - preload)
    v = absolute.evaluate(t)[1]
    r = simulate(absolute)
    rm.write(out / f"{name}.csrm")
    # With coil contact the chain rattles and two exact integrations drift apart ~100x per
    # 15 ms of impacts (docs/fmu.md, "Limits"): compare through the first 10 ms of contact.
    t_end = r.events[0].time + 0.01 if r.events else duration
    with open(out / f"{name}.txt", "w") as f:
        f.write(f"{len(t)} {1.0 / fs!r} {top} {float(preload)!r} {float(t_end)!r}\n")
        for k in range(len(t)):  # x, v of the top seat (relative), force on the top and bottom seat bodies
            f.write(" ".join(repr(float(a)) for a in (rel[k], v[k], -r.force_top[k], r.force_bottom[k])) + "\n")


spec = coilspring.presets.paper()
travel = coilspring.classical_figures(spec).travel_to_solid
chain = coilspring.ChainModel(spec, n_masses=20, contact=True)
case("chain", ReducedModelFile.from_chain(chain),
     lambda e: chain.simulate(e, sample_rate=fs, rtol=1e-10, method="exact"), 1, 0.8 * travel, 0.25 * travel, 0.2)

solid = coilspring.SolidModel(spec, mesh=dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0))
flex = coilspring.FlexibleModel(solid, fmax=400.0)
case("flexible", ReducedModelFile.from_flexible(flex),
     lambda e: flex.simulate(e, sample_rate=fs, rtol=1e-10, method="exact"), 8, 0.0, 1e-3, 0.5)
print("reference written to", out)
