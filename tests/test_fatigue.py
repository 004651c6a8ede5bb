"""Fatigue damage (issue 17, section 4): rainflow vs spectral methods vs the closed form."""
import numpy as np
import pytest

from coilspring.errors import InvalidParameterError
from coilspring.fatigue import (ILLUSTRATIVE_SN, SNCurve, narrowband_damage_closed_form, rainflow_damage,
                                spectral_damage, stress_measures, pure_shear_measures, load_sn)


def synthesize(fs, duration, bands, seed):
    """Gaussian process by random-phase synthesis of a one-sided PSD made of flat bands
    [(f0, f1, level Pa^2/Hz)]: x = sum sqrt(2 S df) cos(2 pi f t + phi). Returns x, f, S."""
    n = int(fs * duration)
    f = np.fft.rfftfreq(n, 1 / fs)
    S = np.zeros_like(f)
    for f0, f1, level in bands:
        S[(f >= f0) & (f <= f1)] += level
    phase = np.random.default_rng(seed).random(f.size)
    X = np.sqrt(S * f[1] / 2) * n * np.exp(2j * np.pi * phase)
    return np.fft.irfft(X, n), f, S


PURE_BASQUIN = SNCurve(reference_amplitude=100e6, reference_cycles=1e6, slope=4.0, fatigue_limit=0.0,
                       ultimate_strength=1e9)


def moments(f, S):
    w = 2 * np.pi * f
    return np.trapezoid(S, f), np.trapezoid(w ** 2 * S, f)


def test_narrowband_rainflow_and_spectral_match_rayleigh_closed_form():
    # 20 +- 2 Hz: alpha_2 > 0.998, so rainflow -> Rayleigh; 600 s = 12 000 cycles. The record's
    # statistical scatter is ~1 % (6 seeds, 2700 s: 0.5 %), 5 x below the 5 % the issue asks.
    fs, T = 800.0, 600.0
    x, f, S = synthesize(fs, T, [(18.0, 22.0, (20e6) ** 2 / 4.0)], seed=1)
    keep = S > 0
    m0, m2 = moments(f[keep], S[keep])  # the same trapezoid rule as FLife's moments
    closed = narrowband_damage_closed_form(m0, m2, T, PURE_BASQUIN.slope, PURE_BASQUIN.basquin_constant())
    rain = rainflow_damage(x, 1 / fs, PURE_BASQUIN, static_stress=0.0).damage
    dirlik = spectral_damage(f[keep], S[keep], T, PURE_BASQUIN, method="dirlik").damage
    nb = spectral_damage(f[keep], S[keep], T, PURE_BASQUIN, method="narrowband").damage
    assert rain == pytest.approx(closed, rel=0.05)
    assert dirlik == pytest.approx(closed, rel=0.05)
    # The numerical integral of the Rayleigh density is the closed form (quadrature, 1e-10).
    assert nb == pytest.approx(closed, rel=1e-6)


def test_dirlik_and_rainflow_agree_on_a_broadband_process():
    # Bimodal process (alpha_2 ~ 0.4): the case where narrow-band fails and Dirlik is meant to hold.
    fs, T = 1000.0, 300.0
    bands = [(5.0, 15.0, (30e6) ** 2 / 10.0), (60.0, 90.0, (15e6) ** 2 / 30.0)]
    x, f, S = synthesize(fs, T, bands, seed=3)
    sn = PURE_BASQUIN
    rain = rainflow_damage(x, 1 / fs, sn, static_stress=0.0).damage
    # The whole one-sided PSD (zeros between the bands: a trapezoid across a gap would add power).
    dirlik = spectral_damage(f, S, T, sn, method="dirlik").damage
    tb = spectral_damage(f, S, T, sn, method="tovo_benasciutti").damage
    nb = spectral_damage(f, S, T, sn, method="narrowband").damage
    assert 1 / 1.5 < dirlik / rain < 1.5
    assert 1 / 1.5 < tb / rain < 1.5
    assert nb > dirlik  # narrow-band is conservative for a broadband process


def test_spectral_integral_equals_flife_closed_form_without_limit():
    from FLife import Dirlik, SpectralData

    f = np.linspace(1, 200, 400)
    S = 1e12 * np.exp(-((f - 60) / 15) ** 2) + 2e12 * np.exp(-((f - 10) / 3) ** 2)
    sn = PURE_BASQUIN
    ours = spectral_damage(f, S, 1.0, sn, method="dirlik").damage
    life = Dirlik(SpectralData(input={"PSD": S, "f": f})).get_life(C=sn.basquin_constant(), k=sn.slope)
    assert ours == pytest.approx(1.0 / life, rel=1e-6)


def test_goodman_and_fatigue_limit():
    sn = SNCurve(reference_amplitude=200e6, reference_cycles=2e6, slope=5.0, fatigue_limit=150e6,
                 ultimate_strength=1000e6)
    t = np.arange(10001) * 1e-3
    amp, mean = 120e6, 400e6
    x = mean + amp * np.cos(2 * np.pi * 10 * t)   # peak to peak: 100 full cycles
    r = rainflow_damage(x, 1e-3, sn)              # mean = the record's mean = 400 MPa
    eq = amp / (1 - mean / 1000e6)                # 200 MPa: exactly the reference point
    assert eq > sn.fatigue_limit
    assert r.damage == pytest.approx(100 / 2e6, rel=1e-3)
    below = rainflow_damage(mean + 80e6 * np.sin(2 * np.pi * 10 * t), 1e-3, sn)  # 133 MPa < limit
    assert below.damage == 0.0 and below.damage_per_second == 0.0
    per_km = rainflow_damage(x, 1e-3, sn, speed=50.0)  # 10 s at 50 m/s = 0.5 km
    assert per_km.damage_per_km == pytest.approx(r.damage / 0.5)
    assert per_km.life_km == pytest.approx(0.5 / r.damage)


def test_stress_measures_of_pure_shear_and_uniaxial():
    tau = 300e6
    comp = np.array([0, 0, 0, tau, 0, 0.0])
    m = stress_measures(comp)
    p = pure_shear_measures(tau)
    for name in ("von_mises", "max_principal", "max_shear"):
        assert m[name] == pytest.approx(p[name], rel=1e-12)
    assert m["von_mises"] == pytest.approx(np.sqrt(3) * tau)
    u = stress_measures(np.array([-200e6, 0, 0, 0, 0, 0]))
    assert u["von_mises"] == pytest.approx(-200e6) and u["max_shear"] == pytest.approx(-100e6)


def test_bad_inputs_name_the_parameter(tmp_path):
    with pytest.raises(InvalidParameterError, match="sn.slope"):
        SNCurve(reference_amplitude=1e8, reference_cycles=1e6, slope=0.5, fatigue_limit=0, ultimate_strength=1e9)
    with pytest.raises(InvalidParameterError, match="mean stress"):
        rainflow_damage(np.array([1.1e9, 1.2e9, 1.0e9, 1.3e9]), 0.01, PURE_BASQUIN)
    with pytest.raises(InvalidParameterError, match="method"):
        spectral_damage([1, 2, 3, 4], [1, 1, 1, 1], 1.0, PURE_BASQUIN, method="magic")
    (tmp_path / "sn.toml").write_text("[sn]\nslope = 5\n")
    with pytest.raises(InvalidParameterError, match="sn.reference_amplitude"):
        load_sn(tmp_path / "sn.toml")
    assert "ILLUSTRATIVE" in ILLUSTRATIVE_SN.label
