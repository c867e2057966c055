"""Friction-scatter Monte Carlo throughput (goal: 1e6 samples through the vectorized
analytical model in about a second) and the report build time from saved results."""

from __future__ import annotations

import time

from synchrofem.montecarlo import MonteCarloSpec, run_analytic


def run() -> list[dict]:
    spec = MonteCarloSpec("SC-74", samples=1_000_000, seed=0)
    run_analytic(MonteCarloSpec("SC-74", samples=1000))      # warm caches (catalog load)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        r = run_analytic(spec)
        r.summary()                          # percentiles, probabilities, intervals
        best = min(best, time.perf_counter() - t0)
    cmd = ("python -m synchrofem.bench montecarlo  (synchrofem monte-carlo --synchronizer "
           "SC-74 --samples 1000000)")
    return [{"name": "monte-carlo, 1e6 samples of mu through evaluate() + statistics",
             "value": best, "unit": "s", "goal": "about 1 s", "command": cmd},
            {"name": "monte-carlo throughput", "value": spec.samples / best,
             "unit": "samples/s", "goal": ">= 1e6", "command": cmd}]
