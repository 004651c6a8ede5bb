"""The study report: index.html in the study folder (the page builder and figure style of the
spring report), with sensitivities.csv and candidates.csv beside results.csv.

Sections: summary, variants that did not run (invalid with the validator's message, failed with
the reason), sensitivities of every output to every varied input (study/sensitivity.py), a
scatter matrix of the inputs and the main outputs with the candidates marked, and the limits
with the candidates that satisfy them.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from coilspring.report.html import Page
from coilspring.report.plots import plt, png
from coilspring.spec import atomic_path, atomic_write_bytes
from coilspring.study import sensitivity, table

#: Outputs shown in the scatter matrix per model (as many as exist), before the stress columns.
MATRIX_OUTPUTS = ("k_N_per_m", "f1_Hz", "kt_peak_Hz", "kt_peak_N_per_m")
MATRIX_MAX = 8


def _fmt(v, digits=4):
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _write_dicts(path: Path, rows, cols):
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:  # temp + rename (issue 20)
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c]) for c in cols])


def matrix_columns(rows, definition):
    inputs = [v.name for v in definition.variables if not v.categorical]
    outs = []
    for m in definition.models:
        outs += [f"{m}.{o}" for o in MATRIX_OUTPUTS]
    ok = [r for r in rows if r["status"] == "ok"]
    stress = [c for c in (ok[0] if ok else {}) if ".stress_static_MPa_per_mm." in c]
    fatigue = ["fatigue_damage_per_km"]  # the worst gauge's, when the study has ride settings
    cols = [c for c in inputs + fatigue + outs + stress[:1] if any(r.get(c) is not None for r in ok)]
    return cols[:MATRIX_MAX]


def scatter_matrix(rows, cols, chosen) -> bytes:
    """Every column against every other (histograms on the diagonal); candidates in red."""
    ok = [r for r in rows if r["status"] == "ok"]
    keys = {r["hash"] for r in chosen}
    n = len(cols)
    fig, axes = plt.subplots(n, n, figsize=(1.9 * n + 1, 1.9 * n + 1), squeeze=False)
    data = {c: np.array([np.nan if r.get(c) is None else r[c] for r in ok], dtype=float) for c in cols}
    mark = np.array([r["hash"] in keys for r in ok], dtype=bool)
    for i, cy in enumerate(cols):
        for j, cx in enumerate(cols):
            ax = axes[i, j]
            if i == j:
                finite = data[cx][np.isfinite(data[cx])]
                ax.hist(finite, bins=min(20, max(3, len(finite) // 2)), color="0.6")
            else:
                ax.plot(data[cx][~mark], data[cy][~mark], ".", ms=4, color="tab:blue")
                ax.plot(data[cx][mark], data[cy][mark], ".", ms=5, color="tab:red")
            ax.tick_params(labelsize=6)
            if i == n - 1:
                ax.set_xlabel(cx, fontsize=7)
            if j == 0:
                ax.set_ylabel(cy, fontsize=7)
    fig.suptitle("scatter matrix (red: candidates within the limits)", fontsize=9)
    return png(fig)


def write_study_report(definition, result) -> Path:
    out, rows = result.out, result.rows
    page = Page(f"coilspring study: {definition.name}")
    page.h(1, f"coilspring study '{definition.name}'")
    counts = {s: result.count(s) for s in ("ok", "invalid", "failed", "missing")}
    page.p(f"{len(rows)} variants ({definition.design}"
           + (f", {definition.samples} samples, seed {definition.seed}" if definition.samples else "")
           + f"): {counts['ok']} ran, {counts['invalid']} invalid, {counts['failed']} failed"
           + (f", {counts['missing']} not run yet" if counts["missing"] else "")
           + f". Models {', '.join(definition.models)} at mesh level '{definition.mesh}'"
           + (f", installed: preload {definition.preload}, {definition.seats} seats" if definition.preload else "")
           + "; analyses "
           f"{', '.join(definition.analyses)}; band {definition.band[0]:g}-{definition.band[1]:g} Hz. "
           f"This run computed {len(result.computed)} variants ({result.executor}) and found "
           f"{len(result.skipped)} done, in {result.seconds:.1f} s.", "note")
    page.table(["varied field", "levels / range"],
               [(v.name, ", ".join(_fmt(x) for x in v.values) if v.values is not None
                 else f"{_fmt(v.low)} .. {_fmt(v.high)}" + (f" ({v.count} levels)" if v.count else ""))
                for v in definition.variables])
    page.data_link("results.csv")
    if (out / "results.parquet").exists():
        page.data_link("results.parquet")
    secs = [r["seconds"] for r in rows if r["status"] == "ok" and r.get("seconds") is not None]
    if secs:
        page.p(f"Run time per variant: median {np.median(secs):.2f} s, max {max(secs):.2f} s (in its worker).", "note")

    page.h(2, "Variants that did not run")
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        names = [v.name for v in definition.variables]
        page.table(["variant", *names, "status", "reason"],
                   [(r["variant"], *[_fmt(r.get(n)) for n in names], r["status"], r.get("error") or "") for r in bad])
    else:
        page.p("Every variant ran.", "note")

    page.h(2, "Sensitivities")
    inputs = [v.name for v in definition.variables if not v.categorical]
    outputs = sensitivity.output_columns(rows, definition.models)
    sens = sensitivity.sensitivities(rows, inputs, outputs)
    _write_dicts(out / "sensitivities.csv", sens,
                 ["output", "input", "n", "elasticity", "src", "spearman", "r2_log", "r2_linear"])
    page.p("Elasticity: d ln(output) / d ln(input) from a joint log-log least-squares fit over the variants "
           "that ran (k ~ d^4 gives +4); SRC: standardised coefficient of the joint linear fit; rho: Spearman's "
           "rank correlation; r2: share of the output's variation the log fit explains "
           "(docs/study.md). Categorical inputs (ends) are left out.", "note")
    used = sorted({s["input"] for s in sens}, key=inputs.index)
    by = {(s["output"], s["input"]): s for s in sens}
    page.table(["output", *[f"{i}: elasticity / SRC / rho" for i in used], "r2 (log fit)"],
               [(o, *[" / ".join(_fmt(by[(o, i)][k], 3) for k in ("elasticity", "src", "spearman")) for i in used],
                 _fmt(by[(o, used[0])]["r2_log"], 4) if used else "") for o in outputs], "sensitivities.csv")

    page.h(2, "Limits and candidates")
    chosen = sensitivity.candidates(rows, definition.limits)
    cols = table.columns(rows)
    _write_dicts(out / "candidates.csv", chosen, cols)
    if definition.limits:
        page.p("Limits: " + "; ".join(l.text() for l in definition.limits) + ".", "note")
        page.p(f"{len(chosen)} of {counts['ok']} variants that ran satisfy every limit.", "note")
        show = [v.name for v in definition.variables] + [l.column for l in definition.limits]
        page.table(["variant", *show], [(r["variant"], *[_fmt(r.get(c)) for c in show]) for r in chosen],
                   "candidates.csv")
    else:
        page.p("No limits given: every variant that ran is a candidate.", "note")

    page.h(2, "Scatter matrix")
    mcols = matrix_columns(rows, definition)
    if counts["ok"] >= 2 and len(mcols) >= 2:
        page.image(scatter_matrix(rows, mcols, chosen if definition.limits else []), "scatter matrix")
    else:
        page.p("Too few variants ran for a scatter matrix.", "unavailable")
    path = out / "index.html"
    atomic_write_bytes(path, page.render().encode())  # written last: its presence means complete
    return path
