"""Power transforms of a response and the Box-Cox lambda search (Design-Expert style).

The fitted response is y' = (y + k)^lambda (ln(y + k) at lambda = 0), exactly as Design-Expert
fits it (``Std. Dev.``, ``Mean``, ``PRESS`` are then in that scale).

The lambda search fits the *model* to the geometric-mean-scaled Box-Cox transform
``w = (y^lambda - 1) / (lambda g^(lambda - 1))`` (``w = g ln y`` at 0; g the geometric mean),
whose residual sums of squares are comparable across lambda. The profile log-likelihood is
-n/2 ln SS(lambda), so the 95 % confidence interval is
``{lambda : ln SS(lambda) <= ln SS_min + chi2_0.95(1) / n}``.
Recommendation: the standard lambda (-3, -2, -1, -0.5, 0, 0.5, 1, 2, 3) nearest the optimum
that lies inside the interval; if none does, the optimum itself, rounded to 2 decimals, as a
power.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from synchrofem.errors import InputError

STANDARD_LAMBDAS = (-3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0)
LAMBDA_RANGE = (-3.0, 3.0)    # a given power: the range the Box-Cox search covers
_NAMES = {-1.0: "inverse", -0.5: "inverse sqrt", 0.0: "ln", 0.5: "sqrt", 1.0: "none"}


@dataclass(frozen=True)
class Transform:
    """y' = (y + k)^lam (ln at 0). ``lam = 1, k = 0`` is no transform."""

    lam: float = 1.0
    k: float = 0.0

    @property
    def name(self) -> str:
        base = _NAMES.get(float(self.lam), f"power (lambda = {self.lam:g})")
        return base if self.k == 0 else f"{base}, k = {self.k:g}"

    @property
    def identity(self) -> bool:
        return self.lam == 1.0 and self.k == 0.0

    def forward(self, y) -> np.ndarray:
        y = np.asarray(y, dtype=float) + self.k
        if self.identity:
            return y
        if np.any(y <= 0):
            raise InputError("transform", f"{self.name} needs response + k > 0; the smallest "
                             f"is {float(np.min(y)):g} (use a constant k or --transform none)")
        return np.log(y) if self.lam == 0 else y ** self.lam

    def inverse(self, yt) -> np.ndarray:
        yt = np.asarray(yt, dtype=float)
        if self.identity:
            return yt
        if self.lam == 0:
            return np.exp(yt) - self.k
        with np.errstate(invalid="ignore"):
            return np.where(yt > 0, np.abs(yt) ** (1.0 / self.lam), np.nan) - self.k


def parse_transform(text) -> Transform | str:
    """``none`` | ``boxcox`` (-> the string, resolved after the search) | ln | sqrt | inverse |
    ``inverse-sqrt`` | a number (lambda)."""
    if isinstance(text, Transform):
        return text
    t = str(text).strip().lower()
    named = {"none": 1.0, "ln": 0.0, "log": 0.0, "sqrt": 0.5, "inverse": -1.0,
             "inverse-sqrt": -0.5, "inverse_sqrt": -0.5}
    if t == "boxcox":
        return "boxcox"
    if t in named:
        return Transform(named[t])
    try:
        lam = float(t)
    except ValueError:
        raise InputError("transform", f"must be none|boxcox|ln|sqrt|inverse|inverse-sqrt or a "
                         f"number (lambda), got {text!r}") from None
    lo, hi = LAMBDA_RANGE
    if not lo <= lam <= hi:   # also NaN
        raise InputError("transform", f"a power lambda must be a finite number in [{lo:g}, "
                         f"{hi:g}], got {text!r}")
    return Transform(lam)


def scaled_boxcox(y: np.ndarray, lam: float, gm: float) -> np.ndarray:
    if abs(lam) < 1e-12:
        return gm * np.log(y)
    return (y ** lam - 1.0) / (lam * gm ** (lam - 1.0))


@dataclass(frozen=True)
class BoxCoxResult:
    lambdas: np.ndarray
    ln_ss: np.ndarray
    optimum: float
    ci_low: float
    ci_high: float
    recommended: float
    current: float
    k: float = 0.0

    @property
    def recommended_transform(self) -> Transform:
        return Transform(self.recommended, self.k)

    def to_dict(self) -> dict:
        return {"optimum_lambda": self.optimum, "ci_low": self.ci_low, "ci_high": self.ci_high,
                "recommended_lambda": self.recommended,
                "recommended": self.recommended_transform.name, "current_lambda": self.current,
                "k": self.k}


def recommend(optimum: float, ci_low: float, ci_high: float) -> float:
    inside = [s for s in STANDARD_LAMBDAS if ci_low <= s <= ci_high]
    if inside:
        return min(inside, key=lambda s: (abs(s - optimum), abs(s)))
    return round(float(optimum), 2)


def boxcox_search(y, X, k: float = 0.0, lambdas=None, alpha: float = 0.05,
                  current: float = 1.0) -> BoxCoxResult:
    """Box-Cox search of ``y + k`` for the model matrix ``X`` (see module doc)."""
    y = np.asarray(y, dtype=float) + k
    if np.any(y <= 0):
        raise InputError("transform", f"Box-Cox needs a positive response (+ k); the smallest "
                         f"value is {float(np.min(y)):g}")
    lambdas = np.linspace(-3, 3, 121) if lambdas is None else np.asarray(lambdas, dtype=float)
    gm = float(np.exp(np.mean(np.log(y))))
    q, _ = np.linalg.qr(np.asarray(X, dtype=float))

    def ln_ss(lam):
        w = scaled_boxcox(y, lam, gm)
        e = w - q @ (q.T @ w)
        return float(np.log(e @ e))

    curve = np.array([ln_ss(l) for l in lambdas])
    i = int(np.argmin(curve))
    lo_b = lambdas[max(i - 1, 0)]
    hi_b = lambdas[min(i + 1, len(lambdas) - 1)]
    res = optimize.minimize_scalar(ln_ss, bounds=(lo_b, hi_b), method="bounded",
                                   options={"xatol": 1e-6})
    opt, ss_min = float(res.x), float(res.fun)
    cut = ss_min + stats.chi2.ppf(1 - alpha, 1) / len(y)

    def edge(a, b):  # root of ln_ss - cut between a (inside) and b (outside)
        return float(optimize.brentq(lambda l: ln_ss(l) - cut, a, b, xtol=1e-8))

    ci = []
    for direction in (-1, 1):
        step, lam = 0.25, opt
        while True:
            nxt = lam + direction * step
            if abs(nxt) > 10:
                ci.append(-np.inf if direction < 0 else np.inf)
                break
            if ln_ss(nxt) > cut:
                ci.append(edge(lam, nxt))
                break
            lam = nxt
    return BoxCoxResult(lambdas=lambdas, ln_ss=curve, optimum=opt, ci_low=ci[0],
                        ci_high=ci[1], recommended=recommend(opt, ci[0], ci[1]),
                        current=current, k=k)
