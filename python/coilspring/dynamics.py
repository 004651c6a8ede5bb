"""Python face of the C++ dynamics engine (docs/chain.md, "Engine").

Any model that can write itself as a partitioned linear system (free DOFs q, prescribed
DOFs x_p: the seats) gets time integration with contact events and harmonic condensation:

    system = partitioned_system(M_ff=..., K_ff=..., K_fp=..., ...)   # numpy blocks
    result = simulate_partitioned(system, LinearSweep(...), top=1, bottom=0)
    response = harmonic_partitioned(system, freqs, top=1, bottom=0, loss_factor=0.01)

Sign convention (docs/architecture.md): F_top = R_top, F_bottom = -R_bottom, so that both
tend to +k x_b at low frequency.
"""
from __future__ import annotations

from typing import Iterable, Optional, Sequence

import numpy as np

from coilspring import _core
from coilspring.errors import InvalidParameterError
from coilspring.excitation import Excitation
from coilspring.results import ContactEvent, HarmonicResponse, SimulationResult, frequency_vector

_BLOCKS = ("M_ff", "C_ff", "K_ff", "M_fp", "C_fp", "K_fp", "M_pp", "C_pp", "K_pp")
_STATS = ("steps", "rhs_evaluations", "jacobian_evaluations", "linear_setups", "error_test_failures",
          "nonlinear_iterations", "nonlinear_failures", "root_evaluations", "restarts", "last_order",
          "last_step", "wall_seconds", "jacobian")


def partitioned_system(**blocks) -> _core.PartitionedSystem:
    """Builds the C++ system from numpy blocks (missing C and coupling blocks are zero)."""
    unknown = set(blocks) - set(_BLOCKS)
    if unknown:
        raise InvalidParameterError(f"{sorted(unknown)[0]}: not a block name; use {', '.join(_BLOCKS)}")
    system = _core.PartitionedSystem()
    for name, value in blocks.items():
        if value is not None:
            block = np.asarray(value, dtype=float)
            if block.ndim != 2:
                raise InvalidParameterError(f"{name}: must be a 2-D array, got shape {block.shape}")
            setattr(system, name, block)
    system.validate()
    return system


def gap_contact(gap0: float, a_free, a_prescribed=None, stiffness: float = 0.0) -> _core.GapContact:
    """g = gap0 + a_free.q + a_prescribed.x_p; pushes with stiffness * (-g) while g < 0."""
    a_p = np.zeros(0) if a_prescribed is None else np.asarray(a_prescribed, dtype=float)
    return _core.GapContact(float(gap0), np.asarray(a_free, dtype=float), a_p, float(stiffness))


def _options(rtol, atol, atol_velocity, sample_rate, duration, jacobian, method, max_order, max_step, max_steps,
             store_states, initial_displacement, initial_velocity) -> _core.SimulationOptions:
    o = _core.SimulationOptions()
    o.rtol = float(rtol)
    o.atol_displacement = 0.0 if atol is None else float(atol)
    o.atol_velocity = 0.0 if atol_velocity is None else float(atol_velocity)
    o.sample_rate = float(sample_rate)
    o.duration = 0.0 if duration is None else float(duration)
    kinds = {"auto": _core.JacobianKind.automatic, "dense": _core.JacobianKind.dense, "band": _core.JacobianKind.band,
             "reduced": _core.JacobianKind.reduced}
    if jacobian not in kinds:
        raise InvalidParameterError(f"jacobian: must be 'auto', 'reduced', 'dense' or 'band', got {jacobian!r}")
    o.jacobian = kinds[jacobian]
    methods = {"auto": _core.IntegrationMethod.automatic, "exact": _core.IntegrationMethod.exact,
               "bdf": _core.IntegrationMethod.bdf, "adams": _core.IntegrationMethod.adams}
    if method not in methods:
        raise InvalidParameterError(f"method: must be 'auto', 'exact', 'bdf' or 'adams', got {method!r}")
    o.method = methods[method]
    o.max_order = int(max_order)
    o.max_step = float(max_step)
    o.max_steps = int(max_steps)
    o.store_states = bool(store_states)
    if initial_displacement is not None:
        o.initial_displacement = np.asarray(initial_displacement, dtype=float)
    if initial_velocity is not None:
        o.initial_velocity = np.asarray(initial_velocity, dtype=float)
    return o


def simulate_partitioned(system: _core.PartitionedSystem, excitation: Optional[Excitation], *, top: int,
                         bottom: Optional[int] = None, shape=None, contacts: Sequence[_core.GapContact] = (),
                         sample_rate: float = 2000.0, rtol: float = 1e-6, atol: Optional[float] = None,
                         atol_velocity: Optional[float] = None, duration: Optional[float] = None,
                         jacobian: str = "auto", method: str = "auto", max_order: int = 0, max_step: float = 0.0,
                         max_steps: int = 50_000_000, store_states: bool = False, initial_displacement=None,
                         initial_velocity=None, progress=None, free_intervals: bool = True) -> SimulationResult:
    """Integrates the system with the top prescribed DOF driven by ``excitation``.

    shape: how the excitation moves the prescribed DOFs (default: 1 at ``top``, 0 elsewhere).
    method: "auto" (default: "exact" where every contact state has a well-conditioned modal
    basis, else "bdf"), "exact" (exact propagation between contact events; only the drive is
    interpolated, to rtol), "bdf" or "adams" (CVODE; jacobian picks its Newton solver).
    progress(fraction, stage) is called about 100 times; return False (or Ctrl-C) to stop.
    free_intervals=False: the exact integrator resolves the fastest mode in every interval, also
    where no contact can change side (for checks; docs/chain.md, "Free intervals").
    """
    m = system.prescribed_count
    drives = []
    if excitation is not None:
        if not isinstance(excitation, Excitation):
            raise InvalidParameterError(f"excitation: must be a coilspring.excitation motion, got {type(excitation).__name__}")
        if shape is None:
            if not 0 <= int(top) < m:
                raise InvalidParameterError(f"top: must index a prescribed DOF (0..{m - 1})")
            shape = np.zeros(m)
            shape[int(top)] = 1.0
        drives.append(_core.Drive(np.asarray(shape, dtype=float), excitation.to_core()))
    options = _options(rtol, atol, atol_velocity, sample_rate, duration, jacobian, method, max_order, max_step,
                       max_steps, store_states, initial_displacement, initial_velocity)
    options.free_intervals = bool(free_intervals)
    out = _core.simulate(system, drives, list(contacts), options, progress)
    reactions = np.asarray(out.reactions)
    prescribed = np.asarray(out.prescribed)
    return SimulationResult(
        t=np.array(out.t),
        displacement=prescribed[:, top].copy() if m else np.zeros(len(out.t)),
        force_top=reactions[:, top].copy() if m else np.zeros(len(out.t)),
        force_bottom=-reactions[:, bottom].copy() if bottom is not None else np.zeros(len(out.t)),
        frequency=np.array(out.frequency),
        states=np.array(out.states) if store_states else None,
        velocities=np.array(out.velocities) if store_states else None,
        events=[ContactEvent(e.time, e.element, "closing" if e.closing else "opening") for e in out.events],
        stats={name: getattr(out.stats, name) for name in _STATS},
    )


def harmonic_partitioned(system: _core.PartitionedSystem, frequencies: Iterable[float], *, top: int,
                         bottom: Optional[int], loss_factor: float, use_viscous: bool = True,
                         progress=None) -> HarmonicResponse:
    """K_p = F_top/x_b and K_t = F_bottom/x_b by condensation of D = K(1 + i eta) + i w C - w^2 M."""
    f = frequency_vector(frequencies)
    h = _core.harmonic_stiffness(system, f, float(loss_factor), int(top), -1 if bottom is None else int(bottom),
                                 bool(use_viscous), progress)
    return HarmonicResponse(frequencies=f, point=np.array(h.point), transfer=np.array(h.transfer))


__all__ = ["partitioned_system", "gap_contact", "simulate_partitioned", "harmonic_partitioned"]
