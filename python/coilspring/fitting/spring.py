"""Rational fit of a spring's axial seat stiffness, stable and passive, order chosen to a tolerance.

The axial 2x2 seat matrix (reactions at [bottom, top] for seat motions [z_bottom, z_top]) of a
spring that is its own mirror image is H = [[K_p, -K_t], [-K_t, K_p]]. It is diagonal in the
channels "rigid" (both seats together, u = [1, 1]/sqrt 2: K_r = K_p - K_t) and "compression"
(u = [1, -1]/sqrt 2: K_c = K_p + K_t), and each constrained mode shows in one channel only when
the spring is symmetric, so each channel is fitted on its own (fewer states than common poles).

Per channel the fit is of the impedance Z(s) = (K(s) - K(0))/s with K(0) the static value
(0 and 2 k): K(s) = K(0) + s Z(s) then meets the static stiffness exactly, and passivity is
Re Z(j omega) >= 0 (coilspring.fitting.passivity). The error measure is that of the targets:
|K_p,fit - K_p| / max(|K_p|, k) and the same for K_t, at every fitted frequency.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence, Tuple, Union

import numpy as np

from coilspring.errors import InvalidParameterError, SolverError
from coilspring.fitting.passivity import enforce_passivity, violations
from coilspring.fitting.vector_fit import PoleResidueFit, vector_fit

CHANNELS = ("rigid", "compression")
#: Z(s) has no direct term: K(s) = K(0) + s Z(s) stays bounded (no velocity feed-through E),
#: which fitted the paper spring as well as a free direct term, without a large damper
#: cancelled by a fast pole (a spike in the time domain when the drive's velocity jumps).
ASYMPTOTE = "none"
#: Seat-motion directions of the channels in [z_bottom, z_top].
CHANNEL_VECTORS = np.array([[1.0, 1.0], [1.0, -1.0]]) / np.sqrt(2.0)


class FitError(SolverError):
    """No stable passive fit met the tolerance within the allowed order (the message gives the
    best error reached and its order)."""

    def __init__(self, message: str, best_error: float, best_order: int):
        super().__init__(message)
        self.best_error = best_error
        self.best_order = best_order


@dataclass
class AxialFit:
    """The fitted channels and how well they match the data they were fitted to."""

    channels: Dict[str, PoleResidueFit]
    static_stiffness: float
    frequencies: np.ndarray  # the fitted frequencies [Hz]
    point: np.ndarray  # the data: K_p, K_t [N/m]
    transfer: np.ndarray
    tolerance: float
    passivity_enforced: Dict[str, bool] = field(default_factory=dict)

    @property
    def order(self) -> int:
        """Real states of the realisation (sum over the channels)."""
        return sum(c.order for c in self.channels.values())

    def channel_stiffness(self, s) -> Dict[str, np.ndarray]:
        s = np.asarray(s, dtype=complex).ravel()
        k0 = {"rigid": 0.0, "compression": 2.0 * self.static_stiffness}
        return {name: k0[name] + s * fit.evaluate(s)[:, 0] for name, fit in self.channels.items()}

    def stiffness(self, frequencies) -> Tuple[np.ndarray, np.ndarray]:
        """(K_p, K_t) of the fit at the frequencies [Hz] (0 Hz gives the static stiffness)."""
        ch = self.channel_stiffness(2j * np.pi * np.asarray(frequencies, dtype=float))
        return 0.5 * (ch["rigid"] + ch["compression"]), 0.5 * (ch["compression"] - ch["rigid"])

    def errors(self) -> Dict[str, np.ndarray]:
        """|K_fit - K| / max(|K|, k) at the fitted frequencies, for K_p and K_t."""
        kp, kt = self.stiffness(self.frequencies)
        k = self.static_stiffness
        return {"point": np.abs(kp - self.point) / np.maximum(np.abs(self.point), k),
                "transfer": np.abs(kt - self.transfer) / np.maximum(np.abs(self.transfer), k)}

    def max_error(self) -> float:
        e = self.errors()
        return float(max(e["point"].max(), e["transfer"].max()))

    def is_passive(self) -> bool:
        return all(np.all(c.poles.real < 0) and not violations(c) for c in self.channels.values())


def _check_data(frequencies, point, transfer, static_stiffness):
    f = np.asarray(frequencies, dtype=float).ravel()
    kp, kt = np.asarray(point, dtype=complex).ravel(), np.asarray(transfer, dtype=complex).ravel()
    if f.size < 8 or not np.all(np.isfinite(f)) or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise InvalidParameterError("frequencies: need >= 8 finite, increasing values > 0 Hz")
    if kp.shape != f.shape or kt.shape != f.shape or not (np.all(np.isfinite(kp)) and np.all(np.isfinite(kt))):
        raise InvalidParameterError("point, transfer: need one finite complex value per frequency")
    k = float(static_stiffness)
    if not (np.isfinite(k) and k > 0):
        raise InvalidParameterError(f"static_stiffness: must be finite and > 0 N/m, got {static_stiffness}")
    return f, kp, kt, k


def _fit_channel(s, Z, weights, states: int, iterations: int) -> PoleResidueFit:
    return vector_fit(s, Z, n_pairs=states // 2, n_real=states % 2, weights=weights, asymptote=ASYMPTOTE,
                      iterations=iterations)


def fit_axial(frequencies, point, transfer, static_stiffness: float, *, tolerance: float = 0.02,
              max_states: int = 30, order: Union[None, int, Sequence[int]] = None, iterations: int = 30,
              safety: float = 0.9) -> AxialFit:
    """Fits K_p(f), K_t(f) [N/m] (K(0) = static_stiffness exactly), stable and passive.

    order: None (smallest total order whose fit is within ``tolerance``, at most max_states,
    grown one complex pair at a time in the channel with the larger error),
    an int (that many states in total, shared between the channels where the error is
    largest; no tolerance check) or (rigid, compression) states. The search aims at
    safety x tolerance so that passivity enforcement has room. Raises FitError (with the best
    error reached) when no passive fit within the tolerance exists up to max_states.
    """
    f, kp, kt, k = _check_data(frequencies, point, transfer, static_stiffness)
    if not (0 < tolerance < 1):
        raise InvalidParameterError(f"tolerance: must be in (0, 1), got {tolerance}")
    if int(max_states) < 2:
        raise InvalidParameterError(f"max_states: must be >= 2, got {max_states}")
    s = 2j * np.pi * f
    scale = np.maximum(np.minimum(np.abs(kp), np.abs(kt)), k)
    data = {"rigid": (kp - kt) / s, "compression": (kp + kt - 2.0 * k) / s}
    weights = np.abs(s) / scale  # error in Z times |s| = error in K, relative to the target's scale
    cache: Dict[Tuple[str, int], PoleResidueFit] = {}

    def channel(name, n):
        if (name, n) not in cache:
            cache[(name, n)] = _fit_channel(s, data[name], weights, n, iterations)
        return cache[(name, n)]

    def assemble(ns, enforce):
        chans, enforced = {}, {}
        for name, n in zip(CHANNELS, ns):
            c = channel(name, n)
            enforced[name] = False
            if enforce and (np.any(c.poles.real >= 0) or violations(c)):
                c = enforce_passivity(c, s, weights, asymptote=ASYMPTOTE)
                enforced[name] = True
            chans[name] = c
        return AxialFit(channels=chans, static_stiffness=k, frequencies=f, point=kp, transfer=kt,
                        tolerance=float(tolerance), passivity_enforced=enforced)

    def channel_error(name, n):
        c = channel(name, n)
        return float(np.max(0.5 * np.abs(s * c.evaluate(s)[:, 0] - data[name] * s) / scale))

    if order is not None and not isinstance(order, (int, np.integer)):
        ns = tuple(int(n) for n in order)
        if len(ns) != 2 or min(ns) < 1:
            raise InvalidParameterError(f"order: (rigid, compression) states, each >= 1, got {order}")
        return _checked(assemble(ns, True))
    total = None if order is None else int(order)
    if total is not None and not (2 <= total <= 200):
        raise InvalidParameterError(f"order: total states must be in 2..200, got {order}")
    limit = total if total is not None else int(max_states)
    ns = [2, 2]
    best: Optional[AxialFit] = None
    while True:
        if total is None:
            trial = assemble(ns, False)
            err = trial.max_error()
            if err <= safety * tolerance:
                fit = assemble(ns, True)
                if fit.max_error() <= tolerance and fit.is_passive():
                    return fit
                err = fit.max_error()
                trial = fit
            if best is None or err < best.max_error():
                best = trial
        if sum(ns) >= limit:
            break
        errs = [channel_error(name, n) for name, n in zip(CHANNELS, ns)]
        # One more complex pair where the error is largest (a last single state if only one is left).
        ns[int(np.argmax(errs))] += min(2, limit - sum(ns))
    if total is not None:
        return _checked(assemble(ns, True))
    raise FitError(f"fit: no stable passive fit within tolerance {tolerance:.3g} up to {max_states} states; "
                   f"best error {best.max_error():.3g} (relative to max(|K|, k)) with {best.order} states",
                   best.max_error(), best.order)


def _checked(fit: AxialFit) -> AxialFit:
    if not fit.is_passive():  # enforce_passivity raises before this; kept as the last guard
        raise SolverError("fit: the fitted model is not passive")
    return fit


__all__ = ["fit_axial", "AxialFit", "FitError", "CHANNELS", "CHANNEL_VECTORS"]
