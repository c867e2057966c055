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

import os
from collections import deque
from concurrent.futures import ThreadPoolExecutor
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
    """Element stiffness by component pair: (3, 3, E, nb, nb) with ``[a, b, e, i, j]`` the
    entry ``K_e[i a, j b]``, for Lame parameters ``lam``, ``mu`` (E,). Component-major, so
    that each of the nine (a, b) arrays is contiguous for the scatter in :func:`assemble`."""
    W, _, dphi = rule
    wdet, G = _mapping(Xe, W, dphi)
    E, Q, nb, _ = G.shape
    g = G.reshape(E, Q, nb * 3)
    S = np.matmul((g * wdet[:, :, None]).transpose(0, 2, 1), g).reshape(E, nb, 3, nb, 3)
    lap = np.einsum("eicjc->eij", S) * mu[:, None, None]        # mu sum_c S[i c, j c]
    out = np.empty((3, 3, E, nb, nb))
    for a in range(3):
        for b in range(3):
            o = out[a, b]
            np.multiply(S[:, :, a, :, b], lam[:, None, None], out=o)     # lam S[i a, j b]
            o += S[:, :, b, :, a] * mu[:, None, None]                    # mu S[i b, j a]
            if a == b:
                o += lap
    return out


def mass_scalar(Xe, rho, rule) -> np.ndarray:
    """Scalar consistent mass (E, nb, nb) for densities ``rho`` (E,)."""
    W, phi, dphi = rule
    wdet = _weights(_jacobian(Xe, dphi), W)
    nb = phi.shape[1]
    pp = (phi[:, :, None] * phi[:, None, :]).reshape(len(W), nb * nb)
    return ((wdet * rho[:, None]) @ pp).reshape(-1, nb, nb)


def _vector_csr(pattern: NodePattern, full: bool) -> sp.csr_matrix:
    """Zero 3n x 3n CSR matrix with, for every node pair (i, j) of the pattern, the 3 x 3 block
    (``full``) or its diagonal (a, a) only. Row ``3 i + a`` lists the pairs of node row ``i`` in
    pattern order, each with its components ``b`` ascending, so its columns ``3 j + b`` are
    sorted. Row ``3 i + a`` starts at ``w (3 p_i + a d_i)`` (``w = 3`` entries per pair for
    ``full``, 1 for the diagonal; ``p_i`` the row's first pair, ``d_i`` its pair count), so
    component ``(a, b)`` of pair ``q`` sits at ``w (2 p_i + q + a d_i) + b`` (``b = 0`` for the
    diagonal) - see :func:`_slot_bases`."""
    p = pattern.indptr.astype(np.int64)
    deg = np.diff(p)
    w = 3 if full else 1
    indptr = np.zeros(3 * pattern.n + 1, dtype=np.int64)
    np.cumsum(np.repeat(w * deg, 3), out=indptr[1:])
    itype = np.int32 if indptr[-1] < np.iinfo(np.int32).max else np.int64
    indices = np.empty(int(indptr[-1]), dtype=itype)
    q = np.arange(pattern.nnz, dtype=np.int64)
    row = np.repeat(np.arange(pattern.n), deg)
    cols = pattern.indices.astype(itype)
    for a in range(3):
        start = w * (2 * p[row] + q) + a * w * deg[row]
        for b in (range(3) if full else (a,)):
            indices[start + (b if full else 0)] = 3 * cols + b
    A = sp.csr_matrix((np.zeros(len(indices)), indices, indptr.astype(itype)),
                      shape=(3 * pattern.n, 3 * pattern.n))
    A.has_sorted_indices = True
    return A


def _slot_bases(p_row, deg_row, q, full: bool):
    """CSR position of component (0, 0) of node pairs ``q`` (row start ``p_row``, row length
    ``deg_row``) in :func:`_vector_csr`'s layout, and the step from component row a to a + 1;
    component (a, b) sits at ``base + a step + b`` (diagonal layout: ``b = 0``)."""
    w = 3 if full else 1
    return w * (2 * p_row + q), w * deg_row


def threads() -> int:
    """Worker threads for the assembly: the cores this process may use, at most
    ``OMP_NUM_THREADS`` when set (the thread count the numerical libraries get), at most 4."""
    n = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    omp = os.environ.get("OMP_NUM_THREADS", "")
    return max(1, min(n or 1, int(omp) if omp.isdigit() and int(omp) > 0 else 4, 4))


def _chunk_entries(sl, conn, nodes_xyz, pattern, p, row_of, lam, mu, rho, krule, mrule):
    """Positions in K.data / M.data and summed values of one element chunk: ((9 t,), (9 t,),
    (3 t,), (t,)) for the t node pairs it touches, in ascending pair order."""
    # the node pairs this chunk touches (sorted: the CSR updates run forward) and the local
    # index of every element entry among them
    touched, local = np.unique(pattern.pos[sl], return_inverse=True)
    local = local.ravel()
    t = len(touched)
    touched = touched.astype(np.int64)
    r = row_of[touched]
    p_row, deg_row = p[r], p[r + 1] - p[r]
    Xe = nodes_xyz[conn[sl]]                        # element nodes, shared by both forms
    Ke = stiffness_blocks(Xe, lam[sl], mu[sl], krule).reshape(9, -1)        # (a b, e i j)
    kval = np.empty((9, t))
    for ab in range(9):
        kval[ab] = np.bincount(local, weights=Ke[ab], minlength=t)
    del Ke
    base, step = _slot_bases(p_row, deg_row, touched, True)
    ab = np.arange(9)[:, None]
    kpos = (base[None, :] + (ab // 3) * step[None, :] + ab % 3).ravel()
    mval = np.bincount(local, weights=mass_scalar(Xe, rho[sl], mrule).ravel(), minlength=t)
    base, step = _slot_bases(p_row, deg_row, touched, False)
    mpos = (base[None, :] + np.arange(3)[:, None] * step[None, :]).ravel()
    return kpos, kval.ravel(), mpos, mval


def assemble(nodes_xyz: np.ndarray, conn: np.ndarray, element, lam, mu, rho, *,
             stiffness_order: int, mass_order: int, chunk: int = CHUNK, workers: int | None = None):
    """(K, M) CSR of isoparametric elements ``conn`` (E, nb) over node coordinates
    ``nodes_xyz`` (n, 3) (geometry nodes = basis nodes), per-element ``lam``, ``mu``, ``rho``;
    global DOF ``3 node + component``.

    Each chunk's element entries are first summed over the node pairs the chunk touches (a
    chunk-local ``np.unique``: work and memory proportional to the chunk, cache-resident),
    then added once into the CSR value arrays at positions known from the pattern, in
    ascending order; the cost is linear in the number of elements (a dense per-chunk
    accumulator of the global size, or a scratch array indexed by global pair, made the
    assembly grow faster than linearly: 22 s against 12 s at 647k DOF). The chunks are
    computed by ``workers`` threads (default :func:`threads`; numpy releases the GIL in the
    array work) and added in chunk order by this thread, so the sums, and the matrices, are
    the same bit for bit for any number of workers."""
    conn = np.asarray(conn)
    n = len(nodes_xyz)
    pattern = node_pattern(conn, n)
    krule = reference_basis(element, stiffness_order)
    mrule = reference_basis(element, mass_order)
    K = _vector_csr(pattern, full=True)
    M = _vector_csr(pattern, full=False)
    p = pattern.indptr.astype(np.int64)
    row_of = np.repeat(np.arange(n, dtype=pattern.indices.dtype), np.diff(pattern.indptr))
    lam, mu, rho = (np.broadcast_to(np.asarray(a, float), (len(conn),)) for a in (lam, mu, rho))
    args = (conn, nodes_xyz, pattern, p, row_of, lam, mu, rho, krule, mrule)
    slices = [slice(s, s + chunk) for s in range(0, len(conn), chunk)]
    workers = threads() if workers is None else max(1, int(workers))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = deque()

        def add(result):
            kpos, kval, mpos, mval = result
            # the positions of one chunk are distinct: np.add.at = fancy +=, bit for bit, and
            # 3.5 x faster at 532k DOF (no gather / scatter of temporaries)
            np.add.at(K.data, kpos, kval)
            np.add.at(M.data, mpos, np.tile(mval, 3))

        for sl in slices:
            pending.append(pool.submit(_chunk_entries, sl, *args))
            if len(pending) > 2 * workers:       # at most 2 chunks per worker in flight
                add(pending.popleft().result())
        while pending:
            add(pending.popleft().result())
    return K, M
