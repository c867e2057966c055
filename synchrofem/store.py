"""Atomic result files and parameter hashing.

Every result synchrofem writes goes through :func:`atomic_write_bytes` (write to a temporary
file in the same folder, fsync, rename), so a killed run never leaves a half-written file.
:class:`ResultStore` keeps one JSON file per finished item keyed by a hash of its inputs: a
resumed sweep skips what is already there.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import tempfile
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np


def _jsonable(obj: Any):
    if is_dataclass(obj) and not isinstance(obj, type):
        return _jsonable(asdict(obj))
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None if np.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def to_json(obj: Any, **kw) -> str:
    """JSON text of dataclasses, numpy arrays and scalars (NaN -> null, inf -> "inf")."""
    return json.dumps(_jsonable(obj), **kw)


def params_hash(params: Any, length: int = 16) -> str:
    """Stable hash of a JSON-able structure (dict key order does not matter)."""
    text = json.dumps(_jsonable(params), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:length]


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write_bytes(path, text.encode())


def atomic_write_json(path: str | os.PathLike, obj: Any) -> Path:
    return atomic_write_text(path, to_json(obj, indent=2) + "\n")


def atomic_savefig(fig, path: str | os.PathLike, **kw) -> Path:
    """Save a matplotlib figure atomically (format from the suffix)."""
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lstrip(".") or "png", **kw)
    return atomic_write_bytes(path, buf.getvalue())


class ResultStore:
    """A folder of ``<key>.json`` files, one per finished item, written atomically."""
    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.root / f"{key}.json"

    def __contains__(self, key: str) -> bool:
        return self.path(key).exists()

    def get(self, key: str):
        p = self.path(key)
        if not p.exists():
            return None
        return json.loads(p.read_text())

    def put(self, key: str, value: Any) -> Path:
        return atomic_write_json(self.path(key), value)

    def keys(self):
        return sorted(p.stem for p in self.root.glob("*.json"))


def csv_text(header: list[str], rows) -> str:
    """CSV text with floats at 6 significant digits."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([f"{x:.6g}" if isinstance(x, float) else x for x in r])
    return buf.getvalue()


def atomic_write_csv(path: str | os.PathLike, header: list[str], rows) -> Path:
    return atomic_write_text(path, csv_text(header, rows))


def read_csv(path: str | os.PathLike) -> list[dict]:
    """Rows of a CSV file as dicts of strings."""
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))
