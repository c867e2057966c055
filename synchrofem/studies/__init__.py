"""Study runners: a study is data (a TOML file under the repository's ``studies/``) plus the
runner named by its ``kind``. ``synchrofem.studies.<kind>`` provides

* ``run(config: dict, outdir: Path, progress: bool) -> dict`` — compute and save results
  (atomically, resumable) into ``outdir``; returns a summary;
* ``figures(outdir: Path) -> list[Path]`` — draw figures from the saved results only.

The runner records ``study.json`` (name, kind, config) in ``outdir`` so that ``figures`` can
find the right module for every results folder.
"""

from __future__ import annotations

import importlib
import json
import tomllib
from pathlib import Path

from synchrofem.errors import InputError
from synchrofem.store import atomic_write_json

RESULTS_ROOT = Path("results")


def load_config(path: str | Path) -> dict:
    path = Path(path)
    if not path.exists():
        raise InputError("study", f"no such study file {str(path)!r}")
    try:
        config = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError("study", f"{path}: invalid TOML ({exc})") from None
    if "kind" not in config:
        raise InputError("study", f"{path}: missing key 'kind'")
    config.setdefault("name", path.stem)
    return config


def runner(kind: str):
    try:
        return importlib.import_module(f"synchrofem.studies.{kind}")
    except ModuleNotFoundError as exc:
        if exc.name == f"synchrofem.studies.{kind}":
            raise InputError("kind", f"unknown study kind {kind!r}") from None
        raise


def run_study(path: str | Path, results_root: str | Path = RESULTS_ROOT,
              progress: bool = True) -> dict:
    config = load_config(path)
    outdir = Path(results_root) / config["name"]
    outdir.mkdir(parents=True, exist_ok=True)
    atomic_write_json(outdir / "study.json", {"name": config["name"], "kind": config["kind"],
                                              "config": config})
    return runner(config["kind"]).run(config, outdir, progress=progress)


def make_figures(results_root: str | Path = RESULTS_ROOT) -> list[Path]:

    made: list[Path] = []
    for meta in sorted(Path(results_root).glob("*/study.json")):
        info = json.loads(meta.read_text())
        made += runner(info["kind"]).figures(meta.parent)
    return made
