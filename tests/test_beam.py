"""Python face of the beam FE model: modes/statics vs the wave model, harmonic vs time domain."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.excitation import FixedSine


@pytest.fixture(scope="module")
def paper_beam():
    return cs.BeamModel(cs.presets.paper(), elements_per_coil=40)


@pytest.fixture(scope="module")
def paper_wave():
    return cs.WaveModel(cs.presets.paper())


def test_modes_match_the_exact_model_and_are_labelled(paper_beam, paper_wave):
    m = paper_beam.modes(8)
    exact = paper_wave.natural_frequencies(8)
    # 40 elements per coil: second-order chord error of about 0.5 % (docs/validation.md)
    np.testing.assert_allclose(m.frequencies, exact, rtol=1e-2)
    assert m.labels[0] == "expansion" and {"twist", "bending"} <= set(m.labels[:4])
    # Shares: the beam converges to the exact wave model (the same rod theory): halving h
    # shrinks the largest share difference (0.0075 at 40, 0.0038 at 80 elements per coil; not
    # by the frequencies' factor 4, as both models' shares come from shapes sampled at their
    # own points). A label can then differ only where the two largest shares are closer than
    # twice that difference: mode 8 of the paper spring is such a tie (beam bending 0.499 /
    # twist 0.492, wave twist 0.497 / bending 0.493); every other label, mixed or not, agrees.
    w = paper_wave.modes(8)
    fine = cs.BeamModel(cs.presets.paper(), elements_per_coil=80).modes(8)
    err40 = np.abs(m.energy_fractions - w.energy_fractions).max()
    err80 = np.abs(fine.energy_fractions - w.energy_fractions).max()
    assert err80 < err40
    top2 = np.sort(w.energy_fractions, axis=1)[:, -2:]
    clear = [i for i in range(8) if top2[i, 1] - top2[i, 0] > 2 * err40]
    assert len(clear) >= 7
    assert [m.labels[i] for i in clear] == [w.labels[i] for i in clear]
    assert m.mixed == w.mixed
    # mass-orthonormal shapes over the free DOFs
    M = paper_beam.mass_matrix()[: m.shapes.shape[0], : m.shapes.shape[0]]
    np.testing.assert_allclose(m.shapes.T @ (M @ m.shapes), np.eye(8), atol=1e-8)


def test_harmonic_tends_to_static_and_peaks_at_first_mode(paper_beam):
    k = paper_beam.static_stiffness()
    h = paper_beam.harmonic([0.0, 2.0])
    assert h.point[0].real == pytest.approx(k, rel=1e-9)
    assert h.transfer[1].real == pytest.approx(k, rel=2e-3)
    assert h.point[1].imag == pytest.approx(0.01 * k, rel=1e-2)
    f1 = paper_beam.modes(1).frequencies[0]
    f = np.linspace(0.9 * f1, 1.1 * f1, 41)
    assert abs(f[np.argmax(np.abs(paper_beam.harmonic(f).transfer))] / f1 - 1) < 0.01


def test_time_domain_steady_sine_matches_harmonic(paper_beam):
    # Craig-Bampton reduction + dynamics engine, steady sine at 40 Hz against the harmonic
    # solve of the full FE model (modal damping 0.005 vs loss factor 0.01: equal at resonance,
    # close here since both are small).
    f0, amp = 40.0, 1e-3
    r = paper_beam.simulate(FixedSine(amplitude=amp, frequency=f0, duration=0.5, fade_in=0.1), sample_rate=4000.0)
    t = r.t
    keep = t > 0.3
    def amplitude(x):
        c = np.exp(-2j * np.pi * f0 * t[keep])
        return 2 * np.mean(x[keep] * c)
    kp = amplitude(r.force_top) / amplitude(r.displacement)
    kt = amplitude(r.force_bottom) / amplitude(r.displacement)
    h = paper_beam.harmonic([f0], loss_factor=0.0)
    assert abs(kp) == pytest.approx(abs(h.point[0]), rel=0.02)
    assert abs(kt) == pytest.approx(abs(h.transfer[0]), rel=0.02)


def test_coil_contact_gives_events_under_large_compression():
    spec = cs.presets.helix()
    beam = cs.BeamModel(spec, elements_per_coil=20, contact=True)
    pairs = beam.contacts()
    assert pairs and all(c.gap0 == pytest.approx(spec.active_pitch - spec.wire_diameter) for c in pairs)
    # 3.8 coils of 30 mm clearance: compressing by 125 mm must close gaps.
    r = beam.simulate(FixedSine(amplitude=-0.125, frequency=2.0, duration=0.25), sample_rate=500.0,
                      cutoff_frequency=300.0)
    closings = [e for e in r.events if e.kind == "closing"]
    assert closings and all(0 <= e.element < len(pairs) for e in closings)
    # contact stiffens the spring: the top force exceeds the linear k x_b at full compression
    k = beam.static_stiffness()
    i = np.argmin(r.displacement)
    assert -r.force_top[i] > 1.05 * k * (-r.displacement[i])


def test_errors_name_the_parameter(paper_beam):
    with pytest.raises(cs.InvalidParameterError, match="elements_per_coil"):
        cs.BeamModel(cs.presets.paper(), elements_per_coil=2)
    with pytest.raises(cs.InvalidParameterError, match="elements_per_coil"):
        cs.BeamModel(cs.presets.paper(), elements_per_coil=4.5)
    with pytest.raises(cs.InvalidParameterError, match="frequencies"):
        paper_beam.harmonic([np.inf])
    with pytest.raises(cs.InvalidParameterError, match="count"):
        paper_beam.modes(0)
    with pytest.raises(cs.InvalidParameterError, match="cutoff_frequency"):
        paper_beam.reduced_system(cutoff_frequency=-1.0)


def test_mode_shapes_match_the_exact_model():
    # Same sample points (40 per coil); modal assurance criterion on the nodal translations.
    spec = cs.presets.helix()
    beam, wave = cs.BeamModel(spec, elements_per_coil=40), cs.WaveModel(spec)
    fe = beam.modes(6)
    for j, f in enumerate(wave.natural_frequencies(6)):
        w = wave.mode_shape(f, points_per_coil=40)
        assert np.allclose(w.theta, beam.node_theta)
        a = np.asarray(w.translations).ravel()
        b = np.asarray(beam._core.node_translations(fe.shapes[:, j])).ravel()
        mac = (a @ b) ** 2 / ((a @ a) * (b @ b))
        assert mac > 0.99, (j, mac)
