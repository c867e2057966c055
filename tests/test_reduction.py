"""Model reduction (synchrofem.fe.reduction): static condensation reproduces the full static
solution, keeps rigid modes; Craig-Bampton is exact with all interior modes and an upper bound
with fewer; the flexibility on generalized rows equals B K^-1 B^T and, for a floating body, the
equilibrated-load solution plus a rigid motion."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from synchrofem.catalog import Material
from synchrofem.errors import InputError
from synchrofem.fe import shapes
from synchrofem.fe.groups import named_surfaces
from synchrofem.fe.reduction import craig_bampton, flexibility, static_condensation, support_dofs
from synchrofem.fe.solid import solid_model
from synchrofem.fe.system import free_system

STEEL = Material("steel", 7800.0, 210e9, 0.30, 0.0)


@pytest.fixture(scope="module")
def bar():
    mesh = shapes.box(0.03, 0.01, 0.01, 0.006, name="bar")
    solid = solid_model(mesh, {"bar": STEEL})
    faces = named_surfaces(mesh)
    x0 = solid.node_dofs(np.unique(faces["bar:x0"])).ravel()
    x1 = solid.node_dofs(np.unique(faces["bar:x1"])).ravel()
    return solid, x0, x1


def _held(solid, fixed):
    keep = np.setdiff1d(np.arange(solid.ndofs), fixed)
    return keep, solid.K[keep][:, keep].tocsr(), solid.M[keep][:, keep].tocsr()


def test_static_condensation_reproduces_the_full_solution(bar):
    solid, x0, x1 = bar
    keep, K, _ = _held(solid, x0)
    pos = {d: i for i, d in enumerate(keep)}
    b = np.array([pos[d] for d in x1])
    rng = np.random.default_rng(3)
    f = rng.standard_normal((len(keep), 2))                     # loads inside and on x1
    u = spla.spsolve(K.tocsc(), f)
    c = static_condensation(K, b, loads=f)
    ub = np.linalg.solve(c.K, c.f)
    assert np.array_equal(c.boundary, np.sort(b))                # kept in ascending order
    np.testing.assert_allclose(ub, u[c.boundary], rtol=1e-8, atol=1e-12 * np.abs(u).max())
    full = c.recover(ub[:, 0], load_factors=[1.0, 0.0])
    np.testing.assert_allclose(full, u[:, 0], rtol=1e-8, atol=1e-10 * np.abs(u).max())


def test_condensed_free_body_keeps_its_six_rigid_modes(bar):
    solid, x0, x1 = bar
    sysm = free_system(solid)
    R = sysm.rigid_body_vectors()
    c = static_condensation(solid.K, x1)              # one face holds every rigid motion
    Rb = R[c.boundary]
    assert np.abs(c.K @ Rb).max() < 1e-8 * np.abs(c.K).max() * np.abs(Rb).max()
    ev = np.linalg.eigvalsh(c.K)
    assert np.sum(np.abs(ev) < 1e-8 * ev.max()) == 6


def test_craig_bampton_exact_with_all_modes_and_an_upper_bound_with_few():
    mesh = shapes.box(0.02, 0.006, 0.006, 0.006, order=1, name="b")
    solid = solid_model(mesh, {"b": STEEL})
    faces = named_surfaces(mesh)
    x0 = solid.node_dofs(np.unique(faces["b:x0"])).ravel()
    x1 = solid.node_dofs(np.unique(faces["b:x1"])).ravel()
    keep, K, M = _held(solid, x0)
    pos = {d: i for i, d in enumerate(keep)}
    b = np.array([pos[d] for d in x1])
    exact = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)
    n_int = K.shape[0] - len(b)
    cb_all = craig_bampton(K, M, b, n_int)
    assert cb_all.phi.shape[1] == n_int
    got = sla.eigh(cb_all.K, cb_all.M, eigvals_only=True)
    np.testing.assert_allclose(got, exact, rtol=1e-8)          # the whole spectrum


@pytest.fixture(scope="module")
def small_bar():
    mesh = shapes.box(0.03, 0.006, 0.006, 0.003, order=1, name="b")
    solid = solid_model(mesh, {"b": STEEL})
    faces = named_surfaces(mesh)
    return (solid, solid.node_dofs(np.unique(faces["b:x0"])).ravel(),
            solid.node_dofs(np.unique(faces["b:x1"])).ravel())


def test_craig_bampton_bounds_converge_from_above(small_bar):
    solid, x0, x1 = small_bar
    keep, K, M = _held(solid, x0)
    pos = {d: i for i, d in enumerate(keep)}
    b = np.array([pos[d] for d in x1])
    exact = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True, subset_by_index=(0, 5))
    prev = None
    for n in (0, 4, 12, 48):
        cb = craig_bampton(K, M, b, n)
        lam = sla.eigh(cb.K, cb.M, eigvals_only=True)[:6]
        assert np.all(lam >= exact * (1 - 1e-9))                 # Rayleigh-Ritz upper bounds
        err = np.abs(lam / exact - 1).max()
        if prev is not None:
            assert err < prev
        prev = err
    assert prev < 2e-3                                           # 0.1 % at 48 modes
    # recovery: the constraint modes are the identity on the boundary
    np.testing.assert_allclose(cb.psi[cb.boundary], np.eye(len(b)), atol=1e-14)
    assert np.abs(cb.phi[cb.boundary]).max() == 0.0


def test_flexibility_of_a_supported_body_is_B_Kinv_Bt(bar):
    solid, x0, x1 = bar
    keep, K, _ = _held(solid, x0)
    rng = np.random.default_rng(5)
    B = sp.random(7, K.shape[0], density=0.02, random_state=rng, format="csr")
    L = rng.standard_normal((K.shape[0], 2))
    fl = flexibility(K, B, loads=L)
    X = spla.spsolve(K.tocsc(), np.hstack([B.T.toarray(), L]))
    np.testing.assert_allclose(fl.F, (B @ X[:, :7]), rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(fl.H, B @ X[:, 7:], rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(fl.LHL, L.T @ X[:, 7:], rtol=1e-8)
    assert fl.n_rigid == 0


def test_flexibility_of_a_floating_body_solves_equilibrated_loads(bar):
    solid, x0, x1 = bar
    R = free_system(solid).rigid_body_vectors(origin=(0.015, 0.005, 0.005))
    rng = np.random.default_rng(7)
    f = rng.standard_normal(solid.ndofs)
    f -= R @ np.linalg.solve(R.T @ R, R.T @ f)                   # self-equilibrated
    B = sp.identity(solid.ndofs, format="csr")[x1]
    fl = flexibility(solid.K, B, loads=f[:, None], rigid=R)
    # reference: held at a statically determinate support, then rigid motion removed
    s = support_dofs(R)
    keep = np.setdiff1d(np.arange(solid.ndofs), s)
    u = np.zeros(solid.ndofs)
    u[keep] = spla.spsolve(solid.K[keep][:, keep].tocsc(), f[keep])
    u -= R @ np.linalg.solve(R.T @ R, R.T @ u)
    np.testing.assert_allclose(fl.H[:, 0], u[x1], rtol=1e-8, atol=1e-12 * np.abs(u).max())
    assert np.abs(solid.K @ u - f).max() < 1e-8 * np.abs(f).max()
    np.testing.assert_allclose(fl.BR, R[x1], atol=1e-15)
    # the flexibility is symmetric and positive semi-definite
    assert np.allclose(fl.F, fl.F.T, rtol=0, atol=1e-12 * np.abs(fl.F).max())
    assert np.linalg.eigvalsh(fl.F).min() > -1e-10 * np.abs(fl.F).max()


def test_bad_boundary_is_named(bar):
    solid, x0, _ = bar
    with pytest.raises(InputError, match="boundary"):
        static_condensation(solid.K, [solid.ndofs + 5])
    with pytest.raises(InputError, match="B"):
        flexibility(solid.K, sp.identity(3, format="csr"))
