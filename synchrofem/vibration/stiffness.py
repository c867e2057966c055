"""Linearized stiffness of the mechanism's springs and closed contacts (SI; docs/vibration.md).

**Detent ball on one groove flank.** The flank rises at ``theta`` from the shaft axis, so a
sleeve travel ``x`` relative to the strut lifts the ball by ``y = x tan(theta)`` (the
kinematics of :func:`synchrofem.shift.forces.ball_lift`). The spring force is
``F_sp = P + k y`` (preload ``P``, rate ``k``). Without friction the potential of ``n``
struts is ``U = n (P y + k y^2 / 2)`` and the axial force
``F = dU/dx = n (P tan(theta) + k tan(theta)^2 x)``: the preload gives a constant force (the
frictionless breakthrough load) and, the flank being straight, **no stiffness**; the tangent
stiffness is ``n k tan(theta)^2``. With Coulomb friction ``mu`` on the flank, while the ball
slides out, the force law of :func:`synchrofem.design.detent_fork_force` is
``F = n F_sp (mu + tan theta)/(1 - mu tan theta)`` and

    dF/dx = n k tan(theta) (mu + tan theta) / (1 - mu tan theta)        (axial_one_flank)

(:func:`detent_axial_stiffness`; tests compare it with a numerical derivative of
:func:`synchrofem.shift.forces.detent_force`). Elastically, the ball (massless) sits between
the spring (rate ``k``, radial) and the flank contact (normal stiffness ``k_n``, normal
``n = (sin theta, cos theta)`` in (axial, radial)); eliminating its radial position from
``U = k b^2/2 + k_n (cos(theta) b - n.d)^2/2`` leaves ``U = k_eff (n.d)^2/2`` with
``k_eff = k k_n / (k + k_n cos^2 theta)`` for the sleeve-to-strut displacement ``d``: the 3x3
spring ``k_eff n n^T`` (:func:`one_flank_matrix`), whose axial entry tends to
``k tan^2 theta`` for ``k_n >> k``.

**Ball seated on both flanks (V-groove bottom).** The preload presses the ball on both
flanks, ``2 N cos(theta) = P``, ``N = P / (2 cos theta)``. For small motion both contacts
stay closed while the dynamic force is below the preload's, and the stiffness is that of the
two Hertz contacts: ``sum k_n n_i n_i^T = 2 k_n diag(sin^2 theta, cos^2 theta)`` in
(axial, radial), the radial part in series with the spring (``k``). Here the preload matters
through ``k_n ~ N^(1/3)`` (:func:`two_flank_matrix`).

**Hertz ball on a flat** (:func:`hertz_ball_flat`): ``delta = (9 N^2 / (16 R E*^2))^(1/3)``,
``k_n = dN/d delta = 3 N / (2 delta) = (6 N R E*^2)^(1/3)``,
``1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2`` (Johnson, Contact Mechanics, 4.2).

**Flat end on a flat face** (:func:`flat_punch`): a rigid flat circular punch of radius
``a`` on an elastic half-space, ``k = 2 a E*`` (Boussinesq; independent of the load), used for
the strut end pressing on the ring with ``a = sqrt(A / pi)`` of the contact area ``A``.
"""

from __future__ import annotations

import math

import numpy as np

from synchrofem.errors import InputError, require_nonnegative, require_positive


def effective_modulus(e1_Pa: float, nu1: float, e2_Pa: float, nu2: float) -> float:
    require_positive("youngs_modulus_Pa", (e1_Pa, e2_Pa), "Pa")
    return 1.0 / ((1 - nu1 ** 2) / e1_Pa + (1 - nu2 ** 2) / e2_Pa)


def hertz_ball_flat(force_N: float, radius_m: float, e_star_Pa: float) -> float:
    """Normal contact stiffness dN/d(delta) of a ball pressed on a flat by ``force_N``."""
    require_positive("force_N", force_N, "N")
    require_positive("radius_m", radius_m, "m")
    return (6.0 * force_N * radius_m * e_star_Pa ** 2) ** (1.0 / 3.0)


def flat_punch(area_m2: float, e_star_Pa: float) -> float:
    """Normal stiffness 2 a E* of a flat end of area ``area_m2`` (equivalent radius a)."""
    require_positive("area_m2", area_m2, "m^2")
    return 2.0 * math.sqrt(area_m2 / math.pi) * e_star_Pa


def detent_axial_stiffness(spring_N_m: float, ramp_angle_rad: float, mu: float = 0.0,
                           n_struts: int = 1) -> float:
    """Tangent axial stiffness of ``n_struts`` balls riding one flank (module doc)."""
    require_nonnegative("spring_N_m", spring_N_m, "N/m")
    if not 0.0 < ramp_angle_rad < math.pi / 2:
        raise InputError("ramp_angle_rad", f"must be in (0, pi/2), got {ramp_angle_rad:g}")
    t = math.tan(ramp_angle_rad)
    if mu * t >= 1.0:
        raise InputError("mu", f"mu tan(theta) = {mu * t:.3g} >= 1: the detent locks")
    return n_struts * spring_N_m * t * (mu + t) / (1.0 - mu * t)


def _series(a: float, b: float) -> float:
    return a * b / (a + b) if a > 0 and b > 0 else 0.0


def one_flank_matrix(spring_N_m: float, contact_N_m: float, ramp_angle_rad: float,
                     axial, radial, side: float = 1.0) -> np.ndarray:
    """3x3 spring ``k_eff n n^T`` of a ball on one flank, global axes (module doc);
    ``side`` = +1 / -1 picks the flank (the sign of the axial component of n)."""
    c, s = math.cos(ramp_angle_rad), math.sin(ramp_angle_rad)
    k_eff = spring_N_m * contact_N_m / (spring_N_m + contact_N_m * c * c)
    n = side * s * np.asarray(axial, float) + c * np.asarray(radial, float)
    return k_eff * np.outer(n, n)


def two_flank_matrix(spring_N_m: float, contact_N_m: float, ramp_angle_rad: float,
                     axial, radial) -> np.ndarray:
    """3x3 spring of a ball seated on both flanks, global axes (module doc)."""
    c, s = math.cos(ramp_angle_rad), math.sin(ramp_angle_rad)
    ea, er = np.asarray(axial, float), np.asarray(radial, float)
    k_ax = 2.0 * contact_N_m * s * s
    k_rad = _series(2.0 * contact_N_m * c * c, spring_N_m)
    return k_ax * np.outer(ea, ea) + k_rad * np.outer(er, er)
