"""Study runner ``kind = "doe_analytic"``: the thesis's DOEs (Tables 3.7-3.9) evaluated with the
analytical model and analyzed (Box-Cox, suggested model, ANOVA), one folder per synchronizer.

Writes ``<outdir>/<synchronizer>/design.csv``, ``runs.csv``, ``store/`` (one JSON per run,
resumable), ``<response>_report.md|anova.csv|coefficients.csv|analysis.json`` and
``<outdir>/summary.json`` (fit statistics of every response). ``figures`` re-fits from the saved
``runs.csv`` with the saved transform and model (no simulation) and draws the diagnostics.
"""

from __future__ import annotations

import json
from pathlib import Path

from synchrofem.doe.analysis import analyze
from synchrofem.doe.coding import factors_from_catalog
from synchrofem.doe.designs import thesis_design
from synchrofem.doe.runner import AnalyticModel, results_table, run_design
from synchrofem.doe.table import read_table, write_table
from synchrofem.errors import InputError
from synchrofem.store import atomic_write_json, atomic_write_text


def _slug(name: str) -> str:
    return name.replace("-", "").lower()


def run(config: dict, outdir: Path, progress: bool = True) -> dict:
    syns = config.get("synchronizers", ["SC-74"])
    responses = config.get("responses", ["Ts_s", "Cp_MPa", "ALLFD_J"])
    summary = {"synchronizers": {}, "notes": []}
    for syn in syns:
        sub = Path(outdir) / _slug(syn)
        design = thesis_design(syn, seed=config.get("seed"))
        design.to_csv(sub / "design.csv")
        rows = design.rows(order="std")
        res = run_design(rows, AnalyticModel(syn), sub / "store",
                         engine=config.get("engine", "processes"),
                         workers=config.get("workers"), scheduler=config.get("scheduler"),
                         progress=progress, label=f"doe {syn}")
        table = results_table(rows, res, responses)
        write_table(sub / "runs.csv", table)
        facs = [f.name for f in design.factors]
        specs = factors_from_catalog(syn)
        out = {"runs": len(res), "failed": sum(1 for r in res if r.error), "responses": {}}
        for resp in responses:
            try:
                a = analyze(table, facs, resp, transform=config.get("transform", "boxcox"),
                            model=config.get("model", "auto"),
                            center_replicates=config.get("center_replicates"), specs=specs)
                from synchrofem.doe.report import write_report

                write_report(a, sub, plots=False)
                out["responses"][resp] = {"model": a.model, "transform": a.transform.name,
                                          "lambda": a.transform.lam,
                                          "boxcox": a.boxcox.to_dict(),
                                          **a.fit.fit_statistics()}
            except InputError as exc:
                out["responses"][resp] = {"error": str(exc)}
        summary["synchronizers"][syn] = out
    if config.get("sensitivity", False):
        summary["notes"].append("cone-angle sensitivity DOE (Table 3.10) not run: the catalog "
                                "has no cone half-angle tolerance (the thesis gives none)")
    atomic_write_json(Path(outdir) / "summary.json", summary)
    atomic_write_text(Path(outdir) / "summary.md", summary_markdown(summary))
    return summary


def summary_markdown(summary: dict) -> str:
    lines = ["| synchronizer | response | model | transform | R2 | adj R2 | pred R2 | "
             "Adeq Precision | C.V. % |", "|---|---|---|---|---|---|---|---|---|"]
    for syn, s in summary["synchronizers"].items():
        for resp, r in s["responses"].items():
            if "error" in r:
                lines.append(f"| {syn} | {resp} | error: {r['error']} |||||||")
                continue
            lines.append(f"| {syn} | {resp} | {r['model']} | {r['transform']} | {r['R2']:.4f} | "
                         f"{r['adj_R2']:.4f} | {r['pred_R2']:.4f} | {r['adeq_precision']:.2f} | "
                         f"{r['cv_percent']:.2f} |")
    return "\n".join(lines) + "\n"


def figures(outdir: Path) -> list[Path]:
    from synchrofem.doe.report import write_plots

    outdir = Path(outdir)
    summ = outdir / "summary.json"
    if not summ.exists():
        return []
    summary = json.loads(summ.read_text())
    cfg = json.loads((outdir / "study.json").read_text())["config"]
    made = []
    for syn, s in summary["synchronizers"].items():
        sub = outdir / _slug(syn)
        table = read_table(sub / "runs.csv")
        facs = [f.name for f in factors_from_catalog(syn)]
        for resp, r in s["responses"].items():
            if "error" in r:
                continue
            a = analyze(table, facs, resp, transform=r["lambda"], model=r["model"],
                        center_replicates=cfg.get("center_replicates"),
                        specs=factors_from_catalog(syn))
            made += write_plots(a, sub)
    return made
