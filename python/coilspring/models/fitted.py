"""The fitted spring: a small stable, passive state-space force element fitted to the axial
seat dynamic stiffness of another model (or of bench data).

    flex = coilspring.FlexibleModel(solid)
    fitted = coilspring.FittedSpring.from_model(flex)          # 1-200 Hz, 2 % tolerance, <= 30 states
    fitted.harmonic(freqs); fitted.simulate(LinearSweep(...)); fitted.modes(); fitted.state_space()

Realisation (seat motions u = [z_bottom, z_top], reactions F = [R_bottom, R_top]):
x' = A x + B u, F = C x + D u + E u'. The time domain runs the C++ force element on the
modal (pole-residue) realisation (reduced-model kind "fitted", the same element as the FMU):
each state is propagated exactly for a cubic (Hermite) interpolation of the drive between
steps, O(states) per step with weights computed once (docs/multibody.md).
"""
from __future__ import annotations

import time
from typing import Optional

import numpy as np

from coilspring.errors import InvalidParameterError
from coilspring.fitting.spring import CHANNEL_VECTORS, CHANNELS, AxialFit, fit_axial
from coilspring.results import HarmonicResponse, Modes, SimulationResult, frequency_vector

#: The default band and grid of the fit [Hz].
DEFAULT_BAND = (1.0, 200.0)
DEFAULT_STEP_HZ = 0.25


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

    def modal_realisation(self) -> dict:
        """The realisation the C++ element steps (reduced-model kind "fitted"): per modal state j
        x_j' = p_j x_j + b_j . u and R = Re sum_j c_j x_j + D u + E u', with u = [z_bottom,
        z_top] [m] and R the reactions [bottom, top] [N]. Returns poles (K,) complex (Im > 0: a
        conjugate pair, two real states), input (K x 2: b_j), output (2 x K complex: c_j with
        the pair's factor 2), D, E (2 x 2) and the seat DOF labels. The same system as
        :meth:`state_space` (its 2 x 2 blocks are these states' real and imaginary parts)."""
        poles, inp, out = [], [], []
        D, E = np.zeros((2, 2)), np.zeros((2, 2))
        for ci, name in enumerate(CHANNELS):
            c = self.fit.channels[name]
            v = CHANNEL_VECTORS[ci]
            k0 = 0.0 if name == "rigid" else 2.0 * self.fit.static_stiffness
            # s r / (s - p) = r + r p / (s - p): the state carries r p, the direct term r.
            factor = np.where(c.poles.imag == 0, 1.0, 2.0)
            for p, r, f in zip(c.poles, c.residues[:, 0], factor):
                poles.append(p.real + 0j if p.imag == 0 else p)
                inp.append(v)
                out.append(f * r * p * v)
            D += (k0 + np.sum(factor * c.residues[:, 0].real)) * np.outer(v, v)
            E += c.d[0] * np.outer(v, v)
        return {"poles": np.array(poles, dtype=complex), "input": np.array(inp, dtype=float),
                "output": np.array(out, dtype=complex).T.copy(), "D": D, "E": E,
                "seat_dofs": ["bottom_uz", "top_uz"]}

    def element(self):
        """The C++ force element (coilspring._core.SpringElement) on this fit: the same one the
        FMU and the C ABI run (reduced-model kind "fitted")."""
        from coilspring.io.reduced_model import ReducedModelFile

        return ReducedModelFile.from_fitted(self).element()

    # ---------------------------------------------------------- time domain
    def response(self, t, u, du) -> np.ndarray:
        """Reactions [bottom, top] (len(t) x 2) [N] for seat motions u, u' (len(t) x 2) sampled
        on the uniform grid t, starting from the static equilibrium at u[0] (quasi-static if
        u'[0] is not zero). Exact for a cubic Hermite interpolation of u between samples: the
        C++ element (StateSpaceStepper) propagates each modal state exactly."""
        t = np.asarray(t, dtype=float)
        u, du = np.asarray(u, dtype=float), np.asarray(du, dtype=float)
        if len(t) < 2 or u.shape != (len(t), 2) or du.shape != (len(t), 2):
            raise InvalidParameterError("u, du: need len(t) x 2 arrays, len(t) >= 2")
        h = float(t[1] - t[0])
        if not (h > 0 and np.allclose(np.diff(t), h, rtol=1e-9, atol=0)):
            raise InvalidParameterError("t: must be uniformly spaced and increasing")
        e = self.element()
        e.set_seat_motion(u[0], du[0])
        e.reset(float(t[0]))
        out = np.empty((len(t), 2))
        out[0] = -e.seat_forces()
        start, cpu = time.perf_counter(), time.process_time()
        F, _ = e.run(h, u[1:], du[1:])
        self._last_run_seconds = (time.perf_counter() - start, time.process_time() - cpu)  # for simulate's stats
        out[1:] = -F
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
        stepping = self._last_run_seconds
        t = t_int[::sub]
        return SimulationResult(t=t, displacement=s[::sub].copy(), force_top=F[:, 1].copy(),
                                force_bottom=-F[:, 0].copy(), frequency=np.asarray(excitation.inst_frequency(t)),
                                stats={"steps": len(t_int) - 1, "states": self.order, "wall_seconds": wall,
                                       "element_seconds": stepping[0], "element_cpu_seconds": stepping[1]})


__all__ = ["FittedSpring"]
