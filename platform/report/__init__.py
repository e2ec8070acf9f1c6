"""The report of a sweep: its tables beside the thesis's, each finding's verdict, figures, from MLflow.

- `stats`: a run's score (Table 6.1's number: the mean of all its evaluation success rates, in percent), each
  cell's statistics with rliable's stratified-bootstrap CIs, probability of improvement, performance profiles;
- `verdicts`: a finding's verdict from the CI of a difference of cell means (rules there);
- `tables`: the table kinds, Table 6.1 and those a sweep's `tables` names (saturation, IQM, peers);
- `figures`: Figs. 6.6-6.10 and each finding's performance profile;
- `runs` reads the finished runs (MLflow, else the sweep's committed run records); `write` writes the files.

A cell (row label, value) is the list of its finished seeds' scores.
"""

from platform.report.figures import (
    FIGURES,
    figure_panels,
    in_figure,
    learning_curve_figures,
    performance_profile_figures,
)
from platform.report.runs import collect, read_records, run_record
from platform.report.stats import (
    NOT_LEARNED_THRESHOLD,
    PROFILE_TAUS,
    RESAMPLES,
    bootstrap_ci,
    cell_statistics,
    difference_ci,
    interval_estimates,
    mean_curve,
    performance_profile,
    probability_of_improvement,
    run_score,
)
from platform.report.tables import extra_tables
from platform.report.tables.table_6_1 import build_table, to_csv, to_latex, to_markdown
from platform.report.verdicts import CAVEAT, evaluate_finding, finding_cells
from platform.report.write import PRESET_NOTE, write_report

__all__ = [
    "CAVEAT",
    "FIGURES",
    "NOT_LEARNED_THRESHOLD",
    "PRESET_NOTE",
    "PROFILE_TAUS",
    "RESAMPLES",
    "bootstrap_ci",
    "build_table",
    "cell_statistics",
    "collect",
    "difference_ci",
    "evaluate_finding",
    "extra_tables",
    "figure_panels",
    "finding_cells",
    "in_figure",
    "interval_estimates",
    "learning_curve_figures",
    "mean_curve",
    "performance_profile",
    "performance_profile_figures",
    "probability_of_improvement",
    "read_records",
    "run_record",
    "run_score",
    "to_csv",
    "to_latex",
    "to_markdown",
    "write_report",
]
