"""First-order quadratic eigen-solver (synchrofem.fe.complex_eigen): damped oscillators in
closed form, shift-invert = dense, whirl classification of circular orbits."""

import numpy as np
import pytest
import scipy.sparse as sp

from synchrofem.fe.complex_eigen import solve_quadratic, solve_quadratic_dense, whirl_direction


@pytest.mark.parametrize("zeta", [0.0, 0.02, 0.5])
def test_damped_oscillator_chain_eigenvalues_are_the_closed_form(zeta):
    # n uncoupled oscillators: lambda = -zeta w +- i w sqrt(1 - zeta^2)
    w = 2 * np.pi * np.array([3.0, 7.0, 11.0, 40.0, 55.0, 90.0])
    n = len(w)
    M = sp.identity(n, format="csr")
    K = sp.diags(w ** 2).tocsr()
    D = sp.diags(2 * zeta * w).tocsr()
    ref = -zeta * w + 1j * w * np.sqrt(1 - zeta ** 2)
    dense = solve_quadratic_dense(K, M, D)
    assert np.allclose(np.sort_complex(dense.eigenvalues), np.sort_complex(ref), rtol=1e-10)
    assert np.allclose(np.sort(dense.damping_ratios), zeta, atol=1e-10)


def test_shift_invert_finds_the_lowest_pairs_of_a_large_chain():
    rng = np.random.default_rng(3)
    n = 120
    k = rng.uniform(1e4, 2e4, n + 1)
    K = sp.diags([k[:-1] + k[1:], -k[1:-1], -k[1:-1]], [0, 1, -1]).tocsr()
    M = sp.diags(rng.uniform(0.5, 1.0, n)).tocsr()
    C = 1e-4 * K + 0.1 * M
    sparse = solve_quadratic(K, M, C, 8)
    dense = solve_quadratic_dense(K, M, C, 8)
    assert np.allclose(sparse.eigenvalues, dense.eigenvalues, rtol=1e-9)
    assert np.max(sparse.backward_errors) < 1e-12


def test_whirl_index_of_circular_orbits():
    kind = np.array([0, 1, 2, 3, 4, 5])
    forward = np.array([0, 1.0, -1j, 0, 0, 0])          # v = cos, w = sin: y -> z
    backward = np.conj(forward)
    assert whirl_direction(forward[:, None], kind)[0] == pytest.approx(1.0)
    assert whirl_direction(backward[:, None], kind)[0] == pytest.approx(-1.0)
    # conjugate eigenvalue flips the sense
    assert whirl_direction(forward[:, None], kind, eigenvalues=[-1j])[0] == pytest.approx(-1.0)
    planar = np.array([0, 1.0, 0.0, 0, 0, 0])
    assert whirl_direction(planar[:, None], kind)[0] == pytest.approx(0.0)
