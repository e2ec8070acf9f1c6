"""The four verdicts a finding can get, beside the thesis's words, in every family's report.

- holds: the measured values meet the finding's rule, stated in its sweep file before the runs;
- contradicted: they break it beyond the repetitions' spread;
- inconclusive: neither (too few repetitions, or a value within the spread of the rule's edge);
- no runs: nothing the finding reads has finished.
"""

HOLDS, CONTRADICTED, INCONCLUSIVE, NO_RUNS = "holds", "contradicted", "inconclusive", "no runs"
