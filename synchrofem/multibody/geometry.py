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

import math
from dataclasses import dataclass, field

import numpy as np

from synchrofem.errors import InputError
from synchrofem.multibody.laws import fdot


def _distinct(idx) -> np.ndarray:
    """The coordinate indices of a geometry; each at most once (a coordinate listed twice
    would take its force twice in the force loop but once in the Jacobian: merge them)."""
    idx = np.asarray(idx, np.int64)
    if len(set(idx.tolist())) != len(idx):
        raise InputError("idx", f"coordinates must be distinct, got {idx.tolist()}")
    return idx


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
        object.__setattr__(self, "idx", _distinct(self.idx))
        object.__setattr__(self, "a_loc", np.asarray(self.a_loc, float))
        w = np.asarray(self.w_loc, float)
        if w.size == 0:
            w = np.zeros((len(self.idx), 0))
        object.__setattr__(self, "w_loc", w.reshape(len(self.idx), -1))
        # plain-float copies for :meth:`local` (the force loop runs on Python floats)
        object.__setattr__(self, "_local", (self.a_loc.tolist(), self.w_loc.T.tolist()))
        object.__setattr__(self, "_i_f", self.idx.tolist())
        object.__setattr__(self, "_a_f", self.a_loc.tolist())

    def evaluate(self, q: np.ndarray):
        """(g, a_loc, w_loc) at q."""
        return self.gap(q), self.a_loc, self.w_loc

    def gap(self, q) -> float:
        """g at q (an array or a list: the force loop passes Python lists)."""
        return fdot(self._a_f, [q[i] for i in self._i_f]) + self.g0

    def local(self, q, frame_if_open: bool = True):
        """(g, a, tangent columns) as Python floats / lists (the same values as
        :meth:`evaluate`; ``frame_if_open`` False: (g, None, None) where g >= 0)."""
        a, w = self._local
        return self.gap(q), a, w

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


class _PlanarContact:
    """Gap, contact frame and evaluation of a planar contact from its ``_gap_normal(q) ->
    (g, n0, n1)`` (the normal in the contact plane) and ``_B_cols`` (the columns of B_loc as
    float pairs): a = B^T n, the tangent t = n rotated by +90 deg."""

    def gap(self, q: np.ndarray) -> float:
        return self._gap_normal(q)[0]

    def local(self, q, frame_if_open: bool = True):
        """(g, a = B^T n, [B^T t]) in plain floats, t = n rotated by +90 deg
        (``frame_if_open`` False: (g, None, None) where g >= 0)."""
        g, n0, n1 = self._gap_normal(q)
        if g >= 0.0 and not frame_if_open:
            return g, None, None
        cols = self._B_cols
        return (g, [b0 * n0 + b1 * n1 for b0, b1 in cols],
                [[b1 * n0 - b0 * n1 for b0, b1 in cols]])

    def evaluate(self, q: np.ndarray):
        g, a, w = self.local(q)
        return g, np.array(a), np.array(w).T


@dataclass(frozen=True, eq=False)
class ConvexPolygons(_PlanarContact):
    """Polygon A (fixed) against polygon B translated by P = B_loc q[idx] + P0."""

    idx: np.ndarray
    B_loc: np.ndarray              # (2, len(idx))
    P0: np.ndarray                 # (2,)
    poly_a: np.ndarray
    poly_b: np.ndarray
    period: float = 0.0            # > 0: P[1] is wrapped into [0, period) (a tooth row)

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
        # plain floats of the bounding boxes and B for the fast path (:meth:`local`)
        object.__setattr__(self, "_box_f", tuple(x.tolist() for x in
                                                 (*self._box_a, *self._box_b)))
        object.__setattr__(self, "_B_cols", self.B_loc.T.tolist())
        object.__setattr__(self, "_axes_sign", (self._axes, self._pa.max(axis=0),
                                                self._pa.min(axis=0), self._pb.max(axis=0),
                                                self._pb.min(axis=0)))
        # per axis (n_x, n_y, max_A n, min_A n, max_B n, min_B n) in plain floats
        object.__setattr__(self, "_axis_rows", tuple(zip(*(x.tolist() for x in (
            axes[:, 0], axes[:, 1], *self._axes_sign[1:])))))
        object.__setattr__(self, "_pos_terms", (tuple(self.idx.tolist()),
                                                tuple(map(tuple, self.B_loc.tolist())),
                                                tuple(self.P0.tolist())))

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

    def _position_f(self, q) -> tuple[float, float]:
        """:meth:`position` in plain floats (q an array or a list)."""
        idx, (b0, b1), (c0, c1) = self._pos_terms
        qs = [q[i] for i in idx]
        p0 = fdot(b0, qs) + c0
        p1 = fdot(b1, qs) + c1
        if self.period > 0:
            p1 = p1 % self.period
        return float(p0), float(p1)

    def _gap_normal(self, q) -> tuple[float, float, float]:
        """(g, n_x, n_y): the gap and the unit normal (from A to B) in the plane, in plain
        floats. Apart along a box axis, that axis is the normal (continuous with the
        polygons' own normal where an axis-parallel face touches first, e.g. a tooth flank);
        overlapping boxes: the separating-axis test, overlap along axis n
        o(n) = min(max_A n - min_B n, max_B n - min_A n), the least one (the first of
        equal ones) and its sign."""
        p0, p1 = self._position_f(q)
        alo0, alo1, ahi0, ahi1, blo0, blo1, bhi0, bhi1 = (*self._box_f[0], *self._box_f[1],
                                                          *self._box_f[2], *self._box_f[3])
        below0, below1 = alo0 - (bhi0 + p0), alo1 - (bhi1 + p1)
        above0, above1 = (blo0 + p0) - ahi0, (blo1 + p1) - ahi1
        sep0, sep1 = max(below0, above0), max(below1, above1)
        if sep0 >= sep1:             # np.argmax: the first of equal maxima
            if sep0 > 0.0:
                return sep0, (1.0 if above0 >= below0 else -1.0), 0.0
        elif sep1 > 0.0:
            return sep1, 0.0, (1.0 if above1 >= below1 else -1.0)
        best = None
        for n0, n1, max_a, min_a, max_b, min_b in self._axis_rows:
            shift = n0 * p0 + n1 * p1
            o1 = max_a - (min_b + shift)          # B must move along +n by o1 to separate
            o2 = (max_b + shift) - min_a          # ... or along -n by o2
            o = o1 if o1 <= o2 else o2
            if best is None or o < best[0]:
                best = (o, n0, n1) if o1 <= o2 else (o, -n0, -n1)
        o, n0, n1 = best
        return -o, n0, n1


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
class CirclePolyline(_PlanarContact):
    """Circle of radius ``radius`` centred at P = B_loc q[idx] + P0 against the polyline
    ``vertices`` (open, of body A); the circle lies on the left of the polyline's direction."""

    idx: np.ndarray
    B_loc: np.ndarray
    P0: np.ndarray
    radius: float
    vertices: np.ndarray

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
        object.__setattr__(self, "_segments", tuple(zip(*(x.tolist() for x in
                                                          (v[:-1, 0], v[:-1, 1], e[:, 0],
                                                           e[:, 1])))))
        object.__setattr__(self, "_B_cols", self.B_loc.T.tolist())
        object.__setattr__(self, "_pos_terms", (tuple(self.idx.tolist()),
                                                tuple(map(tuple, self.B_loc.tolist())),
                                                tuple(self.P0.tolist())))

    def _closest(self, P):
        a, b = self.vertices[:-1], self.vertices[1:]
        e = b - a
        t = np.clip(np.einsum("ij,ij->i", P - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
        c = a + t[:, None] * e
        d = np.linalg.norm(P - c, axis=1)
        k = int(np.argmin(d))
        return k, c[k], d[k], t[k]

    def _gap_normal(self, q) -> tuple[float, float, float]:
        """(g, n_x, n_y) in plain floats: distance to the closest segment minus the radius,
        normal from the closest point to the centre."""
        idx, (b0, b1), (c0, c1) = self._pos_terms
        qs = [q[i] for i in idx]
        px = float(fdot(b0, qs) + c0)
        py = float(fdot(b1, qs) + c1)
        best = None
        for k, (ax, ay, ex, ey) in enumerate(self._segments):
            t = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            dx, dy = px - (ax + t * ex), py - (ay + t * ey)
            d = math.sqrt(dx * dx + dy * dy)
            if best is None or d < best[0]:      # np.argmin: the first of equal minima
                best = (d, dx, dy, k)
        d, dx, dy, k = best
        if d > 0:
            return d - self.radius, dx / d, dy / d
        ax, ay, ex, ey = self._segments[k]       # centre on the polyline: left normal
        e = math.sqrt(ex * ex + ey * ey)
        return d - self.radius, -ey / e, ex / e


    def feature(self, q: np.ndarray) -> int:
        P = self.B_loc @ q[self.idx] + self.P0
        k, _, _, t = self._closest(P)
        return 3 * k + (0 if t <= 0 else (2 if t >= 1 else 1))
