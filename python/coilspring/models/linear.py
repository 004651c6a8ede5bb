"""The massless linear force element F = k x that multibody tools use by default."""
from __future__ import annotations

import numpy as np

from coilspring.classical import classical_figures
from coilspring.errors import InvalidParameterError
from coilspring.results import HarmonicResponse, Modes, SimulationResult, frequency_vector
from coilspring.spec import SpringSpec


class LinearSpring:
    """A massless spring: constant K_p = K_t = k at every frequency, no modes.

    rate: "textbook" (G d^4 / 8 D^3 n_a), "corrected" (Ancker-Goodier) or a number in N/m.
    """

    def __init__(self, spec: SpringSpec, rate="textbook"):
        self.spec = spec
        figures = classical_figures(spec)
        if rate == "textbook":
            self.rate = figures.rate_textbook
        elif rate == "corrected":
            self.rate = figures.rate_corrected
        elif isinstance(rate, (int, float)) and not isinstance(rate, bool) and np.isfinite(rate) and rate > 0:
            self.rate = float(rate)
        else:
            raise InvalidParameterError(f"rate: must be 'textbook', 'corrected' or a number > 0 in N/m, got {rate!r}")

    def static_stiffness(self) -> float:
        return self.rate

    def modes(self, *args, **kwargs) -> Modes:
        return Modes(frequencies=np.zeros(0), labels=[])

    def harmonic(self, frequencies) -> HarmonicResponse:
        f = frequency_vector(frequencies)
        k = np.full(f.shape, self.rate, dtype=complex)
        return HarmonicResponse(frequencies=f, point=k, transfer=k.copy())

    def simulate(self, excitation, sample_rate: float = 2000.0, duration=None, **ignored) -> SimulationResult:
        """F_top = F_bottom = k s(t): a massless spring has no dynamics (engine options are ignored)."""
        from coilspring.excitation import Excitation

        if not isinstance(excitation, Excitation):
            raise InvalidParameterError(f"excitation: must be a coilspring.excitation motion, got {type(excitation).__name__}")
        if not (isinstance(sample_rate, (int, float)) and np.isfinite(sample_rate) and sample_rate > 0):
            raise InvalidParameterError(f"sample_rate: must be > 0 Hz, got {sample_rate!r}")
        end = excitation.end_time() if duration is None else float(duration)
        t = np.arange(int(np.floor(end * sample_rate * (1 + 1e-12))) + 1) / float(sample_rate)
        s = excitation.evaluate(t)[0]
        force = self.rate * np.asarray(s)
        return SimulationResult(t=t, displacement=np.asarray(s), force_top=force, force_bottom=force.copy(),
                                frequency=np.asarray(excitation.inst_frequency(t)), stats={"wall_seconds": 0.0})
