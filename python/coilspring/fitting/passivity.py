"""Passivity of a fitted impedance and its enforcement by residue perturbation.

The fitted spring's dynamic stiffness K(s) is passive when the Hermitian part of the
impedance K(s)/s is non-negative on the imaginary axis. In the modal channels used by
coilspring.fitting.spring each channel is a scalar Z(s) = (K(s) - K(0))/s = e + sum r/(s - p)
(+ conj), so the condition reads Re Z(j omega) >= 0 for all omega.

Test (Hamiltonian): the frequencies where Re Z(j omega) changes sign are the imaginary
eigenvalues of the Hamiltonian matrix of Z (or, when the direct term 2e is zero or tiny, of
the equivalent Hamiltonian pencil); between them Re Z has one sign, checked at one sample.
Enforcement: the residues and e move by the least change of the fit (in the fit's weighted
norm) that makes Re Z >= 0 at the worst point of each violating band, repeated until the
Hamiltonian test passes (Gustavsen & Semlyen, IEEE Trans. Power Syst. 16 (2001) 97).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np
import scipy.linalg

from coilspring.errors import SolverError
from coilspring.fitting.threads import single_threaded_blas
from coilspring.fitting.vector_fit import PoleResidueFit, basis_matrix, pack, _unpack


def realisation(fit: PoleResidueFit, column: int = 0) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Real (A, B, C, D) of one column: Z(s) = C (sI - A)^-1 B + D (complex pairs in 2x2 blocks)."""
    n = fit.order
    A, B, C = np.zeros((n, n)), np.zeros(n), np.zeros(n)
    i = 0
    for p, r in zip(fit.poles, fit.residues[:, column]):
        if p.imag == 0:
            A[i, i], B[i], C[i] = p.real, 1.0, r.real
            i += 1
        else:
            A[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            B[i], C[i], C[i + 1] = 2.0, r.real, r.imag
            i += 2
    return A, B, C, float(fit.d[column])


def crossing_frequencies(fit: PoleResidueFit, column: int = 0, rel_tol: float = 1e-3) -> np.ndarray:
    """omega >= 0 where Re Z(j omega) may be 0: the eigenvalues of the Hamiltonian on or near the
    imaginary axis (|Re| <= rel_tol |lambda|), ascending. Round-off moves true crossings off
    the axis (ill-conditioned fits of noisy data: 1e-7 missed one), so candidates are taken
    generously: a false one only splits a band that is then sampled on both sides."""
    A, B, C, D = realisation(fit, column)
    n = len(B)
    scale = max(np.max(np.abs(fit.poles)), 1e-300)
    zabs = max(np.abs(C).max() / scale if n else 0.0, abs(D), 1e-300)
    with single_threaded_blas():
        if abs(D) > 1e-10 * zabs:
            # Hamiltonian of Z + Z~ = D + D^T + ...: H = [[A - B R^-1 C, -B R^-1 B^T], [C^T R^-1 C, -A^T + C^T R^-1 B^T]]
            R = 2.0 * D
            H = np.block([[A - np.outer(B, C) / R, -np.outer(B, B) / R],
                          [np.outer(C, C) / R, -A.T + np.outer(C, B) / R]])
            lam = np.linalg.eigvals(H)
        else:
            # Pencil of Z(s) + Z(-s)^T: [[A, 0, B], [0, -A^T, -C^T], [C, B^T, 2D]] - s diag(I, I, 0).
            M = np.zeros((2 * n + 1, 2 * n + 1))
            M[:n, :n], M[n:2 * n, n:2 * n] = A, -A.T
            M[:n, -1], M[n:2 * n, -1] = B, -C
            M[-1, :n], M[-1, n:2 * n], M[-1, -1] = C, B, 2.0 * D
            N = np.diag(np.r_[np.ones(2 * n), 0.0])
            lam = scipy.linalg.eigvals(M, N)
            lam = lam[np.isfinite(lam)]
    on_axis = np.abs(lam.real) <= rel_tol * np.maximum(np.abs(lam), scale * 1e-12)
    w = np.sort(np.unique(np.round(np.abs(lam[on_axis].imag), 12)))
    return w


def real_part(fit: PoleResidueFit, omega, column: int = 0) -> np.ndarray:
    return fit.evaluate(1j * np.asarray(omega, dtype=float))[:, column].real


@dataclass
class Violation:
    """A band where Re Z < 0: its edges, the worst point and the value there."""

    omega_low: float
    omega_high: float
    omega_worst: float
    value: float


def violations(fit: PoleResidueFit, column: int = 0) -> List[Violation]:
    """Bands of omega with Re Z(j omega) < 0, found by the Hamiltonian test (empty when passive):
    Re Z has one sign between consecutive crossings, so each band (split further at the poles'
    frequencies) is sampled at 62 log-spaced points and its minimum kept."""
    w = np.unique(np.concatenate([crossing_frequencies(fit, column), np.abs(fit.poles.imag)]))
    w = w[w > 0]
    top = max(np.max(np.abs(fit.poles)) if len(fit.poles) else 1.0, w[-1] if len(w) else 0.0)
    edges = np.concatenate([[0.0], w, [np.inf]])
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        hi_f = 10.0 * max(top, lo) if not np.isfinite(hi) else hi
        lo_f = max(lo, 1e-6 * hi_f)
        grid = np.geomspace(lo_f, hi_f, 64)[1:-1] if hi_f > lo_f * 1.0001 else np.array([0.5 * (lo + hi_f)])
        vals = real_part(fit, grid, column)
        if not np.isfinite(hi):  # the band to infinity: Re Z -> e
            grid, vals = np.append(grid, np.inf), np.append(vals, fit.d[column])
        k = int(np.argmin(vals))
        if vals[k] < 0:
            out.append(Violation(float(lo), float(hi), float(grid[k]), float(vals[k])))
    return out


def is_passive(fit: PoleResidueFit) -> bool:
    """Stable poles and Re Z(j omega) >= 0 on the whole axis, for every column."""
    if np.any(fit.poles.real >= 0):
        return False
    return all(not violations(fit, c) for c in range(fit.residues.shape[1]))


def enforce_passivity(fit: PoleResidueFit, s_fit, weights, column: int = 0, *, asymptote: str = "constant",
                      max_iterations: int = 30) -> PoleResidueFit:
    """Perturbs one column's residues and e (poles kept) by the least weighted change of the fit
    that makes Re Z >= 0 at each violation's worst point; repeats until the Hamiltonian test
    passes. Raises SolverError if it does not within max_iterations."""
    from scipy.optimize import minimize

    s_fit = np.asarray(s_fit, dtype=complex)
    w = np.asarray(weights, dtype=float).reshape(-1)
    Phi = basis_matrix(s_fit, fit.poles, asymptote) * w[:, None]
    with single_threaded_blas():
        R = np.linalg.qr(np.vstack([Phi.real, Phi.imag]), mode="r")
    x0 = pack(fit, column, asymptote)
    points: List[float] = []
    current = fit
    for _ in range(int(max_iterations)):
        bad = violations(current, column)
        if not bad:
            return current
        for v in bad:
            points.append(v.omega_worst)
        finite = np.array([p for p in points if np.isfinite(p)])
        G = basis_matrix(1j * finite, fit.poles, asymptote).real if len(finite) else np.zeros((0, len(x0)))
        rows = [G]
        if any(not np.isfinite(p) for p in points) and asymptote in ("constant", "linear"):
            g = np.zeros(len(x0))
            g[len(x0) - (2 if asymptote == "linear" else 1)] = 1.0  # Re Z(j inf) = e
            rows.append(g[None, :])
        G = np.vstack(rows)
        # Small positive margin (relative to the size of Re Z in the band) so that the
        # corrected function does not just touch zero at the constraint points.
        size = np.max(np.abs(real_part(fit, np.abs(s_fit.imag), column))) + 1e-300
        margin = 1e-6 * size
        cons = {"type": "ineq", "fun": lambda dx, G=G: G @ (x0 + dx) - margin, "jac": lambda dx, G=G: G}
        res = minimize(lambda dx: float(np.sum((R @ dx) ** 2)), np.zeros(len(x0)),
                       jac=lambda dx: 2.0 * R.T @ (R @ dx), constraints=[cons], method="SLSQP",
                       options={"maxiter": 200, "ftol": 1e-14})
        r, d, e = _unpack(x0 + res.x, fit.poles, asymptote)
        residues = current.residues.copy()
        residues[:, column] = r
        dd, ee = current.d.copy(), current.e.copy()
        dd[column], ee[column] = d, e
        current = PoleResidueFit(poles=fit.poles.copy(), residues=residues, d=dd, e=ee)
    if violations(current, column):
        raise SolverError(f"passivity: residue perturbation did not make column {column} passive in "
                          f"{max_iterations} iterations")
    return current


__all__ = ["realisation", "crossing_frequencies", "violations", "is_passive", "enforce_passivity", "Violation"]
