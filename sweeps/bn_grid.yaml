# Fig. 6.9: the BN agent (n = 5), bottleneck size (left panel) and probability of noise on z (right panel).
# The text says BN used 1-step TD, but Table 6.1's BN |z| = 200 value (83.01) is AS ada-step n = 5's: the code used ada-step.
# The rows are htd3_grid's; runs are shared by run key only within one sweep (one MLflow experiment each).
name: bn_grid
kind: grid
budget: thesis
seeds: 10
metric: eval/success
thesis_table: table_6_1.csv
rows:
- label: BN (bottleneck size)
  base: [agent=bn, target=ada_step, exploration.p_noise_on_z=0.0]
  param: agent.bottleneck
  values: [5, 20, 200]
- label: BN (exploration)
  base: [agent=bn, target=ada_step, agent.bottleneck=5]
  param: exploration.p_noise_on_z
  values: [0.0, 0.2, 0.5, 0.8, 1.0]
findings:
- id: F4
  claim: BN is insensitive to |z| in {5, 20, 200}
  kind: equivalent
  cells:
  - {row: BN (bottleneck size), value: 5}
  - {row: BN (bottleneck size), value: 20}
  - {row: BN (bottleneck size), value: 200}
- id: F5
  claim: BN does better with some noise on z than with none
  kind: greater
  a: {row: BN (exploration), value: 0.5}
  b: {row: BN (exploration), value: 0.0}
