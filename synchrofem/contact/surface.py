"""A contact surface: the triangle6 faces of one body with the DOFs of their nodes.

Triangles come from the mesh in any orientation; :func:`orient_outward` flips each so that the
right-hand normal of its corners (0, 1, 2) points out of the tetrahedron it bounds (found by
matching its three corner nodes to a tetrahedron face). Node order is meshio's (corners, then
the mid-edge nodes of (0,1) (1,2) (2,0)); flipping swaps corners 1 and 2, i.e. the node order
becomes (0, 2, 1, 5, 4, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem.quadrature import get_quadrature
from skfem.refdom import RefTri

from synchrofem.errors import InputError
from synchrofem.fe.surface import tri6_derivatives, tri6_shape

_FLIP = np.array([0, 2, 1, 5, 4, 3])
_TET_FACES = ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 3, 1), (1, 2, 3, 0))  # 3 face nodes + opposite


@dataclass(frozen=True, eq=False)
class Surface:
    """``tris`` (t, 6) node indices into ``points`` (n, 3), outward oriented; ``dofs`` (n, 3)
    the global DOF of each node's x, y, z displacement in the body's numbering (-1: none);
    ``ndofs`` the size of that numbering."""

    name: str
    points: np.ndarray
    tris: np.ndarray
    dofs: np.ndarray
    ndofs: int

    @property
    def nodes(self) -> np.ndarray:
        return np.unique(self.tris)

    @property
    def corners(self) -> np.ndarray:
        return np.unique(self.tris[:, :3])


def orient_outward(tris: np.ndarray, tets: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``tris`` re-ordered so that every corner normal (p1 - p0) x (p2 - p0) points out of the
    volume. Every triangle must be a face of exactly one of ``tets`` (tetra10 or tetra)."""
    tris = np.asarray(tris, dtype=np.int64)
    tets = np.asarray(tets, dtype=np.int64)
    n = int(max(points.shape[0], tets.max() + 1))
    faces, opposite = [], []
    for a, b, c, d in _TET_FACES:
        faces.append(np.sort(tets[:, [a, b, c]], axis=1))
        opposite.append(tets[:, d])
    faces = np.vstack(faces)
    opposite = np.concatenate(opposite)
    fkey = (faces[:, 0] * n + faces[:, 1]) * n + faces[:, 2]
    order = np.argsort(fkey)
    fkey, opposite = fkey[order], opposite[order]
    s = np.sort(tris[:, :3], axis=1)
    tkey = (s[:, 0] * n + s[:, 1]) * n + s[:, 2]
    pos = np.searchsorted(fkey, tkey)
    pos = np.minimum(pos, len(fkey) - 1)
    if np.any(fkey[pos] != tkey):
        raise InputError("surface", f"{int(np.sum(fkey[pos] != tkey))} triangle(s) are not "
                         "faces of the volume mesh")
    p = points[tris[:, :3]]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    inward = np.einsum("ij,ij->i", normal, points[opposite[pos]] - p[:, 0]) > 0
    out = tris.copy()
    out[inward] = tris[inward][:, _FLIP]
    return out


def surface(name: str, points: np.ndarray, tris: np.ndarray, tets: np.ndarray,
            dof_of_node: np.ndarray, ndofs: int) -> Surface:
    """A :class:`Surface` with outward-oriented triangles."""
    if tris.ndim != 2 or tris.shape[1] != 6:
        raise InputError("surface", f"{name}: needs triangle6 faces, got shape {tris.shape}")
    if not len(tris):
        raise InputError("surface", f"{name}: has no triangles")
    return Surface(name, np.asarray(points, float), orient_outward(tris, tets, points),
                   np.asarray(dof_of_node, np.int64), int(ndofs))


def traction_load(surf: Surface, traction, order: int = 4) -> np.ndarray:
    """Consistent nodal load vector (ndofs,) of the traction field ``traction(x, n)`` ->
    (k, 3) (N/m^2; x points, n outward normals, both (k, 3)) on the surface: f_a = int N_a t dA
    with the curved P2 map (P2 corner loads of a uniform traction are zero: the pitfall noted
    in :mod:`synchrofem.contact.mortar`; they are what they are -- only the multiplier space
    must not be built on them)."""
    X, W = get_quadrature(RefTri, order)
    nt, nq = len(surf.tris), len(W)
    l2, l3 = np.tile(X[0], nt), np.tile(X[1], nt)
    X6 = np.repeat(surf.points[surf.tris], nq, axis=0)
    N = tri6_shape(l2, l3)
    d2, d3 = tri6_derivatives(l2, l3)
    x = np.einsum("ka,kac->kc", N, X6)
    cr = np.cross(np.einsum("ka,kac->kc", d2, X6), np.einsum("ka,kac->kc", d3, X6))
    J = np.linalg.norm(cr, axis=1)
    t = np.asarray(traction(x, cr / J[:, None]), float).reshape(-1, 3)
    w = np.tile(W, nt) * J
    vals = (w[:, None, None] * N[:, :, None] * t[:, None, :])           # (k, 6, 3)
    dofs = surf.dofs[np.repeat(surf.tris, nq, axis=0)]                  # (k, 6, 3)
    ok = dofs >= 0
    return np.bincount(dofs[ok], vals[ok], minlength=surf.ndofs)


def area(surf: Surface, order: int = 2) -> float:
    """Area of the curved surface (m^2)."""
    return float(traction_load(surf, lambda x, n: np.tile([1.0, 0.0, 0.0], (len(x), 1)),
                               order)[surf.dofs[surf.nodes, 0]].sum())
