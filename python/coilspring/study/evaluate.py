"""One variant, computed where it runs (a local worker process, a Dask worker or in-process).

The task is plain data (the spring definition as a dict, model names, settings): C++ objects do
not pickle, so each worker builds its own models through coilspring.models.registry and
returns plain numbers. Columns (SI units unless the name says otherwise), per model M:

- ``M.k_N_per_m``: static stiffness;
- ``M.fN_Hz``, ``M.fN_label`` for N = 1..10: constrained modes and their movement types;
- ``M.kt_peak_Hz``, ``M.kt_peak_N_per_m``: the first peak of |K_t| in the band (see first_peak);
- ``M.stress_static_MPa_per_mm.P``, ``M.stress_kt_peak_MPa_per_mm.P``: von Mises stress amplitude
  per mm of top-seat displacement at the model's stress point P (the gauges), quasi-static
  (0 Hz) and at the first K_t peak; only models that recover stress (flexible);
- with ride settings, the fatigue damage per km and life in km at every gauge (study/ride.py).
"""
from __future__ import annotations

import os
import socket
import time
import traceback

import numpy as np

#: Environment variables a worker must see as 1 before numpy / the C++ core load.
#: OMP_THREAD_LIMIT caps every OpenMP team, also those that name their size: CHOLMOD's
#: supernodal factorisation (Debian's SuiteSparse 5) runs num_threads(4) teams whatever
#: OMP_NUM_THREADS says, and their spinning threads took CPU from the other worker (measured on
#: the loaded 2-core development machine, 6 flexible coarse variants in one process: CPU per
#: variant 0.65-0.67 s with the limit, 0.75-0.97 s without; the outputs are bit-identical).
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OMP_THREAD_LIMIT", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
MODE_COLUMNS = 10
#: A |K_t| maximum counts as a peak when it stands out this much (times k) from its surroundings,
#: so that weakly coupled modes' wiggles are not taken for the first resonance.
PEAK_PROMINENCE = 0.05
#: Relative frequency tolerance of the peak refinement (the final bracket's width).
PEAK_XTOL = 1e-7


#: Uniform step of the peak-search grid [Hz], and the points placed around every mode (in units
#: of the half-power width eta f_n) so that each lightly damped peak is bracketed on the grid.
GRID_STEP_HZ = 1.0
AROUND_MODE = (-2.0, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0)


def peak_grid(mode_frequencies, band, loss_factor) -> np.ndarray:
    """Where |K_t| is evaluated to find its first peak: a 1 Hz grid over the band plus nine
    points across each mode's half-power band (the peak of a hysteretically damped mode is at
    its natural frequency, and within its half-power band when other modes add to it)."""
    lo, hi = band
    pts = [np.arange(lo, hi + 1e-9, GRID_STEP_HZ), [hi]]
    eta = max(loss_factor, 1e-4)
    for f in np.asarray(mode_frequencies, dtype=float):
        if lo < f < hi:
            pts.append(f * (1.0 + eta * np.asarray(AROUND_MODE)))
    g = np.unique(np.concatenate(pts))
    return g[(g >= lo) & (g <= hi)]


def first_peak(freqs, kt_abs, k, kt_of):
    """The first |K_t| peak: the lowest local maximum on the grid with a prominence of at least
    PEAK_PROMINENCE * k, refined by a golden-section search between its grid neighbours
    (|K_t(f)| evaluated by ``kt_of``). Returns (frequency, |K_t|) or (None, None)."""
    from coilspring.study.peaks import first_prominent_peak, maximise_bracketed

    i = first_prominent_peak(kt_abs, PEAK_PROMINENCE * abs(k))
    if i is None:
        return None, None
    f, h = maximise_bracketed(kt_of, float(freqs[i - 1]), float(freqs[i + 1]), PEAK_XTOL * float(freqs[i]))
    return (float(f), float(h)) if h >= kt_abs[i] else (float(freqs[i]), float(kt_abs[i]))


def os_threads():
    """The number of OS threads of this process (Linux), None where unknown: a local worker
    should have one after a variant (no BLAS or OpenMP pool)."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return None


def warm_up() -> None:
    """Imports what evaluate_variant uses (the models), once per worker."""
    from coilspring.models import registry  # noqa: F401
    from coilspring.study import peaks  # noqa: F401


def _model_outputs(name, spec, task, cache, out, timings):
    from coilspring.models import registry

    entry = registry.MODELS[name]
    analyses = task["analyses"]
    t = time.perf_counter()
    model = registry.build(name, spec, task["mesh"], cache=cache, preload=task.get("preload"),
                           seats=task.get("seats", "tied")).model
    timings[f"{name}.build"] = time.perf_counter() - t
    k = None
    if "stiffness" in analyses or "kt_peak" in analyses:
        k = float(entry.static_stiffness(model, None))
        if "stiffness" in analyses:
            out[f"{name}.k_N_per_m"] = k
    modes = None
    if "modes" in analyses or "kt_peak" in analyses:
        t = time.perf_counter()
        modes = entry.modes(model, MODE_COLUMNS, None)
        timings[f"{name}.modes"] = time.perf_counter() - t
        if "modes" in analyses:
            for j in range(MODE_COLUMNS):
                has = j < len(modes)
                out[f"{name}.f{j + 1}_Hz"] = float(modes.frequencies[j]) if has else None
                out[f"{name}.f{j + 1}_label"] = str(modes.labels[j]) if has else None
    if "kt_peak" not in analyses:
        return
    if entry.harmonic is None:
        out[f"{name}.kt_peak_Hz"] = out[f"{name}.kt_peak_N_per_m"] = None
        return
    t = time.perf_counter()
    lo, hi = task["band"]
    grid = peak_grid(modes.frequencies, (lo, hi), spec.damping.loss_factor)
    h = entry.harmonic(model, grid, None)
    kt_of = lambda f: float(np.abs(entry.harmonic(model, np.array([f]), None).transfer[0]))
    f_peak, h_peak = first_peak(grid, np.abs(np.asarray(h.transfer)), k, kt_of)
    out[f"{name}.kt_peak_Hz"], out[f"{name}.kt_peak_N_per_m"] = f_peak, h_peak
    if "stress" in analyses and "von_mises" in (h.stress or {}):
        points = list(getattr(model, "point_names", None) or [])
        at = [0.0] + ([f_peak] if f_peak is not None else [])
        vm = np.atleast_2d(np.asarray(entry.harmonic(model, np.array(at), None).stress["von_mises"]))
        names = points if len(points) == vm.shape[0] else [f"point{i + 1}" for i in range(vm.shape[0])]
        for p, row in zip(names, vm):
            out[f"{name}.stress_static_MPa_per_mm.{p}"] = float(row[0]) * 1e-9  # Pa/m -> MPa/mm
            out[f"{name}.stress_kt_peak_MPa_per_mm.{p}"] = float(row[1]) * 1e-9 if f_peak is not None else None
    timings[f"{name}.kt_peak"] = time.perf_counter() - t


def evaluate_variant(task: dict) -> dict:
    """Computes one variant; never raises for a model failure (the record says what failed)."""
    from coilspring.spec import SpringSpec

    start, cpu_start = time.perf_counter(), time.process_time()
    record = {"hash": task["hash"], "status": "ok", "error": None, "outputs": {}, "timings": {},
              "worker": {"pid": os.getpid(), "host": socket.gethostname(),
                         "env": {v: os.environ.get(v) for v in THREAD_VARIABLES}}}
    stage = "spec"
    try:
        spec = SpringSpec.from_dict(task["spec"])
        cache = {}
        for name in task["models"]:
            stage = name
            _model_outputs(name, spec, task, cache, record["outputs"], record["timings"])
        if task.get("ride") is not None:
            from coilspring.study.ride import damage_columns

            stage = "ride"
            t = time.perf_counter()
            record["outputs"].update(damage_columns(spec, task["ride"]))
            record["timings"]["ride"] = time.perf_counter() - t
    except Exception as err:  # recorded, so that the study goes on (a worker death is the runner's job)
        record["status"] = "failed"
        record["error"] = f"{stage}: {type(err).__name__}: {err}"
        record["traceback"] = traceback.format_exc(limit=4)
    record["seconds"] = time.perf_counter() - start
    record["cpu_seconds"] = time.process_time() - cpu_start  # all threads of the worker: its true cost
    record["worker"]["threads"] = os_threads()
    return record
