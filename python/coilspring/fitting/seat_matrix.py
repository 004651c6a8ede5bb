"""Rational fit of the full seat stiffness matrix (all six DOFs of both seats, 12 x 12 for the
flexible model), stable and passive, in the modal form the force element steps.

Data: H(f), the condensed dynamic stiffness of the seat DOFs (reactions for seat motions,
seat_stiffness_matrix: the model's partitioned system condensed at each frequency, its
viscous modal damping included), and K(0) (the condensed static stiffness, singular: the six
rigid motions of the whole spring). The fit is of the impedance Z(s) = (H(s) - K(0)) / s with
common poles (relaxed vector fitting of the 78 entries of the upper triangle), in the scaled
coordinates W H W, W = diag(K(0)_ii)^-1/2 (dimensionless; a rotation and a translation weigh
alike). Error measure at each frequency: ||W (H_fit - H) W||_2 / max(||W H W||_2, 1).

Realisation: each pole's residue matrix R_j (complex symmetric) is compressed to the real
directions that carry it (the left singular vectors Q_j of [Re R_j, Im R_j] above rank_tol of
its largest singular value) and replaced by Q_j M_j Q_j^T with M_j = Q_j^T R_j Q_j: one modal
state per pole and direction (a physical mode is one direction: its seat reaction pattern).
Passivity: Re Z(j w) (the Hermitian part of the symmetric Z) positive semi-definite for all w,
checked by the Hamiltonian pencil of the realisation and corrected by perturbing the M_j
(least change) where the smallest eigenvalue is negative (Gustavsen & Semlyen 2001).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np
import scipy.linalg

from coilspring.errors import InvalidParameterError, SolverError
from coilspring.fitting.spring import FitError
from coilspring.fitting.threads import single_threaded_blas
from coilspring.fitting.vector_fit import vector_fit


def seat_stiffness_matrix(model, frequencies):
    """(H (len(f) x m x m) complex, K(0) (m x m), seat DOF labels) of a model with a
    partitioned system over its seat DOFs (FlexibleModel: partitioned_system() and
    kept_master_dofs), its damping matrix C included."""
    from coilspring import _core
    from coilspring.io.reduced_model import SEAT_DOFS

    if not hasattr(model, "partitioned_system"):
        raise InvalidParameterError(f"model: needs a partitioned system of its seat DOFs (FlexibleModel), got "
                                    f"{type(model).__name__}")
    system = model.partitioned_system()
    f = np.asarray(frequencies, dtype=float).ravel()
    H = np.array([np.asarray(_core.condensed_dynamic_stiffness(system, 2 * np.pi * fi, 0.0)) for fi in f])
    K0 = np.asarray(_core.condensed_dynamic_stiffness(system, 0.0, 0.0)).real
    labels = [SEAT_DOFS[int(j)] for j in model.kept_master_dofs]
    return H, 0.5 * (K0 + K0.T), labels


@dataclass
class SeatMatrixFit:
    """The fitted seat matrix: poles (Im >= 0, pairs implied), per pole the real directions Q_j
    (m x r_j) and the complex symmetric M_j (r_j x r_j) of its residue W^-1 Q_j M_j Q_j^T W^-1 of
    Z; K(0); the data it was fitted to."""

    poles: np.ndarray
    directions: List[np.ndarray]
    couplings: List[np.ndarray]
    static_stiffness: np.ndarray
    scale: np.ndarray  # W (diagonal)
    frequencies: np.ndarray
    data: np.ndarray
    seat_dofs: List[str]
    source: str = "data"
    passivity_enforced: bool = False
    notes: dict = field(default_factory=dict)

    @property
    def order(self) -> int:
        """Real states of the modal realisation."""
        return int(sum((2 if p.imag > 0 else 1) * Q.shape[1] for p, Q in zip(self.poles, self.directions)))

    def scaled_impedance(self, s) -> np.ndarray:
        """W Z(s) W (len(s) x m x m)."""
        s = np.asarray(s, dtype=complex).ravel()
        m = len(self.scale)
        out = np.zeros((len(s), m, m), dtype=complex)
        for p, Q, M in zip(self.poles, self.directions, self.couplings):
            R = Q @ M @ Q.T
            out += R[None] / (s - p)[:, None, None]
            if p.imag > 0:
                out += np.conj(R)[None] / (s - np.conj(p))[:, None, None]
        return out

    def stiffness(self, frequencies) -> np.ndarray:
        """H_fit(f) (len(f) x m x m) [N/m, N/rad, N m/rad]."""
        s = 2j * np.pi * np.asarray(frequencies, dtype=float).ravel()
        Winv = 1.0 / self.scale
        return self.static_stiffness[None] + s[:, None, None] * (Winv[None, :, None] * self.scaled_impedance(s) *
                                                                   Winv[None, None, :])

    def errors(self, frequencies=None, data=None) -> np.ndarray:
        """||W (H_fit - H) W||_2 / max(||W H W||_2, 1) per frequency (default: the fitted ones)."""
        f = self.frequencies if frequencies is None else np.asarray(frequencies, dtype=float)
        H = self.data if data is None else np.asarray(data)
        W = self.scale
        d = W[None, :, None] * (self.stiffness(f) - H) * W[None, None, :]
        ref = W[None, :, None] * H * W[None, None, :]
        return np.linalg.norm(d, ord=2, axis=(1, 2)) / np.maximum(np.linalg.norm(ref, ord=2, axis=(1, 2)), 1.0)

    def max_error(self) -> float:
        return float(self.errors().max())

    # ------------------------------------------------------------ realisation
    def scaled_realisation(self):
        """Real (A, B, C) of W Z W = C (sI - A)^-1 B (2 x 2 blocks per pair and direction)."""
        n, m = self.order, len(self.scale)
        A, B, C = np.zeros((n, n)), np.zeros((n, m)), np.zeros((m, n))
        i = 0
        for p, Q, M in zip(self.poles, self.directions, self.couplings):
            G = Q @ M  # m x r: output of the state of direction k is G[:, k], its input Q[:, k]
            for k in range(Q.shape[1]):
                if p.imag == 0:
                    A[i, i], B[i], C[:, i] = p.real, Q[:, k], G[:, k].real
                    i += 1
                else:
                    A[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
                    B[i] = 2.0 * Q[:, k]
                    C[:, i], C[:, i + 1] = G[:, k].real, G[:, k].imag
                    i += 2
        return A, B, C

    def modal_realisation(self) -> dict:
        """As FittedSpring.modal_realisation: per state x' = p x + b . u, R = Re sum c x + D u."""
        Winv = 1.0 / self.scale
        poles, inp, out = [], [], []
        D = self.static_stiffness.copy()
        for p, Q, M in zip(self.poles, self.directions, self.couplings):
            f = 1.0 if p.imag == 0 else 2.0
            G = Winv[:, None] * (Q @ M)
            Bq = Winv[:, None] * Q
            for k in range(Q.shape[1]):
                # s g b^T / (s - p) = g b^T + p g b^T / (s - p)
                poles.append(p.real + 0j if p.imag == 0 else p)
                inp.append(Bq[:, k])
                out.append(f * p * G[:, k])
                D += f * np.outer(G[:, k], Bq[:, k]).real
        m = len(self.scale)
        return {"poles": np.array(poles, dtype=complex), "input": np.array(inp, dtype=float),
                "output": np.array(out, dtype=complex).T.copy(), "D": 0.5 * (D + D.T), "E": np.zeros((m, m)),
                "seat_dofs": list(self.seat_dofs)}

    # -------------------------------------------------------------- passivity
    def crossing_frequencies(self, rel_tol: float = 1e-3) -> np.ndarray:
        """omega >= 0 where an eigenvalue of Re W Z W (j omega) may cross 0: the finite
        eigenvalues of the Hamiltonian pencil of Z(s) + Z(-s)^T (no direct term) on or near the
        imaginary axis."""
        A, B, C = self.scaled_realisation()
        n, m = A.shape[0], B.shape[1]
        Mx = np.zeros((2 * n + m, 2 * n + m))
        Mx[:n, :n], Mx[n:2 * n, n:2 * n] = A, -A.T
        Mx[:n, 2 * n:], Mx[n:2 * n, 2 * n:] = B, -C.T
        Mx[2 * n:, :n], Mx[2 * n:, n:2 * n] = C, B.T
        N = np.diag(np.r_[np.ones(2 * n), np.zeros(m)])
        with single_threaded_blas():
            lam = scipy.linalg.eigvals(Mx, N)
        lam = lam[np.isfinite(lam)]
        scale = max(np.max(np.abs(self.poles)), 1e-300)
        on_axis = np.abs(lam.real) <= rel_tol * np.maximum(np.abs(lam), scale * 1e-12)
        return np.sort(np.unique(np.round(np.abs(lam[on_axis].imag), 9)))

    def violations(self):
        """[(omega_worst, smallest eigenvalue, its eigenvector)] per band where Re W Z W < 0."""
        w = np.unique(np.concatenate([self.crossing_frequencies(), np.abs(self.poles.imag)]))
        w = w[w > 0]
        top = max(np.max(np.abs(self.poles)), w[-1] if len(w) else 0.0)
        edges = np.concatenate([[0.0], w, [10.0 * top]])
        out = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            lo_f = max(lo, 1e-6 * hi)
            grid = np.geomspace(lo_f, hi, 34)[1:-1] if hi > lo_f * 1.0001 else np.array([0.5 * (lo + hi)])
            Z = self.scaled_impedance(1j * grid)
            # Z is symmetric (Q M Q^T, M symmetric): its Hermitian part is Re Z, real symmetric
            lam, vec = np.linalg.eigh(0.5 * (Z.real + np.transpose(Z.real, (0, 2, 1))))
            k = int(np.argmin(lam[:, 0]))
            if lam[k, 0] < 0:
                out.append((float(grid[k]), float(lam[k, 0]), vec[k][:, 0]))
        return out

    def is_passive(self) -> bool:
        return bool(np.all(self.poles.real < 0)) and not self.violations()


def _compress(R: np.ndarray, rank_tol: float):
    U, sv, _ = np.linalg.svd(np.hstack([R.real, R.imag]))
    r = max(1, int(np.sum(sv > rank_tol * sv[0]))) if sv[0] > 0 else 1
    Q = U[:, :r]
    M = Q.T @ R @ Q
    return Q, 0.5 * (M + M.T)


def _constraint_row(fit: SeatMatrixFit, omega: float, v: np.ndarray) -> np.ndarray:
    """d(v^T Re WZW(j omega) v) / d(parameters): per pole the real and imaginary parts of the
    upper triangle of M_j (d(WZW)/d(M_ab) = (Q_a Q_b^T + Q_b Q_a^T, a != b) / (s - p) + conj)."""
    s = 1j * omega
    parts = []
    for p, Q in zip(fit.poles, fit.directions):
        qv = Q.T @ v
        a, b = np.triu_indices(Q.shape[1])
        g = qv[a] * qv[b] * np.where(a == b, 1.0, 2.0)
        t = 1.0 / (s - p)
        tc = 1.0 / (s - np.conj(p)) if p.imag > 0 else 0.0
        re = (g * (t + tc)).real
        im = (g * (1j * t - 1j * tc)).real if p.imag > 0 else np.zeros_like(re)
        parts.append(np.column_stack([re, im]).ravel())
    return np.concatenate(parts)


def _enforce(fit: SeatMatrixFit, max_iterations: int = 40) -> SeatMatrixFit:
    """Least-norm changes of the M_j (real and imaginary parts of their upper triangles) that
    make v^T Re WZW(j w) v >= margin at each violation's worst point (v: the eigenvector of
    the smallest eigenvalue there), repeated until the Hamiltonian test passes."""
    size = np.max(np.abs(fit.scaled_impedance(1j * 2 * np.pi * fit.frequencies))) + 1e-300
    points: list = []
    for _ in range(max_iterations):
        bad = fit.violations()
        if not bad:
            return fit
        points += bad
        G = np.array([_constraint_row(fit, w, v) for w, _, v in points])
        current = []
        for w, _, v in points:
            Z = fit.scaled_impedance(np.array([1j * w]))[0]
            current.append(float(v @ Z.real @ v))
        r = 1e-6 * size - np.array(current)
        need = r > 0
        dx = np.zeros(G.shape[1])
        if np.any(need):
            Ga = G[need]
            dx = Ga.T @ np.linalg.lstsq(Ga @ Ga.T, r[need], rcond=None)[0]
        couplings, k = [], 0
        for M in fit.couplings:
            a, b = np.triu_indices(M.shape[0])
            d = dx[k:k + 2 * len(a)].reshape(-1, 2)
            k += 2 * len(a)
            D = np.zeros(M.shape, dtype=complex)
            D[a, b] = d[:, 0] + 1j * d[:, 1]
            couplings.append(M + D + np.triu(D, 1).T)
        fit = SeatMatrixFit(**{**fit.__dict__, "couplings": couplings, "passivity_enforced": True})
    if fit.violations():
        raise SolverError(f"passivity: the seat-matrix fit is not passive after {max_iterations} corrections")
    return fit


def fit_seat_matrix(frequencies, H, static_stiffness, seat_dofs: Sequence[str], *, tolerance: float = 0.02,
                    max_states: int = 400, order: Optional[int] = None, rank_tol: float = 1e-3,
                    iterations: int = 20, source: str = "data") -> SeatMatrixFit:
    """Fits H(f) (len(f) x m x m) with H(0) = static_stiffness, stable and passive.

    order: None (complex pole pairs grown two at a time until the error is within tolerance
    or the realisation would exceed max_states real states) or the number of pole pairs.
    Raises FitError with the best error and its states when no passive fit meets the tolerance.
    """
    f = np.asarray(frequencies, dtype=float).ravel()
    H = np.asarray(H, dtype=complex)
    K0 = np.asarray(static_stiffness, dtype=float)
    m = K0.shape[0]
    if f.size < 8 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise InvalidParameterError("frequencies: need >= 8 increasing values > 0 Hz")
    if H.shape != (len(f), m, m) or not np.all(np.isfinite(H)) or len(seat_dofs) != m:
        raise InvalidParameterError("H: need one finite m x m matrix per frequency (m = len(seat_dofs))")
    if not (np.all(np.isfinite(K0)) and np.all(np.diag(K0) > 0)):
        raise InvalidParameterError("static_stiffness: must be finite with a positive diagonal")
    W = 1.0 / np.sqrt(np.diag(K0))
    s = 2j * np.pi * f
    Hs = W[None, :, None] * H * W[None, None, :]
    Zs = (Hs - (W[:, None] * K0 * W[None, :])[None]) / s[:, None, None]
    iu = np.triu_indices(m)
    cols = Zs[:, iu[0], iu[1]]
    weights = np.abs(s) / np.maximum(np.linalg.norm(Hs, ord=2, axis=(1, 2)), 1.0)

    def build(n_pairs):
        vf = vector_fit(s, cols, n_pairs=n_pairs, n_real=0, weights=weights, asymptote="none", iterations=iterations)
        dirs, cps = [], []
        for j in range(len(vf.poles)):
            R = np.zeros((m, m), dtype=complex)
            R[iu] = vf.residues[j]
            R = R + np.triu(R, 1).T
            Q, M = _compress(R, rank_tol)
            dirs.append(Q)
            cps.append(M)
        return SeatMatrixFit(poles=vf.poles, directions=dirs, couplings=cps, static_stiffness=K0, scale=W,
                             frequencies=f, data=H, seat_dofs=list(seat_dofs), source=source)

    if order is not None:
        fit = build(int(order))
        return fit if fit.is_passive() else _enforce(fit)
    best = None
    n_pairs = 4
    while True:
        fit = build(n_pairs)
        if fit.order > max_states:
            if best is None:  # the smallest order is already too large: report its error
                best = fit
            break
        err = fit.max_error()
        if err <= tolerance:
            if not fit.is_passive():
                fit = _enforce(fit)
            if fit.max_error() <= tolerance:
                return fit
        if best is None or fit.max_error() < best.max_error():
            best = fit
        n_pairs += 2
    raise FitError(f"seat-matrix fit: no passive fit within tolerance {tolerance:.3g} up to {max_states} states; "
                   f"best error {best.max_error() if best else float('nan'):.3g} with "
                   f"{best.order if best else 0} states", best.max_error() if best else float("inf"),
                   best.order if best else 0)


__all__ = ["SeatMatrixFit", "fit_seat_matrix", "seat_stiffness_matrix"]
