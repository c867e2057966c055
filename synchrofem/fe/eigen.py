"""Generalized symmetric eigenproblem K phi = lambda M phi by shift-invert Lanczos.

* Factorization of ``K - sigma M`` (:func:`factorize`): Intel MKL PARDISO (MKL from the optional
  ``pypardiso``, called through :mod:`synchrofem.fe.pardiso`: upper triangle only, METIS
  ordering, factorized once, phase-33 solves with no per-call checks or copies; Cholesky
  ``mtype=2`` when ``K - sigma M`` is positive definite, Bunch-Kaufman ``mtype=-2`` for a shift
  inside the spectrum) when it is installed, SciPy's SuperLU otherwise (``backend="superlu"``).
* ARPACK (``scipy.sparse.linalg.eigsh``, mode 3, ``tol=0`` i.e. machine precision) with that
  factorization, ``k = n_modes + guard`` Ritz pairs (guard vectors: a degenerate pair at the
  end of the wanted range is resolved and :func:`refine` converges fast) and ``ncv = 2k + 1``.
  The shift is negative, ``sigma = -(2 pi shift_hz)^2``: every eigenvalue of a positive
  semi-definite pencil is >= 0 > sigma, so the modes nearest sigma are exactly the lowest ones,
  rigid modes included, and ``K - sigma M`` is positive definite even for a free body.
* Modes are mass-normalized (phi^T M phi = 1). Every mode's normwise backward error
  ``||K phi - lambda M phi|| / ((||K|| + |lambda| ||M||) ||phi||)`` (2-norms; ||K||_2 and
  ||M||_2 are the largest Ritz values of 20 Lanczos steps, which lie below the norm, so the
  reported error is an upper estimate) is returned; :func:`refine` (one block inverse iteration
  plus Rayleigh-Ritz, only when needed) brings it to 1e-12 or below.
* A mode is rigid when ``|lambda| <= rigid_rtol * ||K||_2 / ||M||_2`` (default 1e-12: far
  below any flexible mode of a meshed part, far above rounding, documented in docs/modal.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from synchrofem.errors import InputError
from synchrofem.fe import heap, pardiso


def available_backends() -> tuple[str, ...]:
    return (("pardiso",) if pardiso.available() else ()) + ("superlu",)


class Factor:
    """``solve(b)`` for b (n,) or (n, k) of a factorized matrix; ``free()`` releases it."""

    def __init__(self, solve, backend: str, free=None, info: Mapping | None = None):
        self._solve, self.backend, self._free = solve, backend, free
        self.info = dict(info or {})

    def __call__(self, b):
        return self._solve(b)

    def free(self) -> None:
        if self._free is not None:
            self._free()
        self._solve = None


def factorize(A: sp.spmatrix, backend: str = "auto", *, indefinite: bool = False
              ) -> tuple[Factor, str]:
    """Return (solve(b) -> x, backend name) for a symmetric ``A`` (positive definite unless
    ``indefinite``). PARDISO reads only the upper triangle, so ``A`` may be given as its upper
    triangle (``sp.triu``) for that backend; SuperLU needs the full matrix."""
    if backend not in ("auto", "pardiso", "superlu"):
        raise InputError("backend", f"must be auto, pardiso or superlu, got {backend!r}")
    if backend == "auto":
        backend = available_backends()[0]
    if backend == "pardiso":
        if not pardiso.available():
            raise InputError("backend", "pardiso needs the optional package pypardiso")
        f = pardiso.PardisoFactor(A, -2 if indefinite else 2)
        info = {"factor_nnz": f.factor_nnz, "factor_memory_MiB": f.peak_memory_kb / 1024}
        return Factor(f.solve, "pardiso", f.free, info), "pardiso"
    lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A",
                   options={"SymmetricMode": True}, diag_pivot_thresh=0.0)
    return Factor(lu.solve, "superlu", None,
                  {"factor_nnz": lu.L.nnz + lu.U.nnz}), "superlu"


def upper_shifted(K: sp.csr_matrix, M: sp.csr_matrix, sigma: float,
                  rows_per_chunk: int = 16384) -> sp.csr_matrix:
    """Upper triangle (with diagonal) of ``K - sigma M`` as CSR, built in row blocks so that
    neither the full shifted matrix nor COO triplets (``sp.triu``) are ever formed."""
    n = K.shape[0]
    data, indices, counts = [], [], []
    for r0 in range(0, n, rows_per_chunk):
        r1 = min(n, r0 + rows_per_chunk)
        A = (K[r0:r1] - sigma * M[r0:r1]).tocsr()
        A.sort_indices()
        rows = np.repeat(np.arange(r0, r1), np.diff(A.indptr))
        keep = A.indices >= rows
        data.append(A.data[keep])
        indices.append(A.indices[keep])
        counts.append(np.bincount(rows[keep] - r0, minlength=r1 - r0))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.concatenate(counts), out=indptr[1:])
    itype = np.int32 if indptr[-1] < np.iinfo(np.int32).max else np.int64
    U = sp.csr_matrix((np.concatenate(data), np.concatenate(indices).astype(itype),
                       indptr.astype(itype)), shape=K.shape)
    U.has_sorted_indices = True
    return U


def norm2_estimate(A: sp.spmatrix, steps: int = 20) -> float:
    """||A||_2 of a symmetric matrix from below: the largest |Ritz value| of ``steps`` Lanczos
    steps (full reorthogonalization, fixed start vector). Ritz values lie inside the spectrum,
    so the estimate never exceeds the norm; for the extreme eigenvalue of a stiffness or mass
    matrix 20 steps give it to about 1e-4."""
    n = A.shape[0]
    if n <= max(3, steps):
        return float(np.linalg.norm(A.toarray(), 2))
    V = np.empty((steps + 1, n))
    v = np.random.default_rng(0).standard_normal(n)
    V[0] = v / np.linalg.norm(v)
    alpha, beta = np.zeros(steps), np.zeros(steps)
    m = steps
    for j in range(steps):
        w = A @ V[j]
        alpha[j] = V[j] @ w
        w -= V[: j + 1].T @ (V[: j + 1] @ w)        # full reorthogonalization (twice)
        w -= V[: j + 1].T @ (V[: j + 1] @ w)
        beta[j] = np.linalg.norm(w)
        if beta[j] <= 1e-14 * abs(alpha[: j + 1]).max():
            m = j + 1                               # invariant subspace found: exact
            break
        V[j + 1] = w / beta[j]
    T = np.diag(alpha[:m]) + np.diag(beta[: m - 1], 1) + np.diag(beta[: m - 1], -1)
    return float(np.abs(np.linalg.eigvalsh(T)).max())


@dataclass(frozen=True)
class EigenSolution:
    eigenvalues: np.ndarray          # lambda = omega^2 (rad^2/s^2), ascending
    modes: np.ndarray                # (n, k), mass-normalized
    backward_errors: np.ndarray
    rigid: np.ndarray                # bool per mode
    norm_K: float
    norm_M: float
    backend: str
    timings_s: Mapping[str, float] = field(default_factory=dict)
    factor_info: Mapping[str, float] = field(default_factory=dict)   # nnz, MiB, ARPACK sizes


GROUP = 4   # columns per sparse block product / PARDISO solve in the post-processing


def _groups(k: int, size: int = GROUP):
    return (slice(j, min(k, j + size)) for j in range(0, k, size))


def backward_errors(K, M, lam, phi, norm_K, norm_M, *, Kphi=None, Mphi=None) -> np.ndarray:
    """Normwise backward error of every pair, a few columns at a time (``Kphi``/``Mphi``
    reuse products if known)."""
    lam = np.asarray(lam, float)
    out = np.empty(phi.shape[1])
    for g in _groups(phi.shape[1]):
        kp = K @ phi[:, g] if Kphi is None else Kphi[:, g]
        mp = M @ phi[:, g] if Mphi is None else Mphi[:, g]
        out[g] = np.linalg.norm(kp - mp * lam[None, g], axis=0)
    return out / ((norm_K + np.abs(lam) * norm_M) * np.linalg.norm(phi, axis=0))


def _normalize(M, phi):
    return phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))[None, :]


def _gram(A, B) -> np.ndarray:
    """B^T A B, a few columns of A B at a time."""
    G = np.empty((B.shape[1], B.shape[1]))
    for g in _groups(B.shape[1]):
        G[:, g] = B.T @ (A @ B[:, g])
    return (G + G.T) / 2


def refine(K, M, solve, lam, phi, norm_K, norm_M, target: float = 1e-12, steps: int = 4,
           n_check: int | None = None):
    """Block inverse iteration with Rayleigh-Ritz on ``[Phi, (K - sigma M)^-1 M Phi_bad]``.

    With a shift far below the flexible modes (the default -(2 pi 1 Hz)^2 of a free body),
    ARPACK's Lanczos basis is dominated by the rigid modes' transformed eigenvalue
    1/(lambda - sigma), and flexible Ritz vectors come back with backward errors of roughly
    eps (lambda - sigma) / |sigma| (1e-10 .. 1e-6). One inverse-iteration step
    ``y = (K - sigma M)^-1 M phi`` for every mode above ``target``, M-orthonormalized against
    the Ritz vectors (twice, classical Gram-Schmidt; directions already in the span are
    dropped), and the dense Ritz problem of the pencil on that span (a block-Krylov step, much
    faster than plain subspace iteration when the last wanted mode is close to the first
    unwanted one) bring every mode to rounding level. Steps stop once the first ``n_check``
    modes (default: all but the two guard vectors) are below ``target``. Sparse products and
    solves take a few columns at a time, so the only n x 2k array is the basis itself.
    """
    import scipy.linalg as sla

    k = phi.shape[1]
    n_check = max(1, k - 2) if n_check is None else min(n_check, k)
    phi = _normalize(M, phi)
    eta = backward_errors(K, M, lam, phi, norm_K, norm_M)
    for _ in range(steps):
        if eta[:n_check].max() <= target:
            break
        bad = np.flatnonzero(eta > target)
        B = np.empty((phi.shape[0], k + len(bad)), order="F")
        B[:, :k] = phi
        del phi
        m = k
        for g in _groups(len(bad)):
            Y = np.asarray(solve(M @ B[:, bad[g]])).reshape(B.shape[0], -1)
            for y in Y.T:
                y0 = np.sqrt(y @ (M @ y))
                for _ in range(2):
                    y -= B[:, :m] @ (B[:, :m].T @ (M @ y))
                ny = np.sqrt(y @ (M @ y))
                if ny > 1e-13 * y0:          # a direction beyond rounding of the span
                    B[:, m] = y / ny
                    m += 1
        B = B[:, :m]
        lam, z = sla.eigh(_gram(K, B), _gram(M, B), subset_by_index=(0, k - 1))
        phi = B @ z
        del B
        eta = backward_errors(K, M, lam, phi, norm_K, norm_M)
    return lam, phi, eta


def solve_eigen(K: sp.spmatrix, M: sp.spmatrix, n_modes: int = 10, *, shift_hz: float = 1.0,
                band_hz: tuple[float, float] | None = None, backend: str = "auto",
                rigid_rtol: float = 1e-12, seed: int = 0, guard: int | None = None,
                ncv: int | None = None) -> EigenSolution:
    """Lowest ``n_modes`` modes (or all modes with frequency in ``band_hz``).

    ``guard`` extra Ritz pairs (default 2 with PARDISO; ``max(4, n_modes // 2)`` with SuperLU,
    whose slightly nonsymmetric LU solves leave ARPACK's flexible Ritz vectors less accurate,
    so :func:`refine` needs a larger gap to the first unwanted mode) and ARPACK's ``ncv``
    (default ``2 (n_modes + guard) + 1``) are tuning knobs; the results do not depend on them
    beyond rounding."""
    n = K.shape[0]
    if int(n_modes) < 1:
        raise InputError("modes", f"must be >= 1, got {n_modes}")
    if guard is not None and int(guard) < 0:
        raise InputError("guard", f"must be >= 0, got {guard}")
    t0 = time.perf_counter()
    K = sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    lo_hz = band_hz[0] if band_hz else 0.0
    if band_hz is not None and not (0 <= band_hz[0] < band_hz[1]):
        raise InputError("band_hz", f"needs 0 <= low < high, got {band_hz}")
    sigma = (2 * np.pi * lo_hz) ** 2 * 0.5 if lo_hz > 0 else -(2 * np.pi * shift_hz) ** 2
    if backend == "auto":
        backend = available_backends()[0]
    nk, nm = norm2_estimate(K), norm2_estimate(M)
    if backend == "pardiso":      # upper triangle only, never the full K - sigma M
        A = upper_shifted(K, M, sigma)
    else:
        A = (K - sigma * M).tocsr()
    heap.release()                # before the factorization sets the peak
    solve, used = factorize(A, backend, indefinite=sigma > 0)
    del A
    t1 = time.perf_counter()
    op = spla.LinearOperator((n, n), matvec=solve, dtype=float)
    v0 = np.random.default_rng(seed).standard_normal(n)
    want = min(int(n_modes), n - 2)
    if guard is None:
        guard = 2 if used == "pardiso" else max(4, want // 2)
    k = min(want + int(guard), n - 2)
    while True:
        nv = min(n - 1, int(ncv) if ncv else 2 * k + 1)
        if nv <= k:
            raise InputError("ncv", f"must exceed the number of Ritz pairs {k}, got {ncv}")
        lam, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=nv,
                              tol=0.0)
        order = np.argsort(lam)
        lam, phi = lam[order], phi[:, order]
        if band_hz is None or lam[-1] >= (2 * np.pi * band_hz[1]) ** 2 or k >= n - 2:
            break
        k = min(2 * k, n - 2)
    t2 = time.perf_counter()
    heap.release()                # ARPACK's work arrays
    n_check = want
    if band_hz is not None:
        f = np.sqrt(np.abs(lam)) / (2 * np.pi)
        keep = (f >= band_hz[0]) & (f <= band_hz[1])
        lam, phi = lam[keep], phi[:, keep]
        n_check = phi.shape[1]
    if phi.shape[1]:
        solve_cols = solve if used != "pardiso" else (
            lambda b: np.column_stack([solve(c) for c in np.asarray(b).T]))  # no k-RHS buffers
        lam, phi, eta = refine(K, M, solve_cols, lam, phi, nk, nm, n_check=n_check)
    else:
        eta = np.zeros(0)
    solve.free()
    if band_hz is None:
        lam, phi, eta = lam[:want], phi[:, :want], eta[:want]
    rigid = np.abs(lam) <= rigid_rtol * nk / nm
    t3 = time.perf_counter()
    return EigenSolution(lam, phi, eta, rigid, nk, nm, used,
                         {"factorization_s": t1 - t0, "eigen_s": t2 - t1, "post_s": t3 - t2},
                         {**solve.info, "ritz_pairs": k, "ncv": nv})
