"""Gyroscopic matrices of spinning rotors (per unit spin speed, spin axis = x).

A rotor spinning at ``Omega`` about x obeys, in the inertial (stationary) frame and for small
lateral motion,

    M q'' + (C + Omega G) q' + K q = f,      G = -G^T,

with ``G`` built here per unit spin (multiply by Omega in rad/s).

* **Rigid disc / rigid body** (:func:`rigid_body`). With polar inertia ``I_p`` about the spin
  axis and small tilts ``theta_y``, ``theta_z`` the spin axis points along
  ``e_x + theta_z e_y - theta_y e_z`` (``e_x' = e_x + theta x e_x``), so the angular momentum
  is ``H = I_p Omega (e_x + theta_z e_y - theta_y e_z) + I_d (theta_y' e_y + theta_z' e_z)``
  and ``dH/dt = M`` gives

      I_d theta_y'' + I_p Omega theta_z' = M_y,      I_d theta_z'' - I_p Omega theta_y' = M_z,

  i.e. ``G[ry, rz] = +I_p``, ``G[rz, ry] = -I_p`` on the node's rotation DOFs (4, 5).
* **Timoshenko beam** (:func:`timoshenko_beam`), the element of :mod:`synchrofem.fe.beam`
  (rotations interpolated linearly, ``N_1 = 1 - s/L``, ``N_2 = s/L``): the same density of
  angular momentum per unit length, ``rho J`` (``J`` = polar area moment), integrated with
  the element's own interpolation,

      G[ry_a, rz_b] = + rho J int N_a N_b ds = + rho J L/6 [[2, 1], [1, 2]]_ab,
      G[rz_a, ry_b] = - rho J L/6 [[2, 1], [1, 2]]_ab,

  the consistent counterpart of the element's rotary-inertia mass ``rho I L/6 [[2,1],[1,2]]``
  (``J = 2 I`` for a circular section). Summed over a rigid rotation of the element it gives
  the rigid-disc matrix with ``I_p = rho J L``. Beams along x only (the spin axis).
* **Solid tetrahedra**: not provided (the Coriolis matrix ``2 Omega int rho N^T S N dV`` of a
  solid belongs to the rotating frame, where spin softening and centrifugal stress
  stiffening also enter; the synchronizer's rotating parts are rigid bodies and beams).

Verified in tests/test_fe_gyroscopic.py: the overhung rigid disc on a Timoshenko cantilever
against the closed-form whirl equation ``(k11 - m w^2)(k22 - I_d w^2 +- I_p Omega w) = k12^2``
(forward whirl stiffened, backward softened), speed independence without ``G``, purely
imaginary eigenvalues of the undamped gyroscopic system, the beam element summing to the
rigid disc.
"""

from __future__ import annotations

import numpy as np

from synchrofem.errors import InputError, require_nonnegative
from synchrofem.fe.beam import Section

RY, RZ = 4, 5


def rigid_body(polar_kgm2: float) -> np.ndarray:
    """6x6 gyroscopic matrix per unit spin of a rigid body spinning about x."""
    require_nonnegative("polar_kgm2", polar_kgm2, "kg m^2")
    G = np.zeros((6, 6))
    G[RY, RZ] = float(polar_kgm2)
    G[RZ, RY] = -float(polar_kgm2)
    return G


def timoshenko_beam(x1, x2, section: Section, mat) -> np.ndarray:
    """12x12 gyroscopic matrix per unit spin of a beam element from ``x1`` to ``x2`` on the
    x axis (module doc)."""
    d = np.asarray(x2, float) - np.asarray(x1, float)
    length = float(np.linalg.norm(d))
    if length <= 0 or np.linalg.norm(d[1:]) > 1e-9 * length:
        raise InputError("beam", "gyroscopic beams must lie along the spin axis x")
    c = float(mat.density_kg_m3) * section.polar_m4 * length / 6.0 * np.array([[2.0, 1.0],
                                                                              [1.0, 2.0]])
    G = np.zeros((12, 12))
    for a in range(2):
        for b in range(2):
            G[6 * a + RY, 6 * b + RZ] = c[a, b]
            G[6 * a + RZ, 6 * b + RY] = -c[a, b]
    return G
