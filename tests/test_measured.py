"""Measured sweeps: CSV import, K(f) recovered from a synthetic measurement, comparison figures."""
import numpy as np
import pytest

from coilspring import InvalidParameterError
from coilspring.workbench.compare import compare_stiffness, find_peak, measured_static_stiffness
from coilspring.workbench.measured import (MeasuredSweep, load_sweep_csv, measured_stiffness, save_sweep_csv,
                                 sweep_frequency_from_signal)
from sdof_reference import sdof_sweep_stiffness

FREQS = np.linspace(5.0, 65.0, 61)


@pytest.fixture(scope="module")
def bench_record():
    """A 1-70 Hz, 60 s bench sweep of a known single-DOF system (resonance 30 Hz, zeta 0.05)."""
    t, x, Ftop, Fbot, fi, analytic = sdof_sweep_stiffness(1.0, 70.0, 60.0, 2000.0)
    return t, x, Ftop, fi, analytic


def write_bench_csv(path, t, x, F, extra=""):
    """As a bench would: ms, mm, kN, a header with its own names, a comment line."""
    with open(path, "w") as fh:
        fh.write("# test bench export\nzeit_ms;weg_mm;kraft_kN;sigma_MPa\n")
        for ti, xi, fi in zip(t, x, F):
            fh.write(f"{ti * 1e3:.6f};{xi * 1e3:.9g};{fi * 1e-3:.9g};{fi * 1e-6:.6g}\n")
        fh.write(extra)


def load(path, **kw):
    return load_sweep_csv(path, time_column="zeit_ms", displacement_column="weg_mm", force_column="kraft_kN",
                          time_unit="ms", displacement_unit="mm", force_unit="kN", delimiter=";", **kw)


def test_synthetic_bench_sweep_recovered_within_1_percent(tmp_path, bench_record):
    t, x, F, fi, analytic = bench_record
    path = tmp_path / "bench.csv"
    write_bench_csv(path, t, x, F)
    sweep = load(path, stress_columns=["sigma_MPa"])
    np.testing.assert_allclose(sweep.force, F, rtol=1e-8, atol=1e-6)
    assert list(sweep.stress) == ["sigma_MPa"]
    ref = analytic(FREQS)[0]
    for method in ("welch", "spectral-ratio"):
        est = measured_stiffness(sweep, FREQS, method=method)
        err = np.abs(est.stiffness - ref) / np.abs(ref)
        assert err.max() < 0.01, (method, err.max())
    est = measured_stiffness(sweep, FREQS, method="welch")
    assert est.averages == 13 and est.coherence.min() > 0.99
    est = measured_stiffness(sweep, FREQS)
    assert est.method == "spectral-ratio" and est.coherence.min() > 0.99


def test_sweep_frequency_read_from_the_displacement(bench_record):
    t, x, F, fi, _ = bench_record
    estimated = sweep_frequency_from_signal(t, x)
    inner = (t > 2) & (t < 58)
    assert np.max(np.abs(estimated[inner] / fi[inner] - 1)) < 0.005
    est = measured_stiffness(MeasuredSweep(t, x, F), [8.0, 12.0], method="demodulation")
    assert est.method == "demodulation" and np.all(np.isfinite(est.stiffness))


def test_comparison_figures_against_exact_and_perturbed_models(bench_record):
    t, x, F, fi, analytic = bench_record
    est = measured_stiffness(MeasuredSweep(t, x, F), FREQS, method="welch")
    k_static = measured_static_stiffness(est.frequencies, est.stiffness)
    assert k_static == pytest.approx(5e4, rel=0.01)  # k1 k2 / (k1 + k2): extrapolated to 0 Hz
    model_f = np.linspace(1, 100, 991)
    exact = compare_stiffness(est.frequencies, est.stiffness, 5e4, "exact", 5e4, model_f, analytic(model_f)[0])
    assert abs(exact.static_error) < 1e-12 and exact.rms_magnitude_error < 0.005
    assert abs(exact.peak_frequency_error) < 0.005 and abs(exact.peak_magnitude_error) < 0.01
    # The same system 5 % stiffer: K(f) = 1.05 K(f / sqrt(1.05)) exactly.
    stiffer = lambda f: 1.05 * analytic(f / np.sqrt(1.05))[0]
    c = compare_stiffness(est.frequencies, est.stiffness, 5e4, "stiffer", 1.05 * 5e4, model_f, stiffer(model_f))
    assert c.static_error == pytest.approx(0.05)
    assert c.peak_frequency_error == pytest.approx(np.sqrt(1.05) - 1, abs=0.005)
    assert c.peak_magnitude_error == pytest.approx(0.05, abs=0.01)


def test_find_peak_parabola_and_edges():
    f = np.linspace(0, 10, 11)
    p = find_peak(f, -(f - 4.3) ** 2 + 70)
    assert p.frequency == pytest.approx(4.3) and p.magnitude == pytest.approx(70)
    assert find_peak(f, f) is None


def test_round_trip_in_default_format(tmp_path):
    t = np.arange(100) * 1e-3
    s = MeasuredSweep(t, np.sin(t), np.cos(t))
    save_sweep_csv(tmp_path / "s.csv", s)
    back = load_sweep_csv(tmp_path / "s.csv")
    np.testing.assert_allclose(back.displacement, s.displacement, rtol=1e-9)


def _good_lines(n=100):
    return ["time,displacement,force"] + [f"{i * 1e-3},{np.sin(i / 5):.6f},{np.cos(i / 5):.6f}" for i in range(n)]


@pytest.mark.parametrize("edit, kwargs, message", [
    (lambda L: L[:5], {}, "file: s.csv holds 4 samples; at least 64"),
    (lambda L: L[:20] + ["0.019,,1.0"] + L[21:], {}, "displacement: 1 missing or non-finite value.*line 21"),
    (lambda L: L[:30] + ["0.029,1.0,nan"] + L[31:], {}, "force: 1 missing or non-finite value.*line 31"),
    (lambda L: L[:40] + ["0.01,1.0,1.0"] + L[41:], {}, "time: must increase strictly; line 41"),
    (lambda L: L[:10] + ["0.009,abc,1.0"] + L[11:], {}, "displacement: line 11 of s.csv: 'abc' is not a number"),
    (lambda L: L, dict(force_column="F"), "force_column: no column 'F'; the header has time, displacement, force"),
    (lambda L: L, dict(force_column=7), "force_column: index 7 is outside"),
    (lambda L: L, dict(time_unit="h"), "time_unit: unknown unit 'h'; allowed: s, ms"),
    (lambda L: L[1:], {}, "time_column: the file has no header"),
    (lambda L: [], {}, "file: .* holds no data"),
])
def test_bad_files_are_rejected_naming_the_problem(tmp_path, edit, kwargs, message):
    path = tmp_path / "s.csv"
    path.write_text("\n".join(edit(_good_lines())) + "\n")
    with pytest.raises(InvalidParameterError, match=message):
        load_sweep_csv(path, **kwargs)


def test_missing_file_and_unknown_method(tmp_path):
    with pytest.raises(InvalidParameterError, match="file: cannot read"):
        load_sweep_csv(tmp_path / "none.csv")
    t = np.arange(200) * 1e-3
    with pytest.raises(InvalidParameterError, match="method: unknown method 'fft'"):
        measured_stiffness(MeasuredSweep(t, np.sin(50 * t), np.cos(50 * t)), method="fft")


def test_chain_model_sweep_as_a_measurement_recovered_within_1_percent(tmp_path):
    """The chain model's own time simulation (CVODE) of a 1-100 Hz sweep, written in bench
    units and read back, gives its harmonic K_t within 1 % through the first resonance (damping
    ratio 0.005, the spring's default)."""
    import coilspring as cs
    from coilspring.excitation import LinearSweep

    chain = cs.ChainModel(cs.presets.paper(), n_masses=10, damping_ratio=0.005)
    r = chain.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=100.0, duration=20.0), sample_rate=1000,
                       rtol=1e-8)
    path = tmp_path / "chain.csv"
    save_sweep_csv(path, MeasuredSweep(r.t, r.displacement, r.force_bottom), displacement_unit="mm", force_unit="kN")
    sweep = load_sweep_csv(path, displacement_unit="mm", force_unit="kN")
    freqs = np.linspace(5.0, 95.0, 181)  # first mode of the 10-mass chain: 68 Hz
    exact = chain.harmonic(freqs, damping="viscous").transfer
    est = measured_stiffness(sweep, freqs)
    assert np.max(np.abs(est.stiffness / exact - 1)) < 0.01
    assert est.coherence.min() > 0.9
