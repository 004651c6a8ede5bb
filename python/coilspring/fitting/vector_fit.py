"""Relaxed vector fitting with pole flipping (Gustavsen & Semlyen 1999, Gustavsen 2006).

Fits a set of responses F_i(s) sampled at s = j omega with common poles:

    F_i(s) ~ d_i + s e_i + sum_k r_ik / (s - p_k)

Poles are kept in "half" form: real poles, and one entry with Im > 0 for each complex
conjugate pair (its conjugate, with the conjugate residue, is implied), so every fit is real.
The starting poles come from scipy.interpolate.AAA (the barycentric rational fit of the
summed responses, its poles near the band mirrored into the left half plane) completed by
the classical log-spaced, lightly damped poles. The dense least-squares problems are small
(a few hundred frequencies, tens of unknowns), so they are solved here with numpy.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
import numpy as np

from coilspring.errors import InvalidParameterError
from coilspring.fitting.threads import single_threaded_blas

ASYMPTOTES = ("none", "constant", "linear")


@dataclass
class PoleResidueFit:
    """F(s) = d + s e + sum_k r_k / (s - p_k) + conj, per response (columns).

    poles: (n,) complex, Im >= 0 (complex ones stand for a conjugate pair);
    residues: (n, m) complex (real for real poles); d, e: (m,) real.
    """

    poles: np.ndarray
    residues: np.ndarray
    d: np.ndarray
    e: np.ndarray

    @property
    def order(self) -> int:
        """Number of real states of a minimal realisation (a complex pair counts twice)."""
        return int(np.sum(np.where(np.abs(self.poles.imag) > 0, 2, 1)))

    def evaluate(self, s) -> np.ndarray:
        """(len(s), m) complex."""
        s = np.asarray(s, dtype=complex).reshape(-1, 1)
        out = self.d[None, :] + s * self.e[None, :]
        for p, r in zip(self.poles, self.residues):
            out = out + r[None, :] / (s - p)
            if p.imag != 0:
                out = out + np.conj(r)[None, :] / (s - np.conj(p))
        return out


def _basis(s: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real-coefficient basis: 1/(s-a) for a real pole; 1/(s-a) + 1/(s-a*), j/(s-a) - j/(s-a*) for a pair."""
    cols = []
    for p in poles:
        if p.imag == 0:
            cols.append(1.0 / (s - p.real))
        else:
            a, b = 1.0 / (s - p), 1.0 / (s - np.conj(p))
            cols.append(a + b)
            cols.append(1j * a - 1j * b)
    return np.column_stack(cols) if cols else np.zeros((len(s), 0), dtype=complex)


def _asymptote_columns(s: np.ndarray, asymptote: str) -> np.ndarray:
    cols = {"none": [], "constant": [np.ones_like(s)], "linear": [np.ones_like(s), s]}[asymptote]
    return np.column_stack(cols) if cols else np.zeros((len(s), 0), dtype=complex)


def _real_rows(a: np.ndarray) -> np.ndarray:
    return np.vstack([a.real, a.imag])


def _zeros_of_sigma(poles: np.ndarray, c: np.ndarray, d: float) -> np.ndarray:
    """Zeros of sigma(s) = d + sum c_k phi_k(s): eigenvalues of Lambda - b c^T / d (real form)."""
    n = len(c)
    lam = np.zeros((n, n))
    b = np.zeros(n)
    i = 0
    for p in poles:
        if p.imag == 0:
            lam[i, i] = p.real
            b[i] = 1.0
            i += 1
        else:
            lam[i:i + 2, i:i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            b[i] = 2.0
            i += 2
    return np.linalg.eigvals(lam - np.outer(b, c) / d)


def _half_poles(z: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Mirrors unstable poles (pole flipping), keeps one entry per conjugate pair."""
    z = np.asarray(z, dtype=complex)
    z = np.where(z.real > 0, -z.real + 1j * z.imag, z)
    scale = np.maximum(np.abs(z), 1e-300)
    real = np.abs(z.imag) <= tol * scale
    out = list(z[real].real.astype(complex))
    out += list(z[~real & (z.imag > 0)])
    return np.array(sorted(out, key=lambda p: (abs(p), p.imag)), dtype=complex)


def starting_poles(omega_min: float, omega_max: float, n_pairs: int, damping: float = 0.01) -> np.ndarray:
    """Classical starting poles: n_pairs lightly damped pairs spread log-wise over the band."""
    w = np.geomspace(max(omega_min, 1e-3 * omega_max), omega_max, n_pairs)
    return -damping * w + 1j * w


def aaa_poles(s: np.ndarray, values: np.ndarray, n_pairs: int, omega_max: float) -> np.ndarray:
    """Up to n_pairs starting pairs from scipy's AAA fit of the (column-summed) response.

    AAA's poles near the sampled axis are the resonances; those with Im > 0 are flipped to
    the left half plane. Returns fewer (or none) if AAA finds fewer.
    """
    from scipy.interpolate import AAA

    y = np.sum(values, axis=1) if values.ndim == 2 else values
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = AAA(s, y, rtol=1e-9, max_terms=min(2 * n_pairs + 2, len(s) // 2))
            p = np.asarray(r.poles())
            res = np.asarray(r.residues())
    except Exception:  # AAA failing only means no seed: classical poles are used
        return np.zeros(0, dtype=complex)
    keep = (p.imag > 0) & (np.abs(p) < 2.0 * omega_max) & np.isfinite(p)
    p, res = p[keep], res[keep]
    p = np.where(p.real > 0, -p.real + 1j * p.imag, p)
    # Very lightly damped AAA poles are fine, but a pole exactly on the axis would make the
    # first basis singular at a sample; move it slightly into the left half plane.
    p = np.where(-p.real < 1e-4 * np.abs(p), -1e-4 * np.abs(p) + 1j * p.imag, p)
    order = np.argsort(-np.abs(res))
    return p[order[:n_pairs]]


def vector_fit(s, values, **options) -> PoleResidueFit:
    """Relaxed vector fit (see :func:`_vector_fit` for the options), BLAS on one thread."""
    with single_threaded_blas():
        return _vector_fit(s, values, **options)


def _vector_fit(s, values, *, n_pairs: int, n_real: int = 0, weights=None, asymptote: str = "constant",
               iterations: int = 20, seed: str = "aaa", tol: float = 1e-12) -> PoleResidueFit:
    """Relaxed vector fit of ``values`` (len(s) x m, or len(s)) at ``s`` (= j omega).

    n_pairs complex pairs and n_real real poles (order = 2 n_pairs + n_real states per column
    set); weights: len(s) or len(s) x m (default 1); asymptote: "none", "constant" (d) or
    "linear" (d + s e); iterations: pole relocations (stops early when the poles settle to
    ``tol``); seed: "aaa" (scipy.interpolate.AAA, completed by classical poles) or "classical".
    """
    s = np.asarray(s, dtype=complex).ravel()
    F = np.asarray(values, dtype=complex)
    F = F.reshape(-1, 1) if F.ndim == 1 else F
    if F.shape[0] != len(s) or not np.all(np.isfinite(F)):
        raise InvalidParameterError("values: must be finite, one row per frequency")
    if asymptote not in ASYMPTOTES:
        raise InvalidParameterError(f"asymptote: must be one of {', '.join(ASYMPTOTES)}, got {asymptote!r}")
    if n_pairs < 0 or n_real < 0 or n_pairs + n_real < 1:
        raise InvalidParameterError("n_pairs, n_real: need at least one pole, none negative")
    n_unknown = 2 * n_pairs + n_real + len(_asymptote_columns(s[:1], asymptote)[0])
    if 2 * len(s) < n_unknown + 1:
        raise InvalidParameterError(f"frequencies: {len(s)} are too few for {n_unknown} unknowns per response")
    m = F.shape[1]
    W = np.ones_like(F.real) if weights is None else np.broadcast_to(np.asarray(weights, float).reshape(len(s), -1),
                                                                     F.shape).copy()
    omega = np.abs(s.imag)
    wmin, wmax = float(np.min(omega[omega > 0])) if np.any(omega > 0) else 1.0, float(np.max(omega))
    seeded = aaa_poles(s, F * W, n_pairs, wmax) if (seed == "aaa" and n_pairs) else np.zeros(0, complex)
    extra = n_pairs - len(seeded)
    pairs = np.concatenate([seeded, starting_poles(wmin, wmax, extra)]) if extra > 0 else seeded
    reals = -np.geomspace(wmin, wmax, n_real) if n_real else np.zeros(0)
    poles = np.concatenate([pairs, reals.astype(complex)])
    asym = _asymptote_columns(s, asymptote)

    for _ in range(int(iterations)):
        phi = _basis(s, poles)
        n = phi.shape[1]
        rows = []
        for i in range(m):
            w = W[:, i:i + 1]
            a1 = np.hstack([phi, asym]) * w
            a2 = -np.hstack([phi, np.ones((len(s), 1))]) * (w * F[:, i:i + 1])
            A = _real_rows(np.hstack([a1, a2]))
            q, r = np.linalg.qr(A, mode="reduced")
            n1 = a1.shape[1]
            rows.append(r[n1:, n1:])
        # Relaxation: Re sum sigma(s_k) = len(s), scaled to the size of the other rows.
        scale = np.sqrt(sum(np.sum(np.abs(W[:, i] * F[:, i]) ** 2) for i in range(m))) / len(s)
        relax = scale * np.concatenate([np.sum(phi, axis=0).real, [len(s)]])
        A = np.vstack(rows + [relax[None, :]])
        b = np.zeros(A.shape[0])
        b[-1] = scale * len(s)
        x = np.linalg.lstsq(A, b, rcond=None)[0]
        c, dsig = x[:n], x[n]
        if abs(dsig) < 1e-8:  # relaxed solution degenerate: fix d_sigma = 1 (non-relaxed VF)
            Ab = np.vstack([r_[:, :n] for r_ in rows])
            bb = -np.concatenate([r_[:, n] for r_ in rows])
            c, dsig = np.linalg.lstsq(Ab, bb, rcond=None)[0], 1.0
        new = _half_poles(_zeros_of_sigma(poles, c, dsig))
        moved = np.inf
        if len(new) == len(poles):
            moved = np.max(np.abs(np.sort_complex(new) - np.sort_complex(poles))) / max(np.abs(poles).max(), 1e-300)
        poles = new  # the count of entries may change (two real zeros <-> one pair); the states stay
        if moved < tol:
            break
    return fit_residues(s, F, poles, weights=W, asymptote=asymptote)


def fit_residues(s, values, poles, *, weights=None, asymptote: str = "constant") -> PoleResidueFit:
    """Weighted linear least squares for residues, d and e with the poles fixed."""
    s = np.asarray(s, dtype=complex).ravel()
    F = np.asarray(values, dtype=complex)
    F = F.reshape(-1, 1) if F.ndim == 1 else F
    W = np.ones_like(F.real) if weights is None else np.broadcast_to(np.asarray(weights, float).reshape(len(s), -1),
                                                                     F.shape)
    poles = np.asarray(poles, dtype=complex)
    phi = _basis(s, poles)
    asym = _asymptote_columns(s, asymptote)
    M = np.hstack([phi, asym])
    m = F.shape[1]
    res = np.zeros((len(poles), m), dtype=complex)
    d, e = np.zeros(m), np.zeros(m)
    for i in range(m):
        w = W[:, i:i + 1]
        A = _real_rows(M * w)
        b = np.concatenate([(F[:, i] * W[:, i]).real, (F[:, i] * W[:, i]).imag])
        cn = np.linalg.norm(A, axis=0)
        cn[cn == 0] = 1.0
        x = np.linalg.lstsq(A / cn, b, rcond=None)[0] / cn
        res[:, i], d[i], e[i] = _unpack(x, poles, asymptote)
    return PoleResidueFit(poles=poles, residues=res, d=d, e=e)


def _unpack(x, poles, asymptote):
    r = np.zeros(len(poles), dtype=complex)
    j = 0
    for k, p in enumerate(poles):
        if p.imag == 0:
            r[k] = x[j]
            j += 1
        else:
            r[k] = x[j] + 1j * x[j + 1]
            j += 2
    d = x[j] if asymptote in ("constant", "linear") else 0.0
    e = x[j + 1] if asymptote == "linear" else 0.0
    return r, d, e


def pack(fit: PoleResidueFit, column: int, asymptote: str) -> np.ndarray:
    """The real parameter vector of one column (inverse of the unpacking in fit_residues)."""
    x = []
    for p, r in zip(fit.poles, fit.residues[:, column]):
        x += [r.real] if p.imag == 0 else [r.real, r.imag]
    if asymptote in ("constant", "linear"):
        x.append(fit.d[column])
    if asymptote == "linear":
        x.append(fit.e[column])
    return np.asarray(x, dtype=float)


def basis_matrix(s, poles, asymptote: str) -> np.ndarray:
    """Complex matrix mapping the real parameters (see :func:`pack`) to F(s)."""
    s = np.asarray(s, dtype=complex).ravel()
    return np.hstack([_basis(s, np.asarray(poles, complex)), _asymptote_columns(s, asymptote)])


__all__ = ["PoleResidueFit", "vector_fit", "fit_residues", "starting_poles", "aaa_poles", "pack", "basis_matrix",
           "ASYMPTOTES"]
