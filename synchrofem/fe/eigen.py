"""Generalized symmetric eigenproblem K phi = lambda M phi by shift-invert Lanczos.

* Factorization of ``K - sigma M`` (:func:`factorize`): Intel MKL PARDISO through
  ``pypardiso`` (optional dependency; symmetric positive definite, upper triangle) when it is
  installed, SciPy's SuperLU otherwise (``backend="superlu"`` forces it).
* ARPACK (``scipy.sparse.linalg.eigsh``) in shift-invert mode with that factorization.
  The shift is negative, ``sigma = -(2 pi shift_hz)^2``: every eigenvalue of a positive
  semi-definite pencil is >= 0 > sigma, so the modes nearest sigma are exactly the lowest ones,
  rigid modes included, and ``K - sigma M`` is positive definite even for a free body.
* Modes are mass-normalized (phi^T M phi = 1). Every mode's normwise backward error
  ``||K phi - lambda M phi|| / ((||K|| + |lambda| ||M||) ||phi||)`` (2-norms; ||K||_2 and
  ||M||_2 from a few Lanczos steps, which approach the norm from below, so the reported error
  is an upper estimate) is returned.
* A mode is rigid when ``|lambda| <= rigid_rtol * ||K||_2 / ||M||_2`` (default 1e-12: far
  below any flexible mode of a meshed part, far above rounding, documented in docs/modal.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from synchrofem.errors import InputError


def available_backends() -> tuple[str, ...]:
    out = []
    try:
        import pypardiso  # noqa: F401

        out.append("pardiso")
    except Exception:  # pragma: no cover - optional dependency
        pass
    return tuple(out) + ("superlu",)


def factorize(A: sp.spmatrix, backend: str = "auto") -> tuple[Callable, str]:
    """Return (solve(b) -> x, backend name) for a symmetric positive definite ``A``."""
    if backend not in ("auto", "pardiso", "superlu"):
        raise InputError("backend", f"must be auto, pardiso or superlu, got {backend!r}")
    if backend == "auto":
        backend = available_backends()[0]
    if backend == "pardiso":
        import pypardiso

        upper = sp.triu(A, format="csr")
        upper.sort_indices()
        solver = pypardiso.PyPardisoSolver(mtype=2)
        solver.set_iparm(1, 1)
        solver.factorize(upper)

        def solve(b):
            return solver.solve(upper, np.asarray(b, dtype=float))

        return solve, "pardiso"
    lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A",
                   options={"SymmetricMode": True}, diag_pivot_thresh=0.0)
    return lu.solve, "superlu"


def norm2_estimate(A: sp.spmatrix) -> float:
    """||A||_2 of a symmetric matrix from a few Lanczos steps (from below)."""
    n = A.shape[0]
    if n <= 3:
        return float(np.linalg.norm(A.toarray(), 2))
    v0 = np.random.default_rng(0).standard_normal(n)
    w = spla.eigsh(A, k=1, which="LM", tol=1e-4, v0=v0, return_eigenvectors=False,
                   maxiter=500)
    return float(abs(w[0]))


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


def backward_errors(K, M, lam, phi, norm_K, norm_M) -> np.ndarray:
    r = K @ phi - (M @ phi) * lam[None, :]
    return np.linalg.norm(r, axis=0) / ((norm_K + np.abs(lam) * norm_M)
                                        * np.linalg.norm(phi, axis=0))


def _normalize(M, phi):
    return phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))[None, :]


def refine(K, M, solve, lam, phi, norm_K, norm_M, target: float = 1e-12, steps: int = 4):
    """Block inverse iteration plus Rayleigh-Ritz on the converged Ritz vectors.

    ARPACK converges relative to the largest transformed eigenvalue 1/(lambda - sigma), which
    belongs to the rigid modes; one or two steps of ``Y = (K - sigma M)^-1 M Phi`` followed by
    the dense Ritz problem ``Y^T K Y q = lambda Y^T M Y q`` bring every mode's backward error
    to rounding level at the cost of a few extra solves.
    """
    import scipy.linalg as sla

    phi = _normalize(M, phi)
    eta = backward_errors(K, M, lam, phi, norm_K, norm_M)
    n_check = max(1, (2 * phi.shape[1]) // 3)   # the guard vectors need not converge
    for _ in range(steps):
        if eta[:n_check].max() <= target:
            break
        y = np.asarray(solve(M @ phi))
        y = y.reshape(phi.shape)
        q, _ = np.linalg.qr(y)
        kr, mr = q.T @ (K @ q), q.T @ (M @ q)
        lam, z = sla.eigh((kr + kr.T) / 2, (mr + mr.T) / 2)
        phi = _normalize(M, q @ z)
        eta = backward_errors(K, M, lam, phi, norm_K, norm_M)
    return lam, phi, eta


def solve_eigen(K: sp.spmatrix, M: sp.spmatrix, n_modes: int = 10, *, shift_hz: float = 1.0,
                band_hz: tuple[float, float] | None = None, backend: str = "auto",
                rigid_rtol: float = 1e-12, seed: int = 0) -> EigenSolution:
    """Lowest ``n_modes`` modes (or all modes with frequency in ``band_hz``)."""
    n = K.shape[0]
    if int(n_modes) < 1:
        raise InputError("modes", f"must be >= 1, got {n_modes}")
    t0 = time.perf_counter()
    K = sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    lo_hz = band_hz[0] if band_hz else 0.0
    if band_hz is not None and not (0 <= band_hz[0] < band_hz[1]):
        raise InputError("band_hz", f"needs 0 <= low < high, got {band_hz}")
    sigma = (2 * np.pi * lo_hz) ** 2 * 0.5 if lo_hz > 0 else -(2 * np.pi * shift_hz) ** 2
    A = (K - sigma * M).tocsr()
    solve, used = factorize(A, backend)
    t1 = time.perf_counter()
    op = spla.LinearOperator((n, n), matvec=solve, dtype=float)
    v0 = np.random.default_rng(seed).standard_normal(n)
    want = min(int(n_modes), n - 2)
    k = min(want + max(4, want // 2), n - 2)   # guard vectors: the wanted modes converge fast
    while True:
        ncv = min(n - 1, max(2 * k + 1, 24))
        lam, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=ncv,
                              tol=0.0)
        order = np.argsort(lam)
        lam, phi = lam[order], phi[:, order]
        if band_hz is None or lam[-1] >= (2 * np.pi * band_hz[1]) ** 2 or k >= n - 2:
            break
        k = min(2 * k, n - 2)
    if band_hz is None:
        pass
    t2 = time.perf_counter()
    if band_hz is not None:
        f = np.sqrt(np.abs(lam)) / (2 * np.pi)
        keep = (f >= band_hz[0]) & (f <= band_hz[1])
        lam, phi = lam[keep], phi[:, keep]
    nk, nm = norm2_estimate(K), norm2_estimate(M)
    lam, phi, eta = refine(K, M, solve, lam, phi, nk, nm)
    if band_hz is None:
        lam, phi, eta = lam[:want], phi[:, :want], eta[:want]
    rigid = np.abs(lam) <= rigid_rtol * nk / nm
    t3 = time.perf_counter()
    return EigenSolution(lam, phi, eta, rigid, nk, nm, used,
                         {"factorization_s": t1 - t0, "eigen_s": t2 - t1, "post_s": t3 - t2})
