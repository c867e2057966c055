"""Derringer-Suich desirability and multi-response optimization.

Individual desirabilities (``L``/``U`` the acceptable limits, ``T`` the target, ``w`` weights):

* maximize: 0 below L, ((y - L)/(U - L))^w between, 1 above U;
* minimize: 1 below L, ((U - y)/(U - L))^w between, 0 above U;
* target:   ((y - L)/(T - L))^w1 on [L, T], ((U - y)/(U - T))^w2 on [T, U], 0 outside;
* in range: 1 on [L, U], 0 outside.

Overall D = (prod d_i^r_i)^(1 / sum r_i), r_i the importances (1-5 in Design-Expert).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from synchrofem.errors import InputError

KINDS = ("maximize", "minimize", "target", "in_range")


@dataclass(frozen=True)
class Goal:
    response: str
    kind: str
    low: float
    high: float
    target: float | None = None
    weight: float = 1.0          # w (w1 for target)
    weight_high: float = 1.0     # w2 for target
    importance: float = 3.0

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError("goal", f"kind must be one of {KINDS}, got {self.kind!r}")
        if not self.high > self.low:
            raise InputError("goal", f"{self.response}: needs low < high")
        if self.kind == "target" and not (self.target is not None
                                          and self.low <= self.target <= self.high):
            raise InputError("goal", f"{self.response}: target must lie in [low, high]")
        if self.weight <= 0 or self.weight_high <= 0 or self.importance <= 0:
            raise InputError("goal", f"{self.response}: weights and importance must be > 0")


def desirability(y, goal: Goal) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    L, U = goal.low, goal.high
    if goal.kind == "maximize":
        return np.clip((y - L) / (U - L), 0, 1) ** goal.weight
    if goal.kind == "minimize":
        return np.clip((U - y) / (U - L), 0, 1) ** goal.weight
    if goal.kind == "in_range":
        return ((y >= L) & (y <= U)).astype(float)
    T = goal.target
    lo = np.clip((y - L) / (T - L), 0, 1) ** goal.weight if T > L else (y >= L).astype(float)
    hi = np.clip((U - y) / (U - T), 0, 1) ** goal.weight_high if U > T else \
        (y <= U).astype(float)
    return np.where(y <= T, lo, hi) * ((y >= L) & (y <= U))


def overall(ds: list[np.ndarray], importances) -> np.ndarray:
    r = np.asarray(importances, dtype=float)
    D = np.ones_like(np.asarray(ds[0], dtype=float))
    for d, ri in zip(ds, r):
        D = D * np.asarray(d, dtype=float) ** ri
    return D ** (1.0 / r.sum())


@dataclass(frozen=True)
class Optimum:
    point: dict
    responses: dict
    desirabilities: dict
    D: float


def optimize_desirability(analyses: dict, goals: list[Goal], n_starts: int = 20,
                          seed: int = 0, fixed: dict | None = None) -> Optimum:
    """Maximize D over the coded cube [-1, 1]^k of the continuous factors shared by the
    ``analyses`` (response name -> Analysis); categorical factors at ``fixed`` levels."""
    missing = [g.response for g in goals if g.response not in analyses]
    if missing:
        raise InputError("goal", f"no analysis for response(s) {missing}")
    first = next(iter(analyses.values()))
    facs = [f for f in first.data.factors if not f.categorical]
    fixed = dict(fixed or {})
    for f in first.data.factors:
        if f.categorical and f.name not in fixed:
            fixed[f.name] = f.levels[0]

    def point(z):
        p = {f.name: np.array([f.centre + zi * f.half_range]) for f, zi in zip(facs, z)}
        p.update({k: np.array([v], dtype=object) for k, v in fixed.items()})
        return p

    def D_of(z):
        p = point(z)
        ds = [desirability(analyses[g.response].predict(p), g) for g in goals]
        return float(overall(ds, [g.importance for g in goals])[0])

    rng = np.random.default_rng(seed)
    best = None
    for z0 in rng.uniform(-1, 1, size=(n_starts, len(facs))):
        res = optimize.minimize(lambda z: -D_of(z), z0, method="Powell",
                                bounds=[(-1, 1)] * len(facs), options={"xtol": 1e-4})
        if best is None or res.fun < best.fun:
            best = res
    z = np.clip(best.x, -1, 1)
    p = point(z)
    resp = {g.response: float(analyses[g.response].predict(p)[0]) for g in goals}
    des = {g.response: float(desirability(resp[g.response], g)) for g in goals}
    return Optimum(point={k: (float(v[0]) if k not in fixed else v[0]) for k, v in p.items()},
                   responses=resp, desirabilities=des, D=D_of(z))
