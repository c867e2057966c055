"""Degrees of freedom of the synchronizer: Table 3.4's joints counted by Gruebler-Kutzbach,
the rank of the same joint constraints (:func:`synchrofem.multibody.mobility.mobility`), and
the generalized coordinates the mechanism model integrates.

Table 3.4 lists 4 constraints for SC-74's CBR-ground revolute and 5 for DC-170's and TC-100's;
a revolute joint has 5. With 5 the Gruebler-Kutzbach count 6 n_b - sum m gives the thesis's
14 / 16 / 18 (with the tabulated 4, SC-74 gives 15). The rank count is larger: the ring(s) sit
on two coaxial cylindrical joints (sleeve, next cone) and the clutch body on a revolute and a
coaxial cylindrical joint, which close a loop ground - hub - sleeve - cones - clutch body -
ground whose constraints are partly implied by each other (``redundant``). Joint axes: the
shaft axis x for hub, sleeve, struts (they slide axially in the hub slots), cones and clutch
body; the radial direction through the ball centre for the balls.
"""

from __future__ import annotations

import numpy as np

from synchrofem import catalog
from synchrofem.multibody.mobility import Joint, mobility

X = (1.0, 0.0, 0.0)


def _body(name: str) -> str:
    return name.replace(" ", "").lower()


def table_joints(synchronizer: str, revolute_constraints: int | None = 5) -> tuple[list, list]:
    """(bodies, joints) of Table 3.4; ``revolute_constraints`` replaces the tabulated count of
    every revolute joint (None: as tabulated)."""
    syn = catalog.load(synchronizer)
    bodies, joints = [], []
    for j in syn.joints:
        bi, bj = _body(j.part_i), _body(j.part_j)
        for b in (bi, bj):
            if b != "ground" and b not in bodies:
                bodies.append(b)
        axis = X
        if bj.startswith("ball"):
            r = np.asarray(j.position_m[1:], float)
            axis = (0.0, *(r / np.linalg.norm(r)))
        m = j.constraints if (j.kind != "revolute" or revolute_constraints is None) \
            else revolute_constraints
        joints.append(Joint(None if bi == "ground" else bi, None if bj == "ground" else bj,
                            j.kind, tuple(j.position_m), axis, m))
    return bodies, joints


def report(synchronizer: str, system=None) -> dict:
    """DOF counts of Table 3.4 (as tabulated and with 5 for every revolute), the rank-based
    mobility, and (``system``) the generalized coordinates integrated."""
    out = {}
    for label, rc in (("table", None), ("revolute_5", 5)):
        bodies, joints = table_joints(synchronizer, rc)
        out[label] = mobility(bodies, joints)
    out["thesis"] = {"SC-74": 14, "DC-170": 16, "TC-100": 18}[synchronizer]
    if system is not None:
        out["integrated_coordinates"] = system.n
        out["coordinates"] = list(system.names)
    return out
