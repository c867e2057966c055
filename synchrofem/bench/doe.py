"""DOE engine benchmark: the thesis's 52-run, 6-factor central composite data (Table 4.2 with
8 centre replicates), quadratic model, Box-Cox search and every statistic (ANOVA, coefficients
with CI and VIF, PRESS, fit summary, equation in actual units). Goal <= 1 s. And a two-response
desirability optimization over the same 6 factors (Ts^-0.5 2FI minimized, Cp^1.47 quadratic in
a range), goal <= 5 s."""

from __future__ import annotations

import time
from pathlib import Path

from synchrofem import reference
from synchrofem.doe.analysis import analyze
from synchrofem.doe.desirability import Goal, optimize_desirability
from synchrofem.doe.table import read_table

FACTORS = ["mu", "Fapp_N", "Tapp_s", "dOmega_rpm", "inertia_kgm2", "Td_Nm"]


def _data_path() -> Path:

    return reference.path("table_4_2_doe_sc74.csv")


def one_analysis(table) -> dict:
    a = analyze(table, FACTORS, "Cp_MPa", transform="boxcox", model="quadratic",
                center_replicates=8)
    return a.to_dict()  # forces every lazy statistic


def one_optimization(table):

    an = {"Ts_s": analyze(table, FACTORS, "Ts_s", transform=-0.5, model="2fi",
                          center_replicates=8),
          "Cp_MPa": analyze(table, FACTORS, "Cp_MPa", transform=1.47, model="quadratic",
                            center_replicates=8)}
    goals = [Goal("Ts_s", "minimize", 0.2, 2.0), Goal("Cp_MPa", "in_range", 0.0, 30.0)]
    return optimize_desirability(an, goals)


def run() -> list[dict]:
    table = read_table(_data_path())
    t0 = time.perf_counter()
    one_optimization(table)
    t_opt = time.perf_counter() - t0
    one_analysis(table)  # warm-up (imports, caches)
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        one_analysis(table)
    dt = (time.perf_counter() - t0) / reps
    return [{"name": "doe 52-run 6-factor quadratic + Box-Cox + all statistics", "value": dt,
             "unit": "s", "goal": "<= 1 s", "command": "python -m synchrofem.bench doe"},
            {"name": "doe desirability optimum, 2 responses x 6 factors", "value": t_opt,
             "unit": "s", "goal": "<= 5 s", "command": "python -m synchrofem.bench doe"}]
