"""Design formulas of thesis section 2.8: cone torque, index torque, detent breakthrough load,
blocking and self-locking conditions.

All functions are pure and broadcast over numpy arrays.

Derivations (the extracted thesis text garbles some of these):

* **Cone torque.** An axial force F pressing a cone of half-angle alpha gives, for a thin face,
  the normal force N = F / sin(alpha) (the friction component along the generatrix is neglected,
  as in the thesis's eq. for T_C). The friction torque of one face of mean radius R is
  mu N R = mu F R / sin(alpha). In a multi-cone synchronizer every friction face carries the same
  axial force, so the torques add: T_C = mu F sum(R_i) / sin(alpha).
  For a face of finite length w along the generatrix under uniform pressure, the radius varies
  as R + s sin(alpha), and integrating mu p r dA gives the factor (1 + (w/R)^2 sin^2(alpha)/12);
  the thesis's eq. 3.44 writes it (1 + (b/R)^2 sin^2(alpha)/3) with b = w/2 the half-length.
  It is available through ``face_width_m`` (= w) and changes the torque by < 1e-4 here.
* **Index torque.** The sleeve pushes the blocker chamfer (face at angle beta from the shaft axis,
  roof angle 2 beta) with axial force F. The normal force on the chamfer has axial component
  N (sin beta + mu_b cos beta) = F while sliding, and the tangential force it leaves is
  N (cos beta - mu_b sin beta); at the pitch radius R_b this is the torque that tries to turn the
  ring out of the blocking position: T_I = F R_b (1 - mu_b tan beta) / (tan beta + mu_b).
* **Detent breakthrough.** The detent ball presses with spring force F_sp on a groove flank of
  angle theta; the axial force to push it out is F_sp (mu + tan theta) / (1 - mu tan theta) per
  strut, and n_struts times that for the sleeve (the breakthrough load, BTL).
* **Blocking**: the ring blocks the sleeve while the speeds differ only if T_C > T_I.
* **Self-locking**: the cone releases after synchronization only if mu <= tan(alpha).
"""

from __future__ import annotations

import numpy as np

from synchrofem.errors import require_positive, require_range, warn


def cone_torque(force_N, mu, mean_radii_m, half_angle_rad, face_width_m=None):
    """Friction torque of one or more friction cones under axial force ``force_N``.

    ``mean_radii_m`` is a scalar or a sequence (summed over its last axis: one radius per
    friction face). ``face_width_m`` (face length along the generatrix) adds the
    uniform-pressure width correction 1 + (w/R)^2 sin^2(alpha)/12.
    """
    require_range("half_angle_rad", half_angle_rad, 0.0, np.pi / 2, "rad", low_open=True,
                  high_open=True)
    radii = np.asarray(mean_radii_m, dtype=float)
    sin_a = np.sin(half_angle_rad)
    if face_width_m is None:
        r_sum = radii.sum(axis=-1) if radii.ndim else radii
    else:
        corr = 1.0 + (np.asarray(face_width_m) / radii) ** 2 * sin_a ** 2 / 12.0
        r_sum = (radii * corr).sum(axis=-1) if radii.ndim else radii * corr
    return mu * np.asarray(force_N, dtype=float) * r_sum / sin_a


def index_torque(force_N, pitch_radius_m, chamfer_angle_rad, mu_blocker):
    """Torque the sleeve's axial force exerts on the blocker chamfers (thesis 2.8)."""
    require_range("chamfer_angle_rad", chamfer_angle_rad, 0.0, np.pi / 2, "rad",
                  low_open=True, high_open=True)
    t = np.tan(chamfer_angle_rad)
    return np.asarray(force_N, dtype=float) * pitch_radius_m * (1.0 - mu_blocker * t) / (
        t + mu_blocker)


def detent_fork_force(spring_force_N, ramp_angle_rad, mu):
    """Axial force to push one detent ball out of its groove (flank angle ``ramp_angle_rad``)."""
    t = np.tan(ramp_angle_rad)
    denom = 1.0 - mu * t
    if np.any(np.asarray(denom) <= 0):
        raise ValueError("detent locks: mu * tan(theta) >= 1 (no finite breakthrough force)")
    return np.asarray(spring_force_N, dtype=float) * (mu + t) / denom


def breakthrough_load(spring_force_N, ramp_angle_rad, mu, n_struts: int):
    """Breakthrough (fork) load BTL = n_struts * detent_fork_force."""
    require_positive("n_struts", n_struts)
    return n_struts * detent_fork_force(spring_force_N, ramp_angle_rad, mu)


def is_self_locking(mu, half_angle_rad):
    """True where the cone self-locks (mu > tan(alpha))."""
    return np.asarray(mu) > np.tan(half_angle_rad)


def check_self_locking(mu, half_angle_rad) -> bool:
    """Warn (PhysicsWarning) if mu > tan(alpha); returns True when the cone is free."""
    locked = is_self_locking(mu, half_angle_rad)
    if np.any(locked):
        mu_bad = float(np.max(mu))
        warn(f"cone self-locks: mu = {mu_bad:g} > tan(alpha) = "
             f"{float(np.min(np.tan(half_angle_rad))):.4g} (alpha = "
             f"{np.degrees(float(np.min(half_angle_rad))):.3g} deg); the ring will not release")
    return not bool(np.any(locked))


def check_blocking(cone_torque_Nm, index_torque_Nm, per_newton: bool = False) -> bool:
    """Warn if the index torque reaches the cone torque (the ring would not block).
    ``per_newton``: the torques are per newton of axial force (N*m/N = m), as from
    :func:`blocking_margin`'s numerator and denominator."""
    ok = np.asarray(cone_torque_Nm) > np.asarray(index_torque_Nm)
    if not np.all(ok):
        unit = "N*m per N of axial force" if per_newton else "N*m"
        tc, ti = float(np.min(cone_torque_Nm)), float(np.max(index_torque_Nm))
        warn(f"ring does not block: cone torque T_C = {tc:.4g} {unit} <= index torque T_I = "
             f"{ti:.4g} {unit} (margin T_C/T_I = {tc / ti:.3f}); the sleeve can pass before the "
             "speeds are equal")
    return bool(np.all(ok))


def blocking_margin(mu, mean_radii_m, half_angle_rad, pitch_radius_m, chamfer_angle_rad,
                    mu_blocker):
    """T_C / T_I for the same axial force (> 1: blocks). Independent of the force."""
    return cone_torque(1.0, mu, mean_radii_m, half_angle_rad) / index_torque(
        1.0, pitch_radius_m, chamfer_angle_rad, mu_blocker)


def blocking_margin_region(mu, half_angle_rad, mean_radii_m, pitch_radius_m, chamfer_angle_rad,
                           mu_blocker) -> dict:
    """Blocking margin T_C / T_I over a region of cone friction coefficients and cone
    half-angles (the full grid of the given values, e.g. every level of a DOE's mu factor,
    axial points included, and every cone-angle level): the smallest margin and where.

    The margin grows with mu and falls with alpha, so over a box its minimum sits at the
    smallest mu and the largest alpha; the grid is evaluated anyway (no monotonicity is
    assumed)."""
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    alpha = np.atleast_1d(np.asarray(half_angle_rad, dtype=float))
    m = blocking_margin(mu[:, None], mean_radii_m, alpha[None, :], pitch_radius_m,
                        chamfer_angle_rad, mu_blocker)
    i, j = np.unravel_index(int(np.argmin(m)), m.shape)
    return {"min_margin": float(m[i, j]), "at_mu": float(mu[i]),
            "at_half_angle_rad": float(alpha[j]), "margins": m}
