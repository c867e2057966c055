"""The mixed linear complementarity problem of normal contact with free rigid-body unknowns.

Find the multipliers p (contact pressures at the slave corner nodes) and the free amplitudes a
(rigid-body motions of floating bodies) with::

    g = W p + q + C a,     0 <= p  _|_  g >= 0,     C^T p = e,

W the condensed flexibility of the bodies in the weak-gap space (:mod:`synchrofem.contact.
problem`), q the weak gaps under the applied loads with p = 0, C the weak-gap change of a unit
rigid motion and e the applied resultants those motions must balance (equilibrium of every
floating body). For symmetric positive semi-definite W this is the KKT system of the convex
QP  min 1/2 p^T W p + q^T p  s.t.  p >= 0, C^T p = e  (a = its equality multipliers). There is
no penalty parameter: the solution is exact up to rounding.

Solver: primal-dual active set (semi-smooth Newton on min(p, c g) = 0, c = 1 / diag(W) in
pressure units): for a trial active set A solve the equality system

    [W_AA  C_A] [p_A]   [-q_A]
    [C_A^T  0 ] [ a ] = [  e ],   p_I = 0,

then A <- {j : p_j > c_j g_j}; stop when A repeats. Warm starts (the previous load level)
converge in one or two steps. The factorization of each KKT matrix can be kept in a caller's
``cache`` (keyed by the active set): repeated solves with the same active set (a load path
that scales a fixed contact patch) cost one back-substitution. PDAS has no global convergence
guarantee; if the active set cycles (a partial patch with nearly free rigid motions, e.g. a
floating intermediate ring that can rock between two cones), a Mehrotra predictor-corrector
interior-point method for the QP takes over (convergent for convex QPs whatever the active
set), followed by the exact solution on its active set and PDAS steps from there
("crossover"), keeping the best. :func:`_primal_active_set` (Nocedal & Wright, alg. 16.3) is
the exact finite method used as a reference in the tests. Every KKT system is solved scaled
(unit diagonal in the multipliers, unit columns of C).

Residuals reported with every solution (:class:`LCPSolution`): the complementarity residual
``max_j |min(p_j, c_j g_j)| / max(p)`` (dimensionless, 0 at an exact solution), the largest
penetration ``-min(c g) / max(p)``, and the equilibrium residual ``|C^T p - e| / |e|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import nnls

from synchrofem.errors import InputError


@dataclass(frozen=True)
class LCPSolution:
    p: np.ndarray
    a: np.ndarray
    g: np.ndarray
    active: np.ndarray            # bool (m,)
    iterations: int
    method: str                   # "pdas" | "interior point + active set" | ...
    complementarity: float        # max |min(p, c g)| / max p
    penetration: float            # max(0, -min c g) / max p
    equilibrium: float            # |C^T p - e| / |e|


def _scaled(W, cache):
    """(D W D, D) with D = diag(1 / sqrt(diag W)), kept in ``cache`` when given."""
    if cache is not None and "scaled" in cache and cache["scaled"][0] is W:
        return cache["scaled"][1:]
    dp = 1.0 / np.sqrt(np.maximum(np.diag(W), 1e-300))
    Ws = W * dp[:, None] * dp[None, :]
    if cache is not None:
        cache["scaled"] = (W, Ws, dp)
    return Ws, dp


def _kkt(W, C, A, cache=None):
    """KKT matrix of the active set A, symmetrically scaled to unit diagonal in the
    multipliers and unit column norms in the rigid amplitudes (pressures in Pa, weak gaps in
    m^3 and rigid motions in m differ by twenty orders of magnitude): returns (idx, K, d)
    with K = diag(d) KKT diag(d)."""
    idx = np.flatnonzero(A)
    k = len(idx)
    r = C.shape[1]
    Ws, dall = _scaled(W, cache)
    dp = dall[idx]
    K = np.empty((k + r, k + r))
    K[:k, :k] = np.take(np.take(Ws, idx, axis=0), idx, axis=1)
    if r:
        K[k:, k:] = 0.0
    d = dp
    if r:
        Cs = C[idx] * dp[:, None]
        da = 1.0 / np.maximum(np.linalg.norm(Cs, axis=0), 1e-300)
        K[:k, k:] = Cs * da[None, :]
        K[k:, :k] = K[:k, k:].T
        d = np.concatenate([dp, da])
    return idx, K, d


def _solve_active(W, q, C, e, A, cache):
    key = np.packbits(A).tobytes() if cache is not None else None
    if key is not None and key in cache:
        idx, lu, d = cache[key]
    else:
        idx, K, d = _kkt(W, C, A, cache)
        lu = sla.lu_factor(K, overwrite_a=True, check_finite=False)
        if key is not None:
            cache[key] = (idx, lu, d)
    rhs = np.concatenate([-q[idx], e]) * d
    z = sla.lu_solve(lu, rhs, check_finite=False) * d
    p = np.zeros(len(q))
    p[idx] = z[:len(idx)]
    return p, z[len(idx):]


def residuals(W, q, C, e, p, a):
    """(g, complementarity, penetration, equilibrium) of a candidate solution."""
    g = W @ p + q + (C @ a if C.shape[1] else 0.0)
    c = 1.0 / np.maximum(np.diag(W), 1e-300)
    scale = max(float(np.max(p)), 1e-300)
    comp = float(np.max(np.abs(np.minimum(p, c * g)))) / scale
    pen = max(0.0, -float(np.min(c * g))) / scale
    eq = (float(np.linalg.norm(C.T @ p - e)) / max(float(np.linalg.norm(e)), 1e-300)
          if C.shape[1] else 0.0)
    return g, comp, pen, eq


def solve_mixed_lcp(W, q, C=None, e=None, *, active=None, cache: dict | None = None,
                    max_iter: int = 50) -> LCPSolution:
    """Solve the mixed LCP (module docstring). ``active`` (bool (m,)) warm-starts the active
    set (default: every multiplier); ``cache`` (a dict the caller keeps) stores the KKT
    factorizations by active set."""
    W = np.asarray(W, float)
    q = np.asarray(q, float)
    m = len(q)
    C = np.zeros((m, 0)) if C is None else np.asarray(C, float).reshape(m, -1)
    e = np.zeros(C.shape[1]) if e is None else np.asarray(e, float).ravel()
    if W.shape != (m, m) or len(e) != C.shape[1]:
        raise InputError("lcp", f"inconsistent shapes W {W.shape}, q {q.shape}, C {C.shape}, "
                         f"e {e.shape}")
    c = 1.0 / np.maximum(np.diag(W), 1e-300)
    A = np.ones(m, bool) if active is None else np.asarray(active, bool).copy()
    if not A.any():
        A[:] = True
    seen = set()
    for it in range(1, max_iter + 1):
        try:
            p, a = _solve_active(W, q, C, e, A, cache)
        except (np.linalg.LinAlgError, ValueError):
            break
        g = W @ p + q + (C @ a if C.shape[1] else 0.0)
        new = p > c * g
        if np.array_equal(new, A):
            g, comp, pen, eq = residuals(W, q, C, e, p, a)
            return LCPSolution(p, a, g, A, it, "pdas", comp, pen, eq)
        key = np.packbits(new).tobytes()
        if key in seen or not new.any():
            break
        seen.add(key)
        A = new
    return _robust(W, q, C, e, cache)


def _interior_point(W, q, C, e, tol: float = 1e-11, max_iter: int = 80):
    """Mehrotra predictor-corrector for min 1/2 p^T W p + q^T p, C^T p = e, p >= 0 (convex: W
    symmetric positive semi-definite), in scaled variables (unit diagonal of W, unit columns
    of C, unit right-hand side). Returns (p, a) with complementarity ~ ``tol``; converges
    whatever the active set, in 20-40 steps."""
    m, r = len(q), C.shape[1]
    dp = 1.0 / np.sqrt(np.maximum(np.diag(W), 1e-300))
    Ws = W * dp[:, None] * dp[None, :]
    qs = q * dp
    Cs = C * dp[:, None]
    da = 1.0 / np.maximum(np.linalg.norm(Cs, axis=0), 1e-300) if r else np.zeros(0)
    Cs = Cs * da[None, :]
    es = e * da
    kappa = max(np.abs(qs).max(initial=0.0), np.abs(es).max(initial=0.0), 1e-300)
    qs, es = qs / kappa, es / kappa
    x, g, y = np.ones(m), np.ones(m), np.zeros(r)
    for _ in range(max_iter):
        rd = Ws @ x + qs + Cs @ y - g
        rp = Cs.T @ x - es
        mu = x @ g / m
        if mu < tol and np.abs(rd).max() < tol and np.abs(rp).max(initial=0.0) < tol:
            break
        K = np.zeros((m + r, m + r))
        K[:m, :m] = Ws + np.diag(g / x)
        K[:m, m:] = Cs
        K[m:, :m] = Cs.T
        lu = sla.lu_factor(K, check_finite=False)

        def step(rc):
            z = sla.lu_solve(lu, np.concatenate([-rd - rc / x, -rp]), check_finite=False)
            dx = z[:m]
            return dx, z[m:], (-rc - g * dx) / x

        def length(v, dv):
            neg = dv < 0
            return min(1.0, float(np.min(-v[neg] / dv[neg]))) if neg.any() else 1.0
        dx, dy, dg = step(x * g)                                  # affine predictor
        ap, ad = length(x, dx), length(g, dg)
        mu_aff = (x + ap * dx) @ (g + ad * dg) / m
        sigma = (mu_aff / mu) ** 3
        dx, dy, dg = step(x * g + dx * dg - sigma * mu)           # corrector
        ap, ad = 0.995 * length(x, dx), 0.995 * length(g, dg)
        x, y, g = x + ap * dx, y + ad * dy, g + ad * dg
    return x * dp * kappa, y * da * kappa


def _robust(W, q, C, e, cache, max_iter: int = 30) -> LCPSolution:
    """Interior point, then the exact solution on its active set (crossover) and PDAS steps
    from there; the best of these by complementarity residual."""
    p, a = _interior_point(W, q, C, e)
    g = W @ p + q + (C @ a if C.shape[1] else 0.0)
    best = LCPSolution(p, a, g, p > (1.0 / np.maximum(np.diag(W), 1e-300)) * g, 0,
                       "interior point", *residuals(W, q, C, e, p, a)[1:])
    A = best.active.copy()
    for it in range(1, max_iter + 1):
        try:
            pe, ae = _solve_active(W, q, C, e, A, cache)
        except (np.linalg.LinAlgError, ValueError):
            break
        g, comp, pen, eq = residuals(W, q, C, e, pe, ae)
        if comp < best.complementarity:
            best = LCPSolution(pe, ae, g, A.copy(), it, "interior point + active set", comp,
                               pen, eq)
        new = pe > (1.0 / np.maximum(np.diag(W), 1e-300)) * g
        if np.array_equal(new, A):
            break
        A = new
    return best


def _primal_active_set(W, q, C, e, max_iter: int | None = None) -> LCPSolution:
    """Exact active-set method for min 1/2 p^T W p + q^T p, p >= 0, C^T p = e (W symmetric
    positive definite on the feasible set)."""
    m = len(q)
    r = C.shape[1]
    if r:
        p, res = nnls(C.T, e, maxiter=50 * m)
        if res > 1e-9 * max(np.linalg.norm(e), 1e-300):
            raise InputError("contact", "no contact pressure can balance the applied load "
                             f"(equilibrium residual {res:.3g}); the bodies are not supported")
    else:
        p = np.zeros(m)
    free = p > 0
    if not free.any():
        free[np.argmin(q)] = True
    max_iter = max_iter or 20 * m + 100
    for it in range(1, max_iter + 1):
        idx, K, dd = _kkt(W, C, free)
        grad = W @ p + q
        rhs = np.concatenate([-grad[idx], np.zeros(r)]) * dd
        z = np.linalg.lstsq(K, rhs, rcond=None)[0] * dd
        d = np.zeros(m)
        d[idx] = z[:len(idx)]
        if np.linalg.norm(d) <= 1e-13 * max(np.linalg.norm(p), 1e-300):
            a = z[len(idx):]
            g = grad + (C @ a if r else 0.0)
            blocked = np.flatnonzero(~free)
            if not len(blocked) or g[blocked].min() >= -1e-12 * max(np.abs(g).max(), 1e-300):
                g, comp, pen, eq = residuals(W, q, C, e, p, a)
                return LCPSolution(p, a, g, free.copy(), it, "primal active set", comp, pen, eq)
            free[blocked[np.argmin(g[blocked])]] = True
            continue
        neg = np.flatnonzero((d < 0) & free)
        step, block = 1.0, -1
        if len(neg):
            ratios = -p[neg] / d[neg]
            k = int(np.argmin(ratios))
            if ratios[k] < 1.0:
                step, block = float(ratios[k]), int(neg[k])
        p = p + step * d
        if block >= 0:
            p[block] = 0.0
            free[block] = False
    raise InputError("contact", f"the contact problem did not converge in {max_iter} "
                     "active-set steps")
