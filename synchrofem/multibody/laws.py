"""Force laws of contact elements: normal laws of a penetration p >= 0 and the regularized
Coulomb friction law. Small pure functions and frozen dataclasses, SI units.

Normal laws return, for a penetration p (m; p > 0 closed) and its rate dp/dt:

    N = max(0, F_e(p) + c s(p) dp/dt),   s(p) = min(1, p / delta_c),
    stored energy V(p) = int_0^p F_e dp',

with F_e the elastic law, c the damping coefficient and delta_c (``DAMPING_ONSET_M``) the
penetration over which the damping comes in: a damper acting in full at p = 0+ would make
the force jump by c dp/dt at impact, a discontinuity no implicit integrator can step over
(Newton fails at any step size); the ramp keeps N continuous (Hunt-Crossley-type, linear in
p below delta_c). The power the contact force takes
from the bodies is N dp/dt = dV/dt + (N - F_e(p)) dp/dt, so the dissipated power is

    D = (N - F_e(p)) dp/dt  >= 0

(= c s(p) (dp/dt)^2 while N > 0; while the clamp holds, N = 0 and F_e + c dp/dt < 0 imply
dp/dt < 0, so D = -F_e dp/dt >= 0). The clamp removes the tensile ("sticky") part of the
damper force at separation (Hunt-Crossley-type clamping).

* :class:`Penalty`: F_e = k p (linear spring, a stated penalty stiffness or a physical
  compliance);
* :class:`Tabulated`: F_e(p) piecewise linear through (p_i, F_i) (e.g. a condensed FE contact
  law), with V(p) the exact integral of the pieces; beyond the last point it continues with the
  last slope.

Friction (:func:`friction_factor`): Coulomb friction regularized on a stated velocity scale
eps (m/s):

    T = -mu N phi(v_t),   phi(v) = v / sqrt(|v|^2 + eps^2)   (vector v for 2D slip),

so |T| -> mu N for |v| >> eps and T is linear (a stiff viscous law, slope mu N / eps) in the
stick region. The dissipated power mu N |v|^2 / sqrt(|v|^2 + eps^2) is >= 0. As eps -> 0 the
law tends to the set-valued Coulomb law; the error of a stick phase is O(eps) (creep speed
v ~ eps F_t / (mu N)), of a slip phase O(eps^2 / v^2) (tests/test_multibody.py measures the
order).

Elastic-plastic friction (:func:`elastic_plastic`, the default of the mechanism model): a
tangential spring k_t with a Coulomb slip limit (the tangential-displacement law of DEM and
soft-contact codes), written as an ODE for the elastic tangential displacement z (a k-vector
in the slip coordinates, an integrated state):

    T = -(k_t z + c_t v_t)   capped at |T| <= mu N (T -> mu N T / |T| beyond),
    z' = v_t - lambda n,   n = z / |z|,   lambda = max(0, |z| - z_max) / tau,
    z_max = mu N / k_t.

Stick, |z| < z_max: z' = v_t, T = -k_t z - c_t v_t exactly; a stuck force stays as long as
the bodies do not move (no creep, unlike the regularized law). Slip: the part of z beyond
z_max returns at the rate 1/tau (a viscoplastic return, Perzyna type) while T sits on the
Coulomb bound; in steady slip |z| = z_max + tau |v_t| and T = -mu N n. The return keeps z'
continuous in (z, z_max, v_t), also at z = 0 and N = 0 (a sliding contact touching down
starts with z = 0 and z' = v_t), which an implicit integrator needs; the cap keeps the
force on the bound. c_t v_t damps the tangential vibration of a stuck contact (a
Kelvin-Voigt tangential contact; in slip the cap removes it: T = mu N exactly). Stored
energy k_t |z|^2 / 2 (its excess over k_t z_max^2 / 2 in steady slip is
k_t tau |v| (2 z_max + tau |v|) / 2, released when the slip stops); the power the law takes
from the bodies is -T . v_t, so the dissipated power is

    D = -T . v_t - k_t z . z'    (= mu N |v_t| in steady slip, c_t |v_t|^2 in stick).

As k_t -> infinity (z_max -> 0) the law tends to the set-valued Coulomb law: stick with no
elastic slip, slip at mu N; tests/test_multibody.py checks the stick (displacement F / k_t),
the slide (closed form) and the energy balance.

The formulas are evaluated by the compiled functions of :mod:`.kernel` (the force loop's);
the functions here wrap them for single calls.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from synchrofem.errors import InputError
from synchrofem.multibody import kernel
from synchrofem.multibody.kernel import DAMPING_ONSET_M

__all__ = ["DAMPING_ONSET_M", "Friction", "Penalty", "PiecewiseLinear", "PlasticRate",
           "Tabulated", "elastic_plastic", "friction_factor", "normal_force", "plastic_rate"]


@dataclass(frozen=True)
class Penalty:
    """Linear normal law F_e = k p with damping coefficient c (N s/m)."""

    stiffness_N_m: float
    damping_Ns_m: float = 0.0
    kind = kernel.PENALTY

    def __post_init__(self):
        if not self.stiffness_N_m > 0:
            raise InputError("stiffness_N_m", f"must be > 0, got {self.stiffness_N_m:g}")
        if self.damping_Ns_m < 0:
            raise InputError("damping_Ns_m", f"must be >= 0, got {self.damping_Ns_m:g}")

    @cached_property
    def packed(self) -> np.ndarray:
        return np.array([self.stiffness_N_m, self.damping_Ns_m], float)

    def elastic(self, p: float) -> tuple[float, float]:
        """(F_e, dF_e/dp) at penetration p > 0."""
        return self.stiffness_N_m * p, self.stiffness_N_m

    def energy(self, p: float) -> float:
        return 0.5 * self.stiffness_N_m * p * p if p > 0 else 0.0

    @property
    def damping(self) -> float:
        return self.damping_Ns_m


@dataclass(frozen=True)
class Tabulated:
    """Piecewise-linear elastic law through (p_i, F_i), p_0 = 0, F_0 = 0, increasing p."""

    penetration_m: tuple[float, ...]
    force_N: tuple[float, ...]
    damping_Ns_m: float = 0.0
    kind = kernel.TABULATED

    def __post_init__(self):
        p = np.asarray(self.penetration_m, float)
        f = np.asarray(self.force_N, float)
        if p.ndim != 1 or len(p) < 2 or len(p) != len(f):
            raise InputError("penetration_m", "needs >= 2 points and as many forces")
        if p[0] != 0.0 or f[0] != 0.0 or np.any(np.diff(p) <= 0):
            raise InputError("penetration_m", "must start at (0, 0) and increase strictly")
        if np.any(np.diff(f) < 0):
            raise InputError("force_N", "must not decrease with the penetration")

    @cached_property
    def packed(self) -> np.ndarray:
        return np.concatenate([[self.damping_Ns_m, len(self.penetration_m)],
                               self.penetration_m, self.force_N]).astype(float)

    @property
    def damping(self) -> float:
        return self.damping_Ns_m

    def _piece(self, p: float) -> int:
        pts = self.penetration_m
        return min(int(np.searchsorted(pts, p, side="right")) - 1, len(pts) - 2)

    def elastic(self, p: float) -> tuple[float, float]:
        pts, fs = self.penetration_m, self.force_N
        i = self._piece(p)
        k = (fs[i + 1] - fs[i]) / (pts[i + 1] - pts[i])
        return fs[i] + k * (p - pts[i]), k

    def energy(self, p: float) -> float:
        if p <= 0:
            return 0.0
        pts, fs = np.asarray(self.penetration_m), np.asarray(self.force_N)
        i = self._piece(p)
        full = float(np.sum(0.5 * (fs[1:i + 1] + fs[:i]) * np.diff(pts[:i + 1])))
        f_p, _ = self.elastic(p)
        return full + 0.5 * (fs[i] + f_p) * (p - pts[i])


def normal_force(law, p: float, pdot: float) -> tuple[float, float, float, float]:
    """(N, dN/dp, dN/dpdot, dissipated power D) of ``law`` at penetration p > 0."""
    return kernel.normal_force(law.kind, law.packed, float(p), float(pdot))


@dataclass(frozen=True)
class PiecewiseLinear:
    """y(x) through the points (x_i, y_i), constant beyond the ends (np.interp); one point: a
    constant. A contact's friction scale and arm as functions of the penetration."""

    x: tuple[float, ...]
    y: tuple[float, ...]

    def __post_init__(self):
        x, y = np.asarray(self.x, float), np.asarray(self.y, float)
        if x.ndim != 1 or len(x) < 1 or x.shape != y.shape:
            raise InputError("x", "needs >= 1 point and as many values")
        if np.any(np.diff(x) <= 0) or not np.all(np.isfinite(x)) or not np.all(np.isfinite(y)):
            raise InputError("x", "must be finite and increase strictly")

    @classmethod
    def constant(cls, value: float) -> PiecewiseLinear:
        return cls((0.0,), (float(value),))

    @cached_property
    def packed(self) -> np.ndarray:
        return np.concatenate([[len(self.x)], self.x, self.y]).astype(float)

    def __call__(self, x: float) -> float:
        return float(kernel.interp(self.packed, float(x)))


@dataclass(frozen=True)
class Friction:
    """Coulomb friction of coefficient ``mu``: regularized on the velocity scale ``eps_m_s``
    (``stiffness_N_m`` None), or elastic-plastic (:func:`elastic_plastic`) with tangential
    stiffness ``stiffness_N_m`` (N/m, the whole element), damping ``damping_Ns_m`` on v_t and
    return time ``relaxation_s`` (tau); ``eps_m_s`` is then unused."""

    mu: float
    eps_m_s: float
    stiffness_N_m: float | None = None
    damping_Ns_m: float = 0.0
    relaxation_s: float = 1e-5

    def __post_init__(self):
        if self.mu < 0:
            raise InputError("mu", f"must be >= 0, got {self.mu:g}")
        if not self.eps_m_s > 0:
            raise InputError("eps_m_s", f"friction velocity scale must be > 0, got "
                             f"{self.eps_m_s:g}")
        if self.stiffness_N_m is not None and not self.stiffness_N_m > 0:
            raise InputError("stiffness_N_m", f"tangential stiffness must be > 0, got "
                             f"{self.stiffness_N_m:g}")
        if self.damping_Ns_m < 0:
            raise InputError("damping_Ns_m", f"must be >= 0, got {self.damping_Ns_m:g}")
        if not self.relaxation_s > 0:
            raise InputError("relaxation_s", f"must be > 0, got {self.relaxation_s:g}")

    @property
    def elastic_plastic(self) -> bool:
        return self.stiffness_N_m is not None


def friction_factor(v_t: np.ndarray, eps: float, jac: bool = True):
    """phi(v) = v / sqrt(|v|^2 + eps^2) and (``jac``) its Jacobian d phi / d v (k x k)."""
    v_t = np.atleast_1d(np.asarray(v_t, float))
    k = len(v_t)
    phi, dphi = np.empty(k), np.empty((k, k))
    kernel.friction_factor(v_t, k, float(eps), phi, dphi)
    return phi, (dphi if jac else None)


@dataclass(frozen=True)
class PlasticRate:
    """z' of :func:`elastic_plastic` with the return rate ``lam`` and (``jac``) the
    derivatives d z'/d z (k x k), d z'/d v_t (k x k), d z'/d z_max (k)."""

    zdot: np.ndarray
    lam: float
    dz: np.ndarray | None = None
    dv: np.ndarray | None = None
    dzmax: np.ndarray | None = None


def plastic_rate(z, v_t, z_max: float, tau_s: float) -> tuple[np.ndarray, float, float]:
    """(z', lambda, |z|) of :func:`elastic_plastic`: z' = v_t - lambda z / |z|,
    lambda = max(0, |z| - z_max) / tau."""
    z = np.atleast_1d(np.asarray(z, float))
    v_t = np.atleast_1d(np.asarray(v_t, float))
    zdot = np.empty(len(z))
    lam, nz = kernel.plastic_rate(z, v_t, len(z), float(z_max), float(tau_s), zdot)
    return zdot, lam, nz


def elastic_plastic(z: np.ndarray, v_t: np.ndarray, z_max: float, tau_s: float,
                    jac: bool = True) -> PlasticRate:
    """Rate of the elastic tangential displacement z (module docstring) at slip velocity v_t
    and slip limit z_max = mu N / k_t >= 0."""
    z = np.atleast_1d(np.asarray(z, float))
    zdot, lam, nz = plastic_rate(z, v_t, z_max, tau_s)
    if not jac:
        return PlasticRate(zdot, lam)
    k = len(z)
    dz, dzmax = np.empty((k, k)), np.empty(k)
    kernel.plastic_rate_jacobian(z, k, float(z_max), float(tau_s), lam, nz, dz, dzmax)
    return PlasticRate(zdot, lam, dz, np.eye(k), dzmax)
