"""Run a simulator over a design: in parallel processes or on a Dask cluster, every run stored
atomically in a :class:`~synchrofem.store.ResultStore` keyed by
``params_hash((inputs, model name, model version))``.

* a rerun after an interruption recomputes nothing that finished;
* a failed run (the simulator raised an ``Exception``) is stored with its error and does not
  stop the others; it is not retried unless ``retry_failed``;
* KeyboardInterrupt / SystemExit / a kill stop the sweep; what finished is kept.

A *simulator* is any picklable callable ``factors: dict -> responses: dict`` with optional
attributes ``name`` and ``version`` (these enter the key).
"""

from __future__ import annotations

import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synchrofem.errors import InputError
from synchrofem.progress import Progress
from synchrofem.store import ResultStore, params_hash

ENGINES = ("serial", "processes", "dask")


def run_key(inputs: dict, model_name: str, model_version: str) -> str:
    return params_hash((inputs, model_name, model_version))


def _evaluate(simulator, inputs: dict) -> dict:
    """Run one case; an Exception becomes a recorded error."""
    try:
        out = simulator(dict(inputs))
        return {"outputs": {k: float(v) for k, v in dict(out).items()}, "error": None}
    except Exception as exc:  # noqa: BLE001 - every model failure is recorded, not raised
        return {"outputs": None, "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(limit=5)}


@dataclass(frozen=True)
class RunResult:
    inputs: dict
    outputs: dict | None
    error: str | None
    key: str
    cached: bool


def _record(store, key, inputs, name, version, res):
    store.put(key, {"inputs": inputs, "model": name, "model_version": version, **res})


def run_design(rows: list[dict], simulator, store: ResultStore | str | Path,
               engine: str = "processes", workers: int | None = None,
               scheduler: str | None = None, progress: bool = True,
               retry_failed: bool = False, label: str = "doe runs") -> list[RunResult]:
    """Evaluate ``simulator`` on every row (factor name -> value; ``std``/``run`` keys are
    bookkeeping and not passed on). Returns one :class:`RunResult` per row, in order."""
    if engine not in ENGINES:
        raise InputError("engine", f"must be one of {ENGINES}, got {engine!r}")
    store = store if isinstance(store, ResultStore) else ResultStore(store)
    name = getattr(simulator, "name", getattr(simulator, "__name__", type(simulator).__name__))
    version = str(getattr(simulator, "version", "0"))
    inputs = [{k: v for k, v in r.items() if k not in ("std", "run")} for r in rows]
    keys = [run_key(x, name, version) for x in inputs]
    results: dict[str, dict] = {}
    todo = []
    for k, x in zip(keys, inputs):
        got = store.get(k)
        if got is not None and (got.get("error") is None or not retry_failed):
            results[k] = got
        elif k not in [t[0] for t in todo]:
            todo.append((k, x))
    bar = Progress(len(set(keys)), label) if progress else None
    if bar:
        bar.advance(len(results), note="cached")

    def done(k, x, res):
        _record(store, k, x, name, version, res)
        results[k] = res
        if bar:
            bar.advance(1, note="failed" if res["error"] else "")

    if todo:
        if engine == "serial" or (engine == "processes" and workers == 1):
            for k, x in todo:
                done(k, x, _evaluate(simulator, x))
        elif engine == "processes":
            with ProcessPoolExecutor(max_workers=workers) as ex:
                futs = {ex.submit(_evaluate, simulator, x): (k, x) for k, x in todo}
                pending = set(futs)
                try:
                    while pending:
                        fin, pending = wait(pending, return_when=FIRST_COMPLETED)
                        for f in fin:
                            k, x = futs[f]
                            done(k, x, f.result())
                except BaseException:
                    for f in pending:
                        f.cancel()
                    raise
        else:
            _run_dask(todo, simulator, scheduler, workers, done)
    cached_keys = {k for k in keys} - {t[0] for t in todo}
    out = []
    for k, x in zip(keys, inputs):
        r = results[k]
        out.append(RunResult(x, r.get("outputs"), r.get("error"), k, k in cached_keys))
    return out


def _run_dask(todo, simulator, scheduler, workers, done):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover
        raise InputError("engine", "dask is not installed (pip install 'dask[distributed]')")
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        futs = {client.submit(_evaluate, simulator, x, pure=False): (k, x) for k, x in todo}
        for f in as_completed(list(futs)):
            k, x = futs[f]
            done(k, x, f.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def results_table(rows: list[dict], results: list[RunResult], responses=None) -> dict:
    """Design rows + responses as columns (NaN for failed runs, plus an ``error`` column)."""
    responses = list(responses or sorted({k for r in results if r.outputs for k in r.outputs}))
    names = list(rows[0]) if rows else []
    cols = {n: np.array([r[n] for r in rows], dtype=object if any(
        isinstance(r[n], str) for r in rows) else float) for n in names}
    for resp in responses:
        cols[resp] = np.array([r.outputs.get(resp, np.nan) if r.outputs else np.nan
                               for r in results])
    cols["error"] = np.array([r.error or "" for r in results], dtype=object)
    return cols
