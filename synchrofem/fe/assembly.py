"""Synchronizer parts and assemblies as modal systems, on the geometry API of issue 3
(:func:`synchrofem.mesh.part_mesh`, :func:`synchrofem.mesh.assembly_mesh`).

Ties (docs/modal.md, "Tie method"): the parts are separate, non-conformal volumes with both
partner surfaces of every contact named. :func:`tie_pairs` lists, per modal state, which
slave surface is bonded to which master surface:

* both states: sleeve spline band on the hub spline band; every strut on the floor and walls
  of its hub slot; every detent ball in its strut's seat; ring k's inner cone on the outer
  cone of ring k+1 (the clutch body's cone for the innermost ring);
* engaged: also the sleeve spline band on the clutch-body dog band.

Each slave node within the pair's position tolerance (smallest slave-master distance of the
pair plus ``tol_frac`` of the local element size, the median edge length of the two
surfaces) is projected on the closest point of the master's
quadratic triangles and *moved there* (Abaqus ``*TIE, ADJUST=YES``); the mid-edge nodes of
edges that leave a moved corner follow by half its move, so straight edges stay straight.
Then ``u_slave = sum N_a(xi, eta) u_a`` (P2 triangle shape functions) is exact for rigid-body
motion: the tied assembly keeps exactly the rigid modes of its connected clusters. The
adjustment closes the modelling clearances of the axisymmetric geometry (spline radial
clearance, slot and seat clearances, the neutral cone gap) by thickening the slave surface
layer; its mass change is reported (``tie_mass_change``).

Shafts (Table 3.6, thesis 3.4.7): Timoshenko beams on the x axis with 0.5 mm elements (the
thesis's B31 size); the input shaft runs from the hub bore centre to its free end, the output
shaft from the clutch-body bore centre through its back face to its free end (end points from
:func:`synchrofem.mesh.params.shaft_params`). The first beam node is the reference node of an
RBE2 (``coupling="rigid"``, default) or RBE3 (``"distributing"``) coupling of the named bore
surface. Bearings: input end revolute (free to rotate about x), output end cylindrical (free
to rotate and slide along x); the applied inertia of Table 3.1 is a lumped polar inertia at
the output end.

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
import scipy.sparse as sp

from synchrofem.errors import InputError, warn
from synchrofem.fe import beam
from synchrofem.fe import constraints as con
from synchrofem.fe.solid import TETRA10_EDGES, SolidModel, solid_model
from synchrofem.fe.system import System, SystemBuilder
from synchrofem.mesh.abaqus import surface_groups

BEAM_ELEMENT_M = 0.5e-3          # thesis 3.4.7: B31 beams of 0.5 mm
# default element size of the modal cases (m): the coarsest sizes at which the neutral and the
# engaged axisymmetric assemblies both pass the geometry's quality threshold (docs/modal.md)
DEFAULT_SIZE_M = {"SC-74": 6e-3, "DC-170": 8e-3, "TC-100": 8e-3}
COUPLINGS = ("rigid", "distributing")
# free components (0..5 = ux, uy, uz, rx, ry, rz) of a cluster held by each bearing kind
_BEARING_FREE = {"revolute": {3}, "cylindrical": {0, 3}}


# ---------------------------------------------------------------------------------------------
# tie pairs
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TiePair:
    slave: str        # "<part>:<surface>"
    master: str

    @property
    def parts(self) -> tuple[str, str]:
        return self.slave.split(":")[0], self.master.split(":")[0]


def tie_pairs(parts, state: str | None) -> list[TiePair]:
    """Bonded interfaces among ``parts`` (volume keys) in a modal state (None: a lone part)."""
    parts = set(parts)
    out = []
    if {"sleeve", "hub"} <= parts:
        out.append(TiePair("sleeve:spline_flanks", "hub:spline_flanks"))
    if state == "engaged" and {"sleeve", "clutch_body"} <= parts:
        out.append(TiePair("sleeve:spline_flanks", "clutch_body:dog_flanks"))
    for d in sorted(p for p in parts if p.startswith("detent") and not p.endswith("_ball")):
        if "hub" in parts:
            out += [TiePair(f"{d}:bottom", "hub:slot_floor"),
                    TiePair(f"{d}:slot_faces", "hub:slot_walls")]
        if f"{d}_ball" in parts:
            out.append(TiePair(f"{d}_ball:sphere", f"{d}:seat"))
    rings = sorted((p for p in parts if p.startswith("ring") and p[4:].isdigit()),
                   key=lambda p: int(p[4:]))
    for r in rings:
        inner = f"ring{int(r[4:]) + 1}"
        if inner in parts:
            out.append(TiePair(f"{r}:cone_inner", f"{inner}:cone_outer"))
        elif "clutch_body" in parts:
            out.append(TiePair(f"{r}:cone_inner", "clutch_body:cone_outer"))
    return out


# ---------------------------------------------------------------------------------------------
# geometry of the projection on quadratic triangles
# ---------------------------------------------------------------------------------------------
def tri6_shape(l2: np.ndarray, l3: np.ndarray) -> np.ndarray:
    """(k, 6) P2 triangle shape functions in meshio order at area coordinates (l2, l3)."""
    l1 = 1.0 - l2 - l3
    return np.stack([l1 * (2 * l1 - 1), l2 * (2 * l2 - 1), l3 * (2 * l3 - 1),
                     4 * l1 * l2, 4 * l2 * l3, 4 * l3 * l1], axis=-1)


def _closest_on_flat(x, p0, p1, p2):
    """Closest point of the straight triangles (p0, p1, p2) to x (all (..., 3)): area
    coordinates (l2, l3) and distance."""
    e1, e2 = p1 - p0, p2 - p0
    d = x - p0
    a11, a12, a22 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    b1, b2 = (e1 * d).sum(-1), (e2 * d).sum(-1)
    det = a11 * a22 - a12 * a12
    s = (a22 * b1 - a12 * b2) / det
    t = (a11 * b2 - a12 * b1) / det
    inside = (s >= 0) & (t >= 0) & (s + t <= 1)
    best_s, best_t = np.where(inside, s, 0.0), np.where(inside, t, 0.0)

    def dist(ss, tt):
        q = p0 + ss[..., None] * e1 + tt[..., None] * e2
        return np.linalg.norm(q - x, axis=-1)

    best_d = np.where(inside, dist(best_s, best_t), np.inf)
    # edges: (p0 -> p1): t = 0; (p0 -> p2): s = 0; (p1 -> p2): s + t = 1
    for sa, ta, sb, tb in ((0, 0, 1, 0), (0, 0, 0, 1), (1, 0, 0, 1)):
        pa = p0 + sa * e1 + ta * e2
        pb = p0 + sb * e1 + tb * e2
        seg = pb - pa
        u = np.clip(((x - pa) * seg).sum(-1) / (seg * seg).sum(-1), 0.0, 1.0)
        ss, tt = sa + u * (sb - sa), ta + u * (tb - ta)
        dd = dist(ss, tt)
        better = (~inside) & (dd < best_d)
        best_s, best_t, best_d = (np.where(better, ss, best_s), np.where(better, tt, best_t),
                                  np.where(better, dd, best_d))
    return best_s, best_t, best_d


def _tri6_derivs(l2, l3):
    """(k, 6) derivatives of :func:`tri6_shape` by l2 and by l3."""
    l1 = 1.0 - l2 - l3
    z = np.zeros_like(l2)
    d2 = np.stack([-(4 * l1 - 1), 4 * l2 - 1, z, 4 * (l1 - l2), 4 * l3, -4 * l3], axis=-1)
    d3 = np.stack([-(4 * l1 - 1), z, 4 * l3 - 1, -4 * l2, 4 * l2, 4 * (l1 - l3)], axis=-1)
    return d2, d3


def project(x: np.ndarray, tris: np.ndarray, points: np.ndarray, k: int = 16,
            newton_steps: int = 4):
    """Closest point of the quadratic master triangles ``tris`` (t, 6) to every x (m, 3):
    (triangle index, area coordinates l2, l3, distance, point on the P2 surface).

    The nearest straight (corner) triangle among the ``k`` nearest by centroid gives the start;
    Gauss-Newton steps on the curved P2 map X(l2, l3) (clipped to the triangle) then find the
    foot point on the curved surface, so the distance is not polluted by facet sagitta."""
    from scipy.spatial import cKDTree

    corners = points[tris[:, :3]]
    tree = cKDTree(corners.mean(axis=1))
    k = min(k, len(tris))
    _, cand = tree.query(x, k=k)
    cand = np.asarray(cand).reshape(len(x), k)
    c = corners[cand]                                  # (m, k, 3, 3)
    s, t, d = _closest_on_flat(x[:, None, :], c[..., 0, :], c[..., 1, :], c[..., 2, :])
    j = np.argmin(d, axis=1)
    rows = np.arange(len(x))
    tri = cand[rows, j]
    s, t = s[rows, j], t[rows, j]
    X6 = points[tris[tri]]                             # (m, 6, 3)
    for _ in range(newton_steps):
        N = tri6_shape(s, t)
        d2, d3 = _tri6_derivs(s, t)
        X = np.einsum("ma,mac->mc", N, X6)
        J = np.stack([np.einsum("ma,mac->mc", d2, X6), np.einsum("ma,mac->mc", d3, X6)], -1)
        r = x - X
        JtJ = np.einsum("mci,mcj->mij", J, J)
        step = np.linalg.solve(JtJ, np.einsum("mci,mc->mi", J, r)[..., None])[..., 0]
        s, t = s + step[:, 0], t + step[:, 1]
        s, t = np.clip(s, 0.0, 1.0), np.clip(t, 0.0, 1.0)
        over = s + t > 1.0
        tot = np.where(over, s + t, 1.0)
        s, t = s / tot, t / tot
    on_surface = np.einsum("ma,mac->mc", tri6_shape(s, t), X6)
    return tri, s, t, np.linalg.norm(x - on_surface, axis=1), on_surface


def edge_length(tris: np.ndarray, points: np.ndarray) -> float:
    """Median corner-to-corner edge length of triangles (the local element size)."""
    c = points[tris[:, :3]]
    e = np.linalg.norm(c - np.roll(c, 1, axis=1), axis=2)
    return float(np.median(e))


# ---------------------------------------------------------------------------------------------
# tied, adjusted solid
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Tie:
    pair: TiePair
    slave_nodes: np.ndarray
    master_tris: np.ndarray          # (k, 6) of each slave node's triangle
    l2: np.ndarray
    l3: np.ndarray
    gap_m: float                     # smallest slave-master distance before adjustment
    max_move_m: float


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


def _surfaces(mesh) -> dict[str, np.ndarray]:
    """'<part>:<surface>' -> triangle6 connectivity."""
    out = {}
    for name, tri in surface_groups(mesh):
        if name.startswith("surf:"):
            out[name[5:]] = np.asarray(tri, dtype=np.int64)
    return out


def _tet10(mesh) -> np.ndarray:
    blocks = [np.asarray(c.data) for c in mesh.cells if c.type == "tetra10"]
    if not blocks:
        raise InputError("mesh", "ties need quadratic tetrahedra (tetra10)")
    return np.vstack(blocks)


MAX_GAP_M = 1.0e-3   # a pair farther apart than this is not in contact: not tied (warning)


def adjust_ties(points: np.ndarray, surfaces: Mapping[str, np.ndarray], tets: np.ndarray,
                pairs, tol_frac: float = 0.05, max_gap_m: float = MAX_GAP_M):
    """Project the slave nodes of every pair on its master (positions moved, ADJUST=YES).

    Returns (new points, [Tie]). A node is slaved at most once (first pair wins); nodes of a
    master surface are never moved by a later pair (they would invalidate that tie)."""
    pts = points.copy()
    moved = np.zeros(len(pts), bool)
    slaved = np.zeros(len(pts), bool)
    masters = np.zeros(len(pts), bool)
    for p in pairs:
        for s in (p.slave, p.master):
            if s not in surfaces:
                raise InputError("geometry", f"named surface 'surf:{s}' missing in the mesh; "
                                 f"tie {p.slave} -> {p.master} needs it")
        masters[np.unique(surfaces[p.master])] = True
    ties = []
    for p in pairs:
        nodes = np.unique(surfaces[p.slave])
        nodes = nodes[~slaved[nodes] & ~masters[nodes]]
        if not len(nodes):
            continue
        mtris = surfaces[p.master]
        tri, s, t, d, on = project(pts[nodes], mtris, pts)
        gap = float(d.min())
        if gap > max_gap_m:
            warn(f"tie {p.slave} -> {p.master}: surfaces {gap * 1e3:.2f} mm apart (> "
                 f"{max_gap_m * 1e3:g} mm), left untied")
            continue
        h = min(edge_length(surfaces[p.slave], points), edge_length(mtris, points))
        keep = d <= gap + tol_frac * h
        if not np.any(keep):
            continue
        nodes, tri, s, t, on, d = nodes[keep], tri[keep], s[keep], t[keep], on[keep], d[keep]
        pts[nodes] = on
        moved[nodes] = True
        slaved[nodes] = True
        ties.append(Tie(p, nodes, mtris[tri], s, t, gap, float(d.max())))
    # mid-edge nodes of edges from a moved corner follow by half the corner moves
    delta = pts - points
    mids = tets[:, 4:].ravel()
    a = tets[:, TETRA10_EDGES[:, 0]].ravel()
    b = tets[:, TETRA10_EDGES[:, 1]].ravel()
    follow = ~moved[mids] & ~masters[mids] & (moved[a] | moved[b])
    mids, a, b = mids[follow], a[follow], b[follow]
    mids, first = np.unique(mids, return_index=True)
    pts[mids] = points[mids] + 0.5 * (delta[a[first]] + delta[b[first]])
    return pts, ties


def tie_relations(solid: SolidModel, ties, n: int) -> list[con.Relation]:
    """u_slave = sum_a N_a u_a for every tied node (3 components)."""
    rels = []
    for tie in ties:
        N = tri6_shape(tie.l2, tie.l3)                           # (m, 6)
        sd = solid.node_dofs(tie.slave_nodes)                    # (m, 3)
        md = solid.node_dofs(tie.master_tris.ravel()).reshape(len(N), 6, 3)
        m = len(N)
        rows = np.broadcast_to(np.arange(3 * m).reshape(m, 3, 1), (m, 3, 6))
        cols = md.transpose(0, 2, 1)                             # (m, 3, 6)
        vals = np.broadcast_to(N[:, None, :], (m, 3, 6))
        keep = np.abs(vals) > 1e-14
        G = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(3 * m, n))
        rels.append(con.Relation(sd.ravel(), G, f"tie {tie.pair.slave} -> {tie.pair.master}"))
    return rels


def _materials(syn, res) -> dict:
    mats = getattr(res, "materials", None) or {}
    if not mats:
        raise InputError("materials", "the geometry returned no part materials")
    return {k: syn.materials[v] for k, v in mats.items()}


def model_from_mesh(mesh: meshio.Mesh, materials: Mapping, *, state: str | None,
                    size_m: float, tol_frac: float = 0.05, name: str = "", part: str | None = None,
                    info: dict | None = None) -> CaseModel:
    """Tie (per :func:`tie_pairs` for ``state``; None = no inter-part ties beyond a lone
    part's own, e.g. a detent's ball) and assemble a mesh with ``part:``/``surf:`` groups."""
    surfaces = _surfaces(mesh)
    keys = [k[5:] for k in mesh.field_data if k.startswith("part:")]
    pairs = tie_pairs(keys, state)
    pts, ties = adjust_ties(np.asarray(mesh.points, float), surfaces, _tet10(mesh), pairs,
                            tol_frac)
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
    from synchrofem import catalog
    from synchrofem import mesh as gm

    syn = catalog.load(name) if isinstance(name, str) else name
    if (part is None) == (state is None):
        raise InputError("part", "give exactly one of part or state")
    size = float(size_m if size_m is not None else DEFAULT_SIZE_M[syn.name])
    if part is not None:
        res = gm.part_mesh(syn, part, detail=detail, size_m=size)
    else:
        res = gm.assembly_mesh(syn, state, backlash=backlash, detail=detail, size_m=size)
    return model_from_mesh(res.mesh, _materials(syn, res), state=state, size_m=size,
                           tol_frac=tol_frac, name=syn.name, part=part,
                           info={"mesh_path": str(res.path), "mesh_quality": res.quality})


def _mass_of_mesh(mesh, mats) -> float:
    from synchrofem.mesh.abaqus import part_key, volume_groups
    from synchrofem.mesh.massprops import mass_properties

    total = 0.0
    for vname, _ctype, conn in volume_groups(mesh):
        mat = mats[part_key(vname)]
        total += mass_properties(mesh.points, conn, mat.density_kg_m3)["mass_kg"]
    return total


# ---------------------------------------------------------------------------------------------
# shafts and the system
# ---------------------------------------------------------------------------------------------
def _bore(model: CaseModel, part: str) -> np.ndarray:
    key = f"{part}:bore"
    if key not in model.surfaces:
        raise InputError("geometry", f"named surface 'surf:{key}' missing; the shafts couple to it")
    return np.unique(model.surfaces[key])


def add_shafts(builder: SystemBuilder, syn, model: CaseModel, config: str,
               coupling: str = "rigid", element_m: float = BEAM_ELEMENT_M) -> dict:
    """Input and output shafts as Timoshenko beams, bore couplings, bearings, applied inertia.
    Returns {bore part: bearing kind}."""
    from synchrofem.mesh.params import shaft_params

    if config not in syn.shafts:
        raise InputError("shafts", f"unknown configuration {config!r}; known: {sorted(syn.shafts)}")
    if coupling not in COUPLINGS:
        raise InputError("coupling", f"must be one of {COUPLINGS}, got {coupling!r}")
    cfg = syn.shafts[config]
    steel = syn.materials["steel"]
    sec = beam.hollow_circle(cfg.outer_diameter_m, cfg.inner_diameter_m, steel.poisson_ratio)
    solid = model.solid
    bearings = {}
    for part, which, bearing in (("hub", "input_shaft", "revolute"),
                                 ("clutch_body", "output_shaft", "cylindrical")):
        nodes = _bore(model, part)
        ref = np.array([float(solid.points[nodes, 0].mean()), 0.0, 0.0])
        x1 = shaft_params(syn, which, config, "beam").x1_m
        length = abs(x1 - ref[0])
        n_el = max(1, int(round(length / element_m)))
        bn = builder.add_beam(ref, (x1, 0.0, 0.0), sec, steel, n_el, body=which)
        xyz, dofs = solid.points[nodes], solid.node_dofs(nodes)
        if coupling == "rigid":
            builder.constrain(lambda n, xyz=xyz, dofs=dofs, ref=ref, r=bn[0], lab=which:
                              con.rigid(xyz, dofs, ref, r, n, label=f"RBE2 {lab}"))
        else:
            builder.constrain(lambda n, xyz=xyz, dofs=dofs, ref=ref, r=bn[0], lab=which:
                              con.distributing(xyz, dofs, ref, r, n, label=f"RBE3 {lab}"))
        builder.constrain(lambda n, end=bn[-1], kind=bearing, lab=which:
                          con.joint(kind, None, end, n, f"bearing {lab} ({kind})"))
        if which == "output_shaft":
            builder.add_inertia(bn[-1], 0.0, (syn.test.applied_inertia_kg_m2, 0.0, 0.0))
        bearings[part] = bearing
    return bearings


def clusters(parts, ties) -> list[set[str]]:
    """Connected components of the parts under the ties."""
    comp = {p: {p} for p in parts}
    for t in ties:
        a, b = t.pair.parts
        if comp[a] is not comp[b]:
            merged = comp[a] | comp[b]
            for p in merged:
                comp[p] = merged
    out = []
    for c in comp.values():
        if c not in out:
            out.append(c)
    return out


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
    b.constrain(lambda n: _combined(tie_relations(model.solid, model.ties, n), n))
    bearings = add_shafts(b, syn, model, shafts, coupling) if shafts else None
    groups = []
    for c in clusters(model.solid.parts, model.ties):
        c = set(c)
        if shafts:
            c |= {w for part, w in (("hub", "input_shaft"), ("clutch_body", "output_shaft"))
                  if part in c}
        groups.append(frozenset(c))
    return Case(model, b.build(), expected_rigid(model.solid.parts, model.ties, bearings),
                tuple(groups))


def _combined(rels, n):
    if not rels:
        return con.Relation(np.empty(0, np.int64), sp.csr_matrix((0, n)), "ties")
    return con.Relation(np.concatenate([r.slaves for r in rels]),
                        sp.vstack([r.G for r in rels]).tocsr(), "ties")


def tie_rigid_residual(model: CaseModel) -> float:
    """max |x_s - sum_a N_a x_a| over the tied nodes, relative to the model's extent. A tie
    u_s = sum N_a u_a admits every rigid motion u = a + theta x x exactly iff this is 0
    (sum N_a = 1 makes translations exact; the rotation error is theta x this distance)."""
    worst = 0.0
    pts = model.solid.points
    for t in model.ties:
        N = tri6_shape(t.l2, t.l3)
        x = np.einsum("ma,mac->mc", N, pts[t.master_tris])
        worst = max(worst, float(np.abs(x - pts[t.slave_nodes]).max()))
    return worst / float(np.abs(pts).max())


def build_case(name: str, *, part: str | None = None, state: str | None = None,
               shafts: str | None = None, size_m: float | None = None,
               coupling: str = "rigid", detail: str = "axisym", backlash: str = "nom",
               tol_frac: float = 0.05) -> Case:
    """A part (free-free) or an assembly (free-free, or on the shafts of Table 3.6 with the
    bearings of section 3.4.7), meshed, tied and assembled."""
    from synchrofem import catalog

    syn = catalog.load(name)
    if shafts and part is not None:
        raise InputError("shafts", "shafts need an assembly (--assembly), not a part")
    model = case_model(syn, part=part, state=state, size_m=size_m, detail=detail,
                       backlash=backlash, tol_frac=tol_frac)
    return build_system(syn, model, shafts, coupling)


__all__ = ["Case", "model_from_mesh", "TiePair", "tie_pairs", "project", "adjust_ties", "CaseModel", "case_model",
           "add_shafts", "build_system", "build_case", "expected_rigid", "clusters",
           "tie_rigid_residual"]
