"""Column tables (dict name -> 1-D array) read from / written to CSV, and the centre-point
replication the thesis's ANOVA implies."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from synchrofem.errors import InputError
from synchrofem.store import atomic_write_text


def _column(values: list[str]):
    try:
        return np.array([float(v) if v.strip() != "" else np.nan for v in values])
    except ValueError:
        return np.array(values, dtype=object)


def read_table(path: str | Path) -> dict[str, np.ndarray]:
    """CSV -> columns; numeric columns become float arrays (empty cells NaN), others object."""
    path = Path(path)
    if not path.exists():
        raise InputError("table", f"no such file {str(path)!r}")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise InputError("table", f"{path} is empty")
    head, body = rows[0], [r for r in rows[1:] if r]
    body = [r + [""] * (len(head) - len(r)) for r in body]
    return {h: _column([r[i] for r in body]) for i, h in enumerate(head)}


def write_table(path: str | Path, columns: dict) -> Path:
    names = list(columns)
    n = len(next(iter(columns.values()))) if names else 0
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for i in range(n):
        row = []
        for c in names:
            v = columns[c][i]
            if isinstance(v, (float, np.floating)):
                row.append("" if np.isnan(v) else f"{float(v):.15g}")  # no float noise
            elif isinstance(v, (np.integer,)):
                row.append(str(int(v)))
            else:
                row.append("" if v is None else str(v))
        w.writerow(row)
    return atomic_write_text(path, buf.getvalue())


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
