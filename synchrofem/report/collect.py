"""Collect every thesis item of :mod:`synchrofem.report.registry` from the saved results into
one folder under the thesis's numbering (``fig_4_21.png``, ``table_4_1.csv``,
``<key>_comparison.csv``, ``index.json``), and redraw the studies' own figures first where
asked. Nothing is computed: files are copied, drawings read saved files, numbers join saved
files with the thesis's. An item without results is "not yet computed", never an error.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from synchrofem.errors import InputError
from synchrofem.report.numbers import Numbers
from synchrofem.report.registry import STUDIES, Item, Source, items
from synchrofem.store import atomic_write_bytes, atomic_write_json
from synchrofem.studies import runner
from synchrofem.table import write_rows

MANIFEST = "thesis_items.json"
NOT_YET = "not yet computed"
PREFIXES = ("fig_4_", "table_4_", "appendix_", "beyond_")


@dataclass(frozen=True)
class Found:
    """What one source gives for one item: its files (suffix -> path in the results) and its
    numbers."""

    source: Source
    files: dict
    numbers: Numbers | None

    @property
    def available(self) -> bool:
        return bool(self.files) or self.numbers is not None


@dataclass(frozen=True)
class Collected:
    """One item after collection: the sources with results (first = the item's), the files
    written to the output folder and the status."""

    item: Item
    found: tuple[Found, ...]
    outputs: tuple[Path, ...] = ()
    errors: tuple[str, ...] = field(default_factory=tuple)

    @property
    def primary(self) -> Found | None:
        return self.found[0] if self.found else None

    @property
    def status(self) -> str:
        if self.primary is not None:
            return self.primary.source.status
        if self.item.status and not self.item.sources:
            return self.item.status
        return NOT_YET

    @property
    def commands(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(STUDIES[s.study].command for s in self.item.sources))

    @property
    def status_text(self) -> str:
        if self.status == NOT_YET:
            return f"{NOT_YET} (run {' or '.join(self.commands)})"
        return self.status

    @property
    def image(self) -> Path | None:
        return next((p for p in self.outputs if p.suffix == ".png"), None)

    def to_dict(self) -> dict:
        p = self.primary
        return {"key": self.item.key, "label": self.item.label, "section": self.item.section,
                "shows": self.item.shows, "status": self.status,
                "status_text": self.status_text, "commands": list(self.commands),
                "study": STUDIES[p.source.study].folder if p else None,
                "note": " ".join(x for x in (p.source.note if p else "", self.item.note) if x),
                "outputs": [o.name for o in self.outputs],
                "sources": {STUDIES[f.source.study].folder: {k: str(v) for k, v in
                                                             f.files.items()}
                            for f in self.found},
                "summary": p.numbers.summary if p and p.numbers else "",
                "numbers": [{"study": STUDIES[f.source.study].folder,
                             "status": f.source.status, **f.numbers.to_dict()}
                            for f in self.found if f.numbers is not None],
                "errors": list(self.errors)}


def _manifest(folder: Path) -> dict:
    path = folder / MANIFEST
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError:
        return {}
    return data if isinstance(data, dict) else {}


def candidate_files(root: Path, item: Item, source: Source) -> dict[str, Path]:
    """Suffix -> the file this source gives for the item: the study's manifest entry, then a
    file named by the thesis's numbering anywhere in its folder, then the registry's
    patterns (in that order, per suffix)."""
    folder = Path(root) / STUDIES[source.study].folder
    if not folder.is_dir():
        return {}
    out: dict[str, Path] = {}
    listed = _manifest(folder).get(item.key, [])
    for rel in [listed] if isinstance(listed, str) else listed:
        p = folder / rel
        if p.is_file():
            out.setdefault(p.suffix, p)
    for pattern in (f"**/{item.key}.*", f"**/{item.key}_*.*") + tuple(source.files):
        for p in sorted(folder.glob(pattern)):
            if p.is_file() and p.suffix in (".png", ".csv", ".svg", ".json", ".md"):
                out.setdefault(p.suffix, p)
    return out


def examine(root: Path, item: Item, source: Source) -> Found:
    """Files and numbers of one source (no drawing)."""
    files = candidate_files(root, item, source)
    nums = source.numbers(Path(root)) if source.numbers is not None else None
    return Found(source, files, nums)


def _copy(src: Path, dst: Path) -> Path:
    if src.resolve() == dst.resolve():
        return dst
    return atomic_write_bytes(dst, src.read_bytes())


def collect_item(root: Path, item: Item, out: Path) -> Collected:
    """One item: every source examined; the first with results is drawn (if it has a drawing
    and no picture) and copied into ``out`` as ``<key>.<suffix>`` with
    ``<key>_comparison.csv`` for its numbers."""
    found, errors = [], []
    for src in item.sources:
        f = examine(root, item, src)
        drawn = {}
        if src.draw is not None and ".png" not in f.files:
            try:
                paths = src.draw(Path(root), Path(out) / f"{item.key}.png")
            except (InputError, FileNotFoundError, KeyError, ValueError) as exc:
                errors.append(f"{STUDIES[src.study].folder}: drawing failed: {exc}")
                paths = []
            drawn = {p.suffix: p for p in paths}
        f = Found(src, {**f.files, **drawn}, f.numbers)
        if f.available:
            found.append(f)
    outputs = []
    if found:
        p = found[0]
        for suffix, path in p.files.items():
            outputs.append(_copy(path, Path(out) / f"{item.key}{suffix}"))
        if p.numbers is not None:
            outputs.append(write_rows(Path(out) / f"{item.key}_comparison.csv",
                                      list(p.numbers.header), [list(r) for r in
                                                                p.numbers.rows]))
    return Collected(item, tuple(found), tuple(outputs), tuple(errors))


def collect(root: str | Path = "results", out: str | Path | None = None,
            selected=None) -> list[Collected]:
    """Collect every registry item (or the ``selected`` keys) from ``root`` into ``out``
    (default ``<root>/figures``); writes ``index.json`` there."""
    root = Path(root)
    out = Path(out) if out is not None else root / "figures"
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*"):          # stale outputs of an earlier collection only
        if old.is_file() and old.name.startswith(PREFIXES):
            old.unlink()
    chosen = [it for it in items() if selected is None or it.key in selected]
    done = [collect_item(root, it, out) for it in chosen]
    atomic_write_json(out / "index.json", [c.to_dict() for c in done])
    return done


def study_folders(root: str | Path) -> list[Path]:
    """Every folder under ``root`` with a ``study.json`` (nested ones included)."""
    return sorted(p.parent for p in Path(root).rglob("study.json")
                  if "figures" not in p.parts and "report" not in p.parts)


def redraw(root: str | Path = "results", nested_only: bool = True) -> tuple[list, list]:
    """Redraw studies' figures from their saved results (``figures(outdir)`` of each kind).
    ``nested_only``: only the folders deeper than one level (``synchrofem figures`` covers
    ``results/*/``). Returns (figures made, failures as "folder: error")."""
    made, failed = [], []
    for folder in study_folders(root):
        if nested_only and folder.parent == Path(root):
            continue
        try:
            kind = json.loads((folder / "study.json").read_text())["kind"]
            made += runner(kind).figures(folder)
        except InputError as exc:
            failed.append(f"{folder}: {exc}")
    return made, failed

