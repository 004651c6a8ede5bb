"""Track irregularity (issue 17, section 2): spectra, synthesis, profiles."""
import numpy as np
import pytest

from coilspring.errors import InvalidParameterError
from coilspring.vehicle.track import (Roughness, TrackSpec, load_profile_csv, long_wave_psd, synthesize)


def test_spectra_formulas_at_one_point():
    w = 0.5
    # German low interference: A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))
    expect = 4.032e-7 * 0.8246 ** 2 / ((w ** 2 + 0.0206 ** 2) * (w ** 2 + 0.8246 ** 2))
    assert long_wave_psd("german-low", w) == pytest.approx(expect, rel=1e-14)
    assert long_wave_psd("german-high", w) / long_wave_psd("german-low", w) == pytest.approx(1.080e-6 / 4.032e-7)
    # FRA class 4: k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)), A_v in cm^2 rad/m
    expect = 0.25 * 0.5376e-4 * 0.8245 ** 2 / (w ** 2 * (w ** 2 + 0.8245 ** 2))
    assert long_wave_psd("fra-4", w) == pytest.approx(expect, rel=1e-14)
    # FRA class 6 (best track) is smoother than class 1.
    assert long_wave_psd("fra-6", w) < long_wave_psd("fra-1", w)


def test_bands_long_wave_and_roughness():
    spec = TrackSpec("german-low", roughness=Roughness(amplitude=4.15e-8, wavelength_min=0.05, wavelength_max=1.0))
    lam = np.array([200.0, 50.0, 2.0, 0.7, 0.1, 0.04])
    S = spec.psd(2 * np.pi / lam)
    assert S[0] == 0.0 and S[-1] == 0.0        # outside [0.05, 100] m
    assert S[1] == pytest.approx(long_wave_psd("german-low", 2 * np.pi / 50.0))
    assert S[3] == pytest.approx(4.15e-8 / (2 * np.pi / 0.7) ** 3)
    # time-domain PSD: S_t(f) df = S(Omega) dOmega
    v, f = 44.4, np.array([10.0, 63.0])
    assert np.allclose(spec.time_psd(f, v), spec.psd(2 * np.pi * f / v) * 2 * np.pi / v)


def test_synthesis_is_reproducible_and_has_the_spectrum():
    spec = TrackSpec("fra-5", seed=7)
    a = synthesize(spec, 300.0)
    b = synthesize(spec, 300.0)
    c = synthesize(TrackSpec("fra-5", seed=8), 300.0)
    assert np.array_equal(a.z, b.z) and not np.allclose(a.z, c.z)
    # Lines on the periodic grid are orthogonal: the variance is exactly sum S(Omega_k) dOmega,
    # and each line's periodogram power is S(Omega_k) dOmega.
    assert np.var(a.z) == pytest.approx(a.line_power.sum(), rel=1e-9)
    Z = np.fft.rfft(a.z)
    power = 2 * np.abs(Z) ** 2 / a.z.size ** 2
    k = a.line_power > 1e-3 * a.line_power.max()
    assert np.allclose(power[k], a.line_power[k], rtol=1e-8)
    # wavelengths down to 0.05 m: the grid resolves them, and they carry power
    assert a.dx <= 0.05 / 2 and a.line_power[np.argmin(np.abs(2 * np.pi / np.maximum(a.omega, 1e-9) - 0.06))] > 0


def test_profile_csv(tmp_path):
    x = np.linspace(0, 10, 1001)
    z = 1e-3 * np.sin(2 * np.pi * x / 2.5)
    path = tmp_path / "track.csv"
    np.savetxt(path, np.column_stack((x, z * 1e3)), delimiter=",", header="x,z_mm", comments="")
    prof = load_profile_csv(path, z_column="z_mm", unit="mm")
    assert prof.at([1.25, 3.0]) == pytest.approx(np.interp([1.25, 3.0], x, z), abs=1e-12)
    with pytest.raises(InvalidParameterError, match="no column"):
        load_profile_csv(path, z_column="height")
    with pytest.raises(InvalidParameterError, match="covers"):
        prof.at([20.0])


def test_bad_track_inputs():
    with pytest.raises(InvalidParameterError, match="--track"):
        TrackSpec("swiss-cheese")
    with pytest.raises(InvalidParameterError, match="roughness"):
        Roughness(wavelength_min=1.0, wavelength_max=0.5)
    with pytest.raises(InvalidParameterError, match="dx"):
        synthesize(TrackSpec(), 100.0, dx=0.1)
