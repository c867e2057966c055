"""DOE column tables (dict name -> 1-D array; CSV I/O by :mod:`synchrofem.table`) and the
centre-point replication the thesis's ANOVA implies."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synchrofem.errors import InputError
from synchrofem.table import non_numeric_cells, read_columns, write_columns


def read_table(path: str | Path, parameter: str = "table") -> dict[str, np.ndarray]:
    """CSV -> columns (:func:`synchrofem.table.read_columns`; errors name ``parameter``)."""
    return read_columns(path, parameter)


def write_table(path: str | Path, columns: dict) -> Path:
    """Columns -> CSV (:func:`synchrofem.table.write_columns`)."""
    return write_columns(path, columns)


def require_columns(table: dict, names, what: str) -> None:
    missing = [n for n in names if n not in table]
    if missing:
        raise InputError(what, f"unknown column(s) {missing}; the table has {list(table)}")


def require_numbers(table: dict, names, what: str) -> None:
    """InputError naming the column and data row (1-based, header excluded) of the first
    non-numeric cell of a column of ``names`` that otherwise holds numbers (a typo such as
    ``0,08`` or ``abc`` must not turn a factor into a categorical one)."""
    for name in names:
        bad = non_numeric_cells(table[name])
        if bad:
            i = bad[0]
            raise InputError(what, f"column {name!r}, data row {i + 1}: {table[name][i]!r} is "
                             f"not a number ({len(bad)} such cell(s) in the column)")


def take(table: dict, idx) -> dict:
    return {k: np.asarray(v)[idx] for k, v in table.items()}


def replicate_rows(table: dict, mask, n_total: int) -> dict:
    """Repeat the rows selected by ``mask`` so that each appears ``n_total`` times in total."""
    mask = np.asarray(mask, dtype=bool)
    if n_total < 1:
        raise InputError("center_replicates", f"must be >= 1, got {n_total}")
    idx = list(range(len(mask)))
    for i in np.flatnonzero(mask):
        idx += [i] * (n_total - 1)
    return take(table, np.array(idx))
