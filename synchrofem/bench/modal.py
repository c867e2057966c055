"""Modal benchmark: synchrofem vs CalculiX on the same quadratic ring meshes (three sizes,
the largest >= 75,000 DOF): wall time and peak RSS of "assembly + 12 modes", DOF, and our
assembly / factorization / eigen split. Each run is a separate process measured by
``/usr/bin/time``; command: ``python -m synchrofem.bench`` (or ``make bench``)."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

SIZES_MM = (3.0, 2.0, 1.3)   # free ring R=50, t=4, b=6 mm; ~13k, 38k, 80k+ DOF
GOAL = "<= CalculiX wall time, <= 1.5x CalculiX peak RSS (largest mesh)"


def _timed(cmd, cwd):
    p = subprocess.run(["/usr/bin/time", "-f", "%e %M"] + cmd, cwd=cwd, capture_output=True,
                       text=True)
    wall, rss = p.stderr.strip().splitlines()[-1].split()
    return p, float(wall), int(rss) / 1024.0


def run() -> list[dict]:
    from synchrofem.fe import ccx, shapes
    from synchrofem.fe.materials import material
    from synchrofem.mesh.abaqus import write_inp

    rows = []
    cmd0 = "python -m synchrofem.bench"
    for h in SIZES_MM:
        with tempfile.TemporaryDirectory() as tmp:
            mesh = shapes.ring(0.05, 0.004, 0.006, h * 1e-3)
            inp = write_inp(Path(tmp) / "ring.inp", mesh, {"ring": material("steel")},
                            frequency_modes=12)
            p, wall, rss = _timed([sys.executable, "-m", "synchrofem", "modal", "--mesh",
                                   str(inp), "--modes", "12", "--json"], tmp)
            if p.returncode:
                raise RuntimeError(p.stderr[-800:])
            out = json.loads(p.stdout)
            tag = f"ring h={h} mm ({out['dofs']} DOF)"
            t = out["timings_s"]
            rows += [
                {"name": f"modal synchrofem wall {tag}", "value": wall, "unit": "s", "goal": GOAL,
                 "command": cmd0},
                {"name": f"modal synchrofem peak RSS {tag}", "value": rss, "unit": "MiB",
                 "goal": GOAL, "command": cmd0},
                {"name": f"modal synchrofem assembly {tag}", "value": t["assembly_s"], "unit": "s",
                 "goal": "", "command": cmd0},
                {"name": f"modal synchrofem factorization {tag} ({out['backend']})",
                 "value": t["factorization_s"], "unit": "s", "goal": "", "command": cmd0},
                {"name": f"modal synchrofem eigen {tag}", "value": t["eigen_s"] + t["post_s"],
                 "unit": "s", "goal": "", "command": cmd0}]
            if ccx.executable():
                _, cwall, crss = _timed([ccx.executable(), "-i", "ring"], tmp)
                rows += [{"name": f"modal ccx wall {tag}", "value": cwall, "unit": "s",
                          "goal": "reference", "command": cmd0},
                         {"name": f"modal ccx peak RSS {tag}", "value": crss, "unit": "MiB",
                          "goal": "reference", "command": cmd0}]
    return rows


if __name__ == "__main__":
    for r in run():
        print(f"{r['name']:70s} {r['value']:10.3f} {r['unit']}")
