"""The shafts of Table 3.6 (thesis 3.4.7) on a synchronizer case.

Timoshenko beams on the x axis with 0.5 mm elements (the thesis's B31 size); the input shaft
runs from the hub bore centre to its free end, the output shaft from the clutch-body bore
centre through its back face to its free end (end points from
:func:`synchrofem.mesh.params.shaft_params`). The first beam node is the reference node of an
RBE2 (``coupling="rigid"``, default) or RBE3 (``"distributing"``) coupling of the named bore
surface. Bearings: input end revolute (free to rotate about x), output end cylindrical (free
to rotate and slide along x); the applied inertia of Table 3.1 is a lumped polar inertia at
the output end.
"""

from __future__ import annotations

import numpy as np

from synchrofem.errors import InputError
from synchrofem.fe import beam
from synchrofem.fe import constraints as con
from synchrofem.fe.system import SystemBuilder
from synchrofem.mesh.params import shaft_params

BEAM_ELEMENT_M = 0.5e-3          # thesis 3.4.7: B31 beams of 0.5 mm
COUPLINGS = ("rigid", "distributing")
# (part whose bore carries the shaft, shaft, bearing at the shaft's free end)
SHAFTS = (("hub", "input_shaft", "revolute"), ("clutch_body", "output_shaft", "cylindrical"))


def bore_nodes(surfaces, part: str) -> np.ndarray:
    key = f"{part}:bore"
    if key not in surfaces:
        raise InputError("geometry", f"named surface 'surf:{key}' missing; the shafts couple to it")
    return np.unique(surfaces[key])


def add_shafts(builder: SystemBuilder, syn, solid, surfaces, config: str,
               coupling: str = "rigid", element_m: float = BEAM_ELEMENT_M) -> dict:
    """Input and output shafts as Timoshenko beams, bore couplings, bearings, applied inertia
    on the system being built for ``solid``. Returns {bore part: bearing kind}."""
    if config not in syn.shafts:
        raise InputError("shafts", f"unknown configuration {config!r}; known: {sorted(syn.shafts)}")
    if coupling not in COUPLINGS:
        raise InputError("coupling", f"must be one of {COUPLINGS}, got {coupling!r}")
    cfg = syn.shafts[config]
    steel = syn.materials["steel"]
    sec = beam.hollow_circle(cfg.outer_diameter_m, cfg.inner_diameter_m, steel.poisson_ratio)
    bearings = {}
    make = con.rigid if coupling == "rigid" else con.distributing
    tag = "RBE2" if coupling == "rigid" else "RBE3"
    for part, which, bearing in SHAFTS:
        nodes = bore_nodes(surfaces, part)
        ref = np.array([float(solid.points[nodes, 0].mean()), 0.0, 0.0])
        x1 = shaft_params(syn, which, config, "beam").x1_m
        n_el = max(1, int(round(abs(x1 - ref[0]) / element_m)))
        bn = builder.add_beam(ref, (x1, 0.0, 0.0), sec, steel, n_el, body=which)
        xyz, dofs = solid.points[nodes], solid.node_dofs(nodes)
        builder.constrain(lambda n, xyz=xyz, dofs=dofs, ref=ref, r=bn[0], lab=which:
                          make(xyz, dofs, ref, r, n, label=f"{tag} {lab}"))
        builder.constrain(lambda n, end=bn[-1], kind=bearing, lab=which:
                          con.joint(kind, None, end, n, f"bearing {lab} ({kind})"))
        if which == "output_shaft":
            builder.add_inertia(bn[-1], 0.0, (syn.test.applied_inertia_kgm2, 0.0, 0.0))
        bearings[part] = bearing
    return bearings
