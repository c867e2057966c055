"""Cone rings: the synchronizer (blocker) ring with an inner friction cone, chamfered blocker
teeth and indexing lugs, and the intermediate / inner rings of multi-cone sets, which carry a
friction cone on both sides. One builder for 1-3 cone sets: a ring has an optional outer cone,
an optional inner cone and optional blocker teeth.

Cone radius at axial position x: r(x) = R + (x - x_cc) tan(alpha); it grows towards the
clutch body (+x), so a ring pushed in +x wedges onto its partner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from geometry import occ as g
from geometry.profile import Profile, polygon

DELTA = 1e-4


@dataclass(frozen=True)
class Blocker:
    length_m: float
    root_r_m: float
    tip_r_m: float
    eq_r_m: float
    n_teeth: int
    tooth_thickness_m: float
    chamfer_angle_rad: float


@dataclass(frozen=True)
class Lugs:
    angles_rad: tuple[float, ...]
    width_m: float
    length_m: float
    r_lo_m: float
    r_hi_m: float


@dataclass(frozen=True)
class RingParams:
    key: str
    half_angle_rad: float
    x_cone_centre_m: float
    x_cone_start_m: float
    x_cone_end_m: float
    inner_cone_r_m: float | None      # mean radius of the inner friction surface
    outer_cone_r_m: float | None      # mean radius of the outer friction surface
    x_front_m: float | None = None    # blocker ring: front face (towards the sleeve)
    nose_gap_m: float = 0.0           # blocker ring: inner cone runs this far ahead of the partner
    nose_r_m: float | None = None     # blocker ring: bore of the nose ahead of the cone
    body_r_m: float | None = None     # blocker ring: outer radius behind the blocker band
    blocker: Blocker | None = None
    lugs: Lugs | None = None


def cone_r(p: RingParams, mean_r: float, x: float) -> float:
    return mean_r + (x - p.x_cone_centre_m) * math.tan(p.half_angle_rad)


def profile(p: RingParams, detail: str) -> Profile:
    xs, xe = p.x_cone_start_m, p.x_cone_end_m
    if p.blocker is None:  # intermediate ring between two cones
        ri, ro = p.inner_cone_r_m, p.outer_cone_r_m
        return polygon(((xs, cone_r(p, ri, xs)), "cone_inner"), ((xe, cone_r(p, ri, xe)), "back"),
                       ((xe, cone_r(p, ro, xe)), "cone_outer"), ((xs, cone_r(p, ro, xs)), "front"))
    b = p.blocker
    xf, xn = p.x_front_m, xs - p.nose_gap_m
    if detail == "full":  # the body starts where the roof chamfers end (no knife-edge contact)
        xf += 0.5 * b.tooth_thickness_m / math.tan(b.chamfer_angle_rad)
    # full: the teeth stand on the body cylinder (a 0.1 mm root step would be a sliver face)
    top = b.eq_r_m if detail == "axisym" else p.body_r_m
    ri = p.inner_cone_r_m
    return polygon(((xf, p.nose_r_m), "blocker_chamfers" if detail == "axisym" else "front"),
                   ((xf, top), "blocker_tips" if detail == "axisym" else "blocker_root"),
                   ((xf + b.length_m, top), "blocker_back"),
                   ((xf + b.length_m, p.body_r_m), "outer"),
                   ((xe, p.body_r_m), "back"),
                   ((xe, cone_r(p, ri, xe)), "cone_inner"),
                   ((xn, cone_r(p, ri, xn)), "nose_face"),
                   ((xn, p.nose_r_m), "nose_bore"))


def build(p: RingParams, detail: str) -> g.Built:
    prof = profile(p, detail)
    vol = g.revolve(prof)
    rules = []
    if detail == "full" and p.blocker is not None:
        b = p.blocker
        pitch = 2 * math.pi / b.n_teeth
        xf = p.x_front_m
        teeth = [g.tooth(xf, xf + b.length_m, p.body_r_m - DELTA, b.tip_r_m, b.tooth_thickness_m,
                         (k + 0.5) * pitch, b.chamfer_angle_rad, None) for k in range(b.n_teeth)]
        tools = teeth
        if p.lugs is not None:
            L = p.lugs
            for th in L.angles_rad:
                reach = L.length_m + 0.5 * b.tooth_thickness_m / math.tan(b.chamfer_angle_rad)
                box = g.occ.addBox(xf - L.length_m, L.r_lo_m, -L.width_m / 2, reach + DELTA,
                                   L.r_hi_m - L.r_lo_m, L.width_m)
                g.occ.rotate([(3, box)], 0, 0, 0, 1, 0, 0, th)
                tools.append(box)
        vol = g.fuse(vol, tools)
        rules += g.tooth_rules(xf, xf + b.length_m, p.body_r_m - DELTA, b.tip_r_m, "blocker",
                               "blocker_chamfers")
        if p.lugs is not None:
            L = p.lugs
            rules.append(("lugs", lambda f: bool((f.x <= xf + g.TOL).all()
                                                 and (f.x.min() < xf - g.TOL))))
    g.occ.synchronize()
    rules += g.profile_rules(prof)
    surfaces = g.name_surfaces([vol], p.key, rules)
    refine = [t for n, ts in surfaces.items() if "cone" in n or "blocker" in n for t in ts]
    return g.Built(volumes={f"part:{p.key}": [vol]}, surfaces=surfaces, refine=refine)
