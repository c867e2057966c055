"""Meshing benchmarks (issue 3): full-detail SC-74 assembly at the default size (goal <= 60 s
on 2 cores) and every axisymmetric SC-74 part (goal <= 2 s each). Built into a temporary
cache folder so that nothing is a cache hit."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import synchrofem.mesh as M
from synchrofem import catalog
from synchrofem.mesh.params import part_keys

CMD = "python -m synchrofem.bench geometry"


def run() -> list[dict]:
    rows = []
    old = M.MESH_DIR
    with tempfile.TemporaryDirectory() as tmp:
        M.MESH_DIR = Path(tmp)
        try:
            syn = catalog.load("SC-74")
            for key in part_keys(syn):
                if key in ("detent2", "detent3"):
                    continue
                t0 = time.perf_counter()
                M.part_mesh(syn, key, "axisym")
                rows.append({"name": f"SC-74 {key} axisym mesh time", "value": time.perf_counter() - t0,
                             "unit": "s", "goal": "<= 2", "command": CMD})
            t0 = time.perf_counter()
            r = M.assembly_mesh(syn, "neutral", "nom", "full")
            dt = time.perf_counter() - t0
            rows += [{"name": "SC-74 full assembly mesh time", "value": dt, "unit": "s",
                      "goal": "<= 60", "command": CMD},
                     {"name": "SC-74 full assembly nodes", "value": r.quality["n_nodes"],
                      "unit": "-", "goal": "-", "command": CMD},
                     {"name": "SC-74 full assembly tetra10", "value": r.quality["n_tetra"],
                      "unit": "-", "goal": "-", "command": CMD},
                     {"name": "SC-74 full assembly min SICN", "value": r.quality["min_sicn"],
                      "unit": "-", "goal": f">= {r.quality['threshold_min_sicn']}", "command": CMD}]
        finally:
            M.MESH_DIR = old
    return rows
