# Fig. 6.8: the AS agent, sequence length n in 1, 3, 5, 6, for both update rules (p_explore 0.1).
# The rows are htd3_grid's; runs are shared by run key only within one sweep (one MLflow experiment each).
name: as_grid
kind: grid
budget: thesis
seeds: 10
metric: eval/success
thesis_table: table_6_1.csv
rows:
- label: AS (1-step TD)
  base: [agent=as, target=one_step]
  param: agent.n
  values: [1, 3, 5, 6]
- label: AS (ada-step TD)
  base: [agent=as, target=ada_step]
  param: agent.n
  values: [1, 3, 5, 6]
findings:
- id: F2
  claim: AS with ada-step improves from n = 1 to n = 5
  kind: greater
  a: {row: AS (ada-step TD), value: 5}
  b: {row: AS (ada-step TD), value: 1}
- id: F3
  claim: AS with 1-step does not improve with n
  kind: not_greater
  a: {row: AS (1-step TD), value: 5}
  b: {row: AS (1-step TD), value: 1}
