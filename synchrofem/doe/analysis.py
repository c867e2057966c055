"""One call from a data table to a Design-Expert style response-surface analysis.

``analyze(table, factors, response, transform=..., model=...)`` returns an :class:`Analysis`
whose statistics are computed lazily: ``.fit`` (OLS, ANOVA, fit statistics), ``.boxcox``,
``.fit_summary``, ``.coefficients``, ``.equation_actual()``, ``.predict()``, ``.to_dict()``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from functools import cached_property
from itertools import product

import numpy as np

from synchrofem.doe.boxcox import Transform, boxcox_search, parse_transform
from synchrofem.doe.coding import code
from synchrofem.doe.dataset import DataSet, make_dataset
from synchrofem.doe.fitsummary import fit_summary
from synchrofem.doe.ols import OLSFit
from synchrofem.doe.selection import backward_eliminate
from synchrofem.doe.table import require_numbers
from synchrofem.doe.terms import ORDERS, effect_coding, polynomial_terms, term_columns
from synchrofem.errors import InputError, require_int, require_range

MODELS = ("auto", "linear", "2fi", "quadratic", "cubic", "reduced-quadratic", "reduced-2fi")
MAX_CENTER_REPLICATES = 100   # a centre row counted as more runs than this is not a design


@dataclass(frozen=True)
class Coefficient:
    term: str
    estimate: float
    df: int
    std_error: float
    ci_low: float
    ci_high: float
    vif: float


class Analysis:
    def __init__(self, data: DataSet, terms, transform: Transform, model: str,
                 alpha: float = 0.05, notes=()):
        self.data = data
        self.terms = list(terms)
        self.transform = transform
        self.model = model
        self.alpha = alpha
        self.notes = list(notes)

    @cached_property
    def yt(self) -> np.ndarray:
        return self.transform.forward(self.data.y)

    @cached_property
    def labels(self) -> list[str]:
        return self.data.labels(self.terms)

    @cached_property
    def _matrix(self):
        return self.data.matrix(self.terms)

    @cached_property
    def fit(self) -> OLSFit:
        X, sl = self._matrix
        return OLSFit(X, self.yt, sl, [self.factor_label(t) for t in self.terms],
                      groups=self.data.groups, alpha=self.alpha)

    def factor_label(self, term) -> str:
        """Design-Expert row label: ``A-mu`` for main effects, ``AB``, ``A^2`` otherwise."""
        lab = self.data.labels([term])[0]
        if len(term) == 1:
            return f"{lab}-{self.data.factors[term[0]].name}"
        return lab

    @cached_property
    def boxcox(self):
        X, _ = self._matrix
        return boxcox_search(self.data.y, X, k=self.transform.k, current=self.transform.lam)

    @cached_property
    def fit_summary(self):
        return fit_summary(self.data, self.yt, alpha=self.alpha)

    @cached_property
    def coefficients(self) -> list[Coefficient]:
        f = self.fit
        out = []
        for t, s in zip(self.terms, f.slices):
            base = self.factor_label(t)
            m = s.stop - s.start
            for j in range(s.start, s.stop):
                name = base if m == 1 else f"{base}[{j - s.start + 1}]"
                out.append(Coefficient(name, float(f.params[j]), 1, float(f.bse[j]),
                                       float(f.conf_int[j, 0]), float(f.conf_int[j, 1]),
                                       float(f.vif[j])))
        return out

    # ---- the fitted equation in actual units --------------------------------------------------
    def equation_actual(self, levels: dict | None = None) -> dict[str, float]:
        """Coefficients of the fitted (transformed) response as a polynomial in the actual
        factor values, ``{"Intercept": c0, "mu": c, "mu * Fapp_N": c, "mu^2": c, ...}``.
        With categorical factors, ``levels`` (name -> level) selects one equation per level."""
        levels = levels or {}
        facs = self.data.factors
        cat_rows = {}
        for i, f in enumerate(facs):
            if f.categorical:
                if f.name not in levels:
                    raise InputError("levels", f"give the level of categorical {f.name!r} "
                                     f"(one of {list(f.levels)})")
                li = f.levels.index(levels[f.name])
                cat_rows[i] = effect_coding([li], len(f.levels))
        poly: dict[tuple, float] = {}
        for t, s in zip(self.terms, self.fit.slices):
            cat_part = [i for i in t if i in cat_rows]
            weight = term_columns(tuple(cat_part), cat_rows, 1)[0]
            coef = float(weight @ self.fit.params[s])
            # expand prod_i (a_i x_i + d_i) over the continuous factors of the term
            term_poly = {(): coef}
            for i in t:
                if i in cat_rows:
                    continue
                f = facs[i]
                a, d = 1.0 / f.half_range, -f.centre / f.half_range
                nxt: dict[tuple, float] = {}
                for mono, c in term_poly.items():
                    m2 = tuple(sorted(mono + (i,)))
                    nxt[m2] = nxt.get(m2, 0.0) + c * a
                    nxt[mono] = nxt.get(mono, 0.0) + c * d
                term_poly = nxt
            for mono, c in term_poly.items():
                poly[mono] = poly.get(mono, 0.0) + c
        out = {}
        for mono in sorted(poly, key=lambda m: (len(m), m)):
            cnt = Counter(mono)
            name = " * ".join(facs[i].name + (f"^{cnt[i]}" if cnt[i] > 1 else "")
                              for i in sorted(cnt)) or "Intercept"
            out[name] = poly[mono]
        return out

    # ---- prediction ---------------------------------------------------------------------------
    @cached_property
    def _column_units(self) -> np.ndarray:
        """Per model column, the "unit" columns whose product it is (units: one per continuous
        factor, L-1 effect codes per categorical factor, then a constant 1 used as padding);
        the same Khatri-Rao order as :func:`~synchrofem.doe.terms.term_columns`."""

        offsets, j = {}, 0
        for i, f in enumerate(self.data.factors):
            m = len(f.levels) - 1 if f.categorical else 1
            offsets[i] = list(range(j, j + m))
            j += m
        one = j
        width = max([len(t) for t in self.terms] + [1])
        rows = [list(combo) + [one] * (width - len(combo))
                for t in self.terms for combo in product(*[offsets[i] for i in t])]
        return np.array(rows, dtype=int)

    def _points_matrix(self, points: dict) -> np.ndarray:
        n = len(np.atleast_1d(next(iter(points.values()))))
        units = []
        for f in self.data.factors:
            if f.name not in points:
                raise InputError("points", f"missing factor {f.name!r}")
            v = np.broadcast_to(np.atleast_1d(points[f.name]), (n,))
            if f.categorical:
                try:
                    idx = [f.levels.index(str(x)) for x in v]
                except ValueError:
                    bad = next(x for x in v if str(x) not in f.levels)
                    raise InputError(f.name, f"level {bad!r} not among {list(f.levels)}") \
                        from None
                units.append(effect_coding(idx, len(f.levels)))
            else:
                units.append(code(np.asarray(v, dtype=float), f).reshape(n, 1))
        U = np.hstack(units + [np.ones((n, 1))])
        return U[:, self._column_units].prod(axis=2)

    def predict(self, points: dict, scale: str = "original") -> np.ndarray:
        """Prediction at ``points`` (factor name -> actual values); ``scale="transformed"``
        returns the fitted scale."""
        yt = self.fit.predict(self._points_matrix(points))
        return yt if scale == "transformed" else self.transform.inverse(yt)

    # ---- serialization ------------------------------------------------------------------------
    def to_dict(self) -> dict:
        f = self.fit
        bc = None
        try:
            bc = self.boxcox.to_dict()
        except InputError as exc:
            bc = {"error": str(exc)}
        return {
            "response": self.data.response,
            "n_runs": self.data.n,
            "n_dropped": self.data.n_dropped,
            "factors": [{"symbol": x.symbol, "name": x.name, "low": None if x.categorical
                         else x.low, "high": None if x.categorical else x.high,
                         "levels": list(x.levels)} for x in self.data.factors],
            "model": self.model,
            "terms": [self.factor_label(t) for t in self.terms],
            "transform": {"name": self.transform.name, "lambda": self.transform.lam,
                          "k": self.transform.k},
            "anova": [vars(r) for r in f.anova],
            "coefficients": [vars(c) for c in self.coefficients],
            "fit_statistics": f.fit_statistics(),
            "boxcox": bc,
            "equation_actual": (self.equation_actual() if not self.data.categorical_indices
                                else {lv: self.equation_actual(
                                    {self.data.factors[self.data.categorical_indices[0]].name: lv})
                                    for lv in self.data.factors[
                                        self.data.categorical_indices[0]].levels}
                                if len(self.data.categorical_indices) == 1 else None),
            "fit_summary": {"suggested": self.fit_summary.suggested,
                            "models": [vars(r) for r in self.fit_summary.rows]},
            "notes": self.notes,
        }


def _terms_for(data: DataSet, model: str, yt, alpha: float):
    model = model.lower()
    cats = data.categorical_indices
    if model.startswith("reduced-"):
        full = polynomial_terms(len(data.factors), model.split("-", 1)[1], cats)
        terms, steps = backward_eliminate(data, yt, full, alpha_out=alpha)
        return terms, [f"backward elimination removed {s.removed} (p = {s.p_value:.3g})"
                       for s in steps]
    if model not in ORDERS or model == "mean":
        raise InputError("model", f"must be one of {list(MODELS)}, got {model!r}")
    return polynomial_terms(len(data.factors), model, cats), []


def _dataset(table, factors, response, categorical, specs, center_replicates, alpha) -> DataSet:
    """Validate the analysis inputs (InputError naming the option, column and row) and code
    the data."""
    require_range("alpha", alpha, 0.0, 1.0, low_open=True, high_open=True)
    if center_replicates is not None:
        require_int("center_replicates", center_replicates, 1, MAX_CENTER_REPLICATES)
    factors = list(factors)
    categorical = list(categorical or ())
    unknown = [c for c in categorical if c not in factors]
    if unknown:
        raise InputError("categorical", f"{unknown} are not among the factors {factors}")
    if not isinstance(response, str) or not response.strip():
        raise InputError("response", f"needs a column name, got {response!r}")
    spec_cat = {f.name for f in (specs or ()) if f.categorical}
    present = [n for n in factors + [response] if n in table]
    require_numbers(table, [n for n in present if n not in categorical and n not in spec_cat],
                    "table")
    data = make_dataset(table, factors, response, categorical=categorical, specs=specs,
                        center_replicates=center_replicates)
    y = data.y
    if np.ptp(y) == 0:
        raise InputError("response", f"column {response!r} is constant ({len(y)} runs, all "
                         f"{y[0]:g}): there is no variation to analyze")
    return data


def analyze(table: dict, factors, response: str, transform="none", model: str = "auto",
            center_replicates: int | None = None, categorical=(), specs=None,
            alpha: float = 0.05) -> Analysis:
    """Analyze ``response`` of ``table`` on the factor columns ``factors``.

    ``transform``: none | boxcox | ln | sqrt | inverse | inverse-sqrt | a lambda | a Transform.
    ``boxcox`` fits the (suggested or given) model to the raw response, searches lambda and
    refits with the recommended transform. ``model``: auto (the fit summary's suggestion, on
    the transformed response) | linear | 2fi | quadratic | cubic | reduced-2fi |
    reduced-quadratic (backward elimination keeping hierarchy, alpha_out = ``alpha``).
    """
    data = _dataset(table, factors, response, categorical, specs, center_replicates, alpha)
    tr = parse_transform(transform)
    notes = []
    if tr == "boxcox":
        if model == "auto":
            m0 = fit_summary(data, data.y, alpha).suggested
        else:
            m0 = model
        terms0, _ = _terms_for(data, m0, data.y, alpha)
        X0, sl0 = data.matrix(terms0)
        fit0 = OLSFit(X0, data.y, sl0, data.labels(terms0))
        if fit0.ss_resid <= 1e-20 * max(fit0.ss_total, 1e-300):
            tr = Transform()
            notes.append(f"the {m0} model fits the raw response exactly: Box-Cox is "
                         "degenerate, no transform applied")
        else:
            bc = boxcox_search(data.y, X0)
            tr = Transform(bc.recommended)
            notes.append(f"Box-Cox on the {m0} model of the raw response: optimum lambda "
                         f"{bc.optimum:.3f}, 95 % CI [{bc.ci_low:.3f}, {bc.ci_high:.3f}]; "
                         f"applied: {tr.name}")
    yt = tr.forward(data.y)
    if model == "auto":
        chosen = fit_summary(data, yt, alpha).suggested
        notes.append(f"model suggested by the fit summary: {chosen}")
    else:
        chosen = model
    terms, steps = _terms_for(data, chosen, yt, alpha)
    a = Analysis(data, terms, tr, chosen, alpha=alpha, notes=notes + steps)
    a.fit  # validate eagerly (aliased model -> InputError); diagnostics stay lazy
    return a
