"""The fast ride (issue 17, section 6): the exact integrator's block propagation of grid steps
gives the step-by-step path's results, for linear, chain (coil contacts closing and opening in
the ride) and flexible springs.

Tolerances. With every interval resolved, both paths take the same steps with the same interpolants; they differ only in the
order of the floating-point sums (matrix products instead of matrix-vector products), so the
outputs agree to round-off amplified by the modal basis (condition < 1e8, modal_states.cpp):
we require 1e-3 x rtol x the output's range, a thousandth of the integrator's own error budget.
That premise fails where identical springs close within round-off of each other near grazing
(an approach rate near zero turns a round-off difference in the gaps into 2e-10 s in the
closing times): one path may then take the closings as one restart more than the other. The
step sequences then differ, and each run is exact to the integrator's tolerance, so the two
agree to rtol x the output's range, as with free intervals.
"""
import numpy as np
import pytest

import coilspring as cs
from coilspring.vehicle import Bogie, TrackSpec, VehicleParameters, chain_block, linear_block, ride_profile, simulate_ride

SPEC = cs.presets.paper()
V = 160 / 3.6
RTOL = 1e-5


def _rides(bogie, duration, seed=1, **kw):
    prof = ride_profile(TrackSpec("german-low", seed=seed), V, duration, bogie.params.half_wheelbase)
    block = simulate_ride(bogie, prof, V, duration, sample_rate=2000.0, rtol=RTOL, **kw)
    step = simulate_ride(bogie, prof, V, duration, sample_rate=2000.0, rtol=RTOL, block_steps=False, **kw)
    return block, step


def _assert_close(a, b, factor):
    for name, x in a.values.items():
        y = b.values[name]
        scale = max(np.ptp(y), 1e-300)
        err = np.max(np.abs(x - y))
        assert err <= factor * RTOL * scale, (name, err / (RTOL * scale))


def test_block_steps_equal_step_by_step_linear_springs():
    bog = Bogie(VehicleParameters(), [linear_block(SPEC) for _ in range(8)])
    block, step = _rides(bog, 2.0)
    assert block.stats["steps"] == step.stats["steps"]
    _assert_close(block, step, 1e-3)


@pytest.fixture(scope="module")
def chattering():
    """A heavy car body on chain springs: the end coils' contacts close and open in the ride."""
    p = VehicleParameters(car_body_mass=80000.0)
    return Bogie(p, [chain_block(SPEC, n_masses=8, contact=True) for _ in range(8)])


def test_block_steps_equal_step_by_step_with_chattering_contacts(chattering):
    # Every interval resolved in both: the same steps (the blocks' free intervals are tested
    # over whole blocks, the step-by-step path's interval by interval: their steps may differ).
    block, step = _rides(chattering, 0.38, free_intervals=False)
    closing = sum(1 for e in step.events if e[2])
    opening = len(step.events) - closing
    assert closing >= 5 and opening >= 5, (closing, opening)
    assert len(block.events) == len(step.events)
    assert [e[1:] for e in block.events] == [e[1:] for e in step.events]
    t_block = np.array([e[0] for e in block.events])
    t_step = np.array([e[0] for e in step.events])
    assert np.max(np.abs(t_block - t_step)) < 1e-9
    restarts = (block.stats["restarts"], step.stats["restarts"])
    if restarts[0] == restarts[1]:
        _assert_close(block, step, 1e-3)
    else:  # a regrouped near-grazing closing of identical springs (module docstring)
        assert abs(restarts[0] - restarts[1]) <= 1, restarts
        _assert_close(block, step, 1.0)


def test_block_steps_equal_step_by_step_flexible_springs():
    from coilspring.vehicle import flexible_block

    solid = cs.SolidModel(SPEC, mesh=dict(section_divisions=6, segments_per_coil=16))
    flex = cs.FlexibleModel(solid, fmax=300.0)
    bog = Bogie(VehicleParameters(), [flexible_block(flex) for _ in range(8)])
    block, step = _rides(bog, 0.5)
    assert block.stats["steps"] == step.stats["steps"]
    _assert_close(block, step, 1e-3)


def test_free_intervals_block_and_step_by_step_agree_to_rtol(chattering):
    """With free intervals both paths may take different steps where no contact can change side;
    each is exact up to the drive's interpolant (error below 0.1 rtol x its scale), so they agree to
    rtol x the output's range, with the same contact events."""
    block, step = _rides(chattering, 0.38)
    assert [e[1:] for e in block.events] == [e[1:] for e in step.events]
    _assert_close(block, step, 1.0)


def test_unexcited_modes_of_identical_springs_left_out():
    """Eight identical chain springs, four in parallel per wheelset: the track cannot excite
    their differences (216 of the 298 states). The run on the 82 states the drives reach gives
    the run on all of them: both use the same steps and interpolants, so they differ by the
    modal bases' round-off, up to condition (1e8) x 1e-16 of each output's magnitude (the
    preload included: round-off is relative to the value): 1e-8 = 1e-3 rtol. Identical springs
    carry identical forces in the restricted run to 1e-9 of their range (measured 1e-12: its
    basis has no repeated eigenvalues to mix them; in the whole run they differ by ~1e-8)."""
    bog = Bogie(VehicleParameters(), [chain_block(SPEC) for _ in range(8)])
    prof = ride_profile(TrackSpec("german-low", seed=3), V, 1.0, bog.params.half_wheelbase)
    reach = simulate_ride(bog, prof, V, 1.0, rtol=RTOL)
    whole = simulate_ride(bog, prof, V, 1.0, rtol=RTOL, skip_unexcited_modes=False)
    assert reach.stats["steps"] == whole.stats["steps"]
    assert "on the 82 of 298 states" in reach.stats["jacobian"], reach.stats["jacobian"]
    assert "states the drives reach" not in whole.stats["jacobian"], whole.stats["jacobian"]
    for name, x in reach.values.items():
        y = whole.values[name]
        assert np.max(np.abs(x - y)) <= 1e-3 * RTOL * np.max(np.abs(y)), name
    top = reach.values["spring1:force_top"]
    for i in (2, 3, 4):
        assert np.max(np.abs(reach.values[f"spring{i}:force_top"] - top)) <= 1e-9 * np.ptp(top)


def test_springs_that_all_differ_keep_every_mode():
    """Eight springs of different rates: the drives reach every state, nothing is left out, and
    the run is the run with every mode, bit for bit."""
    rate = cs.LinearSpring(SPEC).rate
    bog = Bogie(VehicleParameters(), [chain_block(SPEC, rate=(0.96 + 0.01 * i) * rate) for i in range(8)])
    prof = ride_profile(TrackSpec("german-low", seed=3), V, 0.2, bog.params.half_wheelbase)
    run = simulate_ride(bog, prof, V, 0.2, rtol=RTOL)
    whole = simulate_ride(bog, prof, V, 0.2, rtol=RTOL, skip_unexcited_modes=False)
    assert run.stats["jacobian"] == whole.stats["jacobian"] == "exact (149 modes)"
    for name, x in run.values.items():
        assert np.array_equal(x, whole.values[name]), name
