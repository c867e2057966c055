"""Time-dependent loads for transient analyses: amplitude curves, nodal and surface forces,
prescribed base motion.

* :class:`Amplitude` — a piecewise-linear curve given by time/value pairs, with the semantics
  of Abaqus/CalculiX ``*AMPLITUDE`` (``DEFINITION=TABULAR``, step time): linear interpolation
  between the points, the first value before the first point and the last value after the
  last point (CalculiX ``identamta``/``temploaddiff``: no extrapolation). Two points at the
  same time are a jump (value left and right of it); the curve is right-continuous.
  :meth:`Amplitude.derivative` (piecewise constant, with jumps at the breakpoints) and the
  exact integrals :meth:`Amplitude.integral` (``int_0^t a``) and
  :meth:`Amplitude.moment` (``int_0^t (t - s) a(s) ds``) serve the base-motion formulation.
* :class:`Load` — a spatial force vector ``F`` (full DOF space, N) times an amplitude:
  ``f(t) = F a(t)``; :func:`nodal_force` builds ``F`` for DOFs, :func:`surface_force` the
  consistent nodal forces of a traction or pressure on triangle6 / triangle surfaces:
  ``F_a = int_S N_a t dS`` (``t = -p n`` for a pressure), quadrature on the reference
  triangle with the P2 shape functions of :func:`synchrofem.fe.groups.p2_basis` (P1 for
  3-node triangles) and the surface element ``|x_s x x_t|`` of the curved map.
* :class:`BaseMotion` — a prescribed velocity or acceleration history of the supports in one
  rigid-body direction. Relative-motion formulation: with ``u = u_rel + r u_g(t)`` (``r`` the
  influence vector, the rigid translation/rotation of the whole structure for a support that
  moves as one body), ``M u_rel'' + C u_rel' + K u_rel = -M r a_g(t)`` because ``K r = 0`` and
  (mass-proportional or zero damping on rigid motion) ``C r = 0``. A velocity history that is
  piecewise linear gives a piecewise-constant acceleration with jumps; a jump ``dV`` of the
  velocity (including a nonzero value at t = 0, the structure being at rest before) is an
  impulse ``-M r dV`` (:meth:`BaseMotion.impulses`), integrated exactly as a jump of the
  relative velocity.

Verified by tests/test_fe_transient.py (amplitude interpolation and integrals against direct
quadrature, total force of a surface traction = traction x area on curved P2 surfaces, zero
resultant of a uniform pressure on a closed surface).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from skfem.quadrature import get_quadrature
from skfem.refdom import RefTri

from synchrofem.errors import InputError
from synchrofem.fe.groups import p2_basis

DIRECTIONS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True, eq=False)
class Amplitude:
    """Piecewise-linear amplitude ``a(t)`` through ``(times[i], values[i])`` (see module doc).

    ``times`` must be non-decreasing; at most two points may share a time (a jump)."""

    times: np.ndarray
    values: np.ndarray
    name: str = ""

    def __post_init__(self):
        t = np.atleast_1d(np.asarray(self.times, float))
        v = np.atleast_1d(np.asarray(self.values, float))
        label = f"amplitude {self.name}".strip()
        if t.ndim != 1 or t.shape != v.shape or len(t) < 1:
            raise InputError(label, f"needs equally many times and values (>= 1), got "
                             f"{t.shape} and {v.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise InputError(label, "times and values must be finite")
        dt = np.diff(t)
        if np.any(dt < 0):
            i = int(np.flatnonzero(dt < 0)[0])
            raise InputError(label, f"times must be sorted, but t={t[i + 1]:g} follows "
                             f"t={t[i]:g}")
        if np.any((dt[1:] == 0) & (dt[:-1] == 0)):
            raise InputError(label, "at most two points may share a time (a jump)")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "values", v)

    @classmethod
    def constant(cls, value: float = 1.0, name: str = "") -> "Amplitude":
        return cls(np.array([0.0]), np.array([float(value)]), name)

    # -- evaluation -------------------------------------------------------------------------
    def _eval(self, t, side: str) -> np.ndarray:
        t = np.asarray(t, float)
        tt, vv = self.times, self.values
        # segment i spans [tt[i], tt[i+1]]; right-continuous: the last index with tt <= t
        i = np.searchsorted(tt, t, side="right" if side == "right" else "left") - 1
        out = np.empty(np.shape(t))
        before = i < 0
        after = i >= len(tt) - 1
        mid = ~(before | after)
        out[before] = vv[0]
        out[after] = vv[-1]
        im = i[mid]
        h = tt[im + 1] - tt[im]
        w = np.where(h > 0, (t[mid] - tt[im]) / np.where(h > 0, h, 1.0), 0.0)
        out[mid] = vv[im] + w * (vv[im + 1] - vv[im])
        return out

    def __call__(self, t) -> np.ndarray:
        """Value at ``t`` (right limit at a jump)."""
        t = np.asarray(t, float)
        return self._eval(np.atleast_1d(t), "right").reshape(t.shape)

    def left(self, t) -> np.ndarray:
        """Left limit ``a(t-)`` (differs from ``a(t)`` only at a jump)."""
        t = np.asarray(t, float)
        return self._eval(np.atleast_1d(t), "left").reshape(t.shape)

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Distinct point times strictly inside (t0, t1)."""
        t = np.unique(self.times)
        return t[(t > t0) & (t < t1)]

    @cached_property
    def jumps(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, value jumps a(t+) - a(t-)) of the discontinuities."""
        d = np.flatnonzero(np.diff(self.times) == 0)
        return self.times[d], self.values[d + 1] - self.values[d]

    @cached_property
    def slopes(self) -> np.ndarray:
        """Slope of every segment (0 for a jump segment)."""
        dt = np.diff(self.times)
        dv = np.diff(self.values)
        return np.where(dt > 0, dv / np.where(dt > 0, dt, 1.0), 0.0)

    def derivative(self) -> "Amplitude":
        """``a'(t)``: piecewise constant (0 outside the points), a jump at every breakpoint.
        The jumps of ``a`` itself (impulses of ``a'``) are in :attr:`jumps`."""
        tt, s = self.times, self.slopes
        keep = np.diff(tt) > 0
        t_out, v_out = [tt[0]], [0.0]
        for a, b, si in zip(tt[:-1][keep], tt[1:][keep], s[keep]):
            t_out += [a, b]
            v_out += [si, si]
        t_out.append(tt[-1])
        v_out.append(0.0)
        # merge: drop a repeated (time, value) pair and collapse three points at one time
        T, V = [], []
        for t, v in zip(t_out, v_out):
            if T and T[-1] == t and V[-1] == v:
                continue
            if len(T) >= 2 and T[-1] == t and T[-2] == t:
                V[-1] = v
                continue
            T.append(t)
            V.append(v)
        return Amplitude(np.array(T), np.array(V), f"d({self.name})/dt" if self.name else "")

    def integral(self, t) -> np.ndarray:
        """``int_0^t a(s) ds`` exactly (t >= 0; the curve extended by its end values)."""
        i0, _ = self._integrals(t)
        return i0

    def moment(self, t) -> np.ndarray:
        """``int_0^t (t - s) a(s) ds = t int_0^t a - int_0^t s a(s) ds`` exactly: the second
        integral of ``a`` from rest."""
        t = np.asarray(t, float)
        i0, i1 = self._integrals(t)
        return t * i0 - i1

    def _integrals(self, t):
        """(int_0^t a, int_0^t s a(s) ds): between consecutive knots ``a`` is linear, so the
        trapezoid rule is exact for the first and Simpson's rule for the second."""
        t = np.asarray(t, float)
        if np.any(t < 0):
            raise InputError("t", "integrals of an amplitude start at t = 0")
        knots = np.unique(np.concatenate([[0.0], self.times[self.times > 0]]))
        a, b = knots[:-1], knots[1:]

        def pieces(lo, hi):
            fa, fb = self(lo), self.left(hi)
            h = hi - lo
            return h * (fa + fb) / 2, h / 6 * (lo * fa + 2 * (lo + hi) * (fa + fb) / 2 + hi * fb)

        p0, p1 = pieces(a, b)
        c0 = np.concatenate([[0.0], np.cumsum(p0)])
        c1 = np.concatenate([[0.0], np.cumsum(p1)])
        j = np.searchsorted(knots, t, side="right") - 1          # knot at or below t
        r0, r1 = pieces(knots[j], t)
        return c0[j] + r0, c1[j] + r1


@dataclass(frozen=True, eq=False)
class Load:
    """``f(t) = vector * amplitude(t)``; ``vector`` in the full DOF space (N, N m)."""

    vector: np.ndarray
    amplitude: Amplitude = field(default_factory=Amplitude.constant)
    label: str = ""


def nodal_force(n_dofs: int, dofs, value_N) -> np.ndarray:
    """Full force vector with ``value_N`` (scalar or per DOF) at ``dofs`` (added up where a
    DOF repeats)."""
    dofs = np.asarray(dofs, dtype=np.int64).ravel()
    if len(dofs) == 0:
        raise InputError("dofs", "no DOF selected for the force")
    if dofs.min() < 0 or dofs.max() >= n_dofs:
        raise InputError("dofs", f"must be in [0, {n_dofs - 1}]")
    F = np.zeros(n_dofs)
    np.add.at(F, dofs, np.broadcast_to(np.asarray(value_N, float), dofs.shape))
    return F


def surface_force(points: np.ndarray, tris: np.ndarray, dof_of_node: np.ndarray, n_dofs: int,
                  *, traction=None, pressure_Pa: float | None = None,
                  order: int = 4) -> np.ndarray:
    """Consistent nodal forces of a uniform ``traction`` (Pa, 3-vector) or ``pressure_Pa``
    (acting against the normal of the right-hand corner order) on the triangles ``tris``
    ((m, 6) triangle6 in meshio order or (m, 3)); ``dof_of_node`` (n_nodes, 3) maps nodes to
    global DOFs. ``F_a = sum_q w_q N_a(xi_q) t(xi_q) |x_s x x_t|(xi_q)``; ``order`` = degree
    of exactness of the rule (4: exact for flat P2 triangles)."""
    if (traction is None) == (pressure_Pa is None):
        raise InputError("traction", "give exactly one of traction or pressure_Pa")
    tris = np.asarray(tris, dtype=np.int64)
    if tris.ndim != 2 or tris.shape[1] not in (3, 6):
        raise InputError("tris", f"needs (m, 3) or (m, 6) triangles, got {tris.shape}")
    X, W = get_quadrature(RefTri, order)
    if tris.shape[1] == 6:
        N, dN = p2_basis("triangle6", X)                   # (6, q), (6, 2, q)
    else:
        s, t = X
        N = np.array([1 - s - t, s, t])
        dN = np.broadcast_to(np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])[:, :, None],
                             (3, 2, X.shape[1]))
    xe = np.asarray(points, float)[tris]                   # (m, nb, 3)
    a = np.einsum("mbi,bq->mqi", xe, dN[:, 0, :])
    b = np.einsum("mbi,bq->mqi", xe, dN[:, 1, :])
    nda = np.cross(a, b)                                   # n dA per unit reference area
    if traction is not None:
        tv = np.asarray(traction, float)
        if tv.shape != (3,):
            raise InputError("traction", f"needs 3 components, got {tv.shape}")
        area = np.linalg.norm(nda, axis=2)                 # (m, q)
        load = area[:, :, None] * tv[None, None, :]
    else:
        load = -float(pressure_Pa) * nda
    fe = np.einsum("q,bq,mqi->mbi", W, N, load)            # (m, nb, 3)
    dofs = np.asarray(dof_of_node)[tris]                   # (m, nb, 3)
    if np.any(dofs < 0):
        raise InputError("tris", "some surface nodes belong to no volume element")
    return nodal_force(n_dofs, dofs.ravel(), fe.ravel())


@dataclass(frozen=True, eq=False)
class BaseMotion:
    """Prescribed support motion in one rigid-body direction (``direction`` 0..5 or x, y, z,
    rx, ry, rz about the modal ``origin``), given as a ``velocity`` or ``acceleration``
    history (SI: m/s or m/s^2, rad/s or rad/s^2). The ground is at rest before t = 0."""

    amplitude: Amplitude
    direction: int | str = 0
    kind: str = "velocity"

    def __post_init__(self):
        d = self.direction
        if isinstance(d, str):
            if d not in DIRECTIONS:
                raise InputError("direction", f"must be one of {DIRECTIONS}, got {d!r}")
            object.__setattr__(self, "direction", DIRECTIONS.index(d))
        elif not 0 <= int(d) <= 5:
            raise InputError("direction", f"must be in 0..5, got {d}")
        if self.kind not in ("velocity", "acceleration"):
            raise InputError("kind", f"must be velocity or acceleration, got {self.kind!r}")

    @cached_property
    def acceleration(self) -> Amplitude:
        """Ground acceleration a_g(t) without its impulses."""
        return self.amplitude.derivative() if self.kind == "velocity" else self.amplitude

    @cached_property
    def impulses(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, velocity jumps dV) of the ground, the Dirac parts of a_g: the jumps of a
        velocity history at t > 0 and, the ground being at rest before t = 0, ``v_g(0)``."""
        if self.kind == "acceleration":
            return np.zeros(0), np.zeros(0)
        t, dv = self.amplitude.jumps
        keep = t > 0
        t, dv = t[keep], dv[keep]
        v0 = float(self.amplitude(0.0))
        if v0 != 0.0:
            t, dv = np.concatenate([[0.0], t]), np.concatenate([[v0], dv])
        return t, dv

    def velocity(self, t) -> np.ndarray:
        return (self.amplitude(t) if self.kind == "velocity"
                else self.amplitude.integral(t))

    def displacement(self, t) -> np.ndarray:
        return (self.amplitude.integral(t) if self.kind == "velocity"
                else self.amplitude.moment(t))
