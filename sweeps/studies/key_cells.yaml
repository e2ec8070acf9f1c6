# Table 6.1's key cells where learning shows: 12000 episodes (budget=local), 3 seeds each, in the original code's
# world (the defaults). F1: default ada-step against 1-step, both at the low LR, where the thesis-faithful agent
# learns here (a first run: 57.5 % final, 34.4 % mean at 12000 episodes); F2/F3: AS n = 5, ada-step against 1-step;
# F4: BN |z| = 20; F6: H-TD3 at p_explore_H 0.5 below BN. AS, BN and H-TD3 run at LR 1e-3, as in the thesis;
# studies/failure_rate measures how often that saturates at 2000 episodes. A 12000-episode mean is not the
# thesis's 100000-episode mean: the verdicts compare orderings, not levels.
# About 35 core-hours in fp32 (70 min per default run on one core, about 3x that for AS n = 5): a cluster job.
#   python -m platform plan sweep=studies/key_cells
#   python -m platform sweep=studies/key_cells launcher=slurm threads=1
#   python -m platform report sweep=studies/key_cells
name: key-cells
kind: grid
budget: local
seeds: 3
metric: eval/success
thesis_table: table_6_1.csv
rows:
  - label: default (ada-step TD; low LR)
    base: [agent=td3, target=ada_step, network=low_lr, env.num_threads=1]
    param: exploration.p_explore
    values: [0.1]
    comparable: false
  - label: default (1-step TD; low LR)
    base: [agent=td3, target=one_step, network=low_lr, env.num_threads=1]
    param: exploration.p_explore
    values: [0.1]
    comparable: false
  - label: AS (ada-step TD)
    base: [agent=as, target=ada_step, env.num_threads=1]
    param: agent.n
    values: [5]
  - label: AS (1-step TD)
    base: [agent=as, target=one_step, env.num_threads=1]
    param: agent.n
    values: [5]
  - label: BN (bottleneck size)
    base: [agent=bn, target=ada_step, exploration.p_noise_on_z=0.0, env.num_threads=1]
    param: agent.bottleneck
    values: [20]
  - label: H-TD3
    base: [agent=htd3, target=ada_step, agent.bottleneck=5, env.num_threads=1]
    param: exploration.p_noise_on_z
    values: [0.5]
findings:
  - id: F1
    claim: ada-step beats 1-step for default (low LR)
    kind: greater
    a: {row: default (ada-step TD; low LR), value: 0.1}
    b: {row: default (1-step TD; low LR), value: 0.1}
  - id: F2
    claim: AS n = 5 learns with ada-step and not with 1-step
    kind: greater
    a: {row: AS (ada-step TD), value: 5}
    b: {row: AS (1-step TD), value: 5}
  - id: F6
    claim: H-TD3 is below BN
    kind: greater
    a: {row: BN (bottleneck size), value: 20}
    b: {row: H-TD3, value: 0.5}
tables:
  - kind: failure_rate
    title: Failed (mean success <= 10 %) and stuck-saturated runs at 12000 episodes
    rows: [default (ada-step TD; low LR), default (1-step TD; low LR), AS (ada-step TD), AS (1-step TD),
           BN (bottleneck size), H-TD3]
    thesis: {"default (ada-step TD; low LR)": "-", "AS (ada-step TD)": "does not fail so"}
  - kind: saturation
    title: Saturation and success at 4000, 8000 and 12000 episodes (a 12000-episode mean is not the thesis's)
    rows: [default (ada-step TD; low LR), default (1-step TD; low LR), AS (ada-step TD), AS (1-step TD),
           BN (bottleneck size), H-TD3]
    episodes: [4000, 8000, 12000]
    final: [success, return]
  - kind: iqm
    title: Mean evaluation success per run (IQM, stratified-bootstrap CIs)
