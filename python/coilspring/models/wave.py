"""Exact dynamic stiffness of the helix (wave / transfer-matrix method, Lee and Thompson 2001).

The wire is a curved, twisted Timoshenko rod; each uniform zone is solved exactly for harmonic
motion (no mesh), so K_p(f), K_t(f) and the constrained natural frequencies are those of the
rod theory itself. See docs/beam.md for the equations and conventions.
"""
from __future__ import annotations

import numpy as np

from coilspring import _core
from coilspring.errors import InvalidParameterError
from coilspring.results import HarmonicResponse, Modes, frequency_vector
from coilspring.spec import SpringSpec



class WaveModel:
    """Exact (mesh-free) dynamic stiffness of the spring as a Timoshenko helix.

    Seats: for closed ends (the ``paper`` preset) the end zones are tied rigidly to the seat
    masters at every point (their mass rides with the seats), the active coils are the flexible
    wire; with ``rigid_end_zones=False`` the end zones are flexible segments of their own pitch
    and only the wire ends are tied. For open ends (``helix``) the wire end sections are the
    masters (clamped for modes). Frequency-domain only: there is no ``simulate``.
    """

    def __init__(self, spec: SpringSpec, rigid_end_zones: bool = True):
        if not isinstance(spec, SpringSpec):
            raise InvalidParameterError("spec: must be a coilspring.SpringSpec")
        self.spec = spec
        self._core = _core.WaveModel(spec.to_core(), bool(rigid_end_zones))

    def static_stiffness(self) -> float:
        """Axial stiffness k = F_top / x_b at zero frequency [N/m] (other master DOFs fixed)."""
        return float(self._core.static_stiffness())

    def master_stiffness(self, frequency: float, loss_factor=None) -> np.ndarray:
        """12x12 complex dynamic stiffness of the two seat masters (bottom ux..rz, then top)."""
        f = frequency_vector(frequency)
        eta = -1.0 if loss_factor is None else float(loss_factor)
        if loss_factor is not None and not (0.0 <= eta < 2.0):
            raise InvalidParameterError("loss_factor: must be in [0, 2)")
        return self._core.master_stiffness(2.0 * np.pi * float(f[0]), eta)

    def harmonic(self, frequencies, progress=None) -> HarmonicResponse:
        """K_p = F_top/x_b and K_t = F_bottom/x_b with the spec's loss factor (K -> K(1+i eta))."""
        f = frequency_vector(frequencies)
        point, transfer = self._core.harmonic(f, progress)
        return HarmonicResponse(frequencies=f, point=np.asarray(point), transfer=np.asarray(transfer))

    def natural_frequencies(self, count: int = 0, max_frequency: float = 0.0, progress=None) -> np.ndarray:
        """Constrained natural frequencies [Hz] by Wittrick-Williams counting and bisection."""
        return np.asarray(self._core.natural_frequencies(int(count), float(max_frequency), progress))

    def modes(self, count: int = 8, max_frequency: float = 0.0, points_per_coil: int = 24, progress=None) -> Modes:
        """Constrained modes (both seats fixed): frequencies, labels and shapes.

        shapes: (3 * points) x modes translations at the sample points (unit peak), the points
        being ``mode_points`` of the first mode.
        """
        freqs = self.natural_frequencies(count, max_frequency, progress)
        shapes, labels, energies = [], [], []
        for f in freqs:
            m = self._core.mode_shape(float(f), int(points_per_coil))
            shapes.append(np.asarray(m.translations).reshape(-1))
            labels.append(m.label)
            energies.append(np.asarray(m.energy_fractions))
            self.mode_points = np.asarray(m.positions)
        sizes = {s.size for s in shapes}
        shape_matrix = np.column_stack(shapes) if len(sizes) == 1 and shapes else None
        return Modes(frequencies=freqs, labels=labels, shapes=shape_matrix,
                     energy_fractions=np.asarray(energies) if energies else None)

    def mode_shape(self, frequency: float, points_per_coil: int = 24):
        """The C++ WaveMode at one natural frequency (theta, positions, translations, rotations, label)."""
        return self._core.mode_shape(float(frequency), int(points_per_coil))

    def simulate(self, *args, **kwargs):
        raise InvalidParameterError(
            "simulate: the wave model is frequency-domain only; use BeamModel(spec).simulate(...) for time histories")
