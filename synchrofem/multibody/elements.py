"""Force elements acting on generalized coordinates: each adds its generalized force f(t, q, v),
its Jacobians df/dq and df/dv, and its energy terms (stored energy, dissipated power, power of
external work).

* :class:`Actuator` -- a prescribed force F(t) along a direction a in q-space: f = a F(t),
  external power P = F(t) a . v;
* :class:`Spring` -- a linear spring on s = a . q + s0 with force F = f0 - k s along a
  (f0 a preload, k may be negative: a centrifugal "spring"), stored V = k s^2 / 2 - f0 s;
* :class:`ConstantTorque` -- a constant generalized force along a whose sign follows a
  velocity (drag: f = -T phi(a . v) with the regularized sign of :mod:`.laws`), dissipating;
* :class:`Contact` -- unilateral contact on a geometry of :mod:`.geometry` (gap g, normal
  a = dg/dq, tangents w): penetration p = -g, normal force N (a law of :mod:`.laws`) along
  +a (it opens the gap), regularized Coulomb friction T = -mu N phi(w^T v) along w, stored
  energy V(p), dissipated power (N - F_e) dp/dt + mu N |v_t|^2/sqrt(|v_t|^2 + eps^2).
  ``count`` identical contact points act in parallel (a tooth row: one tooth pair times the
  tooth count); ``friction_scale(p)`` (default 1) lets a condensed law put the normal-force
  resultant (int p dA) apart from the force along a (e.g. the axial force of a cone:
  int p dA = F_axial / sin(alpha) for a rigid cone). ``arm(p)`` (default 1) multiplies the
  first tangent column (a pressure-field effective radius).

The energy balance these terms close: d/dt (T + V) = P_ext - D, with T = v^T M v / 2 and V
the sum of the stored energies (:mod:`.integrate` integrates P_ext and D with the motion).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synchrofem.multibody.laws import Friction, friction_factor, normal_force


@dataclass
class Accumulator:
    """Force, Jacobians and powers summed over the elements at one (t, q, v)."""

    f: np.ndarray
    dq: np.ndarray | None = None
    dv: np.ndarray | None = None
    external: float = 0.0
    friction: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True, eq=False)
class Actuator:
    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    force: object                     # callable t -> N

    def apply(self, t, q, v, acc: Accumulator) -> None:
        F = float(self.force(t))
        acc.f[self.idx] += self.a_loc * F
        acc.external += F * float(self.a_loc @ v[self.idx])

    def energy(self, q) -> float:
        return 0.0


@dataclass(frozen=True, eq=False)
class Spring:
    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    stiffness_N_m: float
    preload_N: float = 0.0
    s0: float = 0.0

    def apply(self, t, q, v, acc: Accumulator) -> None:
        s = float(self.a_loc @ q[self.idx]) + self.s0
        F = self.preload_N - self.stiffness_N_m * s
        acc.f[self.idx] += self.a_loc * F
        if acc.dq is not None:
            acc.dq[np.ix_(self.idx, self.idx)] -= self.stiffness_N_m * np.outer(self.a_loc,
                                                                                 self.a_loc)

    def energy(self, q) -> float:
        s = float(self.a_loc @ q[self.idx]) + self.s0
        return 0.5 * self.stiffness_N_m * s * s - self.preload_N * s

    def force_N(self, q) -> float:
        return self.preload_N - self.stiffness_N_m * (float(self.a_loc @ q[self.idx]) + self.s0)


@dataclass(frozen=True, eq=False)
class ConstantTorque:
    """Drag: f = -T phi(a . v) a, T >= 0 brakes the motion along a (T < 0 drives it: then it
    is external work, not dissipation)."""

    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    torque: float
    eps: float
    offset: float = 0.0              # velocity of the frame: phi acts on a . v + offset

    def apply(self, t, q, v, acc: Accumulator) -> None:
        w = float(self.a_loc @ v[self.idx])
        phi, dphi = friction_factor(w + self.offset, self.eps, acc.dv is not None)
        F = -self.torque * float(phi[0])
        acc.f[self.idx] += self.a_loc * F
        if acc.dv is not None:
            acc.dv[np.ix_(self.idx, self.idx)] -= self.torque * float(dphi[0, 0]) * np.outer(
                self.a_loc, self.a_loc)
        acc.external += F * w        # power in the frame of the coordinates

    def energy(self, q) -> float:
        return 0.0


def _one(p):
    return 1.0


@dataclass(frozen=True, eq=False)
class Contact:
    name: str
    geometry: object
    law: object
    friction: Friction | None = None
    count: int = 1
    friction_scale: object = field(default=_one)     # p -> int p dA / (force along a)
    arm: object = field(default=_one)                # p -> factor on the first tangent

    def state(self, q, v):
        """(gap, penetration rate, normal force, slip velocity) at (q, v)."""
        g, a, w = self.geometry.evaluate(q)
        idx = self.geometry.idx
        pdot = -float(a @ v[idx])
        n = 0.0
        if g < 0:
            n = self.count * normal_force(self.law, -g, pdot)[0]
        wv = w.copy()
        if wv.shape[1]:
            wv[:, 0] *= self.arm(-g)
        return g, pdot, n, wv.T @ v[idx]

    def apply(self, t, q, v, acc: Accumulator) -> None:
        g, a, w = self.geometry.evaluate(q)
        if g >= 0.0:
            return
        idx = self.geometry.idx
        p = -g
        vl = v[idx]
        pdot = -float(a @ vl)
        n1, dn_dp, dn_dpdot, diss = normal_force(self.law, p, pdot)
        c = self.count
        N = c * n1
        acc.f[idx] += a * N
        acc.damping += c * diss
        jac = acc.dq is not None
        if jac:
            ix = np.ix_(idx, idx)
            acc.dq[ix] -= c * dn_dp * np.outer(a, a)
            acc.dv[ix] -= c * dn_dpdot * np.outer(a, a)
        if self.friction is None or not w.shape[1] or N == 0.0:
            return
        arm = self.arm(p)
        if arm != 1.0:
            w = w.copy()
            w[:, 0] *= arm
        mu_n = self.friction.mu * N * self.friction_scale(p)
        vt = w.T @ vl
        phi, dphi = friction_factor(vt, self.friction.eps_m_s, jac)
        acc.f[idx] -= mu_n * (w @ phi)
        acc.friction += mu_n * float(phi @ vt)
        if jac:
            acc.dv[ix] -= mu_n * (w @ dphi @ w.T)
            scale = self.friction.mu * c * self.friction_scale(p)
            wphi = w @ phi
            acc.dq[ix] += scale * dn_dp * np.outer(wphi, a)
            acc.dv[ix] += scale * dn_dpdot * np.outer(wphi, a)

    def energy(self, q) -> float:
        g, _, _ = self.geometry.evaluate(q)
        return self.count * self.law.energy(-g) if g < 0 else 0.0
