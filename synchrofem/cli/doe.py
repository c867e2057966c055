"""``synchrofem doe design|run|analyze``: design tables, simulator sweeps, ANOVA."""

from __future__ import annotations

import sys
from pathlib import Path

from synchrofem.errors import InputError
from synchrofem.store import to_json


def _design(args) -> int:
    from synchrofem.doe.coding import factors_from_catalog
    from synchrofem.doe.designs import ccd_design

    facs = factors_from_catalog(args.study, sensitivity=args.sensitivity)
    d = ccd_design(facs, alpha=args.alpha, n_center=args.center, seed=args.seed,
                   fraction=None if args.full else "half", clip_axial=not args.no_clip)
    d.to_csv(args.out)
    print(f"{args.out}: {len(d)} runs, factors {[f.name for f in d.factors]}")
    return 0


def _run(args) -> int:
    from synchrofem.doe.runner import AnalyticModel, results_table, run_design
    from synchrofem.doe.table import read_table, write_table

    if args.model != "analytic":
        raise InputError("model", f"only 'analytic' is available today, got {args.model!r}")
    tab = read_table(args.design)
    names = list(tab)
    n = len(tab[names[0]]) if names else 0
    rows = [{k: (tab[k][i].item() if hasattr(tab[k][i], "item") else tab[k][i]) for k in names
             if k not in ("error", "Ts_s", "Cp_MPa", "ALLFD_J")} for i in range(n)]
    sim = AnalyticModel(args.study)
    store = Path(args.store) if args.store else Path(args.out).with_suffix(".store")
    res = run_design(rows, sim, store, engine=args.engine, workers=args.workers,
                     scheduler=args.scheduler, progress=not args.quiet)
    write_table(args.out, results_table(rows, res, ["Ts_s", "Cp_MPa", "ALLFD_J"]))
    failed = sum(1 for r in res if r.error)
    print(f"{args.out}: {len(res)} runs ({sum(r.cached for r in res)} from the store "
          f"{store}), {failed} failed")
    return 1 if failed else 0


def _analyze(args) -> int:
    from synchrofem.doe.analysis import analyze
    from synchrofem.doe.coding import factors_from_catalog
    from synchrofem.doe.table import read_table

    tab = read_table(args.table)
    factors = [f.strip() for f in args.factors.split(",") if f.strip()]
    specs = factors_from_catalog(args.study) if args.study else None
    cats = [c.strip() for c in (args.categorical or "").split(",") if c.strip()]
    a = analyze(tab, factors, args.response, transform=args.transform, model=args.model,
                center_replicates=args.center_replicates, categorical=cats, specs=specs,
                alpha=args.alpha)
    if args.report:
        from synchrofem.doe.report import write_report

        write_report(a, args.report)
    if args.json:
        print(to_json(a.to_dict()))
    else:
        from synchrofem.doe.report import anova_markdown, stats_markdown

        print(anova_markdown(a))
        print()
        print(stats_markdown(a))
        for note in a.notes:
            print(f"note: {note}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("doe", help="design of experiments, response surfaces, ANOVA")
    s = p.add_subparsers(dest="doe_command", metavar="ACTION")
    p.set_defaults(func=lambda a: (p.print_help(sys.stderr), 2)[1])

    d = s.add_parser("design", help="the thesis's central composite design as CSV")
    d.add_argument("--study", default="SC-74", help="synchronizer of the catalog (SC-74 ...)")
    d.add_argument("--sensitivity", action="store_true",
                   help="the cone-angle DOE of Table 3.10 (5 factors x 3 angle levels)")
    d.add_argument("--seed", type=int, default=None, help="seed of the randomized run order")
    d.add_argument("--alpha", default="practical",
                   help="axial distance: practical|rotatable|face|NUMBER (default practical)")
    d.add_argument("--center", type=int, default=1, help="centre points (default 1)")
    d.add_argument("--full", action="store_true", help="full instead of half factorial")
    d.add_argument("--no-clip", action="store_true", help="do not clip axial points to bounds")
    d.add_argument("--out", required=True, help="output CSV")
    d.set_defaults(func=_design)

    r = s.add_parser("run", help="evaluate a simulator over a design CSV (resumable)")
    r.add_argument("design", help="design CSV (from `doe design`)")
    r.add_argument("--model", default="analytic", help="simulator (analytic)")
    r.add_argument("--study", default="SC-74", help="synchronizer for the model")
    r.add_argument("--engine", default="processes", choices=["serial", "processes", "dask"])
    r.add_argument("--scheduler", default=None, help="dask scheduler tcp://HOST:PORT")
    r.add_argument("--workers", type=int, default=None, help="parallel workers")
    r.add_argument("--store", default=None, help="result store folder (default OUT.store/)")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.add_argument("--out", required=True, help="output CSV (design + responses)")
    r.set_defaults(func=_run)

    a = s.add_parser("analyze", help="response-surface ANOVA of one response")
    a.add_argument("table", help="CSV with factor and response columns")
    a.add_argument("--factors", required=True, help="comma-separated factor columns")
    a.add_argument("--response", required=True, help="response column")
    a.add_argument("--transform", default="none",
                   help="none|boxcox|ln|sqrt|inverse|inverse-sqrt|LAMBDA (default none)")
    a.add_argument("--model", default="auto",
                   help="auto|linear|2fi|quadratic|cubic|reduced-2fi|reduced-quadratic")
    a.add_argument("--center-replicates", type=int, default=None, metavar="N",
                   help="count the centre-point row as N identical runs in total")
    a.add_argument("--categorical", default=None, help="comma-separated categorical columns")
    a.add_argument("--study", default=None,
                   help="take the -1/+1 coding from this synchronizer's catalog factors")
    a.add_argument("--alpha", type=float, default=0.05, help="significance level")
    a.add_argument("--json", action="store_true", help="one JSON object on stdout")
    a.add_argument("--report", default=None, metavar="DIR",
                   help="write Markdown/CSV tables and every plot into DIR")
    a.set_defaults(func=_analyze)
