"""Linear multi-point constraints by elimination: ``u = T q``.

Every constraint is explicit, ``u_s = G u`` (slave DOFs ``s`` expressed through other DOFs),
which is how rigid couplings, distributing couplings, joints, ties and fixed DOFs all read:

* :func:`rigid` (RBE2-like): each surface node follows the reference node rigidly,
  ``u_i = u_r + theta_r x (x_i - x_r)``; slaves = surface nodes.
* :func:`distributing` (RBE3-like): the reference node moves with the weighted mean
  translation and least-squares rotation of the surface nodes; slaves = the reference node.
  It adds no stiffness (the surface deforms freely).
* :func:`joint`: reference nodes of two bodies (or body and ground) at the joint point share
  the constrained components (Table 3.4: revolute = 5 constraints, everything but the rotation
  about the axis; cylindrical = 4, also the axial translation is free). Axis = x (shaft axis).
* :func:`tie`: every slave-surface node is bound to the point of the master surface it
  projects on (P1/P2 triangle interpolation, :mod:`synchrofem.fe.surface`), the usual
  node-to-surface tie of non-conformal interfaces; nodes farther than ``gap_tol`` stay free.
* :func:`fix`: DOFs held at zero.

:func:`elimination` chains the relations (a slave may depend on another slave), refuses a DOF
slaved twice or circular relations, and returns the sparse ``T`` (n, n - n_slaves). The reduced
pencil is ``(T^T K T, T^T M T)``: no penalty, no conditioning loss, exact constraints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from synchrofem.errors import InputError
from synchrofem.fe.surface import project, project_flat, shape_at

# constrained components of the joints of Table 3.4 (x = shaft axis)
JOINT_COMPONENTS = {"revolute": (0, 1, 2, 4, 5), "cylindrical": (1, 2, 4, 5),
                    "fixed": (0, 1, 2, 3, 4, 5)}


@dataclass(frozen=True)
class Relation:
    """``u[slaves] = G @ u`` with G of shape (len(slaves), n); ``label`` names the origin."""
    slaves: np.ndarray
    G: sp.csr_matrix
    label: str


def _rel(slaves, rows, cols, vals, n, label):
    slaves = np.asarray(slaves, dtype=np.int64).ravel()
    G = sp.csr_matrix((np.asarray(vals, float), (np.asarray(rows), np.asarray(cols))),
                      shape=(len(slaves), n))
    return Relation(slaves, G, label)


def fix(dofs, n: int, label: str = "fixed") -> Relation:
    dofs = np.asarray(dofs, dtype=np.int64).ravel()
    return _rel(dofs, [], [], [], n, label)


def _rot_terms(r):
    """Rows of theta x r for components x, y, z: list of (component, rot index, coef)."""
    x, y, z = r
    return [[(1, z), (2, -y)], [(0, -z), (2, x)], [(0, y), (1, -x)]]


def rigid(node_xyz, node_dofs, ref_xyz, ref_dofs, n: int, label: str = "rigid") -> Relation:
    """RBE2: node_dofs (m, 3) follow ref_dofs (6,) rigidly."""
    node_dofs = np.asarray(node_dofs).reshape(-1, 3)
    rows, cols, vals, slaves = [], [], [], []
    for k, (x, d) in enumerate(zip(np.asarray(node_xyz) - ref_xyz, node_dofs)):
        terms = _rot_terms(x)
        for c in range(3):
            row = 3 * k + c
            slaves.append(d[c])
            rows.append(row), cols.append(ref_dofs[c]), vals.append(1.0)
            for rot, coef in terms[c]:
                rows.append(row), cols.append(ref_dofs[3 + rot]), vals.append(coef)
    return _rel(slaves, rows, cols, vals, n, label)


def distributing(node_xyz, node_dofs, ref_xyz, ref_dofs, n: int, weights=None,
                 label: str = "distributing") -> Relation:
    """RBE3: ref_dofs (6,) = weighted mean motion of node_dofs (m, 3)."""
    x = np.asarray(node_xyz, float)
    node_dofs = np.asarray(node_dofs).reshape(-1, 3)
    w = np.ones(len(x)) if weights is None else np.asarray(weights, float)
    w = w / w.sum()
    xc = w @ x
    r = x - xc
    J = np.einsum("i,ij,ik->jk", w, r, r)
    J = np.trace(J) * np.eye(3) - J
    if np.linalg.cond(J) > 1e10:
        raise InputError(label, "distributing coupling on collinear nodes cannot carry rotation")
    Jinv = np.linalg.inv(J)
    # theta = Jinv sum w_i r_i x u_i ; u_ref = sum w_i u_i + theta x (x_ref - xc)
    m = len(x)
    A = np.zeros((6, 3 * m))
    for i in range(m):
        rx = np.array([[0, -r[i, 2], r[i, 1]], [r[i, 2], 0, -r[i, 0]], [-r[i, 1], r[i, 0], 0]])
        A[3:, 3 * i:3 * i + 3] = w[i] * Jinv @ rx
        A[:3, 3 * i:3 * i + 3] = w[i] * np.eye(3)
    d = np.asarray(ref_xyz, float) - xc
    dx = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]])
    A[:3] += -dx @ A[3:]  # theta x d = -d x theta
    rows, cols = np.nonzero(np.abs(A) > 0)
    return _rel(ref_dofs, rows, node_dofs.ravel()[cols], A[rows, cols], n, label)


def joint(kind: str, dofs_i, dofs_j, n: int, label: str = "joint") -> Relation:
    """Relative motion of ref nodes j (slave) and i constrained per ``kind``; dofs_i None =
    ground."""
    if kind not in JOINT_COMPONENTS:
        raise InputError("joint", f"kind must be one of {sorted(JOINT_COMPONENTS)}, got {kind!r}")
    comps = JOINT_COMPONENTS[kind]
    slaves = [dofs_j[c] for c in comps]
    if dofs_i is None:
        return _rel(slaves, [], [], [], n, label)
    return _rel(slaves, range(len(comps)), [dofs_i[c] for c in comps], np.ones(len(comps)), n,
                label)


def tie(slave_xyz, slave_dofs, master_tris, points, dof_of_node, n: int, gap_tol: float,
        label: str = "tie") -> Relation:
    """Bind slave nodes to their closest point of master triangles (meshio order, 3 or 6
    nodes: :func:`synchrofem.fe.surface.project`, curved for 6); nodes farther than
    ``gap_tol`` stay free."""
    tris = np.asarray(master_tris, dtype=np.int64)
    x = np.asarray(slave_xyz, float).reshape(-1, 3)
    if tris.shape[1] == 6:
        tri, l2, l3, d, _ = project(x, tris, points)
    else:
        tri, l2, l3, d = project_flat(x, tris, points)
    keep = d <= gap_tol
    N = shape_at(tris, l2[keep], l3[keep])                 # (m, nn)
    sd = np.asarray(slave_dofs).reshape(-1, 3)[keep]        # (m, 3)
    md = dof_of_node[tris[tri[keep]]]                       # (m, nn, 3)
    m, nn = N.shape
    rows = np.broadcast_to(np.arange(3 * m).reshape(m, 3, 1), (m, 3, nn))
    cols = md.transpose(0, 2, 1)
    vals = np.broadcast_to(N[:, None, :], (m, 3, nn))
    nz = np.abs(vals) > 1e-14
    return _rel(sd.ravel(), rows[nz], cols[nz], vals[nz], n, label)


def elimination(relations, n: int) -> sp.csr_matrix:
    """``T`` (n, n_free) with u = T q for the chained explicit relations."""
    rels = [r for r in relations if len(r.slaves)]
    if not rels:
        return sp.identity(n, format="csr")
    slaves = np.concatenate([r.slaves for r in rels])
    uniq, counts = np.unique(slaves, return_counts=True)
    if np.any(counts > 1):
        dup = uniq[counts > 1][0]
        owners = [r.label for r in rels if dup in r.slaves]
        raise InputError("constraints", f"DOF {dup} is constrained twice ({', '.join(owners)}); "
                         "couple it once")
    G = sp.vstack([r.G for r in rels]).tocsr()
    is_slave = np.zeros(n, bool)
    is_slave[slaves] = True
    pos = np.full(n, -1)
    pos[slaves] = np.arange(len(slaves))
    # resolve chains: G <- G_master_part + G_slave_part @ G until no slave columns remain
    for _ in range(len(slaves) + 1):
        Gc = G.tocsc()
        sc = Gc[:, slaves]
        if sc.nnz == 0:
            break
        keep = sp.diags((~is_slave).astype(float))
        G = (G @ keep + sc @ G).tocsr()
        G.eliminate_zeros()
    else:
        raise InputError("constraints", "circular constraint relations")
    free = np.flatnonzero(~is_slave)
    # free DOFs map to themselves; each slave row is its (chained) relation on the free DOFs
    identity = sp.csr_matrix((np.ones(len(free)), (free, np.arange(len(free)))),
                             shape=(n, len(free)))
    Gf = G.tocsc()[:, free].tocoo()
    slaved = sp.csr_matrix((Gf.data, (slaves[Gf.row], Gf.col)), shape=(n, len(free)))
    return (identity + slaved).tocsr()
