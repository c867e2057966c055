"""Craig-Bampton reduction of a (floating) body onto *generalized* interface coordinates.

The interface coordinates are rows of a sparse operator, ``y = B u`` (m rows), e.g. the
area-weighted mean axial displacement and mean rotation about the shaft axis of contact faces
(:func:`face_rows`, RBE3-like averages), not physical DOFs. The body may float: K (n, n) is
singular with the rigid modes ``rigid`` (n, k) that the interface carries (e.g. the axial
translation and the rotation about the axis) and ``frame`` (n, c), the remaining rigid modes
(lateral translations, tilts) that no interface row controls.

Frame. The uncontrolled rigid modes are removed by the mean-axis (Tisserand / Buckens)
conditions ``C u = 0``, ``C = N^T M``, N = the frame modes M-orthogonalized against the carried
ones, ``N = F - R (R^T M R)^-1 R^T M F``. Hence ``C R = 0`` exactly: every carried rigid motion
is admissible, and every flexible mode of the free body (M-orthogonal to all rigid modes) lies
in null(C), so the free body's flexible spectrum is the spectrum of (K, M) on null(C). For a
load with a lateral resultant the reactions C^T mu are the d'Alembert forces of the rigid
acceleration (inertia relief). Constraint set ``G = [B; C]`` (m + c rows), ``g = [y; 0]``.

Constraint (static interface) modes Psi (n, m): the minimum of u^T K u / 2 subject to
``G u = g``. Stationarity ``K u + G^T Lam = 0``; with the symmetric generalized inverse K^+
(floating: K^+ = Q K_s^-1 Q^T, K_s the body on the statically determinate support
:func:`synchrofem.fe.reduction.support_dofs` of all rigid modes, Q = I - R (R^T R)^-1 R^T, the
construction of :func:`synchrofem.fe.reduction.flexibility`) the solution is
``u = -Z Lam + R_all a`` with ``Z = K^+ G^T``, equilibrium ``R_all^T G^T Lam = 0`` and
``G u = g``, i.e. the small dense saddle-point system

    [[-W, G R_all], [(G R_all)^T, 0]] [Lam; a] = [g; 0],   W = G K^+ G^T = G Z,

nonsingular when G R_all has full column rank (every rigid mode is seen by B or the frame).

Fixed-interface modes Phi (n, p): K phi = omega^2 M phi on null(G), the lowest p, mass
normalized. Shift-invert Lanczos (ARPACK mode 3, M inner product) with the constrained
static operator ``S f = u``, ``K u + G^T Lam = f``, ``G u = 0``: u = K^+ f - Z Lam + R_all a
with the same saddle-point matrix and right-hand side ``[-Z^T f; R_all^T f]`` (one K_s solve
per application). S is symmetric, S M is M-self-adjoint and maps into null(G); its nonzero
eigenvalues are 1 / omega^2. Small models (<= ``DENSE_EIGEN`` DOFs): dense, with an orthonormal
basis of null(G).

Reduced model on (y, q): ``u = Psi y + Phi q``, ``K_r = T^T K T``, ``M_r = T^T M T`` with
T = [Psi, Phi]. Psi^T K Phi = -Lam^T G Phi = 0 (G Phi = 0), so K_r = diag(Psi^T K Psi, Omega^2)
to rounding (kept as computed; :attr:`GeneralizedCB.coupling_residual` reports it). Properties
(tests/test_fe_generalized_cb.py):

* static exactness: for loads ``f = B^T lam`` (work-conjugate to y) the reduced statics
  ``K_yy y = lam`` give exactly the full model's ``y = B u`` (Psi spans the static solutions);
* rigid modes: for y = B R a, Psi y = R a (zero energy, C R = 0), so the reduced mass of the
  rigid motions is R^T M R exactly;
* Rayleigh-Ritz: the reduced eigenvalues bound those of (K, M) on null(C) from above and
  decrease monotonically as modes are added (nested subspaces); with every interior mode they
  are exact.

Solves use :func:`synchrofem.fe.eigen.factorize` (PARDISO when installed, else SuperLU).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem.quadrature import get_quadrature
from skfem.refdom import RefTri

from synchrofem.errors import InputError
from synchrofem.fe.eigen import blas_threads
from synchrofem.fe.reduction import FloatingInverse
from synchrofem.fe.surface import tri6_derivatives, tri6_shape

DENSE_EIGEN = 1500   # models up to this many DOFs get their fixed-interface modes densely
ROTATION_WEIGHTS = ("area", "polar")


# ---- interface rows: axial and torsional face averages -------------------------------------
def _tri_basis(tris: np.ndarray, l2: np.ndarray, l3: np.ndarray):
    """Shape functions and their (l2, l3) derivatives of linear or quadratic triangles."""
    if tris.shape[1] == 6:
        return (tri6_shape(l2, l3),) + tri6_derivatives(l2, l3)
    k = len(l2)
    N = np.stack([1.0 - l2 - l3, l2, l3], axis=-1)
    return N, np.tile([-1.0, 1.0, 0.0], (k, 1)), np.tile([-1.0, 0.0, 1.0], (k, 1))


@dataclass(frozen=True)
class FaceRows:
    """Two interface rows of one face: ``B`` (2, ndofs) = [mean axial displacement (m); mean
    rotation about the x axis (rad)]; ``area_m2`` the face area, ``polar_m4`` = int r^2 dA,
    ``mean_radius_m`` = int r dA / area, ``centre_x_m`` = int x dA / area."""

    B: sp.csr_matrix
    area_m2: float
    polar_m4: float
    mean_radius_m: float
    centre_x_m: float


def face_rows(points: np.ndarray, tris: np.ndarray, dof_of_node: np.ndarray, ndofs: int,
              rotation: str = "area", order: int = 4) -> FaceRows:
    """Rows of the mean axial displacement and mean rotation about the x axis of a face.

    Face: triangles ``tris`` (t, 3 or 6 nodes, meshio order) of ``points``; ``dof_of_node``
    (n_nodes, 3) the DOFs of each node's x, y, z displacement. With u_h = sum_a N_a u_a on the
    curved (isoparametric) face, dA = |X,2 x X,3| dl2 dl3 and r^2 = y^2 + z^2:

    * axial: x_f = (1/A) int u_x dA, row entries int N_a dA / A on the x DOFs (conjugate
      load: a uniform axial traction lam / A);
    * rotation, ``rotation="area"``: theta_f = (1/A) int u_theta / r dA with
      u_theta / r = (y u_z - z u_y) / r^2 (conjugate traction lam e_theta / (r A));
      ``rotation="polar"``: theta_f = int u_theta r dA / int r^2 dA (the RBE3 / distributing
      coupling rotation; conjugate traction lam r e_theta / J, the Saint-Venant torsion
      distribution).

    Both are exact for rigid motions: a translation u = a e_x gives x_f = a, theta_f = 0; a
    rotation u = theta e_x x X gives u_h(X_q) = theta (0, -z_q, y_q) at every quadrature point
    of the isoparametric face (the same map interpolates X and u), so theta_f = theta and
    x_f = 0 whatever the quadrature. ``order``: triangle rule (4 integrates N_a J exactly on
    straight P2 faces)."""
    if rotation not in ROTATION_WEIGHTS:
        raise InputError("rotation", f"must be one of {ROTATION_WEIGHTS}, got {rotation!r}")
    tris = np.asarray(tris, dtype=np.int64)
    if tris.ndim != 2 or tris.shape[1] not in (3, 6) or not len(tris):
        raise InputError("tris", f"needs (t, 3) or (t, 6) triangles, got shape {tris.shape}")
    X, W = get_quadrature(RefTri, order)
    nt, nq = len(tris), len(W)
    l2, l3 = np.tile(X[0], nt), np.tile(X[1], nt)
    N, d2, d3 = _tri_basis(tris, l2, l3)
    Xe = np.repeat(np.asarray(points, float)[tris], nq, axis=0)          # (k, a, 3)
    x = np.einsum("ka,kac->kc", N, Xe)
    J = np.linalg.norm(np.cross(np.einsum("ka,kac->kc", d2, Xe),
                                np.einsum("ka,kac->kc", d3, Xe)), axis=1)
    w = np.tile(W, nt) * J
    r2 = x[:, 1] ** 2 + x[:, 2] ** 2
    area = float(w.sum())
    polar = float(w @ r2)
    if not area > 0:
        raise InputError("tris", "the face has zero area")
    corners = np.asarray(points, float)[tris]
    if np.min(corners[..., 1] ** 2 + corners[..., 2] ** 2) <= (1e-9 * np.sqrt(area)) ** 2:
        raise InputError("tris", "the face touches the x axis: its rotation is undefined")
    if rotation == "area":
        cy, cz, denom = -x[:, 2] / r2, x[:, 1] / r2, area        # weights of u_y, u_z
    else:
        cy, cz, denom = -x[:, 2], x[:, 1], polar
    dofs = np.asarray(dof_of_node)[np.repeat(tris, nq, axis=0)]       # (k, a, 3)
    if np.any(dofs < 0):
        raise InputError("tris", "some face nodes have no DOFs")
    wn = w[:, None] * N                                                # (k, a)
    cols = np.concatenate([dofs[:, :, 1].ravel(), dofs[:, :, 2].ravel(), dofs[:, :, 0].ravel()])
    vals = np.concatenate([(wn * cy[:, None]).ravel() / denom,
                           (wn * cz[:, None]).ravel() / denom, wn.ravel() / area])
    rows = np.concatenate([np.ones(2 * wn.size, np.int64), np.zeros(wn.size, np.int64)])
    B = sp.csr_matrix((vals, (rows, cols)), shape=(2, ndofs))
    B.sum_duplicates()
    B.eliminate_zeros()
    return FaceRows(B, area, polar, float(w @ np.sqrt(r2)) / area, float(w @ x[:, 0]) / area)


def axis_rigid_modes(points: np.ndarray, dof_of_node: np.ndarray, ndofs: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(carried, frame) rigid modes of a solid about the x axis through the origin: carried =
    [translation along x, rotation e_x x X about x] (ndofs, 2), frame = [translations y, z,
    rotations about y, z] (ndofs, 4) (any origin: only their span matters, see the module
    docstring). ``dof_of_node`` (n_nodes, 3): the DOF of each node's x, y, z displacement
    (-1: none), as :class:`synchrofem.fe.solid.SolidModel` has it."""
    dn = np.asarray(dof_of_node)
    ok = dn[:, 0] >= 0
    xyz = np.asarray(points, float)[ok]
    d = dn[ok]
    R = np.zeros((ndofs, 6))
    for c in range(3):
        R[d[:, c], c] = 1.0
        e = np.zeros(3)
        e[c] = 1.0
        rot = np.cross(e, xyz)                       # e_c x X
        for j in range(3):
            R[d[:, j], 3 + c] = rot[:, j]
    return R[:, [0, 3]], R[:, [1, 2, 4, 5]]


# ---- the reduction ----------------------------------------------------------------------------
class _Floating:
    """Solves of the floating (or supported) body: K^+ Y and the constrained statics."""

    def __init__(self, K, G, R_all, backend):
        self.R = R_all
        GR = np.asarray(G @ R_all)
        if np.linalg.matrix_rank(GR) < R_all.shape[1]:
            raise InputError("B", "the interface rows and the frame do not hold every rigid "
                             "mode (G R is rank deficient)")
        try:
            self.inverse = FloatingInverse(K, R_all if R_all.shape[1] else None, backend)
        except RuntimeError as exc:
            raise InputError("rigid", "K on the support of the given rigid modes is singular: "
                             f"rigid + frame must span the null space of K ({exc})") from None
        self.solve = self.inverse.solve
        self.G = G
        self.Z = self.pinv(G.T.toarray())                      # K^+ G^T (n, m + c)
        W = np.asarray(G @ self.Z)
        W = 0.5 * (W + W.T)
        nm, r = W.shape[0], GR.shape[1]
        S = np.zeros((nm + r, nm + r))
        S[:nm, :nm], S[:nm, nm:], S[nm:, :nm] = -W, GR, GR.T
        self.saddle = sla.lu_factor(S)
        self.nm = nm

    def pinv(self, Y: np.ndarray) -> np.ndarray:
        """K^+ Y = Q K_s^-1 Q^T Y (columns of Y)."""
        return self.inverse(Y)

    def constrained(self, g: np.ndarray, f: np.ndarray | None = None) -> np.ndarray:
        """u with K u + G^T Lam = f, G u = g (columns of g and f)."""
        g = np.asarray(g, float).reshape(self.nm, -1)
        rhs = np.vstack([g, np.zeros((self.R.shape[1], g.shape[1]))])
        Kf = 0.0
        if f is not None:
            f = np.asarray(f, float).reshape(self.R.shape[0], -1)
            Kf = self.pinv(f)
            rhs = rhs + np.vstack([-(self.Z.T @ f), self.R.T @ f])
        sol = sla.lu_solve(self.saddle, rhs)
        return Kf - self.Z @ sol[:self.nm] + self.R @ sol[self.nm:]


def _dense_modes(K, M, G, n_modes):
    """Lowest modes of (K, M) on null(G), dense (small models)."""
    Nb = sla.null_space(G.toarray())
    Kn = Nb.T @ (K @ Nb)
    Mn = Nb.T @ (M @ Nb)
    p = min(n_modes, Nb.shape[1])
    with blas_threads(1):          # small dense problems: threads only contend
        lam, v = sla.eigh(0.5 * (Kn + Kn.T), 0.5 * (Mn + Mn.T), subset_by_index=(0, p - 1))
    return lam, Nb @ v


def _sparse_modes(K, M, floating, n_modes, guard, seed):
    n = K.shape[0]
    op = spla.LinearOperator((n, n), dtype=float,
                             matvec=lambda f: floating.constrained(np.zeros(floating.nm), f
                                                                   ).ravel())
    k = min(n_modes + guard, n - floating.nm - 2)
    v0 = floating.constrained(np.zeros(floating.nm),
                              M @ np.random.default_rng(seed).standard_normal(n)).ravel()
    with blas_threads(1):
        lam, phi = spla.eigsh(K, k=k, M=M, sigma=0.0, which="LM", OPinv=op, v0=v0,
                              ncv=min(n - 1, 2 * k + 1), tol=1e-12)
    order = np.argsort(lam)[:n_modes]
    return lam[order], phi[:, order]


@dataclass(frozen=True, eq=False)
class GeneralizedCB:
    """Reduced pencil on (y, q): ``K``, ``M`` ((m + p), (m + p)); ``psi`` (n, m) constraint
    modes, ``phi`` (n, p) fixed-interface modes (M-normalized, B phi = 0, C phi = 0), ``omega``
    their circular frequencies (rad/s); ``B`` (m, n) the interface rows, ``C`` (c, n) the frame
    rows, ``rigid`` (n, k) the carried rigid modes."""

    K: np.ndarray
    M: np.ndarray
    psi: np.ndarray
    phi: np.ndarray
    omega: np.ndarray
    B: sp.csr_matrix
    C: np.ndarray
    rigid: np.ndarray
    eigen_method: str
    timings_s: dict = field(default_factory=dict)

    @property
    def n_interface(self) -> int:
        return self.psi.shape[1]

    @property
    def n_modes(self) -> int:
        return self.phi.shape[1]

    @property
    def K_interface(self) -> np.ndarray:
        """Condensed (Guyan) stiffness on y: the statics of the interface coordinates."""
        m = self.n_interface
        return self.K[:m, :m]

    def recover(self, y: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
        """Full displacement u = Psi y + Phi q."""
        u = self.psi @ np.asarray(y, float)
        if q is not None and self.n_modes:
            u = u + self.phi @ np.asarray(q, float)
        return u

    def rigid_coordinates(self, a: np.ndarray) -> np.ndarray:
        """Reduced coordinates (y, q) of the carried rigid motion R a: (B R a, 0)."""
        return np.concatenate([np.asarray(self.B @ (self.rigid @ np.asarray(a, float))),
                               np.zeros(self.n_modes)])

    @cached_property
    def frequencies_hz(self) -> np.ndarray:
        """Eigenfrequencies of the reduced pencil (the carried rigid modes at ~0)."""
        with blas_threads(1):
            lam = sla.eigh(self.K, self.M, eigvals_only=True)
        return np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)

    @cached_property
    def fixed_interface_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)

    @cached_property
    def coupling_residual(self) -> float:
        """max |Psi^T K Phi| / max |K_yy| (0 in exact arithmetic)."""
        m = self.n_interface
        scale = np.max(np.abs(self.K[:m, :m])) or 1.0
        return float(np.max(np.abs(self.K[:m, m:]), initial=0.0) / scale)

    @cached_property
    def interface_mode_coupling(self) -> np.ndarray:
        """|M_yq| column norms (sqrt(kg) for length coordinates): how strongly each
        fixed-interface mode is driven by interface accelerations (modes of other symmetry,
        e.g. non-axisymmetric ones for axial and torsional faces, give ~0)."""
        m = self.n_interface
        return np.linalg.norm(self.M[:m, m:], axis=0)

    @cached_property
    def effective_mass_fraction(self) -> np.ndarray:
        """(m, p): M_yq[i, j]^2 / M_yy[i, i], the share of coordinate i's inertia that
        mode j carries when coordinate i alone is accelerated (the others held): the modal
        effective mass of a base excitation through that coordinate, relative (each row sums
        to <= 1 over all modes, since M is positive definite)."""
        m = self.n_interface
        d = np.diag(self.M)[:m]
        return self.M[:m, m:] ** 2 / d[:, None]

    def select_modes(self, keep) -> "GeneralizedCB":
        """The same reduction with only the fixed-interface modes ``keep`` (indices): a
        sub-basis, so still a Rayleigh-Ritz model; exact for the interface response when the
        dropped modes are decoupled (M_yq = 0, K_yq = 0: never excited through y)."""
        keep = np.asarray(keep, dtype=np.int64).ravel()
        if len(keep) and (keep.min() < 0 or keep.max() >= self.n_modes):
            raise InputError("keep", f"mode indices must be in [0, {self.n_modes})")
        idx = np.concatenate([np.arange(self.n_interface), self.n_interface + keep])
        return GeneralizedCB(self.K[np.ix_(idx, idx)], self.M[np.ix_(idx, idx)], self.psi,
                             self.phi[:, keep], self.omega[keep], self.B, self.C, self.rigid,
                             self.eigen_method, dict(self.timings_s))


def generalized_craig_bampton(K: sp.spmatrix, M: sp.spmatrix, B: sp.spmatrix, n_modes: int,
                              *, rigid: np.ndarray | None = None,
                              frame: np.ndarray | None = None, backend: str = "auto",
                              eigen: str = "auto", guard: int = 4, seed: int = 0
                              ) -> GeneralizedCB:
    """Craig-Bampton reduction of ``K``, ``M`` (n, n) onto the rows ``B`` (m, n) plus
    ``n_modes`` fixed-interface modes (module docstring). ``rigid`` (n, k): the rigid modes the
    interface carries; ``frame`` (n, c): the other rigid modes, held by mean-axis conditions
    (None: none; K must then be nonsingular up to ``rigid``). ``eigen``: "dense", "sparse"
    (ARPACK shift-invert with ``guard`` extra Ritz pairs) or "auto" (dense up to
    :data:`DENSE_EIGEN` DOFs)."""
    if int(n_modes) < 0:
        raise InputError("n_modes", f"must be >= 0, got {n_modes}")
    if eigen not in ("auto", "dense", "sparse"):
        raise InputError("eigen", f"must be auto, dense or sparse, got {eigen!r}")
    t0 = time.perf_counter()
    K, M, B = sp.csr_matrix(K), sp.csr_matrix(M), sp.csr_matrix(B)
    n = K.shape[0]
    if M.shape != (n, n) or B.shape[1] != n:
        raise InputError("B", f"shapes K {K.shape}, M {M.shape}, B {B.shape} do not match")
    R = np.zeros((n, 0)) if rigid is None else np.asarray(rigid, float).reshape(n, -1)
    Fm = np.zeros((n, 0)) if frame is None else np.asarray(frame, float).reshape(n, -1)
    if R.shape[1] and Fm.shape[1]:
        MR = M @ R
        Fm = Fm - R @ np.linalg.solve(R.T @ MR, MR.T @ Fm)      # M-orthogonal to R
    C = np.asarray((M @ Fm).T)                                  # mean-axis rows (c, n)
    G = sp.vstack([B, sp.csr_matrix(C)]).tocsr()
    m = B.shape[0]
    floating = _Floating(K, G, np.hstack([R, Fm]), backend)
    g = np.zeros((G.shape[0], m))
    g[:m] = np.eye(m)
    psi = floating.constrained(g)
    t1 = time.perf_counter()
    p = min(int(n_modes), n - G.shape[0])
    method = "dense" if eigen == "dense" or (eigen == "auto" and n <= DENSE_EIGEN) else "sparse"
    if p > 0:
        if method == "dense":
            lam, phi = _dense_modes(K, M, G, p)
        else:
            lam, phi = _sparse_modes(K, M, floating, p, int(guard), seed)
        phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))[None, :]
        omega = np.sqrt(np.maximum(lam, 0.0))
    else:
        phi, omega = np.zeros((n, 0)), np.zeros(0)
    t2 = time.perf_counter()
    T = np.hstack([psi, phi])
    Kr = T.T @ (K @ T)
    Mr = T.T @ (M @ T)
    floating.solve.free()
    return GeneralizedCB(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), psi, phi, omega, B, C, R,
                         method, {"constraint_modes_s": t1 - t0,
                                  "fixed_interface_modes_s": t2 - t1,
                                  "projection_s": time.perf_counter() - t2})
