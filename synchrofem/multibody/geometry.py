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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synchrofem.errors import InputError


def _rot90(n: np.ndarray) -> np.ndarray:
    return np.array([-n[1], n[0]])


@dataclass(frozen=True, eq=False)
class LinearGap:
    """g = a_loc . q[idx] + g0; tangents ``w_loc`` (len(idx), k) (k = 0: frictionless)."""

    idx: np.ndarray
    a_loc: np.ndarray
    g0: float
    w_loc: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self):
        object.__setattr__(self, "idx", np.asarray(self.idx, np.int64))
        object.__setattr__(self, "a_loc", np.asarray(self.a_loc, float))
        w = np.asarray(self.w_loc, float)
        if w.size == 0:
            w = np.zeros((len(self.idx), 0))
        object.__setattr__(self, "w_loc", w.reshape(len(self.idx), -1))

    def evaluate(self, q: np.ndarray):
        """(g, a_loc, w_loc) at q."""
        return float(self.a_loc @ q[self.idx]) + self.g0, self.a_loc, self.w_loc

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
class ConvexPolygons:
    """Polygon A (fixed) against polygon B translated by P = B_loc q[idx] + P0."""

    idx: np.ndarray
    B_loc: np.ndarray              # (2, len(idx))
    P0: np.ndarray                 # (2,)
    poly_a: np.ndarray
    poly_b: np.ndarray
    period: float = 0.0            # > 0: P[1] is wrapped into [0, period) (a tooth row)

    def __post_init__(self):
        object.__setattr__(self, "idx", np.asarray(self.idx, np.int64))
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

    def _overlaps(self, P):
        ax = self._axes
        shift = ax @ P
        max_a, min_a = self._pa.max(axis=0), self._pa.min(axis=0)
        max_b, min_b = self._pb.max(axis=0) + shift, self._pb.min(axis=0) + shift
        o1 = max_a - min_b            # B must move along +n by o1 to separate
        o2 = max_b - min_a            # ... or along -n by o2
        return o1, o2

    def position(self, q: np.ndarray) -> np.ndarray:
        P = self.B_loc @ q[self.idx] + self.P0
        if self.period > 0:
            P[1] = P[1] % self.period
        return P

    def _box_gap(self, P) -> tuple[float, np.ndarray]:
        """Separation of the bounding boxes (> 0: apart; a lower bound of the distance) and
        the unit normal (from A to B) of the axis along which they are apart."""
        (alo, ahi), (blo, bhi) = self._box_a, self._box_b
        below, above = alo - (bhi + P), (blo + P) - ahi
        sep = np.maximum(below, above)
        k = int(np.argmax(sep))
        n = np.zeros(2)
        n[k] = 1.0 if above[k] >= below[k] else -1.0
        return float(sep[k]), n

    def evaluate(self, q: np.ndarray):
        P = self.position(q)
        box, n_box = self._box_gap(P)
        if box > 0.0:
            # apart along a box axis: that axis is the normal (continuous with the polygons'
            # own normal where an axis-parallel face touches first, e.g. a tooth flank)
            return box, self.B_loc.T @ n_box, (self.B_loc.T @ _rot90(n_box))[:, None]
        o1, o2 = self._overlaps(P)
        o = np.minimum(o1, o2)
        k = int(np.argmin(o))
        n = self._axes[k] * (1.0 if o1[k] <= o2[k] else -1.0)
        g = -float(o[k])
        return g, self.B_loc.T @ n, (self.B_loc.T @ _rot90(n))[:, None]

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
class CirclePolyline:
    """Circle of radius ``radius`` centred at P = B_loc q[idx] + P0 against the polyline
    ``vertices`` (open, of body A); the circle lies on the left of the polyline's direction."""

    idx: np.ndarray
    B_loc: np.ndarray
    P0: np.ndarray
    radius: float
    vertices: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "idx", np.asarray(self.idx, np.int64))
        object.__setattr__(self, "B_loc", np.asarray(self.B_loc, float).reshape(2, -1))
        object.__setattr__(self, "P0", np.asarray(self.P0, float).reshape(2))
        v = np.asarray(self.vertices, float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 2:
            raise InputError("polyline", "needs >= 2 vertices (x, y)")
        if not self.radius > 0:
            raise InputError("radius", f"must be > 0, got {self.radius:g}")
        object.__setattr__(self, "vertices", v)

    def _closest(self, P):
        a, b = self.vertices[:-1], self.vertices[1:]
        e = b - a
        t = np.clip(np.einsum("ij,ij->i", P - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
        c = a + t[:, None] * e
        d = np.linalg.norm(P - c, axis=1)
        k = int(np.argmin(d))
        return k, c[k], d[k], t[k]

    def evaluate(self, q: np.ndarray):
        P = self.B_loc @ q[self.idx] + self.P0
        k, c, d, _ = self._closest(P)
        if d > 0:
            n = (P - c) / d
        else:  # centre on the polyline: left normal of the segment
            e = self.vertices[k + 1] - self.vertices[k]
            n = _rot90(e / np.linalg.norm(e))
        return float(d - self.radius), self.B_loc.T @ n, (self.B_loc.T @ _rot90(n))[:, None]

    def feature(self, q: np.ndarray) -> int:
        P = self.B_loc @ q[self.idx] + self.P0
        k, _, _, t = self._closest(P)
        return 3 * k + (0 if t <= 0 else (2 if t >= 1 else 1))
