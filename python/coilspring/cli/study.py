"""`coilspring study [STUDY.toml] --out DIR`: a design study over many variants of a spring
(docs/study.md). Registered in cli/__init__.py by add_parser(sub)."""
from __future__ import annotations

import sys

from coilspring.errors import InvalidParameterError
from coilspring.models.registry import MESH_LEVELS

DESIGN_CHOICES = ("full-factorial", "latin-hypercube", "sobol")


def add_parser(sub):
    p = sub.add_parser("study", help="design study: many variants of a spring, on local processes or a Dask cluster",
                       description="Runs every variant of a study (base spring, varied fields, design, models), "
                                   "one result file per variant; a rerun skips what is done. Writes results.csv "
                                   "(+ .parquet with pyarrow) and index.html with sensitivities and candidates.")
    p.add_argument("study", nargs="?", default=None,
                   help="study definition .toml (docs/study.md); without it, --base and --vary define the study")
    p.add_argument("--out", default=None, help="output folder (default: study-<name>)")
    p.add_argument("--vary", action="append", default=[], metavar="FIELD=MIN:MAX:COUNT|V1,V2,...",
                   help="a varied field (repeatable; adds to or replaces the file's [vary]), e.g. "
                        "wire_diameter=0.038:0.042:5, ends=closed,open; MIN:MAX for latin-hypercube/sobol")
    p.add_argument("--base", default=None, help="base spring without a study file: preset or .toml/.json (default: paper)")
    p.add_argument("--design", default=None, choices=DESIGN_CHOICES, help="design (default: full-factorial)")
    p.add_argument("--samples", type=int, default=None, help="number of variants of a latin-hypercube/sobol design")
    p.add_argument("--seed", type=int, default=None, help="seed of a latin-hypercube/sobol design (default: 0)")
    p.add_argument("--models", default=None, help="comma list of models (default: chain,wave)")
    p.add_argument("--mesh", default=None, choices=MESH_LEVELS, help="mesh level of every model (default: coarse)")
    p.add_argument("--preload", default=None, metavar="50mm|40kN",
                   help="the spring as installed: every model that has a preload computes it preloaded (default: unloaded)")
    p.add_argument("--seats", default=None, choices=("tied", "contact"),
                   help="the solid and flexible models' seats (contact needs --preload; default: tied)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: the CPUs available; 0 = run in this process)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:8786",
                   help="run on this Dask scheduler instead of local processes (needs dask.distributed)")
    p.add_argument("--retries", type=int, default=1,
                   help="local runs: how often a variant whose worker died is tried again (default: 1)")
    p.add_argument("--no-report", action="store_true", help="write the table only")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=study)
    return p


def _definition(args):
    from coilspring.cli.commands import resolve_spec
    from coilspring.study.definition import load_study, make_definition, parse_vary

    variables = [parse_vary(text) for text in args.vary]
    models = None if args.models is None else tuple(m.strip() for m in args.models.split(",") if m.strip())
    overrides = dict(design=args.design, samples=args.samples, seed=args.seed, models=models, mesh=args.mesh,
                     preload=args.preload, seats=args.seats)
    if args.study is not None:
        if args.base is not None:
            raise InvalidParameterError("--base: the study file's [base] gives the base spring; drop --base")
        return load_study(args.study, variables, **overrides)
    if not variables:
        raise InvalidParameterError("study: give a STUDY.toml or at least one --vary FIELD=MIN:MAX:COUNT")
    base = resolve_spec(args.base)
    return make_definition(base.to_dict(), variables, name=f"{base.name}-study",
                           **{k: v for k, v in overrides.items() if v is not None})


def study(args) -> int:
    from coilspring.study.runner import run_study

    if args.retries < 0:
        raise InvalidParameterError(f"--retries: must be >= 0, got {args.retries}")
    definition = _definition(args)
    out = args.out or f"study-{definition.name}"
    try:
        result = run_study(definition, out, workers=args.workers, scheduler=args.scheduler, quiet=args.quiet,
                           report=not args.no_report, max_attempts=1 + args.retries)
    except KeyboardInterrupt:
        print(f"\ncoilspring study: interrupted; the finished variants are kept in {out}/variants, "
              "run the same command again to go on", file=sys.stderr)
        return 130
    print(f"study '{definition.name}': {len(result.rows)} variants, {result.count('ok')} ok, "
          f"{result.count('invalid')} invalid, {result.count('failed')} failed; computed {len(result.computed)}, "
          f"{len(result.skipped)} already done ({result.executor}, {result.seconds:.1f} s)")
    print(f"written: {result.out / 'results.csv'}" + ("" if args.no_report else f", {result.out / 'index.html'}"))
    return 0 if result.count("failed") == 0 else 1
