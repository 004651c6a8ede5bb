"""The sweep stiffness estimator against signals of known FRF."""
import numpy as np
import pytest
from scipy import signal

from coilspring import InvalidParameterError
from coilspring.workbench.frf import demodulated_stiffness, spectral_ratio_stiffness, welch_stiffness
from sdof_reference import linear_sweep, sdof_sweep_stiffness


def test_constant_complex_stiffness_linear_sweep_with_preload():
    k = 4.78e5 * (1 + 0.01j) * np.exp(0.3j)
    t, fi, phi = linear_sweep(1.0, 80.0, 20.0, 4000.0)
    a, preload = 2e-3, -0.01
    x = preload + a * np.sin(phi)
    F = k.real * preload + np.imag(k * a * np.exp(1j * phi))
    freqs = np.linspace(1.0, 80.0, 40)  # both ends included: windows shrink / slide there
    est = demodulated_stiffness(t, x, F, fi, freqs)
    assert est.method == "demodulation" and est.coherence is None
    np.testing.assert_allclose(est.stiffness, k, rtol=1e-6)
    assert est.cycles.min() >= 2 and est.cycles.max() == 8


def test_log_sweep_down_nonuniform_sampling_callable_frequency():
    rng = np.random.default_rng(1)
    k = 1e5 * (1 - 0.2j)
    f0, f1, T = 100.0, 5.0, 15.0
    t = np.sort(rng.uniform(0, T, 60000))
    L = T / np.log(f1 / f0)
    inst = lambda tt: f0 * np.exp(tt / L)
    phi = 2 * np.pi * f0 * L * (np.exp(t / L) - 1)
    x = 1e-3 * np.sin(phi)
    F = np.imag(k * 1e-3 * np.exp(1j * phi))
    est = demodulated_stiffness(t, x, F, inst, [6.0, 20.0, 50.0, 90.0], cycles=10)
    np.testing.assert_allclose(est.stiffness, k, rtol=1e-3)


def test_sdof_slow_sweep_demodulation_within_1_percent():
    t, x, Ftop, Fbot, fi, analytic = sdof_sweep_stiffness(5.0, 55.0, 50.0, 4000.0, zeta=0.2)
    freqs = np.linspace(8.0, 52.0, 45)  # resonance near 30 Hz
    Kp, Kt = analytic(freqs)
    for F, ref in ((Ftop, Kp), (Fbot, Kt)):
        est = demodulated_stiffness(t, x, F, fi, freqs)
        err = np.abs(est.stiffness - ref) / np.abs(ref)
        assert err.max() < 0.01, err.max()


def test_sdof_fast_sweep_spectral_ratio_exact_and_demodulation_bias_as_documented():
    zeta, fn, rate = 0.05, 30.0, 1.0  # 3 Hz half-power bandwidth, 1 Hz/s
    t, x, Ftop, Fbot, fi, analytic = sdof_sweep_stiffness(2.0, 60.0, 58.0, 5000.0, zeta=zeta)
    freqs = np.linspace(5.0, 55.0, 51)
    Kp, Kt = analytic(freqs)
    for F, ref in ((Ftop, Kp), (Fbot, Kt)):
        est = spectral_ratio_stiffness(t, x, F, freqs)
        assert est.method == "spectral-ratio"
        assert np.max(np.abs(est.stiffness - ref) / np.abs(ref)) < 0.002
        # The lock-in lags the sweep: peak error about 0.15 r / (zeta f_n)^2 (docs/workbench.md).
        demod = demodulated_stiffness(t, x, F, fi, freqs)
        bias = np.max(np.abs(demod.stiffness - ref) / np.abs(ref))
        predicted = 0.15 * rate / (zeta * fn) ** 2
        assert 0.7 * predicted < bias < 1.4 * predicted, (bias, predicted)


def test_welch_white_noise_through_known_filter():
    rng = np.random.default_rng(7)
    fs, n = 1000.0, 2 ** 18
    t = np.arange(n) / fs
    b, a = signal.butter(2, 150.0, fs=fs)
    x = rng.standard_normal(n)
    F = 3e4 * signal.lfilter(b, a, x)
    est = welch_stiffness(t, x, F, segment_duration=1.024, overlap=0.5)
    assert est.method == "welch-h1" and est.averages == 511
    _, H = signal.freqz(b, a, worN=est.frequencies, fs=fs)
    band = est.frequencies < 300
    err = np.abs(est.stiffness[band] - 3e4 * H[band]) / np.abs(3e4 * H[band])
    assert err.max() < 0.01
    assert est.coherence[band].min() > 0.999


def test_welch_with_output_noise_unbiased_and_coherence_as_expected():
    rng = np.random.default_rng(3)
    fs, n = 1000.0, 2 ** 18
    t = np.arange(n) / fs
    b, a = signal.butter(2, 100.0, fs=fs)
    x = rng.standard_normal(n)
    F = signal.lfilter(b, a, x) + 0.5 * rng.standard_normal(n)
    freqs = np.array([10.0, 50.0, 100.0, 150.0, 200.0])
    est = welch_stiffness(t, x, F, 0.512, overlap=0.5, window="hamming", frequencies=freqs)
    _, H = signal.freqz(b, a, worN=freqs, fs=fs)
    expected_coherence = np.abs(H) ** 2 / (np.abs(H) ** 2 + 0.25)
    np.testing.assert_allclose(est.coherence, expected_coherence, atol=0.03)
    np.testing.assert_allclose(est.stiffness, H, atol=0.05)
    assert np.all(est.frequencies == freqs)


def _ok_signals(n=2000):
    t = np.arange(n) / 1000.0
    return t, np.sin(2 * np.pi * 10 * t), np.cos(2 * np.pi * 10 * t)


@pytest.mark.parametrize("which, change, message", [
    ("x", lambda a: np.where(np.arange(a.size) == 5, np.nan, a), "displacement: holds 1 non-finite"),
    ("F", lambda a: np.where(np.arange(a.size) == 9, np.inf, a), "force: holds 1 non-finite"),
    ("t", lambda a: np.where(np.arange(a.size) == 100, a[99], a), "t: time must increase strictly; sample 100"),
    ("t", lambda a: a[:10], "too few samples"),
    ("F", lambda a: a[:-1], "one sample per time sample"),
])
@pytest.mark.parametrize("method", ["demod", "welch"])
def test_bad_signals_are_rejected(which, change, message, method):
    t, x, F = _ok_signals()
    if which == "t" and message == "too few samples":
        t, x, F = t[:10], x[:10], F[:10]
    elif which == "t":
        t = change(t)
    elif which == "x":
        x = change(x)
    else:
        F = change(F)
    with pytest.raises(InvalidParameterError, match=message):
        if method == "demod":
            demodulated_stiffness(t, x, F, np.full(t.size, 10.0), [10.0])
        else:
            welch_stiffness(t, x, F, 0.1)


@pytest.mark.parametrize("kwargs, message", [
    (dict(frequencies=[30.0]), "frequencies: 30 Hz is outside"),
    (dict(frequencies=[10.0], cycles=1), "cycles: must be a whole number >= 2"),
    (dict(frequencies=[10.0], inst_frequency=-1.0), "inst_frequency: must be finite and > 0"),
])
def test_bad_demodulation_options(kwargs, message):
    t, x, F = _ok_signals()
    kwargs.setdefault("inst_frequency", np.full(t.size, 10.0))
    if np.isscalar(kwargs["inst_frequency"]):
        kwargs["inst_frequency"] = np.full(t.size, kwargs["inst_frequency"])
    with pytest.raises(InvalidParameterError, match=message):
        demodulated_stiffness(t, x, F, **kwargs)


@pytest.mark.parametrize("kwargs, message", [
    (dict(segment_duration=5.0), "segment_duration: must be > 0 and at most"),
    (dict(segment_duration=0.005), "at least 16 are needed"),
    (dict(segment_duration=0.1, overlap=1.0), r"overlap: must be in \[0, 1\)"),
    (dict(segment_duration=0.1, window="nonsense"), "window: unknown window"),
    (dict(segment_duration=0.1, frequencies=[600.0]), "frequencies: 600 Hz is outside"),
])
def test_bad_welch_options(kwargs, message):
    t, x, F = _ok_signals()
    with pytest.raises(InvalidParameterError, match=message):
        welch_stiffness(t, x, F, **kwargs)


def test_welch_rejects_nonuniform_sampling():
    t, x, F = _ok_signals()
    t = t.copy()
    t[500:] += 0.0005
    with pytest.raises(InvalidParameterError, match="t: Welch estimation needs uniform sampling"):
        welch_stiffness(t, x, F, 0.1)
