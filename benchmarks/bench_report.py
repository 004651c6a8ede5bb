"""Times the default report on the paper spring (the issue's target: under 3 minutes on this
2-core machine) and where the time goes: per model and verb, and the report's own overhead
(plots, files). Usage:

    OPENBLAS_NUM_THREADS=2 .venv/bin/python benchmarks/bench_report.py [--mesh default] [--models all]
"""
import argparse
import os
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "2")

import coilspring  # noqa: E402
from coilspring.models import registry as model_registry  # noqa: E402
from coilspring.report import build_report  # noqa: E402

TARGET_S = 180.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default="default", choices=model_registry.MESH_LEVELS)
    parser.add_argument("--models", default="all")
    parser.add_argument("--out", default=None, help="keep the report here (default: a temporary folder)")
    parser.add_argument("--convergence", action="store_true",
                        help="also compare each model's default level with its fine level (first 8 modes, static)")
    args = parser.parse_args()
    models = model_registry.parse_model_list(args.models)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = build_report(coilspring.presets.paper(), args.out or tmp, models=models, mesh=args.mesh, quiet=True)
        total = time.perf_counter() - start
    print(f"coilspring report, paper spring, mesh '{args.mesh}', OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    print(f"load average before: {load_before[0]:.2f} (1 min), after: {os.getloadavg()[0]:.2f}")
    print(f"{'model':<10} {'available':<10} {'seconds':>8}  per verb")
    verbs_total = 0.0
    for s in result.sections:
        t = sum(s.timings.values())
        verbs_total += t
        detail = ", ".join(f"{k} {v:.2f}" for k, v in s.timings.items())
        print(f"{s.name:<10} {str(s.available):<10} {t:>8.2f}  {detail}")
        for verb, message in s.problems.items():
            print(f"{'':<10} problem in {verb}: {message}")
    print(f"report total: {total:.1f} s; model verbs {verbs_total:.1f} s; report overhead (plots, files) "
          f"{total - verbs_total:.1f} s")
    print(f"ratio to the 3-minute target: {total / TARGET_S:.2f} ({'met' if total < TARGET_S else 'MISSED'})")
    missing = [s.name for s in result.sections if not s.available]
    if missing:
        print(f"not available: {', '.join(missing)}")
    if args.convergence:
        convergence([s for s in result.sections if s.available and s.name != "linear"])


def convergence(sections):
    """Default level against the fine level: the convergence the report states."""
    from coilspring.report.compute import MODE_COUNT, _first_modes

    print("\nconvergence of the default level (relative to the fine level)")
    print(f"{'model':<10} {'static':>10} {'max |df/f| first 8 modes':>26} {'fine build+modes s':>20}")
    for s in sections:
        start = time.perf_counter()
        fine = model_registry.build(s.name, coilspring.presets.paper(), "fine").model
        fine_modes = _first_modes(model_registry.MODELS[s.name].modes(fine, MODE_COUNT, None), 8)
        k_fine = fine.static_stiffness()
        seconds = time.perf_counter() - start
        dk = (s.static_stiffness - k_fine) / k_fine if s.static_stiffness else float("nan")
        n = min(8, len(fine_modes), len(s.modes) if s.modes is not None else 0)
        df = max(abs(a / b - 1) for a, b in zip(s.modes.frequencies[:n], fine_modes.frequencies[:n])) if n else float("nan")
        print(f"{s.name:<10} {dk:>+10.3%} {df:>26.3%} {seconds:>20.1f}")


if __name__ == "__main__":
    main()
