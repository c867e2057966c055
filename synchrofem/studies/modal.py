"""Modal study (thesis 3.4.7, 4.2.1): verification ring, (a) part mesh convergence,
(b) free-free assemblies, (c) neutral vs engaged, (d) assemblies on the shafts of Table 3.6.

Every case is one JSON in ``<outdir>/cases`` keyed by a hash of its inputs (resumable), plus
``modes.npz`` (for the modal-superposition transient) and ``modes.vtu`` of assemblies.
Cases that need the geometry (issue 3) are recorded as skipped while it is unavailable.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from synchrofem.errors import InputError
from synchrofem.progress import Progress
from synchrofem.store import ResultStore, atomic_savefig, atomic_write_text, params_hash


def _ring_case(cfg, h_mm):
    from synchrofem.fe import shapes
    from synchrofem.fe.materials import material
    from synchrofem.fe.modal import solve_modal
    from synchrofem.fe.solid import solid_model
    from synchrofem.fe.system import free_system

    R, t, b = (v * 1e-3 for v in cfg["ring"])
    steel = material("steel")
    s = solid_model(shapes.ring(R, t, b, h_mm * 1e-3), {"ring": steel})
    r = solve_modal(free_system(s), 12)
    return {"size_mm": h_mm, "dofs": r.dofs, "frequencies_hz": r.frequencies_hz,
            "rigid_modes": r.n_rigid, "residual_max": float(r.backward_errors.max()),
            "closed_form_n2_hz": shapes.ring_inplane_hz(2, steel.youngs_modulus_Pa,
                                                        steel.density_kg_m3, R, t),
            "timings_s": {**s.timings_s, **r.timings_s}}


def _syn_case(outdir, key, **kw):
    from synchrofem.fe.assembly import build_case
    from synchrofem.fe.modal import solve_modal, write_mode_vtu
    from synchrofem.fe.singular import check_mechanism

    n_modes = kw.pop("modes")
    try:
        mesh, solid, system, allowed = build_case(**kw)
    except InputError as exc:
        return {"skipped": str(exc), **kw}
    r = solve_modal(system, n_modes)
    free = check_mechanism(system, r, allowed)
    if kw.get("part") is None:
        r.save(outdir / "modes" / f"{key}.npz")
        write_mode_vtu(outdir / "modes" / f"{key}.vtu", mesh, solid, r)
    return {**kw, **r.summary(), "free_motions": free,
            "first_flexible_hz": float(r.flexible_hz[0]) if len(r.flexible_hz) else None}


def cases(config):
    out = [("ring", {"size_mm": h}) for h in config["ring_sizes_mm"]]
    from synchrofem import catalog

    for name in config["synchronizers"]:
        syn = catalog.load(name)
        for p in syn.parts:
            for h in config["convergence_sizes_mm"]:
                out.append(("part", {"name": name, "part": p.key, "size_m": h * 1e-3}))
        for st in config["states"]:
            out.append(("assembly", {"name": name, "state": st,
                                     "size_m": config["assembly_size_mm"] * 1e-3}))
        for sh in config["shafts"]:
            out.append(("assembly", {"name": name, "state": "neutral", "shafts": sh,
                                     "size_m": config["assembly_size_mm"] * 1e-3}))
    return out


def run(config: dict, outdir: Path, progress: bool = True) -> dict:
    outdir = Path(outdir)
    store = ResultStore(outdir / "cases")
    todo = cases(config)
    bar = Progress(len(todo), "modal") if progress else None
    converged: dict = {}
    done = skipped = 0
    for kind, params in todo:
        key = f"{kind}-{params_hash([kind, params, config['modes']])}"
        conv_key = (params.get("name"), params.get("part"))
        if kind == "part" and converged.get(conv_key):
            res = None
        elif key in store:
            res = store.get(key)
        else:
            res = (_ring_case(config, params["size_mm"]) if kind == "ring"
                   else _syn_case(outdir, key, modes=config["modes"], **params))
            if not res.get("skipped"):      # retried on the next run (geometry may exist)
                store.put(key, {"kind": kind, **res})
        if res is not None and kind == "part" and not res.get("skipped"):
            hist = converged.setdefault(("hist",) + conv_key, [])
            hist.append(res["first_flexible_hz"])
            if len(hist) > 1 and abs(hist[-1] / hist[-2] - 1) < config["convergence_tol"]:
                converged[conv_key] = True
        skipped += bool(res and res.get("skipped"))
        done += res is not None
        if bar:
            bar.advance(note=key)
    table = _table(store)
    atomic_write_text(outdir / "cases.csv", table)
    return {"cases": done, "skipped": skipped, "csv": str(outdir / "cases.csv")}


def _table(store) -> str:
    lines = ["key,kind,synchronizer,part,state,shafts,size_mm,dofs,rigid_modes,"
             "first_flexible_hz,residual_max,skipped"]
    for k in store.keys():
        r = store.get(k)
        f = r.get("first_flexible_hz")
        if r["kind"] == "ring":
            fr = np.array(r["frequencies_hz"])
            f = float(fr[r["rigid_modes"]])
        res = r.get("residual_max", max(r.get("residuals", [0]) or [0]))
        size = r.get("size_mm", (r.get("size_m") or 0) * 1e3)
        lines.append(",".join(str(x) for x in (
            k, r["kind"], r.get("name", ""), r.get("part", "") or "", r.get("state", "") or "",
            r.get("shafts", "") or "", size, r.get("dofs", ""), r.get("rigid_modes", ""),
            f if f is not None else "", res, bool(r.get("skipped")))))
    return "\n".join(lines) + "\n"


def figures(outdir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    rings = [json.loads(p.read_text()) for p in sorted((outdir / "cases").glob("ring-*.json"))]
    made = []
    if rings:
        rings.sort(key=lambda r: r["dofs"])
        fig, ax = plt.subplots(figsize=(5, 3.5))
        f2 = [r["frequencies_hz"][r["rigid_modes"]] for r in rings]
        ax.semilogx([r["dofs"] for r in rings], f2, "o-", label="synchrofem P2")
        ax.axhline(rings[0]["closed_form_n2_hz"], ls="--", c="k", label="thin-ring closed form")
        ax.set_xlabel("DOF"), ax.set_ylabel("first flexible mode (Hz)"), ax.legend()
        ax.set_title("free ring R=50, t=4, b=6 mm: n=2 in-plane mode")
        made.append(atomic_savefig(fig, outdir / "ring_convergence.png", dpi=120))
        plt.close(fig)
    return made
