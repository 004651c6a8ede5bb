"""The fitted state-space spring on the paper spring (coarse solid mesh): fit targets checked
against the flexible model it was fitted to, off the fitted grid, in the time domain, and its
realisation and passivity checked independently."""
import numpy as np
import pytest

pytest.importorskip("scipy", minversion="1.15")

import coilspring as cs
from coilspring.excitation import LinearSweep
from coilspring.fitting import FitError
from coilspring.models import registry
from coilspring.models.fitted import FittedSpring
from coilspring.workbench.sweep_windows import off_resonance_windows, windowed_rms_difference

TOL = 0.02  # the target: |K_fit - K| <= 2 % of max(|K|, k)


@pytest.fixture(scope="module")
def models():
    cache = {}
    spec = cs.presets.paper()
    fitted = registry.build("fitted", spec, "coarse", cache=cache).model
    return cache["flexible"].model, fitted


def test_fit_meets_the_target_between_the_fitted_frequencies(models):
    flex, fitted = models
    k = flex.static_stiffness()
    assert fitted.order <= 30 and fitted.fit.max_error() <= TOL
    # Independent check: the flexible model at frequencies the fit never saw (grid midpoints).
    f = np.arange(1.0, 200.0, 0.25) + 0.125
    ref = flex.harmonic(f, viscous=True)
    h = fitted.harmonic(f)
    for a, b in ((h.point, ref.point), (h.transfer, ref.transfer)):
        err = np.abs(a - b) / np.maximum(np.abs(b), k)
        assert err.max() <= TOL, f"max error {err.max():.3g} at {f[np.argmax(err)]} Hz"


def test_static_stiffness_is_pinned_exactly(models):
    flex, fitted = models
    k = flex.static_stiffness()
    h = fitted.harmonic([0.0])
    assert fitted.static_stiffness() == k
    assert abs(h.point[0] / k - 1) < 1e-12 and abs(h.transfer[0] / k - 1) < 1e-12


def test_state_space_realises_the_fit_and_is_stable(models):
    _, fitted = models
    ss = fitted.state_space()
    A, B, C, D, E = (ss[n] for n in "ABCDE")
    assert A.shape == (fitted.order, fitted.order) and B.shape == (fitted.order, 2) and C.shape == (2, fitted.order)
    assert np.max(np.linalg.eigvals(A).real) < 0
    f = np.array([0.0, 5.0, 63.0, 120.0, 199.0, 1e4])
    h = fitted.harmonic(f)
    for fi, kp, kt in zip(f, h.point, h.transfer):
        s = 2j * np.pi * fi
        H = C @ np.linalg.solve(s * np.eye(len(A)) - A, B) + D + s * E
        # reactions: [[K_bb, -K_t], [-K_t, K_p]] with the mirror K_bb = K_p
        assert np.allclose(H, [[kp, -kt], [-kt, kp]], rtol=1e-9, atol=1e-9 * abs(kp))


def test_fitted_model_is_passive_on_a_dense_grid(models):
    _, fitted = models
    assert fitted.is_passive()
    # Independent of the Hamiltonian test: Im of the eigenvalues of the 2x2 K(j w) >= 0.
    f = np.concatenate([np.geomspace(1e-3, 1.0, 200), np.arange(1.0, 400.0, 0.01), np.geomspace(400, 1e6, 400)])
    h = fitted.harmonic(f)
    k = fitted.static_stiffness()
    lam = np.stack([h.point - h.transfer, h.point + h.transfer])  # the eigenvalues of the symmetric 2x2
    assert np.all(lam.imag >= -1e-9 * np.maximum(np.abs(lam), k))


def test_sweep_matches_the_flexible_model_away_from_resonances(models):
    flex, fitted = models
    # Faded in: a sweep that starts with a velocity jump rings every mode, also those above the
    # fitted band that the fit leaves out by design (docs/multibody.md).
    ex = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=2.0, fade_in=0.2)
    a = flex.simulate(ex, sample_rate=2000.0)
    b = fitted.simulate(ex, sample_rate=2000.0)
    assert np.allclose(a.t, b.t, rtol=0, atol=1e-12) and np.allclose(a.displacement, b.displacement, rtol=1e-12, atol=1e-15)
    # 0.05 s windows (5 Hz of the sweep) after the fade-in, 3 % or 2 Hz from every constrained
    # mode of the flexible model
    windows = off_resonance_windows(a.frequency, flex.frequencies, 100, start=400)
    for fa, fb in ((a.force_bottom, b.force_bottom), (a.force_top, b.force_top)):
        diff = windowed_rms_difference(fa, fb, windows)
        worst = int(np.argmax(diff))
        assert diff[worst] <= TOL, f"{a.frequency[windows[worst]].min():.1f} Hz: {diff[worst]:.3%}"
    assert len(windows) >= 8


def test_modes_are_the_lightly_damped_poles(models):
    flex, fitted = models
    m = fitted.modes()
    assert len(m) >= 3 and np.all(np.diff(m.frequencies) >= 0)
    # The first surge mode of the flexible model (64 Hz) is a pole of the fit to 1e-3.
    assert np.min(np.abs(m.frequencies / flex.frequencies[0] - 1)) < 1e-3


def test_too_strict_a_tolerance_raises_with_the_best_error(models):
    flex, _ = models
    with pytest.raises(FitError, match="best error") as info:
        FittedSpring.from_model(flex, tolerance=1e-4, max_states=8, step_hz=1.0)
    assert info.value.best_error > 1e-4 and info.value.best_order <= 8


def test_bad_input_names_the_parameter(models):
    flex, fitted = models
    with pytest.raises(cs.InvalidParameterError, match="band"):
        FittedSpring.from_model(flex, band=(200.0, 1.0))
    with pytest.raises(cs.InvalidParameterError, match="static_stiffness"):
        FittedSpring.from_response(np.linspace(1, 10, 20), np.ones(20), np.ones(20), -1.0)
    with pytest.raises(cs.InvalidParameterError, match="frequencies"):
        FittedSpring.from_response(np.array([1.0, 1.0, 2.0] * 4), np.ones(12), np.ones(12), 1.0)
    with pytest.raises(cs.InvalidParameterError, match="tolerance"):
        FittedSpring.from_response(np.linspace(1, 10, 20), np.ones(20), np.ones(20), 1.0, tolerance=0.0)


def test_fit_to_noisy_bench_data_stays_passive():
    """Synthetic bench data: the chain's sweep with 1 % noise on every signal, K_p and K_t from
    the workbench's estimator (as coilspring compare uses). The estimate is off by up to ~25 %
    (low frequencies, little excitation per Hz), so the order is given (no tolerance to meet):
    the fit must come out stable and passive, with K(0) the estimate's static stiffness."""
    from coilspring.workbench.compare import measured_static_stiffness
    from coilspring.workbench.measured import estimate_stiffness

    spec = cs.presets.paper()
    chain = cs.ChainModel(spec, n_masses=12)
    r = chain.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=150.0, duration=8.0), sample_rate=2000.0)
    rng = np.random.default_rng(3)
    noisy = lambda x: x + 0.01 * np.std(x) * rng.standard_normal(len(x))
    x, ft, fb = noisy(r.displacement), noisy(r.force_top), noisy(r.force_bottom)
    f = np.linspace(5.0, 140.0, 400)
    fitted = FittedSpring.from_sweep(r.t, x, ft, fb, band=(5.0, 140.0), order=16)
    assert fitted.order == 16 and fitted.is_passive()
    ss = fitted.state_space()
    assert np.max(np.linalg.eigvals(ss["A"]).real) < 0
    fd = np.arange(0.01, 1000.0, 0.01)
    h = fitted.harmonic(fd)
    k = fitted.static_stiffness()
    lam = np.stack([h.point - h.transfer, h.point + h.transfer])
    assert np.all(lam.imag >= -1e-9 * np.maximum(np.abs(lam), k))
    data = estimate_stiffness(r.t, x, fb, f)
    assert fitted.static_stiffness() == measured_static_stiffness(data.frequencies, data.stiffness)
    assert abs(fitted.harmonic([0.0]).transfer[0] / fitted.static_stiffness() - 1) < 1e-12


def test_cli_knows_the_fitted_model_and_the_exudyn_format(tmp_path):
    from coilspring import cli

    assert "fitted" in registry.parse_model_list("fitted")
    # The Exudyn format is for the flexible model only: refused before anything is built.
    with pytest.raises(cs.InvalidParameterError, match="--format"):
        cli.main(["--debug", "export", "--model", "chain", "--format", "exudyn", "--mesh", "coarse",
                  "--out", str(tmp_path)])
