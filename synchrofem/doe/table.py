"""DOE column tables (dict name -> 1-D array; CSV I/O by :mod:`synchrofem.table`) and the
centre-point replication the thesis's ANOVA implies."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synchrofem.errors import InputError
from synchrofem.table import read_columns, write_columns


def read_table(path: str | Path) -> dict[str, np.ndarray]:
    """CSV -> columns (:func:`synchrofem.table.read_columns`)."""
    return read_columns(path)


def write_table(path: str | Path, columns: dict) -> Path:
    """Columns -> CSV (:func:`synchrofem.table.write_columns`)."""
    return write_columns(path, columns)


def require_columns(table: dict, names, what: str) -> None:
    missing = [n for n in names if n not in table]
    if missing:
        raise InputError(what, f"unknown column(s) {missing}; the table has {list(table)}")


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
