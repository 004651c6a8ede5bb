"""Shared set-up of the force-element and FMU tests: the models, a sampled sine sweep (knot
values and the natural spline's slopes, which is what the element is fed) and the model's own
simulate() on the same sampled input (SampledMotion: the same natural cubic spline)."""
import numpy as np

import coilspring
from coilspring.excitation import LinearSweep, SampledMotion
from coilspring.io.reduced_model import ReducedModelFile

SPEC = coilspring.presets.paper()
TRAVEL = coilspring.classical_figures(SPEC).travel_to_solid
TOP_UZ = "top_uz"


def chain(contact=True, n_masses=20):
    return coilspring.ChainModel(SPEC, n_masses=n_masses, contact=contact)


def flexible(points=None, fmax=400.0):
    solid = coilspring.SolidModel(SPEC, mesh=dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0))
    return coilspring.FlexibleModel(solid, fmax=fmax, points=points)


def beam(contact=False):
    """The beam at the workbench's coarse level (12 elements per coil), reduced by Craig-Bampton
    below 1 kHz in its FMU and in its simulate()."""
    return coilspring.BeamModel(SPEC, elements_per_coil=12, contact=contact)


def sampled_sweep(fs, duration, amplitude, f0=1.0, f1=200.0, fade_in=0.05, record=None):
    """t, relative top-seat displacement and velocity at the knots (spline slopes). record: sample
    only the first `record` seconds of the sweep (f0-f1 over `duration`); the slopes are those of
    the spline through the recorded samples, the input simulate() gets (cheaper tests where only
    the start is compared)."""
    t = np.arange(int(round(min(duration, record or duration) * fs)) + 1) / fs
    x = LinearSweep(amplitude, f0, f1, duration, fade_in=fade_in).evaluate(t)[0]
    v = SampledMotion(t, x).evaluate(t)[1]
    return t, x, v


def reference(model, t, x, preload, **kw):
    """simulate() of the model on the sampled motion x - preload (absolute top-seat position)."""
    fs = 1.0 / (t[1] - t[0])
    return model.simulate(SampledMotion(t, x - preload), sample_rate=fs, rtol=1e-10, method="exact", **kw)


def contact_window(t, r, after=0.004):
    """Samples to compare with coil contact: through the first 4 ms of contact events (about 380
    events in the 0.8 + 0.25 travel sweeps). The rattling chain is sensitive to round-off
    (docs/fmu.md, "Limits"): simulate() alone, run with the AVX2 + FMA kernels and with the
    portable ones (COILSPRING_KERNELS=portable: only the rounding differs), differs by 4e-7 of the
    peak force 5.5 ms into contact and by 1e-4 after 20 ms, so no comparison of two integrations
    can promise 1e-6 beyond that."""
    if not r.events:
        return len(t)
    t_end = r.events[0].time + after
    assert sum(e.time <= t_end for e in r.events) >= 3, "too few contact events in the window"
    return int(np.searchsorted(t, t_end, side="right"))


__all__ = ["beam", "contact_window", "SPEC", "TRAVEL", "chain", "flexible", "sampled_sweep", "reference", "ReducedModelFile"]
