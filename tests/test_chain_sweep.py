"""Chain in the time domain: sweep estimate vs harmonic result, coil-contact events."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.excitation import FixedSine, LinearSweep
from coilspring.workbench.frf import demodulated_stiffness, spectral_ratio_stiffness


@pytest.fixture(scope="module")
def paper():
    return cs.presets.paper()


@pytest.fixture(scope="module")
def sweep_run(paper):
    # Linear case: N = 10, modal damping 2 %, slow sweep 5 -> 125 Hz through the first mode (68 Hz).
    chain = cs.ChainModel(paper, n_masses=10, damping_ratio=0.02)
    sweep = LinearSweep(amplitude=1e-3, f_start=5.0, f_end=125.0, duration=16.0, fade_in=0.2)
    result = chain.simulate(sweep, sample_rate=2000, rtol=1e-7)
    return chain, result


def _away_from_resonance(chain, freqs, margin=0.15):
    """Drops frequencies within 15 % of a resonance (constrained mode) or of an anti-resonance
    of K_p (a zero of its real part: there a relative error is not defined)."""
    grid = np.linspace(1.0, 200.0, 4000)
    kp = chain.harmonic(grid, damping="viscous").point.real
    zeros = grid[1:][np.sign(kp[1:]) != np.sign(kp[:-1])]
    special = np.concatenate([chain.modes().frequencies, zeros])
    return np.array([f for f in freqs if np.all(np.abs(f / special - 1) > margin)])


def test_sweep_estimate_matches_harmonic_within_2_percent(sweep_run):
    chain, r = sweep_run
    freqs = _away_from_resonance(chain, np.arange(10.0, 121.0, 2.5))
    assert len(freqs) >= 15
    reference = chain.harmonic(freqs, damping="viscous")
    for force, exact in ((r.force_top, reference.point), (r.force_bottom, reference.transfer)):
        lockin = demodulated_stiffness(r.t, r.displacement, force, r.frequency, freqs, cycles=8)
        error = np.abs(lockin.stiffness / exact - 1)
        assert np.max(error) < 0.02, (freqs[np.argmax(error)], np.max(error))
        ratio = spectral_ratio_stiffness(r.t, r.displacement, force, frequencies=freqs)
        assert np.max(np.abs(ratio.stiffness / exact - 1)) < 0.02
    # Near the first mode the transfer stiffness rises far above the static rate.
    f1 = chain.modes().frequencies[0]
    peak = demodulated_stiffness(r.t, r.displacement, r.force_bottom, r.frequency, [f1], cycles=8)
    assert abs(peak.stiffness[0]) > 10 * chain.static_stiffness()
    assert r.events == []


def test_preload_beyond_solid_starts_in_contact_without_events(paper):
    chain = cs.ChainModel(paper, n_masses=8, contact=True)
    travel = cs.classical_figures(paper).travel_to_solid
    # Preload 2 % beyond solid: every element closed from the start, small sine keeps them closed.
    r = chain.simulate(FixedSine(0.2e-3, 10.0, 0.2, preload=-1.02 * travel), sample_rate=2000)
    assert r.events == []
    k_closed = 1.0 / (1.0 / (chain.element_stiffness + chain.contact_stiffness) * 7)
    static = chain.static_stiffness() * travel + k_closed * 0.02 * travel  # spring to solid, then stiff
    assert -r.force_top[0] == pytest.approx(static, rel=1e-6)


def test_large_amplitude_closes_and_opens_coils(paper):
    chain = cs.ChainModel(paper, n_masses=8, contact=True)
    travel = cs.classical_figures(paper).travel_to_solid
    # Preloaded to 75 % of the travel, +-30 % at 30 Hz: up to 5 % beyond solid, so coils clash.
    sine = FixedSine(0.3 * travel, 30.0, 0.2, preload=-0.75 * travel, fade_in=0.05)
    r = chain.simulate(sine, sample_rate=20000, store_states=True)
    assert len(r.events) >= 4
    kinds = {}
    for e in r.events:
        assert 0 <= e.element < 7
        # Each element alternates: closing, opening, closing, ...
        expected = "opening" if kinds.get(e.element) == "closing" else "closing"
        assert e.kind == expected
        kinds[e.element] = e.kind
    # The event log agrees with the gaps seen in the sampled states (away from event times).
    u = np.column_stack([np.zeros(len(r.t)), r.states, r.displacement])
    gaps = chain.solid_gap + np.diff(u, axis=1)
    event_times = np.array([e.time for e in r.events])
    for element in range(7):
        closed = np.zeros(len(r.t), dtype=bool)
        for e in r.events:
            if e.element == element:
                closed[r.t >= e.time] = e.kind == "closing"
        near = np.min(np.abs(r.t[:, None] - event_times[None, :]), axis=1) < 2e-4
        assert np.all((gaps[~near, element] < 0) == closed[~near])
    # Contact stiffens the spring: the peak compression force exceeds the linear spring's.
    linear_peak = chain.static_stiffness() * 1.05 * travel
    assert -np.min(r.force_top) > 1.05 * linear_peak
    without = cs.ChainModel(paper, n_masses=8).simulate(sine, sample_rate=2000)
    assert without.events == []


def test_default_is_the_exact_integrator_and_agrees_with_cvode(paper, sweep_run):
    """The default method ('auto') takes the exact integrator; CVODE BDF at a tight tolerance
    gives the same top and bottom forces (the exact run's only error is the drive interpolant)."""
    chain, r = sweep_run
    assert r.stats["jacobian"].startswith("exact") and r.stats["error_test_failures"] == 0
    sweep = LinearSweep(amplitude=1e-3, f_start=5.0, f_end=125.0, duration=2.0, fade_in=0.2)
    exact = chain.simulate(sweep, sample_rate=2000, rtol=1e-7, method="exact")
    cvode = chain.simulate(sweep, sample_rate=2000, rtol=1e-10, method="bdf")
    assert cvode.stats["jacobian"] == "reduced"
    for a, b in ((exact.force_top, cvode.force_top), (exact.force_bottom, cvode.force_bottom)):
        assert np.max(np.abs(a - b)) < 1e-6 * np.max(np.abs(b))


def test_exact_contact_events_match_cvode_until_chaos(paper):
    """Coil clash through the first mode: the first events (element, kind, time) agree with
    CVODE at a tight tolerance; later the undamped penalty chatter is chaotic."""
    chain = cs.ChainModel(paper, n_masses=8, contact=True)
    travel = cs.classical_figures(paper).travel_to_solid
    sweep = LinearSweep(amplitude=2e-3, f_start=50.0, f_end=90.0, duration=0.6, preload=-0.5 * travel)
    exact = chain.simulate(sweep, sample_rate=4000, rtol=1e-9, method="exact")
    cvode = chain.simulate(sweep, sample_rate=4000, rtol=1e-11, atol=1e-15, atol_velocity=1e-12, method="bdf")
    assert len(cvode.events) >= 6 and len(exact.events) >= 6
    for a, b in zip(exact.events[:6], cvode.events[:6]):
        assert (a.element, a.kind) == (b.element, b.kind)
        assert a.time == pytest.approx(b.time, abs=1e-7)


def test_method_choice_is_validated(paper):
    chain = cs.ChainModel(paper, n_masses=6)
    with pytest.raises(cs.InvalidParameterError, match="^method: must be 'auto', 'exact', 'bdf' or 'adams'"):
        chain.simulate(FixedSine(1e-3, 10.0, 0.1), method="euler")
