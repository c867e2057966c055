"""Benchmark: wall time of one five-phase shift (SC-74 at Table 3.1, Radau, rtol 1e-8)."""

from __future__ import annotations

import statistics
import time

from synchrofem.shift import from_catalog, simulate


def run() -> list[dict]:

    p = from_catalog("SC-74")
    simulate(p)  # warm-up (imports, caches)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        r = simulate(p)
        times.append(time.perf_counter() - t0)
    return [{"name": "shift model, one SC-74 shift (median of 5)",
             "value": statistics.median(times), "unit": "s", "goal": "<= 0.5 s",
             "command": "python -m synchrofem.bench shift",
             "nfev": r.solver["nfev"], "segments": r.solver["segments"]}]
