"""Vector fitting and the passivity test/enforcement against independent references: a known
rational function, brute-force sampling of Re Z on a dense grid."""
import numpy as np
import pytest

pytest.importorskip("scipy", minversion="1.15")

from coilspring.errors import InvalidParameterError
from coilspring.fitting.passivity import crossing_frequencies, enforce_passivity, is_passive, violations
from coilspring.fitting.vector_fit import PoleResidueFit, vector_fit


def _known():
    poles = np.array([-2.0 + 2 * np.pi * 40j, -6.0 + 2 * np.pi * 110j, -300.0 + 0j])
    res = np.array([[5e3 + 2e3j], [-1e3 + 4e3j], [2e4 + 0j]])
    return PoleResidueFit(poles=poles, residues=res, d=np.array([3.0]), e=np.array([0.0]))


def test_vector_fit_recovers_a_known_rational_function():
    ref = _known()
    f = np.linspace(1, 200, 400)
    s = 2j * np.pi * f
    fit = vector_fit(s, ref.evaluate(s), n_pairs=2, n_real=1, asymptote="constant")
    # Exact data of the fitted order: poles and response to round-off x conditioning.
    assert np.allclose(np.sort_complex(fit.poles), np.sort_complex(ref.poles), rtol=1e-8)
    f2 = np.linspace(0.5, 400, 999)
    assert np.max(np.abs(fit.evaluate(2j * np.pi * f2) - ref.evaluate(2j * np.pi * f2))) \
        < 1e-8 * np.max(np.abs(ref.evaluate(2j * np.pi * f2)))


def test_vector_fit_flips_unstable_poles_and_rejects_bad_input():
    f = np.linspace(1, 200, 200)
    s = 2j * np.pi * f
    fit = vector_fit(s, _known().evaluate(s), n_pairs=4, n_real=0)
    assert np.all(fit.poles.real < 0)
    with pytest.raises(InvalidParameterError, match="values"):
        vector_fit(s, np.full(len(s), np.nan), n_pairs=2)
    with pytest.raises(InvalidParameterError, match="asymptote"):
        vector_fit(s, _known().evaluate(s), n_pairs=2, asymptote="quadratic")


def _brute_force_negative(fit, w):
    return fit.evaluate(1j * w)[:, 0].real < 0


def test_hamiltonian_crossings_match_dense_sampling():
    # Z = d + r/(s-p) + conj with a residue whose real part makes Re Z dip below zero near 40 Hz.
    p = -3.0 + 2 * np.pi * 40j
    for d in (0.5, 0.0):  # Hamiltonian matrix (d > 0) and pencil (d = 0)
        fit = PoleResidueFit(poles=np.array([p]), residues=np.array([[-1.0 + 30.0j]]), d=np.array([d]),
                             e=np.array([0.0]))
        w = np.linspace(1e-3, 2 * np.pi * 200, 400001)
        neg = _brute_force_negative(fit, w)
        changes = w[1:][np.diff(neg.astype(int)) != 0]
        cross = crossing_frequencies(fit)
        cross = cross[cross > 1e-3]
        assert len(cross) == len(changes) >= 1
        assert np.allclose(cross, changes, atol=2 * (w[1] - w[0]))
        v = violations(fit)
        assert v and all(x.value < 0 for x in v)


def test_enforcement_makes_the_model_passive_with_a_small_change():
    ref = PoleResidueFit(poles=np.array([-3.0 + 2 * np.pi * 40j, -20.0 + 2 * np.pi * 150j]),
                         residues=np.array([[50.0 + 5.0j], [200.0 - 30.0j]]), d=np.array([0.0]), e=np.array([0.0]))
    bad = PoleResidueFit(poles=ref.poles, residues=ref.residues + np.array([[-52.0 + 0j], [0j]]), d=ref.d, e=ref.e)
    w = np.linspace(1e-3, 2 * np.pi * 2000, 200001)
    assert np.any(_brute_force_negative(bad, w)) and not is_passive(bad)
    f = np.linspace(1, 200, 400)
    s = 2j * np.pi * f
    fixed = enforce_passivity(bad, s, np.ones_like(f), asymptote="none")
    assert is_passive(fixed)
    assert not np.any(fixed.evaluate(1j * w)[:, 0].real < -1e-12 * np.abs(fixed.evaluate(1j * w)).max())
    # The change is of the size of the violation, not of the model.
    change = np.abs(fixed.evaluate(s) - bad.evaluate(s)).max()
    assert change < 0.5 * np.abs(bad.evaluate(s)).max()
    assert np.allclose(fixed.poles, bad.poles)
