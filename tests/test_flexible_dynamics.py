"""The flexible spring in the time domain (dynamics engine): sweep vs harmonic, recovered
stresses, spectra and coil contact. Coarse paper-spring mesh, modes up to 400 Hz (the sweep
stays below 150 Hz)."""
import numpy as np
import pytest

from coilspring import InvalidParameterError, SolidModel, presets
from coilspring.excitation import FixedSine, LinearSweep
from coilspring.models.flexible import FlexibleModel
from coilspring.workbench.frf import spectral_ratio_stiffness


@pytest.fixture(scope="module")
def flex():
    solid = SolidModel(presets.paper(), mesh=dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0))
    return FlexibleModel(solid, fmax=400.0)


def _away_from_resonance(flex, freqs, margin=0.15):
    """Frequencies more than 15 % from every constrained mode and every zero of Re K_p."""
    grid = np.linspace(1.0, 200.0, 4000)
    kp = flex.harmonic(grid, viscous=True).point.real
    zeros = grid[1:][np.sign(kp[1:]) != np.sign(kp[:-1])]
    special = np.concatenate([flex.frequencies, zeros])
    return np.array([f for f in freqs if np.all(np.abs(f / special - 1) > margin)])


def test_sweep_estimate_matches_harmonic_within_2_percent(flex):
    sweep = LinearSweep(amplitude=1e-3, f_start=5.0, f_end=150.0, duration=6.0, fade_in=0.2)
    r = flex.simulate(sweep, sample_rate=2000.0, rtol=1e-7)
    freqs = _away_from_resonance(flex, np.arange(10.0, 141.0, 2.5))
    assert len(freqs) >= 12
    exact = flex.harmonic(freqs, viscous=True)
    for force, ref in ((r.force_top, exact.point), (r.force_bottom, exact.transfer)):
        est = spectral_ratio_stiffness(r.t, r.displacement, force, frequencies=freqs)
        err = np.abs(est.stiffness / ref - 1)
        assert np.max(err) < 0.02, (freqs[np.argmax(err)], np.max(err))
    # The transfer force peaks near the first (expansion) mode, far above the static rate.
    spectra = r.spectra()
    assert spectra["force_bottom"].max() > 0
    assert r.von_mises.shape == (len(r.t), len(flex.point_names))
    assert r.events == []


def test_recovered_time_domain_stress_matches_harmonic(flex):
    f0, amp = 20.0, 1e-3
    r = flex.simulate(FixedSine(amp, f0, 1.0, fade_in=0.25), sample_rate=4000.0, rtol=1e-8)
    steady = r.t > 0.5
    h = flex.harmonic([f0], viscous=True)
    vm_peak = r.von_mises[steady].max(axis=0)
    np.testing.assert_allclose(vm_peak, amp * h.stress["von_mises"][:, 0], rtol=0.01)
    s1_peak = r.principal[steady][:, :, 0].max(axis=0)
    np.testing.assert_allclose(s1_peak, amp * h.stress["max_principal"][:, 0], rtol=0.01)
    # Von Mises is computed from the components at each sample, never superposed.
    c = r.stress_components[100, 0]
    vm = np.sqrt(0.5 * ((c[0] - c[1]) ** 2 + (c[1] - c[2]) ** 2 + (c[2] - c[0]) ** 2) + 3 * (c[3:] ** 2).sum())
    assert r.von_mises[100, 0] == pytest.approx(vm, rel=1e-12)
    sp = r.spectra()
    k = np.argmax(sp["force_top"][1:]) + 1
    assert sp["frequency"][k] == pytest.approx(f0, abs=1.5)


def test_coil_contact_closes_and_opens_with_events(flex):
    pairs = flex.contact_pairs(per_coil=8)
    assert len(pairs) > 20 and all(p.gap0 > 0 for p in pairs)
    contacts = flex.contact_elements(pairs, stiffness=2e7)
    # Compression at which each gap closes (static, linear): g = gap0 + a . s_static(x).
    s1 = flex.static_state(-1.0)  # per metre of compression
    p = len(flex.kept_master_dofs)
    closing = np.array([c.gap0 / -(np.dot(c.a_free, s1[p:]) + np.dot(c.a_prescribed, s1[:p])) for c in contacts])
    first = np.argmin(np.where(closing > 0, closing, np.inf))
    x_c = closing[first]
    assert 0.01 < x_c < 0.12  # coils touch after a few cm (the end coil meets the first active coil)
    sine = FixedSine(amplitude=0.006, frequency=4.0, duration=0.5, preload=-(x_c - 0.003))
    r = flex.simulate(sine, contacts=contacts, sample_rate=2000.0, rtol=1e-6)
    kinds = {e.kind for e in r.events}
    assert len(r.events) >= 2 and len(kinds) == 2  # closings and openings
    assert first in {e.element for e in r.events}
    # Contact stiffens the spring: at the deepest compression the force exceeds the same run's
    # without contact (the closed pairs short-circuit part of the first active coil).
    free = flex.simulate(sine, sample_rate=2000.0, rtol=1e-6)
    assert free.events == []
    i = np.argmin(r.displacement)
    assert -r.force_top[i] > 1.003 * -free.force_top[i]
    j = np.argmax(r.displacement)  # least compressed: every gap open, same force as without contact
    assert r.force_top[j] == pytest.approx(free.force_top[j], rel=1e-3)
    with pytest.raises(InvalidParameterError, match="stiffness"):
        flex.contact_elements(pairs, stiffness=-1.0)
    with pytest.raises(InvalidParameterError, match="per_coil"):
        flex.contact_pairs(per_coil=0)
