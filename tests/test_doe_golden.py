"""Golden validation of the DOE engine on the thesis's own data (Table 4.2 -> Tables 4.3-4.5).

Data: the 44 non-centre rows of Table 4.2 plus its centre row counted as 8 identical runs
(52 runs; the ANOVA tables' 51 total and 7 pure-error DoF say so). "To the digits printed":
a value printed with d decimals must round to it; the thesis's fitted equations are in places
truncated rather than rounded, so there a value must equal the printed one rounded OR
truncated (both stated per check).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize
from statsmodels.stats.outliers_influence import variance_inflation_factor

from synchrofem import reference
from synchrofem.doe.analysis import analyze
from synchrofem.doe.table import read_table

FACTORS = ["mu", "Fapp_N", "Tapp_s", "dOmega_rpm", "inertia_kgm2", "Td_Nm"]
STAT_KEYS = ["R2", "adj_R2", "pred_R2", "adeq_precision", "std_dev", "mean", "cv_percent",
             "press"]


@pytest.fixture(scope="module")
def table():
    return read_table(reference.path("table_4_2_doe_sc74.csv"))


@pytest.fixture(scope="module")
def printed():
    """Table -> {stat: printed text} from anova_fit_statistics.csv."""
    return {r["table"]: r for r in reference.rows("anova_fit_statistics.csv")}


def decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


def rounds_to(value: float, text: str) -> bool:
    d = decimals(text)
    return math.isclose(round(value, d), float(text), abs_tol=0.5 * 10 ** -(d + 3))


def truncates_or_rounds_to(value: float, text: str) -> bool:
    """Printed mantissa ``text`` (e.g. '7.89E-04', '-20.3') equals value rounded or truncated
    to the printed significant digits."""
    t = text.strip()
    mant, _, exp = t.upper().partition("E")
    scale = 10.0 ** int(exp) if exp else 1.0
    v = value / scale
    d = decimals(mant)
    trunc = math.trunc(v * 10 ** d) / 10 ** d
    return rounds_to(v, mant) or math.isclose(trunc, float(mant), abs_tol=1e-12)


def agrees(value: float, text: str) -> bool:
    """Rounds to the printed text, or -- for figures printed with more significant digits than
    the 6-digit tabulated responses carry (F ~ 1e2-1e3 with 2 decimals) -- agrees to 5e-5:
    rounding each response to 6 significant digits moves SS_resid (hence F) by ~1.5e-5
    relative (one sigma: 2 sqrt(n) |e| delta / SS_resid), so 5e-5 is about 3 sigma."""
    return rounds_to(value, text) or math.isclose(value, float(text), rel_tol=5e-5)


def fit(table, response, lam, model):
    return analyze(table, FACTORS, response, transform=lam, model=model, center_replicates=8)


def check_stats(a, row, skip=()):
    got = a.fit.fit_statistics()
    bad = {k: (got[k], row[k]) for k in STAT_KEYS
           if k not in skip and not rounds_to(got[k], row[k])}
    assert not bad, bad


# ---- Table 4.3: 1/sqrt(Ts), 2FI ---------------------------------------------------------------
def test_table_4_3_fit_statistics(table, printed):
    a = fit(table, "Ts_s", -0.5, "2fi")
    assert a.data.n == 52 and a.fit.p == 22
    check_stats(a, printed["4.3"])


def test_table_4_3_anova_and_coefficients(table):
    a = fit(table, "Ts_s", -0.5, "2fi")
    f = a.fit
    rows = {r.source: r for r in f.anova}
    # (source, SS, DoF, F, p) as printed in Table 4.3
    expect = [("Model", "3.3", 21, "80.73"), ("A-mu", "0.9", 1, "463.78"),
              ("B-Fapp_N", "1.17", 1, "598.97"), ("C-Tapp_s", "0.03", 1, "15.45"),
              ("D-dOmega_rpm", "0.55", 1, "282.78"), ("E-inertia_kgm2", "0.49", 1, "250.64"),
              ("F-Td_Nm", "4.79E-03", 1, "2.46")]
    for src, ss, df, F in expect:
        r = rows[src]
        assert r.df == df
        assert truncates_or_rounds_to(r.ss, ss), (src, r.ss, ss)
        assert agrees(r.f, F), (src, r.f, F)
    assert rounds_to(rows["C-Tapp_s"].p, "0.0005") and rounds_to(rows["F-Td_Nm"].p, "0.1274")
    assert rows["Residual"].df == 30 and rounds_to(rows["Residual"].ss, "0.058")
    assert rows["Lack of Fit"].df == 23 and rows["Pure Error"].df == 7
    assert rows["Pure Error"].ss == 0.0 and rows["Cor Total"].df == 51
    assert rounds_to(rows["Cor Total"].ss, "3.36")
    coef = {c.term: c for c in a.coefficients}
    for term, est, se in [("A-mu", "0.16", "7.27E-03"), ("B-Fapp_N", "0.18", "7.27E-03"),
                          ("C-Tapp_s", "-0.029", "7.27E-03"), ("D-dOmega_rpm", "-0.12", None),
                          ("F-Td_Nm", "-0.012", "7.42E-03")]:
        assert rounds_to(coef[term].estimate, est), term
        if se:
            assert truncates_or_rounds_to(coef[term].std_error, se), term
    # 95 % CI of Td straddles 0 (not significant), as printed: [-0.027, 3.52E-03]
    assert rounds_to(coef["F-Td_Nm"].ci_low, "-0.027")
    assert truncates_or_rounds_to(coef["F-Td_Nm"].ci_high, "3.52E-03")
    # The Td axial point clipped at 0 makes Td slightly non-orthogonal (SE 7.42e-3, not 7.27e-3)
    assert coef["F-Td_Nm"].std_error > coef["A-mu"].std_error


def test_table_4_3_equation_in_actual_units(table):
    eq = fit(table, "Ts_s", -0.5, "2fi").equation_actual()
    printed_eq = {"Intercept": "0.6", "mu": "11.4", "Tapp_s": "-0.9",
                  "dOmega_rpm": "-2.53E-04", "inertia_kgm2": "-1.1", "Td_Nm": "-2.7E-03",
                  "mu * Fapp_N": "3.6E-03", "mu * Tapp_s": "-5.3", "mu * dOmega_rpm": "-4.17E-03",
                  "mu * inertia_kgm2": "-20.3", "mu * Td_Nm": "-0.06",
                  "Fapp_N * Tapp_s": "-3.4E-04", "Fapp_N * dOmega_rpm": "-2.8E-07",
                  "Fapp_N * inertia_kgm2": "-1.4E-03", "Fapp_N * Td_Nm": "-2.3E-06",
                  "Tapp_s * dOmega_rpm": "5.6E-04", "Tapp_s * inertia_kgm2": "2.5",
                  "Tapp_s * Td_Nm": "0.01", "dOmega_rpm * inertia_kgm2": "1.4E-03",
                  "dOmega_rpm * Td_Nm": "3.1E-06", "inertia_kgm2 * Td_Nm": "0.01"}
    bad = {k: (eq[k], v) for k, v in printed_eq.items() if not truncates_or_rounds_to(eq[k], v)}
    assert not bad, bad
    # Documented disagreement (docs/doe.md): the thesis prints 7.89E-04 for Fapp while every
    # other printed coefficient agrees to its digits; the fit differs from the printed value in
    # the third digit only (0.3 %).
    assert not truncates_or_rounds_to(eq["Fapp_N"], "7.89E-04")
    assert eq["Fapp_N"] == pytest.approx(7.89e-4, rel=0.005)


def test_table_4_3_boxcox_recommends_inverse_sqrt(table):
    bc = fit(table, "Ts_s", -0.5, "2fi").boxcox
    assert bc.ci_low < -0.5 < bc.ci_high
    assert bc.recommended == -0.5 and bc.recommended_transform.name == "inverse sqrt"


# ---- Table 4.5: ALLFD^0.76, linear -------------------------------------------------------------
def test_table_4_5_fit_statistics_and_anova(table, printed):
    a = fit(table, "ALLFD", 0.76, "linear")
    check_stats(a, printed["4.5"])
    rows = {r.source: r for r in a.fit.anova}
    for src, ss, F in [("Model", "420.16", "432.57"), ("A-mu", "0.86", "5.33"),
                       ("B-Fapp_N", "0.70", "4.34"), ("C-Tapp_s", "0.86", "5.33"),
                       ("D-dOmega_rpm", "156.94", "969.47"), ("E-inertia_kgm2", "34.01", "210.07"),
                       ("F-Td_Nm", "226.79", "1400.89"), ("Residual", "7.28", None),
                       ("Cor Total", "427.45", None)]:
        assert agrees(rows[src].ss, ss), src
        if F:
            assert agrees(rows[src].f, F), src
    coef = {c.term: c for c in a.coefficients}
    for term, est in [("A-mu", "0.15"), ("B-Fapp_N", "0.14"), ("D-dOmega_rpm", "2.06"),
                      ("E-inertia_kgm2", "0.96"), ("F-Td_Nm", "2.53")]:
        assert rounds_to(coef[term].estimate, est), term
    assert rounds_to(coef["A-mu"].ci_low, "0.019")
    # printed 0.004624 = 0.1380 - 0.1334: the cancellation turns the ~1e-4 relative data-rounding
    # difference of the estimate into 0.3 % here; we get 0.004612 (agrees to 2 digits)
    assert rounds_to(coef["B-Fapp_N"].ci_low, "0.0046")
    eq = a.equation_actual()
    for k, v in {"Intercept": "-6.9", "mu": "6.1", "Fapp_N": "3.4E-04", "Tapp_s": "3.05",
                 "dOmega_rpm": "8.2E-03", "inertia_kgm2": "19.2", "Td_Nm": "0.5"}.items():
        assert truncates_or_rounds_to(eq[k], v), (k, eq[k], v)


def test_table_4_5_boxcox_interval_contains_thesis_lambda(table):
    bc = fit(table, "ALLFD", 0.76, "linear").boxcox
    # The thesis's 0.76 lies inside our 95 % interval and no standard lambda does, so the
    # recommendation is a power; our optimum (0.78) differs from the thesis's 0.76 in the second
    # decimal -- documented disagreement (the thesis's search grid/refinement is unknown).
    assert bc.ci_low < 0.76 < bc.ci_high
    assert not any(bc.ci_low <= s <= bc.ci_high for s in (0.5, 1.0))
    # the documented disagreement: 0.78 against the thesis's 0.76
    assert abs(bc.recommended - 0.76) <= 0.025


# ---- Table 4.4: Cp^1.47, quadratic (row 27 doubtful) -------------------------------------------
def _with_cp27(table, value):
    t = dict(table)
    t["Cp_MPa"] = np.array(table["Cp_MPa"], dtype=float)
    assert t["std"][26] == 27
    t["Cp_MPa"][26] = value
    return t


def test_table_4_4_as_tabulated_matches_except_where_row_27_enters(table, printed):
    """With the extracted row-27 Cp (18.1942, a duplicate of row 26 that the data README flags),
    R2, adj/pred R2 and Std. Dev. match; Adeq Precision, Mean, C.V. and PRESS cannot."""
    a = fit(table, "Cp_MPa", 1.47, "quadratic")
    check_stats(a, printed["4.4"], skip=("adeq_precision", "mean", "cv_percent", "press"))
    got = a.fit.fit_statistics()
    assert not rounds_to(got["adeq_precision"], printed["4.4"]["adeq_precision"])
    assert not rounds_to(got["press"], printed["4.4"]["press"])


def test_table_4_4_with_row_27_identified_from_adeq_precision(table, printed):
    """Identify the one doubtful cell from ONE printed statistic (Adeq Precision = 583.794, the
    root above the maximum), then check every other printed statistic and the ANOVA."""
    ap = lambda v: fit(_with_cp27(table, v), "Cp_MPa", 1.47, "quadratic").fit.adeq_precision
    peak = optimize.minimize_scalar(lambda v: -ap(v), bounds=(18.1942, 18.4), method="bounded").x
    v = optimize.brentq(lambda v: ap(v) - 583.794, peak, 18.6, xtol=1e-9)
    assert 18.2 < v < 18.3  # between rows 26/27's neighbours, not the duplicated 18.1942
    a = fit(_with_cp27(table, v), "Cp_MPa", 1.47, "quadratic")
    check_stats(a, printed["4.4"])  # PRESS, Mean, C.V. now match too (independent checks)
    rows = {r.source: r for r in a.fit.anova}
    assert rows["Model"].df == 27 and rows["Residual"].df == 24 and rows["Lack of Fit"].df == 17
    assert rounds_to(rows["Residual"].ss, "0.92") and rounds_to(rows["C-Tapp_s"].ss, "3.94")
    # The remaining SS/F agree to < 2e-4 relative: the 52 tabulated Cp values carry 6 significant
    # digits, and Cp^1.47 sums of squares of ~3e4 move by O(0.1) under that rounding.
    for src, ss, F in [("Model", 32334.82, 31352.90), ("A-mu", 117.60, 3078.71),
                       ("B-Fapp_N", 149.31, 3908.96), ("D-dOmega_rpm", 75.12, 1966.68),
                       ("E-inertia_kgm2", 67.28, 1761.45), ("F-Td_Nm", 30423.57, 796500.0)]:
        assert rows[src].ss == pytest.approx(ss, rel=2e-4), src
        assert rows[src].f == pytest.approx(F, rel=2e-4), src
    coef = {c.term: c for c in a.coefficients}
    for term, est in [("A-mu", "1.79"), ("B-Fapp_N", "2.01"), ("C-Tapp_s", "-0.33"),
                      ("D-dOmega_rpm", "-1.43"), ("E-inertia_kgm2", "-1.35"), ("F-Td_Nm", "29.66")]:
        assert rounds_to(coef[term].estimate, est), term
    assert rounds_to(coef["F-Td_Nm"].vif, "1.03") and rounds_to(coef["A-mu"].vif, "1")
    # Box-Cox on the corrected data: optimum 1.46-1.47, no standard lambda in the interval
    bc = a.boxcox
    assert round(bc.optimum, 2) in (1.46, 1.47) and bc.ci_low < 1.47 < bc.ci_high
    assert not any(bc.ci_low <= s <= bc.ci_high for s in (1.0, 2.0))


# ---- model choice ------------------------------------------------------------------------------
def test_fit_summary_on_cp_suggests_quadratic_and_flags_cubic_aliased(table):
    fs = fit(table, "Cp_MPa", 1.47, "quadratic").fit_summary
    assert fs.suggested == "quadratic"  # as the thesis says Design-Expert proposed
    assert fs.row("cubic").aliased and not fs.row("quadratic").aliased
    assert fs.row("2fi").seq_p > 0.05 and fs.row("quadratic").seq_p < 1e-4


# ---- independent cross-check against statsmodels ---------------------------------------------
@pytest.mark.parametrize("response,lam,model", [("Ts_s", -0.5, "2fi"),
                                                ("Cp_MPa", 1.47, "quadratic")])
def test_anova_against_statsmodels(table, response, lam, model):
    sm = pytest.importorskip("statsmodels.api")
    a = fit(table, response, lam, model)
    X, slices = a._matrix
    res = sm.OLS(a.yt, X).fit()
    np.testing.assert_allclose(a.fit.params, res.params, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.fit.bse, res.bse, rtol=1e-8)
    assert a.fit.ss_resid == pytest.approx(res.ssr, rel=1e-10)
    assert a.fit.r2 == pytest.approx(res.rsquared, rel=1e-12)
    assert a.fit.adj_r2 == pytest.approx(res.rsquared_adj, rel=1e-12)
    infl = res.get_influence()
    press = float(np.sum((res.resid / (1 - infl.hat_matrix_diag)) ** 2))
    assert a.fit.press == pytest.approx(press, rel=1e-9)
    model_row = a.fit.anova_row("Model")
    assert model_row.f == pytest.approx(res.fvalue, rel=1e-9)
    assert model_row.p == pytest.approx(res.f_pvalue, rel=1e-6, abs=1e-300)
    for t, s in enumerate(slices[1:], start=1):
        R = np.zeros((s.stop - s.start, X.shape[1]))
        R[np.arange(s.stop - s.start), np.arange(s.start, s.stop)] = 1.0
        ft = res.f_test(R)
        row = a.fit.anova[t]  # Type III term rows follow "Model"
        assert row.f == pytest.approx(float(np.squeeze(ft.fvalue)), rel=1e-8)
        assert row.p == pytest.approx(float(ft.pvalue), rel=1e-6, abs=1e-300)
        assert row.ss == pytest.approx(float(np.squeeze(ft.fvalue)) * row.df * res.mse_resid,
                                       rel=1e-8)
    vif = [variance_inflation_factor(X, j) for j in range(1, X.shape[1])]
    np.testing.assert_allclose(a.fit.vif[1:], vif, rtol=1e-8)
