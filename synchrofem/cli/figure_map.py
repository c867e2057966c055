"""``synchrofem figure-map``: collect every figure and table of thesis chapter 4 from the saved
results into one folder under the thesis's numbering and write docs/figures.md
(:mod:`synchrofem.report`). Missing results are listed as not yet computed, never an error;
exit 1 only when a drawing from saved files failed."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from synchrofem.cli import output_dir, output_file
from synchrofem.report import collect, figure_map
from synchrofem.store import to_json


def _run(args) -> int:
    out = args.out or str(Path(args.results) / "figures")
    done = collect.collect(args.results, out)
    if args.doc:
        figure_map.write(done, args.doc, root=args.results, out=out)
    if args.json:
        print(to_json([c.to_dict() for c in done], indent=2))
    else:
        counts = ", ".join(f"{k} {v}" for k, v in
                           sorted(Counter(c.status for c in done).items()))
        print(f"{len(done)} thesis items -> {out}/ ({counts})"
              + (f"; map written to {args.doc}" if args.doc else ""))
    errors = [e for c in done for e in c.errors]
    return 1 if errors else 0


def register(sub) -> None:
    p = sub.add_parser("figure-map", help="collect thesis figures/tables from saved results "
                       "into results/figures and write the figure map (docs/figures.md)")
    p.add_argument("--results", default="results", help="results root (default: results)")
    p.add_argument("--out", type=output_dir, help="folder of the collected items (default: "
                   "RESULTS/figures)")
    p.add_argument("--doc", type=output_file, help="write the Markdown figure map here "
                   "(make figures: docs/figures.md)")
    p.add_argument("--json", action="store_true", help="print every item as JSON")
    p.set_defaults(func=_run)
