"""Design-Expert's "Fit Summary": sequential model sums of squares, lack of fit and summary
statistics for the mean, linear, 2FI, quadratic and cubic models, and the suggested model.

Sequential SS of a model = residual SS of the previous model - its own residual SS, tested
against its own residual mean square. A model is *aliased* when its matrix is rank-deficient or
it has more coefficients than distinct runs (the cubic of a central composite design).
A model that fits exactly ends the sequence. Suggested: the highest-order non-aliased model
whose sequential p-value is below ``alpha``
(Design-Expert's rule; the pure-error lack-of-fit test is reported but, with deterministic
simulations, pure error is zero and the test is undefined).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from synchrofem.doe.ols import OLSFit
from synchrofem.doe.terms import SEQUENCE, polynomial_terms
from synchrofem.errors import InputError


@dataclass(frozen=True)
class ModelRow:
    model: str
    n_terms: int
    aliased: bool
    seq_ss: float | None = None
    seq_df: int | None = None
    seq_f: float | None = None
    seq_p: float | None = None
    lof_ss: float | None = None
    lof_df: int | None = None
    lof_f: float | None = None
    lof_p: float | None = None
    std_dev: float | None = None
    r2: float | None = None
    adj_r2: float | None = None
    pred_r2: float | None = None
    press: float | None = None


@dataclass(frozen=True)
class FitSummary:
    rows: tuple[ModelRow, ...]
    suggested: str
    notes: tuple[str, ...] = field(default_factory=tuple)

    def row(self, model: str) -> ModelRow:
        for r in self.rows:
            if r.model == model:
                return r
        raise KeyError(model)


def fit_summary(data, yt, alpha: float = 0.05, orders=SEQUENCE) -> FitSummary:
    """Fit summary of the transformed response ``yt`` on ``data`` (a DataSet)."""
    fits: dict[str, OLSFit | None] = {}
    rows = []
    prev = None
    n_distinct = len(np.unique(data.groups))
    for order in orders:
        terms = polynomial_terms(len(data.factors), order, data.categorical_indices)
        if order == "quadratic" and all(f.categorical for f in data.factors):
            continue
        X, sl = data.matrix(terms)
        aliased = X.shape[1] > n_distinct or np.linalg.matrix_rank(X) < X.shape[1] \
            or X.shape[0] <= X.shape[1]
        if aliased:
            rows.append(ModelRow(order, X.shape[1], True))
            fits[order] = None
            continue
        if order == "mean":
            d = yt - yt.mean()
            ss_mean = float(d @ d)
            rows.append(ModelRow(order, 1, False, std_dev=float(np.sqrt(ss_mean / (len(yt) - 1)))))
            prev = (ss_mean, 1)
            continue
        fit = OLSFit(X, yt, sl, data.labels(terms), groups=data.groups)
        fits[order] = fit
        seq = dict()
        if prev is not None:
            dss, ddf = prev[0] - fit.ss_resid, fit.p - prev[1]
            if ddf > 0:
                f = (dss / ddf) / fit.ms_resid if fit.ms_resid > 0 else np.inf
                seq = dict(seq_ss=dss, seq_df=ddf, seq_f=float(f),
                           seq_p=float(stats.f.sf(f, ddf, fit.df_resid)))
        lof = {}
        for r in fit.anova:
            if r.source == "Lack of Fit":
                lof = dict(lof_ss=r.ss, lof_df=r.df, lof_f=r.f, lof_p=r.p)
        rows.append(ModelRow(order, fit.p, False, **seq, **lof, std_dev=fit.std_dev, r2=fit.r2,
                             adj_r2=fit.adj_r2, pred_r2=fit.pred_r2, press=fit.press))
        prev = (fit.ss_resid, fit.p)
        if fit.ss_resid <= 1e-20 * max(fit.ss_total, 1e-300):
            break  # exact fit: higher-order sequential tests would test rounding noise
    candidates = [r for r in rows if not r.aliased and r.model != "mean"
                  and r.seq_p is not None and r.seq_p < alpha]
    if not candidates:
        ok = [r for r in rows if not r.aliased and r.model != "mean"]
        if not ok:
            raise InputError("model", "no estimable model: fewer distinct runs than the linear "
                             "model's terms")
        suggested = ok[0].model
        notes = ("no model term block is significant; linear suggested",)
    else:
        suggested = candidates[-1].model
        notes = ()
    return FitSummary(rows=tuple(rows), suggested=suggested, notes=notes)
