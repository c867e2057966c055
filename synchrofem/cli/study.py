"""``synchrofem study FILE`` and ``synchrofem figures``."""

from __future__ import annotations

from synchrofem.store import to_json
from synchrofem.studies import make_figures, run_study


def _study(args) -> int:

    summary = run_study(args.file, results_root=args.results, progress=not args.quiet)
    print(to_json(summary, indent=2))
    return 0


def _figures(args) -> int:

    for path in make_figures(args.results):
        print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser("study", help="run a study definition (studies/*.toml)")
    p.add_argument("file", help="path to the study TOML")
    p.add_argument("--results", default="results", help="results root (default: results)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=_study)

    f = sub.add_parser("figures", help="draw every figure from saved results (no recomputation)")
    f.add_argument("--results", default="results", help="results root (default: results)")
    f.set_defaults(func=_figures)
