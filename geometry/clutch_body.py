"""Clutch body ring: outer friction cone (nose towards the hub) and a dog-tooth ring with
chamfers towards the sleeve, joined by a web behind the synchronizer ring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from geometry import occ as g
from geometry.profile import Profile, polygon

DELTA = 1e-4


@dataclass(frozen=True)
class ClutchBodyParams:
    key: str
    half_angle_rad: float
    x_cone_centre_m: float
    x_cone_start_m: float
    x_cone_end_m: float
    cone_r_m: float            # mean radius of its (outer) friction surface
    bore_r_m: float
    x_web_m: float             # front face of the web (behind the rings)
    x_dog_m: float             # dog-tooth tips (front of the dog ring)
    x_back_m: float
    dog_root_r_m: float
    dog_tip_r_m: float
    dog_eq_r_m: float
    n_teeth: int
    tooth_thickness_m: float
    chamfer_angle_rad: float
    dog_length_m: float


def cone_r(p: ClutchBodyParams, x: float) -> float:
    return p.cone_r_m + (x - p.x_cone_centre_m) * math.tan(p.half_angle_rad)


def profile(p: ClutchBodyParams, detail: str) -> Profile:
    xs, xe = p.x_cone_start_m, p.x_cone_end_m
    if detail == "full":  # teeth run from the dog tips back into the web (no ring under them)
        return polygon(((xs, p.bore_r_m), "nose_face"), ((xs, cone_r(p, xs)), "cone_outer"),
                       ((xe, cone_r(p, xe)), "cone_shoulder"),
                       ((p.x_web_m, cone_r(p, xe)), "web_face"),
                       ((p.x_web_m, p.dog_root_r_m), "dog_root"),
                       ((p.x_back_m, p.dog_root_r_m), "back"), ((p.x_back_m, p.bore_r_m), "bore"))
    top = p.dog_eq_r_m
    return polygon(((xs, p.bore_r_m), "nose_face"), ((xs, cone_r(p, xs)), "cone_outer"),
                   ((xe, cone_r(p, xe)), "cone_shoulder"), ((p.x_web_m, cone_r(p, xe)), "web_face"),
                   ((p.x_web_m, p.dog_root_r_m), "dog_bore"),
                   ((p.x_dog_m, p.dog_root_r_m), "dog_chamfers" if detail == "axisym" else "dog_front"),
                   ((p.x_dog_m, top), "dog_flanks" if detail == "axisym" else "dog_root"),
                   ((p.x_back_m, top), "back"), ((p.x_back_m, p.bore_r_m), "bore"))


def build(p: ClutchBodyParams, detail: str) -> g.Built:
    prof = profile(p, detail)
    vol = g.revolve(prof)
    rules = []
    if detail == "full":
        pitch = 2 * math.pi / p.n_teeth
        x1 = p.x_web_m + 2 * DELTA
        teeth = [g.tooth(p.x_dog_m, x1, p.dog_root_r_m - DELTA, p.dog_tip_r_m,
                         p.tooth_thickness_m, (k + 0.5) * pitch, p.chamfer_angle_rad, None)
                 for k in range(p.n_teeth)]
        vol = g.fuse(vol, teeth)
        rules += g.tooth_rules(p.x_dog_m, x1, p.dog_root_r_m - DELTA, p.dog_tip_r_m, "dog",
                               "dog_chamfers")
    g.occ.synchronize()
    rules += g.profile_rules(prof)
    surfaces = g.name_surfaces([vol], p.key, rules)
    refine = [t for n, ts in surfaces.items() if "cone" in n or "dog" in n for t in ts]
    return g.Built(volumes={f"part:{p.key}": [vol]}, surfaces=surfaces, refine=refine)
