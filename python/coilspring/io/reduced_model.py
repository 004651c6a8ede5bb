"""The reduced-model file (``.csrm``, docs/reduced_model_file.md): a model as the force element
(C++ ``SpringElement``, the C ABI and the FMUs) runs it, without the model's code or Python.

This module reads and writes the format itself (numpy + zlib, independent of the C++ reader
and writer, so that each checks the other), builds the file's content from a chain or a
flexible model, and opens a :class:`coilspring._core.SpringElement` on it.

    rm = ReducedModelFile.from_chain(chain)          # or .from_flexible(flex, contacts=...), .from_beam(beam)
    rm.write("spring.csrm"); ReducedModelFile.read("spring.csrm")
    element = rm.element()                           # C++ SpringElement
"""
from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from coilspring.errors import InvalidParameterError
from coilspring.spec import atomic_write_bytes

MAGIC = b"COILSPRM"
FORMAT_VERSION = 1
BLOCKS = ("M_ff", "C_ff", "K_ff", "M_fp", "C_fp", "K_fp", "M_pp", "C_pp", "K_pp")
_MATRIX, _TEXT = 1, 2
#: Seat DOF labels of the 12 seat-master DOFs (the flexible model's order).
SEAT_DOFS = ("bottom_ux", "bottom_uy", "bottom_uz", "bottom_rx", "bottom_ry", "bottom_rz",
             "top_ux", "top_uy", "top_uz", "top_rx", "top_ry", "top_rz")


def _complex(re, im):
    """re + i im with the parts set one by one (arithmetic would turn a stored -0.0 into +0.0,
    and the file would not be written back byte for byte)."""
    out = np.empty(np.shape(re), dtype=complex)
    out.real, out.imag = re, im
    return out


@dataclass
class ReducedModelFile:
    """The content of a reduced-model file (see module docstring).

    blocks: the partitioned system (free DOFs q, prescribed DOFs = seat DOFs); contacts: list
    of (gap0, a_free, a_prescribed, stiffness); seat_dofs: one label per prescribed DOF;
    stress: 6 rows per point (xx, yy, zz, xy, yz, zx) on [x_p; q] [Pa].
    """

    kind: str
    blocks: Dict[str, np.ndarray]
    seat_dofs: List[str]
    contacts: List[tuple] = field(default_factory=list)
    point_names: List[str] = field(default_factory=list)
    stress: np.ndarray = None
    description: str = ""
    #: kind "fitted" only: the modal realisation {"poles": (K,) complex, "input": K x m,
    #: "output": m x K complex} that replaces the free DOFs (coilspring.models.fitted).
    state_space: dict = None

    def __post_init__(self):
        n = np.asarray(self.blocks["K_ff"]).shape[0]
        m = np.asarray(self.blocks["K_pp"]).shape[0]
        full = {"ff": (n, n), "fp": (n, m), "pp": (m, m)}
        for name in BLOCKS:
            b = np.asarray(self.blocks.get(name, np.zeros((0, 0))), dtype=float)
            if b.size == 0 and name.startswith("C"):
                b = np.zeros(full[name[2:]])
            if b.shape != full[name[2:]] or not np.all(np.isfinite(b)):
                raise InvalidParameterError(f"{name}: must be a finite {full[name[2:]]} array, got shape {b.shape}")
            self.blocks[name] = b
        if len(self.seat_dofs) != m:
            raise InvalidParameterError(f"seat_dofs: must have one label per prescribed DOF ({m}), got {len(self.seat_dofs)}")
        if self.stress is None:
            self.stress = np.zeros((6 * len(self.point_names), m + n))
        if self.kind == "fitted":
            self._check_state_space(n, m)
        self.stress = np.asarray(self.stress, dtype=float)
        if self.stress.shape != (6 * len(self.point_names), m + n):
            raise InvalidParameterError(f"stress: must be {6 * len(self.point_names)} x {m + n}, got {self.stress.shape}")

    # ------------------------------------------------------------------ building
    @classmethod
    def from_chain(cls, chain) -> "ReducedModelFile":
        """The chain (bottom and top seat axial; its coil contacts if it has them)."""
        sys = chain.system
        blocks = {b: np.array(getattr(sys, b)) for b in BLOCKS}
        contacts = [(c.gap0, np.array(c.a_free), np.array(c.a_prescribed), c.stiffness) for c in chain.contacts]
        return cls(kind="chain", blocks=blocks, seat_dofs=["bottom_uz", "top_uz"], contacts=contacts,
                   description=repr(chain))

    @classmethod
    def from_flexible(cls, flex, contacts: Sequence = ()) -> "ReducedModelFile":
        """The flexible model: its kept seat-master DOFs as seat DOFs, its stress points, and
        `contacts` from :meth:`FlexibleModel.contact_elements`."""
        sys = flex.partitioned_system()
        blocks = {b: np.array(getattr(sys, b)) for b in BLOCKS}
        seat = [SEAT_DOFS[int(j)] for j in flex.kept_master_dofs]
        cts = [(c.gap0, np.array(c.a_free), np.array(c.a_prescribed), c.stiffness) for c in contacts]
        return cls(kind="flexible", blocks=blocks, seat_dofs=seat, contacts=cts, point_names=list(flex.point_names),
                   stress=np.array(flex.point_stress_modes),
                   description=f"FlexibleModel: {len(flex.frequencies)} modes, {len(flex.point_names)} stress points")

    @classmethod
    def from_beam(cls, beam, cutoff_frequency: float = 1000.0, damping_ratio=None) -> "ReducedModelFile":
        """The beam model reduced by Craig-Bampton (``BeamModel.reduced_system``, the one its
        simulate() integrates): the 12 seat-master DOFs as seat DOFs, the fixed-interface modes
        below ``cutoff_frequency`` as free DOFs, its coil contacts when the beam has
        ``contact=True``. The beam has no section stresses: forces only, no stress points."""
        system, cb = beam.reduced_system(cutoff_frequency, damping_ratio)
        blocks = {b: np.array(getattr(system, b)) for b in BLOCKS}
        cts = []
        if beam.contact:
            basis, nb = np.asarray(cb.basis), len(SEAT_DOFS)
            k_n = beam.contact_stiffness or 100.0 * beam.static_stiffness()
            for c in beam.contacts():
                a = basis.T @ np.asarray(c.gradient)
                cts.append((float(c.gap0), a[nb:], a[:nb], float(k_n)))
        return cls(kind="beam", blocks=blocks, seat_dofs=list(SEAT_DOFS), contacts=cts,
                   description=f"{beam!r} reduced by Craig-Bampton: {len(cb.frequencies_hz)} modes below "
                               f"{cutoff_frequency:g} Hz, {len(cts)} coil contacts")

    @classmethod
    def from_fitted(cls, fitted) -> "ReducedModelFile":
        """A fitted state-space spring (coilspring.models.fitted.FittedSpring): its modal
        realisation, the direct terms D (K_pp) and E (C_pp), no free DOFs."""
        r = fitted.modal_realisation()
        m = r["D"].shape[0]
        blocks = {"M_ff": np.zeros((0, 0)), "C_ff": np.zeros((0, 0)), "K_ff": np.zeros((0, 0)),
                  "M_fp": np.zeros((0, m)), "C_fp": np.zeros((0, m)), "K_fp": np.zeros((0, m)),
                  "M_pp": np.zeros((m, m)), "C_pp": r["E"], "K_pp": r["D"]}
        return cls(kind="fitted", blocks=blocks, seat_dofs=list(r["seat_dofs"]),
                   state_space={k: r[k] for k in ("poles", "input", "output")},
                   description=f"FittedSpring: {fitted.order} states fitted to {fitted.source}")

    def _check_state_space(self, n, m):
        ss = self.state_space or {}
        try:
            p = np.asarray(ss["poles"], dtype=complex).ravel()
            b, c = np.asarray(ss["input"], dtype=float), np.asarray(ss["output"], dtype=complex)
        except KeyError as e:
            raise InvalidParameterError(f"state_space: kind fitted needs {e.args[0]!r}") from None
        if n != 0 or self.contacts or self.point_names:
            raise InvalidParameterError("state_space: kind fitted has no free DOFs, contacts or stress points")
        if not (len(p) and np.all(np.isfinite(p)) and np.all(p.real < 0) and np.all(p.imag >= 0)):
            raise InvalidParameterError("state_space.poles: must be at least one, finite, Re < 0 (stable), Im >= 0")
        if b.shape != (len(p), m) or c.shape != (m, len(p)) or not (np.all(np.isfinite(b)) and np.all(np.isfinite(c))):
            raise InvalidParameterError(f"state_space: input must be finite {len(p)} x {m}, output {m} x {len(p)}")
        self.state_space = {"poles": p, "input": b, "output": c}

    # ------------------------------------------------------------------ file
    def to_bytes(self) -> bytes:
        n, m = self.blocks["K_ff"].shape[0], self.blocks["K_pp"].shape[0]
        recs: List[bytes] = []

        def name(s):
            b = s.encode()
            return struct.pack("<I", len(b)) + b

        def matrix(key, a):
            a = np.asarray(a, dtype="<f8")
            if a.ndim != 2:
                a = a.reshape(-1, 1)
            recs.append(name(key) + struct.pack("<BQQ", _MATRIX, a.shape[0], a.shape[1]) + a.tobytes(order="F"))

        def text(key, s):
            b = s.encode()
            recs.append(name(key) + struct.pack("<BQ", _TEXT, len(b)) + b)

        text("kind", self.kind)
        text("description", self.description)
        for b in BLOCKS:
            matrix(b, self.blocks[b])
        nc = len(self.contacts)
        matrix("contact_gap0", np.array([c[0] for c in self.contacts], dtype=float).reshape(nc, 1))
        matrix("contact_stiffness", np.array([c[3] for c in self.contacts], dtype=float).reshape(nc, 1))
        af, ap = np.zeros((n, nc)), np.zeros((m, nc))
        for j, c in enumerate(self.contacts):
            af[:, j] = c[1]
            if len(c[2]):
                ap[:, j] = c[2]
        matrix("contact_a_free", af)
        matrix("contact_a_prescribed", ap)
        text("seat_dofs", "\n".join(self.seat_dofs))
        text("point_names", "\n".join(self.point_names))
        matrix("stress", self.stress)
        if self.kind == "fitted":  # the same records, in the same order, as the C++ writer
            ss = self.state_space
            matrix("ss_poles", np.column_stack([ss["poles"].real, ss["poles"].imag]))
            matrix("ss_input", ss["input"])
            matrix("ss_output_re", ss["output"].real)
            matrix("ss_output_im", ss["output"].imag)
        payload = b"".join(recs)
        head = MAGIC + struct.pack("<IIQ", FORMAT_VERSION, len(recs), len(payload)) + payload
        return head + struct.pack("<I", zlib.crc32(head) & 0xFFFFFFFF)

    def write(self, path) -> Path:
        path = Path(path)
        atomic_write_bytes(path, self.to_bytes())  # temp + rename: never a half-written file (issue 20)
        return path

    @classmethod
    def from_bytes(cls, data: bytes, where: str = "<bytes>") -> "ReducedModelFile":
        def bad(what):
            raise InvalidParameterError(f"reduced-model file '{where}': {what}")

        if len(data) < 28 or data[:8] != MAGIC:
            bad("truncated (shorter than its header)" if len(data) < 8 else "not a coilspring reduced-model file")
        version, records, length = struct.unpack_from("<IIQ", data, 8)
        if version != FORMAT_VERSION:
            bad(f"format version {version} (this reader reads version {FORMAT_VERSION})")
        if length > len(data) or len(data) - length != 28:
            bad("truncated or extended (length does not match)")
        (stored,) = struct.unpack_from("<I", data, 24 + length)
        if zlib.crc32(data[:24 + length]) & 0xFFFFFFFF != stored:
            bad("checksum mismatch: the file is corrupted")
        pos, end = 24, 24 + length
        mats, texts = {}, {}

        def take(k):
            nonlocal pos
            if pos + k > end:
                bad("truncated record")
            out = data[pos:pos + k]
            pos += k
            return out

        for _ in range(records):
            (ln,) = struct.unpack("<I", take(4))
            key = take(ln).decode()
            (kind,) = struct.unpack("<B", take(1))
            if kind == _MATRIX:
                rows, cols = struct.unpack("<QQ", take(16))
                mats[key] = np.frombuffer(take(8 * rows * cols), dtype="<f8").reshape((rows, cols), order="F").copy()
            elif kind == _TEXT:
                (ln,) = struct.unpack("<Q", take(8))
                texts[key] = take(ln).decode()
            else:
                bad(f"record {key!r} has unknown type {kind}")
        if pos != end:
            bad("bytes after the last record")
        try:
            nc = mats["contact_gap0"].shape[0]
            contacts = [(float(mats["contact_gap0"][j, 0]), mats["contact_a_free"][:, j].copy(),
                         mats["contact_a_prescribed"][:, j].copy(), float(mats["contact_stiffness"][j, 0]))
                        for j in range(nc)]
            split = lambda s: s.split("\n") if s else []
            ss = None
            if texts["kind"] == "fitted":
                ss = {"poles": _complex(mats["ss_poles"][:, 0], mats["ss_poles"][:, 1]), "input": mats["ss_input"],
                      "output": _complex(mats["ss_output_re"], mats["ss_output_im"])}
            return cls(state_space=ss, kind=texts["kind"], description=texts["description"], blocks={b: mats[b] for b in BLOCKS},
                       seat_dofs=split(texts["seat_dofs"]), contacts=contacts,
                       point_names=split(texts["point_names"]), stress=mats["stress"])
        except KeyError as e:
            bad(f"record {e.args[0]!r} is missing")

    @classmethod
    def read(cls, path) -> "ReducedModelFile":
        path = Path(path)
        if not path.is_file():
            raise InvalidParameterError(f"reduced-model file '{path}': cannot be opened (missing or unreadable)")
        return cls.from_bytes(path.read_bytes(), str(path))

    # ------------------------------------------------------------------ C++ side
    def to_core(self):
        from coilspring import _core
        from coilspring.dynamics import gap_contact, partitioned_system

        rm = _core.ReducedModel()
        rm.kind, rm.description = self.kind, self.description
        if self.kind == "fitted":  # no free DOFs: the C++ side checks this kind's own way
            rm.system = _core.PartitionedSystem()
            for name, block in self.blocks.items():
                setattr(rm.system, name, np.asarray(block, dtype=float))
            ss = _core.StateSpaceRealization()
            ss.poles, ss.input, ss.output = self.state_space["poles"], self.state_space["input"], self.state_space["output"]
            rm.state_space = ss
        else:
            rm.system = partitioned_system(**self.blocks)
        rm.contacts = [gap_contact(g, af, ap, k) for g, af, ap, k in self.contacts]
        rm.seat_dofs, rm.point_names = list(self.seat_dofs), list(self.point_names)
        rm.stress = self.stress
        return rm

    def element(self, rtol: float = 1e-10):
        """A C++ SpringElement on this model (coilspring._core.SpringElement)."""
        from coilspring import _core

        return _core.SpringElement(self.to_core(), rtol)


__all__ = ["ReducedModelFile", "SEAT_DOFS", "FORMAT_VERSION"]
