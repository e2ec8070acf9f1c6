# Table 6.1: every row, 10 seeds, the thesis budget. A row is a base composition (Hydra overrides)
# and one varied parameter; each (row, value) is a cell. Cells that resolve to the same config
# (AS n = 1 is `default`; BN |z| = 200 is AS n = 5) are the same runs and run once.
name: htd3_grid
kind: grid
budget: thesis
seeds: 10
metric: eval/success      # the table reports the mean of all evaluations of a run, averaged over seeds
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
  - label: default (1-step TD; low LR)
    base: [agent=td3, target=one_step, network=low_lr]
    param: exploration.p_explore
    values: [0.1, 1.0]
    comparable: false
  - label: default (ada-step TD; low LR)
    base: [agent=td3, target=ada_step, network=low_lr]
    param: exploration.p_explore
    values: [0.1, 1.0]
    comparable: false
  - label: default (1-step TD; shallow)
    base: [agent=td3, target=one_step, network=shallow]
    param: exploration.p_explore
    values: [0.1, 1.0]
    comparable: false
  - label: default (ada-step TD; shallow)
    base: [agent=td3, target=ada_step, network=shallow]
    param: exploration.p_explore
    values: [0.1, 1.0]
    comparable: false
  - label: AS (1-step TD)
    base: [agent=as, target=one_step]
    param: agent.n
    values: [1, 3, 5, 6]
  - label: AS (ada-step TD)
    base: [agent=as, target=ada_step]
    param: agent.n
    values: [1, 3, 5, 6]
  # The text says BN used 1-step TD, but Table 6.1's BN |z| = 200 value (83.01) is AS ada-step n = 5's: the code used ada-step.
  - label: BN (bottleneck size)
    base: [agent=bn, target=ada_step, exploration.p_noise_on_z=0.0]
    param: agent.bottleneck
    values: [5, 20, 200]
  - label: BN (exploration)
    base: [agent=bn, target=ada_step, agent.bottleneck=5]
    param: exploration.p_noise_on_z
    values: [0.0, 0.2, 0.5, 0.8, 1.0]
  - label: H-TD3
    base: [agent=htd3, target=ada_step, agent.bottleneck=5]
    param: exploration.p_noise_on_z
    values: [0.0, 0.2, 0.5, 0.8, 1.0]
# The thesis's conclusions from Table 6.1, as comparisons between cells (see platform/report.py).
findings:
  - id: F1
    claim: ada-step beats 1-step for default at p_explore = 0.1
    kind: greater
    a: {row: default (ada-step TD), value: 0.1}
    b: {row: default (1-step TD), value: 0.1}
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
  - id: F4
    claim: BN is insensitive to |z| in {5, 20, 200}
    kind: equivalent
    cells: [{row: BN (bottleneck size), value: 5}, {row: BN (bottleneck size), value: 20}, {row: BN (bottleneck size), value: 200}]
  - id: F5
    claim: BN does better with some noise on z than with none
    kind: greater
    a: {row: BN (exploration), value: 0.5}
    b: {row: BN (exploration), value: 0.0}
  - id: F6
    claim: H-TD3 is below BN
    kind: greater
    a: {row: BN (exploration), value: 0.5}
    b: {row: H-TD3, value: 0.5}
