"""The analytic study runs end to end and its figures come from the saved results only."""

import json
import shutil
from pathlib import Path

from synchrofem.studies import make_figures, run_study

STUDY = Path(__file__).parents[1] / "studies" / "analytic.toml"


def test_analytic_study_and_figures_from_saved_results(tmp_path):
    summary = run_study(STUDY, results_root=tmp_path, progress=False)
    out = tmp_path / "analytic"
    for f in ("conditions.csv", "comparison.csv", "identification.json", "table_4_2_parity.csv",
              "ramp_sweep.csv", "summary.json"):
        assert (out / f).exists()
    assert json.loads((out / "summary.json").read_text())["cone_half_angle_deg"] == \
        summary["cone_half_angle_deg"]
    # figures read files: copying the folder elsewhere is enough to redraw them
    other = tmp_path / "copy"
    shutil.copytree(out, other / "analytic")
    made = make_figures(other)
    assert {p.name for p in made} == {"table_4_2_parity.png", "ramp_sweep.png"}
    assert all(p.stat().st_size > 1000 for p in made)
