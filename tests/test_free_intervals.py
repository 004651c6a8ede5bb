"""Free intervals of the exact integrator (docs/chain.md, "Free intervals"): with contacts, an
output interval in which a bound proves that no contact can change side takes the drive's steps
instead of steps that resolve the fastest mode. The reference is the same integrator with every
interval resolved (free_intervals=False).

Tolerances. Both runs are exact between events up to the drive's interpolant, whose error each
holds below 0.1 x rtol x the signal's scale; so before any contact the outputs agree to rtol x
their range. Contact events are located to 1e-12 of a step (about 1e-16 s here); the chattering
contact is chaotic, so only the first events can agree, and those must agree to 1e-9 s (a
missed or spurious contact would shift every later event by far more).
"""
import numpy as np
import pytest

import coilspring as cs
from coilspring.excitation import LinearSweep
from coilspring.vehicle import Bogie, TrackSpec, VehicleParameters, chain_block, ride_profile, simulate_ride

SPEC = cs.presets.paper()
RTOL = 1e-6


@pytest.fixture(scope="module")
def chattering_sweep():
    """bench_chain's contact case over its 55-80 Hz part: the coils clash from 1.17 s on."""
    chain = cs.ChainModel(SPEC, n_masses=20, contact=True)
    travel = cs.classical_figures(SPEC).travel_to_solid
    sweep = LinearSweep(amplitude=1e-3, f_start=55.0, f_end=80.0, duration=25.0 / 9.95, preload=-0.5 * travel)
    free = chain.simulate(sweep, sample_rate=2000.0, rtol=RTOL)
    resolved = chain.simulate(sweep, sample_rate=2000.0, rtol=RTOL, free_intervals=False)
    return free, resolved


def test_free_intervals_find_the_same_first_contact_events(chattering_sweep):
    free, resolved = chattering_sweep
    assert len(resolved.events) >= 500 and len(free.events) >= 500
    first = 50
    for a, b in zip(free.events[:first], resolved.events[:first]):
        assert (a.element, a.kind) == (b.element, b.kind)
        assert abs(a.time - b.time) < 1e-9, (a, b)


def test_free_intervals_agree_before_contact_and_take_fewer_steps(chattering_sweep):
    free, resolved = chattering_sweep
    before = free.t < free.events[0].time
    scale = np.ptp(resolved.force_top[before])
    assert np.max(np.abs(free.force_top[before] - resolved.force_top[before])) <= RTOL * scale
    assert free.stats["steps"] < 0.9 * resolved.stats["steps"], (free.stats["steps"], resolved.stats["steps"])


def test_free_intervals_in_a_ride_on_chain_springs():
    """8 chain springs (20 masses: their fastest mode needs 2 steps per output interval) with coil
    contact on a rough track: no contact changes side, the ride with free intervals takes fewer
    steps than the resolved one, and its outputs agree with it to rtol x their range, the
    integrator's accuracy goal (the free ride takes the steps a ride without contacts would; the
    resolved one's shorter steps interpolate the track more finely than rtol asks)."""
    bogie = Bogie(VehicleParameters(), [chain_block(SPEC, n_masses=20, contact=True) for _ in range(8)])
    speed, duration = 160 / 3.6, 1.0
    prof = ride_profile(TrackSpec("german-low", seed=3), speed, duration, bogie.params.half_wheelbase)
    free = simulate_ride(bogie, prof, speed, duration, sample_rate=2000.0, rtol=1e-5)
    resolved = simulate_ride(bogie, prof, speed, duration, sample_rate=2000.0, rtol=1e-5, free_intervals=False)
    assert [e[1:] for e in free.events] == [e[1:] for e in resolved.events]
    assert free.stats["steps"] < resolved.stats["steps"]
    for name, x in free.values.items():
        y = resolved.values[name]
        assert np.max(np.abs(x - y)) <= 1e-5 * max(np.ptp(y), 1e-300), name
