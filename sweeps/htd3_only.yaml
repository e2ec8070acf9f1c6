# Fig. 6.10: H-TD3 (|z| = 5) for 5 values of the probability of noise on z (p_explore,H).
# Finding F6 (H-TD3 below BN) needs the BN cells too: it is in htd3_grid.
# The rows are htd3_grid's; runs are shared by run key only within one sweep (one MLflow experiment each).
name: htd3_only
kind: grid
budget: thesis
seeds: 10
metric: eval/success
thesis_table: table_6_1.csv
rows:
- label: H-TD3
  base: [agent=htd3, target=ada_step, agent.bottleneck=5]
  param: exploration.p_noise_on_z
  values: [0.0, 0.2, 0.5, 0.8, 1.0]
