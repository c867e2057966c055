"""``synchrofem modal``: natural frequencies of a part, an assembly or any tetrahedral mesh.

    synchrofem modal --synchronizer SC-74 (--part NAME | --assembly neutral|engaged)
                     [--shafts CONFIG] [--modes N | --band-hz LOW HIGH] [--size-mm X]
                     [--out DIR] [--json]
    synchrofem modal --mesh FILE (.msh/.vtu/.inp) --material steel [--modes N] [--json]

``--json`` prints frequencies_hz, rigid_modes, residuals (backward errors), dofs and timings.
"""

from __future__ import annotations

from pathlib import Path

from synchrofem import assembly
from synchrofem.catalog import material
from synchrofem.errors import InputError, require_positive
from synchrofem.fe.modal import solve_modal, write_mode_vtu
from synchrofem.fe.singular import check_mechanism
from synchrofem.fe.solid import load_mesh, solid_model
from synchrofem.fe.system import free_system
from synchrofem.mesh.sizes import describe
from synchrofem.store import atomic_write_json, to_json


def _mesh_case(args):

    mesh, file_materials = load_mesh(args.mesh)
    default = material(args.material) if args.material else None
    if default is None and not file_materials:
        raise InputError("material", "the mesh names no material; give --material "
                         "(steel, carbon, molybdenum, sintered brass)")
    mats = {} if default is not None else file_materials
    solid = solid_model(mesh, mats, default_material=default)
    return mesh, solid, free_system(solid), 6, None


def _synchronizer_case(args):

    size = None if args.size_mm is None else args.size_mm * 1e-3
    c = assembly.build_case(args.synchronizer, part=args.part, state=args.assembly,
                            shafts=args.shafts, size_m=size, coupling=args.coupling)
    return c.model.mesh, c.model.solid, c.system, c.allowed, c.groups


def _run(args) -> int:

    require_positive("modes", args.modes)
    if args.size_mm is not None:
        require_positive("size-mm", args.size_mm, "mm")
    if args.mesh:
        if args.synchronizer or args.part or args.assembly:
            raise InputError("mesh", "give either --mesh or --synchronizer, not both")
        if args.shafts:
            raise InputError("shafts", "shafts need --synchronizer with --assembly")
        mesh, solid, system, allowed, groups = _mesh_case(args)
    else:
        if not args.synchronizer or bool(args.part) == bool(args.assembly):
            raise InputError("synchronizer", "give --synchronizer with exactly one of --part or "
                             "--assembly (or --mesh FILE)")
        if args.shafts and not args.assembly:
            raise InputError("shafts", "shafts need an assembly (--assembly neutral|engaged)")
        mesh, solid, system, allowed, groups = _synchronizer_case(args)
    kw = {}
    if args.band_hz is not None:
        lo, hi = args.band_hz
        if not 0 <= lo < hi:
            raise InputError("band-hz", f"needs 0 <= LOW < HIGH Hz, got {lo:g} {hi:g}")
        kw["band_hz"] = (lo, hi)
    result = solve_modal(system, allowed + args.modes, backend=args.backend, **kw)
    # rigid modes are only all found when the band starts at 0 Hz
    free = (check_mechanism(system, result, allowed, groups)
            if args.band_hz is None or args.band_hz[0] == 0 else [])
    summary = result.summary()
    summary["timings_s"] = {**solid.timings_s, **summary["timings_s"]}
    summary["free_motions"] = free
    summary["allowed_rigid"] = allowed
    if args.out:
        out = Path(args.out)
        atomic_write_json(out / "modal.json", summary)
        result.save(out / "modes.npz")
        write_mode_vtu(out / "modes.vtu", mesh, solid, result)
    if args.json:
        print(to_json(summary))
        return 0
    print(f"{result.dofs} DOF ({result.dofs_full} before constraints), backend {result.backend}, "
          f"{result.n_rigid} rigid modes")
    for i, (f, e) in enumerate(zip(result.frequencies_hz, result.backward_errors)):
        tag = "rigid" if result.rigid[i] else ""
        print(f"{i + 1:3d} {f:14.4f} Hz  backward error {e:.1e} {tag}")
    for name in free:  # the rigid-body motions the case allows (more would have raised)
        print(f"    rigid-body motion: {name}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("modal", help="natural frequencies (FE, scikit-fem)",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--synchronizer", help="SC-74, DC-170 or TC-100")
    p.add_argument("--part", help="part key (sleeve, hub, detent, ring1, ..., clutch_body)")
    p.add_argument("--assembly", choices=["neutral", "engaged"])
    p.add_argument("--shafts", help="shaft configuration of Table 3.6 (e.g. Lmax-Dmin)")
    p.add_argument("--mesh", help="mesh file .msh/.vtu/.inp with linear or quadratic tets")
    p.add_argument("--material", help="material for every part of --mesh (e.g. steel)")
    p.add_argument("--modes", type=int, default=10,
                   help="flexible modes beyond the rigid modes the case must have (default 10)")
    p.add_argument("--band-hz", type=float, nargs=2, metavar=("LOW", "HIGH"), default=None,
                   help="all modes with LOW <= f <= HIGH Hz instead of the lowest --modes")
    p.add_argument("--size-mm", type=float, default=None,
                   help=f"element size, mm (default: parts {describe('part')}; assemblies "
                        f"{describe('assembly')})")
    p.add_argument("--coupling", default="rigid", choices=["rigid", "distributing"],
                   help="shaft-to-bore coupling: RBE2 (rigid) or RBE3 (distributing)")
    p.add_argument("--backend", default="auto", choices=["auto", "pardiso", "superlu"])
    p.add_argument("--out", help="folder for modal.json, modes.npz, modes.vtu")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_run)
