"""Vectorized assembly of isotropic-elastic stiffness and consistent mass for Lagrange tetrahedra.

This is the fast path behind :func:`synchrofem.fe.solid.solid_model`; scikit-fem's generic
``asm`` with the forms :func:`~synchrofem.fe.solid.stiffness` / :func:`~synchrofem.fe.solid.mass`
is the reference implementation, and ``tests/test_fe_perf_kernels.py`` checks that both give the
same matrices to 1e-12 (straight and curved P2 elements, P1 elements).

The element is isoparametric (the geometry uses the same Lagrange basis as the displacement:
straight tetrahedra are the special case of mid-edge nodes at the edge midpoints), the reference
basis, its derivatives and the quadrature rules are scikit-fem's own (``Element.lbasis`` and
``get_quadrature``), so nothing is re-derived here. Per element chunk:

* Jacobian at every quadrature point ``J_q = sum_i X_i (x) grad_xi N_i(xi_q)``, its determinant
  and inverse, physical gradients ``G_qi = J_q^-T grad_xi N_i``, weights ``w_q |det J_q|``;
* ``S[i a, j b] = sum_q w_q |J_q| G_qia G_qjb`` (one batched matrix product), from which
  ``K_e[i a, j b] = lam S[i a, j b] + mu (delta_ab sum_c S[i c, j c] + S[i b, j a])``
  (lambda div u div v + 2 mu eps(u):eps(v));
* scalar mass ``m[i, j] = sum_q w_q |J_q| rho N_i N_j``; the vector mass is ``m (x) I_3``.

Global DOF of scalar node ``s`` and component ``c`` is ``3 s + c`` (scikit-fem's numbering for
``ElementVector``, asserted in :mod:`synchrofem.fe.solid`). Element contributions are summed
into a node-level (scalar) sparsity pattern computed once — 3x3 blocks are expanded to CSR only at
the end — in chunks of elements, so no per-element COO triplets (30 x 30 values plus two int64
indices per element for all elements at once) are ever built; the indices are int32.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

CHUNK = 2048   # elements per vectorized block: a few tens of MB of temporaries for P2


@dataclass(frozen=True)
class NodePattern:
    """Scalar sparsity pattern (CSR, sorted) of ``n`` nodes and the position in it of every
    element's (i, j) node pair: ``pos`` (n_elements, nb * nb)."""

    n: int
    indptr: np.ndarray
    indices: np.ndarray
    pos: np.ndarray

    @property
    def nnz(self) -> int:
        return len(self.indices)


def node_pattern(conn: np.ndarray, n: int) -> NodePattern:
    """Pattern of ``conn`` (n_elements, nb) scalar node indices (< n)."""
    conn = np.asarray(conn, dtype=np.int64)
    nb = conn.shape[1]
    keys = (conn[:, :, None] * n + conn[:, None, :]).reshape(len(conn), nb * nb)
    uniq, inv = np.unique(keys, return_inverse=True)
    rows = (uniq // n).astype(np.int32)
    cols = (uniq % n).astype(np.int32)
    del uniq
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    itype = np.int32 if 9 * len(cols) < np.iinfo(np.int32).max else np.int64
    return NodePattern(n, indptr.astype(itype), cols, inv.reshape(keys.shape).astype(itype))


def reference_basis(element, intorder: int):
    """Quadrature rule and reference basis of a scalar scikit-fem Lagrange element:
    (weights (Q,), values (Q, nb), gradients (Q, nb, 3))."""
    from skfem.quadrature import get_quadrature

    X, W = get_quadrature(element.refdom, intorder)
    nb = element.doflocs.shape[0]
    phi = np.empty((X.shape[1], nb))
    dphi = np.empty((X.shape[1], nb, 3))
    for i in range(nb):
        f, df = element.lbasis(X, i)
        phi[:, i] = f
        dphi[:, i, :] = np.asarray(df).T
    return W, phi, dphi


def _jacobian(Xe: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """(E, Q, 3, 3) ``J[..., a, b] = dx_a / dxi_b`` of elements with nodes Xe (E, nb, 3)."""
    J = np.tensordot(Xe, dphi, axes=([1], [1])).transpose(0, 2, 1, 3)
    return J


def _weights(J: np.ndarray, W: np.ndarray) -> np.ndarray:
    det = np.linalg.det(J)
    if np.any(det == 0.0):
        raise ValueError("degenerate tetrahedron (zero Jacobian)")
    return W[None, :] * np.abs(det)


def _mapping(Xe: np.ndarray, W: np.ndarray, dphi: np.ndarray):
    """(w_q |det J_q| (E, Q), physical gradients (E, Q, nb, 3)) of elements with nodes Xe."""
    J = _jacobian(Xe, dphi)
    inv = np.linalg.inv(J)                            # dxi_b / dx_a  as inv[..., b, a]
    return _weights(J, W), np.matmul(dphi[None], inv)  # sum_b dN_i/dxi_b dxi_b/dx_a


def stiffness_blocks(Xe, lam, mu, rule) -> np.ndarray:
    """Element stiffness (E, nb, 3, nb, 3) for Lame parameters ``lam``, ``mu`` (E,)."""
    W, _, dphi = rule
    wdet, G = _mapping(Xe, W, dphi)
    E, Q, nb, _ = G.shape
    g = G.reshape(E, Q, nb * 3)
    S = np.matmul((g * wdet[:, :, None]).transpose(0, 2, 1), g).reshape(E, nb, 3, nb, 3)
    K = S.transpose(0, 1, 4, 3, 2) * mu[:, None, None, None, None]     # mu S[i b, j a]
    K += S * lam[:, None, None, None, None]
    lap = np.einsum("eicjc->eij", S) * mu[:, None, None]
    for c in range(3):
        K[:, :, c, :, c] += lap
    return K


def mass_scalar(Xe, rho, rule) -> np.ndarray:
    """Scalar consistent mass (E, nb, nb) for densities ``rho`` (E,)."""
    W, phi, dphi = rule
    wdet = _weights(_jacobian(Xe, dphi), W)
    nb = phi.shape[1]
    pp = (phi[:, :, None] * phi[:, None, :]).reshape(len(W), nb * nb)
    return ((wdet * rho[:, None]) @ pp).reshape(-1, nb, nb)


def _block_csr(pattern: NodePattern, blocks: np.ndarray) -> sp.csr_matrix:
    """CSR (3n x 3n) from 3x3 blocks (nnz_nodes, 3, 3) on the node pattern."""
    n3 = 3 * pattern.n
    A = sp.bsr_matrix((blocks, pattern.indices, pattern.indptr), shape=(n3, n3)).tocsr()
    A.indices = A.indices.astype(pattern.indices.dtype, copy=False)
    A.indptr = A.indptr.astype(pattern.indices.dtype, copy=False)
    A.has_sorted_indices = True
    return A


def _diag_csr(pattern: NodePattern, values: np.ndarray) -> sp.csr_matrix:
    """CSR of ``values (x) I_3`` (scalar node matrix times the 3x3 identity), only nonzeros."""
    p, nnzr = pattern.indptr.astype(np.int64), np.diff(pattern.indptr).astype(np.int64)
    n, itype = pattern.n, pattern.indices.dtype
    indptr = np.empty(3 * n + 1, dtype=np.int64)
    indptr[0] = 0
    np.cumsum(np.repeat(nnzr, 3), out=indptr[1:])
    row_of = np.repeat(np.arange(n), nnzr)           # node row of every scalar entry
    data = np.empty(3 * pattern.nnz)
    indices = np.empty(3 * pattern.nnz, dtype=itype)
    local = np.arange(pattern.nnz) - p[row_of]
    for c in range(3):
        dst = indptr[3 * row_of + c] + local
        data[dst] = values
        indices[dst] = 3 * pattern.indices + c
    A = sp.csr_matrix((data, indices, indptr.astype(itype)), shape=(3 * n, 3 * n))
    A.has_sorted_indices = True
    return A


def assemble(nodes_xyz: np.ndarray, conn: np.ndarray, element, lam, mu, rho, *,
             stiffness_order: int, mass_order: int, chunk: int = CHUNK):
    """(K, M) CSR of isoparametric elements ``conn`` (E, nb) over node coordinates
    ``nodes_xyz`` (n, 3) (geometry nodes = basis nodes), per-element ``lam``, ``mu``, ``rho``;
    global DOF ``3 node + component``."""
    conn = np.asarray(conn)
    n = len(nodes_xyz)
    pattern = node_pattern(conn, n)
    krule = reference_basis(element, stiffness_order)
    mrule = reference_basis(element, mass_order)
    nb = conn.shape[1]
    kb = np.zeros(9 * pattern.nnz)                  # 3x3 node-pair blocks, C order
    ms = np.zeros(pattern.nnz)
    lam, mu, rho = (np.broadcast_to(np.asarray(a, float), (len(conn),)) for a in (lam, mu, rho))
    ab = np.arange(9)
    for s in range(0, len(conn), chunk):
        sl = slice(s, s + chunk)
        Xe = nodes_xyz[conn[sl]]                       # element nodes, shared by both forms
        pos = pattern.pos[sl].ravel()
        Ke = stiffness_blocks(Xe, lam[sl], mu[sl], krule).transpose(0, 1, 3, 2, 4)  # (E,i,j,a,b)
        kb += np.bincount((9 * pos[:, None] + ab).ravel(), weights=Ke.ravel(),
                          minlength=9 * pattern.nnz)
        del Ke
        ms += np.bincount(pos, weights=mass_scalar(Xe, rho[sl], mrule).ravel(),
                          minlength=pattern.nnz)
    assert nb * nb == pattern.pos.shape[1]
    K = _block_csr(pattern, kb.reshape(-1, 3, 3))
    del kb
    M = _diag_csr(pattern, ms)
    return K, M
