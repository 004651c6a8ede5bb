"""The flexible spring: Craig-Bampton reduction of the solid model with modal stress recovery.

    solid = coilspring.SolidModel(spec)
    flex = coilspring.FlexibleModel(solid, fmax=1000.0, points=[StressPoint(1.2, 0.0, "end_inner")])
    flex.modes(); flex.harmonic(freqs); flex.simulate(excitation); flex.stress(state)
    flex.save("spring.npz"); FlexibleModel.load("spring.npz")

Reduced coordinates s = [interface | modal q]: the kept seat-master DOFs (of bottom ux, uy, uz,
rx, ry, rz, top ux..rz), then ux, uy, uz of each extra interface node, then the
fixed-interface normal modes (both seats clamped, i.e. the constrained modes of the spring).
The heavy work (reduction, stress modes, harmonic solves, time integration) runs in C++;
this module composes it. docs/flexible.md describes the choices (damping, points, file).
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from coilspring import _core
from coilspring.errors import InvalidParameterError
from coilspring.results import HarmonicResponse, Modes, SimulationResult, frequency_vector

#: Names of the 12 seat-master DOFs in the order of the solid model.
MASTER_DOFS = ("bottom_ux", "bottom_uy", "bottom_uz", "bottom_rx", "bottom_ry", "bottom_rz",
               "top_ux", "top_uy", "top_uz", "top_rx", "top_ry", "top_rz")
BOTTOM_UZ, TOP_UZ = 2, 8
#: Phases per cycle sampled for the principal-stress peaks of harmonic results (then refined
#: until the peak is certified; modal_stress.hpp).
CYCLE_SAMPLES = 24
#: File format tag written by :meth:`FlexibleModel.save`.
FILE_FORMAT = "coilspring.models.flexible/1"


@dataclass(frozen=True)
class StressPoint:
    """A point on the wire surface: ``coils`` along the centerline from the lower wire end
    (theta = 2 pi coils) and ``angle`` around the wire [rad]: 0 = inner side (facing the
    spring axis), pi/2 = along the binormal (upwards), pi = outer side."""

    coils: float
    angle: float = 0.0
    name: str = ""

    def label(self) -> str:
        return self.name or f"{self.coils:g}coils_{np.degrees(self.angle):g}deg"


def default_points(spec) -> List[StressPoint]:
    """The paper's three gauges (models/gauges.py): 1.2 coils from the lower end, mid height and
    1.2 coils from the upper end, each on the inner side."""
    from coilspring.models.gauges import gauge_positions

    return [StressPoint(c, a, name) for c, a, name in gauge_positions(spec)]


@dataclass
class CoilContactPair:
    """A contact pair between facing surfaces of adjacent coils: node_a on the lower coil at
    theta, node_b on the coil above (theta + 2 pi); gap g = gap0 + normal . (u_b - u_a)."""

    theta: float
    node_a: int
    node_b: int
    normal: np.ndarray
    gap0: float


@dataclass
class FlexibleSimulation(SimulationResult):
    """A :class:`SimulationResult` plus the recovered stresses at the model's points.

    stress_components: samples x points x 6 (xx, yy, zz, xy, yz, zx) [Pa]; von_mises:
    samples x points; principal: samples x points x 3 (descending), all computed from the
    recovered components at each sample.
    """

    point_names: List[str] = field(default_factory=list)
    stress_components: Optional[np.ndarray] = None
    von_mises: Optional[np.ndarray] = None
    principal: Optional[np.ndarray] = None

    def spectra(self, window: str = "hann") -> Dict[str, np.ndarray]:
        """One-sided amplitude spectra (window-corrected) of F_top, F_bottom, the displacement
        and each point's von Mises and zz/zx/xy components; key "frequency" holds the bins [Hz]."""
        t = self.t
        if len(t) < 16:
            raise InvalidParameterError("t: too few samples for a spectrum (need >= 16)")
        dt = float(np.mean(np.diff(t)))
        n = len(t)
        w = np.hanning(n) if window == "hann" else np.ones(n)
        scale = 2.0 / w.sum()

        def amp(x):
            x = np.asarray(x, dtype=float)
            return np.abs(np.fft.rfft((x - x.mean()) * w)) * scale

        out = {"frequency": np.fft.rfftfreq(n, dt), "force_top": amp(self.force_top),
               "force_bottom": amp(self.force_bottom), "displacement": amp(self.displacement)}
        if self.von_mises is not None:
            for p, name in enumerate(self.point_names):
                out[f"von_mises:{name}"] = amp(self.von_mises[:, p])
                for c, comp in enumerate(("xx", "yy", "zz", "xy", "yz", "zx")):
                    out[f"{comp}:{name}"] = amp(self.stress_components[:, p, c])
        return out


def _solid_core(solid_model):
    """The C++ SolidModel behind a Python SolidModel (or the C++ object itself)."""
    if isinstance(solid_model, _core.SolidModel):
        return solid_model
    for name in ("core", "_core", "_model", "_solid"):
        obj = getattr(solid_model, name, None)
        if isinstance(obj, _core.SolidModel):
            return obj
    raise InvalidParameterError(f"solid_model: must be a coilspring.SolidModel, got {type(solid_model).__name__}")


def _python_spec(solid_model, spec):
    from coilspring.spec import SpringSpec

    spec = spec if spec is not None else getattr(solid_model, "spec", None)
    if callable(spec):
        spec = spec()
    if spec is None:
        raise InvalidParameterError("spec: the solid model carries no spring definition; pass spec=")
    if isinstance(spec, _core.SpringSpec):
        spec = SpringSpec.from_core(spec)
    return spec


def _interpolation(located):
    """The nodes of the elements that hold the points and the matrix P (6 points x 6 nodes)
    that interpolates their nodal stress components at the points (TET10 shape functions)."""
    support = np.unique(np.concatenate([np.asarray(sp["nodes"], dtype=np.int64) for sp in located]))
    where = {int(n): k for k, n in enumerate(support)}
    P = np.zeros((6 * len(located), 6 * len(support)))
    for p, sp in enumerate(located):
        for node, w in zip(np.asarray(sp["nodes"]), np.asarray(sp["weights"])):
            k = where[int(node)]
            P[6 * p:6 * p + 6, 6 * k:6 * k + 6] += w * np.eye(6)
    return support, P


class FlexibleModel:
    """Craig-Bampton reduced solid spring with modal stress recovery (see module docstring).

    solid_model: a :class:`coilspring.SolidModel`. fmax: keep every fixed-interface mode below
    it [Hz] (default 1000); mode_count: or the first N (both: the smaller set). points: where
    stresses are recovered (StressPoint list; default :func:`default_points`).
    interface_dofs: kept seat-master DOFs (indices 0..11 or names of MASTER_DOFS; default all
    12; released ones become interior). extra_nodes: mesh nodes kept as interface nodes.
    modal_ratio / loss_factor: damping (default: the spring's ``damping`` setting).
    """

    def __init__(self, solid_model, fmax: float = 1000.0, points: Optional[Sequence[StressPoint]] = None, *,
                 mode_count: Optional[int] = None, interface_dofs: Optional[Sequence] = None,
                 extra_nodes: Sequence[int] = (), modal_ratio: Optional[float] = None,
                 loss_factor: Optional[float] = None, spec=None, progress=None):
        if solid_model is None:  # used by load()
            return
        core = _solid_core(solid_model)
        self.spec = _python_spec(solid_model, spec)
        fmax = float(fmax) if fmax is not None else 0.0
        kept = [] if interface_dofs is None else [self._master_index(d) for d in interface_dofs]
        # Stress modes only where they are needed (the points; VTU export recovers its one
        # static field directly): the all-node modes of the C++ model stay uncomputed.
        self._flex = _core.FlexibleSpring(core, max_frequency_hz=fmax, mode_count=int(mode_count or 0),
                                          interface_master_dofs=kept, extra_nodes=[int(n) for n in extra_nodes],
                                          stress_modes=False, progress=progress)
        self._solid_model = solid_model
        self._solid = core
        self.fmax = fmax
        self.mass = np.array(self._flex.mass)
        self.stiffness = np.array(self._flex.stiffness)
        self.frequencies = np.array(self._flex.frequencies_hz)
        self.kept_master_dofs = np.asarray(self._flex.kept_master_dofs, dtype=np.int64)
        self.extra_nodes = np.asarray(self._flex.extra_nodes, dtype=np.int64)
        self.interface_count = int(self._flex.interface_count)
        self._set_damping(modal_ratio, loss_factor)
        self.timings = {"reduction": self._flex.reduction_seconds, "stress_modes": 0.0}
        self.mesh_nodes = np.array(self._flex.nodes)
        self.mesh_elements = np.array(self._flex.elements, dtype=np.int64)
        energies = self._flex.mode_energies()
        self.mode_labels = [e.label for e in energies]
        self.mode_energy_fractions = np.array([[e.axial, e.twist, e.lateral] for e in energies]).reshape(-1, 3)
        self.set_points(points if points is not None else default_points(self.spec))

    # ----------------------------------------------------------------- set-up
    @staticmethod
    def _master_index(d) -> int:
        if isinstance(d, str):
            if d not in MASTER_DOFS:
                raise InvalidParameterError(f"interface_dofs: unknown DOF {d!r}; use one of {', '.join(MASTER_DOFS)}")
            return MASTER_DOFS.index(d)
        return int(d)

    def _set_damping(self, modal_ratio, loss_factor):
        zeta = self.spec.damping.modal_ratio if modal_ratio is None else float(modal_ratio)
        eta = self.spec.damping.loss_factor if loss_factor is None else float(loss_factor)
        if not (0.0 <= zeta < 1.0):
            raise InvalidParameterError(f"modal_ratio: must be in [0, 1), got {zeta}")
        if not (0.0 <= eta < 2.0):
            raise InvalidParameterError(f"loss_factor: must be in [0, 2), got {eta}")
        self.modal_ratios = np.full(len(self.frequencies), zeta)
        self.loss_factor = eta

    def set_points(self, points: Sequence[StressPoint]) -> None:
        """Chooses the stress points: each (coils, angle) is located in the solid element that
        holds it and its stress modes are interpolated there from the element's 10 nodes
        (point_nodes: the surface node nearest to each point, for reference)."""
        if self._flex is None:
            raise InvalidParameterError("points: a loaded model keeps the points it was saved with")
        pts = [p if isinstance(p, StressPoint) else StressPoint(*p) for p in points]
        theta_max = 2 * np.pi * self.spec.total_coils
        nodes, located = [], []
        for p in pts:
            theta = 2 * np.pi * float(p.coils)
            if not (0.0 <= theta <= theta_max) or not np.isfinite(p.angle):
                raise InvalidParameterError(f"points: coils must be in [0, {self.spec.total_coils}] and the angle finite, "
                                            f"got {p}")
            nodes.append(int(self._flex.surface_node(theta, float(p.angle))))
            located.append(self._solid.surface_point(theta, float(p.angle)))
        self.points = pts
        self.point_names = [p.label() for p in pts]
        self.point_nodes = np.asarray(nodes, dtype=np.int64)
        self.point_support, self._point_interpolation = _interpolation(located)
        t0 = time.perf_counter()
        self.point_stress_modes = self._point_interpolation @ self._point_stress_modes(self.point_support)
        self.timings["stress_modes"] = time.perf_counter() - t0

    def _point_stress_modes(self, nodes) -> np.ndarray:
        """Stress modes (S_p T) Phi at the given nodes only (C++; 6 rows per node x size): S_p T
        has a few hundred entries per node, so this reads only those rows of Phi."""
        return np.array(self._flex.point_stress_modes([int(n) for n in nodes]))

    _flex = None
    _solid = None

    # ------------------------------------------------------------- coordinates
    @property
    def size(self) -> int:
        return self.stiffness.shape[0]

    def coordinate(self, master_dof) -> int:
        """Reduced coordinate of a seat-master DOF (index or name), -1 when released."""
        j = self._master_index(master_dof)
        hit = np.nonzero(self.kept_master_dofs == j)[0]
        return int(hit[0]) if len(hit) else -1

    def _prescribed(self):
        """Prescribed coordinates (kept master DOFs) and the positions of top uz, bottom uz in them."""
        p = list(range(len(self.kept_master_dofs)))
        top, bottom = self.coordinate(TOP_UZ), self.coordinate(BOTTOM_UZ)
        if top < 0 or bottom < 0:
            raise InvalidParameterError("interface_dofs: harmonic and time-domain analyses need top_uz and bottom_uz "
                                        "as interface DOFs")
        return p, top, bottom

    def damping_matrix(self) -> np.ndarray:
        """Viscous modal damping of the reduced model: 2 zeta_j omega_j on the fixed-interface
        modal coordinates, nothing on the interface coordinates (rigid motion is undamped)."""
        C = np.zeros_like(self.stiffness)
        nb = self.interface_count
        w = 2 * np.pi * self.frequencies
        C[nb:, nb:] = np.diag(2.0 * self.modal_ratios * w)
        return C

    # ------------------------------------------------------------------ verbs
    def static_stiffness(self) -> float:
        """Axial stiffness of the top seat, bottom fixed and top guided [N/m] (exact)."""
        top = self.coordinate(TOP_UZ)
        if top < 0 or len(self.kept_master_dofs) != 12 or self.interface_count != 12:
            # With released or extra interface DOFs: condense every coordinate except the
            # held masters (bottom and top) statically.
            free = [c for c in range(self.interface_count) if c >= len(self.kept_master_dofs)]
            held = [c for c in range(len(self.kept_master_dofs))]
            K = self.stiffness
            Kc = K[np.ix_(held, held)] - K[np.ix_(held, free)] @ np.linalg.solve(K[np.ix_(free, free)], K[np.ix_(free, held)]) \
                if free else K[np.ix_(held, held)]
            return float(Kc[top, top])
        return float(self.stiffness[top, top])

    def modes(self) -> Modes:
        """Constrained modes (both seats fixed) = the fixed-interface modes of the reduction."""
        return Modes(frequencies=self.frequencies.copy(), labels=list(self.mode_labels),
                     energy_fractions=self.mode_energy_fractions.copy())

    def harmonic(self, frequencies, *, loss_factor: Optional[float] = None, viscous: bool = False,
                 progress=None) -> HarmonicResponse:
        """K_p(f), K_t(f) and stress amplitudes per unit x_b at the points (bottom seat fixed,
        top seat harmonic axial motion x_b, its other DOFs fixed).

        Damping: structural loss factor (default the spring's, K -> K (1 + i eta)); with
        viscous=True the time domain's modal damping instead (loss factor 0 unless given).
        stress: "von_mises", "max_principal", "min_principal" (points x frequencies) [Pa/m]:
        the peak over one cycle, from the recovered complex components.
        """
        f = frequency_vector(np.ravel(frequencies))
        eta = (0.0 if viscous else self.loss_factor) if loss_factor is None else float(loss_factor)
        C = self.damping_matrix() if viscous else np.zeros((0, 0))
        p, top, bottom = self._prescribed()
        h = _core.harmonic_reduced(self.mass, self.stiffness, C, eta, p, top, bottom, f, progress)
        # Amplitudes = stress modes x states, formed in C++ (the states stay in place).
        cyc = _core.cyclic_stress_of_states(self.point_stress_modes, h.states, CYCLE_SAMPLES)
        stress = {"von_mises": np.array(cyc.von_mises), "max_principal": np.array(cyc.max_principal),
                  "min_principal": np.array(cyc.min_principal)}
        return HarmonicResponse(frequencies=f, point=np.array(h.point), transfer=np.array(h.transfer), stress=stress)

    def full_order_harmonic(self, frequencies, *, loss_factor: Optional[float] = None, progress=None) -> HarmonicResponse:
        """The same load case on the unreduced solid model (sparse complex LU per frequency):
        the reference for the reduced :meth:`harmonic`. Coarse meshes only."""
        if self._flex is None:
            raise InvalidParameterError("full_order_harmonic: needs the solid model (not available after load())")
        f = np.asarray(frequencies, dtype=float).ravel()
        eta = self.loss_factor if loss_factor is None else float(loss_factor)
        h = _core.full_order_harmonic(self._flex, eta, f, [int(n) for n in self.point_support], progress)
        cyc = _core.cyclic_stress(self._point_interpolation @ np.asarray(h.stress), CYCLE_SAMPLES)
        stress = {"von_mises": np.array(cyc.von_mises), "max_principal": np.array(cyc.max_principal),
                  "min_principal": np.array(cyc.min_principal)}
        return HarmonicResponse(frequencies=f, point=np.array(h.response.point),
                                transfer=np.array(h.response.transfer), stress=stress)

    def stress(self, state) -> Dict[str, np.ndarray]:
        """Stress at the points for reduced state(s) s (size, or size x k): components
        (points x 6 [x k]), von_mises (points [x k]), principal (points x 3 [x k])."""
        s = np.asarray(state, dtype=float)
        single = s.ndim == 1
        S = s.reshape(-1, 1) if single else s
        if S.ndim != 2 or S.shape[0] != self.size:
            raise InvalidParameterError(f"state: must have {self.size} rows (reduced coordinates), got {S.shape[0]}")
        comp = np.array(_core.recover_stress(self.point_stress_modes, S))
        vm = np.array(_core.recovered_von_mises(comp))
        pr = np.array(_core.recovered_principal(comp))
        npnt = len(self.point_names)
        out = {"components": comp.reshape(npnt, 6, -1), "von_mises": vm, "principal": pr.reshape(npnt, 3, -1)}
        if single:
            out = {k: v[..., 0] for k, v in out.items()}
        return out

    def static_state(self, top_displacement: float) -> np.ndarray:
        """Reduced state of the static axial case: top seat moved by dz, bottom fixed."""
        s = np.zeros(self.size)
        s[self.coordinate(TOP_UZ)] = float(top_displacement)
        nb_kept = len(self.kept_master_dofs)
        if self.interface_count > nb_kept or self.coordinate(TOP_UZ) < 0:
            free = [c for c in range(nb_kept, self.size)]
            held = list(range(nb_kept))
            K = self.stiffness
            s[free] = -np.linalg.solve(K[np.ix_(free, free)], K[np.ix_(free, held)] @ s[held])
        return s

    # ---------------------------------------------------------------- time domain
    def partitioned_system(self):
        """The reduced model as the dynamics engine's partitioned system: prescribed = the kept
        seat-master DOFs, free = extra interface coordinates and modal coordinates."""
        from coilspring.dynamics import partitioned_system

        p, _, _ = self._prescribed()
        f = list(range(len(p), self.size))
        M, K, C = self.mass, self.stiffness, self.damping_matrix()
        blk = lambda A, r, c: A[np.ix_(r, c)]
        return partitioned_system(M_ff=blk(M, f, f), C_ff=blk(C, f, f), K_ff=blk(K, f, f),
                                  M_fp=blk(M, f, p), C_fp=blk(C, f, p), K_fp=blk(K, f, p),
                                  M_pp=blk(M, p, p), C_pp=blk(C, p, p), K_pp=blk(K, p, p))

    def simulate(self, excitation, *, contacts: Sequence = (), sample_rate: float = 2000.0, rtol: float = 1e-6,
                 progress=None, **engine_options) -> FlexibleSimulation:
        """Bottom seat fixed, top seat driven axially by ``excitation`` (coilspring.excitation;
        preload included, applied quasi-statically first); modal damping. Returns F_top,
        F_bottom, the events of ``contacts`` (from :meth:`contact_elements`) and the
        recovered stresses at the points."""
        from coilspring.dynamics import simulate_partitioned

        p, top, bottom = self._prescribed()
        system = self.partitioned_system()
        res = simulate_partitioned(system, excitation, top=top, bottom=bottom, contacts=list(contacts),
                                   sample_rate=sample_rate, rtol=rtol, store_states=True, progress=progress,
                                   **engine_options)
        n = len(res.t)
        S = np.zeros((self.size, n))
        S[top, :] = res.displacement
        S[len(p):, :] = np.asarray(res.states).T
        st = self.stress(S)
        base = {k: getattr(res, k) for k in res.__dataclass_fields__}
        return FlexibleSimulation(**base, point_names=list(self.point_names),
                                  stress_components=np.moveaxis(st["components"], -1, 0),
                                  von_mises=st["von_mises"].T, principal=np.moveaxis(st["principal"], -1, 0))

    # ---------------------------------------------------------------- coil contact
    def contact_pairs(self, per_coil: int = 12, theta_range=None) -> List[CoilContactPair]:
        """Pairs of surface nodes facing each other on adjacent coils (theta and theta + 2 pi),
        every 1/per_coil turn; normal = the unit vector between the two centerline points."""
        if self._flex is None:
            raise InvalidParameterError("contact_pairs: needs the solid model (not available after load())")
        if int(per_coil) < 1:
            raise InvalidParameterError(f"per_coil: must be >= 1, got {per_coil}")
        line = self.spec.centerline()
        tmax = line.theta_max - 2 * np.pi
        lo, hi = (0.0, tmax) if theta_range is None else (max(0.0, theta_range[0]), min(tmax, theta_range[1]))
        count = int(np.floor((hi - lo) / (2 * np.pi) * per_coil)) + 1
        pairs = []
        for theta in np.linspace(lo, hi, count):
            c1, c2 = np.asarray(line.position(theta)), np.asarray(line.position(theta + 2 * np.pi))
            e = (c2 - c1) / np.linalg.norm(c2 - c1)
            _, n1, b1 = (np.asarray(v) for v in line.frame(theta))
            _, n2, b2 = (np.asarray(v) for v in line.frame(theta + 2 * np.pi))
            a = int(self._flex.surface_node(theta, float(np.arctan2(e @ b1, e @ n1))))
            b = int(self._flex.surface_node(theta + 2 * np.pi, float(np.arctan2(-e @ b2, -e @ n2))))
            gap0 = float(e @ (self.mesh_nodes[b] - self.mesh_nodes[a]))
            pairs.append(CoilContactPair(float(theta), a, b, e, gap0))
        return pairs

    def contact_elements(self, pairs: Sequence[CoilContactPair], stiffness: float, clearance: float = 0.0):
        """Penalty gap elements for the dynamics engine: g = gap0 - clearance + n . (u_b - u_a),
        with u from the modal state (rows of the reduced basis); force stiffness * (-g) along n."""
        from coilspring.dynamics import gap_contact

        if not (np.isfinite(stiffness) and stiffness > 0):
            raise InvalidParameterError(f"stiffness: must be finite and > 0 N/m, got {stiffness}")
        p, _, _ = self._prescribed()
        out = []
        for pr in pairs:
            rows = np.array(self._flex.displacement_rows([pr.node_a, pr.node_b]))
            a = pr.normal @ (rows[3:6] - rows[0:3])
            out.append(gap_contact(pr.gap0 - float(clearance), a[len(p):], a[:len(p)], float(stiffness)))
        return out

    # -------------------------------------------------------------------- checks
    def check(self, *, other_boundary: str = "top_free", progress=None) -> Dict[str, object]:
        """The built-in checks against the full solid model: static stiffness (exact),
        constrained frequencies below the cutoff (equal), and another boundary condition
        ("top_free": bottom seat fixed only; "lateral_guide": bottom fixed, top ux, uy held)
        up to half the cutoff (within 1 %). Returns the numbers and pass flags."""
        if self._flex is None:
            raise InvalidParameterError("check: needs the solid model (not available after load())")
        held_other = {"top_free": [0, 1, 2, 3, 4, 5], "lateral_guide": [0, 1, 2, 3, 4, 5, 6, 7]}
        if other_boundary not in held_other:
            raise InvalidParameterError(f"other_boundary: must be one of {', '.join(held_other)}, got {other_boundary!r}")
        st = _core.compare_static(self._flex)
        fmax = self.fmax if self.fmax > 0 else float(self.frequencies[-1]) * 1.0001
        cons = _core.compare_frequencies(self._flex, list(range(12)), fmax, progress)
        other = _core.compare_frequencies(self._flex, held_other[other_boundary], 0.5 * fmax, progress)
        rel = lambda a, b: np.abs(np.asarray(a) / np.asarray(b) - 1.0)
        out = {
            "static_axial": (st.reduced_axial, st.full_axial), "static_lateral": (st.reduced_lateral, st.full_lateral),
            "constrained_hz": (np.array(cons.reduced_hz), np.array(cons.full_hz)),
            f"{other_boundary}_hz": (np.array(other.reduced_hz), np.array(other.full_hz)),
        }
        out["static_error"] = max(rel(st.reduced_axial, st.full_axial), rel(st.reduced_lateral, st.full_lateral))
        out["constrained_error"] = float(np.max(rel(cons.reduced_hz, cons.full_hz))) if len(cons.full_hz) else 0.0
        out["constrained_count_matches"] = len(cons.full_hz) == len(self.frequencies)
        out["other_error"] = float(np.max(rel(other.reduced_hz, other.full_hz))) if len(other.full_hz) else 0.0
        out["passed"] = bool(out["static_error"] < 1e-8 and out["constrained_error"] < 1e-7
                             and out["constrained_count_matches"] and out["other_error"] < 0.01)
        return out

    # -------------------------------------------------------------------- export
    def save(self, path) -> Path:
        """Writes the reduced model to one NPZ file (docs/flexible.md, "File format")."""
        path = Path(path)
        if path.suffix != ".npz":
            raise InvalidParameterError(f"path: must end in .npz, got {path.name!r}")
        labels = [MASTER_DOFS[j] for j in self.kept_master_dofs] + \
                 [f"node{n}_{c}" for n in self.extra_nodes for c in ("ux", "uy", "uz")] + \
                 [f"mode{j + 1}" for j in range(len(self.frequencies))]
        from coilspring.models.flexible_file import write_model_file

        write_model_file(path, dict(format=np.array(FILE_FORMAT), spec_json=np.array(json.dumps(self.spec.to_dict())),
                 mass=self.mass, stiffness=self.stiffness, damping=self.damping_matrix(),
                 modal_ratios=self.modal_ratios, loss_factor=np.array(self.loss_factor), fmax=np.array(self.fmax),
                 frequencies_hz=self.frequencies, interface_master_dofs=self.kept_master_dofs,
                 interface_extra_nodes=self.extra_nodes, interface_count=np.array(self.interface_count),
                 coordinate_labels=np.array(labels), mode_labels=np.array(self.mode_labels, dtype=str),
                 mode_energy_fractions=self.mode_energy_fractions,
                 point_names=np.array(self.point_names, dtype=str),
                 point_coils=np.array([p.coils for p in self.points], dtype=float),
                 point_angles=np.array([p.angle for p in self.points], dtype=float),
                 point_nodes=self.point_nodes, point_stress_modes=self.point_stress_modes,
                 mesh_nodes=self.mesh_nodes, mesh_elements=self.mesh_elements))  # temp + rename (issue 20)
        return path

    @classmethod
    def load(cls, path) -> "FlexibleModel":
        """Reads a file written by :meth:`save`; every array comes back bit-identical. The
        loaded model offers harmonic, simulate, stress, modes and save (not the checks
        against the solid model, nor new points or contact pairs)."""
        from coilspring.models.flexible_file import read_model_file

        d = read_model_file(path, FILE_FORMAT)  # every array checked; errors say which (issue 20)
        m = cls(None)
        m.spec = d.pop("spec")
        m.mass, m.stiffness = d["mass"], d["stiffness"]
        m.modal_ratios, m.loss_factor, m.fmax = d["modal_ratios"], float(d["loss_factor"]), float(d["fmax"])
        m.frequencies = d["frequencies_hz"]
        m.kept_master_dofs, m.extra_nodes = d["interface_master_dofs"], d["interface_extra_nodes"]
        m.interface_count = int(d["interface_count"])
        m.mode_labels = [str(s) for s in d["mode_labels"]]
        m.mode_energy_fractions = d["mode_energy_fractions"]
        m.points = [StressPoint(float(c), float(a), str(n)) for c, a, n in
                    zip(d["point_coils"], d["point_angles"], d["point_names"])]
        m.point_names = [str(s) for s in d["point_names"]]
        m.point_nodes, m.point_stress_modes = d["point_nodes"], d["point_stress_modes"]
        m.mesh_nodes, m.mesh_elements = d["mesh_nodes"], d["mesh_elements"]
        m.timings = {}
        m._arrays = d
        return m

    def to_exudyn(self, path) -> Path:
        """Writes the model for Exudyn's FEMinterface.LoadFromFile / ObjectFFRFreducedOrder
        (coilspring.io.exudyn; docs/multibody.md). Needs the solid model."""
        from coilspring.io.exudyn import write_exudyn

        return write_exudyn(self, path)

    def export_vtu(self, path, *, modes: Optional[Sequence[int]] = None, static_displacement: float = -0.01) -> Path:
        """VTU (quadratic tetrahedra) with the fixed-interface mode shapes ("mode<j>_<f>Hz",
        mass-normalised), the static axial case's displacement and its stress components and
        von Mises stress at every node. Needs the solid model."""
        import meshio

        if self._flex is None:
            raise InvalidParameterError("export_vtu: needs the solid model (not available after load())")
        nb = self.interface_count
        U = np.asarray(self._flex.displacement_basis())
        n = self.mesh_nodes.shape[0]
        sel = range(len(self.frequencies)) if modes is None else modes
        data = {}
        for j in sel:
            if not 0 <= int(j) < len(self.frequencies):
                raise InvalidParameterError(f"modes: indices must be in 0..{len(self.frequencies) - 1}")
            data[f"mode{int(j) + 1}_{self.frequencies[int(j)]:.1f}Hz"] = U[:, nb + int(j)].reshape(n, 3)
        s = self.static_state(static_displacement)
        u = U @ s
        data["static_displacement"] = u.reshape(n, 3)
        comp = np.asarray(self._solid.nodal_stress(u))  # = stress modes x s, for this one state
        data["static_stress"] = comp
        data["static_von_mises"] = np.asarray(_core.recovered_von_mises(comp.reshape(-1, 1))).ravel()
        mesh = meshio.Mesh(self.mesh_nodes, [("tetra10", self.mesh_elements)], point_data=data)
        path = Path(path)
        mesh.write(path)
        return path


__all__ = ["FlexibleModel", "StressPoint", "CoilContactPair", "FlexibleSimulation", "MASTER_DOFS", "default_points"]
