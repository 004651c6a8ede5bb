"""`coilspring installed`: the spring as installed, rigid ties against contact seats, and what
each effect (preload, contact seats, ground ends) moves (issue 18; report/installed.py)."""
from __future__ import annotations

from coilspring.models import registry


def add_parser(sub, spec_argument, quiet_argument):
    p = sub.add_parser("installed", help="the installed spring: rigid ties vs contact seats, preload and ground ends")
    spec_argument(p)
    p.add_argument("--mesh", default="default", choices=registry.MESH_LEVELS,
                   help="mesh level of the solid models (default: default, about 4 minutes on 2 cores; "
                        "coarse: about 30 s, frequencies 2 %% high; docs/solid.md 'Contact seats')")
    p.add_argument("--preload", default="50mm", metavar="DEFLECTION|FORCE",
                   help="installed compression, e.g. 50mm or 40kN (default: 50mm)")
    p.add_argument("--ground-arc", type=float, default=None,
                   help="flat of the ground ends from each wire tip [turns] (default: the largest the spring allows)")
    p.add_argument("--out", default=None, help="output folder (default: coilspring-installed-<spring>)")
    quiet_argument(p)
    p.set_defaults(func=installed)


def installed(args) -> int:
    from coilspring.cli.commands import check_out_dir, resolve_spec
    from coilspring.cli.progressbar import step
    from coilspring.models.preload import parse_preload
    from coilspring.report import write_csv
    from coilspring.report.html import Page
    from coilspring.report.installed import KT_READ_HZ, effect_rows, installed_cases, write_installed_section
    from coilspring.spec import atomic_write_bytes, path_safe_name

    spec = resolve_spec(args.spec)
    parse_preload(args.preload)
    out = check_out_dir("--out", args.out or f"coilspring-installed-{path_safe_name(spec.name)}")
    with step("installed spring", enabled=not args.quiet) as bar:
        cases = installed_cases(spec, args.mesh, args.preload, args.ground_arc, progress=bar)
    out.mkdir(parents=True, exist_ok=True)
    page = Page(f"coilspring: {spec.name} as installed")
    write_installed_section(page, cases, out, write_csv)
    atomic_write_bytes(out / "index.html", page.render().encode("utf-8"))
    print(f"{'case':<58} {'k [N/mm]':>9}  first modes [Hz]")
    for c in cases:
        print(f"{c.label:<58} {c.static_stiffness * 1e-3:9.1f}  " + " ".join(f"{f:.1f}" for f in c.frequencies[:5]))
    for effect, dk, df, kt in effect_rows(cases):
        print(f"{effect:<14} k {dk:+.1%}, modes 1-5 " + " ".join(f"{x:+.1%}" for x in df[:5])
              + ", |K_t| " + ", ".join(f"{x:+.1%} at {f:g} Hz" for x, f in zip(kt, KT_READ_HZ)))
    print(f"written: {out}/index.html")
    return 0


__all__ = ["add_parser", "installed"]
