"""From a table (columns by name) to coded factor data ready for model fitting.

Continuous factors are coded -1/+1 from given :class:`~synchrofem.doe.coding.Factor` specs or,
failing those, inferred from the data (:func:`~synchrofem.doe.coding.infer_factor`).
Categorical factors are the non-numeric columns or those named in ``categorical``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from synchrofem.doe.coding import Factor, code, infer_factor, letters
from synchrofem.doe.table import replicate_rows, require_columns, take
from synchrofem.doe.terms import factor_blocks, model_matrix, term_label
from synchrofem.errors import InputError


@dataclass(frozen=True)
class DataSet:
    factors: tuple[Factor, ...]          # in the given order; symbols A, B, ...
    coded: np.ndarray                    # (n, k) coded continuous values (NaN for categorical)
    level_index: np.ndarray              # (n, k) level index for categorical (-1 otherwise)
    y: np.ndarray                        # raw response
    response: str
    n_dropped: int = 0                   # rows without a response (failed runs)
    run: np.ndarray | None = None        # run order of each row (None: table order)

    @property
    def run_order(self) -> np.ndarray:
        """Run number of each row: the table's ``run`` column when it has one, else 1..n in
        table order; centre-point copies added by ``center_replicates`` are numbered after
        the last real run (they were never run, so they have no place of their own)."""
        return np.arange(1, self.n + 1) if self.run is None else self.run

    @property
    def n(self) -> int:
        return len(self.y)

    @property
    def categorical_indices(self) -> tuple[int, ...]:
        return tuple(i for i, f in enumerate(self.factors) if f.categorical)

    @property
    def symbols(self) -> list[str]:
        return [f.symbol for f in self.factors]

    @cached_property
    def groups(self) -> np.ndarray:
        """Identical factor settings share a group id (pure error)."""
        key = np.column_stack([np.nan_to_num(np.round(self.coded, 9), nan=0.0),
                               self.level_index])
        _, inv = np.unique(key, axis=0, return_inverse=True)
        return inv.ravel()

    @cached_property
    def blocks(self) -> dict[int, np.ndarray]:
        cont = {i: self.coded[:, i] for i, f in enumerate(self.factors) if not f.categorical}
        cats = {i: (self.level_index[:, i], len(f.levels)) for i, f in enumerate(self.factors)
                if f.categorical}
        return factor_blocks(cont, cats, self.n)

    def matrix(self, terms):
        return model_matrix(terms, self.blocks, self.n)

    def labels(self, terms) -> list[str]:
        return [term_label(t, self.symbols) for t in terms]


def _is_numeric(col) -> bool:
    return np.asarray(col).dtype.kind in "fiu"


def make_dataset(table: dict, factor_names, response: str, categorical=(), specs=None,
                 center_replicates: int | None = None, run_column: str = "run") -> DataSet:
    """Code the factor columns of ``table`` and pick the ``response`` column.

    ``specs``: optional Factor definitions by name (coding, categorical levels); ``categorical``:
    names of columns to treat as categorical even if numeric. ``center_replicates``: the centre
    row(s) (all continuous factors coded 0) are counted as that many identical runs in total.
    ``run_column``: a numeric column holding the run order (not a factor or the response), used
    by the residuals-vs-run plot.
    """
    factor_names = list(factor_names)
    if not factor_names:
        raise InputError("factors", "give at least one factor column")
    if len(set(factor_names)) != len(factor_names):
        raise InputError("factors", f"repeated factor name in {factor_names}")
    require_columns(table, factor_names, "factors")
    require_columns(table, [response], "response")
    if response in factor_names:
        raise InputError("response", f"{response!r} is also listed as a factor")
    specs = {f.name: f for f in (specs or ())}
    y = np.asarray(table[response])
    if not _is_numeric(y):
        raise InputError("response", f"column {response!r} is not numeric")
    keep = np.isfinite(y.astype(float))
    n_dropped = int((~keep).sum())
    table = take(table, np.flatnonzero(keep))
    if len(table[response]) == 0:
        raise InputError("response", f"column {response!r} has no values")

    syms = letters(len(factor_names))
    # distinct runs, for coding inference (replicates must not change the coding)
    factors, coded_cols, level_cols = [], [], []
    for j, name in enumerate(factor_names):
        col = np.asarray(table[name])
        spec = specs.get(name)
        is_cat = (name in categorical) or (spec is not None and spec.categorical) \
            or not _is_numeric(col)
        if is_cat:
            vals = np.array([str(v) for v in col], dtype=object)
            levels = tuple(spec.levels) if spec is not None and spec.categorical else \
                tuple(dict.fromkeys(vals.tolist()))
            unknown = sorted(set(vals.tolist()) - set(levels))
            if unknown:
                raise InputError(name, f"levels {unknown} are not among {list(levels)}")
            empty = [lv for lv in levels if not np.any(vals == lv)]
            if empty:
                raise InputError(name, f"categorical level(s) {empty} have no runs; every level "
                                 "needs at least one run")
            if len(levels) < 2:
                raise InputError(name, f"categorical factor needs >= 2 levels, has {levels}")
            f = Factor(name=name, symbol=syms[j], levels=levels,
                       unit=spec.unit if spec else "")
            level_cols.append(np.array([levels.index(v) for v in vals]))
            coded_cols.append(np.full(len(vals), np.nan))
        else:
            x = col.astype(float)
            if not np.all(np.isfinite(x)):
                raise InputError(name, "factor column has empty or non-finite cells")
            if spec is not None:
                f = Factor(name=name, low=spec.low, high=spec.high, unit=spec.unit,
                           symbol=syms[j], axial_min=spec.axial_min, axial_max=spec.axial_max)
            else:
                distinct = np.unique(np.column_stack(
                    [np.asarray(table[n]).astype(str) for n in factor_names]), axis=0,
                    return_index=True)[1]
                f = infer_factor(name, x[np.sort(distinct)], symbol=syms[j])
            coded_cols.append(code(x, f))
            level_cols.append(np.full(len(x), -1))
        factors.append(f)
    coded = np.column_stack(coded_cols)
    level_index = np.column_stack(level_cols)
    yv = np.asarray(table[response]).astype(float)
    run = None
    if run_column in table and run_column not in factor_names and run_column != response \
            and _is_numeric(table[run_column]) \
            and np.all(np.isfinite(np.asarray(table[run_column], dtype=float))):
        run = np.asarray(table[run_column], dtype=float).astype(int)
    if center_replicates is not None:
        cont = [i for i, f in enumerate(factors) if not f.categorical]
        mask = np.all(np.abs(coded[:, cont]) < 1e-9, axis=1) if cont else np.zeros(len(yv), bool)
        if not mask.any():
            raise InputError("center_replicates", "no centre-point row (all continuous factors "
                             "at the middle of their -1/+1 levels) in the table")
        reps = replicate_rows({"c": coded, "l": level_index, "y": yv}, mask,
                              int(center_replicates))
        n_real = len(yv)
        coded, level_index, yv = reps["c"], reps["l"], reps["y"]
        if run is not None:
            extra = len(yv) - n_real
            run = np.concatenate([run, run.max() + 1 + np.arange(extra)])
    return DataSet(factors=tuple(factors), coded=coded, level_index=level_index, y=yv,
                   response=response, n_dropped=n_dropped, run=run)
