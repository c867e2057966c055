"""The thesis's chapter 4 reproduced: a declarative registry of every figure and table, the
collector of saved results under the thesis's numbering, the docs/figures.md generator and the
static HTML report.

* :mod:`~synchrofem.report.registry` -- thesis item -> study results folder, files or a
  drawing, numbers, status and notes (the one place to edit when a study lands);
* :mod:`~synchrofem.report.numbers` -- thesis-vs-synchrofem tables read from saved files;
* :mod:`~synchrofem.report.draw` -- small drawings from saved files (Fig. 4.28, perturbation
  plots, energy balance, GA optima);
* :mod:`~synchrofem.report.collect` -- ``collect(root, out)``: every item into one folder
  (``fig_4_21.png``, ``table_4_1.csv``, ``<item>_comparison.csv``, ``index.json``);
* :mod:`~synchrofem.report.figure_map` -- docs/figures.md (``synchrofem figure-map``);
* :mod:`~synchrofem.report.html` -- ``results/report/index.html`` (``synchrofem report``);
* :mod:`~synchrofem.report.timing` -- the measured pipeline time (``synchrofem
  pipeline-time``).
"""
