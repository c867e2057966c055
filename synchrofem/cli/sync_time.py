"""``synchrofem sync-time``: the analytical synchronization-time model (eqs 3.1-3.25).

The operating-condition options (shared with ``synchrofem shift``) are validated by
:func:`synchrofem.conditions.resolve` (its plausibility bounds, named by the option in the
error); only ``--alpha-deg``, given in degrees, is checked here, against the same bounds.
"""

from __future__ import annotations

import math

from synchrofem.cli import number
from synchrofem.conditions import BOUNDS, DRAG_SIDES
from synchrofem.store import to_json
from synchrofem.synctime import evaluate

_LO, _HI, _, _LO_OPEN, _HI_OPEN = BOUNDS["half_angle_rad"]
ALPHA_DEG = number(math.degrees(_LO), math.degrees(_HI), "deg", _LO_OPEN, _HI_OPEN)


def _run(args) -> int:

    r = evaluate(args.synchronizer, **condition_kwargs(args))
    out = {"synchronizer": args.synchronizer, "sync_time_s": r.sync_time_s,
           "limit_time_s": r.limit_time_s, "regime": r.regime,
           "friction_energy_J": r.friction_energy_J, "contact_pressure_Pa": r.contact_pressure_Pa,
           "max_cone_torque_Nm": r.max_torque_Nm, "inputs": r.inputs}
    if args.json:
        print(to_json(out))
    else:
        print(f"{args.synchronizer}: t_s = {r.sync_time_s:.4f} s ({r.regime.replace('_', ' ')}), "
              f"t_lim = {r.limit_time_s:.4f} s, friction energy = {r.friction_energy_J:.1f} J, "
              f"cone torque = {r.max_torque_Nm:.2f} N*m, "
              f"contact pressure = {r.contact_pressure_Pa / 1e6:.2f} MPa")
    return 0


def condition_kwargs(args) -> dict:
    """The :func:`synchrofem.conditions.resolve` keywords given on the command line (options
    of :func:`add_condition_options`); None = the catalog's value."""
    kw = {k: getattr(args, k, None) for k in ("mu", "force_N", "ramp_s", "inertia_kgm2",
                                               "delta_omega_rpm", "drag_Nm", "drag_side",
                                               "initial_force_N")}
    alpha = getattr(args, "alpha_deg", None)
    kw["half_angle_rad"] = None if alpha is None else math.radians(alpha)
    return kw


def add_condition_options(p) -> None:
    """Options overriding the Table 3.1 conditions (shared with ``synchrofem shift``)."""
    p.add_argument("--synchronizer", default="SC-74", help="SC-74 | DC-170 | TC-100")
    p.add_argument("--mu", type=float, help="cone friction coefficient (> 0)")
    p.add_argument("--force-N", dest="force_N", type=float, help="peak fork force, N (> 0)")
    p.add_argument("--ramp-s", dest="ramp_s", type=float, help="force ramp time, s (>= 0)")
    p.add_argument("--inertia-kgm2", dest="inertia_kgm2", type=float,
                   help="applied inertia, kg*m^2 (> 0)")
    p.add_argument("--delta-omega-rpm", dest="delta_omega_rpm", type=float,
                   help="speed difference to synchronize, rpm (> 0)")
    p.add_argument("--drag-Nm", dest="drag_Nm", type=float,
                   help="drag torque, N*m, braking the rotation of --drag-side (negative: "
                   "driving); on the output side, which turns faster on this rig, it assists "
                   "synchronization")
    p.add_argument("--drag-side", dest="drag_side", choices=DRAG_SIDES,
                   help="where the drag acts: output (default; the synchronized inertia) or "
                   "input (speed-controlled by the rig's motor: no effect on the slip)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def register(sub) -> None:
    p = sub.add_parser("sync-time", help="analytical synchronization time (ramped force)")
    add_condition_options(p)
    p.add_argument("--initial-force-N", dest="initial_force_N", type=float,
                   help="fork force at t = 0, N (default: catalog, 0)")
    p.add_argument("--alpha-deg", dest="alpha_deg", type=ALPHA_DEG,
                   help="cone half-angle, deg (default: catalog)")
    p.set_defaults(func=_run)
