"""A synchronizer part or assembly as a constrained FE system.

:func:`case_model` meshes a part or an assembly (cached, :mod:`synchrofem.mesh`), ties it per
:func:`~synchrofem.assembly.ties.tie_pairs` (:mod:`synchrofem.fe.ties`) and assembles it
(:class:`CaseModel`: K and M once per mesh). :func:`build_system` adds the constraints and
optionally the shafts; :func:`build_case` does both.

The number of rigid modes a case may have follows from the tie/beam graph
(:func:`expected_rigid`): 6 per free cluster, 1 per cluster on a revolute bearing, 2 on a
cylindrical one; any extra rigid mode is a mechanism reported by name
(:func:`synchrofem.fe.singular.check_mechanism`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import meshio
import numpy as np

from synchrofem import catalog
from synchrofem import mesh as meshes
from synchrofem.assembly.shafts import SHAFTS, add_shafts
from synchrofem.assembly.ties import tie_pairs
from synchrofem.errors import InputError
from synchrofem.fe.groups import named_surfaces, part_key, volume_cells, volume_groups
from synchrofem.fe.massprops import mass_properties
from synchrofem.fe.solid import SolidModel, solid_model
from synchrofem.fe.system import System, SystemBuilder
from synchrofem.fe.ties import Tie, adjust_ties, combined, tie_relations, tie_rigid_residual
from synchrofem.graph import components
from synchrofem.mesh.sizes import default_size_m

# free components (0..5 = ux, uy, uz, rx, ry, rz) of a cluster held by each bearing kind
_BEARING_FREE = {"revolute": {3}, "cylindrical": {0, 3}}


@dataclass(frozen=True, eq=False)
class CaseModel:
    """A meshed part or assembly with its ties applied: the adjusted mesh, the assembled
    solid (K, M once per mesh) and the tie data; shafts are added per system."""

    name: str
    part: str | None
    state: str | None
    size_m: float
    mesh: meshio.Mesh
    solid: SolidModel
    ties: tuple[Tie, ...]
    surfaces: Mapping[str, np.ndarray]
    mass_before_kg: float
    info: dict = field(default_factory=dict)

    @property
    def tie_mass_change(self) -> float:
        return self.solid.mass_of() / self.mass_before_kg - 1.0

    @property
    def tie_rigid_residual(self) -> float:
        return tie_rigid_residual(self.solid.points, self.ties)


def _mass_of_mesh(mesh, mats) -> float:
    return sum(mass_properties(mesh.points, conn, mats[part_key(name)].density_kg_m3)["mass_kg"]
               for name, _ctype, conn in volume_groups(mesh))


def model_from_mesh(mesh: meshio.Mesh, materials: Mapping, *, state: str | None,
                    size_m: float, tol_frac: float = 0.05, name: str = "", part: str | None = None,
                    info: dict | None = None) -> CaseModel:
    """Tie (per :func:`tie_pairs` for ``state``; None = no inter-part ties beyond a lone
    part's own, e.g. a detent's ball) and assemble a mesh with ``part:``/``surf:`` groups."""
    surfaces = named_surfaces(mesh)
    keys = [part_key(k) for k, _, _ in volume_groups(mesh)]
    pts, ties = adjust_ties(np.asarray(mesh.points, float), surfaces, volume_cells(mesh),
                            tie_pairs(keys, state), tol_frac)
    adjusted = meshio.Mesh(pts, mesh.cells, cell_data=mesh.cell_data, field_data=mesh.field_data)
    solid = solid_model(adjusted, materials)
    info = {**(info or {}), "nodes": int(len(pts)),
            "ties": [{"slave": t.pair.slave, "master": t.pair.master,
                      "nodes": int(len(t.slave_nodes)), "gap_mm": t.gap_m * 1e3,
                      "max_move_mm": t.max_move_m * 1e3} for t in ties]}
    return CaseModel(name, part, state, size_m, adjusted, solid, tuple(ties), surfaces,
                     _mass_of_mesh(mesh, materials), info)


def case_model(name, *, part: str | None = None, state: str | None = None,
               size_m: float | None = None, detail: str = "axisym", backlash: str = "nom",
               tol_frac: float = 0.05) -> CaseModel:
    """Mesh (cached by the geometry API), tie and assemble one part or assembly."""
    syn = catalog.load(name) if isinstance(name, str) else name
    if (part is None) == (state is None):
        raise InputError("part", "give exactly one of part or state")
    size = float(size_m if size_m is not None else
                 default_size_m(syn.name, "part" if part is not None else "assembly"))
    if part is not None:
        res = meshes.part_mesh(syn, part, detail=detail, size_m=size)
    else:
        res = meshes.assembly_mesh(syn, state, backlash=backlash, detail=detail, size_m=size)
    mats = {k: syn.materials[v] for k, v in res.materials.items()}
    if not mats:
        raise InputError("materials", "the geometry returned no part materials")
    return model_from_mesh(res.mesh, mats, state=state, size_m=size, tol_frac=tol_frac,
                           name=syn.name, part=part,
                           info={"mesh_path": str(res.path), "mesh_quality": res.quality,
                                 "detail": detail, "backlash": backlash})


def clusters(parts, ties) -> list[set[str]]:
    """Connected components of the parts under the ties."""
    return [set(c) for c in components(parts, (t.pair.parts for t in ties))]


def expected_rigid(parts, ties, bearings: Mapping[str, str] | None = None) -> int:
    """Rigid modes of the tied parts: 6 per free cluster; a cluster on bearings keeps the
    motions every one of its bearings leaves free."""
    n = 0
    for c in clusters(parts, ties):
        free = set(range(6))
        for part, kind in (bearings or {}).items():
            if part in c:
                free &= _BEARING_FREE[kind]
        n += len(free)
    return n


@dataclass(frozen=True, eq=False)
class Case:
    """A constrained system ready to solve: ``allowed`` rigid modes, ``groups`` the clusters
    of bodies joined by ties/couplings (for naming free motions)."""

    model: CaseModel
    system: System
    allowed: int
    groups: tuple[frozenset, ...]


def build_system(syn, model: CaseModel, shafts: str | None = None,
                 coupling: str = "rigid") -> Case:
    """The constrained system of a case model (ties, optional shafts)."""
    b = SystemBuilder(model.solid)
    b.constrain(lambda n: combined(tie_relations(model.solid, model.ties, n), n))
    bearings = (add_shafts(b, syn, model.solid, model.surfaces, shafts, coupling)
                if shafts else None)
    groups = []
    for c in clusters(model.solid.parts, model.ties):
        if shafts:
            c |= {w for part, w, _ in SHAFTS if part in c}
        groups.append(frozenset(c))
    return Case(model, b.build(), expected_rigid(model.solid.parts, model.ties, bearings),
                tuple(groups))


def build_case(name: str, *, part: str | None = None, state: str | None = None,
               shafts: str | None = None, size_m: float | None = None,
               coupling: str = "rigid", detail: str = "axisym", backlash: str = "nom",
               tol_frac: float = 0.05) -> Case:
    """A part (free-free) or an assembly (free-free, or on the shafts of Table 3.6 with the
    bearings of section 3.4.7), meshed, tied and assembled."""
    syn = catalog.load(name)
    if shafts and part is not None:
        raise InputError("shafts", "shafts need an assembly (--assembly), not a part")
    model = case_model(syn, part=part, state=state, size_m=size_m, detail=detail,
                       backlash=backlash, tol_frac=tol_frac)
    return build_system(syn, model, shafts, coupling)
