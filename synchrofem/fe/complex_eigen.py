"""Quadratic eigenproblems ``(lambda^2 M + lambda D + K) q = 0`` of damped or gyroscopic
systems (``D = C + Omega G``), solved in first-order form.

With the state ``z = (q, lambda q)`` the problem is the linear pencil

    A z = lambda B z,     A = [[0, I], [-K, -D]],     B = [[I, 0], [0, M]].

**Shift-invert** (:func:`solve_quadratic`): the eigenvalues nearest a real shift ``sigma``
are the largest ``mu = 1/(lambda - sigma)`` of ``(A - sigma B)^-1 B``. The 2n x 2n solve is
done by block elimination with one sparse LU of an n x n matrix: for
``(A - sigma B) x = b``, ``x_2 = b_1 + sigma x_1`` and

    P(sigma) x_1 = -b_2 - (D + sigma M) b_1,      P(sigma) = K + sigma D + sigma^2 M,

so ARPACK (:func:`scipy.sparse.linalg.eigs`) only needs solves with the factor of
``P(sigma)`` (real for a real shift; ``sigma < 0`` keeps it non-singular for free systems
whose K is singular). ``lambda = sigma + 1/mu``. :func:`solve_quadratic_dense` solves small
problems with LAPACK's generalized eigensolver on the same pencil.

For an undamped gyroscopic system (``D = Omega G``, ``G`` skew, ``K``, ``M`` symmetric
positive definite) the eigenvalues are purely imaginary pairs ``+- i w`` (the energy
``q'^T M q' + q^T K q`` is conserved, since ``q'^T G q' = 0``); ``w`` are the whirl
frequencies. Each result reports its normwise backward error
``||(lambda^2 M + lambda D + K) q|| / ((|lambda|^2 ||M|| + |lambda| ||D|| + ||K||) ||q||)``
(Frobenius norms of the matrices: an upper bound of the 2-norm error up to sqrt(n)).

:func:`whirl_direction` classifies a lateral mode of a rotor spinning about +x: with
``q(t) = Re(q e^{i w t})``, ``w > 0``, a node's orbit (``v = u_y``, ``w_z = u_z``) turns in
the sense of the spin (from y to z) when ``Im(conj(v) w_z) < 0`` (a circular forward orbit
``v = cos wt``, ``w_z = sin wt`` has ``v = 1``, ``w_z = -i``). The tilts add
``(theta_z, -theta_y)`` as the slope of ``(v, w_z)``. The sum over nodes, normalized by the
lateral amplitude, is +1 for a pure forward circular whirl and -1 for a backward one.

Verified in tests/test_fe_complex_eigen.py (dense = shift-invert; a damped single-DOF
oscillator ``lambda = -zeta w +- i w sqrt(1 - zeta^2)``; purely imaginary pairs for a
gyroscopic rotor) and tests/test_fe_gyroscopic.py (overhung disc closed form).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from synchrofem.errors import InputError


@dataclass(frozen=True, eq=False)
class QuadraticModes:
    """Eigenvalues (complex, sorted by |Im| then Re; only Im >= 0 of each conjugate pair
    when ``upper_only``) and right eigenvectors ``modes`` (n, k) in the coordinates of the
    matrices given."""

    eigenvalues: np.ndarray
    modes: np.ndarray
    backward_errors: np.ndarray

    @cached_property
    def frequencies_hz(self) -> np.ndarray:
        """Damped frequencies |Im lambda| / (2 pi)."""
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @cached_property
    def damping_ratios(self) -> np.ndarray:
        """-Re lambda / |lambda| (0 for a zero eigenvalue)."""
        mag = np.abs(self.eigenvalues)
        return np.where(mag > 0, -self.eigenvalues.real / np.where(mag > 0, mag, 1.0), 0.0)


def _check(K, M, D):
    n = K.shape[0]
    for name, A in (("K", K), ("M", M), ("D", D)):
        if A is not None and A.shape != (n, n):
            raise InputError(name, f"must be {n} x {n}, got {A.shape}")
    return n


def _norm(A) -> float:
    if A is None:
        return 0.0
    return float(spla.norm(A) if sp.issparse(A) else np.linalg.norm(A))


def backward_errors(K, M, D, lam, Q) -> np.ndarray:
    """Normwise backward error of every pair (module doc)."""
    nk, nm, nd = _norm(K), _norm(M), _norm(D)
    out = np.empty(len(lam))
    for j, (lj, q) in enumerate(zip(lam, Q.T)):
        r = K @ q + lj * (D @ q if D is not None else 0.0) + lj * lj * (M @ q)
        scale = (abs(lj) ** 2 * nm + abs(lj) * nd + nk) * np.linalg.norm(q)
        out[j] = np.linalg.norm(r) / scale if scale > 0 else 0.0
    return out


def _select(lam, Z, n, n_pairs, upper_only):
    Q = Z[:n]
    order = np.lexsort((lam.real, np.round(np.abs(lam.imag), 9), np.round(np.abs(lam), 6)))
    lam, Q = lam[order], Q[:, order]
    if upper_only:
        keep = lam.imag >= -1e-9 * np.maximum(np.abs(lam), 1.0)
        # a real eigenvalue (overdamped or zero) is kept once per value
        lam, Q = lam[keep], Q[:, keep]
    if n_pairs is not None:
        lam, Q = lam[:n_pairs], Q[:, :n_pairs]
    norms = np.linalg.norm(Q, axis=0)
    return lam, Q / np.where(norms > 0, norms, 1.0)


def solve_quadratic_dense(K, M, D=None, n_pairs: int | None = None,
                          upper_only: bool = True) -> QuadraticModes:
    """All eigenpairs of a small problem (dense LAPACK ``ggev`` on the first-order pencil),
    lowest |lambda| first; ``upper_only``: one of each conjugate pair (Im >= 0)."""
    K = np.asarray(K.todense() if sp.issparse(K) else K, float)
    M = np.asarray(M.todense() if sp.issparse(M) else M, float)
    D = None if D is None else np.asarray(D.todense() if sp.issparse(D) else D, float)
    n = _check(K, M, D)
    Dm = np.zeros((n, n)) if D is None else D
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -Dm]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    lam, Z = sla.eig(A, B)
    ok = np.isfinite(lam)
    lam, Q = _select(lam[ok], Z[:, ok], n, n_pairs, upper_only)
    return QuadraticModes(lam, Q, backward_errors(K, M, D, lam, Q))


def solve_quadratic(K, M, D=None, n_pairs: int = 10, *, shift: float = -2 * np.pi,
                    upper_only: bool = True, tol: float = 0.0) -> QuadraticModes:
    """The ``n_pairs`` eigenpairs nearest the real ``shift`` (rad/s; default -2 pi, below every
    eigenvalue of interest) by shift-invert ARPACK on the first-order pencil (module doc)."""
    K, M = sp.csc_matrix(K), sp.csc_matrix(M)
    D = None if D is None else sp.csc_matrix(D)
    n = _check(K, M, D)
    k = 2 * int(n_pairs) + 2
    if k >= 2 * n - 1:
        return solve_quadratic_dense(K, M, D, n_pairs, upper_only)
    s = float(shift)
    Dm = D if D is not None else sp.csc_matrix((n, n))
    P = (K + s * Dm + s * s * M).tocsc()
    lu = spla.splu(P)
    DsM = (Dm + s * M).tocsr()

    def matvec(x):
        b1, b2 = x[:n], M @ x[n:]            # b = B x
        y1 = lu.solve(np.asarray(-b2 - DsM @ b1, dtype=float))
        return np.concatenate([y1, b1 + s * y1])

    op = spla.LinearOperator((2 * n, 2 * n), matvec=matvec, dtype=float)
    v0 = np.random.default_rng(0).standard_normal(2 * n)     # reproducible start vector
    mu, Z = spla.eigs(op, k=k, which="LM", tol=tol, v0=v0)
    lam = s + 1.0 / mu
    lam, Q = _select(lam, Z, n, n_pairs, upper_only)
    return QuadraticModes(lam, Q, backward_errors(K, M, D, lam, Q))


def whirl_direction(modes: np.ndarray, dof_kind: np.ndarray, *, eigenvalues=None
                    ) -> np.ndarray:
    """Whirl index in [-1, 1] per mode (+1 forward, -1 backward; module doc) from complex
    modes (n, k) whose DOF kinds are ``dof_kind`` (0..5 = ux..rz). For eigenvalues with
    negative imaginary part the sense is flipped (the conjugate pair)."""
    kind = np.asarray(dof_kind)
    Q = np.atleast_2d(np.asarray(modes))
    if Q.shape[0] != len(kind):
        Q = Q.T
    v, w = Q[kind == 1], Q[kind == 2]
    ty, tz = Q[kind == 4], Q[kind == 5]
    num = -np.sum(np.imag(np.conj(v) * w), axis=0) - np.sum(np.imag(np.conj(tz) * -ty), axis=0)
    den = 0.5 * (np.sum(np.abs(v) ** 2 + np.abs(w) ** 2, axis=0)
                 + np.sum(np.abs(ty) ** 2 + np.abs(tz) ** 2, axis=0))
    idx = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    if eigenvalues is not None:
        idx = idx * np.where(np.asarray(eigenvalues).imag < 0, -1.0, 1.0)
    return idx
