"""Study runner ``kind = "doe_analytic"``: the thesis's DOEs evaluated with the analytical model
and analyzed like its Design-Expert runs (Box-Cox, suggested model, ANOVA).

* Tables 3.7-3.9: one folder per synchronizer (``sc74/``, ``dc170/``, ``tc100/``);
* ``[sensitivity]``: the cone-angle DOE of Table 3.10 (``sc74_cone/``): the 2^(5-1) CCD of the
  five continuous factors crossed with the categorical cone angle min / nominal / max =
  alpha -/+ ``cone_half_angle_tolerance`` (81 runs, drag Td = 0 as the thesis neglected it),
  analyzed with the categorical factor crossed with the continuous terms; with
  ``thesis_models`` also with the transforms and models of Tables 4.6-4.8
  (``sc74_cone/thesis_models/``);
* ``[[optimize]]``: Derringer-Suich optimum of a synchronizer's fitted models
  (``<folder>/optimum.json``), checked by evaluating the analytical model at the optimum.

Each folder holds ``design.csv``, ``runs.csv``, ``store/`` (one JSON per run: a rerun computes
nothing that finished) and per response the tables and plot data of
:func:`synchrofem.doe.report.write_report`. ``summary.json`` / ``summary.md`` list every
analysis. ``figures`` draws each analysis from its saved plot data only (no re-fit).
"""

from __future__ import annotations

import json
from pathlib import Path

from synchrofem import reference
from synchrofem.conditions import cone_angle_levels
from synchrofem.doe.analysis import analyze
from synchrofem.doe.coding import factors_from_catalog
from synchrofem.doe.designs import thesis_design
from synchrofem.doe.desirability import optimize_desirability, parse_goal
from synchrofem.doe.plots import draw_plots
from synchrofem.doe.report import write_report
from synchrofem.doe.runner import results_table, run_design
from synchrofem.doe.table import write_table
from synchrofem.errors import InputError
from synchrofem.store import atomic_write_json, atomic_write_text
from synchrofem.synctime import AnalyticModel

RESPONSES = ["Ts_s", "Cp_MPa", "ALLFD_J"]


def _slug(name: str) -> str:
    return name.replace("-", "").lower()


def _run_doe(design, syn: str, sub: Path, config: dict, progress: bool, label: str,
             fixed: dict | None = None):
    """Evaluate the analytic model over ``design`` into ``sub`` -> (results table, #failed)."""
    design.to_csv(sub / "design.csv")
    rows = [{**r, **(fixed or {})} for r in design.rows(order="std")]
    res = run_design(rows, AnalyticModel(syn), sub / "store",
                     engine=config.get("engine", "processes"), workers=config.get("workers"),
                     scheduler=config.get("scheduler"), progress=progress, label=label,
                     retry_failed=bool(config.get("retry_failed", False)))
    table = results_table(rows, res, config.get("responses", RESPONSES))
    write_table(sub / "runs.csv", table)
    return table, sum(1 for r in res if r.error)


def _analyses(table, specs, sub: Path, outdir: Path, plan: dict, config: dict,
              categorical=()) -> tuple[dict, dict]:
    """Analyze every response of ``plan`` (response -> (transform, model)) and write its report
    -> (summary by response, Analysis by response)."""
    out, done = {}, {}
    for resp, (transform, model) in plan.items():
        try:
            a = analyze(table, [f.name for f in specs], resp, transform=transform,
                        model=model, center_replicates=config.get("center_replicates")
                        if not categorical else None, categorical=categorical, specs=specs)
            write_report(a, sub, plots=False)
            done[resp] = a
            out[resp] = {"dir": str(sub.relative_to(outdir)), "model": a.model,
                         "n_runs": a.data.n, "transform": a.transform.name,
                         "lambda": a.transform.lam, "boxcox": a.boxcox.to_dict(),
                         "anova": [vars(r) for r in a.fit.anova],
                         **a.fit.fit_statistics()}
        except InputError as exc:
            out[resp] = {"dir": str(sub.relative_to(outdir)), "error": str(exc)}
    return out, done


def _main_doe(syn: str, outdir: Path, config: dict, progress: bool) -> tuple[dict, dict]:
    """-> (summary, Analysis by response)"""
    sub = outdir / _slug(syn)
    design = thesis_design(syn, seed=config.get("seed"))
    table, failed = _run_doe(design, syn, sub, config, progress, f"doe {syn}")
    plan = {r: (config.get("transform", "boxcox"), config.get("model", "auto"))
            for r in config.get("responses", RESPONSES)}
    stats, done = _analyses(table, factors_from_catalog(syn), sub, outdir, plan, config)
    return {"runs": len(design), "failed": failed, "responses": stats}, done


def _sensitivity(sens: dict, outdir: Path, config: dict, progress: bool) -> dict:
    syn = sens.get("synchronizer", "SC-74")
    sub = outdir / f"{_slug(syn)}_cone"
    design = thesis_design(syn, seed=config.get("seed"), sensitivity=True)
    # Table 3.10 drops Td: the thesis neglected drag in this study -> Td = 0 in every run
    table, failed = _run_doe(design, syn, sub, config, progress, f"doe {syn} cone angle",
                             fixed={"Td_Nm": 0.0})
    specs = factors_from_catalog(syn, sensitivity=True)
    cat = [f.name for f in specs if f.categorical]
    responses = config.get("responses", RESPONSES)
    plan = {r: (sens.get("transform", "boxcox"), sens.get("model", "auto")) for r in responses}
    out = {"synchronizer": syn, "runs": len(design), "failed": failed,
           "runs_per_level": len(design) // len(specs[-1].levels),
           "levels_rad": dict(cone_angle_levels(syn)),
           "responses": _analyses(table, specs, sub, outdir, plan, config, cat)[0]}
    thesis = sens.get("thesis_models")
    if thesis:
        plan = {r: tuple(thesis[r]) for r in responses if r in thesis}
        out["thesis_models"] = _analyses(table, specs, sub / "thesis_models", outdir, plan,
                                         config, cat)[0]
    return out


def _optimum(opt_cfg: dict, outdir: Path, config: dict, fitted: dict) -> dict:
    """Desirability optimum of the synchronizer's fitted models (``fitted``: synchronizer ->
    response -> Analysis); the analytical model is evaluated at the optimum to show how far
    the surrogate is from the simulator."""
    syn = opt_cfg.get("synchronizer", "SC-74")
    if syn not in fitted:
        raise InputError("optimize", f"{syn} is not among the study's synchronizers")
    analyses, goals = {}, []
    for spec in opt_cfg["goals"]:
        resp = spec.split("=", 1)[0].strip()
        if resp not in fitted[syn]:
            raise InputError("optimize", f"{syn}: no fitted model of {resp!r}")
        analyses[resp] = fitted[syn][resp]
        goals.append(parse_goal(spec, observed=analyses[resp].data.y,
                                importance=opt_cfg.get("importance", {}).get(resp, 3.0)))
    opt = optimize_desirability(analyses, goals, seed=config.get("seed") or 0)
    simulated = AnalyticModel(syn)(opt.point)
    out = {"synchronizer": syn, **opt.to_dict(),
           "simulated": {r: simulated[r] for r in opt.responses},
           "models": {r: {"model": a.model, "transform": a.transform.name}
                      for r, a in analyses.items()}}
    atomic_write_json(outdir / _slug(syn) / "optimum.json", out)
    return out


def run(config: dict, outdir: Path, progress: bool = True) -> dict:
    outdir = Path(outdir)
    summary = {"synchronizers": {}, "sensitivity": None, "optimize": [], "notes": []}
    fitted = {}
    for syn in config.get("synchronizers", ["SC-74"]):
        summary["synchronizers"][syn], fitted[syn] = _main_doe(syn, outdir, config, progress)
    if config.get("sensitivity"):
        summary["sensitivity"] = _sensitivity(config["sensitivity"], outdir, config, progress)
    for opt_cfg in config.get("optimize", []):
        summary["optimize"].append(_optimum(opt_cfg, outdir, config, fitted))
    atomic_write_json(outdir / "summary.json", summary)
    atomic_write_text(outdir / "summary.md", summary_markdown(summary))
    return summary


# ---- summary tables ----------------------------------------------------------------------------
def _stats_rows(label: str, responses: dict) -> list[str]:
    lines = []
    for resp, r in responses.items():
        if "error" in r:
            lines.append(f"| {label} | {resp} | error: {r['error']} |||||||")
            continue
        lines.append(f"| {label} | {resp} | {r['model']} | {r['transform']} | {r['R2']:.4f} | "
                     f"{r['adj_R2']:.4f} | {r['pred_R2']:.4f} | {r['adeq_precision']:.4g} | "
                     f"{r['cv_percent']:.2f} |")
    return lines


def _thesis_rows() -> list[str]:

    out = []
    names = {"Ts": "Ts_s", "Cp": "Cp_MPa", "ALLFD": "ALLFD_J"}
    for r in reference.rows("anova_fit_statistics.csv"):
        if r["table"] in ("4.6", "4.7", "4.8"):
            out.append(f"| thesis Table {r['table']} (FE sub-model) | {names[r['response']]} | "
                       f"{r['model']} | {r['transform']} | {r['R2']} | {r['adj_R2']} | "
                       f"{r['pred_R2']} | {r['adeq_precision']} | {r['cv_percent']} |")
    return out


def _term_rows(label: str, responses: dict) -> list[str]:
    lines = []
    for resp, r in responses.items():
        if "error" in r:
            continue
        mains = [a for a in r["anova"] if "-" in a["source"] and a["source"] != "Cor Total"]
        cells = [f"{a['source']}: F {a['f']:.4g}, p {a['p']:.2g}" if a["f"] is not None
                 else f"{a['source']}: SS {a['ss']:.3g}" for a in mains]
        lines.append(f"| {label} | {resp} | " + "; ".join(cells) + " |")
    return lines


def summary_markdown(summary: dict) -> str:
    head = ["| synchronizer | response | model | transform | R2 | adj R2 | pred R2 | "
            "Adeq Precision | C.V. % |", "|---|---|---|---|---|---|---|---|---|"]
    lines = ["## Tables 3.7-3.9 DOEs (analytical model)", ""] + head
    for syn, s in summary["synchronizers"].items():
        lines += _stats_rows(syn, s["responses"])
    sens = summary.get("sensitivity")
    if sens:
        lines += ["", f"## Cone-angle sensitivity DOE (Table 3.10): {sens['runs']} runs "
                  f"({sens['runs_per_level']} per level), levels (rad) {sens['levels_rad']}",
                  ""] + head
        lines += _stats_rows(f"{sens['synchronizer']} cone, Box-Cox + suggested",
                             sens["responses"])
        if sens.get("thesis_models"):
            lines += _stats_rows(f"{sens['synchronizer']} cone, thesis's transforms/models",
                                 sens["thesis_models"])
        lines += _thesis_rows()
        lines += ["", "Main effects (Type III F and p):", "", "| analysis | response | terms |",
                  "|---|---|---|"]
        lines += _term_rows("Box-Cox + suggested", sens["responses"])
        if sens.get("thesis_models"):
            lines += _term_rows("thesis's transforms/models", sens["thesis_models"])
    for o in summary.get("optimize", []):
        lines += ["", f"## Desirability optimum ({o['synchronizer']}; D = {o['D']:.4f})", "",
                  "goals: " + "; ".join(f"{g['response']} {g['kind']} [{g['low']:.4g}, "
                                        f"{g['high']:.4g}]" for g in o["goals"]), "",
                  "| factor | value |", "|---|---|"]
        lines += [f"| {k} | {v:.6g} |" if isinstance(v, float) else f"| {k} | {v} |"
                  for k, v in o["point"].items()]
        lines += ["", "| response | predicted (model) | analytical model | desirability |",
                  "|---|---|---|---|"]
        lines += [f"| {r} | {v:.6g} | {o['simulated'][r]:.6g} | {o['desirabilities'][r]:.4f} |"
                  for r, v in o["responses"].items()]
    return "\n".join(lines) + "\n"


# ---- figures: from the saved plot data only -----------------------------------------------------
def saved_analyses(summary: dict) -> list[tuple[str, str]]:
    """(folder relative to the study, response) of every successful analysis in ``summary``."""
    groups = [s["responses"] for s in summary["synchronizers"].values()]
    sens = summary.get("sensitivity")
    if sens:
        groups += [sens["responses"], sens.get("thesis_models") or {}]
    return [(r["dir"], resp) for g in groups for resp, r in g.items() if "error" not in r]


def figures(outdir: Path) -> list[Path]:

    outdir = Path(outdir)
    summ = outdir / "summary.json"
    if not summ.exists():
        return []
    made = []
    for folder, resp in saved_analyses(json.loads(summ.read_text())):
        made += draw_plots(outdir / folder, resp)
    return made
