"""Study runner ``kind = "doe_analytic"``: the DOE study runner of :mod:`synchrofem.studies.doe`
under its former name (the analytical model is its default simulator), so that result folders
and study files written before the runner took a ``simulator`` still run and draw."""

from synchrofem.studies.doe import (  # noqa: F401 - re-exported names of the former module
    RESPONSES,
    analyze,
    figures,
    run,
    saved_analyses,
    summary_markdown,
)
