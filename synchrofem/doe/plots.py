"""Diagnostic and response plots of an :class:`~synchrofem.doe.analysis.Analysis`, each a small
function drawing on a matplotlib Axes (Design-Expert's post-ANOVA set, Figs 4.29-4.34)."""

from __future__ import annotations

import numpy as np
from scipy import stats


def normal_probability(a, ax):
    """Externally ordered studentized residuals against normal quantiles (Blom positions)."""
    r = np.sort(a.fit.studentized_resid)
    n = len(r)
    q = stats.norm.ppf((np.arange(1, n + 1) - 0.375) / (n + 0.25))
    ax.plot(r, q, "o", ms=4)
    lim = np.array([q.min(), q.max()])
    ax.plot(lim, lim, "r-", lw=1)
    ax.set_xlabel("studentized residual")
    ax.set_ylabel("normal quantile")
    ax.set_title("Normal plot of residuals")


def _limits(ax, n):
    lim = stats.t.ppf(1 - 0.05 / (2 * n), max(n - 1, 1))  # Bonferroni-style outlier limits
    ax.axhline(lim, color="r", lw=1)
    ax.axhline(-lim, color="r", lw=1)


def residuals_vs_run(a, ax):
    r = a.fit.studentized_resid
    ax.plot(np.arange(1, len(r) + 1), r, "o-", ms=4, lw=0.5)
    _limits(ax, len(r))
    ax.set_xlabel("run")
    ax.set_ylabel("studentized residual")
    ax.set_title("Residuals vs run")


def residuals_vs_predicted(a, ax):
    r = a.fit.studentized_resid
    ax.plot(a.fit.fitted, r, "o", ms=4)
    _limits(ax, len(r))
    ax.set_xlabel(f"predicted ({a.transform.name})")
    ax.set_ylabel("studentized residual")
    ax.set_title("Residuals vs predicted")


def predicted_vs_actual(a, ax):
    ax.plot(a.fit.y, a.fit.fitted, "o", ms=4)
    lim = [min(a.fit.y.min(), a.fit.fitted.min()), max(a.fit.y.max(), a.fit.fitted.max())]
    ax.plot(lim, lim, "k-", lw=1)
    ax.set_xlabel("actual")
    ax.set_ylabel("predicted")
    ax.set_title("Predicted vs actual")


def boxcox_plot(a, ax):
    bc = a.boxcox
    ax.plot(bc.lambdas, bc.ln_ss, "b-")
    cut = float(np.min(bc.ln_ss)) + stats.chi2.ppf(0.95, 1) / a.data.n
    ax.axhline(cut, color="r", lw=1, ls="--")
    for x, c in ((bc.ci_low, "r"), (bc.ci_high, "r"), (bc.optimum, "g"), (bc.current, "b")):
        if np.isfinite(x):
            ax.axvline(x, color=c, lw=1)
    ax.set_xlabel("lambda")
    ax.set_ylabel("ln(residual SS)")
    ax.set_title(f"Box-Cox: best {bc.optimum:.2f}, recommended {bc.recommended_transform.name}")


def _reference(a, reference=None) -> dict:
    ref = {}
    for f in a.data.factors:
        ref[f.name] = f.levels[0] if f.categorical else f.centre
    ref.update(reference or {})
    return ref


def perturbation(a, ax, reference=None, n: int = 41):
    """Each continuous factor swept over coded [-1, 1] with the others at ``reference``."""
    ref = _reference(a, reference)
    t = np.linspace(-1, 1, n)
    for f in a.data.factors:
        if f.categorical:
            continue
        pts = {k: np.full(n, v, dtype=object if isinstance(v, str) else float)
               for k, v in ref.items()}
        pts[f.name] = f.centre + t * f.half_range
        ax.plot(t, a.predict(pts), label=f.label)
    ax.set_xlabel("deviation from reference point (coded)")
    ax.set_ylabel(a.data.response)
    ax.legend(fontsize=7)
    ax.set_title("Perturbation")


def contour(a, ax, x: str, y: str, reference=None, n: int = 41):
    """Contour of the prediction over factors ``x`` and ``y`` (others at ``reference``)."""
    ref = _reference(a, reference)
    fx = next(f for f in a.data.factors if f.name == x)
    fy = next(f for f in a.data.factors if f.name == y)
    gx, gy = np.meshgrid(np.linspace(fx.low, fx.high, n), np.linspace(fy.low, fy.high, n))
    pts = {k: np.full(gx.size, v, dtype=object if isinstance(v, str) else float)
           for k, v in ref.items()}
    pts[x], pts[y] = gx.ravel(), gy.ravel()
    z = a.predict(pts).reshape(gx.shape)
    cs = ax.contourf(gx, gy, z, 14)
    ax.figure.colorbar(cs, ax=ax, label=a.data.response)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"{a.data.response} over {x}, {y}")


DIAGNOSTICS = {"normal_probability": normal_probability, "residuals_vs_run": residuals_vs_run,
               "residuals_vs_predicted": residuals_vs_predicted, "boxcox": boxcox_plot,
               "predicted_vs_actual": predicted_vs_actual, "perturbation": perturbation}
