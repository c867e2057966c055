"""Modal benchmark: synchrofem vs CalculiX on the same quadratic ring meshes (three sizes, the
largest >= 75,000 DOF): wall time and peak RSS of "read deck + assembly + 12 modes", DOF, our
assembly / factorization / eigen split, frequency agreement, and log-log scaling exponents.

Each run is a separate process measured by ``/usr/bin/time`` (wall, peak RSS: Python start-up
and imports are counted for us, exactly as ccx's start-up is for it). Both solvers run with
the same thread count: ``OMP_NUM_THREADS = MKL_NUM_THREADS = CCX_NPROC_EQUATION_SOLVER =
CCX_NPROC_STIFFNESS = t`` for t in :data:`THREADS` (ccx 2.20 Debian: SPOOLES + ARPACK).
Our process is the core path ``load_mesh -> solid_model -> solve_eigen`` (child mode of this
module); the CLI (``synchrofem modal --mesh``) adds the constraint system of
:mod:`synchrofem.fe.system` on top and is timed once for the largest mesh.

    python -m synchrofem.bench modal            # all rows (make bench runs every bench)
    python -m synchrofem.bench.modal            # same, printed as a table
    python -m synchrofem.bench.modal solve FILE.inp 12   # one child run, JSON on stdout
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

SIZES_MM = (3.0, 2.0, 1.3)   # free ring R=50, t=4, b=6 mm: 13k, 38k, 112k DOF
THREADS = (1, 2)
N_MODES = 12
GOAL = "<= CalculiX wall time, <= 1.5x CalculiX peak RSS (>= 75k DOF)"
COMMAND = "python -m synchrofem.bench modal"


def _env(threads: int) -> dict:
    t = str(threads)
    return {**os.environ, "OMP_NUM_THREADS": t, "MKL_NUM_THREADS": t,
            "CCX_NPROC_EQUATION_SOLVER": t, "CCX_NPROC_STIFFNESS": t, "CCX_NPROC_RESULTS": t}


def _timed(cmd, cwd, env):
    p = subprocess.run(["/usr/bin/time", "-f", "%e %M"] + cmd, cwd=cwd, capture_output=True,
                       text=True, env=env)
    if p.returncode:
        raise RuntimeError(f"{cmd[0]} failed: {p.stderr[-800:]}")
    wall, rss = p.stderr.strip().splitlines()[-1].split()
    return p, float(wall), int(rss) / 1024.0


def child(path: str, n_modes: int) -> dict:
    """The measured work: read the deck, assemble, lowest ``n_modes`` modes."""
    import time

    t0 = time.perf_counter()
    from synchrofem.fe.eigen import solve_eigen
    from synchrofem.fe.solid import load_mesh, solid_model

    mesh, mats = load_mesh(path)
    t1 = time.perf_counter()
    solid = solid_model(mesh, mats)
    del mesh
    sol = solve_eigen(solid.K, solid.M, n_modes)
    f = np.sign(sol.eigenvalues) * np.sqrt(np.abs(sol.eigenvalues)) / (2 * np.pi)
    return {"dofs": solid.ndofs, "read_s": t1 - t0, "frequencies_hz": f.tolist(),
            "rigid": int(sol.rigid.sum()), "max_backward_error": float(sol.backward_errors.max()),
            "backend": sol.backend, "timings_s": {**solid.timings_s, **sol.timings_s},
            "factor": dict(sol.factor_info)}


def exponent(x, y) -> float:
    """Least-squares slope of log y over log x."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def measure(sizes=SIZES_MM, threads=THREADS, cli: bool = True) -> list[dict]:
    from synchrofem.catalog import material
    from synchrofem.fe import ccx, shapes
    from synchrofem.fe.inp import write_inp

    rows, table = [], []
    for h in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            mesh = shapes.ring(0.05, 0.004, 0.006, h * 1e-3)
            inp = write_inp(Path(tmp) / "ring.inp", mesh, {"ring": material("steel")},
                            frequency_modes=N_MODES)
            for t in threads:
                env = _env(t)
                p, wall, rss = _timed([sys.executable, "-m", "synchrofem.bench.modal", "solve",
                                       str(inp), str(N_MODES)], tmp, env)
                out = json.loads(p.stdout)
                rec = {"h_mm": h, "threads": t, "dofs": out["dofs"], "wall_s": wall,
                       "rss_MiB": rss, **out}
                if ccx.executable():
                    _, cwall, crss = _timed([ccx.executable(), "-i", "ring"], tmp, env)
                    f_ccx = ccx.frequencies_hz((Path(tmp) / "ring.dat").read_text())
                    ours = np.array(out["frequencies_hz"])
                    flex = f_ccx > 1.0
                    rec.update(ccx_wall_s=cwall, ccx_rss_MiB=crss, max_rel_freq_diff=float(
                        np.max(np.abs(ours[~(np.abs(ours) < 1.0)] / f_ccx[flex] - 1))))
                if cli and t == threads[0] and h == min(sizes):
                    _, w, r = _timed([sys.executable, "-m", "synchrofem", "modal", "--mesh",
                                      str(inp), "--modes", str(N_MODES), "--json"], tmp, env)
                    rec.update(cli_wall_s=w, cli_rss_MiB=r)
                table.append(rec)
    for r in table:
        tag = f"ring h={r['h_mm']} mm ({r['dofs']} DOF, {r['threads']} thread(s))"
        t = r["timings_s"]
        big = r["dofs"] >= 75000
        rows += [
            {"name": f"modal synchrofem wall {tag}", "value": r["wall_s"], "unit": "s",
             "goal": GOAL if big else ""},
            {"name": f"modal synchrofem peak RSS {tag}", "value": r["rss_MiB"], "unit": "MiB",
             "goal": GOAL if big else ""},
            {"name": f"modal synchrofem read deck {tag}", "value": r["read_s"], "unit": "s"},
            {"name": f"modal synchrofem assembly {tag}", "value": t["assembly_s"], "unit": "s"},
            {"name": f"modal synchrofem factorization {tag} ({r['backend']})",
             "value": t["factorization_s"], "unit": "s"},
            {"name": f"modal synchrofem eigen+refine {tag}", "value": t["eigen_s"] + t["post_s"],
             "unit": "s"},
            {"name": f"modal synchrofem max backward error {tag}",
             "value": r["max_backward_error"], "unit": "-", "goal": "< 1e-8"}]
        if "ccx_wall_s" in r:
            rows += [{"name": f"modal ccx wall {tag}", "value": r["ccx_wall_s"], "unit": "s",
                      "goal": "reference"},
                     {"name": f"modal ccx peak RSS {tag}", "value": r["ccx_rss_MiB"],
                      "unit": "MiB", "goal": "reference"},
                     {"name": f"modal max |f/f_ccx - 1| {tag}", "value": r["max_rel_freq_diff"],
                      "unit": "-", "goal": "< 1e-3"}]
        if "cli_wall_s" in r:
            rows += [{"name": f"modal CLI (synchrofem modal --mesh) wall {tag}",
                      "value": r["cli_wall_s"], "unit": "s"},
                     {"name": f"modal CLI peak RSS {tag}", "value": r["cli_rss_MiB"],
                      "unit": "MiB"}]
    for t in threads:
        sel = [r for r in table if r["threads"] == t]
        if len(sel) < 3:
            continue
        d = [r["dofs"] for r in sel]
        for key, label in (("wall_s", "synchrofem wall"), ("rss_MiB", "synchrofem RSS"),
                           ("ccx_wall_s", "ccx wall"), ("ccx_rss_MiB", "ccx RSS")):
            if key in sel[0]:
                rows.append({"name": f"modal scaling exponent {label} vs DOF ({t} thread(s))",
                             "value": exponent(d, [r[key] for r in sel]), "unit": "-"})
    for r in rows:
        r.setdefault("goal", "")
        r["command"] = COMMAND
    return rows


def run() -> list[dict]:
    return measure()


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "solve":
        print(json.dumps(child(sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else N_MODES)))
    else:
        for r in run():
            print(f"{r['name']:78s} {r['value']:12.4g} {r['unit']}")
