"""Full-order solid model of the spring wire: 10-node tetrahedra on the exact helix geometry.

The heavy work (meshing, assembly, CHOLMOD solves, shift-invert Lanczos, stress recovery) is in
C++ (``cpp/src/solid_*.cpp``); this module composes it. See docs/solid.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from coilspring import _core
from coilspring.errors import InvalidParameterError
from coilspring.models.preload import parse_preload
from coilspring.results import Modes
from coilspring.spec import SpringSpec


@dataclass(frozen=True)
class MeshOptions:
    """How finely to mesh the wire.

    section_divisions: nodes around the wire surface (a multiple of 6; 6 j nodes on core ring j).
    segments_per_coil: sweep layers per turn of wire.
    outer_ring_fraction, outer_ring_layers: the refined outer ring (radial thickness as a
    fraction of the wire radius, and its number of element layers).
    element_size: one target size [m] that sets both divisions instead (None: use them).
    """

    section_divisions: int = 12
    segments_per_coil: int = 24
    outer_ring_fraction: float = 0.15
    outer_ring_layers: int = 1
    element_size: Optional[float] = None

    def to_core(self) -> _core.SolidMeshOptions:
        o = _core.SolidMeshOptions()
        for name in ("section_divisions", "segments_per_coil", "outer_ring_layers"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise InvalidParameterError(f"{name}: must be an integer, got {value!r}")
            if not -2 ** 31 <= int(value) < 2 ** 31:  # C++ int; its range is checked in C++ (issue 20)
                raise InvalidParameterError(f"{name}: out of range, got {value!r}")
            setattr(o, name, int(value))
        from coilspring.spec import _as_float  # a number, not a bool or text (issue 20)

        o.outer_ring_fraction = _as_float("outer_ring_fraction", self.outer_ring_fraction)
        o.element_size = 0.0 if self.element_size is None else _as_float("element_size", self.element_size)
        o.validate()
        return o


#: Named meshes of the paper spring (convergence study in docs/validation.md).
MESHES: Dict[str, MeshOptions] = {
    "coarse": MeshOptions(12, 16),   # ~48k DOFs: first 8 frequencies within 0.4-0.9 % of "fine"
    "medium": MeshOptions(12, 24),   # ~73k DOFs: within 0.13-0.22 % of "fine"
    "fine": MeshOptions(18, 36),     # ~198k DOFs: stresses
}
MESHES["default"] = MESHES["medium"]  # the workbench's mesh levels: coarse, default, fine


@dataclass
class SolidMesh:
    """The mesh: nodes (N x 3, m), elements (E x 10, VTK/CalculiX C3D10 node order), section
    coordinates of every node (theta on the centerline, rho from it, psi around the wire with
    0 = inner side), node sets (bottom_seat, top_seat, surface; bottom_flat and top_flat, the
    ground flats' nodes in the seat planes for ends = "closed_ground") and statistics."""

    nodes: np.ndarray
    elements: np.ndarray
    theta: np.ndarray
    rho: np.ndarray
    psi: np.ndarray
    node_sets: Dict[str, np.ndarray]
    statistics: Dict[str, float]
    _core_model: object = field(repr=False, default=None)

    def nearest_surface_node(self, theta: float, psi: float) -> int:
        """Index of the surface node nearest to the surface point at (theta, psi)."""
        return int(self._core_model.nearest_surface_node(float(theta), float(psi)))


@dataclass
class SolidModes(Modes):
    """Constrained modes of the solid model; shapes over the full node DOFs (3 N), M-orthonormal."""

    residuals: Optional[np.ndarray] = None
    solver: Optional[str] = None  # the eigen solver that gave them (e.g. "block Lanczos (block 8, basis 80)")


def _options(mesh) -> MeshOptions:
    if isinstance(mesh, MeshOptions):
        return mesh
    if isinstance(mesh, str):
        if mesh not in MESHES:
            raise InvalidParameterError(f"mesh: unknown mesh {mesh!r}; allowed: {', '.join(MESHES)} or MeshOptions")
        return MESHES[mesh]
    if isinstance(mesh, dict):
        try:
            return MeshOptions(**mesh)
        except TypeError as e:
            raise InvalidParameterError(f"mesh: {e}") from None
    raise InvalidParameterError(f"mesh: must be a name ({', '.join(MESHES)}), a dict or MeshOptions, got {mesh!r}")


SEATS = ("tied", "contact")
FRICTION = ("sticking", "frictionless")


class SolidModel:
    """TET10 solid model of the spring; both seats tied rigidly to 6-DOF masters on the axis.

    preload: the installed compression of the top seat, "50mm" or "40kN" (or {"displacement":
    m} / {"force": N}); the model then solves the geometrically nonlinear statics to it and
    every verb (statics, modes, the flexible model's reduction) linearises about that state
    with the tangent stiffness (material + geometric), docs/solid.md "Preload".

    seats: "tied" (the canonical rigid ties of the seat zones) or "contact": two rigid plates on
    the seat masters in unilateral node-to-plane contact with the wire, solved with the preload
    (which it then needs), frictionless or sticking (`friction`); the linearisation keeps the
    contact state, docs/solid.md "Contact seats".

    >>> model = SolidModel(presets.paper(), mesh="coarse")
    >>> model.static_stiffness()          # N/m
    >>> model.modes(8).frequencies        # Hz, with labels
    """

    def __init__(self, spec: Optional[SpringSpec] = None, mesh: Union[str, dict, MeshOptions] = "medium",
                 progress=None, preload=None, preload_steps: int = 4, seats: str = "tied",
                 friction: str = "sticking"):
        if spec is None:
            from coilspring.presets import paper

            spec = paper()
        if not isinstance(spec, SpringSpec):
            raise InvalidParameterError(f"spec: must be a SpringSpec, got {type(spec).__name__}")
        self.spec = spec
        self.mesh_options = _options(mesh)
        self._core = _core.SolidModel(spec.to_core(), self.mesh_options.to_core(), progress)
        c = self._core
        st = c.statistics
        self.mesh = SolidMesh(
            nodes=c.nodes, elements=c.elements, theta=c.theta, rho=c.rho, psi=c.psi,
            node_sets={"bottom_seat": np.asarray(c.bottom_seat, dtype=np.int64),
                       "top_seat": np.asarray(c.top_seat, dtype=np.int64),
                       "surface": np.asarray(c.surface, dtype=np.int64),
                       # ground ends: the flats' nodes, in z = 0 / z = H0 (empty otherwise)
                       "bottom_flat": np.asarray(c.bottom_flat, dtype=np.int64),
                       "top_flat": np.asarray(c.top_flat, dtype=np.int64)},
            statistics={"nodes": st.nodes, "elements": st.elements, "dofs": st.dofs,
                        "min_quality": st.min_quality, "max_quality": st.max_quality,
                        "min_jacobian_ratio": st.min_jacobian_ratio},
            _core_model=c)
        #: The preloaded state (None without preload): displacement [m] and force [N] of the top
        #: seat, the force-deflection path, Newton counts, step cut-backs and the node displacements;
        #: contact seats add the closed nodes and their forces, and per step whether the spring is
        #: seated (docs/solid.md, "Contact seats").
        self.preload = None
        if seats not in SEATS:
            raise InvalidParameterError(f"seats: must be one of {', '.join(SEATS)}, got {seats!r}")
        if friction not in FRICTION:
            raise InvalidParameterError(f"friction: must be one of {', '.join(FRICTION)}, got {friction!r}")
        #: "tied" or "contact" (docs/solid.md, "Contact seats") and the contact's friction.
        self.seats, self.friction = seats, friction
        parsed = parse_preload(preload)
        if seats == "contact" and parsed is None:
            raise InvalidParameterError("seats: 'contact' needs a preload (the free spring touches its plates "
                                        "at points only; give preload='50mm' or a force)")
        if parsed is not None:
            if isinstance(preload_steps, bool) or not isinstance(preload_steps, (int, np.integer)):
                raise InvalidParameterError(f"preload_steps: must be an integer in [1, 1000], got {preload_steps!r}")
            kind, value = parsed
            if kind == "displacement" and value >= spec.free_height:
                raise InvalidParameterError(f"preload: the deflection {value:g} m must be below the free height "
                                            f"{spec.free_height:g} m")
            self.preload = self._core.apply_preload(kind, value, int(preload_steps), seats=seats, friction=friction,
                                                    progress=progress)

    # --- matrices for reduction (Craig-Bampton) and checks ---------------------------------
    @property
    def timings(self) -> Dict[str, float]:
        return dict(self._core.timings)

    def stiffness_matrix(self):
        """Full K over node DOFs (3 i + c), scipy.sparse."""
        return self._core.stiffness()

    def mass_matrix(self):
        return self._core.mass()

    def tie_transformation(self):
        """T with u_full = T u_r; reduced DOFs: free node DOFs, then the 12 master DOFs."""
        return self._core.tie_transformation()

    def reduced_matrices(self):
        """(K_r, M_r) = (T^T K T, T^T M T)."""
        return self._core.reduced_stiffness(), self._core.reduced_mass()

    @property
    def master_dofs(self) -> List[int]:
        """Reduced indices of the masters: bottom ux, uy, uz, rx, ry, rz, then top."""
        return list(self._core.master_dofs)

    @property
    def nodal_masses(self) -> np.ndarray:
        return self._core.nodal_masses

    # --- analyses --------------------------------------------------------------------------
    def static_stiffness(self) -> float:
        """Axial stiffness F_z / dz [N/m]: bottom seat fixed, top seat moved axially, guided."""
        return float(self._core.static_stiffness()["axial"])

    def static_cases(self) -> dict:
        """Axial and lateral stiffness [N/m] with the unit-displacement solutions and reactions."""
        return self._core.static_stiffness()

    def static_response(self, master_displacement: Sequence[float]) -> dict:
        """Displacement (3 N) and master reactions (12) for prescribed master motions (12)."""
        x = np.asarray(master_displacement, dtype=float)
        if x.shape != (12,) or not np.all(np.isfinite(x)):
            raise InvalidParameterError("master_displacement: must be 12 finite values (bottom u, r; top u, r)")
        return self._core.static_response(x)

    def modes(self, n: Optional[int] = None, fmax: Optional[float] = None, shift: Optional[float] = None,
              progress=None) -> SolidModes:
        """Constrained modes (both seats fixed): the first n, or all below fmax [Hz] (both: the smaller set)."""
        if n is None and fmax is None:
            raise InvalidParameterError("n, fmax: give a mode count n > 0 or a maximum frequency fmax > 0 Hz")
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0):
            raise InvalidParameterError(f"n: must be an integer > 0, got {n!r}")
        if fmax is not None and not (np.isfinite(fmax) and fmax > 0):
            raise InvalidParameterError(f"fmax: must be a finite frequency > 0 Hz, got {fmax!r}")
        r = self._core.modes(int(n or 0), float(fmax or 0.0), -1.0 if shift is None else float(shift), progress)
        return SolidModes(frequencies=r["frequencies"], labels=list(r["labels"]), shapes=r["shapes"],
                          energy_fractions=r["energy_fractions"], residuals=r["residuals"], solver=r["method"])

    # --- stress -----------------------------------------------------------------------------
    def _field(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        n = len(self.mesh.nodes)
        if u.shape == (n, 3):
            u = u.reshape(-1)
        if u.shape != (3 * n,) or not np.all(np.isfinite(u)):
            raise InvalidParameterError(f"u: must be a finite displacement field of shape ({3 * n},) or ({n}, 3)")
        return u

    def stress(self, u) -> np.ndarray:
        """Nodal stress (N x 6: xx, yy, zz, xy, yz, zx) [Pa] from a full displacement field."""
        return self._core.nodal_stress(self._field(u))

    @staticmethod
    def von_mises(stress) -> np.ndarray:
        return _core.von_mises(np.atleast_2d(np.asarray(stress, dtype=float)))

    def stress_operator(self, nodes: Sequence[int]):
        """Sparse S (6 len(nodes) x 3 N): stacked nodal stress of the given nodes = S u."""
        return self._core.stress_operator([int(i) for i in nodes])

    def surface_stress(self, theta: float, psi: float, u) -> np.ndarray:
        """Stress (6) at the surface point (theta on the centerline, psi around the wire; 0 = inner side)."""
        return self._core.surface_stress(float(theta), float(psi), self._field(u))

    def surface_stress_in_element(self, theta: float, psi: float, u) -> np.ndarray:
        """Stress (6) at the surface point from its element alone, D B(xi) u_e (not averaged)."""
        return self._core.surface_stress_in_element(float(theta), float(psi), self._field(u))

    def surface_point(self, theta: float, psi: float) -> dict:
        """The surface point (theta, psi) located in the mesh: position, element, natural
        coordinates xi, the element's 10 nodes with their shape function values (weights), and
        the gauge frame (axis: wire axis, normal: outward, hoop = normal x axis)."""
        return self._core.surface_point(float(theta), float(psi))

    def gauges(self, u, points=None) -> Dict[str, dict]:
        """Simulated gauges for a displacement field u: per point (default: the paper's three,
        models/gauges.py) the stress interpolated at the exact surface point (6 components,
        Pa), the simulated 0/45/90 degree rosette strains relative to the wire axis, and the
        rosette's principal and von Mises stress from :func:`coilspring.workbench.rosette.rosette_stress`,
        the same code that converts measured rosettes. points: (coils, angle[, name]) tuples."""
        from coilspring.models.gauges import gauge_positions
        from coilspring.workbench.rosette import gauge_strains, rosette_stress

        u = self._field(u)
        pts = gauge_positions(self.spec) if points is None else points
        E, nu = float(self.spec.material.youngs_modulus), float(self.spec.material.poisson_ratio)
        out = {}
        for p in pts:
            coils, angle = float(p[0]), float(p[1])
            name = str(p[2]) if len(p) > 2 else f"{coils:g}coils_{np.degrees(angle):g}deg"
            sp = self.surface_point(2 * np.pi * coils, angle)
            stress = np.asarray(self._core.surface_stress(sp["theta"], sp["psi"], u))
            strains = gauge_strains(stress, sp["axis"], sp["hoop"], E, nu)
            out[name] = {"coils": coils, "angle": angle, "stress": stress, "strains": strains,
                         "rosette": rosette_stress(strains[0], strains[1], strains[2], E, nu), "point": sp}
        return out

    # --- export -----------------------------------------------------------------------------
    def export_vtu(self, path, fields: Optional[Dict[str, np.ndarray]] = None) -> None:
        """Writes the mesh and nodal fields (each N x k, or 3 N for a displacement) to a .vtu file."""
        n = len(self.mesh.nodes)
        out = {}
        for name, value in (fields or {}).items():
            a = np.asarray(value, dtype=float)
            if a.ndim == 1 and a.size == 3 * n:
                a = a.reshape(n, 3)
            elif a.ndim == 1 and a.size == n:
                a = a.reshape(n, 1)
            out[str(name)] = a
        self._core.export_vtu(str(path), out)
