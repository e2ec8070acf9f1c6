# A few cells of Table 6.1 at the smoke budget, 2 seeds: seconds per run, for the demo and CI.
# AS n = 1 is the same config as `default (ada-step TD)`, so its runs are shared, not repeated.
name: smoke_grid
kind: grid
budget: smoke
seeds: 2
metric: eval/success
rows:
  - label: default (1-step TD)
    base: [agent=td3, target=one_step]
    param: exploration.p_explore
    values: [0.1]
  - label: default (ada-step TD)
    base: [agent=td3, target=ada_step]
    param: exploration.p_explore
    values: [0.1]
  - label: AS (ada-step TD)
    base: [agent=as, target=ada_step]
    param: agent.n
    values: [1, 3]
findings:
  - id: F1
    claim: ada-step beats 1-step for default at p_explore = 0.1
    kind: greater
    a: {row: default (ada-step TD), value: 0.1}
    b: {row: default (1-step TD), value: 0.1}
