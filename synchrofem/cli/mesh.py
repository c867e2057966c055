"""``synchrofem mesh``: mesh one part or an assembly and write .msh/.vtu/.xdmf/.inp and
mass_properties.json; ``mesh-defaults`` builds the default meshes (``make meshes``);
``mesh-report`` writes the mass-properties table (CSV + Markdown) and the PNG renders;
``mesh-calibrate`` prints the calibrated dimensions for geometry.toml."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from synchrofem import catalog
from synchrofem.progress import Progress


def _add_common(p):
    p.add_argument("--synchronizer", required=True, choices=catalog.names())
    p.add_argument("--detail", default="axisym", choices=("axisym", "full"))
    p.add_argument("--size-mm", type=float, default=None, help="global element size (mm)")


def register(sub):
    p = sub.add_parser("mesh", help="mesh a part or an assembly (gmsh, tetra10)")
    _add_common(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--part", help="sleeve|hub|detent1..|ring1..|clutch_body|input_shaft|output_shaft")
    g.add_argument("--assembly", choices=("neutral", "engaged"))
    p.add_argument("--backlash", default="nom", choices=("min", "nom", "max"))
    p.add_argument("--shafts", default=None, help="assembly: add the Table 3.6 shafts (e.g. Lmax-Dmin) as beam lines")
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--render", action="store_true", help="also write mesh.png")
    p.add_argument("--json", action="store_true", help="print paths, counts and quality as JSON")
    p.set_defaults(func=run_mesh)

    d = sub.add_parser("mesh-defaults", help="build the default meshes into meshes/ (make meshes)")
    d.add_argument("--full", action="store_true", help="also the full-detail assemblies (slow)")
    d.set_defaults(func=run_defaults)

    r = sub.add_parser("mesh-report", help="mass properties vs Table 3.3 (CSV, Markdown) and renders")
    r.add_argument("--out", type=Path, default=Path("results/geometry"))
    r.add_argument("--detail", default="axisym", choices=("axisym", "full"))
    r.add_argument("--no-render", action="store_true")
    r.set_defaults(func=run_report)

    c = sub.add_parser("mesh-calibrate", help="solve the calibrated dimensions against Table 3.3")
    c.add_argument("--synchronizer", required=True, choices=catalog.names())
    c.set_defaults(func=run_calibrate)


def _mesh(args):
    from synchrofem.mesh import assembly_mesh, part_mesh
    size = None if args.size_mm is None else args.size_mm * 1e-3
    if args.part:
        return part_mesh(args.synchronizer, args.part, args.detail, size, backlash=args.backlash)
    return assembly_mesh(args.synchronizer, args.assembly, args.backlash, args.detail, size,
                         shafts=args.shafts)


def run_mesh(args) -> int:
    from synchrofem.mesh.io import write_outputs
    syn = catalog.load(args.synchronizer)
    res = _mesh(args)
    paths = write_outputs(res, syn, args.out)
    if args.render:
        from synchrofem.mesh.render import render
        paths["png"] = render(res.mesh, args.out / "mesh.png", title=args.out.name)
    info = {"paths": {k: str(v) for k, v in paths.items()}, "cache": str(res.path),
            "quality": res.quality,
            "mass_properties": [{k: e[k] for k in ("name", "mass_kg", "Ixx") if k in e}
                                for e in res.mass_properties]}
    if args.json:
        print(json.dumps(info, indent=1))
    else:
        q = res.quality
        print(f"{q['n_nodes']} nodes, {q['n_tetra']} tetra10, min SICN {q['min_sicn']:.3f} -> {args.out}")
    return 0


def default_jobs(full: bool = False):
    jobs = []
    for name in catalog.names():
        for state in ("neutral", "engaged"):
            jobs.append((name, state, "nom", "axisym"))
        for bl in ("min", "max"):
            jobs.append((name, "neutral", bl, "axisym"))
        if full:
            jobs += [(name, s, "nom", "full") for s in ("neutral", "engaged")]
    return jobs


def run_defaults(args) -> int:
    from synchrofem.mesh import assembly_mesh
    jobs = default_jobs(args.full)
    prog = Progress(len(jobs), "meshes")
    for name, state, bl, detail in jobs:
        r = assembly_mesh(name, state, bl, detail)
        print(f"{name} {state} {bl} {detail}: {r.quality['n_tetra']} tetra10 -> {r.path}", file=sys.stderr)
        prog.advance()
    return 0


def run_report(args) -> int:
    from synchrofem.mesh.report import write_report
    for p in write_report(args.out, args.detail, render=not args.no_render):
        print(p)
    return 0


def run_calibrate(args) -> int:
    from synchrofem.mesh.calibrate import UNKNOWNS, calibrate, with_values
    syn = catalog.load(args.synchronizer)
    for key in UNKNOWNS:
        r = calibrate(syn, key)
        print(f"{key}: " + ", ".join(f"{k} = {v:.2f} mm" for k, v in r.items() if k != "residual")
              + f"  (relative residual {['%+.3f' % x for x in r['residual']]})")
        syn = with_values(syn, {k: v * 1e-3 for k, v in r.items() if k != "residual"})
    return 0
