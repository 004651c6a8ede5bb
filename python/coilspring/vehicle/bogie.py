"""A vertical model of one bogie under its share of the car body, on the dynamics engine.

Vehicle DOFs (z up, from the unloaded springs): car body share z_c, bogie frame bounce z_b and
pitch theta_b, wheelsets z_1 (leading, x = +a) and z_2 (trailing, x = -a). The secondary
suspension is a spring-damper between car body and frame, the primary suspension at each of
the four axle boxes is `springs_per_axlebox` coil springs (any SpringBlock: linear, chain,
beam, flexible, with their coil contacts) and a parallel viscous damper, each wheelset stands
on the rail through the linearised Hertzian contact of its two wheels (and a damper standing
for the track's damping). The rail is rigid; its vertical profile under each wheelset is the
prescribed motion. Gravity enters as one more prescribed DOF held at 1 whose coupling column
is the weight vector, so the engine starts from the loaded static equilibrium (contacts
included) and the spring forces and stresses include the preload.

Every spring keeps its own coordinates: the assembled PartitionedSystem has the vehicle DOFs
and then each spring's internal DOFs; the exact integrator and the contact events of the
engine work on it unchanged. Outputs are recorded as reactions of extra "probe" prescribed
DOFs held at 0 (their coupling columns are the output rows), so the engine stores only them.
Defaults: the Manchester benchmark vehicle (Iwnicki 1998, VSD 30:295-313). docs/ride.md.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import List, Sequence

import numpy as np

from coilspring import _core
from coilspring.dynamics import gap_contact, partitioned_system
from coilspring.errors import InvalidParameterError
from coilspring.vehicle.springs import Output, SpringBlock

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

GRAVITY = 9.81
VEHICLE_DOFS = ("car_body", "bogie_bounce", "bogie_pitch", "wheelset1", "wheelset2")


@dataclass(frozen=True)
class VehicleParameters:
    """Every parameter of the bogie model (SI units). Defaults: Manchester benchmark vehicle."""

    car_body_mass: float = 32000.0          # whole car body [kg]
    car_body_share: float = 0.5             # share carried by this bogie
    bogie_mass: float = 2615.0              # [kg]
    bogie_pitch_inertia: float = 1476.0     # [kg m^2]
    wheelset_mass: float = 1813.0           # [kg]
    half_wheelbase: float = 1.28            # a [m] (bogie wheelbase 2.56 m)
    secondary_stiffness: float = 430e3      # per side [N/m]
    secondary_damping: float = 20e3         # per side [N s/m]
    sides: int = 2                          # secondary springs per bogie (left, right)
    primary_damping: float = 4e3            # viscous damper per axle box [N s/m]
    springs_per_axlebox: int = 2            # coil springs in parallel at each axle box
    wheel_radius: float = 0.46              # [m], for the Hertz constant
    hertz_constant: float = 0.0             # G [m/N^(2/3)]; 0 = 3.86e-8 R^-0.115 (worn tread)
    contact_damping: float = 50e3           # per wheel [N s/m]; stands for the track's damping
    gravity: float = GRAVITY

    def __post_init__(self):
        positive = ("car_body_mass", "bogie_mass", "bogie_pitch_inertia", "wheelset_mass", "half_wheelbase",
                    "secondary_stiffness", "wheel_radius", "gravity")
        for name in positive:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v <= 0:
                raise InvalidParameterError(f"vehicle.{name}: must be a number > 0, got {v!r}")
        for name in ("secondary_damping", "primary_damping", "contact_damping", "hertz_constant"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise InvalidParameterError(f"vehicle.{name}: must be a number >= 0, got {v!r}")
        if not 0 < self.car_body_share <= 1:
            raise InvalidParameterError(f"vehicle.car_body_share: must be in (0, 1], got {self.car_body_share}")
        for name in ("sides", "springs_per_axlebox"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 16:
                raise InvalidParameterError(f"vehicle.{name}: must be an integer in 1..16, got {v!r}")

    @property
    def car_body_part(self) -> float:
        return self.car_body_mass * self.car_body_share

    @property
    def spring_count(self) -> int:
        return 4 * self.springs_per_axlebox

    def wheel_load(self) -> float:
        """Static vertical load per wheel [N] (car body share, frame, wheelset; springs' own
        mass neglected here: it moves the Hertz stiffness by well under 1 %)."""
        return (self.car_body_part + self.bogie_mass + 2 * self.wheelset_mass) * self.gravity / 4.0

    def hertz_stiffness(self) -> float:
        """Linearised Hertz stiffness per wheel: P = (delta/G)^(3/2) -> dP/d delta = 3 P^(1/3) / (2 G)."""
        G = self.hertz_constant or 3.86e-8 * self.wheel_radius ** -0.115
        return 1.5 * self.wheel_load() ** (1.0 / 3.0) / G

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "VehicleParameters":
        if not isinstance(data, dict):
            raise InvalidParameterError(f"vehicle: must be a table, got {type(data).__name__}")
        allowed = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise InvalidParameterError(f"vehicle.{unknown[0]}: unknown field; allowed: {', '.join(sorted(allowed))}")
        return cls(**data)


def load_vehicle_file(path) -> dict:
    """The whole TOML file as a dict ([vehicle], [primary], [track], [ride], [sn] tables)."""
    path = Path(path)
    if not path.is_file():
        raise InvalidParameterError(f"--vehicle: no such file {str(path)!r}")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise InvalidParameterError(f"--vehicle: {path.name} is not valid TOML: {err}") from None


@dataclass
class Probe:
    """What a recorded reaction column means."""

    name: str
    unit: str
    spring: int      # spring index, -1 for vehicle signals
    kind: str        # "force", "stress", "seat"


class Bogie:
    """The assembled vehicle: springs[i] sits at axle box i // n (0, 1: wheelset 1; 2, 3:
    wheelset 2), n = springs_per_axlebox. ``system``, ``contacts``, ``probes`` feed the engine."""

    RAIL1, RAIL2, GRAVITY_DOF = 0, 1, 2

    def __init__(self, params: VehicleParameters, springs: Sequence[SpringBlock]):
        if len(springs) != params.spring_count:
            raise InvalidParameterError(f"springs: need {params.spring_count} springs (4 axle boxes x "
                                        f"{params.springs_per_axlebox}), got {len(springs)}")
        self.params = params
        self.springs = list(springs)
        self._assemble()

    # ------------------------------------------------------------------ assembly
    def _assemble(self):
        p = self.params
        nv = len(VEHICLE_DOFS)
        offsets, n = [], nv
        for s in self.springs:
            offsets.append(n)
            n += s.size - 2
        self.offsets, self.free_count = offsets, n
        M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        rigid = np.zeros(n)
        rigid[[0, 1, 3, 4]] = 1.0
        M[0, 0], M[1, 1], M[2, 2] = p.car_body_part, p.bogie_mass, p.bogie_pitch_inertia
        M[3, 3] = M[4, 4] = p.wheelset_mass
        ks, cs = p.sides * p.secondary_stiffness, p.sides * p.secondary_damping
        d = np.array([1.0, -1.0, 0, 0, 0])
        K[:nv, :nv] += ks * np.outer(d, d)
        C[:nv, :nv] += cs * np.outer(d, d)
        a = p.half_wheelbase
        self.axle_x = (a, -a)
        # Primary dampers: 2 axle boxes per wheelset, between wheelset and frame at x.
        for w, x in enumerate(self.axle_x):
            dd = np.zeros(nv)
            dd[3 + w], dd[1], dd[2] = 1.0, -1.0, -x
            C[:nv, :nv] += 2 * p.primary_damping * np.outer(dd, dd)
        # Springs: local u = [internal, bottom, top] = E @ q, E the scatter map.
        self._maps = []
        for i, s in enumerate(self.springs):
            w = (i // p.springs_per_axlebox) // 2   # wheelset of axle box i // n
            x = self.axle_x[w]
            E = np.zeros((s.size, n))
            ni = s.size - 2
            E[:ni, offsets[i]:offsets[i] + ni] = np.eye(ni)
            E[ni, 3 + w] = 1.0                    # bottom seat on the axle box (wheelset)
            E[ni + 1, 1], E[ni + 1, 2] = 1.0, x    # top seat under the frame at x
            M += E.T @ s.M @ E
            C += E.T @ s.C @ E
            K += E.T @ s.K @ E
            rigid[offsets[i]:offsets[i] + ni] = s.rigid[:ni]
            self._maps.append(E)
        # Wheel-rail contact (two wheels per wheelset) to the rail DOFs 0, 1.
        kh, ch = 2 * p.hertz_stiffness(), 2 * p.contact_damping
        K[3, 3] += kh
        K[4, 4] += kh
        C[3, 3] += ch
        C[4, 4] += ch
        self.mass_matrix, self.damping_matrix, self.stiffness_matrix = M, C, K
        self.rigid = rigid
        # Probes: vehicle signals, then every spring's outputs.
        probes: List[Probe] = []
        rows: List[Output] = []

        def vehicle_output(name, unit, dof, order):
            v = np.zeros(n)
            v[dof] = 1.0
            kw = {"disp": v if order == 0 else np.zeros(n), "acc": v if order == 2 else None}
            rows.append(Output(name, unit, **kw))
            probes.append(Probe(name, unit, -1, "seat" if name.startswith("seat") else "vehicle"))

        vehicle_output("car_body_acc", "m/s^2", 0, 2)
        for w, x in enumerate(self.axle_x):
            vehicle_output(f"seat_bottom_ws{w + 1}_disp", "m", 3 + w, 0)
            vehicle_output(f"seat_bottom_ws{w + 1}_acc", "m/s^2", 3 + w, 2)
            top = np.zeros(n)
            top[1], top[2] = 1.0, x
            rows.append(Output(f"seat_top_ws{w + 1}_disp", "m", top))
            probes.append(Probe(f"seat_top_ws{w + 1}_disp", "m", -1, "seat"))
            rows.append(Output(f"seat_top_ws{w + 1}_acc", "m/s^2", np.zeros(n), acc=top))
            probes.append(Probe(f"seat_top_ws{w + 1}_acc", "m/s^2", -1, "seat"))
        contact_base, gaps = [], []
        for i, s in enumerate(self.springs):
            contact_base.append(len(gaps))
            E = self._maps[i]
            for gap0, av, k in s.contacts:
                gaps.append((gap0, E.T @ av, k))
        for i, s in enumerate(self.springs):
            E = self._maps[i]
            for o in s.outputs:
                rows.append(Output(f"spring{i + 1}:{o.name}", o.unit, E.T @ o.disp,
                                   None if o.vel is None else E.T @ o.vel, None if o.acc is None else E.T @ o.acc,
                                   {contact_base[i] + c: v for c, v in o.contact.items()}))
                probes.append(Probe(f"spring{i + 1}:{o.name}", o.unit, i, "force" if o.name.startswith("force")
                                    else "stress"))
        self.probes = probes
        self.first_probe = 3
        m = self.first_probe + len(rows)
        K_fp, C_fp, M_fp = np.zeros((n, m)), np.zeros((n, m)), np.zeros((n, m))
        K_pp, C_pp = np.zeros((m, m)), np.zeros((m, m))
        for w in range(2):
            K_fp[3 + w, w], C_fp[3 + w, w] = -kh, -ch
            K_pp[w, w], C_pp[w, w] = kh, ch
        # Gravity: -K_fp[:, g] x_g = -g M r with x_g = 1.
        K_fp[:, self.GRAVITY_DOF] = p.gravity * (M @ rigid)
        for j, o in enumerate(rows):
            col = self.first_probe + j
            K_fp[:, col] = o.disp
            if o.vel is not None:
                C_fp[:, col] = o.vel
            if o.acc is not None:
                M_fp[:, col] = o.acc
        self.system = partitioned_system(M_ff=M, C_ff=C, K_ff=K, M_fp=M_fp, C_fp=C_fp, K_fp=K_fp,
                                         M_pp=np.zeros((m, m)), C_pp=C_pp, K_pp=K_pp)
        contacts = []
        for c, (gap0, av, k) in enumerate(gaps):
            ap = np.zeros(m)
            for j, o in enumerate(rows):
                if c in o.contact:
                    ap[self.first_probe + j] = -o.contact[c]  # reaction gets k g a_p = -k g * share
            contacts.append(gap_contact(gap0, av, ap, k))
        self.contacts = contacts
        self.prescribed_count = m

    # ------------------------------------------------------------------ analyses
    def static_state(self) -> np.ndarray:
        x = np.zeros(self.prescribed_count)
        x[self.GRAVITY_DOF] = 1.0
        return np.asarray(_core.static_equilibrium(self.system, x, self.contacts))

    def static_outputs(self) -> np.ndarray:
        """Every probe's value in the loaded static state (contacts included)."""
        q = self.static_state()
        K_fp = np.asarray(self.system.K_fp)
        values = K_fp[:, self.first_probe:].T @ q
        for c, g in enumerate(self.contacts):
            gap = g.gap0 + np.asarray(g.a_free) @ q
            if gap < 0:
                values += g.stiffness * gap * np.asarray(g.a_prescribed)[self.first_probe:]
        return values

    def frequency_response(self, frequencies, chunk: int = 64) -> np.ndarray:
        """H[f, probe, rail] = probe output per unit rail displacement at wheelset 1, 2
        (contacts open: the linear system): D_ff Q = -D_fr, H = D_pf Q + D_pr, with
        D = K + i w C - w^2 M of the assembled blocks (batched dense solves, `chunk` at a time)."""
        f = np.asarray(frequencies, dtype=float).ravel()
        s = self.system
        M, C, K = (np.asarray(getattr(s, b)) for b in ("M_ff", "C_ff", "K_ff"))
        rails = [self.RAIL1, self.RAIL2]
        probes = slice(self.first_probe, None)
        Mfp, Cfp, Kfp = (np.asarray(getattr(s, b)) for b in ("M_fp", "C_fp", "K_fp"))
        Mpp, Cpp, Kpp = (np.asarray(getattr(s, b)) for b in ("M_pp", "C_pp", "K_pp"))
        H = np.empty((f.size, len(self.probes), 2), dtype=complex)
        for start in range(0, f.size, chunk):
            w = 2 * np.pi * f[start:start + chunk][:, None, None]
            D_ff = K[None] + 1j * w * C[None] - w ** 2 * M[None]
            D_fr = Kfp[None, :, rails] + 1j * w * Cfp[None, :, rails] - w ** 2 * Mfp[None, :, rails]
            Q = np.linalg.solve(D_ff, -D_fr)
            D_pf = (Kfp[:, probes].T[None] + 1j * w * Cfp[:, probes].T[None] - w ** 2 * Mfp[:, probes].T[None])
            D_pr = Kpp[probes][:, rails][None] + 1j * w * Cpp[probes][:, rails][None] - w ** 2 * Mpp[probes][:, rails][None]
            H[start:start + chunk] = D_pf @ Q + D_pr
        return H

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies of the assembled vehicle (contacts open) [Hz]."""
        import scipy.linalg

        w2 = scipy.linalg.eigh(self.stiffness_matrix, self.mass_matrix, eigvals_only=True)
        return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)


__all__ = ["VehicleParameters", "Bogie", "Probe", "VEHICLE_DOFS", "load_vehicle_file", "GRAVITY"]
