"""Reference data: clean CSV copies of the thesis's tables (see README.md in this folder for
units, reconstructions and gaps). These are the numbers synchrofem is compared against."""

from __future__ import annotations

from pathlib import Path

from synchrofem.table import read_rows

FOLDER = Path(__file__).parent


def path(name: str) -> Path:
    """Path of a reference CSV, e.g. ``path("table_4_2_doe_sc74.csv")``."""
    p = FOLDER / name
    if not p.exists():
        known = sorted(q.name for q in FOLDER.glob("*.csv"))
        raise FileNotFoundError(f"no reference table {name!r}; known: {known}")
    return p


def rows(name: str) -> list[dict[str, str]]:
    """The rows of a reference CSV as dicts of strings."""
    return read_rows(path(name))


def reported_sync_times() -> list[tuple[str, str, float]]:
    """(synchronizer, source, t_s in s) of every synchronization time the thesis reports."""
    return [(r["synchronizer"], r["source"], float(r["value_s"]))
            for r in rows("reported_sync_times.csv")]
