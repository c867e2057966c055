"""Meshing benchmarks: full-detail SC-74 assembly at the default size (goal <= 60 s
on 2 cores; time, nodes, elements, quality and where the time goes) and every axisymmetric
SC-74 part (goal <= 2 s each). Built into a temporary cache folder: nothing is a cache hit."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from synchrofem import catalog, mesh
from synchrofem.mesh.params import part_keys

CMD = ".venv/bin/python -m synchrofem.bench geometry"


def _row(name, value, unit, goal="-"):
    return {"name": name, "value": value, "unit": unit, "goal": goal, "command": CMD}


def run() -> list[dict]:
    rows = []
    old = mesh.MESH_DIR
    with tempfile.TemporaryDirectory() as tmp:
        mesh.MESH_DIR = Path(tmp)
        try:
            syn = catalog.load("SC-74")
            for key in part_keys(syn):
                if key in ("detent2", "detent3"):
                    continue
                t0 = time.perf_counter()
                r = mesh.part_mesh(syn, key, "axisym")
                rows.append(_row(f"SC-74 {key} axisym mesh time", time.perf_counter() - t0, "s",
                                 "<= 2"))
            t0 = time.perf_counter()
            r = mesh.assembly_mesh(syn, "neutral", "nom", "full")
            dt = time.perf_counter() - t0
            q = r.quality
            rows += [_row("SC-74 full assembly mesh time", dt, "s", "<= 60"),
                     _row("SC-74 full assembly nodes", q["n_nodes"], "-"),
                     _row("SC-74 full assembly tetra10", q["n_tetra"], "-"),
                     _row("SC-74 full assembly min SICN", q["min_sicn"], "-",
                          f">= {q['threshold_min_sicn']}"),
                     _row("SC-74 full assembly 1st-percentile SICN", q["p01_sicn"], "-")]
            rows += [_row(f"SC-74 full assembly, phase {k[:-2]}", v, "s")
                     for k, v in r.timings.items()]
        finally:
            mesh.MESH_DIR = old
    return rows
