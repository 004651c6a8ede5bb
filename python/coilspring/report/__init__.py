"""`coilspring report`: a folder with a self-contained index.html and the data behind every
plot and table as CSV/JSON. See docs/workbench.md for its contents.
"""
from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import List

import numpy as np

from coilspring.errors import InvalidParameterError, SolverError
from coilspring.models import registry
from coilspring.classical import FIGURE_ROWS, classical_figures, spec_rows
from coilspring.report import plots
from coilspring.report.compute import MODE_COUNT, ModelSection, SweepSettings, compute_section
from coilspring.report.html import Page
from coilspring.spec import atomic_path, atomic_write_bytes


@dataclass
class ReportResult:
    out_dir: Path
    sections: List[ModelSection]
    reference: str
    seconds: float
    files: List[str] = field(default_factory=list)


def write_csv(path: Path, header, rows):
    """Through a temporary file and a rename: a killed run never leaves half a table (issue 20)."""
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, (float, np.floating)) else v for v in row])


def _complex_columns(name, k):
    return {f"{name}_real": k.real, f"{name}_imag": k.imag, f"{name}_abs": np.abs(k),
            f"{name}_phase_deg": np.degrees(np.angle(k))}


def _columns_csv(path: Path, columns: dict):
    names = list(columns)
    write_csv(path, names, zip(*[np.asarray(columns[n]) for n in names]))


def build_report(spec, out_dir, models=registry.MODEL_NAMES, mesh: str = "default", quiet: bool = False,
                 sweep: SweepSettings = None, simulate: bool = True, preload=None,
                 installed: bool = False, seats: str = "tied") -> ReportResult:
    """installed: adds the installed-spring comparison (report/installed.py) at `preload`
    (default 50mm) on the solid model's mesh of the `mesh` level."""
    start = time.perf_counter()
    registry.check_mesh_level(mesh)
    sweep = sweep or SweepSettings()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = {}
    sections = [compute_section(name, spec, mesh, quiet, sweep, cache, vtu_dir=out, simulate=simulate,
                                preload=preload, seats=seats) for name in models]
    available = [s for s in sections if s.available]
    with_static = [s for s in available if s.static_stiffness is not None]
    reference = registry.reference_model([s.name for s in with_static]) if with_static else ""
    result = ReportResult(out, sections, reference, 0.0)
    page = Page(f"coilspring report: {spec.name}")
    _write_all(page, spec, sections, reference, mesh, sweep, out, result)
    if installed:
        from coilspring.report.installed import installed_cases, write_installed_section

        try:
            cases = installed_cases(spec, mesh, preload or "50mm")
        except (InvalidParameterError, SolverError) as err:
            # Like a model that cannot be built: said in the report, which goes on (a contact
            # preload that does not converge for a user's spring, docs/solid.md "Contact seats").
            page.h(2, "The spring as installed: rigid ties and contact seats")
            page.p(f"not available: {type(err).__name__}: {err}", "problem")
        else:
            write_installed_section(page, cases, out, write_csv)
    result.seconds = time.perf_counter() - start
    page.p(f"Report written in {result.seconds:.1f} s (mesh level '{mesh}').", "note")
    _summary(out, spec, sections, reference, mesh, result)
    atomic_write_bytes(out / "index.html", page.render().encode("utf-8"))  # last: its presence means complete
    result.files = sorted(p.name for p in out.iterdir())
    return result


def _write_all(page, spec, sections, reference, mesh, sweep, out, result):
    available = [s for s in sections if s.available]
    page.h(1, f"coilspring report: spring '{spec.name}'")
    page.p(f"Models: {', '.join(s.name for s in available) or 'none'} available"
           + (f"; not available: {', '.join(s.name for s in sections if not s.available)}."
              if any(not s.available for s in sections) else "."), "note")
    for s in sections:
        if not s.available:
            page.p(f"{s.label}: not available: {s.unavailable_reason}", "unavailable")

    # Spring definition and classical figures
    page.h(2, "Spring definition and classical figures")
    atomic_write_bytes(out / "spec.json", (json.dumps(spec.to_dict(), indent=2) + "\n").encode("utf-8"))
    page.table(["quantity", "value", "unit"], spec_rows(spec), "spec.json")
    figures = classical_figures(spec)
    rows = [(label, f"{getattr(figures, n) * scale:.4g}", unit) for n, label, scale, unit in FIGURE_ROWS]
    write_csv(out / "classical.csv", ["quantity", "value_si"], [(n, getattr(figures, n)) for n, *_ in FIGURE_ROWS])
    page.table(["classical figure", "value", "unit"], rows, "classical.csv")

    # Static stiffness
    page.h(2, "Static stiffness")
    with_static = [s for s in available if s.static_stiffness is not None]
    if with_static:
        k_ref = next(s.static_stiffness for s in with_static if s.name == reference)
        rows = [(s.label, s.static_stiffness, (s.static_stiffness - k_ref) / k_ref) for s in with_static]
        write_csv(out / "static_stiffness.csv", ["model", "stiffness_N_per_m", "difference_to_reference"],
                  [(s.name, k, d) for s, (_, k, d) in zip(with_static, rows)])
        page.table(["model", "k [N/mm]", f"difference to {reference}"],
                   [(l, f"{k * 1e-3:.2f}", f"{d:+.2%}") for l, k, d in rows], "static_stiffness.csv")
        names = {s.name for s in with_static}
        if names & {"solid", "flexible"} and names & {"beam", "wave"}:
            page.p(f"The solid and flexible models (3D elasticity) are expected to be "
                   f"{figures.rate_ratio_3d_to_rod - 1:.2%} stiffer than the beam and wave models (rod theory "
                   f"with straight-bar section constants) for this spring index: the curved-bar correction "
                   f"(classical figure rate_ratio_3d_to_rod; docs/validation.md).", "note")
    _problems(page, sections, "static_stiffness")

    # Modes
    page.h(2, f"Constrained modes (both seats fixed), first {MODE_COUNT}")
    with_modes = [s for s in available if s.modes is not None and len(s.modes) > 0]
    if with_modes:
        rows = [(s.name, i + 1, f, l, *_shares(s.modes, i), int(s.modes.mixed[i])) for s in with_modes
                for i, (f, l) in enumerate(zip(s.modes.frequencies, s.modes.labels))]
        write_csv(out / "modes.csv", ["model", "mode", "frequency_hz", "type", "expansion_share", "twist_share",
                                      "bending_share", "mixed"], rows)
        n = max(len(s.modes) for s in with_modes)
        table = [[i + 1] + [_mode_cell(s.modes, i) if i < len(s.modes) else "" for s in with_modes] for i in range(n)]
        page.table(["mode"] + [s.label for s in with_modes], table, "modes.csv")
        page.p("Type: the largest share of the kinetic energy of the turns' rigid-body motion (expansion = axial "
               "translation, twist = rotation about the axis, bending = lateral translation plus tilt), with that "
               "share in brackets; 'mixed' when it is below 60 % (docs/modes.md).", "note")
        page.image(plots.modes_chart(with_modes), "mode frequencies by type")
    no_modes = [s.label for s in available if s.modes is not None and len(s.modes) == 0]
    if no_modes:
        page.p(f"No internal modes: {', '.join(no_modes)}.", "note")
    _problems(page, sections, "modes")

    # Dynamic stiffness
    with_h = [s for s in available if s.harmonic is not None]
    for s in with_h:
        h = s.harmonic
        _columns_csv(out / f"dynamic_stiffness_{s.name}.csv",
                     {"frequency_hz": h.frequencies, **_complex_columns("K_p", np.asarray(h.point)),
                      **_complex_columns("K_t", np.asarray(h.transfer))})
    for which, title in (("transfer", "Transfer dynamic stiffness K_t = F_bottom / x_b"),
                         ("point", "Point dynamic stiffness K_p = F_top / x_b")):
        page.h(2, title)
        if with_h:
            page.p(f"Loss factor {spec.damping.loss_factor:g}; {plots_band()}.", "note")
            page.image(plots.stiffness_chart(with_h, which), title)
            for s in with_h:
                page.data_link(f"dynamic_stiffness_{s.name}.csv")
    _problems(page, sections, "harmonic")
    for s in available:
        if s.fit_error is not None:
            page.h(2, f"Fit error of the {s.label}")
            page.p(f"The {s.label} element ({getattr(s, 'settings', {})}) against the harmonic response it was fitted "
                   f"to (docs/multibody.md).", "note")
            _columns_csv(out / f"fit_error_{s.name}.csv", {"frequency_hz": s.fit_error["frequencies"],
                                                          "K_p_error": s.fit_error["point"],
                                                          "K_t_error": s.fit_error["transfer"]})
            page.image(plots.fit_error_chart(s.fit_error, s.fit_tolerance), f"fit error {s.name}",
                       f"fit_error_{s.name}.csv")

    # Sweep
    page.h(2, "Bottom reaction force under a sweep")
    page.p(f"Linear sweep {sweep.f_start:g}-{sweep.f_end:g} Hz over {sweep.duration:g} s, amplitude "
           f"{sweep.amplitude * 1e3:g} mm at the top seat, bottom seat fixed; the dots on the K_t plot are K_t "
           f"estimated from this sweep (coilspring.workbench.frf.spectral_ratio_stiffness).", "note")
    for s in available:
        r = s.sweep
        if r is None:
            continue
        _columns_csv(out / f"sweep_{s.name}.csv", {"t_s": r.t, "displacement_m": r.displacement,
                                                   "force_top_N": r.force_top, "force_bottom_N": r.force_bottom})
        f, amp = plots.force_spectrum(r.t, r.force_bottom)
        _columns_csv(out / f"sweep_spectrum_{s.name}.csv", {"frequency_hz": f, "force_bottom_amplitude_N_s": amp})
        page.image(plots.sweep_chart(s), f"sweep {s.name}", f"sweep_{s.name}.csv")
        page.data_link(f"sweep_spectrum_{s.name}.csv")
        if s.sweep_estimate is not None:
            e = s.sweep_estimate
            _columns_csv(out / f"sweep_stiffness_{s.name}.csv",
                         {"frequency_hz": e.frequencies, **_complex_columns("K_t", e.stiffness)})
            page.data_link(f"sweep_stiffness_{s.name}.csv")
    _notes(page, sections, "simulate")
    _problems(page, sections, "simulate")

    # Stress
    page.h(2, "Dynamic von Mises stress")
    with_stress = [s for s in available if s.stress]
    for s in with_stress:
        _columns_csv(out / f"stress_{s.name}.csv", {"frequency_hz": s.stress_frequencies,
                                                    **{f"von_mises_Pa_per_m {p}": v for p, v in s.stress.items()}})
    if with_stress:
        page.p("Amplitude of the von Mises stress over a cycle per unit top-seat displacement, at 1.2 coils "
               "from the lower end and at mid-height (points as defined by each model).", "note")
        page.image(plots.stress_chart(with_stress), "dynamic stress")
        for s in with_stress:
            page.data_link(f"stress_{s.name}.csv")
    else:
        page.p("No model with stress recovery is available.", "unavailable")

    # Mesh and mode shapes
    page.h(2, "Mesh and mode shapes")
    for s in available:
        if s.mesh is not None:
            page.image(plots.mesh_and_modes_chart(s), f"mesh {s.name}")
            if s.surface is not None and s.stress_clouds:
                page.p(f"{s.label}: von Mises stress on the wire surface per mm of top-seat motion (bottom seat "
                       f"fixed), gauges marked (the paper's three, inner side).", "note")
                page.image(plots.stress_cloud_chart(s), f"stress cloud {s.name}")
        elif (s.modes is not None and getattr(s.modes, "shapes", None) is not None and len(s.modes)
              and set(s.modes.labels) == {"expansion"}):  # axial-only models: shapes along the axis
            page.image(plots.axial_shapes_chart(s), f"mode shapes {s.name}")
        for f in s.vtu_files:
            page.p(f"{s.label}: ParaView file", "note")
            page.data_link(f)

    # Settings and timings
    page.h(2, "Model settings and run times")
    page.table(["model", "settings", "time per step [s]"],
               [(s.label, json.dumps(s.settings) if s.available else "not available",
                 ", ".join(f"{k} {v:.2f}" for k, v in s.timings.items())) for s in sections])
    _convergence_note(page, mesh)


def plots_band():
    from coilspring.report.compute import BAND_HZ

    return f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz, grid refined around each mode"


def _convergence_note(page, mesh):
    from coilspring.report.convergence import CONVERGENCE

    text = CONVERGENCE.get(mesh)
    if text:
        page.p(f"Mesh level '{mesh}': {text}", "note")


def _problems(page, sections, verb):
    for s in sections:
        if verb in s.problems:
            page.p(f"{s.label}: {verb} failed: {s.problems[verb]}", "problem")


def _notes(page, sections, verb):
    for s in sections:
        if s.available and verb in s.notes:
            page.p(f"{s.label}: {s.notes[verb]}", "unavailable")


def _jsonable(v):
    if isinstance(v, (np.floating, float)):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def _shares(modes, i):
    """Expansion, twist and bending shares of mode i ('' where the model reports none)."""
    if modes.energy_fractions is None:
        return ("", "", "")
    return tuple(round(float(x), 4) for x in np.asarray(modes.energy_fractions)[i])


def _mode_cell(modes, i) -> str:
    cell = f"{modes.frequencies[i]:.2f} {modes.labels[i]}"
    if modes.energy_fractions is not None:
        cell += f" ({float(np.max(np.asarray(modes.energy_fractions)[i])):.0%}{', mixed' if modes.mixed[i] else ''})"
    return cell


def _summary(out, spec, sections, reference, mesh, result):
    data = {
        "spring": spec.name, "mesh": mesh, "reference_model": reference, "seconds": result.seconds,
        "models": {
            s.name: {
                "available": s.available, "unavailable_reason": s.unavailable_reason, "settings": s.settings,
                "static_stiffness_N_per_m": s.static_stiffness,
                "modes": None if s.modes is None else [
                    {"frequency_hz": float(f), "type": l, "mixed": s.modes.mixed[i],
                     "shares": None if s.modes.energy_fractions is None else dict(
                         zip(("expansion", "twist", "bending"), map(float, np.asarray(s.modes.energy_fractions)[i])))}
                    for i, (f, l) in enumerate(zip(s.modes.frequencies, s.modes.labels))],
                "timings_s": s.timings, "problems": s.problems,
                "notes": {k: v for k, v in s.notes.items() if not k.startswith("traceback:")},
            } for s in sections
        },
    }
    atomic_write_bytes(out / "report.json", (json.dumps(data, indent=2, default=_jsonable) + "\n").encode("utf-8"))
