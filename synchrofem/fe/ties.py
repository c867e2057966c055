"""Ties across non-conformal interfaces by projection and elimination (docs/modal.md, "Tie
method").

A :class:`TiePair` names a slave and a master surface (``'<part>:<surface>'`` keys of
:func:`synchrofem.fe.groups.named_surfaces`). :func:`adjust_ties` projects each slave node
within the pair's position tolerance (smallest slave-master distance of the pair plus
``tol_frac`` of the local element size, the median edge length of the two surfaces) on the
closest point of the master's quadratic triangles and *moves it there* (Abaqus
``*TIE, ADJUST=YES``); the mid-edge nodes of edges that leave a moved corner follow by half its
move, so straight edges stay straight. Then ``u_slave = sum N_a(l2, l3) u_a`` (P2 triangle
shape functions, :func:`tie_relations`) is exact for rigid-body motion: the tied assembly keeps
exactly the rigid modes of its connected clusters (:func:`tie_rigid_residual` measures it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import scipy.sparse as sp

from synchrofem.errors import InputError, warn
from synchrofem.fe import constraints as con
from synchrofem.fe.groups import TETRA10_EDGES
from synchrofem.fe.solid import SolidModel
from synchrofem.fe.surface import edge_length, project, tri6_shape

MAX_GAP_M = 1.0e-3   # a pair farther apart than this is not in contact: not tied (warning)


@dataclass(frozen=True)
class TiePair:
    slave: str        # "<part>:<surface>"
    master: str

    @property
    def parts(self) -> tuple[str, str]:
        return self.slave.split(":")[0], self.master.split(":")[0]


@dataclass(frozen=True)
class Tie:
    pair: TiePair
    slave_nodes: np.ndarray
    master_tris: np.ndarray          # (k, 6) of each slave node's triangle
    l2: np.ndarray
    l3: np.ndarray
    gap_m: float                     # smallest slave-master distance before adjustment
    max_move_m: float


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


def combined(rels, n: int, label: str = "ties") -> con.Relation:
    """One relation of several (an empty one if there are none)."""
    if not rels:
        return con.Relation(np.empty(0, np.int64), sp.csr_matrix((0, n)), label)
    return con.Relation(np.concatenate([r.slaves for r in rels]),
                        sp.vstack([r.G for r in rels]).tocsr(), label)


def tie_rigid_residual(points: np.ndarray, ties) -> float:
    """max |x_s - sum_a N_a x_a| over the tied nodes, relative to the model's extent. A tie
    u_s = sum N_a u_a admits every rigid motion u = a + theta x x exactly iff this is 0
    (sum N_a = 1 makes translations exact; the rotation error is theta x this distance)."""
    worst = 0.0
    for t in ties:
        N = tri6_shape(t.l2, t.l3)
        x = np.einsum("ma,mac->mc", N, points[t.master_tris])
        worst = max(worst, float(np.abs(x - points[t.slave_nodes]).max()))
    return worst / float(np.abs(points).max())
