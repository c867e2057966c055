"""Degrees of freedom of a spatial mechanism: the Gruebler-Kutzbach count and the rank of the
joint constraints.

Gruebler-Kutzbach (thesis 2.9.1): DOF = 6 n_b - sum m_j, n_b moving bodies, m_j the number of
constraints of joint j. It counts every constraint as independent. The mobility is the
dimension of the space of admissible small motions: each body has a twist (translation
velocity u_i at the origin, angular velocity w_i); a joint between bodies i and j at point P
with unit axis e constrains the relative twist (u_r, w_r) = (u_j - u_i, w_j - w_i), whose
point velocity at P is u_r + w_r x P:

=============  ======================================================  ===
joint          constrained                                             m
=============  ======================================================  ===
spherical      point velocity at P (3)                                 3
revolute       point velocity at P (3), w_r normal to e (2)            5
cylindrical    point velocity at P normal to e (2), w_r normal to e    4
prismatic      point velocity normal to e (2), w_r (3)                 5
fixed          point velocity (3), w_r (3)                             6
=============  ======================================================  ===

so mobility = 6 n_b - rank(A) with A the stacked constraint rows, and
``redundant = sum m_j - rank(A)`` constraints are implied by the others (e.g. two coaxial
cylindrical joints on one body). Ground is body ``None`` (zero twist).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synchrofem.errors import InputError

CONSTRAINTS = {"spherical": 3, "revolute": 5, "cylindrical": 4, "prismatic": 5, "fixed": 6}


@dataclass(frozen=True)
class Joint:
    body_i: str | None        # None: ground
    body_j: str | None
    kind: str
    point_m: tuple[float, float, float]
    axis: tuple[float, float, float]
    constraints: int | None = None   # as a table counts it (default: CONSTRAINTS[kind])

    @property
    def m(self) -> int:
        return CONSTRAINTS[self.kind] if self.constraints is None else int(self.constraints)


def gruebler_kutzbach(n_bodies: int, joints) -> int:
    return 6 * int(n_bodies) - sum(j.m for j in joints)


def _skew(r):
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _perp(e):
    e = np.asarray(e, float) / np.linalg.norm(e)
    a = np.eye(3)[int(np.argmin(np.abs(e)))]
    b1 = np.cross(e, a)
    b1 /= np.linalg.norm(b1)
    return np.vstack([b1, np.cross(e, b1)])


def constraint_rows(joint: Joint) -> tuple[np.ndarray, np.ndarray]:
    """(T, R): rows acting on the relative (translation at origin, rotation) twist."""
    if joint.kind not in CONSTRAINTS:
        raise InputError("kind", f"unknown joint {joint.kind!r}; known {sorted(CONSTRAINTS)}")
    P = np.asarray(joint.point_m, float)
    point = np.hstack([np.eye(3), -_skew(P)])          # u + w x P = u - [P]x w
    rot = np.hstack([np.zeros((3, 3)), np.eye(3)])
    nrm = _perp(joint.axis)
    rows = {"spherical": [point], "revolute": [point, nrm @ rot],
            "cylindrical": [nrm @ point, nrm @ rot], "prismatic": [nrm @ point, rot],
            "fixed": [point, rot]}[joint.kind]
    A = np.vstack(rows)
    return A[:, :3], A[:, 3:]


def mobility(bodies, joints) -> dict:
    """Gruebler-Kutzbach count, rank-based mobility and the number of redundant constraints."""
    names = list(bodies)
    col = {b: 6 * i for i, b in enumerate(names)}
    rows = []
    for j in joints:
        for b in (j.body_i, j.body_j):
            if b is not None and b not in col:
                raise InputError("joints", f"joint refers to unknown body {b!r}")
        T, R = constraint_rows(j)
        A = np.zeros((T.shape[0], 6 * len(names)))
        for b, sign in ((j.body_j, 1.0), (j.body_i, -1.0)):
            if b is not None:
                A[:, col[b]:col[b] + 3] += sign * T
                A[:, col[b] + 3:col[b] + 6] += sign * R
        rows.append(A)
    A = np.vstack(rows) if rows else np.zeros((0, 6 * len(names)))
    rank = int(np.linalg.matrix_rank(A, tol=1e-9 * max(1.0, np.abs(A).max(initial=0.0))))
    counted = sum(j.m for j in joints)
    return {"bodies": len(names), "constraints_counted": counted,
            "gruebler_kutzbach": 6 * len(names) - counted,
            "constraint_rank": rank, "mobility": 6 * len(names) - rank,
            "redundant": counted - rank}
