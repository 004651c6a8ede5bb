"""The dynamics engine's Python face: excitations, generic partitioned systems, errors."""
import math

import numpy as np
import pytest

import coilspring as cs
from coilspring.dynamics import gap_contact, harmonic_partitioned, partitioned_system, simulate_partitioned
from coilspring.excitation import FixedSine, LinearSweep, LogSweep, SampledMotion, SteppedSine


def one_mass(m=1.5, k1=2e5, k2=1e5):
    """A free mass between a fixed bottom (prescribed 0, spring k1) and a driven top (1, k2)."""
    return partitioned_system(M_ff=[[m]], K_ff=[[k1 + k2]], K_fp=[[-k1, -k2]], K_pp=[[k1, 0.0], [0.0, k2]],
                              M_pp=np.zeros((2, 2)), M_fp=np.zeros((1, 2)))


def test_excitations_evaluate_and_report_frequency():
    sweep = LinearSweep(amplitude=2e-3, f_start=1.0, f_end=201.0, duration=20.0, preload=-0.01)
    t = np.array([0.0, 10.0, 20.0])
    s, ds, dds = sweep.evaluate(t)
    assert s[0] == pytest.approx(-0.01)
    assert ds[0] == pytest.approx(2e-3 * 2 * math.pi * 1.0)
    assert np.allclose(sweep.inst_frequency(t), [1.0, 101.0, 201.0])
    assert LogSweep(1e-3, 1.0, 100.0, 4.0).inst_frequency([2.0])[0] == pytest.approx(10.0)
    assert FixedSine(1e-3, 50.0, 1.0).max_frequency() == 50.0
    stepped = SteppedSine(1e-3, [5.0, 10.0, 20.0], dwell=0.5)
    assert stepped.end_time() == pytest.approx(1.5)
    assert np.allclose(stepped.inst_frequency([0.1, 0.6, 1.4]), [5, 10, 20])
    ts = np.linspace(0.0, 1.0, 201)
    sampled = SampledMotion(ts, np.sin(2 * np.pi * 2 * ts))
    assert sampled.evaluate([0.3025])[0][0] == pytest.approx(math.sin(2 * math.pi * 2 * 0.3025), abs=1e-5)


def test_excitation_errors_name_the_parameter():
    with pytest.raises(cs.InvalidParameterError, match="^f_start"):
        LinearSweep(1e-3, -1.0, 10.0, 1.0).to_core()
    with pytest.raises(cs.InvalidParameterError, match="^duration"):
        FixedSine(1e-3, 10.0, 0.0).to_core()
    with pytest.raises(cs.InvalidParameterError, match="^amplitude"):
        FixedSine("big", 10.0, 1.0).to_core()
    with pytest.raises(cs.InvalidParameterError, match="^s:"):
        SampledMotion(np.linspace(0, 1, 10), np.full(10, np.nan)).to_core()
    with pytest.raises(cs.InvalidParameterError, match="^t:"):
        SampledMotion(np.array([0.0, 0.2, 0.1, 0.3]), np.zeros(4)).to_core()


def test_one_mass_sine_response_matches_closed_form():
    m, k1, k2, A, f = 1.5, 2e5, 1e5, 1e-3, 40.0
    result = simulate_partitioned(one_mass(m, k1, k2), FixedSine(A, f, 0.25), top=1, bottom=0, rtol=1e-10,
                                  sample_rate=4000, store_states=True)
    w, wn, psi = 2 * np.pi * f, math.sqrt((k1 + k2) / m), k2 / (k1 + k2)
    C = k2 * A / ((k1 + k2) - m * w * w)
    D = (psi * A * w - C * w) / wn
    q = C * np.sin(w * result.t) + D * np.sin(wn * result.t)
    assert np.max(np.abs(result.states[:, 0] - q)) < 1e-7 * A
    assert np.allclose(result.force_top, k2 * (result.displacement - q), atol=1e-4)
    assert np.allclose(result.force_bottom, k1 * q, atol=1e-4)  # the force on the bottom seat
    assert result.stats["steps"] > 0 and result.real_time_factor() > 0
    h = harmonic_partitioned(one_mass(m, k1, k2), [0.0, f], top=1, bottom=0, loss_factor=0.0)
    assert h.point[0].real == pytest.approx(k1 * k2 / (k1 + k2))
    assert h.transfer[1].real == pytest.approx(k1 * k2 / (k1 + k2 - w * w * m))


def test_penalty_stop_from_python():
    m, kN, v0, gap0 = 0.8, 5e6, 0.3, 2e-3
    system = partitioned_system(M_ff=[[m]], K_ff=[[0.0]], K_pp=np.zeros((0, 0)))
    stop = gap_contact(gap0, [1.0], None, kN)
    r = simulate_partitioned(system, None, top=0, contacts=[stop], duration=0.03, rtol=1e-9, atol=1e-12,
                             atol_velocity=1e-10, initial_displacement=[0.0], initial_velocity=[-v0],
                             store_states=True, sample_rate=10000)
    assert [e.kind for e in r.events] == ["closing", "opening"]
    assert r.events[1].time - r.events[0].time == pytest.approx(math.pi * math.sqrt(m / kN), rel=1e-6)
    assert r.velocities[-1, 0] == pytest.approx(v0, rel=1e-6)


def test_engine_errors_and_cancel():
    system = one_mass()
    with pytest.raises(cs.InvalidParameterError, match="^rtol"):
        simulate_partitioned(system, FixedSine(1e-3, 10, 0.1), top=1, rtol=2.0)
    with pytest.raises(cs.InvalidParameterError, match="^jacobian"):
        simulate_partitioned(system, FixedSine(1e-3, 10, 0.1), top=1, jacobian="sparse")
    with pytest.raises(cs.SolverError, match="CV_TOO_MUCH_WORK.*t = "):
        simulate_partitioned(system, FixedSine(1e-3, 10, 0.1), top=1, max_steps=5, method="bdf")
    with pytest.raises(cs.SolverError, match="exact integrator: too much work.*t = "):
        simulate_partitioned(system, FixedSine(1e-3, 10, 0.1), top=1, max_steps=5)
    with pytest.raises(cs.InvalidParameterError, match="^method"):
        simulate_partitioned(system, FixedSine(1e-3, 10, 0.1), top=1, method="rk4")
    with pytest.raises(cs.InvalidParameterError, match="^K_fp"):
        partitioned_system(M_ff=[[1.0]], K_ff=[[1.0]], K_fp=[[1.0, 2.0, 3.0]], K_pp=np.eye(2))
    with pytest.raises(cs.InvalidParameterError, match="^M_ff"):
        partitioned_system(M_ff=[1.0], K_ff=[[1.0]])
    calls = []

    def stop_half_way(fraction, stage):
        calls.append((fraction, stage))
        return fraction < 0.5

    with pytest.raises(cs.Cancelled):
        simulate_partitioned(system, FixedSine(1e-3, 10, 1.0), top=1, progress=stop_half_way)
    assert calls and calls[-1][1] == "simulate" and 0.5 <= calls[-1][0] < 0.6


@pytest.mark.parametrize("method", ["exact", "bdf"])
@pytest.mark.parametrize("block_steps", [True, False])
def test_prescribed_motion_not_stored_leaves_the_reactions_as_they_are(method, block_steps):
    # store_prescribed = False (what a ride sets): no x_p columns, the same reactions bit for bit.
    from coilspring import _core
    from coilspring.dynamics import _options

    system = one_mass()
    drive = _core.Drive(np.array([0.0, 1.0]), FixedSine(1e-3, 40.0, 0.1).to_core())
    outputs = []
    for store in (True, False):
        o = _options(1e-8, None, None, 4000.0, 0.1, "auto", method, 0, 0.0, 50_000_000, False, None, None)
        o.block_steps = block_steps
        o.store_prescribed = store
        outputs.append(_core.simulate(system, [drive], [], o, None))
    stored, bare = outputs
    assert np.asarray(stored.prescribed).shape == (len(stored.t), 2)
    assert np.asarray(bare.prescribed).shape == (len(bare.t), 0)
    assert np.array_equal(np.asarray(stored.reactions), np.asarray(bare.reactions))
    assert np.abs(np.asarray(stored.reactions)).max() > 0.0
