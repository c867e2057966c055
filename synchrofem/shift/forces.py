"""Force and torque laws of the shift model: small pure functions of the state (SI).

Fork ramp, detent (strut ball and spring), oil squeeze film between the cones (thesis
eqs 3.34-3.41, corrected: docs/shift.md), cone friction (Coulomb, or the Stribeck-type law of
eqs 3.45-3.46), blocker / dog chamfers. The design formulas come from
:mod:`synchrofem.design`; nothing is re-derived here.
"""

from __future__ import annotations

import math

from synchrofem.design import cone_torque, detent_fork_force, index_torque
from synchrofem.shift.bodies import ShiftParameters


# -- fork ------------------------------------------------------------------------------------
def fork_force(t: float, p: ShiftParameters) -> float:
    """Fork force: linear ramp from ``initial_force_N`` to ``force_N`` in ``ramp_s``."""
    if p.ramp_s <= 0.0 or t >= p.ramp_s:
        return p.force_N
    return p.initial_force_N + (p.force_N - p.initial_force_N) * max(t, 0.0) / p.ramp_s


# -- detent ----------------------------------------------------------------------------------
def ball_lift(x_rel: float, p: ShiftParameters) -> float:
    """Radial ball lift for a sleeve travel ``x_rel`` relative to the struts.

    Virtual work with the breakthrough formula (axial force F_sp tan(theta) without friction)
    fixes the kinematics dy/dx = tan(theta)."""
    return min(max(x_rel, 0.0) * math.tan(p.detent_ramp_angle_rad), p.groove_depth_m)


def spring_force(x_rel: float, p: ShiftParameters) -> float:
    """Detent spring force per strut (preload + stiffness * lift); replaces garbled eq. 3.32."""
    return p.spring_preload_N + p.spring_stiffness_N_m * ball_lift(x_rel, p)


def ball_out(x_rel: float, p: ShiftParameters) -> bool:
    return x_rel >= p.detent_ramp_travel_m


def detent_force(x_rel: float, p: ShiftParameters, out: bool | None = None) -> float:
    """Axial force between sleeve and struts while the sleeve slides over the balls.

    On the groove flank: the breakthrough load of all struts at the current spring force
    (eqs 3.29-3.31 solved for the ball's quasi-static balance); on the land beyond the groove:
    ball friction only, n mu F_sp. ``out`` (from the solver's mode) overrides the geometric
    test so that the force law stays smooth within one solver segment."""
    if not p.detent:
        return 0.0
    f_sp = spring_force(x_rel, p)
    if ball_out(x_rel, p) if out is None else out:
        return p.n_struts * p.detent_mu * f_sp
    return p.n_struts * float(detent_fork_force(f_sp, p.detent_ramp_angle_rad, p.detent_mu))


# -- oil film (eqs 3.34-3.41) ------------------------------------------------------------------
def film_thickness(x_ring: float, p: ShiftParameters) -> float:
    """Normal oil-film thickness h between the cones (eq. 3.35): an axial approach dx closes
    the normal gap by dx sin(alpha); h = h1 when the ring has travelled the free cone gap."""
    return p.film_squeeze_start_m + (p.cone_axial_gap_m - x_ring) * math.sin(p.half_angle_rad)


def land_fraction(p: ShiftParameters) -> float:
    """Fraction of the face length 2b not taken by the n grooves of width 2a."""
    return max(1.0 - p.n_grooves * p.groove_half_width_m / p.half_width_m, 0.0)


def groove_factor(p: ShiftParameters) -> float:
    """k_NC of eq. 3.40, re-derived: n grooves split the face into n+1 lands that each carry a
    squeeze load proportional to (land width)^3, so
    k_NC = (n+1) * (land width / 2b)^3 = land_fraction^3 / (n+1)^2."""
    return land_fraction(p) ** 3 / (p.n_grooves + 1) ** 2


def squeeze_coefficient(h: float, p: ShiftParameters) -> float:
    """Axial squeeze-film damping c (N*s/m), F_axial = c * dx3/dt, for h_min <= h < h1
    (the caller decides that the film carries load: zero for h > h1, eq. 3.40).

    Reynolds squeeze film of a strip 2b wide and 2 pi R long closing at the normal speed
    v sin(alpha): normal load 16 pi eta R b^3 v sin(alpha) / h^3, axial component
    * sin(alpha) (eq. 3.40 with the cube on b/h), summed over the cones."""
    if not p.oil_film:
        return 0.0
    s = math.sin(p.half_angle_rad)
    r = sum(p.mean_radii_m)
    return (groove_factor(p) * 16.0 * math.pi * p.oil_viscosity_Pa_s * r * s * s
            * (p.half_width_m / h) ** 3)


def viscous_torque(slip_rad_s: float, h: float, p: ShiftParameters) -> float:
    """Couette shear torque of the film (eq. 3.34 with the slip speed, on the lands):
    4 pi eta R^3 b slip / h per cone."""
    if not p.oil_film:
        return 0.0
    r3 = sum(r ** 3 for r in p.mean_radii_m)
    return 4.0 * math.pi * p.oil_viscosity_Pa_s * r3 * p.half_width_m * land_fraction(p) \
        * slip_rad_s / h


# -- cone friction ------------------------------------------------------------------------------
def contact_pressure(force_N: float, radius_m: float, p: ShiftParameters) -> float:
    """Mean normal pressure on one face: (F / sin alpha) / (2 pi R * 2b)."""
    return force_N / (math.sin(p.half_angle_rad) * 4.0 * math.pi * radius_m * p.half_width_m)


def stribeck_number(slip_rad_s: float, force_N: float, radius_m: float,
                    p: ShiftParameters) -> float:
    """Hersey-Stribeck number s = eta |slip| / p (dimensionless), the argument of eq. 3.46."""
    pr = contact_pressure(force_N, radius_m, p)
    if pr <= 0.0:
        return math.inf
    return p.oil_viscosity_Pa_s * abs(slip_rad_s) / pr


def stribeck_mu(s: float, mu_solid: float, mu_v: float, s1: float, s2: float) -> float:
    """Eq. 3.45: boundary friction mu_solid for s <= s1, linear to mu_v at s2, mu_v beyond."""
    if s <= s1:
        return mu_solid
    if s >= s2:
        return mu_v
    return mu_solid - (mu_solid - mu_v) * (s - s1) / (s2 - s1)


def cone_friction_torque(force_N: float, slip_rad_s: float, p: ShiftParameters,
                         sign: float | None = None) -> float:
    """Friction torque of all cones for the ring's axial force, signed like the slip (or like
    ``sign``: the solver fixes the sliding direction per mode so that the law stays smooth
    up to the event slip = 0).

    Coulomb: mu F sum(R) / sin(alpha) (:func:`synchrofem.design.cone_torque`). With
    ``p.stribeck`` each face gets mu(s) from its own Stribeck number. The finite-width factor of
    eq. 3.44 (1 + (b/R)^2 sin^2(alpha)/3 - 1 < 2e-5 here) is left out, as in the analytical
    model, so that the two models share one torque law."""
    if force_N <= 0.0:
        return 0.0
    if sign is None:
        sign = 1.0 if slip_rad_s >= 0.0 else -1.0
    if not p.stribeck:
        return sign * float(cone_torque(force_N, p.mu, list(p.mean_radii_m), p.half_angle_rad))
    mu_v = p.mu * p.mu_viscous_ratio
    total = 0.0
    for r in p.mean_radii_m:
        mu = stribeck_mu(stribeck_number(slip_rad_s, force_N, r, p), p.mu, mu_v,
                         p.stribeck_s1, p.stribeck_s2)
        total += float(cone_torque(force_N, mu, r, p.half_angle_rad))
    return sign * total


# -- chamfers (blocker and dog teeth) ------------------------------------------------------------
def chamfer_factors(p: ShiftParameters) -> tuple[float, float, float]:
    """(axial, tangential, k): per unit chamfer normal force while the sleeve slides forward,
    axial = sin(beta) + mu cos(beta) resists the sleeve, tangential = cos(beta) - mu sin(beta)
    turns the part; k = tan(beta) / R_b is the angle turned per unit sleeve travel."""
    b, mu = p.chamfer_angle_rad, p.chamfer_mu
    return (math.sin(b) + mu * math.cos(b), math.cos(b) - mu * math.sin(b),
            math.tan(b) / p.pitch_radius_m)


def blocker_index_torque(force_N: float, p: ShiftParameters) -> float:
    """Index torque of the sleeve's axial force on the blocker chamfers (thesis 2.8)."""
    return float(index_torque(force_N, p.pitch_radius_m, p.chamfer_angle_rad, p.chamfer_mu))
