# Figs. 6.6 and 6.7: the default agent, 2 update rules x 2 values of p_explore, 10 seeds, thesis budget.
# Fig. 6.7 is Fig. 6.6 with the runs scoring <= 10 % removed; both come out of this one sweep's report.
# The rows are htd3_grid's; runs are shared by run key only within one sweep (one MLflow experiment each).
name: default_grid
kind: grid
budget: thesis
seeds: 10
metric: eval/success
thesis_table: table_6_1.csv
rows:
- label: default (1-step TD)
  base: [agent=td3, target=one_step]
  param: exploration.p_explore
  values: [0.1, 1.0]
- label: default (ada-step TD)
  base: [agent=td3, target=ada_step]
  param: exploration.p_explore
  values: [0.1, 1.0]
findings:
- id: F1
  claim: ada-step beats 1-step for default at p_explore = 0.1
  kind: greater
  a: {row: default (ada-step TD), value: 0.1}
  b: {row: default (1-step TD), value: 0.1}
