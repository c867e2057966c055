"""Run every benchmark module and print its figures (``python -m synchrofem.bench [NAME...]``)."""

from __future__ import annotations

import importlib
import pkgutil
import sys
import time

import synchrofem.bench as pkg
from synchrofem.store import atomic_write_json


def main(argv: list[str]) -> int:
    wanted = set(argv)
    rows = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_") or (wanted and info.name not in wanted):
            continue
        mod = importlib.import_module(f"synchrofem.bench.{info.name}")
        print(f"== bench {info.name}", flush=True)
        t0 = time.perf_counter()
        for r in mod.run():
            rows.append({"bench": info.name, **r})
            print(f"  {r['name']}: {r['value']:.4g} {r['unit']}  (goal {r.get('goal', '-')})"
                  f"  [{r.get('command', '')}]", flush=True)
        print(f"  ({time.perf_counter() - t0:.1f} s)")
    out = "results/bench.json" if not wanted else f"results/bench-{'-'.join(sorted(wanted))}.json"
    atomic_write_json(out, rows)
    print(f"figures saved to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
