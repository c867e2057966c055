"""Synchronizer parts and assemblies as modal systems (needs the geometry engineer's
:func:`synchrofem.mesh.part_mesh` / :func:`synchrofem.mesh.assembly_mesh`).

Tie method (documented in docs/modal.md): parts are separate non-conformal volumes; every
boundary node of one part that lies within ``gap_tol`` (default 1 % of the element size) of
the boundary triangles of another part is tied to the point it projects on (node-to-surface,
:func:`synchrofem.fe.constraints.tie`); the part with the smaller key is the slave side. Which
interfaces touch is decided by the geometry of the modal state (neutral: sleeve on hub
splines; engaged: also sleeve on clutch-body teeth), so the same rule serves both states.

Shafts (Table 3.6): Timoshenko beams on the x axis, elements of 0.5 mm as in the thesis; the
left (input) shaft is coupled rigidly (RBE2) to the hub bore nodes, the right (output) shaft
to the clutch-body bore nodes; the applied inertia of Table 3.1 sits at the right shaft's
free end. Bearings (section 3.4.7): left end revolute (free to rotate only), right end
cylindrical (free to rotate and slide): one rigid mode remains, rotation about x.
"""

from __future__ import annotations

import numpy as np

from synchrofem.errors import InputError
from synchrofem.fe import beam
from synchrofem.fe import constraints as con
from synchrofem.fe.solid import solid_model
from synchrofem.fe.system import SystemBuilder
from synchrofem.mesh.abaqus import part_key, surface_groups


def _geometry():
    try:
        from synchrofem import mesh as gm

        return gm.part_mesh, gm.assembly_mesh
    except (ImportError, AttributeError):
        raise InputError("synchronizer", "synchrofem.mesh.part_mesh/assembly_mesh (geometry, "
                         "issue 3) are not available yet; use --mesh FILE") from None


def boundary_triangles(mesh) -> dict[str, np.ndarray]:
    """Part key -> all its named surface triangles."""
    out: dict[str, list] = {}
    for name, tri in surface_groups(mesh):
        parts = name.split(":")
        if len(parts) >= 2:
            out.setdefault(parts[1], []).append(tri)
    return {k: np.vstack(v) for k, v in out.items()}


def tie_parts(builder: SystemBuilder, mesh, solid, gap_tol: float) -> list[tuple[str, str]]:
    tris = boundary_triangles(mesh)
    pairs = []
    keys = sorted(tris)
    for i, a in enumerate(keys):
        nodes_a = np.unique(tris[a])
        for b in keys[i + 1:]:
            rel = con.tie(solid.points[nodes_a], solid.node_dofs(nodes_a), tris[b], solid.points,
                          solid.dof_of_node, solid.ndofs, gap_tol, label=f"tie {a}-{b}")
            if len(rel.slaves):
                pairs.append((a, b))
                builder.constrain(lambda n, rel=rel: con.Relation(
                    rel.slaves, _widen(rel.G, n), rel.label))
                nodes_a = np.setdiff1d(nodes_a, _nodes_of(solid, rel.slaves))
    return pairs


def _widen(G, n):
    import scipy.sparse as sp

    G = G.tocoo()
    return sp.csr_matrix((G.data, (G.row, G.col)), shape=(G.shape[0], n))


def _nodes_of(solid, dofs):
    hit = np.isin(solid.dof_of_node[:, 0], dofs)
    return np.flatnonzero(hit)


def bore_nodes(solid, part: str, tol_frac: float = 0.02) -> np.ndarray:
    nodes = solid.part_nodes[part]
    r = np.hypot(solid.points[nodes, 1], solid.points[nodes, 2])
    return nodes[r <= r.min() * (1 + tol_frac)]


def add_shafts(builder: SystemBuilder, syn, solid, config: str, element_m: float = 0.5e-3):
    if config not in syn.shafts:
        raise InputError("shafts", f"unknown configuration {config!r}; known: {sorted(syn.shafts)}")
    cfg = syn.shafts[config]
    steel = syn.materials["steel"]
    sec = beam.hollow_circle(cfg.outer_diameter_m, cfg.inner_diameter_m, steel.poisson_ratio)
    ends = {}
    for part, length, sign in (("hub", cfg.left_length_m, -1), ("clutch_body", cfg.right_length_m, 1)):
        nodes = bore_nodes(solid, part)
        x0 = float(solid.points[nodes, 0].mean())
        n_el = max(1, int(round(length / element_m)))
        bn = builder.add_beam((x0, 0, 0), (x0 + sign * length, 0, 0), sec, steel, n_el,
                              body=f"shaft:{part}")
        builder.constrain(lambda n, nodes=nodes, bn=bn, x0=x0: con.rigid(
            solid.points[nodes], solid.node_dofs(nodes), np.array([x0, 0, 0]), bn[0], n))
        ends[part] = bn[-1]
    builder.constrain(lambda n: con.joint("revolute", None, ends["hub"], n, "bearing left"))
    builder.constrain(lambda n: con.joint("cylindrical", None, ends["clutch_body"], n,
                                          "bearing right"))
    builder.add_inertia(ends["clutch_body"], 0.0, (syn.test.applied_inertia_kg_m2, 0.0, 0.0))
    return 1


def build_case(name: str, *, part=None, state=None, shafts=None, size_m=2e-3, gap_frac=0.01):
    """(mesh, solid, system, allowed rigid modes) of a part (free-free) or assembly."""
    from synchrofem import catalog

    syn = catalog.load(name)
    part_mesh, assembly_mesh = _geometry()
    if part is not None:
        res = part_mesh(syn, part, size_m=size_m)
    else:
        res = assembly_mesh(syn, state, None, None, size_m)
    mesh = res.mesh
    mats = {k: syn.materials[v] for k, v in getattr(res, "materials", {}).items()}
    if not mats:
        mats = {p.key: syn.materials[p.material] for p in syn.parts}
    solid = solid_model(mesh, mats)
    b = SystemBuilder(solid)
    allowed = 6
    if part is None:
        tie_parts(b, mesh, solid, gap_frac * size_m)
    if shafts:
        allowed = add_shafts(b, syn, solid, shafts)
    return mesh, solid, b.build(), allowed


__all__ = ["build_case", "tie_parts", "add_shafts", "part_key"]
