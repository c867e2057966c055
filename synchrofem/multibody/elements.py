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
  first tangent column (a pressure-field effective radius). With an elastic-plastic
  :class:`~.laws.Friction` (``stiffness_N_m`` set) the friction force is
  T = -(k_t z + c_t v_t) of the law's state z (:func:`~.laws.elastic_plastic`), an integrated
  state the system allots to the contact (:attr:`Contact.tangent_dim` components, slice ``zs``
  of :class:`Accumulator` ``z``); while the contact is open (or carries no normal force) z
  relaxes to zero at the rate 1/tau. Stored energy k_t |z|^2 / 2 (:meth:`Contact.
  tangential_energy`), dissipated power -T . v_t - d/dt(k_t |z|^2 / 2).

The energy balance these terms close: d/dt (T + V) = P_ext - D, with T = v^T M v / 2 and V
the sum of the stored energies (:mod:`.integrate` integrates P_ext and D with the motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from synchrofem.multibody.laws import (
    Friction,
    elastic_plastic,
    fdot,
    friction_factor,
    normal_force,
    plastic_rate,
)


@dataclass
class Accumulator:
    """Force, Jacobians and powers summed over the elements at one (t, q, v)."""

    f: np.ndarray
    dq: np.ndarray | None = None
    dv: np.ndarray | None = None
    external: float = 0.0
    friction: float = 0.0
    damping: float = 0.0
    # elastic-plastic friction states (all contacts'), their rates and the Jacobian blocks
    z: np.ndarray | None = None
    zdot: np.ndarray | None = None
    df_dz: np.ndarray | None = None      # (n, nz)
    dz_dq: np.ndarray | None = None      # (nz, n)
    dz_dv: np.ndarray | None = None      # (nz, n)
    dz_dz: np.ndarray | None = None      # (nz, nz)


class _FloatTerms:
    """``idx`` and ``a_loc`` as plain Python lists (the force loop runs on floats)."""

    @cached_property
    def _terms(self) -> tuple[tuple[int, float], ...]:
        return tuple(zip(self._i, self._a))

    @cached_property
    def _i(self) -> list[int]:
        return np.asarray(self.idx).tolist()

    @cached_property
    def _a(self) -> list[float]:
        return np.asarray(self.a_loc, float).tolist()


@dataclass(frozen=True, eq=False)
class Actuator(_FloatTerms):
    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    force: object                     # callable t -> N

    def apply(self, t, q, v, acc: Accumulator) -> None:
        F = float(self.force(t))
        f = acc.f
        for i, ai in self._terms:
            f[i] += ai * F
        acc.external += F * fdot(self._a, [v[i] for i in self._i])

    def energy(self, q) -> float:
        return 0.0


@dataclass(frozen=True, eq=False)
class Spring(_FloatTerms):
    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    stiffness_N_m: float
    preload_N: float = 0.0
    s0: float = 0.0

    def apply(self, t, q, v, acc: Accumulator) -> None:
        s = fdot(self._a, [q[i] for i in self._i]) + self.s0
        F = self.preload_N - self.stiffness_N_m * s
        f = acc.f
        for i, ai in self._terms:
            f[i] += ai * F
        if acc.dq is not None:
            acc.dq[np.ix_(self.idx, self.idx)] -= self.stiffness_N_m * np.outer(self.a_loc,
                                                                                 self.a_loc)

    def energy(self, q) -> float:
        s = float(self.a_loc @ q[self.idx]) + self.s0
        return 0.5 * self.stiffness_N_m * s * s - self.preload_N * s

    def force_N(self, q) -> float:
        return self.preload_N - self.stiffness_N_m * (float(self.a_loc @ q[self.idx]) + self.s0)


@dataclass(frozen=True, eq=False)
class ConstantTorque(_FloatTerms):
    """Drag: f = -T phi(a . v) a, T >= 0 brakes the motion along a (T < 0 drives it: then it
    is external work, not dissipation)."""

    name: str
    idx: np.ndarray
    a_loc: np.ndarray
    torque: float
    eps: float
    offset: float = 0.0              # velocity of the frame: phi acts on a . v + offset

    def apply(self, t, q, v, acc: Accumulator) -> None:
        w = float(fdot(self._a, [v[i] for i in self._i]))
        phi, dphi = friction_factor(w + self.offset, self.eps, acc.dv is not None)
        F = -self.torque * float(phi[0])
        f = acc.f
        for i, ai in self._terms:
            f[i] += ai * F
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

    @property
    def tangent_dim(self) -> int:
        """Number of elastic-plastic friction states (0: none, or regularized friction)."""
        if self.friction is None or not self.friction.elastic_plastic:
            return 0
        return self.tangent_count

    def tangential_energy(self, z: np.ndarray) -> float:
        """k_t |z|^2 / 2 of the contact's elastic tangential displacement z."""
        return 0.5 * self.friction.stiffness_N_m * float(z @ z) if len(z) else 0.0

    @cached_property
    def _ix(self):
        idx = self.geometry.idx
        return np.ix_(idx, idx)

    @cached_property
    def _frictional(self) -> bool:
        return self.friction is not None and self.tangent_count > 0 and self.friction.mu > 0.0

    @cached_property
    def tangent_count(self) -> int:
        """Number of slip directions (columns of w) of the geometry."""
        q = np.zeros(int(np.max(self.geometry.idx)) + 1)
        return int(self.geometry.evaluate(q)[2].shape[1])

    @cached_property
    def _idx(self) -> list[int]:
        return self.geometry.idx.tolist()

    def relax(self, acc: Accumulator, zs: slice) -> None:
        """Open contact: z' = -z / tau, D = k_t |z|^2 / tau (no force)."""
        tau = self.friction.relaxation_s
        if acc.dz_dz is not None:
            acc.dz_dz[zs, zs] -= np.eye(zs.stop - zs.start) / tau
        z = [float(x) for x in acc.z[zs]]        # acc.z: an array or a list
        if not any(z):                   # z' = 0 (zdot starts at zero)
            return
        acc.zdot[zs] = [-x / tau for x in z]
        acc.friction += self.friction.stiffness_N_m * fdot(z, z) / tau

    def apply(self, t, q, v, acc: Accumulator, zs: slice | None = None,
              closed: bool | None = None) -> None:
        """Add the contact's forces at (t, q, v). ``zs``: its slice of the elastic-plastic
        friction states; ``closed``: the friction mode of the integration segment (the
        integrator switches it at the located gap events, so that z' is smooth within a
        segment; None: from the sign of the gap). Open: z relaxes, no friction force; closed:
        the elastic-plastic law, with N = 0 while the gap is not yet (or no longer) shut.

        The force loop runs on plain floats (the contact's few local coordinates); the
        Jacobians, only when ``acc.dq`` is set, are assembled with numpy from the same
        values."""
        geo = self.geometry
        if zs is None and self.friction is not None and self.friction.elastic_plastic:
            raise ValueError(f"contact {self.name!r}: an elastic-plastic friction law needs its "
                             "state slice zs")
        # the frame (a, w) of an open contact is needed only in the closed friction mode
        g, a, w = geo.local(q, zs is not None and closed is not None and bool(closed))
        if closed is None:
            closed = g < 0.0
        if zs is not None and not closed:
            self.relax(acc, zs)
            zs = None
            fric = False
        else:
            fric = self._frictional
        if g >= 0.0 and zs is None:
            return
        idx = self._idx
        p = -g if g < 0.0 else 0.0
        vl = [v[i] for i in idx]
        jac = acc.dq is not None
        f = acc.f
        c = self.count
        N = dn_dp = dn_dpdot = 0.0
        if g < 0.0:
            pdot = -fdot(a, vl)
            n1, dn_dp, dn_dpdot, diss = normal_force(self.law, p, pdot)
            N = c * n1
            for i, ai in zip(idx, a):
                f[i] += ai * N
            acc.damping += c * diss
            if jac:
                aa = np.outer(a, a)
                acc.dq[self._ix] -= c * dn_dp * aa
                acc.dv[self._ix] -= c * dn_dpdot * aa
        if not fric or (zs is None and N == 0.0):
            if zs is not None:              # closed mode, frictionless: z relaxes
                self.relax(acc, zs)
            return
        arm = self.arm(p)
        if arm != 1.0:
            w = [[x * arm for x in w[0]], *w[1:]]
        fs = self.friction_scale(p)
        mu_n = self.friction.mu * N * fs
        vt = [fdot(col, vl) for col in w]
        if zs is not None:
            self._elastic_plastic(acc, zs, idx, w, vt, mu_n, c * fs * dn_dp,
                                  c * fs * dn_dpdot, a, jac)
            return
        wm = np.array(w).T
        phi, dphi = friction_factor(np.array(vt), self.friction.eps_m_s, jac)
        for i, x in zip(idx, (mu_n * (wm @ phi)).tolist()):
            f[i] -= x
        acc.friction += mu_n * float(phi @ np.array(vt))
        if jac:
            ix = self._ix
            acc.dv[ix] -= mu_n * (wm @ dphi @ wm.T)
            scale = self.friction.mu * c * fs
            wphi = wm @ phi
            acc.dq[ix] += scale * dn_dp * np.outer(wphi, a)
            acc.dv[ix] += scale * dn_dpdot * np.outer(wphi, a)

    def _elastic_plastic(self, acc, zs, idx, w, vt, mu_n, dn_dp, dn_dpdot, a, jac):
        """T = -(k_t z + c_t v_t) along w (columns, plain floats), capped at |T| <= mu N;
        d(mu N)/dq = -mu dn_dp a, d(mu N)/dv = -mu dn_dpdot a (p = -g, dp/dq = -a; dn_*
        include count and friction scale)."""
        fr = self.friction
        kt, ct, tau = fr.stiffness_N_m, fr.damping_Ns_m, fr.relaxation_s
        z = [float(x) for x in acc.z[zs]]        # acc.z: an array or a list
        zdot, _, _ = plastic_rate(z, vt, mu_n / kt, tau)
        T = [-(kt * zi + ct * vi) for zi, vi in zip(z, vt)]
        size = math.sqrt(fdot(T, T))
        capped = size > mu_n
        if capped:
            u = [x / size for x in T] if size > 0.0 else [0.0] * len(z)
            T = [mu_n * x for x in u]
        f = acc.f
        if len(T) == 1:
            t0 = T[0]
            for i, wi in zip(idx, w[0]):
                f[i] += wi * t0
        else:
            for j, i in enumerate(idx):
                f[i] += fdot([col[j] for col in w], T)
        acc.zdot[zs] = zdot
        # D = -T . v_t - d/dt (k_t |z|^2 / 2)
        acc.friction += -fdot(T, vt) - kt * fdot(z, zdot)
        if not jac:
            return
        pr = elastic_plastic(np.array(z), np.array(vt), mu_n / kt, tau, True)
        wm = np.array(w).T
        a = np.asarray(a)
        k = len(z)
        cols = np.arange(zs.start, zs.stop)
        gq, gv = -fr.mu * dn_dp * a, -fr.mu * dn_dpdot * a    # d(mu N)/dq, d(mu N)/dv (local)
        a_z = -kt * np.eye(k)                         # d T / dz, d T / dv_t, d T / d(mu N)
        a_v = -ct * np.eye(k)
        a_m = np.zeros(k)
        if capped:
            un = np.array(u)
            proj = (mu_n / size) * (np.eye(k) - np.outer(un, un)) if size > 0.0 else \
                np.zeros((k, k))
            a_z, a_v, a_m = proj @ a_z, proj @ a_v, un
        ix = self._ix
        gidx = self.geometry.idx
        acc.dv[ix] += wm @ a_v @ wm.T + np.outer(wm @ a_m, gv)
        acc.dq[ix] += np.outer(wm @ a_m, gq)
        acc.df_dz[np.ix_(gidx, cols)] += wm @ a_z
        acc.dz_dq[np.ix_(cols, gidx)] += np.outer(pr.dzmax / kt, gq)
        acc.dz_dv[np.ix_(cols, gidx)] += pr.dv @ wm.T + np.outer(pr.dzmax / kt, gv)
        acc.dz_dz[np.ix_(cols, cols)] += pr.dz

    def energy(self, q) -> float:
        g, _, _ = self.geometry.evaluate(q)
        return self.count * self.law.energy(-g) if g < 0 else 0.0
