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
from itertools import product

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


def parse_goal(spec: str, observed=None, importance: float = 3.0, weight: float = 1.0,
               weight_high: float = 1.0) -> Goal:
    """``RESP=min|max[:L:U]``, ``RESP=target:T[:L:U]`` or ``RESP=range:L:U``. Limits not given
    are the observed range of the response (``observed``: its values), as in Design-Expert."""
    if "=" not in spec:
        raise InputError("goal", f"expected RESPONSE=min|max|target:T|range:L:U, got {spec!r}")
    resp, rhs = (x.strip() for x in spec.split("=", 1))
    parts = [x.strip() for x in rhs.split(":")]
    kind = {"min": "minimize", "minimize": "minimize", "max": "maximize",
            "maximize": "maximize", "target": "target", "range": "in_range",
            "in_range": "in_range"}.get(parts[0].lower())
    if kind is None:
        raise InputError("goal", f"{spec!r}: kind must be min|max|target|range")
    try:
        nums = [float(x) for x in parts[1:]]
    except ValueError:
        raise InputError("goal", f"{spec!r}: limits must be numbers") from None
    target = None
    if kind == "target":
        if not nums:
            raise InputError("goal", f"{spec!r}: give the target, target:T[:L:U]")
        target, nums = nums[0], nums[1:]
    if kind == "in_range" and len(nums) != 2:
        raise InputError("goal", f"{spec!r}: give both limits, range:L:U")
    if len(nums) not in (0, 2):
        raise InputError("goal", f"{spec!r}: give both limits L:U or none")
    if nums:
        low, high = nums
    else:
        if observed is None or not np.any(np.isfinite(np.asarray(observed, dtype=float))):
            raise InputError("goal", f"{spec!r}: no observed values for default limits")
        obs = np.asarray(observed, dtype=float)
        low, high = float(np.nanmin(obs)), float(np.nanmax(obs))
    return Goal(resp, kind, low, high, target=target, weight=weight, weight_high=weight_high,
                importance=importance)


def shortfall(y, goal: Goal) -> np.ndarray:
    """How far (in units of U - L) ``y`` is from where the goal's desirability is > 0."""
    y = np.asarray(y, dtype=float)
    span = goal.high - goal.low
    below = np.maximum(goal.low - y, 0.0) / span
    above = np.maximum(y - goal.high, 0.0) / span
    if goal.kind == "maximize":
        return below + (y <= goal.low) * 1e-9
    if goal.kind == "minimize":
        return above + (y >= goal.high) * 1e-9
    return below + above


@dataclass(frozen=True)
class Optimum:
    point: dict
    responses: dict
    desirabilities: dict
    D: float
    goals: tuple = ()

    def to_dict(self) -> dict:
        return {"point": self.point, "responses": self.responses,
                "desirabilities": self.desirabilities, "D": self.D,
                "goals": [vars(g) for g in self.goals]}


def optimize_desirability(analyses: dict, goals: list[Goal], n_starts: int = 6,
                          seed: int = 0, fixed: dict | None = None,
                          n_sample: int = 2000) -> Optimum:
    """Maximize D over the coded cube [-1, 1]^k of the continuous factors shared by the
    ``analyses`` (response name -> Analysis), for every level combination of the categorical
    factors not ``fixed`` (name -> level), the best kept.

    The objective is evaluated at once on the centre, the design points and ``n_sample``
    random points (``seed``); bounded Powell searches start from the ``n_starts`` best of them.
    Where D = 0 the objective is the total shortfall of the goals (> 0), so a search started
    in an infeasible corner still moves towards the region where every desirability is
    positive."""

    missing = [g.response for g in goals if g.response not in analyses]
    if missing:
        raise InputError("goal", f"no analysis for response(s) {missing}")
    if not goals:
        raise InputError("goal", "give at least one goal")
    first = next(iter(analyses.values()))
    names = [f.name for f in first.data.factors]
    for g in goals:
        other = [f.name for f in analyses[g.response].data.factors]
        if other != names:
            raise InputError("goal", f"{g.response}: analysed on factors {other}, not {names}")
    facs = [f for f in first.data.factors if not f.categorical]
    cats = [f for f in first.data.factors if f.categorical]
    fixed = dict(fixed or {})
    for k, v in fixed.items():
        f = next((c for c in cats if c.name == k), None)
        if f is None or v not in f.levels:
            raise InputError("fixed", f"{k}={v!r}: not a categorical factor level "
                             f"({ {c.name: list(c.levels) for c in cats} })")
    weights = [g.importance for g in goals]

    def point(z, levels):
        p = {f.name: np.atleast_1d(f.centre + np.asarray(zi) * f.half_range)
             for f, zi in zip(facs, z)}
        n = len(next(iter(p.values()))) if p else 1
        p.update({k: np.full(n, v, dtype=object) for k, v in levels.items()})
        return p

    def evaluate(z, levels):
        p = point(z, levels)
        ys = [analyses[g.response].predict(p) for g in goals]
        D = overall([desirability(y, g) for y, g in zip(ys, goals)], weights)
        short = sum(shortfall(y, g) for y, g in zip(ys, goals))
        bad = ~np.all(np.isfinite(np.array(ys)), axis=0)
        return np.where(bad, 1e6, np.where(D > 0, -D, short))

    rng = np.random.default_rng(seed)
    design_z = first.data.coded[:, [i for i, f in enumerate(first.data.factors)
                                    if not f.categorical]]
    best = None
    for combo in product(*[[fixed[f.name]] if f.name in fixed else f.levels for f in cats]):
        levels = dict(zip([f.name for f in cats], combo))
        cand = np.vstack([np.zeros((1, len(facs))), np.clip(design_z, -1, 1),
                          rng.uniform(-1, 1, size=(n_sample, len(facs)))])
        obj = evaluate(cand.T, levels)
        starts = cand[np.argsort(obj, kind="stable")[:max(n_starts, 1)]]
        for z0 in starts:
            res = optimize.minimize(lambda z: float(evaluate(z, levels)[0]), z0,
                                    method="Powell", bounds=[(-1, 1)] * len(facs),
                                    options={"xtol": 1e-4, "ftol": 1e-9})
            if best is None or res.fun < best[0]:
                best = (float(res.fun), np.clip(res.x, -1, 1), levels)
    _, z, levels = best
    p = point(z, levels)
    resp = {g.response: float(analyses[g.response].predict(p)[0]) for g in goals}
    des = {g.response: float(desirability(resp[g.response], g)) for g in goals}
    D = float(overall([np.array([des[g.response]]) for g in goals], weights)[0])
    pt = {f.name: float(p[f.name][0]) for f in facs}
    pt.update(levels)
    return Optimum(point=pt, responses=resp, desirabilities=des, D=D, goals=tuple(goals))
