"""The spring as installed (issue 18): the rigid-tie and the contact-seat solid models side by
side, and how much each effect (preload, contact seats, ground ends) moves the static stiffness,
the first modes and |K_t|. `coilspring installed` and `coilspring report --installed`
(docs/solid.md, "Contact seats").

Four models of one spring on one mesh, each a step from the one before, so that each difference
is one effect:
  tied         the canonical model: end zones tied rigidly to the seats, unloaded;
  preloaded    the same, compressed to the installed deflection (geometric stiffness);
  contact      contact seats (rigid plates, sticking) instead of the ties, same deflection;
  ground       contact seats on the spring with ground ends (closed_ground), same deflection.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, List, Optional

import numpy as np

from coilspring.errors import InvalidParameterError

MODE_COUNT = 10
KT_FREQUENCIES = np.linspace(1.0, 200.0, 400)


@dataclass
class InstalledCase:
    name: str
    label: str
    static_stiffness: float        # tangent axial stiffness about the state [N/m]
    force: Optional[float]         # seat force of the preload [N] (None unloaded)
    frequencies: np.ndarray        # first MODE_COUNT constrained modes [Hz]
    labels: List[str]
    transfer: np.ndarray           # K_t at KT_FREQUENCIES [N/m], complex
    contacts: Optional[tuple] = None  # closed nodes per plate (contact seats)
    path: Optional[tuple] = None      # (deflections [m], forces [N]) at the preload's load steps
    # contact seats: per load step, whether the spring is seated (every closed node pressing)
    seated: Optional[np.ndarray] = None


def _case(name, label, spec, level, preload, seats, progress) -> InstalledCase:
    from coilspring.models import registry

    if progress:
        progress(0.0, f"installed: {label}")
    cache = {}  # the flexible model reduces this case's solid model
    solid = registry.build("solid", spec, level, cache=cache, preload=preload, seats=seats).model
    flex = registry.build("flexible", spec, level, cache=cache, preload=preload, seats=seats).model
    modes = registry.MODELS["solid"].modes(solid, MODE_COUNT, None)
    p = getattr(solid, "preload", None)
    return InstalledCase(name, label, registry.MODELS["solid"].static_stiffness(solid, None),
                         None if p is None else p["force"], np.asarray(modes.frequencies)[:MODE_COUNT],
                         list(modes.labels)[:MODE_COUNT],
                         np.asarray(registry.MODELS["flexible"].harmonic(flex, KT_FREQUENCIES, None).transfer),
                         None if p is None or "bottom_contact" not in p else
                         (len(p["bottom_contact"]), len(p["top_contact"])),
                         None if p is None else (np.asarray(p["path_displacement"]), np.asarray(p["path_force"])),
                         None if p is None or "path_seated" not in p else np.asarray(p["path_seated"], dtype=bool))


def installed_cases(spec, level: str = "coarse", preload="50mm", ground_arc: Optional[float] = None,
                    progress: Optional[Callable] = None) -> List[InstalledCase]:
    """The four models of the module docstring, built as the registry builds the solid and
    flexible models of mesh `level`. ground_arc [turns]: the flat of the ground ends (default:
    the largest the spec allows, SpringSpec.max_ground_arc)."""
    from coilspring.models import registry

    registry.check_mesh_level(level)
    if preload is None:
        raise InvalidParameterError("preload: the installed comparison needs a preload, e.g. '50mm'")
    if spec.ends != "closed":
        raise InvalidParameterError(f"spec.ends: the installed comparison starts from closed, unground ends; "
                                    f"got {spec.ends!r}")
    arc = ground_arc
    if arc is None:
        arc = dataclasses.replace(spec, ends="closed_ground", ground_arc=1e-3).max_ground_arc
    ground = dataclasses.replace(spec, ends="closed_ground", ground_arc=arc, name=f"{spec.name}-ground")
    return [
        _case("tied", "rigid ties, free", spec, level, None, "tied", progress),
        _case("preloaded", f"rigid ties, preload {preload}", spec, level, preload, "tied", progress),
        _case("contact", f"contact seats, preload {preload}", spec, level, preload, "contact", progress),
        _case("ground", f"contact seats, ground ends ({arc:.3g} turn), preload {preload}", ground, level, preload,
              "contact", progress),
    ]


#: Each effect: the case it moves from and the case it moves to.
EFFECTS = (("preload", "tied", "preloaded"), ("contact seats", "preloaded", "contact"),
           ("ground ends", "contact", "ground"))


#: Where the effects on |K_t| are read: quasi-static, and below every first mode of the cases.
KT_READ_HZ = (1.0, 30.0)


def effect_rows(cases: List[InstalledCase]):
    """(effect, change of k, change of each mode's frequency, change of |K_t| at each KT_READ_HZ)
    as relative changes."""
    by = {c.name: c for c in cases}
    at = [int(np.argmin(np.abs(KT_FREQUENCIES - f))) for f in KT_READ_HZ]
    rows = []
    for effect, a, b in EFFECTS:
        ca, cb = by[a], by[b]
        kt = [abs(cb.transfer[i]) / abs(ca.transfer[i]) - 1 for i in at]
        rows.append((effect, cb.static_stiffness / ca.static_stiffness - 1, cb.frequencies / ca.frequencies - 1, kt))
    return rows


def write_installed_section(page, cases: List[InstalledCase], out, write_csv) -> None:
    from coilspring.report import plots

    page.h(2, "The spring as installed: rigid ties and contact seats")
    page.p("Solid model on one mesh, four steps: the rigid ties of the canonical model, then the preload, "
           "then contact seats (rigid plates, sticking contact, docs/solid.md 'Contact seats'), then ground ends. "
           "Modes with both seats held about each state; K_t from the Craig-Bampton model of each.", "note")
    write_csv(out / "installed.csv", ["case", "stiffness_N_per_m", "force_N"] +
              [f"mode_{i + 1}_hz" for i in range(MODE_COUNT)],
              [(c.name, c.static_stiffness, c.force if c.force is not None else "", *c.frequencies) for c in cases])
    page.table(["", *[c.label for c in cases]],
               [["static stiffness [N/mm]", *[f"{c.static_stiffness * 1e-3:.1f}" for c in cases]],
                ["seat force [kN]", *["" if c.force is None else f"{c.force * 1e-3:.2f}" for c in cases]],
                ["closed nodes (bottom, top)", *["" if c.contacts is None else f"{c.contacts}" for c in cases]]]
               + [[f"mode {i + 1} [Hz]", *[f"{c.frequencies[i]:.2f} {c.labels[i]}" for c in cases]]
                  for i in range(MODE_COUNT)], "installed.csv")
    rows = effect_rows(cases)
    page.table(["effect", "static stiffness", *[f"mode {i + 1}" for i in range(MODE_COUNT)],
                *[f"|K_t| at {f:g} Hz" for f in KT_READ_HZ]],
               [[e, f"{dk:+.1%}", *[f"{x:+.1%}" for x in df], *[f"{x:+.1%}" for x in kt]] for e, dk, df, kt in rows])
    loaded = [c for c in cases if c.path is not None]
    if loaded:
        page.p("Force-deflection from the free height at the preload's load steps (the contact seats' "
               "end coils come down onto their plates progressively, docs/solid.md). 'not seated': the spring "
               "stood on one point of a plate there, whose second closed node pulled (no contact state; "
               "the value is not a result).", "note")
        steps = loaded[0].path[0]

        def point(c, i):
            if i >= len(c.path[1]):
                return ""
            seated = c.seated is None or bool(c.seated[i])
            return f"{c.path[1][i] * 1e-3:.2f} kN" + ("" if seated else " (not seated)")

        page.table(["deflection [mm]", *[c.label for c in loaded]],
                   [[f"{d * 1e3:.1f}", *[point(c, i) for c in loaded]] for i, d in enumerate(steps)])
    write_csv(out / "installed_transfer.csv", ["frequency_hz", *[f"abs_K_t_{c.name}_N_per_m" for c in cases]],
              zip(KT_FREQUENCIES, *[np.abs(c.transfer) for c in cases]))
    page.image(plots.installed_transfer_chart(cases, KT_FREQUENCIES), "|K_t| of the installed spring",
               "installed_transfer.csv")
