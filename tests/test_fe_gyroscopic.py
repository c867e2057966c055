"""Gyroscopic matrices (synchrofem.fe.gyroscopic) against closed forms: the overhung rigid
disc on a Timoshenko cantilever (forward / backward whirl as a function of spin speed), speed
independence without gyroscopic terms, the beam element summing to the rigid disc."""

import math

import numpy as np
import pytest

from synchrofem.catalog import materials
from synchrofem.errors import InputError
from synchrofem.fe import beam, gyroscopic
from synchrofem.fe import constraints as con
from synchrofem.fe.complex_eigen import solve_quadratic, whirl_direction
from synchrofem.fe.materials import lame
from synchrofem.fe.system import SystemBuilder

STEEL = materials()["steel"]
L, D_OUT, D_IN = 0.3, 0.03, 0.0
MASS, I_D, I_P = 5.0, 0.02, 0.04          # disc: kg, transverse and polar kg m^2
N_EL = 200


class _Massless:
    youngs_modulus_Pa = STEEL.youngs_modulus_Pa
    poisson_ratio = STEEL.poisson_ratio
    density_kg_m3 = 1e-9


def _rotor(gyro: bool = True):
    sec = beam.hollow_circle(D_OUT, D_IN, STEEL.poisson_ratio)
    b = SystemBuilder(None)
    nodes = b.add_beam((0, 0, 0), (L, 0, 0), sec, _Massless, N_EL, gyroscopic=gyro)
    b.add_rigid_body(nodes[-1], (L, 0, 0), MASS, (I_P, I_D, I_D))
    if gyro:
        b.add_gyroscopic(nodes[-1], gyroscopic.rigid_body(I_P))
    # clamped root; the spin and axial motion are held (lateral modes only)
    b.constrain(lambda n: con.fix(nodes[0], n, "clamp"))
    tip = nodes[1:]
    b.constrain(lambda n: con.fix([d[c] for d in tip for c in (0, 3)], n, "axial+torsion"))
    return b.build(), sec


def _closed_form(sec, omega_spin: float) -> dict:
    """Roots w > 0 of (k11 - m w^2)(k22 - I_d w^2 + s I_p W w) = k12^2, s = +1 forward."""
    e, g = STEEL.youngs_modulus_Pa, lame(STEEL)[1]
    ei, ksga = e * sec.inertia_m4, sec.shear_coefficient * g * sec.area_m2
    flex = np.array([[L ** 3 / (3 * ei) + L / ksga, L ** 2 / (2 * ei)],
                     [L ** 2 / (2 * ei), L / ei]])
    (k11, k12), (_, k22) = np.linalg.inv(flex)
    out = {}
    for s, name in ((1.0, "forward"), (-1.0, "backward")):
        c = [MASS * I_D, -s * MASS * I_P * omega_spin, -(k11 * I_D + k22 * MASS),
             s * k11 * I_P * omega_spin, k11 * k22 - k12 ** 2]
        r = np.roots(c)
        out[name] = np.sort(r[(abs(r.imag) < 1e-6 * abs(r)) & (r.real > 0)].real)
    return out


@pytest.mark.parametrize("spin_rpm", [0.0, 3000.0, 20000.0])
def test_overhung_disc_whirl_matches_closed_form(spin_rpm):
    system, sec = _rotor()
    W = spin_rpm * math.pi / 30
    K, M = system.reduced()
    G = system.reduced_gyroscopic()
    res = solve_quadratic(K, M, W * G, 4)
    w = res.eigenvalues.imag
    idx = whirl_direction(system.T @ res.modes, system.dof_kind, eigenvalues=res.eigenvalues)
    ref = _closed_form(sec, W)
    assert np.max(res.backward_errors) < 1e-10
    fwd = np.sort(w[idx > 0.5])
    bwd = np.sort(w[idx < -0.5])
    if spin_rpm == 0.0:     # no whirl sense at rest: the pairs are degenerate
        allw = np.sort(w)
        want = np.sort(np.concatenate([ref["forward"], ref["backward"]]))
        assert np.allclose(allw, want, rtol=2e-4)
        return
    assert len(fwd) == 2 and len(bwd) == 2
    assert np.allclose(fwd, ref["forward"], rtol=2e-4)
    assert np.allclose(bwd, ref["backward"], rtol=2e-4)
    # gyroscopic stiffening: the forward tilt-dominated mode rises, the backward one falls
    ref0 = _closed_form(sec, 0.0)["forward"]
    assert fwd[1] > ref0[1] * 1.01 and bwd[1] < ref0[1] / 1.01


def test_without_gyroscopic_terms_frequencies_do_not_depend_on_speed():
    system, _ = _rotor(gyro=False)
    K, M = system.reduced()
    f0 = solve_quadratic(K, M, None, 4).frequencies_hz
    assert system.G is None
    _, sec = _rotor()
    ref = _closed_form(sec, 0.0)["forward"] / (2 * np.pi)
    assert np.allclose(np.sort(f0)[::2], ref, rtol=2e-4)


def test_undamped_gyroscopic_eigenvalues_are_purely_imaginary_pairs():
    system, _ = _rotor()
    K, M = system.reduced()
    G = system.reduced_gyroscopic()
    assert abs(G + G.T).max() == 0.0
    res = solve_quadratic(K, M, 1500.0 * G, 6, upper_only=False)
    lam = res.eigenvalues
    assert np.all(np.abs(lam.real) < 1e-8 * np.abs(lam))
    # every eigenvalue comes with its conjugate
    for x in lam:
        assert np.min(np.abs(lam - np.conj(x))) < 1e-8 * abs(x)


def test_beam_element_sums_to_the_rigid_disc_of_its_polar_inertia():
    sec = beam.hollow_circle(0.05, 0.02, 0.3)
    G = gyroscopic.timoshenko_beam((0, 0, 0), (0.1, 0, 0), sec, STEEL)
    R = np.zeros((12, 6))
    R[:6] = np.eye(6)
    R[6:] = np.eye(6)         # the same rotation at both nodes
    Gr = R.T @ G @ R
    ip = STEEL.density_kg_m3 * sec.polar_m4 * 0.1
    assert np.allclose(Gr, gyroscopic.rigid_body(ip), atol=1e-15)
    assert np.allclose(G, -G.T)
    with pytest.raises(InputError, match="spin axis"):
        gyroscopic.timoshenko_beam((0, 0, 0), (0, 0.1, 0), sec, STEEL)
