"""The fitted spring: a small stable, passive state-space force element fitted to the axial
seat dynamic stiffness of another model (or of bench data).

    flex = coilspring.FlexibleModel(solid)
    fitted = coilspring.FittedSpring.from_model(flex)          # 1-200 Hz, 2 % tolerance, <= 30 states
    fitted.harmonic(freqs); fitted.simulate(LinearSweep(...)); fitted.modes(); fitted.state_space()

Realisation (seat motions u = [z_bottom, z_top], reactions F = [R_bottom, R_top]):
x' = A x + B u, F = C x + D u + E u'. The time domain propagates the state exactly for a
cubic (Hermite) interpolation of the drive between steps, pole by pole (a diagonal system:
scipy.signal.lfilter runs each pole's recursion in compiled code); docs/multibody.md says why
this small dense step lives in numpy/scipy and what one step costs.
"""
from __future__ import annotations

import time
from math import factorial
from typing import Optional

import numpy as np

from coilspring.errors import InvalidParameterError
from coilspring.fitting.threads import single_threaded_blas
from coilspring.fitting.spring import CHANNEL_VECTORS, CHANNELS, AxialFit, fit_axial
from coilspring.results import HarmonicResponse, Modes, SimulationResult, frequency_vector

#: The default band and grid of the fit [Hz].
DEFAULT_BAND = (1.0, 200.0)
DEFAULT_STEP_HZ = 0.25


def _phi(z: np.ndarray, j: int) -> np.ndarray:
    """phi_j(z) = sum_k z^k / (k + j)! (phi_0 = e^z), accurate for small |z| too."""
    z = np.asarray(z, dtype=complex)
    out = np.empty_like(z)
    small = np.abs(z) < 0.5
    zs = z[small]
    term = np.full_like(zs, 1.0 / factorial(j))
    acc = term.copy()
    for k in range(1, 25):
        term = term * zs / (k + j)
        acc = acc + term
    out[small] = acc
    zl = z[~small]
    p = np.exp(zl)
    for i in range(j):
        p = (p - 1.0 / factorial(i)) / zl
    out[~small] = p
    return out


class FittedSpring:
    """A fitted axial spring element (see the module docstring). Build it with
    :meth:`from_model` or :meth:`from_response`."""

    def __init__(self, fit: AxialFit, *, spec=None, source: str = ""):
        if not isinstance(fit, AxialFit):
            raise InvalidParameterError(f"fit: must be a coilspring.fitting.AxialFit, got {type(fit).__name__}")
        self.fit = fit
        self.spec = spec
        self.source = source

    # -------------------------------------------------------------- building
    @classmethod
    def from_response(cls, frequencies, point, transfer, static_stiffness: float, *, tolerance: float = 0.02,
                      max_states: int = 30, order=None, spec=None, source: str = "data") -> "FittedSpring":
        """Fits measured or computed K_p(f), K_t(f) [N/m] with K(0) = static_stiffness."""
        fit = fit_axial(frequencies, point, transfer, static_stiffness, tolerance=tolerance, max_states=max_states,
                        order=order)
        return cls(fit, spec=spec, source=source)

    @classmethod
    def from_sweep(cls, t, displacement, force_top, force_bottom, *, frequencies=None, band=None,
                   method: str = "spectral-ratio", static_stiffness: Optional[float] = None,
                   tolerance: float = 0.05, max_states: int = 30, order=None, spec=None) -> "FittedSpring":
        """Fits a bench sweep (top seat driven, both seat forces measured): K_p and K_t come from
        the workbench's estimator (coilspring.workbench.measured.estimate_stiffness, as
        ``coilspring compare`` uses), over ``band`` (default: the excited band) on ``frequencies``
        (default 400 points); k from the K_t estimate's extrapolation to 0 Hz unless given."""
        from coilspring.workbench.compare import measured_static_stiffness
        from coilspring.workbench.measured import estimate_stiffness, excited_band

        lo, hi = excited_band(t, displacement) if band is None else (float(band[0]), float(band[1]))
        lo = max(lo, 1e-3 * hi)
        f = np.linspace(lo, hi, 400) if frequencies is None else np.asarray(frequencies, dtype=float)
        kp = estimate_stiffness(t, displacement, force_top, f, method=method)
        kt = estimate_stiffness(t, displacement, force_bottom, f, method=method)
        keep = np.isfinite(kp.stiffness) & np.isfinite(kt.stiffness)
        fk, kpk, ktk = kp.frequencies[keep], kp.stiffness[keep], kt.stiffness[keep]
        k = float(static_stiffness) if static_stiffness is not None else measured_static_stiffness(fk, ktk)
        return cls.from_response(fk, kpk, ktk, k, tolerance=tolerance, max_states=max_states, order=order,
                                 spec=spec, source="bench sweep")

    @classmethod
    def from_model(cls, model, *, band=DEFAULT_BAND, step_hz: float = DEFAULT_STEP_HZ, tolerance: float = 0.02,
                   max_states: int = 30, order=None, harmonic_options: Optional[dict] = None,
                   progress=None) -> "FittedSpring":
        """Fits a model's ``harmonic()`` over ``band`` (grid step step_hz). harmonic_options go
        to the model's harmonic; for a FlexibleModel the default is viscous=True (the modal
        damping of its time domain, so that the fitted and flexible sweeps agree)."""
        lo, hi = float(band[0]), float(band[1])
        if not (0 < lo < hi and np.isfinite(hi)):
            raise InvalidParameterError(f"band: need 0 < f_min < f_max, got {band}")
        if not (0 < step_hz <= (hi - lo) / 8):
            raise InvalidParameterError(f"step_hz: must be in (0, {(hi - lo) / 8:g}] Hz, got {step_hz}")
        f = np.arange(lo, hi + 0.5 * step_hz, step_hz)
        opts = dict(harmonic_options or {})
        from coilspring.models.flexible import FlexibleModel

        if isinstance(model, FlexibleModel):
            opts.setdefault("viscous", True)
        if progress is not None:
            opts.setdefault("progress", progress)
        h = model.harmonic(f, **opts)
        return cls.from_response(f, h.point, h.transfer, model.static_stiffness(), tolerance=tolerance,
                                 max_states=max_states, order=order, spec=getattr(model, "spec", None),
                                 source=type(model).__name__)

    # ----------------------------------------------------------------- verbs
    @property
    def order(self) -> int:
        """Number of states of the realisation."""
        return self.fit.order

    def static_stiffness(self) -> float:
        return float(self.fit.static_stiffness)

    def harmonic(self, frequencies, progress=None) -> HarmonicResponse:
        f = frequency_vector(frequencies)
        kp, kt = self.fit.stiffness(f)
        return HarmonicResponse(frequencies=f, point=kp, transfer=kt)

    def modes(self) -> Modes:
        """The fit's lightly damped poles as the constrained modes (poles of K(s) = modes with
        both seats held): undamped natural frequency |p| / 2 pi, ascending; only poles with a
        damping ratio below 0.5 (the rest shape the fit between resonances). Labels: the
        axial stiffness sees expansion-type motion of the seats, so every mode is labelled
        "expansion" (the fit cannot tell twist or bending apart)."""
        poles = np.concatenate([c.poles for c in self.fit.channels.values()])
        poles = poles[poles.imag > 0]
        zeta = -poles.real / np.abs(poles)
        w = np.sort(np.abs(poles[zeta < 0.5]))
        return Modes(frequencies=w / (2 * np.pi), labels=["expansion"] * len(w))

    def fit_error(self) -> dict:
        """Frequencies [Hz] and |K_fit - K| / max(|K|, k) for K_p ("point") and K_t ("transfer")."""
        return {"frequencies": self.fit.frequencies.copy(), **self.fit.errors()}

    def is_passive(self) -> bool:
        return self.fit.is_passive()

    # -------------------------------------------------------- state space
    def state_space(self) -> dict:
        """Real matrices A (n x n), B (n x 2), C (2 x n), D (2 x 2), E (2 x 2) of
        x' = A x + B u, F = C x + D u + E u' with u = [z_bottom, z_top] [m] and F the
        reactions [bottom, top] [N] (F_top = R_top, F_bottom = -R_bottom)."""
        blocks = []
        for ci, name in enumerate(CHANNELS):
            c = self.fit.channels[name]
            v = CHANNEL_VECTORS[ci]
            k0 = 0.0 if name == "rigid" else 2.0 * self.fit.static_stiffness
            for p, r in zip(c.poles, c.residues[:, 0]):
                rp = r * p
                if p.imag == 0:
                    blocks.append((np.array([[p.real]]), np.outer([1.0], v), np.outer(v, [rp.real])))
                else:
                    A = np.array([[p.real, -p.imag], [p.imag, p.real]])
                    # x = xr + j xi with x' = p x + u; output 2 Re(r p x) = 2 (Re(rp) xr - Im(rp) xi)
                    blocks.append((A, np.outer([1.0, 0.0], v), np.outer(v, [2 * rp.real, -2 * rp.imag])))
        n = sum(b[0].shape[0] for b in blocks)
        A, B, C = np.zeros((n, n)), np.zeros((n, 2)), np.zeros((2, n))
        i = 0
        for a, b, c in blocks:
            m = a.shape[0]
            A[i:i + m, i:i + m], B[i:i + m], C[:, i:i + m] = a, b, c
            i += m
        D, E = np.zeros((2, 2)), np.zeros((2, 2))
        for ci, name in enumerate(CHANNELS):
            c = self.fit.channels[name]
            v = CHANNEL_VECTORS[ci]
            k0 = 0.0 if name == "rigid" else 2.0 * self.fit.static_stiffness
            rsum = np.sum(np.where(c.poles.imag == 0, c.residues[:, 0].real, 2 * c.residues[:, 0].real))
            D += (k0 + rsum) * np.outer(v, v)
            E += c.d[0] * np.outer(v, v)
        return {"A": A, "B": B, "C": C, "D": D, "E": E}

    # ---------------------------------------------------------- time domain
    def response(self, t, u, du) -> np.ndarray:
        """Reactions [bottom, top] (len(t) x 2) [N] for seat motions u, u' (len(t) x 2) sampled
        on the uniform grid t, starting from the static equilibrium at u[0]. Exact for a
        cubic Hermite interpolation of u between samples."""
        from scipy.signal import lfilter

        t = np.asarray(t, dtype=float)
        u, du = np.asarray(u, dtype=float), np.asarray(du, dtype=float)
        if len(t) < 2 or u.shape != (len(t), 2) or du.shape != (len(t), 2):
            raise InvalidParameterError("u, du: need len(t) x 2 arrays, len(t) >= 2")
        h = float(t[1] - t[0])
        if not (h > 0 and np.allclose(np.diff(t), h, rtol=1e-9, atol=0)):
            raise InvalidParameterError("t: must be uniformly spaced and increasing")
        with single_threaded_blas():  # tiny products: threads only add contention
            return self._response(t, h, u, du)

    def _response(self, t, h, u, du):
        from scipy.signal import lfilter

        out = np.zeros((len(t), 2))
        for ci, name in enumerate(CHANNELS):
            c = self.fit.channels[name]
            v = CHANNEL_VECTORS[ci]
            uc, duc = u @ v, du @ v
            k0 = 0.0 if name == "rigid" else 2.0 * self.fit.static_stiffness
            p, r = c.poles, c.residues[:, 0]
            conj_factor = np.where(p.imag == 0, 1.0, 2.0)
            fc = (k0 + np.sum(conj_factor * r.real)) * uc + c.d[0] * duc
            z = p * h
            I = [factorial(n) * h * _phi(z, n + 1) for n in range(4)]
            # Weights of u_k, u'_k, u_k+1, u'_k+1 in x_k+1 = e^(p h) x_k + integral (rows) per pole.
            W = np.array([I[0] - 3 * I[2] + 2 * I[3], h * (I[1] - 2 * I[2] + I[3]), 3 * I[2] - 2 * I[3],
                          h * (I[3] - I[2])])
            G = np.column_stack([uc[:-1], duc[:-1], uc[1:], duc[1:]]) @ W
            a = np.exp(z)
            X = np.empty((len(t), len(p)), dtype=complex)
            X[0] = -uc[0] / p  # static equilibrium
            for k in range(len(p)):  # x_k+1 = a x_k + g_k: one compiled recursion per pole
                X[1:, k] = lfilter([1.0], [1.0, -a[k]], G[:, k], zi=np.array([a[k] * X[0, k]]))[0]
            fc = fc + (X @ (conj_factor * r * p)).real
            out += np.outer(fc, v)
        return out

    def simulate(self, excitation, *, sample_rate: float = 2000.0, steps_per_sample: Optional[int] = None,
                 progress=None) -> SimulationResult:
        """Bottom seat fixed, top seat driven by ``excitation`` (coilspring.excitation; starts
        from the static equilibrium at its initial value, as the other models do). The internal
        step is 1/sample_rate divided by steps_per_sample (default: the fewest for which the cubic
        interpolation of the drive is within 1e-3 at the excitation's highest frequency f, i.e.
        (2 pi f h)^4 / 384 <= 1e-3: 8 steps per period)."""
        from coilspring.excitation import Excitation

        if not isinstance(excitation, Excitation):
            raise InvalidParameterError(f"excitation: must be a coilspring.excitation motion, got "
                                        f"{type(excitation).__name__}")
        if not (np.isfinite(sample_rate) and sample_rate > 0):
            raise InvalidParameterError(f"sample_rate: must be finite and > 0 Hz, got {sample_rate}")
        duration = float(excitation.end_time())
        fmax = float(excitation.max_frequency())
        sub = int(steps_per_sample) if steps_per_sample is not None else max(1, int(np.ceil(8.0 * fmax / sample_rate)))
        if sub < 1:
            raise InvalidParameterError(f"steps_per_sample: must be >= 1, got {steps_per_sample}")
        n_out = int(np.floor(duration * sample_rate + 1e-9)) + 1
        t_int = np.arange((n_out - 1) * sub + 1) / (sample_rate * sub)
        start = time.perf_counter()
        s, ds, _ = (np.asarray(a) for a in excitation.evaluate(t_int))
        u = np.column_stack([np.zeros_like(s), s])
        du = np.column_stack([np.zeros_like(ds), ds])
        F = self.response(t_int, u, du)[::sub]
        wall = time.perf_counter() - start
        t = t_int[::sub]
        return SimulationResult(t=t, displacement=s[::sub].copy(), force_top=F[:, 1].copy(),
                                force_bottom=-F[:, 0].copy(), frequency=np.asarray(excitation.inst_frequency(t)),
                                stats={"steps": len(t_int) - 1, "states": self.order, "wall_seconds": wall})


__all__ = ["FittedSpring"]
