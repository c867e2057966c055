"""Backward elimination of model terms by p-value, keeping the model hierarchical.

At each step the candidate terms are those that no other term of the model contains (removing
them keeps hierarchy); the candidate with the largest Type III p-value is removed while that
p-value exceeds ``alpha_out``.
"""

from __future__ import annotations

from dataclasses import dataclass

from synchrofem.doe.ols import OLSFit
from synchrofem.doe.terms import parents, sort_terms


@dataclass(frozen=True)
class EliminationStep:
    removed: str
    p_value: float


def backward_eliminate(data, yt, terms, alpha_out: float = 0.1):
    """Reduced hierarchical model: (terms, steps)."""
    terms = sort_terms(terms)
    steps: list[EliminationStep] = []
    while True:
        X, sl = data.matrix(terms)
        labels = data.labels(terms)
        fit = OLSFit(X, yt, sl, labels, groups=data.groups)
        contained = set().union(*(parents(t) for t in terms if t)) if len(terms) > 1 else set()
        cands = []
        for i, t in enumerate(terms):
            if not t or t in contained:
                continue
            row = fit.anova_row(labels[i])
            cands.append((row.p if row.p is not None else 0.0, i))
        if not cands:
            return terms, steps
        p, i = max(cands)
        if p <= alpha_out or len(terms) <= 2:
            return terms, steps
        steps.append(EliminationStep(labels[i], p))
        terms = terms[:i] + terms[i + 1:]
