"""Each primary spring as a block the vehicle assembles: mass, damping and stiffness over
[internal DOFs..., bottom seat uz, top seat uz], its coil contacts and its output rows.

A spring model's seat DOFs other than the axial ones (lateral, rotations; flexible and beam)
are held fixed: the seats are rigid plates guided vertically, as on the test rig. Outputs
are linear in the spring's coordinates, velocities and accelerations (rows `disp`, `vel`,
`acc`) plus, for coil contacts, a share of each closed contact's force, so that the engine
can record them as reactions (docs/ride.md, "Outputs").

Stress at the gauge points: the flexible model recovers the six stress components from its
stress modes; the linear spring, the chain and the beam give the corrected shear stress of
EN 13906-1, tau = k 8 F D / (pi d^3), k = (w + 0.5) / (w - 0.75), w = D/d, from the local wire
force (the chain: the element at the gauge point's height; linear and beam: the seat force).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from coilspring.errors import InvalidParameterError

MODEL_NAMES = ("linear", "chain", "beam", "flexible")


@dataclass
class Output:
    """One recorded signal: value = disp . u + vel . u' + acc . u'' + sum_c contact[c] * f_c."""

    name: str
    unit: str
    disp: np.ndarray
    vel: Optional[np.ndarray] = None
    acc: Optional[np.ndarray] = None
    contact: dict = field(default_factory=dict)  # contact index -> share of its force


@dataclass
class SpringBlock:
    """A spring over local coordinates u = [internal..., bottom_uz, top_uz]."""

    model: str
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    contacts: list          # (gap0, a over u, stiffness)
    outputs: List[Output]   # force_top, force_bottom, then stress outputs
    stress_points: List[str]
    stress_kind: str        # "components" (6 per point, flexible) or "shear" (one tau per point)
    rigid: np.ndarray       # u of a unit rigid upward translation (for gravity)

    @property
    def size(self) -> int:
        return self.K.shape[0]


def shear_factor(spec) -> float:
    """tau / F = k 8 D / (pi d^3) with the EN 13906-1 stress correction factor k."""
    w = spec.mean_diameter / spec.wire_diameter
    k = (w + 0.5) / (w - 0.75)
    return k * 8.0 * spec.mean_diameter / (np.pi * spec.wire_diameter ** 3)


def _from_partitioned(model, system, bottom, top, contacts):
    """[free..., bottom, top] blocks of an engine system; other prescribed DOFs held at 0."""
    n = system.free_count
    keep_p = [bottom, top]

    def full(ff, fp, pp):
        ff, fp, pp = np.asarray(ff), np.asarray(fp), np.asarray(pp)
        if ff.size == 0:
            return np.zeros((n + 2, n + 2))
        fp = fp[:, keep_p] if fp.size else np.zeros((n, 2))
        pp = pp[np.ix_(keep_p, keep_p)] if pp.size else np.zeros((2, 2))
        return np.block([[ff, fp], [fp.T, pp]])

    M = full(system.M_ff, system.M_fp, system.M_pp)
    K = full(system.K_ff, system.K_fp, system.K_pp)
    C = full(system.C_ff, system.C_fp, system.C_pp)
    gaps = []
    for c in contacts:
        ap = np.asarray(c.a_prescribed)
        a = np.concatenate([np.asarray(c.a_free), ap[keep_p] if ap.size else np.zeros(2)])
        gaps.append((float(c.gap0), a, float(c.stiffness)))
    return M, C, K, gaps


def _seat_forces(M, C, K, contacts):
    """force_top and force_bottom in compression (> 0 when the spring pushes the seats apart):
    -R_top and +R_bottom of the spring's reactions on its seats, contact forces included."""
    size = K.shape[0]
    top, bottom = size - 1, size - 2
    out = []
    for name, row, sign in (("force_top", top, -1.0), ("force_bottom", bottom, 1.0)):
        # R_row contains -f_c a[row] for a closed contact with force f_c = k (-g) >= 0.
        share = {i: -sign * a[row] for i, (_, a, _) in enumerate(contacts) if a[row] != 0.0}
        out.append(Output(name, "N", sign * K[row], sign * C[row], sign * M[row], share))
    return out


def _rigid(K):
    """u of both seats moved up by 1 with the internal DOFs in static equilibrium."""
    size = K.shape[0]
    u = np.zeros(size)
    u[-2:] = 1.0
    if size > 2:
        u[:-2] = -np.linalg.solve(K[:-2, :-2], K[:-2, -2:] @ np.ones(2))
    return u


def linear_block(spec, rate="textbook") -> SpringBlock:
    from coilspring.models.linear import LinearSpring

    k = LinearSpring(spec, rate=rate).rate
    K = k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    Z = np.zeros((2, 2))
    forces = _seat_forces(Z, Z, K, [])
    tau = shear_factor(spec)
    stress = [Output("tau:seat", "Pa", tau * forces[0].disp)]
    return SpringBlock("linear", Z.copy(), Z.copy(), K, [], forces + stress, ["seat"], "shear", np.ones(2))


def chain_block(spec, n_masses=20, contact=True, gauge_coils=1.2, **options) -> SpringBlock:
    from coilspring.models.chain import ChainModel

    chain = ChainModel(spec, n_masses=n_masses, contact=contact, **options)
    M, C, K, gaps = _from_partitioned("chain", chain.system, 0, 1, chain.contacts if contact else [])
    forces = _seat_forces(M, C, K, gaps)
    # Chain order along the axis: bottom (local index n), free masses 0..n-1, top (n + 1).
    n = chain.system.free_count
    order = [n] + list(range(n)) + [n + 1]
    e = int(np.clip(np.floor(gauge_coils / spec.total_coils * (n + 1)), 0, n))  # element e joins masses e, e+1
    row = np.zeros(K.shape[0])
    row[order[e]], row[order[e + 1]] = chain.element_stiffness, -chain.element_stiffness
    tau = shear_factor(spec)
    share = {}
    for i, (_, a, _) in enumerate(gaps):
        # contact i acts across element i (g = gap0 + u_{i+1} - u_i): it carries compression -k g
        if i == e:
            share[i] = tau
    stress = [Output(f"tau:element{e}", "Pa", tau * row, contact=share)]
    return SpringBlock("chain", M, C, K, gaps, forces + stress, [f"element{e}"], "shear", _rigid(K))


def beam_block(spec, elements_per_coil=12, contact=False, cutoff_frequency=1000.0) -> SpringBlock:
    from coilspring.dynamics import gap_contact
    from coilspring.models.beam import BOTTOM_AXIAL, TOP_AXIAL, BeamModel

    beam = BeamModel(spec, elements_per_coil=elements_per_coil, contact=contact)
    system, cb = beam.reduced_system(cutoff_frequency)
    contacts = []
    if contact:
        basis = np.asarray(cb.basis)
        k_n = beam.contact_stiffness or 100.0 * beam.static_stiffness()
        for c in beam.contacts():
            a = basis.T @ np.asarray(c.gradient)
            contacts.append(gap_contact(c.gap0, a[12:], a[:12], k_n))
    M, C, K, gaps = _from_partitioned("beam", system, BOTTOM_AXIAL, TOP_AXIAL, contacts)
    forces = _seat_forces(M, C, K, gaps)
    tau = shear_factor(spec)
    stress = [Output("tau:seat", "Pa", tau * forces[0].disp, tau * forces[0].vel, tau * forces[0].acc,
                     {i: tau * s for i, s in forces[0].contact.items()})]
    return SpringBlock("beam", M, C, K, gaps, forces + stress, ["seat"], "shear", _rigid(K))


def flexible_block(flex, contacts=()) -> SpringBlock:
    """From a FlexibleModel (built once, shared by identical springs: each spring still gets
    its own copy of the reduced coordinates in the vehicle)."""
    from coilspring.models.flexible import BOTTOM_UZ, TOP_UZ

    system = flex.partitioned_system()
    p, top, bottom = flex._prescribed()
    M, C, K, gaps = _from_partitioned("flexible", system, bottom, top, list(contacts))
    forces = _seat_forces(M, C, K, gaps)
    # Stress rows over the reduced coordinates [masters | internal] -> local [internal, bottom, top].
    S = np.asarray(flex.point_stress_modes)
    cols = list(range(len(p), flex.size)) + [flex.coordinate(BOTTOM_UZ), flex.coordinate(TOP_UZ)]
    S = S[:, cols]
    names = ("xx", "yy", "zz", "xy", "yz", "zx")
    stress = [Output(f"{names[c]}:{pn}", "Pa", S[6 * i + c]) for i, pn in enumerate(flex.point_names) for c in range(6)]
    return SpringBlock("flexible", M, C, K, gaps, forces + stress, list(flex.point_names), "components", _rigid(K))


__all__ = ["SpringBlock", "Output", "MODEL_NAMES", "linear_block", "chain_block", "beam_block", "flexible_block",
           "shear_factor"]
