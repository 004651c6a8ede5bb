"""Result containers shared by every model, so that models can be compared line by line."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from coilspring.errors import InvalidParameterError

#: Movement types of constrained modes.
MODE_TYPES = ("expansion", "twist", "bending")
#: A mode whose largest energy share is below this is flagged mixed (docs/modes.md).
MIXED_BELOW = 0.6


@dataclass
class Modes:
    """Constrained natural modes (both seats fixed).

    frequencies: Hz, ascending. labels: one of MODE_TYPES per mode. shapes: model DOFs x
    modes (mass-normalised where the model has a mass matrix), or None. energy_fractions:
    modes x 3 shares of the kinetic energy of the turns' rigid-body motion: expansion (axial
    translation), twist (rotation about the axis), bending (lateral translation plus tilt), or
    None (docs/modes.md). The label is the largest share; :attr:`mixed` flags the modes whose
    largest share is below MIXED_BELOW.
    """

    frequencies: np.ndarray
    labels: List[str]
    shapes: Optional[np.ndarray] = None
    energy_fractions: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return len(self.frequencies)

    @property
    def shares(self) -> Optional[np.ndarray]:
        """modes x 3 energy shares (expansion, twist, bending), or None: energy_fractions."""
        return None if self.energy_fractions is None else np.asarray(self.energy_fractions, dtype=float)

    @property
    def mixed(self) -> List[bool]:
        """Per mode: True when its largest energy share is below MIXED_BELOW (False where a
        model reports no shares)."""
        if self.energy_fractions is None:
            return [False] * len(self.labels)
        return [bool(row.max() < MIXED_BELOW) for row in np.atleast_2d(np.asarray(self.energy_fractions, dtype=float))]

    def of_type(self, label: str) -> np.ndarray:
        """Frequencies of the modes with this movement type."""
        return np.asarray([f for f, l in zip(self.frequencies, self.labels) if l == label])


def frequency_vector(frequencies) -> np.ndarray:
    """The frequencies of a harmonic analysis as a float array: a scalar or a non-empty 1-D
    sequence of finite values >= 0 Hz, else InvalidParameterError naming `frequencies`."""
    f = np.asarray(frequencies, dtype=float)
    if f.ndim == 0:
        f = f.reshape(1)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InvalidParameterError("frequencies: must be a non-empty 1-D array of finite values >= 0 Hz")
    return f


@dataclass
class HarmonicResponse:
    """Steady-state response to a harmonic axial displacement x_b of the top seat.

    point = F_top / x_b (K_p), transfer = F_bottom / x_b (K_t), complex N/m, one per frequency.
    stress: optional named arrays (points x frequencies) of stress amplitude per unit x_b [Pa/m].
    """

    frequencies: np.ndarray
    point: np.ndarray
    transfer: np.ndarray
    stress: Dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class ContactEvent:
    """A contact gap closing or opening during a simulation (located by the integrator as an event)."""

    time: float
    element: int
    kind: str  # "closing" or "opening"


@dataclass
class SimulationResult:
    """Time-domain response to a prescribed top-seat motion (bottom seat fixed).

    t: sample times [s]; displacement: top-seat motion x_b(t) [m]; force_top: F_top = the
    force the actuator applies to the top seat [N]; force_bottom: F_bottom = the force the
    spring exerts on the bottom seat [N] (both +k x_b quasi-statically); frequency: the
    excitation's instantaneous frequency [Hz] (0 where it has none); states: model DOFs
    (samples x DOFs) if asked for; events: contact closings/openings; stats: integrator
    counters (steps, rhs_evaluations, jacobian_evaluations, ..., wall_seconds).
    """

    t: np.ndarray
    displacement: np.ndarray
    force_top: np.ndarray
    force_bottom: np.ndarray
    frequency: Optional[np.ndarray] = None
    states: Optional[np.ndarray] = None
    velocities: Optional[np.ndarray] = None
    events: List[ContactEvent] = field(default_factory=list)
    stats: Dict[str, object] = field(default_factory=dict)

    def real_time_factor(self) -> float:
        """Simulated time divided by the wall-clock time the integration took."""
        wall = float(self.stats.get("wall_seconds", 0.0))
        return float(self.t[-1] - self.t[0]) / wall if wall > 0 else float("inf")
