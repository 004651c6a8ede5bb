"""Generic Craig-Bampton through the Python module, against scipy's dense eigen solver."""
import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp

from coilspring import InvalidParameterError, SolverError, _core
from tolerances import frequency_tolerance


def chain(n, k, m):
    main = np.full(n, 2 * k)
    main[[0, -1]] = k
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csc")
    M = sp.identity(n, format="csc") * m
    return K, M


def test_reduced_static_stiffness_and_frequencies_match_scipy():
    n, k, m = 300, 1e8, 0.02
    K, M = chain(n, k, m)
    r = _core.craig_bampton(K, M, [0, n - 1], max_frequency_hz=1500.0)
    # Static condensation of the full model on the two ends (scipy dense solve).
    Kd = K.toarray()
    i = np.arange(1, n - 1)
    b = np.array([0, n - 1])
    Kc = Kd[np.ix_(b, b)] - Kd[np.ix_(b, i)] @ np.linalg.solve(Kd[np.ix_(i, i)], Kd[np.ix_(i, b)])
    np.testing.assert_allclose(r.stiffness[:2, :2], Kc, rtol=1e-9, atol=1e-9 * k / n)
    # Fixed-interface modes: every full-model constrained mode below the cutoff, none missing.
    w2 = scipy.linalg.eigh(Kd[np.ix_(i, i)], M.toarray()[np.ix_(i, i)], eigvals_only=True)
    f_full = np.sqrt(w2) / (2 * np.pi)
    below = f_full[f_full < 1500.0]
    np.testing.assert_allclose(r.frequencies_hz, below, rtol=frequency_tolerance())  # dense eigh: exact to rounding
    assert r.basis.shape == (n, 2 + len(below))
    np.testing.assert_allclose(r.basis.T @ (M @ r.basis), r.mass, rtol=0, atol=1e-12 * n * m)


def test_errors_name_the_parameter():
    K, M = chain(10, 1.0, 1.0)
    with pytest.raises(InvalidParameterError, match="boundary"):
        _core.craig_bampton(K, M, [])
    with pytest.raises(InvalidParameterError, match="max_frequency_hz"):
        _core.craig_bampton(K, M, [0], max_frequency_hz=-1.0)
    Kfloat = K.tolil()
    Kfloat[4, 5] = Kfloat[5, 4] = 0.0
    Kfloat[4, 4] -= 1.0
    Kfloat[5, 5] -= 1.0
    with pytest.raises(SolverError, match="K_ii is singular"):
        _core.craig_bampton(Kfloat.tocsc(), M, [0])
