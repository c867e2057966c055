"""Contact geometries: the gap g between two bodies as a function of the generalized
coordinates q, its gradient a = dg/dq and the tangent directions w (q-space, one column per
slip direction), so that the gap rate is a . v and the slip velocity w^T v.

Every geometry works on a relative position P = B q + P0 of a few coordinates (``idx``, the
local matrix ``B``): a scalar (:class:`LinearGap`: g = a . q + g0, fixed tangents) or a point
of a 2D plane (e.g. axial position x and arc length s = R theta of a tooth row, or axial and
radial position of a detent ball in its groove):

* :class:`ConvexPolygons` -- two convex polygons, body A's fixed in the plane, body B's
  translated by P (optionally with P[1] wrapped into one period: a row of equal teeth).
  Separating-axis test over the edge normals of both: the overlap along
  axis n is o(n) = min(max_A n - min_B n, max_B n - min_A n); g = -min_n o(n) < 0 is the
  penetration depth along the axis of least overlap (the minimum translation), g > 0 a
  separation (a lower bound of the distance, exact for face-to-face approach). The contact
  normal n points from A to B, so dg/dP = n and the tangent is n rotated by +90 deg;
* :class:`CirclePolyline` -- a circle (centre P, radius r) against an open polyline of body
  A: g = min over segments of |P - closest point| - r, normal from the closest point to P
  (a convex corner of the polyline acts as a rounded edge). The polyline must be convex
  towards the circle (a single contact point); a concave profile (a V groove) is two
  contacts, one per convex chain.

The gradients are exact where the closest feature does not change; a change of feature
(the least-overlap axis, the closest segment) is where the normal direction may turn. These
are the piece boundaries, reported through :meth:`feature` for event location.

Each geometry packs its data (``kind``, ``gf``: the layout in :mod:`.kernel`); the gap and the
frame are evaluated by the kernel's compiled functions, the same the force loop calls.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synchrofem.errors import InputError
from synchrofem.multibody import kernel


def _distinct(idx) -> np.ndarray:
    """The coordinate indices of a geometry; each at most once (a coordinate listed twice
    would take its force twice in the force loop but once in the Jacobian: merge them)."""
    idx = np.asarray(idx, np.int64)
    if len(set(idx.tolist())) != len(idx):
        raise InputError("idx", f"coordinates must be distinct, got {idx.tolist()}")
    return idx


class _Packed:
    """Gap and frame of a geometry from its packed data (``kind``, ``idx``, ``gf``)."""

    def gap_normal(self, q) -> tuple[float, float, float]:
        """(g, n_x, n_y): the gap and the in-plane unit normal from A to B ((g, 0, 0) for a
        linear gap)."""
        return kernel.gap_normal(self.kind, self.idx, self.gf,
                                 np.ascontiguousarray(q, dtype=float))

    def gap(self, q) -> float:
        return self.gap_normal(q)[0]

    def evaluate(self, q):
        """(g, a = dg/dq[idx] (m,), tangent columns w (m, k)) at q."""
        m = len(self.idx)
        a, w = np.empty(m), np.empty((kernel.MAX_TANGENTS, m))
        g, k = kernel.frame(self.kind, self.idx, self.gf, np.ascontiguousarray(q, dtype=float),
                            a, w)
        return g, a, w[:k].T.copy()


@dataclass(frozen=True, eq=False)
class LinearGap(_Packed):
    """g = a_loc . q[idx] + g0; tangents ``w_loc`` (len(idx), k) (k = 0: frictionless)."""

    idx: np.ndarray
    a_loc: np.ndarray
    g0: float
    w_loc: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    kind = kernel.LINEAR

    def __post_init__(self):
        object.__setattr__(self, "idx", _distinct(self.idx))
        object.__setattr__(self, "a_loc", np.asarray(self.a_loc, float))
        w = np.asarray(self.w_loc, float)
        if w.size == 0:
            w = np.zeros((len(self.idx), 0))
        w = w.reshape(len(self.idx), -1)
        if w.shape[1] > kernel.MAX_TANGENTS:
            raise InputError("w_loc", f"at most {kernel.MAX_TANGENTS} tangents, got "
                             f"{w.shape[1]}")
        object.__setattr__(self, "w_loc", w)
        object.__setattr__(self, "gf", np.concatenate([[float(self.g0), w.shape[1]],
                                                       self.a_loc, w.T.ravel()]))

    def feature(self, q: np.ndarray) -> int:
        return 0


def _polygon(vertices) -> np.ndarray:
    v = np.asarray(vertices, float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise InputError("polygon", "needs >= 3 vertices (x, y)")
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if area2 <= 0:
        raise InputError("polygon", "vertices must be counter-clockwise (positive area)")
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    if np.any(cross < -1e-12 * np.max(np.abs(v)) ** 2):
        raise InputError("polygon", "must be convex")
    return v


def _normals(v: np.ndarray) -> np.ndarray:
    e = np.roll(v, -1, axis=0) - v
    n = np.column_stack([e[:, 1], -e[:, 0]])       # outward for counter-clockwise
    return n / np.linalg.norm(n, axis=1)[:, None]


@dataclass(frozen=True, eq=False)
class ConvexPolygons(_Packed):
    """Polygon A (fixed) against polygon B translated by P = B_loc q[idx] + P0."""

    idx: np.ndarray
    B_loc: np.ndarray              # (2, len(idx))
    P0: np.ndarray                 # (2,)
    poly_a: np.ndarray
    poly_b: np.ndarray
    period: float = 0.0            # > 0: P[1] is wrapped into [0, period) (a tooth row)
    kind = kernel.POLYGONS

    def __post_init__(self):
        object.__setattr__(self, "idx", _distinct(self.idx))
        object.__setattr__(self, "B_loc", np.asarray(self.B_loc, float).reshape(2, -1))
        object.__setattr__(self, "P0", np.asarray(self.P0, float).reshape(2))
        a, b = _polygon(self.poly_a), _polygon(self.poly_b)
        object.__setattr__(self, "poly_a", a)
        object.__setattr__(self, "poly_b", b)
        axes = np.vstack([_normals(a), -_normals(b)])
        object.__setattr__(self, "_axes", axes)
        object.__setattr__(self, "_pa", a @ axes.T)          # (na, n_axes)
        object.__setattr__(self, "_pb", b @ axes.T)
        object.__setattr__(self, "_box_a", (a.min(axis=0), a.max(axis=0)))
        object.__setattr__(self, "_box_b", (b.min(axis=0), b.max(axis=0)))
        pa, pb = self._pa, self._pb
        object.__setattr__(self, "_axes_sign", (axes, pa.max(axis=0), pa.min(axis=0),
                                                pb.max(axis=0), pb.min(axis=0)))
        box = np.concatenate([*self._box_a, *self._box_b])
        rows = np.column_stack([axes, *self._axes_sign[1:]]).ravel()
        object.__setattr__(self, "gf", np.concatenate([[float(self.period)], self.P0,
                                                       self.B_loc.ravel(), box,
                                                       [len(axes)], rows]))

    def _overlaps(self, P):
        ax, max_a, min_a, max_b0, min_b0 = self._axes_sign
        shift = ax @ P
        max_b, min_b = max_b0 + shift, min_b0 + shift
        o1 = max_a - min_b            # B must move along +n by o1 to separate
        o2 = max_b - min_a            # ... or along -n by o2
        return o1, o2

    def position(self, q: np.ndarray) -> np.ndarray:
        P = self.B_loc @ q[self.idx] + self.P0
        if self.period > 0:
            P[1] = P[1] % self.period
        return P

    def normal(self, q: np.ndarray) -> np.ndarray:
        """Contact normal (2D, from A to B) of the least-overlap axis."""
        P = self.position(q)
        o1, o2 = self._overlaps(P)
        k = int(np.argmin(np.minimum(o1, o2)))
        return self._axes[k] * (1.0 if o1[k] <= o2[k] else -1.0)

    def feature(self, q: np.ndarray) -> int:
        P = self.position(q)
        o1, o2 = self._overlaps(P)
        o = np.minimum(o1, o2)
        k = int(np.argmin(o))
        return 2 * k + (0 if o1[k] <= o2[k] else 1)


@dataclass(frozen=True, eq=False)
class CirclePolyline(_Packed):
    """Circle of radius ``radius`` centred at P = B_loc q[idx] + P0 against the polyline
    ``vertices`` (open, of body A); the circle lies on the left of the polyline's direction."""

    idx: np.ndarray
    B_loc: np.ndarray
    P0: np.ndarray
    radius: float
    vertices: np.ndarray
    kind = kernel.CIRCLE

    def __post_init__(self):
        object.__setattr__(self, "idx", _distinct(self.idx))
        object.__setattr__(self, "B_loc", np.asarray(self.B_loc, float).reshape(2, -1))
        object.__setattr__(self, "P0", np.asarray(self.P0, float).reshape(2))
        v = np.asarray(self.vertices, float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 2:
            raise InputError("polyline", "needs >= 2 vertices (x, y)")
        if not self.radius > 0:
            raise InputError("radius", f"must be > 0, got {self.radius:g}")
        object.__setattr__(self, "vertices", v)
        e = v[1:] - v[:-1]
        segments = np.column_stack([v[:-1], e]).ravel()
        object.__setattr__(self, "gf", np.concatenate([[float(self.radius)], self.P0,
                                                       self.B_loc.ravel(), [len(e)], segments]))

    def _closest(self, P):
        a, b = self.vertices[:-1], self.vertices[1:]
        e = b - a
        t = np.clip(np.einsum("ij,ij->i", P - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
        c = a + t[:, None] * e
        d = np.linalg.norm(P - c, axis=1)
        k = int(np.argmin(d))
        return k, c[k], d[k], t[k]

    def feature(self, q: np.ndarray) -> int:
        P = self.B_loc @ q[self.idx] + self.P0
        k, _, _, t = self._closest(P)
        return 3 * k + (0 if t <= 0 else (2 if t >= 1 else 1))
