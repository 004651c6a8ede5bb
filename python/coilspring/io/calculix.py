"""CalculiX (ccx) decks from our solid mesh, for cross-checks and benchmarks.

The same nodes and C3D10 elements (our TET10 node order is CalculiX's), the same material, the
same seat node sets. Constrained modes: every seat node fixed (= the seats rigidly tied to fixed
masters). Static axial stiffness: bottom seat nodes fixed, top seat nodes moved by (0, 0, dz)
(= the guided rigid motion of the top master); k = sum of the top seat's reactions / dz.
Units: SI, as everywhere in coilspring.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from coilspring.errors import InvalidParameterError, SolverError


def ccx_executable() -> Optional[str]:
    return shutil.which("ccx")


def _write_mesh(f, model) -> None:
    nodes, elements = model.mesh.nodes, model.mesh.elements
    f.write("*NODE, NSET=NALL\n")
    ids = np.arange(1, len(nodes) + 1)
    np.savetxt(f, np.column_stack([ids, nodes]), fmt="%d, %.13g, %.13g, %.13g")  # ccx reads at most 20 characters per number
    f.write("*ELEMENT, TYPE=C3D10, ELSET=EALL\n")
    np.savetxt(f, np.column_stack([np.arange(1, len(elements) + 1), elements + 1]), fmt="%d", delimiter=", ")
    for name in ("bottom_seat", "top_seat"):
        f.write(f"*NSET, NSET={name.upper()}\n")
        s = model.mesh.node_sets[name] + 1
        for k in range(0, len(s), 12):
            f.write(", ".join(str(i) for i in s[k:k + 12]) + "\n")
    m = model.spec.material
    f.write("*MATERIAL, NAME=WIRE\n*ELASTIC\n%.13g, %.13g\n*DENSITY\n%.13g\n" %
            (m.youngs_modulus, m.poisson_ratio, m.density))
    f.write("*SOLID SECTION, ELSET=EALL, MATERIAL=WIRE\n")


def write_frequency_deck(path, model, n_modes: int = 8) -> None:
    """Deck for the first n_modes constrained modes (both seats fixed)."""
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise InvalidParameterError(f"n_modes: must be an integer >= 1, got {n_modes!r}")
    with open(path, "w") as f:
        _write_mesh(f, model)
        f.write("*BOUNDARY\nBOTTOM_SEAT, 1, 3\nTOP_SEAT, 1, 3\n")
        f.write(f"*STEP\n*FREQUENCY\n{int(n_modes)}\n*END STEP\n")


def write_static_deck(path, model, dz: float = 1e-3) -> None:
    """Deck for the static axial case: bottom seat fixed, top seat moved rigidly by dz."""
    with open(path, "w") as f:
        _write_mesh(f, model)
        f.write("*BOUNDARY\nBOTTOM_SEAT, 1, 3\nTOP_SEAT, 1, 2\n")
        f.write("*STEP\n*STATIC\n*BOUNDARY\nTOP_SEAT, 3, 3, %.13g\n" % dz)
        f.write("*NODE PRINT, NSET=TOP_SEAT, TOTALS=ONLY\nRF\n*END STEP\n")


def _run(deck: Path, threads: int) -> float:
    exe = ccx_executable()
    if exe is None:
        raise SolverError("ccx (CalculiX) not found on PATH; install the Debian package calculix-ccx")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads),
               CCX_NPROC_STIFFNESS=str(threads))
    t0 = time.perf_counter()
    r = subprocess.run([exe, "-i", deck.stem], cwd=deck.parent, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if r.returncode != 0 or "ERROR" in r.stdout:
        raise SolverError(f"ccx failed on {deck}: {r.stdout[-2000:]}{r.stderr[-1000:]}")
    return elapsed


def parse_frequencies(dat_text: str) -> np.ndarray:
    """Frequencies [cycles/time] from the eigenvalue table of a ccx .dat file. An unsymmetric
    stiffness (friction in contact) gives a complex table without the eigenvalue column (mode,
    real part in rad/time and in cycles/time, imaginary part); the frequency is then the real
    part's cycles/time."""
    block = dat_text.split("E I G E N V A L U E   O U T P U T", 1)
    if len(block) < 2:
        raise SolverError("no eigenvalue output in the ccx .dat file")
    freqs, column = [], 3
    for line in block[1].splitlines():
        parts = line.split()
        if not freqs and "MODE NO" in line:
            column = 3 if "EIGENVALUE" in line else 2
        if len(parts) >= 4 and re.fullmatch(r"\d+", parts[0]):
            freqs.append(float(parts[column]))
        elif freqs and not parts:
            break
        elif freqs and "P A R T I C I P A T I O N" in line:
            break
    return np.asarray(freqs)


def _first_frequencies(dat_text: str, n_modes: int) -> np.ndarray:
    """The first n_modes frequencies of a ccx .dat text; a SolverError when it has fewer."""
    f = parse_frequencies(dat_text)
    if len(f) < n_modes:
        raise SolverError(f"ccx returned {len(f)} frequencies, expected {n_modes}")
    return f[:n_modes]


def parse_total_reaction(dat_text: str) -> np.ndarray:
    """Total reaction force (3) of the printed node set from a ccx .dat file."""
    m = re.search(r"total force.*?\n\s*\n?\s*([-+0-9.Ee]+)\s+([-+0-9.Ee]+)\s+([-+0-9.Ee]+)", dat_text, re.S)
    if not m:
        raise SolverError("no total reaction force in the ccx .dat file")
    return np.array([float(m.group(k)) for k in (1, 2, 3)])


def run_frequencies(model, n_modes: int = 8, threads: int = 1, workdir=None) -> Dict[str, object]:
    """Runs ccx on our mesh: {'frequencies': Hz, 'seconds': wall time of ccx}."""
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        deck = Path(tmp) / "modes.inp"
        write_frequency_deck(deck, model, n_modes)
        seconds = _run(deck, threads)
        return {"frequencies": _first_frequencies((Path(tmp) / "modes.dat").read_text(), n_modes), "seconds": seconds}


def run_static_axial(model, dz: float = 1e-3, threads: int = 1, workdir=None) -> Dict[str, float]:
    """Runs ccx for the static axial case: {'stiffness': N/m, 'seconds': wall time of ccx}."""
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        deck = Path(tmp) / "static.inp"
        write_static_deck(deck, model, dz)
        seconds = _run(deck, threads)
        rf = parse_total_reaction((Path(tmp) / "static.dat").read_text())
    return {"stiffness": float(rf[2] / dz), "seconds": seconds}


def write_preload_frequency_deck(path, model, deflection: float, n_modes: int = 8, increments: int = 4) -> None:
    """Deck for the preloaded spring: a geometrically nonlinear static step (*STEP, NLGEOM)
    that moves the top seat nodes by (0, 0, -deflection) with the bottom seat fixed and the top
    seat guided, in `increments` equal increments, then a perturbation step (*STEP,
    PERTURBATION, *FREQUENCY) whose stiffness includes the stresses and displacements of that
    state; the seats stay held (both fixed for the constrained modes)."""
    if not (np.isfinite(deflection) and deflection > 0):
        raise InvalidParameterError(f"deflection: must be > 0 m, got {deflection!r}")
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise InvalidParameterError(f"n_modes: must be an integer >= 1, got {n_modes!r}")
    if isinstance(increments, bool) or not isinstance(increments, (int, np.integer)) or increments < 1:
        raise InvalidParameterError(f"increments: must be an integer >= 1, got {increments!r}")
    dt = 1.0 / int(increments)
    with open(path, "w") as f:
        _write_mesh(f, model)
        f.write("*BOUNDARY\nBOTTOM_SEAT, 1, 3\nTOP_SEAT, 1, 2\n")
        f.write("*STEP, NLGEOM, INC=1000\n*STATIC, DIRECT\n%.13g, 1.0\n" % dt)
        f.write("*BOUNDARY\nTOP_SEAT, 3, 3, %.13g\n" % (-float(deflection)))
        f.write("*NODE PRINT, NSET=TOP_SEAT, TOTALS=ONLY\nRF\n*END STEP\n")
        f.write(f"*STEP, PERTURBATION\n*FREQUENCY\n{int(n_modes)}\n*END STEP\n")


def parse_last_total_reaction(dat_text: str) -> np.ndarray:
    """The last total reaction force (3) printed in a ccx .dat file (the end of a step)."""
    found = re.findall(r"total force.*?\n\s*\n?\s*([-+0-9.Ee]+)\s+([-+0-9.Ee]+)\s+([-+0-9.Ee]+)", dat_text, re.S)
    if not found:
        raise SolverError("no total reaction force in the ccx .dat file")
    return np.array([float(x) for x in found[-1]])


def run_preload_frequencies(model, deflection: float, n_modes: int = 8, increments: int = 4, threads: int = 1,
                            workdir=None) -> Dict[str, object]:
    """Runs ccx on our mesh for the preloaded spring: {'force': compressive force on the top
    seat [N], 'frequencies': Hz of the preloaded constrained modes, 'seconds'}."""
    return _run_static_then_frequencies(
        lambda deck: write_preload_frequency_deck(deck, model, deflection, n_modes, increments), n_modes, threads,
        workdir)


def _run_deck(write_deck, threads: int, workdir):
    """Writes a deck with write_deck(path), runs ccx on it: (the .dat text, ccx's wall time)."""
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        deck = Path(tmp) / "deck.inp"
        write_deck(deck)
        seconds = _run(deck, threads)
        return (Path(tmp) / "deck.dat").read_text(), seconds


def _run_static_then_frequencies(write_deck, n_modes: int, threads: int, workdir) -> Dict[str, object]:
    """Writes a deck (a static step that prints a total reaction, then *FREQUENCY) with
    write_deck(path), runs it: {'force': minus the reaction's z [N], 'frequencies', 'seconds'}."""
    text, seconds = _run_deck(write_deck, threads, workdir)
    rf = parse_last_total_reaction(text.split("E I G E N V A L U E   O U T P U T", 1)[0])
    return {"force": float(-rf[2]), "frequencies": _first_frequencies(text, n_modes), "seconds": seconds}


def write_held_preload_deck(path, model, nodes, displacements, top_nodes, n_modes: int = 8,
                            increments: int = 4) -> None:
    """Deck for a preloaded state whose held nodes are given: a geometrically nonlinear static
    step (*STEP, NLGEOM) that moves each node of `nodes` (0-based) by its row of
    `displacements` (n x 3, every component held) in `increments` equal increments, then a
    perturbation step (*STEP, PERTURBATION, *FREQUENCY) with those nodes held. The total reaction
    of `top_nodes` is printed. This is the frozen contact state of contact seats (sticking: a
    closed node is held in all directions), so ccx solves the same discrete equations."""
    nodes = np.asarray(nodes, dtype=np.int64)
    displacements = np.asarray(displacements, dtype=float)
    if nodes.ndim != 1 or displacements.shape != (len(nodes), 3) or not np.all(np.isfinite(displacements)):
        raise InvalidParameterError("displacements: must be finite, one row (ux, uy, uz) per held node")
    if isinstance(increments, bool) or not isinstance(increments, (int, np.integer)) or increments < 1:
        raise InvalidParameterError(f"increments: must be an integer >= 1, got {increments!r}")
    with open(path, "w") as f:
        _write_mesh(f, model)
        f.write("*NSET, NSET=HELD_TOP\n" + "\n".join(str(int(i) + 1) for i in top_nodes) + "\n")
        f.write("*STEP, NLGEOM, INC=1000\n*STATIC, DIRECT\n%.13g, 1.0\n*BOUNDARY\n" % (1.0 / int(increments)))
        for i, u in zip(nodes, displacements):
            for c in range(3):
                f.write("%d, %d, %d, %.13g\n" % (i + 1, c + 1, c + 1, u[c]))
        f.write("*NODE PRINT, NSET=HELD_TOP, TOTALS=ONLY\nRF\n*END STEP\n")
        f.write(f"*STEP, PERTURBATION\n*FREQUENCY\n{int(n_modes)}\n*END STEP\n")


def run_held_preload_frequencies(model, nodes, displacements, top_nodes, n_modes: int = 8, increments: int = 4,
                                 threads: int = 1, workdir=None) -> Dict[str, object]:
    """Runs write_held_preload_deck's deck: {'force': compressive force on the top nodes [N],
    'frequencies': Hz, 'seconds'}."""
    return _run_static_then_frequencies(
        lambda deck: write_held_preload_deck(deck, model, nodes, displacements, top_nodes, n_modes, increments),
        n_modes, threads, workdir)


# --- contact seats: CalculiX's own unilateral gap elements (docs/validation.md, "Contact seats") ---

def seat_gap_candidates(model):
    """The contact seats' candidate nodes (0-based), as SeatContact picks them: every node within
    one wire diameter of a plate in the free state (bottom plate z = 0, top plate z = H0). Returns
    (nodes, plate: 0 bottom / 1 top, clearance: the free-state gap [m])."""
    z = model.mesh.nodes[:, 2]
    d, height = model.spec.wire_diameter, model.spec.free_height
    bottom, top = np.flatnonzero(z < d), np.flatnonzero((z >= d) & (height - z < d))
    nodes = np.concatenate([bottom, top])
    plate = np.concatenate([np.zeros(len(bottom), int), np.ones(len(top), int)])
    return nodes, plate, np.where(plate == 0, z[nodes], height - z[nodes])


def frictionless_pins(model):
    """The three in-plane restraints of frictionless seats (SeatContact): the x and y of the
    innermost node of the lower wire tip's face (the first station) and the y of its outermost
    node. Returns (pin_a, pin_b), 0-based."""
    theta = model.mesh.theta
    tip = np.flatnonzero(np.abs(theta - theta.min()) <= 1e-9 * (theta.max() - theta.min()))
    x = model.mesh.nodes[tip, 0]
    return int(tip[np.argmin(x)]), int(tip[np.argmax(x)])


def _write_gap_seats(f, model, stiffness: float, tension: float) -> None:
    """The plates: for each candidate node k a plate node (N + 1 + k, below or above it on its
    plate; node sets BOTTOM_PLATE and TOP_PLATE) and a GAPUNI element from it to the candidate,
    direction the plate's normal into the wire, clearance its free-state gap, so that
    d + n . (u_wire - u_plate) >= 0 is the node-to-plane condition of our seats. One plate node
    per gap: its reaction is that gap's force."""
    n_nodes, n_elements = len(model.mesh.nodes), len(model.mesh.elements)
    nodes, plate, clearance = seat_gap_candidates(model)
    ids = n_nodes + 1 + np.arange(len(nodes))
    xyz = model.mesh.nodes[nodes].copy()
    xyz[:, 2] = np.where(plate == 0, 0.0, model.spec.free_height)
    f.write("*NODE, NSET=PLATES\n")
    np.savetxt(f, np.column_stack([ids, xyz]), fmt="%d, %.13g, %.13g, %.13g")
    for name, side in (("BOTTOM_PLATE", 0), ("TOP_PLATE", 1)):
        f.write(f"*NSET, NSET={name}\n" + "\n".join(str(i) for i in ids[plate == side]) + "\n")
    f.write("*NSET, NSET=CANDIDATES\n" + "\n".join(str(i + 1) for i in nodes) + "\n")
    for k, (i, p, c) in enumerate(zip(nodes, plate, clearance)):
        e = n_elements + 1 + k  # one ELSET per element: each has its own clearance
        f.write("*ELEMENT, TYPE=GAPUNI, ELSET=G%d\n%d, %d, %d\n" % (e, e, ids[k], i + 1))
        f.write("*GAP, ELSET=G%d\n%.13g, 0, 0, %d, , %.13g, %.13g\n" % (e, c, 1 if p == 0 else -1, stiffness, tension))


def _check_contact_inputs(model, deflections, seating, numbers: dict, integers: dict, seating_required: bool = True):
    """Validates the inputs of the contact decks: (deflections as an array, seating as 0-based
    candidate nodes (None stays None: no seating, where not required), {candidate: plate})."""
    deflections = np.atleast_1d(np.asarray(deflections, dtype=float))
    if deflections.ndim != 1 or not np.all(np.isfinite(deflections)) or deflections[0] <= 0 or np.any(
            np.diff(deflections) <= 0):
        raise InvalidParameterError(f"deflections: must be increasing and > 0 m, got {deflections!r}")
    for name, value in numbers.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not (
                np.isfinite(value) and value > 0):
            raise InvalidParameterError(f"{name}: must be a finite number > 0, got {value!r}")
    for name, value in integers.items():
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise InvalidParameterError(f"{name}: must be an integer >= 1, got {value!r}")
    candidates, plate, _ = seat_gap_candidates(model)
    side = dict(zip(candidates.tolist(), plate.tolist()))
    if seating is None:
        if seating_required:
            raise InvalidParameterError("seating: frictionless plates need seating nodes (from the free state the "
                                        "spring leans over between them)")
        return deflections, None, side
    seating = np.asarray(seating, dtype=np.int64).reshape(-1)
    if len(seating) == 0 or any(int(i) not in side for i in seating):
        raise InvalidParameterError("seating: must be candidate nodes (within one wire diameter of a plate)")
    return deflections, seating, side


def _write_contact_steps(f, deflections, held: str, seat: Optional[str], prints: str, residual: float,
                         increments: int, n_modes: int) -> None:
    """The steps of the contact decks: seat (the `seat` boundary lines hold the seating nodes, the
    top plate moves to the first deflection), release (the contact alone holds the spring), one
    NLGEOM step per further deflection (the top plate's set TOP_PLATE moves down), then
    *FREQUENCY about the last state. `seat` None: no seating, the first load step goes from the
    free state to the first deflection with the contact alone. `held` are the boundary lines of
    every step; `prints` the output requests of each load step."""
    top = lambda delta: "TOP_PLATE, 3, 3, %.13g\n" % -delta
    n = int(increments)
    # ccx's residual criterion is 0.005 x the mean nodal force of all elements, which the
    # many open contacts bring down to 1e-4 N: the Newton iterations then go on past
    # convergence until a contact flips and they diverge. So the mean force is given: the
    # largest residual allowed is `residual` N.
    controls = "*CONTROLS, PARAMETERS=FIELD\n0.005, 0.01, , %.13g\n" % (float(residual) / 0.005)
    step = "*STEP, NLGEOM, INC=10000\n*STATIC%s\n" + controls
    f.write("*BOUNDARY\n" + held)
    # Automatic incrementation while seating: ccx cuts back where the contacts chatter.
    if seat is None:
        f.write(step % "\n0.05, 1.0, 1e-8, 0.25" + "*BOUNDARY\n" + top(deflections[0]) + prints + "*END STEP\n")
    else:
        f.write(step % "\n0.1, 1.0, 1e-8, 0.25" + "*BOUNDARY\n" + seat + top(deflections[0]) + "*END STEP\n")
        f.write(step % ", DIRECT\n1.0, 1.0" + "*BOUNDARY, OP=NEW\n" + held + top(deflections[0]) + prints
                + "*END STEP\n")
    for delta in deflections[1:]:  # automatic incrementation: near a contact change ccx cuts back
        f.write(step % ("\n%.13g, 1.0, 1e-6, %.13g" % (0.2 / n, 1.0 / n)) + "*BOUNDARY\n" + top(delta) + prints
                + "*END STEP\n")
    f.write(f"*STEP, PERTURBATION\n*FREQUENCY\n{int(n_modes)}\n*END STEP\n")


def _frictionless_pin_lines(model) -> str:
    pin_a, pin_b = frictionless_pins(model)
    return "%d, 1, 2\n%d, 2, 2\n" % (pin_a + 1, pin_b + 1)


def _seat_z_lines(model, seating, side, deflection: float) -> str:
    """Boundary lines that hold each seating node's z on its plate (the top plate at deflection)."""
    z, height = model.mesh.nodes[:, 2], model.spec.free_height
    return "".join("%d, 3, 3, %.13g\n" % (i + 1, (height - deflection if side[int(i)] else 0.0) - z[i])
                   for i in seating)


def write_gap_contact_deck(path, model, deflections, seating, n_modes: int = 8, stiffness: float = 1e13,
                           tension: float = 1e-3, residual: float = 0.5, increments: int = 4) -> None:
    """Deck for frictionless contact seats of a ground-end spring, the contact chosen by CalculiX:
    our mesh, a GAPUNI element (ccx's unilateral gap: a penalty spring of `stiffness` N/m with
    `tension` N at infinite clearance) from a plate node to every candidate node
    (seat_gap_candidates), the three in-plane restraints of our frictionless seats
    (frictionless_pins). Geometrically nonlinear static steps (*STEP, NLGEOM) move the top plate
    down to each of `deflections` [m] (increasing) in turn, in at least `increments` increments
    each, and print the plates' reactions; then *STEP, PERTURBATION, *FREQUENCY about the last
    state, the plates held.

    Seating: the pins and the nodes that touch a plate in the free state leave the unloaded
    spring a rigid motion (it leans over, away from the top plate, at no force), and ccx takes it
    from its first iteration. So a first step holds the `seating` nodes (0-based candidates, e.g.
    our contact state's closed nodes) on their plates, bilaterally, at the first deflection; the
    next step releases them there (the gaps alone hold the spring from then on)."""
    deflections, seating, side = _check_contact_inputs(
        model, deflections, seating, {"stiffness": stiffness, "tension": tension, "residual": residual},
        {"n_modes": n_modes, "increments": increments})
    held = "BOTTOM_PLATE, 1, 3\nTOP_PLATE, 1, 2\n" + _frictionless_pin_lines(model)
    with open(path, "w") as f:
        _write_mesh(f, model)
        _write_gap_seats(f, model, float(stiffness), float(tension))
        # a plate node's reaction: its gap's force
        _write_contact_steps(f, deflections, held, _seat_z_lines(model, seating, side, deflections[0]),
                             "*NODE PRINT, NSET=PLATES\nRF\n", residual, increments, n_modes)


def _write_rigid_plates(f, model, divisions: int) -> None:
    """The seats as CalculiX rigid bodies: per plate a 10 mm slab of divisions x divisions C3D8
    elements over the spring's footprint (plus 20 mm), a *RIGID BODY on a reference node (node
    sets BOTTOM_PLATE, TOP_PLATE: translations) and a rotation node (BOTTOM_ROT, TOP_ROT); the
    face towards the wire is the master surface BOTTOM_FACE / TOP_FACE. The candidates
    (seat_gap_candidates) of each plate are its slave node surface BOTTOM_SLAVE / TOP_SLAVE."""
    n_nodes, n_elements = len(model.mesh.nodes), len(model.mesh.elements)
    height = model.spec.free_height
    candidates, plate, _ = seat_gap_candidates(model)
    lo = model.mesh.nodes[:, :2].min(axis=0) - 0.02
    hi = model.mesh.nodes[:, :2].max(axis=0) + 0.02
    xs, ys = np.linspace(lo[0], hi[0], divisions + 1), np.linspace(lo[1], hi[1], divisions + 1)
    grid = (divisions + 1) ** 2
    node_id = lambda base, i, j, k: base + 1 + k * grid + j * (divisions + 1) + i
    for side, (name, z_face, z_back, face) in enumerate((("BOTTOM", 0.0, -0.01, "S2"),
                                                          ("TOP", height, height + 0.01, "S1"))):
        base = n_nodes + side * (2 * grid + 2)
        f.write(f"*NODE, NSET={name}_SLAB\n")
        for k, z in enumerate((min(z_face, z_back), max(z_face, z_back))):
            for j, y in enumerate(ys):
                for i, x in enumerate(xs):
                    f.write("%d, %.13g, %.13g, %.13g\n" % (node_id(base, i, j, k), x, y, z))
        ref, rot = base + 2 * grid + 1, base + 2 * grid + 2
        f.write(f"*NODE, NSET={name}_PLATE\n%d, 0, 0, %.13g\n*NODE, NSET={name}_ROT\n%d, 0, 0, %.13g\n"
                % (ref, z_face, rot, z_face))
        f.write(f"*ELEMENT, TYPE=C3D8, ELSET={name}_SLAB\n")
        first = n_elements + 1 + side * divisions ** 2
        for j in range(divisions):
            for i in range(divisions):
                quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
                ids = [node_id(base, a, b, k) for k in (0, 1) for a, b in quad]
                f.write("%d, %s\n" % (first + j * divisions + i, ", ".join(map(str, ids))))
        f.write(f"*SOLID SECTION, ELSET={name}_SLAB, MATERIAL=WIRE\n")
        f.write(f"*RIGID BODY, ELSET={name}_SLAB, REF NODE={ref}, ROT NODE={rot}\n")
        f.write(f"*SURFACE, NAME={name}_FACE\n{name}_SLAB, {face}\n")
        f.write(f"*NSET, NSET={name}_SLAVE\n" + "\n".join(str(i + 1) for i in candidates[plate == side]) + "\n")
        f.write(f"*SURFACE, NAME={name}_SLAVE_SURFACE, TYPE=NODE\n{name}_SLAVE\n")


def write_pair_contact_deck(path, model, deflections, seating, friction: str = "frictionless",
                            seating_displacements=None, n_modes: int = 8, penalty: float = 1e16,
                            tension: float = 1.0, clearance_ratio: float = 1.0, stick_slope: float = 1e15,
                            divisions: int = 4, residual: float = 0.5, increments: int = 4) -> None:
    """Deck for contact seats with CalculiX's own contact (*CONTACT PAIR, node to surface): the
    plates are rigid bodies of C3D8 slabs (_write_rigid_plates) whose faces are the masters, the
    candidate nodes the slaves; *SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR with slope
    `penalty` [N/m^3], `tension` [Pa] at large clearance and c0 = `clearance_ratio`; sticking adds
    *FRICTION with a large coefficient (10) and `stick_slope` [N/m^3]. Steps as in
    write_gap_contact_deck (seat with the `seating` nodes held, release, one NLGEOM step per
    deflection, *FREQUENCY), with the frictionless seats' three in-plane pins, or for sticking
    the seating nodes held in all directions at `seating_displacements` (k x 3 [m], ours at the
    first deflection). Sticking plates also seat the spring by themselves (friction keeps it
    from leaning over): `seating` None lets ccx go from the free state to the first deflection
    with its contact alone, choosing every contact itself. ccx gives a corner node of a quadratic
    face (almost) no contact area and makes a contact element only within c0 sqrt(area) of the
    master: the default c0 = 1e-3 leaves a tip corner node without one (it sinks tens of
    micrometres), hence c0 = 1 and a penalty large for that area."""
    if friction not in ("frictionless", "sticking"):
        raise InvalidParameterError(f"friction: must be 'frictionless' or 'sticking', got {friction!r}")
    deflections, seating, side = _check_contact_inputs(
        model, deflections, seating, {"penalty": penalty, "tension": tension, "clearance_ratio": clearance_ratio,
                                      "stick_slope": stick_slope, "residual": residual},
        {"n_modes": n_modes, "increments": increments, "divisions": divisions},
        seating_required=friction == "frictionless")
    held = "BOTTOM_PLATE, 1, 3\nBOTTOM_ROT, 1, 3\nTOP_PLATE, 1, 2\nTOP_ROT, 1, 3\n"
    if seating is None:
        seat = None
    elif friction == "frictionless":
        held += _frictionless_pin_lines(model)
        seat = _seat_z_lines(model, seating, side, deflections[0])
    else:
        u = np.asarray(seating_displacements, dtype=float) if seating_displacements is not None else None
        if u is None or u.shape != (len(seating), 3) or not np.all(np.isfinite(u)):
            raise InvalidParameterError("seating_displacements: sticking needs one finite row (ux, uy, uz) per "
                                        "seating node")
        seat = "".join("%d, %d, %d, %.13g\n" % (i + 1, c + 1, c + 1, u[k, c]) for k, i in enumerate(seating)
                       for c in range(3))
    with open(path, "w") as f:
        _write_mesh(f, model)
        _write_rigid_plates(f, model, int(divisions))
        f.write("*SURFACE INTERACTION, NAME=SEAT\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n"
                "%.13g, %.13g, %.13g\n" % (penalty, tension, clearance_ratio))
        if friction == "sticking":
            f.write("*FRICTION\n10, %.13g\n" % stick_slope)
        for name in ("BOTTOM", "TOP"):
            f.write(f"*CONTACT PAIR, INTERACTION=SEAT, TYPE=NODE TO SURFACE\n{name}_SLAVE_SURFACE, {name}_FACE\n")
        _write_contact_steps(f, deflections, held, seat,
                             "*NODE PRINT, NSET=TOP_PLATE\nRF\n*CONTACT PRINT\nCSTR\n",
                             residual, increments, n_modes)


def parse_node_table(dat_text: str, title: str, set_name: str) -> list:
    """Every `title` table (e.g. "displacements", "forces") printed for node set `set_name` in a
    ccx .dat text, in order: a list of (total time, {node (1-based): row})."""
    return _parse_tables(dat_text, r"^ %s \(.*?\) for set %s and time +(\S+)$" % (re.escape(title), re.escape(set_name)))


def parse_contact_stress(dat_text: str) -> list:
    """Every contact stress table (*CONTACT PRINT, CSTR) in a ccx .dat text, in order: a list of
    (total time, {slave node (1-based): (pressure, shear 1, shear 2) [Pa]})."""
    return _parse_tables(dat_text, r"^ contact stress \(slave node,press,tang1,tang2\) for all contact elements "
                                   r"and time +(\S+)$")


def _parse_tables(dat_text: str, header: str) -> list:
    """The tables whose header line matches `header` (its group 1: the total time): a list of
    (time, {first column: the row's other numbers})."""
    tables = []
    for m in re.compile(header, re.M).finditer(dat_text):
        rows = {}
        for line in dat_text[m.end():].splitlines()[1:]:
            parts = line.split()
            if not parts:
                if rows:
                    break
                continue
            if not re.fullmatch(r"\d+", parts[0]):
                break
            rows[int(parts[0])] = np.array([float(x) for x in parts[1:]])
        tables.append((float(m.group(1)), rows))
    return tables


def _at_step_ends(tables: list, steps: list, what: str) -> list:
    """The rows of (total time, rows) tables at the ends of the load steps `steps` (whole total
    times), in that order; a SolverError naming `what` when ccx did not print exactly those."""
    ends = {round(time): rows for time, rows in tables if abs(time - round(time)) < 1e-9}
    if sorted(ends) != steps:
        raise SolverError(f"ccx printed no {what} at the end of some load steps (total times {sorted(ends)}, "
                          f"expected {steps})")
    return [ends[k] for k in steps]


def run_pair_contact_frequencies(model, deflections, seating, friction: str = "frictionless",
                                 seating_displacements=None, n_modes: int = 8, threads: int = 1, workdir=None,
                                 **contact) -> Dict[str, object]:
    """Runs write_pair_contact_deck's deck (`contact`: its penalty, tension, clearance_ratio,
    stick_slope, divisions, residual, increments): {'force': the top plate's compressive force at
    each of `deflections` [N], 'pressure': each candidate's contact pressure there (k x n, in
    seat_gap_candidates' order; 0 where ccx made no contact element), 'candidates', 'plate',
    'frequencies': Hz about the last state, 'seconds'}."""
    first = 1 if seating is None else 2  # the total time at the end of the first load step
    text, seconds = _run_deck(lambda deck: write_pair_contact_deck(
        deck, model, deflections, seating, friction, seating_displacements, n_modes, **contact), threads, workdir)
    static = text.split("E I G E N V A L U E   O U T P U T", 1)[0]
    candidates, plate, _ = seat_gap_candidates(model)
    steps = list(range(first, len(np.atleast_1d(deflections)) + first))
    # TOP_PLATE is the reference node alone.
    force = [-next(iter(rows.values()))[2]
             for rows in _at_step_ends(parse_node_table(static, "forces", "TOP_PLATE"), steps, "plate reaction")]
    pressure = [[rows[i + 1][0] if i + 1 in rows else 0.0 for i in candidates]
                for rows in _at_step_ends(parse_contact_stress(static), steps, "contact stress")]
    return {"force": np.array(force), "pressure": np.array(pressure), "candidates": candidates, "plate": plate,
            "frequencies": _first_frequencies(text, n_modes), "seconds": seconds}


def run_gap_contact_frequencies(model, deflections, seating, n_modes: int = 8, stiffness: float = 1e13,
                                tension: float = 1e-3, residual: float = 0.5, increments: int = 4, threads: int = 1,
                                workdir=None) -> Dict[str, object]:
    """Runs write_gap_contact_deck's deck: {'force': the top plate's compressive force at each of
    `deflections` [N], 'gap_force': each candidate's compressive gap force there (k x n, in
    seat_gap_candidates' order), 'candidates', 'plate', 'frequencies': Hz about the last state,
    'seconds'}."""
    text, seconds = _run_deck(lambda deck: write_gap_contact_deck(
        deck, model, deflections, seating, n_modes, stiffness, tension, residual, increments), threads, workdir)
    static = text.split("E I G E N V A L U E   O U T P U T", 1)[0]
    candidates, plate, _ = seat_gap_candidates(model)
    plate_nodes = len(model.mesh.nodes) + 1 + np.arange(len(candidates))
    # The end of each load step: static step k + 2 ends at total time k + 2 (step 1 seats).
    ends = _at_step_ends(parse_node_table(static, "forces", "PLATES"),
                         list(range(2, len(np.atleast_1d(deflections)) + 2)), "plate reactions")
    # A plate node's reaction is its gap's force: up on the bottom plate, down on the top one.
    gap = np.array([[rows[i][2] for i in plate_nodes] for rows in ends]) * np.where(plate == 0, 1.0, -1.0)
    return {"force": gap[:, plate == 1].sum(axis=1), "gap_force": gap, "candidates": candidates,
            "plate": plate, "frequencies": _first_frequencies(text, n_modes), "seconds": seconds}
