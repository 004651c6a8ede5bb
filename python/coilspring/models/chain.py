"""The mass-spring chain (physics notes, model 1): N masses, N-1 spring-damper elements,
optional coil contact, computed in C++ (cpp/src/models/chain/chain_model.cpp). See docs/chain.md.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from coilspring import _core
from coilspring.classical import classical_figures
from coilspring.dynamics import harmonic_partitioned, simulate_partitioned
from coilspring.errors import InvalidParameterError
from coilspring.models.preload import parse_preload
from coilspring.results import HarmonicResponse, Modes, SimulationResult
from coilspring.spec import SpringSpec


@dataclass(frozen=True)
class Contact:
    """Coil-contact elements between neighbouring masses.

    stiffness: penalty stiffness k_N [N/m] (None = 100 k_i). tolerance: z_tol [m], contact
    starts this much before the solid spacing (negative: later).
    """

    stiffness: Optional[float] = None
    tolerance: float = 0.0


def _choice_or_number(name, value, choices):
    if isinstance(value, str):
        if value not in choices:
            raise InvalidParameterError(f"{name}: must be one of {', '.join(map(repr, choices))} or a number, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
        raise InvalidParameterError(f"{name}: must be one of {', '.join(map(repr, choices))} or a number > 0, got {value!r}")
    return float(value)


#: Most masses (issue 20): the build costs about n^3 (3 s at 1000 masses, minutes at 5000), and
#: 1000 masses resolve the surge modes far beyond what any bench sees (docs/chain.md).
MAX_MASSES = 1000


class ChainModel:
    """N lumped masses on the axis, k_i = (N-1) K_s, m_i = M_s / N, end masses on the seats.

    rate: K_s, "textbook" (G d^4/8 D^3 n_a, default), "corrected" (Ancker-Goodier) or N/m.
    mass: M_s, "active" (active coils, default), "total" (all wire) or kg.
    seat_mass: added to each end mass; None = half the end coils' mass with mass="active"
        (they ride with the seats), 0 with mass="total"; or kg.
    damping: "modal" (damping_ratio on every constrained mode; default) or "element"
        (stiffness-proportional element dampers, ratio exact in the first mode).
    damping_ratio: None = spec.damping.modal_ratio.
    contact: False, True (default Contact()) or a Contact.
    gaps: None (every contact element has the uniform solid spacing) or the N-1 element gaps
        in the free state [m] (e.g. smaller at the end coils): they close one after the other.
    preload: None, "50mm", "40kN", {"displacement": m} or {"force": N}: the installed state
        is solved with every contact element (the gaps close as they reach solid), then the
        chain is linearised about it: closed contacts become springs k_N, open ones keep their
        remaining gap (in dynamics only with contact), and static stiffness, modes, harmonic
        and simulate work on increments about the installed state (docs/chain.md, "Preload").
    """

    def __init__(self, spec: SpringSpec, n_masses: int = 20, contact=False, rate="textbook", mass="active",
                 seat_mass=None, damping: str = "modal", damping_ratio: Optional[float] = None,
                 gaps=None, preload=None):
        if not isinstance(spec, SpringSpec):
            raise InvalidParameterError(f"spec: must be a coilspring.SpringSpec, got {type(spec).__name__}")
        if isinstance(n_masses, bool) or not isinstance(n_masses, (int, np.integer)):
            raise InvalidParameterError(f"n_masses: must be an integer in 3..{MAX_MASSES}, got {n_masses!r}")
        if not 3 <= n_masses <= MAX_MASSES:  # checked here too, before any work (issue 20)
            raise InvalidParameterError(f"n_masses: must be an integer in 3..{MAX_MASSES} (the build cost grows as "
                                        f"n^3: about 3 s at 1000 masses), got {n_masses!r}")
        self.spec = spec
        figures = classical_figures(spec)
        rate = _choice_or_number("rate", rate, ("textbook", "corrected"))
        mass = _choice_or_number("mass", mass, ("active", "total"))
        o = _core.ChainOptions()
        o.n_masses = int(n_masses)
        o.rate = {"textbook": figures.rate_textbook, "corrected": figures.rate_corrected}.get(rate, rate)
        o.active_mass = {"active": figures.mass_active, "total": figures.mass_total}.get(mass, mass)
        if seat_mass is None:
            seat_mass = 0.5 * (figures.mass_total - figures.mass_active) if mass == "active" else 0.0
        elif isinstance(seat_mass, bool) or not isinstance(seat_mass, (int, float)) or not seat_mass >= 0:
            raise InvalidParameterError(f"seat_mass: must be None or a number >= 0 kg, got {seat_mass!r}")
        o.seat_mass = float(seat_mass)
        if damping not in ("modal", "element"):
            raise InvalidParameterError(f"damping: must be 'modal' or 'element', got {damping!r}")
        o.damping_model = getattr(_core.ChainOptions.DampingModel, damping)
        if damping_ratio is not None:
            if not isinstance(damping_ratio, (int, float)) or not 0 <= damping_ratio < 1:
                raise InvalidParameterError(f"damping_ratio: must be in [0, 1), got {damping_ratio!r}")
            o.damping_ratio = float(damping_ratio)
        if contact is True:
            contact = Contact()
        if contact is not False and contact is not None:
            if not isinstance(contact, Contact):
                raise InvalidParameterError(f"contact: must be False, True or a chain.Contact, got {contact!r}")
            o.contact = True
            if contact.stiffness is not None:
                if isinstance(contact.stiffness, bool) or not isinstance(contact.stiffness, (int, float)) \
                        or not contact.stiffness > 0:
                    raise InvalidParameterError(f"contact.stiffness: must be > 0 N/m, got {contact.stiffness!r}")
                o.contact_stiffness = float(contact.stiffness)
            o.contact_tolerance = float(contact.tolerance)
        if gaps is not None:
            g = np.asarray(gaps, dtype=float).ravel()
            if g.size != n_masses - 1 or not np.all(np.isfinite(g)) or not np.all(g > 0):
                raise InvalidParameterError(f"gaps: must be {n_masses - 1} finite gaps > 0 m (one per element), "
                                            f"got {gaps!r}")
            o.element_gaps = [float(v) for v in g]
        parsed = parse_preload(preload)
        if parsed is not None and parsed[0] == "displacement" and parsed[1] >= spec.free_height:
            raise InvalidParameterError(f"preload: the deflection {parsed[1]:g} m must be below the free height "
                                        f"{spec.free_height:g} m")
        self.contact = contact if o.contact else None
        self.damping = damping
        self._core = _core.ChainModel(spec.to_core(), o)
        #: The installed state (None without preload): displacement [m], force [N], tangent
        #: stiffness [N/m] and the closed contact elements (0 = next to the bottom seat).
        self.preload = None
        if parsed is not None:
            p = self._core.apply_preload(*parsed)
            self.preload = {"displacement": float(p.displacement), "force": float(p.force),
                            "tangent_stiffness": float(p.tangent_stiffness), "closed": list(p.closed)}

    # --- model figures
    n_masses = property(lambda self: self._core.n_masses)
    rate = property(lambda self: self._core.rate, doc="K_s [N/m]")
    active_mass = property(lambda self: self._core.active_mass, doc="M_s [kg]")
    seat_mass = property(lambda self: self._core.seat_mass, doc="extra mass on each end mass [kg]")
    element_stiffness = property(lambda self: self._core.element_stiffness, doc="k_i = (N-1) K_s [N/m]")
    node_mass = property(lambda self: self._core.node_mass, doc="m_i = M_s / N [kg]")
    solid_gap = property(lambda self: self._core.solid_gap, doc="gap of each contact element in the free state [m]")
    contact_stiffness = property(lambda self: self._core.contact_stiffness, doc="k_N [N/m]")
    positions = property(lambda self: np.array(self._core.positions), doc="mass positions, free state [m]")
    system = property(lambda self: self._core.system, doc="the engine's PartitionedSystem (prescribed: bottom, top)")
    contacts = property(lambda self: list(self._core.contacts))
    gaps = property(lambda self: np.array(self._core.gaps), doc="gap of each contact element, free state [m]")

    def static_state(self, preload) -> dict:
        """The static state of the unloaded chain under ``preload`` (parse_preload forms), every
        contact element included: displacement, force, tangent_stiffness, closed, q."""
        parsed = parse_preload(preload)
        if parsed is None:
            raise InvalidParameterError("preload: give a deflection or force such as '50mm' or '40kN'")
        p = self._core.static_state(*parsed)
        return {"displacement": float(p.displacement), "force": float(p.force),
                "tangent_stiffness": float(p.tangent_stiffness), "closed": list(p.closed), "q": np.array(p.q)}

    # --- common verbs
    def static_stiffness(self) -> float:
        return self._core.static_stiffness()

    def modes(self, count: Optional[int] = None, max_frequency: Optional[float] = None) -> Modes:
        """Constrained modes (both seats fixed): all N-2, or the first `count` / those below max_frequency."""
        m = self._core.modes()
        f, shapes = np.array(m.frequencies), np.array(m.shapes)
        keep = np.ones(len(f), dtype=bool)
        if max_frequency is not None:
            keep &= f <= float(max_frequency)
        if count is not None:
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
                raise InvalidParameterError(f"count: must be an integer >= 1, got {count!r}")
            keep &= np.arange(len(f)) < count
        f, shapes = f[keep], shapes[:, keep]
        fractions = np.tile([1.0, 0.0, 0.0], (len(f), 1))  # axial motion only
        return Modes(frequencies=f, labels=["expansion"] * len(f), shapes=shapes, energy_fractions=fractions)

    def harmonic(self, frequencies, damping: str = "loss_factor", loss_factor: Optional[float] = None,
                 progress=None) -> HarmonicResponse:
        """K_p(f), K_t(f). damping: "loss_factor" (K(1 + i eta), eta = spec's loss factor unless
        given; no viscous dampers) or "viscous" (the time-domain dampers, as simulate() uses)."""
        if damping not in ("loss_factor", "viscous"):
            raise InvalidParameterError(f"damping: must be 'loss_factor' or 'viscous', got {damping!r}")
        eta = self.spec.damping.loss_factor if loss_factor is None else loss_factor
        if damping == "viscous" and loss_factor is None:
            eta = 0.0
        return harmonic_partitioned(self.system, frequencies, top=1, bottom=0, loss_factor=eta,
                                    use_viscous=damping == "viscous", progress=progress)

    def simulate(self, excitation, sample_rate: float = 2000.0, rtol: float = 1e-6, store_states: bool = False,
                 progress=None, **engine_options) -> SimulationResult:
        """Top seat moved by `excitation` (coilspring.excitation), bottom fixed, from the preloaded
        equilibrium. engine_options: atol, atol_velocity, duration, jacobian ("auto", "reduced",
        "dense", "band"), method ("auto", "exact", "bdf", "adams"), max_order, max_step, max_steps, free_intervals
        (coilspring.dynamics).
        States are the free masses 1..N-2."""
        return simulate_partitioned(self.system, excitation, top=1, bottom=0, contacts=self.contacts,
                                    sample_rate=sample_rate, rtol=rtol, store_states=store_states, progress=progress,
                                    **engine_options)

    def __repr__(self) -> str:
        return (f"ChainModel(N={self.n_masses}, K_s={self.rate:.6g} N/m, M_s={self.active_mass:.4g} kg, "
                f"damping={self.damping!r}, contact={self.contact!r})")


__all__ = ["ChainModel", "Contact"]
