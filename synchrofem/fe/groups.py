"""Named regions of a mesh: the one place that reads gmsh physical groups in meshio form.

Convention (as written by :func:`synchrofem.mesh.assembly_mesh` and read back from ``.msh``,
``.vtu`` and ``.inp``): ``cell_data["gmsh:physical"]`` holds the physical tag of every cell,
``field_data = {name: [tag, dim]}``; volumes are named ``part:<key>``, surfaces
``surf:<part>:<what>``, points ``point:<what>``. Every reader of regions (the ``.inp`` writer,
mass properties, the solid model, ties and contact) goes through these functions.

Node orders are meshio's (VTK), which for quadratic cells equal scikit-fem's reference
elements: ``tetra10`` corners 0-3 then the mid-edge nodes of (0,1) (1,2) (2,0) (0,3) (1,3)
(2,3) (:data:`TETRA10_EDGES`); ``triangle6`` corners 0-2 then (0,1) (1,2) (2,0).
:func:`p2_basis` evaluates scikit-fem's ``ElementTetP2`` / ``ElementTriP2`` shape functions in
that order.
"""

from __future__ import annotations

import meshio
import numpy as np
from skfem import ElementTetP2, ElementTriP2

from synchrofem.errors import InputError

# local mid-edge node 4.. of a tetra10 (and 3.. of a triangle6) joins these two corners
TETRA10_EDGES = np.array([[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]])
TRIANGLE6_EDGES = np.array([[0, 1], [1, 2], [2, 0]])
VOLUME_TYPES = ("tetra10", "tetra")
SURFACE_TYPES = ("triangle6", "triangle")
_TYPE_OF_DIM = {3: VOLUME_TYPES, 2: SURFACE_TYPES, 1: ("line3", "line"), 0: ("vertex",)}

PART_PREFIX = "part:"
SURFACE_PREFIX = "surf:"


def part_key(volume_name: str, prefix: str = PART_PREFIX) -> str:
    """``part:hub`` -> ``hub``."""
    return volume_name[len(prefix):] if volume_name.startswith(prefix) else volume_name


def _tags(mesh: meshio.Mesh):
    return (mesh.cell_data or {}).get("gmsh:physical")


def _names_by_tag(mesh: meshio.Mesh, dim: int) -> dict[int, str]:
    return {int(v[0]): k for k, v in (mesh.field_data or {}).items() if int(v[1]) == dim}


def volume_groups(mesh: meshio.Mesh, part_prefix: str = PART_PREFIX):
    """[(volume name, meshio cell type, connectivity (n, k))] for every tagged volume; a mesh
    without physical tags is one volume ``part:solid``."""
    tags = _tags(mesh)
    names = _names_by_tag(mesh, 3)
    groups: dict[tuple[str, str], list[np.ndarray]] = {}
    for i, block in enumerate(mesh.cells):
        if block.type not in VOLUME_TYPES:
            continue
        data = np.asarray(block.data)
        if tags is None:
            groups.setdefault((f"{part_prefix}solid", block.type), []).append(data)
            continue
        t = np.asarray(tags[i]).astype(int)
        for tag in np.unique(t):
            name = names.get(int(tag), f"{part_prefix}volume{int(tag)}")
            groups.setdefault((name, block.type), []).append(data[t == tag])
    if not groups:
        raise InputError("mesh", "has no tetra or tetra10 volume cells")
    return [(name, ctype, np.vstack(parts)) for (name, ctype), parts in groups.items()]


def surface_groups(mesh: meshio.Mesh):
    """[(surface name, connectivity of its triangles (n, 3 or 6))] for named surfaces."""
    tags = _tags(mesh)
    if tags is None:
        return []
    names = _names_by_tag(mesh, 2)
    out: dict[str, list[np.ndarray]] = {}
    for i, block in enumerate(mesh.cells):
        if block.type not in SURFACE_TYPES:
            continue
        t = np.asarray(tags[i]).astype(int)
        for tag in np.unique(t):
            if int(tag) in names:
                out.setdefault(names[int(tag)], []).append(np.asarray(block.data)[t == tag])
    return [(k, np.vstack(v)) for k, v in out.items()]


def named_surfaces(mesh: meshio.Mesh, prefix: str = SURFACE_PREFIX) -> dict[str, np.ndarray]:
    """``{'<part>:<surface>': triangle connectivity (int64)}`` of the ``surf:`` groups."""
    return {name[len(prefix):]: np.asarray(tri, dtype=np.int64)
            for name, tri in surface_groups(mesh) if name.startswith(prefix)}


def region(mesh: meshio.Mesh, name: str) -> np.ndarray:
    """Cells (node indices) of one physical group, of the cell type of its dimension."""
    if name not in (mesh.field_data or {}):
        raise InputError("region", f"no physical group {name!r}; the mesh has "
                         f"{sorted(mesh.field_data or {})}")
    tag, dim = (int(v) for v in mesh.field_data[name])
    tags = _tags(mesh)
    out = []
    for i, blk in enumerate(mesh.cells):
        if blk.type in _TYPE_OF_DIM[dim]:
            t = np.asarray(tags[i]).astype(int)
            if np.any(t == tag):
                out.append(np.asarray(blk.data)[t == tag])
    return np.vstack(out) if out else np.empty((0, 0), np.int64)


def volume_cells(mesh: meshio.Mesh, cell_type: str = "tetra10") -> np.ndarray:
    """All volume cells of one type (e.g. every tetra10 of every part)."""
    blocks = [np.asarray(c.data) for c in mesh.cells if c.type == cell_type]
    if not blocks:
        raise InputError("mesh", f"has no {cell_type} cells")
    return np.vstack(blocks).astype(np.int64)


def p2_basis(cell_type: str, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """scikit-fem's P2 shape functions in meshio node order at reference points X (dim, q):
    values (nb, q) and reference gradients (nb, dim, q). ``cell_type`` is ``tetra10`` or
    ``triangle6`` (reference simplex with vertex 0 at the origin)."""
    elem = {"tetra10": ElementTetP2(), "triangle6": ElementTriP2()}.get(cell_type)
    if elem is None:
        raise InputError("cell_type", f"must be tetra10 or triangle6, got {cell_type!r}")
    X = np.atleast_2d(np.asarray(X, float))
    pairs = [elem.lbasis(X, i) for i in range(elem.doflocs.shape[0])]
    return (np.array([np.broadcast_to(p, X.shape[1:]) for p, _ in pairs]),
            np.array([np.broadcast_to(d, X.shape) for _, d in pairs]))
