"""The seat-matrix (all seat DOFs) fit against an exactly rational reference: a small damped
modal system condensed on its seat DOFs (5 modes, 4 seat DOFs), whose H(s) has 5 pole pairs
with rank-1 residues. Passivity by the Hamiltonian test against dense sampling of the
eigenvalues of Im H(j w), and its enforcement. The paper spring's 12 x 12 fit (how many states
2 % takes) is measured by benchmarks/bench_seat_matrix.py."""
import numpy as np
import pytest

pytest.importorskip("scipy", minversion="1.15")

from coilspring.fitting.seat_matrix import SeatMatrixFit, _enforce, fit_seat_matrix  # noqa: E402

F_MODES = np.array([40.0, 75.0, 110.0, 150.0, 185.0])


def _system():
    rng = np.random.default_rng(7)
    m, n = 4, len(F_MODES)
    w = 2 * np.pi * F_MODES
    Kfp = rng.normal(size=(n, m)) * w[:, None] * 30.0
    S = np.diag([0.0, 2e5, 5e5, 1e6])  # the static stiffness: singular, like a free spring's
    R = np.linalg.qr(rng.normal(size=(m, m)))[0]
    K0 = R @ S @ R.T + np.diag([1e3] * m)
    Kpp = K0 + Kfp.T @ np.diag(1 / w ** 2) @ Kfp
    zeta = 0.01

    def H(f):
        s = 2j * np.pi * np.asarray(f, dtype=float)
        return np.array([Kpp - Kfp.T @ np.diag(1 / (w ** 2 + 2 * zeta * w * si + si ** 2)) @ Kfp for si in s])

    return H, K0


def _min_damping_eigenvalue(fit, f):
    """Smallest eigenvalue of W Im H(j w) W (>= 0 for a passive H) over f, relative to the largest."""
    W = fit.scale
    Hi = W[None, :, None] * fit.stiffness(f).imag * W[None, None, :]
    lam = np.linalg.eigvalsh(0.5 * (Hi + np.transpose(Hi, (0, 2, 1))))
    return lam.min() / np.abs(lam).max()


@pytest.fixture(scope="module")
def fitted():
    H, K0 = _system()
    f = np.arange(1.0, 200.0, 0.5)
    return H, K0, f, fit_seat_matrix(f, H(f), K0, ["a", "b", "c", "d"], order=len(F_MODES))


def test_fit_recovers_an_exactly_rational_seat_matrix(fitted):
    H, K0, f, fit = fitted
    # rank-1 residues: one direction per pole, 2 real states per pair
    assert fit.order == 2 * len(F_MODES)
    assert np.allclose(np.sort(np.abs(fit.poles)) / (2 * np.pi), F_MODES, rtol=1e-6)
    # off the fitted grid and outside the band: the exact function to round-off x conditioning
    fo = np.concatenate([f + 0.25, [300.0, 1000.0]])
    assert fit.errors(fo, H(fo)).max() < 1e-7
    assert np.allclose(fit.stiffness([0.0])[0], K0, rtol=0, atol=1e-12 * np.abs(K0).max())
    assert fit.is_passive()
    dense = np.concatenate([np.geomspace(1e-3, 1, 50), np.arange(1, 400, 0.05), np.geomspace(400, 1e6, 300)])
    assert _min_damping_eigenvalue(fit, dense) >= -1e-9
    # the modal realisation the element steps (x' = p x + b.u, R = Re sum c x + D u) has the
    # fit's transfer function: each state and its conjugate give (c/(s-p) + conj(c)/(s-conj p)) b^T / 2
    r = fit.modal_realisation()
    for fi in (0.0, 63.0, 150.0):
        s = 2j * np.pi * fi
        g = 0.5 * (r["output"] / (s - r["poles"]) + np.conj(r["output"]) / (s - np.conj(r["poles"])))
        assert np.allclose(r["D"] + g @ r["input"], fit.stiffness([fi])[0], rtol=1e-9, atol=1e-9 * np.abs(K0).max())


def test_enforcement_makes_an_active_fit_passive(fitted):
    H, K0, f, fit = fitted
    # negative damping at one mode: the real part of its coupling (Re Z at the pole ~ Re M / sigma) flipped
    j = int(np.argmin(np.abs(np.abs(fit.poles) - 2 * np.pi * 110.0)))
    couplings = [M.copy() for M in fit.couplings]
    couplings[j] = -couplings[j].real + 1j * couplings[j].imag
    bad = SeatMatrixFit(**{**fit.__dict__, "couplings": couplings})
    dense = np.arange(1, 400, 0.05)
    assert _min_damping_eigenvalue(bad, dense) < -1e-3 and not bad.is_passive()
    fixed = _enforce(bad)
    assert fixed.is_passive() and fixed.passivity_enforced
    assert _min_damping_eigenvalue(fixed, np.concatenate([dense, np.geomspace(400, 1e6, 300)])) >= -1e-9
    assert np.allclose(fixed.poles, bad.poles)


def test_the_force_element_runs_the_seat_matrix_fit(fitted):
    """The same reduced-model kind as the axial fit, with all the seat DOFs: its static
    stiffness is K(0), and under a slow seat motion its forces are K(0) u."""
    from coilspring.io.reduced_model import ReducedModelFile

    H, K0, f, fit = fitted
    rm = ReducedModelFile.from_fitted(fit)
    e = ReducedModelFile.from_bytes(rm.to_bytes()).element()
    assert np.allclose(-e.force_jacobian(), K0, rtol=0, atol=1e-9 * np.abs(K0).max())
    u = np.array([1e-3, -2e-3, 0.5e-3, 1e-3])
    e.set_seat_motion(u, np.zeros(4))
    e.reset(0.0)
    assert np.allclose(-e.seat_forces(), K0 @ u, rtol=0, atol=1e-9 * np.abs(K0 @ u).max())
